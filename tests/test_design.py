"""The Cramer-Rao bound and the maximum-likelihood estimator."""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.design import crb, fisher_information, model_jacobian
from errbudget.estimation.ml import estimate_ml

SIG = 7.6e-5 / np.sqrt(3)


def _h(arr, theta):
    return arr.readings(eb.W_matrix(theta[:3], theta[3:6]), theta[6:])


@pytest.mark.parametrize("arr", [eb.Array.paper(1.0), eb.Array.nine_single_axis(0.5),
                                 eb.Array(np.random.default_rng(3).normal(size=(10, 3)),
                                          np.random.default_rng(4).normal(size=(10, 3)), nonlinear=True)])
def test_fisher_information_against_finite_differences(arr):
    """F = [J H]^T Q^-1 [J H] from the analytic Jacobian against central differences of the
    readings model (Array.readings) in all nine parameters."""
    rng = np.random.default_rng(1)
    theta = rng.normal(size=9)
    A_fd = np.stack([(_h(arr, theta + 1e-6 * e) - _h(arr, theta - 1e-6 * e)) / 2e-6 for e in np.eye(9)], axis=1)
    np.testing.assert_allclose(model_jacobian(arr, theta[:3]), A_fd, atol=1e-8)
    F_fd = A_fd.T @ A_fd / SIG**2
    F = fisher_information(arr, theta[:3], SIG)
    np.testing.assert_allclose(F, F_fd, rtol=1e-6, atol=1e-7 * np.abs(F).max())


def test_crb_scaling_and_gyro():
    """The bound scales as 1/(size^2 |omega|^2) and a gyro can only lower it."""
    w = np.array([0.3, -0.4, 0.5])
    b1 = crb(eb.Array.tetrahedron(1.0), w, SIG)
    b2 = crb(eb.Array.tetrahedron(2.0), 3 * w, SIG)
    assert b2.rms_omega == pytest.approx(b1.rms_omega / 6, rel=1e-9)
    bg = crb(eb.Array.tetrahedron(1.0), w, SIG, gyro_sigma=1e-5)
    assert np.all(np.linalg.eigvalsh(b1.omega - bg.omega) > -1e-20)
    assert bg.rms_omega < 1e-5 * np.sqrt(3)


@pytest.mark.parametrize("arr, w", [(eb.Array.paper(1.0), [0.5, 0.5, 0.5]),
                                    (eb.Array.cube(0.5), [1.0, -0.3, 0.2]),
                                    (eb.Array(np.random.default_rng(7).normal(size=(10, 3)),
                                              np.random.default_rng(8).normal(size=(10, 3)), nonlinear=True),
                                     [0.6, 0.2, -0.9])])
def test_ml_attains_the_bound(arr, w):
    """Issue 5: the ML estimator's Monte-Carlo variance over the bound is within 10 % of 1 at
    high signal-to-noise. 20000 samples: the variance's relative standard error is 1 %."""
    w = np.asarray(w, float)
    rng = np.random.default_rng(2)
    y = _h(arr, np.concatenate([w, [0.1, 0.2, -0.1], [0, 0, 9.8]])) + SIG * rng.standard_normal((20000, arr.n_elements))
    wh, _ = estimate_ml(y, arr, SIG, prior=w)
    eff = crb(arr, w, SIG).efficiency(wh, w)
    assert np.all(np.abs(eff - 1) < 0.1), eff


def test_rotated_estimator_is_not_efficient_on_the_paper_layout():
    """The LS-then-rotated-frame route estimates 12 numbers for 9 parameters: its variance is
    ~1.3 times the bound (efficiency ~0.77) on the paper layout."""
    w = np.array([0.5, 0.5, 0.5])
    e = eb.ensemble(eb.Array.paper(1.0), w, eb.SensorErrors(noise=SIG), 20000, seed=1)
    eff = crb(eb.Array.paper(1.0), w, SIG).efficiency(e.omega_hat, w)
    assert np.all((eff > 0.7) & (eff < 0.85)), eff


