"""Compiled Jacobians against finite differences of the simulator; the budget against Monte Carlo."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.compiled import compiled_for
from errbudget.analysis.linear_budget import mean_norm
from errbudget.report.tables import budget_markdown, budget_text


def _random_array(rng):
    return eb.Array.random_triads(rng, flatness=0.25)


def _sim_error(arr, w, errors, dt=1.0):
    """omega_hat - omega of a noiseless run at its second sample (t = dt), prior omega."""
    r = eb.simulate(arr, eb.ConstantRotation(w), errors, duration=2 * dt, dt=dt)
    return r.error[-1]


@pytest.mark.parametrize("seed", [0, 1])
def test_jacobians_against_simulator_differences(seed):
    """Each block of J against (omega_hat - omega)/h of the simulator for a small error h
    along a given direction (first order: the residual is O(h^2))."""
    rng = np.random.default_rng(seed)
    arr = _random_array(rng)
    w = rng.normal(size=3)
    s = rng.normal(size=3) * 5
    comp = compiled_for(arr)
    _, J = comp.jacobians(w, specific_force=s)
    S = arr.n_sensors
    D = rng.normal(size=(S, 3))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    h = 1e-7
    got = _sim_error(arr, w, eb.SensorErrors(position_error=h, position_directions=D)) / h
    np.testing.assert_allclose(got, J["position"] @ D.ravel(), rtol=1e-5, atol=1e-9 * np.abs(J["position"]).max())
    got = _sim_error(arr, w, eb.SensorErrors(misalignment=h, misalignment_axes=D, specific_force=s)) / h
    np.testing.assert_allclose(got, J["misalignment"] @ D.ravel(), rtol=1e-4,
                               atol=1e-7 * np.abs(J["misalignment"]).max())
    rate = 1e-7
    got = _sim_error(arr, w, eb.SensorErrors(bias=eb.BiasDrift(rate, direction=D)), dt=1.0) / rate
    np.testing.assert_allclose(got, J["bias"] @ D.ravel(), rtol=1e-5, atol=1e-9 * np.abs(J["bias"]).max())
    # noise: perturb one element's reading through the least squares and the estimator
    y0 = arr.readings(eb.W_matrix(w), s)
    for e in rng.choice(arr.n_elements, 4, replace=False):
        yp, ym = y0.copy(), y0.copy()
        yp[e] += 1e-6
        ym[e] -= 1e-6
        fd = (eb.estimate(arr.fit_W(yp)[0], prior=w)[0] - eb.estimate(arr.fit_W(ym)[0], prior=w)[0]) / 2e-6
        np.testing.assert_allclose(fd, J["noise"][:, e], rtol=1e-5, atol=1e-9 * np.abs(J["noise"]).max())


def test_jacobians_with_alpha_and_mapped():
    rng = np.random.default_rng(5)
    arr = eb.Array.cube(0.7)
    comp = compiled_for(arr)
    w, a = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    wh, J = comp.jacobians_many(w, a)
    np.testing.assert_allclose(wh, w, atol=1e-12)
    for i in (0, 7, 19):
        _, Ji = comp.jacobians(w[i], a[i])
        for k in Ji:
            np.testing.assert_array_equal(J[k][i], Ji[k])
    # alpha enters the readings but not the noise Jacobian (W's antisymmetric part is ignored)
    y0 = arr.readings(eb.W_matrix(w[3], a[3]))
    fd = (eb.estimate(arr.fit_W(y0 + 1e-6 * np.eye(24)[5])[0], prior=w[3])[0]
          - eb.estimate(arr.fit_W(y0 - 1e-6 * np.eye(24)[5])[0], prior=w[3])[0]) / 2e-6
    np.testing.assert_allclose(fd, J["noise"][3][:, 5], rtol=1e-5)


@pytest.mark.parametrize("estimator", ["rotated", "nullspace", "nullspace_trace", "naive"])
def test_budget_against_monte_carlo(estimator):
    """Linearised std of each component against the ensemble's (every error redrawn per
    member), random arrays and error sizes, |omega|^2 l >> noise. n = 6000 members: the
    std's standard error is ~1 % (for these near-Gaussian sums), the tolerance 5 %."""
    rng = np.random.default_rng(11 + len(estimator))
    worst = 0.0
    for k in range(4):
        arr = _random_array(rng)
        w = rng.normal(size=3)
        while np.abs(w).min() < 0.3 * np.linalg.norm(w):  # naive square roots are linear only away from 0
            w = rng.normal(size=3)
        w *= rng.uniform(0.5, 3) / np.linalg.norm(w)
        err = eb.SensorErrors(noise=10 ** rng.uniform(-5, -4), position_error=10 ** rng.uniform(-5, -4),
                              misalignment=10 ** rng.uniform(-5, -4),
                              bias=eb.BiasDrift(10 ** rng.uniform(-10, -9), direction="random"),
                              specific_force=rng.normal(size=3) * 3)
        b = eb.budget(arr, w, err, duration=1e4, estimator=estimator)
        e = eb.ensemble(arr, w, err, 6000, duration=1e4, estimator=estimator, seed=k)
        ratio = e.error.std(axis=0, ddof=1) / np.sqrt(np.diag(b.random_covariance))
        worst = max(worst, float(np.abs(ratio - 1).max()))
    assert worst < 0.05, worst


