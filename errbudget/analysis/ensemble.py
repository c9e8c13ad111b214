"""Monte Carlo at one instant: independent realisations of an array, every error redrawn.

The reference the linearised budget (:mod:`errbudget.analysis.linear_budget`) is
checked against: the same reading model (:mod:`errbudget.model.readings`) and the
same estimators (:mod:`errbudget.estimation.protocol`) as the simulator, with every
static error and every process drawn afresh for each member.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import as_int, as_positive, as_vector
from ..estimation.priors import run_prior
from ..estimation.protocol import get_estimator
from ..model.geometry import check_array
from ..model.kinematics import W_matrix
from ..model.readings import true_design
from ..model.sources import SOURCES, SensorErrors
from .sensitivity import worst_axis_for

__all__ = ["Ensemble", "ensemble"]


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
        rad/s (non-zero).
    errors : SensorErrors
    n : int
        Members (>= 1).
    alpha : array_like, shape (3,), optional
        rad/s^2.
    duration : float, optional
        Time since the biases were zero, s (default: no bias).
    estimator : str
        A name of :data:`errbudget.estimation.protocol.ESTIMATORS` ('ml' included).
    seed : int
        Fixes every draw.

    Returns
    -------
    Ensemble

    Raises
    ------
    ValueError
        Naming the parameter: |omega| = 0, bad values, an estimator that cannot read
        the array (an array observable only nonlinearly needs 'ml').
    """
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    w = as_vector(omega, "omega")
    if np.linalg.norm(w) == 0:
        raise ValueError("omega: |omega| = 0; the estimator needs a direction")
    al = np.zeros(3) if alpha is None else as_vector(alpha, "alpha")
    n = as_int(n, "n", minimum=1)
    est = get_estimator(estimator)
    est.check(array)
    T = 0.0 if duration is None else as_positive(duration, "duration", "s")
    ss_static, ss_process = np.random.SeedSequence(seed).spawn(2)
    worst = worst_axis_for(errors, array, w, est.name)
    real = errors.realize(array, np.random.default_rng(ss_static), worst, members=n)
    G = true_design(array, real)  # (n, E, 12)
    s_force = real.specific_force - real.gravity  # body = world frame at t = 0
    x_true = np.concatenate([W_matrix(w, al).ravel(), s_force])
    Y = np.einsum("nek,k->ne", G, x_true)
    streams = ss_process.spawn(8)  # one per process, by its fixed index
    for src in SOURCES:
        if src.kind != "process" or not src.active(errors):
            continue
        add = src.marginal(real.values, array, T, np.random.default_rng(streams[src.process_stream]))
        if add is not None:
            Y += add
    runner = est.start(array, run_prior("true", w), 1.0, sigma=real.sigma[0] if est.consumes == "readings" else None)
    w_hat, _, _ = runner.step(Y, np.ascontiguousarray(np.broadcast_to(w, (n, 3))), np.zeros(n))
    return Ensemble(w, w_hat)
