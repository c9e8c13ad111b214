"""The error-budget report (``errbudget report``, ``eb.report``): its files, its numbers, its page in a browser.

One report of the paper's configuration and one of the README's worked example
(examples/datasheet_cube.toml) are made once per module; the tests read them.
"""
import json
import math
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import errbudget as eb
from errbudget.cli import main
from errbudget.config import load_config
from errbudget.experiments.assessment import AGREE, GROWTH, assess, averaged, range_limit
from errbudget.report.html import pct, sig
from errbudget.workflows import assess_config

sys.path.insert(0, str(Path(__file__).parent))
from _browser import browser  # noqa: E402,F401  (the fixture)

ROOT = Path(__file__).resolve().parent.parent
CUBE = ROOT / "examples" / "datasheet_cube.toml"
SECTIONS = ("Warnings", "Inputs", "Budget at the configured rate", "The emulated gyroscope",
            "Error against |omega|, and the usable window", "Tolerances", "Geometry")


HYBRID_TOML = """
[run]
estimator = "hybrid"
prior = "gyro"
duration = 400.0
[gyroscope]
arw = "0.125 deg/sqrt(h)"
bias_instability = "1 deg/h"
[report]
estimators = "all"
runs = 2
duration = "100 s"
"""


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """(directory, RunConfig) of the paper's report, of the worked example's and of a hybrid run that compares the
    estimators, made through the CLI."""
    base = tmp_path_factory.mktemp("reports")
    hybrid = base / "hybrid.toml"
    hybrid.write_text(HYBRID_TOML)
    out = {}
    for name, cfg in (("paper", None), ("cube", CUBE), ("hybrid", hybrid)):
        args = ["report"] + ([str(cfg)] if cfg else []) + ["--out", str(base / name)]
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 0, r.output
        out[name] = (base / name, load_config(cfg))
    return out


def _view(d):
    return json.loads((d / "report.json").read_text())


# ------------------------------------------------------------------------------------------------ the files
@pytest.mark.parametrize("name", ["paper", "cube"])
def test_the_report_writes_its_files_self_contained(reports, name):
    d, _ = reports[name]
    names = sorted(p.name for p in d.iterdir())
    assert names == [".errbudget-report", "array.png", "gyroscope.png", "index.html", "report.json", "report.md",
                     "tolerances.png", "window.png"]
    html = (d / "index.html").read_text()
    first, rest = html.split("\n", 1)
    assert first.startswith("<!-- made by errbudget") and rest.startswith("<!doctype html>")
    # self-contained: every src/href is a data: URI or an in-page anchor; no script, no stylesheet link
    for attr in re.findall(r'(?:src|href)="([^"]*)"', html):
        assert attr.startswith(("data:", "#")), attr
    assert "<script" not in html and "<link" not in html and "@import" not in html and "url(" not in html
    assert html.count('<img src="data:image/png;base64,') == 4
    v = _view(d)
    assert v["provenance"]["version"] == eb.__version__ and v["provenance"]["command"].startswith("errbudget report")
    assert re.fullmatch(r"\d{4}-\d\d-\d\d", v["provenance"]["date"])
    for s in SECTIONS:
        assert f"<h2>{s.replace('|', '|')}</h2>" in html
    md = (d / "report.md").read_text()
    assert md.split("\n", 1)[0] == first and "## Tolerances" in md


def _numbers_of_json(v):
    """Every number of the view as the page may show it (sig with 1-4 digits, pct), and every digit run of its
    strings (messages, labels, captions, provenance)."""
    shown = set()

    def walk(x):
        if isinstance(x, bool) or x is None:
            return
        if isinstance(x, (int, float)):
            for d in (1, 2, 3, 4):
                shown.add(sig(x, d))
            shown.add(str(x))
            shown.add(pct(x).split(" ")[0])
            return
        if isinstance(x, str):
            shown.update(_tokens(x))
            return
        for y in (x.values() if isinstance(x, dict) else x):
            walk(y)

    walk(v)
    return shown


_NUM = re.compile(r"(?<![\w^.])[−-]?\d+(?:\.\d+)?(?:e[-+]\d+)?(?![\w.]\d)")


def _tokens(text):
    return {t.replace("−", "-") for t in _NUM.findall(text)}


def _page_text(html):
    body = html[html.index("<body>"):]
    body = re.sub(r'src="data:[^"]*"', "", body)
    body = re.sub(r"<[^>]+>", " ", body)
    return body.replace("&amp;", "&").replace("&#39;", "'").replace("&quot;", '"').replace("&#34;", '"')


@pytest.mark.parametrize("name", ["paper", "cube", "hybrid"])
def test_every_number_on_the_page_is_one_of_report_json(reports, name):
    d, _ = reports[name]
    v = _view(d)
    allowed = _numbers_of_json(v)
    for fname in ("index.html", "report.md"):
        page = (d / fname).read_text()
        text = _page_text(page) if fname.endswith(".html") else page
        missing = sorted(t for t in _tokens(text) if t not in allowed and t.lstrip("-") not in allowed)
        assert not missing, f"{fname}: numbers not in report.json: {missing[:20]}"
    # the check can fail: a number that is not in the view is found
    assert "123.456" not in allowed and "123.456" in _tokens(_page_text("<body>x 123.456 m</body>"))


