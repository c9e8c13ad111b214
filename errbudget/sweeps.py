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
import os
import shutil
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._io import write_text
from ._validate import check_disk, check_work
from .analysis.runfiles import open_dataset as _open
from .analysis.runfiles import write_dataset as _write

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
#: seconds to wait for a scheduler given by address
CONNECT_TIMEOUT = 10.0
#: the environment of the local cluster's workers, set before each worker process starts (Dask's
#: ``distributed.nanny.pre-spawn-environ``; its ``env=`` comes after the C libraries have read theirs): one
#: thread each (numba, BLAS), the cores go to the processes; and glibc's malloc keeping freed memory for reuse.
#: Dask's own pre-spawn ``MALLOC_TRIM_THRESHOLD_=65536`` (to give memory back to the system) also fixes malloc's
#: mmap threshold at 128 KiB, so that every numpy temporary above it is a fresh mapping whose pages fault in at
#: first touch: 0.93 million page faults and 1.9 s of system time in one 8e6-sample run of Fig. 3a, against 700
#: and 0.5 s here, where arrays up to 32 MiB (glibc's largest threshold) come from the heap and up to 1 GiB of
#: freed memory is kept.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "MALLOC_TRIM_THRESHOLD_": str(1 << 30), "MALLOC_MMAP_THRESHOLD_": str(1 << 25)}
def _config_sections():
    """The configuration's sections a sweep may set (:data:`errbudget.config` has them; not ``[report]``, which
    sets no run)."""
    from .config import _SECTIONS

    return tuple(s for s in _SECTIONS if s != "report")


# -------------------------------------------------------------------------------------------------- tasks
@dataclass(frozen=True)
class Output:
    """One variable of a task's result.

    Attributes
    ----------
    dims : tuple of str
        Its dimensions beyond the sweep's (``('component',)``, ``('tau',)`` or ``()``).
    units : str
        CF / UDUNITS unit string.
    long_name : str
    """

    dims: tuple
    units: str
    long_name: str


def _task_budget(cfg, seed, opts):
    from .analysis.linear_budget import budget

    w, a = cfg.motion.sample([0.0])
    b = budget(cfg.array, w[0], cfg.errors, alpha=a[0], estimator=cfg.run["estimator"],
               duration=opts.get("duration", cfg.run["duration"]), dt=cfg.run["dt"])
    return {"total_rms": b.total_rms, "rms": np.sqrt(np.diag(b.covariance) + b.offset**2),
            "relative_error": b.total_rms / float(np.linalg.norm(w[0]))}


def _task_datasheet(cfg, seed, opts):
    from .analysis.allan_budget import allan_budget

    w = cfg.motion.sample([0.0])[0][0]
    b = allan_budget(cfg.array, cfg.errors, w, estimator=cfg.run["estimator"], dt=cfg.run["dt"])
    ds = b.datasheet(0, "given", opts.get("which", "axis"))
    taus = np.asarray(opts["taus"], float)
    at = _multiples(taus, b.dt)  # the sampled series has no other averaging times: NaN at the others
    if not at.any():
        raise ValueError(f"taus: none of the averaging times is a multiple of this point's dt = {b.dt:g} s")
    adev = np.full(len(taus), np.nan)
    adev[at] = b.adev(taus[at], None, "given", opts.get("which", "axis"))[0]
    return {"angle_random_walk": ds.angle_random_walk, "bias_instability": ds.bias_instability,
            "rate_random_walk": ds.rate_random_walk, "rate_ramp": ds.rate_ramp, "sigma_min": ds.sigma_min,
            "tau_min": ds.tau_min, "adev": adev}


def _multiples(taus, dt):
    """Which of ``taus`` are multiples ``m dt`` (m >= 1) of ``dt`` (to 1e-9 relative, as the Allan budget)."""
    m = np.rint(taus / dt)
    return (m >= 1) & (np.abs(taus / dt - m) <= 1e-9 * np.maximum(m, 1.0))


