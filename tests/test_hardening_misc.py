"""Issue 24, the fuzz run's root causes in the datasheet's JSON, the report's numbers, the frame's
covariance, the trajectory's Allan route, the sweep loader and the CLI fuzz's leftover check.

Each test failed on main f044efd before its fix (a bare TypeError/AttributeError/RecursionError, or
a ValueError naming something that is not a parameter: ``noise``, ``omega``, ``quantisation``,
``frame_angle``; the harness counted a report's own ``--out`` tree as left behind).
"""
import os
import warnings
import sys

import numpy as np
import pytest

import errbudget as eb
from errbudget.analysis.frames import frame_covariance, frame_jacobian
from errbudget.experiments import assessment
from errbudget.model.noise import DT_RANGE
from errbudget.report.datasheet import datasheet_dict

sys.path.insert(0, os.path.dirname(__file__))
import fuzz_strategies as F  # noqa: E402

OCTA = eb.Array.octahedron(1.0)
RW = eb.SensorErrors(random_walk="2.24171e-08 m/s^3/sqrt(Hz)")


# ------------------------------------------------------------------------- datasheet_dict(defaults=...)
@pytest.fixture(scope="module")
def sheet():
    b = eb.allan_budget(OCTA, RW, rates=[1.0], n_directions=1)
    return b, [b.datasheet(0)]


@pytest.mark.parametrize("defaults", [None, 3, "[run] dt = 0.25 s", [None], [1, 2]])
def test_datasheet_dict_defaults_not_a_sequence_of_str_named(sheet, defaults):
    b, ds = sheet
    with pytest.raises(TypeError, match=r"^defaults: expected a sequence of str"):
        datasheet_dict(b, ds, RW, defaults=defaults)


def test_datasheet_dict_defaults_accepted(sheet):
    b, ds = sheet
    assert datasheet_dict(b, ds, RW)["defaults"] == []
    assert datasheet_dict(b, ds, RW, defaults=("[run] dt = 0.25 s",))["defaults"] == ["[run] dt = 0.25 s"]


# ------------------------------------------------------------------------- averaged / per_sample
@pytest.mark.parametrize("call", [lambda: assessment.per_sample({}, OCTA, 0.25),
                                  lambda: assessment.averaged({}, OCTA, 0.25, 1.0)])
def test_averaged_per_sample_errors_type_named(call):
    with pytest.raises(TypeError, match=r"^errors: expected a SensorErrors, got dict"):
        call()


@pytest.mark.parametrize("call", [lambda: assessment.per_sample(RW, None, 0.25),
                                  lambda: assessment.averaged(RW, None, 0.25, 1.0)])
def test_averaged_per_sample_array_type_named(call):
    with pytest.raises(TypeError, match=r"^array: "):
        call()


@pytest.mark.parametrize("dt", [5e-324, DT_RANGE[0] / 2, DT_RANGE[1] * 2])
@pytest.mark.parametrize("fn", ["per_sample", "averaged"])
def test_averaged_per_sample_dt_range_named_dt(fn, dt):
    err = eb.SensorErrors(noise_density=6.14394e-08)
    args = (err, eb.Array.random_triads(np.random.default_rng(31), 4, 12, 0.544605), dt)
    if fn == "averaged":
        args += (max(dt, 1.0),)
    with pytest.raises(ValueError, match=r"^dt: expected a sample interval in \[1e-12, 1e\+12\] s"):
        getattr(assessment, fn)(*args)


def test_per_sample_sigma_beyond_bound_named_errors():
    """A density at the sources' bound, at the shortest dt: the per-sample sigma (1e56) is refused naming errors."""
    with pytest.warns(Warning, match="implausible"):  # told when the errors are made: 1e50 is at the bound
        err = eb.SensorErrors(noise_density=1e50)
    with pytest.raises(ValueError, match=r"^errors: its white noise per sample at dt = 1e-12 s is out of range"):
        assessment.per_sample(err, OCTA, DT_RANGE[0])


def test_per_sample_at_range_edges_finite():
    for dt in DT_RANGE:
        e = assessment.per_sample(eb.SensorErrors(noise_density=1e-6), OCTA, dt)
        assert np.all(np.isfinite(e.noise)) and np.allclose(e.noise, 1e-6 / np.sqrt(dt))


# ------------------------------------------------------------------------------------------ assess
@pytest.mark.parametrize("rates, what", [([0.0], "at rest"), ([-1.0], "got -1"), ([1e300], "got 1e\\+300"),
                                         ([], "none")])
