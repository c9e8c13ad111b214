"""First-order drift of omega_hat under a bias drift on every head (the paper's drift patterns).

:func:`pattern_directions` gives the paper's worst-case pattern (head 0 along +u, the
others along -u); :func:`first_order_drift` the drift of omega_hat for any set of drift
directions, from the readings Jacobian (:mod:`errbudget.analysis.sensitivity`): the drift
of omega_hat is linear in the bias, so no run is needed.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..analysis.sensitivity import readings_jacobian
from ..model.sources import BiasDrift, RealizedErrors

__all__ = ["first_order_drift", "pattern_directions"]


def pattern_directions(array, u):
    """The paper's worst-case pattern: head 0 drifts along +u, every other head along -u.

    Parameters
    ----------
    array : errbudget.Array
    u : array_like, shape (3,) or (n, 3)
        Axis (need not be unit; it is normalised).

    Returns
    -------
    ndarray, shape (S, 3) or (n, S, 3)
        Unit drift direction of each head.
    """
    u = np.asarray(u, float)
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    sign = BiasDrift(0.0, axis=np.ones(3)).signs(array.n_sensors)
    return sign[:, None] * u[..., None, :]


def first_order_drift(array, omega, directions, rate=1.0, estimator="rotated"):
    """First-order drift of omega_hat for a constant omega and a bias drift on every head.

    With head k drifting along the unit vector ``b_k`` at ``rate``, the readings drift
    by ``B (rate 1_S)`` with ``B[e, k] = d_e . b_k`` for the head k of element e
    (:meth:`errbudget.model.sources.RealizedErrors.bias_map`), and omega_hat by
    ``d omega_hat/dt = readings_jacobian(array, omega) B (rate 1_S)``
    (:func:`errbudget.analysis.sensitivity.readings_jacobian`). Second-order terms
    are of relative size ``beta / (|omega|^2 l)``.

    Parameters
    ----------
    array : errbudget.Array
    omega : array_like, shape (3,)
        Angular velocity, rad/s (non-zero).
    directions : array_like, shape (S, 3) or (n, S, 3)
        Drift direction of each head (one set, or n sets), normalised here.
    rate : float
        Drift rate ``beta_dot`` of every head, m/s^2 per s (1: the drift per unit rate).
    estimator : str
        As in :func:`errbudget.analysis.sensitivity.readings_jacobian`.

    Returns
    -------
    float or ndarray, shape (n,)
        ``|d omega_hat/dt|``, rad/s per s (rad/s per m/s^2 for ``rate = 1``).
    """
    b = np.asarray(directions, float)
    if b.shape[-2:] != (array.n_sensors, 3):
        raise InputError("directions", f"expected shape ({array.n_sensors}, 3) or (n, {array.n_sensors}, 3), "
                         f"got {b.shape}")
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    B = RealizedErrors({"bias_directions": b}).bias_map(array)  # (..., E, S)
    dy = B.sum(axis=-1) * float(rate)  # (..., E): d y/dt
    J = readings_jacobian(array, omega, estimator)  # (3, E)
    d = np.linalg.norm(dy @ J.T, axis=-1)
    return float(d) if d.ndim == 0 else d