def test_the_json_numbers_are_those_of_the_api(reports):
    d, cfg = reports["paper"]
    v = _view(d)
    r = cfg.run
    w, a = cfg.motion.sample([0.0])
    b = eb.budget(cfg.array, w[0], cfg.errors, alpha=a[0], estimator=r["estimator"], duration=r["duration"],
                  dt=r["dt"])
    assert v["budget"]["total_rms_rad_s"] == b.total_rms
    assert [row["rms_rad_s"] for row in v["budget"]["rows"]] == [row.rms_norm for row in b.rows]
    assert [row["share"] for row in v["budget"]["rows"]] == [row.share for row in b.rows]
    ds = eb.allan_budget(cfg.array, cfg.errors, w[0], estimator=r["estimator"], dt=r["dt"]).datasheet(0, "given",
                                                                                                     "axis")
    rows = {x["key"]: x["si"] for x in v["gyroscope"]["axis"]["rows"]}
    assert rows["angle_random_walk"] == ds.angle_random_walk and rows["sigma_min"] == ds.sigma_min
    assert rows["tau_min"] == ds.tau_min and rows["rate_ramp"] == ds.rate_ramp
    # the window's linearised column: the budget at each rate along the configured direction, of the readings
    # averaged over the report's averaging time (1 s: the white noise over sqrt(1 s / dt), the rest as it is)
    tau = 1.0
    avg = averaged(cfg.errors, cfg.array, r["dt"], tau)
    u = w[0] / np.linalg.norm(w[0])
    win = v["window"]
    for rate, lin in zip(win["rates_rad_s"][::6], win["linear_rad_s"][::6]):
        s = rate / np.linalg.norm(w[0])
        with warnings.catch_warnings():  # the low rates are past the linearisation: that is the window's point
            warnings.simplefilter("ignore", eb.LinearisationWarning)
            lin_api = eb.budget(cfg.array, rate * u, avg, alpha=a[0] * s**2, estimator=r["estimator"],
                                duration=r["duration"], dt=tau).total_rms
        assert lin == lin_api
    # a tolerance's linearised size: there the total is 1.1 times the total without the source
    t = next(t for t in v["tolerances"] if t["source"] == "position_error")
    grown = eb.budget(cfg.array, w[0], avg.replace(position_error=t["size_10pct"]), alpha=a[0],
                      duration=r["duration"], dt=tau).total_rms
    assert grown / t["base_total_rad_s"] == pytest.approx(GROWTH[0], rel=1e-8)
    crb = eb.crb(cfg.array, w[0], np.full(12, cfg.errors.noise))
    assert v["geometry"]["crb_rms"] == crb.rms_omega
    # the Monte Carlo numbers: the same call again gives the same ones (seeded)
    again = assess_config(cfg, optimise=False)
    assert list(again.window.mc) == win["mc_rad_s"]
    assert again.tolerances[0].mc_growth[GROWTH[0]][0] == v["tolerances"][0]["mc_growth_10pct"]


def test_a_filter_report_compares_the_estimators_and_shows_the_hybrid(reports):
    """A config that asks for it ([report] estimators, a [gyroscope]): the error against |omega| of every
    estimator on simulated runs, the hybrid's Allan deviation; the numbers are those of the API's calls."""
    from errbudget.experiments.estimators import hybrid_allan, mean_errors

    d, cfg = reports["hybrid"]
    names = sorted(p.name for p in d.iterdir())
    assert names == [".errbudget-report", "array.png", "estimators.png", "gyroscope.png", "hybrid.png", "index.html",
                     "report.json", "report.md", "tolerances.png", "window.png"]
    v = _view(d)
    html, md = (d / "index.html").read_text(), (d / "report.md").read_text()
    assert html.count('<img src="data:image/png;base64,') == 6
    assert "<h2>Estimators compared</h2>" in html and "<h2>The hybrid: Allan deviation</h2>" in html
    assert "## Estimators compared" in md and "## The hybrid: Allan deviation" in md
    assert v["inputs"]["estimator"] == "hybrid" and v["inputs"]["linear_estimator"] == "rotated"
    assert v["warnings"][0]["kind"] == "filter"
    e = v["estimators"]
    assert e["names"] == ["hybrid", "rotated", "nullspace", "integrate", "fused"]
    assert len(e["rates_rad_s"]) == 11 and e["rates_rad_s"][0] == pytest.approx(1e-4)  # 1 rad/s is on the grid
    assert e["runs"] == 2 and e["duration_s"] == 100.0
    # the numbers: a row recomputed by the API with the view's seed
    k = 4  # 0.01 rad/s
    for row in e["estimators"]:
        prior = cfg.run["prior"]
        runs = mean_errors(cfg.array, cfg.motion.at_rate(e["rates_rad_s"][k]), cfg.errors, row["name"], prior, 2,
                           100.0, 0.25, e["seed"])
        assert row["mean_rad_s"][k] == runs[:, 0].mean(), row["name"]
    # the comparison at equal memory: W averaged over the fused filter's time constant, and over the window best at
    # the configured rate (chosen on the tuning runs), recomputed at 0.01 rad/s
    from errbudget.experiments.averaging import TUNE_OFFSET, averaging_errors, filter_memory

    a = e["averaging"]
    w0 = cfg.motion.sample([0.0])[0][0]
    rate = e["rates_rad_s"][k]
    tau = filter_memory(cfg.array, w0 / np.linalg.norm(w0) * rate, cfg.errors, 0.25).time_constant
    assert a["filter_window_s"][k] == tau and a["tune_seed"] == e["seed"] + TUNE_OFFSET
    assert a["tuned_window_s"] == a["scan_windows_s"][int(np.argmin(a["scan_mean_rad_s"]))]
    _, _, avg = averaging_errors(cfg.array, cfg.motion.at_rate(rate), cfg.errors, 2, 100.0, 0.25, e["seed"],
                                 [tau, a["tuned_window_s"]])
    assert a["filter_mean_rad_s"][k] == avg[:, 0, 0].mean() and a["tuned_mean_rad_s"][k] == avg[:, 1, 0].mean()
    fused = next(r for r in e["estimators"] if r["name"] == "fused")
    assert a["filter_over_fused"][k] == avg[:, 0, 0].mean() / fused["mean_rad_s"][k]
    for text in (html, md):
        assert "At equal memory: averaged W" in text and "the fused filter's time constant (s)" in text
        assert sig(a["filter_mean_rad_s"][k], 3) in text and sig(a["tuned_window_s"]) in text
    h = v["hybrid"]
    again = hybrid_allan(cfg.array, cfg.motion, cfg.errors, cfg.run["prior"], 400.0, 0.25, seed=e["seed"])
    assert h["hybrid_rad_s"] == list(again.hybrid) and h["gyro_rad_s"] == list(again.gyro)
    assert h["worst_ratio"] == max(again.ratio)
    # on these runs the fused filter beats the paper's estimator at every rate, and where the array's information
    # is weak (<= 0.1 rad/s) the hybrid, which has the gyroscope, is the best of all
    assert all(f > 1 for f in e["factors"]["fused"])
    assert all(b == "hybrid" for r, b in zip(e["rates_rad_s"], e["best"]) if r <= 0.1)


