"""Estimators of omega from W, with their a-priori directions, compiled with numba.

From an estimate of W (package convention, :mod:`errbudget`):

.. math::

    W_S = (W + W^T)/2, \\quad M = W_S - \\tfrac12 \\mathrm{tr}(W_S) I = \\omega\\omega^T,
    \\quad \\hat\\alpha = \\mathrm{vee}(W) = \\mathrm{vee}((W - W^T)/2).

Four ways from M to omega, each fixing the global sign by an a-priori ``u``
(``omega . u >= 0``):

``'naive'``
    Square roots of the body-frame diagonal, ``|omega_i| = sqrt(M_ii)``, relative signs
    from the off-diagonal entries of the row of the largest component. The square
    root's slope is infinite at 0, so it degrades when a component of omega nears 0.
``'rotated'`` (the paper's, after Cardou & Angeles 2008)
    A rotation Q with ``Q u/|u| = (1,1,1)/sqrt(3)``; in that frame every component of
    omega has magnitude ``|omega|/sqrt(3)``, so ``omega'_i = sqrt(M'_ii)``,
    ``M' = Q M Q^T``, is well conditioned; ``omega = Q^T omega'``. Q is the smallest
    rotation taking ``u/|u|`` to ``e = (1,1,1)/sqrt(3)`` (Rodrigues,
    ``Q = c I + [v]x + v v^T/(1 + c)``, ``v = u x e``, ``c = u . e``) when ``c >= 0``;
    when ``c < 0`` the smallest rotation to ``-e`` followed by the half turn about
    ``(1,-1,0)/sqrt(2)``, which keeps Q well conditioned for every u.
``'nullspace'``
    The eigenvector of ``W_S`` with eigenvalue nearest 0 (the top eigenvector of M,
    closed-form 3x3 eigen-solution), scaled to
    ``|omega| = sqrt((lambda_max(W_S) - tr(W_S))/2) = sqrt((lambda_max(M) + tr M)/2)``,
    as the CANP estimator of M. Anderson's headtracker (``constelAngVel.m``): without
    noise the two null eigenvalues of M are 0 and this is ``sqrt(tr M)``; with noise
    it counts their noise half, which ``tr M`` counts whole.
``'nullspace_trace'``
    The same direction scaled to ``sqrt(-tr(W_S)/2) = sqrt(tr M)``, which counts the noise
    on the null eigenvalues whole (its efficiency against ``'nullspace'``'s:
    :doc:`/theory/estimation_notes`).

For an array in ``'offdiag'`` mode (nine single-axis layout) the diagonal of M is
completed from the off-diagonal entries, ``M_ii = M_ij M_ik / M_jk`` (rank one). This
is exact without noise but divides by ``omega_j omega_k``: with noise it gives large
errors (spikes) whenever two components of omega are near zero at once, whichever
estimator follows. That is a property of the layout, which does not observe the
diagonal, not of the estimators. Where the denominator is exactly zero (omega along
an axis, without noise: ``M_jk = 0``) the layout does not observe ``M_ii`` at all and
it is taken as 0 (so with omega along ``e_i`` the estimate is 0: the nine single-axis
layout cannot see a rotation about one of its axes); a completed value beyond
``+-1e300`` 1/s^2 (noise divided by a near-zero ``M_jk``) is clipped there.

Defined edge cases (the compiled kernels never divide by zero):

- a zero a-priori direction (the self-contained recurrence after an estimate of
  exactly 0, or a zero row given to ``'naive'``/``'nullspace'``) is read as
  ``(1, 1, 1)/sqrt(3)``: the rotated frame is then the body frame (Q = I) and the
  sign is the one with ``omega . (1, 1, 1) >= 0``;
- an a-priori direction whose square would underflow or overflow
  (``|u|^2`` outside ``[1e-200, 1e200]``) is rescaled by its largest component first
  (only its direction matters); infinite components (the recurrence's
  ``dt/2 (alpha + alpha)`` overflowing) keep their signs;
- the null-space method rescales M by a power of two when its largest entry lies
  outside ``[1e-60, 1e60]`` 1/s^2 (it forms products of four entries of M);
- entries of W beyond :data:`W_MAX` (1e300 1/s^2, ``|omega| ~ 1e150`` rad/s, far
  beyond :data:`errbudget.model.motion.OMEGA_RANGE`) are refused, named ``W``: the
  estimators' sums of entries of M would overflow.

A-priori direction ``u`` (the ``prior`` argument):

``'true'``
    the true omega (a perfect external reference);
``'self'``
    the paper's self-contained prior (its Eq. selfcontained),
    ``u(t_n) = omega_hat(t_{n-1}) + dt/2 (alpha_hat(t_{n-1}) + alpha_hat(t_n))``, started
    from ``prior0``; a recurrence, compiled;
array, shape (n, 3)
    given directions, e.g. an external gyro ``omega + sigma_g z``
    (:class:`~errbudget.estimation.priors.GyroPrior`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError, InputTypeError
from .._validate import as_bool, as_vector
from .base import Estimator, EstimatorRun
from .priors import parse_prior

__all__ = ["W_FORMS", "WEstimator", "WForm", "estimate", "frame_rotation", "least_squares",
           "rotation_to_equal_components", "check_W_total", "W_MAX"]

N_STATE = 7  # the state of _estimate_stack between chunks
#: the ``frame`` argument of the kernels without a rotation about (1,1,1)/sqrt(3) (a first entry > 1)
NO_FRAME = np.array([2.0, 0, 0, 0, 0, 0, 0, 0, 0])
W_MAX = 1e300  #: the largest accepted |entry| of W, 1/s^2 (module docstring)
_R3 = 1.0 / np.sqrt(3.0)
# fast-math without the no-NaN/no-inf assumptions: contraction to FMA and reciprocal
# approximations only; the kernels compare against 0 and must keep IEEE semantics there
_FAST = {"contract", "arcp", "nsz"}
_U2_LO, _U2_HI = 1e-200, 1e200  # |u|^2 outside this range: u is rescaled before use
_M_CLIP = 1e300  # bound of a completed diagonal entry ('offdiag')
_NS_LO, _NS_HI = 1e-60, 1e60  # the null-space method's range of max |M_ij| without rescaling


# fastmath=False explicitly, not by default: a callee that does not set the option inherits its caller's
# fast-math flags (numba.core.cpu: flags.inherit_if_not_set("fastmath")), and 'arcp' would turn u / m into
# u * (1/m), infinite for a subnormal m
@njit(cache=True, fastmath=False)
def _complete(a, b, c):
    """The rank-one completion ``a b / c`` ('offdiag'), in plain IEEE arithmetic (no fast-math: the
    division is exact, never a reciprocal that overflows); 0 where ``c = 0`` (the layout does not
    observe it), clipped to ``+-1e300``. Never NaN for finite a, b, c."""
    if c == 0.0:
        return 0.0
    m = a * b / c
    if m > _M_CLIP:
        return _M_CLIP
    if m < -_M_CLIP:
        return -_M_CLIP
    return m


@njit(cache=True, fastmath=False)
def _rescale_direction(u0, u1, u2):
    """A direction whose square under- or overflows, scaled by its largest component; zero -> (1, 1, 1);
    infinite components -> their signs (plain IEEE arithmetic)."""
    a0, a1, a2 = abs(u0), abs(u1), abs(u2)
    m = a0
    if a1 > m:
        m = a1
    if a2 > m:
        m = a2
    if m == 0.0:
        return 1.0, 1.0, 1.0
    if m == np.inf:
        return ((1.0 if u0 > 0 else -1.0) if a0 == np.inf else 0.0,
                (1.0 if u1 > 0 else -1.0) if a1 == np.inf else 0.0,
                (1.0 if u2 > 0 else -1.0) if a2 == np.inf else 0.0)
    return u0 / m, u1 / m, u2 / m


@njit(cache=True, fastmath=_FAST, inline="always")
def _omega_from_x(x, u0, u1, u2, method, offdiag, frame, out, i):
    """One sample: x[:9] = vec(W) row-major -> out[i] = omega_hat; returns nothing.

    ``frame`` (9,): the rotation R about (1,1,1)/sqrt(3), row-major, applied after Q in the
    rotated frame (``Q = R Q_0``); ``frame[0] > 1`` (no rotation has it) means none.

    No division by a quantity that can be zero (see the module docstring for the edge cases).
    """
    W00, W01, W02 = x[0], x[1], x[2]
    W10, W11, W12 = x[3], x[4], x[5]
    W20, W21, W22 = x[6], x[7], x[8]
    M01 = 0.5 * (W01 + W10)
    M02 = 0.5 * (W02 + W20)
    M12 = 0.5 * (W12 + W21)
    if offdiag:
        M00 = _complete(M01, M02, M12)
        M11 = _complete(M01, M12, M02)
        M22 = _complete(M02, M12, M01)
    else:
        h = 0.5 * (W00 + W11 + W22)
        M00 = W00 - h
        M11 = W11 - h
        M22 = W22 - h
    nu2 = u0 * u0 + u1 * u1 + u2 * u2
    if not (nu2 >= _U2_LO and nu2 <= _U2_HI):  # zero, tiny, huge or infinite: rescale (off the usual path)
        u0, u1, u2 = _rescale_direction(u0, u1, u2)
        nu2 = u0 * u0 + u1 * u1 + u2 * u2
    if method == 1:  # rotated frame
        # written so that 1/|u| and 1/(1 + c) = |u|/(|u| + s) do not wait on each other:
        # this is the latency chain of the self-contained recurrence. nu >= 1e-100 here, and
        # nu + sc >= nu > 0 (sc >= 0 after the flip)
        nu = np.sqrt(nu2)
        sc = (u0 + u1 + u2) * 0.5773502691896258  # = c |u|
        flip = sc < 0.0
        t = -0.5773502691896258 if flip else 0.5773502691896258
        sc = -sc if flip else sc
        inv = 1.0 / nu
        k = nu / (nu + sc)
        c = sc * inv
        # v = h x (t,t,t), h = u/|u|
        ti = t * inv
        v0 = (u1 - u2) * ti
        v1 = (u2 - u0) * ti
        v2 = (u0 - u1) * ti
        # Q = c I + [v]x + v v^T k
        q00 = c + v0 * v0 * k
        q01 = -v2 + v0 * v1 * k
        q02 = v1 + v0 * v2 * k
        q10 = v2 + v1 * v0 * k
        q11 = c + v1 * v1 * k
        q12 = -v0 + v1 * v2 * k
        q20 = -v1 + v2 * v0 * k
        q21 = v0 + v2 * v1 * k
        q22 = c + v2 * v2 * k
        if flip:  # H = [[0,-1,0],[-1,0,0],[0,0,-1]] applied on the left
            q00, q01, q02, q10, q11, q12 = -q10, -q11, -q12, -q00, -q01, -q02
            q20, q21, q22 = -q20, -q21, -q22
        if frame[0] <= 1.0:  # the free rotation about e: Q = R Q_0 still takes u to e
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = (frame[0], frame[1], frame[2], frame[3], frame[4],
                                                           frame[5], frame[6], frame[7], frame[8])
            q00, q01, q02, q10, q11, q12, q20, q21, q22 = (
                r00 * q00 + r01 * q10 + r02 * q20, r00 * q01 + r01 * q11 + r02 * q21, r00 * q02 + r01 * q12 + r02 * q22,
                r10 * q00 + r11 * q10 + r12 * q20, r10 * q01 + r11 * q11 + r12 * q21, r10 * q02 + r11 * q12 + r12 * q22,
                r20 * q00 + r21 * q10 + r22 * q20, r20 * q01 + r21 * q11 + r22 * q21, r20 * q02 + r21 * q12 + r22 * q22)
        d0 = (q00 * q00 * M00 + q01 * q01 * M11 + q02 * q02 * M22
              + 2.0 * (q00 * q01 * M01 + q00 * q02 * M02 + q01 * q02 * M12))
        d1 = (q10 * q10 * M00 + q11 * q11 * M11 + q12 * q12 * M22
              + 2.0 * (q10 * q11 * M01 + q10 * q12 * M02 + q11 * q12 * M12))
        d2 = (q20 * q20 * M00 + q21 * q21 * M11 + q22 * q22 * M22
              + 2.0 * (q20 * q21 * M01 + q20 * q22 * M02 + q21 * q22 * M12))
        p0 = np.sqrt(max(d0, 0.0))
        p1 = np.sqrt(max(d1, 0.0))
        p2 = np.sqrt(max(d2, 0.0))
        out[i, 0] = q00 * p0 + q10 * p1 + q20 * p2
        out[i, 1] = q01 * p0 + q11 * p1 + q21 * p2
        out[i, 2] = q02 * p0 + q12 * p1 + q22 * p2
        return
    if method == 0:  # naive
        m0 = np.sqrt(M00) if M00 > 0.0 else 0.0
        m1 = np.sqrt(M11) if M11 > 0.0 else 0.0
        m2 = np.sqrt(M22) if M22 > 0.0 else 0.0
        if M00 >= M11 and M00 >= M22:
            w0 = m0
            w1 = m1 if M01 >= 0.0 else -m1
            w2 = m2 if M02 >= 0.0 else -m2
        elif M11 >= M22:
            w1 = m1
            w0 = m0 if M01 >= 0.0 else -m0
            w2 = m2 if M12 >= 0.0 else -m2
        else:
            w2 = m2
            w0 = m0 if M02 >= 0.0 else -m0
            w1 = m1 if M12 >= 0.0 else -m1
    else:  # null space: top eigenvector of M
        big = max(abs(M00), abs(M11), abs(M22), abs(M01), abs(M02), abs(M12))
        k2 = 0  # M was multiplied by 2**-k2 (k2 even, so sqrt(tr M) scales back exactly)
        if big > 0.0 and not (big >= _NS_LO and big <= _NS_HI):
            k2 = math.frexp(big)[1]
            k2 -= k2 & 1
            M00, M11, M22 = math.ldexp(M00, -k2), math.ldexp(M11, -k2), math.ldexp(M22, -k2)
            M01, M02, M12 = math.ldexp(M01, -k2), math.ldexp(M02, -k2), math.ldexp(M12, -k2)
        tr = M00 + M11 + M22
        q = tr / 3.0
        p1 = M01 * M01 + M02 * M02 + M12 * M12
        a0 = M00 - q
        a1 = M11 - q
        a2 = M22 - q
        p = np.sqrt((a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * p1) / 6.0)
        if p == 0.0:
            lam = q
        else:
            b00, b11, b22 = a0 / p, a1 / p, a2 / p
            b01, b02, b12 = M01 / p, M02 / p, M12 / p
            r = 0.5 * (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02))
            r = min(1.0, max(-1.0, r))
            lam = q + 2.0 * p * np.cos(np.arccos(r) / 3.0)
        # rows of M - lam I; the longest cross product of two rows spans the null space
        r00, r11, r22 = M00 - lam, M11 - lam, M22 - lam
        c0x = M01 * M12 - M02 * r11
        c0y = M02 * M01 - r00 * M12
        c0z = r00 * r11 - M01 * M01
        c1x = M01 * r22 - M02 * M12
        c1y = M02 * M02 - r00 * r22
        c1z = r00 * M12 - M01 * M02
        c2x = r11 * r22 - M12 * M12
        c2y = M12 * M02 - M01 * r22
        c2z = M01 * M12 - r11 * M02
        n0 = c0x * c0x + c0y * c0y + c0z * c0z
        n1 = c1x * c1x + c1y * c1y + c1z * c1z
        n2 = c2x * c2x + c2y * c2y + c2z * c2z
        if n0 >= n1 and n0 >= n2:
            e0, e1, e2, nn = c0x, c0y, c0z, n0
        elif n1 >= n2:
            e0, e1, e2, nn = c1x, c1y, c1z, n1
        else:
            e0, e1, e2, nn = c2x, c2y, c2z, n2
        if method == 2:  # |omega|^2 = (lambda_max(M) + tr M)/2: the noise on the null eigenvalues counts half
            m2 = 0.5 * (lam + tr)
        else:  # 'nullspace_trace': |omega|^2 = tr M = -tr(W_S)/2
            m2 = tr
        mag = np.sqrt(m2) if m2 > 0.0 else 0.0
        if k2 != 0:
            mag = math.ldexp(mag, k2 // 2)
        if nn > 0.0:
            f = mag / np.sqrt(nn)
        else:
            f = 0.0
        w0, w1, w2 = e0 * f, e1 * f, e2 * f
    if w0 * u0 + w1 * u1 + w2 * u2 < 0.0:
        w0, w1, w2 = -w0, -w1, -w2
    out[i, 0] = w0
    out[i, 1] = w1
    out[i, 2] = w2


@njit(cache=True, nogil=True)
def least_squares(Y, P, X):
    """``X[i] = P @ Y[i]``: the least-squares ``x = [vec W; s]`` of each sample's readings.

    Twelve accumulators per row, summed over the elements in order: the same numbers
    for a row whatever the number of rows (unlike a BLAS product), so the simulator's
    results do not depend on the chunk size.

    Parameters
    ----------
    Y : ndarray, shape (m, E)
        Readings, m/s^2.
    P : ndarray, shape (12, E)
        The array's least-squares map (:attr:`errbudget.Array.pinv`).
    X : ndarray, shape (m, 12)
        Output.
    """
    m, E = Y.shape
    PT = np.ascontiguousarray(P.T)  # (E, 12): one element's twelve weights side by side
    for i in range(m):
        x0 = x1 = x2 = x3 = x4 = x5 = x6 = x7 = x8 = x9 = x10 = x11 = 0.0
        for e in range(E):
            y = Y[i, e]
            r = PT[e]
            x0 += r[0] * y
            x1 += r[1] * y
            x2 += r[2] * y
            x3 += r[3] * y
            x4 += r[4] * y
            x5 += r[5] * y
            x6 += r[6] * y
            x7 += r[7] * y
            x8 += r[8] * y
            x9 += r[9] * y
            x10 += r[10] * y
            x11 += r[11] * y
        X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5] = x0, x1, x2, x3, x4, x5
        X[i, 6], X[i, 7], X[i, 8], X[i, 9], X[i, 10], X[i, 11] = x6, x7, x8, x9, x10, x11


@njit(cache=True, nogil=True, fastmath=_FAST)
def _estimate_stack(X, method, offdiag, prior_kind, prior, dt, state, out_w, out_a, frame):
    """omega_hat, alpha_hat for a stack of x = [vec(W); ...] rows, shape (n, >=9).

    ``frame`` (9,): as in :func:`_omega_from_x` (:data:`NO_FRAME` for none).

    ``state`` (7,) carries the self-contained prior across calls:
    [omega_hat(n-1) (3), alpha_hat(n-1) (3), started flag]. Returns the sum of the
    absolute values of every W entry read: at most :data:`W_MAX` when every entry is
    finite and within range (the check of the input, off the recurrence's critical
    path; :func:`check_W_total` reads it).
    """
    n = X.shape[0]
    total = 0.0
    hdt = 0.5 * dt
    pw0, pw1, pw2 = state[0], state[1], state[2]
    pa0, pa1, pa2 = state[3], state[4], state[5]
    started = state[6] != 0.0
    for i in range(n):
        x = X[i]
        total += (abs(x[0]) + abs(x[1]) + abs(x[2]) + abs(x[3]) + abs(x[4]) + abs(x[5]) + abs(x[6]) + abs(x[7])
                  + abs(x[8]))
        a0 = 0.5 * (x[7] - x[5])
        a1 = 0.5 * (x[2] - x[6])
        a2 = 0.5 * (x[3] - x[1])
        out_a[i, 0] = a0
        out_a[i, 1] = a1
        out_a[i, 2] = a2
        if prior_kind == 1:
            if not started:
                u0, u1, u2 = prior[0, 0], prior[0, 1], prior[0, 2]
                started = True
            else:
                u0 = pw0 + hdt * (pa0 + a0)
                u1 = pw1 + hdt * (pa1 + a1)
                u2 = pw2 + hdt * (pa2 + a2)
        else:
            u0, u1, u2 = prior[i, 0], prior[i, 1], prior[i, 2]
        _omega_from_x(x, u0, u1, u2, method, offdiag, frame, out_w, i)
        pw0, pw1, pw2 = out_w[i, 0], out_w[i, 1], out_w[i, 2]
        pa0, pa1, pa2 = a0, a1, a2
    state[0], state[1], state[2] = pw0, pw1, pw2
    state[3], state[4], state[5] = pa0, pa1, pa2
    state[6] = 1.0 if started else 0.0
    return total


def check_W_total(total, X, name):
    """Raise ValueError (naming ``name``) if the W rows ``X`` (n, >= 9) read by :func:`_estimate_stack`
    hold a non-finite entry or one beyond :data:`W_MAX`; ``total`` is the kernel's return value (the
    rows are only scanned again when it exceeds W_MAX).

    Parameters
    ----------
    total : float
        Sum of the absolute values of the entries read.
    X : ndarray, shape (n, 9) or (n, 12)
        The rows (their first nine columns, vec W, are checked).
    name : str
        Named in the message.
    """
    if total <= W_MAX:
        return
    W = X[:, :9]
    finite = np.isfinite(W)
    if not finite.all():
        bad = int(W.size - np.count_nonzero(finite))
        raise InputError(name, f"expected finite values, found {bad} NaN or infinite entr"
                         f"{'y' if bad == 1 else 'ies'} of W")
    big = float(np.abs(W).max())
    if big > W_MAX:
        raise InputError(name, f"an entry of W is {big:.3g} 1/s^2, beyond the estimators' range "
                         f"{W_MAX:g} 1/s^2 (|omega| ~ 1e150 rad/s)")


def estimate(W, prior, estimator="rotated", dt=None, prior0=None, offdiag=False):
    """Estimate omega and alpha from a stack of W.

    Parameters
    ----------
    W : array_like, shape (n, 3, 3) or (3, 3)
        Estimated W, 1/s^2, package convention.
    prior : 'self' or array_like, shape (n, 3) or (3,)
        A-priori directions (only their direction and sign matter), rad/s; or
        ``'self'`` for the paper's self-contained recurrence.
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'}
    dt : float, optional
        Sample interval, s; required with ``prior='self'``.
    prior0 : array_like, shape (3,), optional
        Start of the self-contained recurrence, rad/s; required with ``prior='self'``,
        refused with given directions (it would be ignored).
    offdiag : bool, optional
        Complete the diagonal of M from its off-diagonal entries (arrays in mode
        ``'offdiag'``; the diagonal of W is ignored).

    Returns
    -------
    omega_hat : ndarray, shape (n, 3) or (3,)
        rad/s.
    alpha_hat : ndarray, shape (n, 3) or (3,)
        rad/s^2.

    Raises
    ------
    ValueError
        If an input is not finite or wrongly shaped, an entry of W exceeds
        :data:`W_MAX`, a prior direction is zero where the rotated estimator needs
        one, or ``prior0`` is given with given directions.
    TypeError
        If ``W`` or a direction is not numeric, or ``estimator`` is not a name.
    """
    try:
        W = np.asarray(W, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputTypeError("W", f"expected an array of numbers, got {type(W).__name__} ({exc})") from None
    if W.ndim not in (2, 3) or W.shape[-2:] != (3, 3):
        raise InputError("W", f"expected shape (3, 3) or (n, 3, 3), got {W.shape}")
    offdiag = as_bool(offdiag, "offdiag")
    single = W.ndim == 2
    n = 1 if single else len(W)
    X = np.ascontiguousarray(W.reshape(n, 9))
    est = _w_estimator(estimator)
    state = np.zeros(N_STATE)
    p, kind, dt = parse_prior(prior, n, dt, prior0, need_direction=est.needs_direction)
    out_w, out_a = np.empty((n, 3)), np.empty((n, 3))
    total = _estimate_stack(X, est.code, offdiag, kind, p, float(dt), state, out_w, out_a, est.frame)
    check_W_total(total, X, "W")
    return (out_w[0], out_a[0]) if single else (out_w, out_a)


def rotation_to_equal_components(u, frame_angle=0.0):
    """The rotation Q of the rotated-frame estimator, ``Q u/|u| = (1,1,1)/sqrt(3)``.

    Parameters
    ----------
    u : array_like, shape (3,)
        A-priori direction (non-zero).
    frame_angle : float
        The free rotation about ``(1,1,1)/sqrt(3)`` after it, rad (:func:`frame_rotation`).

    Returns
    -------
    ndarray, shape (3, 3)
        Proper rotation (det +1), as used by ``estimator='rotated'`` (with that frame angle).
    """
    u = as_vector(u, "u")
    m = np.abs(u).max()
    if m == 0:
        raise InputError("u", "expected a non-zero direction")
    # the same construction as the compiled kernel (_omega_from_x, method 1)
    with np.errstate(over="ignore", under="ignore"):
        nu2 = float(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    if not _U2_LO <= nu2 <= _U2_HI:
        u = u / m  # only the direction matters: as the kernel does when |u|^2 would under- or overflow
    h = u / np.linalg.norm(u)
    c = h.sum() * _R3
    t = _R3 * (-1.0 if c < 0 else 1.0)
    c = abs(c)
    v = np.cross(h, np.full(3, t))
    from ..model.kinematics import skew

    Q = c * np.eye(3) + skew(v) + np.outer(v, v) / (1.0 + c)
    if t < 0:
        Q = np.array([[0, -1, 0], [-1, 0, 0], [0, 0, -1.0]]) @ Q
    return Q if frame_angle == 0 else frame_rotation(frame_angle) @ Q


def frame_rotation(angle):
    """The rotation by ``angle`` about ``e = (1,1,1)/sqrt(3)``: the freedom of the rotated frame.

    Any ``R Q`` with ``R e = e`` takes the prior direction to e as Q does, so the
    rotated-frame estimator is defined up to R; R by ``2 pi/3`` permutes the axes and
    gives the same estimate (the angle matters modulo ``2 pi/3``).

    Parameters
    ----------
    angle : float
        rad.

    Returns
    -------
    ndarray, shape (3, 3)
        ``cos(a) I + sin(a) [e]x + (1 - cos(a)) e e^T``.
    """
    from .._validate import as_float

    a = as_float(angle, "frame_angle")
    e = np.full(3, _R3)
    ex = np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]])
    return np.cos(a) * np.eye(3) + np.sin(a) * ex + (1.0 - np.cos(a)) * np.outer(e, e)




# ------------------------------------------------------------------------ the records
def _rotated_form(S, M, u, frame_angle):
    """SymPy: the rotated frame, both branches of Q (the first where ``u . (1,1,1) >= 0``, as the kernel)."""
    import sympy as sp

    frame = None if frame_angle == 0 else sp.Matrix(3, 3, [sp.Float(repr(float(x)), 17)
                                                           for x in frame_rotation(frame_angle).reshape(9)])
    return u[0] + u[1] + u[2], (S.rotated_estimator_expr(M, u, flip=False, frame=frame),
                                S.rotated_estimator_expr(M, u, flip=True, frame=frame))


def _naive_form(S, M, u, frame_angle):
    """SymPy: ``sign(u_i) sqrt(M_ii)``, the sign written as ``u_i/|u_i|`` (smooth where ``u_i != 0``)."""
    import sympy as sp

    return None, (sp.Matrix([u[i] / sp.sqrt(u[i] ** 2) * sp.sqrt(M[i, i]) for i in range(3)]),)


def _nullspace_form(magnitude):
    def form(S, M, u, frame_angle):
        """SymPy: ``u`` plus the first-order change of the null space for ``dM = M - u u^T`` (exact to first
        order at the nominal point, which is all the Jacobian needs)."""
        return None, (u + S.nullspace_first_order(u, M - u * u.T, magnitude),)

    return form


@dataclass(frozen=True)
class WForm:
    """What makes one estimator from W: its branch of the kernel and its symbolic form.

    Attributes
    ----------
    code : int
        The ``method`` of :func:`_omega_from_x` (its branch of the compiled kernel).
    needs_direction : bool
        It refuses a zero a-priori direction (given directions are checked).
    has_frame : bool
        It has a free frame angle (``WEstimator(frame_angle=...)``).
    form : callable
        ``(S, M, u, frame_angle) -> (selector, branches)``: :meth:`Estimator.symbolic_form`
        (``S`` is :mod:`errbudget.analysis.symbolic`).
    singular_hint : str or None
        :attr:`Estimator.singular_hint`.
    """

    code: int
    needs_direction: bool
    has_frame: bool
    form: object
    singular_hint: str | None = None


#: the estimators from W, by name: a new one is a branch of :func:`_omega_from_x` and an entry here (and its name
#: in :mod:`errbudget.estimation.registry`)
W_FORMS = {
    "naive": WForm(0, False, False, _naive_form,
                   "the naive estimator's square root sqrt(M_ii) has an infinite slope where a component of omega is "
                   "zero; the 'rotated' estimator has none"),
    "rotated": WForm(1, True, True, _rotated_form),
    "nullspace": WForm(2, False, False, _nullspace_form("eigen")),
    "nullspace_trace": WForm(3, False, False, _nullspace_form("trace")),
}


class _WRun(EstimatorRun):
    def __init__(self, code, array, prior, dt, needs_direction, frame):
        self.code, self.prior, self.dt, self.frame = code, prior, float(dt), frame
        self.offdiag = array.mode == "offdiag"
        self.P = np.ascontiguousarray(array.pinv)
        self.state = np.zeros(N_STATE)
        self.needs_direction = needs_direction and not prior.is_recurrence

    def step(self, Y, prior, t):
        from .priors import check_directions

        m = len(Y)
        X = np.empty((m, 12))
        least_squares(np.ascontiguousarray(Y), self.P, X)  # the same rounding in every chunk
        if self.needs_direction:
            if self.prior.name == "true":
                check_directions(np.asarray(prior), "motion", t, "the true omega (prior 'true')")
            else:
                check_directions(np.asarray(prior), "prior", t, "the gyro's direction")
        w, a = np.empty((m, 3)), np.empty((m, 3))
        total = _estimate_stack(X, self.code, self.offdiag, self.prior.kind, np.ascontiguousarray(prior), self.dt,
                                self.state, w, a, self.frame)
        if not total <= W_MAX:
            if not np.all(np.isfinite(X[:, :9])):
                raise InputError("readings", "non-finite readings (NaN or infinite) reached the estimator")
            check_W_total(total, X, "readings")
        return w, a, X


class WEstimator(Estimator):
    """An estimator from the least-squares W of the readings (``consumes = 'W'``).

    Parameters
    ----------
    name : {'naive', 'rotated', 'nullspace', 'nullspace_trace'}
        A key of :data:`W_FORMS` (or any name, with ``form``).
    frame_angle : float
        ``'rotated'`` only: the free rotation of the rotated frame about
        ``(1,1,1)/sqrt(3)``, rad (``Q = R(frame_angle) Q_0``; 0 is the paper's frame,
        the angle matters modulo ``2 pi/3``; :func:`errbudget.analysis.frames.optimal_frame`
        finds the one of least linearised error for an array).
    form : WForm, optional
        The estimator's form (default ``W_FORMS[name]``).
    """

    consumes = "W"
    linearisation = "jacobian"
    _CODES = {k: v.code for k, v in W_FORMS.items()}

    def __init__(self, name, frame_angle=0.0, form=None):
        from .._validate import as_float

        if form is None:
            if not isinstance(name, str) or name not in W_FORMS:
                raise InputError("name", f"expected one of {', '.join(map(repr, W_FORMS))}, got {name!r:.60}")
            form = W_FORMS[name]
        elif not isinstance(form, WForm) or not isinstance(name, str) or not name:
            raise InputTypeError("form", f"expected a WForm and a name, got {type(form).__name__} for {name!r:.60}")
        angle = as_float(frame_angle, "frame_angle", "rad")
        if angle != 0 and not form.has_frame:
            raise InputError("frame_angle", f"only the 'rotated' estimator has a frame to turn, not {name!r}")
        self.name, self.form = name, form
        self.code = form.code
        self.needs_direction = form.needs_direction
        self.singular_hint = form.singular_hint
        self.frame_angle = math.remainder(angle, 2 * math.pi / 3) if angle else 0.0

    @property
    def frame(self):
        """The kernels' ``frame`` argument: the rotation about (1,1,1)/sqrt(3), row-major, shape (9,)."""
        return NO_FRAME if self.frame_angle == 0 else frame_rotation(self.frame_angle).reshape(9)

    @property
    def key(self):
        """``(name, frame_angle)``: what identifies the estimator's compiled functions."""
        return (self.name, self.frame_angle)

    def symbolic_form(self, S, M, u):
        """See :meth:`Estimator.symbolic_form` (its :class:`WForm`'s ``form``, at this frame angle).

        Parameters
        ----------
        S : module
            :mod:`errbudget.analysis.symbolic`.
        M : sympy.Matrix, shape (3, 3)
            1/s^2.
        u : sympy.Matrix, shape (3, 1)
            rad/s.

        Returns
        -------
        selector : sympy.Expr or None
        branches : tuple of sympy.Matrix
        """
        return self.form.form(S, M, u, self.frame_angle)

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: arrays observable only nonlinearly have no W.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            Unused.
        """
        if array.mode == "nonlinear":
            raise InputError("estimator", f"array {array.name!r} observes omega only nonlinearly (mode "
                             f"'nonlinear'); {self.name!r} needs W, use estimator='ml'")

    def start(self, array, prior, dt, sigma=None):
        self.check(array)
        return _WRun(self.code, array, prior, dt, self.needs_direction, self.frame)

    def __repr__(self):
        if self.frame_angle:
            return f"<estimator {self.name!r} ({self.consumes}), frame angle {self.frame_angle:.6g} rad>"
        return super().__repr__()


_W_RECORDS = {}  # the records of W_FORMS, made on first use


def _w_estimator(estimator):
    """The WEstimator of :func:`estimate`'s ``estimator`` (a name of :data:`W_FORMS` or a WEstimator)."""
    if isinstance(estimator, WEstimator):
        return estimator
    if isinstance(estimator, Estimator):
        raise InputError("estimator", f"{estimator.name!r} works on the readings, not on W; use estimate_ml()")
    if not isinstance(estimator, str):
        raise InputTypeError("estimator", f"expected a name, one of {sorted(W_FORMS)}, or a WEstimator; got "
                        f"{type(estimator).__name__} {estimator!r:.60}")
    if estimator not in W_FORMS:
        raise InputError("estimator", f"expected one of the estimators from W {sorted(W_FORMS)}, got {estimator!r:.60} "
                         "(the maximum-likelihood estimator on the readings is estimate_ml())")
    if estimator not in _W_RECORDS:
        _W_RECORDS[estimator] = WEstimator(estimator)
    return _W_RECORDS[estimator]
