"""The error-source records, the scale-factor error end to end, and the silent wrong results fixed.

Scale factor (per element, kappa ~ N(0, k^2), fixed in time): the linearised row of
the budget against the ensemble Monte Carlo, whose std has relative standard error
1/sqrt(2 (n - 1)) (kappa enters linearly, so omega_hat's first-order error is exactly
Gaussian): 1.1 % at n = 4000; the tolerance, 5 %, is 4.5 of them.
"""
import inspect

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.compiled import BLOCKS, compiled_for
from errbudget.analysis.linear_budget import covariances_many
from errbudget.model.sources import ALIASES, SOURCES, SensorErrors


def test_every_record_is_complete():
    names = [s.name for s in SOURCES]
    assert len(set(names)) == len(names)
    params = [p.name for s in SOURCES for p in s.params]
    assert len(set(params)) == len(params)
    sig = inspect.signature(SensorErrors)
    # the keywords are the records' parameters, in order, then the datasheet names of some (ALIASES)
    assert list(sig.parameters) == params + list(ALIASES)
    keys = [k.key for s in SOURCES for k in s.config_keys]
    assert len(set(keys)) == len(keys)
    assert set(BLOCKS) <= set(names)
    comp = compiled_for(eb.Array.paper(1.0))
    sizes = {b: comp.slices[b].stop - comp.slices[b].start for b in BLOCKS}
    assert sizes == {"noise": 12, "bias": 12, "position": 12, "misalignment": 12, "scale_factor": 12,
                     "specific_force": 3, "cross_axis": 36}
    for p in params:
        assert p in SensorErrors.__doc__


def test_unknown_keyword_and_immutability():
    with pytest.raises(TypeError, match="scale_facter"):
        SensorErrors(scale_facter=1e-4)
    with pytest.raises(ValueError, match="scale_factor"):
        SensorErrors(scale_factor=-1e-4)
    e = SensorErrors(scale_factor=1e-4)
    with pytest.raises(AttributeError):
        e.noise = 1.0
    assert e.replace(noise=1e-5).noise == 1e-5 and e.replace(noise=1e-5).scale_factor == 1e-4
    assert "scale_factor=0.0001" in repr(e)


def test_scale_factor_jacobian_against_simulator_differences():
    """The compiled scale-factor block against (omega_hat - omega)/h of a noiseless run whose
    scale factors are h kappa (first order: residual O(h^2)); the simulator draws kappa from
    the seed's stream, so the same draw is read back with static_errors."""
    from errbudget.analysis.simulation import static_errors

    rng = np.random.default_rng(3)
    arr = eb.Array.random_triads(rng, flatness=0.25)
    w = rng.normal(size=3)
    s = rng.normal(size=3) * 5
    comp = compiled_for(arr)
    _, J = comp.jacobians(w, specific_force=s)
    h = 1e-7
    err = SensorErrors(scale_factor=h, specific_force=s)
    m = eb.ConstantRotation(w)
    r = eb.simulate(arr, m, err, duration=2.0, dt=1.0, prior="true", seed=5)
    kappa = static_errors(arr, m, err, seed=5).scale_factors
    np.testing.assert_allclose(r.error[-1] / h, J["scale_factor"] @ (kappa / h), rtol=1e-5,
                               atol=1e-9 * np.abs(J["scale_factor"]).max())


def test_scale_factor_row_against_ensemble():
    rng = np.random.default_rng(2024)
    n, worst = 4000, 0.0
    for k in range(24):
        arr = eb.Array.random_triads(rng, flatness=0.25) if k % 4 else eb.Array.paper(rng.uniform(0.5, 2))
        w = rng.normal(size=3)
        w *= rng.uniform(0.3, 3) / np.linalg.norm(w)
        err = SensorErrors(scale_factor=10 ** rng.uniform(-5, -3),
                           specific_force=rng.normal(size=3) * 3 if k % 2 else None)
        b = eb.budget(arr, w, err, estimator="rotated")
        assert [r.source for r in b.rows] == ["scale_factor"]
        e = eb.ensemble(arr, w, err, n, seed=k)
        ratio = e.error.std(axis=0, ddof=1) / b.rows[0].rms
        worst = max(worst, float(np.abs(ratio - 1).max()))
    assert worst < 0.05, worst


def test_scale_factor_in_config_and_cli(tmp_path):
    from click.testing import CliRunner

    from errbudget.cli import main
    from errbudget.config import describe_errors, load_config

    cfg = tmp_path / "sf.toml"
    cfg.write_text("[sensors]\nscale_factor = 1e-4\ndrift_per_day = 0\n")
    c = load_config(cfg)
    assert c.errors.scale_factor == 1e-4
    assert "scale factor 0.0001 rms" in describe_errors(c.errors)
    res = CliRunner().invoke(main, ["budget", str(cfg)])
    assert res.exit_code == 0, res.output
    assert "scale-factor error, random" in res.output
    bad = tmp_path / "bad.toml"
    bad.write_text("[sensors]\nscale_factor = -1\n")
    res = CliRunner().invoke(main, ["budget", str(bad)])
    assert res.exit_code == 2 and "config [sensors] scale_factor" in res.output


