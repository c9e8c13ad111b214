"""One home each (issue 25, item 4): the run's defaults, the TOML writer, the parser without workflows,
the run files, the engine, the atomic writer."""
from __future__ import annotations

import ast
import inspect
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import errbudget

ROOT = Path(errbudget.__file__).resolve().parent


# ----------------------------------------------------------------------------- the TOML writer
def test_toml_document_round_trips_every_value_type():
    from errbudget.config.toml import toml_document

    doc = {"array": {"layout": "elements", "positions": [[0.1, -0.0, 1e-300], [1.0, 2.5e17, -3.25]],
                     "sensor": [0, 1], "nonlinear": True},
           "sensors": {"noise_density": "25 µg/√Hz \"quoted\" \\ back", "drift_per_day": 5.9e-07,
                       "bias_instability": {"size": "15 ug", "tau_min": "1 s"}, "flag": False},
           "run": {"duration": 2000.0, "dt": 0.25, "seed": 2**62, "estimator": "rotated"},
           "odd key": {"a-b": 1, "with space": 2.0}}
    text = toml_document(doc, comments=["errbudget: a comment", "  indented"])
    assert text.startswith("# errbudget: a comment\n#   indented\n[array]\n") and text.endswith("\n")
    assert tomllib.loads(text) == doc
    for a, b in zip(tomllib.loads(text)["array"]["positions"][0], doc["array"]["positions"][0]):
        assert np.float64(a).tobytes() == np.float64(b).tobytes()  # bit for bit, the sign of -0.0 too


def test_toml_document_refuses_what_it_cannot_write():
    from errbudget.config.toml import toml_document

    with pytest.raises(ValueError, match="comments"):
        toml_document({"run": {}}, comments=["two\nlines"])
    with pytest.raises(TypeError, match=r"\[run\]"):
        toml_document({"run": 1})
    with pytest.raises(TypeError, match="key"):
        toml_document({"run": {1: 2}})


def test_a_configuration_written_by_the_writer_reads_back_as_itself(tmp_path):
    from errbudget.config import config_from_dict, load_config
    from errbudget.config.toml import toml_document

    cfg = config_from_dict({"array": {"layout": "cube", "radius": "5 cm"},
                            "sensors": {"noise_density": "25 ug/sqrt(Hz)", "drift_per_day": 1e-6},
                            "motion": {"kind": "constant", "omega": [0.1, 0.2, 0.3]}},
                           overrides={"duration": 10.0, "seed": 7})
    path = tmp_path / "c.toml"
    path.write_text(toml_document(cfg.document()), encoding="utf-8")
    back = load_config(path)
    assert back.document() == cfg.document()
    assert back.run == cfg.run and back.describe() == cfg.describe()
    assert np.array_equal(back.array.positions, cfg.array.positions)


