"""Atom-interferometer heads in the reading model and the simulator: noise, contrast, Coriolis, fringe, hybrid.

The Monte-Carlo tolerances are set from the sample count: a variance estimated from n
independent normal draws has a relative standard error sqrt(2 / n); the tests allow 4.5 of
them (a fixed seed, so the outcome is fixed; the bound holds with probability > 0.99999).
"""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.static_draw import N_STREAMS, realize_static
from errbudget.errors import FringeWrapWarning
from errbudget.model import atom
from errbudget.model.motion import ConstantRotation, RandomRotation
from errbudget.model.readings import ReadingModel
from errbudget.model.sources import SensorErrors

ARR = eb.Array.paper()
STREAMS = np.random.SeedSequence(7).spawn(N_STREAMS)
T14 = 0.014
A_MAX14 = atom.fringe_range(T14, atom.k_eff("Rb87"))


def _model(motion, errors, dt=0.25):
    real = realize_static(ARR, motion, errors, STREAMS, "rotated")
    const = motion.omega if getattr(motion, "constant", False) else None
    return ReadingModel(ARR, real, dt, STREAMS, constant_omega=const)


def _readings(motion, errors, n, dt=0.25, fringe=True):
    """The readings of samples 0 .. n - 1; ``fringe=False``: as if the fringe were unbounded (the truth)."""
    model = _model(motion, errors, dt)
    if not fringe:
        model.fringe = None
    return model.sample(motion, 0, n)[3]


def _rel_tol(n):
    return 4.5 * np.sqrt(2.0 / n)


def test_fringe_range_figures():
    """a_max = pi / (k_eff T^2) for Rb-87: the paper's 1e-4 .. 1e-3 m/s^2 at T = 44 .. 14 ms."""
    k = atom.k_eff("Rb87")
    assert k == pytest.approx(1.6105e7, rel=1e-4)
    assert atom.AtomHead(T=0.014).a_max == pytest.approx(9.952056e-4, rel=1e-6)
    assert atom.AtomHead(T=0.044).a_max == pytest.approx(1.007543e-4, rel=1e-6)


def test_projection_noise_of_a_shot_and_its_density():
    """The readings' scatter at rest is 1 / (C sqrt(N) k_eff T^2) per shot; its density sigma sqrt(T_c)."""
    head = atom.AtomHead(T=T14, atoms=2e5, contrast=0.6, cycle=0.25)
    sigma = 1.0 / (0.6 * np.sqrt(2e5) * head.k * T14**2)
    assert head.sigma() == pytest.approx(sigma, rel=1e-12)
    assert head.density() == pytest.approx(sigma * np.sqrt(0.25), rel=1e-12)
    motion = ConstantRotation([0.01, 0.02, -0.015])
    n = 4000
    Y = _readings(motion, SensorErrors(atom_head=head), n, fringe=False)
    Y0 = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14)), n, fringe=False)  # the same run, no noise
    var = np.var(Y - Y0, axis=0, ddof=0)  # the mean is zero: no ddof
    assert np.all(np.abs(var / sigma**2 - 1) < _rel_tol(n)), var / sigma**2


def test_contrast_under_rotation_scales_the_noise_of_each_element():
    """At a constant rotation each element's noise is sigma_0 C0 / C(Omega_perp), its own axis' perpendicular rate."""
    omega = np.array([0.03, -0.01, 0.02])
    head = atom.AtomHead(T=T14, atoms=1e5, sigma_v=0.004, contrast=0.7)
    motion = ConstantRotation(omega)
    n = 4000
    Y = _readings(motion, SensorErrors(atom_head=head), n, fringe=False)
    Y0 = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14)), n, fringe=False)
    ratio = head.contrast_at(omega, ARR.directions) / 0.7  # C / C0; head.sigma() is the shot noise at C0
    assert 0.2 < ratio.min() < 0.9  # a test of the law, not of its limits
    closed = (head.sigma() / ratio) ** 2
    var = np.var(Y - Y0, axis=0)
    assert np.all(np.abs(var / closed - 1) < _rel_tol(n)), var / closed
    # the closed form of the contrast itself: C0 exp(-(2 k sigma_v T^2 |Omega_perp|)^2 / 2)
    perp = np.linalg.norm(np.cross(omega, ARR.directions), axis=1)
    np.testing.assert_allclose(ratio, np.exp(-0.5 * (2 * head.k * 0.004 * T14**2 * perp) ** 2), rtol=1e-12)


