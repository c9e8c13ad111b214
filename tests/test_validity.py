"""Validity warnings: a number that is printed or returned when it is not valid says so (errbudget._validate).

Each warning has a reproduction that must warn (with its figures in the message) and the paper's default
configuration (layout l = 1 m, |omega| = 1 rad/s, the paper's sensors) that must not.
"""
import re
import warnings

import numpy as np
import pytest
from click.testing import CliRunner

import errbudget as eb
from errbudget import _validate
from errbudget.analysis import allan_budget as ab
from errbudget.analysis import linear_budget as lb
from errbudget.analysis import simulation as sim
from errbudget.cli import main
from errbudget.config import config_from_dict, load_config
from errbudget.experiments import paper
from errbudget.model import sources

W1 = eb.ConstantRotation.paper(1.0)  # |omega| = 1 rad/s along (1, 1, 1)/sqrt(3)
# The MEMS array: six triads on an octahedron of 25 mm radius, 100 ug/sqrt(Hz) read at 100 Hz
# (0.981 mg per sample): the linearised rms error of omega_hat is 0.36 rad/s at 1 rad/s.
MEMS = dict(array=eb.Array.octahedron(0.025), errors=eb.SensorErrors(noise_density="100 ug/sqrt(Hz)"), dt=0.01)


