"""Inputs checked once (issue 25, item 5): a public function validates, the private helpers it calls trust.

A counting wrapper replaces the validators of :mod:`errbudget._validate` at every import site in the package and
counts the outermost calls that check ``omega``: one :func:`errbudget.budget` call checks it once.
"""
from __future__ import annotations

import sys
import warnings
from collections import Counter

import numpy as np
import pytest

import errbudget as eb
from errbudget import _validate

VALIDATORS = ("as_array", "as_vector", "as_vectors", "as_float", "as_positive", "as_nonnegative")


@pytest.fixture
def omega_checks(monkeypatch):
    """A Counter of the outermost validator calls naming ``omega`` (a validator calling another counts once)."""
    counts = Counter()
    depth = [0]

    def counting(f):
        def wrapper(x, name, *args, **kwargs):
            depth[0] += 1
            try:
                if depth[0] == 1 and name == "omega":
                    counts[f.__name__] += 1
                return f(x, name, *args, **kwargs)
            finally:
                depth[0] -= 1
        return wrapper

    originals = {n: getattr(_validate, n) for n in VALIDATORS}
    wrapped = {n: counting(f) for n, f in originals.items()}
    for modname, mod in list(sys.modules.items()):
        if modname == "errbudget" or modname.startswith("errbudget."):
            for n, f in originals.items():
                if vars(mod).get(n) is f:
                    monkeypatch.setattr(mod, n, wrapped[n])
    return counts


def _paper():
    return eb.Array.paper(1.0), eb.SensorErrors.paper()


@pytest.mark.parametrize("estimator", ["rotated", "naive", "nullspace"])
def test_budget_checks_omega_once(omega_checks, estimator):
    array, errors = _paper()  # the paper's errors: a drift without an axis takes the worst axis (sensitivity)
    assert errors.needs_worst_axis
    eb.budget(array, [0.5, 0.4, 0.3], errors, estimator=estimator, duration=86400.0, dt=0.25)  # warm the caches
    omega_checks.clear()
    b = eb.budget(array, [0.5, 0.4, 0.3], errors, estimator=estimator, duration=86400.0, dt=0.25)
    assert [r.source for r in b.rows]  # a budget was made
    assert sum(omega_checks.values()) == 1, dict(omega_checks)


def test_covariances_many_checks_omega_once(omega_checks):
    from errbudget.analysis.linear_budget import covariances_many

    array, errors = _paper()
    w = np.array([[0.5, 0.4, 0.3], [0.1, -0.2, 0.3]])
    covariances_many(array, w, errors, duration=86400.0)
    omega_checks.clear()
    out = covariances_many(array, w, errors, duration=86400.0)
    assert out["total"].shape == (2, 3, 3)
    assert sum(omega_checks.values()) == 1, dict(omega_checks)


def test_the_fused_filters_budget_checks_omega_once(omega_checks):
    array, errors = _paper()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        eb.budget(array, [0.5, 0.4, 0.3], errors, estimator="fused", dt=0.25)
        omega_checks.clear()
        eb.budget(array, [0.5, 0.4, 0.3], errors, estimator="fused", dt=0.25)
    assert sum(omega_checks.values()) == 1, dict(omega_checks)


def test_the_counter_sees_a_second_check(omega_checks):
    """The wrapper counts what it should: two public calls, two checks (it is not blind)."""
    eb.W_matrix([0.1, 0.2, 0.3])
    eb.W_matrix(np.array([0.1, 0.2, 0.3]))
    assert sum(omega_checks.values()) == 2, dict(omega_checks)


def test_the_checks_still_refuse_a_bad_omega():
    array, errors = _paper()
    with pytest.raises(ValueError, match=r"^omega: expected shape \(3\), got \(2,\)$"):
        eb.budget(array, [0.5, 0.4], errors)
    with pytest.raises(ValueError, match=r"^omega: expected finite values, found 1 NaN or infinite entry$"):
        eb.budget(array, [0.5, np.nan, 0.3], errors)
    with pytest.raises(ValueError, match=r"^omega: \|omega\| = 0; a budget needs a non-zero angular velocity$"):
        eb.budget(array, [0.0, 0.0, 0.0], errors)


# ----------------------------------------------------------------------------- the noise density
def test_a_configured_noise_density_is_parsed_once(monkeypatch, tmp_path):
    """The text of ``noise_density`` is read once (by the configuration), whatever the run does with it after."""
    from errbudget.units import reading as units
    from errbudget.config import load_config

    parsed = Counter()
    original = units._from_string

    def counting(text, target, name):
        parsed[(target.kind.name, name)] += 1
        return original(text, target, name)

    monkeypatch.setattr(units, "_from_string", counting)
    path = tmp_path / "c.toml"
    path.write_text('[sensors]\npreset = "paper"\nnoise_density = "25 ug/sqrt(Hz)"\n'
                    '[run]\nduration = 20.0\ndt = 0.25\n')
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cfg = load_config(path)
        eb.budget(cfg.array, [0.5, 0.4, 0.3], cfg.errors, dt=0.25, duration=20.0)
        cfg.simulate()
    assert parsed == Counter({("noise_density", "config [sensors] noise_density"): 1}), parsed
    assert cfg.errors.noise_density == units.to_si("25 ug/sqrt(Hz)", "noise_density", "noise_density")