def test_a_design_file_reads_back_as_its_array(tmp_path):
    """``errbudget design`` writes with 12 significant digits (``float_format='.12g'``): the parser reads the
    array to that precision, integers written for whole floats included."""
    from errbudget.config import load_config
    from errbudget.config.toml import toml_document
    from errbudget.model.geometry import Array

    arr = Array.cube(0.7)
    tables = {"array": {"layout": "elements", "positions": arr.positions.tolist(),
                        "directions": arr.directions.tolist(), "sensor": [int(s) for s in arr.sensor]}}
    path = tmp_path / "design.toml"
    path.write_text(toml_document(tables, ["errbudget design"], float_format=".12g"), encoding="utf-8")
    back = load_config(path).array
    np.testing.assert_allclose(back.positions, arr.positions, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(back.directions, arr.directions, rtol=1e-11, atol=1e-12)
    assert np.array_equal(back.sensor, arr.sensor)


# ----------------------------------------------------------------------------- the run's defaults
def _defaults(func, names):
    params = inspect.signature(func).parameters
    return {n: params[n].default for n in names}


def test_the_run_defaults_table_is_the_defaults_of_the_api_and_the_config():
    from errbudget.analysis.simulation import iter_simulate, simulate, simulate_to_file
    from errbudget.config import CONFIG_KEYS, load_config
    from errbudget.experiments.assessment import assess
    from errbudget.runspec import RUN_DEFAULTS, RUN_KEYS, RunSpec

    assert RUN_KEYS == ("duration", "dt", "estimator", "prior", "seed")
    for func in (simulate, iter_simulate, simulate_to_file, assess):
        assert _defaults(func, RUN_KEYS) == RUN_DEFAULTS, func.__name__
    run_keys = {k.key: k.default for k in CONFIG_KEYS["run"]}
    assert {k: run_keys[k] for k in RUN_KEYS} == RUN_DEFAULTS
    spec = RunSpec(None, None)
    assert spec.settings() == RUN_DEFAULTS
    cfg = load_config(None)
    assert {k: cfg.run[k] for k in RUN_KEYS} == RUN_DEFAULTS
    assert cfg.spec.settings() == RUN_DEFAULTS and cfg.spec.array is cfg.array and cfg.spec.errors is cfg.errors


def test_the_check_of_the_defaults_can_fail():
    """A signature whose default differs from the table is seen."""
    from errbudget.runspec import RUN_DEFAULTS, RUN_KEYS

    def other(array, motion, errors=None, duration=2000.0, dt=0.5, estimator="rotated", prior="self", seed=0):
        """A synthetic run function with another dt."""

    assert _defaults(other, RUN_KEYS) != RUN_DEFAULTS


def test_a_run_spec_runs_as_simulate_with_its_fields():
    from errbudget.analysis.simulation import simulate
    from errbudget.config import config_from_dict

    cfg = config_from_dict({"run": {"duration": 5.0, "seed": 4}})
    a = simulate(**cfg.spec.kwargs())
    b = cfg.simulate()
    assert np.array_equal(a.omega_hat, b.omega_hat)
    with pytest.raises(AttributeError):
        cfg.spec.dt = 1.0  # frozen


# ----------------------------------------------------------------------------- the parser without workflows
_WORKFLOW_LAYERS = ("errbudget.experiments", "errbudget.report")


def _config_imports(module, source):
    """Every errbudget module imported by a module of the package errbudget.config (``module``), with its line."""
    base = module.split(".") if module == "errbudget.config" else module.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                target = ".".join(base[: len(base) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out += [(f"{target}.{a.name}", node.lineno) for a in node.names]
    return [(t, line) for t, line in out if t.startswith("errbudget")]


def workflow_imports(module, source):
    """The imports of ``module`` that reach the experiments or the report: list of (target, line)."""
    return [(t, line) for t, line in _config_imports(module, source)
            if any(t == w or t.startswith(w + ".") for w in _WORKFLOW_LAYERS)]


def test_the_config_imports_nothing_of_the_experiments_or_the_report():
    bad = []
    paths = sorted((ROOT / "config").glob("*.py"))
    assert {"__init__.py", "keys.py", "toml.py"} <= {p.name for p in paths}  # the package is where it is checked
    for path in paths:
        name = "errbudget.config" + ("" if path.stem == "__init__" else f".{path.stem}")
        bad += [f"{path.name}:{line}: {t}" for t, line in workflow_imports(name, path.read_text())]
    assert not bad, "\n".join(bad)


def test_the_workflow_import_check_catches_a_violation():
    src = ("def f():\n    from ..experiments.assessment import assess\n    from ..report import provenance\n"
           "    from .keys import CONFIG_KEYS\n    import errbudget.report.paper\n")
    assert [t for t, _ in workflow_imports("errbudget.config", src)] == [
        "errbudget.experiments.assessment.assess", "errbudget.report.provenance", "errbudget.report.paper"]
    assert [t for t, _ in workflow_imports("errbudget.config.keys", "from ..report.paper import x\n")] == [
        "errbudget.report.paper.x"]


def test_reading_a_configuration_loads_no_workflow():
    """Parsing and writing a configuration's document load no module of the experiments, the report or the
    workflows (``import errbudget`` loads the report package's empty ``__init__`` only)."""
    code = ("import sys\nfrom errbudget.config import load_config\nload_config(None).document()\n"
            "print([m for m in sys.modules if m.startswith(('errbudget.experiments', 'errbudget.report.', "
            "'errbudget.workflows'))])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# ----------------------------------------------------------------------------- one home, old names kept
def test_the_old_import_paths_give_the_new_homes():
    from errbudget import results, sweeps
    from errbudget.analysis import runfiles, simulation
    from errbudget.experiments import engine, sweep_tasks

    assert results.load is runfiles.load and results.metadata_of is runfiles.metadata_of
    assert simulation.check_result_path is runfiles.check_result_path
    assert simulation._NetCDFWriter is runfiles.NetCDFWriter and simulation.NC_VARIABLES is runfiles.NC_VARIABLES
    for name in ("PlanBatch", "run_plans", "local_cluster", "UnsecuredSchedulerWarning", "WORKER_ENV",
                 "CONNECT_TIMEOUT"):
        assert getattr(sweeps, name) is getattr(engine, name), name
    assert sweeps.TASKS is sweep_tasks.TASKS and sweeps.Output is sweep_tasks.Output


def test_the_parts_of_a_sweep_go_through_the_io_writer(tmp_path, monkeypatch):
    """sweeps' part writer is _io.replace_text (one home for the rename), which leaves the file whole and no
    temporary file."""
    from errbudget import _io, sweeps

    calls = []
    real = _io.replace_text
    monkeypatch.setattr(sweeps, "replace_text", lambda path, text: calls.append(path.name) or real(path, text))
    sweeps._atomic_text(tmp_path / "p0000001.json", json.dumps({"index": 1}))
    sweeps._atomic_text(tmp_path / "p0000001.json", json.dumps({"index": 2}))  # replaced
    assert calls == ["p0000001.json"] * 2
    assert json.loads((tmp_path / "p0000001.json").read_text()) == {"index": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p0000001.json"]  # no temporary file left


def test_no_module_writes_by_rename_outside_io():
    """The rename that makes a write atomic (os.replace / os.rename) is _io's, but for the compiled cache's
    own (analysis/compiled.py, which must also replace a symbolic link safely)."""
    allowed = {"_io.py", "compiled.py"}
    bad = []
    for path in ROOT.rglob("*.py"):
        if path.name in allowed:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr in ("replace", "rename")
                    and isinstance(node.value, ast.Name) and node.value.id == "os"):
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not bad, bad
