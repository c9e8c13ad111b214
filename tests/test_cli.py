"""The ``errbudget`` command and its TOML configuration (errbudget.cli, errbudget.config)."""
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import errbudget as eb
from errbudget.cli import main
from errbudget.config import load_config
from errbudget.model.motion import SampledTrajectory

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"

FULL_CONFIG = """
[array]
layout = "tetrahedron"
radius = 0.5

[motion]
kind = "random"
w = 2.0
timescale = 20.0
seed = 3

[sensors]
resolution = 1.0e-4
drift_per_day = 2.0e-6
walk = 1.0e-8
drift_direction = "random"
position_error = 1.0e-4
misalignment = 1.0e-5
specific_force = [0.0, 0.0, 9.81]
gravity = [0.0, -9.81, 0.0]

[run]
duration = 30.0
dt = 0.5
estimator = "nullspace"
prior = "gyro"
gyro_noise = 0.01
seed = 7
chunk = 16
"""


def write(tmp_path, text, name="run.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def assert_same_errors(a, b):
    # field by field: SensorErrors/BiasDrift hold arrays, so their dataclass == raises
    assert a.noise == b.noise
    assert (a.bias.rate, a.bias.walk, a.bias.direction) == (b.bias.rate, b.bias.walk, b.bias.direction)
    assert np.array_equal(a.bias.axis, b.bias.axis)
    assert (a.position_error, a.misalignment) == (b.position_error, b.misalignment)
    assert np.array_equal(a.specific_force if a.specific_force is not None else np.zeros(3),
                          b.specific_force if b.specific_force is not None else np.zeros(3))


def run(args, **kw):
    return CliRunner().invoke(main, args, catch_exceptions=False, **kw)


def error_lines(result):
    return [line for line in result.output.splitlines() if line.strip()]


@pytest.mark.parametrize("ext", ["npz", "nc"])
def test_simulate_draws_its_progress_bar_on_stderr(tmp_path, ext):
    """The bar over the run's samples is the command's (the simulator takes a callback): on stderr, to the end."""
    res = run(["simulate", "--duration", "50", "--out", str(tmp_path / f"r.{ext}")])
    assert res.exit_code == 0, res.output
    assert "simulate: 100%" in res.stderr and "200/200" in res.stderr
    assert "simulate:" not in run(["simulate", "--duration", "50", "--no-progress", "--out",
                                   str(tmp_path / f"q.{ext}")]).stderr


def test_simulate_defaults_writes_npz(tmp_path):
    out = tmp_path / "r.npz"
    res = run(["simulate", "--duration", "50", "--no-progress", "--out", str(out)])
    assert res.exit_code == 0, res.output
    with np.load(out) as f:
        assert {"t", "omega", "omega_hat", "alpha", "alpha_hat"} <= set(f.files)
        assert f["t"].shape == (200,)
        for key in ("omega", "omega_hat", "alpha", "alpha_hat"):
            assert f[key].shape == (200, 3)
        assert np.allclose(f["omega"], np.ones(3) / np.sqrt(3))
        assert f["t"][-1] == pytest.approx(49.75)
    assert "samples:     200" in res.output
    assert "paper(l=1 m)" in res.output
    assert str(out) in res.output


def test_simulate_output_format_follows_the_extension(tmp_path):
    """--out run.csv used to write run.csv.npz silently; an unknown extension is refused before the run."""
    out = tmp_path / "sub" / "run.csv"
    res = run(["simulate", "--duration", "5", "--out", str(out), "--seed", "1", "--estimator", "naive"])
    assert res.exit_code == 0, res.output
    assert out.exists() and not (tmp_path / "sub" / "run.csv.npz").exists()
    lines = out.read_text().splitlines()
    meta = [ln for ln in lines if ln.startswith("# ")]
    assert any(ln.startswith("# made_by: \"errbudget ") for ln in meta)
    assert any(ln.startswith("# command: \"errbudget simulate") for ln in meta)
    assert meta[-1][2:].split(",")[:4] == ["t_s", "omega_x", "omega_y", "omega_z"]
    data = np.loadtxt(out, delimiter=",")
    assert data.shape == (20, 13) and data[-1, 0] == pytest.approx(4.75)
    assert "estimator naive" in res.output and "seed 1" in res.output and str(out) in res.output
    for bad in ("run", "run.zarr", "run.txt"):
        res = CliRunner().invoke(main, ["simulate", "--duration", "5", "--out", str(tmp_path / bad)])
        assert res.exit_code == 2 and "option --out" in res.output, res.output
        assert not (tmp_path / bad).exists() and not (tmp_path / (bad + ".npz")).exists()


def test_python_dash_m_errbudget():
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "errbudget", "--version"], capture_output=True, text=True)
    assert res.returncode == 0 and res.stdout.startswith("errbudget, version " + eb.__version__)


