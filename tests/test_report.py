"""Reports are rendered from results: their numbers follow the inputs, every file records
its provenance, and the same result (or the same seed) gives byte-identical text files."""
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from errbudget import paper
from errbudget.analysis.sensitivity import worst_bias_axis
from errbudget.cli import main
from errbudget.experiments import resolution
from errbudget.experiments.scaling import paper_rows
from errbudget.model.geometry import Array
from errbudget.model.motion import ConstantRotation
from errbudget.model.paper import PAPER_DRIFT_PER_DAY
from errbudget.model.sources import DAY
from errbudget.report import paper as rp
from errbudget.report import resolution as rr
from errbudget.report.provenance import Provenance, code_commit, provenance, rounded
from errbudget.report.scaling import write_scaling

PACKAGE = Path(__file__).resolve().parents[1] / "errbudget"
CMD = "test: the same command"


@pytest.fixture(scope="module")
def fig3a_l2():
    """A short Fig. 3a at l = 2 m, w = 5 rad/s (the minimum is not reached: only the text matters)."""
    return paper.fig3a(duration=2e4, dt=0.25, ws=(0.5, 5.0), l=2.0, seed=2)


@pytest.fixture(scope="module")
def small():
    """Small runs of every paper experiment except Fig. 4."""
    return {"fig3b": paper.fig3b(duration=2e4, dt=0.25, n_points=200, seed=1),
            "directions": paper.random_directions(n_sets=30, seed=1),
            "scaling": paper_rows(duration=100.0, dt=0.25, seed=1)}


@pytest.fixture(scope="module")
def study():
    """A Fig. 4 study at toy scale (2 runs of 50 s, two-point grids)."""
    grids = {"a": [0.5, 1.0], "b": [1e-6, 1e-3], "c": [1e-6, 1e-3], "c_gravity": [1e-8, 1e-4]}
    return resolution.fig4_study(runs=2, duration=50.0, magnitudes=(1.0,), grids=grids, threshold_grids=grids,
                                 linearisation_magnitudes=[0.05, 1.0], n_linearisation=200)


def _render(fig3a, small, out, command=CMD):
    paths = rp.write_fig3a(fig3a, out, command=command)
    paths += rp.write_fig3b(small["fig3b"], out, command=command)
    paths += rp.write_directions(small["directions"], out, command=command)
    paths += write_scaling(small["scaling"], out, command=command)
    return paths


def _text_files(paths):
    return sorted(p for p in paths if p.suffix in (".csv", ".md", ".txt"))


def _same_bytes(a, b):
    assert [p.name for p in a] == [p.name for p in b]
    for p, q in zip(a, b):
        assert p.read_bytes() == q.read_bytes(), p.name


# ------------------------------------------------------------ numbers follow the data
def test_fig3a_text_and_title_follow_l(fig3a_l2, tmp_path):
    paths = rp.write_fig3a(fig3a_l2, tmp_path)
    md = paths[2].read_text()
    title = Image.open(paths[3]).text["Title"]
    assert "l = 2 m" in md and "l = 2 m" in title
    assert "l = 1 m" not in title
    # the first-order drifts and taus of the minimum, computed here from the result's run
    arr, rate = Array.paper(2.0), PAPER_DRIFT_PER_DAY
    for w, row, run in zip(fig3a_l2.ws, fig3a_l2.rows(), fig3a_l2.runs):
        sv = worst_bias_axis(arr, ConstantRotation.paper(w).omega)[1]
        worst = sv[0] * rate
        assert worst == pytest.approx(np.sqrt(3) * rate / (2.0 * w), rel=1e-6)
        assert f"{worst:.4e}" in md and f"{worst / 2:.4e}" in md  # table: worst u, u along omega
        tau = (run.sheet.arw**2 / (worst / DAY) ** 2) ** (1 / 3)
        assert row["tau_min_first_order_worst_axis_s"] == pytest.approx(tau)
    # the comparison at the w nearest the paper's (5 rad/s), this run's l
    k = fig3a_l2.ws.index(5.0)
    d_worst = fig3a_l2.gains[k, 1] * rate
    d_along = fig3a_l2.gains[k, 2] * rate
    assert f"that is {d_worst:.3g} against {d_along:.3g} rad/s/day" in md
    assert "the paper's value is for w = 5 rad/s, l = 1 m" in md
    # no number left from the former template
    for stale in ("2.04e-7", "1.02e-7", "2.3e4", "3.6e4"):
        assert stale not in md


