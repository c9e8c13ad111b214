"""Estimators as records: the registry, their declared capabilities, a new record through the library, and the
rule that no code outside errbudget/estimation/ reads an estimator's name or probes its capabilities."""
import ast
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import errbudget as eb
from errbudget.estimation import registry
from errbudget.estimation.base import Capabilities, Estimator
from errbudget.estimation.w_estimators import W_FORMS, WEstimator, WForm

PACKAGE = Path(eb.__file__).resolve().parent

#: what each built-in estimator declares (consumes, is_filter, needs_noise, needs_gyroscope, linearisation)
DECLARED = {
    "naive": Capabilities("W", False, False, False, "jacobian"),
    "rotated": Capabilities("W", False, False, False, "jacobian"),
    "nullspace": Capabilities("W", False, False, False, "jacobian"),
    "nullspace_trace": Capabilities("W", False, False, False, "jacobian"),
    "ml": Capabilities("readings", False, True, False, None),
    "fused": Capabilities("W", True, True, False, "steady_state"),
    "integrate": Capabilities("W", True, True, False, None),
    "hybrid": Capabilities("W", True, True, True, None),
    "rts": Capabilities("W", True, True, False, None),
}


def test_the_registry_lists_every_estimator_with_its_capabilities():
    assert registry.METHODS == tuple(DECLARED)
    assert {k: v.capabilities for k, v in registry.ESTIMATORS.items()} == DECLARED
    assert all(k == v.name for k, v in registry.ESTIMATORS.items())
    assert registry.W_METHODS == ("naive", "rotated", "nullspace", "nullspace_trace") == tuple(W_FORMS)


def test_the_old_import_paths_give_the_records():
    from errbudget.estimation import filters, hybrid, ml, protocol, w_estimators

    assert protocol.ESTIMATORS is registry.ESTIMATORS and protocol.get_estimator is registry.get_estimator
    assert protocol.WEstimator is w_estimators.WEstimator and protocol.MLEstimator is ml.MLEstimator
    assert protocol.FusedEstimator is filters.FusedEstimator and protocol.HybridEstimator is hybrid.HybridEstimator
    assert protocol.Estimator is Estimator and protocol.MAX_ITERS == ml.MAX_ITERS
    assert protocol.TURN_ON_BIAS_MAX == hybrid.TURN_ON_BIAS_MAX
    with pytest.raises(AttributeError):
        protocol.NoSuchName  # noqa: B018