def test_api_and_cli_default_to_the_same_prior(tmp_path):
    """The API's simulate defaulted to prior 'true' while the CLI used 'self': the same run gave different numbers."""
    import inspect

    assert inspect.signature(eb.simulate).parameters["prior"].default == load_config(None).run["prior"] == "self"
    out = tmp_path / "r.npz"
    assert run(["simulate", "--duration", "20", "--no-progress", "--out", str(out)]).exit_code == 0
    cfg = load_config(None, overrides={"duration": 20.0})
    r = eb.simulate(cfg.array, cfg.motion, cfg.errors, duration=20.0, dt=cfg.run["dt"], seed=cfg.run["seed"])
    with np.load(out) as f:
        np.testing.assert_array_equal(f["omega_hat"], r.omega_hat)


def test_no_config_is_the_paper():
    cfg = load_config(None)
    assert cfg.array.n_sensors == 4 and cfg.array.n_elements == 12
    assert np.array_equal(cfg.array.positions, eb.Array.paper(1.0).positions)
    assert isinstance(cfg.motion, eb.ConstantRotation)
    assert np.array_equal(cfg.motion.omega, eb.ConstantRotation.paper(1.0).omega)
    assert_same_errors(cfg.errors, eb.SensorErrors.paper())
    assert cfg.run == {"duration": 2000.0, "dt": 0.25, "estimator": "rotated", "prior": "self", "seed": 0,
                       "chunk": 32768}


def test_example_config_is_the_paper():
    cfg, ref = load_config(EXAMPLE), load_config(None)
    assert np.array_equal(cfg.array.design, ref.array.design)
    assert np.array_equal(cfg.motion.omega, ref.motion.omega)
    assert_same_errors(cfg.errors, ref.errors)
    assert cfg.run == ref.run


def test_full_config_parsed(tmp_path):
    cfg = load_config(write(tmp_path, FULL_CONFIG))
    assert cfg.array.n_sensors == 4 and cfg.array.n_elements == 12
    assert np.allclose(np.linalg.norm(cfg.array.sensor_positions, axis=1), 0.5)
    assert isinstance(cfg.motion, eb.RandomRotation)
    assert cfg.motion.magnitude == 2.0 and cfg.motion.timescale == 20.0
    e = cfg.errors
    assert e.noise == 1.0e-4 / np.sqrt(3)
    assert e.bias.rate == 2.0e-6 / 86400
    assert e.bias.walk == 1.0e-8 and e.bias.direction == "random"
    assert e.position_error == 1.0e-4 and e.misalignment == 1.0e-5
    assert np.array_equal(e.specific_force, [0.0, 0.0, 9.81])
    assert np.array_equal(e.gravity, [0.0, -9.81, 0.0])
    r = cfg.run
    assert (r["duration"], r["dt"], r["estimator"], r["seed"], r["chunk"]) == (30.0, 0.5, "nullspace", 7, 16)
    assert isinstance(r["prior"], eb.GyroPrior) and r["prior"].sigma == 0.01
    res = cfg.simulate()
    assert res.omega_hat.shape == (60, 3)