def test_a_washed_out_fringe_is_an_error_naming_the_head():
    motion = ConstantRotation([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="atom_head.*washes the fringe out"):
        _readings(motion, SensorErrors(atom_head=dict(T=T14, atoms=1e5, temperature=2e-6)), 3)


def test_coriolis_bias_of_the_mean_velocity():
    """A cloud launched at v_h adds d_e . 2 Omega x v_h to each reading, exactly; one velocity per head too."""
    omega = np.array([0.03, -0.01, 0.02])
    v = np.array([[0.01, 0.0, 0.0], [0.0, -0.02, 0.005], [0.0, 0.0, 0.0], [0.003, 0.003, 0.003]])
    motion = ConstantRotation(omega)
    Y = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14, velocity=v)), 4, fringe=False)
    Y0 = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14)), 4, fringe=False)
    expected = np.einsum("ei,ei->e", 2 * np.cross(omega, v[ARR.sensor]), ARR.directions)
    np.testing.assert_allclose(Y - Y0, np.broadcast_to(expected, Y.shape), rtol=0, atol=1e-15)
    assert np.max(np.abs(expected)) > 1e-4  # a bias the size of the fringe: not a rounding


def test_readings_across_the_range_edge_wrap_by_whole_fringes():
    """A pure head reads set + wrap(a - set): off the truth by whole fringes 2 a_max, counted."""
    sf = np.array([3.3, -1.7, 0.4]) * A_MAX14
    motion = ConstantRotation([0.002, 0.001, -0.003])
    truth = _readings(motion, SensorErrors(specific_force=sf, atom_head=atom.AtomHead(T=T14)), 5, fringe=False)
    model = _model(motion, SensorErrors(specific_force=sf, atom_head=atom.AtomHead(T=T14, set_point=2e-4)))
    Y = model.sample(motion, 0, 5)[3]
    fringes = (truth - Y) / (2 * A_MAX14)
    np.testing.assert_allclose(fringes, np.round(fringes), rtol=0, atol=1e-9)
    assert np.all(np.abs(Y - 2e-4) <= A_MAX14 * (1 + 1e-12))
    wrapped = int(np.count_nonzero(np.round(fringes)))
    assert wrapped > 0 and model.fringe.wrapped == wrapped == model.fringe.left
    assert model.fringe.count == Y.size


def test_unwrap_removes_the_wraps_a_slow_motion_shows():
    """Successive readings that jump by more than a_max are unwrapped; what is left is the first reading's offset."""
    motion = RandomRotation(0.1, timescale=200.0, seed=3)
    n = 1600
    truth = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14)), n, fringe=False)
    assert np.ptp(truth, axis=0).max() > 6 * A_MAX14  # the signal sweeps several fringes
    assert np.max(np.abs(np.diff(truth, axis=0))) < 0.5 * A_MAX14  # slowly: every wrap shows as a jump
    set_point = truth[0]  # every element starts on its fringe's centre
    pure = _model(motion, SensorErrors(atom_head=atom.AtomHead(T=T14, set_point=set_point)))
    unwrapped = _model(motion, SensorErrors(atom_head=atom.AtomHead(T=T14, set_point=set_point, unwrap=True)))
    Yp, Yu = pure.sample(motion, 0, n)[3], unwrapped.sample(motion, 0, 800)[3]
    Yu = np.concatenate([Yu, unwrapped.sample(motion, 800, 800)[3]])  # the state carries from chunk to chunk
    assert pure.fringe.wrapped > 100 and pure.fringe.left == pure.fringe.wrapped
    assert unwrapped.fringe.wrapped == pure.fringe.wrapped and unwrapped.fringe.left == 0
    np.testing.assert_allclose(Yu, truth, rtol=0, atol=1e-12)


