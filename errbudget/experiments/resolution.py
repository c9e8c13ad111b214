"""The paper's resolution analysis (its Fig. 4), by Monte Carlo and linearised.

Panels, each the mean of ``||omega_hat - omega||`` over a run, averaged over runs:

``a``
    against the separation l, for several ``|omega|`` (white noise only);
``b``
    against the position error delta_r at l = 1 m;
``c``
    against the misalignment theta at l = 1 m; ``c_gravity`` the same with gravity
    (9.81 m/s^2, world frame, turning with the body), which the paper leaves out.

Monte Carlo, exactly as the paper: its random motion (the published trajectory at
fixed ``|omega|``), 25 runs, T = 2e3 s, dt = 0.25 s, self-contained prior; run r uses
seed r, so the noise and the directions of the static errors differ between runs.

Linearised: the same trajectory, the Jacobians of :mod:`errbudget.analysis.compiled` at
every ``stride``-th sample, the same static errors as the simulator's run r
(:func:`errbudget.analysis.simulation.static_errors`), white noise as a covariance; the
mean norm of each sample's Gaussian by :func:`errbudget.analysis.linear_budget.mean_norm` (one
:class:`~errbudget.analysis.linear_budget.MeanNorm` per run, its draws reused for every value),
then averaged like the Monte Carlo. The body-frame gravity along the trajectory is the
simulator's (its attitude propagation).

:func:`fig4_study` runs everything the Fig. 4 report shows (the panels, the thresholds,
the linearisation curve, the closed forms of :mod:`errbudget.analysis.symbolic`) and
returns it as one record; :mod:`errbudget.report.resolution` renders it.
"""
from __future__ import annotations

import warnings

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from .._validate import LinearisationWarning, as_int, as_positive
from ..analysis.compiled import compiled_for
from ..analysis.ensemble import ensemble
from ..analysis.linear_budget import MeanNorm, budget, cov_factor
from ..analysis.simulation import simulate, static_errors
from ..model.geometry import Array
from ..model.motion import paper_trajectory
from ..model.paper import PAPER_FIG4, PAPER_RESOLUTION, PAPER_SIGMA
from ..model.sources import SensorErrors
from .paper import call_text
from .plan import Call, Plan

__all__ = [
    "Fig4Result",
    "Fig4Study",
    "GRAVITY",
    "LINEARISATION_TOLERANCE",
    "L_PANELS",
    "PANELS",
    "THRESHOLD_LEVELS",
    "closed_forms",
    "fig4",
    "fig4_plan",
    "fig4_study",
    "fig4_study_plan",
    "linearisation_curve",
    "thresholds",
    "thresholds_plan",
]

#: panel -> (swept quantity, its unit, its description)
PANELS = {
    "a": ("l", "m", "separation l"),
    "b": ("position_error", "m", "position error delta_r"),
    "c": ("misalignment", "rad", "misalignment theta"),
    "c_gravity": ("misalignment", "rad", "misalignment theta, with gravity"),
}
#: gravity of panel c_gravity, m/s^2, world frame
GRAVITY = np.array([0.0, 0.0, -9.81])
#: separation of panels b and c (and of the thresholds, the linearisation curve), m
L_PANELS = 1.0
#: the thresholds: the mean error exceeds its noise-only value by these factors (+10 %, x 2)
THRESHOLD_LEVELS = (1.1, 2.0)
#: linearisation holds where MC std / linearised std is within this of 1
LINEARISATION_TOLERANCE = 0.05
_LIN_DIR = np.array([1.0, 2.0, 3.0])  # omega direction of the linearisation curve


def _errors(panel, value):
    kw = {"noise": PAPER_SIGMA}
    if panel in ("b",):
        kw["position_error"] = value
    if panel in ("c", "c_gravity"):
        kw["misalignment"] = value
    if panel == "c_gravity":
        kw["gravity"] = GRAVITY
    return SensorErrors(**kw)