def test_fig3a_quotes_paper_constants(fig3a_l2):
    md = rp.fig3a_markdown(fig3a_l2)
    from errbudget.model.paper import PAPER_FIG3A as p
    assert f"{p['drift_per_day']:.1e}" in md and f"{p['tau_bias_limit_s']:.0e}" in md


def test_directions_text_follows_l_and_states_first_order(tmp_path):
    r = paper.random_directions(n_sets=20, l=2.0, seed=0)
    md = rp.directions_markdown(r)
    assert "l = 2 m" in md and "first-order sensitivity" in md and "noiseless run" not in md
    assert f"{r.worst:.4e}" in md and f"{r.factors()['worst_over_along']:.3g}" in md


def test_fig4_report_numbers_come_from_the_study(study, tmp_path):
    paths = rr.write_fig4(study, tmp_path, command=CMD)
    md = (tmp_path / "fig4.md").read_text()
    assert md == provenance(CMD).markdown_comment() + rr.fig4_markdown(study)
    st = study.settings
    assert f"{st['runs']} runs of T = {st['duration']:g} s" in md
    cf = study.closed_forms
    for key in ("noise", "position", "misalignment", "misalignment_gravity"):
        assert cf[key]["expr"] in md and f"({cf[key]['value']:.4g})" in md
    assert f"{cf['gravity_factor']:.3g} times the term without gravity" in md
    t = study.thresholds
    for panel in ("b", "c", "c_gravity"):
        for x in t[panel]["linear"] + t[panel]["mc"]:
            assert (f"{x:.3g}" if x is not None else "not reached") in md
    f10 = study.gravity_factor["linear"][0]
    if f10 is not None:
        assert f"{f10:.3g} linearised" in md
    for stale in ("1.06 res", "about 25"):
        assert stale not in md
    assert {p.name for p in paths} >= {"fig4a.csv", "fig4c_gravity.png", "linearisation.csv", "fig4.md"}
    lin = np.loadtxt(tmp_path / "linearisation.csv", delimiter=",")
    np.testing.assert_array_equal(lin[:, 1:], rounded(study.linearisation[1]))  # to DIGITS significant digits


def test_scaling_file_is_a_table_with_its_run(small, tmp_path):
    rows = small["scaling"]
    path, = write_scaling(rows, tmp_path)
    table = np.loadtxt(path)
    np.testing.assert_allclose(table[:, 0], [r["w"] for r in rows])
    text = path.read_text()
    assert f"duration {rows[0]['duration']:g} s" in text and f"err*l*w/{rows[0]['resolution']:g}" in text
    assert "command: Python: errbudget.report.scaling.write_scaling(errbudget.experiments.scaling.paper_rows(" \
           in text


# ------------------------------------------------------------ provenance
def test_provenance_in_every_file_type(fig3a_l2, small, study, tmp_path):
    paths = _render(fig3a_l2, small, tmp_path) + rr.write_fig4(study, tmp_path, command=CMD)
    prov = provenance(CMD)
    for p in paths:
        if p.suffix in (".csv", ".txt"):
            lines = p.read_text().splitlines()
            assert lines[:2] == [f"# {x}" for x in prov.lines()], p.name
        elif p.suffix == ".md":
            assert p.read_text().splitlines()[0] == prov.markdown_comment().strip(), p.name
        else:
            meta = Image.open(p).text
            assert meta["Software"] == prov.code and meta["Description"] == f"command: {CMD}", p.name
            assert meta["Title"]
    assert {p.suffix for p in paths} == {".csv", ".md", ".png", ".txt"}
    assert prov.version in prov.code


