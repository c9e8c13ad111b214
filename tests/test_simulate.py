"""The Monte-Carlo time loop: the paper's scaling law, the self-contained prior,
each error source's signature, determinism, bad input."""
import numpy as np
import pytest

import errbudget as eb
from errbudget import (Array, BiasDrift, ConstantRotation, GyroPrior, SensorErrors, iter_simulate,
                       paper_trajectory, simulate)

RES = 7.6e-5  # paper: single-shot norm resolution, m/s^2
PAPER_NOISE = SensorErrors.paper(bias=False)


def _mean_err(r):
    return np.linalg.norm(r.error, axis=1).mean()


def test_scaling_law_constant():
    """Issue 2 / paper Eq. omega_resolution: mean ||omega_hat - omega|| l |omega| / 7.6e-5 is one constant.

    Paper layout, sigma = 7.6e-5/sqrt(3), omega = w (1,1,1)/sqrt(3), prior 'self'.
    n = 40000 samples per point: the mean of a norm of a 3-D Gaussian error has a
    relative standard error of ~0.42/sqrt(n) = 0.2 %, far inside the 3 % asked for.
    """
    c = {}
    for w in (0.05, 0.5, 5.0):
        for l in (0.5, 1.0, 2.0):
            r = simulate(Array.paper(l), ConstantRotation.paper(w), PAPER_NOISE, duration=1e4, dt=0.25,
                         prior="self", seed=11)
            c[w, l] = _mean_err(r) * l * w / RES
    vals = np.array(list(c.values()))
    assert vals.max() / vals.min() - 1 <= 0.03, c
    # the constant itself: 0.964 at high signal-to-noise (first order); see tests/test_simulate.py docs
    assert 0.9 < np.median(vals) < 1.05


def test_self_prior_matches_true_prior_on_paper_trajectory():
    """Issue 2: paper trajectory, |omega| = 1, l = 1 m, white noise, T = 2e3 s, dt = 0.25 s.

    The mean error with 'self' is within 2 % of that with 'true', with no sign flip.
    The same seed gives both runs the same noise, so the comparison is paired.
    """
    m = paper_trajectory(1.0)
    kw = dict(duration=2000.0, dt=0.25, seed=5)
    r_true = simulate(Array.paper(1.0), m, PAPER_NOISE, prior="true", **kw)
    r_self = simulate(Array.paper(1.0), m, PAPER_NOISE, prior="self", **kw)
    assert abs(_mean_err(r_self) / _mean_err(r_true) - 1) <= 0.02
    assert r_self.summary()["sign_flips"] == 0
    assert np.all(np.einsum("ij,ij->i", r_self.omega_hat, r_self.omega) > 0)


def test_gyro_prior():
    m = paper_trajectory(1.0)
    r = simulate(Array.paper(1.0), m, PAPER_NOISE, duration=500.0, prior=GyroPrior(0.05), seed=2)
    r0 = simulate(Array.paper(1.0), m, PAPER_NOISE, duration=500.0, prior="true", seed=2)
    assert r.summary()["sign_flips"] == 0
    # a prior off by ~0.05 rad only perturbs the rotated frame at second order
    assert _mean_err(r) == pytest.approx(_mean_err(r0), rel=0.02)


def test_bias_ramp_is_linear_and_cancels_for_common_direction():
    """Bias only, constant rotation: the error is a ramp in time (first order in beta);
    a drift common to all heads cancels in the differences (paper: u_i - u_j)."""
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    bias = BiasDrift.per_day(5.9e-7, axis=np.ones(3))
    r = simulate(arr, m, SensorErrors(bias=bias), duration=2e4, dt=1.0, prior="self")
    e = r.error
    t = r.t
    slope = e[-1] / t[-1]
    np.testing.assert_allclose(e, t[:, None] * slope, atol=1e-4 * np.abs(slope).max() * t[-1])
    # first-order prediction for u = e = (1,1,1)/sqrt(3), the paper's pattern, omega = w e:
    # column k of dW is -2 beta u / l, so dW_S = -(2 sqrt(3) beta / l) e e^T... and
    # delta omega = sqrt(3) beta / (2 l w) e (prior = omega, rotated frame = body frame)
    beta_end = bias.rate * t[-1]
    np.testing.assert_allclose(e[-1], np.sqrt(3) * beta_end / 2 * np.ones(3) / np.sqrt(3), rtol=1e-6)
    same = simulate(arr, m, SensorErrors(bias=BiasDrift.per_day(5.9e-7, direction="same")), duration=1e4, dt=1.0)
    assert np.abs(same.error).max() < 1e-15


