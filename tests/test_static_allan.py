"""Static errors in the Allan budget: constant offsets, and periodic terms where they multiply gravity.

A static error v (misalignment, scale factor) reads ``J_v(s(t)) v`` with the specific force
``s(t) = -g_b(t)``; gravity turns in the body frame at a constant rotation, so the error of omega_hat
is a constant plus a sinusoid at |omega|. References:

- the unit sinusoid's Allan variance (errbudget.model.noise.Periodic) against allantools' oadev of a
  sampled sinusoid (an independent implementation): equal to 1e-3 over 2000 periods;
- the budget for one run's draw (``seed=``) against that noiseless simulated run (the simulator turns
  gravity sample by sample, no closed form): equal to the second-order terms, 2e-4 measured at 10 rad/s
  with 1e-3 rad and 1e-3 rms (tolerance 1e-3);
- the expectation over the random draw (the design's budget, through the sources' budget rows) against
  the mean of the budgets of 300 draws: a Monte Carlo whose tolerance is 4 standard errors of that mean.
"""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.allan_budget import AllanMismatchWarning, compare_with_run
from errbudget.model.noise import Periodic

CUBE = eb.Array.cube(0.05 * 3**0.5)  # eight triads on a 10 cm cube
G = [0.0, 0.0, -9.80665]
DT = 0.005
STATIC = dict(misalignment=1e-3, scale_factor=1e-3, turn_on_bias="0.1 mg", gravity=G)


@pytest.mark.parametrize("dt", [None, 0.01])
def test_periodic_closed_form_against_allantools(dt):
    allantools = pytest.importorskip("allantools")
    w, step = 1.3, 0.01
    y = Periodic(w).sample(1.0, step, 1_000_000, np.random.default_rng(0))[:, 0]  # 2070 periods
    taus = step * np.array([1, 3, 10, 40, 100, 200, 300, 500, 1000, 3000])
    _, dev, _, _ = allantools.oadev(y, rate=1 / step, data_type="freq", taus=taus)
    ref = np.sqrt(Periodic(w).avar(taus, step if dt else None))
    if dt is None:  # the continuous form: its O((w dt)^2) difference from the samples is below 1e-3 here
        assert w * step < 0.02
    np.testing.assert_allclose(dev, ref, rtol=1e-3)


def test_periodic_envelope_has_no_notch():
    p = Periodic(2 * np.pi)  # period 1 s
    tau = np.array([1.0, 2.0, 3.0])
    assert np.all(p.avar(tau) < 1e-25)  # the exact curve's zeros at whole periods
    np.testing.assert_allclose(p.envelope(tau), 1.0 / (np.pi * tau) ** 2, rtol=1e-12)
    t = np.geomspace(0.01, 0.25, 20)  # below the first half period the envelope is the curve
    np.testing.assert_allclose(p.envelope(t), p.avar(t), rtol=1e-12)


def _noiseless_run(w, seed, errors):
    m = eb.ConstantRotation.paper(w)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(CUBE, m, errors, duration=400.0, dt=DT, seed=seed, prior="true")
    return m, r


def test_the_run_draw_against_the_simulator():
    errs = eb.SensorErrors(**STATIC)
    m, r = _noiseless_run(10.0, 3, errs)
    taus = DT * np.array([1, 4, 16, 64, 256, 1024])
    measured = np.asarray(eb.oadev(r.error, DT, taus).total)
    ab = eb.allan_budget(CUBE, errs, m.omega, dt=DT, seed=3)
    assert ab.keys() == ["static:periodic"]
    np.testing.assert_allclose(measured, ab.adev(taus)[0], rtol=1e-3)
    ds = ab.datasheet(0, which="total")
    np.testing.assert_allclose(ds.constant_bias, np.linalg.norm(r.error.mean(axis=0)), rtol=1e-3)
    # the run's Allan deviation is 20x and more the gravity-free one at 0.16 s: not a constant offset
    _, r0 = _noiseless_run(10.0, 3, eb.SensorErrors(**{**STATIC, "gravity": None}))
    free = np.asarray(eb.oadev(r0.error, DT, taus).total)
    assert measured[3] > 20 * max(free[3], 1e-300)


