"""Stage 2 of the reading model: the sensor's transfer of the specific force to its sampled signal.

A transfer says which instants around a sample's instant stage 1 is evaluated at, and
with which weights they are combined: the reading of sample ``n`` is
``sum_k w_k F(t_n + o_k)``. It acts along time, element by element, linearly; it may
not mix elements, draw random numbers or change the number of samples. Two transfers:

- :class:`InstantaneousTransfer`: one node at the instant, weight 1 (an ideal
  accelerometer sampled at ``t_n``);
- :class:`WindowTransfer`: a window average over nodes ``t_n + o_k``, the light-pulse atom
  interferometer's (``errbudget.model.atom.window_nodes``: the response ``f`` of the
  pi/2 - pi - pi/2 sequence over ``|o| <= T + 2 tau``, Gauss-Legendre on each piece).
  The sample's instant ``t_n`` is the centre of the window (the pi pulse); the schedule
  starts the first window at ``t = 0`` (:attr:`WindowTransfer.half`).

Because the specific force depends on the motion inside the window, a window is
evaluated by stage 1 at its nodes (:func:`errbudget.model.kernels.mean_x_true`: the
weighted mean of ``x = [vec W; s]``, then the design rows once), not applied to sampled
readings afterwards.
"""
from __future__ import annotations

import numpy as np

__all__ = ["InstantaneousTransfer", "WindowTransfer"]


class InstantaneousTransfer:
    """Stage 2's identity: the reading is the specific force at the sample's instant.

    Attributes
    ----------
    window : float
        The averaging window, s (0).
    half : float
        Half the window, s (0): the schedule's first instant.
    """

    window = 0.0
    half = 0.0

    def __call__(self, F, n0):
        """``F`` as it is sampled.

        Parameters
        ----------
        F : ndarray, shape (m, E)
            Stage 1's specific force, m/s^2.
        n0 : int
            Index of the chunk's first sample.

        Returns
        -------
        ndarray, shape (m, E)
            ``F`` itself.
        """
        return F


class WindowTransfer:
    """Stage 2 as a window average: the reading of sample ``n`` is ``sum_k w_k F(t_n + o_k)``.

    Parameters
    ----------
    offsets : array_like, shape (K,)
        The nodes, s from the window's centre, strictly increasing, within ``[-half, half]``.
    weights : array_like, shape (K,)
        Their weights, summing to 1 (to 1e-12).
    half : float
        Half the window's length, s (> 0): the window spans ``[t_n - half, t_n + half]``.

    Attributes
    ----------
    offsets, weights : ndarray, shape (K,)
    half : float
        s.
    window : float
        ``2 half``, s: the shortest cycle (sample interval) the window admits.

    Raises
    ------
    ValueError
        Naming ``offsets``, ``weights`` or ``half``.
    """

    def __init__(self, offsets, weights, half):
        from .._validate import as_positive

        self.half = as_positive(half, "half", "s")
        self.offsets = np.asarray(offsets, float).ravel()
        self.weights = np.asarray(weights, float).ravel()
        o, w = self.offsets, self.weights
        if o.size < 1 or not np.all(np.isfinite(o)) or np.any(np.diff(o) <= 0) or np.any(np.abs(o) > self.half):
            raise ValueError(f"offsets: expected strictly increasing finite nodes within +-half = {self.half!r} s, "
                             f"got {o!r}")
        if w.shape != o.shape or not np.all(np.isfinite(w)) or abs(w.sum() - 1.0) > 1e-12:
            raise ValueError(f"weights: expected {o.size} finite weights summing to 1, got {w!r}")
        self.window = 2.0 * self.half

    @classmethod
    def atom(cls, T, tau=0.0, order=4):
        """The window of a pi/2 - pi - pi/2 sequence (:func:`errbudget.model.atom.window_nodes`).

        Parameters
        ----------
        T, tau : float
            Pulse separation and pi/2 duration, s.
        order : int
            Gauss-Legendre nodes per piece of the response.

        Returns
        -------
        WindowTransfer
        """
        from .atom import window_nodes

        o, w = window_nodes(T, tau, order)
        return cls(o, w, T + 2 * tau)

    def steps(self, dt):
        """The time from each node to the next: within the window, then to the next sample's first node.

        Parameters
        ----------
        dt : float
            Sample interval, s (>= :attr:`window`).

        Returns
        -------
        ndarray, shape (K,)
            s.
        """
        o = self.offsets
        return np.append(np.diff(o), float(dt) - (o[-1] - o[0]))

    def nodes(self, t):
        """The node instants of samples at ``t``, in time order.

        Parameters
        ----------
        t : ndarray, shape (m,)
            The samples' instants (the windows' centres), s.

        Returns
        -------
        ndarray, shape (m K,)
            s.
        """
        return (np.asarray(t, float)[:, None] + self.offsets).ravel()
