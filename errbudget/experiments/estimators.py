"""Estimators compared on one design: error against |omega| from simulated runs, and the hybrid's Allan deviation.

The W-estimators' error at one instant is the ensemble's
(:func:`errbudget.analysis.ensemble.ensemble`), but a filter's error is that of a time
series: it depends on how long it has run and on the motion. So the estimators are
compared here on whole simulated runs of the design (its array, sensors and motion):

:func:`compare_estimators`
    For each rate of a grid (the motion at that ``|omega|``, :meth:`Motion.at_rate
    <errbudget.model.motion.Motion.at_rate>`) and each estimator, ``runs`` runs of
    ``duration`` s (run r: seed ``seed + r``, the same for every estimator and rate:
    common random numbers, so that differences between estimators are not sampling
    noise). The figure of merit is the error ``|omega_hat - omega|`` over the second
    half of each run (the first half lets the filters settle): its mean and rms,
    averaged over the runs, with standard errors over the runs. For ``'fused'`` also the
    Riccati steady state at each rate (a constant rotation about the motion's axis at
    t = 0, :func:`errbudget.estimation.fusion.steady_state`), and the comparison at
    equal memory (:class:`AveragedW`): on the same readings, W averaged over a trailing
    window and inverted by the paper's estimator given the true direction
    (:mod:`errbudget.experiments.averaging`), over the filter's time constant at each
    rate and over the window that is best at the configured rate (chosen on other runs,
    seeds ``seed + TUNE_OFFSET + r``, the same window then at every rate).
:func:`hybrid_allan`
    The Allan deviation (per axis: the square root of the mean of the components'
    Allan variances) of the error of a classical gyroscope alone, of the array alone (the
    ``'fused'`` filter) and of the ``'hybrid'`` filter that fuses them, over one run of
    the configured motion.

:func:`mean_errors` is the one home of the per-run figure of merit; the low-rate study
(:mod:`errbudget.experiments.low_rate`) uses it too.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_int, as_positive
from ..analysis.simulation import simulate
from ..estimation.hybrid import HybridEstimator
from ..estimation.registry import METHODS, get_estimator
from ..model.geometry import check_array
from ..model.gyro import Gyroscope
from ..model.motion import Motion
from ..model.sources import SensorErrors, element_white_sigma
from .averaging import TUNE_OFFSET, averaging_errors, filter_memory, window_grid
from .plan import Call, Plan

__all__ = ["AveragedW", "COMPARE_RATES", "EstimatorComparison", "HybridAllan", "compare_estimators", "compare_plan",
           "hybrid_allan", "mean_errors"]

#: the default rates of :func:`compare_estimators`, rad/s: 11 from 1e-4 to 10, half a decade apart
COMPARE_RATES = tuple(float(x) for x in np.geomspace(1e-4, 10.0, 11))


def mean_errors(array, motion, errors, estimator, prior, runs, duration, dt, seed):
    """The error of ``runs`` simulated runs over each one's second half.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
    errors : errbudget.SensorErrors
    estimator : str
    prior : str or errbudget.estimation.priors.GyroPrior or errbudget.model.gyro.Gyroscope
    runs : int
    duration, dt : float
        s.
    seed : int
        Run r is seeded ``seed + r``.

    Returns
    -------
    ndarray, shape (runs, 2)
        Per run: the mean of ``|omega_hat - omega|`` (rad/s) and the mean of its square
        ((rad/s)^2) over the run's second half. The runs' warnings are not raised (the
        comparison goes past the W-estimators' validity on purpose).
    """
    out = np.empty((runs, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for r in range(runs):
            res = simulate(array, motion, errors, duration, dt, estimator=estimator, prior=prior, seed=seed + r)
            e = np.linalg.norm(res.error, axis=1)[len(res.t) // 2:]
            out[r] = e.mean(), np.mean(e * e)
    return out


def _riccati(array, omega, errors, dt):
    """The fused filter's Riccati steady state at a constant ``omega``: per-component std (3,), rad/s."""
    from ..estimation.fusion import steady_state

    return steady_state(array, omega, element_white_sigma(errors, array, dt), dt).std


def _averaged_at_filter_window(array, motion, errors, omega, runs, duration, dt, seed, windows):
    """The averaged W of ``runs`` runs over ``windows`` and over the fused filter's time constant at the constant
    ``omega``: ``(time constant (s), errors (runs, len(windows) + 1, 2))`` (:func:`.averaging.averaging_errors`)."""
    tau = filter_memory(array, omega, errors, dt).time_constant
    return tau, averaging_errors(array, motion, errors, runs, duration, dt, seed, tuple(windows) + (tau,))[2]


def _averaged_scan(array, motion, errors, runs, duration, dt, seed, windows):
    """The averaged W of ``runs`` runs over ``windows``: errors (runs, len(windows), 2)."""
    return averaging_errors(array, motion, errors, runs, duration, dt, seed, windows)[2]


@dataclass
class AveragedW:
    """The fused filter's comparison at equal memory: W averaged over a trailing window, then inverted.

    On the runs of the comparison (the same readings), W is averaged over the trailing
    window (:func:`errbudget.experiments.averaging.moving_average`) and inverted by the
    paper's ``'rotated'`` estimator given the true direction (prior ``'true'``: the
    averaging at its best); mean and rms over each run's second half, as the estimators.

    Attributes
    ----------
    filter_window : ndarray, shape (k,)
        The fused filter's effective window at each rate, its steady-state time constant
        ``dt / (1 - rho)`` at a constant rotation about the motion's axis
        (:func:`errbudget.experiments.averaging.filter_memory`), s.
    filter_mean, filter_se, filter_rms : ndarray, shape (k,)
        W averaged over it: the mean error, its standard error over the runs, the rms, rad/s.
    tuned_window : float
        The window of least mean error at the configured rate, chosen on as many other
        runs (seeds ``seed + TUNE_OFFSET + r``) among :attr:`scan_windows`, s.
    tuned_mean, tuned_se, tuned_rms : ndarray, shape (k,)
        W averaged over it at every rate (the same window), rad/s.
    scan_windows : ndarray, shape (m,)
        The windows scanned, s (:func:`errbudget.experiments.averaging.window_grid`).
    scan_mean : ndarray, shape (m,)
        Their mean errors on the tuning runs at the configured rate, rad/s.
    tune_seed : int
        The first tuning run's seed.
    """

    filter_window: np.ndarray
    filter_mean: np.ndarray
    filter_se: np.ndarray
    filter_rms: np.ndarray
    tuned_window: float
    tuned_mean: np.ndarray
    tuned_se: np.ndarray
    tuned_rms: np.ndarray
    scan_windows: np.ndarray
    scan_mean: np.ndarray
    tune_seed: int


@dataclass
class EstimatorComparison:
    """Estimators on simulated runs of one design, against ``|omega|`` (:func:`compare_estimators`).

    Attributes
    ----------
    rates : ndarray, shape (k,)
        ``|omega|``, rad/s.
    estimators : tuple of str
        Their names (the configured prior for all but ``'hybrid'``, whose prior is the gyroscope).
    mean_error, mean_error_se : dict
        ``name -> ndarray (k,)``: the mean of ``|omega_hat - omega|`` over the runs' second
        halves, averaged over the runs, and its standard error over the runs, rad/s.
    rms_error : dict
        ``name -> ndarray (k,)``: the rms of ``|omega_hat - omega|`` over the same samples, rad/s.
    riccati_rms : ndarray, shape (k,) or None
        The fused filter's Riccati steady state, ``sqrt(tr P)`` at a constant rotation about
        the motion's axis at t = 0 (rad/s); None when ``'fused'`` is not compared.
    configured : float
        The design's ``|omega|`` at t = 0, rad/s (one of ``rates``).
    settings : dict
        ``runs``, ``duration``, ``dt`` (s), ``prior`` (text), ``seed``, ``motion`` (text).
    averaging : AveragedW or None
        The comparison at equal memory; None when ``'fused'`` is not compared.
    """

    rates: np.ndarray
    estimators: tuple
    mean_error: dict
    mean_error_se: dict
    rms_error: dict
    riccati_rms: np.ndarray | None
    configured: float
    settings: dict = field(default_factory=dict)
    averaging: AveragedW | None = None

    def factor(self, name, against):
        """``against``'s mean error over ``name``'s, per rate (> 1: ``name`` is better).

        Parameters
        ----------
        name, against : str
            Two of :attr:`estimators`.

        Returns
        -------
        ndarray, shape (k,)
        """
        for n in (name, against):
            if n not in self.mean_error:
                raise InputError("estimator", f"{n!r} is not compared; expected one of {', '.join(self.estimators)}")
        return self.mean_error[against] / self.mean_error[name]

    def best(self):
        """The estimator of least mean error at each rate.

        Returns
        -------
        list of str, length k
        """
        table = np.array([self.mean_error[n] for n in self.estimators])
        return [self.estimators[i] for i in np.argmin(table, axis=0)]


def compare_plan(array, motion, errors, estimators, rates=None, runs=8, duration=2000.0, dt=0.25, prior="self",
                 gyroscope=None, seed=0):
    """:func:`compare_estimators` as a :class:`~errbudget.experiments.plan.Plan` (one call per estimator and rate).

    Parameters
    ----------
    array, motion, errors, estimators, rates, runs, duration, dt, prior, gyroscope, seed
        As :func:`compare_estimators`.

    Returns
    -------
    Plan
    """
    check_array(array)
    if not isinstance(motion, Motion):
        raise InputTypeError("motion", f"expected a Motion, got {type(motion).__name__}")
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected a SensorErrors, got {type(errors).__name__}")
    if isinstance(estimators, str) or not len(estimators):
        raise InputError("estimators", "expected a non-empty list of estimator names")
    names = []
    for n in estimators:
        get_estimator(n)  # names an unknown one
        if n not in METHODS:
            raise InputError("estimators", f"expected names of estimators, got {n!r}")
        if n not in names:
            names.append(n)
    gyro = [n for n in names if get_estimator(n).needs_gyroscope]
    if gyro and not isinstance(gyroscope, Gyroscope):
        raise InputError("gyroscope", f"the {gyro[0]!r} estimator fuses a classical gyroscope with the array; give a "
                         "Gyroscope")
    runs = as_int(runs, "runs", minimum=2)
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    if duration / dt < 4:
        raise InputError("duration", f"{duration:g} s is fewer than 4 samples at dt = {dt:g} s")
    motion.check_duration(duration)
    w0 = float(np.linalg.norm(motion.sample([0.0])[0][0]))
    grid = np.asarray(COMPARE_RATES if rates is None else rates, float)
    if grid.ndim != 1 or not grid.size or not np.all(np.isfinite(grid)) or np.any(grid <= 0):
        raise InputError("rates", "expected a non-empty list of positive rates (rad/s)")
    grid = np.unique(np.append(grid, w0)) if w0 > 0 else np.unique(grid)
    motions = [motion.at_rate(float(w)) for w in grid]
    calls = [Call(mean_errors, dict(array=array, motion=m, errors=errors, estimator=n,
                                    prior=gyroscope if n in gyro else prior, runs=runs, duration=duration,
                                    dt=dt, seed=seed))
             for n in names for m in motions]
    axis = motion.sample([0.0])[0][0]
    axis = axis / w0 if w0 > 0 else np.ones(3) / np.sqrt(3)
    scan = window_grid(duration, dt)
    tune_seed = seed + TUNE_OFFSET
    i0 = int(np.argmin(np.abs(grid - w0)))
    steady = any(get_estimator(n).linearisation == "steady_state" for n in names)  # the fused filter's analyses
    if steady:
        calls += [Call(_riccati, dict(array=array, omega=axis * float(w), errors=errors, dt=dt)) for w in grid]
        calls += [Call(_averaged_at_filter_window, dict(array=array, motion=m, errors=errors, omega=axis * float(w),
                                                        runs=runs, duration=duration, dt=dt, seed=seed,
                                                        windows=tuple(scan)))
                  for m, w in zip(motions, grid)]
        calls.append(Call(_averaged_scan, dict(array=array, motion=motions[i0], errors=errors, runs=runs,
                                               duration=duration, dt=dt, seed=tune_seed, windows=tuple(scan))))
    settings = {"runs": runs, "duration": duration, "dt": dt, "seed": seed, "motion": repr(motion),
                "prior": prior if isinstance(prior, str) else repr(prior)}

    def assemble(results):
        k = len(grid)
        mean, se, rms = {}, {}, {}
        for i, n in enumerate(names):
            block = np.array(results[i * k:(i + 1) * k])  # (k, runs, 2)
            mean[n] = block[:, :, 0].mean(axis=1)
            se[n] = block[:, :, 0].std(axis=1, ddof=1) / np.sqrt(runs)
            rms[n] = np.sqrt(block[:, :, 1].mean(axis=1))
        ric = avg = None
        if steady:
            rest = results[len(names) * k:]
            ric = np.array([float(np.sqrt(np.sum(s**2))) for s in rest[:k]])
            taus = np.array([r[0] for r in rest[k:2 * k]])
            block = np.array([r[1] for r in rest[k:2 * k]])  # (k, runs, m + 1, 2)
            tuning = np.asarray(rest[2 * k])  # (runs, m, 2)
            scan_mean = tuning[:, :, 0].mean(axis=0)
            j = int(np.argmin(scan_mean))

            def ms(b):
                return b[:, :, 0].mean(axis=1), b[:, :, 0].std(axis=1, ddof=1) / np.sqrt(runs), \
                    np.sqrt(b[:, :, 1].mean(axis=1))

            fm, fs, fr = ms(block[:, :, -1])
            tm, ts, tr = ms(block[:, :, j])
            avg = AveragedW(taus, fm, fs, fr, float(scan[j]), tm, ts, tr, scan, scan_mean, tune_seed)
        return EstimatorComparison(grid, tuple(names), mean, se, rms, ric, w0, settings, avg)

    return Plan("estimators", calls, assemble)


def compare_estimators(array, motion, errors, estimators, rates=None, runs=8, duration=2000.0, dt=0.25,
                       prior="self", gyroscope=None, seed=0, progress=False):
    """Error against ``|omega|`` of several estimators on simulated runs of one design (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
        Set to each rate by :meth:`~errbudget.model.motion.Motion.at_rate`.
    errors : errbudget.SensorErrors
    estimators : sequence of str
        Names of :data:`errbudget.estimation.protocol.METHODS` (repeats dropped).
    rates : array_like, optional
        ``|omega|``, rad/s (default :data:`COMPARE_RATES`); the motion's own rate at t = 0
        is added.
    runs : int
        Runs per estimator and rate (>= 2).
    duration, dt : float
        Of each run, s (at least 4 samples).
    prior : str or errbudget.estimation.priors.GyroPrior or errbudget.model.gyro.Gyroscope
        The runs' prior (all estimators but ``'hybrid'``).
    gyroscope : errbudget.model.gyro.Gyroscope, optional
        The ``'hybrid'`` estimator's gyroscope (required with it).
    seed : int
    progress : bool
        A progress bar over the calls.

    Returns
    -------
    EstimatorComparison

    Raises
    ------
    ValueError
        An unknown estimator, an empty list, ``'hybrid'`` without a gyroscope, bad rates,
        runs, duration or dt (each named), a motion without a rate to set.
    """
    return compare_plan(array, motion, errors, estimators, rates, runs, duration, dt, prior, gyroscope,
                        seed).run(progress)


@dataclass
class HybridAllan:
    """The Allan deviation of a gyroscope alone, the array alone and the hybrid (:func:`hybrid_allan`).

    Attributes
    ----------
    tau : ndarray, shape (k,)
        Octave averaging times, s.
    gyro, array, hybrid : ndarray, shape (k,)
        Per-axis Allan deviation of the error, rad/s: the gyroscope's readings, the
        ``'fused'`` filter's estimate, the ``'hybrid'`` filter's.
    rate : float
        ``|omega|`` at t = 0, rad/s.
    gyroscope : errbudget.model.gyro.Gyroscope
    settings : dict
        ``duration``, ``dt`` (s), ``seed``, ``samples``, ``motion`` (text).
    """

    tau: np.ndarray
    gyro: np.ndarray
    array: np.ndarray
    hybrid: np.ndarray
    rate: float
    gyroscope: Gyroscope
    settings: dict = field(default_factory=dict)

    @property
    def lower(self):
        """The lower of the gyroscope's and the array's deviation at each tau, rad/s."""
        return np.minimum(self.gyro, self.array)

    @property
    def ratio(self):
        """The hybrid's deviation over :attr:`lower`, per tau."""
        return self.hybrid / self.lower

    @property
    def crossings(self):
        """Indices ``i`` such that the gyroscope's and the array's curves cross between ``tau[i]`` and ``tau[i+1]``."""
        return np.flatnonzero(np.diff(np.sign(self.gyro - self.array)) != 0)

    def below_both_at_crossings(self):
        """Whether the hybrid is below both curves at the taus on either side of every crossing.

        Returns
        -------
        bool or None
            None when the curves do not cross.
        """
        c = self.crossings
        if not c.size:
            return None
        near = np.unique(np.concatenate([c, c + 1]))
        return bool(np.all(self.hybrid[near] < self.lower[near]))


def _axis_adev(err, dt, m):
    from ..analysis.allan import oadev

    a = oadev(err, dt, taus=m * dt)
    return a.tau, np.sqrt(np.mean(np.asarray(a.dev, float) ** 2, axis=1))


def hybrid_allan(array, motion, errors, gyroscope, duration, dt, seed=0, turn_on_bias=None):
    """Allan deviation of the gyroscope alone, the array alone (``'fused'``) and the hybrid, over one run.

    The hybrid and the array alone are simulated with the same seed (the same array
    readings); the gyroscope alone is its error series ``g - omega`` drawn with the
    same figures (:meth:`~errbudget.model.gyro.Gyroscope.stream`, seeded from ``seed``).

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
    errors : errbudget.SensorErrors
    gyroscope : errbudget.model.gyro.Gyroscope
    duration, dt : float
        s (at least 16 samples).
    seed : int
    turn_on_bias : float, optional
        The hybrid filter's initial standard deviation of the gyroscope's constant bias,
        rad/s (:class:`~errbudget.estimation.protocol.HybridEstimator`; default from the
        gyroscope's figures).

    Returns
    -------
    HybridAllan
    """
    if not isinstance(gyroscope, Gyroscope):
        raise InputTypeError("gyroscope", f"expected a Gyroscope, got {type(gyroscope).__name__}")
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    n = int(round(duration / dt))
    if n < 16:
        raise InputError("duration", f"{duration:g} s is {n} samples at dt = {dt:g} s; the Allan deviation needs 16")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hyb = simulate(array, motion, errors, duration, dt, estimator=HybridEstimator(turn_on_bias), prior=gyroscope,
                       seed=seed)
        fus = simulate(array, motion, errors, duration, dt, estimator="fused", seed=seed)
    n = len(fus.t)
    m = 2 ** np.arange(0, int(np.log2(n / 4)) + 1)
    gyro = gyroscope.stream(dt, np.random.default_rng(np.random.SeedSequence([seed, 952])))(0, n)
    tau, g = _axis_adev(gyro, dt, m)
    _, a = _axis_adev(fus.error, dt, m)
    _, h = _axis_adev(hyb.error, dt, m)
    w0 = float(np.linalg.norm(motion.sample([0.0])[0][0]))
    return HybridAllan(tau, g, a, h, w0, gyroscope, {"duration": duration, "dt": dt, "seed": seed, "samples": n,
                                                     "motion": repr(motion)})
