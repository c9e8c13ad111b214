"""The Monte-Carlo simulator: readings over time, and omega estimated as the paper does.

:func:`simulate` draws the sensors' readings sample by sample (the reading model of
:mod:`errbudget.model.readings`, with the error sources of
:mod:`errbudget.model.sources`) and hands them to an estimator of
:mod:`errbudget.estimation` (its record in :mod:`errbudget.estimation.registry`: the least squares with the
*nominal* array and an estimator from W, or maximum likelihood on the readings). It
works in chunks: memory is bounded by the chunk size plus what is kept, and
:func:`iter_simulate` hands the chunks out one by one for runs too long to keep (for
example streaming Allan deviations).

Randomness. ``seed`` (:func:`errbudget._validate.as_seed`: an integer >= 0, a list of
them, or a ``numpy.random.SeedSequence``) is the root of ``SeedSequence(seed).spawn(...)``,
spawned from a copy (its entropy and spawn key), so that a SeedSequence passed twice gives
the same numbers twice and is not changed: stream 0
for the static errors (directions, axes, scale factors; each source its own child),
stream 3 for the external-gyro prior, and one stream per process (white noise 1,
bias random walk 2, bias instability 4, random walk 5, Gauss-Markov 6, quantisation 7:
:attr:`errbudget.model.sources.Source.process_stream`). Each stream is drawn in time order, so the numbers depend only
on ``seed``, never on ``chunk`` (tests/test_simulate.py checks this). The random
numbers of the next chunk are drawn in a background thread while the compiled loops
run on the current one (numpy's generators and the numba loops release the GIL).

Times are ``t_n = n dt`` for ``n = 0 .. round(duration/dt) - 1``.

Sizes, checked before anything is allocated. The number of samples ``duration/dt`` is
computed in floating point and refused (naming ``duration``) when it is not finite or
exceeds :data:`MAX_SAMPLES` = 2**53, the largest count whose sample indices and times
``n dt`` are exact in float64 (and far inside the int64 indices of the compiled loops,
so no count can overflow). :func:`simulate` keeps its arrays and refuses a run whose
arrays would exceed the memory budget (:func:`errbudget._validate.check_memory`) with
the figure; :func:`iter_simulate` streams in memory bounded by the chunk, whose own size
(:func:`chunk_bytes`) is checked against the same budget.

Sign flips. The estimators find omega up to its sign, which the prior fixes. When the
prior loses it (the self-contained prior at small ``|omega| l`` against the noise: about
half the samples of the paper's layout and sensors at 0.01 rad/s), a flipped sample is
off by about ``2 |omega|``. :meth:`SimulationResult.summary` reports the fraction of
samples with ``omega_hat . omega < 0`` and a warning text above
:data:`SIGN_FLIP_LIMIT`; :func:`simulate` then also emits a :class:`SignFlipWarning`.

Linearisation. When the rms error of a sample (the sign flips aside: ``omega_hat``
against ``+omega`` or ``-omega``, whichever is nearer) exceeds
:data:`errbudget._validate.DOUBTFUL` (10 %) of the run's mean ``|omega|``, the
estimator works outside its linear regime: the linearised budget does not describe
the run, and the self-contained prior, which rotates the frame by the previous
estimate, may lose track. :meth:`SimulationResult.summary` gives the figure
(``relative_error``) and :func:`simulate` emits a
:class:`errbudget.LinearisationWarning`. Both warnings are emitted once per run,
after its last chunk.

Result files. :meth:`SimulationResult.save` writes ``.npz``, ``.csv`` or ``.nc``
(NetCDF4 through h5netcdf); :func:`simulate_to_file` streams a run into a ``.nc`` file
chunk by chunk, in memory bounded by the chunk whatever the run's length (the
measured peaks: :doc:`/theory/notes`). Every
file goes to a temporary file in the target's directory, renamed over it when
complete. :mod:`errbudget.results` reads them back, with the configuration that made
them.
"""
from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..errors import FringeWrapWarning, InputError, InputTypeError
from .._io import check_interrupt, check_writable
from .._validate import (DOUBTFUL, SignFlipWarning, as_bool, as_int, as_positive, as_seed, as_vector, check_disk,
                         check_memory, check_work, format_bytes, warn_validity)
