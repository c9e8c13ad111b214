"""The Monte-Carlo simulator: readings over time, and omega estimated as the paper does.

:func:`simulate` draws the sensors' readings sample by sample (the reading model of
:mod:`errbudget.model.readings`, with the error sources of
:mod:`errbudget.model.sources`) and hands them to an estimator of
:mod:`errbudget.estimation` (through its protocol: the least squares with the
*nominal* array and an estimator from W, or maximum likelihood on the readings). It
works in chunks: memory is bounded by the chunk size plus what is kept, and
:func:`iter_simulate` hands the chunks out one by one for runs too long to keep (for
example streaming Allan deviations).

Randomness. ``seed`` feeds ``numpy.random.SeedSequence(seed).spawn(...)``: stream 0
for the static errors (directions, axes, scale factors; each source its own child),
stream 3 for the external-gyro prior, and one stream per process (white noise 1,
bias random walk 2). Each stream is drawn in time order, so the numbers depend only
on ``seed``, never on ``chunk`` (tests/test_simulate.py checks this). The random
numbers of the next chunk are drawn in a background thread while the compiled loops
run on the current one (numpy's generators and the numba loops release the GIL).

Times are ``t_n = n dt`` for ``n = 0 .. round(duration/dt) - 1``.
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from .._validate import as_int, as_positive
from ..estimation.priors import run_prior
from ..estimation.protocol import get_estimator
from ..model.geometry import check_array
from ..model.motion import Motion
from ..model.readings import ReadingModel
from ..model.sources import SensorErrors
from .sensitivity import worst_axis_for

__all__ = ["Chunk", "DEFAULT_CHUNK", "RESULT_FORMATS", "SimulationResult", "check_result_path", "iter_simulate", "simulate",
           "static_errors"]

DEFAULT_CHUNK = 1 << 15  #: samples per chunk
N_STREAMS = 16  # streams of a run: SeedSequence(seed).spawn(N_STREAMS); indices fixed per use
STATIC_STREAM, PRIOR_STREAM = 0, 3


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
    """

    start: int
    t: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    x_hat: np.ndarray | None = None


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
    """

    dt: float
    omega: np.ndarray
    alpha: np.ndarray
    omega_hat: np.ndarray
    alpha_hat: np.ndarray
    W_hat: np.ndarray | None = None
    s_hat: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    @property
    def t(self):
        """Sample times ``n dt``, shape (n,), s."""
        return np.arange(len(self.omega_hat)) * self.dt

    @property
    def error(self):
        """``omega_hat - omega``, shape (n, 3), rad/s."""
        return self.omega_hat - self.omega

    def summary(self):
        """Headline numbers of the run, as a dict (rad/s)."""
        e = self.error
        en = np.linalg.norm(e, axis=1)
        flips = np.sum(np.einsum("ij,ij->i", self.omega_hat, self.omega) < 0)
        return {
            "samples": len(e),
            "duration_s": len(e) * self.dt,
            "mean_error_norm": float(en.mean()),
            "rms_error": [float(v) for v in np.sqrt(np.mean(e**2, axis=0))],
            "mean_error": [float(v) for v in e.mean(axis=0)],
            "max_error_norm": float(en.max()),
            "sign_flips": int(flips),
        }

    def save(self, path, metadata=None):
        """Write the run to a file whose format follows its extension.

        ``.npz``: numpy arrays ``t, omega, alpha, omega_hat, alpha_hat`` (and ``W_hat``,
        ``s_hat``), the settings as JSON text in ``meta_json``. ``.csv``: one row per
        sample (``t_s``, then ``omega_x..z`` rad/s, ``alpha_x..z`` rad/s^2,
        ``omega_hat_x..z``, ``alpha_hat_x..z``), the settings as leading ``# key: value``
        lines and the column names as the last ``# `` line.

        Parameters
        ----------
        path : str or path-like
            Ends in ``.npz`` or ``.csv``.
        metadata : dict, optional
            More settings to record (e.g. the errbudget version and the command).

        Raises
        ------
        ValueError
            Any other extension (nothing is written).
        """
        import json
        from pathlib import Path

        path = Path(path)
        check_result_path(path)
        meta = {**self.meta, **(metadata or {})}
        if path.suffix.lower() == ".npz":
            arrays = {"t": self.t, "omega": np.asarray(self.omega), "alpha": np.asarray(self.alpha),
                      "omega_hat": self.omega_hat, "alpha_hat": self.alpha_hat}
            if self.W_hat is not None:
                arrays["W_hat"], arrays["s_hat"] = self.W_hat, self.s_hat
            arrays["meta_json"] = np.array(json.dumps(meta, default=str))
            with open(path, "wb") as fh:  # a file object: numpy adds no second extension
                np.savez(fh, **arrays)
            return
        cols = [self.t[:, None], np.asarray(self.omega), np.asarray(self.alpha), self.omega_hat, self.alpha_hat]
        names = ["t_s"] + [f"{q}_{c}" for q in ("omega", "alpha", "omega_hat", "alpha_hat") for c in "xyz"]
        header = "\n".join(f"{k}: {json.dumps(v, default=str)}" for k, v in meta.items())
        np.savetxt(path, np.hstack(cols), delimiter=",", header=header + "\n" + ",".join(names), comments="# ",
                   fmt="%.17g")  # the column names are the last '# ' line: numpy.loadtxt reads the numbers


#: the formats :meth:`SimulationResult.save` writes, by extension
RESULT_FORMATS = (".npz", ".csv")


def check_result_path(path, name="path"):
    """Raise ValueError (naming ``name``) unless ``path`` ends in an extension of :data:`RESULT_FORMATS`.

    Parameters
    ----------
    path : str or path-like
    name : str
        The parameter or option named in the message.
    """
    from pathlib import Path

    suffix = Path(path).suffix.lower()
    if suffix not in RESULT_FORMATS:
        raise ValueError(f"{name}: {str(path)!r} has extension {suffix or '(none)'!r}; expected one of "
                         f"{', '.join(RESULT_FORMATS)}")


def _streams(seed):
    """The run's streams: ``SeedSequence(seed).spawn(N_STREAMS)`` (0 static errors, 3 the gyro prior,
    each process its own: :attr:`errbudget.model.sources.Source.process_stream`)."""
    return np.random.SeedSequence(seed).spawn(N_STREAMS)


def static_errors(array, motion, errors, seed=0, estimator="rotated"):
    """The static errors a run with this seed draws (directions, axes; :meth:`SensorErrors.realize`).

    The first of the run's ``SeedSequence(seed).spawn(...)`` streams; a 'worst' drift
    without an axis takes :func:`errbudget.analysis.sensitivity.worst_bias_axis` at the
    motion's initial omega.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors
    seed : int or SeedSequence
    estimator : str

    Returns
    -------
    errbudget.model.sources.RealizedErrors
    """
    worst = worst_axis_for(errors, array, motion.sample(np.zeros(1))[0][0], estimator)
    return errors.realize(array, np.random.default_rng(_streams(seed)[STATIC_STREAM]), worst)


def iter_simulate(array, motion, errors=None, duration=2000.0, dt=0.25, estimator="rotated", prior="self",
                  seed=0, prior0=None, keep_W=False, chunk=DEFAULT_CHUNK):
    """Run the simulation chunk by chunk; yields :class:`Chunk` records in time order.

    The chunks' arrays are fresh for each chunk and may be kept. The inputs are
    checked here, before the first chunk.

    Parameters
    ----------
    array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk
        As for :func:`simulate`.

    Returns
    -------
    iterator of Chunk
    """
    check_array(array)
    if not isinstance(motion, Motion):
        raise TypeError(f"motion: expected an errbudget motion (ConstantRotation, ...), got {type(motion).__name__}")
    errors = SensorErrors() if errors is None else errors
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    dt = as_positive(dt, "dt", "s")
    duration = as_positive(duration, "duration", "s")
    n = int(round(duration / dt))
    if n < 1:
        raise ValueError(f"duration: {duration:g} s is shorter than one sample (dt = {dt:g} s)")
    chunk = as_int(chunk, "chunk", minimum=1)
    motion.check_duration((n - 1) * dt)
    est = get_estimator(estimator)
    est.check(array)
    if keep_W and est.consumes != "W":
        raise ValueError(f"keep_W: the {est.name!r} estimator works on the readings and forms no W")
    omega0 = motion.sample(np.zeros(1))[0][0]
    rprior = run_prior(prior, omega0, prior0)
    streams = _streams(seed)
    real = static_errors(array, motion, errors, seed, est.name)
    const = motion.constant
    model = ReadingModel(array, real, dt, streams, constant_omega=motion.omega if const else None)
    runner = est.start(array, rprior, dt, sigma=real.sigma if est.consumes == "readings" else None)
    rng_prior = np.random.default_rng(streams[PRIOR_STREAM])
    starts = list(range(0, n, chunk))

    def draw(n0):
        return model.draw(n0, min(chunk, n - n0))

    def chunks():
        with ThreadPoolExecutor(max_workers=1) as pool:  # the next chunk's draws while this one is estimated
            fut = pool.submit(draw, 0)
            for c, n0 in enumerate(starts):
                m = min(chunk, n - n0)
                drawn = fut.result()
                if c + 1 < len(starts):
                    fut = pool.submit(draw, starts[c + 1])
                t = (n0 + np.arange(m)) * dt
                om, al = motion.sample(t)
                Y = model.readings(om, al, n0, drawn)
                w_hat, a_hat, x_hat = runner.step(Y, rprior.directions(om, rng_prior), t)
                yield Chunk(n0, t, om, al, w_hat, a_hat, x_hat if keep_W else None)

    return chunks()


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
        T, s (> 0). The run has ``round(T/dt)`` samples.
    dt : float
        Sample interval, s (> 0).
    estimator : {'rotated', 'naive', 'nullspace', 'ml'}
        See :mod:`errbudget.estimation.protocol`.
    prior : {'self', 'true'} or GyroPrior
        A-priori direction for the sign and the rotated frame
        (:mod:`errbudget.estimation.priors`); default the paper's self-contained one.
    seed : int or SeedSequence
        Fixes every random draw (same seed, same numbers).
    prior0 : array_like, shape (3,), optional
        Start of the self-contained prior, rad/s (default the true omega at t = 0).
    keep_W : bool
        Keep the least-squares W and s of every sample (12 floats a sample).
    chunk : int
        Samples per chunk (memory ~ 200 bytes x chunk x elements); the numbers do not
        depend on it.
    progress : bool
        Show a progress bar (tqdm) over the chunks.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        Bad shapes or values (named), an unobservable array (raised by ``Array``),
        ``|omega| = 0`` where the estimator needs a direction, an estimator that
        cannot read the array.

    Examples
    --------
    >>> import errbudget as eb
    >>> r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0),
    ...                 eb.SensorErrors.paper(bias=False), duration=100.0, dt=0.25, seed=1)
    >>> r.omega_hat.shape
    (400, 3)
    """
    n = int(round(as_positive(duration, "duration", "s") / as_positive(dt, "dt", "s")))
    it = iter_simulate(array, motion, errors, duration, dt, estimator, prior, seed, prior0, keep_W, chunk)
    w_hat = np.empty((n, 3))
    a_hat = np.empty((n, 3))
    X = np.empty((n, 12)) if keep_W else None
    if motion.constant:
        omega, alpha = motion.sample(np.zeros(n))
    else:
        omega, alpha = np.empty((n, 3)), np.empty((n, 3))
    from tqdm import tqdm

    with tqdm(total=n, unit="sample", unit_scale=True, desc="simulate", disable=not progress) as bar:
        for ch in it:
            sl = slice(ch.start, ch.start + len(ch.t))
            w_hat[sl], a_hat[sl] = ch.omega_hat, ch.alpha_hat
            if not motion.constant:
                omega[sl], alpha[sl] = ch.omega, ch.alpha
            if keep_W:
                X[sl] = ch.x_hat
            bar.update(len(ch.t))
    from .._version import __version__

    meta = {
        "errbudget": __version__,
        "array": array.to_dict(),
        "motion": repr(motion),
        "errors": repr(errors),
        "duration": float(duration),
        "dt": float(dt),
        "estimator": estimator,
        "prior": repr(prior),
        "seed": repr(seed),
    }
    W_hat = X[:, :9].reshape(n, 3, 3) if keep_W else None
    s_hat = X[:, 9:] if keep_W else None
    return SimulationResult(float(dt), omega, alpha, w_hat, a_hat, W_hat, s_hat, meta)