def test_assess_rates_named(rates, what):
    with pytest.raises(ValueError, match=rf"^rates: .*{what}"):
        assessment.assess(eb.Array.cube(0.05), eb.ConstantRotation([0.0, 1.0, 0.0]), eb.SensorErrors(noise=1e-5),
                          duration=10.0, dt=0.25, members=100, rates=rates, optimise=False)


def test_assess_rates_shape_named():
    with pytest.raises(ValueError, match=r"^rates: expected 1 dimensions"):
        assessment.assess(eb.Array.cube(0.05), eb.ConstantRotation([0.0, 1.0, 0.0]), eb.SensorErrors(noise=1e-5),
                          duration=10.0, dt=0.25, members=100, rates=[[1.0]], optimise=False)


def test_assess_with_quantisation_reports_it_left_out_of_the_window():
    """Quantisation is budgeted at dt; the one-instant Monte Carlo of the window and tolerances leaves it out and
    says so (it raised 'quantisation: one sample of it needs a sample interval' from the ensemble)."""
    err = eb.SensorErrors(noise=1e-8, quantisation=1e-9)
    A = assessment.assess(eb.Array.paper(1.0), eb.ConstantRotation([0.57735, 0.57735, 0.57735]), err,
                          duration=10.0, dt=1.0, members=100, optimise=False, seed=0)
    kinds = [k for k, _ in A.warnings]
    assert "quantisation" in kinds
    assert any(r.source == "quantisation" and r.rms_norm > 0 for r in A.budget.rows)
    assert np.all(np.isfinite(A.window.mc)) and np.all(np.isfinite(A.window.linear))
    without = assessment.assess(eb.Array.paper(1.0), eb.ConstantRotation([0.57735, 0.57735, 0.57735]),
                                eb.SensorErrors(noise=1e-8), duration=10.0, dt=1.0, members=100, optimise=False,
                                seed=0)
    assert "quantisation" not in [k for k, _ in without.warnings]
    np.testing.assert_array_equal(A.window.mc, without.window.mc)  # the window's Monte Carlo: same draws


# ------------------------------------------------------------------------------------------ frames
@pytest.mark.parametrize("call", [
    lambda: frame_covariance(eb.Array.triads(np.random.default_rng(52).uniform(-0.01, 0.01, (5, 3))),
                             [0.0, 0.789605, 0.789605], 1.63323e-09, angle=[1.0]),
    lambda: frame_jacobian([0.0, 1.0, 0.0], angle="x")])
def test_frame_angle_named_angle(call):
    with pytest.raises(TypeError, match=r"^angle: expected a number"):
        call()


# -------------------------------------------------------------------------------- trajectory_allan
def test_trajectory_allan_at_rest_named_motion():
    with pytest.raises(ValueError, match=r"^motion: \|omega\| = 0 at t = 0 s"):
        eb.trajectory_allan(eb.Array.cube(1.0), eb.SampledTrajectory(np.arange(500.0), np.zeros((500, 3))),
                            eb.SensorErrors(noise=1e-08), 6.77783, 0.0241204, estimator="naive", seed=7,
                            taus="decade", chunk=64)


def test_trajectory_allan_at_rest_later_named_motion():
    w = np.ones((500, 3))
    w[300:] = 0.0
    with pytest.raises(ValueError, match=r"^motion: \|omega\| = 0 at t = 300 s"):
        eb.trajectory_allan(eb.Array.cube(1.0), eb.SampledTrajectory(np.arange(500.0), w),
                            eb.SensorErrors(noise=1e-08), 400.0, 1.0, estimator="naive", chunk=64)


# ---------------------------------------------------------------------------------------- load_sweep
_DEEP = b"x = " + b"[" * 1000 + b"]" * 1000 + b"\n"


def test_load_sweep_deep_base_named(tmp_path):
    (tmp_path / "b.toml").write_bytes(_DEEP)
    (tmp_path / "sweep.toml").write_text('[sweep]\ntask = "budget"\nbase = "b.toml"\n[[axis]]\nkey = "run.dt"\n'
                                         'values = [0.1, 0.2]\n')
    with pytest.raises(ValueError, match=r"^sweep \[sweep\] base: .*b\.toml: invalid TOML: nested too deeply"):
        eb.load_sweep(tmp_path / "sweep.toml")


def test_load_sweep_deep_file_named(tmp_path):
    (tmp_path / "s.toml").write_bytes(_DEEP)
    with pytest.raises(ValueError, match=r"^sweep '.*s\.toml': invalid TOML: nested too deeply"):
        eb.load_sweep(tmp_path / "s.toml")


