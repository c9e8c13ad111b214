"""The seed paper's experiments, by name (Shettell & Dumke, Sec. "Long-term stability").

``fig3a``
    Total Allan deviation of omega_hat for constant ``omega = w (1,1,1)/sqrt(3)``,
    w in {0.05, 0.5, 5} rad/s, l = 1 m, T = 2e6 s, dt = 0.25 s, white noise
    7.6e-5/sqrt(3) m/s^2 and worst-case bias drift 5.9e-7 m/s^2/day; the datasheet
    figures of each curve and the first-order drifts of the worst axis and of the axis
    along omega (:mod:`errbudget.analysis.sensitivity`).
``fig3b``
    Error of omega_x against time without white noise, l = 1 m, |omega| = 1 rad/s:
    constant rotation against the paper's random motion.
``random_directions``
    The paper's remark that random drift directions improve on the worst case by
    about sqrt(2) on average, measured over many direction sets (first-order
    drifts: the drift of omega_hat is linear in the bias).

Each returns a record of data; :mod:`errbudget.report.paper` renders it (CSV, PNG,
Markdown). The command line is ``errbudget paper fig3a|fig3b|directions|all``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .._validate import ShortRunWarning, as_int, as_positive, warn_validity
from ..analysis.allan_budget import allan_budget
from ..analysis.sensitivity import drift_gain_matrix, worst_bias_axis
from ..analysis.simulation import iter_simulate
from ..analysis.stability import drift_from_allan, stability_run
from ..model.geometry import Array
from ..model.motion import ConstantRotation, load_paper_omega, paper_trajectory
from ..model.paper import (ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, ATOMIC_GYRO_RECORDS,  # noqa: F401
                           PAPER_DRIFT_PER_DAY, PAPER_FIG3A, PAPER_FIG3_CAPTION_DRIFT, PAPER_RANDOM_DIRECTIONS_FACTOR,
                           PAPER_RATES, PAPER_RESOLUTION, PAPER_SIGMA, PAPER_SINGLE_SHOT, PAPER_SOURCE_ONLY_DRIFTS)
from ..model.sources import DAY, BiasDrift, SensorErrors
from .drift import first_order_drift, pattern_directions
from .plan import Call, Plan

__all__ = [
    "DRIFT_MIN_POINTS",
    "DRIFT_MIN_SPAN",
    "DirectionsResult",
    "Fig3aResult",
    "Fig3bResult",
    "RATIO_PERCENTILES",
    "call_text",
    "fig3a",
    "directions_plan",
    "fig3a_analytic",
    "fig3a_plan",
    "fig3b",
    "fig3b_plan",
    "first_order_drift",
    "pattern_directions",
    "random_directions",
]

#: percentiles of worst/random that :meth:`DirectionsResult.factors` gives (``..._p5``, ``..._p95``)
RATIO_PERCENTILES = (5.0, 95.0)
#: the fewest averaging times the drift fitted to the Allan ramp (at and beyond the curve's minimum,
#: :func:`errbudget.analysis.stability.drift_from_allan`) may rest on: one parameter (R) fitted to 4 points
#: leaves 3 to check it against; fewer, and a single long-tau point of few degrees of freedom (the last octave
#: of a run has 1 to 3) sets the figure. Below it (or :data:`DRIFT_MIN_SPAN`) :func:`fig3a` warns
#: (:class:`errbudget.ShortRunWarning`).
DRIFT_MIN_POINTS = 4
#: the least span (longest over shortest tau) of that region: a decade. At the minimum tau_m of
#: ``N^2/tau + R^2 tau^2/2`` the ramp is half the white part; at ``x tau_m`` it is ``x^3/2`` times it, so
#: only a decade past the minimum (500 times) does the fit measure the drift rather than the white noise
#: the fit subtracts with its own estimate of N. With octave taus it takes a run of about 40 tau_m (the
#: longest tau of a run of T is T/4 to T/2): 1e6 s for the paper's tau_m = 2.3e4 s (the paper's 2e6 s passes).
DRIFT_MIN_SPAN = 10.0


def call_text(func, **kwargs):
    """A Python call as text, ``module.func(k=v, ...)``: how a result was made.

    Parameters
    ----------
    func : str
        Qualified name of the function.
    **kwargs
        Its arguments (floats, ints, str, None, sequences or arrays of numbers).

    Returns
    -------
    str
        One line, the same for the same arguments (no addresses, no dates).
    """
    def fmt(v):
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, (list, tuple)):
            return "(" + ", ".join(fmt(x) for x in v) + ("," if len(v) == 1 else "") + ")"
        if isinstance(v, (float, np.floating)):
            return repr(float(v))
        if isinstance(v, (np.integer,)):
            return repr(int(v))
        return repr(v)

    return f"{func}(" + ", ".join(f"{k}={fmt(v)}" for k, v in kwargs.items()) + ")"


def _paper_errors(noise=True, axis=None):
    return SensorErrors(noise=PAPER_SIGMA if noise else None,
                        bias=BiasDrift.per_day(PAPER_DRIFT_PER_DAY, axis=axis))


# ------------------------------------------------------------------- Fig. 3a
@dataclass
class Fig3aResult:
    """Fig. 3a: one :class:`errbudget.analysis.stability.StabilityRun` per w.

    Attributes
    ----------
    ws : tuple of float
        |omega| of each run, rad/s.
    runs : list of StabilityRun
    gains : ndarray, shape (len(ws), 3)
        First-order drift of ``|omega_hat|`` per unit bias drift (rad/s per m/s^2) for
        the pattern axis of the run, the worst axis and the axis along omega
        (:func:`first_order_drift`).
    settings : dict
        ``duration``, ``dt`` (s), ``l`` (m), ``seed``, ``taus``, ``noise`` (m/s^2 per
        component), ``drift_per_day`` (m/s^2/day), ``estimator``, ``prior``,
        ``axis_name``, ``axis_text``, ``axis`` (3,) or None, ``call`` (the call, as text).
    analytic : dict
        The same curves from the analytic Allan budget (:func:`fig3a_analytic`), with
        ``mc_wall_s``, the Monte Carlo's time: the sum of its runs' wall times, s (wherever they ran).
    """

    ws: tuple
    runs: list
    gains: np.ndarray
    settings: dict = field(default_factory=dict)
    analytic: dict = field(default_factory=dict)

    def rows(self):
        """One dict per w: the datasheet figures and the first-order predictions.

        Returns
        -------
        list of dict
            Drifts in rad/s/day, ARW in rad/s/sqrt(Hz), taus in s; the first-order tau
            of the minimum is ``(N^2/R^2)^(1/3)`` (minimum of ``N^2/tau + R^2 tau^2/2``)
            with N the measured ARW and R the first-order drift of that axis.
        """
        out = []
        rate_day = self.settings["drift_per_day"]
        for i, (w, r) in enumerate(zip(self.ws, self.runs)):
            s = r.sheet
            g_this, g_worst, g_along = (float(x) for x in self.gains[i])
            nxt = self.runs[i + 1].sheet.drift_fit_per_day if i + 1 < len(self.runs) else None

            def tau_min(g):
                R = g * rate_day / DAY  # rad/s^2
                return float((s.arw**2 / R**2) ** (1 / 3)) if R > 0 else float("inf")

            out.append({
                "w_rad_s": w,
                "arw_rad_s_sqrtHz": s.arw,
                "tau_min_s": s.tau_min,
                "sigma_min_rad_s": s.sigma_min,
                "drift_allan_rad_s_day": s.drift_allan_per_day,
                "drift_allan_err": s.drift_allan_err_per_day,
                "drift_fit_rad_s_day": s.drift_fit_per_day,
                "drift_fit_err": s.drift_fit_err_per_day,
                "drift_first_order_this_axis": g_this * rate_day,
                "drift_first_order_worst_axis": g_worst * rate_day,
                "drift_first_order_along_omega": g_along * rate_day,
                "tau_min_first_order_this_axis_s": tau_min(g_this),
                "tau_min_first_order_worst_axis_s": tau_min(g_worst),
                "tau_min_first_order_along_omega_s": tau_min(g_along),
                "drift_ratio_to_next_w": (s.drift_fit_per_day / nxt) if nxt else None,
                "mean_error_norm_rad_s": r.mean_error_norm,
            })
        return out

    def drift_support(self):
        """What each run's Allan drift (``drift_allan_rad_s_day`` of :meth:`rows`) rests on.

        Returns
        -------
        list of dict
            One per w: ``w_rad_s``; ``points`` (int), the averaging times of the ramp
            region the drift is fitted to (at and beyond the curve's minimum,
            :func:`errbudget.analysis.stability.drift_from_allan`); ``tau_first_s`` and
            ``tau_last_s``, its shortest and longest tau, s; ``span``, their ratio;
            ``valid`` (bool), at least :data:`DRIFT_MIN_POINTS` points spanning at least
            :data:`DRIFT_MIN_SPAN`.
        """
        out = []
        for w, r in zip(self.ws, self.runs):
            lo, hi = drift_from_allan(r.adev, arw=r.sheet.arw)[2]
            tau = np.asarray(r.adev.tau, float)
            k = int(np.count_nonzero((tau >= lo) & (tau <= hi)))
            span = hi / lo
            out.append({"w_rad_s": w, "points": k, "tau_first_s": lo, "tau_last_s": hi, "span": span,
                        "valid": bool(k >= DRIFT_MIN_POINTS and span >= DRIFT_MIN_SPAN)})
        return out

    def ramp_edf(self):
        """Range of the equivalent degrees of freedom of the points the Allan drift uses.

        Returns
        -------
        (float, float)
            Smallest and largest edf (white noise) at and beyond each curve's minimum,
            over all runs (the region of :func:`errbudget.analysis.stability.drift_from_allan`).
        """
        vals = []
        for r in self.runs:
            k = int(np.argmin(r.adev.total))
            vals.append(np.atleast_1d(np.asarray(r.adev.edf(0, which="total"), float))[k:])
        v = np.concatenate(vals)
        return float(v.min()), float(v.max())

    def reference_index(self):
        """The run whose w is closest (log scale) to the w of the paper's stated drift.

        Returns
        -------
        int
            Index into :attr:`ws` (``PAPER_FIG3A["drift_w_rad_s"]``).
        """
        w = np.asarray(self.ws, float)
        return int(np.argmin(np.abs(np.log(w / PAPER_FIG3A["drift_w_rad_s"]))))

    def drift_coefficients(self, k):
        """The coefficient c of the first-order drift ``c beta_dot / (l w)`` of run ``k``.

        Parameters
        ----------
        k : int
            Index into :attr:`ws`.

        Returns
        -------
        (float, float)
            c for the pattern on the worst axis and on the axis along omega (dimensionless).
        """
        l, w = self.settings["l"], self.ws[k]
        return float(self.gains[k, 1] * l * w), float(self.gains[k, 2] * l * w)

    def source_only_drifts(self):
        """The drifts of :data:`~errbudget.model.paper.PAPER_SOURCE_ONLY_DRIFTS` to first order, at this run's drift rate (no run).

        Returns
        -------
        list of dict
            One per entry: ``w_rad_s``, ``l_m``, ``paper_rad_s_day`` (the source's value), ``worst_rad_s_day``
            and ``along_rad_s_day`` (the paper's pattern on the worst axis and along omega,
            :func:`first_order_drift`).
        """
        rate = self.settings["drift_per_day"] / DAY
        out = []
        for w, l, d in PAPER_SOURCE_ONLY_DRIFTS:
            arr = Array.paper(l)
            omega = ConstantRotation.paper(w).omega
            u = np.stack([worst_bias_axis(arr, omega)[0], omega])
            worst, along = first_order_drift(arr, omega, pattern_directions(arr, u), rate) * DAY
            out.append({"w_rad_s": w, "l_m": l, "paper_rad_s_day": d, "worst_rad_s_day": worst,
                        "along_rad_s_day": along})
        return out


def _axis(axis, omega, array):
    """'worst' (None), 'along' omega, or a vector -> (axis or None, unit axis, text)."""
    e = np.asarray(omega, float) / np.linalg.norm(omega)
    if axis is None or (isinstance(axis, str) and axis == "worst"):
        u = worst_bias_axis(array, omega)[0]
        ang = np.degrees(np.arccos(np.clip(abs(u @ e), 0.0, 1.0)))
        return None, u, f"the worst axis {_vec(u)} (at {ang:.1f} deg to omega)"
    if isinstance(axis, str) and axis == "along":
        return e, e, f"{_vec(e)}, along omega"
    if isinstance(axis, str):
        raise InputError("axis", f"expected 'worst', 'along' or a vector, got {axis!r}")
    a = np.asarray(axis, float)
    return a, a / np.linalg.norm(a), _vec(a / np.linalg.norm(a))


def _vec(v):
    """A unit vector as text, 4 decimals, no negative zeros."""
    return np.array2string(np.round(np.asarray(v, float), 4) + 0.0, precision=4)


def fig3a_analytic(array, ws, axes, dt, tau):
    """Fig. 3a from the analytic Allan budget (:func:`errbudget.analysis.allan_budget.allan_budget`).

    Parameters
    ----------
    array : errbudget.Array
    ws : sequence of float
        |omega|, rad/s (omega along (1,1,1)/sqrt(3)).
    axes : sequence
        The drift pattern's axis of each w (None: the worst one).
    dt : float
        s.
    tau : ndarray, shape (k,)
        Averaging times, s (multiples of dt).

    Returns
    -------
    dict
        ``tau`` (k,); ``total`` (len(ws), k) the total deviation, rad/s; ``drift_per_day``
        the total drift of omega_hat (the ramp term), rad/s/day; ``arw`` the total white
        term's N, rad/s/sqrt(Hz); ``tau_min``, ``sigma_min`` the minimum on ``tau`` and
        ``tau_min_fine``, ``sigma_min_fine`` on a grid of 100 taus a decade, s and rad/s;
        ``sample_rms_rel`` one sample's rms error over ``|omega|`` (white noise; the
        scale of the second-order terms first order leaves out); ``wall_s`` the wall time
        of the three budgets and curves, s.
    """
    t0 = time.perf_counter()
    tot, drift, arw, fine, rel = [], [], [], [], []
    for w, ax in zip(ws, axes):
        b = allan_budget(array, _paper_errors(axis=ax), ConstantRotation.paper(w).omega, dt=dt, n_directions=1)
        tot.append(b.adev(tau)[0])
        ramp = [t for t in b.terms if t.process == "ramp"]
        white = [t for t in b.terms if t.process == "white"]
        drift.append(float(np.sqrt(sum(t.gains[0].sum() for t in ramp))) * DAY)
        arw.append(float(np.sqrt(sum(t.gains[0].sum() for t in white))))
        rel.append(float(b.sample_rms()[0] / w))
        grid = b.taus(tau_max=float(np.max(tau)), per_decade=100)
        fine.append((grid, b.adev(grid)[0]))
    wall = time.perf_counter() - t0
    tot = np.array(tot)
    k = np.argmin(tot, axis=1)
    return {"tau": np.asarray(tau, float), "total": tot, "drift_per_day": np.array(drift), "arw": np.array(arw),
            "tau_min": np.asarray(tau)[k], "sigma_min": tot[np.arange(len(ws)), k],
            "tau_min_fine": np.array([g[np.argmin(a)] for g, a in fine]),
            "sigma_min_fine": np.array([a.min() for g, a in fine]), "sample_rms_rel": np.array(rel), "wall_s": wall}


def fig3a(duration=2e6, dt=0.25, ws=PAPER_RATES, l=1.0, seed=0, axis=None, taus="octave", progress=False):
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
        Averaging times of the Allan deviations.
    progress : bool
        A progress bar over the runs, on stderr.

    Returns
    -------
    Fig3aResult
        ``fig3a_plan(...).run()`` (:func:`fig3a_plan`: its runs run anywhere, the same numbers).

    Warns
    -----
    ShortRunWarning
        When the drift fitted to the Allan ramp of a run rests on fewer than
        :data:`DRIFT_MIN_POINTS` averaging times, or on a region spanning less than
        :data:`DRIFT_MIN_SPAN` in tau (:meth:`Fig3aResult.drift_support`): runs shorter
        than about 1e6 s (the minimum is near 2.3e4 s whatever w and l).
    """
    return fig3a_plan(duration, dt, ws, l, seed, axis, taus).run(progress)