def test_provenance_is_the_code_commit():
    commit, dirty = code_commit()
    if commit is not None:  # a git checkout: the last commit that touched the code
        assert re.fullmatch(r"[0-9a-f]{40}", commit) and isinstance(dirty, bool)
    p = Provenance("9.9", None, False, "x")
    assert "not from a git checkout" in p.code and "9.9" in p.code


def test_provenance_outside_a_checkout(tmp_path):
    assert code_commit(tmp_path) == (None, False)
    assert code_commit(tmp_path / "missing") == (None, False)


def test_cli_records_its_command_line(tmp_path):
    res = CliRunner().invoke(main, ["paper", "directions", "--n-sets", "20", "--no-progress", "--out",
                                    str(tmp_path)])
    assert res.exit_code == 0, res.output
    for name in ("directions.csv", "directions.md"):
        assert "command: errbudget paper directions --n-sets 20 --w 5.0 --seed 0" in (tmp_path / name).read_text()


# ------------------------------------------------------------ byte identity
def test_same_result_renders_to_the_same_bytes(fig3a_l2, small, study, tmp_path):
    a = _render(fig3a_l2, small, tmp_path / "a") + rr.write_fig4(study, tmp_path / "a")
    b = _render(fig3a_l2, small, tmp_path / "b") + rr.write_fig4(study, tmp_path / "b")
    _same_bytes(_text_files(a), _text_files(b))


def test_same_seed_renders_to_the_same_bytes(tmp_path):
    def run(out):
        r3a = paper.fig3a(duration=5e3, dt=0.25, ws=(0.5, 5.0), seed=4)
        sm = {"fig3b": paper.fig3b(duration=5e3, dt=0.25, n_points=100, seed=4),
              "directions": paper.random_directions(n_sets=20, seed=4),
              "scaling": paper_rows(duration=50.0, dt=0.25, seed=4)}
        return _render(r3a, sm, out, command=None)  # the default: a description of the call

    a, b = run(tmp_path / "a"), run(tmp_path / "b")
    _same_bytes(_text_files(a), _text_files(b))
    assert "errbudget.experiments.paper.fig3a(duration=5000.0" in (tmp_path / "a" / "fig3a.md").read_text()


# ------------------------------------------------------------ no pyplot in the library
def test_library_leaves_the_matplotlib_backend_alone():
    """No ``matplotlib.use`` and no pyplot import anywhere in the package (Figure has its own canvas)."""
    use = re.compile(r"matplotlib\.use\s*\(|\buse\s*\(\s*['\"]agg", re.I)
    imp = re.compile(r"^\s*(import\s+matplotlib\.pyplot|from\s+matplotlib\s+import\s+.*\bpyplot\b|"
                     r"from\s+matplotlib\.pyplot\s+import)", re.M)
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        assert not use.search(text) and not imp.search(text), path


# ------------------------------------------------------------ the tables' argument
@pytest.mark.parametrize("value", [[], {}, None, "budget"])
def test_budget_tables_refuse_what_is_not_a_budget(value):
    """budget_text([]) raised AttributeError ('list' object has no attribute 'omega'; found by tests/test_fuzz.py)."""
    from errbudget.report.tables import budget_markdown, budget_text

    for render in (budget_text, budget_markdown):
        with pytest.raises(TypeError, match=r"^budget: expected an errbudget\.Budget"):
            render(value)