def test_trajectory_route_turns_gravity_too():
    errs = eb.SensorErrors(**STATIC)
    m = eb.ConstantRotation.paper(10.0)
    ta = eb.trajectory_allan(CUBE, m, errs, 100.0, dt=DT, seed=3)
    ab = eb.allan_budget(CUBE, errs, m.omega, dt=DT, seed=3)
    k = ta.tau <= 10.0
    np.testing.assert_allclose(np.sqrt(ta.expected("total"))[k], ab.adev(ta.tau[k])[0], rtol=1e-3)


def test_expectation_against_the_mean_of_draws():
    errs = eb.SensorErrors(misalignment=1e-3, scale_factor=1e-3, gravity=G)
    w = eb.ConstantRotation.paper(10.0).omega
    design = eb.allan_budget(CUBE, errs, w, dt=DT, n_directions=1)
    per = {t.key: t.matrix[0] for t in design.terms}
    g_exp = per["misalignment:periodic"] + per["scale_factor:periodic"]
    draws = np.array([eb.allan_budget(CUBE, errs, w, dt=DT, n_directions=1, seed=s).terms[0].matrix[0]
                      for s in range(300)])
    mean, se = draws.mean(axis=0), draws.std(axis=0, ddof=1) / np.sqrt(len(draws))
    d = np.diag_indices(3)
    assert np.all(np.abs(mean[d] - g_exp[d]) < 4 * se[d])
    off = design.datasheet(0, which="total").constant_bias ** 2
    offs = [eb.allan_budget(CUBE, errs, w, dt=DT, n_directions=1, seed=s).datasheet(0, which="total").constant_bias ** 2
            for s in range(300)]
    assert abs(np.mean(offs) - off) < 4 * np.std(offs, ddof=1) / np.sqrt(len(offs))


def test_a_mismatch_is_a_warning():
    """A run with gravity against a budget without it: the periodic terms are missing and compare_with_run warns;
    against the budget of its own draw it does not."""
    errs = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", **STATIC)
    m = eb.ConstantRotation.paper(10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(CUBE, m, errs, duration=200.0, dt=DT, seed=2, prior="true")
    a = eb.oadev(r.error, DT)
    with pytest.warns(AllanMismatchWarning, match="outside the analytic budget"):
        c = compare_with_run(eb.allan_budget(CUBE, errs.replace(gravity=None), m.omega, dt=DT), a)
    assert c.n_outside > 3
    with warnings.catch_warnings():
        warnings.simplefilter("error", AllanMismatchWarning)
        c = compare_with_run(eb.allan_budget(CUBE, errs, m.omega, dt=DT, seed=2), a)


def test_datasheet_validity():
    """One sample errs by 7.65 |omega| at 0.1 rad/s, 7.6 % at 1 rad/s, 0.08 % at 10 rad/s (white noise)."""
    errs = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", bias_instability="20 ug")
    with pytest.warns(eb.LinearisationWarning):
        ab = eb.allan_budget(CUBE, errs, rates=[0.1, 1.0, 10.0], dt=DT)
    sheets = [ab.datasheet(i) for i in range(3)]
    assert [s.validity for s in sheets] == ["invalid", "doubtful", "valid"]
    np.testing.assert_allclose([s.sample_error for s in sheets], ab.sample_rms() / ab.rates, rtol=1e-12)
    text = eb.datasheet_text(ab, sheets, errs)
    assert "at |omega| = 0.1 rad/s: [INVALID" in text and "at |omega| = 1 rad/s: [DOUBTFUL" in text
    assert "at |omega| = 10 rad/s:\n" in text


def test_datasheet_static_figures():
    errs = eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", bias_instability="20 ug", **STATIC)
    with pytest.warns(eb.LinearisationWarning):  # at 1 rad/s the static offsets make one sample err by 11 %
        ab = eb.allan_budget(CUBE, errs, rates=[1.0, 10.0], dt=DT)
    sheets = [ab.datasheet(i) for i in range(2)]
    assert [s.validity for s in sheets] == ["invalid", "valid"]
    s10 = sheets[1]
    assert [k for k, _, _ in s10.periodic] == ["misalignment:periodic", "scale_factor:periodic"]
    assert s10.periodic[0][2] == pytest.approx(10.0 / (2 * np.pi))
    assert set(s10.offsets) == {"misalignment", "scale_factor", "turn_on_bias"}
    text = eb.datasheet_text(ab, sheets, errs)
    assert "constant (turn-on) bias" in text and "periodic (misalignment)" in text
    assert "sinusoids at |omega|/(2 pi)" in text
