"""Tolerances and the usable window at a stated averaging time, not at one sample.

The report judges them on W averaged over ``averaging`` seconds before the inversion
(experiments.assessment.averaged: the white noise per element N / sqrt(tau), the systematic errors
kept). The check that does not share that model: simulated runs at two sample rates whose least-squares
W is averaged over non-overlapping blocks of tau and inverted, block by block. The mean of |e|^2 over
the blocks is compared with the budget of ``averaged`` errors (random part plus the systematic offset);
its standard error comes from the blocks' spread (fixed seeds), and the tolerance is 4 of them.
"""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation.w_estimators import estimate
from errbudget.experiments.assessment import assess, averaged

CUBE = eb.Array.cube(0.05 * 3**0.5)
AXES = np.random.default_rng(5).normal(size=(8, 3))
ERRORS = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", misalignment=1e-2, misalignment_axes=AXES)
TAU = 1.0


def test_averaged_noise_is_the_density_over_sqrt_tau():
    e = averaged(ERRORS, CUBE, 0.005, TAU)
    np.testing.assert_allclose(e.noise, 60e-6 * 9.80665 / np.sqrt(TAU), rtol=1e-12)
    per = eb.SensorErrors(noise=1e-3)
    np.testing.assert_allclose(averaged(per, CUBE, 0.01, 4.0).noise, 1e-3 * np.sqrt(0.01 / 4.0), rtol=1e-12)
    assert averaged(ERRORS, CUBE, 0.005, TAU).misalignment == ERRORS.misalignment
    with pytest.raises(ValueError, match="tau"):
        averaged(ERRORS, CUBE, 0.01, 0.001)


@pytest.mark.parametrize("dt", [0.005, 0.0005])
def test_block_averaged_runs_against_the_averaged_budget(dt):
    m = eb.ConstantRotation.paper(1.0)
    w = m.omega
    b = eb.budget(CUBE, w, averaged(ERRORS, CUBE, dt, TAU), dt=TAU)
    expected = float(np.trace(b.random_covariance) + b.offset @ b.offset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)  # one sample at 0.5 ms errs by 24 % of |omega|
        r = eb.simulate(CUBE, m, ERRORS, duration=300.0, dt=dt, seed=9, prior="true", keep_W=True)
    k = int(round(TAU / dt))
    n = len(r.W_hat) // k
    Wb = r.W_hat[: n * k].reshape(n, k, 3, 3).mean(axis=1)
    e = estimate(Wb, np.broadcast_to(w, (n, 3)))[0] - w
    q = np.sum(e**2, axis=1)
    assert abs(q.mean() - expected) < 4 * q.std(ddof=1) / np.sqrt(n)
    # the noise and the systematic offset both matter here: neither is below a fifth of the total
    assert 0.2 < float(b.offset @ b.offset) / expected < 0.8


def test_report_figures_do_not_depend_on_the_sample_rate():
    """The same sensors at 200 Hz and 2 kHz, the same averaging time: the same window and tolerances (the
    numbers come from the same averaged errors and the same seeds), though one sample's error differs by
    sqrt(10)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a, b = (assess(CUBE, eb.ConstantRotation.paper(1.0), ERRORS.replace(misalignment_axes="random"), duration=50.0,
                       dt=dt, members=200, optimise=False) for dt in (0.005, 0.0005))
    assert a.settings["averaging"] == b.settings["averaging"] == 1.0
    assert a.window.linear_below == b.window.linear_below
    for ta, tb in zip(a.tolerances, b.tolerances):
        assert ta.sizes == tb.sizes and ta.mc_growth == tb.mc_growth
    assert b.budget.total_rms > 3 * a.budget.total_rms  # one sample: sqrt(10) times the noise
