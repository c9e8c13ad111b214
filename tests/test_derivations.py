"""Every derivation in derivations/ verified, and the symbolic results against independent routes."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import errbudget as eb
from errbudget import symbolic as S

DERIV = Path(__file__).resolve().parents[1] / "derivations"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, DERIV / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_d1_kinematics():
    out = _load("d1_kinematics").main(verbose=False)
    for key in ("ours", "paper", "symmetric"):
        assert out[key] == sp.zeros(*out[key].shape), key


def test_d2_least_squares():
    out = _load("d2_least_squares").main(verbose=False)
    for key in ("exact", "columns", "exact5"):
        assert out[key] == sp.zeros(*out[key].shape), key


@pytest.mark.parametrize("omega", [(sp.Rational(3, 10), sp.Rational(-1, 5), sp.Rational(1, 2)),
                                   (sp.Rational(-1, 2), sp.Rational(-1, 3), sp.Rational(1, 5))])
def test_d3_estimators(omega):
    out = _load("d3_estimators").main(verbose=False, omega=omega)
    assert all(out.values()), out


def test_d4_paper_layout():
    out = _load("d4_paper_layout").main(verbose=False)
    assert out["covariance"] == sp.zeros(3, 3)
    assert out["c_numeric_vs_closed"] < 1e-10


def test_paper_constant_against_monte_carlo():
    """Closed-form c (0.96431) against the Monte-Carlo constant of the core issue:
    mean ||omega_hat - omega|| l |omega| / 7.6e-5 at w = 5 rad/s, l = 1 m, 4e5 samples;
    tolerance 4 standard errors of that mean."""
    r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(5.0), eb.SensorErrors.paper(bias=False),
                    duration=1e5, prior="self", seed=21)
    x = np.linalg.norm(r.error, axis=1) * 5.0 / 7.6e-5
    c = float(S.paper_constant_c())
    assert c == pytest.approx(0.9643126, abs=1e-7)
    assert abs(x.mean() - c) < 4 * x.std() / np.sqrt(len(x))


def test_paper_position_and_misalignment_closed_forms_against_ensemble():
    """rms of the first-order terms (symbolic closed forms) against the Monte Carlo over
    independent realisations (no noise, random directions/axes), 20000 members: the rms
    of a sum of 12 uniform-direction terms has a relative standard error below 1 %."""
    w = 2.0
    om = w * np.ones(3) / np.sqrt(3)
    arr = eb.Array.paper(0.5)
    dr = 1e-6
    e = eb.ensemble(arr, om, eb.SensorErrors(position_error=dr), 20000, seed=1)
    rms = np.sqrt(np.mean(np.sum(e.error**2, axis=1)))
    expr, (sdr, sw, sl) = S.paper_position_rms()
    assert rms == pytest.approx(float(expr.subs({sdr: dr, sw: w, sl: 0.5})), rel=0.03)
    for g in (0.0, 9.81):
        th = 1e-6
        err = eb.SensorErrors(misalignment=th, specific_force=[0, 0, g])
        e = eb.ensemble(arr, om, err, 20000, seed=2)
        rms = np.sqrt(np.mean(np.sum(e.error**2, axis=1)))
        expr, (sth, sw, sl, sg) = S.paper_misalignment_rms()
        assert rms == pytest.approx(float(expr.subs({sth: th, sw: w, sl: 0.5, sg: g})), rel=0.03)
