"""W from rigid-body kinematics, checked against an independent computation.

The paper's Eq. (1): a1 - a2 = W (r1 - r2). Here the accelerations of two body points
come from a rotation matrix R(t) (body to world) and a moving origin p0(t), by finite
differences of their world positions p(t) = p0(t) + R(t) r; omega is read off
R^T dR/dt and alpha off d omega/dt, also by differences. Nothing of errbudget is used
to produce the reference side.
"""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from errbudget import W_matrix, W_paper, omega_squared, skew, vee
from errbudget.model.kinematics import split_W


def _R(t):
    # a smooth attitude: a rotation vector that moves non-trivially in time
    rv = np.array([0.3 * np.sin(0.7 * t) + 0.2 * t, 0.5 * np.cos(0.4 * t) - 0.1 * t**2, 0.25 * t + 0.1 * np.sin(2 * t)])
    return Rotation.from_rotvec(rv).as_matrix()


def _p0(t):
    return np.array([np.sin(t), 0.3 * t**2, np.cos(1.3 * t)])


def _specific_force_body(r, t, h=1e-3):
    """Body-frame acceleration of body point r (no gravity): R^T d^2 p/dt^2, 4th-order differences."""
    p = lambda tt: _p0(tt) + _R(tt) @ r  # noqa: E731
    acc = (-p(t + 2 * h) + 16 * p(t + h) - 30 * p(t) + 16 * p(t - h) - p(t - 2 * h)) / (12 * h * h)
    return _R(t).T @ acc


def _omega_body(t, h=1e-5):
    dR = (_R(t + h) - _R(t - h)) / (2 * h)
    Om = _R(t).T @ dR  # = [omega]x for dR/dt = R [omega]x
    return np.array([Om[2, 1], Om[0, 2], Om[1, 0]])


def _alpha_body(t, h=1e-3):
    return (_omega_body(t + h) - _omega_body(t - h)) / (2 * h)


@pytest.mark.parametrize("t", [0.3, 1.1, 2.7])
def test_acceleration_difference_equals_W_times_separation(t):
    rng = np.random.default_rng(11)
    r1, r2 = rng.normal(size=3), rng.normal(size=3)
    lhs = _specific_force_body(r1, t) - _specific_force_body(r2, t)
    W = W_matrix(_omega_body(t), _alpha_body(t))
    rhs = W @ (r1 - r2)
    # finite-difference truncation ~1e-7 of |a| ~ 1 m/s^2
    np.testing.assert_allclose(lhs, rhs, atol=2e-6 * np.linalg.norm(rhs))


def test_paper_W_is_ours_with_omega_and_alpha_negated():
    """Paper Eq. 2-3: W = dOmega/dt + Omega^2, Omega = -[omega]x."""
    rng = np.random.default_rng(3)
    w, a = rng.normal(size=(2, 5, 3))
    Wp = W_paper(w, a)
    np.testing.assert_allclose(Wp, W_matrix(-w, -a), atol=1e-15)
    # same symmetric part, opposite antisymmetric part
    W = W_matrix(w, a)
    np.testing.assert_allclose(Wp + np.swapaxes(Wp, 1, 2), W + np.swapaxes(W, 1, 2), atol=1e-14)
    np.testing.assert_allclose(vee(Wp), -vee(W), atol=1e-15)
    # the paper's relation with its own W holds for the kinematics above with omega -> -omega
    t = 1.1
    r1, r2 = np.array([0.4, -0.2, 0.9]), np.array([-0.5, 0.3, 0.1])
    lhs = _specific_force_body(r1, t) - _specific_force_body(r2, t)
    rhs = W_paper(-_omega_body(t), -_alpha_body(t)) @ (r1 - r2)
    np.testing.assert_allclose(lhs, rhs, atol=2e-6 * np.linalg.norm(rhs))


def test_skew_vee_and_omega_squared():
    rng = np.random.default_rng(5)
    v, u = rng.normal(size=(2, 4, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", skew(v), u), np.cross(v, u), atol=1e-15)
    np.testing.assert_allclose(vee(skew(v)), v, atol=1e-15)
    np.testing.assert_allclose(omega_squared(v), skew(v) @ skew(v), atol=1e-14)


def test_split_W_gives_omega_outer_and_alpha():
    """DESIGN: M = W_S - tr(W_S)/2 I = omega omega^T; alpha from the antisymmetric part."""
    rng = np.random.default_rng(7)
    w, a = rng.normal(size=(2, 6, 3))
    M, al = split_W(W_matrix(w, a))
    np.testing.assert_allclose(M, w[:, :, None] * w[:, None, :], atol=1e-14)
    np.testing.assert_allclose(al, a, atol=1e-15)


@pytest.mark.parametrize("bad, match", [(np.array([1.0, np.nan, 0]), "omega"), (np.ones(4), "omega"),
                                        (np.ones((2, 2)), "omega")])
def test_W_matrix_bad_input_names_parameter(bad, match):
    with pytest.raises(ValueError, match=match):
        W_matrix(bad)
    with pytest.raises(ValueError, match="alpha"):
        W_matrix(np.ones(3), np.array([np.inf, 0, 0]))
