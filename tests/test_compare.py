"""Estimators compared on simulated runs (errbudget.experiments.estimators), Motion.at_rate, the hybrid's start."""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.allan import oadev
from errbudget.estimation.fusion import steady_state
from errbudget.experiments.estimators import (COMPARE_RATES, EstimatorComparison, HybridAllan, compare_estimators,
                                              hybrid_allan, mean_errors)
from errbudget.model.gyro import Gyroscope
from errbudget.model.motion import Motion, RandomRotation, SampledTrajectory, paper_trajectory
from errbudget.model.sources import element_white_sigma as white_sigma

ARR = eb.Array.paper(1.0)
SIGMA = 7.6e-5 / np.sqrt(3)


# ---------------------------------------------------------------------------------------------- at_rate
def test_a_constant_rotation_at_a_rate_keeps_its_axis():
    m = eb.ConstantRotation([0.0, 3.0, 4.0]).at_rate(0.02)
    assert np.allclose(m.omega, [0.0, 0.012, 0.016], rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="^motion: .*at rest"):
        eb.ConstantRotation([0.0, 0.0, 0.0]).at_rate(1.0)
    with pytest.raises(ValueError, match="^w:"):
        eb.ConstantRotation.paper(1.0).at_rate(0.0)


def test_the_papers_trajectory_at_a_rate_is_the_trajectory_of_that_magnitude():
    t = np.linspace(0.0, 2000.0, 101)
    a = paper_trajectory(1.0).at_rate(0.003).sample(t)
    b = paper_trajectory(0.003).sample(t)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_a_random_rotation_at_a_rate_keeps_its_direction():
    r = RandomRotation(2.0, timescale=30.0, seed=4)
    t = np.linspace(0.0, 100.0, 11)
    w1, a1 = r.sample(t)
    w2, a2 = r.at_rate(0.5).sample(t)
    assert np.allclose(w2, w1 / 4, rtol=1e-14, atol=0) and np.allclose(a2, a1 / 4, rtol=1e-13, atol=1e-300)
    assert r.magnitude == 2.0  # the original is unchanged


def test_a_sampled_trajectory_without_magnitude_is_scaled_to_its_peak():
    t = np.linspace(0.0, 10.0, 11)
    s = SampledTrajectory(t, np.c_[np.sin(t) + 2.0, 0.0 * t, 0.5 + 0.0 * t])
    w = s.at_rate(1.5).sample(t)[0]
    assert np.max(np.linalg.norm(w, axis=1)) == pytest.approx(1.5, rel=1e-14)
    assert np.allclose(w / np.linalg.norm(w, axis=1)[:, None],
                       s.sample(t)[0] / np.linalg.norm(s.sample(t)[0], axis=1)[:, None], rtol=1e-14)


def test_a_motion_without_a_rate_says_so():
    with pytest.raises(ValueError, match="^motion: .*no \\|omega\\| to set"):
        Motion().at_rate(1.0)


# ------------------------------------------------------------------------------------------- comparison
@pytest.fixture(scope="module")
def small():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return compare_estimators(ARR, eb.ConstantRotation.paper(0.3), eb.SensorErrors(noise=SIGMA),
                                  ["rotated", "fused", "integrate", "fused"], rates=[0.01, 1.0], runs=3,
                                  duration=50.0, seed=7)


