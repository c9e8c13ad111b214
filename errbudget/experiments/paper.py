"""The seed paper's experiments, by name (Shettell & Dumke, Sec. "Long-term stability").

``fig3a``
    Total Allan deviation of omega_hat for constant ``omega = w (1,1,1)/sqrt(3)``,
    w in {0.05, 0.5, 5} rad/s, l = 1 m, T = 2e6 s, dt = 0.25 s, white noise
    7.6e-5/sqrt(3) m/s^2 and worst-case bias drift 5.9e-7 m/s^2/day; the datasheet
    figures of each curve, beside the paper's statements and the atomic gyroscopes'
    drifts of its introduction.
``fig3b``
    Error of omega_x against time without white noise, l = 1 m, |omega| = 1 rad/s:
    constant rotation against the paper's random motion.
``random_directions``
    The paper's remark that random drift directions improve on the worst case by
    about sqrt(2) on average, measured over many direction sets.

Each returns a record with ``write(out_dir)`` (CSV, PNG, Markdown). The command line
is ``errbudget paper fig3a|fig3b|directions|all``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import as_int, as_positive
from ..analysis.sensitivity import drift_gain_matrix, worst_bias_axis
from ..analysis.simulation import iter_simulate, simulate
from ..analysis.stability import stability_run
from ..model.geometry import Array
from ..model.motion import ConstantRotation, paper_trajectory
from ..model.sources import DAY, PAPER_DRIFT_PER_DAY, PAPER_RESOLUTION, BiasDrift, SensorErrors, noise_from_resolution

__all__ = [
    "ATOMIC_GYRO_DRIFTS_PER_DAY",
    "ATOMIC_GYRO_LIMIT_PER_DAY",
    "PAPER_FIG3A",
    "fig3a",
    "fig3b",
    "random_directions",
]

#: bias drifts of atomic gyroscopes, rad/s/day (paper, introduction: 1e-5 to 1e-9)
ATOMIC_GYRO_DRIFTS_PER_DAY = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
#: hypothesised stability limit of atomic gyroscopes, rad/s/day (paper, introduction)
ATOMIC_GYRO_LIMIT_PER_DAY = 7e-8
#: what the paper states about its Fig. 3a
PAPER_FIG3A = {"tau_bias_limit_s": 3e4, "drift_w5_per_day": 1.2e-7, "drift_ratio_per_decade_of_w": 10.0}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _paper_errors(noise=True, axis=None):
    return SensorErrors(noise=noise_from_resolution(PAPER_RESOLUTION) if noise else None,
                        bias=BiasDrift.per_day(PAPER_DRIFT_PER_DAY, axis=axis))


# ------------------------------------------------------------------- Fig. 3a
@dataclass
class Fig3aResult:
    """Fig. 3a: one :class:`errbudget.stability.StabilityRun` per w.

    Attributes
    ----------
    ws : tuple of float
        |omega| of each run, rad/s.
    runs : list of StabilityRun
    gains : list of ndarray
        For each w, :func:`errbudget.sensors.worst_bias_axis` gains (rad/s per m/s^2):
        the first-order drift for the worst axis and for the axis along omega.
    settings : dict
    """

    ws: tuple
    runs: list
    gains: list
    settings: dict = field(default_factory=dict)

    def rows(self):
        """One dict per w: the datasheet figures, the first-order predictions, the paper's value."""
        out = []
        for i, (w, r) in enumerate(zip(self.ws, self.runs)):
            s = r.sheet
            g = self.gains[i]
            nxt = self.runs[i + 1].sheet.drift_fit_per_day if i + 1 < len(self.runs) else None
            out.append({
                "w_rad_s": w,
                "arw_rad_s_sqrtHz": s.arw,
                "tau_min_s": s.tau_min,
                "sigma_min_rad_s": s.sigma_min,
                "drift_allan_rad_s_day": s.drift_allan_per_day,
                "drift_allan_err": s.drift_allan_err_per_day,
                "drift_fit_rad_s_day": s.drift_fit_per_day,
                "drift_fit_err": s.drift_fit_err_per_day,
                "drift_first_order_this_axis": g[0] * PAPER_DRIFT_PER_DAY,
                "drift_first_order_along_omega": g[-1] * PAPER_DRIFT_PER_DAY,
                "drift_ratio_to_next_w": (s.drift_fit_per_day / nxt) if nxt else None,
                "mean_error_norm_rad_s": r.mean_error_norm,
            })
        return out

    def write(self, out_dir, name="fig3a"):
        """Write ``<name>.csv`` (curves), ``<name>_table.csv``, ``<name>.md`` and ``<name>.png``.

        Returns
        -------
        list of Path
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        tau = self.runs[0].adev.tau
        cols, names = [tau], ["tau_s"]
        for w, r in zip(self.ws, self.runs):
            lo, hi = r.adev.interval()
            cols += [r.adev.total, lo, hi, *r.adev.dev.T]
            names += [f"total_w{w:g}", f"lo_w{w:g}", f"hi_w{w:g}", f"x_w{w:g}", f"y_w{w:g}", f"z_w{w:g}"]
        np.savetxt(out / f"{name}.csv", np.column_stack(cols), delimiter=",", header=",".join(names), comments="")
        rows = self.rows()
        keys = list(rows[0])
        with open(out / f"{name}_table.csv", "w") as f:
            f.write(",".join(keys) + "\n")
            for r in rows:
                f.write(",".join("" if r[k] is None else f"{r[k]:.6g}" for k in keys) + "\n")
        (out / f"{name}.md").write_text(self.markdown())
        self.plot(out / f"{name}.png")
        return [out / f"{name}{ext}" for ext in (".csv", "_table.csv", ".md", ".png")]

    def markdown(self):
        """The comparison with the paper as a Markdown section."""
        st = self.settings
        lines = [
            "# Fig. 3a: long-term stability of the paper's array",
            "",
            f"Paper layout, l = {st['l']:g} m; omega = w (1,1,1)/sqrt(3); T = {st['duration']:g} s, "
            f"dt = {st['dt']:g} s; white noise {noise_from_resolution(PAPER_RESOLUTION):.4g} m/s^2 per component; "
            f"bias drift {PAPER_DRIFT_PER_DAY:g} m/s^2/day, paper's worst-case pattern (central sensor +u, the "
            f"others -u) with u = {st['axis_text']}; rotated-frame estimator, self-contained prior; seed {st['seed']}. "
            "Allan deviation of omega_hat - omega (equal to that of omega_hat for a constant omega), "
            "total = sqrt(x^2 + y^2 + z^2).",
            "",
            "| w (rad/s) | ARW (rad/s/sqrt(Hz)) | tau of minimum (s) | minimum (rad/s) | drift, Allan ramp (rad/s/day) "
            "| drift, line fit (rad/s/day) | first order, this u | first order, u along omega | ratio to next w |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in self.rows():
            ratio = "" if r["drift_ratio_to_next_w"] is None else f"{r['drift_ratio_to_next_w']:.3f}"
            lines.append(
                f"| {r['w_rad_s']:g} | {r['arw_rad_s_sqrtHz']:.3e} | {r['tau_min_s']:.3g} | {r['sigma_min_rad_s']:.3e} "
                f"| {r['drift_allan_rad_s_day']:.3e} ± {r['drift_allan_err']:.1e} "
                f"| {r['drift_fit_rad_s_day']:.4e} ± {r['drift_fit_err']:.1e} | {r['drift_first_order_this_axis']:.4e} "
                f"| {r['drift_first_order_along_omega']:.4e} | {ratio} |")
        p = PAPER_FIG3A
        lines += [
            "",
            f"The paper: the bias limits the accuracy after about {p['tau_bias_limit_s']:.0e} s whatever w; at "
            f"w = 5 rad/s, l = 1 m the drift is about {p['drift_w5_per_day']:.1e} rad/s/day; ten times w gives "
            "ten times less drift.",
            "",
            "Why the numbers differ, where they do:",
            "",
            "- *Which worst case.* The paper's pattern fixes the signs but not the axis u, and u matters: "
            "to first order the drift of omega_hat is sqrt(3) beta_dot/(l w) for u perpendicular to omega "
            "and half that for u along omega (tests/test_simulate.py::test_worst_bias_axis_is_the_worst). "
            "At w = 5 rad/s that is 2.04e-7 against 1.02e-7 rad/s/day; the paper's 1.2e-7 lies between, "
            "closer to the lower end. This table uses the u that makes the drift largest, unless another "
            "axis was asked for (`errbudget paper fig3a --axis along`).",
            "- *Extraction.* The drift from the Allan ramp region uses the few longest taus (edf ~ 4-40), "
            "hence its larger error bar; the straight-line fit of the error uses every sample. The paper "
            "does not say how it read its drift off the curve.",
            "- *tau of the minimum.* White noise falls as tau^-1/2 (sigma^2 = N^2/tau) and the drift grows as "
            "tau (sigma^2 = R^2 tau^2/2); both scale as 1/w, so the minimum, at tau = (N/R)^(2/3), does not "
            "depend on w, as the paper says. With the worst axis it is at about 2.3e4 s, with the axis along "
            "omega (half the drift) at 2^(2/3) times that, 3.6e4 s; the paper's ~3e4 s lies between. On an "
            "octave grid the measured minimum can only fall on a power of two times dt, and the curve is "
            "flat there.",
            "",
            "Atomic gyroscopes (paper, introduction): bias drifts of "
            + ", ".join(f"{d:g}" for d in ATOMIC_GYRO_DRIFTS_PER_DAY)
            + f" rad/s/day; hypothesised limit ~{ATOMIC_GYRO_LIMIT_PER_DAY:g} rad/s/day, surpassed by "
            "Dutta et al. 2016 (1 nrad/s after 1e4 s) and Savoie et al. 2018 (3e-10 rad/s).",
            "",
        ]
        return "\n".join(lines)

    def plot(self, path):
        """Log-log figure of the total Allan deviations with the atomic-gyro reference drifts."""
        plt = _plt()
        fig, ax = plt.subplots(figsize=(7, 5))
        tau = self.runs[0].adev.tau
        for w, r in zip(self.ws, self.runs):
            lo, hi = r.adev.interval()
            tot = r.adev.total
            ax.errorbar(tau, tot, yerr=[tot - lo, hi - tot], marker="o", ms=3, capsize=2, label=f"w = {w:g} rad/s")
        tt = np.logspace(np.log10(tau[0]), np.log10(tau[-1]), 50)
        for d in ATOMIC_GYRO_DRIFTS_PER_DAY:
            ax.plot(tt, d / DAY * tt / np.sqrt(2), color="0.7", lw=0.8, ls="--")
            ax.text(tt[-12], d / DAY * tt[-12] / np.sqrt(2) * 1.3, f"{d:g}", color="0.45", fontsize=7, ha="right")
        ax.plot(tt, ATOMIC_GYRO_LIMIT_PER_DAY / DAY * tt / np.sqrt(2), color="k", lw=1.2, ls=":",
                label=f"atomic-gyro limit {ATOMIC_GYRO_LIMIT_PER_DAY:g} rad/s/day")
        ax.set_xscale("log")
        ax.set_yscale("log")
        lo_y = min(r.adev.total.min() for r in self.runs) / 10
        ax.set_ylim(lo_y, max(r.adev.total.max() for r in self.runs) * 3)
        ax.set_xlabel("tau (s)")
        ax.set_ylabel("total Allan deviation of omega_hat (rad/s)")
        ax.set_title(f"Fig. 3a: paper layout, l = 1 m, drift axis {self.settings['axis_name']}; dashed: drifts of "
                     "atomic gyros (rad/s/day)", fontsize=8)
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(True, which="major", alpha=0.3)
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.11, top=0.93)  # tight_layout costs ~0.5 s on log axes
        fig.savefig(path, dpi=120)
        plt.close(fig)


def _axis(axis, omega, array):
    """'worst' (None), 'along' omega, or a vector -> (axis or None, text)."""
    if axis is None or (isinstance(axis, str) and axis == "worst"):
        u = worst_bias_axis(array, omega)[0]
        return None, f"the worst axis {np.array2string(u, precision=4)} (perpendicular to omega)"
    if isinstance(axis, str) and axis == "along":
        return np.asarray(omega, float), "(1,1,1)/sqrt(3), along omega"
    if isinstance(axis, str):
        raise ValueError(f"axis: expected 'worst', 'along' or a vector, got {axis!r}")
    a = np.asarray(axis, float)
    return a, np.array2string(a / np.linalg.norm(a), precision=4)


def fig3a(duration=2e6, dt=0.25, ws=(0.05, 0.5, 5.0), l=1.0, seed=0, axis=None, taus="octave", progress=False):
    """Run the paper's Fig. 3a.

    Parameters
    ----------
    duration : float
        T, s (paper: 2e6 s).
    dt : float
        s (paper: 0.25 s).
    ws : sequence of float
        |omega|, rad/s (paper: 0.05, 0.5, 5).
    l : float
        Separation of the paper's layout, m.
    seed : int
        The same seed for every w (paired runs).
    axis : None, 'worst', 'along' or array_like (3,)
        Axis u of the worst-case drift pattern: the worst one (default), along omega,
        or given.
    taus : 'octave', 'decade' or array_like
    progress : bool

    Returns
    -------
    Fig3aResult
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    arr = Array.paper(l)
    runs, gains, text = [], [], None
    n = int(round(duration / dt))
    buf = np.empty((3, n + 1)) if 3 * (n + 1) * 8 <= 512e6 else None  # one phase store for all runs
    for w in ws:
        m = ConstantRotation.paper(as_positive(w, "ws", "rad/s"))
        ax, text = _axis(axis, m.omega, arr)
        runs.append(stability_run(arr, m, _paper_errors(axis=ax), duration, dt, taus=taus, progress=progress,
                                  phase_buffer=buf, prior="self", seed=seed))
        g = worst_bias_axis(arr, m.omega)[1]
        if ax is not None:  # the first-order gain of the axis actually used
            u = ax / np.linalg.norm(ax)
            g = np.array([_gain(arr, m.omega, u), g[-1]])
        gains.append(g)
    name = axis if isinstance(axis, str) else ("worst" if axis is None else "given")
    settings = {"duration": duration, "dt": dt, "l": l, "seed": seed, "axis_text": text, "axis_name": name}
    return Fig3aResult(tuple(float(w) for w in ws), runs, gains, settings)