def _mc(panel, value, mag, runs, duration, dt):
    """One Monte-Carlo point of a panel: (mean error, its standard error over the runs), rad/s."""
    l = value if panel == "a" else L_PANELS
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
        self.noise_cov = PAPER_SIGMA**2 * np.einsum("nie,nje->nij", Jn, Jn)
        self.duration, self.dt = duration, dt
        self._L = cov_factor(self.noise_cov)
        self._samplers = {}  # (n, seed) -> MeanNorm: the draws of run r, made once for every value

    def _mean_norm(self, mean, n, seed=None):
        key = (n, seed)
        if key not in self._samplers:
            kw = {} if seed is None else {"seed": seed}
            self._samplers[key] = MeanNorm(self._L, n, batch=self._L.shape[:-2], factored=True, **kw)
        return self._samplers[key](mean)

    def mean_error(self, panel, value, runs):
        if panel == "a" or value == 0:
            return float(self._mean_norm(np.zeros(3), 512).mean())
        vals = []
        for r in range(runs):
            real = static_errors(self.arr, self.motion, _errors(panel, value), seed=r)
            if panel == "b":
                m = np.einsum("nij,j->ni", self.J["position"], real.position_offsets.reshape(-1))
            else:
                rv = Rotation.from_matrix(real.rotations).as_rotvec().reshape(-1)
                m = np.einsum("nij,j->ni", self.J["misalignment"], rv)
            vals.append(self._mean_norm(m, 256, r).mean())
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
        ``runs``, ``duration``, ``dt`` (s), ``stride``, ``l`` (m, panels b and c),
        ``call``.
    """

    panel: str
    values: np.ndarray
    magnitudes: tuple
    mc: np.ndarray
    mc_err: np.ndarray
    linear: np.ndarray
    settings: dict = field(default_factory=dict)

    def deviation(self):
        """Largest ``|linear/MC - 1|`` and largest relative MC standard error of the panel.

        Returns
        -------
        (float, float)
        """
        return float(np.max(np.abs(self.linear / self.mc - 1))), float(np.max(self.mc_err / self.mc))


def fig4(panel, values=None, magnitudes=(0.5, 1.0, 2.0), runs=25, duration=2e3, dt=0.25, stride=8,
         progress=False):
    """One panel of the paper's Fig. 4, by Monte Carlo and linearised.

    ``fig4_plan(...).run()`` (:func:`fig4_plan`: the same numbers, its calls run anywhere).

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
    return fig4_plan(panel, values, magnitudes, runs, duration, dt, stride).run(progress)


def _linear_curve(panel, values, mag, runs, duration, dt, stride):
    """The linearised mean errors of a panel's values that share one (l, |omega|), rad/s (one call: the
    Jacobians along the trajectory and the draws of every run are made once)."""
    l = values[0] if panel == "a" else L_PANELS
    L = _Linear(l, mag, duration, dt, stride, panel == "c_gravity")
    return [L.mean_error(panel, v, runs) for v in values]


def fig4_plan(panel, values=None, magnitudes=(0.5, 1.0, 2.0), runs=25, duration=2e3, dt=0.25, stride=8):
    """:func:`fig4` as a :class:`~errbudget.experiments.plan.Plan`.

    Its calls: one Monte-Carlo point per (|omega|, value); one linearised curve per
    (|omega|, l) (panel a: per value; b, c: the whole grid).

    Parameters
    ----------
    panel, values, magnitudes, runs, duration, dt, stride
        As :func:`fig4`.

    Returns
    -------
    Plan
        Assembling a :class:`Fig4Result`.
    """
    if panel not in PANELS:
        raise InputError("panel", f"expected one of {sorted(PANELS)}, got {panel!r}")
    if values is None:
        values = np.geomspace(0.1, 2.0, 6) if panel == "a" else np.geomspace(1e-7, 1e-2, 11)
    values = np.asarray(values, float)
    runs = as_int(runs, "runs", minimum=2)
    duration, dt = as_positive(duration, "duration", "s"), as_positive(dt, "dt", "s")
    stride = as_int(stride, "stride", minimum=1)
    mags = tuple(float(m) for m in magnitudes)
    same = dict(runs=runs, duration=duration, dt=dt)
    calls = [Call(_mc, dict(panel=panel, value=float(v), mag=m, **same)) for m in mags for v in values]
    groups = [[j] for j in range(len(values))] if panel == "a" else [list(range(len(values)))]
    lin_calls = [(i, g) for i in range(len(mags)) for g in groups]
    calls += [Call(_linear_curve, dict(panel=panel, values=tuple(float(values[j]) for j in g), mag=mags[i],
                                       stride=stride, **same)) for i, g in lin_calls]
    settings = {"runs": runs, "duration": duration, "dt": dt, "stride": stride, "l": L_PANELS,
                "call": call_text("errbudget.experiments.resolution.fig4", panel=panel, values=values, magnitudes=mags,
                                  runs=runs, duration=duration, dt=dt, stride=stride)}

    def assemble(results):
        k = len(mags) * len(values)
        mc = np.array([r[0] for r in results[:k]]).reshape(len(mags), len(values))
        mc_err = np.array([r[1] for r in results[:k]]).reshape(len(mags), len(values))
        lin = np.empty_like(mc)
        for (i, g), curve in zip(lin_calls, results[k:]):
            lin[i, g] = curve
        return Fig4Result(panel, values, mags, mc, mc_err, lin, dict(settings))

    return Plan(f"fig4{panel}", calls, assemble)