def test_ml_in_simulate():
    arr = eb.Array.paper(1.0)
    kw = dict(duration=1000.0, seed=1)
    r_ml = eb.simulate(arr, eb.paper_trajectory(1.0), eb.SensorErrors(noise=SIG), estimator="ml", prior="self", **kw)
    r_rot = eb.simulate(arr, eb.paper_trajectory(1.0), eb.SensorErrors(noise=SIG), prior="self", **kw)
    assert r_ml.summary()["sign_flips"] == 0
    assert np.linalg.norm(r_ml.error, axis=1).mean() < np.linalg.norm(r_rot.error, axis=1).mean()
    # noiseless (tiny noise for the weights), with bias and gravity: exact
    err = eb.SensorErrors(noise=1e-12, gravity=[0, 0, -9.81], bias=eb.BiasDrift(1e-12, walk=1e-13))
    r = eb.simulate(arr, eb.paper_trajectory(1.0), err, duration=200.0, estimator="ml")
    r_ref = eb.simulate(arr, eb.paper_trajectory(1.0), err, duration=200.0)
    np.testing.assert_allclose(r.omega_hat, r_ref.omega_hat, atol=1e-9)


def test_nonlinear_array_needs_ml():
    rng = np.random.default_rng(4)
    pos, dirs = rng.normal(size=(10, 3)), rng.normal(size=(10, 3))
    with pytest.raises(ValueError, match="nonlinear=True"):
        eb.Array(pos, dirs)
    arr = eb.Array(pos, dirs, nonlinear=True)
    assert arr.mode == "nonlinear"
    with pytest.raises(ValueError, match="estimator='ml'"):
        eb.simulate(arr, eb.ConstantRotation([0.3, -0.5, 0.8]), eb.SensorErrors(noise=1e-5), duration=10.0)
    with pytest.raises(ValueError, match="nonlinearly either"):
        eb.Array(rng.normal(size=(8, 3)), rng.normal(size=(8, 3)), nonlinear=True)


def test_crb_bad_input():
    with pytest.raises(ValueError, match="omega"):
        crb(eb.Array.paper(1.0), [0, 0, 0], SIG)
    with pytest.raises(ValueError, match="sigma"):
        crb(eb.Array.paper(1.0), [1, 0, 0], -1.0)
    with pytest.raises(ValueError, match="gyro_sigma"):
        crb(eb.Array.paper(1.0), [1, 0, 0], SIG, gyro_sigma=0.0)
    with pytest.raises(TypeError, match="array"):
        crb(np.eye(3), [1, 0, 0], SIG)


def _poly_value(arr, objective):
    from errbudget.analysis.design import _directions, design_objective

    return design_objective(arr.positions, arr.directions, _directions("average"), objective)


@pytest.mark.parametrize("n, poly, objective", [(4, eb.Array.tetrahedron(1.0), "A"),
                                                (6, eb.Array.octahedron(1.0), "D"),
                                                (8, eb.Array.cube(1.0), "A")])
def test_optimize_finds_the_regular_polyhedra(n, poly, objective):
    """Issue 5: within a sphere of radius R, 4 triads at least as good as the regular
    tetrahedron, 6 and 8 matching the octahedron and the cube to 2 % of the objective
    (averaged over omega directions). Reduced grid: 400 candidates."""
    from errbudget.analysis.design import optimize

    d = optimize(n, ("sphere", 1.0), objective, n_candidates=400, roundings=50)
    ref = _poly_value(poly, objective)
    assert d.refined <= d.rounded
    assert np.all(np.linalg.norm(d.array.sensor_positions, axis=1) <= 1.0 + 1e-6)
    if objective == "A":
        assert d.refined <= ref * 1.02
    else:  # D: -log det, compare the determinants
        assert d.refined <= ref + np.log(1.02)
    if n == 4:
        assert d.refined <= ref * (1 + 1e-6)


