"""The fixed-interval (Rauch-Tung-Striebel) smoother of the fused filter (errbudget.estimation.smoother)."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation.registry import get_estimator
from errbudget.estimation.smoother import BYTES_PER_SAMPLE, rts_backward, rts_smooth

ARRAY = eb.Array.paper(1.0)
SIGMA = 4.4e-5  # the paper's white noise per element (7.6e-5/sqrt(3) m/s^2), dt = 0.25 s
DT = 0.25


def _kalman(F, b, Qv, H, Rm, z, m0, P0):
    """A plain Kalman filter (numpy) of ``x_k+1 = F_k x_k + b_k + v``, ``z_k = H_k x_k + e``: what rts_backward reads."""
    n, d = len(z), len(m0)
    xs, Ps = np.empty((n, d)), np.empty((n, d, d))
    xp, Pp, G = np.zeros((n, d)), np.zeros((n, d, d)), np.zeros((n, d, d))
    x, P = np.array(m0, float), np.array(P0, float)
    for k in range(n):
        S = H[k] @ P @ H[k].T + Rm
        K = P @ H[k].T @ np.linalg.inv(S)
        x = x + K @ (z[k] - H[k] @ x)
        P = (np.eye(d) - K @ H[k]) @ P
        P = 0.5 * (P + P.T)
        xs[k], Ps[k] = x, P
        if k < n - 1:
            xp[k] = F[k] @ x + b[k]
            Pp[k] = F[k] @ P @ F[k].T + Qv
            G[k] = P @ F[k].T @ np.linalg.inv(Pp[k])
            x, P = xp[k], Pp[k]
    return xs, Ps, xp, Pp, G


def test_the_backward_pass_is_the_gaussian_posterior_of_a_scalar_random_walk():
    # x_k+1 = x_k + v (q), z_k = x_k + e (r), x_0 ~ N(m0, p0): the posterior of x_0..x_n-1 from its precision matrix
    rng = np.random.default_rng(7)
    n, q, r, m0, p0 = 60, 0.3, 2.0, 0.5, 4.0
    x = m0 + np.sqrt(p0) * rng.standard_normal() + np.concatenate([[0.0], np.cumsum(np.sqrt(q) *
                                                                                    rng.standard_normal(n - 1))])
    z = x + np.sqrt(r) * rng.standard_normal(n)
    ones = np.ones((n, 1, 1))
    xs, Ps, xp, Pp, G = _kalman(ones, np.zeros((n, 1)), np.array([[q]]), ones, np.array([[r]]), z[:, None], [m0],
                                [[p0]])
    filtered = xs[:, 0].copy()
    rts_backward(xs, Ps, xp, Pp, G)
    D = np.diff(np.eye(n), axis=0)  # (n-1, n): x_k+1 - x_k
    Lam = D.T @ D / q + np.eye(n) / r
    Lam[0, 0] += 1.0 / p0
    rhs = z / r
    rhs[0] += m0 / p0
    cov = np.linalg.inv(Lam)
    np.testing.assert_allclose(xs[:, 0], cov @ rhs, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(Ps[:, 0, 0], np.diag(cov), rtol=1e-10, atol=0)
    assert xs[-1, 0] == filtered[-1]  # the last sample is the filter's


def test_the_backward_pass_is_the_gaussian_posterior_of_a_time_varying_3d_model():
    # F_k, H_k (2 x 3) random, Q and R full: the joint Gaussian posterior of the stacked states, by numpy directly
    rng = np.random.default_rng(11)
    n, d = 25, 3
    F = np.eye(d) + 0.2 * rng.standard_normal((n, d, d))
    b = rng.standard_normal((n, d))
    A = rng.standard_normal((d, d))
    Qv = 0.1 * A @ A.T + 0.05 * np.eye(d)
    Rm = np.array([[0.5, 0.1], [0.1, 0.3]])
    H = rng.standard_normal((n, 2, d))
    m0, P0 = np.zeros(d), np.eye(d)
    x = np.empty((n, d))
    x[0] = rng.multivariate_normal(m0, P0)
    for k in range(n - 1):
        x[k + 1] = F[k] @ x[k] + b[k] + rng.multivariate_normal(np.zeros(d), Qv)
    z = np.einsum("kij,kj->ki", H, x) + rng.multivariate_normal(np.zeros(2), Rm, n)
    xs, Ps, xp, Pp, G = _kalman(F, b, Qv, H, Rm, z, m0, P0)
    rts_backward(xs, Ps, xp, Pp, G)
    # precision of the stacked x: prior, dynamics (x_k+1 - F x_k - b ~ N(0, Q)), measurements
    N = n * d
    Lam, rhs = np.zeros((N, N)), np.zeros(N)
    Lam[:d, :d] += np.linalg.inv(P0)
    rhs[:d] += np.linalg.solve(P0, m0)
    Qi, Ri = np.linalg.inv(Qv), np.linalg.inv(Rm)
    for k in range(n - 1):
        T = np.zeros((d, N))
        T[:, (k + 1) * d:(k + 2) * d] = np.eye(d)
        T[:, k * d:(k + 1) * d] = -F[k]
        Lam += T.T @ Qi @ T
        rhs += T.T @ Qi @ b[k]
    for k in range(n):
        Hk = np.zeros((2, N))
        Hk[:, k * d:(k + 1) * d] = H[k]
        Lam += Hk.T @ Ri @ Hk
        rhs += Hk.T @ Ri @ z[k]
    cov = np.linalg.inv(Lam)
    np.testing.assert_allclose(xs.reshape(N), cov @ rhs, rtol=1e-8, atol=1e-9)
    blocks = np.stack([cov[k * d:(k + 1) * d, k * d:(k + 1) * d] for k in range(n)])
    np.testing.assert_allclose(Ps, blocks, rtol=1e-8, atol=1e-10)


def _run(motion, seed, duration=200.0, estimator="fused", **kw):
    return eb.simulate(ARRAY, motion, eb.SensorErrors(noise=SIGMA), duration, DT, estimator=estimator, keep_W=True,
                       seed=seed, **kw)


@pytest.mark.parametrize("motion", [eb.ConstantRotation.paper(0.1), eb.paper_trajectory(0.1)],
                         ids=["constant", "trajectory"])
def test_the_forward_pass_is_the_fused_filter_and_the_last_sample_is_the_filters(motion):
    r = _run(motion, 3)
    s = rts_smooth(r.W_hat, ARRAY, SIGMA, DT, direction=r.omega[0])
    assert np.array_equal(s.filtered, r.omega_hat) and np.array_equal(s.filtered_std, r.omega_std)
    assert np.array_equal(s.omega_hat[-1], r.omega_hat[-1]) and np.array_equal(s.omega_std[-1], r.omega_std[-1])
    assert not np.array_equal(s.omega_hat[:-1], r.omega_hat[:-1])
    # its own covariance is no larger than the filter's at any sample (P_k|n <= P_k|k, on the diagonal)
    assert np.all(s.omega_std <= s.filtered_std * (1 + 1e-9))
    # the record through simulate: the same readings, the same smoothed run
    rr = _run(motion, 3, estimator="rts")
    assert np.array_equal(rr.omega_hat, s.omega_hat) and np.array_equal(rr.omega_std, s.omega_std)


def test_the_record_declares_a_filter_from_w_that_needs_the_noise():
    est = get_estimator("rts")
    assert (est.consumes, est.is_filter, est.needs_noise, est.needs_gyroscope, est.linearisation) == \
        ("W", True, True, False, None)


def test_a_linear_gaussian_case_its_own_covariance_against_monte_carlo_and_below_the_filter():
    # 1 rad/s, constant: W_S is linear in the error to ~1e-5 (the error is ~3e-5 rad/s), so the model is
    # linear-Gaussian and the smoother's own covariance should be its error's. N runs of 100 samples; per run the
    # normalised squared error (e/std)^2 pooled over 3 components and 5 samples 20 apart; its standard error from
    # the N runs (the pooled terms are correlated: their spread over the runs accounts for it)
    N, ks = 400, [10, 30, 50, 70, 90]
    motion = eb.ConstantRotation.paper(1.0)
    vs, vf, d = np.empty(N), np.empty(N), np.empty(N)
    for i in range(N):
        r = _run(motion, 1000 + i, duration=100 * DT)
        s = rts_smooth(r.W_hat, ARRAY, SIGMA, DT)
        es, ef = s.omega_hat[ks] - r.omega[ks], s.filtered[ks] - r.omega[ks]
        vs[i], vf[i] = np.mean((es / s.omega_std[ks]) ** 2), np.mean((ef / s.filtered_std[ks]) ** 2)
        d[i] = np.mean(np.sum(ef ** 2 - es ** 2, axis=1))
        assert np.all(s.omega_std[ks] < s.filtered_std[ks])
    for v in (vs, vf):
        tol = 4 * v.std(ddof=1) / np.sqrt(N)
        assert tol < 0.17  # a 10 % error of the std (0.83 or 1.21 in the variance) would fail
        assert abs(v.mean() - 1) < tol, (v.mean(), tol)
    # the smoother's error is smaller than the filter's on the same runs (paired, 4 standard errors)
    assert d.mean() > 4 * d.std(ddof=1) / np.sqrt(N), (d.mean(), d.std(ddof=1))


def test_the_record_refuses_a_second_chunk():
    with pytest.raises(ValueError, match="^chunk: the 'rts' smoother needs the whole run in one chunk"):
        _run(eb.ConstantRotation.paper(0.1), 1, duration=20.0, estimator="rts", chunk=40)


def test_a_record_too_large_for_the_memory_budget_is_refused(monkeypatch):
    r = _run(eb.ConstantRotation.paper(0.1), 1, duration=50.0)
    W = np.ascontiguousarray(r.W_hat)
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", str(BYTES_PER_SAMPLE * 100))
    with pytest.raises(ValueError, match=r"^W: the RTS smoother of 200 samples \(336 B a sample\) needs"):
        rts_smooth(W, ARRAY, SIGMA, DT)
    rts_smooth(W[:100], ARRAY, SIGMA, DT)  # at the limit: smoothed
    # a run's W_hat is a view of its rows: copied first, and counted
    with pytest.raises(ValueError, match=r"^W: the RTS smoother of 100 samples \(408 B a sample, a copy of W"):
        rts_smooth(r.W_hat[:100], ARRAY, SIGMA, DT)


@pytest.mark.parametrize("W, match", [(np.zeros((5, 9)), "^W: expected"), (np.zeros((0, 3, 3)), "^W: expected"),
                                      (np.full((5, 3, 3), np.nan), "^W:"), ("W", "^W: expected")])
def test_bad_records_are_refused_naming_w(W, match):
    with pytest.raises(ValueError, match=match):
        rts_smooth(W, ARRAY, SIGMA, DT)


def test_bad_parameters_are_refused_by_name():
    W = _run(eb.ConstantRotation.paper(0.1), 1, duration=5.0).W_hat
    for kw, name in [({"sigma": -1.0}, "sigma"), ({"dt": 0.0}, "dt"), ({"direction": [1, 2]}, "direction"),
                     ({"P0": np.ones((3, 3))}, "P0")]:
        args = {"sigma": SIGMA, "dt": DT, **kw}
        with pytest.raises(ValueError, match=f"^{name}:"):
            rts_smooth(W, ARRAY, args.pop("sigma"), args.pop("dt"), **args)
    with pytest.raises(ValueError, match="^estimator: the 'fused' filter reads the whole least-squares W"):
        rts_smooth(W, eb.Array.nine_single_axis(1.0), SIGMA, DT)
