"""A fixed-interval (Rauch-Tung-Striebel) smoother of the fused filter, for recorded runs.

The fused filter (:mod:`.fusion`) estimates omega at sample k from the samples up to k.
A recorded run has them all: the smoother estimates omega at every sample from the whole
record, with the filter's model (its equations are :mod:`.fusion`'s module docstring).

forward
    The fused filter itself (:func:`errbudget.estimation.fusion.run_chunk`, one sample at
    a time), keeping per sample its updated state ``xi_k|k`` (``xi = omega + dt/2 a``)
    and covariance ``P_k|k``, its prediction of the next sample ``xi_k+1|k``, ``P_k+1|k``,
    and the smoother's gain ``G_k = P_k|k F_k^T P_k+1|k^-1``. ``F_k = I - J_k H_k`` is the
    filter's transition once the correlation of the step's noise with the update's is
    taken out (``J = M R_e^-1``, :mod:`.fusion`): the filter's prediction is
    ``xi_k+1|k = F_k xi_k|k + (known terms)``, ``P_k+1|k = F_k P_k|k F_k^T + Q'_k``, and the
    remaining noise (``Q'``) is white and independent of every update, which is what the
    Rauch-Tung-Striebel recursion needs. ``P_k|k`` and ``F_k`` are formed again from the
    filter's prediction ``xi_k|k-1`` (the same Jacobian H, the same ``R_e`` and ``M``); the
    states and ``P_k+1|k`` are the filter's own.
backward
    ``xi_k|n = xi_k|k + G_k (xi_k+1|n - xi_k+1|k)``,
    ``P_k|n = P_k|k + G_k (P_k+1|n - P_k+1|k) G_k^T`` (:func:`rts_backward`), from the last
    sample (where the smoother is the filter) to the first.
omega
    The state is ``xi_k = omega_k + dt/2 a_k`` and the filter's step
    ``xi_k+1 = xi_k + dt (alpha_hat_k + alpha_hat_k+1)/2 - dt a_k``, so
    ``omega_k = (xi_k + xi_k+1 - dt (alpha_hat_k + alpha_hat_k+1)/2) / 2``: its smoothed
    mean from ``xi_k|n`` and ``xi_k+1|n``, its covariance
    ``(P_k|n + P_k+1|n + C + C^T) / 4`` with the smoothed cross-covariance
    ``C = cov(xi_k, xi_k+1 | all) = G_k P_k+1|n``. At the last sample (no xi_k+1) omega is
    the filter's ``omega_hat`` and std, exactly.

Like the filter it is an extended one: linearised at the filter's predictions (not
iterated), so where the filter's linearisation fails (rates so low that W_S carries
almost no information on omega, :mod:`.fusion`) so does the smoother's covariance.

It needs the whole record, so it is fed one of two ways:

- :func:`rts_smooth` on a recorded run's least-squares W (``simulate(..., keep_W=True)``,
  a result file's ``W_hat``), with the elements' white noise and dt;
- the ``'rts'`` record (:class:`RTSSmoother`, through ``simulate``): a run of one chunk
  (``chunk`` >= the run's samples; the default chunk holds 32768, 8192 s at dt = 0.25 s).
  The records' interface hands an estimator one chunk at a time and does not say how
  many follow, so the record smooths the chunk it is given and refuses a second one
  (ValueError naming ``chunk``): a run of several chunks is smoothed with
  :func:`rts_smooth` on its recorded W.

Memory: :data:`BYTES_PER_SAMPLE` (336 B) a sample at its peak (the forward pass), beside
the caller's W: 42 float64, the filter's output (omega_hat, alpha_hat, std: 9), its states
(``xi_k|k``, ``xi_k+1|k``: 6) and the three 3 x 3 matrices ``P_k|k``, ``P_k+1|k``, ``G_k``
(27, kept full for the backward pass); the smoothed omega and std (6) are made once
``xi_k+1|k`` and ``P_k+1|k`` are freed. A W that is not C-contiguous float64 (a run's
``W_hat`` is a view of its least-squares rows) is copied first: 72 B a sample more
(measured with tracemalloc on 8e4 samples: 336 B and 418 B a sample). A run above the
memory budget (:func:`errbudget._validate.check_memory`) is refused before anything is
allocated.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError
from .._validate import check_memory
from .base import EstimatorRun
from .filters import FusedEstimator, filter_failure, filter_rows, noise_needed
from .fusion import (alpha_of, check_sigma, cholesky_in_place, correlated_noise, forward_substitute, fused_noise,
                     initial_state, inv3_symmetric, run_chunk, ws_jacobian)

__all__ = ["BYTES_PER_SAMPLE", "RTSSmoother", "Smoothed", "rts_backward", "rts_smooth"]

#: bytes a sample of the smoother's working arrays at their peak (42 float64: the module docstring), beside its input
BYTES_PER_SAMPLE = 8 * 42


@dataclass(frozen=True)
class Smoothed:
    """A run smoothed by :func:`rts_smooth`.

    Attributes
    ----------
    omega_hat, omega_std : ndarray, shape (n, 3)
        The smoothed omega and its own standard deviation, rad/s.
    alpha_hat : ndarray, shape (n, 3)
        ``vee(W_A)`` of each sample (the filter's alpha_hat), rad/s^2.
    filtered, filtered_std : ndarray, shape (n, 3)
        The fused filter's omega_hat and own std on the same record (its forward pass), rad/s.
    """

    omega_hat: np.ndarray
    omega_std: np.ndarray
    alpha_hat: np.ndarray
    filtered: np.ndarray
    filtered_std: np.ndarray


@njit(cache=True, nogil=True)
def _forward(X, Q, R, C, dt, state, w, a, std, xf, xp, Pf, Pn, G):  # pragma: no cover - compiled
    """The fused filter over the rows ``X`` (n, >= 9), one sample at a time, keeping what the backward pass reads.

    Writes the filter's ``w`` (omega_hat), ``a`` (alpha_hat), ``std`` (n, 3); ``xf`` (``xi_k|k``), ``xp``
    (``xi_k+1|k`` without the next sample's trapezoid, the filter's state after k) (n, 3); ``Pf`` (``P_k|k``),
    ``Pn`` (``P_k+1|k``), ``G`` (the smoother's gain) (n, 3, 3). Returns the first sample where the filter or
    the smoother's gain fails, or -1.
    """
    n = X.shape[0]
    w1, a1, s1 = np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3))
    H = np.empty((6, 3))
    L = np.empty((6, 6))
    M = np.empty((3, 6))
    Y = np.empty((6, 6))  # L^-1 [H, M^T]
    Pm = np.empty((3, 3))
    Im = np.empty((3, 3))
    In = np.empty((3, 3))
    F = np.empty((3, 3))
    B = np.empty((3, 3))
    xm = np.empty(3)
    hdt = 0.5 * dt
    for k in range(n):
        x = X[k]
        al = alpha_of(x)
        started = state[15] != 0.0
        for i in range(3):  # the filter's prediction at k (as run_chunk forms it)
            xm[i] = state[i] + hdt * (state[12 + i] + al[i]) if started else state[i]
            for j in range(3):
                Pm[i, j] = state[3 + 3 * i + j]
        if run_chunk(X[k:k + 1], Q, R, C, dt, state, w1, a1, s1, True) >= 0:
            return k
        for i in range(3):
            w[k, i], a[k, i], std[k, i] = w1[0, i], a1[0, i], s1[0, i]
            if k > 0:  # xi_k|k-1 of the previous sample: its trapezoid, now that this sample's alpha_hat is known
                xp[k - 1, i] += hdt * (a[k - 1, i] + a[k, i])
            xf[k, i] = 2.0 * w1[0, i] - state[i]  # omega_hat = xi+ + J e/2, the state xi+ + J e
            xp[k, i] = state[i]
            for j in range(3):
                Pn[k, i, j] = state[3 + 3 * i + j]
        # P_k|k and F = I - J H at the prediction, as the filter's update forms them
        Ht = ws_jacobian(xm[0], xm[1], xm[2])
        for m in range(6):
            for i in range(3):
                H[m, i] = Ht[m][i]
        correlated_noise(H, Q, R, C, dt, L, M)
        if not cholesky_in_place(L, 6):
            return k
        for m in range(6):
            for i in range(3):
                Y[m, i] = H[m, i]
                Y[m, 3 + i] = M[i, m]
        forward_substitute(L, Y, 6, 6)
        if not inv3_symmetric(Pm, Im) > 0.0:
            return k
        for i in range(3):
            for j in range(3):
                acc = 0.0
                acc2 = 0.0
                for m in range(6):
                    acc += Y[m, i] * Y[m, j]
                    acc2 += Y[m, 3 + i] * Y[m, j]
                Im[i, j] += acc  # P^-1 + H^T R_e^-1 H
                F[i, j] = (1.0 if i == j else 0.0) - acc2  # I - J H
        if not inv3_symmetric(Im, B) > 0.0:
            return k
        for i in range(3):
            for j in range(3):
                Pf[k, i, j] = 0.5 * (B[i, j] + B[j, i])
        if not inv3_symmetric(Pn[k], In) > 0.0:
            return k
        for i in range(3):  # B = P_k|k F^T
            for j in range(3):
                B[i, j] = Pf[k, i, 0] * F[j, 0] + Pf[k, i, 1] * F[j, 1] + Pf[k, i, 2] * F[j, 2]
        for i in range(3):  # G = P_k|k F^T P_k+1|k^-1
            for j in range(3):
                G[k, i, j] = B[i, 0] * In[0, j] + B[i, 1] * In[1, j] + B[i, 2] * In[2, j]
    return -1


@njit(cache=True, nogil=True)
def rts_backward(xs, Ps, x_pred, P_pred, G):  # pragma: no cover - compiled
    """The Rauch-Tung-Striebel backward pass, in place: filtered states and covariances become smoothed ones.

    For a state-space model ``x_k+1 = F_k x_k + b_k + v_k`` (v white, independent of the
    measurements' noise) and a Kalman filter's ``x_k|k``, ``P_k|k``, ``x_k+1|k``,
    ``P_k+1|k`` and gain ``G_k = P_k|k F_k^T P_k+1|k^-1``, from the last sample back:
    ``x_k|n = x_k|k + G_k (x_k+1|n - x_k+1|k)``, ``P_k|n = P_k|k + G_k (P_k+1|n - P_k+1|k) G_k^T``.

    Parameters
    ----------
    xs : ndarray, shape (n, d)
        ``x_k|k`` in, ``x_k|n`` out.
    Ps : ndarray, shape (n, d, d)
        ``P_k|k`` in, ``P_k|n`` out.
    x_pred : ndarray, shape (n, d)
        ``x_k+1|k`` (the last row not read).
    P_pred : ndarray, shape (n, d, d)
        ``P_k+1|k`` (the last not read).
    G : ndarray, shape (n, d, d)
        The gains (the last not read).
    """
    n, d = xs.shape
    D = np.empty((d, d))
    GD = np.empty((d, d))
    for k in range(n - 2, -1, -1):
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += G[k, i, j] * (xs[k + 1, j] - x_pred[k, j])
            xs[k, i] += acc
        for i in range(d):
            for j in range(d):
                D[i, j] = Ps[k + 1, i, j] - P_pred[k, i, j]
        for i in range(d):
            for j in range(d):
                acc = 0.0
                for p in range(d):
                    acc += G[k, i, p] * D[p, j]
                GD[i, j] = acc
        for i in range(d):
            for j in range(i, d):
                acc = 0.0
                for p in range(d):
                    acc += GD[i, p] * G[k, j, p]
                v = Ps[k, i, j] + acc
                Ps[k, i, j] = v
                Ps[k, j, i] = v


@njit(cache=True, nogil=True)
def _omega(xs, Ps, G, a, dt, w, std):  # pragma: no cover - compiled
    """omega and its std from the smoothed states (the module docstring), in place for samples 0..n-2.
    Returns the first sample whose variance is not > 0, or -1."""
    n = xs.shape[0]
    hdt = 0.5 * dt
    for k in range(n - 1):
        for i in range(3):
            w[k, i] = 0.5 * (xs[k, i] + xs[k + 1, i] - hdt * (a[k, i] + a[k + 1, i]))
            # (P_k|n + P_k+1|n + G P_k+1|n + (G P_k+1|n)^T) / 4, diagonal
            c = 0.0
            for p in range(3):
                c += G[k, i, p] * Ps[k + 1, p, i]
            v = 0.25 * (Ps[k, i, i] + Ps[k + 1, i, i] + 2.0 * c)
            if not v > 0.0:
                return k
            std[k, i] = np.sqrt(v)
    return -1


def _smooth_rows(X, Q, R, C, dt, state):
    """The smoother over checked rows ``X`` (n, >= 9) from the filter's initial ``state``: ``(Smoothed, bad, where)``,
    ``bad`` the first failing sample (-1: none) and ``where`` 'forward' or 'omega'."""
    n = len(X)
    w, a, std = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    xf, xp = np.empty((n, 3)), np.empty((n, 3))
    Pf, Pn, G = np.empty((n, 3, 3)), np.empty((n, 3, 3)), np.empty((n, 3, 3))
    bad = _forward(X, Q, R, C, dt, state, w, a, std, xf, xp, Pf, Pn, G)
    if bad >= 0:
        return None, bad, "forward"
    rts_backward(xf, Pf, xp, Pn, G)
    del xp, Pn
    ws, ss = w.copy(), std.copy()  # the last sample stays the filter's
    bad = _omega(xf, Pf, G, a, dt, ws, ss)
    if bad >= 0:
        return None, bad, "omega"
    return Smoothed(ws, ss, a, w, std), -1, ""


def _refusal(bad, where, t, omega, readings, Q, R, C, dt):
    """The ValueError of the smoother stopped at sample ``bad`` (``omega``: the filter's state there, rad/s)."""
    if where == "forward":
        return filter_failure("RTS smoother's forward pass (the fused filter)", bad, t, omega, readings, Q, R, C, dt)
    return InputError("readings", f"the RTS smoother's covariance of omega lost positive definiteness at sample {bad} "
                      f"(t = {t:.6g} s): the filter's linearisation does not hold there")


def rts_smooth(W, array, sigma, dt, direction=None, P0=None):
    """Smooth a recorded run: the fused filter forward, the Rauch-Tung-Striebel pass backward (the module docstring).

    Parameters
    ----------
    W : array_like, shape (n, 3, 3)
        The least-squares W of each sample of the run, in time order, 1/s^2 (a run's
        ``W_hat``: ``simulate(..., keep_W=True)``, or a result file's).
    array : errbudget.Array
        The array that recorded it (mode ``'full'``).
    sigma : float or array_like, shape (E,)
        White noise per element at the sample interval, m/s^2 (the filter's noise
        covariances: :func:`errbudget.estimation.fusion.fused_noise`).
    dt : float
        Sample interval, s.
    direction : array_like, shape (3,), optional
        A direction for the sign of the first estimate (the run's prior direction at
        its first sample; default: ``omega . (1,1,1) >= 0``), rad/s.
    P0 : array_like, shape (3, 3), optional
        As :class:`errbudget.estimation.filters.FusedEstimator`, (rad/s)^2.

    Returns
    -------
    Smoothed

    Raises
    ------
    TypeError
        ``array`` not an Array, ``sigma`` or ``P0`` not real.
    ValueError
        Naming the parameter: ``W`` of the wrong shape, not finite, or too long for the
        memory budget (:data:`BYTES_PER_SAMPLE` a sample); ``array`` not in mode
        ``'full'``; ``sigma``, ``dt``, ``direction``, ``P0``; ``readings`` or ``motion``
        where the filter fails (as the ``'fused'`` estimator's run).

    Examples
    --------
    >>> import errbudget as eb
    >>> arr = eb.Array.paper(1.0)
    >>> r = eb.simulate(arr, eb.ConstantRotation.paper(0.1), eb.SensorErrors(noise=4.4e-5), duration=200.0,
    ...                 dt=0.25, estimator="fused", keep_W=True, seed=1)
    >>> s = rts_smooth(r.W_hat, arr, 4.4e-5, 0.25)
    >>> bool((s.filtered == r.omega_hat).all()), bool((s.omega_hat[-1] == r.omega_hat[-1]).all())
    (True, True)
    """
    from .._validate import as_array, as_positive, as_vector
    from ..model.geometry import check_array

    check_array(array)
    est = FusedEstimator(P0)  # P0 checked
    est.check(array)
    Wa = np.asarray(W) if not isinstance(W, (str, bytes)) else None
    if Wa is None or Wa.ndim != 3 or Wa.shape[1:] != (3, 3) or len(Wa) < 1:
        raise InputError("W", f"expected the least-squares W of each sample, shape (n, 3, 3) with n >= 1, got "
                         f"{getattr(Wa, 'shape', type(W).__name__)}")
    n = len(Wa)
    copy = 0 if Wa.dtype == np.float64 and Wa.flags.c_contiguous else 72  # W as contiguous (n, 9) rows
    check_memory(float(n) * (BYTES_PER_SAMPLE + copy), "W", f"the RTS smoother of {n:.4g} samples "
                 f"({BYTES_PER_SAMPLE + copy} B a sample{', a copy of W included' if copy else ''})",
                 hint="smooth the run in shorter records")
    X = np.ascontiguousarray(as_array(Wa, "W").reshape(n, 9))
    s = check_sigma(sigma, array.n_elements)
    dt = as_positive(dt, "dt", "s")
    u = np.zeros(3) if direction is None else as_vector(direction, "direction")
    Q, R, C = (np.ascontiguousarray(m) for m in fused_noise(array, s, dt))
    state = initial_state(X[0], u, R, est.P0)
    out, bad, where = _smooth_rows(X, Q, R, C, dt, state)
    if bad >= 0:
        raise _refusal(bad, where, bad * dt, state[0:3], X[bad], Q, R, C, dt)
    return out


class _SmootherRun(EstimatorRun):
    def __init__(self, array, dt, sigma, P0):
        self.dt, self.P0 = float(dt), P0
        self.P = np.ascontiguousarray(array.pinv)
        self.Q, self.R, self.C = (np.ascontiguousarray(m) for m in fused_noise(array, sigma, self.dt))
        self.done = False
        self.std = None

    def step(self, Y, prior, t):
        if self.done:
            raise InputError("chunk", "the 'rts' smoother needs the whole run in one chunk (it was given a second one); "
                             "give chunk >= the run's samples, or simulate with keep_W=True and smooth the recorded W "
                             "(errbudget.estimation.smoother.rts_smooth)")
        m = len(Y)
        check_memory(float(m) * BYTES_PER_SAMPLE, "duration", f"the RTS smoother of a run of {m:.4g} samples "
                     f"({BYTES_PER_SAMPLE} B a sample)", hint="smooth shorter runs")
        self.done = True
        X = filter_rows(Y, self.P)
        if not m:
            self.std = np.empty((0, 3))
            return np.empty((0, 3)), np.empty((0, 3)), X
        u = np.asarray(prior, float)[0] if np.size(prior) else np.zeros(3)
        state = initial_state(X[0], np.where(np.isfinite(u), u, 0.0), self.R, self.P0)
        out, bad, where = _smooth_rows(X, self.Q, self.R, self.C, self.dt, state)
        if bad >= 0:
            raise _refusal(bad, where, float(t[bad]), state[0:3], Y[bad], self.Q, self.R, self.C, self.dt)
        self.std = out.omega_std
        return out.omega_hat, out.alpha_hat, X


class RTSSmoother(FusedEstimator):
    """The fixed-interval (Rauch-Tung-Striebel) smoother of the fused filter, as a record (the module docstring).

    A run of one chunk only (ValueError naming ``chunk`` on a second one); a longer
    recorded run: :func:`rts_smooth`. Its run's ``std`` is the smoothed omega's own
    standard deviation (rad/s, shape (m, 3)).

    Parameters
    ----------
    P0 : array_like, shape (3, 3), optional
        As :class:`~errbudget.estimation.filters.FusedEstimator`.
    """

    name = "rts"
    linearisation = None  # no steady state of its own (it is not causal)

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise noise_needed(self.name)
        self.check(array, sigma)
        return _SmootherRun(array, dt, sigma, self.P0)
