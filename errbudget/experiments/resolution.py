"""The paper's resolution analysis (its Fig. 4), by Monte Carlo and linearised.

Panels, each the mean of ``||omega_hat - omega||`` over a run, averaged over runs:

``a``  against the separation l, for several ``|omega|`` (white noise only);
``b``  against the position error delta_r at l = 1 m;
``c``  against the misalignment theta at l = 1 m; ``c_gravity`` the same with
       gravity (9.81 m/s^2, world frame, turning with the body), which the paper
       leaves out.

Monte Carlo, exactly as the paper: its random motion (the published trajectory at
fixed ``|omega|``), 25 runs, T = 2e3 s, dt = 0.25 s, self-contained prior; run r uses
seed r, so the noise and the directions of the static errors differ between runs.

Linearised: the same trajectory, the Jacobians of :mod:`errbudget.compiled` at every
``stride``-th sample, the same static errors as the simulator's run r
(:func:`errbudget.simulate.static_errors`), white noise as a covariance; the mean norm
of each sample's Gaussian by :func:`errbudget.budget.mean_norm`, then averaged like
the Monte Carlo. The body-frame gravity along the trajectory is the simulator's (its
attitude propagation).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .._validate import as_int, as_positive
from ..analysis.compiled import compiled_for
from ..analysis.ensemble import ensemble
from ..analysis.linear_budget import budget, mean_norm
from ..analysis.simulation import simulate, static_errors
from ..model.geometry import Array
from ..model.motion import paper_trajectory
from ..model.sources import PAPER_RESOLUTION, SensorErrors, noise_from_resolution

__all__ = ["Fig4Result", "PANELS", "fig4", "thresholds", "linearisation_curve"]

PANELS = {
    "a": ("l", "m", "separation l"),
    "b": ("position_error", "m", "position error delta_r"),
    "c": ("misalignment", "rad", "misalignment theta"),
    "c_gravity": ("misalignment", "rad", "misalignment theta, with gravity"),
}
GRAVITY = np.array([0.0, 0.0, -9.81])  # m/s^2, world frame
SIGMA = noise_from_resolution(PAPER_RESOLUTION)


def _errors(panel, value):
    kw = {"noise": SIGMA}
    if panel in ("b",):
        kw["position_error"] = value
    if panel in ("c", "c_gravity"):
        kw["misalignment"] = value
    if panel == "c_gravity":
        kw["gravity"] = GRAVITY
    return SensorErrors(**kw)


def _mc(panel, value, mag, runs, duration, dt):
    l = value if panel == "a" else 1.0
    arr, m, err = Array.paper(l), paper_trajectory(mag), _errors(panel, value if panel != "a" else 0.0)
    out = [np.linalg.norm(simulate(arr, m, err, duration, dt, prior="self", seed=r).error, axis=1).mean()
           for r in range(runs)]
    return float(np.mean(out)), float(np.std(out, ddof=1) / np.sqrt(runs))


class _Linear:
    """Jacobians along the trajectory for one (array, |omega|), reused for every value and run."""

    def __init__(self, l, mag, duration, dt, stride, gravity):
        self.arr = Array.paper(l)
        self.motion = paper_trajectory(mag)
        n = int(round(duration / dt))
        t = np.arange(0, n, stride) * dt
        w, a = self.motion.sample(t)
        s = np.zeros_like(w)
        if gravity:  # the simulator's body-frame specific force along the run: s_hat of a noiseless run
            r = simulate(self.arr, self.motion, SensorErrors(gravity=GRAVITY), duration, dt, keep_W=True)
            s = r.s_hat[::stride]
        _, self.J = compiled_for(self.arr).jacobians_many(w, a, s)
        Jn = self.J["noise"]
        self.noise_cov = SIGMA**2 * np.einsum("nie,nje->nij", Jn, Jn)
        self.duration, self.dt = duration, dt

    def mean_error(self, panel, value, runs):
        if panel == "a" or value == 0:
            return float(mean_norm(np.zeros(3), self.noise_cov, n=512).mean())
        vals = []
        for r in range(runs):
            real = static_errors(self.arr, self.motion, _errors(panel, value), seed=r)
            if panel == "b":
                m = np.einsum("nij,j->ni", self.J["position"], real.position_offsets.reshape(-1))
            else:
                rv = Rotation.from_matrix(real.rotations).as_rotvec().reshape(-1)
                m = np.einsum("nij,j->ni", self.J["misalignment"], rv)
            vals.append(mean_norm(m, self.noise_cov, n=256, seed=r).mean())
        return float(np.mean(vals))


@dataclass
class Fig4Result:
    """One panel of Fig. 4: both methods on a grid.

    Attributes
    ----------
    panel : str
    values : ndarray, shape (k,)
        The swept quantity (l in m, delta_r in m or theta in rad).
    magnitudes : tuple of float
        ``|omega|`` of each curve, rad/s.
    mc, mc_err : ndarray, shape (len(magnitudes), k)
        Monte-Carlo mean error and its standard error over the runs, rad/s.
    linear : ndarray, shape (len(magnitudes), k)
        Linearised mean error, rad/s.
    settings : dict
    """

    panel: str
    values: np.ndarray
    magnitudes: tuple
    mc: np.ndarray
    mc_err: np.ndarray
    linear: np.ndarray
    settings: dict = field(default_factory=dict)

    def write(self, out_dir):
        """Write ``fig4<panel>.csv`` and ``fig4<panel>.png``; returns their paths."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        name = f"fig4{self.panel}"
        cols, head = [self.values], [PANELS[self.panel][0]]
        for i, w in enumerate(self.magnitudes):
            cols += [self.mc[i], self.mc_err[i], self.linear[i]]
            head += [f"mc_w{w:g}", f"mc_err_w{w:g}", f"linear_w{w:g}"]
        np.savetxt(out / f"{name}.csv", np.column_stack(cols), delimiter=",", header=",".join(head), comments="")
        from .paper import _plt

        plt = _plt()
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for i, w in enumerate(self.magnitudes):
            line, = ax.plot(self.values, self.linear[i], lw=1.2, label=f"|omega| = {w:g} rad/s, linearised")
            ax.errorbar(self.values, self.mc[i], yerr=self.mc_err[i], fmt="o", ms=4, color=line.get_color(),
                        label=f"|omega| = {w:g} rad/s, Monte Carlo")
        ax.set_xscale("log")
        ax.set_yscale("log")
        key, unit, text = PANELS[self.panel]
        ax.set_xlabel(f"{text} ({unit})")
        ax.set_ylabel("mean ||omega_hat - omega|| (rad/s)")
        ax.set_title(f"Fig. 4{self.panel}: paper layout, {self.settings['runs']} runs of "
                     f"{self.settings['duration']:g} s", fontsize=9)
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=6)
        fig.subplots_adjust(left=0.14, right=0.97, bottom=0.12, top=0.92)
        fig.savefig(out / f"{name}.png", dpi=120)
        plt.close(fig)
        return [out / f"{name}.csv", out / f"{name}.png"]


