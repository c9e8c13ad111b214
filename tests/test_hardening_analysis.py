"""Issue 9 (defects 5 and 9, analysis part): no silent NaN and no unchecked parameter in the
linearised budget, the stability figures, the Cramer-Rao bound and design, and the Allan deviation.

Each test names the defect it shows; every one of them failed on the seam commit 0ea488c (NaN,
inf, a bare numpy/LAPACK message, an IndexError or an OverflowError) unless stated. The last test
is a table of probes over every public function of the four modules: a wrong type, NaN/inf, zero,
a negative, huge or tiny values, empty arrays, wrong shapes; each must end in a ValueError or
TypeError whose message starts with the parameter's name.
"""
import warnings

import allantools
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis import allan, design, linear_budget, stability

P = eb.Array.paper(1.0)
NINE = eb.Array.nine_single_axis(1.0)
NOISE = eb.SensorErrors(noise=1e-5)
ERR = eb.SensorErrors(noise=1e-5, position_error=1e-6, bias=eb.BiasDrift(1e-9))
SIG = 7.6e-5 / np.sqrt(3)
Y = np.random.default_rng(0).standard_normal((5000, 3))  # white rate noise, 1 per sample


# ------------------------------------------------------------------ defect 5: the linearised budget
@pytest.mark.parametrize("array, estimator, omega, why", [
    (NINE, "rotated", [1.0, 0.0, 0.0], "nine-single-axis completion"),
    (NINE, "rotated", [1.0, 1.0, 0.0], "nine-single-axis completion"),
    (P, "naive", [1.0, 0.0, 0.0], "naive estimator's square root"),
    (P, "naive", [1.0, 1e-9, 1e-9], "naive estimator's square root"),  # rounding makes M_ii = 0 there
])
def test_singular_linearisation_is_refused_not_nan(array, estimator, omega, why):
    """Defect 5: budget(...).total_rms was NaN (and the CLI printed a table of nan). The slope of the
    naive square root is infinite at a zero component, the nine-single-axis completion divides by
    omega_j omega_k: a ValueError naming omega, the reason and the Monte Carlo to use instead."""
    with pytest.raises(ValueError, match=r"^omega: the linearised budget is singular") as exc:
        eb.budget(array, omega, NOISE, estimator=estimator)
    assert why in str(exc.value) and "errbudget.ensemble" in str(exc.value)


def test_the_monte_carlo_is_finite_where_the_budget_is_refused():
    """What the message recommends works there: the ensemble's errors are finite (and small)."""
    e = eb.ensemble(NINE, [1.0, 0.0, 0.0], NOISE, 64, seed=1)
    assert np.all(np.isfinite(e.error)) and np.all(e.error.std(axis=0) < 0.1)


def test_covariances_many_names_the_bad_configuration():
    """Defect 5, vectorised: one bad omega among many is named by its index (was a NaN slice)."""
    w = np.array([[1.0, 1.0, 1.0], [0.3, -0.5, 0.8], [1.0, 0.0, 0.0], [0.2, 0.4, 0.6]])
    with pytest.raises(ValueError, match=r"^omega: .*omega\[2\] = \[1\.0, 0\.0, 0\.0\] \(1 of 4 configurations"):
        eb.covariances_many(P, w, NOISE, estimator="naive")
    ok = eb.covariances_many(P, w[[0, 1, 3]], NOISE, estimator="naive")
    assert all(np.all(np.isfinite(v)) for v in ok.values())


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(omega=[1e200, 1e200, 1e200]), "^omega: .*overflows"),  # NaN before
    # the seam said '|omega| = 0' (the norm underflowed): now the reason
    (dict(omega=[1e-200, 1e-200, 1e-200], errors=NOISE), "^omega: .*underflows"),
    (dict(omega=[1e-160, 1e-160, 1e-160], errors=NOISE), "^omega: .*beyond the float range"),  # inf before
    (dict(alpha=[1e300, 0.0, 0.0]), "^alpha: "),
    # errors=SensorErrors(noise=1e200) is refused where it is given (SOURCE_MAX; tests/test_hardening_model.py)
    (dict(duration=1e300), "^duration: "),  # the bias drift after 1e300 s: its square
])
def test_budget_beyond_the_float_range_is_refused(kwargs, pattern):
    """Defect 5: finite input whose second moments leave the float range gave nan/inf rows."""
    args = dict(array=P, omega=[1.0, 1.0, 1.0], errors=ERR, duration=100.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=pattern):
        eb.budget(**args)


def test_budget_far_from_first_order_says_so():
    """A budget whose rms error is a large part of |omega| states that first order is doubtful there."""
    with pytest.warns(eb.LinearisationWarning, match="first order is doubtful"):
        b = eb.budget(P, [1e-3, 1e-3, 1e-3], eb.SensorErrors(noise=1e-5))
    assert any("first order is doubtful" in a for a in b.assumptions)
    b = eb.budget(P, [1.0, 1.0, 1.0], eb.SensorErrors(noise=1e-5))
    assert not any("doubtful" in a for a in b.assumptions)


def test_budget_estimator_and_row_lookups_are_clean():
    """Defect 9: estimator=['rotated'] raised 'unhashable type: list'; Budget.row of an array raised
    numpy's 'truth value ... ambiguous'; an absent row is a KeyError that is also a ValueError."""
    with pytest.raises(TypeError, match="^estimator: "):
        eb.budget(P, [1.0, 1.0, 1.0], NOISE, estimator=["rotated"])
    b = eb.budget(P, [1.0, 1.0, 1.0], NOISE)
    with pytest.raises(TypeError, match="^source: "):
        b.row(np.zeros(3))
    with pytest.raises(KeyError):
        b.row("misalignment")
    with pytest.raises(ValueError, match="^source: this budget has no 'misalignment' row"):
        b.row("misalignment")