def test_the_hybrids_gyroscope_is_shown_in_datasheet_units(reports):
    """The classical gyroscope of a hybrid run is shown by its datasheet figures (the estimators' section printed
    its raw repr in SI, 'Gyroscope(arw=3.636e-05, ...)')."""
    from errbudget.report.assessment import gyroscope_text

    d, cfg = reports["hybrid"]
    v = _view(d)
    want = "classical gyroscope: angle random walk 0.125 deg/sqrt(h), bias instability 1 deg/h"
    assert gyroscope_text(cfg.run["prior"]) == want
    assert v["inputs"]["prior"] == v["estimators"]["prior"] == v["hybrid"]["gyroscope"] == want
    for name in ("index.html", "report.md", "report.json"):
        text = (d / name).read_text()
        assert "Gyroscope(" not in text and want in text, name


def test_a_filter_without_a_report_section_compares_all_but_the_hybrid():
    from errbudget.experiments.assessment import COMPARE_ALL, _compare_names

    assert _compare_names(None, "fused", True, None) == ("fused",) + tuple(n for n in COMPARE_ALL if n != "fused")
    assert _compare_names(None, "rotated", False, None) == ()
    assert _compare_names(["fused"], "rotated", False, None) == ("rotated", "fused")
    with pytest.raises(ValueError, match="^compare: 'hybrid'"):
        _compare_names(["hybrid"], "rotated", False, None)
    with pytest.raises(ValueError, match="^compare: expected 'all'"):
        _compare_names("some", "rotated", False, None)


@pytest.mark.parametrize("table, match", [
    ({"estimators": "x"}, "^config \\[report\\] estimators: expected \"all\""),
    ({"estimators": ["fused", "bogus"]}, "^config \\[report\\] estimators: expected one of"),
    ({"estimators": ["hybrid"]}, "^config \\[report\\] estimators: 'hybrid' fuses"),
    ({"runs": 1}, "^config \\[report\\] runs:"),
    ({"duration": 0.5}, "^config \\[report\\] duration: .*fewer than 4 samples"),
    ({"duration": "1 h"}, None),
    ({"colour": 1}, "^config \\[report\\] colour: unknown key"),
])
def test_the_report_section_is_checked(table, match):
    from errbudget.config import config_from_dict

    if match is None:
        assert config_from_dict({"report": table}).report_options == {"compare_duration": 3600.0}
        return
    with pytest.raises(ValueError, match=match):
        config_from_dict({"report": table})


# -------------------------------------------------------------------------------------------- the verdict
VERDICT_KEYS = ["gyroscope", "window", "dominant", "tolerance", "validity"]


@pytest.mark.parametrize("name", ["paper", "cube", "hybrid"])
def test_the_verdict_box_is_at_the_top_of_every_page(reports, name):
    """Five lines before the warnings, the same in report.json (its first entry after the title), index.html and
    report.md."""
    d, _ = reports[name]
    v = _view(d)
    assert list(v)[:2] == ["title", "verdict"]
    lines = v["verdict"]["lines"]
    assert [x["key"] for x in lines] == VERDICT_KEYS
    html, md = (d / "index.html").read_text(), (d / "report.md").read_text()
    box = html[html.index('<section id="verdict"'):html.index("</section>")]
    assert html.index('<section id="verdict"') < html.index('<section id="warnings"')
    assert md.index("## Verdict") < md.index("## Warnings") < md.index("## Inputs")
    from html import escape

    for x in lines:
        assert f'<dd data-key="{x["key"]}">{escape(x["text"])}</dd>' in box
        assert f"- **{x['label']}**: {x['text']}\n" in md