def thresholds(panel, mag=1.0, runs=25, duration=2e3, dt=0.25, stride=8, values=None):
    """Where the error leaves its noise-only level (:data:`THRESHOLD_LEVELS`), by both methods.

    ``thresholds_plan(...).run()`` (:func:`thresholds_plan`).

    At l = :data:`L_PANELS`.

    Parameters
    ----------
    panel : {'b', 'c', 'c_gravity'}
    mag : float
        ``|omega|``, rad/s.
    runs : int
        Monte-Carlo runs per point.
    duration, dt : float
        s.
    stride : int
        The linearised route uses every stride-th sample.
    values : array_like, optional
        Grid of delta_r (m) or theta (rad) for the Monte Carlo (default 4 points a
        decade from 1e-7 to 1e-2 for b and c, 1e-9 to 1e-4 with gravity); the
        linearised curve uses a grid four times finer.

    Returns
    -------
    dict
        ``{'linear': (x_10, x_2), 'mc': (x_10, x_2), 'noise_only': (lin, mc)}``: the
        crossings of each level of :data:`THRESHOLD_LEVELS` in m or rad, interpolated
        on log-log axes (None if not reached), and the noise-only mean errors, rad/s.
    """
    return thresholds_plan(panel, mag, runs, duration, dt, stride, values).run()


def _threshold_linear(panel, mag, runs, duration, dt, stride, values):
    """The linearised noise-only mean error and the mean errors at ``values`` (rad/s), at l = L_PANELS."""
    L = _Linear(L_PANELS, mag, duration, dt, stride, panel == "c_gravity")
    return L.mean_error(panel, 0.0, runs), np.array([L.mean_error(panel, v, runs) for v in values])


def _crossing(x, y, base, level):
    """First x where y/base reaches level, interpolated on log-log axes (None if never)."""
    r = y / base
    k = np.flatnonzero(r >= level)
    if k.size == 0:
        return None
    k = int(k[0])
    if k == 0:
        return float(x[0])
    f = (np.log(level) - np.log(r[k - 1])) / (np.log(r[k]) - np.log(r[k - 1]))
    return float(np.exp(np.log(x[k - 1]) + f * (np.log(x[k]) - np.log(x[k - 1]))))


def thresholds_plan(panel, mag=1.0, runs=25, duration=2e3, dt=0.25, stride=8, values=None):
    """:func:`thresholds` as a :class:`~errbudget.experiments.plan.Plan`.

    Its calls: the linearised curve (one call), and one Monte-Carlo point per value and
    for the noise-only level.

    Parameters
    ----------
    panel, mag, runs, duration, dt, stride, values
        As :func:`thresholds`.

    Returns
    -------
    Plan
        Assembling the dict of :func:`thresholds`.
    """
    if panel not in ("b", "c", "c_gravity"):
        raise InputError("panel", f"expected 'b', 'c' or 'c_gravity', got {panel!r}")
    if values is None:
        values = np.geomspace(1e-9, 1e-4, 21) if panel == "c_gravity" else np.geomspace(1e-7, 1e-2, 21)
    values = np.asarray(values, float)
    fine = np.geomspace(values[0], values[-1], 4 * len(values) - 3)
    same = dict(mag=float(mag), runs=runs, duration=duration, dt=dt)
    calls = [Call(_threshold_linear, dict(panel=panel, stride=stride, values=fine, **same))]
    calls += [Call(_mc, dict(panel=panel, value=float(v), **same)) for v in (0.0, *values)]

    def assemble(results):
        (lin0, lin), mc0 = results[0], results[1][0]
        mc = np.array([r[0] for r in results[2:]])
        return {
            "linear": tuple(_crossing(fine, lin, lin0, q) for q in THRESHOLD_LEVELS),
            "mc": tuple(_crossing(values, mc, mc0, q) for q in THRESHOLD_LEVELS),
            "noise_only": (lin0, mc0),
        }

    return Plan(f"thresholds {panel}", calls, assemble)