# ------------------------------------------------------------------ what a user sees when printing the results
def test_an_allan_budget_and_its_datasheet_print_in_a_few_lines():
    """repr of AllanBudget and GyroDatasheet: a few short lines (array, rates, sources, the headline figures in
    gyroscope units), not their arrays (the budget's default repr was 16,558 characters, the datasheet's 7,364)."""
    import errbudget as eb

    cube = eb.Array.cube(0.025 * 3**0.5)
    acc = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)", bias_instability="15 ug", bias=eb.BiasDrift("1 ug/day"))
    ab = eb.allan_budget(cube, acc, rates=[1.0, 10.0], dt=0.01)
    ds = ab.datasheet(0)
    assert ds.validity == "doubtful" and repr(ds).splitlines()[-1].strip().startswith("DOUBTFUL: one sample")
    for text, most in ((repr(ab), 5), (repr(ds), 5)):  # the datasheet's last line: its validity, unless valid
        lines = text.splitlines()
        assert 3 <= len(lines) <= most and max(map(len, lines)) <= 160, text
        assert "array(" not in text  # no numpy array printed
    r = repr(ab)
    assert r.startswith("AllanBudget('cube(R=0.0433013 m)', estimator 'rotated', dt = 0.01 s")
    assert "rates 1, 10 rad/s" in r and "sources: noise (white), bias:ramp (ramp), bias_instability (flicker)" in r
    arw = f"ARW {eb.from_si(ds.angle_random_walk, 'deg/sqrt(h)'):.3g} deg/sqrt(h)"
    assert arw == "ARW 8.94 deg/sqrt(h)" and arw in r and arw in repr(ds)
    assert f"bias instability {eb.from_si(ds.bias_instability, 'deg/h'):.3g} deg/h" in repr(ds)
    assert repr(ds).startswith("GyroDatasheet(|omega| = 1 rad/s, the given direction, per axis:")
    assert "dominant: noise (0.01..5.62 s), bias_instability (6.31..1e+06 s)" in repr(ds)
    # a budget without a process still prints
    empty = eb.allan_budget(eb.Array.paper(1.0), eb.SensorErrors(), [0.5, 0.5, 0.5])
    assert repr(empty).endswith("sources: none)")


@pytest.mark.parametrize("config", [None, "datasheet_cube.toml"])
def test_the_gyroscope_figure_has_a_deg_h_axis_and_every_legend_entry_shows(config):
    """allan_figure: a right axis in deg/h (the left in rad/s, the same curve), the grade bands named by grade, drift
    and source, and a legend below the plot whose every entry is drawn visibly: a line with points inside the axes
    (or labelled as below the plotted range), a patch of alpha >= 0.3 (the atomic band's was 0.08)."""
    import errbudget as eb
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from errbudget.config import load_config
    from errbudget.report.datasheet import GRADES_SOURCE, allan_figure

    cfg = load_config(None if config is None else Path(__file__).resolve().parents[1] / "examples" / config)
    b = eb.allan_budget(cfg.array, cfg.errors, cfg.motion.sample([0.0])[0][0], dt=cfg.run["dt"])
    fig = allan_figure(b, 0, "given", "axis")
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[0]
    (right,) = ax.child_axes
    assert "deg/h" in right.get_ylabel() and "rad/s" in ax.get_ylabel()
    k = eb.from_si(1.0, "deg/h")  # deg/h per rad/s
    np.testing.assert_allclose(right.get_ylim(), np.array(ax.get_ylim()) * k, rtol=1e-9)
    (leg,) = fig.legends
    labels = [t.get_text() for t in leg.get_texts()]
    assert "total (analytic)" in labels and all(t.key in " ".join(labels) for t in b.terms)
    grades = [x for x in labels if " grade: gyroscope drift " in x]
    assert grades and all(GRADES_SOURCE in x for x in grades)
    # below the axes, inside the figure
    fb, lb, ab = fig.bbox, leg.get_window_extent(), ax.get_window_extent()
    assert fb.x0 <= lb.x0 and lb.x1 <= fb.x1 and fb.y0 <= lb.y0 and lb.y1 <= ab.y0
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    for handle, label in zip(leg.legend_handles, labels):
        if isinstance(handle, Patch):
            assert handle.get_alpha() >= 0.3, label
        else:
            assert isinstance(handle, Line2D) and handle.get_linewidth() + handle.get_markersize() > 0, label
            drawn = next(ln for ln in ax.get_lines() if ln.get_color() == handle.get_color()
                         and ln.get_linestyle() == handle.get_linestyle())
            x, y = drawn.get_data()
            inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
            assert inside.any() or "below the plotted range" in label, label


