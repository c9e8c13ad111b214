"""The error-budget report's numbers: one design assessed from every side (results as data).

:func:`assess` takes an array, its motion, its sensors' errors and the run's settings
and returns an :class:`Assessment`, the data of ``errbudget report``
(:mod:`errbudget.report.assessment` renders it as HTML, Markdown and JSON):

``budget``
    The linearised budget (:func:`errbudget.analysis.linear_budget.budget`) at the
    motion's omega and alpha at t = 0, over the run's duration.
``gyroscope``
    The analytic Allan budget (:func:`errbudget.analysis.allan_budget.allan_budget`)
    and its datasheet, per axis and total; with ``mc=True`` a simulated run's Allan
    deviation (:func:`errbudget.analysis.stability.stability_run`) compared with it
    (:func:`~errbudget.analysis.allan_budget.compare_with_run`).
``window``
    The error against ``|omega|`` at the averaging time, linearised against Monte Carlo
    along the configured direction (the motion scaled in time: ``omega`` by ``k``,
    ``alpha`` by ``k^2``), and the usable window between the rate below which the
    linearisation fails and the rate above which the accelerometers leave their range
    (:mod:`errbudget.experiments.rate_window`).
``tolerances``
    For position error, misalignment, scale factor, drift rate and turn-on bias, the size
    at which the total rms error grows by 10 % and by a factor 2 over the total without
    that source (linearised: the root of the budget's total, found on its square's
    quadratic in the size, which is checked against the budget itself), each checked by a
    paired Monte Carlo (the same seed with and without the source).

``geometry``
    The estimator's efficiency against the Cramer-Rao bound (white noise;
    :func:`errbudget.analysis.design.crb`), linearised and by Monte Carlo, and the
    optimal array of the same number of sensors in the same bounding sphere
    (:func:`errbudget.analysis.design.optimal_like`) with the gain it would bring.
``estimators`` (when asked for, or when the configured estimator is a filter)
    The estimators compared on simulated runs of the design against ``|omega|``
    (:func:`errbudget.experiments.estimators.compare_estimators`): the mean error of each,
    the fused filter's Riccati steady state.
``hybrid`` (when ``'hybrid'`` is compared)
    The Allan deviation of the classical gyroscope alone, of the array alone (``'fused'``)
    and of the hybrid (:func:`errbudget.experiments.estimators.hybrid_allan`).
``warnings``
    Every warning raised while the numbers were computed, and the report's own
    (linearisation invalid at the configured rate, an empty window, a tolerance
    exceeded, sign flips of the simulated run, a drift given as a stability floor),
    each with its reason.

The window and the tolerances are judged at a stated averaging time (``averaging``,
default :data:`AVERAGING` = 1 s): the white noise of W averaged over it before the
inversion (:func:`~errbudget.experiments.white_noise.averaged`), the systematic errors as
they are. Judged on one sample instead they would depend on the sample rate (ten times the rate, sqrt(10) times the
noise, so looser tolerances and a higher lower edge), which the systematic errors do not.

The linearised budget, the Allan budget, the ensembles of the window and the tolerances,
and the efficiency describe one sample's estimate from W: for a filter (``'fused'``,
``'integrate'``, ``'hybrid'``), whose error is that of a time series, they are those of
the paper's estimator :data:`LINEAR_ESTIMATOR` on the same readings, and the filter itself
is in ``estimators`` (and the simulated run).

Every Monte Carlo is seeded from ``seed`` (:class:`numpy.random.SeedSequence`, one child
per study), so the same inputs give the same numbers.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, InputTypeError, is_labelled
from .._validate import SignFlipWarning, as_array, as_bool, as_int, as_nonnegative, as_positive, as_seed
from ..analysis.allan_budget import allan_budget, compare_with_run
from ..analysis.ensemble import ensemble
from ..analysis.linear_budget import DOUBTFUL, budget
from ..estimation.registry import get_estimator
from ..model.geometry import Array, check_array
from ..model.gyro import Gyroscope
from ..model.motion import OMEGA_RANGE, Motion
from ..model.sources import DAY, BiasDrift, SensorErrors, tolerance_table, tolerances
from .estimators import compare_estimators, hybrid_allan
from .rate_window import AGREE, RateWindow, range_limit, rate_window
from .white_noise import averaged, per_sample

__all__ = ["AGREE", "AVERAGING", "COMPARE_ALL", "COMPARE_DURATION", "COMPARE_RUNS", "CURVE_POINTS", "GROWTH", "HYBRID_LIMIT",
           "LINEAR_ESTIMATOR", "RUN_SAMPLES", "TOLERANCE_SOURCES", "Assessment", "GyroscopeSection", "RateWindow",
           "Tolerance", "assess", "averaged", "per_sample", "range_limit"]

#: the growth factors of the total at which the tolerances are given
GROWTH = (1.1, 2.0)
#: the sources whose tolerances are reported: name -> (label, unit, SensorErrors keyword), in the report's order;
#: derived from the records (each source's ``tolerance``, :func:`errbudget.model.sources.tolerance_table`)
TOLERANCE_SOURCES = tolerance_table()
_MEMBERS = 4000  # Monte-Carlo members per rate and per tolerance check
#: the W-estimator of the linearised sections when the configured estimator is a filter
LINEAR_ESTIMATOR = "rotated"
#: ``compare="all"``: these estimators (and ``'hybrid'`` when a gyroscope is given)
COMPARE_ALL = ("rotated", "nullspace", "integrate", "fused")
#: the report warns where the hybrid's Allan deviation exceeds this multiple of the lower of its two sources
HYBRID_LIMIT = 1.1
#: runs per estimator and rate of the comparison, by default
COMPARE_RUNS = 8
#: the comparison's runs last the configured duration, at most this long by default, s
COMPARE_DURATION = 2000.0
#: points of each tolerance's growth curve (:attr:`Tolerance.curve`)
CURVE_POINTS = 60
#: the averaging time at which the usable window and the tolerances are judged by default, s (a 0.5 Hz boxcar)
AVERAGING = 1.0
#: without ``mc``, the simulated run (for its sign flips and error) is the configured run's first samples, at most
RUN_SAMPLES = 1 << 15


@dataclass
class GyroscopeSection:
    """The emulated gyroscope.

    Attributes
    ----------
    allan : errbudget.analysis.allan_budget.AllanBudget
        At the configured omega (the given direction) and dt.
    axis, total : errbudget.analysis.allan_budget.GyroDatasheet
        Its datasheet per axis (the mean of the components' Allan variances) and of the
        paper's total deviation.
    run : errbudget.analysis.stability.StabilityRun or None
        With ``mc``: the simulated run of the configured duration.
    comparison : errbudget.analysis.allan_budget.AllanComparison or None
        The run's total Allan deviation against the budget of the run's own static draw
        (``allan_budget(..., seed=)``; 99 % intervals).
    """

    allan: object
    axis: object
    total: object
    run: object = None
    comparison: object = None


@dataclass
class Tolerance:
    """How large one source may be.

    Attributes
    ----------
    source : str
        A key of :data:`TOLERANCE_SOURCES`.
    label, unit : str
    current : float
        Its size in the configuration (unit).
    base_total : float
        The linearised total rms error without it, rad/s.
    current_growth : float
        The linearised total with its configured size over ``base_total``.
    sizes : dict
        Growth factor (of :data:`GROWTH`) -> linearised size (unit), or None when no
        size up to the search bound reaches it.
    mc_growth : dict
        Growth factor -> ``(growth, sd)``: the Monte Carlo's total at the linearised
        size over its total without the source (paired, the same seed), and its standard
        error.
    mc_sizes : dict
        Growth factor -> the size the Monte Carlo implies (unit): the linearised size
        scaled by ``sqrt((g^2 - 1) / (g_mc^2 - 1))`` (variance grows as size^2).
    curve : tuple of ndarray
        ``(sizes, growth)``, shape (k,) each: the linearised total over ``base_total``
        from a thousandth to ten times the 2x size (empty without a 2x size), for the
        report's figure.
    """

    source: str
    label: str
    unit: str
    current: float
    base_total: float
    current_growth: float
    sizes: dict
    mc_growth: dict
    mc_sizes: dict
    curve: tuple = (np.empty(0), np.empty(0))

    @property
    def exceeded(self):
        """The configured size is above the 10 % size."""
        s = self.sizes.get(GROWTH[0])
        return s is not None and self.current > s

    def ratio(self, g):
        """Monte-Carlo size over linearised size at a growth factor.

        Parameters
        ----------
        g : float
            One of :data:`GROWTH`.

        Returns
        -------
        float
            nan when either size is missing.
        """
        a, b = self.mc_sizes.get(g), self.sizes.get(g)
        return float("nan") if a is None or b is None else a / b


@dataclass
class Assessment:
    """Everything the report shows (see the module docstring); SI units.

    Attributes
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
    errors : errbudget.SensorErrors
    settings : dict
        ``duration``, ``dt`` (s), ``estimator``, ``prior``, ``seed``, ``mc``,
        ``full_scale`` (m/s^2 or None).
    omega, alpha : ndarray, shape (3,)
        At t = 0 (rad/s, rad/s^2).
    budget : errbudget.analysis.linear_budget.Budget
    relative_error : float
        ``budget.total_rms / |omega|``.
    run_summary : dict
        The simulated run with the configured prior: ``samples`` (simulated), ``of_samples``
        (the configured run's), ``mean_error_norm`` (rad/s), ``rms_error`` ((3,) rad/s, or
        None with ``mc``), ``sign_flips``. Without ``mc`` the first :data:`RUN_SAMPLES`
        samples of the run, with ``mc`` all of them.
    gyroscope : GyroscopeSection
    window : RateWindow
    tolerances : list of Tolerance
    geometry : dict
        At the configured omega: ``crb_rms`` (rad/s), ``linear_rms`` and ``mc_rms``
        (white noise only, rad/s), ``efficiency_linear``, ``efficiency_mc`` (CRB variance
        over the estimator's, traces). Over the 12 spread omega directions of
        :func:`errbudget.analysis.design.optimize` at the configured ``|omega|``:
        ``layouts`` (:func:`~errbudget.analysis.design.compare_layouts` rows as dicts),
        ``optimal`` (a Design or None), ``rms_average`` and ``optimal_rms_average`` (the
        bounds of the array and of the optimum, rad/s), ``gain`` (their ratio),
        ``sphere_radius`` (m); ``note``.
    estimators : errbudget.experiments.estimators.EstimatorComparison or None
    hybrid : errbudget.experiments.estimators.HybridAllan or None
    atom_window : errbudget.analysis.usable_window.UsableWindow or None
        Atom heads with an atom number: the usable window along the configured direction (its
        edges from the fringe range and the contrast, its best error), at the cycle ``dt``.
    warnings : list of (str, str)
        ``(kind, message)``: what was raised while computing, and the report's own.
    """

    array: Array
    motion: Motion
    errors: SensorErrors
    settings: dict
    omega: np.ndarray
    alpha: np.ndarray
    budget: object
    relative_error: float
    run_summary: dict
    gyroscope: GyroscopeSection
    window: RateWindow
    tolerances: list
    geometry: dict
    estimators: object = None
    hybrid: object = None
    warnings: list = field(default_factory=list)
    atom_window: object = None


# -------------------------------------------------------------------------------------------- tolerances
def _with_size(errors, source, size):
    """``errors`` with one tolerance source at ``size`` (its unit in :data:`TOLERANCE_SOURCES`)."""
    if source == "drift":
        old = errors.bias
        if old is None:
            return errors.replace(bias=BiasDrift(size / DAY) if size > 0 else None)
        return errors.replace(bias=BiasDrift(size / DAY, walk=old.walk, direction=old.direction, axis=old.axis))
    return errors.replace(**{TOLERANCE_SOURCES[source][2]: size})


def _current(errors, source):
    if source == "drift":
        return 0.0 if errors.bias is None else float(errors.bias.rate * DAY)
    v = getattr(errors, TOLERANCE_SOURCES[source][2])
    return 0.0 if v is None else float(np.sqrt(np.mean(np.square(v))))  # given offsets: their rms


#: the search range of a tolerance, per unit of |omega| scale: sizes from 1e-15 to these (unit)
_SEARCH_MAX = {tol.key: tol.search_max for tol in tolerances()}


#: relative agreement of the quadratic stand-in with the budget at every checked size (else the budget is used)
_QUADRATIC_RTOL = 1e-9


def _quadratic(total, base, grid):
    """``total`` as the square root of a quadratic in the size, checked, or None where that does not hold.

    Each row of the linearised budget is linear in a source's size (its offsets) or in its square (its
    covariance), so the total's square is ``a + b s + c s**2``: fitted from the budgets at 0 (``base``), half
    the size where the source alone would match the rest, and that size; then checked against the budget at
    every sixth size of the search ``grid`` (11 sizes over its whole range) to ``_QUADRATIC_RTOL``. A source
    whose budget is not of that form (a nonlinear row) fails the check, and the search uses the budget itself.
    """
    q0, s_max = base * base, float(grid[-1])
    top = total(s_max)
    if not (base > 0 and np.isfinite(top) and top > base):
        return None
    s1 = min(s_max, s_max * math.sqrt(q0 / (top * top - q0)))
    q1, q2 = total(0.5 * s1) ** 2, total(s1) ** 2
    c = 2.0 * (q2 - 2.0 * q1 + q0) / (s1 * s1)
    b = (q2 - q0) / s1 - c * s1

    def quick(s):
        return math.sqrt(max(q0 + b * s + c * s * s, 0.0))

    checks = grid[::6]  # its last is s_max
    if all(abs(quick(s) - t) <= _QUADRATIC_RTOL * t for s, t in zip(checks, [*map(total, checks[:-1]), top])):
        return quick
    return None


def _growth_sizes(total, base, grid, source, unit):
    """The sizes at which ``total`` (a size -> total rms function) reaches each growth of :data:`GROWTH` times
    ``base``, searched on ``grid`` then by Brent's method (None for a growth not reached on the grid)."""
    from scipy.optimize import brentq

    vals = np.array([total(s) for s in grid]) / base
    sizes = {}
    for g in GROWTH:
        hit = np.flatnonzero(vals >= g)
        if not hit.size:
            sizes[g] = None
            continue
        k = int(hit[0])
        lo, hi = (grid[k - 1], grid[k]) if k > 0 else (grid[0] * 1e-3, grid[0])
        while total(lo) / base >= g:  # grown already at the search's smallest size: look further down
            if lo < 1e-280:
                raise InputError("averaging", f"at this averaging time the white noise is so small that a {source} "
                                 f"of {lo:.3g} {unit} already grows the error by {g:g}; no tolerance is defined "
                                 "(give a shorter averaging time)")
            lo, hi = lo * 1e-3, lo
        sizes[g] = math.exp(brentq(lambda ls: total(math.exp(ls)) / base - g, math.log(lo), math.log(hi), xtol=1e-10))
    return sizes


def _tolerance(array, errors, omega, alpha, est, T, dt, source, seed, members):
    label, unit, _ = TOLERANCE_SOURCES[source]
    base_err = _with_size(errors, source, 0.0)

    def exact(s):
        return budget(array, omega, _with_size(errors, source, s), alpha=alpha, estimator=est, duration=T,
                      dt=dt).total_rms

    base = exact(0.0)
    cur = _current(errors, source)
    grid = np.geomspace(1e-15, _SEARCH_MAX[source], 61)
    total = _quadratic(exact, base, grid) or exact
    sizes = _growth_sizes(total, base, grid, source, unit)
    if total is not exact and any(s is not None and abs(exact(s) / base - g) > _QUADRATIC_RTOL * g
                                  for g, s in sizes.items()):  # the stand-in missed between its checks
        total = exact
        sizes = _growth_sizes(total, base, grid, source, unit)
    mc_growth, mc_sizes = {}, {}
    ss = seed  # a SeedSequence: ensemble does not change it, so both runs draw the same numbers
    e0 = ensemble(array, omega, base_err, members, alpha=alpha, duration=T, estimator=est, seed=ss).error
    q0 = np.sum(e0**2, axis=1)
    for g in GROWTH:
        if sizes[g] is None:
            continue
        e1 = ensemble(array, omega, _with_size(errors, source, sizes[g]), members, alpha=alpha, duration=T,
                      estimator=est, seed=ss).error
        q1 = np.sum(e1**2, axis=1)
        r2 = q1.mean() / q0.mean()
        # paired delta method for the ratio of the two mean squares, then for its square root
        z = q1 / q1.mean() - q0 / q0.mean()
        sd = float(math.sqrt(r2) * 0.5 * z.std(ddof=1) / math.sqrt(members))
        mc_growth[g] = (float(math.sqrt(r2)), sd)
        mc_sizes[g] = float(sizes[g] * math.sqrt((g**2 - 1) / (r2 - 1))) if r2 > 1 else None
    curve = (np.empty(0), np.empty(0))
    if sizes[GROWTH[-1]] is not None:
        xs = np.geomspace(sizes[GROWTH[-1]] / 1e3, sizes[GROWTH[-1]] * 10, CURVE_POINTS)
        curve = (xs, np.array([total(x) for x in xs]) / base)
    return Tolerance(source, label, unit, cur, base, exact(cur) / base, sizes, mc_growth, mc_sizes, curve)


# ---------------------------------------------------------------------------------------------- geometry
def _geometry(array, errors, omega, est, dt, seed, members, optimise):
    from ..analysis.design import crb

    out = {"crb_rms": None, "linear_rms": None, "mc_rms": None, "efficiency_linear": None, "efficiency_mc": None,
           "layouts": [], "optimal": None, "rms_average": None, "optimal_rms_average": None, "gain": None,
           "sphere_radius": None, "note": ""}
    if errors.noise is None or not np.any(np.asarray(errors.noise) > 0):
        out["note"] = "no white noise: the Cramer-Rao bound is for white noise only"
        return out
    noise_only = SensorErrors(noise=errors.noise)
    sigma = np.broadcast_to(np.asarray(errors.noise, float), (array.n_elements,))
    b = crb(array, omega, sigma)
    lin = budget(array, omega, noise_only, estimator=est, dt=dt)
    e = ensemble(array, omega, noise_only, members, estimator=est, seed=seed).error
    mc_rms = float(np.sqrt(np.trace(np.cov(e.T))))
    out.update(crb_rms=b.rms_omega, linear_rms=lin.total_rms, mc_rms=mc_rms,
               efficiency_linear=(b.rms_omega / lin.total_rms) ** 2, efficiency_mc=(b.rms_omega / mc_rms) ** 2)
    sig1 = float(np.sqrt(np.mean(sigma**2)))  # the design's sigma (one per element; their rms if they differ)
    if not np.allclose(sigma, sig1, rtol=1e-12):
        out["note"] = (f"the elements' white noise differs ({sigma.min():.3g} to {sigma.max():.3g} m/s^2): the layouts "
                       f"and the optimal array are compared at their rms, {sig1:.3g} m/s^2")
    from ..analysis.design import compare_layouts

    rows = compare_layouts(array, sigma=sig1, w=float(np.linalg.norm(omega)), omega="average")
    out["layouts"] = [{"name": r.name, "n_sensors": r.n_sensors, "n_elements": r.n_elements,
                       "rms_bound_rad_s": r.rms_bound_rad_s, "ratio_to_array": r.gain} for r in rows]
    if optimise:
        from ..analysis.design import optimal_like

        o = optimal_like(array, sig1, w=float(np.linalg.norm(omega)), omega="average", seed=0)
        out.update(optimal=o.design, gain=o.gain, rms_average=o.rms_array, optimal_rms_average=o.rms_design,
                   sphere_radius=o.radius)
    return out


# ------------------------------------------------------------------------------------------------ assess
def assess(array, motion, errors, duration=2000.0, dt=0.25, estimator="rotated", prior="self", seed=0, mc=False,
           full_scale=None, rates=None, members=_MEMBERS, optimise=True, compare=None, compare_runs=COMPARE_RUNS,
           compare_duration=None, progress=False, averaging=None):
    """Assess a design: every section of the error-budget report (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
        Its omega and alpha at t = 0 set the configured point (``|omega| > 0``).
    errors : errbudget.SensorErrors
    duration, dt : float
        The run, s: the bias rows of the budget are taken at ``duration``; the Allan
        budget and the simulated run use ``dt``.
    estimator : str
        A name of :data:`errbudget.estimation.protocol.METHODS`.
    prior : str or errbudget.estimation.priors.GyroPrior or errbudget.model.gyro.Gyroscope
        The simulated run's prior (a Gyroscope: the ``'hybrid'`` estimator's).
    seed : int
        Fixes every Monte Carlo (:func:`errbudget._validate.as_seed`).
    mc : bool
        Also simulate the configured run and compare its Allan deviation with the budget.
    full_scale : float, optional
        The accelerometers' range, m/s^2 (``|reading| <= full_scale``).
    rates : array_like, optional
        The ``|omega|`` grid of the window, rad/s, shape (k,), k >= 1, each in
        :data:`errbudget.model.motion.OMEGA_RANGE` (> 0: the centripetal estimators do not
        observe omega at rest); default 25 points from 1e-4 to 1e2.
    members : int
        Monte-Carlo members per point (>= 100).
    optimise : bool
        Also find the optimal array (:func:`errbudget.analysis.design.optimal_like`, with cvxpy).
    compare : sequence of str or 'all', optional
        Estimators to compare on simulated runs (``estimators``); ``'all'`` is
        :data:`COMPARE_ALL` and ``'hybrid'`` with a Gyroscope prior. The configured
        estimator is always among them. Default: none for a W-estimator, ``'all'`` for a
        filter.
    compare_runs : int
        Runs per estimator and rate (>= 2).
    compare_duration : float, optional
        Of each run, s (default the configured duration, at most :data:`COMPARE_DURATION`).
    progress : bool
        A progress bar over the comparison's runs.
    averaging : float, optional
        The averaging time at which the usable window and the tolerances are judged, s
        (default :data:`AVERAGING`, 1 s; at least ``dt``): the readings' white noise
        averaged over it (:func:`~errbudget.experiments.white_noise.averaged`), the systematic
        errors not. So they do not depend on the sample rate, only on the bandwidth
        (``1/(2 averaging)`` for a boxcar).

    Returns
    -------
    Assessment

    Raises
    ------
    ValueError
        ``motion``: ``|omega| = 0`` at t = 0 (no rate to assess); ``rates``: a rate of 0 or
        outside the range; ``errors``: velocity quantisation its only source (see Notes);
        ``array``: not observable (the budget's reason); the other parameters as their
        functions.

    Notes
    -----
    Velocity quantisation (``errors.quantisation``) is in the budget and the Allan budget
    (at ``dt``) and in the simulated runs, but left out of the window and the tolerances:
    their Monte Carlo draws one instant (:func:`errbudget.analysis.ensemble.ensemble`), and
    one sample of quantisation needs a sample interval. The report's warnings say so.
    """
    check_array(array)
    if not isinstance(motion, Motion):
        raise InputTypeError("motion", f"expected a Motion, got {type(motion).__name__}")
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected a SensorErrors, got {type(errors).__name__}")
    T = as_nonnegative(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    mc = as_bool(mc, "mc")
    optimise = as_bool(optimise, "optimise")
    members = as_int(members, "members", minimum=100)
    as_seed(seed)
    fs = None if full_scale is None else as_positive(full_scale, "full_scale", "m/s^2")
    rates = None if rates is None else _check_rates(rates)
    omega, alpha, w0 = _configured_point(motion)
    est_obj = get_estimator(estimator)
    filt = est_obj.is_filter
    lin_est = LINEAR_ESTIMATOR if filt else estimator
    gyroscope = prior if isinstance(prior, Gyroscope) else None
    names = _compare_names(compare, est_obj.name, filt, gyroscope)
    compare_runs = as_int(compare_runs, "compare_runs", minimum=2)
    c_dur = min(T, COMPARE_DURATION) if compare_duration is None else as_positive(compare_duration,
                                                                                   "compare_duration", "s")
    errors_1 = per_sample(errors, array, dt)  # the ensemble's form of a density (budgets agree: same sigma)
    tau = max(as_positive(averaging, "averaging", "s") if averaging is not None else AVERAGING, dt)
    errors_tau, quantised = _instant_errors(errors, array, dt, tau)
    opt = _Options(T, dt, tau, mc, optimise, members, fs, rates, estimator, est_obj.name, filt, lin_est, prior,
                   gyroscope, names, compare_runs, c_dur, progress)
    ss = np.random.SeedSequence(seed if isinstance(seed, int) else 0)
    s_window, s_tol, s_geo, s_run = ss.spawn(4)
    rec, b, gyro, summary = _configured_run(array, motion, errors, omega, alpha, opt, s_run)
    rel = b.total_rms / w0
    with warnings.catch_warnings():  # the studies go past validity on purpose: what they find is their result
        warnings.simplefilter("ignore")
        win = rate_window(array, errors_tau, omega, alpha, lin_est, T, tau, fs, s_window, members, rates)
        tols = [_tolerance(array, errors_tau, omega, alpha, lin_est, T, tau, src, child, members)
                for src, child in zip(TOLERANCE_SOURCES, s_tol.spawn(len(TOLERANCE_SOURCES)))]
        geo = _geometry(array, errors_1, omega, lin_est, dt, s_geo, members, optimise)
    comparison, hybrid = _compared(array, motion, errors, opt, s_run)
    own = _own_warnings(rel, win, tols, summary, errors, gyro, w0,
                        flips_told=any(issubclass(r.category, SignFlipWarning) for r in rec))
    settings = {"duration": T, "dt": dt, "averaging": tau, "estimator": est_obj.name, "linear_estimator": lin_est,
                "prior": _prior_text(prior), "seed": seed, "mc": mc, "full_scale": fs, "compare": list(names)}
    atom = None
    if errors.atom_head is not None and errors.atom_head.atoms is not None:  # the heads set a window of rates
        from ..analysis.usable_window import usable_window

        atom = usable_window(array, errors, omega, dt, lin_est)
    return Assessment(array, motion, errors, settings, omega, alpha, b, rel, summary, gyro, win, tols, geo,
                      comparison, hybrid, _assessment_warnings(own, rec, hybrid, quantised, opt), atom)


@dataclass(frozen=True)
class _Options:
    """The settings of one :func:`assess`, checked (one record for its helpers)."""

    T: float  # the run's duration, s
    dt: float  # s
    tau: float  # the averaging time of the window and the tolerances, s
    mc: bool
    optimise: bool
    members: int
    full_scale: float | None
    rates: np.ndarray | None
    estimator: object  # as given (the simulated run's)
    name: str  # the configured estimator's name
    filt: bool  # it is a filter
    lin_est: str  # the W-estimator of the linearised sections
    prior: object
    gyroscope: Gyroscope | None
    names: tuple  # the comparison's estimators
    compare_runs: int
    compare_duration: float  # s
    progress: bool


def _configured_point(motion):
    """omega and alpha at t = 0 (rad/s, rad/s^2) and ``|omega|``, refused at rest (naming ``motion``)."""
    w, a = motion.sample([0.0])
    omega, alpha = np.asarray(w[0], float), np.asarray(a[0], float)
    w0 = float(np.linalg.norm(omega))
    if not w0 > 0:
        raise InputError("motion", "|omega| = 0 at t = 0; the report assesses a rotating array (the centripetal "
                         "estimators do not observe omega at rest): give a rate")
    return omega, alpha, w0


def _instant_errors(errors, array, dt, tau):
    """The errors of the window and the tolerances (at the bandwidth of ``tau``, quantisation left out: see
    :func:`assess`), and whether quantisation was left out."""
    errors_tau = averaged(errors, array, dt, tau)  # the window and the tolerances: at the stated bandwidth
    quantised = errors.quantisation is not None and bool(np.any(np.asarray(errors.quantisation.size) > 0))
    if quantised:  # one instant has no sample interval: the ensemble cannot draw quantisation (see Notes)
        errors_tau = errors_tau.replace(quantisation=None)
        if not list(errors_tau.active_sources()):
            raise InputError("errors", "velocity quantisation is the only error source, and the report's error "
                             "against |omega| and tolerances draw the readings at one instant, where one sample of "
                             "it needs a sample interval: add another source, or use errbudget.allan_budget or "
                             "errbudget.simulate")
    return errors_tau, quantised


def _configured_run(array, motion, errors, omega, alpha, opt, s_run):
    """The configured point's budget, emulated gyroscope and simulated run, with the warnings they raised.

    Returns (warnings recorded, Budget, GyroscopeSection, run summary).
    """
    from ..analysis.simulation import simulate

    T, dt, lin_est, prior = opt.T, opt.dt, opt.lin_est, opt.prior
    with warnings.catch_warnings(record=True) as rec:  # the configured point's warnings are the report's
        warnings.simplefilter("always")
        try:
            b = budget(array, omega, errors, alpha=alpha, estimator=lin_est, duration=T, dt=dt)
        except ValueError as e:  # the budget's omega is the motion's at t = 0 here
            if not (is_labelled(e) and e.parameter == "omega"):
                raise
            raise InputError("motion", f"at t = 0, {e.message}") from None
        allan = allan_budget(array, errors, omega, estimator=lin_est, dt=dt)
        gyro = GyroscopeSection(allan, allan.datasheet(0, "given", "axis"), allan.datasheet(0, "given", "total"))
        seed_run = int(s_run.generate_state(1)[0])
        if opt.mc:  # the Allan budget's check: a run of its estimator (the configured one, or LINEAR_ESTIMATOR)
            from ..analysis.stability import stability_run

            st = stability_run(array, motion, errors, max(T, 3 * dt), dt, estimator=lin_est, prior=prior,
                               seed=seed_run)
            gyro.run = st
            # the run against the budget of its own static draw (the design's budget is their expectation)
            own = allan if not _has_static(errors) else allan_budget(array, errors, omega, estimator=lin_est, dt=dt,
                                                                      seed=seed_run, n_directions=1)
            gyro.comparison = compare_with_run(own, st.adev, which="total")
            summary = {"samples": st.samples, "of_samples": st.samples, "mean_error_norm": st.mean_error_norm,
                       "rms_error": None, "sign_flips": st.sign_flips}
        if not opt.mc or opt.filt:  # the configured run: its first RUN_SAMPLES samples (the whole run with mc)
            n_all = max(int(round(T / dt)), 3)
            n = n_all if opt.mc else min(n_all, RUN_SAMPLES)
            s = simulate(array, motion, errors, duration=n * dt, dt=dt, estimator=opt.estimator, prior=prior,
                         seed=seed_run).summary()
            summary = {"samples": n, "of_samples": n_all, "mean_error_norm": s["mean_error_norm"],
                       "rms_error": s["rms_error"], "sign_flips": s["sign_flips"]}
    return rec, b, gyro, summary


def _compared(array, motion, errors, opt, s_run):
    """The estimators compared and the hybrid's Allan deviation (None each when not asked for)."""
    comparison = hybrid = None
    names, T, dt, gyroscope = opt.names, opt.T, opt.dt, opt.gyroscope
    if names:
        seed_cmp = int(s_run.spawn(1)[0].generate_state(1)[0])
        comparison = compare_estimators(array, motion, errors, names, runs=opt.compare_runs,
                                        duration=opt.compare_duration, dt=dt, prior=opt.prior, gyroscope=gyroscope,
                                        seed=seed_cmp, progress=opt.progress)
        if any(get_estimator(n).needs_gyroscope for n in names):
            hybrid = hybrid_allan(array, motion, errors, gyroscope, max(T, 16 * dt), dt, seed=seed_cmp)
    return comparison, hybrid


def _assessment_warnings(own, rec, hybrid, quantised, opt):
    """The report's warnings: its own (``own``, and those of the hybrid, quantisation and a filter), then those
    recorded (``rec``, each message once)."""
    caught = []
    seen = set()
    for r in rec:
        msg = " ".join(str(r.message).split())
        if msg not in seen:
            seen.add(msg)
            caught.append((r.category.__name__, msg))
    if hybrid is not None and np.any(hybrid.ratio > HYBRID_LIMIT):
        k = int(np.argmax(hybrid.ratio))
        own.append(("hybrid", f"the hybrid's Allan deviation exceeds {HYBRID_LIMIT:g} times the lower of the "
                    f"gyroscope's and the array's alone at {int(np.sum(hybrid.ratio > HYBRID_LIMIT))} of "
                    f"{len(hybrid.tau)} taus (worst {hybrid.ratio[k]:.3g} at tau = {hybrid.tau[k]:g} s): where the "
                    "array's information is weak the filter keeps refining its estimate of the gyroscope's constant "
                    "bias, and the Allan deviation sees those changes but not the constant bias of the gyroscope "
                    "alone, which the hybrid removes; and the filter's blend of the gyroscope with the integrated "
                    "angular acceleration, best sample by sample, adds to the error at long tau (their mean errors "
                    "are in 'Estimators compared')"))
    if quantised:
        own.append(("quantisation", "velocity quantisation is in the budget, the emulated gyroscope's Allan budget "
                    f"(one sample at dt = {opt.dt:g} s) and the simulated runs, but left out of the error against "
                    "|omega| and the tolerances: their Monte Carlo draws the readings at one instant, and one sample "
                    "of quantisation needs a sample interval"))
    if opt.filt:
        own.insert(0, ("filter", f"the configured estimator {opt.name!r} is a filter, whose error is that of a "
                       "time series: the budget, the emulated gyroscope's Allan budget, the error against |omega|, "
                       f"the tolerances and the geometry are those of the paper's estimator {opt.lin_est!r} on the "
                       "same readings; the filter itself is in the simulated run and in 'Estimators compared'"))
    return own + caught


def _check_rates(rates):
    """The window's ``|omega|`` grid: shape (k,), k >= 1, each in :data:`OMEGA_RANGE` (rad/s)."""
    r = as_array(rates, "rates", ndim=1)
    if not r.size:
        raise InputError("rates", "expected at least one |omega|, got none")
    lo, hi = OMEGA_RANGE
    bad = (r < lo) | (r > hi)
    if np.any(bad):
        x = float(r[np.flatnonzero(bad)[0]])
        why = " (the centripetal estimators do not observe omega at rest)" if x == 0 else ""
        raise InputError("rates", f"expected each |omega| in [{lo:g}, {hi:g}] rad/s{why}, got {x:g}")
    return r


def _has_static(errors):
    """The errors have a static source (or a turn-on bias): a run's draw differs from the design's expectation."""
    return any(src.kind == "static" or src.name == "turn_on_bias" for src in errors.active_sources())


def _prior_text(prior):
    if isinstance(prior, str):
        return prior
    if isinstance(prior, Gyroscope):
        return prior.describe()
    return f"gyro (sigma {prior.sigma:g} rad/s)"


def _compare_names(compare, configured, filt, gyroscope):
    """The estimators of the comparison (see :func:`assess`), the configured one first."""
    if compare is None:
        if not filt:
            return ()
        compare = "all"
    if isinstance(compare, str):
        if compare != "all":
            raise InputError("compare", f"expected 'all' or a list of estimator names, got {compare!r}")
        compare = COMPARE_ALL + (("hybrid",) if gyroscope is not None else ())
    names = [configured]
    for n in compare:
        if not isinstance(n, str):
            raise InputTypeError("compare", f"expected estimator names, got {type(n).__name__}")
        n = get_estimator(n).name
        if n not in names:
            names.append(n)
    gyro = [n for n in names if get_estimator(n).needs_gyroscope]
    if gyro and gyroscope is None:
        raise InputError("compare", f"{gyro[0]!r} fuses a classical gyroscope with the array; give the run a "
                         "Gyroscope as its prior ([gyroscope] section and prior = \"gyro\")")
    return tuple(names)


def _own_warnings(rel, win, tols, summary, errors, gyro, w0, flips_told=False):
    out = []
    k = int(np.argmin(np.abs(win.rates - w0)))
    r = win.ratio[k]
    if rel > DOUBTFUL or abs(r - 1) > AGREE:
        out.append(("linearisation", f"linearisation invalid at the configured |omega| = {w0:.3g} rad/s: the "
                    f"linearised rms error is {100 * rel:.3g} % of |omega| and the Monte Carlo's is {r:.3g} times "
                    f"the linearised one (first order needs < {100 * DOUBTFUL:g} % and agreement within "
                    f"{100 * AGREE:g} %); the budget's numbers do not describe the array there"))
    if win.window is None:
        why = (f"the linearisation fails below {win.linear_below:.3g} rad/s and the accelerometers leave their "
               f"range ({win.full_scale:.3g} m/s^2) above {win.range_above:.3g} rad/s" if win.full_scale else
               "the linearisation fails over the whole grid")
        out.append(("window", f"the usable window is empty: {why}; no rate is both in range and accurate"))
    elif not win.configured_in_window:
        lo, hi = win.window
        where = f"{lo:.3g} to {hi:.3g} rad/s" if math.isfinite(hi) else f"above {lo:.3g} rad/s (no range given)"
        out.append(("window", f"the configured |omega| = {w0:.3g} rad/s is outside the usable window, {where}"))
    for t in tols:
        if t.exceeded:
            out.append(("tolerance", f"{t.label} {t.current:.3g} {t.unit} exceeds its 10 % tolerance "
                        f"{t.sizes[GROWTH[0]]:.3g} {t.unit}: it alone raises the total by a factor "
                        f"{t.current_growth:.3g}"))
    if summary.get("sign_flips", 0) and not flips_told:  # (the simulator's own warning says it above 1 %)
        out.append(("sign flips", f"the simulated run has {summary['sign_flips']} sign flips in "
                    f"{summary['samples']} samples (omega_hat . omega < 0): the estimator lost track of omega's sign"))
    if errors.bias_instability is not None and (errors.bias is None or errors.bias.rate == 0):
        out.append(("drift", "the accelerometers' bias is given as a stability floor (bias instability, "
                    "flicker), not as a drift rate: the gyroscope's bias instability below is a floor that does not "
                    "grow with time, and no drift per day can be quoted from it"))
    return out