def fig4(panel, values=None, magnitudes=(0.5, 1.0, 2.0), runs=25, duration=2e3, dt=0.25, stride=8,
         progress=False):
    """One panel of the paper's Fig. 4, by Monte Carlo and linearised.

    Parameters
    ----------
    panel : {'a', 'b', 'c', 'c_gravity'}
    values : array_like, optional
        The grid (default: l in [0.1, 2] m; delta_r or theta in [1e-7, 1e-2]).
    magnitudes : sequence of float
        ``|omega|`` of the curves, rad/s.
    runs : int
        Monte-Carlo runs per point (paper: 25).
    duration, dt : float
        s (paper: 2e3 s, 0.25 s).
    stride : int
        The linearised route uses every stride-th sample.
    progress : bool

    Returns
    -------
    Fig4Result
    """
    if panel not in PANELS:
        raise ValueError(f"panel: expected one of {sorted(PANELS)}, got {panel!r}")
    if values is None:
        values = np.geomspace(0.1, 2.0, 6) if panel == "a" else np.geomspace(1e-7, 1e-2, 11)
    values = np.asarray(values, float)
    runs = as_int(runs, "runs", minimum=2)
    duration, dt = as_positive(duration, "duration", "s"), as_positive(dt, "dt", "s")
    stride = as_int(stride, "stride", minimum=1)
    mc = np.empty((len(magnitudes), len(values)))
    mc_err, lin = np.empty_like(mc), np.empty_like(mc)
    items = [(i, j) for i in range(len(magnitudes)) for j in range(len(values))]
    if progress:
        from tqdm import tqdm

        items = tqdm(items, desc=f"fig4{panel}")
    cache = {}
    for i, j in items:
        mag, v = magnitudes[i], values[j]
        mc[i, j], mc_err[i, j] = _mc(panel, v, mag, runs, duration, dt)
        key = (v if panel == "a" else 1.0, mag)
        if key not in cache:
            cache = {key: _Linear(key[0], mag, duration, dt, stride, panel == "c_gravity")}
        lin[i, j] = cache[key].mean_error(panel, v, runs)
    settings = {"runs": runs, "duration": duration, "dt": dt, "stride": stride}
    return Fig4Result(panel, values, tuple(float(m) for m in magnitudes), mc, mc_err, lin, settings)