# ------------------------------------------------------------- silent wrong results, fixed
def test_ensemble_runs_the_ml_estimator():
    """ensemble(..., estimator='ml') used to run the null-space estimator silently (identical output)."""
    arr, w = eb.Array.paper(1.0), np.array([0.5, 0.5, 0.5])
    err = SensorErrors(noise=1e-4)
    ml = eb.ensemble(arr, w, err, 4000, estimator="ml", seed=1)
    ns = eb.ensemble(arr, w, err, 4000, estimator="nullspace", seed=1)
    assert not np.array_equal(ml.omega_hat, ns.omega_hat)
    # ML attains the per-sample Cramer-Rao bound (Skog et al. 2016): variance ratio within 4 standard errors
    bound = eb.crb(arr, w, 1e-4)
    eff = bound.efficiency(ml.omega_hat, w)
    np.testing.assert_allclose(eff, 1.0, atol=4 * np.sqrt(2 / 4000) + 0.02)


def test_nonlinear_array_refused_by_w_estimators():
    """budget() and ensemble() on Array(..., nonlinear=True) used to return zeros."""
    rng = np.random.default_rng(4)
    arr = eb.Array(rng.normal(size=(10, 3)), rng.normal(size=(10, 3)), nonlinear=True)
    assert arr.mode == "nonlinear"
    with pytest.raises(ValueError, match="nonlinear"):
        eb.budget(arr, [0.5, 0.5, 0.5], SensorErrors(noise=1e-4))
    with pytest.raises(ValueError, match="nonlinear"):
        eb.ensemble(arr, [0.5, 0.5, 0.5], SensorErrors(noise=1e-4), 10)
    e = eb.ensemble(arr, [0.5, 0.5, 0.5], SensorErrors(noise=1e-4), 2000, estimator="ml", seed=2)
    assert np.all(np.isfinite(e.omega_hat)) and np.abs(e.error).max() < 0.05


def test_covariances_many_given_directions_are_systematic():
    """covariances_many used to treat given position directions and misalignment axes as random."""
    rng = np.random.default_rng(5)
    arr = eb.Array.paper(1.0)
    D = rng.normal(size=(4, 3))
    err = SensorErrors(noise=1e-5, position_error=1e-5, position_directions=D, misalignment=1e-5,
                       misalignment_axes=-D, bias=eb.BiasDrift(1e-10, direction="worst"))
    w = rng.normal(size=(5, 3))
    many = covariances_many(arr, w, err, duration=1e4)
    for i in range(5):
        b = eb.budget(arr, w[i], err, duration=1e4)
        for r in b.rows:
            np.testing.assert_allclose(many[r.source][i], r.covariance, rtol=1e-9, atol=1e-30)
        assert b.row("position").kind == "systematic" and b.row("misalignment").kind == "systematic"
        np.testing.assert_allclose(many["total"][i], b.covariance, rtol=1e-9, atol=1e-30)
        np.testing.assert_allclose(many["offset"][i], b.offset, rtol=1e-9, atol=1e-30)
    none = covariances_many(arr, w, SensorErrors())
    assert isinstance(none["total"], np.ndarray) and none["total"].shape == (5, 3, 3)
    assert not none["total"].any()


@pytest.mark.parametrize("call, exc, match", [
    (lambda: eb.estimate_ml(np.zeros((2, 12)), np.eye(3), 1e-4, [1, 1, 1]), TypeError, "array"),
    (lambda: eb.estimate_ml(np.zeros((2, 11)), eb.Array.paper(1.0), 1e-4, [1, 1, 1]), ValueError, "readings"),
    (lambda: eb.estimate_ml(np.zeros((2, 12)), eb.Array.paper(1.0), 0.0, [1, 1, 1]), ValueError, "sigma"),
    (lambda: eb.ensemble(eb.Array.paper(1.0), [1, 1, 1], {"noise": 1}, 10), TypeError, "errors"),
    (lambda: eb.ensemble(eb.Array.paper(1.0), [1, 1, 1], SensorErrors(), 0), ValueError, "n"),
    (lambda: eb.ensemble(eb.Array.paper(1.0), [1, 1, 1], SensorErrors(), 10, estimator="ml"), ValueError,
     "noise"),
    (lambda: covariances_many(eb.Array.paper(1.0), [[0, 0, 0]], SensorErrors()), ValueError, "omega"),
    (lambda: covariances_many(eb.Array.paper(1.0), [[1, 1, 1]], SensorErrors(), average=0), ValueError, "average"),
    (lambda: covariances_many(eb.Array.paper(1.0), [[1, 1, 1]], None), TypeError, "errors"),
    (lambda: eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), SensorErrors(noise=1e-4),
                         duration=10.0, estimator="ml", keep_W=True), ValueError, "keep_W"),
])
def test_entry_points_validate_their_inputs(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
