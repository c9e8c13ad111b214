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

import itertools
import json
import math
import os
import struct
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np

from ._validate import check_memory, format_bytes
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


class _Refused(ValueError):
    """A refusal of ours inside a reader's ``try`` (passed on as it is, not as a damaged file)."""


#: what the readers raise on a damaged file: numpy and zipfile (BadZipFile, EOFError, zlib.error, an unsupported
#: compression), h5py through h5netcdf (OSError, RuntimeError), xarray and zarr (ValueError, KeyError, TypeError)
_DAMAGE = (OSError, EOFError, RuntimeError, ValueError, KeyError, TypeError, IndexError, NotImplementedError,
           zipfile.BadZipFile, zlib.error, struct.error)
#: the arrays of an errbudget ``.npz`` (:meth:`errbudget.analysis.simulation.SimulationResult.save`) and the number of
#: dimensions of each; ``meta_json`` (0), ``W_hat`` (3) and ``s_hat`` (2) may be there too
NPZ_ARRAYS = {"t": 1, "omega": 2, "alpha": 2, "omega_hat": 2, "alpha_hat": 2}
_NPZ_OPTIONAL = {"meta_json": 0, "W_hat": 3, "s_hat": 2}
#: the largest ratio of a member's size to its compressed size: deflate (``numpy.savez_compressed``) cannot pass
#: 1032:1; beyond it (bzip2, lzma) a small file would decompress to a large one (a zip bomb)
MAX_COMPRESSION = 1100
#: the columns of a result ``.csv``: t, omega, alpha, omega_hat, alpha_hat
CSV_COLUMNS = 13
#: lines of a ``.csv`` read for its settings (its ``# key: value`` lines)
_CSV_HEADER_LINES = 10_000


def _budget(nbytes, what):
    """:func:`errbudget._validate.check_memory` naming ``path``, its refusal passed on by the readers' ``try``."""
    try:
        check_memory(nbytes, "path", what)
    except ValueError as exc:
        raise _Refused(str(exc)) from None


def _damaged(p, suffix, exc):
    what = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    return ValueError(f"path: {str(p)!r} is not a readable errbudget result: it cannot be read as {suffix} "
                      f"({' '.join(what.split())[:300]})")