def thresholds(panel, mag=1.0, runs=25, duration=2e3, dt=0.25, stride=8, values=None):
    """Where the error leaves its noise-only level: +10 % and x2, by both methods.

    Parameters
    ----------
    panel : {'b', 'c', 'c_gravity'}
    mag : float
        ``|omega|``, rad/s.
    values : array_like, optional
        Grid of delta_r (m) or theta (rad) for the Monte Carlo (default 4 points a
        decade from 1e-7 to 1e-2 for b and c, 1e-9 to 1e-4 with gravity); the
        linearised curve uses a grid four times finer.

    Returns
    -------
    dict
        ``{'linear': (x_10, x_2), 'mc': (x_10, x_2), 'noise_only': (lin, mc)}``; the
        crossings are interpolated on log-log axes (None if not reached).
    """
    if panel not in ("b", "c", "c_gravity"):
        raise ValueError(f"panel: expected 'b', 'c' or 'c_gravity', got {panel!r}")
    if values is None:
        values = np.geomspace(1e-9, 1e-4, 21) if panel == "c_gravity" else np.geomspace(1e-7, 1e-2, 21)
    values = np.asarray(values, float)
    fine = np.geomspace(values[0], values[-1], 4 * len(values) - 3)
    L = _Linear(1.0, mag, duration, dt, stride, panel == "c_gravity")
    lin0 = L.mean_error(panel, 0.0, runs)
    lin = np.array([L.mean_error(panel, v, runs) for v in fine])
    mc0 = _mc(panel, 0.0, mag, runs, duration, dt)[0]
    mc = np.array([_mc(panel, v, mag, runs, duration, dt)[0] for v in values])

    def cross(x, y, base, level):
        r = y / base
        k = np.flatnonzero(r >= level)
        if k.size == 0:
            return None
        k = int(k[0])
        if k == 0:
            return float(x[0])
        f = (np.log(level) - np.log(r[k - 1])) / (np.log(r[k]) - np.log(r[k - 1]))
        return float(np.exp(np.log(x[k - 1]) + f * (np.log(x[k]) - np.log(x[k - 1]))))

    return {
        "linear": (cross(fine, lin, lin0, 1.1), cross(fine, lin, lin0, 2.0)),
        "mc": (cross(values, mc, mc0, 1.1), cross(values, mc, mc0, 2.0)),
        "noise_only": (lin0, mc0),
    }


def linearisation_curve(magnitudes=None, n=4000, seed=0):
    """Where linearisation breaks down as |omega| falls: Monte-Carlo std over linearised std.

    Paper layout, l = 1 m, paper white noise, omega along (1, 2, 3)/sqrt(14), for each
    ``|omega|``: the std of each component of omega_hat from :func:`errbudget.simulate.ensemble`
    (n members) against ``sqrt(diag(cov))`` of :func:`errbudget.budget`.

    Returns
    -------
    magnitudes : ndarray, shape (k,)
        rad/s.
    ratio : ndarray, shape (k, 3)
        MC std / linearised std per component (1 where linearisation holds).
    """
    mags = np.geomspace(1e-3, 3.0, 13) if magnitudes is None else np.asarray(magnitudes, float)
    u = np.array([1.0, 2.0, 3.0]) / np.sqrt(14)
    err = SensorErrors(noise=SIGMA)
    ratio = np.empty((len(mags), 3))
    for k, m in enumerate(mags):
        b = budget(Array.paper(1.0), m * u, err)
        e = ensemble(Array.paper(1.0), m * u, err, n, seed=seed + k)
        ratio[k] = e.error.std(axis=0, ddof=1) / np.sqrt(np.diag(b.random_covariance))
    return mags, ratio