def test_every_report_template_is_package_data():
    """pyproject's package-data ships every template: report.md was left out ('report/templates/*.html' only), so
    an installed (non-editable) errbudget could not write report.md."""
    import fnmatch
    import tomllib

    root = Path(__file__).resolve().parents[1]
    patterns = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["errbudget"]
    templates = sorted((root / "errbudget" / "report" / "templates").iterdir())
    assert {p.name for p in templates} >= {"base.html", "report.html", "report.md", "paper.html"}
    for p in templates:
        rel = p.relative_to(root / "errbudget").as_posix()
        assert any(fnmatch.fnmatch(rel, pat) for pat in patterns), rel


# ------------------------------------------------------------------ what --force may delete (issue 24, S3)
def _tree(d):
    """Every path under ``d`` (relative, '/' for directories) with the bytes of each file."""
    return {str(p.relative_to(d)) + ("/" if p.is_dir() else ""): (None if p.is_dir() else p.read_bytes())
            for p in sorted(Path(d).rglob("*"))}


def _leftovers(root):
    """Temporary names of errbudget's writers left anywhere under ``root``."""
    return sorted(str(p) for p in Path(root).rglob(".*") if p.name.endswith((".part", ".old", ".probe")))


@pytest.fixture
def no_work(monkeypatch):
    """The report's assessment replaced by one that fails the test: a refusal must come before the work."""
    import errbudget.experiments.assessment as am

    def never(*a, **k):
        raise AssertionError("the assessment ran although --out is refused")

    monkeypatch.setattr(am, "assess", never)


def test_force_refuses_a_directory_errbudget_did_not_write(tmp_path, no_work):
    """``report --force`` replaced a directory holding thesis.tex and sub/results.csv: both were deleted."""
    d = tmp_path / "thesis"
    (d / "sub").mkdir(parents=True)
    (d / "thesis.tex").write_text("\\documentclass{article}")
    (d / "sub" / "results.csv").write_text("1,2\n")
    before = _tree(d)
    r = CliRunner().invoke(main, ["report", "--out", str(d), "--force", "--no-optimise"])
    assert r.exit_code == 2 and r.output.count("\n") == 1, r.output
    assert r.output.startswith(f"Error: option --out: {d} holds files errbudget did not write: 'sub/', "
                               "'thesis.tex' (it has no errbudget report marker .errbudget-report)"), r.output
    assert _tree(d) == before and _leftovers(tmp_path) == []


