"""The figures computed on docs/theory/estimation_notes.rst hold: its ``>>>`` blocks run as doctests."""
import doctest
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "theory" / "estimation_notes.rst"


def test_the_page_has_computed_figures():
    assert PAGE.read_text().count("\n>>> ") >= 10


def test_the_figures_computed_on_the_page_hold():
    result = doctest.testfile(str(PAGE), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE,
                              raise_on_error=False, verbose=False)
    assert result.attempted >= 10 and result.failed == 0, f"{result.failed} of {result.attempted} failed (see above)"
