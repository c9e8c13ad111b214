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

import json
import os
from pathlib import Path

import numpy as np

from .config import config_from_dict

__all__ = ["LOAD_FORMATS", "load", "load_config_of", "metadata_of"]

#: the extensions :func:`load` reads
LOAD_FORMATS = (".nc", ".zarr", ".npz", ".csv")


def _path(path, name="path"):
    """``path`` checked: a str or path-like naming an existing file (a directory for ``.zarr``) of a known extension."""
    if not isinstance(path, (str, os.PathLike)) or not isinstance(os.fspath(path), str):
        raise TypeError(f"{name}: expected a file name (str or path-like), got {type(path).__name__} {path!r:.60}")
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in LOAD_FORMATS:
        raise ValueError(f"{name}: {str(p)!r} has extension {suffix or '(none)'!r}; expected one of "
                         f"{', '.join(LOAD_FORMATS)}")
    if not p.exists():
        raise ValueError(f"{name}: {str(p)!r} does not exist")
    if suffix == ".zarr" and not p.is_dir():
        raise ValueError(f"{name}: {str(p)!r} is not a Zarr store (a directory)")
    if suffix != ".zarr" and not p.is_file():
        raise ValueError(f"{name}: {str(p)!r} is not a regular file")
    return p, suffix


def _open_xarray(p, suffix):
    import xarray as xr

    if suffix == ".nc":
        return xr.open_dataset(p, engine="h5netcdf", decode_timedelta=False)  # t is a float in s, not a timedelta
    return xr.open_zarr(p, consolidated=_consolidated(p), decode_timedelta=False)


def _consolidated(p):
    """Whether the Zarr store ``p`` has consolidated metadata (v2 ``.zmetadata``, or v3's in the root
    ``zarr.json``): asked for exactly, so that xarray neither warns nor guesses."""
    if (p / ".zmetadata").is_file():
        return True
    try:
        with open(p / "zarr.json", encoding="utf-8") as fh:
            return bool(json.load(fh).get("consolidated_metadata"))
    except (OSError, ValueError, AttributeError):
        return False


def load(path):
    """Read a result file back, by its extension.

    Parameters
    ----------
    path : str or path-like
        A ``.nc``, ``.zarr``, ``.npz`` or ``.csv`` result (:data:`LOAD_FORMATS`).

    Returns
    -------
    xarray.Dataset or dict or numpy.ndarray
        ``.nc``, ``.zarr``: an :class:`xarray.Dataset` opened lazily (variables ``t``
        in s, ``omega``, ``omega_hat`` in rad/s and ``alpha``, ``alpha_hat`` in
        rad/s^2, dims (time, component); its ``attrs`` hold the settings, ``config``
        the configuration document as JSON text); close it when done. ``.npz``: a dict
        of ndarrays, as :func:`numpy.load` gives them. ``.csv``: an ndarray (n, 13), as
        :func:`numpy.loadtxt` gives it. :func:`metadata_of` decodes the settings of
        any of them, :func:`load_config_of` rebuilds the configuration.

    Raises
    ------
    TypeError
        ``path`` is not a str or path-like.
    ValueError
        Naming ``path``: another extension, a file that does not exist, or that
        cannot be read in its format (the reader's message).
    """
    p, suffix = _path(path)
    try:
        if suffix in (".nc", ".zarr"):
            return _open_xarray(p, suffix)
        if suffix == ".npz":
            with np.load(p, allow_pickle=False) as f:
                return {k: f[k] for k in f.files}
        return np.loadtxt(p, delimiter=",", ndmin=2)
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"path: {str(p)!r} cannot be read as {suffix} ({exc})") from None


def _decode(value):
    """A stored setting as data: JSON text of an object or a list decoded, numpy scalars and arrays as Python."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, str) and value[:1] in ("{", "["):
        try:
            return json.loads(value)
        except ValueError:
            return value
    return value


def metadata_of(path):
    """The settings stored in a result file, decoded.

    Parameters
    ----------
    path : str or path-like
        A ``.nc``, ``.zarr``, ``.npz`` or ``.csv`` result.

    Returns
    -------
    dict
        The NetCDF/Zarr global attributes, the ``meta_json`` of an ``.npz`` or the
        ``# key: value`` lines of a ``.csv``; JSON text of an object or a list is
        decoded (``config``: the configuration document as a dict; ``array``; the
        summary's ``warnings``), numbers as Python numbers and lists. Empty for a file
        that records none.

    Raises
    ------
    TypeError, ValueError
        As for :func:`load`.
    """
    p, suffix = _path(path)
    try:
        if suffix in (".nc", ".zarr"):
            with _open_xarray(p, suffix) as ds:
                return {k: _decode(v) for k, v in ds.attrs.items()}
        if suffix == ".npz":
            with np.load(p, allow_pickle=False) as f:
                if "meta_json" not in f.files:
                    return {}
                meta = json.loads(str(f["meta_json"]))
            return {k: _decode(v) for k, v in meta.items()}
        return _csv_metadata(p)
    except (OSError, KeyError) as exc:
        raise ValueError(f"path: {str(p)!r} cannot be read as {suffix} ({exc})") from None
    except ValueError as exc:
        raise ValueError(f"path: {str(p)!r}: its settings cannot be read ({exc})") from None


def _csv_metadata(p):
    """The ``# key: value`` lines before the column names (the last ``# `` line) of a result ``.csv``."""
    lines = []
    with open(p, encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            lines.append(line[1:].strip())
    meta = {}
    for line in lines[:-1]:  # the last '# ' line holds the column names
        key, sep, value = line.partition(": ")
        if not sep:
            continue
        try:
            meta[key] = _decode(json.loads(value))
        except ValueError:
            meta[key] = value
    return meta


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
        raise ValueError(f"path: {str(path)!r} stores no configuration document (a file written before errbudget "
                         f"recorded it, or not by errbudget simulate); the settings it has: {has}")
    try:
        return config_from_dict(doc)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"path: {str(path)!r}: its configuration document does not validate: {exc}") from None
