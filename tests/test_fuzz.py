"""Property-based fuzzing of every public entry point (hypothesis), at the size of ``make test``.

The strategies, the classifier and the runner are in ``tests/fuzz_strategies.py``
(``benchmarks/fuzz.py`` is the large run). Every drawn input must end in a clean
result (every float finite), a ValueError/TypeError whose message starts with the
name of a parameter (or ``option --x`` / ``config [section] key``), or a documented
warning; never another exception, NaN/inf from accepted input, accepted non-finite
input, a timeout or memory blow-up, text on stderr or an undocumented warning.

Reproducible: hypothesis runs derandomized with no example database; each failure
message lists the reproducers (``import numpy as np, errbudget as eb, itertools,
math, tempfile; TMP = tempfile.mkdtemp()`` first). The calls run in one child process
(time limit per call, RLIMIT_AS, ``ERRBUDGET_MEMORY_LIMIT=256M``). The entries added since
the first hardening issue (``F.NEW_ENTRIES``: static errors, the unit noise processes, the
gyroscope, the filters, units, the report's numbers, damaged result files, the report with
hostile strings, the sweep's files) run at a few inputs each. Timings are never asserted.
"""
from __future__ import annotations

import math
import os
import sys
import warnings

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import fuzz_strategies as F  # noqa: E402

TOTAL = 870  #: inputs over all entry points (by their weights, at least 2 each; 700 before the Allan budget's 12)
#: the API added since the first hardening issue, each with its own entries (issue 24): name in errbudget -> entries
ISSUE24_API = {
    "SensorErrors": ["SensorErrors/static"],  # turn_on_bias, bias_repeatability
    "allan_budget": ["allan_budget/static", "AllanBudget/static", "GyroDatasheet/static"],
    "analysis.allan_budget.compare_with_run": ["compare_with_run"],
    "report.datasheet.datasheet_dict": ["datasheet_dict"],
    "model.noise.White": ["noise.White"], "model.noise.RandomWalkProcess": ["noise.RandomWalk"],
    "model.noise.Ramp": ["noise.Ramp"], "model.noise.QuantisationProcess": ["noise.Quantisation"],
    "model.noise.GaussMarkovProcess": ["noise.GaussMarkov"], "model.noise.Periodic": ["noise.Periodic"],
    "model.noise.Flicker": ["noise.Flicker"], "model.noise.gauss_markov_avar": ["noise.gauss_markov_avar"],
    "model.noise.avar_from_autocovariance": ["noise.avar_from_autocovariance"],
    "Gyroscope": ["Gyroscope.adev", "Gyroscope.stream", "Gyroscope.from_datasheet"],
    "estimation.protocol.FusedEstimator": ["simulate/fused", "FusedEstimator/HybridEstimator"],
    "estimation.protocol.IntegrateEstimator": ["simulate/fused", "FusedEstimator/HybridEstimator"],
    "estimation.protocol.HybridEstimator": ["simulate/hybrid", "FusedEstimator/HybridEstimator"],
    "estimation.fusion.steady_state": ["fusion.steady_state"], "budget": ["budget/fused"],
    "units.white_sigma": ["units.white_sigma/white_density"],
    "units.white_density": ["units.white_sigma/white_density"],
    "units.convert": ["units.convert"], "units.to_unit": ["units.to_unit"],
    "units.format_quantity": ["units.format_quantity/kind_of_unit"],
    "units.kind_of_unit": ["units.format_quantity/kind_of_unit"],
    "experiments.assessment.averaged": ["assessment.averaged/per_sample"],
    "experiments.assessment.per_sample": ["assessment.averaged/per_sample"],
    "experiments.assessment.assess": ["assessment.assess"],
    "analysis.frames.frame_covariance": ["frames.frame_covariance"], "optimal_frame": ["optimal_frame"],
    "results.load": ["load/damaged"], "results.metadata_of": ["metadata_of"],
    "results.load_config_of": ["load_config_of"], "workflows.report": ["report"],
    "sweeps.load_sweep": ["load_sweep/files"],
}
N_CLI = 10  #: CLI runs


@pytest.fixture(scope="module")
def records():
    return F.run_fuzz(F.allocate(TOTAL), derandomize=True)


