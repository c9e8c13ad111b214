"""Maximum-likelihood estimate of omega and alpha from raw readings (Gauss-Newton), compiled with numba.

Per sample, the readings of an array are ``y = h(omega) + H [alpha; s] + n`` (the
quadratic model of :mod:`errbudget.analysis.design`, Skog et al. 2016); the estimate
minimises ``sum_e (y_e - h_e)^2 / sigma_e^2``. Any array that observes omega can be
read, including single-axis arrays whose W is not linearly observable. The model
has two minima, ``+-omega``: the prior picks one.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .._validate import as_array
from ..model.geometry import check_array
from .priors import parse_prior

__all__ = ["estimate_ml"]


@njit(cache=True, nogil=True)
def _gn_solve(y, R, D, winv, theta, iters):
    """Gauss-Newton on (omega, alpha, s) for one sample's readings y (E,); theta (9,) in/out."""
    E = y.shape[0]
    A = np.empty((E, 9))
    res = np.empty(E)
    crossRD = np.empty((E, 3))
    dr = np.empty(E)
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
        step = np.linalg.solve(N, g)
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
        Start (and sign) of each sample's search, rad/s; ``'self'`` starts each
        sample from the previous estimate advanced by ``dt alpha_hat``.
    dt : float, optional
        s, with ``'self'``.
    prior0 : array_like, shape (3,), optional
        First start with ``'self'``, rad/s.
    iters : int
        Gauss-Newton steps per sample (default 6; the error falls quadratically).

    Returns
    -------
    omega_hat : ndarray, shape (n, 3)
        rad/s.
    alpha_hat : ndarray, shape (n, 3)
        rad/s^2.

    Raises
    ------
    ValueError
        Bad shapes or values (named), sigma <= 0, a Gauss-Newton step that fails.
    """
    check_array(array)
    Y = np.ascontiguousarray(as_array(readings, "readings", ndim=2))
    if Y.shape[1] != array.n_elements:
        raise ValueError(f"readings: expected {array.n_elements} columns (elements), got {Y.shape}")
    sig = np.broadcast_to(as_array(sigma, "sigma"), (array.n_elements,))
    if np.any(sig <= 0):
        raise ValueError("sigma: the weights need white noise > 0 m/s^2")
    n = len(Y)
    p, kind, dt = parse_prior(prior, n, dt, prior0, need_direction=False)
    out_w, out_a = np.empty((n, 3)), np.empty((n, 3))
    _ml_stack(Y, array.positions, array.directions, 1.0 / sig**2, kind, p, float(dt), np.zeros(10), int(iters),
              out_w, out_a)
    return out_w, out_a
