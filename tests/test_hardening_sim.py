"""Issue 9 (hardening), the simulator and the ensemble: atomic saves, sizes refused up front,
seeds (SeedSequence accepted and left unchanged, bad seeds named), the sign-flip warning,
and the validation of the simulator's and the sensitivities' parameters."""
import os
import tracemalloc
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget import Array, BiasDrift, ConstantRotation, SensorErrors, iter_simulate, simulate
from errbudget.analysis import sensitivity
from errbudget.analysis import simulation as sim


def _run(**kw):
    return simulate(Array.paper(1.0), ConstantRotation.paper(1.0), SensorErrors(noise=1e-5), duration=25.0,
                    **{"seed": 1, **kw})


def _only(tmp_path, name):
    """The directory holds exactly ``name``: no temporary ``.part`` file is left behind."""
    assert sorted(os.listdir(tmp_path)) == [name]


# ----------------------------------------------------------------------------- atomic save
@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_save_refuses_an_existing_file_unless_overwrite(tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    a, b = _run(seed=1), _run(seed=2)
    assert a.save(path) == path
    before = path.read_bytes()
    with pytest.raises(ValueError, match=r"^path: .*exists"):
        b.save(path)
    assert path.read_bytes() == before
    b.save(path, overwrite=True)
    assert path.read_bytes() != before
    _only(tmp_path, path.name)
    with pytest.raises(TypeError, match="^overwrite"):
        b.save(path, overwrite="yes")
    with pytest.raises(TypeError, match="^metadata"):
        b.save(tmp_path / f"other{suffix}", metadata="x")


@pytest.mark.parametrize("exc", [KeyboardInterrupt, RuntimeError])
@pytest.mark.parametrize("suffix, writer", [(".npz", "savez"), (".csv", "savetxt")])
def test_interrupted_save_keeps_the_previous_file(tmp_path, monkeypatch, exc, suffix, writer):
    """Defect 1: an interrupt while overwriting a good result used to leave a partial file in its
    place. The write now goes to a temporary file: the previous file stays byte for byte, and no
    temporary file is left; a first write that fails leaves nothing at all."""
    path = tmp_path / f"run{suffix}"
    good, new = _run(seed=1), _run(seed=2)
    good.save(path)
    before = path.read_bytes()
    real = getattr(np, writer)

    def half_then_raise(fh, *args, **kw):
        fh.write(b"PK\x03\x04 half a zip" if "b" in getattr(fh, "mode", "b") else "# half a csv\n1,2,3\n")
        fh.flush()
        raise exc("interrupted mid-write")

    monkeypatch.setattr(np, writer, half_then_raise)
    with pytest.raises(exc):
        new.save(path, overwrite=True)
    assert path.read_bytes() == before
    _only(tmp_path, path.name)
    fresh = tmp_path / f"fresh{suffix}"
    with pytest.raises(exc):
        new.save(fresh)
    assert not fresh.exists()
    _only(tmp_path, path.name)
    monkeypatch.setattr(np, writer, real)
    new.save(path, overwrite=True)
    if suffix == ".npz":
        np.testing.assert_array_equal(np.load(path)["omega_hat"], new.omega_hat)
    else:
        np.testing.assert_array_equal(np.loadtxt(path, delimiter=",")[:, 7:10], new.omega_hat)


def test_save_still_refuses_an_unknown_extension(tmp_path):
    with pytest.raises(ValueError, match="^path: .*extension"):
        _run().save(tmp_path / "run.txt")
    for bad in (str(tmp_path / "run.npz").encode(), None, 3):
        with pytest.raises(TypeError, match="^path: expected a file name"):
            _run().save(bad)
    assert os.listdir(tmp_path) == []


# ----------------------------------------------------------------------------- sizes up front
@pytest.mark.parametrize("kw", [dict(duration=1e300), dict(dt=1e-300), dict(dt=5e-324), dict(duration=1e300, dt=1e-10)])
@pytest.mark.parametrize("entry", [simulate, iter_simulate])
def test_a_sample_count_that_cannot_be_represented_is_refused(entry, kw):
    """Defect 4: OverflowError ('Python int too large', 'cannot convert float infinity to integer')."""
    with pytest.raises(ValueError, match=r"^duration: .* samples, more than the 9\.007e\+15 \(2\*\*53\)"):
        entry(Array.paper(1.0), ConstantRotation.paper(1.0), **kw)


def test_sample_count_bounds():
    assert sim.sample_count(0.25, 0.25) == 1
    assert sim.sample_count(2 ** 53 * 0.25, 0.25) == 2 ** 53  # the largest run that is counted
    with pytest.raises(ValueError, match="^duration: .*2\\*\\*53"):
        sim.sample_count(2 ** 54 * 0.25, 0.25)
    with pytest.raises(ValueError, match="^duration: .*shorter than one sample"):
        sim.sample_count(0.1, 0.25)
    with pytest.raises(TypeError, match="^dt"):
        sim.sample_count(1.0, [0.25])


def test_a_run_too_large_to_keep_is_refused_before_allocation():
    """Defect 4: --duration 1e12 used to end in MemoryError for 87.3 TiB; now a ValueError with the
    figure, before anything is allocated (traced peak below 1 MB)."""
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=r"^duration: a run of 4e\+12 samples kept in memory .* needs 175 TiB"
                                             r".*iter_simulate streams"):
            simulate(Array.paper(1.0), ConstantRotation.paper(1.0), duration=1e12)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1 << 20


