"""Parameter sweeps on Dask: a base configuration, axes over config keys, one task per point.

A sweep is a TOML file: a run configuration (the sections ``[array]``, ``[motion]``,
``[sensors]``, ``[run]`` of :mod:`errbudget.config`, or ``[sweep] base = "file.toml"``
with these sections over it), plus

.. code-block:: toml

    [sweep]
    task = "ensemble"      # budget | datasheet | ensemble | simulate | stability | design
    seed = 0               # every point's streams: SeedSequence(seed, spawn_key=(point,))
    sampling = "grid"      # grid (the product of the axes) | random | sobol | halton | lhs
    points = 64            # sampled designs only (scipy.stats.qmc for sobol, halton, lhs)

    [task]                 # the task's options (see TASKS), e.g.
    members = 2000

    [[axis]]
    key = "array.l"        # section.key of the configuration
    values = [0.5, 1.0, 2.0]           # grid: the values (numbers, or strings with units)
    # lo = 0.1, hi = 2.0, scale = "log" # sampled: the range, linear or log

:func:`sweep` runs the points on a ``dask.distributed`` cluster (a local cluster of one
process per core by default, reachable only over TLS with credentials made for it, or
``client=`` / ``scheduler=`` an existing one, with ``security=``) and writes
an :class:`xarray.Dataset` (dimensions: the axes for a grid, ``point`` for a sampled
design, plus ``component`` or ``tau`` where the task has them; every variable with
``units`` and ``long_name``) as NetCDF (``.nc``, h5netcdf) or Zarr (``.zarr``), the
sweep's document, seed and provenance in its attributes.

Each finished point is stored at once, atomically, beside the output
(``<out>.parts/``); an interrupted sweep started again with the same file and the same
sweep computes only the missing points, and the numbers do not depend on the number of
workers, the order of completion or restarts. A point that raises is recorded with its
message (``error``) and the sweep goes on; Dask retries the points of a worker that
dies.

The ``datasheet`` and ``stability`` tasks give the Allan deviation at the averaging times
of the option ``taus`` (s; default: multiples of the first point's ``dt``, 10 a decade
up to 1e6 dt for ``datasheet``, powers of two of dt up to half the run for
``stability``), NaN at a time that is no multiple of the point's own ``dt``.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import shutil
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, InputTypeError, kind_name
from ._io import replace_text
from ._validate import check_disk, check_work
from .analysis.runfiles import open_dataset as _open
from .analysis.runfiles import write_dataset as _write
from .experiments.engine import (CONNECT_TIMEOUT, WORKER_ENV, PlanBatch, UnsecuredSchedulerWarning,  # noqa: F401
                                 local_cluster, run_plans)  # the engine lives beside the plans; re-exported here
from .experiments.engine import connect as _client
from .experiments.engine import local_cluster_with as _local_cluster  # noqa: F401  (benchmarks/bench_sweep.py)
from .experiments.engine import refuse_lone_security as _refuse_lone_security
from .experiments.engine import scheduler_security as _scheduler_security
from .experiments.sweep_tasks import TASKS, Output  # the tasks; re-exported here

__all__ = ["SAMPLINGS", "TASKS", "Axis", "Output", "PlanBatch", "SweepSpec", "UnsecuredSchedulerWarning", "load_sweep",
           "local_cluster", "point_seed", "run_plans", "run_point", "sweep", "sweep_from_dict"]

SAMPLINGS = ("grid", "random", "sobol", "halton", "lhs")
#: the largest number of points of one sweep: every point's configuration is validated when the sweep is read
#: (:func:`errbudget.config.config_from_dict`, 0.3 ms a point: a sobol sweep of 1e4 points of two axes read in
#: 4.0 s on the idle development machine, 1 s of it imports, 2e4 in 7.1 s; 1e5 took 36.5 s, 1e6 over 120 s)
MAX_POINTS = 10_000
#: what a point of a task costs in samples simulated or drawn (the work budget, :func:`errbudget._validate.check_work`):
#: ``simulate`` and ``stability`` the run's samples, ``ensemble`` its members; the analytic tasks count as one
_WORK = {"simulate": lambda cfg, opts: cfg.n_samples, "stability": lambda cfg, opts: cfg.n_samples,
         "ensemble": lambda cfg, opts: opts.get("members", 1000)}
#: the disk a point takes at most while the sweep runs, bytes: its part (a small JSON file: a block of the file
#: system, 4 KiB, and 32 bytes of text a value) and 8 bytes a value in the result
_PART_BYTES, _VALUE_BYTES = 4096, 40
def _config_sections():
    """The configuration's sections a sweep may set (those of :data:`errbudget.config.keys.CONFIG_KEYS`; not
    ``[report]``, which sets no run)."""
    from .config.keys import CONFIG_KEYS

    return tuple(s for s in CONFIG_KEYS if s != "report")


# ---------------------------------------------------------------------------------------------------- spec
@dataclass
class Axis:
    """One axis of a sweep.

    Attributes
    ----------
    key : str
        The configuration key, ``section.key``.
    values : list
        A grid's values (numbers, strings with units, vectors).
    lo, hi : float or None
        A sampled design's range, in the key's plain unit.
    scale : {'linear', 'log'}
    """

    key: str
    values: list = field(default_factory=list)
    lo: float | None = None
    hi: float | None = None
    scale: str = "linear"

    @property
    def name(self):
        """The dimension (or coordinate) name: ``array_l`` for ``array.l``."""
        return self.key.replace(".", "_")


@dataclass
class SweepSpec:
    """A parsed sweep (see the module docstring).

    Attributes
    ----------
    task : str
    seed : int
    sampling : str
    n_points : int or None
        Sampled designs only.
    options : dict
        The task's options.
    axes : list of Axis
    base : dict
        The base configuration document (sections array, motion, sensors, run).
    source : pathlib.Path or None
        The sweep file (relative paths of the base are read from its directory).
    document : dict
        The sweep as read, for the result's attributes.
    """

    task: str
    seed: int
    sampling: str
    n_points: int | None
    options: dict
    axes: list
    base: dict
    source: Path | None = None
    document: dict = field(default_factory=dict)

    @property
    def digest(self):
        """A hash of what determines the numbers (the document, the base): identifies the sweep's files."""
        text = json.dumps({"doc": self.document, "base": self.base}, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def point_values(self):
        """The axes' values at every point: a list (one per point) of tuples (one per axis)."""
        cached = self.__dict__.get("_points")
        if cached is None:
            cached = self.__dict__["_points"] = self._point_values()
        return cached

    def _point_values(self):
        if self.sampling == "grid":
            return list(itertools.product(*(a.values for a in self.axes)))
        u = _unit_samples(self.sampling, len(self.axes), self.n_points, self.seed)
        cols = []
        for a, x in zip(self.axes, u.T):  # per axis, vectorised: the same float operations as per point
            if a.scale == "log":
                lo, hi = math.log(a.lo), math.log(a.hi)
                cols.append([math.exp(v) for v in (lo + x * (hi - lo)).tolist()])
            else:
                cols.append((a.lo + x * (a.hi - a.lo)).tolist())
        return list(zip(*cols))

    def output_bytes(self):
        """The disk the sweep takes at most while it runs, bytes (an estimate: each point's part beside the output,
        a block of 4 KiB and 32 bytes a value, and 8 bytes a value in the result).

        Returns
        -------
        float
        """
        opts = self.options_for()
        extra = {"component": 3, "tau": len(opts.get("taus", []))}
        values = sum(math.prod(extra[d] for d in o.dims) for o in TASKS[self.task][1].values())
        return float(math.prod(self.shape())) * (_PART_BYTES + _VALUE_BYTES * values)

    def shape(self):
        """The grid's shape (one length per axis), or ``(n_points,)`` for a sampled design."""
        return tuple(len(a.values) for a in self.axes) if self.sampling == "grid" else (self.n_points,)

    def config_document(self, values):
        """The configuration document of a point: the base with each axis key set to its value.

        Parameters
        ----------
        values : sequence
            One value per axis.

        Returns
        -------
        dict
        """
        doc = copy.deepcopy(self.base)
        for a, v in zip(self.axes, values):
            section, key = a.key.split(".", 1)
            doc.setdefault(section, {})[key] = v
        return doc

    def config(self, index, values=None):
        """The configuration of one point.

        Parameters
        ----------
        index : int
            The point (row-major over a grid's axes).
        values : sequence, optional
            Its axis values (default: from :meth:`point_values`).

        Returns
        -------
        errbudget.config.RunConfig

        Raises
        ------
        ValueError, TypeError
            The configuration's own, prefixed ``sweep point <index> (<key> = <value>, ...)``.
        """
        from .config import config_from_dict
        from .errors import prefixed

        values = self.point_values()[index] if values is None else values
        try:
            return config_from_dict(self.config_document(values), source=self.source)
        except (ValueError, TypeError) as exc:
            where = ", ".join(f"{a.key} = {_show(v)}" for a, v in zip(self.axes, values))
            raise prefixed(exc, f"sweep point {index} ({where})") from None

    def options_for(self):
        """The task's options, with the defaults that depend on the base (the tau grid)."""
        cached = self.__dict__.get("_options")
        if cached is None:
            cached = self.__dict__["_options"] = self._options()
        return dict(cached)

    def _options(self):
        opts = dict(self.options)
        if self.task in ("datasheet", "stability") and "taus" not in opts:
            cfg = self.config(0)
            dt, T = cfg.run["dt"], cfg.run["duration"]
            if self.task == "stability":
                n = int(round(T / dt))
                opts["taus"] = [dt * 2**k for k in range(int(math.log2(max(n // 2, 1))) + 1)]
            else:  # multiples of dt (the Allan budget's only averaging times), 10 a decade up to 1e6 dt
                opts["taus"] = (dt * np.unique(np.round(np.geomspace(1.0, 1e6, 61)))).tolist()
        return opts


def _show(v):
    return repr(v) if isinstance(v, str) else f"{v:g}" if isinstance(v, float) else str(v)


def _unit_samples(sampling, d, n, seed):
    """``(n, d)`` points in the unit cube: random (numpy), or a scrambled Sobol, Halton or Latin hypercube."""
    if sampling == "random":
        return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2**31 - 1,))).random((n, d))
    from scipy.stats import qmc

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2**31 - 1,)))
    engine = {"sobol": qmc.Sobol, "halton": qmc.Halton, "lhs": qmc.LatinHypercube}[sampling](d=d, seed=rng)
    return engine.random(n)


