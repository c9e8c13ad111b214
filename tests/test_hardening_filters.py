"""Hardening II (issue 24): the filters' steady state, budget and constructors at the edges of their inputs.

Each test is a root cause the fuzz run of main found (``benchmarks/fuzz.py``, /work/notes/fuzz1_failures.txt): a
bare numpy/scipy error, an overflow warning before the clean error, or a non-finite input accepted. Every error
must be a ValueError/TypeError whose message starts with the name of the parameter at fault.
"""
import re
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation.fusion import steady_state
from errbudget.estimation.protocol import FusedEstimator, IntegrateEstimator

PAPER = eb.Array.paper(1.0)
SIGMA = 7.6e-5 / np.sqrt(3)


def _clean(call, exc, *names):
    """``call()`` raises ``exc`` whose message starts with one of ``names`` (``name:``), with no warning at all."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(exc) as info:
            call()
    assert re.match(r"\s*([A-Za-z_]\w*)", str(info.value)).group(1) in names, str(info.value)
    return str(info.value)


# ------------------------------------------------------------------ steady_state: its inputs
def test_steady_state_refuses_what_is_not_an_array():
    _clean(lambda: steady_state(None, [0.0, 0.0, 1.0], 1e-9, 1.0), TypeError, "array")


def test_steady_state_names_sigma_of_the_wrong_length_with_the_length_expected():
    msg = _clean(lambda: steady_state(eb.Array.tetrahedron(1.0), [0.0, 0.707107, 0.707107], np.ones(5), 1.0),
                 ValueError, "sigma")
    assert str(eb.Array.tetrahedron(1.0).n_elements) in msg


@pytest.mark.parametrize("sigma", [1j, float("nan"), float("inf"), 0.0, -1e-5, "x"])
def test_steady_state_refuses_complex_non_finite_or_non_positive_sigma(sigma):
    _clean(lambda: steady_state(PAPER, [0.0, 2.60106, 2.60106], sigma, 1.0), (TypeError, ValueError), "sigma")


@pytest.mark.parametrize("dt", [1e-300, 5e-324, 1e300, float("nan"), 0.0])
def test_steady_state_refuses_a_sample_interval_beyond_the_noise_models_range(dt):
    _clean(lambda: steady_state(PAPER, [1e-12, 0.0, 0.0], 1e-5, dt), ValueError, "dt")


# ------------------------------------------------------------------ steady_state: extreme but accepted inputs
def test_the_steady_state_does_not_depend_on_the_noises_scale():
    """The Riccati equation is invariant to scaling its covariances by a common factor: the steady state at white
    noise 1e-140 or 1e140 (whose squares are far from the unit of the solver) is the one at 1e-5, scaled. At
    1e-300 its covariance (~1e-605 (rad/s)^2) is below the float range, refused (was scipy's "Reordering of (A, B)
    failed")."""
    w = [0.0, -2.23872, 0.0]
    ref = steady_state(PAPER, w, 1e-5, 0.00309417)
    msg = _clean(lambda: steady_state(PAPER, w, 1e-300, 0.00309417), ValueError, "omega")
    assert "float64" in msg
    for s in (1e-140, 1e-30, 1e100, 1e140):
        ss = steady_state(PAPER, w, s, 0.00309417)
        np.testing.assert_allclose(ss.std, ref.std * (s / 1e-5), rtol=1e-6)
        assert ss.settling_samples == pytest.approx(ref.settling_samples, rel=1e-6)


def test_budget_fused_at_tiny_noise_is_the_scaled_steady_state_or_a_clean_error():
    b = eb.budget(PAPER, [0.0, -2.23872, 0.0], eb.SensorErrors(noise=1e-120), estimator="fused", dt=0.00309417)
    ref = eb.budget(PAPER, [0.0, -2.23872, 0.0], eb.SensorErrors(noise=1e-5), estimator="fused", dt=0.00309417)
    np.testing.assert_allclose(b.rows[0].rms_norm, ref.rows[0].rms_norm * 1e-115, rtol=1e-6)
    msg = _clean(lambda: eb.budget(PAPER, [0.0, -2.23872, 0.0], eb.SensorErrors(noise=1e-300), estimator="fused",
                                   dt=0.00309417), ValueError, "omega", "errors")
    assert "errors" in msg.split(":")[0] and "float64" in msg


@pytest.mark.parametrize("omega,sigma,dt", [
    ([1e-12, 0.0, 0.0], 1e-8, 1e-12),  # settling beyond float64: the pencil's eigenvalues on the unit circle
    ([1e-12, 0.0, 0.0], 1e-300, 1e-12),  # (was LinAlgError: Singular matrix)
    ([0.57735] * 3, 1e-9, 1e-12),  # (was RuntimeWarning: invalid value encountered in cast)
    ([1e9, 0.0, 0.0], 1e-5, 0.25),  # R_e singular in float64 (its angular-acceleration part ~ |omega|^2)
    ([1e200, 0.0, 0.0], 1e-5, 0.25),  # R_e overflows
])
def test_a_steady_state_beyond_float64_is_refused_naming_the_parameters(omega, sigma, dt):
    arr = eb.Array.octahedron(1.0)
    sig = np.full(arr.n_elements, sigma)
    msg = _clean(lambda: steady_state(arr, omega, sig, dt), ValueError, "omega", "sigma", "dt")
    assert "float64" in msg


def test_budget_fused_beyond_float64_names_errors_or_dt_or_omega():
    msg = _clean(lambda: eb.budget(eb.Array.cube(1.0), [1e-12, 0.0, 0.0], eb.SensorErrors(noise=1e-8),
                                   estimator="fused", dt=1e-12), ValueError, "omega", "errors", "dt")
    assert "float64" in msg
    _clean(lambda: eb.budget(eb.Array.cube(1.0), [1e-12, 0.0, 0.0], eb.SensorErrors(noise=1e-8), estimator="fused",
                             dt=1e-300, duration=1e300), ValueError, "dt")


@pytest.mark.parametrize("duration", [float("nan"), float("inf"), -1.0, 0.0, "x"])
def test_budget_fused_refuses_a_bad_duration(duration):
    _clean(lambda: eb.budget(PAPER, [0.5, 0.5, 0.5], eb.SensorErrors(noise=SIGMA), estimator="fused", dt=0.25,
                             duration=duration), (TypeError, ValueError), "duration")


def test_budget_fused_refuses_a_non_finite_alpha():
    _clean(lambda: eb.budget(PAPER, [0.5, 0.5, 0.5], eb.SensorErrors(noise=SIGMA), alpha=[0.0, float("nan"), 0.0],
                             estimator="fused", dt=0.25), ValueError, "alpha")


# ------------------------------------------------------------------ the constructors
@pytest.mark.parametrize("cls", [FusedEstimator, IntegrateEstimator])
def test_a_huge_p0_is_refused_without_an_overflow_warning(cls):
    msg = _clean(lambda: cls(P0=1e300 * np.ones((3, 3))), ValueError, "P0")
    assert "positive-definite" in msg
    _clean(lambda: cls(P0=np.diag([-1e300, 1.0, 1e300])), ValueError, "P0")
    cls(P0=np.diag([1e-200, 1.0, 1e300]))  # accepted, silently


@pytest.mark.parametrize("cls", [FusedEstimator, IntegrateEstimator])
def test_a_complex_p0_is_refused_naming_p0(cls):
    _clean(lambda: cls(P0=np.eye(3, dtype=complex)), TypeError, "P0")
    _clean(lambda: cls(P0=np.eye(3) + 0j), TypeError, "P0")


# ------------------------------------------------------------------ the hybrid's start
def test_hybrid_with_a_gyro_of_huge_white_noise_ends_in_a_clean_error():
    """arw = 1e20 rad/sqrt(s): the first gyro reading is ~1e20 rad/s, where the array's R_e is singular; the start
    solved with it (a bare LinAlgError: Singular matrix)."""
    def run():
        eb.simulate(eb.Array.octahedron(3.2677), eb.ConstantRotation([0.0, -3.2677, 0.0]),
                    errors=eb.SensorErrors(noise_density=0.000301846), duration=13.5356, dt=0.25066,
                    estimator="hybrid", prior=eb.Gyroscope(arw=1e20, rate_random_walk=7.51159e-08,
                                                           drift=1.86983e-10, bias=0.0001), seed=7, progress=False)
    msg = _clean(run, ValueError, "prior")
    assert "gyroscope" in msg


def test_a_steady_state_at_a_subnormal_rate_is_refused_without_scipys_warning():
    """|omega| = 5e-324 per component: scipy's QZ iteration failed with a LinAlgWarning before its error."""
    msg = _clean(lambda: steady_state(PAPER, [5e-324] * 3, 1e-9, 1.0), ValueError, "omega")
    assert "float64" in msg


def test_hybrid_refuses_a_turn_on_bias_whose_variance_leaves_no_float_range():
    """turn_on_bias = 1e300: its square overflowed (OverflowError in the start); 1e200 ended in an error naming
    'readings'. 1e150 runs."""
    from errbudget.estimation.protocol import TURN_ON_BIAS_MAX, HybridEstimator

    for t in (1e300, 1e200, 1.01 * TURN_ON_BIAS_MAX):
        _clean(lambda: HybridEstimator(turn_on_bias=t), ValueError, "turn_on_bias")
    r = eb.simulate(PAPER, eb.ConstantRotation.paper(1.0), errors=eb.SensorErrors(noise=1e-8), duration=20.0, dt=0.5,
                    estimator=HybridEstimator(turn_on_bias=TURN_ON_BIAS_MAX),
                    prior=eb.Gyroscope(arw=1e-7, bias_instability=2.6e-4, rate_random_walk=1e-10), seed=2,
                    progress=False)
    assert np.all(np.isfinite(r.omega_hat)) and np.max(np.abs(r.error)) < 1e-5


@pytest.mark.parametrize("arw", [5e-324, 1e-170])
def test_hybrid_refuses_a_gyro_whose_white_noise_has_no_float_variance(arw):
    """arw = 5e-324: its variance per sample underflowed to 0, and the run ended in an error naming 'readings'."""
    def run():
        eb.simulate(PAPER, eb.ConstantRotation([0.0, -6e-07, 8e-07]), errors=eb.SensorErrors(noise=1e-08),
                    duration=1.0, dt=1.0, estimator="hybrid", prior=eb.Gyroscope(arw=arw), seed=1397, progress=False)
    _clean(run, ValueError, "prior")


def test_budget_fused_at_a_rate_of_1e154_names_omega():
    """R_e's entries near 1e308: numpy's eigvalsh did not converge (a bare LinAlgError in noise_condition)."""
    _clean(lambda: eb.budget(eb.Array.paper(0.0356754), [1e154] * 3,
                             eb.SensorErrors(noise_density="0.0157152 ug/Hz^(1/2)"), estimator=FusedEstimator(),
                             dt=0.0356754), ValueError, "omega")