def test_the_verdict_shows_the_datasheet_the_window_and_the_tightest_tolerance(reports):
    from errbudget.report.datasheet import dominant_runs, grade_of

    d, cfg = reports["cube"]
    v = _view(d)
    vd = v["verdict"]
    w = cfg.motion.sample([0.0])[0][0]
    ds = eb.allan_budget(cfg.array, cfg.errors, w, estimator=cfg.run["estimator"], dt=cfg.run["dt"]).datasheet()
    g = vd["gyroscope"]
    assert g["arw_deg_sqrt_h"] == eb.from_si(ds.angle_random_walk, "deg/sqrt(h)")
    assert g["bias_instability_deg_h"] == eb.from_si(ds.bias_instability, "deg/h") and g["bias_instability_from"] == "flicker"
    assert g["arw_grade"] == grade_of(g["arw_deg_sqrt_h"], 4) == "between navigation and tactical"  # at 10 rad/s
    assert g["bias_instability_grade"] == grade_of(g["bias_instability_deg_h"], 2) == "between tactical and commercial"
    # the MS1010's static errors on the Earth: the constant bias and the misalignment's periodic error
    assert g["constant_bias_deg_h"] == eb.from_si(ds.constant_bias, "deg/h") and g["validity"] == ds.validity == "valid"
    assert g["periodic_deg_h"] == max(eb.from_si(a, "deg/h") for _, a, _ in ds.periodic)
    assert vd["window"]["rad_s"] == v["window"]["window_rad_s"] and vd["window"]["configured_inside"] is True
    assert [(x["key"], x["from_s"], x["to_s"]) for x in vd["dominant"]] == dominant_runs(ds)
    assert [x["key"] for x in vd["dominant"]] == ["misalignment:periodic", "bias_instability"]
    # the misalignment (10 mrad) is the tightest tolerance, and exceeded
    t = next(t for t in v["tolerances"] if t["source"] == "misalignment")
    assert vd["tolerance"]["source"] == "misalignment" and vd["tolerance"]["exceeded"] and t["exceeded"]
    assert vd["tolerance"]["fraction"] == 0.01 / t["size_10pct"]
    assert vd["validity"] == {"status": "valid with warnings", "counts": {"error": 0, "warning": 1, "note": 1}}
    # the paper's sensors drift: the drift rate is the tightest (the only configured) tolerance
    p = _view(reports["paper"][0])["verdict"]["tolerance"]
    drift = next(t for t in _view(reports["paper"][0])["tolerances"] if t["source"] == "drift")
    assert p["source"] == "drift" and p["current"] == 5.9e-7 and p["size_10pct"] == drift["size_10pct"]
    assert p["fraction"] == 5.9e-7 / drift["size_10pct"] and not p["exceeded"]


def test_the_verdict_picks_the_least_margin_and_counts_by_severity(reports):
    """The tightest tolerance is the configured source nearest its 10 % size (or past it); an error makes the
    status invalid, a warning 'valid with warnings'."""
    import copy

    from errbudget.report.assessment import verdict_lines, verdict_view

    d, cfg = reports["paper"]
    view = copy.deepcopy(_view(d))
    A = assess_config(cfg, optimise=False, members=200)
    tols = {t["source"]: t for t in view["tolerances"]}
    tols["position_error"]["current"] = 0.5 * tols["position_error"]["size_10pct"]
    tols["misalignment"]["current"] = 3.0 * tols["misalignment"]["size_10pct"]
    tols["misalignment"]["exceeded"] = True
    vd = verdict_view(A, view)
    assert vd["tolerance"]["source"] == "misalignment" and vd["tolerance"]["fraction"] == pytest.approx(3.0)
    assert "(exceeded)" in verdict_lines(vd)[3]["text"]
    view["warnings"] = [{"kind": "tolerance", "message": "m"}, {"kind": "drift", "message": "m"}]
    assert verdict_view(A, view)["validity"] == {"status": "valid with warnings",
                                                 "counts": {"error": 0, "warning": 1, "note": 1}}
    view["warnings"].append({"kind": "LinearisationWarning", "message": "m"})
    vd = verdict_view(A, view)
    assert vd["validity"]["status"] == "invalid at the configured rate"
    assert verdict_lines(vd)[4]["text"] == "invalid at the configured rate (1 error, 1 warning, 1 note)"


