"""The fused estimator: an extended Kalman filter on omega, from both parts of W.

The paper's estimator (and every centripetal-only one) reads omega from the symmetric
part of W alone, ``W_S = omega omega^T - |omega|^2 I``, whose information on omega
vanishes with |omega|: its error grows as ``1/|omega|``. The antisymmetric part gives
the angular acceleration ``alpha = vee(W_A)`` at every rate, which integrates to omega
with a random walk. The filter combines the two (P. He and P. Cardou, J. Dyn. Sys.
Meas. Control 134, 2012, 061015):

The readings of sample k give ``alpha_hat_k = alpha_k + a_k`` and ``z_k`` (the six entries
``(W_00, W_11, W_22, W_01, W_02, W_12)`` of the symmetric part of the least-squares W),
``z_k = h(omega_k) + v_k`` with ``h(omega) = omega omega^T - |omega|^2 I``. Both are linear
in the same readings, so a_k and v_k are correlated: ``cov(a_k) = Q/dt^2``,
``cov(v_k) = R``, ``cov(a_k, v_k) = C``, white from sample to sample (:func:`fused_noise`).

state
    ``xi_k = omega_k + dt/2 a_k`` (3), rad/s, with its covariance P (3, 3). The trapezoid
    ``omega_k = omega_{k-1} + dt (alpha_k + alpha_{k-1})/2`` (as the paper's
    self-contained prior) shares each a_k between two steps; in xi the step's noise is
    ``w = -dt a_{k-1}``, white, of covariance Q:
    ``xi_k = xi_{k-1} + dt (alpha_hat_{k-1} + alpha_hat_k)/2 + w``.
    The trapezoid rather than the previous sample's alpha alone (Euler's rule), whose
    integration error on a turning trajectory would dominate the filter's error.
update
    with ``z_k = h(xi_k) + e_k``, ``e_k = v_k - dt/2 H a_k`` (linearised, H = dh/domega
    (6, 3) at the prediction), ``R_e = cov(e) = R - dt/2 (H C + C^T H^T) + H (Q/4) H^T``,
    in information form (3 x 3 inverses and a 6 x 6 Cholesky factor of R_e only):
    ``P^+ = (P^-1 + H^T R_e^-1 H)^-1``, ``xi^+ = xi + P^+ H^T R_e^-1 r``, ``r = z - h(xi)``.
correlations
    the next step's noise w is correlated with e (``M = cov(w, e) = Q H^T/2 - dt C``), and
    a_k with e (``cov(a_k, e) = -M/dt``). With ``J = M R_e^-1``, ``Q' = Q - J M^T`` and
    ``e_hat = r - H (xi^+ - xi)``:

    - the estimate is ``omega_hat = xi^+ + J e_hat/2``, of covariance
      ``(I - J H/2) P^+ (I - J H/2)^T + Q'/4`` (the filter's own, ``omega_std``);
    - the next prediction starts from ``xi^+ + J e_hat``, of covariance
      ``(I - J H) P^+ (I - J H)^T + Q'``.

    Without these terms (R and Q alone, omega as the state) the filter's own std is not
    its error (except along special directions of omega, such as (1,1,1)) and its error
    is larger. With them its own std follows its Monte-Carlo error from 1e-4 to 10 rad/s;
    where the error is comparable with |omega| (a constant rotation near 1e-3 rad/s on the
    paper's layout) it is too small, as is the covariance of the exact posterior of the
    same model there. The figures, and the benchmarks that print them:
    :doc:`/theory/estimation_notes`.

Q, R and C are derived, not tuned: both parts of W are linear in the readings
(``x = P_ls y``, :attr:`errbudget.Array.pinv`), so with white noise ``sigma_e`` per
element, ``Q = dt^2 J_a diag(sigma^2) J_a^T``, ``R = J_S diag(sigma^2) J_S^T`` and
``C = J_a diag(sigma^2) J_S^T``. Other error sources (bias, misalignment, ...) are not in
them: the filter's own covariance is that of white noise.

Start: the first sample's null-space estimate (direction of the eigenvector of W_S,
magnitude ``sqrt((lambda_max - tr W_S)/2)``), with the sign of the run's prior
direction (or, with none, ``omega . (1,1,1) >= 0``), and
``P_0 = (|omega_0|^2 + sqrt(tr R)) I``, unless given. No prior direction is needed: for a
constant rotation the sign of omega is not observable by accelerometers at all (W is
even in omega and alpha = 0), so some convention must set it.

The filter is compiled (:func:`run_chunk`, one chunk of samples a call); its speed against a
per-sample numpy implementation of the same equations is ``benchmarks/bench_fused.py``'s
(:doc:`/theory/estimation_notes`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from ..errors import InputError, InputTypeError

__all__ = ["N_FUSED_STATE", "RICCATI_RESIDUAL", "S_INDEX", "SINGULAR_CONDITION", "SteadyState", "alpha_of",
           "check_sigma", "cholesky_in_place", "correlated_noise", "forward_substitute", "fused_noise", "initial_state",
           "inv3_symmetric", "measurement_jacobian", "noise_condition", "run_chunk", "solve_steady_state",
           "steady_state", "ws_jacobian", "ws_residual"]

#: the state carried between chunks: xi (3), its covariance P (9, row-major), alpha_hat of the last sample (3), started
#: flag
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
        White noise per element at the sample interval, m/s^2.
    dt : float
        Sample interval, s.

    Returns
    -------
    Q : ndarray, shape (3, 3)
        ``dt^2 cov(alpha_hat)``: the growth per sample of the integral of alpha_hat's
        white noise, (rad/s)^2.
    R : ndarray, shape (6, 6)
        Covariance of z (the entries :data:`S_INDEX` of W_S), 1/s^4.
    C : ndarray, shape (3, 6)
        ``cov(alpha_hat, z)`` of the same sample (both are read from the same readings),
        rad/s^2 per s^2.
    """
    P9 = np.asarray(array.pinv[:9], float)  # rows: vec(W) row-major
    sig2 = np.broadcast_to(np.asarray(sigma, float) ** 2, (array.n_elements,))
    Ja = 0.5 * np.stack([P9[7] - P9[5], P9[2] - P9[6], P9[3] - P9[1]])
    Js = np.stack([0.5 * (P9[3 * i + j] + P9[3 * j + i]) for i, j in S_INDEX])
    Q = dt**2 * (Ja * sig2) @ Ja.T
    R = (Js * sig2) @ Js.T
    C = (Ja * sig2) @ Js.T
    return 0.5 * (Q + Q.T), 0.5 * (R + R.T), C


