"""Maximum-likelihood estimate of omega and alpha from raw readings (Gauss-Newton), compiled with numba.

Per sample, the readings of an array are ``y = h(omega) + H [alpha; s] + n`` (the
quadratic model of :mod:`errbudget.analysis.design`, Skog et al. 2016); the estimate
minimises ``sum_e (y_e - h_e)^2 / sigma_e^2``. Any array that observes omega can be
read, including single-axis arrays whose W is not linearly observable. The model
has two minima, ``+-omega``: the prior picks one.

Each Gauss-Newton step solves the 9x9 normal equations by a Cholesky factorisation of
the *equilibrated* normal matrix (unit diagonal), so the step does not depend on the
units or the size of the array (the omega and alpha columns scale with the array's
extent, the s columns do not). An unknown the readings do not inform at the current
iterate (a zero diagonal entry) gets no step; a normal matrix singular to working
precision (pivot below 1e-13 of the unit diagonal) is damped, ``N + mu I`` with
``mu = 1e-10, 1e-6, 1e-2, 1`` in turn (Levenberg): the kernels never raise and never
divide by zero. A zero start (a zero prior direction, at which the model has no
gradient in omega) is refused at the boundary.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import InputError
from .._validate import as_array, as_int
from ..model.geometry import check_array
from .base import Estimator, EstimatorRun
from .priors import parse_prior

__all__ = ["MAX_ITERS", "MLEstimator", "estimate_ml"]

MAX_ITERS = 1000  #: the most Gauss-Newton steps per sample of the 'ml' estimator


@njit(cache=True, nogil=True)
def _solve_normal(N, g, step):
    """``step = N^-1 g`` for the symmetric positive semi-definite N (9, 9): Cholesky of the equilibrated
    ``S N S`` (``S = diag(N)^-1/2``), damped when singular (module docstring). Returns nothing."""
    n = N.shape[0]
    d = np.empty(n)
    for i in range(n):
        d[i] = 1.0 / np.sqrt(N[i, i]) if N[i, i] > 0.0 else 0.0  # sqrt(N_ii) > 0 here
    L = np.empty((n, n))
    z = np.empty(n)
    for mu in (0.0, 1e-10, 1e-6, 1e-2, 1.0):
        ok = True
        for j in range(n):
            for i in range(j, n):
                if d[i] == 0.0 or d[j] == 0.0:
                    acc = 1.0 if i == j else 0.0  # an uninformed unknown: decoupled, no step
                else:
                    acc = d[i] * N[i, j] * d[j] + (mu if i == j else 0.0)
                for k in range(j):
                    acc -= L[i, k] * L[j, k]
                if i == j:
                    if not acc > 1e-13:  # also NaN
                        ok = False
                        break
                    L[j, j] = np.sqrt(acc)
                else:
                    L[i, j] = acc / L[j, j]  # L[j, j] >= sqrt(1e-13)
            if not ok:
                break
        if ok:
            break
    if not ok:  # not even N + I factorises (NaN in N): no step
        for i in range(n):
            step[i] = 0.0
        return
    for i in range(n):  # L z = S g
        acc = d[i] * g[i]
        for k in range(i):
            acc -= L[i, k] * z[k]
        z[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):  # L^T w = z; step = S w
        acc = z[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * z[k]
        z[i] = acc / L[i, i]
    for i in range(n):
        step[i] = d[i] * z[i]


@njit(cache=True, nogil=True)
def _gn_solve(y, R, D, winv, theta, iters):
    """Gauss-Newton on (omega, alpha, s) for one sample's readings y (E,); theta (9,) in/out."""
    E = y.shape[0]
    A = np.empty((E, 9))
    res = np.empty(E)
    crossRD = np.empty((E, 3))
    dr = np.empty(E)
    step = np.empty(9)
    for e in range(E):
        crossRD[e, 0] = R[e, 1] * D[e, 2] - R[e, 2] * D[e, 1]
        crossRD[e, 1] = R[e, 2] * D[e, 0] - R[e, 0] * D[e, 2]
        crossRD[e, 2] = R[e, 0] * D[e, 1] - R[e, 1] * D[e, 0]
        dr[e] = D[e, 0] * R[e, 0] + D[e, 1] * R[e, 1] + D[e, 2] * R[e, 2]
    for _ in range(iters):
        w0, w1, w2 = theta[0], theta[1], theta[2]
        ww = w0 * w0 + w1 * w1 + w2 * w2
        for e in range(E):
            wr = w0 * R[e, 0] + w1 * R[e, 1] + w2 * R[e, 2]
            dw = w0 * D[e, 0] + w1 * D[e, 1] + w2 * D[e, 2]
            h = (dw * wr - ww * dr[e] + theta[3] * crossRD[e, 0] + theta[4] * crossRD[e, 1]
                 + theta[5] * crossRD[e, 2] + theta[6] * D[e, 0] + theta[7] * D[e, 1] + theta[8] * D[e, 2])
            res[e] = y[e] - h
            for i in range(3):
                A[e, i] = wr * D[e, i] + dw * R[e, i] - 2.0 * dr[e] * theta[i]
                A[e, 3 + i] = crossRD[e, i]
                A[e, 6 + i] = D[e, i]
        N = np.zeros((9, 9))
        g = np.zeros(9)
        for e in range(E):
            we = winv[e]
            for i in range(9):
                ai = A[e, i] * we
                g[i] += ai * res[e]
                for j in range(i, 9):
                    N[i, j] += ai * A[e, j]
        for i in range(9):
            for j in range(i):
                N[i, j] = N[j, i]
        _solve_normal(N, g, step)
        for i in range(9):
            theta[i] += step[i]