from ..estimation.priors import GyroPrior, run_prior
from ..estimation.registry import get_estimator
from ..model.readings import ReadingModel
from ..model.sources import SOURCES, reading_sigma
from .runfiles import NC_OVERHEAD, NC_VARIABLES, RESULT_FORMATS, STREAM_FORMATS  # the file formats: their home
from .runfiles import NetCDFWriter as _NetCDFWriter  # noqa: F401  (its former name here)
from .runfiles import check_result_path
from .runfiles import netcdf_writer as _netcdf_writer
from .static_draw import N_STREAMS, PRIOR_STREAM, check_models, realize_static, static_errors
from .validity import (SIGN_FLIP_LIMIT, RunningSummary, linearisation_text, prior_of, relative_error, sign_flip_text,
                       validity_kernel, validity_sums, warn_run)

# their former private names here (the tests read them)
_validity_sums, _validity_kernel, _relative_error = validity_sums, validity_kernel, relative_error
_sign_flip_text, _linearisation_text = sign_flip_text, linearisation_text
_realize = realize_static

__all__ = ["Chunk", "DEFAULT_CHUNK", "MAX_CHUNK", "MAX_SAMPLES", "NC_VARIABLES", "RESULT_FORMATS", "SIGN_FLIP_LIMIT",
           "STREAM_FORMATS", "SignFlipWarning", "SimulationResult", "check_result_path", "chunk_bytes", "iter_simulate",
           "sample_count", "simulate", "simulate_to_file", "static_errors"]

DEFAULT_CHUNK = 1 << 15  #: samples per chunk
#: the most samples a run may have: 2**53, the largest count whose indices and times ``n dt`` are exact in float64
MAX_SAMPLES = 1 << 53
#: the most samples a chunk may have (its memory is checked as well: :func:`chunk_bytes`)
MAX_CHUNK = 1 << 31


# SignFlipWarning (errbudget._validate, with every validity warning; re-exported here): a run whose omega_hat has
# the wrong sign on more than SIGN_FLIP_LIMIT of its samples (emitted by simulate; summary() carries the same text)


@dataclass
class Chunk:
    """One chunk of a run (see :func:`iter_simulate`).

    Attributes
    ----------
    start : int
        Index of the chunk's first sample.
    t : ndarray, shape (m,)
        Sample times, s.
    omega, alpha : ndarray, shape (m, 3)
        True angular velocity (rad/s) and acceleration (rad/s^2).
    omega_hat, alpha_hat : ndarray, shape (m, 3)
        Estimates, rad/s and rad/s^2.
    x_hat : ndarray, shape (m, 12) or None
        The least-squares ``[vec W; s]`` (with ``keep_W``).
    omega_std : ndarray, shape (m, 3) or None
        The estimator's own standard deviation of each component of omega_hat, rad/s
        (the filters, e.g. ``'fused'``; None for the others).
    """

    start: int
    t: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    x_hat: np.ndarray | None = None
    omega_std: np.ndarray | None = None