def test_every_kept_array_is_counted(monkeypatch):
    """48 B a sample for omega_hat and alpha_hat; 48 more for omega and alpha of a motion that is not
    constant; 96 more with keep_W; plus the chunk. Budget 4 MiB, 5e4 samples, chunks of 1000:
    2.4 MB + 1.2 MB fits, 4.8 MB + 1.2 MB and 7.2 MB + 1.2 MB do not."""
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "4M")
    arr, kw = Array.paper(1.0), dict(duration=12500.0, dt=0.25, chunk=1000)
    r = simulate(arr, ConstantRotation.paper(1.0), **kw)
    assert len(r.omega_hat) == 50000
    with pytest.raises(ValueError, match="^duration: .*omega_hat, alpha_hat, W_hat, s_hat: 144 B a sample"):
        simulate(arr, ConstantRotation.paper(1.0), keep_W=True, **kw)
    with pytest.raises(ValueError, match="^duration: .*omega_hat, alpha_hat, omega, alpha: 96 B a sample"):
        simulate(arr, eb.RandomRotation(1.0), **kw)
    # iter_simulate keeps nothing: the same runs stream
    assert sum(len(c.t) for c in iter_simulate(arr, eb.RandomRotation(1.0), keep_W=True, **kw)) == 50000


def test_the_chunk_is_checked_too(monkeypatch):
    with pytest.raises(ValueError, match="^chunk: expected an integer <= 2147483648"):
        iter_simulate(Array.paper(1.0), ConstantRotation.paper(1.0), chunk=10 ** 12)
    with pytest.raises(TypeError, match="^chunk"):
        iter_simulate(Array.paper(1.0), ConstantRotation.paper(1.0), chunk=1.5)
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "1M")
    with pytest.raises(ValueError, match=r"^chunk: a chunk of 32768 samples x 12 elements .* needs 38 MiB"):
        iter_simulate(Array.paper(1.0), ConstantRotation.paper(1.0), duration=1e5)
    # a chunk longer than the run takes only the run's samples
    chunks = list(iter_simulate(Array.paper(1.0), ConstantRotation.paper(1.0), duration=25.0, chunk=10 ** 9))
    assert [len(c.t) for c in chunks] == [100]


def test_iter_simulate_builds_nothing_of_the_run_length():
    """Defect 4: iter_simulate built list(range(0, n, chunk)) first (+489 MB at 4e11 samples). Here
    2e6 chunks of one sample: the list alone took ~70 MB; the first chunk now comes in well under 2 MB,
    and a run of 4e12 samples streams too."""
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    list(iter_simulate(arr, m, duration=1.0, chunk=1))  # warm up the compiled loops
    tracemalloc.start()
    try:
        it = iter_simulate(arr, m, SensorErrors(noise=1e-5), duration=5e5, dt=0.25, chunk=1)
        first = next(it)
        peak = tracemalloc.get_traced_memory()[1]
        it.close()
    finally:
        tracemalloc.stop()
    assert first.start == 0 and len(first.t) == 1
    assert peak < 2 << 20, peak
    big = iter_simulate(arr, m, SensorErrors(noise=1e-5), duration=1e12, dt=0.25)
    c0, c1 = next(big), next(big)
    assert (c0.start, c1.start, len(c1.t)) == (0, sim.DEFAULT_CHUNK, sim.DEFAULT_CHUNK)
    big.close()