def test_optimize_bad_input():
    from errbudget.analysis.design import optimize

    with pytest.raises(ValueError, match="n_sensors"):
        optimize(3)
    with pytest.raises(ValueError, match="objective"):
        optimize(4, objective="Z")
    with pytest.raises(ValueError, match="region"):
        optimize(4, region=("sphere", 0.0))
    with pytest.raises(ValueError, match="region"):
        optimize(4, region=np.zeros((0, 3)))
    with pytest.raises(ValueError, match="omega"):
        optimize(4, omega="sideways")
    with pytest.raises(ValueError, match="n_candidates"):
        optimize(6, n_candidates=5)
    with pytest.raises(ValueError, match="sigma"):
        optimize(4, sigma=-1.0)
    with pytest.raises(TypeError, match="n_candidates"):
        optimize(4, n_candidates="many")
    with pytest.raises(TypeError, match="n_sensors"):  # issue 9: a string is refused as a type, not read as 4
        optimize("4")
    with pytest.raises(ValueError, match="roundings"):
        optimize(4, roundings=-1)
    with pytest.raises(TypeError, match="refine"):
        optimize(4, refine="yes")


def test_design_cli_writes_a_config_that_simulate_reads(tmp_path):
    from click.testing import CliRunner

    from errbudget.cli import main
    from errbudget.config import load_config

    out = tmp_path / "d.toml"
    res = CliRunner().invoke(main, ["design", "--n", "4", "--radius", "0.5", "--candidates", "300", "--out", str(out)])
    assert res.exit_code == 0, res.output
    cfg = load_config(out)
    assert cfg.array.n_sensors == 4 and np.all(np.linalg.norm(cfg.array.sensor_positions, axis=1) <= 0.5 + 1e-6)
    assert CliRunner().invoke(main, ["design", "--n", "2", "--radius", "1"]).exit_code == 2


def test_budget_criterion_is_the_linearised_budget():
    """criterion='budget': the relaxation's objective is the white-noise row of the linearised
    budget (errbudget.budget, an independent route through CasADi), averaged over directions;
    the 6-triad optimum matches the octahedron."""
    from errbudget.analysis.design import _directions, optimize

    d = optimize(6, ("sphere", 1.0), "A", n_candidates=300, roundings=30, criterion="budget")
    dirs = _directions("average")
    ref = np.mean([eb.budget(d.array, w, eb.SensorErrors(noise=1.0)).total_rms ** 2 for w in dirs])
    assert d.refined == pytest.approx(ref, rel=1e-6)
    octa = np.mean([eb.budget(eb.Array.octahedron(1.0), w, eb.SensorErrors(noise=1.0)).total_rms ** 2
                    for w in dirs])
    assert d.refined <= octa * 1.02
    with pytest.raises(ValueError, match="criterion"):
        optimize(6, objective="D", criterion="budget")


def test_single_axis_design_is_observable_by_ml():
    from errbudget.analysis.design import optimize

    d = optimize(10, ("sphere", 1.0), "A", n_candidates=120, roundings=20, kind="single", refine=False)
    assert d.array.n_elements == 10 and np.isfinite(d.refined)
    w = np.array([0.4, -0.3, 0.8])
    r = eb.simulate(d.array, eb.ConstantRotation(w), eb.SensorErrors(noise=1e-5), duration=250.0, estimator="ml")
    assert np.abs(r.error).mean() < 1e-3
    with pytest.raises(ValueError, match="n_sensors"):
        optimize(8, kind="single")