#: a covariance whose condition number is above this (0.01 / eps) is singular in float64 as the filters form it:
#: its rounding (eps times its largest eigenvalue, times the few terms summed) reaches its smallest eigenvalue
SINGULAR_CONDITION = 0.01 / np.finfo(float).eps


def noise_condition(H, Q, R, C, dt):
    """The condition number of the update's noise covariance ``R_e`` (:func:`correlated_noise`) at Jacobian ``H``.

    ``R_e = R - dt/2 (H C + C^T H^T) + H (Q/4) H^T``: its part ``H (Q/4) H^T``, of the
    angular acceleration's noise, grows as ``|omega|^2`` (H is linear in omega) while
    ``R`` does not, so above some rate ``R_e`` is singular in float64
    (:data:`SINGULAR_CONDITION`), and so is the filter's update.

    Parameters
    ----------
    H : ndarray, shape (m, 3)
    Q : ndarray, shape (3, 3)
    R : ndarray, shape (m, m)
    C : ndarray, shape (3, m)
    dt : float

    Returns
    -------
    float
        ``lambda_max / lambda_min`` (inf if ``R_e`` is not positive definite as computed or its eigenvalues do
        not converge, NaN if it is not finite: omega's square beyond the float range).
    """
    H, Q, R, C = (np.asarray(a, float) for a in (H, Q, R, C))
    with np.errstate(all="ignore"):
        Re = R - 0.5 * dt * (H @ C + C.T @ H.T) + H @ (0.25 * Q) @ H.T
        if not np.all(np.isfinite(Re)):
            return float("nan")
        scale = float(np.max(np.abs(Re)))  # (the ratio does not depend on it; entries near 1e308 do not converge)
        if not scale > 0:
            return float("inf")
        try:
            lam = np.linalg.eigvalsh(0.5 * (Re / scale + Re.T / scale))
        except np.linalg.LinAlgError:
            return float("inf")
    return float(lam[-1] / lam[0]) if lam[0] > 0 else float("inf")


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


#: the largest residual of the Riccati equation taken, relative to Q (in the solver's units, where Q has unit norm):
#: scipy returns a solution of a nearly singular pencil without a word
RICCATI_RESIDUAL = 1e-6


