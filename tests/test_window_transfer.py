"""Stage 2 as a window average (model/transfer.py, an atom interferometer's reading): each reading against a direct
quadrature of the specific force over its window, the second-moment law, gravity turning inside the window, and
the contract (chunking, the constant rotation, bad input).
"""
import numpy as np
import pytest
from scipy.integrate import quad

import errbudget as eb
from errbudget.analysis.static_draw import N_STREAMS, realize_static
from errbudget.model import atom
from errbudget.model.motion import ConstantRotation, paper_trajectory
from errbudget.model.readings import ReadingModel, true_design
from errbudget.model.sources import SensorErrors
from errbudget.model.transfer import WindowTransfer

ARR = eb.Array.paper(1.0)
STREAMS = np.random.SeedSequence(0).spawn(N_STREAMS)


def _model(motion, transfer, dt, errors=None, constant=None):
    real = realize_static(ARR, motion, errors or SensorErrors(), STREAMS, "rotated")
    return ReadingModel(ARR, real, dt, STREAMS, constant_omega=constant, transfer=transfer), real


def _force(motion, G, t):
    """Specific force of every element at the instants t (no gravity): G x(t), x = [vec W(omega, alpha); 0]."""
    om, al = motion.sample(np.atleast_1d(t))
    W = eb.W_matrix(om, al)
    X = np.concatenate([W.reshape(len(om), 9), np.zeros((len(om), 3))], axis=1)
    return X @ G.T


@pytest.fixture(scope="module")
def trajectory():
    return paper_trajectory(5.0, duration=2000.0)


@pytest.mark.parametrize("T,tau", [(0.014, 0.0), (0.1, 2e-4)])
def test_each_reading_is_the_quadrature_of_the_specific_force_over_its_window(trajectory, T, tau):
    """On the paper's trajectory (5 rad/s), with dt = 0.23 s so that the trajectory's knots fall inside windows:
    every reading of 12 elements at 25 windows across the 2000 s against adaptive quadrature of f(t) F_e(t) / S,
    relative to the reading's scale, to 1e-9."""
    tr = WindowTransfer.atom(T, tau)
    dt = 0.23
    model, real = _model(trajectory, tr, dt)
    G = true_design(ARR, real)
    S = atom.scale_factor(T, tau)
    n_all = int(1999.0 / dt)
    worst = 0.0
    for n0 in np.linspace(0, n_all - 2, 25).astype(int):
        t, _, _, Y = model.sample(trajectory, n0, 1)
        edges = [0.0, T] if tau == 0 else [0.0, tau, T + tau, T + 2 * tau]
        edges = sorted({-e for e in edges} | set(edges))
        for e in range(ARR.n_elements):
            ref = sum(quad(lambda u: atom.response(u, T, tau) * _force(trajectory, G, t[0] + u)[0, e], a, b,
                           epsabs=0, epsrel=1e-13, limit=200)[0] for a, b in zip(edges[:-1], edges[1:])) / S
            worst = max(worst, abs(Y[0, e] - ref) / max(1.0, np.abs(Y[0]).max()))
    assert worst < 1e-9, worst


def test_the_window_average_against_its_second_moment_law(trajectory):
    """a_bar - a(t) = a''(t) M/(2 S) + O(T^4): for T = 40 ms short pulses (M/(2S) = T^2/12) on the paper's
    trajectory, the difference of windowed and instantaneous readings against the central difference of the
    instantaneous ones, within 2 % in rms."""
    T = 0.04
    tr = WindowTransfer.atom(T)
    model_w, real = _model(trajectory, tr, 0.25)
    _, _, _, Yw = model_w.sample(trajectory, 0, 4000)
    t = model_w.schedule.times(0, 4000)
    G = true_design(ARR, real)
    h = 1e-3
    d2 = (_force(trajectory, G, t + h) - 2 * _force(trajectory, G, t) + _force(trajectory, G, t - h)) / h**2
    diff = Yw - _force(trajectory, G, t)
    pred = d2 * atom.response_moment(T) / (2 * atom.scale_factor(T))
    assert atom.response_moment(T) / (2 * atom.scale_factor(T)) == pytest.approx(T**2 / 12, rel=1e-14)
    ratio = np.sqrt(np.mean(diff**2)) / np.sqrt(np.mean(pred**2))
    assert abs(ratio - 1) < 0.02, ratio
    assert np.sqrt(np.mean((diff - pred) ** 2)) < 0.02 * np.sqrt(np.mean(pred**2))


