"""Suite-wide checks.

errbudget's Dask clients are never the global default (``set_as_default=False``): a
client left as the default by one test (closed out of order, or never) leaves Dask's
global ``scheduler`` configuration at ``'dask.distributed'``, and every later xarray or
zarr computation in the process fails ("Requested dask.distributed scheduler but no
Client active"). This fixture makes such a leak fail the test that caused it.
"""
import pytest


@pytest.fixture(autouse=True)
def _no_global_dask_client():
    import sys

    yield
    if "dask" in sys.modules:
        import dask

        left = dask.config.get("scheduler", None)
        assert left is None, f"the test left Dask's global scheduler configuration at {left!r}"


@pytest.fixture(scope="session")
def paper_all_quick(tmp_path_factory):
    """``errbudget paper all --quick --no-progress --out DIR [extra...]``, run once per distinct ``extra`` in
    the session (the Click runner, in this process): ``paper_all_quick(*extra)`` returns ``(result, DIR)``.

    ``paper all --quick`` is among the longest runs of the suite; the tests of tests/test_paper_engine.py read
    the default route's files (one module: one xdist worker, so one run). The files are shared: read them,
    never change them.
    """
    from click.testing import CliRunner

    from errbudget.cli import main

    runs = {}

    def run(*extra):
        if extra not in runs:
            out = tmp_path_factory.mktemp("paper-all-quick") / "out"
            res = CliRunner().invoke(main, ["paper", "all", "--quick", "--no-progress", "--out", str(out), *extra],
                                     catch_exceptions=False)
            runs[extra] = (res, out)
        return runs[extra]

    return run
