"""The cross-axis sensitivity (``SensorErrors(cross_axis=...)``, :mod:`errbudget.model.sources.cross_axis`).

- its two axes per element are an orthonormal basis of the plane across the element's direction;
- simulate's readings with it are the exact formula ``(d_e + c_e1 p_e1 + c_e2 p_e2)^T (s + W r_e)``;
- its linearised budget row agrees with the Monte Carlo (``ensemble``), and the check fails on a 10 % error;
- the Allan budget, the trajectory route, the configuration and the tolerances take it;
- the compiled chain assembles only the blocks asked for (the budget: those of its sources), the same numbers.
"""
import warnings

import numpy as np
import pytest
from scipy.stats import kurtosis

import errbudget as eb
from errbudget.model.sources.cross_axis import cross_axes


def test_the_cross_axes_are_an_orthonormal_basis_across_each_direction():
    d = np.random.default_rng(3).normal(size=(50, 3))
    d = np.vstack([np.eye(3), d / np.linalg.norm(d, axis=1, keepdims=True)])
    p = cross_axes(d)
    np.testing.assert_allclose(np.einsum("ejk,ek->ej", p, d), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("eik,ejk->eij", p, p), np.broadcast_to(np.eye(2), (53, 2, 2)), atol=1e-15)
    np.testing.assert_allclose(np.cross(p[:, 0], p[:, 1]), d, atol=1e-15)  # right-handed (p1, p2, d)
    e = np.eye(3)
    np.testing.assert_array_equal(p[:3], [[e[1], e[2]], [e[0], -e[2]], [e[0], e[1]]])  # as documented


def test_simulated_readings_are_the_exact_formula():
    """Noiseless, the paper's layout (12 elements, a square design: W and s from the run give the readings back):
    every sample's readings are (d_e + c_e1 p_e1 + c_e2 p_e2) . (s + Omega^2 r_e) with the run's own draw."""
    arr = eb.Array.paper(1.0)
    w = np.array([0.3, -0.4, 0.5])
    mot = eb.ConstantRotation(w)
    s = np.array([0.2, -0.1, 0.3])
    e = eb.SensorErrors(cross_axis=0.02, specific_force=s)
    r = eb.simulate(arr, mot, e, duration=2.0, dt=0.25, seed=4, keep_W=True)
    real = eb.analysis.simulation.static_errors(arr, mot, e, seed=4).values
    c = real["cross_axis_coefficients"]  # (E, 2)
    assert c.shape == (12, 2) and np.all(c != 0)
    true_dirs = arr.directions + np.einsum("ej,ejk->ek", c, cross_axes(arr.directions))
    Om = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    f = s + arr.positions @ (Om @ Om).T  # the specific force at each element, (E, 3)
    expected = np.sum(true_dirs * f, axis=1)  # (E,)
    x = np.concatenate([r.W_hat.reshape(-1, 9), r.s_hat], axis=1)  # the run's least-squares [vec W; s]
    got = x @ arr.design.T  # the readings back (the design is square and invertible)
    np.testing.assert_allclose(got, np.broadcast_to(expected, got.shape), rtol=0, atol=1e-13)
    # and they differ from the nominal readings by the cross-axis terms (what the test looks at is there)
    nominal = np.sum(arr.directions * f, axis=1)
    assert np.min(np.abs(expected - nominal)) > 1e-5


def _config(rng):
    """A random configuration as in benchmarks/cross_axis_check.py: random triads, |omega| in [0.5, 3] rad/s, a
    cross-axis rms in [1e-4, 1e-2], a specific force of up to 1 m/s^2."""
    arr = eb.Array.random_triads(rng, flatness=0.25)
    w = rng.normal(size=3)
    w *= rng.uniform(0.5, 3) / np.linalg.norm(w)
    s = rng.normal(size=3)
    s *= rng.uniform(0, 1) / np.linalg.norm(s)
    return arr, w, eb.SensorErrors(cross_axis=10 ** rng.uniform(-4, -2), specific_force=s)


#: members per configuration: the std of n members has a relative standard error of 1/sqrt(2n) (1.29 % at
#: n = 3000, a little more from the samples' kurtosis); the check allows 4 standard errors (~5.2 %), so a 10 %
#: error is still >= 3 standard errors beyond it (n = 2500 is too few: 1.46 % measured)
MEMBERS, CONFIGS, Z = 3000, 6, 4.0