def test_mean_norm_and_cov_factor_near_the_float_range():
    """E||x|| is linear in the scale: a mean of 1e200 (covariance 1e300) gives 1e200 times the result
    at scale 1 (the squares overflowed to inf before); a stack of covariances of 1e300 is factored
    (eigh of the unscaled stack overflowed)."""
    m, c = np.array([1.0, -2.0, 0.5]), np.diag([1.0, 4.0, 9.0])
    ref = linear_budget.mean_norm(m, 1e-100 * c)  # 1e200 times this: mean 1e200 m, covariance 1e300 c
    assert linear_budget.mean_norm(1e200 * m, 1e300 * c) == pytest.approx(1e200 * ref, rel=1e-12)
    rng = np.random.default_rng(3)
    a = rng.normal(size=(5, 3, 3))
    cov = a @ np.swapaxes(a, 1, 2) * 1e300
    L = linear_budget.cov_factor(cov)
    np.testing.assert_allclose(L @ np.swapaxes(L, 1, 2), cov, rtol=1e-12, atol=1e-12 * np.abs(cov).max())


# ------------------------------------------------------------------ defect 5: the stability figures
def test_noiseless_stability_run_gives_zero_figures_not_nan():
    """Defect 5: a run without error sources gave drift_allan_per_day = nan (log 0, 0/0 weights)."""
    run = stability.stability_run(P, eb.ConstantRotation([1.0, 1.0, 1.0]), None, 1000.0, 1.0)
    sheet = run.sheet
    for field in ("arw", "sigma_min", "drift_allan_per_day", "drift_allan_err_per_day", "drift_fit_per_day",
                  "drift_fit_err_per_day"):
        value = getattr(sheet, field)
        assert np.isfinite(value) and value >= 0, (field, value)
    assert sheet.drift_allan_per_day < 1e-9  # rounding-level error only


def test_zero_curve_gives_zero_figures():
    a = allan.oadev(np.zeros((100, 3)), 1.0)
    assert stability.angle_random_walk(a)[0] == 0.0
    assert stability.drift_from_allan(a)[:2] == (0.0, 0.0)
    sheet = stability.datasheet(a, stability.drift_from_fit(np.arange(100.0), np.zeros((100, 3))))
    assert sheet.drift_fit_per_day == 0.0 and sheet.drift_allan_per_day == 0.0


def test_drift_from_fit_refuses_constant_time():
    """Defect 5: a constant t gave slope nan (0/0) with a RuntimeWarning."""
    with pytest.raises(ValueError, match="^t: expected at least two distinct times"):
        stability.drift_from_fit(np.ones(10), np.arange(10.0))
    with pytest.raises(ValueError, match="^error: expected shape \\(10, C\\)"):  # was numpy's reshape error
        stability.drift_from_fit(np.arange(10.0), np.zeros((9, 3)))


def test_stability_figures_are_linear_in_the_scale():
    """Figures of 1e200 times a series are 1e200 times the figures (the squares overflowed: nan/inf)."""
    t = np.arange(5000.0)
    y = Y + 1e-3 * t[:, None]
    b, be = stability.drift_from_fit(t, y)
    b2, be2 = stability.drift_from_fit(t, 1e200 * y)
    np.testing.assert_allclose(b2, 1e200 * b, rtol=1e-12)
    np.testing.assert_allclose(be2, 1e200 * be, rtol=1e-12)
    R, R_err, _ = stability.drift_from_allan(allan.oadev(y, 1.0))
    R2, R2_err, _ = stability.drift_from_allan(allan.oadev(1e200 * y, 1.0))
    assert R2 == pytest.approx(1e200 * R, rel=1e-12) and R2_err == pytest.approx(1e200 * R_err, rel=1e-12)
    assert stability.angle_random_walk(allan.oadev(1e-200 * y, 1.0))[0] == pytest.approx(
        1e-200 * stability.angle_random_walk(allan.oadev(y, 1.0))[0], rel=1e-12)


@pytest.mark.parametrize("which, exc", [(3, ValueError), (-1, ValueError), (None, TypeError), ("x", ValueError),
                                        (1.5, TypeError), (True, TypeError), ([0], TypeError)])
def test_which_is_checked(which, exc):
    """Defect 9: which=3 raised IndexError, None a TypeError from int(), 'x' int()'s ValueError,
    True and -1 were read as components 1 and 2."""
    a = allan.oadev(Y, 1.0)
    for f in (stability.angle_random_walk, stability.bias_instability, stability.drift_from_allan,
              lambda adev, which: adev.interval(which=which)):
        with pytest.raises(exc, match="^which: expected 'total' or a component index 0 .. 2"):
            f(a, which)


def test_stability_run_checks_its_own_parameters():
    with pytest.raises(TypeError, match="^progress: "):
        stability.stability_run(P, eb.ConstantRotation([1.0, 1.0, 1.0]), NOISE, 100.0, 1.0, progress="yes")
    with pytest.raises(ValueError, match="^duration: 2 samples"):  # was StreamingAllan's 'n: ...'
        stability.stability_run(P, eb.ConstantRotation([1.0, 1.0, 1.0]), NOISE, 2.0, 1.0)