def test_budget_rows_and_rendering():
    e = eb.SensorErrors.paper(position_error=3e-5, misalignment=1e-5)
    w = np.ones(3) / np.sqrt(3)
    b = eb.budget(eb.Array.paper(1.0), w, e, duration=86400.0)
    assert [r.source for r in b.rows] == ["noise", "position", "misalignment", "bias"]
    assert b.rows == sorted(b.rows, key=lambda r: -r.rms_norm)
    assert sum(r.share for r in b.rows) == pytest.approx(1.0)
    # closed forms (errbudget.symbolic, paper layout, |omega| = l = 1): sqrt(14)/4 dr, sqrt(2)/4 theta,
    # noise rms sqrt(3 sigma^2/2 * 2.25), worst drift sqrt(3) beta
    assert b.row("position").rms_norm == pytest.approx(np.sqrt(14) / 4 * 3e-5, rel=1e-6)
    assert b.row("misalignment").rms_norm == pytest.approx(np.sqrt(2) / 4 * 1e-5, rel=1e-6)
    sigma = 7.6e-5 / np.sqrt(3)
    assert b.row("noise").rms_norm == pytest.approx(np.sqrt(1.5 * 2.25) * sigma, rel=1e-6)
    assert b.row("bias").rms_norm == pytest.approx(np.sqrt(3) * 5.9e-7, rel=1e-6)
    assert b.row("bias").kind == "systematic"
    text, md = budget_text(b), budget_markdown(b)
    assert f"{b.total_rms:.3e}" in text and f"{b.total_rms:.3e}" in md
    assert "white noise" in md
    # averaging white noise over n samples divides its variance by n
    b4 = eb.budget(eb.Array.paper(1.0), w, eb.SensorErrors.paper(bias=False), average=4)
    assert b4.row("noise").rms_norm == pytest.approx(b.row("noise").rms_norm / 2, rel=1e-9)
    assert "bias drift left out" in budget_text(eb.budget(eb.Array.paper(1.0), w, e))


def test_mean_norm():
    rng = np.random.default_rng(0)
    cov = np.diag([0.25, 1.0, 1.0])
    # closed form (errbudget.symbolic): sqrt(2/pi) (a + b^2 acos(a/b) / sqrt(b^2 - a^2)), a = 1/2, b = 1
    ref = np.sqrt(2 / np.pi) * (0.5 + np.arccos(0.5) / np.sqrt(0.75))
    assert mean_norm(np.zeros(3), cov, n=1 << 18) == pytest.approx(ref, rel=3e-3)
    m = rng.normal(size=3) * 10
    assert mean_norm(m, 1e-6 * np.eye(3)) == pytest.approx(np.linalg.norm(m), rel=1e-6)


@pytest.mark.parametrize("kwargs, match, exc", [
    (dict(omega=[0, 0, 0]), "omega", ValueError),
    (dict(omega=[1, np.nan, 0]), "omega", ValueError),
    (dict(omega=[1, 1]), "omega", ValueError),
    (dict(average=0), "average", ValueError),
    (dict(duration=-1.0), "duration", ValueError),
    (dict(estimator="best"), "estimator", ValueError),
    (dict(errors={"noise": 1e-5}), "errors", TypeError),
])
def test_budget_bad_input(kwargs, match, exc):
    args = dict(array=eb.Array.paper(1.0), omega=[1.0, 1.0, 1.0], errors=eb.SensorErrors.paper())
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        eb.budget(**args)