@njit(cache=True, nogil=True)
def _ml_stack(Y, R, D, winv, prior_kind, prior, dt, state, iters, out_w, out_a):
    """Maximum-likelihood omega, alpha for a stack of readings Y (n, E).

    The start of each sample's Gauss-Newton: for a given prior the prior direction
    (alpha = s = 0; the linear parameters are found in the first step); for the
    self-contained prior the previous estimate advanced by dt alpha_hat.
    state (10,): [theta (9) of the previous sample, started flag].
    """
    n = Y.shape[0]
    theta = np.empty(9)
    for i in range(n):
        if prior_kind == 1 and state[9] != 0.0:
            for k in range(9):
                theta[k] = state[k]
            for k in range(3):
                theta[k] += dt * state[3 + k]
        else:  # the first sample of 'self' (prior (1, 3)), or a given prior (n, 3)
            p = prior[0] if prior_kind == 1 else prior[i]
            theta[0], theta[1], theta[2] = p[0], p[1], p[2]
            for k in range(3, 9):
                theta[k] = 0.0
        _gn_solve(Y[i], R, D, winv, theta, iters)
        if prior_kind != 1:
            p = prior[i]
            if theta[0] * p[0] + theta[1] * p[1] + theta[2] * p[2] < 0.0:
                theta[0], theta[1], theta[2] = -theta[0], -theta[1], -theta[2]
        for k in range(3):
            out_w[i, k] = theta[k]
            out_a[i, k] = theta[3 + k]
        for k in range(9):
            state[k] = theta[k]
        state[9] = 1.0


