"""Motions: fixed |omega|, alpha consistent with omega, the paper's trajectory."""
import numpy as np
import pytest

from errbudget import ConstantRotation, RandomRotation, SampledTrajectory, paper_trajectory
from errbudget.model.motion import load_paper_omega


def _fd_alpha(motion, t, h=1e-3):
    return (motion.sample(t + h)[0] - motion.sample(t - h)[0]) / (2 * h)


def test_constant_rotation_paper():
    m = ConstantRotation.paper(0.5)
    w, a = m.sample(np.arange(5.0))
    np.testing.assert_allclose(w, 0.5 / np.sqrt(3))
    np.testing.assert_array_equal(a, 0.0)


@pytest.mark.parametrize("mag", [0.05, 1.0, 5.0])
def test_random_rotation_fixed_norm_and_alpha(mag):
    m = RandomRotation(mag, timescale=20.0, seed=4)
    t = np.linspace(1.0, 500.0, 301)
    w, a = m.sample(t)
    np.testing.assert_allclose(np.linalg.norm(w, axis=1), mag, rtol=1e-13)
    # central difference error ~ h^2 |omega'''| ~ 1e-6 * mag / tau^3
    np.testing.assert_allclose(a, _fd_alpha(m, t), atol=1e-8 * mag)
    assert np.abs(a).max() > 1e-3 * mag / 20.0  # it does move


def test_random_rotation_seeded():
    t = np.linspace(0, 100, 50)
    a = RandomRotation(1.0, seed=1).sample(t)[0]
    np.testing.assert_array_equal(a, RandomRotation(1.0, seed=1).sample(t)[0])
    assert not np.allclose(a, RandomRotation(1.0, seed=2).sample(t)[0])
    # chunked evaluation gives the same numbers
    m = RandomRotation(1.0, seed=1)
    np.testing.assert_array_equal(np.vstack([m.sample(t[:20])[0], m.sample(t[20:])[0]]), a)


def test_paper_trajectory_loads_published_rows():
    w = load_paper_omega()
    assert w.shape == (20001, 3)
    np.testing.assert_allclose(np.linalg.norm(w, axis=1), 1.0, atol=1e-7)  # data README: |omega| = 1 to 1e-8
    np.testing.assert_array_equal(w[0], [-0.48201198, -0.84915837, -0.21585761])  # first row of Fig3.csv


def test_paper_trajectory_resampled():
    m = paper_trajectory(2.0, duration=2000.0)
    rows = load_paper_omega()
    t_rows = np.linspace(0, 2000.0, len(rows))
    w, a = m.sample(t_rows[::97])
    # passes through the published samples (they have norm 1 to 1e-8, so renormalising moves them by ~1e-8)
    np.testing.assert_allclose(w, 2.0 * rows[::97], atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(w, axis=1), 2.0, rtol=1e-13)
    t = np.linspace(1.0, 1999.0, 401)
    np.testing.assert_allclose(m.sample(t)[1], _fd_alpha(m, t, h=1e-4), atol=1e-6)


def test_sampled_trajectory_without_normalisation():
    t = np.linspace(0, 10, 101)
    w = np.stack([np.sin(t), np.cos(t), 0.1 * t], axis=1)
    m = SampledTrajectory(t, w)
    tt = np.linspace(0.5, 9.5, 7)
    wi, ai = m.sample(tt)
    np.testing.assert_allclose(wi[:, 0], np.sin(tt), atol=1e-4)
    np.testing.assert_allclose(ai[:, 0], np.cos(tt), atol=1e-3)


def test_motion_bad_input():
    with pytest.raises(ValueError, match="omega"):
        ConstantRotation([1.0, np.nan, 0])
    with pytest.raises(ValueError, match="magnitude"):
        RandomRotation(-1.0)
    with pytest.raises(ValueError, match="timescale"):
        RandomRotation(1.0, timescale=0)
    with pytest.raises(ValueError, match="t: sample times must be strictly increasing"):
        SampledTrajectory([0, 1, 1, 2], np.ones((4, 3)))
    with pytest.raises(ValueError, match="omega"):
        SampledTrajectory([0, 1, 2, 3], np.ones((3, 3)))
    with pytest.raises(ValueError, match="duration"):
        paper_trajectory(1.0).check_duration(3000.0)


def test_load_trajectory_by_name():
    from errbudget import load_trajectory

    m = load_trajectory("paper", magnitude=0.5)
    t = np.linspace(0, 2000, 9)
    np.testing.assert_array_equal(m.sample(t)[0], paper_trajectory(0.5).sample(t)[0])
    with pytest.raises(ValueError, match="name"):
        load_trajectory("lissajous")