def test_one_sample_and_chunks_of_one():
    arr, m, err = Array.paper(1.0), eb.paper_trajectory(1.0), SensorErrors(noise=1e-5)
    (only,) = list(iter_simulate(arr, m, err, duration=0.25, dt=0.25, chunk=1, seed=4))
    assert only.start == 0 and only.omega_hat.shape == (1, 3)
    r = simulate(arr, m, err, duration=0.25, dt=0.25, seed=4)
    np.testing.assert_array_equal(r.omega_hat, only.omega_hat)
    chunks = list(iter_simulate(arr, m, err, duration=1.25, dt=0.25, chunk=1, seed=4))
    assert [c.start for c in chunks] == [0, 1, 2, 3, 4]
    np.testing.assert_array_equal(np.vstack([c.omega_hat for c in chunks]),
                                  simulate(arr, m, err, duration=1.25, dt=0.25, seed=4).omega_hat)


def test_an_ensemble_too_large_is_refused_up_front(monkeypatch):
    """Defect 4: ensemble(..., n=1e8) tried 107 GiB; now a ValueError naming n, with the figure."""
    arr, w, err = Array.paper(1.0), [1.0, 1.0, 1.0], SensorErrors(noise=1e-5)
    with pytest.raises(ValueError, match=r"^n: an ensemble of 1e\+08 members x 12 elements needs 477 GiB"):
        eb.ensemble(arr, w, err, 1e8)
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "10M")
    with pytest.raises(ValueError, match=r"^n: an ensemble of 1e\+05 members .* needs 488 MiB \(limit 10 MiB"):
        eb.ensemble(arr, w, err, 100000)
    assert eb.ensemble(arr, w, err, 1000).omega_hat.shape == (1000, 3)


# ----------------------------------------------------------------------------- seeds
_ERR = SensorErrors(noise=1e-5, bias=BiasDrift(1e-9, walk=1e-8, direction="random"), position_error=1e-5,
                    misalignment=1e-5)


def _numbers(entry, seed):
    arr, m = Array.paper(1.0), ConstantRotation.paper(1.0)
    if entry == "simulate":
        return simulate(arr, m, _ERR, duration=50.0, seed=seed).omega_hat
    if entry == "iter_simulate":
        return np.vstack([c.omega_hat for c in iter_simulate(arr, m, _ERR, duration=50.0, seed=seed, chunk=64)])
    if entry == "ensemble":
        return eb.ensemble(arr, m.omega, _ERR, 500, duration=1e3, seed=seed).omega_hat
    return sim.static_errors(arr, m, _ERR, seed=seed).position_offsets


@pytest.mark.parametrize("entry", ["simulate", "iter_simulate", "ensemble", "static_errors"])
def test_a_seed_sequence_is_accepted_and_left_unchanged(entry):
    """Defect 8: the documented seed=np.random.SeedSequence(3) was refused. A SeedSequence gives the
    numbers of its entropy (those of seed=3), the same ones when passed again, and is not changed
    (spawning from it would have grown n_children_spawned and changed the next run's numbers)."""
    ss = np.random.SeedSequence(3)
    a = _numbers(entry, ss)
    b = _numbers(entry, ss)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, _numbers(entry, 3))
    assert ss.n_children_spawned == 0
    child = np.random.SeedSequence(3).spawn(2)[1]  # a child is its own seed, unlike its parent
    c = _numbers(entry, child)
    np.testing.assert_array_equal(c, _numbers(entry, child))
    assert not np.array_equal(c, a)
    np.testing.assert_array_equal(_numbers(entry, [3, 4]), _numbers(entry, np.random.SeedSequence([3, 4])))


@pytest.mark.parametrize("seed, exc", [(-1, ValueError), ("x", TypeError), (1.5, TypeError), (None, TypeError),
                                       ([1, -2], ValueError), (True, TypeError)])
@pytest.mark.parametrize("entry", ["simulate", "iter_simulate", "ensemble", "static_errors"])
def test_a_bad_seed_is_named(entry, seed, exc):
    """Defect 8: seed=-1, 'x', 1.5 gave numpy's messages, which do not name the parameter; None
    (fresh entropy, never the same numbers twice) is refused too."""
    with pytest.raises(exc, match="^seed: "):
        _numbers(entry, seed)