# ------------------------------------------------------------------ defects 5 and 9: the bound
def test_crb_tiny_sigma_is_refused_without_lapack_noise(capfd):
    """Defect 5: crb(sigma=1e-300) returned nan and LAPACK wrote 'On entry to DLASCL ...' on stderr."""
    with pytest.raises(ValueError, match=r"^sigma: expected white noise within the float range"):
        design.crb(P, [1.0, 1.0, 1.0], 1e-300)
    assert capfd.readouterr().err == ""


def test_crb_sigma_per_element_shape_and_huge_gyro():
    """Defect 9: sigma of the wrong length raised numpy's broadcast error; gyro_sigma=1e300 an
    OverflowError (a gyro that noisy adds no information: the bound without a gyro)."""
    with pytest.raises(ValueError, match=r"^sigma: expected a number or one value per element, shape \(12,\)"):
        design.crb(P, [1.0, 1.0, 1.0], np.ones(5))
    b = design.crb(P, [1.0, 1.0, 1.0], SIG, gyro_sigma=1e300)
    assert b.rms_omega == pytest.approx(design.crb(P, [1.0, 1.0, 1.0], SIG).rms_omega, rel=1e-12)
    with pytest.raises(ValueError, match="^gyro_sigma: "):
        design.crb(P, [1.0, 1.0, 1.0], SIG, gyro_sigma=1e-300)


@pytest.mark.parametrize("size", [1e-8, 1e-6, 1e3, 1e6])
def test_crb_does_not_depend_on_units(size):
    """The bound scales exactly as 1/(l |omega|) (DESIGN: Skog et al. 2016). The singularity test on
    the unscaled information refused arrays of 1e-6 m or 1e6 m (or |omega| = 1e8) as 'singular';
    it now runs on the information scaled to a unit diagonal."""
    ref = design.crb(P, [1.0, 1.0, 1.0], SIG).rms_omega
    assert design.crb(eb.Array.paper(size), [1.0, 1.0, 1.0], SIG).rms_omega * size == pytest.approx(ref, rel=1e-9)
    assert design.crb(P, [size, size, size], SIG).rms_omega * size == pytest.approx(ref, rel=1e-9)


def test_efficiency_needs_varying_estimates():
    b = design.crb(P, [1.0, 1.0, 1.0], SIG)
    with pytest.raises(ValueError, match="^omega_hat: component 0 does not vary"):  # was inf
        b.efficiency(np.ones((10, 3)), [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="^omega_hat: expected shape \\(n, 3\\) with n >= 2"):  # was nan
        b.efficiency(np.ones((1, 3)), [1.0, 1.0, 1.0])


# ------------------------------------------------------------------ defect 9: optimize
@pytest.mark.parametrize("n_sensors", [None, "6", 6.5, True, [6]])
def test_optimize_n_sensors_type(n_sensors):
    """Defect 9: optimize("6") was read as a number of sensors by some paths; None a ValueError."""
    with pytest.raises(TypeError, match="^n_sensors: "):
        design.optimize(n_sensors)


def test_optimize_is_invariant_to_the_region_size_and_sigma():
    """The design scales with the region (positions L times, criterion A times sigma^2/L^2). On the
    seam the solver failed for a sphere of 1e-3 m (SolverError) and gave a 'relaxed' bound above
    the rounded value for sigma = 1e-5."""
    kw = dict(n_candidates=150, roundings=10, refine=False, seed=2)
    d1 = design.optimize(4, ("sphere", 1.0), **kw)
    d2 = design.optimize(4, ("sphere", 1e-3), sigma=1e-5, **kw)
    np.testing.assert_allclose(d2.array.positions, 1e-3 * d1.array.positions, rtol=1e-12, atol=1e-18)
    for v1, v2 in ((d1.relaxed, d2.relaxed), (d1.rounded, d2.rounded), (d1.refined, d2.refined)):
        assert v2 == pytest.approx(v1 * (1e-5 / 1e-3) ** 2, rel=1e-9)
    assert d2.relaxed <= d2.rounded * (1 + 1e-6)


@pytest.mark.parametrize("half, roundings", [((0.00979835, 0.0231992, 5.55826), 5), ((0.00979835, 5.55826, 5.55826), 1)])
def test_optimize_in_a_thin_box_is_clean(half, roundings):
    """Found by fuzzing: in a thin box with few candidates CLARABEL failed (a RuntimeError wrapping
    cvxpy's SolverError), or the rounding picked coplanar triads that errbudget.Array then refused
    ('array: the readings determine rank 9 ...', a parameter optimize does not have). Now: a design
    whose triads the Array accepts (they are scored inf otherwise), or a ValueError naming region."""
    import warnings as w

    with w.catch_warnings():
        w.simplefilter("ignore")  # an ill-conditioned (but accepted) design warns: documented
        try:
            d = design.optimize(6, region=("box", half), objective="A", omega="worst", n_candidates=27, seed=3,
                                roundings=roundings)
        except ValueError as exc:
            assert str(exc).startswith("region: "), str(exc)
            return
    assert np.isfinite([d.relaxed, d.rounded, d.refined]).all()
    assert d.array.condition < 1e8


def test_optimize_direction_of_any_size():
    """Found by fuzzing: omega = 1e300 (1, 1, 1) as the design's direction overflowed its norm, became
    0, and the design was refused naming region. A direction is a direction: the same design as (1,1,1)."""
    kw = dict(region=np.random.default_rng(0).uniform(-1, 1, (40, 3)), n_candidates=31, refine=False, roundings=3)
    d1 = design.optimize(4, omega=[1.0, 1.0, 1.0], **kw)
    d2 = design.optimize(4, omega=[1e300, 1e300, 1e300], **kw)
    np.testing.assert_array_equal(d2.array.positions, d1.array.positions)
    assert d2.refined == d1.refined


# ------------------------------------------------------------------ defect 9: the Allan deviation
def test_oadev_names_y():
    """Defect 9: oadev([], 1.0) named a parameter 'n' it does not have; zero columns returned a
    (6, 0) curve."""
    with pytest.raises(ValueError, match="^y: expected at least 3 samples"):
        allan.oadev([], 1.0)
    with pytest.raises(ValueError, match="^y: expected at least one column"):
        allan.oadev(np.zeros((100, 0)), 1.0)


def test_oadev_is_linear_in_y_up_to_the_float_range():
    """Defect 9: oadev(1e300 y) was inf (the phase sum overflowed). The sums now run on a power of
    two per column: 1e300 times the deviation to 1e-12 (and 2^-e scaling is exact), and the
    unscaled curve still equals allantools' (DESIGN: the reference for ours, ~1e-12)."""
    base = allan.oadev(Y, 1.0)
    for scale in (1e300, 1e-300, 2.0**-1000):
        np.testing.assert_allclose(allan.oadev(scale * Y, 1.0).dev, scale * base.dev, rtol=1e-12)
    np.testing.assert_allclose(allan.oadev(1e300 * Y, 1.0).total, 1e300 * base.total, rtol=1e-12)
    for c in range(3):
        tau, dev, _, _ = allantools.oadev(Y[:, c], rate=1.0, data_type="freq", taus="octave")
        np.testing.assert_allclose(base.tau, tau, rtol=1e-15)
        np.testing.assert_allclose(base.dev[:, c], dev, rtol=1e-12)
    acc = allan.StreamingAllan(1.0, len(Y))
    for part in np.array_split(1e300 * Y, 7):
        acc.update(part)
    np.testing.assert_allclose(acc.result().dev, 1e300 * base.dev, rtol=1e-12)
    lo, hi = allan.oadev(1e300 * Y, 1.0).interval()
    assert np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))


