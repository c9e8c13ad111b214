"""Atom heads in the linearised budget, the trajectory route and the Allan budget, against the simulator.

The window row is deterministic (second order in the window): it is compared with noise-free runs
(a hybrid head with an error-free classical sensor reads the window average itself, no fringe). The
noise rows are compared with seeded Monte-Carlo runs, the tolerance from the sample count.
"""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis import linear_budget as lb
from errbudget.errors import FringeWrapWarning
from errbudget.model.motion import ConstantRotation, SampledTrajectory, paper_trajectory
from errbudget.model.sources import SensorErrors

ARR = eb.Array.paper()


def _rows(omega, errors, alpha):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        _, rows, _ = lb._moments(ARR, omega, errors, alpha, "rotated", 1, None, 0.25)
    return {r["source"]: r for r in rows}


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.mark.parametrize("T", [0.014, 0.044, 0.1])
def test_window_row_at_constant_alpha_against_the_simulator(T):
    """omega(t) = omega0 + alpha t: the row (T^2/12 d^2y/dt^2 through J) is the error of the window read as a sample."""
    tk = np.linspace(0.0, 30.0, 31)
    alpha = np.array([0.01, 0.02, -0.015])
    motion = SampledTrajectory(tk, np.array([0.3, -0.2, 0.4]) + alpha * tk[:, None])  # a line: alpha exact
    e = SensorErrors(atom_head=dict(T=T, hybrid=True))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, motion, e, duration=25.0, dt=0.25, prior="true")
    err = r.omega_hat - r.omega
    row = _rows(r.omega, e, r.alpha)["atom_head"]["offset"]
    assert _rms(err) > 1e-8  # an effect well above rounding
    assert _rms(err - row) < 0.01 * _rms(err)  # measured: 5e-8 (14 ms) .. 3e-6 (100 ms)


@pytest.mark.parametrize("T", [0.014, 0.044])
def test_window_error_along_the_paper_trajectory(T):
    """The trajectory route's window term (the angular jerk included) against the simulated error, sample by sample."""
    motion = paper_trajectory(1.0, duration=400.0)
    e = SensorErrors(atom_head=dict(T=T, hybrid=True))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, motion, e, duration=300.0, dt=0.25, prior="true")
        ta = eb.trajectory_allan(ARR, motion, e, 300.0, dt=0.25)
    err = r.omega_hat - r.omega
    assert _rms(err) > 1e-7
    assert _rms(err - ta.error) < 0.01 * _rms(err)  # measured: 3e-5 (14 ms), 2e-4 (44 ms)
    # the configuration's row neglects the angular jerk: on this trajectory it is not the error
    row = _rows(r.omega, e, r.alpha)["atom_head"]["offset"]
    assert _rms(err - row) > 0.3 * _rms(err)


def test_projection_noise_row_with_contrast_against_the_simulator():
    omega = np.array([0.3, -0.2, 0.25])
    e = SensorErrors(atom_head=dict(T=0.014, atoms=1e5, sigma_v=6e-4, hybrid=True))
    n = 4000
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, ConstantRotation(omega), e, duration=n * 0.25, dt=0.25, prior="true", seed=11)
    rows = _rows(omega[None], e, np.zeros((1, 3)))
    row = rows["projection_noise"]
    cov = row["covariance"][0]
    head = e.atom_head
    ratio = head.contrast_at(omega, ARR.directions)
    assert 0.2 < ratio.min() < 0.9
    err = r.omega_hat - r.omega
    ms = np.mean(np.sum(err**2, axis=1))
    # the mean square of a sum of 3 correlated components: its relative standard error is below sqrt(2 / n)
    assert abs(ms / np.trace(cov) - 1) < 4.5 * np.sqrt(2.0 / n)
    rows_rest = _rows(omega[None], SensorErrors(atom_head=dict(T=0.014, atoms=1e5, hybrid=True)), np.zeros((1, 3)))
    assert np.trace(cov) > 1.5 * np.trace(rows_rest["projection_noise"]["covariance"][0])  # the contrast's cost


def test_coriolis_row_against_the_simulator():
    """Per-head cloud velocities: the row is the simulated offset (a common velocity would cancel in W).

    T = 5 ms, so that the biases (up to 3.5e-3 m/s^2) stay inside the fringe (a_max = 7.8e-3 m/s^2): a hybrid
    head whose first shot errs by more than a_max locks onto the wrong fringe (counted as a wrap).
    """
    omega = np.array([0.3, -0.2, 0.25])
    v = np.array([[0.0, 0.0, 0.0], [0.004, 0.0, 0.0], [0.0, -0.003, 0.002], [0.001, 0.001, -0.004]])
    e = SensorErrors(atom_head=dict(T=0.005, velocity=v, hybrid=True))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, ConstantRotation(omega), e, duration=2.0, dt=0.25, prior="true")
    row = _rows(omega[None], e, np.zeros((1, 3)))["coriolis"]["offset"][0]
    err = (r.omega_hat - r.omega)[0]
    assert np.linalg.norm(err) > 1e-4  # 2 Omega x v ~ 2e-3 m/s^2: a large error at this rate
    assert np.linalg.norm(err - row) < 0.05 * np.linalg.norm(err)  # first order in 2 Omega x v / (omega^2 l)
    common = SensorErrors(atom_head=dict(T=0.014, velocity=[0.004, -0.002, 0.001], hybrid=True))
    assert np.linalg.norm(_rows(omega[None], common, np.zeros((1, 3)))["coriolis"]["offset"]) < 1e-12