# ----------------------------------------------------------------------------- sign flips
def test_sign_flips_warn_when_the_prior_has_lost_the_sign():
    """Defect 11: paper layout and sensors, omega = 0.01 rad/s (1,1,1)/sqrt(3), prior 'self':
    about half the samples flip sign (51.6 % in the issue; the sign is lost, so the fraction is
    near 1/2 whatever the seed); at 1 rad/s none does. The summary says so and simulate warns."""
    arr, err = Array.paper(1.0), SensorErrors.paper()
    slow = ConstantRotation(0.01 * np.ones(3) / np.sqrt(3))
    # the noise against |omega| that loses the sign also puts the estimator outside first order (75 % rms error)
    with pytest.warns(eb.LinearisationWarning, match=r"linearisation invalid over this run"), \
            pytest.warns(sim.SignFlipWarning, match=r"sign flips: \d+ of 8000 samples .* more than 1 %"):
        r = simulate(arr, slow, err, duration=2000.0, dt=0.25, seed=0)
    s = r.summary()
    assert s["sign_flips"] == int(np.sum(np.einsum("ij,ij->i", r.omega_hat, r.omega) < 0))
    assert s["sign_flip_fraction"] == s["sign_flips"] / s["samples"]
    assert 0.3 < s["sign_flip_fraction"] < 0.7
    assert s["sign_flip_limit"] == sim.SIGN_FLIP_LIMIT == 0.01
    assert len(s["warnings"]) == 2 and s["warnings"][0].startswith("sign flips: ")
    assert s["warnings"][1].startswith("linearisation invalid") and s["relative_error"] > 0.1
    with warnings.catch_warnings():
        warnings.simplefilter("error", sim.SignFlipWarning)
        fast = simulate(arr, ConstantRotation(np.ones(3) / np.sqrt(3)), err, duration=2000.0, dt=0.25, seed=0)
    s = fast.summary()
    assert s["sign_flips"] == 0 and s["sign_flip_fraction"] == 0.0 and s["warnings"] == []


def test_the_sign_flip_limit_is_a_strict_bound():
    assert sim._sign_flip_text(1, 100) == ""  # exactly 1 %: not flagged
    assert sim._sign_flip_text(2, 100).startswith("sign flips: 2 of 100 samples (2 %)")
    assert issubclass(sim.SignFlipWarning, UserWarning)


# ----------------------------------------------------------------------------- other parameters
_A, _M = Array.paper(1.0), ConstantRotation.paper(1.0)