def write_report(out_dir, quick=False, progress=False):
    """Every Fig. 4 panel, the thresholds and the linearisation curve, as files.

    Parameters
    ----------
    out_dir : path-like
    quick : bool
        Reduced scale (5 runs of 500 s, coarser grids): a check, not the paper.
    progress : bool

    Returns
    -------
    list of Path
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    kw = dict(runs=5, duration=500.0) if quick else dict(runs=25, duration=2e3)
    paths, lines = [], ["# Fig. 4: resolution analysis, Monte Carlo and linearised", ""]
    lines.append(f"Paper layout, paper white noise ({SIGMA:.4g} m/s^2 per component), the paper's random motion at "
                 f"fixed |omega|, {kw['runs']} runs of T = {kw['duration']:g} s, dt = 0.25 s, self-contained prior "
                 "(Monte Carlo); the linearised route uses the same trajectory and the same static errors.")
    lines.append("")
    grids = {"a": np.geomspace(0.1, 2.0, 4 if quick else 6),
             "b": np.geomspace(1e-7, 1e-2, 6 if quick else 11),
             "c": np.geomspace(1e-7, 1e-2, 6 if quick else 11),
             "c_gravity": np.geomspace(1e-9, 1e-4, 6 if quick else 11)}
    worst = 0.0
    for panel, vals in grids.items():
        r = fig4(panel, vals, magnitudes=(0.5, 1.0, 2.0) if not quick else (1.0,), progress=progress, **kw)
        paths += r.write(out)
        dev = np.abs(r.linear / r.mc - 1)
        worst = max(worst, float(dev.max()))
        lines.append(f"- panel {panel}: largest |linear/MC - 1| = {dev.max():.3f} (MC standard error up to "
                     f"{np.max(r.mc_err / r.mc):.3f} relative)")
    lines += ["", "Thresholds at l = 1 m, |omega| = 1 rad/s: where the mean error exceeds its noise-only value by "
              "10 % and where it doubles (log-log interpolation).", "",
              "| panel | method | +10 % | x 2 |", "|---|---|---|---|"]
    th_rows = []
    for panel in ("b", "c", "c_gravity"):
        t = thresholds(panel, values=grids[panel] if quick else None, **kw)
        unit = PANELS[panel][1]
        for method in ("linear", "mc"):
            a, b = t[method]
            fa = "not reached" if a is None else f"{a:.3g} {unit}"
            fb = "not reached" if b is None else f"{b:.3g} {unit}"
            lines.append(f"| {panel} | {method} | {fa} | {fb} |")
            th_rows.append((panel, method, a, b))
    lines += ["", "The paper: for l = 1 m the thresholds of delta_r and theta lie between 1e-5 and 1e-4 (m, rad), "
              "and larger |omega| makes the deviation worse. Closed forms of the first-order terms on this layout "
              "(omega along (1,1,1)): rms sqrt(14)/4 |omega| delta_r / l and sqrt(2)/4 |omega| theta, against the "
              "noise rms 1.06 res/(l |omega|) (errbudget.symbolic); with gravity the misalignment term is "
              "~ sqrt(3)/2 g theta / (l |omega|), so the theta threshold falls by a factor of about 25.", ""]
    mags, ratio = linearisation_curve(n=1000 if quick else 4000)
    np.savetxt(out / "linearisation.csv", np.column_stack([mags, ratio]), delimiter=",",
               header="omega_rad_s,ratio_x,ratio_y,ratio_z", comments="")
    from .paper import _plt

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for c, name in enumerate("xyz"):
        ax.plot(mags, ratio[:, c], "o-", ms=3, label=f"omega_{name}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhline(1.05, color="0.6", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_xlabel("|omega| (rad/s)")
    ax.set_ylabel("Monte-Carlo std / linearised std")
    ax.set_title("Where linearisation breaks down (paper layout, l = 1 m, paper noise)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.13, top=0.92)
    fig.savefig(out / "linearisation.png", dpi=120)
    plt.close(fig)
    ok = mags[np.all(np.abs(ratio - 1) <= 0.05, axis=1)]
    lines += [f"Linearisation (ratio of standard deviations within 5 %) holds down to |omega| = {ok.min():.3g} rad/s "
              "on this grid (linearisation.png); below, |omega|^2 l approaches the noise of W and the square "
              "roots of the estimator are no longer linear." if ok.size else "Linearisation fails on the whole grid.",
              ""]
    (out / "fig4.md").write_text("\n".join(lines))
    return paths + [out / "linearisation.csv", out / "linearisation.png", out / "fig4.md"]