def test_budget_bad_sizes_and_geometry():
    with pytest.raises(ValueError, match="position_error"):
        eb.budget(eb.Array.paper(1.0), [1, 1, 1], eb.SensorErrors(position_error=-1e-6))
    with pytest.raises(ValueError, match="array"):
        eb.budget(eb.Array.triads([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]), [1, 1, 1], eb.SensorErrors())


def test_small_and_large_stacks_assemble_alike():
    """jacobians_many and the covariances use numpy up to errbudget.analysis.compiled.SMALL configurations
    (start-up) and compiled passes beyond (throughput): the two agree to rounding."""
    from errbudget.analysis.compiled import SMALL
    from errbudget.analysis.linear_budget import covariances_many

    rng = np.random.default_rng(9)
    arr = eb.Array.random_triads(rng)
    w = rng.normal(size=(SMALL + 7, 3))
    err = eb.SensorErrors(noise=1e-5, position_error=1e-5, misalignment=1e-5, scale_factor=1e-5,
                          bias=eb.BiasDrift(1e-9, walk=1e-9, direction="random"), specific_force=[0, 0, 9.81])
    comp = compiled_for(arr)
    _, big = comp.jacobians_many(w)
    _, small = comp.jacobians_many(w[:5])
    many, few = covariances_many(arr, w, err, duration=1e3), covariances_many(arr, w[:5], err, duration=1e3)
    # rounding is relative to the largest terms that are summed, so the absolute tolerance is too
    jmax = max(np.abs(v).max() for v in big.values())
    for k in big:
        np.testing.assert_allclose(small[k], big[k][:5], rtol=1e-12, atol=1e-13 * jmax)
    cmax = np.abs(many["total"]).max()
    for k in few:
        scale = np.sqrt(cmax) if k == "offset" else cmax
        np.testing.assert_allclose(few[k], many[k][:5], rtol=1e-12, atol=1e-13 * scale)


_PROCESSES = {  # source: (its value, what one sample's variance needs besides it)
    "bias_instability": ("20 ug", ()),
    "random_walk": ("0.03 ug/sqrt(s)", ("duration",)),
    "gauss_markov": (eb.GaussMarkov("10 ug", tc="300 s"), ()),
    "quantisation": ("1 um/s", ("dt",)),
}
_GIVEN = {"duration": 400.0, "dt": 0.01}


@pytest.mark.parametrize("name", list(_PROCESSES))
@pytest.mark.parametrize("given", [(), ("duration",), ("dt",), ("duration", "dt")])
def test_process_row_with_or_without_duration_and_dt(name, given):
    """Issue 23.6: a process's row without ``duration`` or ``dt`` (was a TypeError from formatting None): the
    row when what it needs is given (the same as with both), else left out with an assumption naming exactly
    what it needs."""
    value, needs = _PROCESSES[name]
    arr, w, errors = eb.Array.paper(1.0), [0.5, 0.5, 0.5], eb.SensorErrors(**{name: value})
    b = eb.budget(arr, w, errors, **{k: _GIVEN[k] for k in given})
    missing = [k for k in needs if k not in given]
    left_out = [a for a in b.assumptions if a.startswith(f"{name} left out")]
    if missing:
        assert name not in [r.source for r in b.rows]
        assert len(left_out) == 1
        for k in _GIVEN:
            assert (f"{k} (s)" in left_out[0]) == (k in missing), left_out[0]
        assert left_out[0] in budget_text(b)
    else:
        assert not left_out
        full = eb.budget(arr, w, errors, **_GIVEN).row(name)
        assert b.row(name).rms_norm > 0
        assert b.row(name).rms_norm == full.rms_norm  # one sample's variance depends on nothing else given


def test_process_rows_scale_with_duration_and_dt():
    """The random walk's one-sample rms grows as sqrt(T), the quantisation's as 1/dt (var 1/(6 dt^2))."""
    arr, w = eb.Array.paper(1.0), [0.5, 0.5, 0.5]
    rw = eb.SensorErrors(random_walk="0.03 ug/sqrt(s)")
    assert (eb.budget(arr, w, rw, duration=400.0).row("random_walk").rms_norm
            == pytest.approx(2 * eb.budget(arr, w, rw, duration=100.0).row("random_walk").rms_norm, rel=1e-12))
    q = eb.SensorErrors(quantisation="1 um/s")
    assert (eb.budget(arr, w, q, dt=0.005).row("quantisation").rms_norm
            == pytest.approx(2 * eb.budget(arr, w, q, dt=0.01).row("quantisation").rms_norm, rel=1e-12))