def check_sigma(sigma, n_elements, name="sigma"):
    """The elements' white noise as the filters read it: real, finite and > 0, a number or one per element.

    Parameters
    ----------
    sigma : float or array_like, shape (E,)
        m/s^2.
    n_elements : int
        E, the array's number of elements.
    name : str
        The parameter's name in the errors.

    Returns
    -------
    ndarray, shape (E,)
        m/s^2.

    Raises
    ------
    TypeError
        Not numbers (complex ones included).
    ValueError
        Of another shape than () or (E,), not finite, or not > 0.
    """
    from .._validate import as_array

    if np.iscomplexobj(sigma) or isinstance(sigma, complex):
        raise InputTypeError(name, "expected real white noise per element, m/s^2, got complex values")
    s = as_array(sigma, name, ndim=(0, 1))
    if s.ndim == 1 and s.shape != (n_elements,):
        raise InputError(name, f"expected a number or one value per element, shape ({n_elements},), got shape "
                         f"{s.shape}")
    if not np.all(s > 0):
        raise InputError(name, f"expected white noise > 0 m/s^2 on every element, got {float(np.min(s)):.3g}")
    return np.broadcast_to(s, (n_elements,)).copy()


def _beyond(what, w, sigma, dt, noise):
    """The ValueError of a steady state that float64 cannot hold, naming the three parameters that set it."""
    return ValueError(f"omega, {noise}, dt: the fused filter's steady state at |omega| = "
                      f"{float(np.hypot.reduce(w)):.3g} rad/s, white noise {float(sigma.max()):.3g} m/s^2 and dt = "
                      f"{dt:.3g} s is beyond float64's range: {what}")


def steady_state(array, omega, sigma, dt):
    """The fused filter's steady-state covariance for a constant omega: the discrete Riccati equation.

    The filter's equations (the module's) with H at the true omega meet, for ``X = P^-``
    (the covariance of ``xi`` before an update), at the stabilising solution of
    ``X = X + Q - (X H^T + M)(H X H^T + R_e)^{-1}(H X + M^T)``
    (:func:`scipy.linalg.solve_discrete_are`, in its dual form with the cross term M).
    The covariance of omega_hat is then ``(I - J H/2) P^+ (I - J H/2)^T + Q'/4`` (the module's).

    The equation is solved scaled: its solution scales with the covariances (Q, R_e, M by
    a common factor c: X by c) and does not change when the measurement is scaled (H by k,
    R_e by k^2, M by k), so the noise is taken at unit size and Q and R_e at unit norm;
    the result is scaled back. A steady state float64 cannot resolve even so (the
    filter's memory near 1/eps samples or more, an R_e singular in float64 at a high
    rate, a covariance beyond the float range) is refused.

    Parameters
    ----------
    array : errbudget.Array
        Mode ``'full'``.
    omega : array_like, shape (3,)
        rad/s (non-zero: at rest H = 0 and the covariance grows without bound).
    sigma : float or array_like, shape (E,)
        White noise per element, m/s^2 (real, finite, > 0).
    dt : float
        s, in :data:`errbudget.model.noise.DT_RANGE`.

    Returns
    -------
    SteadyState

    Raises
    ------
    TypeError
        ``array`` not an Array, ``sigma`` not real numbers.
    ValueError
        Naming the parameter: ``omega`` zero or not finite, ``sigma`` of the wrong shape,
        not finite or not > 0, ``dt`` out of range, ``array`` not in mode ``'full'``;
        ``omega, sigma, dt`` where the steady state is beyond float64's range.
    """
    from .._validate import as_positive, as_vector
    from ..model.geometry import check_array
    from ..model.noise import DT_RANGE

    check_array(array)
    if array.mode != "full":
        raise InputError("array", f"the fused filter reads the whole least-squares W; array {array.name!r} is in "
                         f"mode {array.mode!r}")
    w = as_vector(omega, "omega")
    if not np.any(w != 0):
        raise InputError("omega", "|omega| = 0: the update carries no information there (H = 0) and the filter's "
                         "covariance has no steady state (it grows as a random walk)")
    dt = as_positive(dt, "dt", "s")
    if not DT_RANGE[0] <= dt <= DT_RANGE[1]:
        raise InputError("dt", f"expected a sample interval in [{DT_RANGE[0]:g}, {DT_RANGE[1]:g}] s, got {dt:g}")
    return solve_steady_state(array, w, check_sigma(sigma, array.n_elements), dt)