@pytest.mark.parametrize("call, exc, match", [
    (lambda: simulate(_A, _M, duration=10.0, keep_W="x"), TypeError, "^keep_W"),
    (lambda: simulate(_A, _M, duration=10.0, keep_W=1), TypeError, "^keep_W"),
    (lambda: simulate(_A, _M, duration=10.0, progress="no"), TypeError, "^progress"),
    (lambda: simulate(_A, _M, duration=10.0, estimator=["rotated"]), TypeError, "^estimator"),
    (lambda: simulate(_A, _M, duration=10.0, estimator=None), TypeError, "^estimator"),
    (lambda: simulate(_A, _M, duration=10.0, prior=["self"]), TypeError, "^prior"),
    (lambda: simulate(_A, _M, duration=10.0, prior=None), TypeError, "^prior"),
    (lambda: simulate(_A, _M, duration=10.0, prior="true", prior0=[1, 1, 1]), ValueError, "^prior0"),
    (lambda: simulate(_A, _M, duration=10.0, prior0=[1, 1]), ValueError, "^prior0"),
    (lambda: simulate(_A, _M, duration=[10.0]), TypeError, "^duration"),
    (lambda: eb.ensemble(_A, [1, 1, 1], SensorErrors(noise=1e-5), 10, estimator=["rotated"]), TypeError,
     "^estimator"),
    (lambda: eb.ensemble(_A, [1e160, 0, 0], SensorErrors(noise=1e-5), 10), ValueError, "^omega: .*accepted range"),
    (lambda: eb.ensemble(_A, [1e-160, 0, 0], SensorErrors(noise=1e-5), 10), ValueError, "^omega: .*accepted range"),
    (lambda: eb.ensemble(_A, [1, 1, 1], SensorErrors(noise=1e-5), 10, alpha=[1e300, 0, 0]), ValueError, "^alpha"),
    (lambda: eb.ensemble(_A, [1, 1, 1], SensorErrors(noise=1e-5), 10, duration=-1.0), ValueError, "^duration"),
    (lambda: sim.static_errors(_A, _M, SensorErrors(), estimator=["rotated"]), TypeError, "^estimator"),
    (lambda: sim.static_errors(_A, [1, 1, 1], SensorErrors()), TypeError, "^motion"),
    (lambda: sensitivity.readings_jacobian(_A, [1, 1, 1], ["rotated"]), TypeError, "^estimator"),
    (lambda: sensitivity.estimator_jacobian([1, 1, 1], ["rotated"]), TypeError, "^estimator"),
    (lambda: sensitivity.estimator_jacobian([1, 1, 1], "ml"), ValueError, "^estimator"),
    (lambda: sensitivity.estimator_jacobian([1, 1, 1], "rotated", offdiag="no"), TypeError, "^offdiag"),
    (lambda: sensitivity.readings_jacobian(_A, [1, 1, 1], "ml", sigma=0.0), ValueError, "^sigma"),
    (lambda: sensitivity.readings_jacobian(_A, [1, 1, 1], "ml", sigma=[1e-5, 1e-5]), ValueError, "^sigma"),
    (lambda: sensitivity.worst_axis_for({"bias": 1}, _A, [1, 1, 1]), TypeError, "^errors"),
    (lambda: sensitivity.worst_axis_for(SensorErrors(bias=BiasDrift(1e-9)), _A, [[0, 0, 0], [1, 1, 1]]),
     ValueError, "^omega"),
])
def test_bad_parameters_are_named(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_ensemble_at_time_zero():
    """duration = 0 (the biases have not drifted yet) is the default None, not an error."""
    err = SensorErrors.paper()
    a = eb.ensemble(_A, [1, 1, 1], err, 200, duration=0.0, seed=3).omega_hat
    np.testing.assert_array_equal(a, eb.ensemble(_A, [1, 1, 1], err, 200, seed=3).omega_hat)


@pytest.mark.parametrize("estimator", ["rotated", "nullspace", "naive", "ml"])
def test_worst_axis_at_extreme_rates(estimator):
    """|omega| = 1e-200 .. 1e200: W ~ |omega|^2 used to underflow or overflow ('SVD did not
    converge'). Every estimator is homogeneous, so the axis is that of |omega| = 1 and the gains
    scale as 1/|omega|."""
    e = np.ones(3) / np.sqrt(3)
    u1, g1 = sensitivity.worst_bias_axis(_A, e, estimator)
    for c in (1e-200, 1e-150, 1e150, 1e200):
        u, g = sensitivity.worst_bias_axis(_A, c * e, estimator)
        np.testing.assert_allclose(u, u1, atol=1e-12)
        np.testing.assert_allclose(g * c, g1, rtol=1e-12, atol=1e-12 * g1[0])


def test_no_finite_sensitivity_is_named():
    """The naive estimator with a zero component of omega, the rank-one completion of an 'offdiag'
    array with omega on an axis: the first-order sensitivity is infinite, and the worst drift axis
    used to end in LinAlgError ('SVD did not converge'), also from simulate and ensemble."""
    worst = SensorErrors(bias=BiasDrift(1e-9))
    for call in (lambda: sensitivity.worst_bias_axis(_A, [1, 0, 0], "naive"),
                 lambda: sensitivity.worst_bias_axis(Array.nine_single_axis(1.0), [1, 0, 0]),
                 lambda: sensitivity.drift_gain_matrix(_A, [1, 0, 0], "naive"),
                 lambda: simulate(_A, ConstantRotation([1, 0, 0]), worst, duration=10.0, estimator="naive"),
                 lambda: eb.ensemble(_A, [1, 0, 0], worst, 10, duration=10.0, estimator="naive")):
        # simulate's parameter is the motion (its omega at t = 0), the others' omega
        with pytest.raises(ValueError, match=r"^(omega:|motion: at t = 0 s,) the '\w+' estimator has no finite "
                                             r"first-order sensitivity"):
            call()
    # a given axis needs no sensitivity: the same run works
    r = simulate(_A, ConstantRotation([1, 0, 0]), SensorErrors(bias=BiasDrift(1e-9, axis=[0, 1, 0])),
                 duration=10.0, estimator="naive")
    assert np.all(np.isfinite(r.omega_hat))


def test_ml_weights_at_extreme_noise():
    """The weights' scale cancels in the maximum-likelihood solve: sigma = 1e-300 or 1e300 m/s^2
    (whose squares over- and underflow) give the same sensitivity as 1e-5."""
    ref = sensitivity.readings_jacobian(_A, [1, 1, 1], "ml", 1e-5)
    for s in (1e-300, 1e300):
        np.testing.assert_allclose(sensitivity.readings_jacobian(_A, [1, 1, 1], "ml", s), ref, atol=1e-14)


def test_a_singular_sensitivity_at_the_start_names_motion():
    """simulate's parameter is the motion: the worst-axis search's 'omega:' message was not one of its names."""
    with pytest.raises(ValueError, match=r"^motion: at t = 0 s, the 'naive' estimator has no finite"):
        eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation([0.0, 1.0, 0.0]), eb.SensorErrors.paper(),
                    duration=1.0, dt=1.0, estimator="naive")