def test_allan_budget_of_a_head_array_with_dead_time():
    """Projection noise is white at the cycle: sigma^2 dt / tau through the readings' gains, whatever the dead time."""
    omega = np.array([0.3, -0.2, 0.25])
    out = []
    for dt in (0.05, 0.25, 1.0):  # 2T = 28 ms: duty cycles 56 %, 11 %, 2.8 %
        e = SensorErrors(atom_head=dict(T=0.014, atoms=1e5))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", eb.ValidityWarning)
            b = eb.allan_budget(ARR, e, omega, dt=dt)
            rows = _rows(omega[None], e, np.zeros((1, 3)))
        assert "projection_noise" in b.keys()
        tau = np.array([10.0, 100.0])
        avar = b.avar(tau)[0]
        one = np.trace(rows["projection_noise"]["covariance"][0])  # one shot's mean square
        out.append(avar)
        np.testing.assert_allclose(avar, one * dt / tau, rtol=1e-9)


def test_budget_warns_where_a_pure_head_reading_leaves_its_fringe():
    e = SensorErrors(atom_head=dict(T=0.014, atoms=1e5))
    with pytest.warns(FringeWrapWarning, match="beyond a_max"):
        eb.budget(ARR, [0.1, 0.05, 0.02], e, dt=0.25)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FringeWrapWarning)
        eb.budget(ARR, [0.1, 0.05, 0.02], SensorErrors(atom_head=dict(T=0.014, atoms=1e5, hybrid=True)), dt=0.25)


def test_technical_noise_rows_and_readings():
    """Vibration (k^2 S_a T^3/3 in phase, short pulses) and laser phase noise (pi^2 S_phi / (4 tau)), per shot."""
    from errbudget.model import atom

    k = atom.k_eff("Rb87")
    T, tau, Sa, Sp = 0.014, 1e-5, 1e-14, 1e-12
    head = atom.AtomHead(T=T, vibration_psd=Sa, hybrid=True)
    assert head.technical()[0] == pytest.approx(np.sqrt(k**2 * Sa * T**3 / 3) / (k * T**2), rel=1e-12)
    # the sensitivity function's derivative, squared and integrated numerically: pi^2 / (2 tau)
    t = np.linspace(-T - 2 * tau, T + 2 * tau, 2_000_001)
    gp = np.gradient(atom.sensitivity(t, T, tau), t)
    assert np.trapezoid(gp**2, t) == pytest.approx(np.pi**2 / (2 * tau), rel=1e-3)
    head = atom.AtomHead(T=T, tau=tau, laser_phase_psd=Sp, vibration_psd=Sa, hybrid=True)
    vib, las = head.technical()
    assert las == pytest.approx(np.sqrt(np.pi**2 * Sp / (4 * tau)) / (k * head.scale), rel=1e-12)
    omega = np.array([0.3, -0.2, 0.25])
    e = SensorErrors(atom_head=head)
    rows = _rows(omega[None], e, np.zeros((1, 3)))
    assert {"atom_vibration", "atom_laser_phase"} <= set(rows)
    n = 4000
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, ConstantRotation(omega), e, duration=n * 0.25, dt=0.25, prior="true", seed=2)
    ms = np.mean(np.sum((r.omega_hat - r.omega) ** 2, axis=1))
    expected = sum(np.trace(rows[k]["covariance"][0]) for k in ("atom_vibration", "atom_laser_phase"))
    assert abs(ms / expected - 1) < 4.5 * np.sqrt(2.0 / n)
    with pytest.raises(ValueError, match="tau"):
        atom.AtomHead(T=T, laser_phase_psd=Sp)


def test_sequential_heads_on_the_paper_trajectory():
    """Heads interrogated in sequence, one window after the other (30 ms apart, each 28 ms long): the time-offset
    row (first order in the delay, the trajectory route) with the window's, against the simulated error sample by
    sample, within 5 %. On the paper's trajectory at 1 rad/s (hybrid heads: pure ones would leave their fringe
    there); the row is first order in ``alpha delay / |omega|``: 2.7 % of the error here, 25 % at 0.05 rad/s with
    50 ms delays (measured), where the error is no longer small against omega."""
    motion = paper_trajectory(1.0, duration=400.0)
    e = SensorErrors(atom_head=dict(T=0.014, hybrid=True), head_delay=[0.0, 0.03, 0.06, 0.09])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, motion, e, duration=300.0, dt=0.25, prior="true")
        ta = eb.trajectory_allan(ARR, motion, e, 300.0, dt=0.25)
    err = r.omega_hat - r.omega
    assert _rms(err) > 1e-3
    assert _rms(err - ta.error) < 0.05 * _rms(err)
