"""The tolerance search's stand-in for the budget: the total's square as a quadratic in a source's size.

:func:`errbudget.experiments.assessment._quadratic` fits ``a + b s + c s**2`` from three budgets and checks it
against the budget over the whole search range; the search then runs on it. These tests show that it agrees with
the budget itself to 1e-9 where it is used, that a total of another form is refused, and that a stand-in that
misses between its checks is caught and the search redone on the budget.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import errbudget as eb
from errbudget.experiments import assessment as A
from errbudget.model.paper import PAPER_SIGMA

#: the search's largest sizes are implausible on purpose (their warnings are the budget's, tested elsewhere)
pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")

OMEGA = np.array([0.3, -0.2, 0.5])
ERRORS = eb.SensorErrors(noise=PAPER_SIGMA, position_error=1e-5,
                         misalignment=2e-5, scale_factor=1e-5, bias=eb.BiasDrift(1e-3 / A.DAY),
                         turn_on_bias=1e-5, cross_axis=1e-5)


def _exact(array, source, errors=ERRORS, T=100.0, dt=1.0):
    def total(s):
        return eb.budget(array, OMEGA, A._with_size(errors, source, s), estimator="rotated", duration=T,
                         dt=dt).total_rms

    return total


@pytest.mark.parametrize("source", sorted(A.TOLERANCE_SOURCES))
@pytest.mark.parametrize("array", [eb.Array.paper(1.0), eb.Array.cube(0.1)], ids=["paper", "cube"])
def test_the_stand_in_is_the_budget_to_1e9_over_the_whole_range(array, source):
    exact = _exact(array, source)
    base = exact(0.0)
    grid = np.geomspace(1e-15, A._SEARCH_MAX[source], 61)
    quick = A._quadratic(exact, base, grid)
    assert quick is not None, f"{source}: the budget's total is not a quadratic in the size"
    # sizes between the checked ones, over the whole range and a decade past it
    sizes = np.geomspace(2e-15, 10 * A._SEARCH_MAX[source], 13)
    rel = max(abs(quick(s) / exact(s) - 1) for s in sizes)
    assert rel <= A._QUADRATIC_RTOL, (source, rel)
    # the sizes found on it grow the budget itself by the growths asked for
    found = A._growth_sizes(quick, base, grid, source, "unit")
    assert found.keys() == set(A.GROWTH) and found[A.GROWTH[0]] is not None
    for g, s in found.items():
        assert s is None or math.isclose(exact(s) / base, g, rel_tol=1e-9), (source, g, s)


@pytest.mark.parametrize("total", [lambda s: math.sqrt(1.0 + s**4), lambda s: 1.0 + math.sqrt(s),
                                   lambda s: math.hypot(1.0, s) if s < 1e-3 else 2.0, lambda s: 1.0],
                         ids=["quartic", "root", "kink", "flat"])
def test_a_total_of_another_form_is_refused(total):
    assert A._quadratic(total, total(0.0), np.geomspace(1e-15, 1.0, 61)) is None


def test_the_form_itself_is_taken():
    grid = np.geomspace(1e-15, 1.0, 61)
    total = lambda s: math.sqrt(4.0 + 3.0 * s + 5e6 * s * s)  # noqa: E731
    quick = A._quadratic(total, 2.0, grid)
    assert quick is not None and all(math.isclose(quick(s), total(s), rel_tol=1e-12) for s in grid)


def test_a_stand_in_that_misses_between_its_checks_is_replaced_by_the_budget(monkeypatch):
    array, source = eb.Array.paper(1.0), "misalignment"
    args = (array, ERRORS, OMEGA, None, "rotated", 100.0, 1.0, source, np.random.SeedSequence(1), 100)
    right = A._tolerance(*args)
    monkeypatch.setattr(A, "_quadratic", lambda total, base, grid: (lambda s: 1.01 * total(s)))  # 1 % off
    again = A._tolerance(*args)
    assert again.sizes.keys() == right.sizes.keys()
    assert all(math.isclose(again.sizes[g], right.sizes[g], rel_tol=1e-9) for g in right.sizes)
    np.testing.assert_allclose(again.curve[1], right.curve[1], rtol=1e-9)