def test_hybrid_head_tracks_a_sweep_of_100_fringe_ranges():
    """A classical accelerometer (white noise, a bias walk) tracks the fringe: no wrap, and the atom head's noise.

    The pure head on the same motion wraps on most shots; the hybrid's error is the projection noise of the
    atom head, shot by shot (gain 1), so its Allan deviation is the atom head's at every tau (both curves are
    in the docs' figure); with a gain below 1 the classical noise enters at short tau.
    """
    motion = RandomRotation(0.3, timescale=50.0, seed=1)
    n = 3200
    base = dict(T=T14, atoms=1e5)
    classical = dict(noise=2e-5, random_walk=2e-5)  # per shot, and m/s^2/sqrt(s)
    truth = _readings(motion, SensorErrors(atom_head=atom.AtomHead(T=T14)), n, fringe=False)
    assert np.ptp(truth, axis=0).max() > 100 * A_MAX14
    hyb = _model(motion, SensorErrors(atom_head=atom.AtomHead(**base, hybrid=True), **classical))
    pure = _model(motion, SensorErrors(atom_head=atom.AtomHead(**base)))
    Yh, Yp = hyb.sample(motion, 0, n)[3], pure.sample(motion, 0, n)[3]
    assert hyb.fringe.wrapped == 0 and pure.fringe.wrapped > n
    quiet = _model(motion, SensorErrors(atom_head=atom.AtomHead(**base)))
    quiet.fringe = None  # the atom head alone, its fringe unbounded: the same projection noise draws
    Yq = quiet.sample(motion, 0, n)[3]
    np.testing.assert_allclose(Yh - truth, Yq - truth, rtol=0, atol=1e-12)
    sigma = hyb.fringe.head.sigma()
    var = np.var(Yh - truth, axis=0)
    assert np.all(np.abs(var / sigma**2 - 1) < _rel_tol(n))
    low = _model(motion, SensorErrors(atom_head=atom.AtomHead(**base, hybrid=True, hybrid_gain=0.2), **classical))
    Yl = low.sample(motion, 0, n)[3]
    assert low.fringe.wrapped == 0 and np.std(Yl - truth) > 3 * sigma  # the classical noise at short tau


def test_simulate_warns_with_the_count_of_wrapped_readings():
    head = dict(T=T14, atoms=1e5)
    e = SensorErrors(specific_force=[0.0, 0.0, 2.5 * A_MAX14], atom_head=head)
    with pytest.warns(FringeWrapWarning, match=r"fringe: \d+ of 480 atom readings"):
        r = eb.simulate(ARR, ConstantRotation([0.01, 0.005, 0.008]), e, duration=10.0, dt=0.25, prior="true")
    assert r.meta["fringe_wrapped"] == r.meta["fringe_left"] > 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", FringeWrapWarning)
        r = eb.simulate(ARR, ConstantRotation([0.01, 0.005, 0.008]), SensorErrors(atom_head=head), duration=10.0,
                        dt=0.25, prior="true")
    assert r.meta["fringe_wrapped"] == 0


def test_simulate_with_atom_heads_is_seeded_and_chunk_invariant():
    e = SensorErrors(atom_head=dict(T=T14, atoms=1e5, temperature=1e-7, velocity=[0.01, 0, 0], hybrid=True),
                     noise=1e-6)
    motion = RandomRotation(0.05, timescale=30.0, seed=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.LinearisationWarning)  # 0.05 rad/s: the paper's estimator at its limit
        warnings.simplefilter("error", FringeWrapWarning)
        a = eb.simulate(ARR, motion, e, duration=60.0, dt=0.25, prior="true", seed=5)
        b = eb.simulate(ARR, motion, e, duration=60.0, dt=0.25, prior="true", seed=5, chunk=37)
    np.testing.assert_array_equal(a.omega_hat, b.omega_hat)
    assert a.t[0] == pytest.approx(T14)  # the first window's centre: the window begins at t = 0


