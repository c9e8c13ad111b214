"""Issue 24 (hardening II): bare errors, wrong parameter names and NaN/inf from valid input, one test per reproducer
(items N1, N3, N4, N5, N6, N8, N11, N12). ``P = eb.Array.paper(1.0)`` as in the issue."""
import os
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget import units
from errbudget.analysis.allan import oadev
from errbudget.analysis.allan_budget import allan_budget, compare_with_run
from errbudget.estimation.protocol import FusedEstimator, HybridEstimator
from errbudget.model import noise
from errbudget.model.gyro import Gyroscope

P = eb.Array.paper(1.0)
ERR = eb.SensorErrors.paper()


def _quiet(f, *a, **k):
    """``f(*a, **k)`` with warnings as errors: a clean result or error must come without numpy's warnings."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return f(*a, **k)


# ------------------------------------------------------------------------------------------------ N1
def test_n1_budget_bias_instability_str():
    """A stationary process's row needs neither duration nor dt (was a TypeError from formatting None)."""
    errors = eb.SensorErrors(bias_instability="15 ug")
    b = eb.budget(P, [1, 1, 1], errors)
    row = b.row("bias_instability")
    assert row.size == pytest.approx(15 * 9.80665e-6, rel=1e-12) and np.isfinite(row.rms_norm) and row.rms_norm > 0
    many = eb.covariances_many(P, [[1, 1, 1]], errors)
    assert np.all(np.isfinite(many["bias_instability"])) and many["bias_instability"].shape == (1, 3, 3)
    np.testing.assert_allclose(np.sqrt(np.trace(many["bias_instability"][0])), row.rms_norm, rtol=1e-12)


# ------------------------------------------------------------------------------------------------ N3
def test_n3_hybrid_high_rate_and_large_turn_on_bias():
    """The hybrid at 1e5 rad/s and with turn_on_bias = 1e12 rad/s (bare LinAlgError before); far beyond its float64
    range (1e9 rad/s) a ValueError naming the motion."""
    g = Gyroscope.tactical()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the validity warnings of such rates (as tests/test_compare.py)
        fast = eb.simulate(P, eb.ConstantRotation([1e5, 0, 0]), ERR, 2.0, 0.25, estimator="hybrid", prior=g)
        assert np.all(np.isfinite(fast.omega_hat)) and np.max(np.abs(fast.error)) < 1e-6
        tob = eb.simulate(P, eb.ConstantRotation([1.0, 0, 0]), ERR, 2.0, 0.25,
                          estimator=HybridEstimator(turn_on_bias=1e12), prior=g)
        assert np.all(np.isfinite(tob.omega_hat)) and np.max(np.abs(tob.error)) < 1e-3
        with pytest.raises(ValueError, match=r"^motion: \|omega\| = 1e\+09 rad/s at sample 0 .* singular in float64"):
            eb.simulate(P, eb.ConstantRotation([1e9, 0, 0]), ERR, 2.0, 0.25, estimator="hybrid", prior=g)
        # finite readings, a condition number just below the threshold, positive definiteness lost by rounding:
        # still the motion, not 'readings' (no parameter of simulate)
        w = 2e5 * np.array([0.0, 1.0, 0.2]) / np.linalg.norm([0.0, 1.0, 0.2])
        with pytest.raises(ValueError, match=r"^motion: \|omega\| = 2e\+05 rad/s at sample 1 .*lost positive"):
            eb.simulate(P, eb.ConstantRotation(w), ERR, 2.0, 0.25, estimator="hybrid", prior=g)


