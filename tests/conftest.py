"""Suite-wide checks.

errbudget's Dask clients are never the global default (``set_as_default=False``): a
client left as the default by one test (closed out of order, or never) leaves Dask's
global ``scheduler`` configuration at ``'dask.distributed'``, and every later xarray or
zarr computation in the process fails ("Requested dask.distributed scheduler but no
Client active"). This fixture makes such a leak fail the test that caused it.

The modules that take longest run first (:data:`LONGEST_FIRST`; ``make test`` passes
``--no-loadscope-reorder`` so that xdist keeps this order). xdist's own order, by number of
tests, started them last: at the end one worker ran a minute-long module while the other
core idled. The order changes nothing but when a module starts.
"""
import pytest

#: test modules by their time on 2 cores, longest first (measured with ``--durations=0``; a module not listed
#: runs after these, in collection order). tests/test_suite_order.py checks that each one exists.
LONGEST_FIRST = (
    "test_benchmarks.py", "test_report_injection.py", "test_sweep.py", "test_cluster.py", "test_readme.py",
    "test_paper_engine.py", "test_signals.py", "test_report_page.py", "test_report.py", "test_fuzz.py",
    "test_atomic.py", "test_browser_harness.py", "test_derivations.py", "test_design.py", "test_paper.py",
    "test_cli.py", "test_paper_html.py", "test_estimator_records.py",
)


def pytest_collection_modifyitems(session, config, items):
    """The modules of :data:`LONGEST_FIRST` first, in its order; every module's own tests keep their order."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # a stable sort


@pytest.fixture(autouse=True)
def _no_global_dask_client():
    import sys

    yield
    if "dask" in sys.modules:
        import dask

        left = dask.config.get("scheduler", None)
        assert left is None, f"the test left Dask's global scheduler configuration at {left!r}"