@pytest.mark.parametrize("estimator", ["rotated", "naive", "nullspace", "ml"])
@pytest.mark.parametrize("omega", [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
def test_an_unobserved_constant_rotation_is_refused(estimator, omega):
    """Defect 3's first reproducer: once the ZeroDivisionError was guarded, the nine-single-axis layout with
    omega on an axis returned omega_hat = 0 silently (error 1 rad/s; 'ml' 5e4 rad/s): refused, naming motion."""
    with pytest.raises(ValueError, match=r"^motion: omega = .* has a zero component: the nine-single-axis"):
        simulate(Array.nine_single_axis(1.0), ConstantRotation(omega), SensorErrors(noise=1e-6), duration=10,
                 dt=1, estimator=estimator)


def test_an_observed_rotation_of_the_nine_single_axis_layout_runs():
    r = simulate(Array.nine_single_axis(1.0), ConstantRotation([1.0, 0.5, 0.2]), None, duration=10, dt=1)
    assert r.summary()["mean_error_norm"] < 1e-12


def test_worst_bias_axis_checks_array_and_sigma():
    """worst_bias_axis(None, ...) was an AttributeError; sigma = -inf was accepted where unused (benchmarks/fuzz.py)."""
    with pytest.raises(TypeError, match="^array: "):
        sensitivity.worst_bias_axis(None, [0.57735, 0.57735, 0.57735])
    with pytest.raises(ValueError, match="^sigma: "):
        sensitivity.worst_bias_axis(Array.octahedron(1.0), [0.0, 0.712438, 0.712438], estimator="nullspace",
                                    sigma=-float("inf"))


def test_a_near_singular_point_is_named_not_a_lapack_error():
    """benchmarks/fuzz.py --seed 1: the nine-single-axis layout near a body plane (components 1e-49 and 1e-263 of
    omega): the product of a finite sensitivity with the least-squares map overflowed (RuntimeWarnings) and the
    worst-axis SVD raised LinAlgError ('SVD did not converge')."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="^omega: "):
            eb.ensemble(Array.nine_single_axis(0.194575), [-2.04036e-49, 0.001, 1.13232e-263], SensorErrors.paper(),
                        2, seed=20241)


def test_a_subnormal_omega_with_the_naive_estimator_warns_nothing():
    """benchmarks/fuzz.py --seed 1: the Jacobian at omega/2^k scaled back overflowed in ldexp with a RuntimeWarning
    before the clean refusal."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="^omega: the 'naive' estimator has no finite"):
            sensitivity.worst_bias_axis(Array.paper(1.0), [5e-324, 5e-324, 5e-324], estimator="naive")


def test_an_ensemble_after_a_drift_beyond_the_sources_is_refused():
    """benchmarks/fuzz.py --seed 2: duration = 1e300 s drifted the biases to 7e288 m/s^2 and 'ml' failed naming
    'readings'; the drift at T is bounded like every source (SOURCE_MAX)."""
    with pytest.raises(ValueError, match="^duration: the bias drift after 1e"):
        eb.ensemble(Array.paper(1.0), [0.772682, 0.196038, 0.603765], SensorErrors.paper(), 5, duration=1e300,
                    estimator="ml")
