"""Run files: every file format errbudget writes and reads, in one module.

Writers: a run's result (:func:`write_result`, behind
:meth:`errbudget.analysis.simulation.SimulationResult.save`: ``.npz``, ``.csv``, ``.nc``),
a run streamed into NetCDF chunk by chunk (:func:`netcdf_writer`, behind
:func:`errbudget.analysis.simulation.simulate_to_file`; the variables of
:data:`NC_VARIABLES`), a sweep's :class:`xarray.Dataset` (:func:`write_dataset`, NetCDF or
Zarr). Every file goes to a temporary file in the target's directory, renamed over it
when complete (:mod:`errbudget._io`).

Readers: :func:`load` (``eb.load``) reads a result file by its extension, :func:`metadata_of`
its settings (see :mod:`errbudget.results`, which adds :func:`errbudget.results.load_config_of`,
the configuration that made it), :func:`open_dataset` a sweep's file.
"""
from __future__ import annotations

import contextlib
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

from ..errors import InputError, InputTypeError, kind_name
from .._io import atomic_dir, atomic_path, atomic_write, signals_held
from .._validate import as_bool, check_memory, format_bytes

__all__ = ["CSV_COLUMNS", "LOAD_FORMATS", "MAX_COMPRESSION", "NC_OVERHEAD", "NC_VARIABLES", "NPZ_ARRAYS",
           "RESULT_FORMATS", "STREAM_FORMATS", "NetCDFWriter", "block_rows", "check_result_path", "load",
           "metadata_of", "netcdf_writer", "open_dataset", "write_dataset", "write_result"]


# ------------------------------------------------------------------------------- run files written
#: the formats :meth:`SimulationResult.save` (and :func:`simulate_to_file`) write, by extension
RESULT_FORMATS = (".npz", ".csv", ".nc")
#: the formats :func:`simulate_to_file` streams (written as the run goes, in memory bounded by the chunk)
STREAM_FORMATS = (".nc",)


def check_result_path(path, name="path"):
    """Raise ValueError (naming ``name``) unless ``path`` ends in an extension of :data:`RESULT_FORMATS`.

    Parameters
    ----------
    path : str or path-like
    name : str
        The parameter or option named in the message.

    Raises
    ------
    TypeError
        ``path`` is not a str or a path-like object naming a str (bytes, None, a number...).
    """
    import os
    from pathlib import Path

    if not isinstance(path, (str, os.PathLike)) or not isinstance(os.fspath(path), str):
        raise InputTypeError(name, f"expected a file name (str or path-like), got {type(path).__name__} {path!r:.60}")
    suffix = Path(path).suffix.lower()
    if suffix not in RESULT_FORMATS:
        raise InputError(name, f"{str(path)!r} has extension {suffix or '(none)'!r}; expected one of "
                         f"{', '.join(RESULT_FORMATS)}")


# ------------------------------------------------------------------------------- NetCDF files
#: the variables of a NetCDF run file (:func:`simulate_to_file`, :meth:`SimulationResult.save`):
#: name -> (dimensions, CF units, long_name); ``W_hat`` and ``s_hat`` only with ``keep_W``
NC_VARIABLES = {
    "t": (("time",), "s", "time of the sample, n dt"),
    "omega": (("time", "component"), "rad s-1", "true angular velocity of the body, body frame"),
    "alpha": (("time", "component"), "rad s-2", "true angular acceleration of the body, body frame"),
    "omega_hat": (("time", "component"), "rad s-1", "estimated angular velocity, body frame"),
    "alpha_hat": (("time", "component"), "rad s-2", "estimated angular acceleration, body frame"),
    "W_hat": (("time", "row", "column"), "s-2", "least-squares W = [alpha]x + [omega]x^2 of the readings"),
    "s_hat": (("time", "component"), "m s-2", "least-squares specific force at the origin of the body frame"),
}
_NC_BLOCK_BYTES = 1 << 19  #: bytes of an HDF5 chunk of a variable: well inside HDF5's 1 MiB chunk cache
#: bytes of a NetCDF run beyond its samples, at most: the attributes, and the last HDF5 chunk of each of up to 7
#: variables allocated whole (``_NC_BLOCK_BYTES`` each; measured: 27 KiB beyond the samples at 80 samples, 0.6 MiB
#: at 8e4); and HDF5's index of the chunks, a thousandth of the samples' bytes at most
NC_OVERHEAD = 7 * _NC_BLOCK_BYTES + (1 << 20)