def test_n3_fused_high_rate_and_tiny_P0():
    """The fused filter with P0 = 1e-300 I (and 1e300 I) runs (its 3x3 inverse over- or underflowed: an error
    naming 'readings'); at 1e9 rad/s a ValueError naming the motion; a P0 whose inverse is no float is refused."""
    ok = [eb.simulate(P, eb.ConstantRotation([1.0, 0, 0]), ERR, 2.0, 0.25,
                      estimator=FusedEstimator(P0=p * np.eye(3))) for p in (1e-300, 1e300)]
    for r in ok:
        assert np.all(np.isfinite(r.omega_hat)) and np.max(np.abs(r.error)) < 1e-3
    with pytest.raises(ValueError, match=r"^motion: \|omega\| = 1e\+09 rad/s at sample 0 .* singular in float64"):
        eb.simulate(P, eb.ConstantRotation([1e9, 0, 0]), ERR, 2.0, 0.25, estimator="fused")
    with pytest.raises(ValueError, match=r"^P0: expected variances >= 2.23e-308"):
        FusedEstimator(P0=5e-324 * np.eye(3))


# ------------------------------------------------------------------------------------------------ N4
def test_n4_white_sigma_names_convention_and_shapes():
    with pytest.raises(ValueError, match=r"^convention: expected one of 'ieee952', 'asd_one_sided', got 'IEEE'$"):
        units.white_sigma(1e-4, 0.25, "IEEE")
    with pytest.raises(ValueError, match=r"^convention: "):
        units.white_density(1e-4, 0.25, "IEEE")
    with pytest.raises(ValueError, match=r"^dt: expected a shape that broadcasts with density's \(3,\), got \(2,\)$"):
        units.white_sigma(np.ones(3), np.ones(2))
    with pytest.raises(ValueError, match=r"^dt: expected a shape that broadcasts with sigma's \(3,\), got \(2,\)$"):
        units.white_density(np.ones(3), np.ones(2))


# ------------------------------------------------------------------------------------------------ N5
def test_n5_compare_with_run_ci():
    r = eb.simulate(P, eb.ConstantRotation([1.0, 1.0, 1.0]), ERR, 100.0, 0.25)
    b = allan_budget(P, ERR, [1.0, 1.0, 1.0])
    with pytest.raises(TypeError, match=r"^ci: expected a number"):
        compare_with_run(b, oadev(r.error, 0.25), ci="x")


def test_n5_gyroscope_adev_tau_and_drift():
    g = Gyroscope.tactical()
    with pytest.raises(TypeError, match=r"^tau: expected an array of numbers, got str"):
        g.adev("abc")
    with pytest.raises(TypeError, match=r"^tau: expected an array of numbers, got set"):
        g.adev({1, 2})
    with pytest.raises(ValueError, match=r"^drift: expected a value <= 1e\+50 rad/s\^2, got 1e\+300$"):
        Gyroscope(arw=1e-5, drift=1e300)
    big = Gyroscope(drift=1e50).adev([1.0, 1e20])  # the largest figure, the longest tau: finite
    np.testing.assert_allclose(big, 1e50 * np.array([1.0, 1e20]) / np.sqrt(2.0), rtol=1e-14)


def test_n5_array_ragged_sensor():
    with pytest.raises(ValueError, match=r"^sensor: expected 12 integer head indices, got a ragged sequence"):
        eb.Array(P.positions, P.directions, sensor=[[1, 2], [3]])


def test_n5_allan_budget_dominant_without_noise():
    b = allan_budget(P, eb.SensorErrors(misalignment=1e-4), [0.05, 0.02, -0.03])
    with pytest.raises(ValueError, match=r"^errors: no noise process given, so no term dominates"):
        b.dominant([1.0, 10.0])


@pytest.mark.parametrize("case", ["nul", "long", "proc"])
def test_n5_save_bad_paths(tmp_path, case):
    r = eb.simulate(P, eb.ConstantRotation([1.0, 1.0, 1.0]), ERR, 10.0, 0.25)
    path, message = {
        "nul": (str(tmp_path / "a\x00b.npz"), r"^path: .* holds a NUL byte"),
        "long": (str(tmp_path / ("a" * 300 + ".npz")), r"^path: the file name 'a+'\.\.\. is 304 bytes long; .* "
                                                         r"exceeds the 255 bytes"),
        "proc": ("/proc/x.npz", r"^path: cannot create a file in '/proc'"),
    }[case]
    if case == "proc" and not os.path.isdir("/proc"):
        pytest.skip("no /proc on this platform")
    with pytest.raises(ValueError, match=message):
        r.save(path)
    assert os.listdir(tmp_path) == []


