"""Error against |omega| at low rates: the paper's estimator, alpha integration alone, and the fused filter.

On the paper's layout and white noise (l = 1 m, 7.6e-5/sqrt(3) m/s^2 per component,
dt = 0.25 s), for each rate of a grid and each motion (a constant rotation along
(1,1,1)/sqrt(3), and the paper's random trajectory at that fixed |omega|), ``runs`` runs
of ``duration`` s each (run r: seed ``seed + r``) of each estimator:

``rotated``
    the paper's, with its self-contained prior (which loses the sign of omega at low
    rates, and then errs by about 2 |omega|);
``rotated_true``
    the same given the true direction for its sign (prior ``'true'``): the paper's
    estimator at its best;
``integrate``
    alpha integrated alone from the first sample's estimate;
``fused``
    the extended Kalman filter (:mod:`errbudget.estimation.fusion`).

The figure of merit is the mean of ``|omega_hat - omega|`` over the second half of each
run (the first half lets the filters settle), averaged over the runs, with its standard
error over the runs. :func:`low_rate_plan` also compares, on both motions, the fused
filter's own standard deviation with its Monte-Carlo error (the final error of
``mc_runs`` runs, :class:`LowRateResult`), and for the constant rotation with the Riccati
steady state (:func:`errbudget.estimation.fusion.steady_state`).

:func:`equal_memory_plan` compares the fused filter with averaging at equal memory
(:mod:`errbudget.experiments.averaging`): on the same runs, the paper's per-sample
estimator (prior ``'true'``) and W averaged over a window and then inverted by it
(prior ``'true'``), at 100 s, at the filter's effective window (its time constant) and
over a scan of windows; the best window of each motion and rate is chosen on other runs
(:class:`EqualMemoryResult`).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .._validate import as_int, as_positive
from ..analysis.simulation import simulate
from ..estimation.fusion import steady_state
from ..model.geometry import Array
from ..model.motion import ConstantRotation, paper_trajectory
from ..model.paper import PAPER_SIGMA
from ..model.sources import SensorErrors
from .averaging import TUNE_OFFSET, averaging_errors, filter_memory, window_grid
from .estimators import mean_errors
from .paper import call_text
from .plan import Call, Plan

__all__ = ["BOOTSTRAP", "ESTIMATORS", "EqualMemoryResult", "FIXED_WINDOW", "LowRateResult", "MOTIONS",
           "equal_memory", "equal_memory_plan", "low_rate", "low_rate_plan"]

#: the estimators compared: name -> (estimator, prior)
ESTIMATORS = {"rotated": ("rotated", "self"), "rotated_true": ("rotated", "true"), "integrate": ("integrate", "self"),
              "fused": ("fused", "self")}
#: the motions: a constant rotation along (1,1,1)/sqrt(3), the paper's trajectory at fixed |omega|
MOTIONS = ("constant", "paper")
DT = 0.25
#: bootstrap resamples for the standard error of the own-covariance check (the errors are not Gaussian at low rates)
BOOTSTRAP = 400
#: the fixed averaging window of the equal-memory comparison, s
FIXED_WINDOW = 100.0


def _motion(kind, rate):
    return ConstantRotation.paper(rate) if kind == "constant" else paper_trajectory(rate)


def _mean_errors(kind, rate, estimator, runs, duration, seed):
    """Mean |error| over the second half of each run, one per run, rad/s (:func:`.estimators.mean_errors`)."""
    est, prior = ESTIMATORS[estimator]
    return mean_errors(Array.paper(1.0), _motion(kind, rate), SensorErrors(noise=PAPER_SIGMA), est, prior, runs, duration,
                       DT, seed)[:, 0]


def _own_against_mc(kind, rate, runs, duration, seed):
    """The fused filter's own std against its Monte-Carlo error at the end of ``runs`` runs (see
    :class:`LowRateResult`): ``(consistency (3,), own_rms (3,), mc_rms (3,), sign_flips, riccati (3,),
    consistency_se (3,))``, rad/s; the Riccati steady state for the constant rotation only (NaN for the trajectory);
    the standard error of the consistency by a bootstrap over the runs (:data:`BOOTSTRAP` resamples, seeded)."""
    arr, m, err = Array.paper(1.0), _motion(kind, rate), SensorErrors(noise=PAPER_SIGMA)
    final, own = np.empty((runs, 3)), np.empty((runs, 3))
    flips = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for r in range(runs):
            res = simulate(arr, m, err, duration, DT, estimator="fused", seed=seed + r)
            e, w = res.error[-1], res.omega[-1]
            if kind == "constant" and np.linalg.norm(e + 2 * w) < np.linalg.norm(e):
                e, flips = e + 2 * w, flips + 1  # the nearer of +omega and -omega: the sign is not observable
            final[r], own[r] = e, res.omega_std[-1]
    ric = steady_state(arr, m.omega, PAPER_SIGMA, DT).std if kind == "constant" else np.full(3, np.nan)
    z2 = (final / own) ** 2
    idx = np.random.default_rng(seed).integers(0, runs, size=(BOOTSTRAP, runs))
    boot = 1.0 / np.sqrt(z2[idx].mean(axis=1))  # (BOOTSTRAP, 3)
    return (1.0 / np.sqrt(z2.mean(axis=0)), np.sqrt(np.mean(own**2, axis=0)), np.sqrt(np.mean(final**2, axis=0)),
            flips / runs, ric, boot.std(axis=0, ddof=1))


@dataclass
class LowRateResult:
    """The low-rate comparison (:func:`low_rate`).

    Attributes
    ----------
    rates : ndarray, shape (k,)
        |omega|, rad/s.
    mean_error, mean_error_se : dict
        ``(motion, estimator) -> ndarray (k,)``: the mean error over the runs and its standard error, rad/s.
    consistency : dict
        ``motion -> ndarray (k, 3)``: the fused filter's own std against its Monte-Carlo
        error at the end of ``mc_runs`` runs, per component,
        ``1 / sqrt(mean_runs(e_i^2 / own_i^2))`` (1 for a consistent filter; each run's own
        std is its own, as it depends on the estimate; for a covariance the same in every
        run and a zero-mean error, ``own / std(e)``). For the constant rotation e is taken
        against the nearer of +omega and -omega: W is even in omega and alpha = 0, so no
        reading tells them apart, and the filter's covariance is that of the sign it holds.
    consistency_se : dict
        ``motion -> ndarray (k, 3)``: its standard error, by a bootstrap over the runs.
    own_rms, mc_rms : dict
        ``motion -> ndarray (k, 3)``: ``sqrt(mean_runs(own_i^2))`` and ``sqrt(mean_runs(e_i^2))``,
        rad/s.
    sign_flips : dict
        ``motion -> ndarray (k,)``: the fraction of the constant rotation's runs whose final
        estimate is nearer -omega (0 for the trajectory, where e is taken as it is).
    riccati_std : ndarray, shape (k, 3)
        The Riccati steady state's std at each constant rotation, rad/s.
    settings : dict
        ``runs``, ``mc_runs``, ``duration``, ``dt`` (s), ``sigma`` (m/s^2), ``seed``, ``call``.
    """

    rates: np.ndarray
    mean_error: dict
    mean_error_se: dict
    consistency: dict
    consistency_se: dict
    own_rms: dict
    mc_rms: dict
    sign_flips: dict
    riccati_std: np.ndarray
    settings: dict = field(default_factory=dict)

    def factors(self, motion="constant", against="rotated"):
        """The estimator ``against``'s mean error over the fused filter's, per rate.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        against : str
            A key of :data:`ESTIMATORS`.

        Returns
        -------
        ndarray, shape (k,)
        """
        return self.mean_error[(motion, against)] / self.mean_error[(motion, "fused")]

    def never_worse(self, motion="constant", k_se=3.0):
        """Whether the fused filter is never worse than the better of the paper's estimator (prior 'true') and
        integration alone, beyond ``k_se`` combined standard errors, per rate.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        k_se : float

        Returns
        -------
        ndarray of bool, shape (k,)
        """
        f, fse = self.mean_error[(motion, "fused")], self.mean_error_se[(motion, "fused")]
        best = np.minimum(self.mean_error[(motion, "rotated_true")], self.mean_error[(motion, "integrate")])
        which = np.where(self.mean_error[(motion, "rotated_true")] <= self.mean_error[(motion, "integrate")],
                         "rotated_true", "integrate")
        bse = np.array([self.mean_error_se[(motion, w)][i] for i, w in enumerate(which)])
        return f <= best + k_se * np.hypot(fse, bse)


def low_rate_plan(rates=None, runs=20, mc_runs=400, duration=2000.0, seed=0):
    """:func:`low_rate` as a :class:`~errbudget.experiments.plan.Plan`.

    Parameters
    ----------
    rates : array_like, optional
        |omega|, rad/s (default 11 rates from 1e-4 to 10, half a decade apart).
    runs : int
        Runs per (motion, rate, estimator).
    mc_runs : int
        Runs per (motion, rate) of the fused filter's Monte-Carlo check of its own covariance.
    duration : float
        s.
    seed : int

    Returns
    -------
    Plan
    """
    rates = np.geomspace(1e-4, 10.0, 11) if rates is None else np.asarray(rates, float)
    runs = as_int(runs, "runs", minimum=2)
    mc_runs = as_int(mc_runs, "mc_runs", minimum=2)
    duration = as_positive(duration, "duration", "s")
    keys = [(m, e) for m in MOTIONS for e in ESTIMATORS]
    calls = [Call(_mean_errors, dict(kind=m, rate=float(w), estimator=e, runs=runs, duration=duration, seed=seed))
             for m, e in keys for w in rates]
    calls += [Call(_own_against_mc, dict(kind=m, rate=float(w), runs=mc_runs, duration=duration, seed=seed + 10_000))
              for m in MOTIONS for w in rates]
    settings = {"runs": runs, "mc_runs": mc_runs, "duration": duration, "dt": DT, "sigma": PAPER_SIGMA, "seed": seed,
                "call": call_text("errbudget.experiments.low_rate.low_rate", rates=rates, runs=runs, mc_runs=mc_runs,
                                  duration=duration, seed=seed)}

    def assemble(results):
        k = len(rates)
        mean, se = {}, {}
        for i, key in enumerate(keys):
            block = np.array(results[i * k:(i + 1) * k])  # (k, runs)
            mean[key] = block.mean(axis=1)
            se[key] = block.std(axis=1, ddof=1) / np.sqrt(runs)
        checks = results[len(keys) * k:]
        per = {m: checks[i * k:(i + 1) * k] for i, m in enumerate(MOTIONS)}
        field_of = {name: {m: np.array([r[j] for r in per[m]]) for m in MOTIONS}
                    for j, name in ((0, "consistency"), (1, "own_rms"), (2, "mc_rms"), (3, "sign_flips"),
                                    (5, "consistency_se"))}
        ric = np.array([r[4] for r in per["constant"]])
        return LowRateResult(rates, mean, se, settings=settings, riccati_std=ric, **field_of)

    return Plan("low rate", calls, assemble)


def low_rate(rates=None, runs=20, mc_runs=400, duration=2000.0, seed=0, progress=False):
    """Run the low-rate comparison (see the module docstring).

    Parameters
    ----------
    rates, runs, mc_runs, duration, seed
        As :func:`low_rate_plan`.
    progress : bool
        A progress bar over the calls.

    Returns
    -------
    LowRateResult
    """
    return low_rate_plan(rates, runs, mc_runs, duration, seed).run(progress)


#: the averages of the equal-memory comparison
AVERAGES = ("trailing", "centred")


@dataclass
class EqualMemoryResult:
    """The fused filter against averaged W at equal memory (:func:`equal_memory`).

    Every figure is a mean over the runs of each run's mean ``|omega_hat - omega|`` over
    its second half, rad/s, with its standard error over the runs.

    Attributes
    ----------
    rates : ndarray, shape (k,)
        |omega|, rad/s.
    windows : ndarray, shape (m,)
        The scanned windows, s (:func:`~errbudget.experiments.averaging.window_grid`).
    memory : list of errbudget.experiments.averaging.FilterMemory
        The filter's memory at each rate (a constant rotation along (1,1,1)/sqrt(3)).
    fused, per_sample : dict
        ``motion -> ndarray (k, runs)``: the fused filter (no prior) and the paper's
        per-sample estimator (prior ``'true'``), per run.
    averaged : dict
        ``(motion, average) -> ndarray (k, runs, m + 3)``, average ``'trailing'`` or
        ``'centred'``: W averaged over each scanned window, then over
        :data:`FIXED_WINDOW`, the filter's time constant and its variance-equivalent
        window at that rate, inverted by the paper's estimator (prior ``'true'``), per run.
    tuning : dict
        ``(motion, average) -> ndarray (k, runs, m)``: the scan on the tuning runs (seeds
        ``seed + TUNE_OFFSET + r``), from which the best windows are chosen.
    settings : dict
        ``runs``, ``duration``, ``dt`` (s), ``sigma`` (m/s^2), ``seed``, ``tune_seed``, ``call``.
    """

    rates: np.ndarray
    windows: np.ndarray
    memory: list
    fused: dict
    per_sample: dict
    averaged: dict
    tuning: dict
    settings: dict = field(default_factory=dict)

    @staticmethod
    def _ms(block):
        block = np.asarray(block, float)
        return block.mean(axis=1), block.std(axis=1, ddof=1) / np.sqrt(block.shape[1])

    def estimator(self, motion, name):
        """The mean error of an estimator over the evaluation runs.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        name : {'fused', 'per_sample'}

        Returns
        -------
        mean, se : ndarray, shape (k,)
            rad/s.
        """
        return self._ms({"fused": self.fused}.get(name, self.per_sample)[motion])

    def scan(self, motion, average="trailing"):
        """The averaged W's mean error at every scanned window, on the evaluation runs.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        average : {'trailing', 'centred'}

        Returns
        -------
        mean, se : ndarray, shape (k, m)
            rad/s.
        """
        m = len(self.windows)
        return self._ms(self.averaged[(motion, average)][:, :, :m])

    def fixed(self, motion, which, average="trailing"):
        """The averaged W's mean error over a window that is not chosen by the scan, on the evaluation runs.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        which : {'fixed', 'tau', 'variance'}
            :data:`FIXED_WINDOW`, the filter's time constant or its variance-equivalent
            window at each rate (:attr:`memory`).
        average : {'trailing', 'centred'}

        Returns
        -------
        mean, se : ndarray, shape (k,)
            rad/s.
        """
        j = len(self.windows) + ("fixed", "tau", "variance").index(which)
        return self._ms(self.averaged[(motion, average)][:, :, j])

    def best_window(self, motion, average="trailing"):
        """The window of least mean error on the tuning runs, per rate.

        Parameters
        ----------
        motion : {'constant', 'paper'}
        average : {'trailing', 'centred'}

        Returns
        -------
        ndarray of int, shape (k,)
            Indices into :attr:`windows`.
        """
        return np.argmin(self.tuning[(motion, average)].mean(axis=1), axis=1)

    def tuned(self, motion, tuned_on=None, average="trailing", rate_of=None):
        """The averaged W at a window chosen on the tuning runs, measured on the evaluation runs.

        Parameters
        ----------
        motion : {'constant', 'paper'}
            Where it is measured.
        tuned_on : {'constant', 'paper'}, optional
            Where the window was chosen (default ``motion``).
        average : {'trailing', 'centred'}
        rate_of : array_like of int, shape (k,), optional
            For each rate, the index of the rate whose best window is used (default its own:
            e.g. ``[1, 0]`` swaps two rates, the window tuned at the other).

        Returns
        -------
        window : ndarray, shape (k,)
            s.
        mean, se : ndarray, shape (k,)
            rad/s.
        """
        best = self.best_window(motion if tuned_on is None else tuned_on, average)
        if rate_of is not None:
            best = best[np.asarray(rate_of, int)]
        mean, se = self.scan(motion, average)
        i = np.arange(len(self.rates))
        return self.windows[best], mean[i, best], se[i, best]


def _memory(rate):
    return filter_memory(Array.paper(1.0), ConstantRotation.paper(rate).omega, SensorErrors(noise=PAPER_SIGMA), DT)


def _averaging(kind, rate, runs, duration, seed, windows, centred):
    """:func:`.averaging.averaging_errors` on the paper's layout and white noise: the mean errors only,
    ``(fused (runs,), per_sample (runs,), averaged (runs, len(windows)))``, rad/s."""
    f, p, a = averaging_errors(Array.paper(1.0), _motion(kind, rate), SensorErrors(noise=PAPER_SIGMA), runs, duration, DT,
                               seed, windows, centred)
    return f[:, 0], p[:, 0], a[:, :, 0]


def equal_memory_plan(rates=(0.01, 0.1), runs=20, duration=2000.0, seed=0):
    """:func:`equal_memory` as a :class:`~errbudget.experiments.plan.Plan`.

    Parameters
    ----------
    rates : array_like
        |omega|, rad/s.
    runs : int
        Evaluation runs per (motion, rate), and as many tuning runs.
    duration : float
        s.
    seed : int
        Evaluation run r is seeded ``seed + r``, tuning run r ``seed + TUNE_OFFSET + r``.

    Returns
    -------
    Plan
    """
    rates = np.atleast_1d(np.asarray(rates, float))
    if rates.ndim != 1 or not rates.size or not np.all(np.isfinite(rates)) or np.any(rates <= 0):
        raise InputError("rates", "expected a non-empty list of positive rates (rad/s)")
    runs = as_int(runs, "runs", minimum=2)
    duration = as_positive(duration, "duration", "s")
    if runs > TUNE_OFFSET:
        raise InputError("runs", f"at most {TUNE_OFFSET} (the tuning runs' seeds start {TUNE_OFFSET} after)")
    grid = window_grid(duration, DT)
    memory = [_memory(float(w)) for w in rates]
    tune_seed = seed + TUNE_OFFSET
    keys = [(m, a) for m in MOTIONS for a in AVERAGES]
    calls = []
    for m, a in keys:
        for i, w in enumerate(rates):
            extra = (FIXED_WINDOW, memory[i].time_constant, memory[i].variance_window)
            calls.append(Call(_averaging, dict(kind=m, rate=float(w), runs=runs, duration=duration, seed=seed,
                                               windows=tuple(grid) + extra, centred=a == "centred")))
    for m, a in keys:
        for w in rates:
            calls.append(Call(_averaging, dict(kind=m, rate=float(w), runs=runs, duration=duration, seed=tune_seed,
                                               windows=tuple(grid), centred=a == "centred")))
    settings = {"runs": runs, "duration": duration, "dt": DT, "sigma": PAPER_SIGMA, "seed": seed, "tune_seed": tune_seed,
                "call": call_text("errbudget.experiments.low_rate.equal_memory", rates=rates, runs=runs,
                                  duration=duration, seed=seed)}

    def assemble(results):
        k = len(rates)
        ev, tu = results[:len(keys) * k], results[len(keys) * k:]
        fused, per, avg, tune = {}, {}, {}, {}
        for j, key in enumerate(keys):
            block, tblock = ev[j * k:(j + 1) * k], tu[j * k:(j + 1) * k]
            avg[key] = np.array([b[2] for b in block])
            tune[key] = np.array([b[2] for b in tblock])
            if key[1] == "trailing":  # the filter's and the per-sample runs are the same in both calls
                fused[key[0]] = np.array([b[0] for b in block])
                per[key[0]] = np.array([b[1] for b in block])
        return EqualMemoryResult(rates, grid, memory, fused, per, avg, tune, settings)

    return Plan("equal memory", calls, assemble)


def equal_memory(rates=(0.01, 0.1), runs=20, duration=2000.0, seed=0, progress=False):
    """The fused filter against averaged W at equal memory (see the module docstring).

    Parameters
    ----------
    rates, runs, duration, seed
        As :func:`equal_memory_plan`.
    progress : bool
        A progress bar over the calls.

    Returns
    -------
    EqualMemoryResult
    """
    return equal_memory_plan(rates, runs, duration, seed).run(progress)