def test_warnings_of_one_cause_are_one_entry_with_the_highest_severity():
    from errbudget.report.assessment import SEVERITIES, severity_of, warnings_view

    got = warnings_view([("drift", "floor"), ("tolerance", "position error too large"),
                         ("SignFlipWarning", "sign flips: 40 of 100"), ("UserWarning", "a"), ("UserWarning", "b"),
                         ("sign flips", "the run has 40 sign flips"), ("RelaxationWarning", "inaccurate")])
    # most severe first; the report's own statement leads its cause; distinct foreign warnings stay apart
    assert [(w["cause"], w["severity"]) for w in got] == [
        ("sign flips", "error"), ("tolerance", "warning"), ("UserWarning", "warning"), ("UserWarning", "warning"),
        ("drift", "note"), ("RelaxationWarning", "note")]
    flips = got[0]
    assert flips["kind"] == "sign flips" and flips["message"] == "the run has 40 sign flips"
    assert flips["raised_by"] == ["the report's simulated run", "errbudget.simulate, the simulated run"]
    assert [x["kind"] for x in flips["also"]] == ["SignFlipWarning"]
    assert list(SEVERITIES) == ["error", "warning", "note"] and severity_of("SomethingNew") == "warning"


def test_the_pages_show_each_warnings_severity(reports):
    d, _ = reports["cube"]
    v = _view(d)
    assert [(w["cause"], w["severity"], w["severity_label"]) for w in v["warnings"]] == [
        ("tolerance", "warning", "warning"), ("drift", "note", "note")]
    html, md = (d / "index.html").read_text(), (d / "report.md").read_text()
    assert '<div class="warning sev-note"><strong>note</strong> · <b>drift</b>:' in html
    assert "Raised by 1 check: the report&#39;s reading of the sensors." in html
    assert "- **note** (drift): the accelerometers' bias is given as a stability floor" in md


def test_an_array_that_is_already_optimal_is_said_to_be(reports):
    """The cube (gain 1.000004) is already optimal: the page says so and offers no other array; the paper's layout
    (gain 1.20) is offered the optimum with its positions; both relaxations certified (no RelaxationWarning)."""
    cube, paper = _view(reports["cube"][0])["geometry"], _view(reports["paper"][0])["geometry"]
    assert cube["already_optimal"] is True and cube["gain"] <= 1.01 and cube["optimal"]["verified"]
    assert paper["already_optimal"] is False and paper["gain"] > 1.1 and paper["optimal"]["verified"]
    html = (reports["cube"][0] / "index.html").read_text()
    geo = html[html.index('<section id="geometry">'):]
    geo = geo[:geo.index("</section>")]
    assert f"<b>This array is already optimal (gain {sig(cube['gain'], 3)}x)</b>" in geo
    assert "so no other array is offered" in " ".join(geo.split()) and geo.count("<table>") == 1  # the layouts only
    assert "Already optimal (gain 1.00x)" in (reports["cube"][0] / "report.md").read_text()
    html = (reports["paper"][0] / "index.html").read_text()
    geo = html[html.index('<section id="geometry">'):]
    geo = geo[:geo.index("</section>")]
    assert f"a gain of <b>{sig(paper['gain'], 3)}</b>" in geo and geo.count("<table>") == 2
    assert "certified within a relative gap of" in geo
    assert not any(w["kind"] == "RelaxationWarning" for w in _view(reports["paper"][0])["warnings"])


# -------------------------------------------------------------------------------------------- the numbers
def test_the_papers_window_is_nearly_empty_at_the_atomic_range():
    """The paper's sensors at l = 1 m: a range of 1e-3 m/s^2 is left at sqrt(1e-3 / 1 m)...; judged on one sample
    (averaging = dt) the linearisation fails below ~0.02 rad/s and the window is a factor < 2 wide (the issue's
    point); averaged over 1 s (the default) the white noise halves and the lower edge falls by about 1/sqrt(2)."""
    cfg = load_config(None)
    one = assess(cfg.array, cfg.motion, cfg.errors, duration=2000.0, full_scale=1e-3, optimise=False, members=2000,
                 averaging=0.25)
    W = one.window
    # range: the radial heads read |omega|^2 l (1 - (u.e_i)^2) at most: 2/3 w^2 for u = (1,1,1)/sqrt(3)
    assert W.range_above == pytest.approx(math.sqrt(1e-3 / (2.0 / 3.0)), rel=1e-12)
    assert 0.01 < W.linear_below < W.range_above < 2 * W.linear_below
    assert W.window is not None and not W.configured_in_window
    assert any(k == "window" for k, _ in one.warnings)
    A = assess(cfg.array, cfg.motion, cfg.errors, duration=2000.0, full_scale=1e-3, optimise=False, members=2000)
    assert A.settings["averaging"] == 1.0 and A.window.range_above == W.range_above
    assert 0.5 < A.window.linear_below / W.linear_below < 0.85
    # with a narrower range the window is empty, and the report says so
    A2 = assess(cfg.array, cfg.motion, cfg.errors, duration=2000.0, full_scale=2e-4, optimise=False, members=2000,
                averaging=0.25)
    assert A2.window.window is None
    assert any("window is empty" in m for _, m in A2.warnings)


def test_range_limit_counts_the_specific_force_and_turning_gravity():
    arr = eb.Array.paper(1.0)
    u = np.array([0.0, 0.0, 1.0])
    e = eb.SensorErrors()
    # about z: heads at x and y read w^2 * 1 m along their radial element
    assert range_limit(arr, e, u, 4.0) == pytest.approx(2.0)
    # a specific force of 1 m/s^2 along -x: the x head's radial reading is -w^2 - 1
    assert range_limit(arr, e.replace(specific_force=[-1.0, 0, 0]), u, 4.0) == pytest.approx(math.sqrt(3.0))
    # gravity perpendicular to u turns through every element's direction in the plane: |g| always lost
    assert range_limit(arr, e.replace(gravity=[9.0, 0, 0]), u, 13.0) == pytest.approx(2.0)
    assert range_limit(arr, e.replace(gravity=[9.0, 0, 0]), u, 8.0) == 0.0


