"""Fig. 4 at reduced scale: Monte Carlo against linearised, thresholds, linearisation curve."""
import numpy as np
import pytest

from errbudget import resolution as R
from errbudget.report.provenance import rounded
from errbudget.report.resolution import write_fig4_panel


@pytest.mark.parametrize("panel, values", [("b", [1e-6, 3e-5, 3e-4]), ("c_gravity", [1e-7, 3e-6, 3e-5])])
def test_fig4_linear_matches_monte_carlo(panel, values, tmp_path):
    """Reduced: 4 runs of 250 s at |omega| = 1 rad/s. Both routes share the runs' static
    errors; the tolerance is 4 Monte-Carlo standard errors over the runs (which include
    the spread of the static errors, so it is conservative) plus 1 %."""
    r = R.fig4(panel, values, magnitudes=(1.0,), runs=4, duration=250.0)
    assert np.all(np.abs(r.linear - r.mc) <= 4 * r.mc_err + 0.01 * r.mc), (r.linear, r.mc, r.mc_err)
    assert r.linear[0, -1] > 1.5 * r.linear[0, 0]  # the error leaves its noise-only level
    paths = write_fig4_panel(r, tmp_path)
    assert len(paths) == 2
    table = np.loadtxt(paths[0], delimiter=",")
    np.testing.assert_allclose(table[:, 0], values)
    np.testing.assert_array_equal(table[:, 3], rounded(r.linear[0]))  # written to DIGITS significant digits


def test_fig4_panel_a_scales_as_one_over_l():
    """Paper Eq. omega_resolution: error ~ 1/l (noise only): l from 0.25 to 1 m divides it by 4."""
    r = R.fig4("a", [0.25, 1.0], magnitudes=(1.0,), runs=3, duration=250.0)
    assert r.linear[0, 0] / r.linear[0, 1] == pytest.approx(4.0, rel=1e-3)
    assert r.mc[0, 0] / r.mc[0, 1] == pytest.approx(4.0, rel=0.05)


def test_thresholds_linear_in_paper_range():
    """Paper: at l = 1 m the delta_r threshold lies between 1e-5 and 1e-4 m (linearised route,
    reduced runs; the full-scale figures are in reports/paper/fig4.md)."""
    t = R.thresholds("b", runs=3, duration=250.0, values=np.geomspace(1e-6, 1e-3, 7))
    x10, x2 = t["linear"]
    from errbudget.model.paper import PAPER_FIG4

    lo, hi = PAPER_FIG4["threshold_range"]
    assert lo < x10 < hi and x10 < x2
    assert len(t["mc"]) == len(R.THRESHOLD_LEVELS)


def test_linearisation_curve_holds_at_high_signal():
    mags, ratio = R.linearisation_curve(magnitudes=[0.01, 1.0], n=3000)
    assert np.all(np.abs(ratio[1] - 1) < 0.08)  # 3000 members: s.e. of a std ~1.3 %
    assert np.abs(ratio[0] - 1).max() > np.abs(ratio[1] - 1).max()


def test_closed_forms_are_the_symbolic_ones():
    """The coefficients the report quotes: sqrt(14)/4, sqrt(2)/4, 3 sqrt(2)/4 (noise rms per
    res/(l |omega|)), sqrt(3)/2 (gravity), and the gravity factor at |omega| = 1, l = 1, g = 9.81."""
    cf = R.closed_forms(1.0, 1.0, 9.81)
    assert cf["position"]["value"] == pytest.approx(np.sqrt(14) / 4)
    assert cf["misalignment"]["value"] == pytest.approx(np.sqrt(2) / 4)
    assert cf["noise"]["value"] == pytest.approx(3 * np.sqrt(2) / 4)
    assert cf["misalignment_gravity"]["value"] == pytest.approx(np.sqrt(3) / 2)
    g = 9.81
    assert cf["gravity_factor"] == pytest.approx(np.sqrt(12 * g**2 + 4 * g + 2) / np.sqrt(2))


def test_bad_panel():
    with pytest.raises(ValueError, match="panel"):
        R.fig4("d")
    with pytest.raises(ValueError, match="panel"):
        R.thresholds("a")