def load_sweep(path):
    """Read a sweep file (TOML).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    SweepSpec

    Raises
    ------
    TypeError
        ``path`` not a str or path-like.
    ValueError
        The file (or its ``[sweep] base``) cannot be read or is not TOML (nested too deeply
        included); a bad ``[sweep]``, ``[task]`` or
        ``[[axis]]`` (named: ``sweep axis 'array.foo': ...``); a point whose
        configuration the validation refuses (``sweep point 3 (array.l = -1): ...``).
    """
    from .config.files import as_path, read_text

    path = as_path(path, "path")
    text = read_text(path, f"sweep {str(path)!r}")  # a regular file within MAX_FILE_BYTES, checked before it is opened
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"sweep {str(path)!r}: invalid TOML: {exc}") from None
    except RecursionError:  # as the config loader (errbudget.config.load_config): tomllib recurses per level
        raise ValueError(f"sweep {str(path)!r}: invalid TOML: nested too deeply") from None
    return sweep_from_dict(data, source=path)


def sweep_from_dict(data, source=None):
    """Build a :class:`SweepSpec` from a parsed sweep document (see :func:`load_sweep`).

    Parameters
    ----------
    data : dict
    source : path-like, optional
        The file it came from.

    Returns
    -------
    SweepSpec
    """
    if not isinstance(data, dict):
        raise InputTypeError("sweep", f"expected a table, got {type(data).__name__}")
    sections = _config_sections()
    head, task, seed, sampling, n_points = _sweep_head(data, sections)
    source = None if source is None else Path(source)
    base = _sweep_base(head, source)
    for s in sections:
        if s in data:
            base.setdefault(s, {}).update(data[s])
    options = data.get("task", {})
    if not isinstance(options, dict):
        raise ValueError("sweep [task]: expected a table of the task's options")
    axes = []
    raw_axes = data.get("axis", [])
    if not isinstance(raw_axes, list) or not raw_axes:
        raise ValueError("sweep [[axis]]: expected at least one axis (a [[axis]] table with key and values)")
    for i, ax in enumerate(raw_axes):
        axes.append(_axis(ax, i, sampling))
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise ValueError(f"sweep [[axis]]: a key appears twice: {keys}")
    spec = SweepSpec(task, seed, sampling, n_points, options, axes, base, source,
                     document={k: v for k, v in data.items() if k not in sections})
    n = int(np.prod(spec.shape()))
    if n > MAX_POINTS:
        raise ValueError(f"sweep [[axis]]: {n} points, more than {MAX_POINTS}")
    _check_axis_keys(axes, base, source)
    _check_sweep_work(spec, task, options, n)
    return spec