def record(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` and every warning it emitted (each one, not deduplicated)."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        out = fn(*args, **kwargs)
    return out, rec


def of(rec, category):
    return [str(w.message) for w in rec if issubclass(w.category, category)]


def no_validity_warning(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with every ValidityWarning an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", eb.ValidityWarning)
        return fn(*args, **kwargs)


# ----------------------------------------------------------------------------- the classes, one home
def test_warning_classes_have_one_home_and_are_exported():
    for name in ("ValidityWarning", "LinearisationWarning", "SignFlipWarning", "ImplausibleInputWarning",
                 "ShortRunWarning"):
        cls = getattr(eb, name)
        assert cls is getattr(_validate, name) and name in _validate.__all__ and name in eb.__all__
        assert issubclass(cls, eb.ValidityWarning) and issubclass(cls, UserWarning)
        assert cls.__doc__
    assert sim.SignFlipWarning is eb.SignFlipWarning  # re-exported where it used to live
    assert issubclass(ab.FirstOrderWarning, eb.LinearisationWarning)  # name and behaviour kept
    assert lb.DOUBTFUL is _validate.DOUBTFUL and ab.DOUBTFUL is _validate.DOUBTFUL and _validate.DOUBTFUL == 0.1


def test_warn_validity_points_at_the_users_line_and_refuses_other_categories():
    _, rec = record(eb.SensorErrors, position_error=5.0)
    assert [w.filename for w in rec] == [__file__]  # the caller of record(): the first frame outside errbudget
    with pytest.raises(TypeError, match="^category: "):
        _validate.warn_validity("x", UserWarning)


# ----------------------------------------------------------------------------- 1. linearisation (budget)
def test_budget_of_the_mems_array_warns_with_its_figures():
    b, rec = record(eb.budget, MEMS["array"], W1.omega, MEMS["errors"], dt=MEMS["dt"])
    # N / sqrt(dt) = 0.981 mg per sample: total rms 0.3603 rad/s (the compiled Jacobians; 4 digits kept)
    assert b.total_rms == pytest.approx(0.36032, rel=1e-4)
    assert b.relative_error == pytest.approx(b.total_rms / 1.0, rel=1e-12) and b.linear_valid is False
    msgs = of(rec, eb.LinearisationWarning)
    assert len(msgs) == 1 and len(rec) == 1
    assert msgs[0].startswith("linearisation invalid (first order is doubtful) at |omega| = 1 rad/s: the linearised "
                              "rms error of omega_hat 0.36 rad/s is 36 % of |omega| (first order needs it << 10 %)")
    assert msgs[0] in b.assumptions and "\n" not in msgs[0]


def test_budget_threshold_counts_the_systematic_part():
    """Given position directions make the row systematic (an offset, no covariance): the total rms that is held
    against 10 % of |omega| is the offset's norm. It is linear in delta_r: 0.766 rad/s per m here."""
    arr = eb.Array.paper(1.0)
    dirs = np.random.default_rng(1).standard_normal((arr.n_sensors, 3))
    err = eb.SensorErrors(position_error=0.3, position_directions=dirs)
    b, rec = record(eb.budget, arr, W1.omega, err)
    assert b.rows[0].kind == "systematic" and not np.any(b.random_covariance > 1e-12 * b.total_rms**2)
    assert b.total_rms == pytest.approx(np.linalg.norm(b.offset), rel=1e-12)
    assert b.relative_error == pytest.approx(0.3 * 0.766289, rel=1e-5) and not b.linear_valid
    assert len(of(rec, eb.LinearisationWarning)) == 1
    small = no_validity_warning(eb.budget, arr, W1.omega, err.replace(position_error=0.1))  # 7.7 %
    assert small.linear_valid and small.relative_error == pytest.approx(0.0766289, rel=1e-5)


def test_budget_of_the_paper_default_config_does_not_warn():
    cfg = load_config()
    w, _ = cfg.motion.sample(np.zeros(1))
    b = no_validity_warning(eb.budget, cfg.array, w[0], cfg.errors, duration=cfg.run["duration"], dt=cfg.run["dt"])
    assert np.hypot.reduce(w[0]) == pytest.approx(1.0) and b.linear_valid
    assert b.relative_error == pytest.approx(8.06e-5, rel=1e-2)  # 8.06e-5 rad/s at 1 rad/s


# ----------------------------------------------------------------------------- 2. sign flips, linearisation (simulate)
def test_simulate_of_the_mems_array_warns_once_per_run():
    """600 s at 100 Hz, the self-contained prior: a third of the samples lose the sign. Chunks of 1000 samples:
    60 chunks, and one warning of each kind."""
    r, rec = record(eb.simulate, MEMS["array"], W1, MEMS["errors"], duration=600.0, dt=MEMS["dt"], prior="self",
                    seed=0, chunk=1000)
    s = r.summary()
    flips = of(rec, eb.SignFlipWarning)
    lin = of(rec, eb.LinearisationWarning)
    assert len(flips) == 1 and len(lin) == 1 and len(rec) == 2
    n_flip = int(np.count_nonzero(np.einsum("ij,ij->i", r.omega_hat, r.omega) < 0))
    assert s["sign_flips"] == n_flip and n_flip / 60000 > 0.1  # 21877 (36.5 %) with this seed
    assert re.fullmatch(rf"sign flips: {n_flip} of 60000 samples \({100 * n_flip / 60000:.3g} %\) have omega_hat \. "
                        r"omega < 0, more than 1 %: the self-contained prior lost track .*", flips[0])
    # the linearisation figure is taken the sign flips aside: each sample against the nearer of +omega, -omega
    near = np.minimum(np.linalg.norm(r.omega_hat - r.omega, axis=1), np.linalg.norm(r.omega_hat + r.omega, axis=1))
    rel = np.sqrt(np.mean(near**2)) / 1.0
    assert s["relative_error"] == pytest.approx(rel, rel=1e-12) and s["relative_error_limit"] == 0.1
    # the budget's 0.36 plus the estimator's second order (0.408 with this seed): not the first-order figure
    assert 0.36 < rel < 0.5
    assert lin[0].startswith(f"linearisation invalid over this run: the rms error of omega_hat per sample, the sign "
                             f"flips aside, {rel:.3g} rad/s is {100 * rel:.3g} % of the mean |omega| = 1 rad/s")
    assert s["warnings"] == [flips[0], lin[0]]


def test_simulate_warns_linearisation_without_sign_flips():
    """60 s of the same array keep the sign (no flip), but the error is 40 % of |omega|."""
    r, rec = record(eb.simulate, MEMS["array"], W1, MEMS["errors"], duration=60.0, dt=MEMS["dt"], seed=0)
    assert r.summary()["sign_flips"] == 0 and not of(rec, eb.SignFlipWarning)
    assert len(of(rec, eb.LinearisationWarning)) == 1 and r.summary()["relative_error"] > 0.1


def test_simulate_of_the_paper_default_config_does_not_warn():
    cfg = load_config()  # the paper's run: l = 1 m, |omega| = 1 rad/s, 2000 s at dt = 0.25 s, prior 'self'
    r = no_validity_warning(cfg.simulate)
    s = r.summary()
    assert s["sign_flips"] == 0 and s["warnings"] == [] and s["relative_error"] < 1e-3


def test_relative_error_at_rest_is_infinite_or_zero():
    assert sim._relative_error(1.0, 0.0, 10) == float("inf") and sim._relative_error(0.0, 0.0, 10) == 0.0
    assert sim._linearisation_text(0.0, 0.0, 10) == ""


# ----------------------------------------------------------------------------- 3. implausible inputs
def test_a_resolution_of_76_m_s2_warns():
    """The issue: a resolution of 76 m/s^2 (meant: 76 ug) is 7.75 g."""
    e, rec = record(eb.SensorErrors, noise=eb.noise_from_resolution(76.0))
    msgs = of(rec, eb.ImplausibleInputWarning)
    assert len(rec) == 1 and len(msgs) == 1
    assert msgs[0].startswith("noise 43.9 m/s^2 per element and sample (a single-shot resolution of 76 m/s^2, "
                              "7.75 g) is 4.47 g: implausible for an accelerometer's white noise")
    assert "did you mean 43.9 ug" in msgs[0] and "a resolution of 76 ug" in msgs[0]
    assert e.noise == pytest.approx(76.0 / np.sqrt(3))  # kept, not refused
    assert e.implausible() == msgs
    # the same from a configuration file's [sensors] resolution
    _, rec = record(config_from_dict, {"sensors": {"resolution": 76}})
    assert of(rec, eb.ImplausibleInputWarning) == msgs


@pytest.mark.parametrize("key, bad, good, figure", [
    ("noise_density", 150.0, "150 ug/sqrt(Hz)", "noise_density 150 m/s^2/sqrt(Hz) is 15.3 g/sqrt(Hz)"),
    ("bias", eb.BiasDrift(0.01), eb.BiasDrift.paper(), "bias.rate 0.01 m/s^2/s is 88.1 g/day"),
    ("bias", eb.BiasDrift(0.0, walk=0.1), eb.BiasDrift(0.0, walk=1e-6), "bias.walk 0.1 m/s^2/sqrt(s) is 3 g/sqrt(day)"),
    ("position_error", 5.0, 5e-3, "position_error 5 m: implausible"),
    ("misalignment", 1.0, 1e-3, "misalignment 1 rad is 57.3 deg"),
    ("scale_factor", 100.0, 1e-4, "scale_factor 100 is 1e+04 %"),
    ("bias_instability", 15.0, "15 ug", "bias_instability 15 m/s^2 is 1.53 g"),
    ("random_walk", 0.1, "0.03 ug/sqrt(s)", "random_walk 0.1 m/s^2/sqrt(s) is 3 g/sqrt(day)"),
    ("gauss_markov", eb.GaussMarkov(20.0, tc=100.0), eb.GaussMarkov("10 ug", tc=100.0),
     "gauss_markov 20 m/s^2 is 2.04 g"),
    ("quantisation", 2.0, "1 um/s", "quantisation 2 m/s: implausible"),
])
def test_implausible_inputs_warn_and_plausible_ones_do_not(key, bad, good, figure):
    _, rec = record(eb.SensorErrors, **{key: bad})
    msgs = of(rec, eb.ImplausibleInputWarning)
    assert len(msgs) == 1 and msgs[0].startswith(figure) and "did you mean" in msgs[0], msgs
    no_validity_warning(eb.SensorErrors, **{key: good})


def test_each_record_declares_its_plausible_range():
    params = {p.name: p for s in sources.SOURCES for p in s.params}
    assert set(sources.PLAUSIBLE) <= set(params)
    for name, bounds in sources.PLAUSIBLE.items():
        assert params[name].plausible is bounds and bounds
        for b in bounds:
            assert b.limit > 0 and b.reason and b.what
    # the bounds: 1 g of noise per sample, 1 g/day of drift, 1 m, 0.1 rad, 0.1, 1 g of bias instability
    g = sources.STANDARD_GRAVITY
    lim = {b.figure: b.limit for bs in sources.PLAUSIBLE.values() for b in bs}
    assert (lim["noise"], lim["bias.rate"], lim["position_error"], lim["misalignment"], lim["scale_factor"],
            lim["bias_instability"]) == (g, g / sources.DAY, 1.0, 0.1, 0.1, g)


def test_replace_warns_about_the_changed_keywords_only():
    e, rec = record(eb.SensorErrors, position_error=5.0)
    assert len(rec) == 1
    e2, rec = record(e.replace, misalignment=1e-3)
    assert rec == [] and e2.position_error == 5.0
    _, rec = record(e.replace, scale_factor=100.0)
    assert len(of(rec, eb.ImplausibleInputWarning)) == 1


def test_the_paper_sensors_are_plausible():
    for e in (no_validity_warning(eb.SensorErrors.paper), no_validity_warning(load_config).errors):
        assert e.implausible() == []


# ----------------------------------------------------------------------------- 4. short runs (Fig. 3a)
def test_fig3a_of_a_short_run_warns():
    """T = 2000 s: the Allan curve has no minimum within the run; the drift 0 rests on its last point."""
    r, rec = record(paper.fig3a, duration=2000.0, dt=0.25)
    msgs = of(rec, eb.ShortRunWarning)
    assert len(msgs) == 1
    assert msgs[0].startswith("short run: the Allan-ramp drift of Fig. 3a at T = 2000 s rests on too few averaging "
                              "times beyond the curve's minimum (w = 0.05, 0.5, 5 rad/s: 1 point, tau 512 to 512 s "
                              "(1x), drifts 0, 0, 0 rad/s/day); a fit of the ramp needs at least 4 spanning 10x")
    support = r.drift_support()
    assert [s["points"] for s in support] == [1, 1, 1] and not any(s["valid"] for s in support)


def test_fig3a_of_the_paper_duration_does_not_warn():
    """The paper's T = 2e6 s at dt = 0.25 s (one rate, 1 rad/s: the minimum's tau does not depend on w):
    the ramp holds 6 octaves, 16384 to 524288 s."""
    r = no_validity_warning(paper.fig3a, ws=(1.0,))
    (s,) = r.drift_support()
    assert s["valid"] and s["points"] >= paper.DRIFT_MIN_POINTS and s["span"] >= paper.DRIFT_MIN_SPAN
    assert (s["points"], s["tau_first_s"], s["tau_last_s"]) == (6, 16384.0, 524288.0)


# ----------------------------------------------------------------------------- the command line shows them
def test_the_cli_prints_each_warning_as_one_line(tmp_path):
    cfg = tmp_path / "mems.toml"
    # the MEMS array's 100 ug/sqrt(Hz) at 100 Hz as its noise per sample, 0.981 mg; and a position error of 5 m
    cfg.write_text('[array]\nlayout = "octahedron"\nradius = 0.025\n\n[sensors]\nnoise = 9.80665e-3\n'
                   "drift_per_day = 0.0\nposition_error = 5.0\n\n[run]\ndt = 0.01\n")
    res = CliRunner().invoke(main, ["budget", str(cfg)], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("Warning: ")]
    assert len(lines) == 2, res.stderr
    assert lines[0].startswith("Warning: position_error 5 m: implausible")
    assert lines[1].startswith("Warning: linearisation invalid (first order is doubtful) at |omega| = 1 rad/s")