def linearisation_curve(magnitudes=None, n=4000, seed=0):
    """Where linearisation breaks down as |omega| falls: Monte-Carlo std over linearised std.

    Paper layout, l = :data:`L_PANELS`, paper white noise, omega along (1, 2, 3)/sqrt(14),
    for each ``|omega|``: the std of each component of omega_hat from
    :func:`errbudget.analysis.ensemble.ensemble` (n members) against ``sqrt(diag(cov))``
    of :func:`errbudget.analysis.linear_budget.budget`.

    Parameters
    ----------
    magnitudes : array_like, optional
        ``|omega|``, rad/s (default 13 points from 1e-3 to 3).
    n : int
        Ensemble members per magnitude.
    seed : int
        Member k of the grid uses seed ``seed + k``.

    Returns
    -------
    magnitudes : ndarray, shape (k,)
        rad/s.
    ratio : ndarray, shape (k, 3)
        MC std / linearised std per component (1 where linearisation holds).
    """
    mags = np.geomspace(1e-3, 3.0, 13) if magnitudes is None else np.asarray(magnitudes, float)
    u = _LIN_DIR / np.linalg.norm(_LIN_DIR)
    err = SensorErrors(noise=PAPER_SIGMA)
    ratio = np.empty((len(mags), 3))
    for k, m in enumerate(mags):
        with warnings.catch_warnings():  # the curve measures where the linearisation fails: below, it warns
            warnings.simplefilter("ignore", LinearisationWarning)
            b = budget(Array.paper(L_PANELS), m * u, err)
        e = ensemble(Array.paper(L_PANELS), m * u, err, n, seed=seed + k)
        ratio[k] = e.error.std(axis=0, ddof=1) / np.sqrt(np.diag(b.random_covariance))
    return mags, ratio


def closed_forms(w=1.0, l=L_PANELS, g=None):
    """First-order closed forms of the error terms on the paper's layout, omega along (1,1,1).

    From :mod:`errbudget.analysis.symbolic`: the rms of the white-noise term,
    ``sqrt(trace(paper_noise_covariance))`` with the paper's noise ``res/sqrt(3)`` per
    component, per ``res/(l |omega|)``; the rms of the position-error term
    (:func:`~errbudget.analysis.symbolic.paper_position_rms`) per ``|omega| delta_r / l``;
    the rms of the misalignment term (:func:`~errbudget.analysis.symbolic.paper_misalignment_rms`)
    per ``|omega| theta`` without gravity, and its leading coefficient per
    ``g theta / (l |omega|)`` with gravity (g >> l |omega|^2).

    Parameters
    ----------
    w : float
        ``|omega|`` at which the gravity factor is evaluated, rad/s.
    l : float
        Separation, m.
    g : float, optional
        Gravity, m/s^2 (default ``|GRAVITY|``).

    Returns
    -------
    dict
        ``noise``, ``position``, ``misalignment``, ``misalignment_gravity``: each a dict
        with ``expr`` (SymPy's text of the coefficient), ``value`` (float) and ``per``
        (what it multiplies); ``misalignment_full`` (text of the whole rms with
        gravity, in theta, w, l, g); ``gravity_factor``: rms of the misalignment term
        with gravity over that without, at (w, l, g), dimensionless.
    """
    import sympy as sp

    from ..analysis import symbolic

    g = float(np.linalg.norm(GRAVITY)) if g is None else as_positive(g, "g", "m/s^2")
    cov, (sigma, ws, ls) = symbolic.paper_noise_covariance()
    res = sp.Symbol("res", positive=True)
    k_noise = sp.simplify(sp.sqrt(cov.trace()).subs(sigma, res / sp.sqrt(3)) * ls * ws / res)
    e_pos, (dr, wp, lp) = symbolic.paper_position_rms()
    k_pos = sp.simplify(e_pos * lp / (wp * dr))
    e_mis, (th, wm, lm, gm) = symbolic.paper_misalignment_rms()
    k_mis = sp.simplify(e_mis.subs(gm, 0) / (wm * th))
    k_grav = sp.simplify(sp.limit(e_mis * lm * wm / (gm * th), gm, sp.oo))
    factor = float((e_mis / e_mis.subs(gm, 0)).subs({wm: float(w), lm: float(l), gm: g, th: 1}))

    def item(k, per):
        return {"expr": sp.sstr(k), "value": float(k), "per": per}

    return {
        "noise": item(k_noise, "res/(l |omega|)"),
        "position": item(k_pos, "|omega| delta_r / l"),
        "misalignment": item(k_mis, "|omega| theta"),
        "misalignment_gravity": item(k_grav, "g theta / (l |omega|)"),
        "misalignment_full": sp.sstr(e_mis),
        "gravity_factor": factor,
        "w": float(w), "l": float(l), "g": g,
    }