def _check_npz(p):
    """The names of the arrays of the ``.npz`` ``p``, after checking from the zip's directory and each member's
    ``.npy`` header (nothing is decompressed beyond the headers) that it is an errbudget result that fits the memory
    budget: the arrays of :data:`NPZ_ARRAYS`, of float64 and one length, each member's size that of its header, no
    compression beyond :data:`MAX_COMPRESSION`, their total within :func:`errbudget._validate.memory_limit`.

    Raises
    ------
    ValueError
        Naming ``path``: a damaged file (the reader's message), not an errbudget result (what it lacks), too large
        for the memory budget (the bytes it needs).
    """
    from numpy.lib import format as npf

    label = f"path: {str(p)!r}"
    shapes, total = {}, 0.0
    with zipfile.ZipFile(p) as zf:
        for info in zf.infolist():
            total += info.file_size
            if info.file_size > MAX_COMPRESSION * max(info.compress_size, 1):
                raise _Refused(f"{label} is not a readable errbudget result: member {info.filename!r} would "
                               f"decompress {info.compress_size} bytes to {format_bytes(info.file_size)} (more than "
                               f"{MAX_COMPRESSION}:1, beyond any numpy.savez_compressed output: a zip bomb?)")
            name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            with zf.open(info) as fh:
                version = npf.read_magic(fh)
                if version == (1, 0):
                    shape, _, dtype = npf.read_array_header_1_0(fh)
                elif version == (2, 0):
                    shape, _, dtype = npf.read_array_header_2_0(fh)
                else:
                    raise ValueError(f"member {info.filename!r}: .npy format version {version} (errbudget writes "
                                     "1.0 and 2.0)")
                offset = fh.tell()
            if dtype.hasobject:
                raise ValueError(f"member {info.filename!r} holds Python objects (dtype {dtype})")
            nbytes = math.prod(shape) * dtype.itemsize
            if info.file_size != offset + nbytes:
                raise ValueError(f"member {info.filename!r}: its header declares shape {shape} of {dtype} "
                                 f"({format_bytes(nbytes)}) but the member holds {info.file_size - offset} bytes of data")
            shapes[name] = (shape, dtype)
    _budget(total, f"the arrays of {str(p)!r}")
    missing = [k for k in NPZ_ARRAYS if k not in shapes]
    if missing:
        raise _Refused(f"{label} is not a readable errbudget result: it has no {', '.join(missing)} (it holds "
                       f"{', '.join(sorted(shapes)) or 'nothing'})")
    n = shapes["t"][0][:1]
    for k, (shape, dtype) in shapes.items():
        ndim = {**NPZ_ARRAYS, **_NPZ_OPTIONAL}.get(k)
        if ndim is None:
            continue  # another array: read as it is
        want = () if k == "meta_json" else n + (3,) * (ndim - 1)
        if (k == "meta_json" and (shape != () or dtype.kind != "U")) or (
                k != "meta_json" and (shape != want or dtype != np.float64)):
            raise _Refused(f"{label} is not a readable errbudget result: {k} has shape {shape} of {dtype} (expected "
                           f"{'a string' if k == 'meta_json' else f'{want} of float64'})")
    return set(shapes)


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
        Naming ``path``: another extension, a file that does not exist or is not a
        regular file; a damaged file or one that is not an errbudget result (``is not a
        readable errbudget result``, with the reader's message or what it lacks: an
        ``.npz`` is checked from its zip directory and its arrays' headers before
        anything is read, :func:`_check_npz`); a file whose arrays would exceed the
        memory budget (:func:`errbudget._validate.check_memory`, the bytes they need).
        A ``.nc`` or ``.zarr`` is opened lazily: damage in its samples (not in its
        structure) is found when they are read, by xarray.
    """
    p, suffix = _path(path)
    try:
        if suffix in (".nc", ".zarr"):
            return _open_xarray(p, suffix)
        if suffix == ".npz":
            _check_npz(p)
            with np.load(p, allow_pickle=False) as f:
                return {k: f[k] for k in f.files}
        _budget(8.0 * os.stat(p).st_size, f"the table of {str(p)!r} (at most 8 bytes a character of it)")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # numpy's "input contained no data": refused just below
            table = np.loadtxt(p, delimiter=",", ndmin=2)
        if table.shape[0] == 0 or table.shape[1] != CSV_COLUMNS:
            raise _Refused(f"path: {str(p)!r} is not a readable errbudget result: a table of {table.shape[0]} rows "
                           f"and {table.shape[1]} columns (expected rows of {CSV_COLUMNS})")
        return table
    except _Refused:
        raise
    except _DAMAGE as exc:
        raise _damaged(p, suffix, exc) from None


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
            if "meta_json" not in _check_npz(p):
                return {}
            with np.load(p, allow_pickle=False) as f:
                text = str(f["meta_json"])
        else:
            return _csv_metadata(p)
    except _Refused:
        raise
    except _DAMAGE as exc:
        raise _damaged(p, suffix, exc) from None
    try:
        meta = json.loads(text)
        if not isinstance(meta, dict):
            raise ValueError(f"meta_json is a JSON {type(meta).__name__}, not an object")
    except ValueError as exc:
        raise ValueError(f"path: {str(p)!r}: its settings cannot be read ({exc})") from None
    return {k: _decode(v) for k, v in meta.items()}


def _csv_metadata(p):
    """The ``# key: value`` lines before the column names (the last ``# `` line) of a result ``.csv``."""
    lines = []
    with open(p, encoding="utf-8") as fh:
        for line in itertools.islice(fh, _CSV_HEADER_LINES):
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