def _task_ensemble(cfg, seed, opts):
    from .analysis.ensemble import ensemble

    w, a = cfg.motion.sample([0.0])
    e = ensemble(cfg.array, w[0], cfg.errors, int(opts.get("members", 1000)), alpha=a[0],
                 duration=opts.get("duration", cfg.run["duration"]), estimator=cfg.run["estimator"], seed=seed).error
    n = np.linalg.norm(e, axis=1)
    return {"rms_error_norm": float(np.sqrt(np.mean(n**2))), "mean_error_norm": float(n.mean()),
            "rms_error": np.sqrt(np.mean(e**2, axis=0)), "mean_error": e.mean(axis=0)}


def _task_simulate(cfg, seed, opts):
    s = cfg.simulate(seed=seed).summary()
    return {"mean_error_norm": s["mean_error_norm"], "rms_error": np.asarray(s["rms_error"]),
            "mean_error": np.asarray(s["mean_error"]), "sign_flips": float(s["sign_flips"])}


def _task_stability(cfg, seed, opts):
    from .analysis.stability import stability_run

    r = cfg.run
    dt = r["dt"]
    taus = np.asarray(opts["taus"], float)
    at = _multiples(taus, dt)  # the tau grid is the sweep's (the first point's dt): this point's run has only
    if not at.any():  # its own multiples of dt, so it is reduced at those, NaN at the others
        raise ValueError(f"taus: none of the averaging times is a multiple of this point's dt = {dt:g} s")
    st = stability_run(cfg.array, cfg.motion, cfg.errors, r["duration"], dt, taus=taus[at],
                       estimator=r["estimator"], prior=r["prior"], seed=seed)
    dev = np.full(len(taus), np.nan)
    got = dict(zip(np.rint(np.asarray(st.adev.tau, float) / dt).astype(np.int64), np.asarray(st.adev.total, float)))
    for k in np.flatnonzero(at):  # by the averaging factor m: the run's tau is m dt, the grid's may differ in ulps
        dev[k] = got.get(int(np.rint(taus[k] / dt)), np.nan)
    return {"adev_total": dev, "mean_error_norm": st.mean_error_norm, "sign_flips": float(st.sign_flips)}


def _task_design(cfg, seed, opts):
    from .analysis.design import optimize

    n = int(opts.get("n_sensors", cfg.array.n_sensors))
    radius = float(opts.get("radius", 1.0))
    d = optimize(n, ("sphere", radius), opts.get("objective", "A"), n_candidates=int(opts.get("candidates", 200)),
                 seed=seed)
    sigma = float(opts.get("sigma", 7.6e-5 / math.sqrt(3.0)))
    return {"refined": d.refined, "rms_bound": d.rms_bound(sigma, float(opts.get("w", 1.0)))}