def block_rows(width):
    """Samples per HDF5 chunk of a variable of ``width`` floats per sample (a power of two, <= 512 KiB).

    Parameters
    ----------
    width : int

    Returns
    -------
    int
    """
    rows = max(1, _NC_BLOCK_BYTES // (8 * width))
    return 1 << (rows.bit_length() - 1)


class NetCDFWriter:
    """The chunks of a run written into an open h5netcdf file, in time order (see :func:`netcdf_writer`).

    Parameters
    ----------
    f : h5netcdf.File
        Open for writing.
    n : int
        Samples of the run.
    dt : float
        The sample interval, s.
    keep_W : bool
        Also the variables ``W_hat`` and ``s_hat``.
    """

    def __init__(self, f, n, dt, keep_W):
        import h5py

        self.f, self.n, self.dt, self.next, self.finished = f, n, dt, 0, False
        f.dimensions = {"time": n, "component": 3, **({"row": 3, "column": 3} if keep_W else {})}
        comp = f.create_variable("component", ("component",), dtype=h5py.string_dtype())
        comp[:] = np.array(["x", "y", "z"], dtype=object)
        comp.attrs["long_name"] = "body-frame axis"
        self.vars = {}
        for key, (dims, units, long_name) in NC_VARIABLES.items():
            if key in ("W_hat", "s_hat") and not keep_W:
                continue
            width = 9 if key == "W_hat" else 3 if len(dims) > 1 else 1
            rows = min(n, block_rows(width))
            v = f.create_variable(key, dims, dtype="f8", chunks=(rows,) + (3,) * (len(dims) - 1))
            v.attrs["units"] = units
            v.attrs["long_name"] = long_name
            if key != "t":
                v.attrs["coordinates"] = "t"  # CF: t is the time of every sample (an auxiliary coordinate)
            self.vars[key] = v

    def write(self, ch):
        """Write the chunk ``ch``, the next one in time order.

        Parameters
        ----------
        ch : errbudget.analysis.simulation.Chunk
        """
        self.write_samples(ch.start, ch.t, ch.omega, ch.alpha, ch.omega_hat, ch.alpha_hat, ch.x_hat)

    def write_samples(self, start, t, omega, alpha, omega_hat, alpha_hat, x_hat=None):
        """Write the samples ``start .. start + m - 1``, the next ones in time order (:meth:`write`'s chunk by
        its arrays).

        Parameters
        ----------
        start : int
            The index of the first sample.
        t : ndarray, shape (m,)
            Sample times, s.
        omega, alpha : ndarray, shape (m, 3)
            True angular velocity (rad/s) and acceleration (rad/s^2).
        omega_hat, alpha_hat : ndarray, shape (m, 3)
            Estimates, rad/s and rad/s^2.
        x_hat : ndarray, shape (m, 12), optional
            The least-squares ``[vec W; s]`` (read when the file keeps W).
        """
        m = len(t)
        if start != self.next or start + m > self.n:
            raise InputError("chunk", f"samples {start}..{start + m} do not follow {self.next} of {self.n}")
        sl = slice(start, start + m)
        v = self.vars
        with signals_held():  # see netcdf_writer
            v["t"][sl] = t
            v["omega"][sl], v["alpha"][sl] = omega, alpha
            v["omega_hat"][sl], v["alpha_hat"][sl] = omega_hat, alpha_hat
            if "W_hat" in v:
                v["W_hat"][sl] = x_hat[:, :9].reshape(m, 3, 3)
                v["s_hat"][sl] = x_hat[:, 9:]
        self.next += m

    def finish(self, meta, summary):
        """The global attributes (:func:`_nc_attrs`), once every sample is written.

        Parameters
        ----------
        meta : dict
            The run's settings.
        summary : dict
            Its :meth:`~errbudget.analysis.simulation.SimulationResult.summary`.
        """
        if self.next != self.n:
            raise InputError("chunk", f"{self.next} of {self.n} samples written")
        attrs = _nc_attrs(meta, summary)
        with signals_held():
            for key, value in attrs.items():
                self.f.attrs[key] = value
        self.finished = True


@contextlib.contextmanager
def netcdf_writer(path, n, dt, keep_W, overwrite, name="path"):
    """A :class:`NetCDFWriter` on a temporary file that replaces ``path`` once it is finished.

    An error or an interrupt inside the block, or a block that ends without
    :meth:`NetCDFWriter.finish`, leaves no file (and the previous ``path`` as it was).

    Parameters
    ----------
    path : path-like
    n : int
        Samples of the run.
    dt : float
        The sample interval, s.
    keep_W : bool
    overwrite : bool
    name : str
        The parameter named in errors.

    Yields
    ------
    NetCDFWriter
    """
    import h5netcdf

    with atomic_path(path, overwrite, name) as tmp:
        f = None
        try:
            # every h5netcdf call runs with the signals held: an interrupt lands between calls, never inside
            # h5py's bookkeeping (inside close it once left the file half closed, and its __del__ then raised)
            with signals_held():
                f = h5netcdf.File(tmp, "w")
                w = NetCDFWriter(f, n, dt, keep_W)
            yield w
            if not w.finished:
                raise InputError(name, "the run ended before its last sample; nothing written")
        finally:
            if f is not None:
                with signals_held():
                    f.close()


def _nc_attr(value):
    """A setting as a NetCDF attribute: str, int64, float64, a float array, or JSON text (None: left out)."""
    import json

    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return json.dumps(bool(value))
    if isinstance(value, (int, np.integer)):
        return np.int64(value) if -(1 << 63) <= int(value) < (1 << 63) else str(int(value))
    if isinstance(value, (float, np.floating)):
        return float(value)
    if (isinstance(value, (list, tuple)) and value and all(isinstance(x, (int, float, np.integer, np.floating))
                                                           and not isinstance(x, (bool, np.bool_)) for x in value)):
        return np.array(value, dtype=float)
    return json.dumps(value, default=str)


def _nc_attrs(meta, summary):
    """The global attributes of a NetCDF run file: its conventions, the settings ``meta`` and the ``summary``.

    ``config`` (the configuration document) is JSON text; ``seed`` an integer where it is one; the
    summary's numbers as numbers (``rms_error``, ``mean_error``: 3 floats), its ``warnings`` as JSON text.
    """
    from .._version import __version__

    attrs = {"title": "errbudget simulation run", "Conventions": "CF-1.10", "source": f"errbudget {__version__}"}
    if isinstance(meta.get("command"), str):
        attrs["history"] = meta["command"]
    for key, value in {**meta, **summary}.items():
        if key == "seed" and isinstance(value, str) and value.isdigit():  # the run's repr of an integer seed
            value = int(value)
        a = _nc_attr(value)
        if a is not None:
            attrs[key] = a
    return attrs


def write_result(result, path, metadata=None, overwrite=False):
    """Write a run to a file whose format follows its extension, atomically
    (:meth:`errbudget.analysis.simulation.SimulationResult.save`, which documents the formats).

    Parameters
    ----------
    result : errbudget.analysis.simulation.SimulationResult
    path : str or path-like
        Ends in ``.npz``, ``.csv`` or ``.nc``.
    metadata : dict, optional
        More settings to record.
    overwrite : bool
        Replace an existing file (default: refuse it).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    check_result_path(path)
    path = Path(path)
    overwrite = as_bool(overwrite, "overwrite")
    if metadata is not None and not isinstance(metadata, dict):
        raise InputTypeError("metadata", f"expected a dict, got {type(metadata).__name__}")
    meta = {**result.meta, **(metadata or {})}
    if path.suffix.lower() == ".nc":
        n = len(result.omega_hat)
        keep_W = result.W_hat is not None
        block = block_rows(9 if keep_W else 3)
        with netcdf_writer(path, n, result.dt, keep_W, overwrite) as w:
            for i in range(0, n, block):  # blocks of samples: no copy of the whole run
                sl = slice(i, min(i + block, n))
                x = (np.concatenate([result.W_hat[sl].reshape(-1, 9), result.s_hat[sl]], axis=1) if keep_W
                     else None)
                w.write_samples(i, result.t[sl], np.asarray(result.omega[sl]), np.asarray(result.alpha[sl]),
                                result.omega_hat[sl], result.alpha_hat[sl], x)
            w.finish(meta, result.summary())
        return path
    if path.suffix.lower() == ".npz":
        with atomic_write(path, "wb", overwrite, "path") as fh:  # a file object: numpy adds no second extension
            arrays = {"t": result.t, "omega": np.asarray(result.omega), "alpha": np.asarray(result.alpha),
                      "omega_hat": result.omega_hat, "alpha_hat": result.alpha_hat}
            if result.W_hat is not None:
                arrays["W_hat"], arrays["s_hat"] = result.W_hat, result.s_hat
            arrays["meta_json"] = np.array(json.dumps(meta, default=str))
            np.savez(fh, **arrays)
        return path
    names = ["t_s"] + [f"{q}_{c}" for q in ("omega", "alpha", "omega_hat", "alpha_hat") for c in "xyz"]
    header = "\n".join(f"{k}: {json.dumps(v, default=str)}" for k, v in meta.items())
    with atomic_write(path, "w", overwrite, "path") as fh:
        cols = [result.t[:, None], np.asarray(result.omega), np.asarray(result.alpha), result.omega_hat,
                result.alpha_hat]
        np.savetxt(fh, np.hstack(cols), delimiter=",", header=header + "\n" + ",".join(names), comments="# ",
                   fmt="%.17g")  # the column names are the last '# ' line: numpy.loadtxt reads the numbers
    return path


# ------------------------------------------------------------------------------- run files read
#: the extensions :func:`load` reads
LOAD_FORMATS = (".nc", ".zarr", ".npz", ".csv")


def _path(path, name="path"):
    """``path`` checked: a str or path-like naming an existing file (a directory for ``.zarr``) of a known extension."""
    if not isinstance(path, (str, os.PathLike)) or not isinstance(os.fspath(path), str):
        raise InputTypeError(name, f"expected a file name (str or path-like), got {type(path).__name__} {path!r:.60}")
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in LOAD_FORMATS:
        raise InputError(name, f"{str(p)!r} has extension {suffix or '(none)'!r}; expected one of "
                         f"{', '.join(LOAD_FORMATS)}")
    if not p.exists():
        raise InputError(name, f"{str(p)!r} does not exist")
    if suffix == ".zarr" and not p.is_dir():
        raise InputError(name, f"{str(p)!r} is not a Zarr store (a directory)")
    if suffix != ".zarr" and not p.is_file():
        raise InputError(name, f"{str(p)!r} is not a regular file")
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
    what = f"{kind_name(exc)}: {exc}" if str(exc) else kind_name(exc)
    return InputError("path", f"{str(p)!r} is not a readable errbudget result: it cannot be read as {suffix} "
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
        raise InputError("path", f"{str(p)!r}: its settings cannot be read ({exc})") from None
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


# ------------------------------------------------------------------------------- sweep files
def write_dataset(ds, out):
    """Write the Dataset to ``out`` whole or not at all (:func:`errbudget._io.atomic_path` for NetCDF,
    :func:`errbudget._io.atomic_dir` for a Zarr store); the caller has refused a file of another sweep already.

    Parameters
    ----------
    ds : xarray.Dataset
    out : pathlib.Path
        ``.nc`` (NetCDF, h5netcdf) or ``.zarr`` (Zarr format 2, consolidated).
    """
    if out.suffix == ".nc":
        with atomic_path(out, overwrite=True, name="out") as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
        return
    with atomic_dir(out) as tmp:
        ds.to_zarr(tmp, mode="w", zarr_format=2, consolidated=True)  # format 2: a settled specification


def open_dataset(out):
    """A sweep's file read back: a Zarr store opened lazily, a NetCDF file loaded whole (and closed).

    Parameters
    ----------
    out : pathlib.Path
        ``.nc`` or ``.zarr``.

    Returns
    -------
    xarray.Dataset
    """
    import xarray as xr

    if out.suffix == ".zarr":
        return xr.open_zarr(out)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        return ds.load()