# ------------------------------------------------------------------- the CLI fuzz's leftover check
_REPORT_FILES = [".errbudget-report", "array.png", "index.html", "report.json", "report.md"]


def test_cli_fuzz_report_out_tree_is_not_left_behind():
    out = "x</script><script>alert(3)</script>"
    new = ["x<", "x</script><script>alert(3)<", out] + [f"{out}/{f}" for f in _REPORT_FILES]
    assert F._temporaries(sorted(new), out) == []
    assert F._temporaries(["rep"] + [f"rep/{f}" for f in _REPORT_FILES], "rep") == []


def test_cli_fuzz_real_leftovers_still_counted():
    out = "a/b"
    new = ["a", "a/b", "a/b/index.html", "a/.b.12345678.part", "a/b/.index.html.abcdefgh.part", "a/.b.x1y2.old",
           ".cfg.toml.swp", "tmpfile"]
    assert F._temporaries(new, out) == ["a/.b.12345678.part", "a/b/.index.html.abcdefgh.part", "a/.b.x1y2.old",
                                        ".cfg.toml.swp", "tmpfile"]
    assert F._temporaries(["rep/.errbudget-report"], None) == ["rep/.errbudget-report"]


def test_frame_covariance_omega_beyond_range_named_omega():
    """|omega| = 1.7e300: omega . omega overflowed (numpy's RuntimeWarning) before the covariance."""
    with pytest.raises(ValueError, match=r"^omega: \|omega\| = 1\.73e\+300 rad/s is outside the accepted range"):
        frame_covariance(eb.Array.paper(1.0), [1e300, 1e300, 1e300], 1e-09)


def test_frame_covariance_overflow_named_sigma():
    with pytest.raises(ValueError, match=r"^sigma: the covariance of omega_hat .* beyond the float range"):
        frame_covariance(eb.Array.paper(1.0), [0.0, 1.0, 0.0], 1e300)


def test_assess_quantisation_alone_named_errors():
    """Quantisation the only source: the window and tolerances would have nothing (a ZeroDivisionError in the
    tolerances' ratio to their base, found by the fuzz run once quantisation was left out of them)."""
    with pytest.raises(ValueError, match=r"^errors: velocity quantisation is the only error source"):
        assessment.assess(eb.Array.paper(1.03851), eb.paper_trajectory(1.00023, duration=400.0),
                          eb.SensorErrors(quantisation=1e-09), duration=24.6658, dt=0.316228, members=100,
                          full_scale=50.0, averaging=1e300, optimise=False, seed=4)


@pytest.mark.parametrize("fn", ["per_sample", "averaged"])
def test_averaged_per_sample_noise_for_other_elements_named_errors(fn):
    args = (eb.SensorErrors(noise_density=np.full(12, 1e-5)), eb.Array.octahedron(0.00210428), 1.0)
    with pytest.raises(ValueError, match=r"^errors: does not fit array .*18 elements.*noise_density"):
        getattr(assessment, fn)(*args + ((1.0,) if fn == "averaged" else ()))


def test_assess_singular_budget_at_the_configured_omega_named_motion():
    with pytest.raises(ValueError, match=r"^motion: at t = 0, the linearised budget is singular at omega"):
        assessment.assess(eb.Array.nine_single_axis(1.0), eb.ConstantRotation([0.897802, 0.0, 0.440399]),
                          eb.SensorErrors(noise=2.80035e-07), duration=1.0, dt=1.0, members=100, optimise=False)


def test_assess_tolerance_below_the_search_floor_is_bracketed():
    """At averaging = 1e300 s the white noise is gone and a misalignment of 1e-15 rad (the search's smallest size)
    already doubles the error: the bracket is extended downwards (scipy's "f(a) and f(b) must have different
    signs" before), and each size found gives its growth."""
    from errbudget.experiments.assessment import assess

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = assess(eb.Array.octahedron(0.0027201), eb.RandomRotation(1.0, timescale=222.695, n_modes=1, seed=90),
                   eb.SensorErrors(noise=1e-08, misalignment=1e-09, gravity=[0.0, 9.80665, 0.0]), duration=219.0,
                   dt=1.0, members=100, full_scale=50.0, averaging=1e300, optimise=False, seed=[1, 2])
    t = next(t for t in r.tolerances if t.source == "misalignment")
    assert 0 < t.sizes[1.1] < t.sizes[2.0] < 1e-15
