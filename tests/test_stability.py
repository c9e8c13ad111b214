"""Datasheet figures from series of known white noise and ramp; the streamed stability run."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.allan import oadev
from errbudget.analysis.stability import (LineFit, angle_random_walk, bias_instability, datasheet, drift_from_allan,
                                 drift_from_fit, stability_run)

TAU0 = 0.25


def _white_ramp(n, sigma, R, seed):
    t = np.arange(n) * TAU0
    y = sigma * np.random.default_rng(seed).standard_normal((n, 3)) + R * t[:, None]
    return t, y


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_arw_of_white_noise(seed):
    """White rate noise sigma per sample: N = sigma sqrt(tau0) per component, sqrt(3) times that in total.

    The estimate is dominated by the first point, whose relative standard error is
    1/sqrt(2 edf) (edf ~ 1.5 n at m = 1): 5 of those is the tolerance.
    """
    n, sigma = 400_000, 1e-4
    t, y = _white_ramp(n, sigma, 0.0, seed)
    a = oadev(y, TAU0)
    N, taus = angle_random_walk(a)
    rel = 1 / np.sqrt(2 * a.edf()[0])
    assert N == pytest.approx(np.sqrt(3) * sigma * np.sqrt(TAU0), rel=5 * rel)
    assert taus[1] > 100 * TAU0  # the whole curve is white: a long region


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_drift_of_white_plus_ramp(seed):
    """y = sigma z + R t per component: the line fit recovers R within 5 standard errors
    (sigma / sqrt(sum (t - tbar)^2), exact for white residuals), the Allan ramp fit within
    5 of its own standard errors; both give |R| = sqrt(3) R for the total."""
    n, sigma, R = 400_000, 1e-4, 2e-10
    t, y = _white_ramp(n, sigma, R, seed)
    b, be = drift_from_fit(t, y)
    se = sigma / np.sqrt(np.sum((t - t.mean()) ** 2))
    np.testing.assert_allclose(be, se, rtol=0.01)
    assert np.all(np.abs(b - R) < 5 * se)
    a = oadev(y, TAU0)
    Rt, Rt_err, region = drift_from_allan(a)
    assert abs(Rt - np.sqrt(3) * R) < 5 * Rt_err
    assert Rt_err < 0.3 * Rt  # and the ramp is resolved
    smin, tmin, B = bias_instability(a)
    assert region[0] == tmin and smin == a.total.min()
    assert B == pytest.approx(smin / 0.664, rel=1e-3)


def test_line_fit_streams_like_polyfit():
    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0, 1e4, 5000))
    e = rng.normal(size=(5000, 3)) + 1e-3 * t[:, None]
    fit = LineFit(3)
    for idx in np.array_split(np.arange(5000), 9):
        fit.update(t[idx], e[idx])
    b, be = fit.slope()
    for c in range(3):
        p, cov = np.polyfit(t, e[:, c], 1, cov="unscaled")
        resid = e[:, c] - np.polyval(p, t)
        np.testing.assert_allclose(b[c], p[0], rtol=1e-10)
        np.testing.assert_allclose(be[c], np.sqrt(cov[0, 0] * resid @ resid / (5000 - 2)), rtol=1e-8)
    assert fit.mean_norm == pytest.approx(np.linalg.norm(e, axis=1).mean(), rel=1e-12)


def test_stability_run_reduced_fig3a():
    """Paper layout, omega = 5 (1,1,1)/sqrt(3), paper sensors, T = 2e5 s (reduced from 2e6).

    The drift from the line fit agrees with the first-order drift of the worst axis,
    sqrt(3) beta_dot / (l w) (tests/test_simulate.py), within 5 of its standard errors;
    the white level is the scaling-law noise: N = 8.06e-6 rad/s/sqrt(Hz) for
    cov(dw) = (3 sigma^2/(2 w^2 l^2)) (I - J/4) (DESIGN scaling; 0.5 % tolerance:
    ~5 relative standard errors of the first Allan point with 8e5 samples).
    """
    w = 5.0
    run = stability_run(eb.Array.paper(1.0), eb.ConstantRotation.paper(w), eb.SensorErrors.paper(), 2e5, TAU0,
                        prior="self", seed=3)
    sheet = run.sheet
    expect = np.sqrt(3) * 5.9e-7 / w  # rad/s/day
    assert abs(sheet.drift_fit_per_day - expect) < 5 * sheet.drift_fit_err_per_day
    sigma = 7.6e-5 / np.sqrt(3)
    N = np.sqrt(3 * sigma**2 / (2 * w**2) * 2.25 * TAU0)  # trace of (I - J/4) = 2.25
    assert sheet.arw == pytest.approx(N, rel=5e-3)
    # the same through the whole-array route
    r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(w), eb.SensorErrors.paper(), 2e5, TAU0,
                    prior="self", seed=3)
    np.testing.assert_allclose(run.adev.dev, oadev(r.error, TAU0).dev, rtol=1e-10)
    assert run.mean_error_norm == pytest.approx(np.linalg.norm(r.error, axis=1).mean(), rel=1e-12)
    ds = datasheet(oadev(r.error, TAU0), drift_from_fit(r.t, r.error))
    assert ds.drift_fit_per_day == pytest.approx(sheet.drift_fit_per_day, rel=1e-9)


def test_bad_input():
    with pytest.raises(TypeError, match="adev"):
        angle_random_walk(np.ones(3))
    with pytest.raises(ValueError, match="at least 3"):
        LineFit(3).slope()


def test_stability_run_takes_a_phase_buffer_of_three_rows():
    """One row of phase per component of omega (refused before, which wanted 6): the same figures, bit for bit,
    as without a buffer, for a run long enough that its long factors are summed from the stored phase."""
    args = (eb.Array.paper(1.0), eb.ConstantRotation.paper(0.5), eb.SensorErrors.paper(), 70_000.0, 1.0)
    buf = np.full((3, 70_001), np.nan)
    a, b = stability_run(*args, phase_buffer=buf, seed=3), stability_run(*args, seed=3)
    assert np.any(2 * a.adev.m > 1 << 15) and not np.isnan(buf).any()
    np.testing.assert_array_equal(a.adev.dev, b.adev.dev)
    np.testing.assert_array_equal(a.adev.corr, b.adev.corr)