# ------------------------------------------------------------------------------------------------ N12
def test_n12_direction_scaled_by_1e300():
    """A direction of 1e300s is a direction (its norm overflowed: 'rank 0', with numpy's overflow warning)."""
    d = P.directions.copy()
    d[0] *= 1e300
    a = _quiet(eb.Array, P.positions, d)
    assert a.mode == "full" and np.array_equal(a.directions, P.directions)


# ------------------------------------------------------------------------------------------------ N6
def test_n6_noise_avar_extremes():
    with pytest.raises(ValueError, match=r"^dt: expected a sample interval in \[1e-12, 1e\+12\] s, got 4.94066e-324$"):
        noise.White().avar([5e-324], dt=5e-324)
    with pytest.raises(ValueError, match=r"^tau: the white Allan variance at 4.94066e-324 s is beyond the float range"):
        noise.White().avar([5e-324])
    with pytest.raises(ValueError, match=r"^tau: expected averaging times <= 1e\+20 s"):
        noise.White().avar([1e21])
    # G(x)/x^2 at x = tau/tc = 8.5e308 (inf/inf = NaN before): 2/x, which underflows to 0
    assert _quiet(noise.GaussMarkovProcess(1e-300).avar, [8.5e8]).tolist() == [0.0]
    v = _quiet(noise.GaussMarkovProcess(1e-140).avar, [8.5e8])  # x = 8.5e148: 2/x, finite
    np.testing.assert_allclose(v, 2e-140 / 8.5e8, rtol=1e-14)
    # the sampled AR(1) at dt >> tc is white: AVAR 1/m of its unit variance (NaN before: 0 * inf)
    np.testing.assert_allclose(_quiet(noise.GaussMarkovProcess(1e-300).avar, [1.0, 4.0], dt=1.0), [1.0, 0.25], rtol=1e-14)


def test_n6_gyroscope_stream_tiny_dt():
    g = Gyroscope.tactical()
    with pytest.raises(ValueError, match=r"^dt: expected a sample interval in \[1e-12, 1e\+12\] s"):
        g.stream(5e-324, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"^dt: expected a sample interval in \[1e-12, 1e\+12\] s"):
        Gyroscope().stream(5e-324, np.random.default_rng(0))


# ------------------------------------------------------------------------------------------------ N11
def test_n11_units_non_finite_results_and_dimension():
    with pytest.raises(ValueError, match=r"^value: 1.7e\+308 is beyond the float range \(1.8e308\) in 'arcsec'$"):
        units.convert(1.7e308, "rad", "arcsec")
    with pytest.raises(ValueError, match=r"^value: 4 is beyond the float range \(1.8e308\) in '1e-400 ug'$"):
        units.from_si(4, "1e-400 ug")
    with pytest.raises(ValueError, match=r"^unit: expected a unit of a quantity errbudget reads .* got 'ab' "
                                         r"\(dimension \[length\] \*\* 2\)$"):
        units.from_si(1.0, "ab")
    with pytest.raises(ValueError, match=r"^value_si: "):
        units.format_quantity(1.7e308, "arcsec")
    assert units.from_si(9.80665e-6, "ug") == 1.0 and units.from_si(1.0, "") == 1.0