@pytest.mark.parametrize("kw, key", [
    (dict(T=0.0), "T"), (dict(T=-0.01), "T"), (dict(T=0.01, dead_time=-0.005), "dead_time"),
    (dict(T=0.01, cycle=0.015), "cycle"), (dict(T=0.01, contrast=0.0), "contrast"),
    (dict(T=0.01, contrast=1.2), "contrast"), (dict(T=0.01, atoms=-5.0), "atoms"),
    (dict(T=0.01, species="K39"), "species"), (dict(T=0.01, temperature=-1e-6), "temperature"),
    (dict(T=0.01, hybrid_gain=1.5), "hybrid_gain"), (dict(T=0.01, velocity=[1, 2]), "velocity"),
    (dict(tau=0.001), "T"), (dict(T=0.01, pulses=3), "pulses"),
])
def test_bad_input_names_the_key(kw, key):
    with pytest.raises((ValueError, TypeError), match=rf"atom_head {key}\b"):
        SensorErrors(atom_head=kw)


def test_run_checks_its_dt_against_the_head():
    motion = ConstantRotation([0.01, 0.02, 0.03])
    with pytest.raises(ValueError, match="^dt"):  # the window 2T = 0.3 s does not fit in the cycle
        eb.simulate(ARR, motion, SensorErrors(atom_head=dict(T=0.15)), duration=5.0, dt=0.25)
    with pytest.raises(ValueError, match="^dt"):  # a stated cycle is the run's dt
        eb.simulate(ARR, motion, SensorErrors(atom_head=dict(T=0.01, cycle=0.5)), duration=5.0, dt=0.25)


def test_config_table_reads_as_the_api(tmp_path):
    from errbudget.config import load_config

    text = """
[array]
layout = "paper"
[motion]
kind = "constant"
omega = [0.01, 0.02, 0.03]
[sensors.atom_head]
T = "14 ms"
species = "Rb87"
atoms = 1e5
contrast = 0.8
temperature = "2 uK"
dead_time = "236 ms"
velocity = [0.01, 0.0, 0.0]
"""
    p = tmp_path / "a.toml"
    p.write_text(text)
    cfg = load_config(p)
    head = cfg.errors.atom_head
    want = atom.AtomHead(T=0.014, atoms=1e5, contrast=0.8, temperature=2e-6, dead_time=0.236,
                         velocity=[0.01, 0.0, 0.0])
    assert head == want
    assert head.cycle == pytest.approx(0.264)
    bad = text.replace('contrast = 0.8', 'contrast = 1.5')
    p.write_text(bad)
    with pytest.raises(ValueError, match=r"config \[sensors\] atom_head contrast"):
        load_config(p)


@pytest.mark.parametrize("name", ["atom_paper", "atom_hybrid_triad", "atom_gravimeter"])
def test_presets_read_the_same_from_the_api_and_a_configuration(tmp_path, name):
    from errbudget.config import load_config
    from errbudget.model.sources import atom_preset

    e = atom_preset(name)
    p = tmp_path / "a.toml"
    p.write_text(f'[array]\nlayout = "paper"\n[sensors]\npreset = "{name}"\n')
    c = load_config(p).errors
    assert repr(c) == repr(e)
    head = e.atom_head
    if name == "atom_paper":  # the paper's 7.6e-5 m/s^2 per shot (norm), at 14 ms: a_max = 1e-3 m/s^2
        assert float(e.noise) * np.sqrt(3) == pytest.approx(7.6e-5, rel=1e-12)
        assert head.a_max == pytest.approx(9.952e-4, rel=1e-4) and head.cycle == 0.25
    elif name == "atom_hybrid_triad":
        assert head.hybrid and head.cycle == 1.65
    else:  # 1e6 atoms, T = 60 ms: 1 / (sqrt(N) k T^2) per shot, its density sigma sqrt(T_c)
        assert head.sigma() == pytest.approx(1 / (1e3 * head.k * 0.06**2), rel=1e-12)
        assert head.cycle == pytest.approx(1 / 1.85)
    with pytest.raises(ValueError, match="name"):
        atom_preset("atom_unknown")
