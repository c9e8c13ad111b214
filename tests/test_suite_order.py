"""The suite's own order (tests/conftest.py): the longest modules first, each module's tests in their order."""
from pathlib import Path

import conftest

TESTS = Path(__file__).resolve().parent


def test_every_module_of_the_longest_first_list_exists_once():
    assert len(set(conftest.LONGEST_FIRST)) == len(conftest.LONGEST_FIRST)
    missing = [name for name in conftest.LONGEST_FIRST if not (TESTS / name).is_file()]
    assert not missing, f"renamed or removed: {missing} (update LONGEST_FIRST)"


def test_the_longest_modules_come_first_and_each_keeps_its_order(request):
    items = request.session.items
    modules = [item.path for item in items]  # the file (a package's doctests: several are __init__.py)
    listed = [m for m in conftest.LONGEST_FIRST if m in {p.name for p in modules}]
    first = []
    for m in modules:  # the files in the order they run, each once
        if not first or first[-1] != m:
            first.append(m)
    assert len(first) == len(set(first)), "a module's tests were split"
    assert [p.name for p in first[:len(listed)]] == listed
    # within a module, the order of the file: this module's two tests as defined above
    defined = ["test_every_module_of_the_longest_first_list_exists_once",
               "test_the_longest_modules_come_first_and_each_keeps_its_order"]
    own = [item.name for item in items if item.path.name == Path(__file__).name]
    assert own == [name for name in defined if name in own]