def test_tolerances_agree_with_the_monte_carlo(reports):
    """The Monte Carlo's growth at each linearised size is the size's growth within 4 of its standard errors."""
    for name in ("paper", "cube"):
        v = _view(reports[name][0])
        for t in v["tolerances"]:
            for g, key in zip(GROWTH, ("10pct", "2x")):
                if t[f"size_{key}"] is None:
                    continue
                m, sd = t[f"mc_growth_{key}"], t[f"mc_growth_sd_{key}"]
                assert abs(m - g) < 4 * sd + 1e-3 * g, (name, t["source"], g, m, sd)


def test_the_window_breakdown_is_where_mc_and_linear_part():
    cfg = load_config(None)
    A = assess(cfg.array, cfg.motion, cfg.errors, duration=2000.0, optimise=False, members=2000,
               rates=np.geomspace(1e-3, 1.0, 10))
    W = A.window
    r = W.ratio
    above = W.rates > W.linear_below
    assert np.all(np.abs(r[above] - 1) <= AGREE)
    assert np.abs(r[~above] - 1).max() > AGREE


# --------------------------------------------------------------------------------------------- bad input
def test_an_existing_non_empty_out_is_refused_and_force_replaces_only_a_report(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    r = CliRunner().invoke(main, ["report", "--out", str(out), "--no-optimise"])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and r.output.startswith("Error: option --out:")
    assert (out / "keep.txt").read_text() == "mine"
    f = tmp_path / "file"
    f.write_text("x")
    r = CliRunner().invoke(main, ["report", "--out", str(f)])
    assert r.exit_code == 2 and "is a file" in r.output
    r = CliRunner().invoke(main, ["report", "--out", str(f / "sub")])
    assert r.exit_code == 2 and r.output.startswith("Error: option --out:") and r.output.count("\n") == 1
    assert "cannot be written" in r.output
    # --force replaces a previous report only: keep.txt is not errbudget's. (That an empty directory needs no
    # --force and that --force replaces a report whole: tests/test_report.py, test_force_replaces_*.)
    r = CliRunner().invoke(main, ["report", "--out", str(out), "--force", "--no-optimise"])
    assert r.exit_code == 2 and "holds files errbudget did not write: 'keep.txt'" in r.output, r.output
    assert (out / "keep.txt").read_text() == "mine" and sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "r"]  # no temporary directory left


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc, a file system where no directory "
                    "can be made even by root (permission bits do not stop root)")
def test_an_unwritable_out_is_refused_before_the_work(monkeypatch):
    import errbudget.experiments.assessment as am

    def never(*a, **k):
        raise AssertionError("the assessment ran although --out cannot be written")

    monkeypatch.setattr(am, "assess", never)
    r = CliRunner().invoke(main, ["report", "--out", "/proc/errbudget-report"])
    assert r.exit_code == 2 and r.output.count("\n") == 1, r.output
    assert r.output.startswith("Error: option --out: /proc/errbudget-report cannot be written")
    assert not Path("/proc/errbudget-report").exists()


def test_a_config_the_report_cannot_serve_is_one_error_line_and_no_directory(tmp_path):
    still = tmp_path / "still.toml"
    still.write_text('[motion]\nkind = "constant"\nomega = [0.0, 0.0, 0.0]\n')
    out = tmp_path / "r"
    r = CliRunner().invoke(main, ["report", str(still), "--out", str(out)])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "|omega| = 0" in r.output, r.output
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["still.toml"]
    # a single-axis array that does not observe omega (three collinear elements)
    flat = tmp_path / "flat.toml"
    flat.write_text('[array]\nlayout = "elements"\npositions = [[0,0,0],[1,0,0],[2,0,0]]\n'
                    'directions = [[1,0,0],[1,0,0],[1,0,0]]\n')
    r = CliRunner().invoke(main, ["report", str(flat), "--out", str(out)])
    assert r.exit_code == 2 and r.output.startswith("Error:") and r.output.count("\n") == 1, r.output
    assert not out.exists()


def test_an_error_while_writing_leaves_no_partial_directory(tmp_path, monkeypatch):
    import errbudget.report.html as html

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(html, "render", boom)
    out = tmp_path / "r"
    with pytest.raises(OSError):
        eb.report(load_config(None), out, optimise=False)
    assert list(tmp_path.iterdir()) == []


def test_eb_report_is_the_package_and_the_entry_point(tmp_path):
    import errbudget.report.tables  # noqa: F401  (a submodule import keeps eb.report callable)

    assert callable(eb.report) and eb.report.tables.budget_text is eb.budget_text
    files = eb.report(None, tmp_path / "r", optimise=False)
    assert (tmp_path / "r" / "index.html") in files


