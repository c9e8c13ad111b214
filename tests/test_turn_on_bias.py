"""The turn-on bias (bias repeatability): one source record, in every route.

The turn-on bias enters omega_hat linearly through d omega_hat / d y, so to first order the
error of omega_hat is exactly Gaussian over turn-ons: the ensemble's standard deviation of each
component has relative standard error 1/sqrt(2 (n - 1)), 0.50 % at n = 20000; the tolerance
(3 %) is 6 of them, with room for the second-order terms (the rms error is 1e-3 of |omega|).
"""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.compiled import compiled_for
from errbudget.analysis.simulation import static_errors
from errbudget.config import config_from_dict

CUBE = eb.Array.cube(0.05 * 3**0.5)  # eight triads on a 10 cm cube
U = np.ones(3) / np.sqrt(3)


def test_budget_row_against_ensemble():
    errs = eb.SensorErrors(turn_on_bias="20 ug")
    b = eb.budget(CUBE, 10 * U, errs)
    row = b.row("turn_on_bias")
    assert row.kind == "random" and "bias repeatability" in row.label
    n = 20000
    e = eb.ensemble(CUBE, 10 * U, errs, n, seed=4).error
    sd = e.std(axis=0, ddof=1)
    tol = 6 / np.sqrt(2 * (n - 1))
    np.testing.assert_allclose(sd, row.rms, rtol=tol)


def test_simulated_run_is_a_constant_offset_of_its_draw():
    """A noiseless run: the error is constant, equal to J b for the run's own draw b (to first order)."""
    errs = eb.SensorErrors(turn_on_bias="50 ug")
    motion = eb.ConstantRotation.paper(5.0)
    r = eb.simulate(CUBE, motion, errs, duration=5.0, dt=0.01, seed=7, prior="true")
    b = static_errors(CUBE, motion, errs, seed=7).turn_on_offsets
    assert b.shape == (CUBE.n_elements,) and np.std(b) > 0
    _, J = compiled_for(CUBE).jacobians(5.0 * U)
    expected = J["noise"] @ b
    np.testing.assert_allclose(r.error, np.broadcast_to(expected, r.error.shape), rtol=0, atol=1e-3 * np.abs(
        expected).max())
    r2 = eb.simulate(CUBE, motion, errs, duration=5.0, dt=0.01, seed=8, prior="true")
    assert not np.allclose(r2.error[-1], r.error[-1])  # another turn-on, another offset


def test_given_offsets_are_systematic_and_exact():
    offsets = np.linspace(-1e-4, 1e-4, CUBE.n_elements)
    errs = eb.SensorErrors(turn_on_bias=offsets)
    b = eb.budget(CUBE, 10 * U, errs)
    row = b.row("turn_on_bias")
    _, J = compiled_for(CUBE).jacobians(10 * U)
    assert row.kind == "systematic"
    np.testing.assert_allclose(row.offset, J["noise"] @ offsets, rtol=1e-12)
    r = eb.simulate(CUBE, eb.ConstantRotation(10 * U), errs, duration=1.0, dt=0.01, prior="true")
    np.testing.assert_allclose(r.error[-1], row.offset, rtol=1e-3)
    with pytest.raises(ValueError, match="turn_on_bias"):
        eb.budget(eb.Array.paper(1.0), U, errs)  # 24 offsets for a 12-element array


def test_alias_and_bad_values():
    a = eb.SensorErrors(bias_repeatability="1.2 mg")
    assert a.turn_on_bias == pytest.approx(1.2e-3 * 9.80665)
    with pytest.raises(ValueError, match="bias_repeatability"):
        eb.SensorErrors(bias_repeatability="1 mg", turn_on_bias="1 mg")
    with pytest.raises(ValueError, match="bias_repeatability"):
        eb.SensorErrors(bias_repeatability=[1e-3] * 24)
    with pytest.raises(ValueError, match="turn_on_bias"):
        eb.SensorErrors(turn_on_bias="-1 mg")
    with pytest.raises(ValueError, match="turn_on_bias"):
        eb.SensorErrors(turn_on_bias=[1e-3, np.nan])
    with pytest.warns(eb.ImplausibleInputWarning, match="turn_on_bias"):
        eb.SensorErrors(turn_on_bias=[0.0, -20.0])


def test_config_keys():
    base = {"array": {"layout": "cube", "radius": 0.05 * 3**0.5}}
    c = config_from_dict({**base, "sensors": {"bias_repeatability": "1.2 mg"}})
    assert c.errors.turn_on_bias == pytest.approx(1.2e-3 * 9.80665)
    c = config_from_dict({**base, "sensors": {"turn_on_bias": [1e-4] * 12 + ["-10 ug"] * 12}})
    np.testing.assert_allclose(c.errors.turn_on_bias, [1e-4] * 12 + [-10e-6 * 9.80665] * 12, rtol=1e-14)
    with pytest.raises(ValueError, match=r"config \[sensors\] bias_repeatability"):
        config_from_dict({**base, "sensors": {"bias_repeatability": "1 mg", "turn_on_bias": "1 mg"}})
    with pytest.raises(ValueError, match=r"config \[sensors\] turn_on_bias: expected one rms or 24"):
        config_from_dict({**base, "sensors": {"turn_on_bias": [1e-4] * 3}})