def _sweep_head(data, sections):
    """``(head, task, seed, sampling, points)`` of a sweep document: its ``[sweep]`` table and values, checked
    (after its sections)."""
    known = {"sweep", "task", "axis", *sections}
    for k in data:
        if k not in known:
            raise ValueError(f"sweep [{k}]: unknown section; expected [sweep], [task], [[axis]] or a config section "
                             f"({', '.join('[' + s + ']' for s in sections)})")
    head = data.get("sweep", {})
    for k in head:
        if k not in ("task", "seed", "sampling", "points", "base"):
            raise ValueError(f"sweep [sweep] {k}: unknown key; expected task, seed, sampling, points or base")
    task = head.get("task")
    if task not in TASKS:
        raise ValueError(f"sweep [sweep] task: expected one of {', '.join(map(repr, TASKS))}, got {task!r}")
    seed = head.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"sweep [sweep] seed: expected an integer >= 0, got {seed!r}")
    sampling = head.get("sampling", "grid")
    if sampling not in SAMPLINGS:
        raise ValueError(f"sweep [sweep] sampling: expected one of {', '.join(map(repr, SAMPLINGS))}, got {sampling!r}")
    n_points = head.get("points")
    if sampling == "grid":
        if n_points is not None:
            raise ValueError("sweep [sweep] points: a grid's points are the product of its axes (give values)")
    elif isinstance(n_points, bool) or not isinstance(n_points, int) or not 1 <= n_points <= MAX_POINTS:
        raise ValueError(f"sweep [sweep] points: expected an integer 1..{MAX_POINTS} for sampling {sampling!r}, "
                         f"got {n_points!r}")
    return head, task, seed, sampling, n_points