def solve_steady_state(array, w, sigma, dt, noise="sigma"):
    """:func:`steady_state` of inputs already checked (its errors beyond float64 name ``omega``, ``noise``, ``dt``).

    Parameters
    ----------
    array : errbudget.Array
        Mode ``'full'``.
    w : ndarray, shape (3,)
        omega, finite and non-zero, rad/s.
    sigma : ndarray, shape (E,)
        White noise per element, finite and > 0, m/s^2.
    dt : float
        s, in :data:`errbudget.model.noise.DT_RANGE`.
    noise : str
        The name of the noise's parameter in the caller (``'errors'`` for :func:`errbudget.budget`).

    Returns
    -------
    SteadyState
    """
    import warnings

    from scipy.linalg import LinAlgWarning, solve_discrete_are

    s_max = float(sigma.max())
    Q, R, C = fused_noise(array, sigma / s_max, dt)  # at unit noise: X, P scale with s_max^2
    with np.errstate(all="ignore"):
        H = measurement_jacobian(w)
        Re, M = np.empty((6, 6)), np.empty((3, 6))
        correlated_noise(H, Q, R, C, dt, Re, M)
        cond = noise_condition(H, Q, R, C, dt)
    if not cond <= SINGULAR_CONDITION:  # NaN too: R_e not finite
        raise ValueError(f"omega, dt: |omega| = {float(np.hypot.reduce(w)):.3g} rad/s at dt = {dt:.3g} s is beyond "
                         "the fused filter's numerical range for this array: its update's noise covariance R_e "
                         "(whose angular-acceleration part grows as (|omega| dt)^2 against the rest) has condition "
                         f"number {cond:.3g} > {SINGULAR_CONDITION:.2g}, singular in float64")
    # scaled: Q/c, R_e k^2/c, M k/c, H k with c = |Q|, k^2 = c/|R_e|; then X = c X', P+ = c P+', P = c P'
    c, r = float(np.linalg.norm(Q, 2)), float(np.linalg.norm(Re, 2))
    if not (np.isfinite(c) and c > 0 and np.isfinite(r) and r > 0 and np.isfinite(c / r) and c / r > 0):
        raise _beyond(f"the noise of the angular acceleration per sample ({c:.3g}) against the update's ({r:.3g}), "
                      "at unit noise, under- or overflows", w, sigma, dt, noise)
    k = np.sqrt(c / r)
    Qs, Res, Ms, Hs = Q / c, Re / r, M / np.sqrt(c * r), H * k
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)  # (a QZ iteration that failed): the solution is judged below
        try:
            X = solve_discrete_are(np.eye(3), Hs.T, Qs, Res, s=Ms)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise _beyond(f"the Riccati equation is too ill-conditioned to solve there ({exc})", w, sigma, dt, noise) \
                from None
        X = 0.5 * (X + X.T)
        ok = np.all(np.isfinite(X)) and np.all(np.linalg.eigvalsh(X) > 0)
        if ok:
            Rinv_H, J = np.linalg.solve(Res, Hs), np.linalg.solve(Res, Ms.T).T
            Pp = np.linalg.inv(np.linalg.inv(X) + Hs.T @ Rinv_H)  # after the update
            Qp = Qs - J @ Ms.T
            A = np.eye(3) - 0.5 * J @ Hs
            P = A @ Pp @ A.T + 0.25 * Qp
            P = 0.5 * (P + P.T)
            T = (np.eye(3) - J @ Hs) @ (np.eye(3) - Pp @ Hs.T @ Rinv_H)  # the error's transition, prior to prior
            rho = float(np.max(np.abs(np.linalg.eigvals(T))))
            # the Riccati equation's residual (Q has unit norm here)
            G = X @ Hs.T + Ms
            res = Qs - G @ np.linalg.solve(Hs @ X @ Hs.T + Res, G.T)
            ok = (np.all(np.isfinite(P)) and np.all(np.linalg.eigvalsh(P) > 0) and rho < 1
                  and float(np.linalg.norm(res, 2)) <= RICCATI_RESIDUAL)
    if not ok:
        raise _beyond("the Riccati equation's solution is not a covariance in float64 (the filter would average "
                      "over more samples than float64 resolves)", w, sigma, dt, noise)
    scale = s_max * s_max * c  # (a float product: inf beyond the range, refused below)
    with np.errstate(all="ignore"):
        P_out, X_out = P * scale, X * scale
        trace = float(np.trace(P_out))  # the rms's square
    tiny = np.finfo(float).tiny
    if not (np.isfinite(trace) and np.all(np.isfinite(X_out)) and np.all(np.diag(P_out) >= tiny)
            and np.all(np.diag(X_out) >= tiny)):
        raise _beyond(f"its covariance ({float(np.trace(P)):.3g} times {s_max:.3g}^2 x {c:.3g} (rad/s)^2) under- "
                      "or overflows", w, sigma, dt, noise)
    return SteadyState(P_out, X_out, 1.0 / (1.0 - rho))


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


