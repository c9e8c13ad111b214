"""Averaging W before inverting it: the fused filter's comparison at equal memory.

The fused filter (:mod:`errbudget.estimation.fusion`) owes most of its gain over the
paper's per-sample estimator, at low rates, to memory: it combines many samples. The
plainest estimator with memory averages the least-squares W of the array over a window
of ``N`` samples and inverts the average once, with the paper's estimator. This module
is that estimator and the figures that compare the filter with it:

:func:`moving_average`
    The boxcar average of a time series (of W) over ``N`` samples: trailing (causal,
    samples ``k-N+1 .. k``, as a filter sees them; the default) or centred (samples
    ``k-(N-1)//2 .. k+N//2``, which needs the future). Near the ends the window holds
    the samples there are (the trailing one is the running mean of the first ``k+1``).
:func:`averaged_estimate`
    omega from the averaged W by a W-estimator (default the paper's ``'rotated'``) with
    a prior direction: ``'true'`` (the true omega, the paper's estimator at its best:
    the sign and the rotated frame given), ``'self'`` (the paper's self-contained
    recurrence on the averaged W's own alpha) or given directions.
:func:`filter_memory`
    The fused filter's effective window, from its Riccati steady state at a constant
    rotation (:func:`errbudget.estimation.fusion.steady_state`): the **time constant**
    ``tau = dt / (1 - rho)``, rho the spectral radius of the steady-state error's
    transition from one sample to the next (its slowest mode, so its longest memory).
    This is the window that :func:`averaging_errors` is compared at. For reference also
    the variance-equivalent window ``T_var = dt tr(C_1) / tr(P)``: the boxcar whose
    averaged W (linearised, ``C_1 / N``, C_1 the paper's estimator's white-noise
    covariance for one sample) has the filter's steady-state variance tr(P).
:func:`window_grid`
    Window lengths from one sample to the run (the 1-2-5 series).
:func:`averaging_errors`
    ``runs`` simulated runs of one design (run r: seed ``seed + r``), each filtered by
    ``'fused'`` and its least-squares W kept; from the same readings, the paper's
    per-sample estimator (prior ``'true'``) and the averaged W at every window given.
    The figure of merit is the one of :func:`errbudget.experiments.estimators.mean_errors`:
    the mean of ``|omega_hat - omega|`` over each run's second half.

On a constant rotation W is constant and averaging only removes noise: the longer the
window, the lower the error. On a moving platform W turns with omega, and the average
over a window blurs it: the window must be short, by how fast the motion turns, which an
average cannot know. The filter sets its memory from its model (its time constant falls
as ``1/|omega|``), with no tuning.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .._validate import as_int, as_positive
from ..analysis.simulation import simulate

#: runs that choose a window (tuning runs) are seeded ``seed + TUNE_OFFSET + r``, apart from the runs that measure it
TUNE_OFFSET = 20_000

__all__ = ["FilterMemory", "TUNE_OFFSET", "averaged_estimate", "averaging_errors", "filter_memory", "moving_average",
           "window_grid", "window_samples"]


def moving_average(x, window, centred=False):
    """The boxcar average of a time series over ``window`` samples.

    Parameters
    ----------
    x : array_like, shape (n, ...)
        The series, time first (e.g. W, shape (n, 3, 3), 1/s^2).
    window : int
        N, samples (>= 1; 1 returns the series itself). Longer than the series: every
        average is over the samples there are.
    centred : bool
        False (default): trailing, sample k averages ``max(0, k-N+1) .. k`` (causal).
        True: sample k averages ``max(0, k-(N-1)//2) .. min(n-1, k+N//2)``.

    Returns
    -------
    ndarray, shape of ``x``
        The averages, in the units of ``x``. ``window = 1`` returns a copy of ``x``; a
        constant series is returned exactly (the sums are taken of the differences from
        the first sample).

    Raises
    ------
    ValueError
        ``x`` empty or not finite, ``window`` < 1 (each named).
    """
    x = np.asarray(x, float)
    if x.ndim < 1 or len(x) == 0:
        raise InputError("x", f"expected a non-empty series (time first), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError("x", "expected finite values")
    N = as_int(window, "window", minimum=1)
    if N == 1:
        return x.copy()
    n = len(x)
    flat = x.reshape(n, -1)
    x0 = flat[0]
    c = np.zeros((n + 1, flat.shape[1]))
    np.cumsum(flat - x0, axis=0, out=c[1:])
    k = np.arange(n)
    if centred:
        lo, hi = np.maximum(0, k - (N - 1) // 2), np.minimum(n - 1, k + N // 2)
    else:
        lo, hi = np.maximum(0, k - N + 1), k
    out = x0 + (c[hi + 1] - c[lo]) / (hi + 1 - lo)[:, None]
    return out.reshape(x.shape)


def averaged_estimate(W, window, prior, estimator="rotated", centred=False, dt=None, prior0=None):
    """omega from W averaged over a window: :func:`moving_average`, then a W-estimator on the averages.

    Parameters
    ----------
    W : array_like, shape (n, 3, 3)
        The least-squares W of each sample, 1/s^2.
    window : int
        Samples (>= 1).
    prior : 'self' or array_like, shape (n, 3) or (3,)
        The estimator's a-priori directions (:func:`errbudget.estimation.w_estimators.estimate`):
        e.g. the true omega of each sample (the paper's prior ``'true'``), rad/s; or
        ``'self'``, the paper's recurrence on the averaged W's alpha (needs ``dt`` and
        ``prior0``).
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'}
        Default the paper's.
    centred : bool
        As :func:`moving_average` (default trailing).
    dt : float, optional
        s, with ``prior='self'``.
    prior0 : array_like, shape (3,), optional
        rad/s, with ``prior='self'``.

    Returns
    -------
    ndarray, shape (n, 3)
        rad/s.
    """
    from ..estimation.w_estimators import estimate

    W = np.asarray(W, float)
    if W.ndim != 3 or W.shape[1:] != (3, 3):
        raise InputError("W", f"expected shape (n, 3, 3), got {W.shape}")
    return estimate(moving_average(W, window, centred), prior, estimator=estimator, dt=dt, prior0=prior0)[0]


@dataclass(frozen=True)
class FilterMemory:
    """The fused filter's memory at a constant rotation (:func:`filter_memory`).

    Attributes
    ----------
    time_constant : float
        ``tau = dt / (1 - rho)``, s: the filter's effective window (the module docstring).
    variance_window : float
        ``T_var = dt tr(C_1) / tr(P)``, s.
    steady_rms : float
        ``sqrt(tr P)``, the filter's steady-state rms error, rad/s.
    per_sample_rms : float
        ``sqrt(tr C_1)``, the paper's estimator's linearised rms error for one sample, rad/s.
    """

    time_constant: float
    variance_window: float
    steady_rms: float
    per_sample_rms: float


def filter_memory(array, omega, errors, dt):
    """The fused filter's effective window at a constant ``omega`` (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        rad/s (non-zero).
    errors : errbudget.SensorErrors
        Its white noise is what the filter's covariances and C_1 are built from
        (:func:`errbudget.model.sources.element_white_sigma`).
    dt : float
        s.

    Returns
    -------
    FilterMemory
    """
    from ..analysis.linear_budget import budget
    from ..estimation.fusion import steady_state
    from ..model.sources import SensorErrors, element_white_sigma

    dt = as_positive(dt, "dt", "s")
    sigma = element_white_sigma(errors, array, dt)
    ss = steady_state(array, omega, sigma, dt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # one sample's linearisation fails at low rates; C_1 / N is still the average's
        c1 = float(np.trace(budget(array, omega, SensorErrors(noise=sigma), estimator="rotated", dt=dt)
                            .random_covariance))
    p = float(np.trace(ss.P))
    return FilterMemory(ss.settling_samples * dt, dt * c1 / p, float(np.sqrt(p)), float(np.sqrt(c1)))


def window_samples(window, dt):
    """A window in seconds as a whole number of samples, ``max(1, round(window / dt))``.

    Parameters
    ----------
    window : float
        s (> 0).
    dt : float
        s.

    Returns
    -------
    int
    """
    window = as_positive(window, "window", "s")
    return max(1, int(round(window / as_positive(dt, "dt", "s"))))


def window_grid(duration, dt):
    """Window lengths from one sample to the run: ``dt``, the 1-2-5 series between, and the run's length.

    Parameters
    ----------
    duration, dt : float
        s.

    Returns
    -------
    ndarray, shape (m,)
        s, ascending, each a whole number of samples (:func:`window_samples`; repeats
        dropped): e.g. 0.25, 0.5, 1, 2, 5, ..., 1000, 2000 for a 2000-s run at 0.25 s.
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    n = max(1, int(round(duration / dt)))
    lo, hi = int(np.floor(np.log10(dt))), int(np.ceil(np.log10(n * dt)))
    series = [m * 10.0**k for k in range(lo, hi + 1) for m in (1, 2, 5)]
    samples = {1, n} | {window_samples(w, dt) for w in series if dt < w < n * dt}
    return np.array(sorted(samples), float) * dt


def averaging_errors(array, motion, errors, runs, duration, dt, seed, windows, centred=False):
    """The fused filter, the paper's per-sample estimator and W averaged over each window, on the same runs.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.motion.Motion
    errors : errbudget.SensorErrors
    runs : int
    duration, dt : float
        s.
    seed : int
        Run r is seeded ``seed + r`` (the readings are those of
        :func:`~errbudget.experiments.estimators.mean_errors` with the same seed).
    windows : sequence of float
        Window lengths, s (each :func:`window_samples`).
    centred : bool
        Trailing (default) or centred averages (:func:`moving_average`).

    Returns
    -------
    fused, per_sample : ndarray, shape (runs, 2)
        Per run, the mean of ``|omega_hat - omega|`` (rad/s) and of its square ((rad/s)^2)
        over the run's second half: the ``'fused'`` filter (no prior), the paper's
        ``'rotated'`` estimator of each sample's W with the true direction (prior ``'true'``).
    averaged : ndarray, shape (runs, len(windows), 2)
        The same for W averaged over each window, inverted by ``'rotated'`` with the true
        direction (:func:`averaged_estimate`).
    """
    runs = as_int(runs, "runs", minimum=1)
    N = [window_samples(w, dt) for w in np.atleast_1d(np.asarray(windows, float))]
    fused, per, avg = np.empty((runs, 2)), np.empty((runs, 2)), np.empty((runs, len(N), 2))

    def stats(w_hat, omega, h):
        e = np.linalg.norm(w_hat - omega, axis=1)[h:]
        return e.mean(), np.mean(e * e)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for r in range(runs):
            res = simulate(array, motion, errors, duration, dt, estimator="fused", keep_W=True, seed=seed + r)
            omega = np.ascontiguousarray(res.omega)
            h = len(omega) // 2
            fused[r] = stats(res.omega_hat, omega, h)
            per[r] = stats(averaged_estimate(res.W_hat, 1, omega), omega, h)
            for j, n in enumerate(N):
                avg[r, j] = stats(averaged_estimate(res.W_hat, n, omega, centred=centred), omega, h)
    return fused, per, avg