def _sweep_base(head, source):
    """The configuration that ``[sweep] base`` names (a TOML file, relative to the sweep file's ``source``), as a
    dict (empty without it)."""
    if "base" not in head:
        return {}
    from .config.files import read_text

    if not isinstance(head["base"], str):
        raise ValueError(f"sweep [sweep] base: expected a path string, got {head['base']!r:.60}")
    bpath = Path(head["base"])
    if source is not None and not bpath.is_absolute():
        bpath = source.parent / bpath
    text = read_text(bpath, f"sweep [sweep] base: {bpath}")  # as the sweep file: a regular file, bounded
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"sweep [sweep] base: {bpath}: {exc}") from None
    except RecursionError:
        raise ValueError(f"sweep [sweep] base: {bpath}: invalid TOML: nested too deeply") from None


def _check_axis_keys(axes, base, source):
    """A ValueError naming the axis whose key the configuration does not know, before any point is run."""
    from .config import config_from_dict

    for a in axes:  # an unknown key is named by its axis, before any point
        first = a.values[0] if a.values else a.lo
        section, key = a.key.split(".", 1)
        probe = copy.deepcopy(base)
        probe.setdefault(section, {})[key] = first
        try:
            config_from_dict(probe, source=source)
        except (ValueError, TypeError) as exc:
            if "unknown key" in str(exc) or "unknown section" in str(exc) or "not used by" in str(exc):
                raise ValueError(f"sweep axis {a.key!r}: {exc}") from None


def _check_sweep_work(spec, task, options, n):
    """Every point's configuration built (each refusal named by its point), and the sweep's total work checked
    (:func:`errbudget._validate.check_work`)."""
    work, most = 0.0, 0.0
    per_point = _WORK.get(task, lambda cfg, opts: 1)
    for i, values in enumerate(spec.point_values()):  # every point validated up front, named
        cfg = spec.config(i, values)
        try:
            w = float(per_point(cfg, options))
        except (TypeError, ValueError):  # an option the task itself refuses, per point
            w = 1.0
        work, most = work + w, max(most, w)
    check_work(work, "sweep", f"{n} points of task {task!r} (up to {most:.3g} samples a point)",
               hint="fewer points, or shorter runs or fewer members a point")