# ------------------------------------------------------------------------------------------- the browser
@pytest.mark.parametrize("name", ["paper", "cube", "hybrid"])
def test_the_page_in_a_real_browser(reports, name, browser, tmp_path):  # noqa: F811
    d, _ = reports[name]
    v = _view(d)
    page = browser.inspect(d / "index.html", screenshot=tmp_path / f"{name}.png")
    assert page.console_errors == []
    assert page.requests == []
    assert len(page.images) == (6 if name == "hybrid" else 4)
    assert all(w > 0 and h > 0 and done for _, w, h, done in page.images)
    assert not page.blank
    for s in SECTIONS + (("Estimators compared", "The hybrid: Allan deviation") if name == "hybrid" else ()):
        assert s in page.text
    if name == "hybrid":
        e, h = v["estimators"], v["hybrid"]
        assert sig(e["estimators"][0]["mean_rad_s"][0], 3) in page.text
        assert sig(h["worst_ratio"], 3) in page.text
    assert sig(v["budget"]["total_rms_rad_s"]) in page.text
    assert sig(v["gyroscope"]["axis"]["rows"][0]["si"]) in page.text
    if v["window"]["linear_below_rad_s"] is not None:
        assert sig(v["window"]["linear_below_rad_s"], 3) in page.text
    for t in v["tolerances"]:
        if t["size_10pct"] is not None:
            assert sig(t["size_10pct"]) in page.text


VERDICT_JS = r"""
var main = document.querySelector('main'), box = document.getElementById('verdict'), h1 = main.querySelector('h1');
var m = main.getBoundingClientRect(), r = box.getBoundingClientRect();
var dd = Array.from(box.querySelectorAll('dd')).map(function (d) {
  return [d.dataset.key, d.textContent, d.scrollWidth, d.clientWidth, Math.round(d.getBoundingClientRect().right)]; });
var fig = document.getElementById('fig-gyroscope'), img = fig.querySelector('img');
var f = fig.getBoundingClientRect(), i = img.getBoundingClientRect();
return {after_h1: h1.nextElementSibling === box, box: [r.left, r.right, r.top, r.bottom], main: [m.left, m.right],
        warnings_top: document.getElementById('warnings').getBoundingClientRect().top, dd: dd,
        img: [i.left, i.right, i.width, i.height, img.naturalWidth, img.naturalHeight, img.complete, img.src],
        figure: [f.left, f.right], caption: fig.querySelector('figcaption').textContent};
"""


@pytest.mark.parametrize("width", [1200, 420])
def test_the_verdict_box_and_the_gyroscope_figure_in_a_real_browser(reports, width, tmp_path):
    """The report's top and its gyroscope figure, measured in Chromium at a desktop and a phone width: the verdict
    box is the first thing under the title, inside the page, each of its five lines whole (no line wider than its
    box); the gyroscope figure (rad/s left, deg/h right) is the file's image, shown whole at its own aspect ratio
    within the page; nothing on the page is clipped or runs past the window (the tables scroll in their boxes by
    design). Screenshots of the box, the figure and the page are written to the test's temporary directory."""
    import base64

    from PIL import Image

    from _browser import Browser, png_is_blank, require_browser

    require_browser()
    with Browser(width=width) as b:
        for name in ("cube", "paper"):
            d, _ = reports[name]
            v = _view(d)
            page = b.inspect(d / "index.html", screenshot=tmp_path / f"{name}-{width}.png")
            assert page.console_errors == [] and page.requests == [] and not page.blank
            lay = b.layout(allowed=[".table-wrap"])
            assert lay["clipped"] == [] and lay["beyond"] == [] and lay["headings"] == [], (name, width, lay)
            m = b.execute(VERDICT_JS)
            assert m["after_h1"], name
            left, right, top, bottom = m["box"]
            assert m["main"][0] - 0.5 <= left and right <= m["main"][1] + 0.5 and bottom < m["warnings_top"]
            assert [x[0] for x in m["dd"]] == VERDICT_KEYS
            for (key, text, sw, cw, r), line in zip(m["dd"], v["verdict"]["lines"]):
                assert text == line["text"] and sw <= cw and r <= right + 0.5, (name, width, key)
            box_png = b.element_png("#verdict", tmp_path / f"verdict-{name}-{width}.png")
            assert not png_is_blank(box_png)
            with Image.open(tmp_path / f"verdict-{name}-{width}.png") as im:
                assert abs(im.size[0] - (right - left)) <= 2
            # the gyroscope figure: the file's bytes, whole, at its aspect ratio, inside the page
            il, ir, iw, ih, nw, nh, complete, src = m["img"]
            png = (d / "gyroscope.png").read_bytes()
            assert complete and base64.b64decode(src.split(",", 1)[1]) == png
            with Image.open(d / "gyroscope.png") as im:
                assert (nw, nh) == im.size
            assert m["figure"][0] - 0.5 <= il and ir <= m["figure"][1] + 0.5 and ir <= m["main"][1] + 0.5
            assert iw <= nw and abs(iw / ih - nw / nh) < 0.01 * nw / nh
            assert "deg/h (right axis)" in m["caption"]
            assert not png_is_blank(b.element_png("#fig-gyroscope img", tmp_path / f"gyroscope-{name}-{width}.png"))


PAPER_INDEX = ROOT / "reports" / "paper" / "index.html"