@pytest.mark.parametrize("array, n_sensors, n_elements, mode", [
    ('layout = "octahedron"', 6, 18, "full"),
    ('layout = "cube"\nradius = 2.0', 8, 24, "full"),
    ('layout = "nine_single_axis"\nl = 0.3', 4, 9, "offdiag"),
    ('layout = "triads"\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]', 4, 12, "full"),
])
def test_layouts(tmp_path, array, n_sensors, n_elements, mode):
    cfg = load_config(write(tmp_path, f"[array]\n{array}\n"))
    assert (cfg.array.n_sensors, cfg.array.n_elements, cfg.array.mode) == (n_sensors, n_elements, mode)


def test_elements_and_file_layouts(tmp_path):
    ref = eb.Array.paper(0.5)
    d = ref.to_dict()
    rows = lambda m: "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in m) + "]"
    text = (f'[array]\nlayout = "elements"\npositions = {rows(d["positions"])}\n'
            f'directions = {rows(d["directions"])}\nsensor = {d["sensor"]}\n')
    cfg = load_config(write(tmp_path, text))
    assert np.array_equal(cfg.array.design, ref.design) and cfg.array.n_sensors == 4
    import json

    (tmp_path / "arr.json").write_text(json.dumps(d))
    cfg = load_config(write(tmp_path, '[array]\nlayout = "file"\nfile = "arr.json"\n'))
    assert np.array_equal(cfg.array.design, ref.design) and cfg.array.name == d["name"]


def test_motion_kinds(tmp_path):
    cfg = load_config(write(tmp_path, "[motion]\nomega = [0.1, 0.2, 0.3]\n"))
    assert np.array_equal(cfg.motion.omega, [0.1, 0.2, 0.3])
    cfg = load_config(write(tmp_path, "[motion]\nw = 5.0\n"))
    assert np.array_equal(cfg.motion.omega, eb.ConstantRotation.paper(5.0).omega)
    cfg = load_config(write(tmp_path, '[motion]\nkind = "paper"\nw = 0.5\nspan = 4000.0\n'))
    assert isinstance(cfg.motion, SampledTrajectory)
    assert cfg.motion.duration == 4000.0 and cfg.motion.magnitude == 0.5


def test_noise_and_no_drift(tmp_path):
    cfg = load_config(write(tmp_path, "[sensors]\nnoise = 4.39e-5\ndrift_per_day = 0\n"))
    assert cfg.errors.noise == 4.39e-5 and cfg.errors.bias is None


@pytest.mark.parametrize("text, expected", [
    ("[array]\nhexagon = 1\n", "config [array] hexagon: unknown key"),
    ("[array]\nlayout = \"hexagon\"\n", "config [array] layout: expected one of"),
    ("[motion]\nkind = \"spin\"\n", "config [motion] kind: expected one of"),
    ("[wobble]\nx = 1\n", "config [wobble]: unknown section"),
    ("[run]\nspeed = 2\n", "config [run] speed: unknown key"),
    ("[array]\nradius = 2.0\n", "config [array] radius: not used by layout 'paper'"),
    ("[sensors]\nresolution = 1e-4\nnoise = 1e-4\n", "config [sensors] noise: give either"),
    ("[run]\nseed = 1.5\n", "config [run] seed: expected an integer"),
    ("[run]\ndt = \"fast\"\n", "config [run] dt: expected a number"),
    ("[motion]\nkind = \"paper\"\nspan = 100.0\n", "config [run] duration: 2000 s"),
    ("[array]\nlayout = \"triads\"\npositions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n", "config [array]: the readings"),
])
def test_config_errors(tmp_path, text, expected):
    with pytest.raises(ValueError) as info:
        load_config(write(tmp_path, text))
    assert expected in str(info.value)