_PHASE = []  # the phase buffer of this process's Fig. 3a runs, reused run after run (:func:`_phase_buffer`)


def _phase_buffer(duration, dt):
    """Memory for the streamed Allan phase of a Fig. 3a run, the same array run after run in this process.

    Fresh memory is faulted in page by page on first touch (up to seconds for the 3 x 8e6
    points of a paper run on a busy machine); the runs overwrite every point they read, so the numbers do
    not depend on it. None where the phase would not be kept in memory anyway
    (:class:`~errbudget.analysis.allan.streaming.StreamingAllan`: a temporary file beyond its
    ``ram_bytes`` or the memory budget), or for too few samples to count.
    """
    from .._validate import memory_limit
    from ..analysis.allan.streaming import StreamingAllan

    n = int(round(duration / dt))
    if n < 3 or 8.0 * 3 * (n + 1) > min(StreamingAllan.RAM_BYTES, memory_limit()):
        return None
    if not _PHASE or _PHASE[0].shape[1] != n + 1:
        _PHASE.clear()  # released before another is made
        _PHASE.append(np.empty((3, n + 1)))
    return _PHASE[0]


def _fig3a_run(l, w, axis, duration, dt, taus, seed, last=True):
    """One run of Fig. 3a: (StabilityRun, gains (3,), the pattern's axis or None, its text, wall s).

    ``last``: the plan's last run, after which this process releases the phase buffer."""
    t0 = time.perf_counter()
    arr = Array.paper(l)
    m = ConstantRotation.paper(w)
    ax, u, text = _axis(axis, m.omega, arr)
    try:
        run = stability_run(arr, m, _paper_errors(axis=ax), duration, dt, taus=taus, prior="self", seed=seed,
                            phase_buffer=_phase_buffer(duration, dt))
    finally:
        if last:
            _PHASE.clear()
    worst = worst_bias_axis(arr, m.omega)[0]
    gains = first_order_drift(arr, m.omega, pattern_directions(arr, np.stack([u, worst, m.omega])))
    return run, gains, ax, text, time.perf_counter() - t0