def test_entry_points_covered():
    """At least 32 public entry points, each with a strategy (issue 9: 32 were fuzzed)."""
    assert len(F.ENTRIES) >= 32
    import errbudget as eb

    public = {n for n in eb.__all__ if callable(getattr(eb, n)) and not isinstance(getattr(eb, n), type(eb))
              and not (isinstance(getattr(eb, n), type) and issubclass(getattr(eb, n), Warning))}  # not inputs
    records_like = {"AllanDeviation", "Budget", "DirectionsResult", "Ensemble", "Fig3aResult", "Fig3bResult",
                    "Fig4Result", "Fig4Study", "SimulationResult", "StabilityRun"}  # result records, not inputs
    covered = {n.split(".")[0] for n in F.ENTRIES} | {"budget_text", "budget_markdown"}
    # experiments (fig3a, fig4, ...) are minutes long: the paper tests run them; a sweep starts a Dask cluster (its
    # input is load_sweep's, fuzzed; its engine's bad input is tests/test_sweep.py's)
    heavy = {"load_paper_omega", "sweep"}
    missing = public - covered - records_like - heavy
    assert not missing, f"public callables without a fuzz strategy: {sorted(missing)}"


def test_issue24_entry_points_covered():
    """Every entry point added since the first hardening issue exists in errbudget and has its entries; the CLI
    fuzz draws every command (paper's heavy studies but scaling aside; a sweep only refused before its cluster)."""
    import importlib

    import errbudget as eb

    for name, entries in ISSUE24_API.items():
        head, _, attr = name.rpartition(".")
        owner = importlib.import_module("errbudget." + head) if head else eb
        assert callable(getattr(owner, attr, None)), f"errbudget.{name} is gone: update ISSUE24_API"
        missing = [e for e in entries if e not in F.ENTRIES]
        assert not missing, f"{name}: no fuzz entries {missing}"
    from errbudget.cli import main

    drawn = {argv[0] for argv, *_ in F.cli_cases(400, derandomize=True) if argv and not argv[0].startswith("-")}
    assert set(main.commands) - drawn - {"bogus"} == set(), f"CLI commands never drawn: {set(main.commands) - drawn}"


def test_injection_detector():
    """The 'injection' class: a marker active in HTML (outside comments) or Markdown (outside comments and code
    spans) is found; escaped, commented or quoted as code it is not."""
    import pathlib
    import tempfile

    pl = [p for p in F.PAYLOADS if p[1] == "<img src=x onerror=alert(1)>"] + \
        [p for p in F.PAYLOADS if p[1].startswith("[click]") or p[1].startswith("onmouseover='")]
    with tempfile.TemporaryDirectory() as tmp:
        def found(name, text):
            path = pathlib.Path(tmp, name)
            path.write_text(text)
            return F.active_payloads([path], pl)

        assert found("a.html", "<p>x--!&gt;&lt;img src=x onerror=alert(1)&gt;</p>") == []
        assert found("b.html", "<!-- command: x --&gt; <img src=x onerror=alert(1)> -->") == []
        assert found("c.html", "<!-- command: x--!><img src=x onerror=alert(1)> -->")  # --!> ends the comment
        assert found("d.html", "<p>[click](javascript:alert(6))</p>") == []  # HTML renders no Markdown
        assert found("e.html", "<p>x' onmouseover='alert(5)' y='</p>") == []  # text, not an attribute
        assert found("f.html", "<a title='x' onmouseover='alert(5)' y=''>a</a>")
        assert found("g.md", "Made with `[click](javascript:alert(6))`.") == []
        assert found("h.md", "Made with [click](javascript:alert(6)).")
        assert found("i.md", "config: x--!><img src=x onerror=alert(1)>.toml")


@pytest.mark.parametrize("name", sorted(F.ENTRIES))
def test_fuzz_entry_point(records, name):
    mine = [r for r in records if r["entry"] == name]
    ran = [r for r in mine if r["cls"] not in ("skipped", "harness")]
    harness = [r["detail"] for r in mine if r["cls"] == "harness"]
    assert not harness, f"{name}: the strategy failed: {harness}"
    assert ran, f"{name}: no input was run ({len(mine)} skipped)"
    failures = F.format_failures(mine)
    assert not failures, (f"{name}: {sum(r['cls'] in F.FAIL_CLASSES for r in mine)} of {len(ran)} inputs failed "
                          f"(import numpy as np, errbudget as eb, itertools, math, tempfile; "
                          f"TMP = tempfile.mkdtemp()):\n" + "\n".join(failures))