@njit(cache=True, nogil=True, inline="always")
def correlated_noise(H, Q, R, C, dt, Re, M):  # pragma: no cover - compiled
    """The update's noise and its cross-covariance with the next step's (the module's equations), in place.

    ``Re = R - dt/2 (H C + C^T H^T) + H (Q/4) H^T`` and ``M = Q H^T/2 - dt C``, for the
    measurement's Jacobian in omega ``H`` (m, 3) (the fused filter's 6 rows of W_S; the
    hybrid's 9, the gyro's too), ``Q`` (3, 3), ``R`` (m, m) and ``C = cov(alpha_hat, z)``
    (3, m). ``Re`` (m, m) and ``M`` (3, m) are written.
    """
    m = H.shape[0]
    for i in range(3):  # Q H^T / 2 first
        for a in range(m):
            M[i, a] = 0.5 * (Q[i, 0] * H[a, 0] + Q[i, 1] * H[a, 1] + Q[i, 2] * H[a, 2])
    for a in range(m):
        for b in range(a, m):
            acc = R[a, b]
            for i in range(3):
                acc += 0.5 * H[a, i] * M[i, b] - 0.5 * dt * (H[a, i] * C[i, b] + H[b, i] * C[i, a])
            Re[a, b] = acc
            Re[b, a] = acc
    for i in range(3):
        for a in range(m):
            M[i, a] -= dt * C[i, a]


@njit(cache=True, nogil=True, inline="always")
def cholesky_in_place(L, m):  # pragma: no cover - compiled
    """Factor the leading m x m block of the symmetric ``L`` as ``L L^T``, in place: its lower triangle becomes the
    factor (the upper one is left as it was). Returns False, the factor then incomplete, if the block is not
    positive definite."""
    for j in range(m):
        dj = L[j, j]
        for p in range(j):
            dj -= L[j, p] * L[j, p]
        if not dj > 0.0:
            return False
        dj = np.sqrt(dj)
        L[j, j] = dj
        for i in range(j + 1, m):
            acc = L[i, j]
            for p in range(j):
                acc -= L[i, p] * L[j, p]
            L[i, j] = acc / dj
    return True


@njit(cache=True, nogil=True, inline="always")
def forward_substitute(L, Y, m, ncols):  # pragma: no cover - compiled
    """``Y[:m, :ncols] = L^-1 Y[:m, :ncols]`` in place, for the lower-triangular factor of :func:`cholesky_in_place`."""
    for c in range(ncols):
        for i in range(m):
            acc = Y[i, c]
            for p in range(i):
                acc -= L[i, p] * Y[p, c]
            Y[i, c] = acc / L[i, i]


@njit(cache=True, nogil=True, inline="always")
def inv3_symmetric(A, out):  # pragma: no cover - compiled
    """``out = A^{-1}`` for a symmetric 3x3 ``A``, by the adjugate; returns a determinant (<= 0: not positive
    definite, ``out`` then undefined).

    A determinant out of the normal float range (an ``A`` of 1e-300 or 1e200, whose cube under- or overflows)
    falls back to the adjugate of the unit-diagonal ``D^-1/2 A D^-1/2`` (``D = diag(A)``), scaled back: its
    determinant is returned. The common path is written out here, the fallback a call of its own, so that the
    inlined path stays small (an inlined helper nested here slowed the filter: :doc:`/theory/estimation_notes`).
    """
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[1, 2]
    c01 = A[0, 2] * A[1, 2] - A[0, 1] * A[2, 2]
    c02 = A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    if not det > 2.2250738585072014e-308 or det == np.inf:
        return _inv3_scaled(A, out)  # rare (or not positive definite): a call of its own, the inlined path small
    inv = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = c00 * inv, c01 * inv, c02 * inv
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[0, 2]) * inv
    out[1, 2] = (A[0, 1] * A[0, 2] - A[0, 0] * A[1, 2]) * inv
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[0, 1]) * inv
    out[1, 0], out[2, 0], out[2, 1] = out[0, 1], out[0, 2], out[1, 2]
    return det


