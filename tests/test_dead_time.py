"""Dead time: a band-limited angular vibration aliased into omega at three duty cycles, analytic against simulation."""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.dead_time import aliased_errors, aliasing_gain, aliasing_rms
from errbudget.model.atom import transfer
from errbudget.model.motion import VibratingRotation
from errbudget.model.sources import SensorErrors

ARR = eb.Array.paper()
W0 = np.ones(3) / np.sqrt(3)  # 1 rad/s
T = 0.014  # the window 2 T = 28 ms
BAND = (2.0, 20.0)  # Hz: across the cycle rates' harmonics
RMS = 1e-3  # rad/s


def _errors(motion, cycle, n):
    """The simulated error of each shot against the cycle's mean rate, and the shots' instants."""
    e = SensorErrors(atom_head=dict(T=T, cycle=cycle, hybrid=True))  # an error-free classical: no fringe limit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", eb.ValidityWarning)
        r = eb.simulate(ARR, motion, e, duration=n * cycle, dt=cycle, prior="true")
    f, a, ph = motion.frequencies, motion.amplitudes, motion.phases
    mean = W0 + (np.cos(2 * np.pi * f * r.t[:, None] + ph) @ (a * np.sinc(f * cycle)))[:, None] * motion.axis
    return r.omega_hat - mean, r.t


def _rms(x):
    return float(np.sqrt(np.mean(np.sum(np.square(x), axis=-1))))


@pytest.mark.parametrize("cycle", [0.03, 0.1, 0.5])  # duty cycles 93 %, 28 %, 5.6 %
def test_aliasing_against_the_simulator(cycle):
    """Shot by shot, the first-order aliased error is the simulated one (measured: 0.15 %, 0.02 %, 0.02 %); over
    realisations of the band (random tones), the mean square is the PSD's integral through the gain (< 5 %)."""
    ms, n, R = [], 1000, 8
    for seed in range(R):
        motion = VibratingRotation.band(W0, [0.2, -0.5, 1.0], RMS, *BAND, tones=64, seed=seed)
        mc, t = _errors(motion, cycle, n)
        an = aliased_errors(motion, T, 0.0, cycle, t)
        if seed == 0:
            assert _rms(mc - an) < 0.05 * _rms(an)
        ms.append(np.mean(np.sum(mc**2, axis=1)))
    closed = aliasing_rms(T, 0.0, cycle, psd=RMS**2 / (BAND[1] - BAND[0]), band=BAND) ** 2
    se = np.std(ms, ddof=1) / np.sqrt(R)  # the realisations' standard error
    assert abs(np.mean(ms) - closed) < 4.5 * se and abs(np.mean(ms) / closed - 1) < 0.05


def test_the_gain_has_its_limits():
    """No dead time and a slow vibration: no aliasing; a long dead time: a vibration at the cycle's harmonics
    enters in full (the window's transfer ~ 1, the box's 0)."""
    f = np.array([1e-3, 4.0, 8.0])
    g = aliasing_gain(f, T, 0.0, 0.25)
    assert g[0] < 1e-9
    np.testing.assert_allclose(g[1:], transfer(2 * np.pi * f[1:], T, 0.0, normalised=True) ** 2, rtol=1e-12)
    with pytest.raises(ValueError, match="cycle"):
        aliasing_gain(f, T, 0.0, 0.02)