# ----------------------------------------------------------------------------- physical units
def test_rms_bound_is_the_crb():
    """rms_bound in rad/s: one direction is crb's rms_omega at omega = w u; 'average' and 'worst' are the root
    mean and the largest of crb's traces over the design's 12 directions, and 'average' is sqrt(A) / |omega|
    with A the design criterion at the same sigma (the conversion of optimize's criteria)."""
    from errbudget.analysis.design import _directions, design_objective, rms_bound

    arr = eb.Array.paper(0.3)
    u = np.array([0.3, -0.4, 0.5])
    assert rms_bound(arr, SIG, w=2.0, omega=u) == pytest.approx(crb(arr, 2.0 * u / np.linalg.norm(u), SIG).rms_omega,
                                                                rel=1e-12)
    traces = [np.trace(crb(arr, 2.0 * v, SIG).omega) for v in _directions("average")]
    assert rms_bound(arr, SIG, 2.0) == pytest.approx(np.sqrt(np.mean(traces)), rel=1e-12)
    assert rms_bound(arr, SIG, 2.0, "worst") == pytest.approx(np.sqrt(np.max(traces)), rel=1e-12)
    A = design_objective(arr.positions, arr.directions, _directions("average"), "A", sigma=SIG)
    assert rms_bound(arr, SIG, 2.0) == pytest.approx(np.sqrt(A) / 2.0, rel=1e-9)
    with pytest.raises(ValueError, match="^w"):
        rms_bound(arr, SIG, w=0.0)
    with pytest.raises(ValueError, match="^omega"):
        rms_bound(arr, SIG, omega="sideways")


def test_bounding_sphere():
    """Exact for the paper's layout (centre (l/3)(1,1,1), radius l sqrt(2/3)); on random sets it holds every
    point and matches the smallest ball found by SLSQP on the convex problem min t, |p_i - c|^2 <= t."""
    from scipy.optimize import minimize

    from errbudget.analysis.design import bounding_sphere

    c, r = bounding_sphere(eb.Array.paper(0.2).sensor_positions)
    np.testing.assert_allclose(c, np.full(3, 0.2 / 3), atol=1e-15)
    assert r == pytest.approx(0.2 * np.sqrt(2 / 3), rel=1e-14)
    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 5, 12, 40):
        P = rng.normal(size=(n, 3)) * [1.0, 0.5, 2.0]
        c, r = bounding_sphere(P)
        assert np.all(np.linalg.norm(P - c, axis=1) <= r * (1 + 1e-12) + 1e-15)
        x0 = np.append(P.mean(axis=0), np.max(np.sum((P - P.mean(axis=0)) ** 2, axis=1)))
        ref = minimize(lambda x: x[3], x0, method="SLSQP", options={"ftol": 1e-14, "maxiter": 500},
                       constraints=[{"type": "ineq", "fun": lambda x: x[3] - np.sum((P - x[:3]) ** 2, axis=1)}])
        assert r == pytest.approx(np.sqrt(ref.x[3]), rel=1e-6, abs=1e-12)


@pytest.fixture(scope="module")
def design4():
    """4 triads in a sphere of radius 0.5 m (the relaxation's status warning is tested below)."""
    import warnings

    from errbudget.analysis.design import RelaxationWarning, optimize

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RelaxationWarning)
        return optimize(4, ("sphere", 0.5), "A", n_candidates=200, roundings=50)


