"""Monte Carlo at one instant: independent realisations of an array, every error redrawn.

The reference the linearised budget (:mod:`errbudget.analysis.linear_budget`) is
checked against: the same reading model (:mod:`errbudget.model.readings`) and the
same estimators (:mod:`errbudget.estimation.protocol`) as the simulator, with every
static error and every process drawn afresh for each member.

Every member is drawn at once (vectorised: no Python loop over the members), so the
memory grows with ``n`` (:func:`ensemble_bytes`) and is checked against the budget
(:func:`errbudget._validate.check_memory`) before anything is drawn.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_int, as_nonnegative, as_seed, as_vector, check_memory
from ..estimation.priors import run_prior
from ..model.geometry import check_array
from ..model.kinematics import W_matrix
from ..model.motion import ALPHA_MAX, OMEGA_RANGE
from ..model.noise import check_time
from ..model.readings import true_design
from ..model.sources import SOURCE_MAX, SOURCES, SensorErrors
from .sensitivity import check_estimator, worst_axis_for

__all__ = ["Ensemble", "ensemble", "ensemble_bytes"]


def ensemble_bytes(n, n_elements):
    """The memory an ensemble takes while it is drawn and estimated, bytes (an upper estimate).

    ``8 (48 E + 64)`` bytes per member: the true design rows ``(n, E, 12)`` and the
    temporaries that build them, the readings, the stacked static draws and the
    estimates. Measured peaks (tracemalloc, 2e4 members): 3815 B per member on the
    paper's layout (E = 12, every source), 3023 B on nine single-axis sensors (E = 9),
    against 5120 B and 3968 B here.

    Parameters
    ----------
    n : int
        Members.
    n_elements : int
        E, the array's sensing elements.

    Returns
    -------
    float
        Bytes.
    """
    return 8.0 * n * (48 * n_elements + 64)


@dataclass
class Ensemble:
    """Independent realisations of the array at one instant (see :func:`ensemble`).

    Attributes
    ----------
    omega : ndarray, shape (3,)
        True angular velocity, rad/s.
    omega_hat : ndarray, shape (n, 3)
        One estimate per member, rad/s.
    """

    omega: np.ndarray
    omega_hat: np.ndarray

    @property
    def error(self):
        """``omega_hat - omega``, shape (n, 3), rad/s."""
        return self.omega_hat - self.omega


def _norm(v):
    """``|v|`` of a 3-vector without the overflow or underflow of ``v . v``."""
    m = float(np.abs(v).max())
    return m * float(np.sqrt(np.sum((v / m) ** 2))) if m > 0 else 0.0


def ensemble(array, omega, errors, n, alpha=None, duration=None, estimator="rotated", seed=0):
    """Monte Carlo over independent realisations at one instant, every error redrawn.

    Each member has its own static errors (directions of the position errors,
    misalignment axes, 'random' drift directions, scale factors; drawn for all members
    at once, :meth:`SensorErrors.realize` with ``members=n``) and each process at time ``duration`` (white noise;
    the bias ``rate T + walk sqrt(T) z``, the simulator's model at ``t = T``); the
    readings (:func:`errbudget.model.readings.true_design`) and the estimator (prior:
    the true omega) are those of :func:`errbudget.simulate`.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        rad/s (``|omega|`` in :data:`errbudget.model.motion.OMEGA_RANGE`, 1e-100 to 1e100).
    errors : SensorErrors
    n : int
        Members (>= 1).
    alpha : array_like, shape (3,), optional
        rad/s^2 (``|alpha|`` at most :data:`errbudget.model.motion.ALPHA_MAX`, 1e100).
    duration : float, optional
        Time since the biases were zero, s (>= 0, at most :data:`errbudget.model.noise.TAU_LIMIT`; default None:
        no bias, as 0).
    estimator : str or errbudget.estimation.protocol.Estimator
        A name of :data:`errbudget.estimation.protocol.ESTIMATORS` ('ml' included).
    seed : int or sequence of int or numpy.random.SeedSequence
        Fixes every draw (:func:`errbudget._validate.as_seed`; a SeedSequence is not
        changed, so passed twice it gives the same numbers twice).

    Returns
    -------
    Ensemble

    Raises
    ------
    TypeError
        Naming the parameter: a wrong type (``array``, ``errors``, ``estimator``,
        ``seed``, ``n``...).
    ValueError
        Naming the parameter: |omega| = 0, bad values, an estimator that cannot read
        the array (an array observable only nonlinearly needs 'ml'); ``n`` members
        whose memory (:func:`ensemble_bytes`) would exceed the budget (the message
        gives the bytes).
    """
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected SensorErrors, got {type(errors).__name__}")
    w = as_vector(omega, "omega")
    if not np.any(w):  # exactly zero (a norm of 1e-300 rad/s would underflow to 0)
        raise InputError("omega", "|omega| = 0; the estimator needs a direction")
    lo, hi = OMEGA_RANGE
    if not lo <= _norm(w) <= hi:
        raise InputError("omega", f"|omega| = {_norm(w):.3g} rad/s is outside the accepted range [{lo:g}, {hi:g}] "
                         "rad/s (its square, in W, would underflow or overflow)")
    al = np.zeros(3) if alpha is None else as_vector(alpha, "alpha")
    if not _norm(al) <= ALPHA_MAX:
        raise InputError("alpha", f"|alpha| = {_norm(al):.3g} rad/s^2 exceeds {ALPHA_MAX:g} rad/s^2")
    n = as_int(n, "n", minimum=1)
    est = check_estimator(estimator)
    if est.is_filter:
        raise InputError("estimator", f"{est.name!r} is a filter over a time series; the members of an ensemble are "
                         "independent samples (use simulate)")
    est.check(array)
    T = 0.0 if duration is None else as_nonnegative(duration, "duration", "s")
    b = errors.bias
    if b is not None and not b.rate * T + b.walk * np.sqrt(T) <= SOURCE_MAX:
        raise InputError("duration", f"the bias drift after {T:g} s ({b.rate * T + b.walk * np.sqrt(T):.3g} m/s^2) is "
                         f"beyond the largest error source ({SOURCE_MAX:g} m/s^2)")
    T = check_time(T, "duration")  # at most TAU_LIMIT, as the processes' second moments take
    root = as_seed(seed)
    check_memory(ensemble_bytes(n, array.n_elements), "n", f"an ensemble of {n:.4g} members x "
                 f"{array.n_elements} elements", hint="draw it as several ensembles with different seeds")
    ss_static, ss_process = root.spawn(2)
    worst = worst_axis_for(errors, array, w, est.name)
    real = errors.realize(array, np.random.default_rng(ss_static), worst, members=n)
    G = true_design(array, real)  # (n, E, 12)
    s_force = real.specific_force - real.gravity  # body = world frame at t = 0
    x_true = np.concatenate([W_matrix(w, al).ravel(), s_force])
    Y = np.einsum("nek,k->ne", G, x_true)
    streams = ss_process.spawn(16)  # one per process, by its fixed index (a child does not depend on the count)
    wbar = np.broadcast_to(w, (1, array.n_elements, 3))  # a constant rotation: every window's mean omega
    for src in SOURCES:
        if not src.active(errors):
            continue
        rot = src.rotation_terms(real.values, array, wbar)  # an atom head's Coriolis bias
        if rot is not None:
            Y += rot
        if src.kind != "process":
            continue
        rng = None if src.process_stream < 0 else np.random.default_rng(streams[src.process_stream])  # < 0: draws none
        add = (src.marginal(real.values, array, T, rng, omega=w) if src.reads_rotation else
               src.marginal(real.values, array, T, rng))
        if add is not None:
            Y += add
    runner = est.start(array, run_prior("true", w), 1.0, sigma=real.sigma[0] if est.consumes == "readings" else None)
    w_hat, _, _ = runner.step(Y, np.ascontiguousarray(np.broadcast_to(w, (n, 3))), np.zeros(n))
    return Ensemble(w, w_hat)
