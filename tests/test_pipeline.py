"""The sensor pipeline of errbudget.model.readings: each stage's contract, and the stages composed by hand
reproducing simulate's readings bit for bit."""
import numpy as np
import pytest

from errbudget import Array, BiasDrift, ConstantRotation, SensorErrors, paper_trajectory, simulate
from errbudget.analysis.simulation import N_STREAMS, _validity_kernel, _validity_sums, static_errors
from errbudget.estimation.w_estimators import least_squares
from errbudget.model.kinematics import W_matrix
from errbudget.model.readings import (ErrorProcesses, InstantaneousTransfer, Kinematics, OutputMapping, ReadingModel,
                                      UniformSchedule, true_design)

DT = 0.25
ERRORS = SensorErrors(noise=4e-5, bias=BiasDrift(1e-9, walk=1e-8, direction="random"), position_error=1e-4,
                      misalignment=1e-4, scale_factor=1e-4)
GRAVITY = SensorErrors(noise=4e-5, misalignment=1e-3, gravity=(0.0, 0.0, -9.81))


def _model(array, motion, errors, seed):
    streams = np.random.SeedSequence(seed).spawn(N_STREAMS)  # as simulate spawns them
    real = static_errors(array, motion, errors, seed=seed)
    return ReadingModel(array, real, DT, streams, constant_omega=motion.omega if motion.constant else None), real


# ---------------------------------------------------------------------------------------- stage 3
def test_schedule_gives_every_head_the_same_instants():
    s = UniformSchedule(DT, 4)
    assert s.common
    np.testing.assert_array_equal(s.offsets, np.zeros(4))
    t = s.times(100, 7)
    np.testing.assert_array_equal(t, (100 + np.arange(7)) * DT)
    h = s.head_times(100, 7)
    assert h.shape == (7, 4)
    for k in range(4):
        np.testing.assert_array_equal(h[:, k], t)


def test_schedule_depends_on_the_index_alone():
    s = UniformSchedule(DT, 4)
    whole = s.times(0, 1000)
    parts = np.concatenate([s.times(n0, min(97, 1000 - n0)) for n0 in range(0, 1000, 97)])
    np.testing.assert_array_equal(parts, whole)


def test_reading_model_schedules_every_head_of_the_array():
    arr = Array.paper(1.0)
    model, _ = _model(arr, ConstantRotation.paper(1.0), ERRORS, 1)
    assert model.schedule.common and model.schedule.head_times(0, 3).shape == (3, arr.n_sensors)


# ---------------------------------------------------------------------------------------- stage 1
def test_kinematics_is_the_true_design_times_x():
    arr, motion = Array.paper(1.0), paper_trajectory(1.0)
    real = static_errors(arr, motion, ERRORS, seed=2)
    k = Kinematics(arr, real, DT)
    om, al = motion.sample(np.arange(50) * DT)
    F = k(om, al)
    x = np.concatenate([W_matrix(om, al).reshape(-1, 9), np.broadcast_to(real.specific_force, (50, 3))], axis=1)
    np.testing.assert_allclose(F, x @ true_design(arr, real).T, rtol=1e-12, atol=1e-15)
    assert F.flags.writeable  # a fresh array


def test_kinematics_of_a_constant_rotation_is_computed_once():
    arr, motion = Array.paper(1.0), ConstantRotation.paper(2.0)
    real = static_errors(arr, motion, ERRORS, seed=2)
    k = Kinematics(arr, real, DT, constant_omega=motion.omega)
    om, al = motion.sample(np.arange(5) * DT)
    F = k(om, al)
    assert not F.flags.writeable and F.shape == (5, arr.n_elements)
    np.testing.assert_array_equal(F, np.broadcast_to(k.constant, F.shape))
    np.testing.assert_array_equal(F, Kinematics(arr, real, DT)(om, al))  # the same numbers as sample by sample


def test_kinematics_with_gravity_carries_the_attitude_across_chunks():
    arr, motion = Array.paper(1.0), paper_trajectory(1.0)
    real = static_errors(arr, motion, GRAVITY, seed=3)
    om, al = motion.sample(np.arange(300) * DT)
    whole = Kinematics(arr, real, DT)(om, al)
    k = Kinematics(arr, real, DT)
    parts = np.concatenate([k(om[a:a + 41], al[a:a + 41]) for a in range(0, 300, 41)])
    np.testing.assert_array_equal(parts, whole)
    assert np.ptp(whole[:, 0]) > 1.0  # gravity turns with the body: the readings change by m/s^2


# ---------------------------------------------------------------------------------------- stage 2
def test_transfer_is_instantaneous_today():
    tr = InstantaneousTransfer()
    F = np.arange(12.0).reshape(3, 4)
    assert tr(F, 0) is F and tr.window == 0.0


# ---------------------------------------------------------------------------------------- stage 4
def test_error_processes_do_not_depend_on_the_chunking_or_the_motion():
    arr = Array.paper(1.0)
    real = static_errors(arr, ConstantRotation.paper(1.0), ERRORS, seed=4)
    n = 500
    whole = ErrorProcesses(arr, real, DT, np.random.SeedSequence(4).spawn(N_STREAMS)).values(0, n)
    p = ErrorProcesses(arr, real, DT, np.random.SeedSequence(4).spawn(N_STREAMS))
    parts = np.concatenate([p.values(n0, min(77, n - n0), p.draw(n0, min(77, n - n0))) for n0 in range(0, n, 77)])
    np.testing.assert_array_equal(parts, whole)
    assert len(p) == 2 and np.std(whole) > 1e-5  # white noise and the bias
    # readings - kinematics = the processes, whatever the motion
    for motion in (ConstantRotation.paper(1.0), paper_trajectory(1.0)):
        model, _ = _model(arr, motion, ERRORS, 4)
        t, om, al, Y = model.sample(motion, 0, n)
        np.testing.assert_allclose(Y - model.kinematics(om, al), whole, rtol=0, atol=1e-15)