@dataclass
class SimulationResult:
    """The record of a run.

    Attributes
    ----------
    dt : float
        Sample interval, s.
    omega, alpha : ndarray, shape (n, 3)
        True angular velocity (rad/s) and acceleration (rad/s^2); read-only
        broadcast views for a constant rotation.
    omega_hat, alpha_hat : ndarray, shape (n, 3)
        Estimates, rad/s and rad/s^2.
    W_hat : ndarray, shape (n, 3, 3) or None
        Least-squares W (1/s^2), if asked for (``keep_W=True``).
    s_hat : ndarray, shape (n, 3) or None
        Least-squares specific force at the origin (m/s^2), with ``W_hat``.
    meta : dict
        The run's settings (array, motion, errors, estimator, prior, seed).
    omega_std : ndarray, shape (n, 3) or None
        The estimator's own standard deviation of each component of omega_hat, rad/s
        (the filters, e.g. ``'fused'``, report their covariance; None for the others).
    t0 : float
        The first sample's instant, s: 0, or half an atom head's window (its first window begins at
        ``t = 0``; each sample's instant is its window's centre).
    """

    dt: float
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    W_hat: np.ndarray | None = None
    s_hat: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    omega_std: np.ndarray | None = None
    t0: float = 0.0

    @property
    def t(self):
        """Sample times ``t0 + n dt``, shape (n,), s."""
        t = np.arange(len(self.omega_hat)) * self.dt
        return t + self.t0 if self.t0 else t

    @property
    def error(self):
        """``omega_hat - omega``, shape (n, 3), rad/s."""
        return self.omega_hat - self.omega

    def summary(self):
        """Headline numbers of the run, as a dict.

        Returns
        -------
        dict
            ``samples`` (int), ``duration_s`` (s), ``mean_error_norm``, ``rms_error``
            (3 floats), ``mean_error`` (3 floats), ``max_error_norm`` (rad/s);
            ``sign_flips`` (int, samples with ``omega_hat . omega < 0``),
            ``sign_flip_fraction`` (float, of all samples), ``sign_flip_limit`` (float,
            :data:`SIGN_FLIP_LIMIT`); ``relative_error`` (float: the rms of
            ``||omega_hat - omega||`` per sample with the flipped samples taken against
            ``-omega``, over the mean ``|omega|``; ``inf`` for an error at ``|omega| = 0``)
            and ``relative_error_limit`` (:data:`errbudget._validate.DOUBTFUL`); and
            ``warnings`` (list of str: the lines :func:`simulate` warns with, the sign
            flips' when their fraction exceeds its limit and the linearisation's when
            ``relative_error`` exceeds its limit, else empty).
        """
        e = self.error
        en = np.linalg.norm(e, axis=1)
        flips, sq, speed = validity_sums(self.omega_hat, self.omega)  # in blocks: no more (n, 3) arrays
        n = len(e)
        texts = [sign_flip_text(flips, n, prior_of(self.meta)),
                 linearisation_text(sq, speed, n, (self.meta or {}).get("estimator"))]
        return {
            "samples": len(e),
            "duration_s": len(e) * self.dt,
            "mean_error_norm": float(en.mean()),
            "rms_error": [float(v) for v in np.sqrt(np.mean(e**2, axis=0))],
            "mean_error": [float(v) for v in e.mean(axis=0)],
            "max_error_norm": float(en.max()),
            "sign_flips": flips,
            "sign_flip_fraction": flips / len(e),
            "sign_flip_limit": SIGN_FLIP_LIMIT,
            "relative_error": relative_error(sq, speed, n),
            "relative_error_limit": DOUBTFUL,
            "warnings": [t for t in texts if t],
        }

    def save(self, path, metadata=None, overwrite=False):
        """Write the run to a file whose format follows its extension, atomically.

        ``.npz``: numpy arrays ``t, omega, alpha, omega_hat, alpha_hat`` (and ``W_hat``,
        ``s_hat``), the settings as JSON text in ``meta_json``. ``.csv``: one row per
        sample (``t_s``, then ``omega_x..z`` rad/s, ``alpha_x..z`` rad/s^2,
        ``omega_hat_x..z``, ``alpha_hat_x..z``), the settings as leading ``# key: value``
        lines (the value as JSON) and the column names as the last ``# `` line.
        ``.nc``: NetCDF4 (HDF5, through h5netcdf), the layout of :func:`simulate_to_file`
        (variables with CF ``units`` and ``long_name``; the settings and the
        :meth:`summary` as global attributes), written in blocks of samples.

        The configuration document (:meth:`errbudget.config.RunConfig.document`), given
        as ``metadata={'config': cfg.document()}``, is stored with the settings: as a
        JSON object in ``meta_json`` and the ``# config:`` line, as JSON text in the
        NetCDF attribute ``config``; :func:`errbudget.results.load_config_of` rebuilds
        the run from it.

        The bytes go to a temporary file in the target's directory, which replaces
        ``path`` only once it is complete (:func:`errbudget._io.atomic_write`): an
        error or an interrupt (Ctrl-C) while writing leaves the previous file as it was
        and no partial file.

        Parameters
        ----------
        path : str or path-like
            Ends in ``.npz``, ``.csv`` or ``.nc``.
        metadata : dict, optional
            More settings to record (e.g. the errbudget version, the command, the
            configuration document as ``'config'``).
        overwrite : bool
            Replace an existing file (default: refuse it).

        Returns
        -------
        pathlib.Path
            ``path``.

        Raises
        ------
        ValueError
            Naming ``path``: any other extension, an existing file without
            ``overwrite``, a directory (nothing is written).
        """
        from .runfiles import write_result

        return write_result(self, path, metadata, overwrite)


def _seed_repr(seed):
    """The seed as recorded in a run's settings: ``repr`` of an integer or list, a one-line SeedSequence."""
    if isinstance(seed, np.random.SeedSequence):
        return f"SeedSequence(entropy={seed.entropy!r}, spawn_key={tuple(seed.spawn_key)!r})"
    return repr(seed)