def test_cli_runs():
    """``python -m errbudget ...`` with fuzzed options and configs: exit 0, or 2 with one ``Error:`` line."""
    bad = [r for r in F.run_cli_fuzz(N_CLI, derandomize=True) if r["cls"] != "ok"]
    assert not bad, "\n".join(f"[{r['cls']}] exit {r.get('exit')}: {r.get('detail', '')} "
                              f"{r.get('stderr', '').strip()[-400:]!r}\n    {r['repro']}" for r in bad)


# ------------------------------------------------- the classifier catches each class
def _probe_call(body, valid=True, target="_probe"):
    F.namespace()["_probe"] = body
    return F.make_call("probe", target, ["1.0"], {}, valid)


def _raise(exc):
    def f(x):
        raise exc
    return f


def test_classifier_clean_outcomes():
    assert F.execute(_probe_call(lambda x: np.ones(3) * x))["cls"] == "clean result"
    assert F.execute(_probe_call(_raise(ValueError("x: expected a finite number"))))["cls"] == "clean error"
    assert F.execute(_probe_call(_raise(TypeError("x[2]: expected a number"))))["cls"] == "clean error"

    def warns(x):
        warnings.warn("errbudget's own: result below the stated accuracy", UserWarning, stacklevel=2)
        return x

    assert F.execute(_probe_call(warns))["cls"] == "documented warning"


@pytest.mark.parametrize("body, cls", [
    (_raise(ZeroDivisionError("float division by zero")), "other exception"),
    (_raise(ValueError("operands could not be broadcast together")), "other exception"),
    (_raise(ValueError("y: wrong")), "other exception"),  # names no parameter of _probe(x)
    (_raise(MemoryError()), "timeout or memory blow-up"),
    (lambda x: np.array([1.0, math.nan]), "NaN/inf from valid input"),
    (lambda x: {"a": [1.0, (2.0, math.inf)]}, "NaN/inf from valid input"),
    (lambda x: os.write(2, b" ** On entry to DLASCL parameter number 4 had an illegal value\n") and x, "stderr noise"),
    (lambda x: (warnings.warn("invalid value encountered in sqrt", RuntimeWarning), x)[1], "undocumented warning"),
    (lambda x: (warnings.warn("old", DeprecationWarning), x)[1], "undocumented warning"),
])
def test_classifier_failures(body, cls):
    assert F.execute(_probe_call(body))["cls"] == cls


def test_classifier_nonfinite_input_and_timeout():
    F.namespace()["_probe"] = lambda x: 1.0
    assert F.execute(F.make_call("probe", "_probe", ["float('nan')"], {}, False))["cls"] == \
        "non-finite input accepted"
    F.namespace()["_probe"] = lambda x: math.nan
    assert F.execute(F.make_call("probe", "_probe", ["1e300"], {}, False))["cls"] == \
        "NaN/inf from accepted hostile input"
    import time

    F.namespace()["_probe"] = lambda x: time.sleep(5)
    assert F.execute(F.make_call("probe", "_probe", ["1"], {}, True), timeout=0.2)["cls"] == \
        "timeout or memory blow-up"


def test_classifier_config_prefixes():
    call = F.make_call("load_config", "eb.load_config", ["TMP + '/cfg.toml'"], {}, True,
                       files={"/cfg.toml": b"[run]\ndt = -1\n"}, extra_names=("config",))
    names = {"path", "overrides", "config"}
    assert F.names_parameter("config [run] dt: expected a value > 0 s, got -1", names, call)
    assert F.names_parameter("option --dt: expected a value > 0 s", names, call)
    assert F.names_parameter("config [run] dt, config [run] duration: 1e300 samples", names, call)
    assert not F.names_parameter("config [run] bogus: unknown", names, call)  # not in the document
    assert not F.names_parameter("'utf-8' codec can't decode byte 0xff in position 0", names, call)


def test_reproducers_run():
    """A reproducer is Python source that rebuilds the same call."""
    import errbudget as eb

    call = F.make_call("simulate", "eb.simulate", ["eb.Array.paper(1.0)", "eb.ConstantRotation([0.5, 0.5, 0.5])"],
                       {"duration": "1.0", "dt": "0.25", "chunk": F.OMIT}, True)
    ns = {"np": np, "eb": eb, "itertools": __import__("itertools"), "math": math, "TMP": "/nonexistent"}
    res = eval(call.reproducer(), ns)  # noqa: S307
    assert res.omega_hat.shape == (4, 3)
    assert F.py_repr([math.nan, -math.inf, np.float32(2.0), np.zeros((0, 3))]) == \
        "[float('nan'), -float('inf'), np.float32(2.0), np.empty((0, 3), dtype='float64')]"
