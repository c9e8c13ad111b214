"""The hybrid estimator: a Kalman filter on omega and a classical gyroscope's bias, fusing the gyro with the array.

The gyroscope (:class:`errbudget.model.gyro.Gyroscope`, the run's prior) reads
``g = omega + b + n`` per axis, with n white (its ARW) and b its bias. The array measures
both parts of W, as for the fused filter (:mod:`errbudget.estimation.fusion`). The array
pins omega down at long times, and with it the gyro's bias; the gyro gives its
short-term precision.

state
    ``x = [omega (3); bias states]``. Each axis's bias is the sum of:

    - a random walk ``r`` (the gyro's rate random walk K; it also carries the unknown
      turn-on bias, with a large initial variance);
    - Gauss-Markov terms ``u_j`` for the bias instability B, with correlation times
      ``tc_j`` and variances ``B^2 v_j``. They are the fit of
      :class:`errbudget.model.noise.Flicker` with :data:`FLICKER_TERMS_PER_DECADE` term a
      decade over 1 to 1e5 s, the same construction as the simulated gyro's (two a
      decade), so the filter's bias model is the datasheet's (its flatness:
      :doc:`/theory/estimation_notes`).

    The rate ramp R is not in the state.
prediction
    ``omega^- = omega + dt (alpha_hat_{k-1} + alpha_hat_k)/2``; ``r`` unchanged,
    ``u_j <- exp(-dt/tc_j) u_j``; ``P^- = F P F^T + Q`` with ``Q`` the array's
    ``dt^2 cov(alpha_hat)``, ``K^2 dt`` and ``B^2 v_j (1 - exp(-2 dt/tc_j))``.
update
    ``z = [W_S entries (6); g (3)]``, ``h = [omega omega^T - |omega|^2 I; omega + r + sum_j u_j]``,
    ``R = diag(R_S, N^2/dt I)``, the Kalman update in Joseph form.
correlations
    as the fused filter's (:mod:`errbudget.estimation.fusion`): omega's part of the state
    is ``xi = omega + dt/2 a`` (a the noise of alpha_hat), the measurement's noise
    ``e = v - dt/2 H_omega a`` (the gyro's rows too) with covariance R_e and
    cross-covariance ``M`` with the next step's noise of xi; ``omega_hat = xi^+ + J e_hat/2``
    and the next prediction starts from ``xi^+ + J e_hat``, ``J = M R_e^-1``. Without them
    the hybrid's short-term Allan deviation is above the fused filter's alone, which has
    them (:doc:`/theory/estimation_notes`).

Every covariance comes from the sensors' figures; nothing is tuned. The start is the first
gyro reading ``g_0``: ``omega = g_0`` with a variance 1e6 times the smaller of the
reading's and the array's first sample's (the first update, which reads ``g_0`` and the
array's first sample, then makes the posterior without counting ``g_0`` twice), and zero
bias states with the variances of their stationary processes, ``(10 B + |b|)^2 + N^2/dt``
for the random walk (it carries the unknown turn-on bias; ``b`` the datasheet's constant
bias; ``turn_on_bias`` of :class:`HybridEstimator` replaces it). The first sample's
null-space estimate of the array (the fused filter's start) is not used: at low rates it
is off by far more than the gyro, and a hybrid started from it ends a run far worse than
its gyroscope alone (:doc:`/theory/estimation_notes`).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import InputError
from ..model.noise import Flicker
from .base import Estimator, EstimatorRun
from .filters import FusedEstimator, filter_failure, filter_rows, noise_needed
from .fusion import SINGULAR_CONDITION, alpha_of, cholesky_in_place, correlated_noise, forward_substitute, \
    fused_noise, measurement_jacobian, noise_condition, ws_jacobian, ws_residual

__all__ = ["FLICKER_TERMS_PER_DECADE", "HybridEstimator", "TURN_ON_BIAS_MAX", "hybrid_model", "run_hybrid_chunk"]

#: the largest ``turn_on_bias`` of :class:`HybridEstimator`, rad/s: its square, a variance of the filter's state, is
#: then 1e300, within the float range with room for the filter's sums
TURN_ON_BIAS_MAX = 1e150

#: Gauss-Markov terms a decade of the filter's model of the bias instability
FLICKER_TERMS_PER_DECADE = 1


def hybrid_model(array, sigma, gyroscope, dt):
    """The filter's matrices for an array and a gyroscope.

    Parameters
    ----------
    array : errbudget.Array
    sigma : float or array_like, shape (E,)
        The elements' white noise at dt, m/s^2.
    gyroscope : errbudget.model.gyro.Gyroscope
        Its ARW must be > 0 (the gyro's readings are weighted by it).
    dt : float
        s.

    Returns
    -------
    dict
        ``phi`` (n,) the diagonal of F; ``Q`` (n, n); ``R`` (9, 9); ``C`` (3, 9) the
        cross-covariance of alpha_hat and the measurement (zero in the gyro's columns); ``n_gm`` (Gauss-Markov
        terms per axis); ``stationary`` (n,) the initial variances of the bias states
        (the random walk's set by :func:`run_hybrid_chunk`'s caller).
    """
    if not gyroscope.arw > 0:
        raise InputError("prior", "the 'hybrid' estimator weighs the gyroscope's readings by its white noise; give "
                         "the Gyroscope an arw > 0")
    arw, rrw, bi = float(gyroscope.arw), float(gyroscope.rate_random_walk), float(gyroscope.bias_instability)
    var_g = arw * arw / dt  # (float products: 0 or inf beyond the range, no OverflowError)
    if not np.finfo(float).tiny <= var_g < np.inf:
        raise InputError("prior", f"the gyroscope's white noise per sample, arw/sqrt(dt) = {arw:.3g}/sqrt({dt:.3g} s), "
                         f"has a variance ({var_g:.3g} (rad/s)^2) beyond the float range: the 'hybrid' filter weighs "
                         "its readings by its inverse")
    if not (rrw * rrw * dt < np.inf and bi * bi < np.inf):
        raise InputError("prior", f"the gyroscope's rate random walk ({rrw:.3g}) or bias instability ({bi:.3g}) has a "
                         "variance beyond the float range")
    Qw, Rs, Cs = fused_noise(array, sigma, dt)
    if gyroscope.bias_instability > 0:
        fl = Flicker(per_decade=FLICKER_TERMS_PER_DECADE)
        tc, v = np.asarray(fl.tc, float), np.asarray(fl.variances, float) * (bi * bi)
    else:
        tc, v = np.zeros(0), np.zeros(0)
    J = len(tc)
    per_axis = 1 + J  # the random walk, then the Gauss-Markov terms
    n = 3 + 3 * per_axis
    phi = np.ones(n)
    Q = np.zeros((n, n))
    Q[:3, :3] = Qw
    stationary = np.zeros(n)
    for a in range(3):
        base = 3 + a * per_axis
        Q[base, base] = rrw * rrw * dt
        for j in range(J):
            f = np.exp(-dt / tc[j])
            phi[base + 1 + j] = f
            Q[base + 1 + j, base + 1 + j] = v[j] * (1.0 - f * f)
            stationary[base + 1 + j] = v[j]
    R = np.zeros((9, 9))
    R[:6, :6] = Rs
    R[6:, 6:] = np.eye(3) * var_g
    C = np.zeros((3, 9))
    C[:, :6] = Cs
    return {"phi": phi, "Q": Q, "R": R, "C": C, "n_gm": J, "stationary": stationary}


@njit(cache=True, nogil=True)
def run_hybrid_chunk(X, G, phi, Q, R, C, per_axis, dt, x, P, prev_a, started, out_w, out_a,
                     out_std):  # pragma: no cover - compiled
    """Filter a chunk: least-squares rows ``X`` (m, >= 9) and gyro readings ``G`` (m, 3), in time order.

    ``x`` (n,), ``P`` (n, n), ``prev_a`` (3,) and ``started`` (1,) are read and written (the
    chunks of a run follow each other): the state (omega's part is xi, as the fused
    filter's) and its covariance before the next prediction (omega's ``Q'`` in it, the
    bias states' Q not yet). Returns the index of the first sample whose state is not
    finite or whose innovation or noise covariance (``S``, ``R_e``) is not positive
    definite in float64 (its Cholesky factor fails), or -1; ``x`` and ``P`` are then
    those of that sample's prediction.
    """
    n = x.shape[0]
    m = X.shape[0]
    H = np.zeros((9, n))
    Ht = np.zeros((n, 9))
    PHt = np.zeros((n, 9))
    S = np.zeros((9, 9))
    Re = np.zeros((9, 9))
    K = np.zeros((n, 9))
    r = np.zeros(9)
    P2 = np.zeros((n, n))
    EP = np.zeros((3, n))
    PE = np.zeros((n, 3))
    Hw = np.zeros((9, 3))
    Mw = np.zeros((3, 9))
    JH = np.zeros((3, n))
    Ls = np.zeros((9, 9))
    Lr = np.zeros((9, 9))
    Y = np.zeros((9, n))
    Yr = np.zeros((9, 3))
    x_prior = np.zeros(n)
    P_prior = np.zeros((n, n))
    Qw = Q[:3, :3].copy()
    Qb = Q.copy()  # the prediction's noise but omega's: that one (Q') is added at the end of each update
    Qb[:3, :3] = 0.0
    for a in range(3):  # the gyro's rows: omega + the sum of the axis's bias states
        H[6 + a, a] = 1.0
        base = 3 + a * per_axis
        for j in range(per_axis):
            H[6 + a, base + j] = 1.0
    hdt = 0.5 * dt
    bad = -1
    for k in range(m):
        xr = X[k]
        a0, a1, a2 = alpha_of(xr)
        out_a[k, 0], out_a[k, 1], out_a[k, 2] = a0, a1, a2
        if started[0] != 0.0:
            x[0] += hdt * (prev_a[0] + a0)
            x[1] += hdt * (prev_a[1] + a1)
            x[2] += hdt * (prev_a[2] + a2)
            for i in range(3, n):
                x[i] *= phi[i]
            for i in range(n):
                for j in range(n):
                    P[i, j] = phi[i] * P[i, j] * phi[j] + Qb[i, j]
        started[0] = 1.0
        prev_a[0], prev_a[1], prev_a[2] = a0, a1, a2
        w0, w1, w2 = x[0], x[1], x[2]
        Hs = ws_jacobian(w0, w1, w2)  # the array's rows at the prediction
        rs = ws_residual(xr, w0, w1, w2)
        for i in range(6):
            H[i, 0], H[i, 1], H[i, 2] = Hs[i]
            r[i] = rs[i]
        for a in range(3):
            b = 0.0
            base = 3 + a * per_axis
            for j in range(per_axis):
                b += x[base + j]
            r[6 + a] = G[k, a] - (x[a] + b)
        for i in range(9):
            for j in range(n):
                Ht[j, i] = H[i, j]
            for j in range(3):
                Hw[i, j] = H[i, j]
        correlated_noise(Hw, Qw, R, C, dt, Re, Mw)  # R_e, and M (omega's rows; the bias states' are 0)
        np.dot(P, Ht, PHt)
        np.dot(H, PHt, S)
        for i in range(9):
            for j in range(9):
                S[i, j] += Re[i, j]
        # K = P H^T S^-1, by the Cholesky factor of S (S = L L^T; K^T = L^-T L^-1 (P H^T)^T)
        Ls[:, :] = S
        Lr[:, :] = Re
        if not (cholesky_in_place(Ls, 9) and cholesky_in_place(Lr, 9)):
            bad = k  # not positive definite in float64: the state is left at this sample's prediction
            break
        x_prior[:] = x
        P_prior[:, :] = P
        Y[:, :] = PHt.T
        forward_substitute(Ls, Y, 9, n)
        _back_substitute(Ls, Y, 9, n)
        K[:, :] = Y.T
        dx = np.dot(K, r)
        for i in range(n):
            x[i] += dx[i]
        # Joseph form: P+ = (I - K H) P (I - K H)^T + K R_e K^T, by its rank-9 factors: (I - K H) P = P - K (P H^T)^T,
        # then that times (I - K H)^T = itself - (itself H^T) K^T (9 n^2 each, not n^3)
        np.dot(K, PHt.T, P2)
        for i in range(n):
            for j in range(n):
                P2[i, j] = P[i, j] - P2[i, j]
        np.dot(P2, Ht, PHt)
        np.dot(PHt, K.T, P)
        for i in range(n):
            for j in range(n):
                P[i, j] = P2[i, j] - P[i, j]
        KR = np.dot(K, Re)
        P += np.dot(KR, K.T)
        # the correlations: J = M R_e^-1 (omega's rows), e_hat = r - H dx
        Yr[:, :] = Mw.T
        forward_substitute(Lr, Yr, 9, 3)
        _back_substitute(Lr, Yr, 9, 3)
        Jw = Yr.T.copy()  # (3, 9)
        e_hat = r - np.dot(H, dx)
        d = np.dot(Jw, e_hat)
        np.dot(Jw, H, JH)
        Qp = Qw - np.dot(Jw, Mw.T)  # Q' of omega
        # omega_hat = xi+ + J e_hat / 2, its covariance (E - JH/2) P+ (E - JH/2)^T + Q'/4
        Bw = -0.5 * JH
        for i in range(3):
            Bw[i, i] += 1.0
        Pw = np.dot(np.dot(Bw, P), Bw.T)
        ok = True
        for i in range(3):
            v = Pw[i, i] + 0.25 * Qp[i, i]
            out_w[k, i] = x[i] + 0.5 * d[i]
            out_std[k, i] = np.sqrt(v) if v > 0.0 else -1.0
            if not (np.isfinite(out_w[k, i]) and v > 0.0 and np.isfinite(v)):
                ok = False
        # before the next prediction: xi+ + J e_hat, (I - JH) P+ (I - JH)^T + Q' (the bias states' Q at the prediction)
        # (I - JH) P+ (I - JH)^T with JH nonzero in omega's 3 rows only: those rows of P, then those columns
        for i in range(3):
            x[i] += d[i]
        np.dot(JH, P, EP)
        for i in range(3):
            for j in range(n):
                P[i, j] -= EP[i, j]
        np.dot(P, JH.T, PE)
        for i in range(n):
            for j in range(3):
                P[i, j] -= PE[i, j]
        for i in range(3):
            for j in range(3):
                P[i, j] += Qp[i, j]
        for i in range(n):  # a bias state's variance may be 0 (known: turn_on_bias = 0, K = 0)
            if not np.isfinite(x[i]) or not (P[i, i] >= 0.0):
                ok = False
        if not ok:
            bad = k
            x[:] = x_prior
            P[:, :] = P_prior
            break
    return bad


@njit(cache=True, nogil=True, inline="always")
def _back_substitute(L, Y, m, ncols):  # pragma: no cover - compiled
    """``Y[:m, :ncols] = L^-T Y[:m, :ncols]`` in place, for the lower-triangular factor of
    :func:`errbudget.estimation.fusion.cholesky_in_place`."""
    for c in range(ncols):
        for i in range(m - 1, -1, -1):
            acc = Y[i, c]
            for p in range(i + 1, m):
                acc -= L[p, i] * Y[p, c]
            Y[i, c] = acc / L[i, i]


class _HybridRun(EstimatorRun):
    def __init__(self, array, prior, dt, sigma, turn_on_bias=None):
        if prior.gyroscope is None:
            raise InputError("prior", "the 'hybrid' estimator fuses a gyroscope with the array; give "
                             "prior=Gyroscope(...)")
        self.gyro, self.dt, self.turn_on_bias = prior.gyroscope, float(dt), turn_on_bias
        self.P = np.ascontiguousarray(array.pinv)
        self.model = hybrid_model(array, sigma, self.gyro, self.dt)
        self.per_axis = 1 + self.model["n_gm"]
        n = len(self.model["phi"])
        self.x, self.Pk = np.zeros(n), np.zeros((n, n))
        self.prev_a, self.started = np.zeros(3), np.zeros(1)
        self.first, self.std, self.n0, self.gyro_std = True, None, 0, 0.0

    def _start(self, g0):
        """The state before the first update: omega at the first gyro reading ``g0`` with a variance far larger
        than the first update's posterior (so that the update, which reads ``g0`` and the array's first sample,
        makes the posterior; ``g0`` is not counted twice), the bias states at zero with their prior variances.

        That variance is 1e6 times the smaller of the gyro reading's (its white noise and bias states) and the
        array's first sample's along its worst direction (``1 / lambda_min(H^T R_e^-1 H)`` at ``g0``): both bound
        the posterior's in every direction. Not larger: a variance 1e6 times the gyro's alone, when the array
        reads omega far better (a large turn-on bias, a high rate), makes the update's covariance singular in
        float64."""
        self.x[:3] = g0
        var = np.array(self.model["stationary"], float)
        white = self.gyro.arw * self.gyro.arw / self.dt
        b = 10.0 * self.gyro.bias_instability + abs(self.gyro.bias)
        own = b * b + white  # (float products: inf beyond the range, no OverflowError)
        for a in range(3):
            base = 3 + a * self.per_axis
            var[base] = own if self.turn_on_bias is None else self.turn_on_bias * self.turn_on_bias
        self.Pk[:, :] = np.diag(var)
        gyro = white + float(var[3:].max(initial=0.0))
        # the gyro's own error, from its figures (a turn_on_bias given to the estimator is not the prior's)
        self.gyro_std = float(np.sqrt(white + max(own, float(np.max(self.model["stationary"], initial=0.0)))))
        md = self.model
        array = np.inf
        if np.all(np.isfinite(g0)):
            with np.errstate(all="ignore"):
                H = measurement_jacobian(np.asarray(g0, float))
                Re = md["R"][:6, :6] - 0.5 * self.dt * (H @ md["C"][:, :6] + md["C"][:, :6].T @ H.T) \
                    + H @ (0.25 * md["Q"][:3, :3]) @ H.T
                Re = 0.5 * (Re + Re.T)
                # R_e singular in float64 at g0 (a huge rate, or a gyro whose first reading is its huge noise):
                # the array's bound is then unknown here, and the first update refuses the state
                # (filter_failure) as at any sample
                if np.all(np.isfinite(Re)) and noise_condition(H, md["Q"][:3, :3], md["R"][:6, :6], md["C"][:, :6],
                                                               self.dt) <= SINGULAR_CONDITION:
                    lam = np.linalg.eigvalsh(H.T @ np.linalg.solve(Re, H))
                    array = 1.0 / lam[0] if lam[0] > 0 else np.inf
        self.Pk[:3, :3] = 1e6 * min(gyro, array) * np.eye(3)

    def step(self, Y, prior, t):
        m = len(Y)
        X = filter_rows(Y, self.P)
        G = np.ascontiguousarray(prior, dtype=float)
        if self.first and m:
            self._start(G[0])
            self.first = False
        w, a, std = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        md = self.model
        bad = run_hybrid_chunk(X, G, md["phi"], md["Q"], md["R"], md["C"], self.per_axis, self.dt, self.x, self.Pk,
                               self.prev_a, self.started, w, a, std)
        if bad >= 0:
            raise filter_failure("hybrid filter", self.n0 + bad, float(t[bad]), self.x[:3],
                                 np.concatenate([Y[bad], G[bad]]), md["Q"][:3, :3], md["R"], md["C"], self.dt,
                                  self.Pk, self.per_axis, self.gyro_std)
        self.n0 += m
        self.std = std
        return w, a, X


class HybridEstimator(Estimator):
    """The array fused with a classical gyroscope, whose bias the filter estimates (:mod:`.hybrid`).

    The gyroscope is the run's prior (``prior=Gyroscope(...)``: its readings are simulated
    in the time loop); the array's noise comes from the run's errors.

    Parameters
    ----------
    turn_on_bias : float, optional
        The standard deviation of the gyroscope's unknown constant (turn-on) bias that the
        filter starts with, rad/s (0 .. :data:`TURN_ON_BIAS_MAX`; 0: the bias is known to be the datasheet's, e.g.
        after a calibration). Default ``sqrt((10 B + |b|)^2 + N^2/dt)`` from the gyroscope's
        figures (:mod:`.hybrid`).
    """

    name = "hybrid"
    consumes = "W"
    needs_noise = True
    is_filter = True
    needs_gyroscope = True

    def __init__(self, turn_on_bias=None):
        from .._validate import as_nonnegative

        self.turn_on_bias = None if turn_on_bias is None else as_nonnegative(turn_on_bias, "turn_on_bias", "rad/s")
        if self.turn_on_bias is not None and self.turn_on_bias > TURN_ON_BIAS_MAX:
            raise InputError("turn_on_bias", f"expected at most {TURN_ON_BIAS_MAX:g} rad/s (its variance, the filter's "
                             f"initial one, must leave the float range room), got {self.turn_on_bias:.3g}")

    def check(self, array, sigma=None):
        """See :meth:`Estimator.check`: as the fused filter's.

        Parameters
        ----------
        array : errbudget.Array
        sigma : ndarray, shape (E,), optional
            White noise per element, m/s^2.
        """
        FusedEstimator.check(self, array, sigma)

    def start(self, array, prior, dt, sigma=None):
        if sigma is None:
            raise noise_needed(self.name)
        self.check(array, sigma)
        return _HybridRun(array, prior, dt, sigma, self.turn_on_bias)
