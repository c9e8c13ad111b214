"""The error-source records declare what their consumers need, and the consumers loop over them.

- every record of SOURCES declares its stage, whether it is in the reading formula, whether it
  is constant within a run (and then its Jacobian block), and its tolerance (or none);
- the report's TOLERANCE_SOURCES and the analytic Allan budget's / trajectory route's constant
  sources are derived from the registry: a synthetic record appears in them without any other
  change, and the consumers' code names no source;
- the turn-on bias (a constant additive source) is in the trajectory route's deterministic part
  (it was in its error series only);
- the modules of the packages stay small.
"""
import ast
from pathlib import Path

import numpy as np
import pytest

import errbudget as eb

ROOT = Path(eb.__file__).resolve().parent


def test_every_record_declares_its_hooks():
    from errbudget.model.sources import SOURCES, STAGES, Source, Tolerance
    from errbudget.model.sources.registry import PARAMS

    blocks = {s.name for s in SOURCES if s.has_block}
    assert {s.stage for s in SOURCES} <= set(STAGES)
    for s in SOURCES:
        assert isinstance(s, Source), s
        assert isinstance(s.in_formula, bool) and isinstance(s.constant, bool), s.name
        if s.constant:  # its fixed part reaches omega_hat through a block that exists
            assert s.offset_block in blocks, s.name
        else:
            assert s.offset_block == "", s.name
        if s.stage == "additive":  # an additive error is a process of the readings
            assert s.kind == "process", s.name
        if s.tolerance is not None:
            assert isinstance(s.tolerance, Tolerance) and s.tolerance.keyword in PARAMS, s.name
    assert [s.name for s in SOURCES if s.constant] == ["position", "misalignment", "scale_factor", "turn_on_bias",
                                                       "cross_axis"]
    assert [s.name for s in SOURCES if not s.in_formula] == ["range", "fringe", "atom_head", "projection_noise",
                                                             "coriolis", "atom_technical", "head_delay"]
    # outside the formula, a source says how it is read: a delay by its schedule, the range by changing nothing,
    # an atom head by its window (transfer), its shot and technical noise (processes through the readings' block),
    # its Coriolis bias (a rotation term) and its fringe (the output)
    assert [s.name for s in SOURCES if s.stage == "schedule"] == ["head_delay"]
    assert [s.name for s in SOURCES if s.stage == "transfer"] == ["atom_head"]
    ranks = [s.tolerance.rank for s in SOURCES if s.tolerance is not None]
    assert len(set(ranks)) == len(ranks)


def test_tolerance_sources_are_the_records_and_unchanged():
    from errbudget.experiments import assessment
    from errbudget.model.sources import tolerance_table, tolerances

    assert assessment.TOLERANCE_SOURCES == tolerance_table()
    # the report's table before it was derived: same keys, order and values (the report does not change)
    assert list(assessment.TOLERANCE_SOURCES.items()) == [
        ("position_error", ("position error", "m", "position_error")),
        ("misalignment", ("misalignment", "rad", "misalignment")),
        ("scale_factor", ("scale factor", "1", "scale_factor")),
        ("drift", ("drift rate", "m/s^2/day", "bias")),
        ("turn_on_bias", ("turn-on bias (bias repeatability)", "m/s^2", "turn_on_bias")),
        ("cross_axis", ("cross-axis sensitivity", "1", "cross_axis")),  # added after them: their seeds unchanged
    ]
    assert assessment._SEARCH_MAX == {t.key: t.search_max for t in tolerances()} == {
        "position_error": 10.0, "misalignment": 1.0, "scale_factor": 1.0, "drift": 1e3, "turn_on_bias": 1e3,
        "cross_axis": 1.0}


def _synthetic():
    """A record of a made-up constant source acting through the position block (stage geometry), its tolerance
    ranked between the scale factor's (2) and the drift's (3)."""
    from errbudget.model.sources import Source, Tolerance

    class Synthetic(Source):
        name, kind, stage, constant, offset_block = "synthetic", "static", "geometry", True, "position"
        tolerance = Tolerance("synthetic", "a synthetic error", "m", "position_error", rank=2.5, search_max=1.0)

        def block_vector(self, values):
            return values["synthetic_offsets"]

    return Synthetic()


def test_a_new_record_appears_in_the_tolerances_and_the_constant_offsets():
    from errbudget.model.sources import SOURCES, constant_offsets, tolerance_table

    syn = _synthetic()
    table = tolerance_table((*SOURCES, syn))
    assert list(table) == ["position_error", "misalignment", "scale_factor", "synthetic", "drift", "turn_on_bias",
                           "cross_axis"]
    assert table["synthetic"] == ("a synthetic error", "m", "position_error")
    v = np.arange(6.0)
    got = constant_offsets([syn], {"synthetic_offsets": v})
    assert len(got) == 1 and got[0][0] is syn and got[0][1] == "position"
    np.testing.assert_array_equal(got[0][2], v)
    assert constant_offsets([syn], {"synthetic_offsets": np.zeros(6)}) == []  # a zero draw adds nothing