def fig3a_plan(duration=2e6, dt=0.25, ws=PAPER_RATES, l=1.0, seed=0, axis=None, taus="octave"):
    """:func:`fig3a` as a :class:`~errbudget.experiments.plan.Plan`: one call per w.

    Parameters
    ----------
    duration, dt, ws, l, seed, axis, taus
        As :func:`fig3a`.

    Returns
    -------
    Plan
        Assembling a :class:`Fig3aResult` (and warning as :func:`fig3a` does).
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    ws = tuple(as_positive(w, "ws", "rad/s") for w in ws)
    arr = Array.paper(l)
    for w in ws:  # a bad axis is refused here, before any run
        _axis(axis, ConstantRotation.paper(w).omega, arr)
    calls = [Call(_fig3a_run, dict(l=float(l), w=w, axis=axis, duration=duration, dt=dt, taus=taus, seed=seed,
                                   last=i == len(ws) - 1)) for i, w in enumerate(ws)]
    name = axis if isinstance(axis, str) else ("worst" if axis is None else "given")
    ax_arg = axis if axis is None or isinstance(axis, str) else tuple(np.asarray(axis, float))
    tau_arg = taus if isinstance(taus, str) else tuple(np.asarray(taus, float))

    def assemble(results):
        runs = [r[0] for r in results]
        gains = np.array([r[1] for r in results])
        axes = [r[2] for r in results]
        text = results[-1][3]
        analytic = fig3a_analytic(arr, ws, axes, dt, runs[0].adev.tau)
        analytic["mc_wall_s"] = float(sum(r[4] for r in results))
        settings = {"duration": duration, "dt": dt, "l": float(l), "seed": seed, "taus": tau_arg,
                    "noise": PAPER_SIGMA, "resolution": PAPER_RESOLUTION,
                    "drift_per_day": PAPER_DRIFT_PER_DAY, "estimator": "rotated", "prior": "self",
                    "axis_text": text, "axis_name": name, "axis": None if axis is None or isinstance(axis, str) else
                    np.asarray(axis, float) / np.linalg.norm(axis),
                    "call": call_text("errbudget.experiments.paper.fig3a", duration=duration, dt=dt, ws=ws,
                                      l=float(l), seed=seed, axis=ax_arg, taus=tau_arg)}
        out = Fig3aResult(ws, runs, gains, settings, analytic)
        warning = _short_run_text(out)
        if warning:
            warn_validity(warning, ShortRunWarning)
        return out

    return Plan("fig3a" if name == "worst" else f"fig3a {name}", calls, assemble)


def _g3(x):
    """A number to 3 significant digits, without an exponent below 1e6 (``2000``, ``32800``, ``1.31e+06``)."""
    return f"{float(f'{x:.3g}'):g}"


def _short_run_text(result):
    """The :class:`~errbudget.ShortRunWarning` line of a Fig. 3a whose Allan drifts rest on too few averaging
    times (:meth:`Fig3aResult.drift_support`), or ``''``."""
    bad = [(s, r) for s, r in zip(result.drift_support(), result.rows()) if not s["valid"]]
    if not bad:
        return ""
    tau_m = max(max(r["tau_min_first_order_this_axis_s"], s["tau_first_s"]) for s, r in bad)
    groups = {}  # runs on the same averaging times (the minimum's tau does not depend on w): one entry
    for s, r in bad:
        groups.setdefault((s["points"], s["tau_first_s"], s["tau_last_s"]), []).append((s, r))
    each = []
    for (k, lo, hi), runs in groups.items():
        ws = ", ".join(_g3(s["w_rad_s"]) for s, _ in runs)
        drifts = ", ".join(f"{r['drift_allan_rad_s_day']:.3g}" for _, r in runs)
        each.append(f"w = {ws} rad/s: {k} point{'s' if k != 1 else ''}, tau {_g3(lo)} to {_g3(hi)} s "
                    f"({_g3(hi / lo)}x), drift{'s' if len(runs) > 1 else ''} {drifts} rad/s/day")
    return (f"short run: the Allan-ramp drift of Fig. 3a at T = {_g3(result.settings['duration'])} s rests on too "
            f"few averaging times beyond the curve's minimum ({'; '.join(each)}); a fit of the ramp needs at least "
            f"{DRIFT_MIN_POINTS} spanning {DRIFT_MIN_SPAN:g}x, a decade past the minimum: run about "
            f"{_g3(4 * DRIFT_MIN_SPAN * tau_m)} s (40 times the tau of the minimum, {_g3(tau_m)} s), or read the "
            "line-fit drift")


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
        ``duration``, ``dt`` (s), ``l`` (m), ``w`` (rad/s), ``stride``, ``seed``,
        ``drift_per_day`` (m/s^2/day), ``axis`` (3,), ``trajectory_rows`` (rows of the
        paper's published trajectory), ``call``.
    """

    t: np.ndarray
    constant: np.ndarray
    random: np.ndarray
    random_envelope: np.ndarray
    settings: dict = field(default_factory=dict)

    def slope(self):
        """Slope of a straight line fitted to the constant rotation's error.

        Returns
        -------
        float
            rad/s per s (times DAY: rad/s/day).
        """
        return float(np.polyfit(self.t, self.constant, 1)[0])

    def sign_changes(self):
        """Number of sign changes of the random motion's kept omega_x error.

        Returns
        -------
        int
        """
        return int(np.sum(np.diff(np.sign(self.random)) != 0))