@dataclass
class Fig4Study:
    """Everything the Fig. 4 report shows, as data (:func:`fig4_study`).

    Attributes
    ----------
    panels : dict of str to Fig4Result
        Panels a, b, c and c_gravity.
    thresholds : dict of str to dict
        Panels b, c, c_gravity: :func:`thresholds`.
    linearisation : (ndarray, ndarray)
        :func:`linearisation_curve`: ``|omega|`` (k,) in rad/s and the std ratio (k, 3).
    linear_down_to : float or None
        Smallest ``|omega|`` of the curve (rad/s) where every component's ratio is within
        :data:`LINEARISATION_TOLERANCE` of 1 (None if none is).
    gravity_factor : dict
        ``{'linear': (f_10, f_2), 'mc': (f_10, f_2)}``: theta threshold without gravity
        over that with gravity, per level (None where either is not reached).
    closed_forms : dict
        :func:`closed_forms` at the thresholds' ``|omega|``.
    settings : dict
        ``quick``, ``runs``, ``duration``, ``dt`` (s), ``stride``, ``magnitudes``
        (rad/s), ``threshold_mag`` (rad/s), ``l`` (m), ``sigma`` (m/s^2),
        ``resolution`` (m/s^2), ``gravity`` (m/s^2), ``levels``, ``tolerance``,
        ``n_linearisation``, ``linearisation_direction`` (3,), ``call``.
    """

    panels: dict
    thresholds: dict
    linearisation: tuple
    linear_down_to: float | None
    gravity_factor: dict
    closed_forms: dict
    settings: dict = field(default_factory=dict)


def fig4_study(quick=False, progress=False, runs=None, duration=None, dt=0.25, stride=8, magnitudes=None,
               grids=None, threshold_mag=1.0, threshold_grids=None, linearisation_magnitudes=None,
               n_linearisation=None):
    """Every Fig. 4 panel, the thresholds, the linearisation curve and the closed forms.

    ``fig4_study_plan(...).run(progress)`` (:func:`fig4_study_plan`).

    Parameters
    ----------
    quick : bool
        Reduced scale (5 runs of 500 s, coarser grids, the thresholds on the panels'
        grids, 1000 ensemble members): a check, not the paper.
    progress : bool
        Progress bars on stderr.
    runs : int, optional
        Monte-Carlo runs per point (default 25, quick 5).
    duration : float, optional
        T of each run, s (default 2e3, quick 500).
    dt : float
        s.
    stride : int
        The linearised route uses every stride-th sample.
    magnitudes : sequence of float, optional
        ``|omega|`` of the panels' curves, rad/s (default 0.5, 1, 2; quick 1).
    grids : dict, optional
        Panel -> values (l in m, delta_r in m, theta in rad); missing panels get the
        default grid.
    threshold_mag : float
        ``|omega|`` of the thresholds, rad/s.
    threshold_grids : dict, optional
        Panel -> Monte-Carlo grid of :func:`thresholds` (default: its own grid; quick:
        the panel's grid).
    linearisation_magnitudes : array_like, optional
        ``|omega|`` of :func:`linearisation_curve`, rad/s.
    n_linearisation : int, optional
        Its ensemble members (default 4000, quick 1000).

    Returns
    -------
    Fig4Study
    """
    return fig4_study_plan(quick, runs, duration, dt, stride, magnitudes, grids, threshold_mag, threshold_grids,
                           linearisation_magnitudes, n_linearisation).run(progress)


