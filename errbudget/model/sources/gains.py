"""The gains of a process's channels on omega_hat: how a noise of the elements reaches the estimate."""
from __future__ import annotations

import numpy as np

__all__ = ["channel_columns", "process_gains", "random_head_gains"]


def channel_columns(J, coef, channel, n_channels):
    """The column of each channel of a process: ``col[:, :, c] = sum_{e: channel[e] = c} J[:, :, e] coef[:, e]``.

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
        ``d omega_hat / d y``, rad/s per m/s^2.
    coef : ndarray, shape (E,) or (n, E)
        What element e reads of its channel's unit process (m/s^2 per unit).
    channel : ndarray of int, shape (E,)
        The channel of each element.
    n_channels : int

    Returns
    -------
    ndarray, shape (n, 3, C)
    """
    n, _, E = J.shape
    Jc = J * np.broadcast_to(coef, (n, E))[:, None, :]
    if n_channels == E and np.array_equal(channel, np.arange(E)):
        return Jc
    cols = np.zeros((n, 3, n_channels))
    for e in range(E):  # E is small: a plain loop, a fixed order of summation
        cols[:, :, channel[e]] += Jc[:, :, e]
    return cols


def random_head_gains(J, array, size_heads):
    """``E[sum_k size_k^2 (V_k b_k)(V_k b_k)^T]`` over independent random unit ``b_k``: shape (n, 3, 3).

    ``V_k = sum_{e in head k} J_e d_e^T`` (3 x 3) and ``E[b b^T] = I/3``; the same whether
    the heads' processes are independent or one shared process (the directions are
    independent of each other).

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
    array : errbudget.Array
    size_heads : float or ndarray, shape (S,)
    """
    n, S = J.shape[0], array.n_sensors
    V = np.zeros((n, S, 3, 3))
    JD = np.einsum("nie,ej->neij", J, array.directions)
    for e in range(array.n_elements):
        V[:, array.sensor[e]] += JD[:, e]
    s2 = np.broadcast_to(np.asarray(size_heads, float) ** 2, (S,))
    return np.einsum("k,nkij,nklj->nil", s2 / 3.0, V, V)


def process_gains(J, values, name, array, random_sizes=None, head_axes=None, signs=None):
    """Second-moment gains ``G = sum_c col_c col_c^T`` (n, 3, 3) of a process's channels.

    The Allan variance of component i of omega_hat is ``G_ii avar(tau)`` and its
    covariance ``G var`` for a unit process with Allan variance ``avar`` and variance
    ``var`` (first order, independent channels).

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
    values : dict
        The static draw (``<name>_coef``, ``<name>_channel``, ``<name>_channels``).
    name : str
    array : errbudget.Array
    random_sizes : float or ndarray, shape (S,), optional
        Random head directions: the expectation over them, with these sizes.
    head_axes : ndarray, shape (n, 3), optional
        A 'worst' pattern on each configuration's own axis (with ``signs`` (S,) and the
        sizes in ``random_sizes``' place: ``coef_e = size_k sign_k (d_e . axis)``).
    signs : ndarray, shape (S,), optional
    """
    if random_sizes is not None and head_axes is None:
        return random_head_gains(J, array, random_sizes)
    coef, channel, C = values[f"{name}_coef"], values[f"{name}_channel"], values[f"{name}_channels"]
    if head_axes is not None:
        k = array.sensor
        size = np.broadcast_to(np.asarray(random_sizes, float), (array.n_sensors,))
        coef = (size * signs)[k] * (head_axes @ array.directions.T)  # (n, E)
    cols = channel_columns(J, coef, channel, C)
    return np.einsum("nic,njc->nij", cols, cols)