def test_worst_bias_axis_is_the_worst():
    """'worst' with no axis takes the axis of largest first-order drift: no random axis of the
    paper's pattern does better, and on the paper layout at omega = w e the worst drift is
    twice the one along omega (gains sqrt(3)/(l w) and sqrt(3)/(2 l w))."""
    from errbudget.analysis.sensitivity import worst_bias_axis

    arr, w = Array.paper(1.0), 5.0
    m = ConstantRotation.paper(w)

    def drift(bias):
        # a long step, so that the drift (~1e-7 rad/s) stands far above the rounding of omega_hat
        # (~1e-15 rad/s); second-order terms are ~beta/(w^2 l) ~ 3e-8 relative
        r = simulate(arr, m, SensorErrors(bias=bias), duration=2e5, dt=1e5)
        return np.linalg.norm(r.error[-1]) / r.t[-1]

    rate = 5.9e-7 / eb.DAY
    worst = drift(BiasDrift(rate))
    rng = np.random.default_rng(0)
    others = [drift(BiasDrift(rate, axis=rng.normal(size=3))) for _ in range(200)]
    assert worst >= max(others) * (1 - 1e-7)
    np.testing.assert_allclose(worst, np.sqrt(3) * rate / w, rtol=1e-6)
    np.testing.assert_allclose(drift(BiasDrift(rate, axis=np.ones(3))), np.sqrt(3) * rate / (2 * w), rtol=1e-6)
    u, gains = worst_bias_axis(arr, m.omega)
    assert abs(u @ np.ones(3)) < 1e-9  # perpendicular to omega
    np.testing.assert_allclose(gains, np.sqrt(3) / w * np.array([1, 1, 0.5]), rtol=1e-6)


def test_bias_random_walk_and_directions():
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    r = simulate(arr, m, SensorErrors(bias=BiasDrift(0.0, walk=1e-7, direction="random")), duration=1e3, seed=3)
    e = np.linalg.norm(r.error, axis=1)
    assert e[0] < 1e-15 and e[-1] > 1e-10  # beta(t_0) = 0, then it walks
    with pytest.raises(ValueError, match="direction"):
        BiasDrift(1e-9, direction="sideways")


@pytest.mark.parametrize("source", ["position_error", "misalignment"])
def test_static_errors_scale_linearly(source):
    """Small delta_r or theta: the (noiseless) error is first order in its size."""
    arr, m = Array.paper(1.0), paper_trajectory(1.0)
    e1 = _mean_err(simulate(arr, m, SensorErrors(**{source: 1e-6}), duration=100.0, seed=4))
    e2 = _mean_err(simulate(arr, m, SensorErrors(**{source: 2e-6}), duration=100.0, seed=4))
    assert e1 > 1e-8
    assert e2 / e1 == pytest.approx(2.0, rel=1e-3)


def test_specific_force_cancels_unless_misaligned():
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    g = [0, 0, 9.81]
    r = simulate(arr, m, SensorErrors(specific_force=g), duration=10.0)
    assert np.abs(r.error).max() < 1e-13
    r0 = simulate(arr, m, SensorErrors(misalignment=1e-5), duration=10.0, seed=1)
    rg = simulate(arr, m, SensorErrors(misalignment=1e-5, specific_force=g), duration=10.0, seed=1)
    # theta g / l = 1e-4 s^-2 against |omega|^2 = 1: gravity dominates the misalignment error
    assert _mean_err(rg) > 10 * _mean_err(r0)


def test_same_seed_same_numbers_whatever_the_chunk():
    arr = Array.paper(1.0)
    err = SensorErrors(noise=4e-5, bias=BiasDrift(1e-9, walk=1e-8, direction="random"), position_error=1e-5,
                       misalignment=1e-5)
    kw = dict(duration=300.0, dt=0.25, prior=GyroPrior(0.01), seed=42)
    a = simulate(arr, paper_trajectory(1.0), err, chunk=1 << 15, **kw)
    for chunk in (1, 97, 500):
        b = simulate(arr, paper_trajectory(1.0), err, chunk=chunk, **kw)
        np.testing.assert_array_equal(a.omega_hat, b.omega_hat)
    c = simulate(arr, paper_trajectory(1.0), err, **{**kw, "seed": 43})
    assert not np.allclose(a.omega_hat, c.omega_hat)


def test_self_prior_state_carries_across_chunks():
    arr, m = Array.paper(1.0), paper_trajectory(1.0)
    a = simulate(arr, m, PAPER_NOISE, duration=200.0, prior="self", chunk=7, seed=1)
    b = simulate(arr, m, PAPER_NOISE, duration=200.0, prior="self", seed=1)
    np.testing.assert_array_equal(a.omega_hat, b.omega_hat)


def test_iter_simulate_and_keep_W(tmp_path):
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    chunks = list(iter_simulate(arr, m, PAPER_NOISE, duration=100.0, chunk=150, keep_W=True, seed=2))
    assert [c.start for c in chunks] == [0, 150, 300]
    r = simulate(arr, m, PAPER_NOISE, duration=100.0, keep_W=True, seed=2)
    np.testing.assert_array_equal(np.vstack([c.omega_hat for c in chunks]), r.omega_hat)
    # W_hat is the least-squares W of the readings: its estimate is omega_hat
    np.testing.assert_allclose(eb.estimate(r.W_hat, prior=r.omega)[0], r.omega_hat, atol=1e-15)
    path = tmp_path / "run.npz"
    r.save(path)
    z = np.load(path)
    assert z["omega_hat"].shape == (400, 3) and z["W_hat"].shape == (400, 3, 3)
    np.testing.assert_array_equal(z["t"], r.t)


