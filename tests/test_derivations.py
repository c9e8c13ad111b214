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


@pytest.fixture(scope="module")
def d1():
    return _load("d1_kinematics").main(verbose=False)


@pytest.mark.parametrize("key", ["orthogonal", "antisymmetric", "ours", "paper_minus", "world", "accelerometers"])
def test_d1_kinematics_rodrigues(d1, key):
    """R(t) by Rodrigues' formula of a symbolic phi(t), differentiated by SymPy; each identity
    (R^T R = I, R^T R' antisymmetric, R^T R'' = W(omega, alpha) = W_paper(-omega, -alpha),
    R'' R^T = W(R omega, R alpha), a1 - a2 = W (r1 - r2)) at random rational points, 50 digits."""
    assert d1["n_points"] >= 3
    assert d1[key] < 1e-40, (key, d1[key])


def test_d1_kinematics_discriminates(d1):
    """The paper's W with omega of our sign (not -omega) is wrong by 2 [alpha]x: the check sees it."""
    assert d1["paper_same_sign"] > 1e-3


def test_d1_paper_vs_ours_symbolic(d1):
    for key in ("paper", "symmetric"):
        assert d1[key] == sp.zeros(*d1[key].shape), key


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
    mod = _load("d4_paper_layout")
    out = mod.main(verbose=False)
    assert out["covariance"] == sp.zeros(3, 3)
    assert out["covariance_stated"] == sp.zeros(3, 3)
    assert out["covariance_eigenvalues"] == {sp.Rational(1, 4): 1, sp.Integer(1): 2}
    assert out["c_numeric_vs_closed"] < 1e-10
    assert out["c_formula_vs_stated"] and out["c_library_vs_stated"]
    assert float(out["c"]) == pytest.approx(0.96431, abs=5e-6)
    # the rms closed forms, exactly: library and the derivation from the readings, against the stated forms
    dr, w, l, th, g = mod.dr, mod.w, mod.l, mod.theta, mod.g
    pos = sp.sqrt(14) / 4 * w * dr / l
    mis = th * sp.sqrt(12 * g**2 + 4 * g * l * w**2 + 2 * l**2 * w**4) / (4 * l * w)
    for key, ref in (("position_rms", pos), ("position_rms_readings", pos),
                     ("misalignment_rms", mis), ("misalignment_rms_readings", mis)):
        assert sp.simplify(out[key] ** 2 - ref**2) == 0, key
    assert sp.simplify(out["misalignment_rms"].subs(g, 0) - sp.sqrt(2) / 4 * w * th) == 0
    for key in ("position_library_vs_stated", "position_readings_vs_stated", "misalignment_library_vs_stated",
                "misalignment_readings_vs_stated", "misalignment_no_gravity", "misalignment_gravity_limit"):
        assert out[key] is True, key


def test_paper_constant_against_monte_carlo():
    """Closed-form c (0.96431) against the Monte-Carlo scaling-law constant:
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


def test_d5_atom_interferometer():
    """The head's closed forms from the sensitivity function (Cheinet et al. 2008): f, S, int f^2, the second
    moment, F(w) (Cheinet's form and the library's, against the integral of each piece, 40 digits), the
    short-pulse limits, Parseval, the vibration and contrast laws, a_max of Rb87."""
    out = _load("d5_atom_interferometer").main(verbose=False)
    for key in ("pieces_vs_stated", "derivative", "continuity", "scale_factor_vs_stated", "transfer_short",
                "parseval_short", "vibration_short", "contrast_law"):
        assert out[key] is True, key
    T, tau = sp.symbols("T tau", positive=True)
    assert out["energy_short"] == 2 * T**3 / 3 and out["moment_short"] == T**4 / 6
    assert out["library_polynomials"] < 1e-14
    assert out["transfer_cheinet_vs_integral"] < 1e-30
    assert out["transfer_library_vs_integral"] < 1e-10
    assert out["a_max_library"] < 1e-14
    assert out["a_max_14ms"] == pytest.approx(9.952056e-4, rel=1e-6)
    assert out["a_max_44ms"] == pytest.approx(1.007543e-4, rel=1e-6)