def _axis(ax, i, sampling):
    where = f"sweep [[axis]] {i}"
    if not isinstance(ax, dict):
        raise InputError(where, "expected a table with key and values")
    for k in ax:
        if k not in ("key", "values", "lo", "hi", "scale"):
            raise InputError(f"{where} {k}", "unknown key; expected key, values, lo, hi or scale")
    key = ax.get("key")
    if not isinstance(key, str) or "." not in key or key.split(".", 1)[0] not in _config_sections():
        raise InputError(f"{where} key", "expected 'section.key' with a section of "
                         f"{', '.join(_config_sections())}, got {key!r}")
    where = f"sweep axis {key!r}"
    if sampling == "grid":
        values = ax.get("values")
        if not isinstance(values, list) or not values:
            raise InputError(f"{where} values", f"expected a non-empty list of values, got {values!r}")
        return Axis(key, values)
    lo, hi, scale = ax.get("lo"), ax.get("hi"), ax.get("scale", "linear")
    for name, v in (("lo", lo), ("hi", hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{where} {name}", f"expected a number for sampling {sampling!r}, got {v!r}")
    if not lo < hi:
        raise InputError(where, f"expected lo < hi, got {lo!r}, {hi!r}")
    if scale not in ("linear", "log"):
        raise InputError(f"{where} scale", f"expected 'linear' or 'log', got {scale!r}")
    if scale == "log" and not lo > 0:
        raise InputError(f"{where} lo", f"a log scale needs lo > 0, got {lo!r}")
    return Axis(key, [], float(lo), float(hi), scale)


# ------------------------------------------------------------------------------------------------- points
def point_seed(seed, index):
    """The random streams of one point of a sweep.

    Parameters
    ----------
    seed : int
        The sweep's seed.
    index : int
        The point.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(seed, spawn_key=(index,))``, the same as ``SeedSequence(seed).spawn(n)[index]``:
        the point's numbers depend on nothing else.
    """
    return np.random.SeedSequence(seed, spawn_key=(int(index),))


def run_point(spec_doc, index):
    """Run one point (on a worker): its values, or its error.

    Parameters
    ----------
    spec_doc : dict
        ``{'data': <sweep document>, 'source': <path or None>}``.
    index : int

    Returns
    -------
    dict
        ``index``, ``values`` (output name -> float or list) and ``error`` ('' when none).
    """
    import warnings

    spec = _spec_of(spec_doc)
    fn, outputs = TASKS[spec.task]
    try:
        cfg = spec.config(index)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a sweep goes where the budget is not valid on purpose
            vals = fn(cfg, point_seed(spec.seed, index), spec.options_for())
        values = {k: np.asarray(vals[k], float).tolist() for k in outputs}
        return {"index": int(index), "values": values, "error": ""}
    except Exception as exc:  # noqa: BLE001 - a point's failure is its result, the sweep goes on
        return {"index": int(index), "values": None, "error": f"{kind_name(exc)}: {' '.join(str(exc).split())}"}


_SPEC_CACHE = {}


def _spec_of(spec_doc):
    """The parsed spec of a worker's sweep document, parsed once per process."""
    key = json.dumps(spec_doc, sort_keys=True, default=str)
    spec = _SPEC_CACHE.get(key)
    if spec is None:
        spec = sweep_from_dict(spec_doc["data"], source=spec_doc.get("source"))
        _SPEC_CACHE.clear()
        _SPEC_CACHE[key] = spec
    return spec


# ---------------------------------------------------------------------------------------------- the store
class _Parts:
    """The per-point results beside the output: ``<out>.parts/`` with ``sweep.json`` and ``p<index>.json``."""

    def __init__(self, out, spec):
        self.dir = Path(str(out) + ".parts")
        self.spec = spec

    def open(self, overwrite):
        marker = self.dir / "sweep.json"
        if self.dir.exists():
            try:
                known = json.loads(marker.read_text())["digest"]
            except (OSError, ValueError, KeyError):
                known = None
            if known != self.spec.digest:
                if not overwrite:
                    raise InputError("out", f"{self.dir} holds the points of another sweep (refused; --overwrite "
                                     "replaces it)")
                shutil.rmtree(self.dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        if not marker.exists():
            _atomic_text(marker, json.dumps({"digest": self.spec.digest}))

    def done(self):
        return set(self.read_all())

    def write(self, result):
        _atomic_text(self.dir / f"p{result['index']:07d}.json", json.dumps(result))

    def read_all(self):
        out = {}
        for p in self.dir.glob("p*.json"):
            try:
                out[int(p.stem[1:])] = json.loads(p.read_text())
            except (OSError, ValueError):  # torn by a crash of the machine: computed again
                continue
        return out

    def remove(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def _atomic_text(path, text):
    """Write a small file whole or not at all (:func:`errbudget._io.replace_text`). Not fsynced: a part lost to a
    crash of the machine is only computed again (a part that does not parse counts as missing)."""
    replace_text(path, text)


def sweep(spec, out, client=None, scheduler=None, n_workers=None, overwrite=False, progress=True, security=None):
    """Run a sweep and write its Dataset (see the module docstring).

    Parameters
    ----------
    spec : SweepSpec or str or os.PathLike
        A sweep, or its TOML file.
    out : str or os.PathLike
        ``.nc`` (NetCDF, h5netcdf) or ``.zarr``. A finished file of the same sweep is
        read back; one of another sweep is refused unless ``overwrite``.
    client : distributed.Client, optional
        Run on this client's cluster (its own security).
    scheduler : str, optional
        Or connect to this scheduler address (``tls://host:port``, or ``tcp://host:port``
        for a cluster without security) within :data:`CONNECT_TIMEOUT` seconds, with
        ``security``. Without either, a new :func:`local_cluster` (TLS, credentials of
        its own).
    n_workers : int, optional
        The local cluster's worker processes (default: one per usable core).
    overwrite : bool
    progress : bool
        A tqdm bar over finished points (on stderr).
    security : distributed.security.Security, optional
        The client's TLS configuration for ``scheduler``, e.g.
        ``Security(tls_ca_file=..., tls_client_cert=..., tls_client_key=...,
        require_encryption=True)``; default: ``Security()``, Dask's configuration
        (``distributed.comm.tls.*``). A ``tls://`` address needs a CA and a client
        certificate; an unencrypted address gives an :class:`UnsecuredSchedulerWarning`.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    ValueError
        ``out``: not .nc or .zarr, or a file of another sweep without ``overwrite``;
        ``scheduler``: unreachable, ``tls://`` without a certificate, credentials refused,
        or not encrypted although ``security`` requires it; ``security``: its files
        cannot be read, or given without ``scheduler``; the sweep's own errors
        (:func:`sweep_from_dict`).
    TypeError
        ``security``: not a Security.

    Warns
    -----
    UnsecuredSchedulerWarning
        ``scheduler`` is reached without encryption or authentication (``tcp://``).
    """
    from tqdm import tqdm

    _refuse_lone_security(client, scheduler, security)  # these refused before any work
    if scheduler is not None and client is None:
        _scheduler_security(scheduler, security)
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    out = Path(out)
    if out.suffix not in (".nc", ".zarr"):
        raise InputError("out", f"expected a .nc (NetCDF) or .zarr (Zarr) path, got {str(out)!r}")
    if out.exists():
        ds = _open(out)
        same = ds.attrs.get("sweep_digest") == spec.digest
        if same and not overwrite:
            return ds
        ds.close()
        if not overwrite:
            raise InputError("out", f"{out} holds the results of another sweep (refused; --overwrite replaces it)")
    check_disk(spec.output_bytes(), out, "out", f"the result of {math.prod(spec.shape())} points and their parts")
    parts = _Parts(out, spec)
    parts.open(overwrite)
    n = int(np.prod(spec.shape()))
    missing = sorted(set(range(n)) - parts.done())
    if missing:
        c, owned = _client(client, scheduler, n_workers, security)
        doc = {"data": _document_of(spec), "source": None if spec.source is None else str(spec.source)}
        try:
            from distributed import as_completed

            futures = c.map(run_point, [doc] * len(missing), missing, pure=False)
            with tqdm(total=n, initial=n - len(missing), unit="point", desc=f"sweep {spec.task}",
                      disable=not progress) as bar:
                for fut in as_completed(futures, loop=c.loop):  # the client is not the global default
                    parts.write(fut.result())
                    bar.update(1)
        except BaseException:
            c.cancel(futures) if "futures" in locals() else None
            raise
        finally:
            if owned:
                cluster = getattr(c, "cluster", None)
                c.close()
                if cluster is not None:
                    cluster.close()
    ds = _dataset(spec, parts.read_all())
    _write(ds, out)
    parts.remove()
    return _open(out)


def _document_of(spec):
    """The whole sweep document (config sections included) that workers parse."""
    doc = copy.deepcopy(spec.document)
    doc.setdefault("sweep", {}).pop("base", None)  # the base is inlined
    for s, table in spec.base.items():
        doc[s] = table
    return doc


def _dataset(spec, results):
    """The Dataset of a sweep's per-point results."""
    import xarray as xr

    from ._version import __version__
    from .report.provenance import code_commit

    fn, outputs = TASKS[spec.task]
    shape = spec.shape()
    n = int(np.prod(shape))
    opts = spec.options_for()
    extra = {"component": 3, "tau": len(opts.get("taus", []))}
    if spec.sampling == "grid":
        dims = tuple(a.name for a in spec.axes)
        coords = {a.name: (a.name, _coord(a.values), _axis_attrs(a)) for a in spec.axes}
    else:
        dims = ("point",)
        vals = np.array(spec.point_values(), float)
        coords = {"point": ("point", np.arange(n), {"long_name": "index of the sampled point"})}
        for j, a in enumerate(spec.axes):
            coords[a.name] = ("point", vals[:, j], _axis_attrs(a))
    coords["component"] = ("component", np.array(["x", "y", "z"]), {"long_name": "body-frame component"})
    if "taus" in opts:
        coords["tau"] = ("tau", np.asarray(opts["taus"], float), {"units": "s", "long_name": "averaging time"})
    data = {}
    for name, o in outputs.items():
        arr = np.full((n,) + tuple(extra[d] for d in o.dims), np.nan)
        for i, r in results.items():
            if r["values"] is not None:
                arr[i] = np.asarray(r["values"][name], float)
        data[name] = (dims + o.dims, arr.reshape(shape + arr.shape[1:]), {"units": o.units, "long_name": o.long_name})
    err = np.array([results.get(i, {"error": "not computed"})["error"] for i in range(n)], dtype=object)
    data["error"] = (dims, err.reshape(shape).astype(str), {"long_name": "the point's error message ('' when none)"})
    used = {d for v in data.values() for d in v[0]}
    ds = xr.Dataset(data, coords={k: v for k, v in coords.items() if v[0] in used})
    commit, dirty = code_commit()
    ds.attrs.update({
        "title": f"errbudget sweep: {spec.task}", "Conventions": "CF-1.10",
        "source": f"errbudget {__version__}", "errbudget_version": __version__,
        "code_commit": (commit or "") + (" with uncommitted changes" if commit and dirty else ""),
        "sweep": json.dumps(_document_of(spec), default=str), "sweep_digest": spec.digest, "seed": spec.seed,
        "task": spec.task, "sampling": spec.sampling,
        "axes": json.dumps([{"key": a.key, "values": a.values, "lo": a.lo, "hi": a.hi, "scale": a.scale}
                            for a in spec.axes], default=str),
        "task_options": json.dumps(opts, default=str)})
    return ds


def _axis_attrs(a):
    """An axis coordinate's attributes: its key and the unit of its plain numbers (strings carry their own)."""
    from .config import key_unit

    attrs = {"long_name": f"configuration key {a.key}" + ("" if a.scale == "linear" else f" ({a.scale} scale)")}
    unit = key_unit(a.key)
    if unit and all(isinstance(v, (int, float)) for v in (a.values or [a.lo, a.hi])):
        attrs["units"] = unit
    return attrs


def _coord(values):
    """An axis's values as a coordinate: numbers, or (vectors, strings with units) their text."""
    try:
        arr = np.asarray(values, float)
        if arr.ndim == 1:
            return arr
    except (TypeError, ValueError):
        pass
    return np.array([v if isinstance(v, str) else json.dumps(v) for v in values])