def test_force_replaces_a_previous_report_whole_and_nothing_else(tmp_path):
    """A report directory is replaced whole (a file of the previous report that the new one does not write is
    gone); a previous report to which anything was added, or whose files were replaced by a link or a directory,
    is refused as a foreign directory is. An empty directory needs no --force."""
    from errbudget.report.assessment import REPORT_MARKER, report_marker

    d = tmp_path / "r"
    d.mkdir()
    r = CliRunner().invoke(main, ["report", "--out", str(d), "--no-optimise"])  # empty: no --force needed
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in d.iterdir())
    assert REPORT_MARKER in names and report_marker(d) == [n for n in names if n != REPORT_MARKER]
    assert ", ".join(f"{d}/{n}" for n in names if n != REPORT_MARKER) in r.output  # the marker is not listed
    # a previous report with a figure the next one does not draw (as one that compared estimators had)
    (d / "estimators.png").write_bytes(b"old figure")
    marker = json.loads((d / REPORT_MARKER).read_text())
    marker["files"] = sorted(marker["files"] + ["estimators.png"])
    (d / REPORT_MARKER).write_text(json.dumps(marker))
    (d / "index.html").write_text("old page")
    r = CliRunner().invoke(main, ["report", "--out", str(d), "--force", "--no-optimise"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in d.iterdir()) == names  # estimators.png gone, every new file there
    assert (d / "index.html").read_text().startswith("<!-- made by errbudget")
    assert _leftovers(tmp_path) == []
    report = _tree(d)
    (tmp_path / "elsewhere.html").write_text("a page of someone else's")
    for name, make in (("notes.txt", lambda p: p.write_text("mine")),
                       ("index.html", lambda p: (p.unlink(), p.symlink_to(tmp_path / "elsewhere.html"))),
                       ("report.md", lambda p: (p.unlink(), p.mkdir()))):
        make(d / name)
        changed = _tree(d)
        r = CliRunner().invoke(main, ["report", "--out", str(d), "--force", "--no-optimise"])
        assert r.exit_code == 2 and f"holds files errbudget did not write: '{name}" in r.output, r.output
        assert "does not list them as errbudget's" in r.output
        assert _tree(d) == changed
        p = d / name
        (p.rmdir() if p.is_dir() and not p.is_symlink() else p.unlink())
        if name != "notes.txt":
            p.write_bytes(report[name])
    assert _tree(d) == report


@pytest.mark.parametrize("out, force", [(".", True), (".", False), ("..", True), ("sub/..", True)])
def test_out_the_current_directory_or_a_parent_is_refused_cleanly(tmp_path, monkeypatch, no_work, out, force):
    """``--out . --force`` failed and left an empty ``..<random>.old`` directory in the current directory."""
    cwd = tmp_path / "w"
    (cwd / "sub").mkdir(parents=True)
    if out == "." and force:
        (cwd / "data.txt").write_text("mine")
    monkeypatch.chdir(cwd)
    before = _tree(tmp_path)
    r = CliRunner().invoke(main, ["report", "--out", out, "--no-optimise"] + (["--force"] if force else []))
    assert r.exit_code == 2 and r.output.count("\n") == 1, r.output
    assert r.output.startswith(f"Error: option --out: '{out}' is the current directory or one of its parents")
    assert _tree(tmp_path) == before and _leftovers(tmp_path) == []


def test_atomic_dir_names_its_temporary_directories_after_the_absolute_path(tmp_path, monkeypatch):
    from errbudget._io import atomic_dir

    monkeypatch.chdir(tmp_path)
    (tmp_path / "a").mkdir()
    with atomic_dir("a/../b") as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".b.") and tmp.name.endswith(".part")
        (tmp / "f").write_text("x")
    assert (tmp_path / "b" / "f").read_text() == "x" and _leftovers(tmp_path) == []
    with pytest.raises(ValueError, match="^path: '/' is the root directory"):
        with atomic_dir("/"):
            raise AssertionError("not reached")


def test_atomic_dir_whose_final_rename_fails_keeps_the_previous_directory(tmp_path, monkeypatch):
    """The previous directory is moved aside before the new one is renamed into place: when that rename failed,
    the previous one stayed in the hidden ``.<name>.<random>.old`` directory (nothing at ``path``)."""
    import errbudget._io as io_

    d = tmp_path / "r"
    d.mkdir()
    (d / "old.txt").write_text("previous")
    real = os.replace
    calls = []

    def fail_second(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(io_.os, "replace", fail_second)
    with pytest.raises(OSError, match="No space left"):
        with io_.atomic_dir(d) as tmp:
            (tmp / "new.txt").write_text("new")
    monkeypatch.setattr(io_.os, "replace", real)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"] and (d / "old.txt").read_text() == "previous"
    assert [p.name for p in d.iterdir()] == ["old.txt"]


def test_paper_writers_overwrite_only_their_own_files(tmp_path, small):
    """``errbudget paper ... --force`` writes named files (check_outputs, atomic_write): the other files of the
    directory are kept."""
    out = tmp_path / "p"
    (out / "sub").mkdir(parents=True)
    (out / "thesis.tex").write_text("mine")
    (out / "sub" / "results.csv").write_text("1,2\n")
    (out / "fig3b.md").write_text("an old fig3b.md")
    paths = rp.write_fig3b(small["fig3b"], out, command=CMD, overwrite=True)
    assert sorted(p.name for p in paths) == ["fig3b.csv", "fig3b.md", "fig3b.png"]
    assert (out / "thesis.tex").read_text() == "mine" and (out / "sub" / "results.csv").read_text() == "1,2\n"
    assert (out / "fig3b.md").read_text().startswith("<!-- made by errbudget")
    assert sorted(p.name for p in out.iterdir()) == ["fig3b.csv", "fig3b.md", "fig3b.png", "sub", "thesis.tex"]