def sample_count(duration, dt):
    """The number of samples of a run, ``round(duration/dt)``, checked before anything is allocated.

    The ratio is taken in floating point (an overflow gives ``inf``, never an
    OverflowError) and compared with :data:`MAX_SAMPLES` before it becomes an integer.

    Parameters
    ----------
    duration : float
        T, s (> 0).
    dt : float
        Sample interval, s (> 0).

    Returns
    -------
    int
        Between 1 and :data:`MAX_SAMPLES`.

    Raises
    ------
    ValueError
        Naming ``duration`` (or ``dt``): not a finite number > 0, shorter than one
        sample, or more samples than :data:`MAX_SAMPLES` (the message gives the count).
    """
    duration = as_positive(duration, "duration", "s")
    dt = as_positive(dt, "dt", "s")
    q = duration / dt
    if not q <= MAX_SAMPLES:
        raise InputError("duration", f"{duration:g} s at dt = {dt:g} s is {q:.4g} samples, more than the "
                                     f"{MAX_SAMPLES:.4g} (2**53) whose indices and times a run can represent "
                                     "exactly; shorten duration or lengthen dt")
    n = int(round(q))
    if n < 1:
        raise InputError("duration", f"{duration:g} s is shorter than one sample (dt = {dt:g} s)")
    return n


def chunk_bytes(samples, n_elements):
    """The working memory of one chunk of a run, bytes (an upper estimate).

    ``8 (6 E + 80)`` bytes per sample: the readings and the processes' draws (this
    chunk's and the next one's, drawn ahead), the least-squares ``[vec W; s]``, omega,
    alpha, the estimates and the motion's intermediates (every motion samples in O(1)
    memory per sample). Measured peaks (tracemalloc, chunks of 32768): 550 B per sample
    on the paper's layout (E = 12) with a constant rotation, 810 to 905 B with a random
    motion and every source, against 1216 B here; 761 B on nine single-axis sensors
    (E = 9) against 1072 B.

    Parameters
    ----------
    samples : int
        Samples of the chunk.
    n_elements : int
        E, the array's sensing elements.

    Returns
    -------
    float
        Bytes.
    """
    return 8.0 * samples * (6 * n_elements + 80)


def _check_prior(prior, prior0):
    """Type checks of ``prior`` and ``prior0`` (their values are checked by :func:`run_prior`)."""
    from ..model.gyro import Gyroscope

    if not isinstance(prior, (str, GyroPrior, Gyroscope)):
        raise InputTypeError("prior", f"expected 'true', 'self', GyroPrior(sigma) or a Gyroscope, got "
                             f"{type(prior).__name__} {prior!r:.60}")
    if prior0 is not None:
        as_vector(prior0, "prior0")
        if not (isinstance(prior, str) and prior == "self"):
            raise InputError("prior0", f"only the self-contained prior ('self') starts from prior0; got "
                                       f"prior={prior!r}")


def _check_observed(array, motion):
    """Refuse a constant rotation that a nine-single-axis ('offdiag') array never observes.

    The layout reads only the off-diagonal entries of M; its W estimators complete the
    diagonal of M as ``M_ii = M_ij M_ik / M_jk``: with a component of omega zero (omega
    in a body plane, or on an axis) a denominator is zero, the completion reads 0 for a
    diagonal entry that is not, and every sample of a constant rotation is wrong by
    O(|omega|) (the budget refuses the same point). A
    varying motion only passes through such planes (the spikes the module of the
    estimators documents). Maximum likelihood fares no better there: its Gauss-Newton
    steps diverge along the unobserved direction (errors of 5e4 rad/s at omega =
    (1, 0, 0) rad/s were measured before this check).
    """
    if getattr(array, "mode", None) != "offdiag" or not motion.constant:
        return
    w = np.asarray(motion.omega, dtype=float)
    if np.any(np.abs(w) <= 1e-12 * np.max(np.abs(w))):
        raise InputError("motion", f"omega = {np.array2string(w, precision=6)} rad/s has a zero component: the "
                                   f"nine-single-axis ('offdiag') layout {array.name!r} does not observe it (its "
                                   "completion of M divides by omega_j omega_k), and every sample would be wrong by "
                                   "about |omega|; give an omega off the body planes, or another layout")


