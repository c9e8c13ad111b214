"""The usable window of an atom-head array, and the law at its top, against the simulator."""
import warnings

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.usable_window import usable_window
from errbudget.model import atom
from errbudget.model.motion import ConstantRotation
from errbudget.model.sources import SensorErrors

U = np.ones(3) / np.sqrt(3)


def _head(**kw):
    return SensorErrors(atom_head=dict(T=0.014, atoms=1e6, cycle=0.25, **kw))


def test_window_edges_have_their_closed_forms():
    arr = eb.Array.paper(1.0)
    w = usable_window(arr, _head(temperature=2e-6), U)
    head = atom.AtomHead(T=0.014, atoms=1e6, temperature=2e-6)
    # the range: the largest reading, |omega|^2 l |d . [u]x^2 e| = (2/3) |omega|^2 l on the paper layout along (1,1,1)
    assert w.omega_max_range == pytest.approx(np.sqrt(head.a_max / (2.0 / 3.0)), rel=1e-12)
    # the contrast: C0/e where 2 (k sigma_v S)^2 |Omega_perp|^2 = 1, |Omega_perp| = |omega| sqrt(2/3) on every axis
    assert w.omega_max_contrast == pytest.approx(head.contrast_rate() / np.sqrt(2.0 / 3.0), rel=1e-12)
    assert w.contrast_at_edge == pytest.approx(np.exp(-1.0), rel=1e-9)
    assert w.omega_top == w.omega_max_contrast < w.omega_max_range
    assert w.omega_min < w.best_rate <= w.omega_top and w.open
    rel = np.interp(w.omega_min, w.rates, w.sigma / w.rates)
    assert rel == pytest.approx(0.1, rel=1e-2)  # where the linearisation breaks (10 %), on the curve's grid
    hyb = usable_window(arr, _head(temperature=2e-6, hybrid=True), U)
    assert hyb.omega_max_range == np.inf and hyb.omega_top == w.omega_max_contrast


def test_the_law_at_the_top_of_a_fringe_limited_window_is_independent_of_l():
    cs = [usable_window(eb.Array.paper(l), _head(), U).law for l in (0.1, 0.3, 1.0, 3.0)]
    np.testing.assert_allclose(cs, cs[0], rtol=1e-3)
    assert cs[0] == pytest.approx(np.sqrt(1.5), rel=1e-3)  # the paper layout along (1, 1, 1)


@pytest.mark.parametrize("l", [0.1, 1.0])
def test_the_law_against_the_simulator(l):
    """At 0.97 of the window's top, the simulated relative error is c sigma_a / a_max (top / |omega|)^2."""
    arr = eb.Array.paper(l)
    e = _head()
    w = usable_window(arr, e, U)
    rate = 0.97 * w.omega_top
    n = 4000
    with warnings.catch_warnings():
        warnings.simplefilter("error", eb.FringeWrapWarning)  # no reading leaves its fringe
        warnings.simplefilter("ignore", eb.LinearisationWarning)
        r = eb.simulate(arr, ConstantRotation(rate * U), e, duration=n * 0.25, dt=0.25, prior="true", seed=3)
    ms = np.mean(np.sum((r.omega_hat - r.omega) ** 2, axis=1))
    law = w.law * w.sigma_a / w.a_max * (w.omega_top / rate) ** 2  # sigma / |omega| from the law
    assert abs(ms / (law * rate) ** 2 - 1) < 4.5 * np.sqrt(2.0 / n)


def test_bad_input():
    arr = eb.Array.paper(1.0)
    with pytest.raises(ValueError, match="errors"):
        usable_window(arr, SensorErrors(noise=1e-5))
    with pytest.raises(ValueError, match="direction"):
        usable_window(arr, _head(), [0, 0, 0])
    with pytest.raises(ValueError, match="rates"):
        usable_window(arr, _head(), U, rates=[0.1, 0.05, 0.2])
