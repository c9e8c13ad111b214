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
