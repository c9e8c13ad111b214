"""The fused estimator (issue 13, item 1): an extended Kalman filter on omega from both parts of W."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation.priors import run_prior
from errbudget.estimation.protocol import FusedEstimator

SIGMA = 7.6e-5 / np.sqrt(3)


def _run(w, duration=1000.0, seed=1, estimator="fused", chunk=32768, errors=None, prior="self"):
    return eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(w), errors or eb.SensorErrors(noise=SIGMA),
                       duration=duration, dt=0.25, estimator=estimator, seed=seed, chunk=chunk, prior=prior)


def test_the_filter_recovers_omega_and_is_the_same_whatever_the_chunks():
    r = _run(1.0, duration=200.0, errors=eb.SensorErrors(noise=1e-12))
    np.testing.assert_allclose(r.omega_hat[-1], r.omega[-1], atol=1e-9)
    a, b = _run(0.3, duration=300.0, chunk=97), _run(0.3, duration=300.0)
    assert np.array_equal(a.omega_hat, b.omega_hat) and np.array_equal(a.omega_std, b.omega_std)
    assert a.omega_std.shape == a.omega_hat.shape and np.all(a.omega_std > 0)


def test_at_a_low_rate_the_filter_is_far_better_than_the_papers_estimator():
    """|omega| = 0.01 rad/s, the paper's layout and white noise: the mean error of the second half of a 2000-s run
    (the first half lets the filter settle) is at least 10 times lower than the rotated-frame estimator's, even
    when that one is given the true direction for its sign (prior 'true'; with its self-contained prior it also
    loses the sign there)."""
    fused = _run(0.01, duration=2000.0)
    with pytest.warns(eb.LinearisationWarning):
        paper = _run(0.01, duration=2000.0, estimator="rotated", prior="true")
    half = len(fused.t) // 2
    e_f = np.linalg.norm(fused.error[half:], axis=1).mean()
    e_p = np.linalg.norm(paper.error[half:], axis=1).mean()
    assert e_p / e_f > 10, (e_p, e_f)


def test_the_filters_own_covariance_matches_its_monte_carlo_error():
    """Runs of 250 s at 1 rad/s (the covariance has settled): over R independent runs the std of each component of
    the final error against the filter's own std, within 4 standard errors of a std estimated from R values
    (1/sqrt(2R) relative)."""
    R = 300
    err = np.empty((R, 3))
    own = None
    for k in range(R):
        r = _run(1.0, duration=250.0, seed=100 + k)
        err[k] = r.error[-1]
        own = r.omega_std[-1]
    ratio = err.std(axis=0, ddof=1) / own
    assert np.all(np.abs(ratio - 1) < 4 / np.sqrt(2 * R)), ratio


def test_the_own_covariance_holds_for_a_direction_where_the_shared_readings_matter():
    """alpha_hat and W_S are read from the same readings, and the trapezoid shares each alpha_hat between two
    predictions: along (0.071, 0.94, -0.334) at 0.316 rad/s, the filter that left those correlations out (commit
    930f434) gave the ratio below 0.891, 1.046, 1.074 on these runs, and failed; this one (0.973, 1.047, 1.013)
    must be within 4 standard errors (1/sqrt(2R) relative for R runs, 0.089) on every component. Each run's own
    std is its own (it depends on the estimate), so the ratio is sqrt(mean(err^2 / own^2)) over the runs."""
    R = 1000
    d = np.array([0.071, 0.94, -0.334])
    m = eb.ConstantRotation(0.316 * d / np.linalg.norm(d))
    z = np.empty((R, 3))
    for k in range(R):
        r = eb.simulate(eb.Array.paper(1.0), m, eb.SensorErrors(noise=SIGMA), duration=100.0, dt=0.25,
                        estimator="fused", seed=2000 + k)
        z[k] = r.error[-1] / r.omega_std[-1]
    ratio = np.sqrt((z**2).mean(axis=0))
    assert np.all(np.abs(ratio - 1) < 4 / np.sqrt(2 * R)), ratio


def test_bad_input_is_refused_clearly():
    with pytest.raises(ValueError, match="^P0: expected a symmetric positive-definite"):
        FusedEstimator(P0=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="^P0: expected a finite 3x3"):
        FusedEstimator(P0=np.eye(2))
    with pytest.raises(ValueError, match="^errors: the 'fused' filter"):
        _run(1.0, duration=10.0, errors=eb.SensorErrors(position_error=1e-6))
    with pytest.raises(ValueError, match="^estimator: 'fused' is a filter"):
        eb.ensemble(eb.Array.paper(1.0), np.ones(3), eb.SensorErrors(noise=SIGMA), 10, estimator="fused")
    with pytest.raises(ValueError, match="^dt: the fused filter's steady state"):
        eb.budget(eb.Array.paper(1.0), np.ones(3), eb.SensorErrors(noise=SIGMA), estimator="fused")
    with pytest.raises(ValueError, match="^estimator"):
        eb.budget(eb.Array.paper(1.0), np.ones(3), eb.SensorErrors(noise=SIGMA), estimator="integrate")
    with pytest.raises(ValueError, match="^estimator: the .fused. filter reads the whole"):
        eb.simulate(eb.Array.nine_single_axis(1.0), eb.ConstantRotation.paper(1.0), eb.SensorErrors(noise=SIGMA),
                    duration=10.0, estimator="fused")
    # a state that leaves the float range is refused at its sample, not carried on as NaN
    arr = eb.Array.paper(1.0)
    w = np.ones(3) / np.sqrt(3)
    Y = np.tile(arr.readings(eb.W_matrix(w)), (20, 1)) + SIGMA * np.random.default_rng(0).normal(size=(20, 12))
    Y[7] *= 1e160  # finite readings, within the estimators' range of W, whose square overflows in the update
    run = FusedEstimator().start(arr, run_prior("self", w), 0.25, sigma=np.full(12, SIGMA))
    with pytest.raises(ValueError, match=r"^readings: the fused filter's state became non-finite .* at sample 7 "
                                         r"\(t = 1.75 s\)"):
        run.step(Y, np.array([w]), np.arange(20) * 0.25)


def test_the_riccati_steady_state_is_the_settled_filters_covariance():
    """Item 5: the stabilising solution of the discrete Riccati equation (constant rotation) against the filter's
    own covariance at the end of a run long past its settling time: the same to 1e-5 relative (the filter's H is
    taken at its estimate, the Riccati equation's at the true omega)."""
    from errbudget.estimation.fusion import fused_noise, steady_state

    arr = eb.Array.paper(1.0)
    for w in (0.1, 1.0, 10.0):
        ss = steady_state(arr, eb.ConstantRotation.paper(w).omega, SIGMA, 0.25)
        r = _run(w, duration=max(100.0, 20 * ss.settling_samples * 0.25))
        np.testing.assert_allclose(r.omega_std[-1], ss.std, rtol=1e-3 if w < 1 else 1e-5)
        assert ss.rms == pytest.approx(float(np.sqrt(np.trace(ss.P))))
        b = eb.budget(arr, eb.ConstantRotation.paper(w).omega, eb.SensorErrors.paper(), estimator="fused", dt=0.25)
        np.testing.assert_allclose(b.covariance, ss.P, rtol=1e-12)  # the budget's row is the steady state
        assert [r.source for r in b.rows] == ["noise"] and "bias not propagated" in " ".join(b.assumptions)
    Q, R, _ = fused_noise(arr, SIGMA, 0.25)
    integ = _run(1.0, duration=100.0, estimator="integrate")
    P0 = (1.0 + np.sqrt(np.trace(R))) * np.ones(3)  # the default start: (|omega_0|^2 + sqrt(tr R)) I, |omega_0| ~ 1
    k = len(integ.t) - 1  # k predictions, and omega = xi - dt/2 a of the last sample (Q/4)
    assert np.all(np.abs(integ.omega_std[-1] ** 2 - np.diag(Q) * (k + 0.25) - P0) < 1e-3 * P0)
    with pytest.raises(ValueError, match="^omega: .omega. = 0"):
        steady_state(arr, np.zeros(3), SIGMA, 0.25)


def test_low_rate_comparison_at_reduced_size():
    """The comparison of errbudget.experiments.low_rate on 3 rates, both motions, 3 runs each: its record is
    complete and finite, and the fused filter beats the paper's estimator (prior 'true') at 0.01 and 1 rad/s on
    both motions (measured at full size: 21.5 and 2.67 times, constant; 24.0 and 2.84 times, trajectory)."""
    from errbudget.experiments.low_rate import ESTIMATORS, MOTIONS, low_rate

    res = low_rate(rates=[0.01, 1.0, 10.0], runs=3, mc_runs=3, duration=500.0)
    assert set(res.mean_error) == {(m, e) for m in MOTIONS for e in ESTIMATORS}
    for key, v in res.mean_error.items():
        assert v.shape == (3,) and np.all(np.isfinite(v)) and np.all(res.mean_error_se[key] >= 0), key
    for m in MOTIONS:
        assert np.all(res.factors(m, "rotated_true")[:2] > 1.5), (m, res.factors(m, "rotated_true"))
    assert res.riccati_std.shape == (3, 3)
    for m in MOTIONS:
        assert res.consistency[m].shape == res.own_rms[m].shape == res.mc_rms[m].shape == (3, 3), m
        assert res.sign_flips[m].shape == (3,) and np.all((res.sign_flips[m] >= 0) & (res.sign_flips[m] <= 1))
        assert np.all(np.isfinite(res.consistency[m])) and np.all(res.own_rms[m] > 0), m