# ------------------------------------------------------------------------------------------------ N8
def test_n8_stability_sweep_over_dt(tmp_path):
    """A stability sweep over run.dt = [0.25, 0.1] s: the second point's run was reduced at its own octaves of
    0.1 s, none of them on the sweep's grid (multiples of 0.25 s), so adev_total was all NaN with an empty error.
    Now each point is reduced at the grid's taus that are multiples of its dt: the same values as its own
    stability run there, NaN exactly at the others."""
    import xarray as xr
    from click.testing import CliRunner

    from errbudget.analysis.stability import stability_run
    from errbudget.cli import main
    from errbudget.sweeps import load_sweep, point_seed

    text = ('[sweep]\ntask = "stability"\nseed = 3\n[[axis]]\nkey = "run.dt"\nvalues = [0.25, 0.1]\n'
            '[[axis]]\nkey = "run.duration"\nvalues = [40.0]\n')
    (tmp_path / "s.toml").write_text(text)
    out = tmp_path / "s.nc"
    r = CliRunner().invoke(main, ["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--workers", "1",
                                  "--no-progress"])
    assert r.exit_code == 0, r.output
    spec = load_sweep(tmp_path / "s.toml")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.all(ds["error"].values == "")
        taus = ds["tau"].values
        adev = ds["adev_total"].values.reshape(2, len(taus))
    assert np.all(np.isfinite(adev[0]))
    m = taus / 0.1
    multiple = np.abs(m - np.rint(m)) <= 1e-9 * m
    assert 0 < multiple.sum() < len(taus)
    assert np.array_equal(np.isfinite(adev[1]), multiple)
    cfg = spec.config(1)
    run = cfg.run
    st = stability_run(cfg.array, cfg.motion, cfg.errors, run["duration"], run["dt"], taus=taus[multiple],
                       estimator=run["estimator"], prior=run["prior"], seed=point_seed(spec.seed, 1))
    np.testing.assert_array_equal(adev[1][multiple], np.asarray(st.adev.total))


# fuzz root causes: noise
def test_fuzz_second_moment_dt_outside_range_refused():
    """White().second_moment(dt=5e-324) returned inf and Quantisation().second_moment(dt=1e-300) raised a bare
    ZeroDivisionError: dt is now held to DT_RANGE, as for avar and stream, for every process."""
    lo, hi = noise.DT_RANGE
    for proc in (noise.White(), noise.QuantisationProcess(), noise.RandomWalkProcess(), noise.GaussMarkovProcess(1.0)):
        for dt in (5e-324, 1e-300, lo / 2, 2 * hi, float("inf"), float("nan"), -1.0):
            with pytest.raises(ValueError, match=r"^dt: "):
                proc.second_moment(dt=dt)
    assert noise.White().second_moment(dt=lo) == 1.0 / lo
    assert noise.QuantisationProcess().second_moment(dt=lo) == 1.0 / (6.0 * lo * lo)
    assert noise.White().second_moment(dt=0.25) == 4.0


def test_fuzz_second_moment_t_checked():
    """Ramp().second_moment(t=[1e300]) and RandomWalk().second_moment(t=np.full(3, nan)) raised numpy's and
    Python's bare TypeErrors, t=1e300 an OverflowError, and a NaN t was accepted by the processes that do not
    read it: t is now one finite time in [0, TAU_LIMIT] s for every process."""
    procs = (noise.White(), noise.RandomWalkProcess(), noise.Ramp(), noise.QuantisationProcess(), noise.GaussMarkovProcess(1.0),
             noise.Periodic(1.0), noise.Flicker())
    for proc in procs:
        for t in ([1e300], np.full(3, np.nan), [], "1 s"):
            with pytest.raises(TypeError, match=r"^t: "):
                proc.second_moment(t=t, dt=0.1)
        for t in (float("nan"), float("inf"), -1.0, 1e300, 2 * noise.TAU_LIMIT):
            with pytest.raises(ValueError, match=r"^t: "):
                proc.second_moment(t=t, dt=0.1)
    assert noise.Ramp().second_moment(t=noise.TAU_LIMIT) == noise.TAU_LIMIT ** 2
    assert noise.RandomWalkProcess().second_moment(t=3.0) == 3.0 and noise.Ramp().second_moment(t=3.0) == 9.0
    assert noise.RandomWalkProcess().second_moment(t=0.0) == 0.0