def _drift(array, motion, bias):
    """Drift of ||omega_hat - omega|| (rad/s per s) of a noiseless run with this bias only.

    Two samples 1e5 s apart: the drift (~1e-7 rad/s) stands far above the rounding of
    omega_hat, and second-order terms (~beta / (w^2 l)) are ~1e-8 relative.
    """
    r = simulate(array, motion, SensorErrors(bias=bias), duration=2e5, dt=1e5)
    return float(np.linalg.norm(r.error[-1]) / r.t[-1])


def _gain(array, omega, u):
    """First-order drift of |omega_hat| per unit bias drift for the pattern axis u."""
    return _drift(array, ConstantRotation(omega), BiasDrift(1e-12, axis=u)) / 1e-12


# ------------------------------------------------------------------- Fig. 3b
@dataclass
class Fig3bResult:
    """Fig. 3b: error of omega_x against time, no white noise.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Times of the kept samples, s (every ``stride``-th sample).
    constant, random : ndarray, shape (k,)
        omega_x error at those times for the constant and the random motion, rad/s.
    random_envelope : ndarray, shape (k,)
        Largest |omega_x error| of the random motion within each stride, rad/s.
    settings : dict
    """

    t: np.ndarray
    constant: np.ndarray
    random: np.ndarray
    random_envelope: np.ndarray
    settings: dict = field(default_factory=dict)

    def write(self, out_dir):
        """Write ``fig3b.csv``, ``fig3b.png`` and ``fig3b.md``; returns their paths."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        np.savetxt(out / "fig3b.csv", np.column_stack([self.t, self.constant, self.random, self.random_envelope]),
                   delimiter=",", header="t_s,err_x_constant_rad_s,err_x_random_rad_s,envelope_random_rad_s",
                   comments="")
        plt = _plt()
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(self.t, self.random, lw=0.4, color="tab:orange", label="random motion (paper, Fig. 2)")
        ax.plot(self.t, self.constant, lw=1.5, color="tab:blue", label="constant omega = (1,1,1)/sqrt(3)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("omega_x error (rad/s)")
        ax.set_title(f"Fig. 3b: bias drift only, l = {self.settings['l']:g} m, |omega| = 1 rad/s", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "fig3b.png", dpi=120)
        plt.close(fig)
        st = self.settings
        slope = np.polyfit(self.t, self.constant, 1)[0]
        text = [
            "# Fig. 3b: error of omega_x without white noise",
            "",
            f"Paper layout, l = {st['l']:g} m, |omega| = 1 rad/s, T = {st['duration']:g} s, dt = {st['dt']:g} s, "
            f"bias drift {PAPER_DRIFT_PER_DAY:g} m/s^2/day, the paper's pattern with the axis that makes the "
            "omega_x drift largest at omega = (1,1,1)/sqrt(3), no white noise; every "
            f"{st['stride']}th sample kept.",
            "",
            f"- Constant rotation: the error is a ramp, {slope * DAY:.4e} rad/s/day in omega_x; "
            "the drift behaves as for a classical sensor.",
            f"- Random motion: the paper's published trajectory (its Fig. 2), its 20,001 rows spread over the "
            f"run's T (the paper does not state their interval). The drift is projected on a direction that "
            "keeps changing: the error swings about zero with an amplitude that grows with time (largest "
            f"|omega_x error| over the run {np.abs(self.random_envelope).max():.3e} rad/s against "
            f"{np.abs(self.constant).max():.3e} at the end of the constant rotation), 'white noise that becomes "
            "progressively more severe', as the paper describes.",
            "",
        ]
        (out / "fig3b.md").write_text("\n".join(text))
        return [out / n for n in ("fig3b.csv", "fig3b.png", "fig3b.md")]


def fig3b(duration=2e6, dt=0.25, l=1.0, n_points=4000, seed=0, progress=False):
    """Run the paper's Fig. 3b (streamed: only every k-th sample and an envelope are kept).

    Parameters
    ----------
    duration, dt : float
        s.
    l : float
        m.
    n_points : int
        Samples kept per curve.
    seed : int
    progress : bool

    Returns
    -------
    Fig3bResult
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    n = int(round(duration / dt))
    stride = max(1, n // as_int(n_points, "n_points", minimum=2))
    arr = Array.paper(l)
    # the pattern's axis that makes the omega_x drift largest (u along row x of J): the
    # overall worst axis can leave omega_x without any drift
    u = drift_gain_matrix(arr, ConstantRotation.paper(1.0).omega)[0]
    errors = _paper_errors(noise=False, axis=u)
    curves = {}
    for name, motion in (("constant", ConstantRotation.paper(1.0)),
                         ("random", paper_trajectory(1.0, duration=max(duration, (n - 1) * dt)))):
        kept, env = [], []
        it = iter_simulate(arr, motion, errors, duration, dt, prior="self", seed=seed, chunk=stride * 8)
        if progress:
            from tqdm import tqdm

            it = tqdm(it, total=-(-n // (stride * 8)), desc=f"fig3b {name}")
        for ch in it:
            e = ch.omega_hat[:, 0] - ch.omega[:, 0]
            kept.append(e[::stride])
            env.append(np.abs(e[: len(e) // stride * stride].reshape(-1, stride)).max(axis=1) if len(e) >= stride
                       else np.abs(e[:1]))
        curves[name] = np.concatenate(kept)
        curves[name + "_env"] = np.concatenate(env)
    k = min(len(curves["constant"]), len(curves["random"]), len(curves["random_env"]))
    t = np.arange(k) * stride * dt
    settings = {"duration": duration, "dt": dt, "l": l, "stride": stride, "seed": seed}
    return Fig3bResult(t, curves["constant"][:k], curves["random"][:k], curves["random_env"][:k], settings)


# ------------------------------------------------------- random directions
@dataclass
class DirectionsResult:
    """Drift of omega_hat for drift-direction sets (paper: random ones improve by ~sqrt(2)).

    Attributes
    ----------
    w : float
        |omega|, rad/s (constant, along (1,1,1)/sqrt(3)).
    worst : float
        Drift with the paper's pattern on the worst axis, rad/s/day.
    along : float
        The pattern with its axis along omega, rad/s/day.
    pattern_random_axis : ndarray, shape (n,)
        The pattern with a random axis, rad/s/day.
    random_sets : ndarray, shape (n,)
        Independent random directions on every sensor, rad/s/day.
    """

    w: float
    worst: float
    along: float
    pattern_random_axis: np.ndarray
    random_sets: np.ndarray

    def factors(self):
        """The improvement factors, as a dict (see :meth:`markdown` for their meaning)."""
        rs, pr = self.random_sets, self.pattern_random_axis
        ratio = self.worst / rs
        return {
            "worst_over_mean_random": self.worst / rs.mean(),
            "worst_over_random_median": float(np.median(ratio)),
            "worst_over_random_p5": float(np.percentile(ratio, 5)),
            "worst_over_random_p95": float(np.percentile(ratio, 95)),
            "pattern_mean_over_random_mean": pr.mean() / rs.mean(),
            "pattern_rms_over_random_rms": float(np.sqrt(np.mean(pr**2) / np.mean(rs**2))),
            "random_mean": rs.mean(),
            "random_std": rs.std(ddof=1),
            "n": len(rs),
        }

    def markdown(self):
        """The measurement as a Markdown section."""
        f = self.factors()
        return "\n".join([
            "# Random drift directions against the worst case",
            "",
            f"Paper layout, l = 1 m, omega = {self.w:g} (1,1,1)/sqrt(3) rad/s, drift {PAPER_DRIFT_PER_DAY:g} "
            f"m/s^2/day on every sensor; {f['n']} direction sets; each drift measured by a noiseless run "
            "(the error's growth over 1e5 s; linear in the bias).",
            "",
            "| case | drift of omega_hat (rad/s/day) |",
            "|---|---|",
            f"| paper's pattern, worst axis (perpendicular to omega) | {self.worst:.4e} |",
            f"| paper's pattern, axis along omega | {self.along:.4e} |",
            f"| paper's pattern, random axis: mean (std) | {self.pattern_random_axis.mean():.4e} "
            f"({self.pattern_random_axis.std(ddof=1):.2e}) |",
            f"| independent random directions: mean (std) | {f['random_mean']:.4e} ({f['random_std']:.2e}) |",
            "",
            f"- worst / mean of random sets: **{f['worst_over_mean_random']:.3f}**; per set, worst/random has "
            f"median {f['worst_over_random_median']:.3f}, 5-95 % range {f['worst_over_random_p5']:.3f} - "
            f"{f['worst_over_random_p95']:.3f}.",
            f"- pattern with a random axis against random sets: ratio of means "
            f"{f['pattern_mean_over_random_mean']:.3f}, ratio of rms **{f['pattern_rms_over_random_rms']:.3f}** "
            f"(sqrt(2) = {np.sqrt(2):.3f}).",
            "",
            "The paper's sqrt(2) is the rms ratio: in its pattern every difference u_k - u_0 = -2u has "
            "squared length 4, against 2 on average for independent unit vectors. Against the true worst "
            "axis the improvement is larger, about "
            f"{f['worst_over_mean_random']:.2f} on average, because the pattern's drift itself varies by a "
            "factor 2 with its axis.",
            "",
        ])

    def write(self, out_dir):
        """Write ``directions.csv`` (every set's drift) and ``directions.md``; returns their paths."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        np.savetxt(out / "directions.csv", np.column_stack([self.pattern_random_axis, self.random_sets]),
                   delimiter=",", header="pattern_random_axis_rad_s_day,random_sets_rad_s_day", comments="")
        (out / "directions.md").write_text(self.markdown())
        return [out / "directions.csv", out / "directions.md"]


def random_directions(n_sets=1000, w=5.0, l=1.0, seed=0, progress=False):
    """Measure the drift of omega_hat over random drift-direction sets.

    Parameters
    ----------
    n_sets : int
        Direction sets of each random kind.
    w : float
        |omega|, rad/s.
    l : float
        m.
    seed : int
    progress : bool

    Returns
    -------
    DirectionsResult
    """
    n_sets = as_int(n_sets, "n_sets", minimum=2)
    arr = Array.paper(l)
    m = ConstantRotation.paper(as_positive(w, "w", "rad/s"))
    rate = PAPER_DRIFT_PER_DAY / DAY

    def drift(bias):
        return _drift(arr, m, bias) * DAY

    rng = np.random.default_rng(seed)
    it = range(n_sets)
    if progress:
        from tqdm import tqdm

        it = tqdm(it, desc="directions")
    pattern, sets = np.empty(n_sets), np.empty(n_sets)
    S = arr.n_sensors
    for i in it:
        pattern[i] = drift(BiasDrift(rate, axis=rng.normal(size=3)))
        sets[i] = drift(BiasDrift(rate, direction=rng.normal(size=(S, 3))))
    return DirectionsResult(float(w), drift(BiasDrift(rate)), drift(BiasDrift(rate, axis=m.omega)), pattern, sets)