#: task name -> (function, outputs); a function takes (RunConfig, SeedSequence, options) and returns a dict of
#: its outputs' values (float, or an ndarray with the output's extra dimensions)
TASKS = {
    "budget": (_task_budget, {
        "total_rms": Output((), "rad s-1", "linearised total rms error of omega_hat"),
        "rms": Output(("component",), "rad s-1", "linearised rms error of omega_hat per component"),
        "relative_error": Output((), "1", "linearised total rms error over |omega|")}),
    "datasheet": (_task_datasheet, {
        "angle_random_walk": Output((), "rad s-1 Hz-1/2", "angle random walk N (IEEE Std 952)"),
        "bias_instability": Output((), "rad s-1", "bias instability B (IEEE Std 952)"),
        "rate_random_walk": Output((), "rad s-2 Hz-1/2", "rate random walk K (IEEE Std 952)"),
        "rate_ramp": Output((), "rad s-2", "rate ramp R (IEEE Std 952)"),
        "sigma_min": Output((), "rad s-1", "minimum of the analytic Allan deviation"),
        "tau_min": Output((), "s", "averaging time of the minimum"),
        "adev": Output(("tau",), "rad s-1", "analytic Allan deviation of omega_hat")}),
    "ensemble": (_task_ensemble, {
        "rms_error_norm": Output((), "rad s-1", "Monte-Carlo rms of ||omega_hat - omega||"),
        "mean_error_norm": Output((), "rad s-1", "Monte-Carlo mean of ||omega_hat - omega||"),
        "rms_error": Output(("component",), "rad s-1", "Monte-Carlo rms error per component"),
        "mean_error": Output(("component",), "rad s-1", "Monte-Carlo mean error per component")}),
    "simulate": (_task_simulate, {
        "mean_error_norm": Output((), "rad s-1", "mean of ||omega_hat - omega|| over the run"),
        "rms_error": Output(("component",), "rad s-1", "rms error per component over the run"),
        "mean_error": Output(("component",), "rad s-1", "mean error per component over the run"),
        "sign_flips": Output((), "1", "samples with omega_hat . omega < 0")}),
    "stability": (_task_stability, {
        "adev_total": Output(("tau",), "rad s-1", "total Allan deviation of omega_hat - omega (simulated run)"),
        "mean_error_norm": Output((), "rad s-1", "mean of ||omega_hat - omega|| over the run"),
        "sign_flips": Output((), "1", "samples with omega_hat . omega < 0")}),
    "design": (_task_design, {
        "refined": Output((), "1", "design criterion after refinement (objective, unit noise and size)"),
        "rms_bound": Output((), "rad s-1", "Cramer-Rao bound on the rms error of omega_hat")}),
}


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

        values = self.point_values()[index] if values is None else values
        try:
            return config_from_dict(self.config_document(values), source=self.source)
        except (ValueError, TypeError) as exc:
            where = ", ".join(f"{a.key} = {_show(v)}" for a, v in zip(self.axes, values))
            raise type(exc)(f"sweep point {index} ({where}): {exc}") from None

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
    from .config import _as_path, _read_text

    path = _as_path(path, "path")
    text = _read_text(path, f"sweep {str(path)!r}")  # a regular file within MAX_FILE_BYTES, checked before it is opened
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
        raise TypeError(f"sweep: expected a table, got {type(data).__name__}")
    sections = _config_sections()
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
    source = None if source is None else Path(source)
    base = {}
    if "base" in head:
        from .config import _read_text

        if not isinstance(head["base"], str):
            raise ValueError(f"sweep [sweep] base: expected a path string, got {head['base']!r:.60}")
        bpath = Path(head["base"])
        if source is not None and not bpath.is_absolute():
            bpath = source.parent / bpath
        text = _read_text(bpath, f"sweep [sweep] base: {bpath}")  # as the sweep file: a regular file, bounded
        try:
            base = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"sweep [sweep] base: {bpath}: {exc}") from None
        except RecursionError:
            raise ValueError(f"sweep [sweep] base: {bpath}: invalid TOML: nested too deeply") from None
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
    return spec