def test_cli_unknown_key_and_layout(tmp_path):
    res = run(["simulate", str(write(tmp_path, "[array]\nhexagon = 1\n")), "--no-progress"])
    assert res.exit_code == 2
    assert "hexagon" in res.output and "unknown key" in res.output
    assert "Traceback" not in res.output
    res = run(["simulate", str(write(tmp_path, '[array]\nlayout = "hexagon"\n')), "--no-progress"])
    assert res.exit_code == 2
    assert "config [array] layout:" in res.output and "'hexagon'" in res.output


def test_cli_invalid_dt_is_one_line(tmp_path):
    res = run(["simulate", str(write(tmp_path, "[run]\ndt = -1\n")), "--no-progress"])
    assert res.exit_code == 2
    lines = error_lines(res)
    assert len(lines) == 1, res.output
    assert lines[0].startswith("Error: ") and "dt" in lines[0]
    res = run(["simulate", "--dt", "-1", "--no-progress"])
    assert res.exit_code == 2 and error_lines(res) == ["Error: option --dt: expected a value > 0 s, got -1.0"]


def test_cli_library_error_is_one_line(tmp_path):
    # |omega| = 0: the library refuses the self-contained prior (ValueError from simulate)
    res = run(["simulate", str(write(tmp_path, "[motion]\nomega = [0, 0, 0]\n")), "--duration", "1"])
    assert res.exit_code == 2
    lines = error_lines(res)
    assert len(lines) == 1 and lines[0].startswith("Error: ") and "|omega| = 0" in lines[0]


def test_cli_override_checked_against_motion(tmp_path):
    path = write(tmp_path, '[motion]\nkind = "paper"\nspan = 10.0\n')
    assert run(["simulate", str(path), "--duration", "5", "--no-progress",
                "--out", str(tmp_path / "x.npz")]).exit_code == 0
    res = run(["simulate", str(path), "--duration", "50", "--no-progress"])
    assert res.exit_code == 2 and "option --duration" in res.output


def test_paper_scaling_command(tmp_path):
    out = tmp_path / "paper"
    res = run(["paper", "scaling", "--duration", "200", "--out", str(out)])
    assert res.exit_code == 0, res.output
    table = np.loadtxt(out / "scaling.txt")
    assert table.shape == (3, 3)
    np.testing.assert_array_equal(table[:, 0], [0.05, 0.5, 5.0])
    # the scaling law: mean error x l x w / resolution is about constant (0.96, tests/test_simulate.py)
    assert np.all((table[:, 2] > 0.8) & (table[:, 2] < 1.2))


def test_version():
    res = run(["--version"])
    assert res.exit_code == 0 and eb.__version__ in res.output


def test_budget_command():
    res = run(["budget", "--duration", "86400"])
    assert res.exit_code == 0, res.output
    assert "white noise" in res.output and "bias drift" in res.output
    b = eb.budget(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0).omega, eb.SensorErrors.paper(), duration=86400)
    assert f"{b.total_rms:.3e}" in res.output
    res = run(["budget", "--markdown", "--duration", "-1"])
    assert res.exit_code == 2 and "duration" in res.output


# ------------------------------------------------------------------------ the datasheet's minimum, at the edge
CUBE = EXAMPLE.parent / "datasheet_cube.toml"


def _sheet(errors, rates=(1.0,), dt=0.01):
    return eb.allan_budget(eb.Array.cube(0.025 * 3**0.5), errors, rates=list(rates), dt=dt).datasheet()


