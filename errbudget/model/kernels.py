"""The reading model's compiled loops (numba): the true ``x = [vec W; s]`` of each sample, and the design rows on it.

``x`` holds ``W(omega, alpha) = [alpha]x + [omega]x^2`` row-major (9) and the body-frame
specific force ``s`` (3); an element with design row ``G_e`` (12,) reads ``G_e . x``
(:mod:`errbudget.model.readings`). Gravity seen in the body frame, ``gb``, turns with
the body: it is advanced in place from one instant to the next by the exact rotation
``exp(-[omega_mid]x h)``, ``omega_mid = omega + alpha h/2`` over the step ``h`` (exact for
a constant rotation, second order otherwise; ``d gb/dt = gb x omega``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["apply_design", "fill_x_true", "mean_x_true"]


@njit(cache=True, nogil=True, inline="always")
def _advance_gravity(gb, w0, w1, w2, a0, a1, a2, h):
    """Turn ``gb`` (3,) in place by ``exp(-[omega + alpha h/2]x h)`` (Rodrigues)."""
    o0, o1, o2 = w0 + 0.5 * h * a0, w1 + 0.5 * h * a1, w2 + 0.5 * h * a2
    on = np.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
    if on > 0.0:
        k0, k1, k2 = -o0 / on, -o1 / on, -o2 / on
        th = on * h
        cth, sth = np.cos(th), np.sin(th)
        g0, g1, g2 = gb[0], gb[1], gb[2]
        kg = k0 * g0 + k1 * g1 + k2 * g2
        gb[0] = g0 * cth + (k1 * g2 - k2 * g1) * sth + k0 * kg * (1.0 - cth)
        gb[1] = g1 * cth + (k2 * g0 - k0 * g2) * sth + k1 * kg * (1.0 - cth)
        gb[2] = g2 * cth + (k0 * g1 - k1 * g0) * sth + k2 * kg * (1.0 - cth)


@njit(cache=True, nogil=True)
def apply_design(X, G, Y):
    """``Y[i] = G @ X[i]``: the readings of each sample from its ``x = [vec W; s]``.

    Row by row in a fixed order of summation, so that a row's numbers do not depend on
    the number of rows (a BLAS product chooses its kernel, and so its rounding, by the
    matrix sizes): the simulator's results do not depend on the chunk size.

    Parameters
    ----------
    X : ndarray, shape (m, 12)
    G : ndarray, shape (E, 12)
        Design rows.
    Y : ndarray, shape (m, E)
        Output.
    """
    m, E = Y.shape
    for i in range(m):
        x0, x1, x2, x3, x4, x5 = X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5]
        x6, x7, x8, x9, x10, x11 = X[i, 6], X[i, 7], X[i, 8], X[i, 9], X[i, 10], X[i, 11]
        for e in range(E):
            g = G[e]
            Y[i, e] = (g[0] * x0 + g[1] * x1 + g[2] * x2 + g[3] * x3 + g[4] * x4 + g[5] * x5 + g[6] * x6
                       + g[7] * x7 + g[8] * x8 + g[9] * x9 + g[10] * x10 + g[11] * x11)


@njit(cache=True, nogil=True)
def fill_x_true(omega, alpha, sf, gb, dt, X):
    """Fill X (m, 12) with the true ``[vec W(omega, alpha); s]`` of each sample.

    ``gb`` (3,) is the world-frame gravity seen in the body frame at the first sample,
    or empty (no gravity): the specific force is then ``sf - gb``, and ``gb`` is
    advanced in place from sample to sample by the exact rotation
    ``exp(-[omega_mid]x dt)``, ``omega_mid = omega + alpha dt/2`` (exact for a constant
    rotation, second order otherwise; ``d gb/dt = gb x omega``).

    Parameters
    ----------
    omega, alpha : ndarray, shape (m, 3)
        rad/s, rad/s^2.
    sf : ndarray, shape (3,)
        Body-frame specific force, m/s^2.
    gb : ndarray, shape (3,) or (0,)
        m/s^2, updated in place.
    dt : float
        s.
    X : ndarray, shape (m, 12)
        Output.
    """
    m = X.shape[0]
    grav = gb.shape[0] > 0
    for i in range(m):
        w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
        a0, a1, a2 = alpha[i, 0], alpha[i, 1], alpha[i, 2]
        ww = w0 * w0 + w1 * w1 + w2 * w2
        X[i, 0] = w0 * w0 - ww
        X[i, 1] = w0 * w1 - a2
        X[i, 2] = w0 * w2 + a1
        X[i, 3] = w1 * w0 + a2
        X[i, 4] = w1 * w1 - ww
        X[i, 5] = w1 * w2 - a0
        X[i, 6] = w2 * w0 - a1
        X[i, 7] = w2 * w1 + a0
        X[i, 8] = w2 * w2 - ww
        X[i, 9] = sf[0]
        X[i, 10] = sf[1]
        X[i, 11] = sf[2]
        if grav:
            X[i, 9] -= gb[0]
            X[i, 10] -= gb[1]
            X[i, 11] -= gb[2]
            _advance_gravity(gb, w0, w1, w2, a0, a1, a2, dt)


@njit(cache=True, nogil=True)
def mean_x_true(omega, alpha, sf, gb, steps, weights, X):
    """Fill X (m, 12) with the weighted mean of ``x = [vec W; s]`` over each sample's K nodes: a window average.

    Node ``k`` of sample ``i`` is row ``i K + k`` of ``omega``, ``alpha`` (the nodes in time order);
    ``X[i] = sum_k weights[k] x(node i K + k)``. With gravity (``gb`` not empty, the body-frame
    gravity at the first node), ``gb`` is advanced in place after node ``k`` by ``steps[k]``, the
    time to the next node (the last one's: to the next sample's first node).

    Parameters
    ----------
    omega, alpha : ndarray, shape (m K, 3)
        rad/s, rad/s^2 at the nodes.
    sf : ndarray, shape (3,)
        Body-frame specific force, m/s^2.
    gb : ndarray, shape (3,) or (0,)
        m/s^2, updated in place.
    steps : ndarray, shape (K,)
        s.
    weights : ndarray, shape (K,)
        Summing to 1.
    X : ndarray, shape (m, 12)
        Output.
    """
    m = X.shape[0]
    K = weights.shape[0]
    grav = gb.shape[0] > 0
    for i in range(m):
        for c in range(12):
            X[i, c] = 0.0
        for k in range(K):
            j = i * K + k
            w0, w1, w2 = omega[j, 0], omega[j, 1], omega[j, 2]
            a0, a1, a2 = alpha[j, 0], alpha[j, 1], alpha[j, 2]
            ww = w0 * w0 + w1 * w1 + w2 * w2
            q = weights[k]
            X[i, 0] += q * (w0 * w0 - ww)
            X[i, 1] += q * (w0 * w1 - a2)
            X[i, 2] += q * (w0 * w2 + a1)
            X[i, 3] += q * (w1 * w0 + a2)
            X[i, 4] += q * (w1 * w1 - ww)
            X[i, 5] += q * (w1 * w2 - a0)
            X[i, 6] += q * (w2 * w0 - a1)
            X[i, 7] += q * (w2 * w1 + a0)
            X[i, 8] += q * (w2 * w2 - ww)
            if grav:
                X[i, 9] += q * (sf[0] - gb[0])
                X[i, 10] += q * (sf[1] - gb[1])
                X[i, 11] += q * (sf[2] - gb[2])
                _advance_gravity(gb, w0, w1, w2, a0, a1, a2, steps[k])
            else:
                X[i, 9] += q * sf[0]
                X[i, 10] += q * sf[1]
                X[i, 11] += q * sf[2]