def test_oadev_long_run_streamed_at_large_scale():
    """A run long enough for the factors summed from the stored phase (2 m > 2^15), scaled by 1e300:
    the streamed deviation equals the whole-array one."""
    rng = np.random.default_rng(5)
    y = 1e300 * (rng.standard_normal((80_000, 2)) + 1e-4 * np.arange(80_000)[:, None])
    acc = allan.StreamingAllan(0.25, len(y), n_components=2)
    assert acc._ms_long.size > 0
    for part in np.array_split(y, 5):
        acc.update(part)
    whole = allan.oadev(y, 0.25).dev
    assert np.all(np.isfinite(whole))  # both were inf on the seam
    np.testing.assert_allclose(acc.result().dev, whole, rtol=1e-12)


def test_edf_domain():
    """edf_simple outside its domain gave nan (log of a negative) or read True as alpha = 1."""
    with pytest.raises(ValueError, match="^m: a factor needs at least 2 second differences"):
        allan.edf_simple(10, 5, 1)
    with pytest.raises(TypeError, match="^alpha: "):
        allan.edf_simple(100, 2, True)
    assert np.all(np.isfinite(allan.edf_simple(2**53, [1, 2**20], -1)))


# ------------------------------------------------------------------ item 3: a table of probes
ADEV = allan.oadev(Y, 1.0)
CRB = design.crb(P, [1.0, 1.0, 1.0], SIG)
BUDGET = eb.budget(P, [1.0, 1.0, 1.0], ERR, duration=100.0)
W1 = [1.0, 1.0, 1.0]
PROBES = [
    # budget, covariances_many
    ("budget/array", lambda: eb.budget(np.eye(3), W1, ERR), TypeError, "array"),
    ("budget/omega str", lambda: eb.budget(P, "x", ERR), TypeError, "omega"),
    ("budget/omega ragged", lambda: eb.budget(P, [[1, 2], [3]], ERR), TypeError, "omega"),
    ("budget/omega nan", lambda: eb.budget(P, [1, np.nan, 1], ERR), ValueError, "omega"),
    ("budget/omega zero", lambda: eb.budget(P, [0, 0, 0], ERR), ValueError, "omega"),
    ("budget/omega stack", lambda: eb.budget(P, np.ones((2, 3)), ERR), ValueError, "omega"),
    ("budget/errors", lambda: eb.budget(P, W1, {"noise": 1e-5}), TypeError, "errors"),
    ("budget/errors None", lambda: eb.budget(P, W1, None), TypeError, "errors"),
    ("budget/alpha shape", lambda: eb.budget(P, W1, ERR, alpha=[1, 2]), ValueError, "alpha"),
    ("budget/alpha inf", lambda: eb.budget(P, W1, ERR, alpha=[np.inf, 0, 0]), ValueError, "alpha"),
    ("budget/estimator list", lambda: eb.budget(P, W1, ERR, estimator=["rotated"]), TypeError, "estimator"),
    ("budget/estimator None", lambda: eb.budget(P, W1, ERR, estimator=None), TypeError, "estimator"),
    ("budget/estimator ml", lambda: eb.budget(P, W1, ERR, estimator="ml"), ValueError, "estimator"),
    ("budget/average 0", lambda: eb.budget(P, W1, ERR, average=0), ValueError, "average"),
    ("budget/average str", lambda: eb.budget(P, W1, ERR, average="3"), TypeError, "average"),
    ("budget/average 1.5", lambda: eb.budget(P, W1, ERR, average=1.5), TypeError, "average"),
    ("budget/average bool", lambda: eb.budget(P, W1, ERR, average=True), TypeError, "average"),
    ("budget/duration list", lambda: eb.budget(P, W1, ERR, duration=[3.0]), TypeError, "duration"),
    ("budget/duration neg", lambda: eb.budget(P, W1, ERR, duration=-1.0), ValueError, "duration"),
    ("budget/duration nan", lambda: eb.budget(P, W1, ERR, duration=np.nan), ValueError, "duration"),
    ("budget/duration zero", lambda: eb.budget(P, W1, ERR, duration=0.0), ValueError, "duration"),
    ("covariances_many/omega empty", lambda: eb.covariances_many(P, np.zeros((0, 3)), ERR), ValueError, "omega"),
    ("covariances_many/omega cube", lambda: eb.covariances_many(P, np.ones((2, 2, 3)), ERR), ValueError, "omega"),
    ("covariances_many/alpha rows", lambda: eb.covariances_many(P, np.ones((3, 3)), ERR, alpha=np.ones((2, 3))),
     ValueError, "alpha"),
    ("mean_norm/mean shape", lambda: linear_budget.mean_norm([1, 2], np.eye(3)), ValueError, "mean"),
    ("mean_norm/mean scalar", lambda: linear_budget.mean_norm(1.0, np.eye(3)), ValueError, "mean"),
    ("mean_norm/cov shape", lambda: linear_budget.mean_norm([1, 2, 3], np.eye(2)), ValueError, "cov"),
    ("mean_norm/cov nan", lambda: linear_budget.mean_norm([1, 2, 3], np.full((3, 3), np.nan)), ValueError, "cov"),
    ("mean_norm/cov stack", lambda: linear_budget.mean_norm(np.ones((4, 3)), np.ones((5, 3, 3))), ValueError, "cov"),
    ("mean_norm/n 1", lambda: linear_budget.mean_norm([1, 2, 3], np.eye(3), n=1), ValueError, "n"),
    ("mean_norm/n huge", lambda: linear_budget.mean_norm([1, 2, 3], np.eye(3), n=10**15), ValueError, "n"),
    ("mean_norm/seed neg", lambda: linear_budget.mean_norm([1, 2, 3], np.eye(3), seed=-1), ValueError, "seed"),
    ("mean_norm/seed str", lambda: linear_budget.mean_norm([1, 2, 3], np.eye(3), seed="x"), TypeError, "seed"),
    ("cov_factor/str", lambda: linear_budget.cov_factor("x"), TypeError, "cov"),
    ("cov_factor/empty", lambda: linear_budget.cov_factor([]), ValueError, "cov"),
    ("cov_factor/inf", lambda: linear_budget.cov_factor(np.full((3, 3), np.inf)), ValueError, "cov"),
    ("Budget.row/None", lambda: BUDGET.row(None), TypeError, "source"),
    ("Budget.row/absent", lambda: BUDGET.row("scale_factor"), ValueError, "source"),
    # stability
    ("angle_random_walk/adev", lambda: stability.angle_random_walk(np.ones(3)), TypeError, "adev"),
    ("angle_random_walk/which", lambda: stability.angle_random_walk(ADEV, 3), ValueError, "which"),
    ("bias_instability/which None", lambda: stability.bias_instability(ADEV, None), TypeError, "which"),
    ("drift_from_allan/which str", lambda: stability.drift_from_allan(ADEV, "x"), ValueError, "which"),
    ("drift_from_allan/arw str", lambda: stability.drift_from_allan(ADEV, arw="abc"), TypeError, "arw"),
    ("drift_from_allan/arw neg", lambda: stability.drift_from_allan(ADEV, arw=-1.0), ValueError, "arw"),
    ("drift_from_allan/arw nan", lambda: stability.drift_from_allan(ADEV, arw=np.nan), ValueError, "arw"),
    ("drift_from_allan/arw list", lambda: stability.drift_from_allan(ADEV, arw=[1.0]), TypeError, "arw"),
    ("drift_from_fit/t str", lambda: stability.drift_from_fit("x", Y), TypeError, "t"),
    ("drift_from_fit/t 2-D", lambda: stability.drift_from_fit(Y, Y), ValueError, "t"),
    ("drift_from_fit/t nan", lambda: stability.drift_from_fit([0, np.nan, 2], np.zeros(3)), ValueError, "t"),
    ("drift_from_fit/t const", lambda: stability.drift_from_fit(np.zeros(5), np.arange(5.0)), ValueError, "t"),
    ("drift_from_fit/t few", lambda: stability.drift_from_fit([0.0, 1.0], [0.0, 1.0]), ValueError, "t"),
    ("drift_from_fit/error rows", lambda: stability.drift_from_fit(np.arange(4.0), np.zeros(5)), ValueError, "error"),
    ("drift_from_fit/error cols", lambda: stability.drift_from_fit(np.arange(4.0), np.zeros((4, 0))), ValueError,
     "error"),
    ("drift_from_fit/error cube", lambda: stability.drift_from_fit(np.arange(2.0), np.zeros((2, 2, 2))), ValueError,
     "error"),
    ("drift_from_fit/error inf", lambda: stability.drift_from_fit(np.arange(3.0), [0, np.inf, 0]), ValueError,
     "error"),
    ("LineFit/n_components 0", lambda: stability.LineFit(0), ValueError, "n_components"),
    ("LineFit/n_components str", lambda: stability.LineFit("3"), TypeError, "n_components"),
    ("LineFit/n_components huge", lambda: stability.LineFit(10**30), ValueError, "n_components"),
    ("LineFit.update/e shape", lambda: stability.LineFit(3).update(np.arange(4.0), np.zeros((4, 2))), ValueError,
     "e"),
    ("LineFit.update/t None", lambda: stability.LineFit(3).update(None, np.zeros((1, 3))), ValueError, "t"),
    ("LineFit.slope/empty", lambda: stability.LineFit(3).slope(), ValueError, "t"),
    ("datasheet/adev", lambda: stability.datasheet(None), TypeError, "adev"),
    ("datasheet/fit str", lambda: stability.datasheet(ADEV, "ab"), TypeError, "fit"),
    ("datasheet/fit shapes", lambda: stability.datasheet(ADEV, (np.zeros(3), np.zeros(2))), ValueError, "fit"),
    ("datasheet/fit nan", lambda: stability.datasheet(ADEV, (np.full(3, np.nan), np.zeros(3))), ValueError, "fit"),
    ("datasheet/fit empty", lambda: stability.datasheet(ADEV, stability.LineFit(3)), ValueError, "fit"),  # was 't'
    ("datasheet/adev None", lambda: stability.datasheet(None, stability.LineFit(3)), TypeError, "adev"),
    ("stability_run/keyword", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, 100.0, 1.0,
                                                              progres=True), TypeError, "progres"),
    ("stability_run/disk", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, 4e15, 1.0),
     ValueError, "duration"),  # 96 PB of phase on disk: was StreamingAllan's 'n: ...'
    ("LineFit/n_components 1e400", lambda: stability.LineFit(10**400), ValueError, "n_components"),
    ("stability_run/progress", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, 100.0, 1.0,
                                                               progress=None), TypeError, "progress"),
    ("stability_run/taus", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, 100.0, 1.0,
                                                           taus="weekly"), ValueError, "taus"),
    ("stability_run/phase_buffer", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, 100.0, 1.0,
                                                                   phase_buffer=[1.0]), TypeError, "phase_buffer"),
    ("stability_run/duration", lambda: stability.stability_run(P, eb.ConstantRotation(W1), NOISE, "x", 1.0),
     TypeError, "duration"),
    # design
    ("model_jacobian/array", lambda: design.model_jacobian(None, W1), TypeError, "array"),
    ("model_jacobian/omega", lambda: design.model_jacobian(P, [1, 2]), ValueError, "omega"),
    ("model_jacobian/omega huge", lambda: design.model_jacobian(P, [1.7e308] * 3), ValueError, "omega"),
    ("fisher_information/sigma bool", lambda: design.fisher_information(P, W1, True), TypeError, "sigma"),
    ("fisher_information/sigma str", lambda: design.fisher_information(P, W1, "x"), TypeError, "sigma"),
    ("fisher_information/sigma zero", lambda: design.fisher_information(P, W1, 0.0), ValueError, "sigma"),
    ("fisher_information/sigma nan", lambda: design.fisher_information(P, W1, np.nan), ValueError, "sigma"),
    ("fisher_information/sigma (2, 12)", lambda: design.fisher_information(P, W1, np.ones((2, 12))), ValueError,
     "sigma"),
    ("fisher_information/gyro list", lambda: design.fisher_information(P, W1, SIG, [1.0]), TypeError,
     "gyro_sigma"),
    ("fisher_information/omega huge", lambda: design.fisher_information(P, [1e200] * 3, SIG), ValueError, "omega"),
    ("crb/omega zero", lambda: design.crb(P, [0, 0, 0], SIG), ValueError, "omega"),
    ("crb/omega stack", lambda: design.crb(P, np.ones((2, 3)), SIG), ValueError, "omega"),
    ("crb/omega tiny", lambda: design.crb(P, [1e-300] * 3, SIG), ValueError, "omega"),
    ("crb/sigma huge", lambda: design.crb(P, W1, 1e300), ValueError, "sigma"),
    ("crb/sigma neg", lambda: design.crb(P, W1, -1.0), ValueError, "sigma"),
    ("crb/sigma empty", lambda: design.crb(P, W1, []), ValueError, "sigma"),
    ("crb/gyro zero", lambda: design.crb(P, W1, SIG, 0.0), ValueError, "gyro_sigma"),
    ("crb/gyro nan", lambda: design.crb(P, W1, SIG, np.nan), ValueError, "gyro_sigma"),
    ("CRB.efficiency/omega_hat str", lambda: CRB.efficiency("x", W1), TypeError, "omega_hat"),
    ("CRB.efficiency/omega_hat cols", lambda: CRB.efficiency(np.ones((5, 2)), W1), ValueError, "omega_hat"),
    ("CRB.efficiency/omega", lambda: CRB.efficiency(np.random.default_rng(0).normal(size=(5, 3)), None), ValueError,
     "omega"),
    ("design_objective/positions", lambda: design.design_objective(np.ones((3, 2)), np.ones((3, 2)), [W1]),
     ValueError, "positions"),
    ("design_objective/directions", lambda: design.design_objective(P.positions, np.ones((3, 3)), [W1]),
     ValueError, "directions"),
    ("design_objective/omegas", lambda: design.design_objective(P.positions, P.directions, []), ValueError,
     "omegas"),
    ("design_objective/objective", lambda: design.design_objective(P.positions, P.directions, [W1], "Z"),
     ValueError, "objective"),
    ("design_objective/worst", lambda: design.design_objective(P.positions, P.directions, [W1], worst="no"),
     TypeError, "worst"),
    ("design_objective/sigma", lambda: design.design_objective(P.positions, P.directions, [W1], sigma=0.0),
     ValueError, "sigma"),
    ("design_objective/size", lambda: design.design_objective(1e-200 * P.positions, P.directions, [W1]),
     ValueError, "sigma"),
    ("optimize/n_sensors None", lambda: design.optimize(None), TypeError, "n_sensors"),
    ("optimize/n_sensors 3", lambda: design.optimize(3), ValueError, "n_sensors"),
    ("optimize/region str", lambda: design.optimize(4, region="sphere"), TypeError, "region"),
    ("optimize/region shape", lambda: design.optimize(4, region=("cube", 1.0)), ValueError, "region"),
    ("optimize/region radius str", lambda: design.optimize(4, region=("sphere", "big")), TypeError, "region"),
    ("optimize/region radius inf", lambda: design.optimize(4, region=("sphere", np.inf)), ValueError, "region"),
    ("optimize/region box shape", lambda: design.optimize(4, region=("box", [1, 2])), ValueError, "region"),
    ("optimize/region box nan", lambda: design.optimize(4, region=("box", np.nan)), ValueError, "region"),
    ("optimize/region origin", lambda: design.optimize(4, region=np.zeros((10, 3))), ValueError, "region"),
    ("optimize/region coplanar", lambda: design.optimize(4, region=np.c_[np.eye(3)[:, :2].repeat(3, 0),
                                                                          np.zeros(9)]), ValueError, "region"),
    ("optimize/objective", lambda: design.optimize(4, objective=None), ValueError, "objective"),
    ("optimize/omega", lambda: design.optimize(4, omega=[0, 0, 0]), ValueError, "omega"),
    ("optimize/sigma tiny", lambda: design.optimize(4, sigma=1e-300), ValueError, "sigma"),
    ("optimize/n_candidates", lambda: design.optimize(4, n_candidates=[5]), TypeError, "n_candidates"),
    ("optimize/n_candidates huge", lambda: design.optimize(4, n_candidates=10**12), ValueError, "n_candidates"),
    ("optimize/seed", lambda: design.optimize(4, seed=-1), ValueError, "seed"),
    ("optimize/refine", lambda: design.optimize(4, refine=1), TypeError, "refine"),
    ("optimize/roundings", lambda: design.optimize(4, roundings=None), TypeError, "roundings"),
    ("optimize/roundings huge", lambda: design.optimize(4, roundings=10**30), ValueError, "roundings"),  # was hours
    ("optimize/kind", lambda: design.optimize(4, kind=3), ValueError, "kind"),
    ("optimize/criterion", lambda: design.optimize(4, criterion="x"), ValueError, "criterion"),
    # allan
    ("averaging_factors/n", lambda: allan.averaging_factors(0, 1.0), ValueError, "n"),
    ("averaging_factors/n huge", lambda: allan.averaging_factors(10**300, 1.0), ValueError, "n"),
    ("averaging_factors/tau0 tuple", lambda: allan.averaging_factors(100, ()), TypeError, "tau0"),
    ("averaging_factors/taus empty", lambda: allan.averaging_factors(100, 1.0, []), ValueError, "taus"),
    ("averaging_factors/taus nan", lambda: allan.averaging_factors(100, 1.0, [np.nan]), ValueError, "taus"),
    ("averaging_factors/taus None", lambda: allan.averaging_factors(100, 1.0, None), ValueError, "taus"),
    ("averaging_factors/tau0 overflow", lambda: allan.averaging_factors(1000, 1.7e308), ValueError, "tau0"),
    ("edf_simple/n_phase str", lambda: allan.edf_simple("abc", 1), TypeError, "n_phase"),
    ("edf_simple/n_phase small", lambda: allan.edf_simple(3, 1), ValueError, "n_phase"),
    ("edf_simple/m zero", lambda: allan.edf_simple(100, 0), ValueError, "m"),
    ("edf_simple/m frac", lambda: allan.edf_simple(100, 1.5), ValueError, "m"),
    ("edf_simple/m empty", lambda: allan.edf_simple(100, []), ValueError, "m"),
    ("edf_simple/alpha", lambda: allan.edf_simple(100, 1, 3), ValueError, "alpha"),
    ("edf_simple/alpha array", lambda: allan.edf_simple(100, 1, np.zeros(2)), TypeError, "alpha"),
    ("oadev/y empty", lambda: allan.oadev([], 1.0), ValueError, "y"),
    ("oadev/y no column", lambda: allan.oadev(np.zeros((100, 0)), 1.0), ValueError, "y"),
    ("oadev/y str", lambda: allan.oadev("abc", 1.0), TypeError, "y"),
    ("oadev/y cube", lambda: allan.oadev(np.zeros((4, 4, 4)), 1.0), ValueError, "y"),
    ("oadev/y inf", lambda: allan.oadev([1.0, np.inf, 2.0, 3.0], 1.0), ValueError, "y"),
    ("oadev/y near max", lambda: allan.oadev(np.array([1.7e308, -1.7e308] * 50), 1.0), ValueError, "y"),
    ("oadev/tau0 tuple", lambda: allan.oadev(Y, ()), TypeError, "tau0"),
    ("oadev/tau0 zero", lambda: allan.oadev(Y, 0.0), ValueError, "tau0"),
    ("oadev/taus beyond", lambda: allan.oadev(Y, 1.0, [1e9]), ValueError, "taus"),
    ("AllanDeviation.edf/alpha", lambda: ADEV.edf("0"), TypeError, "alpha"),
    ("AllanDeviation.interval/ci str", lambda: ADEV.interval(ci="x"), TypeError, "ci"),
    ("AllanDeviation.interval/ci 1", lambda: ADEV.interval(ci=1.0), ValueError, "ci"),
    ("AllanDeviation.interval/which", lambda: ADEV.interval(which=7), ValueError, "which"),
    ("StreamingAllan/tau0 tuple", lambda: allan.StreamingAllan((), 10), TypeError, "tau0"),
    ("StreamingAllan/n list", lambda: allan.StreamingAllan(1.0, [10]), TypeError, "n"),
    ("StreamingAllan/n few", lambda: allan.StreamingAllan(1.0, 2), ValueError, "n"),
    ("StreamingAllan/n huge", lambda: allan.StreamingAllan(1.0, 10**300), ValueError, "n"),
    ("StreamingAllan/taus", lambda: allan.StreamingAllan(1.0, 100, taus=()), ValueError, "taus"),
    ("StreamingAllan/n_components 0", lambda: allan.StreamingAllan(1.0, 100, n_components=0), ValueError,
     "n_components"),
    ("StreamingAllan/n_components huge", lambda: allan.StreamingAllan(1.0, 100, n_components=10**9), ValueError,
     "n_components"),
    ("StreamingAllan/ram_bytes", lambda: allan.StreamingAllan(1.0, 100, ram_bytes="1G"), TypeError, "ram_bytes"),
    ("StreamingAllan/spill_dir type", lambda: allan.StreamingAllan(1.0, 100, spill_dir=3), TypeError, "spill_dir"),
    ("StreamingAllan/spill_dir missing", lambda: allan.StreamingAllan(1.0, 100, spill_dir="/nonexistent/dir"),
     ValueError, "spill_dir"),
    ("StreamingAllan/phase_buffer list", lambda: allan.StreamingAllan(1.0, 100, phase_buffer=[0.0]), TypeError,
     "phase_buffer"),
    ("StreamingAllan/phase_buffer shape", lambda: allan.StreamingAllan(1.0, 100, phase_buffer=np.zeros((3, 5))),
     ValueError, "phase_buffer"),
    ("StreamingAllan/phase_buffer read-only", lambda: allan.StreamingAllan(
        1.0, 100_000, phase_buffer=np.broadcast_to(np.zeros(100_001), (3, 100_001))), ValueError, "phase_buffer"),
    ("StreamingAllan.update/y columns", lambda: allan.StreamingAllan(1.0, 100).update(np.zeros((10, 2))), ValueError,
     "y"),
    ("StreamingAllan.update/y nan", lambda: allan.StreamingAllan(1.0, 100).update(np.full((10, 3), np.nan)),
     ValueError, "y"),
    ("StreamingAllan.update/y str", lambda: allan.StreamingAllan(1.0, 100).update("x"), TypeError, "y"),
    ("StreamingAllan.result/n", lambda: allan.StreamingAllan(1.0, 100).result(), ValueError, "n"),
    ("StreamingAllan.result/empty chunk", lambda: (lambda a: (a.update([]), a.result()))(
        allan.StreamingAllan(0.25, 213, n_components=1)), ValueError, "n"),  # was also numpy's 'Mean of empty slice'
    ("crb/omega 1e300", lambda: design.crb(P, [1e300] * 3, SIG), ValueError, "omega"),  # and no overflow warning
]