def test_a_flat_floor_to_the_end_of_the_search_is_no_minimum():
    """The worked example (flicker flat 1..1e7 s, searched to 1e6 s): the curve's lowest point (4.5e5 s) is the
    fitted flicker's ripple, a few 1e-5 below the rest of a plateau; the datasheet calls it a floor and says from
    where it is flat, not 'minimum ... at tau = 4.467e+05 s'."""
    from errbudget.analysis.allan_budget import MINIMUM_RISE

    r = CliRunner().invoke(main, ["datasheet", str(CUBE)])
    assert r.exit_code == 0, r.output
    assert "minimum of the Allan deviation" not in r.output and "4.467e+05" not in r.output
    assert "floor of the Allan deviation" in r.output and "no minimum in that range" in r.output
    cfg = load_config(CUBE)
    ds = eb.allan_budget(cfg.array, cfg.errors, cfg.motion.sample([0.0])[0][0], dt=cfg.run["dt"]).datasheet()
    assert ds.minimum_at_edge and ds.minimum_kind == "floor"
    b = eb.allan_budget(cfg.array, cfg.errors, cfg.motion.sample([0.0])[0][0], dt=cfg.run["dt"])
    tot = np.sqrt(b.avar(ds.taus, which="axis", envelope=True)[0])  # as the datasheet reads a periodic term
    at = np.searchsorted(ds.taus, ds.floor_from)
    # flat within 10 % from floor_from on, and not just before it (the white noise still above the floor there)
    assert np.all(tot[at:] <= (1 + MINIMUM_RISE) * ds.sigma_min) and tot[at - 1] > (1 + MINIMUM_RISE) * ds.sigma_min
    assert f"from tau = {ds.floor_from:.4g} s" in r.output


def test_a_curve_that_still_falls_gives_an_upper_bound_and_a_true_minimum_its_tau():
    noise = "24 ug/sqrt(Hz)"
    white = _sheet(eb.SensorErrors(noise_density=noise))
    assert white.minimum_kind == "falling" and white.tau_min == white.taus[-1]
    # the default flat range (1..1e5 s): the fitted flicker rolls off past 1e5 s, the curve still falls at 1e6 s
    rolled = _sheet(eb.SensorErrors(noise_density=noise, bias_instability="15 ug"))
    assert rolled.minimum_kind == "falling" and rolled.minimum_at_edge
    # a drift turns the curve up: a minimum, the curve 10 % above it later within the search
    ramp = _sheet(eb.SensorErrors(noise_density=noise, bias=eb.BiasDrift("1 ug/day")))
    assert ramp.minimum_kind == "minimum" and not ramp.minimum_at_edge and ramp.floor_from is None
    assert ramp.tau_min < ramp.taus[-1] / 10
    from errbudget.report.datasheet import minimum_rows

    assert minimum_rows(white)[0][0] == "lowest Allan deviation searched" and "upper bound" in minimum_rows(white)[1][1]
    assert minimum_rows(ramp)[0] == ("minimum of the Allan deviation", minimum_rows(ramp)[0][1])
    assert f"at tau = {ramp.tau_min:.4g} s" in minimum_rows(ramp)[0][1]


# --------------------------------------------------------------------------------------------- help texts
def _commands(group=main, path=()):
    """(path, command) of every command under ``group``, the group itself first."""
    import click

    yield path, group
    if isinstance(group, click.Group):
        for name in sorted(group.commands):
            yield from _commands(group.commands[name], path + (name,))


def _listing(output):
    """The 'Commands:' section of a group's --help: name -> its text, continuation lines joined."""
    lines = output.split("Commands:\n", 1)[1].splitlines()
    entries, name = {}, None
    for line in lines:
        if not line.strip():
            break
        head = line[:2] == "  " and line[2] != " "
        if head:
            name, text = line.split(None, 1)
            entries[name] = text.strip()
        else:
            entries[name] += " " + line.strip()
    return entries


