"""The per-head sampling delay (model/sources/timing.py): the simulator reads each head at its own instants, the
linearised routes take ``delay * dy/dt``; both checked against the simulator on the paper's trajectory.

Every run here is deterministic (the delay is stated, no other error), so the tolerances are the first-order
approximation's, not a sampling error: the issue's 5 % for the rms ratio (the measured worst over 20 sets of
benchmarks/head_delay_check.py: 0.07 % for the trajectory route, 1.9 % for budget()).
"""
import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.allan_trajectory import trajectory_allan
from errbudget.errors import InputError
from errbudget.model.motion import ConstantRotation, paper_trajectory
from errbudget.model.readings import fill_x_true
from errbudget.model.sources import SOURCES, SensorErrors

ARR = eb.Array.paper(1.0)
DELAYS = [0.0, 1e-3, 2e-3, 3e-3]


def _rms(x):
    return float(np.sqrt(np.mean(np.sum(x**2, axis=1))))


@pytest.fixture(scope="module")
def trajectory():
    return paper_trajectory(1.0, duration=2001.0)  # the paper's trajectory; the tests run its first 200 s


def test_the_record_is_a_schedule_source_outside_the_formula():
    rec = [s for s in SOURCES if s.name == "head_delay"]
    assert len(rec) == 1 and rec[0].stage == "schedule" and not rec[0].in_formula and not rec[0].has_block


def test_a_zero_delay_changes_no_number(trajectory):
    a = eb.simulate(ARR, trajectory, SensorErrors(noise=1e-6), duration=50.0, seed=3)
    b = eb.simulate(ARR, trajectory, SensorErrors(noise=1e-6, head_delay=0.0), duration=50.0, seed=3)
    assert np.array_equal(a.omega_hat, b.omega_hat)


def test_a_delayed_head_reads_the_motion_at_its_own_instant(trajectory):
    # the readings of a delay d at t equal the readings without delay at t + d (a shift of the whole motion)
    from errbudget.analysis.static_draw import realize_static
    from errbudget.model.readings import ReadingModel

    d = 0.25 * 3  # three samples
    e = SensorErrors(head_delay=[d] * 4)
    streams = np.random.SeedSequence(0).spawn(16)
    late = ReadingModel(ARR, realize_static(ARR, trajectory, e, streams, "rotated"), 0.25, streams)
    on_time = ReadingModel(ARR, realize_static(ARR, trajectory, SensorErrors(), streams, "rotated"), 0.25, streams)
    y_late = late.sample(trajectory, 0, 40)[3]
    y_on = on_time.sample(trajectory, 0, 43)[3]
    np.testing.assert_allclose(y_late, y_on[3:], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("gravity", [None, [0.0, 0.0, 9.81]])
def test_trajectory_route_within_5_percent_of_the_simulator(trajectory, gravity):
    e = SensorErrors(head_delay=DELAYS, gravity=gravity)
    r = eb.simulate(ARR, trajectory, e, duration=200.0, seed=1)
    es = r.omega_hat - r.omega
    if gravity is not None:  # the delay's part: the error of the run without it removed
        r0 = eb.simulate(ARR, trajectory, SensorErrors(gravity=gravity), duration=200.0, seed=1)
        es = es - (r0.omega_hat - r0.omega)
    el = trajectory_allan(ARR, trajectory, e, 200.0, seed=1).error
    assert _rms(es) > 1e-6  # the delay is seen
    assert abs(_rms(el) / _rms(es) - 1) < 0.05
    assert _rms(es - el) / _rms(es) < 0.1  # sample by sample too


def test_budget_row_within_5_percent_of_the_simulator(trajectory):
    e = SensorErrors(head_delay=DELAYS)
    r = eb.simulate(ARR, trajectory, e, duration=200.0, seed=1)
    idx = np.arange(0, len(r.t), 20)
    _, alpha = trajectory.sample(r.t[idx])
    b = [eb.budget(ARR, r.omega[i], e, alpha=alpha[k]) for k, i in enumerate(idx)]
    assert b[0].rows[0].source == "head_delay" and b[0].rows[0].kind == "systematic"
    assert any("jerk neglected" in a for a in b[0].assumptions)
    off = np.array([x.offset for x in b])
    assert abs(_rms(off) / _rms(r.omega_hat[idx] - r.omega[idx]) - 1) < 0.05


def test_budget_row_with_gravity_turning_matches_the_exact_readings():
    # a constant rotation with gravity: the row is omega x g times the delay, through d omega_hat / d y
    w = np.array([0.3, -0.2, 0.6])
    g = np.array([0.0, 0.0, 9.81])
    b = eb.budget(ARR, w, SensorErrors(head_delay=DELAYS, gravity=g))
    from errbudget.analysis.compiled import compiled_for

    Jn = compiled_for(ARR, "rotated").jacobians_many(w[None], np.zeros((1, 3)), -g, blocks={"noise"})[1]["noise"][0]
    dy = np.asarray(DELAYS)[ARR.sensor] * (ARR.directions @ np.cross(w, g))
    assert np.any(dy != 0)
    np.testing.assert_allclose(b.offset, Jn @ dy, rtol=1e-10, atol=1e-15)


def test_constant_rotation_without_gravity_has_no_delay_error():
    r = eb.simulate(ARR, ConstantRotation.paper(1.0), SensorErrors(head_delay=DELAYS), duration=10.0)
    assert np.max(np.abs(r.omega_hat - r.omega)) < 1e-12
    assert np.all(eb.budget(ARR, [0.0, 0.0, 1.0], SensorErrors(head_delay=DELAYS)).offset == 0)


def test_bad_delays_are_named():
    with pytest.raises(InputError, match="head_delay"):
        SensorErrors(head_delay=-1e-3)
    with pytest.raises(InputError, match="head_delay"):
        SensorErrors(head_delay=[[1e-3]])
    with pytest.raises(InputError, match="head_delay.*one per head"):
        eb.budget(ARR, [0, 0, 1.0], SensorErrors(head_delay=[1e-3, 2e-3]))
    assert SensorErrors(head_delay="2 ms").head_delay == pytest.approx(2e-3)


def test_a_head_read_after_the_motion_ends_is_named(trajectory):
    with pytest.raises(ValueError, match="duration"):
        eb.simulate(ARR, trajectory, SensorErrors(head_delay=[0, 0, 0, 2.0]), duration=2000.0)


def test_config_reads_one_delay_per_head():
    from errbudget.model.sources import source

    got = source("head_delay").from_config({"head_delay": [0.0, "1 ms", "2 ms", "3 ms"]}, ARR, "[sensors]")
    np.testing.assert_allclose(got["head_delay"], DELAYS)
    with pytest.raises(InputError, match="head_delay"):
        source("head_delay").from_config({"head_delay": [0.0, 1.0]}, ARR, "[sensors]")


def test_reading_rates_by_a_finite_difference():
    # dW/dt with the jerk neglected: W(omega + alpha h, alpha) - W(omega - alpha h, alpha) over 2h
    from errbudget.model.sources.timing import reading_rates

    w, a, h = np.array([[0.3, -0.2, 0.6]]), np.array([[0.05, 0.1, -0.02]]), 1e-5
    ys = []
    for sgn in (-1, 1):
        X = np.empty((1, 12))
        fill_x_true(w + sgn * h * a, a, np.zeros(3), np.zeros(0), 1.0, X)
        ys.append(X @ eb.model.geometry.design_rows(ARR.positions, ARR.directions).T)
    np.testing.assert_allclose(reading_rates(ARR, w, a), (ys[1] - ys[0]) / (2 * h), rtol=1e-6, atol=1e-12)