def test_design_in_physical_units_and_the_comparison(design4):
    """The design carries its solver's status; its rms bound is sqrt(refined) sigma / |omega| (refined at unit
    noise, in the region's size); against the standard layouts in the same sphere it is at least as good as
    the tetrahedron (gain >= 1), and the paper's layout is the largest that fits (l = R sqrt(3/2))."""
    from errbudget.analysis.design import compare_layouts, rms_bound

    d = design4
    assert d.status in ("optimal", "optimal_inaccurate") and d.status == d.settings["status"]
    assert d.solver == "CLARABEL" and d.settings["sigma"] == 1.0
    assert d.rms_bound(SIG, 3.0) == pytest.approx(np.sqrt(d.refined) * SIG / 3.0, rel=1e-9)
    rows = compare_layouts(d, sigma=SIG, w=3.0)
    names = [r.name for r in rows]
    assert names[0] == d.array.name and [n.split("(")[0] for n in names[1:]] == ["tetrahedron", "octahedron", "cube",
                                                                                  "paper"]
    assert rows[0].gain == 1.0 and rows[0].rms_bound_rad_s == pytest.approx(d.rms_bound(SIG, 3.0), rel=1e-12)
    assert [(r.n_sensors, r.n_elements) for r in rows[1:]] == [(4, 12), (6, 18), (8, 24), (4, 12)]
    assert rows[1].gain >= 1.0, rows[1].gain  # the design is no worse than the regular tetrahedron
    assert rows[1].gain < 1.0 + 1e-4  # ... which is optimal for 4 triads (to the optimiser's tolerance)
    for r in rows[1:]:
        radii = np.linalg.norm(r.array.sensor_positions, axis=1)
        assert radii.max() == pytest.approx(0.5, rel=1e-12)
        assert r.rms_bound_rad_s == pytest.approx(rms_bound(r.array, SIG, 3.0), rel=1e-12)
        assert r.gain == pytest.approx(r.rms_bound_rad_s / rows[0].rms_bound_rad_s, rel=1e-12)
    # the paper row: l = R sqrt(3/2), re-centred; the bound does not depend on where the array sits
    l = 0.5 * np.sqrt(1.5)
    assert rows[4].rms_bound_rad_s == pytest.approx(rms_bound(eb.Array.paper(l), SIG, 3.0), rel=1e-9)
    # the tetrahedron's A criterion is 27/32 / R^2 (unit noise, |omega| = 1) over these directions
    assert rows[1].rms_bound_rad_s == pytest.approx(np.sqrt(27 / 32) / 0.5 * SIG / 3.0, rel=1e-9)
    with pytest.raises(ValueError, match="^radius"):
        compare_layouts(d, radius=0.4)
    with pytest.raises(TypeError, match="^design_or_array"):
        compare_layouts(np.eye(3))


def test_relaxation_status_warns_unless_optimal(monkeypatch):
    """The status alone does not warn: 'optimal_inaccurate' (CLARABEL's usual end here) is accepted when the
    certificate bounds the relaxation within RELAXATION_GAP; a certificate that fails warns (RelaxationWarning, a
    ValidityWarning) and names the status and the gap. The status and then the certificate are mocked."""
    import warnings

    import errbudget.analysis.design as design

    kw = dict(n_candidates=60, roundings=5, refine=False)
    for status in ("optimal", "optimal_inaccurate"):
        monkeypatch.setattr(design, "_solver_report", lambda prob, s=status: (s, "CLARABEL", 11))
        with warnings.catch_warnings():
            warnings.simplefilter("error", design.RelaxationWarning)
            d = design.optimize(4, **kw)
        assert (d.status, d.solver, d.settings["iterations"]) == (status, "CLARABEL", 11)
        assert d.verified and d.gap <= design.RELAXATION_GAP
    monkeypatch.setattr(design, "certify_relaxation", lambda *a, **k: (1.0, 0.9))
    with pytest.warns(design.RelaxationWarning, match="status 'optimal_inaccurate'.*relative gap 0.1"):
        d = design.optimize(4, **kw)
    assert d.status == "optimal_inaccurate" and not d.verified and d.gap == pytest.approx(0.1)
    assert issubclass(design.RelaxationWarning, eb.ValidityWarning)


def test_optimal_like_the_paper_layout():
    """The optimum of 4 triads in the paper layout's bounding sphere (radius l sqrt(2/3), not the centroid's
    l sqrt(11)/4) is the tetrahedron: the gain is the paper row's of compare_layouts, 1.203."""
    import warnings

    from errbudget.analysis.design import RelaxationWarning, compare_layouts, optimal_like

    l = 0.1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RelaxationWarning)
        o = optimal_like(eb.Array.paper(l), SIG, w=0.5)
    assert o.radius == pytest.approx(l * np.sqrt(2 / 3), rel=1e-12)
    np.testing.assert_allclose(o.centre, np.full(3, l / 3), atol=1e-15)
    assert o.design.array.n_sensors == 4 and o.design.settings["kind"] == "triads"
    assert o.rms_design == pytest.approx(o.design.rms_bound(SIG, 0.5), rel=1e-12)
    paper_row = compare_layouts(eb.Array.tetrahedron(o.radius), sigma=SIG, w=0.5)[4]
    assert o.gain == pytest.approx(paper_row.gain, rel=1e-4)
    assert 1.2 < o.gain < 1.21