@njit(cache=True, nogil=True)
def _inv3_scaled(A, out):  # pragma: no cover - compiled
    """:func:`inv3_symmetric` of an ``A`` whose determinant is out of the normal float range: the adjugate of the
    unit-diagonal ``D^-1/2 A D^-1/2``, scaled back; returns its determinant (<= 0: not positive definite)."""
    if not (A[0, 0] > 0.0 and A[1, 1] > 0.0 and A[2, 2] > 0.0):
        return 0.0
    B = np.empty((3, 3))
    d = np.empty(3)
    for i in range(3):
        d[i] = 1.0 / np.sqrt(A[i, i])
    for i in range(3):
        for j in range(3):
            B[i, j] = (d[i] * A[i, j]) * d[j]
    det = _inv3_plain(B, out)
    if not det > 0.0:
        return det
    for i in range(3):
        for j in range(3):
            out[i, j] = (d[i] * out[i, j]) * d[j]
    return det


@njit(cache=True, nogil=True, inline="always")
def _inv3_plain(A, out):  # pragma: no cover - compiled
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[1, 2]
    c01 = A[0, 2] * A[1, 2] - A[0, 1] * A[2, 2]
    c02 = A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    if not det > 0.0:
        return det
    inv = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = c00 * inv, c01 * inv, c02 * inv
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[0, 2]) * inv
    out[1, 2] = (A[0, 1] * A[0, 2] - A[0, 0] * A[1, 2]) * inv
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[0, 1]) * inv
    out[1, 0], out[2, 0], out[2, 1] = out[0, 1], out[0, 2], out[1, 2]
    return det


@njit(cache=True, nogil=True, inline="always")
def _congruence(T, c, P, add, f, out, A):  # pragma: no cover - compiled
    """``out = (I - c T) P (I - c T)^T + f add`` for 3x3 arrays, symmetrised (``A``: scratch, 3x3)."""
    for i in range(3):
        for j in range(3):
            A[i, j] = (1.0 if i == j else 0.0) - c * T[i, j]
    for i in range(3):
        for j in range(i, 3):
            acc = 0.0
            for p in range(3):
                acc += A[i, p] * (P[p, 0] * A[j, 0] + P[p, 1] * A[j, 1] + P[p, 2] * A[j, 2])
            out[i, j] = acc + f * 0.5 * (add[i, j] + add[j, i])
            out[j, i] = out[i, j]


