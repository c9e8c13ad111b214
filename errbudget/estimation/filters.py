"""The records of the fused filter and of angular-acceleration integration, and what the filters share.

The kernels are :mod:`.fusion`'s (this module is their adapter to :mod:`errbudget.estimation.base`'s
interface, kept apart for the size of :mod:`.fusion`); :mod:`.hybrid` reads the shared
pieces: :func:`filter_rows` (the checked least squares of a chunk), :func:`filter_failure`
(the error of a filter stopped at a sample) and :func:`noise_needed`.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError, InputTypeError
from .base import Estimator, EstimatorRun
from .fusion import (N_FUSED_STATE, SINGULAR_CONDITION, fused_noise, initial_state, measurement_jacobian,
                     noise_condition, run_chunk, solve_steady_state)
from .w_estimators import check_W_total, least_squares

__all__ = ["FusedEstimator", "IntegrateEstimator", "filter_failure", "filter_rows", "noise_needed"]


def filter_rows(Y, P):
    """The least-squares rows ``[vec W; s]`` of a chunk of readings, checked: the filters' input.

    Parameters
    ----------
    Y : ndarray, shape (m, E)
        Readings, m/s^2.
    P : ndarray, shape (12, E)
        The array's least-squares map (:attr:`errbudget.Array.pinv`).

    Returns
    -------
    ndarray, shape (m, 12)
    """
    X = np.empty((len(Y), 12))
    least_squares(np.ascontiguousarray(Y), P, X)
    check_W_total(float(np.abs(X[:, :9]).sum()) if len(Y) else 0.0, X, "readings")
    return X


def filter_failure(what, k, t, omega, readings, Q, R, C, dt, P=None, per_axis=0, gyro_std=0.0):
    """The ValueError of a filter stopped at sample ``k`` (its state ``omega`` and covariance ``P`` those of the
    sample's prediction; ``P`` and ``per_axis`` for the hybrid, whose update factors ``S = H P H^T + R_e``):
    naming ``motion`` where its (finite) rate makes the update singular in float64 (a condition number above
    :data:`errbudget.estimation.fusion.SINGULAR_CONDITION`, of ``R_e`` or ``S``), or ``prior`` (the hybrid's
    gyroscope) where that rate is within 10 times the gyroscope's own error ``gyro_std`` (rad/s: its white noise
    per sample and its bias's prior std), which then set it; else the readings (the ``readings`` of
    :meth:`EstimatorRun.step`: huge or non-finite ones).

    Parameters
    ----------
    what : str
        The filter, as named in the message.
    k : int
        The sample, counted from the run's start.
    t : float
        Its time, s.
    omega : ndarray, shape (3,)
        The state's omega at the sample's prediction, rad/s.
    readings : ndarray
        The sample's readings (and gyroscope reading), checked for finite values.
    Q, R, C : ndarray
        The filter's noise covariances (:func:`errbudget.estimation.fusion.fused_noise`; the hybrid's with the
        gyroscope's rows).
    dt : float
        s.
    P : ndarray, shape (n, n), optional
        The hybrid's state covariance.
    per_axis : int
        The hybrid's states per axis of its gyroscope's bias.
    gyro_std : float
        The hybrid's gyroscope's own error, rad/s.

    Returns
    -------
    ValueError
    """
    at = f"at sample {k} (t = {t:.6g} s)"
    w = np.asarray(omega, float)
    with np.errstate(all="ignore"):
        rate = float(np.linalg.norm(w))
    cond, which = float("nan"), "R_e"
    if np.all(np.isfinite(w)):
        Hw = measurement_jacobian(w)
        if P is not None:  # the gyro's rows: omega + the sum of the axis's bias states
            Hw = np.vstack([Hw, np.eye(3)])
        cond = noise_condition(Hw, Q, R, C, dt)
        if P is not None and np.all(np.isfinite(P)) and cond <= SINGULAR_CONDITION:  # (False for NaN)
            n = P.shape[0]
            H = np.zeros((9, n))
            H[:, :3] = Hw
            for a in range(3):
                H[6 + a, 3 + a * per_axis: 3 + (a + 1) * per_axis] = 1.0
            Re = R - 0.5 * dt * (Hw @ C + C.T @ Hw.T) + Hw @ (0.25 * Q) @ Hw.T
            lam = np.linalg.eigvalsh(0.5 * ((H @ P @ H.T + Re) + (H @ P @ H.T + Re).T))
            cs = float(lam[-1] / lam[0]) if lam[0] > 0 else float("inf")
            if cs > cond:
                cond, which = cs, "innovation covariance S"
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and rate > 1e3 and 10.0 * gyro_std >= rate:
        return InputError("prior", f"the gyroscope's error (white noise per sample and bias, {gyro_std:.3g} rad/s) "
                          f"puts the {what}'s omega at {rate:.3g} rad/s {at}, beyond its numerical range for this "
                          f"array, noise and dt (the update's condition number {cond:.3g}); give a gyroscope of "
                          "realistic figures")
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and cond > SINGULAR_CONDITION:  # not NaN: R_e finite
        part = ("update's noise covariance R_e (whose angular-acceleration part grows as |omega|^2)" if which == "R_e"
                else "update's innovation covariance S (omega's variance times |omega|^2 against the readings' "
                     "noise)")
        return InputError("motion", f"|omega| = {rate:.3g} rad/s {at} is beyond the {what}'s numerical range for this "
                          f"array, noise and dt: its {part} has condition number {cond:.3g} > "
                          f"{SINGULAR_CONDITION:.2g}, singular in float64; use a W estimator ('rotated') at such "
                          "rates")
    if np.all(np.isfinite(readings)) and np.isfinite(rate) and rate > 1e3:
        # finite readings at a high rate: the update lost positive definiteness by rounding (its condition
        # number just below the threshold): the motion's rate is the cause, not the readings
        return InputError("motion", f"|omega| = {rate:.3g} rad/s {at} is beyond the {what}'s numerical range for this "
                          f"array, noise and dt: its covariance lost positive definiteness in float64 (condition "
                          f"number {cond:.3g}); use a W estimator ('rotated') at such rates")
    return InputError("readings", f"the {what}'s state became non-finite or its covariance lost positive "
                      f"definiteness {at}; the readings there are "
                      f"{'not finite' if not np.all(np.isfinite(readings)) else 'finite'}")


def noise_needed(name):
    """The ValueError of a filter given no white noise (its noise covariances come from it).

    Parameters
    ----------
    name : str
        The filter's name.

    Returns
    -------
    ValueError
    """
    return InputError("errors", f"the {name!r} filter derives its noise covariances from the elements' white noise; "
                      "give noise > 0")


class _FusedRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, P0, update=True):
        self.prior, self.dt, self.P0, self.update = prior, float(dt), P0, bool(update)
        self.P = np.ascontiguousarray(array.pinv)
        self.Q, self.R, self.C = (np.ascontiguousarray(m) for m in fused_noise(array, sigma, self.dt))
        self.state = np.zeros(N_FUSED_STATE)
        self.started = False
        self.std = None
        self.n0 = 0  # samples before this chunk

    def step(self, Y, prior, t):
        m = len(Y)
        X = filter_rows(Y, self.P)
        if not self.started and m:
            u = np.asarray(prior, float)[0] if np.size(prior) else np.zeros(3)
            self.state = initial_state(X[0], np.where(np.isfinite(u), u, 0.0), self.R, self.P0)
            self.started = True
        w, a, std = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        bad = run_chunk(X, self.Q, self.R, self.C, self.dt, self.state, w, a, std, self.update)
        if bad >= 0:
            raise filter_failure("fused filter" if self.update else "integration", self.n0 + bad, float(t[bad]),
                                 self.state[0:3], Y[bad], self.Q, self.R, self.C, self.dt)
        self.n0 += m
        self.std = std
        return w, a, X


class FusedEstimator(Estimator):
    """The fused estimator: an extended Kalman filter on omega from both parts of W (:mod:`.fusion`).

    Parameters
    ----------
    P0 : array_like, shape (3, 3), optional
        The initial covariance of the filter's state (``xi = omega + dt/2 a``, omega's to
        ``Q/4``), (rad/s)^2, symmetric positive definite (default: from the first sample,
        :func:`errbudget.estimation.fusion.initial_state`).

    Notes
    -----
    It needs the white noise of the elements (its noise covariances come from them) and
    a time series: ``simulate`` gives it both; an ensemble of independent samples does
    not suit a filter. Each chunk's own standard deviation of omega_hat is the run's
    attribute ``std`` (rad/s, shape (m, 3)).
    """

    name = "fused"
    consumes = "W"
    needs_noise = True
    is_filter = True
    linearisation = "steady_state"
    update = True

    def __init__(self, P0=None):
        if P0 is not None:
            if np.iscomplexobj(P0) or isinstance(P0, complex):
                raise InputTypeError("P0", "expected a real 3x3 covariance, (rad/s)^2, got complex values")
            try:
                P = np.asarray(P0, dtype=float) if not isinstance(P0, (str, bytes)) else None
            except (TypeError, ValueError, OverflowError):
                P = None
            if P is None or P.shape != (3, 3) or not np.all(np.isfinite(P)):
                raise InputError("P0", f"expected a finite 3x3 covariance, got {P0!r:.60}")
            # judged on the correlations D^-1/2 P D^-1/2 (D = diag P; positive definite iff P is), whose entries
            # are near 1 whatever P's scale: P's own products and eigenvalues may overflow (1e300 * ones)
            d = np.sqrt(np.abs(np.diag(P)))
            with np.errstate(all="ignore"):
                Cn = P / d[:, None] / d[None, :]
                ok = (np.all(np.diag(P) > 0) and np.all(np.isfinite(Cn)) and np.allclose(Cn, Cn.T, rtol=1e-12, atol=0)
                      and np.all(np.linalg.eigvalsh(0.5 * (Cn + Cn.T)) > 0))
                if not ok:
                    shown = ", ".join(f"{v:.6g}" for v in np.linalg.eigvalsh(0.5 * P + 0.5 * P.T))
            if not ok:
                raise InputError("P0", f"expected a symmetric positive-definite covariance (its eigenvalues [{shown}] "
                                 "are not all > 0, or it is not symmetric)")
            tiny = np.finfo(float).tiny
            if np.min(np.diag(P)) < tiny:  # the update reads the information 1/P0: it must be a float
                raise InputError("P0", f"expected variances >= {tiny:.3g} (rad/s)^2 (the filter's update reads its "
                                 f"inverse, beyond the float range below), got {float(np.min(np.diag(P))):.3g}")
            P0 = 0.5 * (P + P.T)
        self.P0 = P0

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: a full least-squares W, and white noise > 0 on every element.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        if array.mode != "full":
            raise InputError("estimator", f"the {self.name!r} filter reads the whole least-squares W; array "
                             f"{array.name!r} is in mode {array.mode!r}")
        if sigma is not None and not np.all(np.asarray(sigma) > 0):
            raise noise_needed(self.name)

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise noise_needed(self.name)
        self.check(array, sigma)
        return _FusedRun(array, prior, dt, sigma, self.P0, self.update)

    def steady_state(self, array, omega, sigma, dt):
        """See :meth:`Estimator.steady_state`: the discrete Riccati equation
        (:func:`errbudget.estimation.fusion.solve_steady_state`, its errors naming ``errors``).

        Parameters
        ----------
        array : errbudget.Array
        omega : ndarray, shape (3,)
            rad/s.
        sigma : ndarray, shape (E,)
            White noise per sample, m/s^2.
        dt : float
            s.

        Returns
        -------
        errbudget.estimation.fusion.SteadyState
        """
        return solve_steady_state(array, omega, sigma, dt, noise="errors")


class IntegrateEstimator(FusedEstimator):
    """Angular-acceleration integration alone: the fused filter without its updates.

    ``omega_k = omega_{k-1} + dt alpha_hat_{k-1}`` from the first sample's null-space
    estimate (as :class:`FusedEstimator` starts); its own covariance ``P_0 + k Q`` grows
    as a random walk. No 1/|omega| penalty, no correction either: the reference against
    which the fusion's updates are measured.

    Parameters
    ----------
    P0 : array_like, shape (3, 3), optional
        As :class:`FusedEstimator`.
    """

    name = "integrate"
    linearisation = None  # its covariance grows without bound: no steady state
    update = False