def _axis(ax, i, sampling):
    where = f"sweep [[axis]] {i}"
    if not isinstance(ax, dict):
        raise ValueError(f"{where}: expected a table with key and values")
    for k in ax:
        if k not in ("key", "values", "lo", "hi", "scale"):
            raise ValueError(f"{where} {k}: unknown key; expected key, values, lo, hi or scale")
    key = ax.get("key")
    if not isinstance(key, str) or "." not in key or key.split(".", 1)[0] not in _config_sections():
        raise ValueError(f"{where} key: expected 'section.key' with a section of "
                         f"{', '.join(_config_sections())}, got {key!r}")
    where = f"sweep axis {key!r}"
    if sampling == "grid":
        values = ax.get("values")
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where} values: expected a non-empty list of values, got {values!r}")
        return Axis(key, values)
    lo, hi, scale = ax.get("lo"), ax.get("hi"), ax.get("scale", "linear")
    for name, v in (("lo", lo), ("hi", hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{where} {name}: expected a number for sampling {sampling!r}, got {v!r}")
    if not lo < hi:
        raise ValueError(f"{where}: expected lo < hi, got {lo!r}, {hi!r}")
    if scale not in ("linear", "log"):
        raise ValueError(f"{where} scale: expected 'linear' or 'log', got {scale!r}")
    if scale == "log" and not lo > 0:
        raise ValueError(f"{where} lo: a log scale needs lo > 0, got {lo!r}")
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
        return {"index": int(index), "values": None, "error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"}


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
                    raise ValueError(f"out: {self.dir} holds the points of another sweep (refused; --overwrite "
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
    """Write a small file whole or not at all (:func:`errbudget._io.write_text`). Not fsynced: a part lost to a
    crash of the machine is only computed again (a part that does not parse counts as missing)."""
    write_text(path, text, overwrite=True, name="out", durable=False)


# -------------------------------------------------------------------------------------------- the engine
class UnsecuredSchedulerWarning(UserWarning):
    """A scheduler given by address is reached without encryption or authentication (``tcp://``, no TLS)."""


#: the address schemes of :mod:`distributed` that are encrypted (TLS)
_ENCRYPTED_SCHEMES = ("tls", "wss")


def _scheduler_security(scheduler, security):
    """The :class:`distributed.security.Security` to reach ``scheduler`` with, checked before connecting."""
    from distributed.comm.addressing import parse_address
    from distributed.security import Security

    if security is None:
        security = Security()  # Dask's configuration: distributed.comm.tls.*, DASK_DISTRIBUTED__COMM__TLS__...
    elif not isinstance(security, Security):
        raise TypeError(f"security: expected a distributed.security.Security or None, got "
                        f"{type(security).__name__}")
    if not isinstance(scheduler, str):
        raise TypeError(f"scheduler: expected an address string, got {type(scheduler).__name__}")
    try:
        scheme = parse_address(scheduler)[0]
    except ValueError as exc:
        raise ValueError(f"scheduler: not a scheduler address: {scheduler!r} ({exc})") from None
    encrypted = scheme in _ENCRYPTED_SCHEMES
    if encrypted and not (security.tls_ca_file and security.tls_client_cert):
        raise ValueError(f"scheduler: {scheduler!r} is {scheme}://: it needs the cluster's CA and a client "
                         "certificate it signed (security=; on the command line --tls-ca-file, --tls-cert, "
                         "--tls-key; or Dask's configuration distributed.comm.tls.ca-file, .client.cert, .client.key)")
    if not encrypted and security.require_encryption:
        raise ValueError(f"scheduler: {scheduler!r} is {scheme}://, not encrypted, and the security "
                         "configuration requires encryption: give the scheduler's tls:// address")
    if encrypted:  # the files are read here, so that a bad one is named, not reported as an unreachable scheduler
        _check_tls_files(security)
    return security, encrypted


def _check_tls_files(security):
    """Load the CA, then the client's certificate and key, of ``security``; a ValueError naming the bad one."""
    import ssl

    ca = security.tls_ca_file
    try:
        ssl.create_default_context(**({"cadata": ca} if "\n" in ca else {"cafile": ca}))
    except (OSError, ValueError) as exc:  # ssl.SSLError is an OSError
        raise ValueError(f"security: tls_ca_file {_shown(ca)}: not a readable PEM CA certificate "
                         f"({_detail(exc)})") from None
    try:
        security.get_connection_args("client")
    except (OSError, ValueError) as exc:
        key = security.tls_client_key
        key = "no key file: the key in the certificate's" if key is None else f"key {_shown(key)}"
        raise ValueError(f"security: tls_client_cert {_shown(security.tls_client_cert)} ({key}): not a readable "
                         f"PEM certificate and its private key ({_detail(exc)})") from None


def _detail(exc):
    return f"{type(exc).__name__}: {' '.join(str(exc).split())[:200]}"


def _shown(value):
    """A TLS setting for a message: a path as given, PEM text as such (never its content)."""
    if value is None:
        return "none"
    return "(in memory)" if "\n" in value else repr(value)


def _refuse_lone_security(client, scheduler, security):
    """``security`` is for a scheduler given by address only."""
    if security is not None and (scheduler is None or client is not None):
        raise ValueError("security: applies to a scheduler given by address only (the local cluster makes "
                         "its own credentials; a client= has its own)")


def _client(client, scheduler, n_workers, security=None):
    """(client, owned): the given client, one connected to ``scheduler``, or a new local cluster.

    The local cluster is TLS-only with credentials of its own (:func:`local_cluster`); ``scheduler`` is reached
    with ``security`` (default: Dask's configuration), and with an :class:`UnsecuredSchedulerWarning` when its
    address is not encrypted."""
    import warnings

    from distributed import Client

    _refuse_lone_security(client, scheduler, security)
    if client is not None:
        return client, False
    if scheduler is not None:
        security, encrypted = _scheduler_security(scheduler, security)
        try:
            c = Client(scheduler, security=security, timeout=f"{CONNECT_TIMEOUT}s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            detail = " ".join(str(exc).split())[:200]
            if encrypted and "TLS" in detail:
                raise ValueError(f"scheduler: {scheduler!r} refused the TLS credentials, or they do not match "
                                 f"its certificate ({type(exc).__name__}: {detail})") from None
            hint = ("; a TLS scheduler? give its tls:// address and credentials"
                    if not encrypted and "reset by peer" in detail else "")
            raise ValueError(f"scheduler: cannot reach {scheduler!r} within {CONNECT_TIMEOUT:g} s "
                             f"({type(exc).__name__}: {detail}{hint})") from None
        if not encrypted:
            warnings.warn(f"scheduler {scheduler}: neither encrypted nor authenticated: anyone who can connect to "
                          "its port can run code on its workers as their user (use a tls:// scheduler and its "
                          "certificates for a cluster others can reach)", UnsecuredSchedulerWarning, stacklevel=3)
        return c, True
    cluster = local_cluster(n_workers)
    try:
        return Client(cluster, security=cluster.security, set_as_default=False), True
    except BaseException:
        cluster.close()
        raise


def local_cluster(n_workers=None):
    """A local Dask cluster of single-threaded worker processes on 127.0.0.1, in :data:`WORKER_ENV`, reachable
    only with the credential made for it.

    Every connection (client, scheduler, nannies, workers) is mutual TLS with a key and
    self-signed certificate made for this cluster in memory
    (:meth:`distributed.security.Security.temporary`, RSA 2048, SHA-256): a process
    that does not hold them, another user of the machine included, cannot connect,
    let alone run code on the workers. The workers are separate processes that receive
    the credential from their nanny over a pipe.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes (default: one per usable core).

    Returns
    -------
    distributed.LocalCluster
        Without a dashboard or any HTTP page (Dask's plain-HTTP information pages are
        turned off), on ``tls://127.0.0.1``; its ``security`` is the credential
        (connect with ``Client(cluster)``, which takes it). Close it (or use it as a
        context manager) when done.
    """
    from distributed.security import Security

    return _local_cluster(n_workers, Security.temporary())


def _local_cluster(n_workers, security):
    """:func:`local_cluster` with the given security; ``None``: Dask's default, plain ``tcp://`` with no
    authentication (for the benchmark's comparison only)."""
    import dask
    from distributed import LocalCluster

    n = n_workers or len(os.sched_getaffinity(0))
    tls = {} if security is None else {"security": security, "protocol": "tls://"}
    # no HTTP pages: Dask's scheduler and workers serve plain, unauthenticated HTTP beside their TLS port (the
    # scheduler's on 8787 even without a dashboard: workers, logs, task errors, call stacks); with no routes it
    # answers 404 to everything, on a port of the system's choosing (no "Port 8787 is already in use" warning)
    settings = {f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_ENV.items()}
    settings.update({"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []})
    before = dict(os.environ)
    try:
        with dask.config.set(settings):  # the nannies pass this configuration on to their workers
            return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                host="127.0.0.1", silence_logs=40,
                                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"}, **tls)
    finally:  # the nannies set these in this process's environment to spawn; they keep their own copy
        for k in set(os.environ) - set(before):
            del os.environ[k]
        for k, v in before.items():
            if os.environ.get(k) != v:
                os.environ[k] = v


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
        raise ValueError(f"out: expected a .nc (NetCDF) or .zarr (Zarr) path, got {str(out)!r}")
    if out.exists():
        ds = _open(out)
        same = ds.attrs.get("sweep_digest") == spec.digest
        if same and not overwrite:
            return ds
        ds.close()
        if not overwrite:
            raise ValueError(f"out: {out} holds the results of another sweep (refused; --overwrite replaces it)")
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


# --------------------------------------------------------------------------------- plans on the engine
def _run_call(call):
    """Run one :class:`~errbudget.experiments.plan.Call` (on a worker): its result and the warnings it raised,
    as (category, message) pairs, to raise again in the client."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = call()
    return out, [(w.category, str(w.message)) for w in caught]


class PlanBatch:
    """The calls of several :class:`~errbudget.experiments.plan.Plan` s, all submitted at once to a cluster.

    The first plans' calls are submitted first (put the longest first). :meth:`result`
    waits for one plan's calls and assembles its record, while the cluster goes on with
    the others; its warnings are raised again here, and a call that raised raises here.

    Parameters
    ----------
    plans : dict
        Key -> Plan.
    client : distributed.Client, optional
    scheduler : str, optional
    n_workers : int, optional
        As :func:`sweep` (default: a local cluster of one process per core, TLS with
        credentials of its own).
    progress : bool
        One tqdm bar over every call, on stderr.
    desc : str
        The bar's label.
    security : distributed.security.Security, optional
        As :func:`sweep`: the TLS configuration for ``scheduler``.

    Notes
    -----
    Use it as a context manager (the cluster it made is closed on leaving). Each
    call's numbers depend on its arguments alone, so the records are those of
    :meth:`Plan.run <errbudget.experiments.plan.Plan.run>`, bit for bit, whatever the
    workers.
    """

    def __init__(self, plans, client=None, scheduler=None, n_workers=None, progress=True, desc="plans",
                 security=None):
        from distributed import as_completed
        from tqdm import tqdm

        self.plans = dict(plans)
        self._client, self._owned = _client(client, scheduler, n_workers, security)
        try:
            self.futures = {k: self._client.map(_run_call, p.calls, pure=False) for k, p in self.plans.items()}
        except BaseException:
            self.close()
            raise
        every = [f for fs in self.futures.values() for f in fs]
        self._completed = as_completed(every, loop=self._client.loop)  # not the global default client
        self._bar = tqdm(total=len(every), unit="call", desc=desc, disable=not progress)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def result(self, key):
        """The record of one plan (waiting for its calls).

        Parameters
        ----------
        key
            One of the keys of ``plans``.

        Returns
        -------
        object
            ``plans[key].assemble(results)``.
        """
        import warnings

        futures = self.futures[key]
        while not all(f.done() for f in futures):
            next(self._completed)
            self._bar.update(1)
        results = []
        for f in futures:
            out, caught = f.result()  # a call that raised raises here
            for category, message in caught:
                warnings.warn(message, category, stacklevel=2)
            results.append(out)
        return self.plans[key].assemble(results)

    def close(self):
        """Cancel what is left, close the bar and the cluster made here."""
        if getattr(self, "futures", None):
            self._client.cancel([f for fs in self.futures.values() for f in fs])
        if getattr(self, "_bar", None) is not None:
            self._bar.close()
        if self._owned:
            cluster = getattr(self._client, "cluster", None)
            self._client.close()
            if cluster is not None:
                cluster.close()
            self._owned = False


def run_plans(plans, client=None, scheduler=None, n_workers=None, progress=True, security=None):
    """Run several plans' calls on a cluster at once and assemble each.

    Parameters
    ----------
    plans : dict
        Key -> :class:`~errbudget.experiments.plan.Plan`.
    client, scheduler, n_workers, progress, security
        As :class:`PlanBatch`.

    Returns
    -------
    dict
        Key -> record, the same as each plan's :meth:`~errbudget.experiments.plan.Plan.run`.
    """
    with PlanBatch(plans, client, scheduler, n_workers, progress, security=security) as batch:
        return {k: batch.result(k) for k in batch.plans}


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