def fig4_study_plan(quick=False, runs=None, duration=None, dt=0.25, stride=8, magnitudes=None, grids=None,
                    threshold_mag=1.0, threshold_grids=None, linearisation_magnitudes=None, n_linearisation=None):
    """:func:`fig4_study` as a :class:`~errbudget.experiments.plan.Plan`.

    The calls of the panels (:func:`fig4_plan`) and the thresholds
    (:func:`thresholds_plan`), the linearisation curve and the closed forms.

    Parameters
    ----------
    quick, runs, duration, dt, stride, magnitudes, grids, threshold_mag, threshold_grids,
    linearisation_magnitudes, n_linearisation
        As :func:`fig4_study`.

    Returns
    -------
    Plan
        Assembling a :class:`Fig4Study`.
    """
    given = {k: v for k, v in (("runs", runs), ("duration", duration), ("magnitudes", magnitudes),
                               ("linearisation_magnitudes", linearisation_magnitudes),
                               ("n_linearisation", n_linearisation)) if v is not None}
    runs = (5 if quick else 25) if runs is None else as_int(runs, "runs", minimum=2)
    duration = (500.0 if quick else 2e3) if duration is None else as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    mags = ((1.0,) if quick else (0.5, 1.0, 2.0)) if magnitudes is None else tuple(float(m) for m in magnitudes)
    g = {"a": np.geomspace(0.1, 2.0, 4 if quick else 6),
         "b": np.geomspace(1e-7, 1e-2, 6 if quick else 11),
         "c": np.geomspace(1e-7, 1e-2, 6 if quick else 11),
         "c_gravity": np.geomspace(1e-9, 1e-4, 6 if quick else 11)}
    g.update({k: np.asarray(v, float) for k, v in (grids or {}).items()})
    kw = dict(runs=runs, duration=duration, dt=dt, stride=stride)
    tg = {p: (g[p] if quick else None) for p in ("b", "c", "c_gravity")}
    tg.update(threshold_grids or {})
    n_lin = (1000 if quick else 4000) if n_linearisation is None else as_int(n_linearisation, "n_linearisation",
                                                                            minimum=2)
    grav = float(np.linalg.norm(GRAVITY))
    panel_plans = [fig4_plan(p, vals, magnitudes=mags, **kw) for p, vals in g.items()]
    th_names = ("b", "c", "c_gravity")
    th_plans = [thresholds_plan(p, mag=threshold_mag, values=tg[p], **kw) for p in th_names]
    single = Plan("fig4 curves", [Call(linearisation_curve, dict(magnitudes=linearisation_magnitudes, n=n_lin)),
                                  Call(closed_forms, dict(w=threshold_mag, l=L_PANELS, g=grav))], list)
    settings = {"quick": bool(quick), "runs": runs, "duration": duration, "dt": dt, "stride": stride,
                "magnitudes": mags, "threshold_mag": float(threshold_mag), "l": L_PANELS, "sigma": PAPER_SIGMA,
                "resolution": PAPER_RESOLUTION, "gravity": grav, "levels": THRESHOLD_LEVELS,
                "tolerance": LINEARISATION_TOLERANCE, "n_linearisation": n_lin,
                "linearisation_direction": _LIN_DIR / np.linalg.norm(_LIN_DIR),
                "call": call_text("errbudget.experiments.resolution.fig4_study", quick=bool(quick), **given)}

    def assemble(records):
        panels = {p.panel: p for p in records[:len(panel_plans)]}
        th = dict(zip(th_names, records[len(panel_plans):-1]))
        (lm, ratio), forms = records[-1]
        return _study(panels, th, lm, ratio, forms, settings)

    return Plan.combine("fig4", [*panel_plans, *th_plans, single], assemble)


def _study(panels, th, lm, ratio, forms, settings):
    """The :class:`Fig4Study` of its parts."""
    ok = lm[np.all(np.abs(ratio - 1) <= LINEARISATION_TOLERANCE, axis=1)]

    def factor(method, i):
        a, b = th["c"][method][i], th["c_gravity"][method][i]
        return None if a is None or b is None else float(a / b)

    gf = {m: tuple(factor(m, i) for i in range(len(THRESHOLD_LEVELS))) for m in ("linear", "mc")}
    return Fig4Study(panels, th, (lm, ratio), float(ok.min()) if ok.size else None, gf, forms, dict(settings))