@njit(cache=True, nogil=True)
def run_chunk(X, Q, R, C, dt, state, out_w, out_a, out_std, update=True):  # pragma: no cover - compiled
    """Filter a chunk of least-squares rows ``X`` (m, >= 9) in time order.

    The equations are the module's. With ``update=False`` only the prediction runs: omega
    is the integral of alpha_hat from the initial state (the ``'integrate'`` estimator),
    its covariance ``P_0 + k Q + Q/4``.

    ``state`` (:data:`N_FUSED_STATE`,) is read and written (the chunks of a run follow
    each other): ``xi`` and its covariance for the next sample (the correction ``J e_hat``
    and ``Q'`` included, not yet the trapezoid), the last alpha_hat and whether the run
    has started. Returns the index of the first sample whose state is not finite or whose
    covariance is not positive definite, or -1.
    """
    n = X.shape[0]
    xi = state[0:3].copy()
    P = state[3:12].copy().reshape(3, 3)
    pa0, pa1, pa2 = state[12], state[13], state[14]
    started = state[15] != 0.0
    H = np.empty((6, 3))
    L = np.empty((6, 6))
    Y = np.empty((6, 7))  # L^-1 [r, H, M^T], R_e = L L^T
    M = np.empty((3, 6))
    G = np.empty((3, 3))
    Pp = np.empty((3, 3))
    JH = np.empty((3, 3))
    Qp = np.empty((3, 3))
    Pw = np.empty((3, 3))
    T3 = np.empty((3, 3))
    g = np.empty(3)
    d = np.empty(3)
    e = np.empty(6)
    hdt = 0.5 * dt
    bad = -1
    for k in range(n):
        x = X[k]
        a0, a1, a2 = alpha_of(x)
        out_a[k, 0], out_a[k, 1], out_a[k, 2] = a0, a1, a2
        if started:  # prediction: the trapezoid of the previous and this sample's alpha
            xi[0] += hdt * (pa0 + a0)
            xi[1] += hdt * (pa1 + a1)
            xi[2] += hdt * (pa2 + a2)
            if not update:
                for i in range(3):
                    for j in range(3):
                        P[i, j] += Q[i, j]
        started = True
        pa0, pa1, pa2 = a0, a1, a2
        if not update:
            if not (np.isfinite(xi[0]) and np.isfinite(xi[1]) and np.isfinite(xi[2])):
                bad = k
                break
            for i in range(3):
                out_w[k, i] = xi[i]
                out_std[k, i] = np.sqrt(P[i, i] + 0.25 * Q[i, i])
            continue
        r = ws_residual(x, xi[0], xi[1], xi[2])
        Ht = ws_jacobian(xi[0], xi[1], xi[2])  # (6, 3) at the prediction
        for m in range(6):
            e[m] = r[m]
            for i in range(3):
                H[m, i] = Ht[m][i]
        correlated_noise(H, Q, R, C, dt, L, M)  # R_e (into L, factored below) and M
        if not cholesky_in_place(L, 6):  # R_e = L L^T
            bad = k
            break
        for m in range(6):
            Y[m, 0] = e[m]
            for i in range(3):
                Y[m, 1 + i] = H[m, i]
                Y[m, 4 + i] = M[i, m]
        forward_substitute(L, Y, 6, 7)  # Y = L^-1 [r, H, M^T]: R_e^-1 = L^-T L^-1
        # information: P+ = (P^-1 + H^T R_e^-1 H)^-1, xi+ = xi + P+ H^T R_e^-1 r
        if not inv3_symmetric(P, G) > 0.0:
            bad = k
            break
        for i in range(3):
            acc = 0.0
            for m in range(6):
                acc += Y[m, 1 + i] * Y[m, 0]
            g[i] = acc
            for j in range(3):
                acc = 0.0
                acc1 = 0.0
                acc2 = 0.0
                for m in range(6):
                    acc += Y[m, 1 + i] * Y[m, 1 + j]
                    acc1 += Y[m, 4 + i] * Y[m, 4 + j]
                    acc2 += Y[m, 4 + i] * Y[m, 1 + j]
                G[i, j] += acc
                Qp[i, j] = Q[i, j] - acc1  # Q' = Q - M R_e^-1 M^T
                JH[i, j] = acc2  # J H = M R_e^-1 H
        if not inv3_symmetric(G, Pp) > 0.0:
            bad = k
            break
        for i in range(3):
            d[i] = Pp[i, 0] * g[0] + Pp[i, 1] * g[1] + Pp[i, 2] * g[2]
            xi[i] += d[i]
        for m in range(6):  # L^-1 e_hat, e_hat = r - H (xi+ - xi-)
            e[m] = Y[m, 0] - (Y[m, 1] * d[0] + Y[m, 2] * d[1] + Y[m, 3] * d[2])
        for i in range(3):
            acc = 0.0
            for m in range(6):
                acc += Y[m, 4 + i] * e[m]
            d[i] = acc  # J e_hat
        # omega_hat = xi+ + J e_hat / 2, its covariance (I - JH/2) P+ (I - JH/2)^T + Q'/4
        _congruence(JH, 0.5, Pp, Qp, 0.25, Pw, T3)
        for i in range(3):
            out_w[k, i] = xi[i] + 0.5 * d[i]
            out_std[k, i] = np.sqrt(Pw[i, i]) if Pw[i, i] > 0.0 else -1.0
            xi[i] += d[i]
        # for the next sample: xi+ + J e_hat, (I - JH) P+ (I - JH)^T + Q'
        _congruence(JH, 1.0, Pp, Qp, 1.0, P, T3)
        if not (np.isfinite(xi[0]) and np.isfinite(xi[1]) and np.isfinite(xi[2]) and out_std[k, 0] > 0.0
                and out_std[k, 1] > 0.0 and out_std[k, 2] > 0.0 and np.isfinite(out_std[k, 0] + out_std[k, 1]
                                                                              + out_std[k, 2])):
            bad = k
            break
    state[0:3] = xi
    state[3:12] = P.reshape(9)
    state[12], state[13], state[14] = pa0, pa1, pa2
    state[15] = 1.0 if started else 0.0
    return bad