def test_gravity_turning_inside_the_window():
    """A constant rotation with gravity: the body-frame gravity R(t)^T g is exact (a rotation about a fixed
    axis), so each reading is the quadrature of -d_e . R(t)^T g (plus the constant W r_e term) over its window;
    to 1e-9 of g over 60 samples of a 3 rad/s rotation, T = 50 ms, tau = 0.1 ms."""
    T, tau = 0.05, 1e-4
    w = np.array([1.0, 2.0, 2.0])  # |w| = 3 rad/s
    motion = ConstantRotation(w)
    g = np.array([0.0, 0.0, 9.81])
    model, real = _model(motion, WindowTransfer.atom(T, tau), 0.2, SensorErrors(gravity=g.tolist()), constant=w)
    t, _, _, Y = model.sample(motion, 0, 60)
    G = true_design(ARR, real)
    k = w / 3.0

    def gb(u):  # R(u)^T g, R(u) = exp([w]x u): turn g by -|w| u about k
        th = -3.0 * u
        return g * np.cos(th) + np.cross(k, g) * np.sin(th) + k * (k @ g) * (1 - np.cos(th))

    x0 = np.concatenate([eb.W_matrix(w[None], np.zeros((1, 3))).reshape(9), np.zeros(3)])
    S = atom.scale_factor(T, tau)
    edges = sorted({s * e for e in (0.0, tau, T + tau, T + 2 * tau) for s in (-1, 1)})
    worst = 0.0
    for i in range(0, 60, 7):
        for e in range(ARR.n_elements):
            ref = G[e] @ x0 - sum(quad(lambda u: atom.response(u, T, tau) * (G[e, 9:] @ gb(t[i] + u)), a, b,
                                       epsabs=0, epsrel=1e-13)[0] for a, b in zip(edges[:-1], edges[1:])) / S
            worst = max(worst, abs(Y[i, e] - ref) / 9.81)
    assert worst < 1e-9, worst


def test_chunking_and_the_constant_rotation(trajectory):
    """The same numbers whatever the chunk; a constant rotation without gravity reads the same as instantaneous."""
    tr = WindowTransfer.atom(0.014, 1e-5)
    a, _ = _model(trajectory, tr, 0.25)
    b, _ = _model(trajectory, tr, 0.25)
    whole = a.sample(trajectory, 0, 300)[3]
    parts = np.concatenate([b.sample(trajectory, n0, m)[3] for n0, m in ((0, 7), (7, 100), (107, 193))])
    assert np.array_equal(whole, parts)
    w = np.array([0.3, -0.2, 0.5])
    motion = ConstantRotation(w)
    mw, _ = _model(motion, tr, 0.25, constant=w)
    mi, _ = _model(motion, None, 0.25, constant=w)
    assert np.array_equal(mw.sample(motion, 0, 5)[3], mi.sample(motion, 0, 5)[3])
    assert mw.schedule.times(0, 2)[0] == tr.half  # the first window begins at t = 0


def test_bad_input():
    motion = ConstantRotation([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="dt"):
        _model(motion, WindowTransfer.atom(0.2), 0.3)  # 2 T = 0.4 s > dt
    m, _ = _model(motion, WindowTransfer.atom(0.1), 0.3)
    with pytest.raises(ValueError, match="transfer"):
        m.readings(np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="offsets"):
        WindowTransfer([0.0, -0.1], [0.5, 0.5], 0.2)
    with pytest.raises(ValueError, match="weights"):
        WindowTransfer([-0.1, 0.1], [0.5, 0.6], 0.2)
    with pytest.raises(ValueError, match="half"):
        WindowTransfer([0.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="T"):
        WindowTransfer.atom(-0.01)