def test_noise_level_matches_sigma():
    """Noise only, paper layout: W = (a_k - a_0)/l, so each W entry has std sqrt(2) sigma / l."""
    sigma = 1e-4
    r = simulate(Array.paper(2.0), ConstantRotation.paper(1.0), SensorErrors(noise=sigma), duration=2500.0,
                 keep_W=True, seed=9)
    dW = r.W_hat - eb.W_matrix(r.omega[0])
    n = dW.shape[0]
    std = dW.reshape(n, 9).std(axis=0)
    # relative standard error of a std estimate: 1/sqrt(2n) = 0.35 % for n = 10000; allow 5 of them
    np.testing.assert_allclose(std, np.sqrt(2) * sigma / 2.0, rtol=5 / np.sqrt(2 * n))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), dt=0.0), "dt"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), dt=-1.0), "dt"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), duration=-5.0), "duration"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), duration=0.1, dt=0.25), "duration"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), SensorErrors(noise=-1e-5)), "noise"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), SensorErrors(noise=[1e-5] * 3)), "noise"),
        (lambda: SensorErrors(position_error=-1e-6), "position_error"),
        (lambda: SensorErrors(misalignment=np.nan), "misalignment"),
        (lambda: SensorErrors(specific_force=[0, 9.81]), "specific_force"),
        (lambda: BiasDrift(-1e-9), "rate"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation([0, 0, 0.0])), "omega"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation([0, 0, 0.0]), prior="self"), "prior0"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), prior="self", prior0=[0, 0, 0]), "prior0"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), prior="oracle"), "prior"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), estimator="best"), "estimator"),
        (lambda: simulate(Array.paper(1.0), paper_trajectory(1.0), duration=5000.0), "duration"),
        (lambda: simulate(Array.triads(np.eye(3)), ConstantRotation.paper(1.0)), "array"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation([1, np.inf, 0])), "omega"),
        (lambda: simulate(Array.paper(1.0), ConstantRotation.paper(1.0), chunk=0), "chunk"),
        (lambda: GyroPrior(-0.1), "sigma"),
    ],
)
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_wrong_types():
    with pytest.raises(TypeError, match="array"):
        simulate(np.eye(3), ConstantRotation.paper(1.0))
    with pytest.raises(TypeError, match="motion"):
        simulate(Array.paper(1.0), [1, 1, 1])
    with pytest.raises(TypeError, match="errors"):
        simulate(Array.paper(1.0), ConstantRotation.paper(1.0), errors={"noise": 1})


def test_world_gravity_turns_with_the_body():
    """gravity = g (world frame): the least-squares s is -R(t)^T g, R(t) = exp([omega]x t) for a
    constant rotation (independent: scipy's rotation vectors), and without misalignment
    it does not disturb omega_hat."""
    from scipy.spatial.transform import Rotation

    w = np.array([0.3, -0.2, 0.5])
    g = np.array([0.0, 0.0, -9.81])
    r = simulate(Array.paper(1.0), ConstantRotation(w), SensorErrors(gravity=g), duration=50.0, dt=0.25, keep_W=True)
    R = Rotation.from_rotvec(r.t[:, None] * w).as_matrix()
    np.testing.assert_allclose(r.s_hat, -np.einsum("nji,j->ni", R, g), atol=1e-11)
    assert np.abs(r.error).max() < 1e-13
    # random motion: the propagated attitude is second order in dt; check |s| stays |g|
    rr = simulate(Array.paper(1.0), paper_trajectory(1.0), SensorErrors(gravity=g), duration=200.0, keep_W=True)
    np.testing.assert_allclose(np.linalg.norm(rr.s_hat, axis=1), 9.81, rtol=1e-12)
    with pytest.raises(ValueError, match="gravity"):
        SensorErrors(gravity=[0, 9.81])


def test_progress_is_a_callback_called_after_each_chunk(tmp_path):
    """simulate and simulate_to_file call progress(k) once per chunk of k samples (stability_run's convention);
    False is no progress; True, None or text is a TypeError naming progress (no bar is drawn below the CLI)."""
    from errbudget.analysis.simulation import simulate_to_file

    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    for call in (lambda p: simulate(arr, m, PAPER_NOISE, duration=250.0, dt=0.25, chunk=300, progress=p),
                 lambda p: simulate_to_file(tmp_path / "r.nc", arr, m, PAPER_NOISE, duration=250.0, dt=0.25,
                                            chunk=300, progress=p, overwrite=True),
                 lambda p: simulate_to_file(tmp_path / "r.npz", arr, m, PAPER_NOISE, duration=250.0, dt=0.25,
                                            chunk=300, progress=p, overwrite=True)):
        seen = []
        call(seen.append)
        assert seen == [300, 300, 300, 100]
        call(False)
        call(np.False_)
        for bad in (True, None, "no"):
            with pytest.raises(TypeError, match="^progress: expected a callable"):
                call(bad)