def fig3b(duration=2e6, dt=0.25, l=1.0, n_points=4000, seed=0, progress=False, w=1.0):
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
        A progress bar over the two runs, on stderr.
    w : float
        |omega| of both motions, rad/s (paper: 1).

    Returns
    -------
    Fig3bResult
        ``fig3b_plan(...).run()`` (:func:`fig3b_plan`).
    """
    return fig3b_plan(duration, dt, l, n_points, seed, w).run(progress)


def _fig3b_curve(name, l, w, axis, duration, dt, stride, seed):
    """One curve of Fig. 3b (``'constant'`` or ``'random'`` motion): its kept omega_x errors and their
    envelope per stride, rad/s."""
    arr = Array.paper(l)
    n = int(round(duration / dt))
    motion = ConstantRotation.paper(w) if name == "constant" else \
        paper_trajectory(w, duration=max(duration, (n - 1) * dt))
    kept, env = [], []
    for ch in iter_simulate(arr, motion, _paper_errors(noise=False, axis=np.asarray(axis, float)), duration, dt,
                            prior="self", seed=seed, chunk=stride * 8):
        e = ch.omega_hat[:, 0] - ch.omega[:, 0]
        kept.append(e[::stride])
        env.append(np.abs(e[: len(e) // stride * stride].reshape(-1, stride)).max(axis=1) if len(e) >= stride
                   else np.abs(e[:1]))
    return np.concatenate(kept), np.concatenate(env)


def fig3b_plan(duration=2e6, dt=0.25, l=1.0, n_points=4000, seed=0, w=1.0):
    """:func:`fig3b` as a :class:`~errbudget.experiments.plan.Plan`: one call per motion.

    Parameters
    ----------
    duration, dt, l, n_points, seed, w
        As :func:`fig3b`.

    Returns
    -------
    Plan
        Assembling a :class:`Fig3bResult`.
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    w = as_positive(w, "w", "rad/s")
    n = int(round(duration / dt))
    stride = max(1, n // as_int(n_points, "n_points", minimum=2))
    arr = Array.paper(l)
    # the pattern's axis that makes the omega_x drift largest (u along row x of J): the
    # overall worst axis can leave omega_x without any drift
    u = drift_gain_matrix(arr, ConstantRotation.paper(w).omega)[0]
    calls = [Call(_fig3b_curve, dict(name=name, l=float(l), w=w, axis=u, duration=duration, dt=dt, stride=stride,
                                     seed=seed)) for name in ("constant", "random")]

    def assemble(results):
        (const, _), (rand, rand_env) = results
        k = min(len(const), len(rand), len(rand_env))
        t = np.arange(k) * stride * dt
        settings = {"duration": duration, "dt": dt, "l": float(l), "w": w, "stride": stride, "seed": seed,
                    "drift_per_day": PAPER_DRIFT_PER_DAY, "axis": u / np.linalg.norm(u),
                    "trajectory_rows": len(load_paper_omega()), "prior": "self",
                    "call": call_text("errbudget.experiments.paper.fig3b", duration=duration, dt=dt, l=float(l),
                                      n_points=n_points, seed=seed, w=w)}
        return Fig3bResult(t, const[:k], rand[:k], rand_env[:k], settings)

    return Plan("fig3b", calls, assemble)


# ------------------------------------------------------- random directions
@dataclass
class DirectionsResult:
    """Drift of omega_hat for drift-direction sets (paper: random ones improve by ~sqrt(2)).

    Every drift is first order (:func:`first_order_drift`), rad/s/day.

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
    l : float
        Separation of the paper's layout, m.
    pattern_sq_difference : float
        ``|b_k - b_0|^2`` of the pattern (every k > 0; dimensionless).
    random_sq_difference : float
        Mean of ``|b_k - b_0|^2`` over the random sets' heads k > 0.
    settings : dict
        ``drift_per_day`` (m/s^2/day), ``seed``, ``estimator``, ``call``.
    """

    w: float
    worst: float
    along: float
    pattern_random_axis: np.ndarray
    random_sets: np.ndarray
    l: float = 1.0
    pattern_sq_difference: float = float("nan")
    random_sq_difference: float = float("nan")
    settings: dict = field(default_factory=dict)

    def factors(self):
        """The improvement factors.

        Returns
        -------
        dict
            ``worst_over_mean_random``, ``worst_over_random_median``, ``..._p5``,
            ``..._p95`` (worst / each random set; the percentiles of
            :data:`RATIO_PERCENTILES`), ``pattern_mean_over_random_mean``,
            ``pattern_rms_over_random_rms``, ``expected_rms_ratio`` (the square root of
            the ratio of the squared head differences), ``worst_over_along``,
            ``random_mean``, ``random_std`` (rad/s/day), ``n``.
        """
        rs, pr = self.random_sets, self.pattern_random_axis
        ratio = self.worst / rs
        return {
            "worst_over_mean_random": self.worst / rs.mean(),
            "worst_over_random_median": float(np.median(ratio)),
            "worst_over_random_p5": float(np.percentile(ratio, RATIO_PERCENTILES[0])),
            "worst_over_random_p95": float(np.percentile(ratio, RATIO_PERCENTILES[1])),
            "pattern_mean_over_random_mean": pr.mean() / rs.mean(),
            "pattern_rms_over_random_rms": float(np.sqrt(np.mean(pr**2) / np.mean(rs**2))),
            "expected_rms_ratio": float(np.sqrt(self.pattern_sq_difference / self.random_sq_difference)),
            "worst_over_along": self.worst / self.along,
            "random_mean": rs.mean(),
            "random_std": rs.std(ddof=1),
            "n": len(rs),
        }

    def rms_ratio_se(self):
        """Sampling standard error of ``pattern_rms_over_random_rms`` (:meth:`factors`), by the delta method.

        Returns
        -------
        float
            The ratio's relative error (half the root of the two mean squares' relative variances, the
            two samples independent) times the ratio.
        """
        p2, s2 = np.asarray(self.pattern_random_axis) ** 2, np.asarray(self.random_sets) ** 2
        rel = 0.5 * np.sqrt(p2.var(ddof=1) / (len(p2) * p2.mean() ** 2) + s2.var(ddof=1) / (len(s2) * s2.mean() ** 2))
        return float(rel * self.factors()["pattern_rms_over_random_rms"])


def random_directions(n_sets=1000, w=5.0, l=1.0, seed=0):
    """Measure the drift of omega_hat over random drift-direction sets (first order).

    Parameters
    ----------
    n_sets : int
        Direction sets of each random kind.
    w : float
        |omega|, rad/s.
    l : float
        m.
    seed : int

    Returns
    -------
    DirectionsResult
    """
    return directions_plan(n_sets, w, l, seed).run()


def directions_plan(n_sets=1000, w=5.0, l=1.0, seed=0):
    """:func:`random_directions` as a :class:`~errbudget.experiments.plan.Plan` (one call: the direction
    sets are drawn in turn from one generator).

    Parameters
    ----------
    n_sets, w, l, seed
        As :func:`random_directions`.

    Returns
    -------
    Plan
        Assembling a :class:`DirectionsResult`.
    """
    n_sets = as_int(n_sets, "n_sets", minimum=2)
    w = as_positive(w, "w", "rad/s")
    return Plan("directions", [Call(_directions, dict(n_sets=n_sets, w=w, l=float(l), seed=seed))],
                lambda results: results[0])


def _directions(n_sets, w, l, seed):
    """The :class:`DirectionsResult` of :func:`random_directions` (arguments checked)."""
    arr = Array.paper(l)
    m = ConstantRotation.paper(w)
    rate = PAPER_DRIFT_PER_DAY / DAY
    rng = np.random.default_rng(seed)
    S = arr.n_sensors
    axes, sets = np.empty((n_sets, 3)), np.empty((n_sets, S, 3))
    for i in range(n_sets):  # one set at a time: its axis, then its directions (the order fixes the numbers)
        axes[i] = rng.normal(size=3)
        sets[i] = rng.normal(size=(S, 3))
    sets /= np.linalg.norm(sets, axis=-1, keepdims=True)
    worst_u = worst_bias_axis(arr, m.omega)[0]
    pattern = first_order_drift(arr, m.omega, pattern_directions(arr, axes), rate) * DAY
    rand = first_order_drift(arr, m.omega, sets, rate) * DAY
    worst, along = first_order_drift(arr, m.omega, pattern_directions(arr, np.stack([worst_u, m.omega])), rate) * DAY
    p = pattern_directions(arr, worst_u)
    settings = {"drift_per_day": PAPER_DRIFT_PER_DAY, "seed": seed, "estimator": "rotated",
                "call": call_text("errbudget.experiments.paper.random_directions", n_sets=n_sets, w=w, l=float(l),
                                  seed=seed)}
    return DirectionsResult(w, float(worst), float(along), pattern, rand, float(l),
                            float(np.mean(np.sum((p[1:] - p[0]) ** 2, axis=-1))),
                            float(np.mean(np.sum((sets[:, 1:] - sets[:, :1]) ** 2, axis=-1))), settings)