def estimate_ml(readings, array, sigma, prior, dt=None, prior0=None, iters=6):
    """Maximum-likelihood (Gauss-Newton) estimate of omega and alpha from raw readings.

    Minimises ``sum_e (y_e - h_e(omega, alpha, s))^2 / sigma_e^2`` per sample
    (:mod:`errbudget.analysis.design` gives h and the bound it attains), for any array that
    observes omega, including single-axis arrays whose W is not linearly observable.
    The quadratic model has two minima, ``+-omega``; the prior picks one.

    Parameters
    ----------
    readings : array_like, shape (n, E)
        m/s^2.
    array : errbudget.Array
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2 (> 0): the weights.
    prior : 'self' or array_like, shape (n, 3) or (3,)
        Start (and sign) of each sample's search, rad/s (non-zero: at omega = 0 the
        model has no gradient in omega); ``'self'`` starts each sample from the
        previous estimate advanced by ``dt alpha_hat``.
    dt : float, optional
        s, with ``'self'``.
    prior0 : array_like, shape (3,), optional
        First start with ``'self'``, rad/s (non-zero); refused with given directions.
    iters : int
        Gauss-Newton steps per sample, 1 .. 1000 (default 6; the error falls
        quadratically).

    Returns
    -------
    omega_hat : ndarray, shape (n, 3)
        rad/s.
    alpha_hat : ndarray, shape (n, 3)
        rad/s^2.

    Raises
    ------
    ValueError
        Bad shapes or values (named), sigma <= 0, a zero prior direction, ``iters``
        out of range, a search that ends in non-finite values (named ``readings``).
    TypeError
        ``array`` not an Array, non-numeric input, ``iters`` not an integer.
    """
    check_array(array)
    iters = as_int(iters, "iters", minimum=1, maximum=MAX_ITERS)
    Y = np.ascontiguousarray(as_array(readings, "readings", ndim=2))
    if Y.shape[1] != array.n_elements:
        raise InputError("readings", f"expected {array.n_elements} columns (elements), got {Y.shape}")
    sig = as_array(sigma, "sigma")
    if sig.shape not in ((), (1,), (array.n_elements,)):
        raise InputError("sigma", f"expected a number or {array.n_elements} values (one per element), got shape "
                         f"{sig.shape}")
    sig = np.broadcast_to(sig, (array.n_elements,))
    if np.any(sig <= 0):
        raise InputError("sigma", "the weights need white noise > 0 m/s^2")
    n = len(Y)
    p, kind, dt = parse_prior(prior, n, dt, prior0, need_direction=True)
    out_w, out_a = np.empty((n, 3)), np.empty((n, 3))
    with np.errstate(over="ignore", under="ignore", divide="ignore"):
        winv = 1.0 / sig**2
    if not (np.all(np.isfinite(winv)) and np.all(winv > 0)):
        raise InputError("sigma", f"the weights 1/sigma^2 are not floats for sigma {float(sig.min()):.3g} .. "
                         f"{float(sig.max()):.3g} m/s^2 (keep it within 1e-150 .. 1e150)")
    _ml_stack(Y, array.positions, array.directions, winv, kind, p, float(dt), np.zeros(10), iters, out_w, out_a)
    if not (np.all(np.isfinite(out_w)) and np.all(np.isfinite(out_a))):
        raise InputError("readings", "the maximum-likelihood search ended in non-finite values (readings too large "
                         "for the quadratic model's arithmetic)")
    return out_w, out_a


class _MLRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, iters):
        self.array, self.prior, self.dt, self.iters = array, prior, float(dt), int(iters)
        sigma = np.asarray(sigma, float)
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            self.winv = 1.0 / sigma**2
        if not (np.all(np.isfinite(self.winv)) and np.all(self.winv > 0)):
            raise InputError("errors", "the 'ml' estimator weighs the readings by 1/noise^2, which is not a float "
                             f"for noise {float(sigma.min()):.3g} .. {float(sigma.max()):.3g} m/s^2 (keep it within "
                             "1e-150 .. 1e150)")
        self.state = np.zeros(10)

    def step(self, Y, prior, t):
        m = len(Y)
        w, a = np.empty((m, 3)), np.empty((m, 3))
        _ml_stack(np.ascontiguousarray(Y), self.array.positions, self.array.directions, self.winv, self.prior.kind,
                  np.ascontiguousarray(prior), self.dt, self.state, self.iters, w, a)
        if not np.all(np.isfinite(w)):
            raise InputError("readings", "the maximum-likelihood search did not converge to finite values")
        return w, a, None


class MLEstimator(Estimator):
    """Maximum likelihood on the raw readings (Gauss-Newton per sample; ``consumes = 'readings'``).

    Parameters
    ----------
    iters : int
        Gauss-Newton steps per sample (1 .. :data:`MAX_ITERS`).
    """

    name = "ml"
    consumes = "readings"
    needs_noise = True  # its weights

    def __init__(self, iters=6):
        self.iters = as_int(iters, "iters", minimum=1, maximum=MAX_ITERS)

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: the weights need white noise > 0 on every element.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        if sigma is not None and not np.all(np.asarray(sigma) > 0):
            raise InputError("errors", "the 'ml' estimator weighs the readings by their white noise; give noise > 0")

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise InputError("errors", "the 'ml' estimator weighs the readings by their white noise; give noise > 0")
        self.check(array, sigma)
        return _MLRun(array, prior, dt, sigma, self.iters)