def test_fuzz_ieee_q_names_q():
    """Quantisation.ieee_q('') raised float()'s message ('could not convert ...', naming 'could'), and NaN was
    accepted: q is now a finite step >= 0 (a number or an array), named in the error."""
    for q in ("", "1e-3", None, [1.0, "x"]):
        with pytest.raises(TypeError, match=r"^q: "):
            noise.QuantisationProcess.ieee_q(q)
    for q in (float("nan"), float("inf"), -1.0, np.array([1.0, np.nan])):
        with pytest.raises(ValueError, match=r"^q: "):
            noise.QuantisationProcess.ieee_q(q)
    assert noise.QuantisationProcess.ieee_q(1e-3) == 1e-3 / np.sqrt(12.0)
    np.testing.assert_array_equal(noise.QuantisationProcess.ieee_q([1e-3, 2e-3]), np.array([1e-3, 2e-3]) / np.sqrt(12.0))


def test_fuzz_gauss_markov_avar_extreme_tc_finite():
    """gauss_markov_avar(np.array([10]) * 0.001, 1e308, dt=0.001) gave NaN (e^-a (sinh a - a) and (1 - e^-a)^2
    both underflow at a = dt/tc = 1e-311), and a tc so short that dt/tc overflows NaN too (inf * 0). Now the
    tiny-a form divides before it squares (the random walk K^2 = 2/tc it tends to), and an infinite a is white."""
    tau = np.array([1, 10, 1000]) * 1e-3
    m = np.array([1.0, 10.0, 1000.0])
    for tc in (1e90 * 1e10, 1e300):  # a = 1e-103 and 1e-303: the rescaled form; its limit is the random walk's
        got = noise.gauss_markov_avar(tau, tc, dt=1e-3)
        np.testing.assert_allclose(got, (2.0 / tc) * 1e-3 * (2.0 * m * m + 1.0) / (6.0 * m), rtol=1e-12)
    got = noise.gauss_markov_avar(tau, 1e308, dt=1e-3)  # subnormal results: finite, >= 0, near the limit
    assert np.all(np.isfinite(got)) and np.all(got > 0)
    np.testing.assert_allclose(got, (2.0 / 1e308) * 1e-3 * (2.0 * m * m + 1.0) / (6.0 * m), rtol=1e-6)
    for tc in (5e-324, 1e-300):  # a = dt / tc is inf (or > 745): white noise of unit variance, 1/m
        np.testing.assert_array_equal(noise.gauss_markov_avar(tau, tc, dt=1e-3), 1.0 / m)
    np.testing.assert_array_equal(noise.GaussMarkovProcess(1e-300).avar(np.array([1e12]), dt=1e12), [1.0])


def test_fuzz_to_si_strictly_positive_must_be_bool():
    """to_si('1.0 Hz', 'frequency', 'value', minimum=0.0, strictly_positive=float('nan')) returned 1.0 (bool(nan)
    is True): strictly_positive is now True or False, named in the error."""
    for flag in (float("nan"), "false", None, 0, 1, [True]):
        with pytest.raises(TypeError, match=r"^strictly_positive: "):
            eb.to_si("1.0 Hz", "frequency", "value", minimum=0.0, strictly_positive=flag)
        with pytest.raises(TypeError, match=r"^strictly_positive: "):
            units.to_unit("1.0 Hz", "frequency", "value", "Hz", strictly_positive=flag)
    assert eb.to_si("1.0 Hz", "frequency", "value", strictly_positive=np.True_) == 1.0
    with pytest.raises(ValueError, match=r"^value: "):
        eb.to_si(0.0, "frequency", "value", strictly_positive=True)