@pytest.mark.parametrize("call, exc, name", [p[1:] for p in PROBES], ids=[p[0] for p in PROBES])
def test_probe_table(call, exc, name, capfd):
    """Item 3: every probe ends in the expected exception type, its message starting with the
    parameter's name (never another type), with no warning on the way and nothing on stderr."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises((ValueError, TypeError)) as info:
            call()
    assert isinstance(info.value, exc), f"{type(info.value).__name__}: {info.value}"
    assert str(info.value).startswith(f"{name}: "), str(info.value)
    assert not [str(w.message) for w in caught if not issubclass(w.category, DeprecationWarning)]
    assert capfd.readouterr().err == ""


def test_optimize_names_region_when_its_optimum_is_no_array():
    """benchmarks/fuzz.py --seed 1: a thin box whose best single-axis elements are rank deficient ended in
    Array's 'array:' message, a parameter optimize does not have. The error names region and says that no 9
    sensors in it observe omega; which of optimize's two checks says it (no rounding of the relaxation has a
    finite criterion, or the best one is no observable array) depends on the solver's path, which the BLAS
    kernel changes (the first with OPENBLAS_CORETYPE=Haswell, the second with SkylakeX), so either holds."""
    with pytest.raises(ValueError, match=r"^region: (no rounding of the relaxation to 9 sensors observes omega "
                                         r"|the best 9 single found in .* do not make an observable array \()"):
        eb.design.optimize(9, region=("box", (1.0, 1.0, 0.00293056)), objective="A", omega=[1.3e154, 0.0, 0.0],
                           n_candidates=29, seed=7, refine=True, roundings=5, kind="single", criterion="fisher")