def test_the_comparison_is_its_runs(small):
    c = small
    assert isinstance(c, EstimatorComparison)
    assert c.estimators == ("rotated", "fused", "integrate")  # repeats dropped
    assert list(c.rates) == [0.01, 0.3, 1.0] and c.configured == pytest.approx(0.3, rel=1e-15)
    runs = mean_errors(ARR, eb.ConstantRotation.paper(0.3).at_rate(0.01), eb.SensorErrors(noise=SIGMA), "fused",
                       "self", 3, 50.0, 0.25, 7)
    assert c.mean_error["fused"][0] == runs[:, 0].mean()
    assert c.mean_error_se["fused"][0] == runs[:, 0].std(ddof=1) / np.sqrt(3)
    assert c.rms_error["fused"][0] == np.sqrt(runs[:, 1].mean())
    # one run by hand: the mean of |error| over its second half
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = eb.simulate(ARR, eb.ConstantRotation.paper(0.3).at_rate(0.01), eb.SensorErrors(noise=SIGMA), 50.0,
                          0.25, estimator="fused", seed=7)
    e = np.linalg.norm(res.error, axis=1)
    assert runs[0, 0] == e[len(e) // 2:].mean()
    ric = steady_state(ARR, eb.ConstantRotation.paper(0.3).at_rate(1.0).omega, white_sigma(eb.SensorErrors(noise=SIGMA), ARR, 0.25),
                       0.25)
    assert c.riccati_rms[2] == pytest.approx(np.sqrt(np.sum(ric.std**2)), rel=1e-12)


def test_the_comparison_at_equal_memory_is_its_runs(small):
    """W averaged over the fused filter's time constant at each rate, and over the window best at the configured rate
    (chosen on the tuning runs, seeds seed + TUNE_OFFSET), on the comparison's runs."""
    from errbudget.experiments.averaging import TUNE_OFFSET, averaging_errors, filter_memory, window_grid

    c, a = small, small.averaging
    errors, motion = eb.SensorErrors(noise=SIGMA), eb.ConstantRotation.paper(0.3)
    scan = window_grid(50.0, 0.25)
    assert list(a.scan_windows) == list(scan) and a.tune_seed == 7 + TUNE_OFFSET
    tune = averaging_errors(ARR, motion.at_rate(0.3), errors, 3, 50.0, 0.25, 7 + TUNE_OFFSET, scan)[2]
    assert np.array_equal(a.scan_mean, tune[:, :, 0].mean(axis=0))
    assert a.tuned_window == scan[np.argmin(a.scan_mean)]
    for i, w in enumerate(c.rates):
        m = motion.at_rate(w)
        axis = motion.omega / np.linalg.norm(motion.omega)
        tau = filter_memory(ARR, axis * w, errors, 0.25).time_constant
        assert a.filter_window[i] == tau
        fused, _, avg = averaging_errors(ARR, m, errors, 3, 50.0, 0.25, 7, [tau, a.tuned_window])
        assert fused[:, 0].mean() == c.mean_error["fused"][i]  # the same runs as the estimators'

        assert a.filter_mean[i] == avg[:, 0, 0].mean() and a.filter_rms[i] == np.sqrt(avg[:, 0, 1].mean())
        assert a.filter_se[i] == avg[:, 0, 0].std(ddof=1) / np.sqrt(3)
        assert a.tuned_mean[i] == avg[:, 1, 0].mean() and a.tuned_rms[i] == np.sqrt(avg[:, 1, 1].mean())


def test_without_the_fused_filter_there_is_no_comparison_at_equal_memory():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = compare_estimators(ARR, eb.ConstantRotation.paper(0.3), eb.SensorErrors(noise=SIGMA), ["rotated"],
                               rates=[1.0], runs=2, duration=10.0)
    assert c.averaging is None


def test_factor_and_best_read_the_table(small):
    c = small
    assert np.array_equal(c.factor("fused", "rotated"), c.mean_error["rotated"] / c.mean_error["fused"])
    table = np.array([c.mean_error[n] for n in c.estimators])
    assert c.best() == [c.estimators[i] for i in np.argmin(table, axis=0)]
    with pytest.raises(ValueError, match="^estimator: 'hybrid' is not compared"):
        c.factor("hybrid", "rotated")


@pytest.mark.parametrize("kwargs, match", [
    (dict(estimators=[]), "^estimators: expected a non-empty list"),
    (dict(estimators="fused"), "^estimators: expected a non-empty list"),
    (dict(estimators=["fused", "bogus"]), "estimator"),
    (dict(estimators=["hybrid"]), "^gyroscope: the 'hybrid' estimator"),
    (dict(estimators=["fused"], runs=1), "^runs:"),
    (dict(estimators=["fused"], rates=[0.1, -1.0]), "^rates:"),
    (dict(estimators=["fused"], duration=0.5), "^duration:"),
    (dict(estimators=["fused"], duration=3000.0, motion=paper_trajectory(1.0)), "^duration:"),
])
def test_bad_comparisons_are_refused_by_name(kwargs, match):
    args = dict(array=ARR, motion=eb.ConstantRotation.paper(1.0), errors=eb.SensorErrors(noise=SIGMA))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        compare_estimators(**args)


def test_the_default_rates_span_1e_4_to_10():
    assert len(COMPARE_RATES) == 11 and COMPARE_RATES[0] == pytest.approx(1e-4) and COMPARE_RATES[-1] == 10.0


# ------------------------------------------------------------------------------------------------ hybrid
def test_hybrid_allan_reads_crossings_and_ratios():
    tau = np.array([1.0, 2.0, 4.0, 8.0])
    h = HybridAllan(tau, gyro=np.array([4.0, 3.0, 2.0, 1.0]), array=np.array([1.0, 2.0, 3.0, 4.0]),
                    hybrid=np.array([0.9, 1.5, 1.8, 0.95]), rate=1.0, gyroscope=Gyroscope(arw=1e-5))
    assert list(h.lower) == [1.0, 2.0, 2.0, 1.0]
    assert list(h.ratio) == [0.9, 0.75, 0.9, 0.95]
    assert list(h.crossings) == [1]
    assert h.below_both_at_crossings() is True
    h.hybrid[2] = 2.5
    assert h.below_both_at_crossings() is False
    h.array = np.array([5.0, 5.0, 5.0, 5.0])
    assert h.below_both_at_crossings() is None and not h.crossings.size


def test_hybrid_allan_is_the_runs_allan_deviation():
    g = Gyroscope.tactical()
    m, err = eb.ConstantRotation.paper(1.0), eb.SensorErrors.paper()
    h = hybrid_allan(ARR, m, err, g, 200.0, 0.25, seed=3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = eb.simulate(ARR, m, err, 200.0, 0.25, estimator="hybrid", prior=g, seed=3)
    a = oadev(res.error, 0.25, taus=h.tau)
    assert np.array_equal(h.hybrid, np.sqrt(np.mean(np.asarray(a.dev) ** 2, axis=1)))
    assert h.tau[0] == 0.25 and np.all(np.diff(np.log2(h.tau)) == 1) and h.tau[-1] <= 200.0 / 4
    assert h.settings["samples"] == 800
    with pytest.raises(TypeError, match="^gyroscope:"):
        hybrid_allan(ARR, m, err, "HG1700", 200.0, 0.25)
    with pytest.raises(ValueError, match="^duration:"):
        hybrid_allan(ARR, m, err, g, 2.0, 0.25)


@pytest.mark.parametrize("w", [1e-3, 1e-2])
def test_the_hybrid_at_low_rates_is_better_than_its_gyroscope_alone(w):
    """It starts from the gyro's first reading: started from the array's first estimate, its mean error at 1e-3
    rad/s was 7.9e-4 rad/s, 6.8 times its gyroscope's alone."""
    g = Gyroscope.tactical()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = eb.simulate(ARR, eb.ConstantRotation.paper(w), eb.SensorErrors.paper(), 1000.0, 0.25,
                          estimator="hybrid", prior=g, seed=5)
    rms = np.sqrt(np.mean(res.error**2, axis=0))
    white = g.arw / np.sqrt(0.25)  # the gyro's own error per sample and axis
    assert np.all(rms < white), (rms, white)


def test_the_hybrids_turn_on_bias_prior():
    from errbudget.estimation.protocol import HybridEstimator

    with pytest.raises(ValueError, match="^turn_on_bias:"):
        HybridEstimator(turn_on_bias=-1e-6)
    with pytest.raises(TypeError, match="^turn_on_bias:"):
        HybridEstimator(turn_on_bias="1 deg/h")
    g = Gyroscope.tactical()
    m, err = eb.ConstantRotation.paper(0.01), eb.SensorErrors.paper()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        known = eb.simulate(ARR, m, err, 500.0, 0.25, estimator=HybridEstimator(turn_on_bias=0.0), prior=g, seed=2)
        default = eb.simulate(ARR, m, err, 500.0, 0.25, estimator=HybridEstimator(), prior=g, seed=2)
        named = eb.simulate(ARR, m, err, 500.0, 0.25, estimator="hybrid", prior=g, seed=2)
    assert np.array_equal(default.omega_hat, named.omega_hat)  # the default is the figures' prior
    assert np.all(np.isfinite(known.omega_hat)) and not np.array_equal(known.omega_hat, default.omega_hat)
    # a known bias starts omega's variance from the gyro's white noise alone
    assert known.omega_std[0, 0] == pytest.approx(g.arw / np.sqrt(0.25), rel=0.05)
    # by default the bias states' prior adds to it: (10 B)^2 + N^2/dt for the random walk, and the flicker terms'
    from errbudget.estimation.hybrid import hybrid_model

    md = hybrid_model(ARR, white_sigma(err, ARR, 0.25), g, 0.25)
    per_axis = 1 + md["n_gm"]
    extra = (10 * g.bias_instability) ** 2 + g.arw**2 / 0.25 + float(np.sum(md["stationary"][4:3 + per_axis]))
    assert default.omega_std[0, 0] ** 2 == pytest.approx(known.omega_std[0, 0] ** 2 + extra, rel=0.05)