def test_the_white_noise_per_sample_is_units_white_sigma(monkeypatch):
    """Every per-sample sigma of a density comes from errbudget.units.white_sigma (the one conversion)."""
    from errbudget import units
    from errbudget.model.sources import element_white_sigma
    from errbudget.model.noise import White

    calls = Counter()
    original = units.white_sigma

    def counting(density, dt, convention="ieee952"):
        calls["white_sigma"] += 1
        return original(density, dt, convention)

    for modname, mod in list(sys.modules.items()):
        if (modname == "errbudget" or modname.startswith("errbudget.")) and vars(mod).get("white_sigma") is original:
            monkeypatch.setattr(mod, "white_sigma", counting)
    array = eb.Array.paper(1.0)
    errors = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)")
    calls.clear()
    sigma = element_white_sigma(errors, array, 0.25)
    assert calls["white_sigma"] >= 1
    assert np.array_equal(sigma, np.full(array.n_elements, original(errors.noise_density, 0.25)))
    calls.clear()
    draw, value = White().stream(np.array([2.0, 3.0]), 0.25, np.random.default_rng(0))
    assert calls["white_sigma"] == 1
    z = draw(0, 4)
    assert np.array_equal(value(0, 4, z.copy()), z * original(np.array([2.0, 3.0]), 0.25))


def test_no_module_but_units_divides_by_sqrt_dt():
    """The conversion N / sqrt(dt) is written once, in errbudget.units.writing (a source scan of the package)."""
    import re
    from pathlib import Path

    root = Path(eb.__file__).parent
    pattern = re.compile(r"/\s*(np|math|numpy)\.sqrt\(\s*(self\.)?dt\s*\)")
    found = [f"{p.relative_to(root)}:{i}" for p in sorted(root.rglob("*.py")) if p.relative_to(root).as_posix() != "units/writing.py"
             for i, line in enumerate(p.read_text().splitlines(), 1)
             if pattern.search(line.split("#")[0]) and not line.lstrip().startswith(('"', "'", "``"))]
    assert not found, found
    assert pattern.search("sigma = density / np.sqrt(dt)")  # the scan sees the form it forbids


# ----------------------------------------------------------------------------- one number parser
@pytest.mark.parametrize("value, why", [(2, None), (2.5, None), (np.float32(0.5), None), (np.int64(3), None),
                                        (True, "type"), (np.bool_(False), "type"), ("1", "type"), ([1.0], "type"),
                                        (None, "type"), (10 ** 400, "overflow"), (float("nan"), "nonfinite"),
                                        (float("inf"), "nonfinite")])
def test_the_number_readers_agree_with_the_one_parser(value, why):
    """as_float, the configuration's number and cfg_number and units' plain numbers read a number as
    errbudget._validate.finite_real does, each in its own words."""
    from errbudget._validate import as_float, finite_real
    from errbudget.config.values import number
    from errbudget.model.sources.params import cfg_number
    from errbudget.units import from_si

    assert finite_real(value)[1] == why
    readers = [lambda v: as_float(v, "x"), lambda v: number(v, "x"), lambda v: cfg_number(v, "x", minimum=None)]
    if not isinstance(value, (str, list)):  # from_si reads a list as an array
        readers.append(lambda v: from_si(v, "m"))
    for read in readers:
        if why is None:
            assert read(value) == float(value)
        else:
            with pytest.raises((ValueError, TypeError), match=r"^(x|value): "):
                read(value)


# ----------------------------------------------------------------------------- errors with structure
def test_an_input_error_carries_its_parameter_and_unit():
    import pickle

    from errbudget._validate import as_positive
    from errbudget.errors import InputError, InputTypeError, kind_name, prefixed, relabel

    with pytest.raises(InputError) as info:
        as_positive(-1.0, "dt", "s")
    e = info.value
    assert (e.parameter, e.unit, e.message) == ("dt", "s", "expected a value > 0 s, got -1.0")
    assert str(e) == "dt: expected a value > 0 s, got -1.0" and isinstance(e, ValueError)
    back = pickle.loads(pickle.dumps(e))  # across processes (a cluster's workers)
    assert type(back) is InputError and (back.parameter, back.unit, str(back)) == ("dt", "s", str(e))
    moved = relabel(e, {"dt": "config [run] dt"})
    assert str(moved) == "config [run] dt: expected a value > 0 s, got -1.0" and moved.unit == "s"
    assert relabel(e, {"duration": "x"}) is None and relabel(ValueError("dt: no"), {"dt": "x"}) is None
    assert str(prefixed(e, "sweep point 3")) == "sweep point 3: dt: expected a value > 0 s, got -1.0"
    t = InputTypeError("seed", "expected an integer")
    assert isinstance(t, TypeError) and not isinstance(t, ValueError)
    assert (kind_name(e), kind_name(t), kind_name(KeyError("k"))) == ("ValueError", "TypeError", "KeyError")


def test_the_warnings_live_in_errbudget_errors_and_are_the_same_objects_where_they_were():
    import errbudget.errors as E
    from errbudget import _validate
    from errbudget.analysis import allan_budget, relaxation
    from errbudget.experiments import engine
    from errbudget.model import geometry

    pairs = [(_validate, "ValidityWarning"), (_validate, "LinearisationWarning"), (_validate, "SignFlipWarning"),
             (_validate, "ImplausibleInputWarning"), (_validate, "ShortRunWarning"),
             (geometry, "IllConditionedArrayWarning"), (allan_budget, "FirstOrderWarning"),
             (allan_budget, "AllanMismatchWarning"), (relaxation, "RelaxationWarning"),
             (engine, "UnsecuredSchedulerWarning"), (eb, "LinearisationWarning"), (eb, "IllConditionedArrayWarning")]
    for mod, name in pairs:
        assert getattr(mod, name) is getattr(E, name), (mod.__name__, name)
        assert getattr(E, name).__module__ == "errbudget.errors"
    assert issubclass(E.FirstOrderWarning, E.LinearisationWarning)
    assert issubclass(E.RelaxationWarning, E.ValidityWarning)