def test_fuzz_sample_rms_duration_beyond_tau_limit():
    """AllanBudget.sample_rms(duration=1e300) raised a bare OverflowError in Ramp's second moment ((1e300)^2):
    the duration is now held to TAU_LIMIT, named."""
    b = allan_budget(eb.Array.nine_single_axis(1.33114),
                     eb.SensorErrors(bias=eb.BiasDrift(1e-14, walk=1e-09),
                                     bias_instability=eb.BiasInstability(1e-09, pattern="independent")),
                     n_directions=1, rates=[1.0])
    for duration in (1e300, 2 * noise.TAU_LIMIT):
        with pytest.raises(ValueError, match=r"^duration: "):
            b.sample_rms(duration=duration)
    assert np.all(np.isfinite(b.sample_rms(duration=noise.TAU_LIMIT)))


def test_fuzz_budget_duration_held_to_tau_limit():
    """With the second moments held to TAU_LIMIT, budget, covariances_many and ensemble hold their duration there
    too and name it (a random walk after 1e300 s was a finite 1e300-scale row; now refused up front)."""
    P = eb.Array.paper(1.0)
    err = eb.SensorErrors(random_walk=1e-25)  # first order holds after TAU_LIMIT: no LinearisationWarning
    for call in (lambda d: eb.budget(P, [1.0, 1.0, 1.0], err, duration=d),
                 lambda d: eb.covariances_many(P, [[1.0, 1.0, 1.0]], err, duration=d),
                 lambda d: eb.ensemble(P, [1.0, 1.0, 1.0], err, 10, duration=d)):
        with pytest.raises(ValueError, match=r"^duration: expected a time <= 1e\+20 s"):
            call(1e300)
        call(noise.TAU_LIMIT)


def test_fuzz_periodic_extreme_frequencies():
    """benchmarks/fuzz.py --seed 1: Periodic(omega=[1e-200] * 3).adev([1.0]) raised a bare IndexError (its
    (omega tau / 2)^2 underflowed to 0/0, and the refusal indexed the (R, k) result with a (k,) mask), and
    Periodic(1.0).avar([5e-324]) printed a RuntimeWarning before its error. Now a tiny omega tau gives the curve's
    limit (omega tau / 2)^2, an omega tau beyond the float range its bound 1/x^2 = 0, an omega dt beyond it is
    refused naming omega; no warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(noise.Periodic([1e-200, 1e-200, 1e-200]).adev([1.0]), np.zeros((3, 1)))
        tiny = noise.Periodic(1e-170).avar(np.array([1.0, 1e6]) * 1e-12, dt=1e-12)
        np.testing.assert_allclose(tiny, (0.5e-170 * np.array([1.0, 1e6]) * 1e-12) ** 2, rtol=1e-12)
        np.testing.assert_allclose(noise.Periodic(1e-120).avar([1.0, 10.0]), (0.5e-120 * np.array([1.0, 10.0])) ** 2,
                                   rtol=1e-12)
        for p in (noise.Periodic(1.0), noise.Periodic(5e-324)):
            assert p.avar([5e-324])[0] == 0.0 and p.envelope([5e-324])[0] == 0.0
        assert noise.Periodic(5e-324).avar([1e-12], dt=1e-12)[0] == 0.0
        assert noise.Periodic(1e300).avar([1e20])[0] == 0.0 and noise.Periodic(1e300).envelope([1e20])[0] == 0.0
        for call in (lambda p: p.avar([1e12], dt=1e12), lambda p: p.envelope([1e12], dt=1e12)):
            with pytest.raises(ValueError, match=r"^omega: omega dt beyond the float range"):
                call(noise.Periodic([1.0, 1e300]))


def test_fuzz_gauss_markov_stream_dt_over_tc_overflow():
    """benchmarks/fuzz.py --seed 2: GaussMarkov(tc=5e-324).sample(...) printed 'overflow encountered in divide'
    (dt / tc = inf). The stream is exactly white there (phi = 0, innovation 1): the rng's normals times the scale,
    without a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        y = noise.GaussMarkovProcess(tc=5e-324).sample([5.78463e-06], 1.0, 1501, np.random.default_rng(200))
    z = np.random.default_rng(200).standard_normal((1501, 1, 1))[:, :, 0]
    np.testing.assert_array_equal(y, z * 5.78463e-06)