@pytest.mark.parametrize("path", [p for p, _ in _commands()], ids=lambda p: " ".join(("errbudget",) + p))
def test_every_help_text_is_whole(path):
    """Every command's --help: the listing of a group shows each subcommand's one-line summary whole (click cuts a
    docstring's first line at its first '. ', which turned 'Fig. 3a: ...' into 'Fig.', and shortens a long one
    with '...'); every option has a help text; no reStructuredText markup; --help exits 0."""
    import click

    cmd = dict(_commands())[path]
    r = CliRunner().invoke(main, list(path) + ["--help"], terminal_width=80)
    assert r.exit_code == 0, r.output
    assert "``" not in r.output and "..." not in r.output.replace("[ARGS]...", "").replace(">...", "")  # metavars
    for p in cmd.params:
        if isinstance(p, click.Option) and p.name != "help":
            assert p.help, f"{' '.join(path)} {p.opts[0]}: no help text"
    if isinstance(cmd, click.Group):
        listed = _listing(r.output)
        assert sorted(listed) == sorted(cmd.commands)
        for name, sub in cmd.commands.items():
            assert sub.short_help, f"{name}: no short_help (click would cut its docstring's first line)"
            assert listed[name] == " ".join(sub.short_help.split()), (name, listed[name])
            assert listed[name].endswith("."), (name, listed[name])


def test_design_help_states_the_units_of_sigma_and_w():
    r = CliRunner().invoke(main, ["design", "--help"], terminal_width=200)
    line = {ln.split()[0]: ln for ln in r.output.splitlines() if ln.strip().startswith("--")}
    assert "White noise per element, m/s^2" in line["--sigma"] and "in rad/s, m/s^2" not in line["--sigma"]
    assert "|omega|, rad/s" in line["--w"] and "in rad/s, rad/s" not in line["--w"]
    assert "single-axis elements (>= 9)" in line["--n"]


# ------------------------------------------------------------------------ config errors before heavy imports
HEAVY = ("errbudget.analysis.simulation", "errbudget.model.motion", "errbudget.analysis.linear_budget",
         "errbudget.analysis.allan_budget", "scipy.interpolate")


@pytest.mark.parametrize("text, message", [
    ("[run]\nduration = 100\ncolour = 3\n", "config [run] colour: unknown key"),
    ("[run\nduration = 1\n", "invalid TOML"),
    ('[motion]\nkind = "constant"\nw = "3 s"\n', "config [motion] w: expected a quantity of dimension"),
    ('[sensors]\nnoise_density = "25 ug"\n', "config [sensors] noise_density: expected a quantity"),
    ('[array]\nlayout = "cube"\nradius = "3 s"\n', "config [array] radius: expected a quantity"),
    ("[run]\ndt = -1.0\n", "config [run] dt: expected a value > 0"),
    ('[report]\nruns = 3\ncolour = 1\n[array]\nlayout = "nope"\n', "config [report] colour: unknown key"),
])
@pytest.mark.parametrize("command", ["simulate", "budget", "datasheet"])
def test_a_bad_config_is_told_before_the_heavy_imports(tmp_path, text, message, command):
    """A configuration's error (TOML, an unknown key in any section, a unit, a value) is the one-line error, exit 2,
    before the simulator, the motions (scipy.interpolate), the budgets are imported: it appears in about 0.3 s, not
    after them (measured in the report of the change; no timing is asserted here)."""
    import json
    import subprocess
    import sys

    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    code = ("import json, sys\nfrom click.testing import CliRunner\nfrom errbudget.cli import main\n"
            f"r = CliRunner().invoke(main, [{command!r}, {str(cfg)!r}])\n"
            f"print(json.dumps([r.exit_code, r.output, [m for m in {HEAVY!r} if m in sys.modules]]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path)
    code_, output, heavy = json.loads(out.stdout.strip().splitlines()[-1])
    assert code_ == 2 and output.startswith("Error: ") and output.count("\n") == 1 and message in output, output
    assert heavy == [], heavy


def test_the_configs_default_chunk_is_the_simulators():
    from errbudget.analysis.simulation import DEFAULT_CHUNK
    from errbudget.config import CONFIG_KEYS

    assert next(k.default for k in CONFIG_KEYS["run"] if k.key == "chunk") == DEFAULT_CHUNK