def test_the_linearised_row_agrees_with_the_monte_carlo():
    rng = np.random.default_rng(11)
    ratios, ses = [], []
    for k in range(CONFIGS):
        arr, w, err = _config(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            b = eb.budget(arr, w, err)
            mc = eb.ensemble(arr, w, err, MEMBERS, seed=k).error
        assert [row.source for row in b.rows] == ["cross_axis"]
        ratios.append(b.rows[0].rms / mc.std(axis=0, ddof=1))
        ses.append(np.sqrt((kurtosis(mc, axis=0, fisher=False) - 1) / (4 * MEMBERS)))  # from the samples
    ratios, ses = np.array(ratios), np.array(ses)
    assert np.all(ses < 0.1 / (Z + 3))  # the size is enough: a 10 % error is >= 3 s.e. past the allowance

    def passes(r):
        return bool(np.all(np.abs(r - 1) <= Z * ses))

    assert passes(ratios), (ratios, ses)
    assert not passes(1.1 * ratios) and not passes(0.9 * ratios)  # the check fails on a 10 % error


def test_the_allan_budget_and_the_trajectory_route_take_it():
    arr = eb.Array.paper(1.0)
    e = eb.SensorErrors(cross_axis=1e-4, gravity=[0, 0, -9.8], noise=1e-6)
    ab = eb.allan_budget(arr, e.replace(cross_axis=1e-6), omega=[0, 0.5, 1.0], dt=0.25)
    assert ("cross_axis", "periodic") in {(t.source, t.process) for t in ab.terms}  # gravity turning
    assert "cross_axis" in {o.source for o in ab.offsets}  # its constant bias
    mot = eb.paper_trajectory(1.0, 400.0)
    with_it = eb.trajectory_allan(arr, mot, e, 400.0, dt=0.25, seed=1)
    without = eb.trajectory_allan(arr, mot, e.replace(cross_axis=0.0), 400.0, dt=0.25, seed=1)
    assert np.max(without.parts["deterministic"]) == 0 < np.max(with_it.parts["deterministic"])
    # without noise the route's error series is its deterministic part: its Allan variance, to rounding
    quiet = eb.trajectory_allan(arr, mot, e.replace(noise=0.0), 400.0, dt=0.25, seed=1)
    measured = eb.oadev(quiet.error, 0.25, quiet.tau).dev ** 2
    np.testing.assert_allclose(quiet.parts["deterministic"], measured, rtol=1e-9, atol=1e-12 * np.max(measured))


def test_the_config_key_parses_and_is_checked():
    from errbudget.config import config_from_dict

    for value, expected in ((0.005, 0.005), ("0.5 %", 0.005), ("5000 ppm", 0.005)):
        cfg = config_from_dict({"sensors": {"cross_axis": value}})
        assert cfg.errors.cross_axis == pytest.approx(expected, rel=1e-12)
    assert config_from_dict({"sensors": {"noise": 1e-5}}).errors.cross_axis == 0.0
    for bad in (-0.01, "1 m", True):
        with pytest.raises(ValueError, match=r"config \[sensors\] cross_axis"):
            config_from_dict({"sensors": {"cross_axis": bad}})
    with pytest.raises(ValueError, match="cross_axis"):
        eb.SensorErrors(cross_axis=-1e-3)
    with pytest.warns(eb.ImplausibleInputWarning, match="cross_axis 0.5 is 50 %: implausible"):
        eb.SensorErrors(cross_axis=0.5)  # 50 %: a percentage given as a fraction's number, probably


def test_the_tolerances_include_it_last():
    """Ranked after the others, so the report's existing tolerances keep their random streams (spawn by order)."""
    from errbudget.experiments.assessment import TOLERANCE_SOURCES

    assert list(TOLERANCE_SOURCES)[-1] == "cross_axis"
    assert TOLERANCE_SOURCES["cross_axis"] == ("cross-axis sensitivity", "1", "cross_axis")


def test_the_chain_assembles_the_blocks_asked_for_with_the_same_numbers():
    from errbudget.analysis.compiled import BLOCKS, SMALL, compiled_for

    comp = compiled_for(eb.Array.paper(1.0))
    w = np.random.default_rng(2).normal(size=(SMALL + 10, 3))
    s = np.array([0.1, 0.2, -0.3])
    for n in (3, SMALL + 10):  # the numpy and the compiled routes
        w_all, J_all = comp.jacobians_many(w[:n], None, s)
        assert list(J_all) == list(BLOCKS)
        w_some, J_some = comp.jacobians_many(w[:n], None, s, blocks={"cross_axis", "noise"})
        assert list(J_some) == ["noise", "cross_axis"]
        np.testing.assert_array_equal(w_some, w_all)
        for b in J_some:
            np.testing.assert_array_equal(J_some[b], J_all[b])
    with pytest.raises(ValueError, match="blocks"):
        comp.jacobians_many(w[:3], blocks={"nonsense"})


def test_a_budget_assembles_the_blocks_of_its_sources_only(monkeypatch):
    """A source switched off costs a budget nothing: its Jacobian block is not assembled."""
    from errbudget.analysis.compiled import CompiledArray

    asked = []
    real = CompiledArray.jacobians_many

    def spy(self, *args, blocks=None, **kw):
        asked.append(None if blocks is None else set(blocks))
        return real(self, *args, blocks=blocks, **kw)

    monkeypatch.setattr(CompiledArray, "jacobians_many", spy)
    arr, w = eb.Array.paper(1.0), [0.3, 0.2, 0.1]
    eb.budget(arr, w, eb.SensorErrors(noise=1e-5))
    eb.budget(arr, w, eb.SensorErrors(noise=1e-5, cross_axis=1e-4, misalignment=1e-4))
    assert asked == [{"noise"}, {"noise", "cross_axis", "misalignment"}]