def test_the_papers_reproduction_page_in_a_real_browser(browser, tmp_path):  # noqa: F811
    """The committed reports/paper/index.html (make paper): every figure decoded, no error, no request, and the
    reproduction table's numbers (reports/paper/reproduction.csv, the same run) in the rendered page."""
    import csv

    page = browser.inspect(PAPER_INDEX, screenshot=tmp_path / "paper.png")
    assert page.console_errors == [] and page.requests == [] and not page.blank
    figures = sorted(p.name for p in PAPER_INDEX.parent.glob("*.png"))
    assert len(page.images) == len(figures) >= 9
    assert all(w > 0 and h > 0 and done for _, w, h, done in page.images)
    lines = [ln for ln in (PAPER_INDEX.parent / "reproduction.csv").read_text().splitlines()
             if not ln.startswith("# ")]
    rows = list(csv.DictReader(lines, fieldnames=(PAPER_INDEX.parent / "reproduction.csv").read_text()
                               .splitlines()[2][2:].split(",")))
    assert len(rows) >= 10
    text = page.text
    shown = 0
    for r in rows:
        for key in ("mc", "analytic"):
            try:
                x = float(r[key])
            except ValueError:  # empty (no value), or a pair
                continue
            assert sig(x) in text, (r["id"], key, r[key])
            shown += 1
    assert shown >= 10


def test_the_report_warns_where_the_linearisation_and_the_prior_fail():
    """The issue's example: six MEMS triads of 25 mm radius (100 ug/sqrt(Hz) at 100 Hz) at 1 rad/s: the budget
    gives 0.36 rad/s, 36 % of |omega|, and the self-contained prior loses the sign; the report says both."""
    from errbudget.config import config_from_dict

    cfg = config_from_dict({"array": {"layout": "octahedron", "radius": "25 mm"},
                            "sensors": {"noise_density": "100 ug/sqrt(Hz)", "drift_per_day": 0.0},
                            "run": {"dt": "10 ms", "duration": "600 s"}})
    A = assess_config(cfg, optimise=False, members=1000, averaging=0.01)  # the window judged on one sample
    kinds = [k for k, _ in A.warnings]
    assert A.relative_error == pytest.approx(0.36, abs=0.005)
    assert "linearisation" in kinds and "SignFlipWarning" in kinds and "window" in kinds
    assert A.run_summary["sign_flips"] > 0.1 * A.run_summary["samples"]
    # the report shows the one linearisation problem once, listing the five places that found it (the report's
    # check, the window, the budget, the Allan budget, the run), and the lost sign apart; both invalidate figures
    from errbudget.report.assessment import warnings_view

    assert {"LinearisationWarning", "FirstOrderWarning"} <= set(kinds)
    shown = warnings_view(A.warnings, A.window)
    assert [(w["cause"], w["severity"]) for w in shown] == [("linearisation", "error"), ("sign flips", "error")]
    lin = shown[0]
    assert lin["kind"] == "linearisation" and lin["severity_label"] == "error: figure invalid"
    assert len(lin["raised_by"]) == 5 and sorted(x["kind"] for x in lin["also"]) == sorted(
        k for k in kinds if k in ("window", "LinearisationWarning", "FirstOrderWarning"))
    assert any(r.startswith("errbudget.budget") for r in lin["raised_by"])
    assert any(r.startswith("errbudget.allan_budget") for r in lin["raised_by"])
    assert any(r.startswith("errbudget.simulate") for r in lin["raised_by"])
    # averaged over 1 s (the default) the white noise is 10 times smaller: 1 rad/s is inside the window, but one
    # sample still errs by 36 % and the run still loses the sign
    B = assess_config(cfg, optimise=False, members=1000)
    kinds = [k for k, _ in B.warnings]
    assert B.window.configured_in_window and "window" not in kinds
    assert "linearisation" in kinds and "SignFlipWarning" in kinds
    # the paper's configuration at 1 rad/s: none of these
    P = assess_config(load_config(None), optimise=False, members=1000)
    assert not {"linearisation", "SignFlipWarning", "LinearisationWarning"} & {k for k, _ in P.warnings}


def test_the_tolerance_table_has_a_row_per_record_with_a_tolerance(reports):
    """The report's tolerances are the records' (TOLERANCE_SOURCES, in its order): a source added as one record
    (the cross-axis sensitivity) has its row, and its size at 10 % grows the total by 1.1."""
    from errbudget.experiments.assessment import TOLERANCE_SOURCES

    d, cfg = reports["paper"]
    v = _view(d)
    assert [t["source"] for t in v["tolerances"]] == list(TOLERANCE_SOURCES)
    t = next(t for t in v["tolerances"] if t["source"] == "cross_axis")
    w, a = cfg.motion.sample([0.0])
    r = cfg.run
    avg = averaged(cfg.errors, cfg.array, r["dt"], 1.0)
    grown = eb.budget(cfg.array, w[0], avg.replace(cross_axis=t["size_10pct"]), alpha=a[0], duration=r["duration"],
                      dt=1.0).total_rms
    assert grown / t["base_total_rad_s"] == pytest.approx(GROWTH[0], rel=1e-8)
    md = (d / "report.md").read_text()
    assert "cross-axis sensitivity" in md.split("Tolerances", 1)[1]
