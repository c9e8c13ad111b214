"""The fused estimator: an extended Kalman filter on omega, from both parts of W.

The paper's estimator (and every centripetal-only one) reads omega from the symmetric
part of W alone, ``W_S = omega omega^T - |omega|^2 I``, whose information on omega
vanishes with |omega|: its error grows as ``1/|omega|``. The antisymmetric part gives
the angular acceleration ``alpha = vee(W_A)`` at every rate, which integrates to omega
with a random walk. The filter combines the two (P. He and P. Cardou, J. Dyn. Sys.
Meas. Control 134, 2012, 061015):

state
    ``omega`` (3), rad/s, with its covariance P (3, 3).
prediction
    ``omega_k^- = omega_{k-1} + dt (alpha_hat_{k-1} + alpha_hat_k)/2`` (the trapezoid, as
    the paper's self-contained prior), ``P^- = P + Q`` with ``Q = dt^2 cov(alpha_hat)``:
    the growth per sample of the integral of alpha_hat's white noise. Two things are
    left out, measured instead:

    - the prediction's noise is correlated from one sample to the next (they share
      alpha_hat_k), and with the update's (the same readings);
    - for the paper's trajectory at |omega| = 1 rad/s, the previous sample's alpha alone
      (Euler) left an integration error that made the filter 4.7 times worse than the
      paper's estimator.

    The filter's own covariance agrees with its Monte-Carlo error within 6 % from 0.03 to
    10 rad/s (benchmarks/low_rate.py).
update
    with the six entries ``z = (W_00, W_11, W_22, W_01, W_02, W_12)`` of the symmetric
    part of the least-squares W, ``h(omega) = omega omega^T - |omega|^2 I``, its
    Jacobian H (6, 3) at ``omega^-`` and ``R = cov(z)``, in information form
    (algebraically the EKF's; 3 x 3 inverses only):
    ``P = (P^-^{-1} + H^T R^{-1} H)^{-1}``, ``omega = omega^- + P H^T R^{-1} (z - h(omega^-))``.

Q and R are derived, not tuned: both parts of W are linear in the readings
(``x = P_ls y``, :attr:`errbudget.Array.pinv`), so with white noise ``sigma_e`` per
element, ``cov(alpha_hat) = J_a diag(sigma^2) J_a^T`` and ``R = J_S diag(sigma^2) J_S^T``
(:func:`fused_noise`). Other error sources (bias, misalignment, ...) are not in them:
the filter's own covariance is that of white noise.

Start: the first sample's null-space estimate (direction of the eigenvector of W_S,
magnitude ``sqrt((lambda_max - tr W_S)/2)``), with the sign of the run's prior
direction (or, with none, ``omega . (1,1,1) >= 0``), and
``P_0 = (|omega_0|^2 + sqrt(tr R)) I``, unless given. No prior direction is needed: for a
constant rotation the sign of omega is not observable by accelerometers at all (W is
even in omega and alpha = 0), so some convention must set it.

The compiled filter runs at 1.3e7 to 1.6e7 samples/s on one core, 2.9e6 to 4.7e6 with the least squares of the
readings (benchmarks/bench_fused.py: 91 to 230 times a per-sample numpy implementation of the same equations,
2e-16 rad/s apart).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["N_FUSED_STATE", "S_INDEX", "SteadyState", "alpha_of", "fused_noise", "initial_state",
           "measurement_jacobian", "run_chunk", "steady_state", "ws_jacobian", "ws_residual"]

#: the state carried between chunks: omega (3), P (9, row-major), alpha_hat of the last sample (3), started flag
N_FUSED_STATE = 16
#: the entries of W_S the update reads, as (row, column), in the order of z
S_INDEX = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def fused_noise(array, sigma, dt):
    """The filter's noise covariances, from the array's least-squares map and its white noise.

    Parameters
    ----------
    array : errbudget.Array
        Mode ``'full'``.
    sigma : float or array_like, shape (E,)
        White noise per element at the sample interval, m/s^2 (> 0).
    dt : float
        Sample interval, s.

    Returns
    -------
    Q : ndarray, shape (3, 3)
        Process noise of one prediction, ``dt^2 cov(alpha_hat)``, (rad/s)^2.
    R : ndarray, shape (6, 6)
        Covariance of z (the entries :data:`S_INDEX` of W_S), 1/s^4.
    """
    P9 = np.asarray(array.pinv[:9], float)  # rows: vec(W) row-major
    sig2 = np.broadcast_to(np.asarray(sigma, float) ** 2, (array.n_elements,))
    Ja = 0.5 * np.stack([P9[7] - P9[5], P9[2] - P9[6], P9[3] - P9[1]])
    Js = np.stack([0.5 * (P9[3 * i + j] + P9[3 * j + i]) for i, j in S_INDEX])
    Q = dt**2 * (Ja * sig2) @ Ja.T
    R = (Js * sig2) @ Js.T
    return 0.5 * (Q + Q.T), 0.5 * (R + R.T)


def measurement_jacobian(omega):
    """``H = d h / d omega`` of the update, ``h(omega) = omega omega^T - |omega|^2 I`` at the entries :data:`S_INDEX`.

    Parameters
    ----------
    omega : array_like, shape (3,)
        rad/s.

    Returns
    -------
    ndarray, shape (6, 3)
        1/s^2 per rad/s (the filters' own :func:`ws_jacobian`).
    """
    w0, w1, w2 = (float(v) for v in np.asarray(omega, float))
    return np.array(ws_jacobian(w0, w1, w2))


@njit(cache=True, inline="always")
def alpha_of(x):  # pragma: no cover - compiled
    """``alpha_hat = vee(W_A)`` of a least-squares row ``x`` (vec W row-major first), rad/s^2, as a 3-tuple."""
    return 0.5 * (x[7] - x[5]), 0.5 * (x[2] - x[6]), 0.5 * (x[3] - x[1])


@njit(cache=True, inline="always")
def ws_residual(x, w0, w1, w2):  # pragma: no cover - compiled
    """``z - h(omega)`` for the entries :data:`S_INDEX` of the row's W_S, ``h = omega omega^T - |omega|^2 I``, 1/s^2."""
    s2 = w0 * w0 + w1 * w1 + w2 * w2
    return (x[0] - (w0 * w0 - s2), x[4] - (w1 * w1 - s2), x[8] - (w2 * w2 - s2),
            0.5 * (x[1] + x[3]) - w0 * w1, 0.5 * (x[2] + x[6]) - w0 * w2, 0.5 * (x[5] + x[7]) - w1 * w2)


@njit(cache=True, inline="always")
def ws_jacobian(w0, w1, w2):  # pragma: no cover - compiled
    """``H = d h / d omega`` (6 rows of 3, as tuples) at omega, for the entries :data:`S_INDEX`."""
    return ((0.0, -2.0 * w1, -2.0 * w2), (-2.0 * w0, 0.0, -2.0 * w2), (-2.0 * w0, -2.0 * w1, 0.0),
            (w1, w0, 0.0), (w2, 0.0, w0), (0.0, w2, w1))


@dataclass(frozen=True)
class SteadyState:
    """The fused filter's covariance in steady state, for a constant rotation (:func:`steady_state`).

    Attributes
    ----------
    P : ndarray, shape (3, 3)
        After each update, (rad/s)^2: the filter's own covariance once settled, and
        (to first order) the covariance of its error.
    P_prior : ndarray, shape (3, 3)
        Before each update (after the prediction), (rad/s)^2.
    settling_samples : float
        ``1 / (1 - rho)`` with rho the spectral radius of the error's transition
        ``I - K H``: about how many samples the filter averages, dimensionless.
    """

    P: np.ndarray
    P_prior: np.ndarray
    settling_samples: float

    @property
    def std(self):
        """``sqrt(diag(P))``, shape (3,), rad/s."""
        return np.sqrt(np.diag(self.P))

    @property
    def rms(self):
        """``sqrt(trace(P))``: the rms of ``|omega_hat - omega|``, rad/s."""
        return float(np.sqrt(np.trace(self.P)))


def steady_state(array, omega, sigma, dt):
    """The fused filter's steady-state covariance for a constant omega: the discrete Riccati equation.

    With ``A = I`` (omega is propagated by alpha), the prediction ``P^- = P + Q`` and the
    update ``P = (P^-^{-1} + H^T R^{-1} H)^{-1}`` (H at the true omega) meet at the
    stabilising solution of ``X = X - X H^T (H X H^T + R)^{-1} H X + Q`` for ``X = P^-``
    (:func:`scipy.linalg.solve_discrete_are`, in its dual form).

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        rad/s (non-zero: at rest H = 0 and the covariance grows without bound).
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2.
    dt : float
        s.

    Returns
    -------
    SteadyState
    """
    from scipy.linalg import solve_discrete_are

    from .._validate import as_positive, as_vector

    w = as_vector(omega, "omega")
    if not np.any(w != 0):
        raise ValueError("omega: |omega| = 0: the update carries no information there (H = 0) and the filter's "
                         "covariance has no steady state (it grows as a random walk)")
    dt = as_positive(dt, "dt", "s")
    Q, R = fused_noise(array, sigma, dt)
    H = measurement_jacobian(w)
    X = solve_discrete_are(np.eye(3), H.T, Q, R)
    X = 0.5 * (X + X.T)
    Rinv = np.linalg.inv(R)
    P = np.linalg.inv(np.linalg.inv(X) + H.T @ Rinv @ H)
    P = 0.5 * (P + P.T)
    K = P @ H.T @ Rinv
    rho = float(np.max(np.abs(np.linalg.eigvals(np.eye(3) - K @ H))))
    return SteadyState(P, X, 1.0 / (1.0 - rho) if rho < 1 else float("inf"))


def initial_state(x0, u, R, P0=None):
    """The filter's state before its first update.

    Parameters
    ----------
    x0 : ndarray, shape (>= 9,)
        The first sample's ``vec(W)`` (row-major) and more.
    u : ndarray, shape (3,)
        A direction for the sign (zero: ``omega . (1,1,1) >= 0``).
    R : ndarray, shape (6, 6)
    P0 : ndarray, shape (3, 3), optional
        The initial covariance (default ``(|omega_0|^2 + sqrt(tr R)) I``).

    Returns
    -------
    ndarray, shape (N_FUSED_STATE,)
    """
    from .w_estimators import estimate

    W0 = np.asarray(x0[:9], float).reshape(3, 3)
    u = np.asarray(u, float)
    w0 = estimate(W0, u if np.any(u != 0) else np.ones(3), estimator="nullspace")[0]
    if P0 is None:
        P0 = (float(w0 @ w0) + float(np.sqrt(max(np.trace(R), 0.0)))) * np.eye(3)
    state = np.zeros(N_FUSED_STATE)
    state[0:3] = w0
    state[3:12] = np.asarray(P0, float).reshape(9)
    return state


@njit(cache=True, nogil=True)
def _inv3(a00, a01, a02, a11, a12, a22):  # pragma: no cover - compiled
    """Inverse of a symmetric 3x3 matrix (its six entries), by the adjugate; returns the six entries and the
    determinant (<= 0: not positive definite)."""
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    inv = 1.0 / det
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    return c00 * inv, c01 * inv, c02 * inv, c11 * inv, c12 * inv, c22 * inv, det


@njit(cache=True, nogil=True)
def run_chunk(X, Q, Rinv, dt, state, out_w, out_a, out_std, update=True):  # pragma: no cover - compiled
    """Filter a chunk of least-squares rows ``X`` (m, >= 9) in time order.

    With ``update=False`` only the prediction runs: omega is the integral of alpha_hat
    from the initial state (the ``'integrate'`` estimator), its covariance ``P_0 + k Q``.

    ``state`` (:data:`N_FUSED_STATE`,) is read and written (the chunks of a run follow
    each other). Returns the index of the first sample whose state is not finite or
    whose covariance is not positive definite, or -1.
    """
    n = X.shape[0]
    w0, w1, w2 = state[0], state[1], state[2]
    p00, p01, p02, p11, p12, p22 = state[3], state[4], state[5], state[7], state[8], state[11]
    pa0, pa1, pa2 = state[12], state[13], state[14]
    started = state[15] != 0.0
    q00, q01, q02, q11, q12, q22 = Q[0, 0], Q[0, 1], Q[0, 2], Q[1, 1], Q[1, 2], Q[2, 2]
    g = np.empty((3, 6))
    hdt = 0.5 * dt
    bad = -1
    for k in range(n):
        x = X[k]
        a0, a1, a2 = alpha_of(x)
        out_a[k, 0], out_a[k, 1], out_a[k, 2] = a0, a1, a2
        if started:  # prediction: the trapezoid of the previous and this sample's alpha
            w0 += hdt * (pa0 + a0)
            w1 += hdt * (pa1 + a1)
            w2 += hdt * (pa2 + a2)
            p00 += q00
            p01 += q01
            p02 += q02
            p11 += q11
            p12 += q12
            p22 += q22
        started = True
        if not update:
            if not (np.isfinite(w0) and np.isfinite(w1) and np.isfinite(w2)):
                bad = k
                break
            out_w[k, 0], out_w[k, 1], out_w[k, 2] = w0, w1, w2
            out_std[k, 0], out_std[k, 1], out_std[k, 2] = np.sqrt(p00), np.sqrt(p11), np.sqrt(p22)
            pa0, pa1, pa2 = a0, a1, a2
            continue
        r = ws_residual(x, w0, w1, w2)
        H = ws_jacobian(w0, w1, w2)  # (6, 3) at the prediction
        # G = H^T Rinv (3, 6)
        for i in range(3):
            for j in range(6):
                acc = 0.0
                for m in range(6):
                    acc += H[m][i] * Rinv[m, j]
                g[i, j] = acc
        # information: Y = P^-1 + G H
        i00, i01, i02, i11, i12, i22, det = _inv3(p00, p01, p02, p11, p12, p22)
        if not det > 0.0:
            bad = k
            break
        for i in range(3):
            for j in range(i, 3):
                acc = 0.0
                for m in range(6):
                    acc += g[i, m] * H[m][j]
                if i == 0 and j == 0:
                    i00 += acc
                elif i == 0 and j == 1:
                    i01 += acc
                elif i == 0 and j == 2:
                    i02 += acc
                elif i == 1 and j == 1:
                    i11 += acc
                elif i == 1 and j == 2:
                    i12 += acc
                else:
                    i22 += acc
        p00, p01, p02, p11, p12, p22, det = _inv3(i00, i01, i02, i11, i12, i22)
        if not det > 0.0:
            bad = k
            break
        v0 = v1 = v2 = 0.0
        for m in range(6):
            v0 += g[0, m] * r[m]
            v1 += g[1, m] * r[m]
            v2 += g[2, m] * r[m]
        w0 += p00 * v0 + p01 * v1 + p02 * v2
        w1 += p01 * v0 + p11 * v1 + p12 * v2
        w2 += p02 * v0 + p12 * v1 + p22 * v2
        if not (np.isfinite(w0) and np.isfinite(w1) and np.isfinite(w2) and p00 > 0.0 and p11 > 0.0
                and p22 > 0.0):
            bad = k
            break
        out_w[k, 0], out_w[k, 1], out_w[k, 2] = w0, w1, w2
        out_std[k, 0], out_std[k, 1], out_std[k, 2] = np.sqrt(p00), np.sqrt(p11), np.sqrt(p22)
        pa0, pa1, pa2 = a0, a1, a2
    state[0], state[1], state[2] = w0, w1, w2
    state[3], state[4], state[5] = p00, p01, p02
    state[6], state[7], state[8] = p01, p11, p12
    state[9], state[10], state[11] = p02, p12, p22
    state[12], state[13], state[14] = pa0, pa1, pa2
    state[15] = 1.0 if started else 0.0
    return bad
