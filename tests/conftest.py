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