class _Plan:
    """The checked inputs of a run (:func:`iter_simulate`, :func:`simulate`), before any allocation."""

    def __init__(self, array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk):
        self.errors = check_models(array, motion, errors)
        self.array, self.motion = array, motion
        self.n = sample_count(duration, dt)
        self.dt = float(dt)
        self.chunk = as_int(chunk, "chunk", minimum=1, maximum=MAX_CHUNK)
        self.keep_W = as_bool(keep_W, "keep_W")
        self.est = get_estimator(estimator)
        _check_prior(prior, prior0)
        self.prior, self.prior0 = prior, prior0
        self.root = as_seed(seed)
        reach = max(s.check_dt(self.errors, self.dt) for s in SOURCES)  # an atom head's window after (n - 1) dt
        motion.check_duration((self.n - 1) * self.dt + reach)
        self.est.check(array)
        _check_observed(array, motion)
        if self.keep_W and self.est.consumes != "W":
            raise InputError("keep_W", f"the {self.est.name!r} estimator works on the readings and forms no W")
        m = min(self.chunk, self.n)
        self.chunk_bytes = chunk_bytes(m, array.n_elements)
        check_memory(self.chunk_bytes, "chunk", f"a chunk of {m} samples x {array.n_elements} elements (with the "
                     "next chunk's draws)", hint="a smaller chunk takes less, and the numbers do not depend on it")

    def fringe_counts(self):
        """After the run: its atom heads' wrapped readings (a :class:`FringeWrapWarning` when any), as metadata.

        Returns
        -------
        dict
            ``fringe_wrapped`` and ``fringe_left`` (ints: readings wrapped by whole fringes, and those
            still off in the output after unwrapping), or empty without atom heads.
        """
        fringe = getattr(getattr(self, "model", None), "fringe", None)
        if fringe is None:
            return {}
        if fringe.wrapped:
            hybrid = fringe.head.hybrid
            warn_validity(
                f"fringe: {fringe.wrapped} of {fringe.count} atom readings "
                + ("had a classical error beyond a_max = " if hybrid else "fell beyond a_max = ")
                + f"{fringe.head.a_max:.4g} m/s^2 of " + ("the classical prediction" if hybrid else "the set point")
                + f" and wrapped by whole fringes (2 a_max each); {fringe.left} still off in the readings the "
                "estimator saw" + ("" if hybrid or fringe.head.unwrap else " (unwrap = true removes the wraps a jump "
                                   "between successive readings shows)"), FringeWrapWarning)
        return {"fringe_wrapped": fringe.wrapped, "fringe_left": fringe.left}

    def chunks(self):
        """Set the run up (static draw, reading model, estimator) and return the iterator of its chunks."""
        array, motion, n, chunk, dt, keep_W = self.array, self.motion, self.n, self.chunk, self.dt, self.keep_W
        omega0 = motion.sample(np.zeros(1))[0][0]
        rprior = run_prior(self.prior, omega0, self.prior0, dt)
        streams = self.root.spawn(N_STREAMS)
        real = realize_static(array, motion, self.errors, streams, self.est.name)
        model = ReadingModel(array, real, dt, streams, constant_omega=motion.omega if motion.constant else None)
        self.model = model  # its fringe's counts, after the run (warn_fringe)
        runner = self.est.start(array, rprior, dt,
                                sigma=reading_sigma(real.values, dt) if (self.est.consumes == "readings" or
                                                                          self.est.needs_noise)
                                else None)
        rng_prior = np.random.default_rng(streams[PRIOR_STREAM])

        def gen():
            # the starts are generated one by one (no list of them: O(1) memory whatever n)
            with contextlib.ExitStack() as stack:
                if n > chunk:  # the next chunk's draws while this one is estimated
                    submit = stack.enter_context(ThreadPoolExecutor(max_workers=1)).submit
                else:  # one chunk: nothing to overlap, no thread
                    submit = _ready
                fut = submit(model.draw, 0, min(chunk, n))
                for n0 in range(0, n, chunk):
                    check_interrupt()  # a Ctrl-C swallowed where it landed (errbudget._io.sticky_sigint)
                    m = min(chunk, n - n0)
                    drawn = fut.result()
                    if n0 + chunk < n:
                        fut = submit(model.draw, n0 + chunk, min(chunk, n - n0 - chunk))
                    t, om, al, Y = model.sample(motion, n0, m, drawn)  # stages 1-5 (model.readings)
                    w_hat, a_hat, x_hat = runner.step(Y, rprior.directions(om, rng_prior), t)
                    yield Chunk(n0, t, om, al, w_hat, a_hat, x_hat if keep_W else None, getattr(runner, "std", None))

        return gen()