def test_no_process_no_noise():
    arr, motion = Array.paper(1.0), ConstantRotation.paper(1.0)
    model, _ = _model(arr, motion, SensorErrors(), 0)
    assert len(model.processes) == 0 and model.processes.values(0, 10) is None
    np.testing.assert_array_equal(model.additive(0, 10), np.zeros((10, arr.n_elements)))
    t, om, al, Y = model.sample(motion, 0, 10)
    assert Y.flags.writeable  # a fresh array, not the constant's broadcast view
    np.testing.assert_array_equal(Y, np.broadcast_to(model.kinematics.constant, Y.shape))


# ---------------------------------------------------------------------------------------- stage 5
def test_output_mapping_is_the_identity_today():
    arr = Array.paper(1.0)
    model, _ = _model(arr, ConstantRotation.paper(1.0), ERRORS, 0)
    assert model.output.identity
    Y = np.array([[0.3, -7.2]])
    assert model.output(Y) is Y and Y.tolist() == [[0.3, -7.2]]


def test_output_mapping_quantises_clips_and_wraps():
    q = OutputMapping(step=0.5)
    np.testing.assert_array_equal(q(np.array([[0.2, 0.26, -0.74, 1.25]])), [[0.0, 0.5, -0.5, 1.0]])  # half to even
    c = OutputMapping(full_scale=2.0)
    np.testing.assert_array_equal(c(np.array([[3.0, -5.0, 1.5]])), [[2.0, -2.0, 1.5]])
    w = OutputMapping(wrap=4.0)
    np.testing.assert_allclose(w(np.array([[3.0, -3.0, 1.0, 2.0]])), [[-1.0, 1.0, 1.0, -2.0]])
    # in that order: wrapped, then clipped, then quantised
    both = OutputMapping(step=1.0, full_scale=1.2, wrap=4.0)
    np.testing.assert_array_equal(both(np.array([[5.7, 1.9, -0.4]])), [[1.0, 1.0, -0.0]])
    ro = np.broadcast_to(np.array([3.0, -3.0]), (2, 2))  # a read-only input is not written
    np.testing.assert_array_equal(c(ro), [[2.0, -2.0], [2.0, -2.0]])
    assert ro[0, 0] == 3.0


def test_output_mapping_parameters_are_checked_by_name():
    for key, bad in (("step", 0.0), ("full_scale", -1.0), ("wrap", float("nan"))):
        with pytest.raises(ValueError, match=key):
            OutputMapping(**{key: bad})


# ------------------------------------------------------------------------------------ composition
@pytest.mark.parametrize("motion, errors", [(ConstantRotation.paper(5.0), SensorErrors.paper()),
                                            (paper_trajectory(1.0), ERRORS),
                                            (paper_trajectory(1.0), GRAVITY)],
                         ids=["constant-paper", "trajectory", "trajectory-gravity"])
def test_stages_composed_by_hand_reproduce_simulate(motion, errors):
    """schedule -> motion -> kinematics -> transfer -> + processes -> output, then the least squares with the
    nominal array: simulate's W_hat and s_hat bit for bit (chunks of 300 against simulate's default)."""
    arr, seed, n, m = Array.paper(1.0), 7, 1000, 300
    r = simulate(arr, motion, errors, duration=n * DT, dt=DT, seed=seed, keep_W=True)
    model, _ = _model(arr, motion, errors, seed)
    X = np.empty((n, 12))
    for n0 in range(0, n, m):
        k = min(m, n - n0)
        t = model.schedule.times(n0, k)
        om, al = motion.sample(t)
        add = model.processes.values(n0, k, model.processes.draw(n0, k))
        F = model.transfer(model.kinematics(om, al), n0)
        Y = model.output(F + add)
        least_squares(np.ascontiguousarray(Y), np.ascontiguousarray(arr.pinv), X[n0:n0 + k])
    np.testing.assert_array_equal(X[:, :9].reshape(n, 3, 3), r.W_hat)
    np.testing.assert_array_equal(X[:, 9:], r.s_hat)


def test_reading_model_sample_is_the_composition():
    arr, motion = Array.paper(1.0), paper_trajectory(1.0)
    a, _ = _model(arr, motion, ERRORS, 9)
    b, _ = _model(arr, motion, ERRORS, 9)
    for n0 in (0, 200):
        t, om, al, Y = a.sample(motion, n0, 200)
        om2, al2 = motion.sample(b.schedule.times(n0, 200))
        Y2 = b.output(b.transfer(b.kinematics(om2, al2), n0) + b.processes.values(n0, 200))
        np.testing.assert_array_equal(Y, Y2)


# ------------------------------------------------------------------------------ simulate's sums
def test_validity_kernel_matches_the_numpy_sums():
    rng = np.random.default_rng(5)
    w = np.broadcast_to(np.array([0.3, -0.2, 0.5]), (5000, 3))  # a constant rotation's view
    wh = w + 0.4 * rng.standard_normal((5000, 3))  # some samples flipped
    for omega in (w, np.ascontiguousarray(w)):
        f, sq, sp = _validity_kernel(wh, omega)
        f0, sq0, sp0 = _validity_sums(wh, omega)
        assert f == f0 and 0 < f < 5000
        assert sq == pytest.approx(sq0, rel=1e-12) and sp == pytest.approx(sp0, rel=1e-12)
