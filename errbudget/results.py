"""Result files read back, with the configuration that made them.

:func:`load` (``eb.load``) reads a result file by its extension:

``.nc``
    NetCDF4 (``errbudget simulate --out run.nc``, :func:`errbudget.analysis.simulation.simulate_to_file`,
    sweeps): an :class:`xarray.Dataset` opened lazily with the h5netcdf engine (the
    samples are read when used: a run of any length opens in little memory; close it, or
    use ``with eb.load(path) as ds:``).
``.zarr``
    A Zarr store (a directory), opened lazily with :func:`xarray.open_zarr`.
``.npz``
    A dict of the arrays (``t``, ``omega``, ``alpha``, ``omega_hat``, ``alpha_hat``,
    ``W_hat``, ``s_hat``, ``meta_json``), as :func:`numpy.load` gives them (read
    whole, the file closed).
``.csv``
    The table as :func:`numpy.loadtxt` gives it, shape (n, 13): ``t_s``, then
    ``omega_x..z`` rad/s, ``alpha_x..z`` rad/s^2, ``omega_hat_x..z``, ``alpha_hat_x..z``.

The settings of a file (:func:`metadata_of`) are the Dataset's attributes, the
``meta_json`` of an ``.npz``, the ``# key: value`` lines of a ``.csv``. Since errbudget
stores it, they include ``config``: the configuration document
(:meth:`errbudget.config.RunConfig.document`; JSON text in a NetCDF/Zarr attribute, a
JSON object in ``meta_json`` and on the ``# config:`` line), from which
:func:`load_config_of` rebuilds the :class:`errbudget.config.RunConfig`, so that
``load_config_of(path).simulate()`` repeats the run bit for bit. Files written before
(their settings as ``repr`` text only) still load; :func:`load_config_of` refuses them
with a message that says so.

Examples
--------
>>> import os, tempfile
>>> import numpy as np
>>> import errbudget as eb
>>> from errbudget.analysis.simulation import simulate_to_file
>>> cfg = eb.config.config_from_dict({"run": {"duration": 20.0, "seed": 3}})
>>> path = os.path.join(tempfile.mkdtemp(), "run.nc")
>>> s = simulate_to_file(path, cfg.array, cfg.motion, cfg.errors, **cfg.run, metadata={"config": cfg.document()})
>>> with load(path) as ds:
...     print(ds.omega_hat.shape, ds.omega_hat.attrs["units"], ds.attrs["seed"])
(80, 3) rad s-1 3
>>> again = load_config_of(path).simulate()
>>> with load(path) as ds:
...     print(np.array_equal(ds.omega_hat.values, again.omega_hat))
True
"""
from __future__ import annotations

# the readers live with the writers, in errbudget.analysis.runfiles; re-exported here
from .errors import InputError
from .analysis.runfiles import CSV_COLUMNS, LOAD_FORMATS, MAX_COMPRESSION, NPZ_ARRAYS, load, metadata_of  # noqa: F401
from .config import config_from_dict

__all__ = ["LOAD_FORMATS", "load", "load_config_of", "metadata_of"]


def load_config_of(path):
    """The configuration that made a result file, rebuilt from the document it stores.

    Parameters
    ----------
    path : str or path-like
        A ``.nc``, ``.zarr``, ``.npz`` or ``.csv`` result that stores ``config``
        (written by errbudget since it stores it: ``errbudget simulate``, or
        ``save(path, metadata={'config': cfg.document()})``).

    Returns
    -------
    errbudget.config.RunConfig
        ``config_from_dict`` of the document: its :meth:`~errbudget.config.RunConfig.simulate`
        repeats the run bit for bit (the same array, motion, sensors and ``[run]``
        settings: duration and dt in s, estimator, prior, seed, chunk).

    Raises
    ------
    TypeError
        ``path`` is not a str or path-like.
    ValueError
        Naming ``path``: as for :func:`load`; a file that stores no configuration
        document (written before errbudget stored it: the message gives the settings it
        has), or one that no longer validates (the configuration's own message).
    """
    meta = metadata_of(path)
    doc = meta.get("config")
    if not isinstance(doc, dict):
        has = ", ".join(sorted(meta)) or "none"
        raise InputError("path", f"{str(path)!r} stores no configuration document (a file written before errbudget "
                         f"recorded it, or not by errbudget simulate); the settings it has: {has}")
    try:
        return config_from_dict(doc)
    except (ValueError, TypeError) as exc:
        raise InputError("path", f"{str(path)!r}: its configuration document does not validate: {exc}") from None