class _Ready:
    """A value computed now, with a future's ``result()`` (the draws of a run of one chunk)."""

    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


def _ready(func, *args):
    return _Ready(func(*args))


def iter_simulate(array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="self",
                  seed=0, prior0=None, keep_W=False, chunk=DEFAULT_CHUNK):
    """Run the simulation chunk by chunk; yields :class:`Chunk` records in time order.

    The chunks' arrays are fresh for each chunk and may be kept. The inputs are
    checked here, before the first chunk. Memory is bounded by the chunk
    (:func:`chunk_bytes`, checked against the budget of
    :func:`errbudget._validate.memory_limit`), whatever the number of samples (up to
    :data:`MAX_SAMPLES`). No :class:`SignFlipWarning` is emitted: a caller that keeps
    no result counts ``omega_hat . omega < 0`` itself.

    Parameters
    ----------
    array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk
        As for :func:`simulate`.

    Returns
    -------
    iterator of Chunk

    Raises
    ------
    TypeError, ValueError
        As for :func:`simulate` (a chunk too large for the memory budget names
        ``chunk``).
    """
    return _Plan(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk).chunks()


def _run_metadata(array, motion, errors, duration, dt, estimator, prior, seed):
    """What a run records of how it was made (``SimulationResult.meta``)."""
    from .._version import __version__

    return {"errbudget": __version__, "array": array.to_dict(), "motion": repr(motion), "errors": repr(errors),
            "duration": float(duration), "dt": float(dt), "estimator": estimator, "prior": repr(prior),
            "seed": _seed_repr(seed)}


def _check_progress(progress):
    """``progress`` checked: the callable, or None for False (TypeError naming ``progress`` otherwise)."""
    if callable(progress):
        return progress
    if isinstance(progress, (bool, np.bool_)) and not progress:
        return None
    raise InputTypeError("progress", "expected a callable (called with each chunk's sample count, e.g. a tqdm "
                         f"bar's update) or False, got {type(progress).__name__} {progress!r:.60}")


