"""W averaged over a window, then inverted (errbudget.experiments.averaging): the fused filter's comparison at equal
memory."""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation.fusion import steady_state
from errbudget.estimation.w_estimators import estimate
from errbudget.experiments.averaging import (averaged_estimate, averaging_errors, filter_memory, moving_average,
                                             window_grid, window_samples)
from errbudget.experiments.estimators import mean_errors
from errbudget.model.motion import paper_trajectory
from errbudget.model.sources import element_white_sigma as white_sigma

ARR = eb.Array.paper(1.0)
SIGMA = 7.6e-5 / np.sqrt(3)
DT = 0.25


def _direct(x, N, centred):
    n = len(x)
    if centred:
        return np.array([x[max(0, k - (N - 1) // 2):min(n, k + N // 2 + 1)].mean(axis=0) for k in range(n)])
    return np.array([x[max(0, k - N + 1):k + 1].mean(axis=0) for k in range(n)])


@pytest.mark.parametrize("centred", [False, True])
@pytest.mark.parametrize("N", [1, 2, 5, 8, 49, 50, 300])
def test_the_moving_average_is_the_mean_of_its_window(N, centred):
    x = np.random.default_rng(3).normal(size=(50, 3, 3))
    got = moving_average(x, N, centred)
    assert got.shape == x.shape
    # the running sums round once per sample: at most 50 additions of terms of order 5 (|x - x[0]|)
    np.testing.assert_allclose(got, _direct(x, N, centred), rtol=0, atol=50 * 5 * np.finfo(float).eps * 10)
    if N == 1:
        assert np.array_equal(got, x)


def test_the_trailing_average_is_causal():
    x = np.random.default_rng(4).normal(size=(40, 2))
    y = x.copy()
    y[25:] += 100.0  # a change in the future
    assert np.array_equal(moving_average(x, 7)[:25], moving_average(y, 7)[:25])
    assert not np.allclose(moving_average(x, 7, centred=True)[:25], moving_average(y, 7, centred=True)[:25])


def test_a_constant_W_gives_the_exact_omega_at_every_window():
    omega = np.array([0.3, -0.5, 0.2])
    W0 = np.outer(omega, omega) - omega @ omega * np.eye(3)
    W = np.broadcast_to(W0, (200, 3, 3)).copy()
    once = estimate(W0, omega, "rotated")[0]
    for N in (1, 3, 64, 200, 1000):
        for centred in (False, True):
            avg = moving_average(W, N, centred)
            assert np.array_equal(avg, W)  # exactly: the sums are of the differences from the first sample
            w = averaged_estimate(W, N, omega, centred=centred)
            assert np.array_equal(w, np.broadcast_to(once, w.shape))
    np.testing.assert_allclose(once, omega, rtol=0, atol=4 * np.finfo(float).eps * np.linalg.norm(omega))


def test_the_averaged_error_falls_as_one_over_the_square_root_of_the_window():
    """A constant rotation at 1 rad/s (the paper's estimator linear there), white noise: W averaged over N samples
    errs with variance tr(C_1)/N, C_1 the linearised white-noise covariance of one sample (filter_memory's
    per_sample_rms). Averages over disjoint windows (every N-th sample) are independent; the tolerance is 4
    standard errors of the mean squared error, from the samples themselves (seeded)."""
    errors = eb.SensorErrors(noise=SIGMA)
    motion = eb.ConstantRotation.paper(1.0)
    n = 1 << 17
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = eb.simulate(ARR, motion, errors, n * DT, DT, estimator="rotated", prior="true", keep_W=True, seed=11)
    omega = np.ascontiguousarray(res.omega)
    c1 = filter_memory(ARR, motion.omega, errors, DT).per_sample_rms ** 2
    for N in (1, 4, 16, 64, 256):
        w = averaged_estimate(res.W_hat, N, omega)
        e2 = np.sum((w - omega)[N - 1::N] ** 2, axis=1)  # windows k-N+1..k, disjoint
        m = len(e2)
        ratio = e2.mean() * N / c1
        se = e2.std(ddof=1) / np.sqrt(m) / e2.mean() * ratio
        assert abs(ratio - 1) < 4 * se, (N, m, ratio, se)
        assert se < 0.2  # the check has power: at least ~ 500 independent averages


def test_averaging_a_turning_omega_blurs_it():
    """Without noise, the average of a constant rotation is exact; on the paper's trajectory (omega turning) the
    error grows with the window."""
    errors = eb.SensorErrors()
    out = []
    for motion in (eb.ConstantRotation.paper(0.1), paper_trajectory(0.1)):
        res = eb.simulate(ARR, motion, errors, 400.0, DT, estimator="rotated", prior="true", keep_W=True, seed=0)
        omega = np.ascontiguousarray(res.omega)
        out.append([np.linalg.norm(averaged_estimate(res.W_hat, N, omega) - omega, axis=1)[800:].mean()
                    for N in (1, 4, 40, 400)])
    const, turning = np.array(out)
    assert np.all(const < 1e-14)
    assert np.all(np.diff(turning) > 0) and turning[0] < 1e-14 and turning[-1] > 1e-3


def test_averaging_errors_are_the_estimators_on_the_same_readings():
    """The fused filter and the per-sample estimator of averaging_errors are mean_errors' (the same seeds, the same
    readings), and its averages are averaged_estimate's."""
    errors = eb.SensorErrors(noise=SIGMA)
    motion = eb.ConstantRotation.paper(0.05)
    fused, per, avg = averaging_errors(ARR, motion, errors, 3, 50.0, DT, 5, [0.25, 10.0, 200.0])
    assert np.array_equal(fused, mean_errors(ARR, motion, errors, "fused", "self", 3, 50.0, DT, 5))
    assert np.array_equal(per, mean_errors(ARR, motion, errors, "rotated", "true", 3, 50.0, DT, 5))
    assert np.array_equal(avg[:, 0], per)  # one sample: the per-sample estimator
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = eb.simulate(ARR, motion, errors, 50.0, DT, estimator="fused", keep_W=True, seed=6)
    omega = np.ascontiguousarray(res.omega)
    e = np.linalg.norm(averaged_estimate(res.W_hat, 40, omega) - omega, axis=1)[100:]
    assert avg[1, 1, 0] == e.mean() and avg[1, 1, 1] == np.mean(e * e)


def test_the_filters_memory_is_its_steady_states():
    errors = eb.SensorErrors(noise=SIGMA)
    for rate in (0.01, 0.1, 1.0):
        omega = eb.ConstantRotation.paper(rate).omega
        m = filter_memory(ARR, omega, errors, DT)
        ss = steady_state(ARR, omega, white_sigma(errors, ARR, DT), DT)
        assert m.time_constant == ss.settling_samples * DT and m.steady_rms == pytest.approx(ss.rms, rel=1e-14)
        assert m.variance_window == pytest.approx(DT * m.per_sample_rms**2 / m.steady_rms**2, rel=1e-14)
    # the memory falls as 1/|omega| at low rates: 125 s at 0.01 rad/s, 12.6 s at 0.1
    assert filter_memory(ARR, eb.ConstantRotation.paper(0.01).omega, errors, DT).time_constant == \
        pytest.approx(125.1, rel=1e-3)


def test_window_grid_and_samples():
    assert list(window_grid(2000.0, 0.25)) == [0.25, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000]
    assert list(window_grid(37.0, 0.1)) == pytest.approx([0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 37], rel=1e-12)
    assert list(window_grid(0.25, 0.25)) == [0.25]
    assert window_samples(0.1, 0.25) == 1 and window_samples(100.0, 0.25) == 400


@pytest.mark.parametrize("call, match", [
    (lambda: moving_average(np.zeros((4, 3)), 0), "^window:"),
    (lambda: moving_average(np.zeros((4, 3)), 2.5), "^window:"),
    (lambda: moving_average(np.zeros((0, 3)), 2), "^x:"),
    (lambda: moving_average(np.array([1.0, np.nan]), 2), "^x:"),
    (lambda: averaged_estimate(np.zeros((4, 9)), 2, np.ones(3)), "^W:"),
    (lambda: window_samples(-1.0, 0.25), "^window:"),
    (lambda: window_grid(100.0, 0.0), "^dt:"),
])
def test_bad_inputs_are_refused_by_name(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_the_equal_memory_study_at_reduced_size():
    """errbudget.experiments.low_rate.equal_memory on 2 rates, both motions, 2 runs of 40 s: its record is its runs
    (the fused filter's are mean_errors'), the best windows are chosen on the tuning runs and read on the others."""
    from errbudget.experiments.averaging import TUNE_OFFSET
    from errbudget.experiments.low_rate import FIXED_WINDOW, MOTIONS, _motion, equal_memory

    res = equal_memory(rates=[0.02, 0.2], runs=2, duration=40.0, seed=3)
    m = len(res.windows)
    assert list(res.windows) == list(window_grid(40.0, DT)) and res.settings["tune_seed"] == 3 + TUNE_OFFSET
    errors = eb.SensorErrors(noise=SIGMA)
    for motion in MOTIONS:
        for i, w in enumerate(res.rates):
            fused = mean_errors(ARR, _motion(motion, w), errors, "fused", "self", 2, 40.0, DT, 3)[:, 0]
            assert np.array_equal(res.fused[motion][i], fused)
            mem = res.memory[i]
            _, per, avg = averaging_errors(ARR, _motion(motion, w), errors, 2, 40.0, DT, 3,
                                           [FIXED_WINDOW, mem.time_constant, mem.variance_window])
            assert np.array_equal(res.per_sample[motion][i], per[:, 0])
            assert np.array_equal(res.averaged[(motion, "trailing")][i, :, m:], avg[:, :, 0])
        assert res.averaged[(motion, "centred")].shape == (2, 2, m + 3)
        best = res.best_window(motion)
        assert np.array_equal(best, np.argmin(res.tuning[(motion, "trailing")].mean(axis=1), axis=1))
        win, mean, se = res.tuned(motion)
        scan_mean, scan_se = res.scan(motion)
        assert np.array_equal(win, res.windows[best]) and mean[1] == scan_mean[1, best[1]]
        win, mean, _ = res.tuned(motion, rate_of=[1, 1])  # the window best at 0.2 rad/s, at both rates
        assert win[0] == res.windows[best[1]] and mean[0] == scan_mean[0, best[1]]
    v, _ = res.fixed("constant", "tau")
    assert v[0] == res.averaged[("constant", "trailing")][0, :, m + 1].mean()