def test_design_cli_prints_the_bound_in_rad_s(tmp_path):
    """The CLI prints (and writes as comments) the rms bound at --sigma and --w, the layouts' table and the
    solver's status; a bad --sigma is refused before the optimisation."""
    import re

    from click.testing import CliRunner

    from errbudget.analysis.design import rms_bound
    from errbudget.cli import main
    from errbudget.config import load_config

    out = tmp_path / "d.toml"
    res = CliRunner().invoke(main, ["design", "--n", "4", "--radius", "0.5", "--candidates", "200", "--sigma", "1e-4",
                                    "--w", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    m = re.search(r"rms bound on omega: (\S+) rad/s \(Cramer-Rao, per sample; the average of 12 omega directions, "
                  r"at sigma = 0.0001 m/s\^2 per element and \|omega\| = 2 rad/s\)", res.output)
    assert m, res.output
    arr = load_config(out).array
    assert float(m.group(1)) == pytest.approx(rms_bound(arr, 1e-4, 2.0), rel=1e-4)
    table = re.findall(r"^  (tetrahedron|octahedron|cube|paper)\(.*?\)\s+(\d+)\s+(\d+)\s+(\S+)\s+(\S+)$", res.output,
                       re.M)
    assert [t[0] for t in table] == ["tetrahedron", "octahedron", "cube", "paper"]
    assert float(table[0][3]) == pytest.approx(np.sqrt(27 / 32) / 0.5 * 1e-4 / 2, rel=1e-4)
    assert float(table[0][4]) >= 1.0
    assert re.search(r"^solver: CLARABEL, relaxation status optimal", res.output, re.M)
    text = out.read_text()
    assert "# rms bound on omega: " + m.group(1) + " rad/s" in text and "#   tetrahedron(R=0.5 m)" in text
    assert "# solver: CLARABEL, relaxation status" in text
    bad = CliRunner().invoke(main, ["design", "--n", "4", "--radius", "0.5", "--sigma", "-1",
                                    "--out", str(tmp_path / "e.toml")])
    assert bad.exit_code == 2 and "option --sigma" in bad.output


def test_criterion_is_inf_for_a_singular_information():
    """Radial single-axis elements (d = r/|r|) carry no information on alpha (r x d = 0): the Fisher
    information is singular (rank < 9) and errbudget.Array refuses them. The design criterion is inf (it was
    finite, 8.6, when only the Schur complement of the singular (alpha, s) block was tested; optimize's
    single-axis designs on 200 candidates were then refused as arrays)."""
    from errbudget.analysis.design import _directions, design_objective
    from errbudget.model.geometry import model_rows

    P = np.random.default_rng(0).normal(size=(10, 3))
    assert np.linalg.matrix_rank(model_rows(P, P / np.linalg.norm(P, axis=1, keepdims=True), [0.3, -0.5, 0.8])) < 9
    with pytest.raises(ValueError, match="nonlinearly either"):
        eb.Array(P, P, nonlinear=True)
    assert design_objective(P, P, _directions("average")) == np.inf


# ------------------------------------------------------------------ the relaxation's certificate (issue 23 e)
def _relaxation(n=6, candidates=200, objective="A", omega="average", **kw):
    """optimize's relaxation data: (Design, blocks, solver weights), by spying on certify_relaxation."""
    import warnings

    import errbudget.analysis.design as design

    seen = {}
    real = design.certify_relaxation

    def spy(blocks, weights, *a, **k):
        seen.update(blocks=blocks, weights=np.array(weights))
        return real(blocks, weights, *a, **k)

    design.certify_relaxation = spy
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", design.RelaxationWarning)
            d = design.optimize(n, ("sphere", 1.0), objective, omega, n_candidates=candidates, **kw)
    finally:
        design.certify_relaxation = real
    return d, seen["blocks"], seen["weights"]


@pytest.mark.parametrize("n", [4, 6, 8])
def test_the_default_design_is_certified_without_a_warning(n):
    """The README's design (A, averaged over 12 directions) on N = 4, 6, 8 triads: CLARABEL ends
    'optimal_inaccurate' (or 'optimal'), and the certificate (polished weights, first order) bounds the relaxation
    within RELAXATION_GAP, so no RelaxationWarning; 'relaxed' lies between the certificate's bounds, and the lower
    bound is below the exact criterion of every 0/1 choice of N candidates (the rounded design among them)."""
    from errbudget.analysis.design import RELAXATION_GAP, certify_relaxation

    d, blocks, w = _relaxation(n, roundings=20, refine=False)
    assert d.status in ("optimal", "optimal_inaccurate") and d.verified
    assert d.gap <= RELAXATION_GAP and d.settings["relaxation_gap"] == d.gap
    upper, lower = certify_relaxation(blocks, w, n)
    assert lower <= d.relaxed <= upper + RELAXATION_GAP and (upper - lower) / upper <= RELAXATION_GAP
    assert lower <= d.rounded
    rng = np.random.default_rng(0)
    for _ in range(20):  # random 0/1 designs on the grid: each a feasible point of the relaxation
        x = np.zeros(len(w))
        x[rng.choice(len(w), n, replace=False)] = 1.0
        try:
            f = np.mean([np.trace(E.T @ np.linalg.solve(np.einsum("m,mki,mkj->ij", x, R, R), E)) for R, E in blocks])
        except np.linalg.LinAlgError:
            continue
        assert f >= lower


def test_the_certificate_can_fail():
    """Weights that are not the optimum (uniform over the candidates, or the solver stopped after 4 iterations)
    give a bracket far wider than RELAXATION_GAP: a wrong solution is found, and optimize warns."""
    import cvxpy as cp

    import errbudget.analysis.design as design

    d, blocks, w = _relaxation(6, roundings=0, refine=False)
    upper, lower = design.certify_relaxation(blocks, np.full(len(w), 6 / len(w)), 6)
    assert (upper - lower) / upper > 100 * design.RELAXATION_GAP
    solve = cp.Problem.solve

    def early(self, *a, **k):
        return solve(self, *a, **{**k, "max_iter": 4})

    cp.Problem.solve = early
    try:
        with pytest.warns(design.RelaxationWarning, match="certificate fails"):
            d = design.optimize(6, ("sphere", 1.0), n_candidates=200, roundings=0, refine=False)
    finally:
        cp.Problem.solve = solve
    assert not d.verified and d.gap > design.RELAXATION_GAP


@pytest.mark.parametrize("objective, omega", [("A", "worst"), ("D", "average"), ("E", "average")])
def test_the_other_objectives_are_bounded_by_the_certificate(objective, omega):
    """D, E and the worst direction: the first-order certificate (E through the solver's multipliers of S >= t I)
    brackets the solver's value; it is what decides the warning (none when the bracket is within the gap)."""
    import warnings

    import errbudget.analysis.design as design

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        d = design.optimize(6, ("sphere", 1.0), objective, omega, n_candidates=200, roundings=0, refine=False)
    warned = any(issubclass(r.category, design.RelaxationWarning) for r in rec)
    assert warned == (not d.verified)
    assert np.isfinite(d.gap) and d.gap >= 0


def test_design_cli_says_already_optimal_and_certified(tmp_path):
    """The README's 'errbudget design --n 6 --radius 1': no warning, the relaxation certified, and the octahedron (6
    triads, gain 1.000) named already optimal."""
    from click.testing import CliRunner

    from errbudget.cli import main

    r = CliRunner().invoke(main, ["design", "--n", "6", "--radius", "1", "--out", str(tmp_path / "d.toml")])
    assert r.exit_code == 0, r.output
    assert "Warning" not in r.output
    assert "the octahedron(R=1 m) (as many sensors) is already optimal (gain 1.00x)" in r.output
    assert "relaxation status optimal" in r.output and ", certified: its optimum is within" in r.output