def simulate(array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="self", seed=0,
             prior0=None, keep_W=False, chunk=DEFAULT_CHUNK, progress=False):
    """Simulate an accelerometer array over time and estimate its angular velocity.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array; the estimator uses its nominal positions and directions.
    motion : errbudget.motion.Motion
        ``ConstantRotation``, ``RandomRotation``, ``SampledTrajectory`` or
        ``paper_trajectory()``.
    errors : SensorErrors, optional
        Sensor errors (default: none, noiseless readings).
    duration : float
        T, s (> 0). The run has ``round(T/dt)`` samples, at most :data:`MAX_SAMPLES`.
    dt : float
        Sample interval, s (> 0).
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace', 'ml'} or Estimator
        A name of :data:`errbudget.estimation.registry.ESTIMATORS`, or an Estimator.
    prior : {'self', 'true'} or GyroPrior
        A-priori direction for the sign and the rotated frame
        (:mod:`errbudget.estimation.priors`); default the paper's self-contained one.
    seed : int or sequence of int or numpy.random.SeedSequence
        Fixes every random draw (same seed, same numbers; :func:`errbudget._validate.as_seed`).
        A SeedSequence is not changed: passed twice, it gives the same numbers twice.
    prior0 : array_like, shape (3,), optional
        Start of the self-contained prior, rad/s (default the true omega at t = 0);
        only with ``prior='self'``.
    keep_W : bool
        Keep the least-squares W and s of every sample (12 floats a sample).
    chunk : int
        Samples per chunk, 1 .. :data:`MAX_CHUNK` (memory: :func:`chunk_bytes`, about
        ``8 (6 E + 80)`` bytes per sample for E elements); the numbers do not depend on it.
    progress : callable or False
        Called as ``progress(k)`` after each chunk of k samples, the convention of
        :func:`errbudget.analysis.stability.stability_run` (a bar's ``update``, e.g.
        ``tqdm(total=n).update``, fits: the command line's bar); False (default): not
        called. Anything else (True, None...) is a TypeError naming ``progress``.

    Returns
    -------
    SimulationResult

    Raises
    ------
    TypeError
        A wrong type, named (``array``, ``motion``, ``errors``, ``estimator``,
        ``prior``, ``seed``, ``keep_W``, ``chunk``, ``progress``...).
    ValueError
        Bad shapes or values (named), an unobservable array (raised by ``Array``),
        ``|omega| = 0`` where the estimator needs a direction, an estimator that
        cannot read the array; a run too long to count (``duration``), or whose kept
        arrays (``omega_hat``, ``alpha_hat``, ``omega`` and ``alpha`` unless the rotation is
        constant, ``W_hat`` and ``s_hat`` with ``keep_W``) would exceed the memory budget
        (``duration``; the message gives the bytes, :func:`iter_simulate` streams instead).

    Warns
    -----
    SignFlipWarning
        More than :data:`SIGN_FLIP_LIMIT` of the samples have ``omega_hat . omega < 0``
        (also in :meth:`SimulationResult.summary`).
    LinearisationWarning
        The rms error of a sample, the sign flips aside, exceeds
        :data:`errbudget._validate.DOUBTFUL` (10 %) of the mean ``|omega|`` (also in
        :meth:`SimulationResult.summary`, ``relative_error``). Each warning is emitted
        at most once per run, after its last chunk.

    Examples
    --------
    >>> import errbudget as eb
    >>> r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0),
    ...                 eb.SensorErrors.paper(bias=False), duration=100.0, dt=0.25, seed=1)
    >>> r.omega_hat.shape
    (400, 3)
    """
    plan = _Plan(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk)
    progress = _check_progress(progress)
    n, keep_W, const = plan.n, plan.keep_W, motion.constant
    kept = ["omega_hat", "alpha_hat"] + ([] if const else ["omega", "alpha"]) + (["W_hat", "s_hat"] if keep_W else [])
    per_sample = 8 * (6 + (0 if const else 6) + (12 if keep_W else 0) + (3 if plan.est.is_filter
                                                                           else 0))
    check_memory(float(n) * per_sample + plan.chunk_bytes, "duration",
                 f"a run of {n:.4g} samples kept in memory ({', '.join(kept)}: {per_sample} B a sample, plus "
                 f"{format_bytes(plan.chunk_bytes)} for a chunk)",
                 hint="iter_simulate streams a run chunk by chunk in bounded memory")
    it = plan.chunks()
    w_hat = np.empty((n, 3))
    a_hat = np.empty((n, 3))
    X = np.empty((n, 12)) if keep_W else None
    if const:
        omega, alpha = motion.sample(np.broadcast_to(0.0, (n,)))  # read-only views: no O(n) allocation
    else:
        omega, alpha = np.empty((n, 3)), np.empty((n, 3))
    flips, sq, speed = 0, 0.0, 0.0
    std = np.empty((n, 3)) if plan.est.is_filter else None
    for ch in it:
        sl = slice(ch.start, ch.start + len(ch.t))
        w_hat[sl], a_hat[sl] = ch.omega_hat, ch.alpha_hat
        if std is not None:
            std[sl] = ch.omega_std
        if not const:
            omega[sl], alpha[sl] = ch.omega, ch.alpha
        if keep_W:
            X[sl] = ch.x_hat
        f_, s_, v_ = validity_kernel(ch.omega_hat, ch.omega)
        flips, sq, speed = flips + f_, sq + s_, speed + v_
        if progress is not None:
            progress(len(ch.t))
    warn_run(flips, sq, speed, n, prior, plan.est.name)
    meta = _run_metadata(array, motion, errors, duration, dt, plan.est.name, prior, seed)
    meta.update(plan.fringe_counts())
    W_hat = X[:, :9].reshape(n, 3, 3) if keep_W else None
    s_hat = X[:, 9:] if keep_W else None
    return SimulationResult(float(dt), omega, alpha, w_hat, a_hat, W_hat, s_hat, meta, std,
                            float(plan.model.schedule.start))