def test_the_constant_offsets_of_a_draw_are_every_constant_source():
    from errbudget.model.sources import constant_offsets

    arr = eb.Array.paper(1.0)
    e = eb.SensorErrors(position_error=1e-4, misalignment=1e-3, scale_factor=1e-4, turn_on_bias="0.1 mg",
                        noise=1e-5)
    vals = e.realize(arr, np.random.default_rng(1)).values
    got = constant_offsets(e.active_sources(), vals)
    assert [(s.name, b) for s, b, _ in got] == [("position", "position"), ("misalignment", "misalignment"),
                                                ("scale_factor", "scale_factor"), ("turn_on_bias", "noise")]
    np.testing.assert_array_equal(got[3][2], vals["turn_on_offsets"])
    np.testing.assert_array_equal(got[0][2], vals["position_offsets"].reshape(-1))


def _string_constants(path):
    return {n.value for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.Constant)
            and isinstance(n.value, str)}


def test_the_consumers_name_no_constant_source():
    """trajectory_allan and the static Allan terms read the records' declarations, not the sources' names."""
    names = {"position", "misalignment", "scale_factor", "turn_on_bias", "turn_on_offsets"}
    for f in ("analysis/allan_static.py", "analysis/allan_trajectory.py"):
        assert not (_string_constants(ROOT / f) & names), f


def test_the_turn_on_bias_is_in_the_trajectory_routes_deterministic_part():
    """Along a trajectory J(t) changes, so a constant offset of the readings has an Allan deviation: the
    route's error series had it and its expected parts did not. Without noise the series is deterministic,
    so its own Allan variance is the expected one, to rounding."""
    arr = eb.Array.paper(1.0)
    mot = eb.paper_trajectory(1.0, 400.0)
    offsets = 1e-3 * np.random.default_rng(5).standard_normal(arr.n_elements)  # m/s^2, given per element
    e = eb.SensorErrors(turn_on_bias=offsets)
    tr = eb.trajectory_allan(arr, mot, e, 400.0, dt=0.25, seed=1)
    measured = eb.oadev(tr.error, 0.25, tr.tau).dev ** 2  # (k, 3)
    assert np.max(measured) > 0
    np.testing.assert_allclose(tr.parts["deterministic"], measured, rtol=1e-9, atol=1e-12 * np.max(measured))


@pytest.mark.parametrize("package, limit", [("model/sources", 500), ("model/noise", 800)])
def test_the_modules_of_the_packages_are_small(package, limit):
    sizes = {p.name: len(p.read_text().splitlines()) for p in (ROOT / package).glob("*.py")}
    assert len(sizes) >= 4
    assert max(sizes.values()) < limit, sizes


def test_the_allan_modules_are_below_800_lines():
    for p in (ROOT / "analysis").glob("allan_*.py"):
        assert len(p.read_text().splitlines()) < 800, p.name


def test_the_old_import_paths_hold():
    from errbudget.model import noise, sources

    for name in sources.__all__:
        assert getattr(sources, name) is not None
    for name in ("SensorErrors", "BiasDrift", "GaussMarkov", "RandomWalk", "Quantisation", "BiasInstability",
                 "RealizedErrors", "Source", "Plausible", "Param", "ConfigKey"):
        assert getattr(sources, name).__module__ == "errbudget.model.sources", name  # documented there
    for name in ("White", "Flicker", "Periodic", "NoiseProcess", "RandomWalkProcess", "GaussMarkovProcess",
                 "QuantisationProcess", "gauss_markov_avar", "check_dt"):
        assert getattr(noise, name).__module__ == "errbudget.model.noise", name
    # one name per concept: the unit processes are not the source specifications
    assert not hasattr(noise, "RandomWalk") and not hasattr(noise, "GaussMarkov") and not hasattr(noise, "Quantisation")
    assert not hasattr(sources, "white_sigma")  # the design's sigma is element_white_sigma; units.white_sigma converts
    from errbudget.analysis import allan_budget

    for name in allan_budget.__all__:
        assert getattr(allan_budget, name) is not None
    assert allan_budget.AllanBudget.__module__ == "errbudget.analysis.allan_budget"


def test_a_source_is_one_module_the_registry_finds_it(tmp_path, monkeypatch):
    """A record in a module of its own is found without a line in the registry, after the listed ones, in
    module-name order; the infrastructure modules are not imported; the listed records are not repeated."""
    from errbudget.model.sources import registry
    from errbudget.model.sources.base import NoBlock

    pkg = tmp_path / "fake_sources"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    record = ("from errbudget.model.sources.base import NoBlock\n"
              "class _{0}(NoBlock):\n    name, kind, per, dim = '{1}', 'static', 'head', 0\n"
              "    stage, in_formula = 'schedule', False\n    params = ()\n"
              "{2} = _{0}()\n")
    (pkg / "b_second.py").write_text(record.format("Second", "second", "SECOND") + "from .a_first import FIRST\n")
    (pkg / "a_first.py").write_text(record.format("First", "first", "FIRST"))
    (pkg / "errors.py").write_text("raise RuntimeError('an infrastructure module was imported')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    found = registry.discovered(listed=(), package="fake_sources", skip=("errors",))
    assert [r.name for r in found] == ["first", "second"]  # FIRST imported into b_second is not taken twice
    assert all(isinstance(r, NoBlock) for r in found)
    # the package's own: the records with no registry line, after the listed ones, in module-name order (the atom
    # heads' records have no block, no static stream and the last process stream: before cross_axis, they move
    # no number of a run without them)
    names = [s.name for s in registry.SOURCES]
    assert names[:len(registry.LISTED)] == [s.name for s in registry.LISTED]
    assert names[len(registry.LISTED):] == ["fringe", "atom_head", "projection_noise", "coriolis",
                                            "atom_technical", "cross_axis", "head_delay"]
    assert len(set(names)) == len(names)