def test_the_names_are_read_without_numpy():
    code = ("import sys\nfrom errbudget.estimation.protocol import METHODS\n"
            "assert 'numpy' not in sys.modules, 'numpy'\nprint(len(METHODS))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == str(len(DECLARED)), out.stderr


def test_register_refuses_a_taken_name_and_a_non_estimator():
    with pytest.raises(ValueError, match="expected a new name"):
        registry.register(WEstimator("rotated"))
    with pytest.raises(TypeError, match="expected an Estimator"):
        registry.register("rotated")
    with pytest.raises(ValueError, match="built-in"):
        registry.unregister("rotated")


def _scaled_rotated_form(S, M, u, frame_angle):
    selector, branches = W_FORMS["rotated"].form(S, M, u, frame_angle)
    return selector, tuple(2 * b for b in branches)


@pytest.fixture
def extra(tmp_path, monkeypatch):
    """Two W-estimators registered for one test: a copy of 'rotated' under another name (the kernel's branch of
    'rotated', its symbolic form) and one whose symbolic form is twice the rotated one's."""
    monkeypatch.setenv("ERRBUDGET_CACHE_DIR", str(tmp_path / "cache"))
    rot = W_FORMS["rotated"]
    made = [registry.register(WEstimator("rotated_copy", form=WForm(rot.code, True, False, rot.form))),
            registry.register(WEstimator("rotated_twice", form=WForm(rot.code, True, False, _scaled_rotated_form)))]
    yield made
    for e in made:
        registry.unregister(e.name)


def test_a_new_w_estimator_record_runs_through_simulate_and_budget(extra):
    assert "rotated_copy" in registry.W_METHODS and registry.get_estimator("rotated_copy") is extra[0]
    arr, errors = eb.Array.paper(1.0), eb.SensorErrors.paper()
    motion = eb.motion.ConstantRotation([0.3, 0.4, 0.5])
    ref = eb.simulate(arr, motion, errors, 20.0, 0.25, estimator="rotated", seed=3)
    new = eb.simulate(arr, motion, errors, 20.0, 0.25, estimator="rotated_copy", seed=3)
    assert np.array_equal(new.omega_hat, ref.omega_hat)
    w = [0.5, 0.5, 0.5]
    b_ref = eb.budget(arr, w, errors, duration=86400.0)
    b_new = eb.budget(arr, w, errors, duration=86400.0, estimator="rotated_copy")
    assert [r.source for r in b_new.rows] == [r.source for r in b_ref.rows]
    np.testing.assert_allclose(b_new.covariance, b_ref.covariance, rtol=1e-12, atol=0)
    # the budget reads the record's symbolic form, not its name: twice the estimate, twice each row's rms
    b_two = eb.budget(arr, w, errors, duration=86400.0, estimator="rotated_twice")
    np.testing.assert_allclose([r.rms_norm for r in b_two.rows], [2 * r.rms_norm for r in b_ref.rows], rtol=1e-9)


def test_an_estimator_without_a_symbolic_form_has_no_linearised_budget():
    arr, errors = eb.Array.paper(1.0), eb.SensorErrors.paper()
    for name in ("ml", "integrate", "hybrid"):
        with pytest.raises(ValueError, match="^estimator: expected one of 'naive', 'rotated'"):
            eb.budget(arr, [0.5, 0.5, 0.5], errors, estimator=name)


# ------------------------------------------------------------------------ no names, no probes outside estimation/
_PROBES = {"is_filter", "needs_noise", "needs_gyroscope", "consumes", "linearisation"}


def name_violations(source, names=registry.METHODS):
    """``(line, what)`` of every comparison with an estimator's name (``==``, ``!=``, ``in``, ``not in`` against a
    string literal, or a literal tuple/list/set holding one) and every ``getattr``/``hasattr`` probe of a declared
    capability in ``source``."""
    names = set(names)
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            for side in (node.left, *node.comparators):
                items = side.elts if isinstance(side, (ast.Tuple, ast.List, ast.Set)) else [side]
                hit = [e.value for e in items if isinstance(e, ast.Constant) and e.value in names]
                if hit:
                    out.append((node.lineno, f"compares the name {hit[0]!r}"))
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("getattr", "hasattr")
                and len(node.args) >= 2 and isinstance(node.args[1], ast.Constant) and node.args[1].value in _PROBES):
            out.append((node.lineno, f"probes {node.args[1].value!r}"))
    return out


@pytest.mark.parametrize("snippet", [
    "if est == 'hybrid':\n    pass\n",
    "x = 'fused' in names\n",
    "x = name not in ('rotated', 'x')\n",
    "x = getattr(est, 'is_filter', False)\n",
    "x = hasattr(est, 'needs_noise')\n",
])
def test_the_name_check_sees_a_violation(snippet):
    assert name_violations(snippet), snippet


def test_the_name_check_passes_declared_capabilities():
    assert name_violations("x = est.is_filter and est.needs_gyroscope\ny = run(estimator='fused')\n"
                           "z = {'fused': 1}['fused']\n") == []


def test_no_code_outside_estimation_reads_an_estimators_name_or_probes_it():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if "estimation" in path.relative_to(PACKAGE).parts:
            continue
        found += [f"{path.relative_to(PACKAGE)}:{line}: {what}" for line, what in name_violations(path.read_text())]
    assert found == []


def import_cycle(graph):
    """A cycle of ``graph`` (module -> the modules it imports) as a list of modules, or None."""
    state = {}

    def visit(m, path):
        state[m] = "open"
        for n in sorted(graph.get(m, ())):
            if state.get(n) == "open":
                return path + [n]
            if n not in state:
                found = visit(n, path + [n])
                if found:
                    return found
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m, [m])
            if found:
                return found
    return None


def test_the_cycle_check_sees_a_cycle():
    assert import_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert import_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle_inside_estimation():
    """Module-level and function-level relative imports of errbudget/estimation/*.py (and the registry's imports of
    the modules its entries name) form no cycle."""
    here = PACKAGE / "estimation"
    mods = {p.stem for p in here.glob("*.py")}
    graph = {m: set() for m in mods}
    for p in here.glob("*.py"):
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                for t in ([node.module] if node.module else [a.name for a in node.names]):
                    if t.split(".")[0] in mods:
                        graph[p.stem].add(t.split(".")[0])
    # the registry imports its records' modules by the names in its entries (importlib): those are its edges
    graph["registry"] |= {module for _, module, _, _ in registry._ENTRIES}
    assert graph["registry"] >= {"w_estimators", "ml", "filters", "hybrid", "smoother"}
    assert import_cycle(graph) is None, import_cycle(graph)