def simulate_to_file(path, array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="self",
                     seed=0, prior0=None, keep_W=False, chunk=DEFAULT_CHUNK, progress=False, metadata=None,
                     overwrite=False):
    """Simulate a run straight into a result file; a ``.nc`` file is written as the run goes, in bounded memory.

    ``.nc`` (:data:`STREAM_FORMATS`): NetCDF4 through h5netcdf, each chunk of
    :func:`iter_simulate` written as it comes, so that memory is bounded by the chunk
    (:func:`chunk_bytes`) whatever the number of samples. The file is pre-sized
    (``time`` = ``round(duration/dt)`` samples, component = ``['x', 'y', 'z']``),
    with the variables of :data:`NC_VARIABLES`: ``t`` (s, an auxiliary coordinate of
    every other variable), ``omega``, ``omega_hat`` (rad s-1), ``alpha``,
    ``alpha_hat`` (rad s-2), and with ``keep_W`` ``W_hat`` (s-2, dims time, row,
    column) and ``s_hat`` (m s-2), each with CF ``units`` and ``long_name``. Global
    attributes: ``Conventions``, ``title``, ``source`` (the errbudget version),
    ``history`` (the ``command`` of ``metadata``), the run's settings (``errbudget``,
    ``array`` as JSON, ``motion``, ``errors``, ``duration``, ``dt``, ``estimator``,
    ``prior``, ``seed``), every key of ``metadata`` (``config``, the configuration
    document, as JSON text; ``made_by``, ``command`` from the command line) and the
    :meth:`SimulationResult.summary` (``mean_error_norm``, ``rms_error``... ;
    ``warnings`` as JSON text); a None value is left out.

    It goes to a temporary file in the target's directory, renamed over ``path`` only
    once complete: an error or an interrupt (Ctrl-C) at any moment of the run leaves no
    partial file and the previous ``path`` as it was. ``.npz`` and ``.csv`` are kept in
    memory (:func:`simulate`, then :meth:`SimulationResult.save`).

    Parameters
    ----------
    path : str or path-like
        Ends in ``.nc``, ``.npz`` or ``.csv`` (:data:`RESULT_FORMATS`).
    array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk, progress
        As for :func:`simulate`.
    metadata : dict, optional
        More settings to record (e.g. ``{'config': cfg.document(), 'command': ...}``).
    overwrite : bool
        Replace an existing file (default: refuse it, before the run).

    Returns
    -------
    dict
        The :meth:`SimulationResult.summary` of the run (errors in rad/s). For a
        ``.nc`` file its sums are taken chunk by chunk: equal to those of
        :func:`simulate` to about 1e-15 relative; the arrays written are bit for bit
        those of :func:`simulate`.

    Raises
    ------
    TypeError, ValueError
        As for :func:`simulate` (naming the parameter); ``path`` with another
        extension, an existing file without ``overwrite`` or a directory (before the
        run).

    Warns
    -----
    SignFlipWarning, LinearisationWarning
        As :func:`simulate`, once, after the last chunk.

    Examples
    --------
    >>> import os, tempfile, errbudget as eb
    >>> from errbudget.analysis.simulation import simulate_to_file
    >>> d = tempfile.mkdtemp()
    >>> s = simulate_to_file(os.path.join(d, "run.nc"), eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0),
    ...                      eb.SensorErrors.paper(bias=False), duration=100.0, seed=1)
    >>> s["samples"], os.listdir(d)
    (400, ['run.nc'])
    """
    from pathlib import Path

    check_result_path(path)
    overwrite = as_bool(overwrite, "overwrite")
    progress = _check_progress(progress)
    if metadata is not None and not isinstance(metadata, dict):
        raise InputTypeError("metadata", f"expected a dict, got {type(metadata).__name__}")
    path = Path(path)
    if path.suffix.lower() not in STREAM_FORMATS:
        check_writable(path, overwrite, "path")  # before the run
        r = simulate(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk,
                     progress or False)
        r.save(path, metadata, overwrite)
        return r.summary()
    plan = _Plan(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk)
    check_work(float(plan.n), "duration", "a streamed run")  # the time and the disk, before the run
    per_sample = 8 * (13 + (12 if plan.keep_W else 0))  # t, omega, alpha, omega_hat, alpha_hat (, W_hat, s_hat)
    check_disk(float(plan.n) * per_sample * 1.001 + NC_OVERHEAD, path, "duration",
               f"a NetCDF run of {plan.n:.4g} samples ({per_sample} B a sample)")
    check_writable(path, overwrite, "path")  # before the run
    prior_name = prior if isinstance(prior, str) else None
    acc = RunningSummary()
    with _netcdf_writer(path, plan.n, plan.dt, plan.keep_W, overwrite) as w:
        for ch in plan.chunks():
            w.write(ch)
            acc.add(ch.omega_hat, ch.omega)
            if progress is not None:
                progress(len(ch.t))
        summary = acc.summary(plan.dt, prior_name, plan.est.name)
        meta = _run_metadata(array, motion, errors, duration, dt, plan.est.name, prior, seed)  # as simulate()'s
        w.finish({**meta, **(metadata or {})}, summary)
    warn_run(acc.flips, acc.sq, acc.speed, plan.n, prior, plan.est.name)
    plan.fringe_counts()
    return summary
