"""The reading model, written once: what every element of an array reads.

.. math::

    y(t_n) = G_{true}\\, x(t_n) + \\sum_p n_p(t_n), \\qquad
    x = [\\mathrm{vec}(W(\\omega, \\alpha));\\ s(t_n)]

- ``G_true`` (E, 12): the design rows ``[d_e (x) r_e, d_e]`` of the real elements, with
  every static source of :data:`errbudget.model.sources.SOURCES` applied in order to
  their positions, sensing directions and gains (:func:`true_design`).
- ``s(t) = specific_force - R(t)^T g``: the specific force at the origin, body frame,
  with the attitude R following the motion from ``R(0) = I`` (:func:`fill_x_true`).
- ``n_p``: the additive processes (white noise, bias), each from its own random stream,
  drawn in time order so that the numbers do not depend on the chunking.

:class:`ReadingModel` holds one run's model; the simulator, the maximum-likelihood
path and the ensemble all read through it.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .geometry import design_rows
from .sources import SOURCES

__all__ = ["ReadingModel", "apply_design", "fill_x_true", "true_design"]


def true_design(array, real):
    """Design rows of the real (displaced, misaligned, scaled) elements.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        One draw of the static errors (or stacked draws, ``members=`` of
        :meth:`errbudget.SensorErrors.realize`).

    Returns
    -------
    ndarray, shape (E, 12) or (members, E, 12)
        ``y = G x`` for ``x = [vec(W) row-major; s]``.
    """
    pos, dirs, gain = array.positions, array.directions, np.ones(array.n_elements)
    for s in SOURCES:
        if s.kind == "static":
            pos, dirs, gain = s.apply_design(real.values, array, pos, dirs, gain)
    return gain[..., None] * design_rows(pos, dirs)


@njit(cache=True, nogil=True)
def apply_design(X, G, Y):
    """``Y[i] = G @ X[i]``: the readings of each sample from its ``x = [vec W; s]``.

    Row by row in a fixed order of summation, so that a row's numbers do not depend on
    the number of rows (a BLAS product chooses its kernel, and so its rounding, by the
    matrix sizes): the simulator's results do not depend on the chunk size.

    Parameters
    ----------
    X : ndarray, shape (m, 12)
    G : ndarray, shape (E, 12)
        Design rows.
    Y : ndarray, shape (m, E)
        Output.
    """
    m, E = Y.shape
    for i in range(m):
        x0, x1, x2, x3, x4, x5 = X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5]
        x6, x7, x8, x9, x10, x11 = X[i, 6], X[i, 7], X[i, 8], X[i, 9], X[i, 10], X[i, 11]
        for e in range(E):
            g = G[e]
            Y[i, e] = (g[0] * x0 + g[1] * x1 + g[2] * x2 + g[3] * x3 + g[4] * x4 + g[5] * x5 + g[6] * x6
                       + g[7] * x7 + g[8] * x8 + g[9] * x9 + g[10] * x10 + g[11] * x11)


@njit(cache=True, nogil=True)
def fill_x_true(omega, alpha, sf, gb, dt, X):
    """Fill X (m, 12) with the true ``[vec W(omega, alpha); s]`` of each sample.

    ``gb`` (3,) is the world-frame gravity seen in the body frame at the first sample,
    or empty (no gravity): the specific force is then ``sf - gb``, and ``gb`` is
    advanced in place from sample to sample by the exact rotation
    ``exp(-[omega_mid]x dt)``, ``omega_mid = omega + alpha dt/2`` (exact for a constant
    rotation, second order otherwise; ``d gb/dt = gb x omega``).

    Parameters
    ----------
    omega, alpha : ndarray, shape (m, 3)
        rad/s, rad/s^2.
    sf : ndarray, shape (3,)
        Body-frame specific force, m/s^2.
    gb : ndarray, shape (3,) or (0,)
        m/s^2, updated in place.
    dt : float
        s.
    X : ndarray, shape (m, 12)
        Output.
    """
    m = X.shape[0]
    grav = gb.shape[0] > 0
    for i in range(m):
        w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
        a0, a1, a2 = alpha[i, 0], alpha[i, 1], alpha[i, 2]
        ww = w0 * w0 + w1 * w1 + w2 * w2
        X[i, 0] = w0 * w0 - ww
        X[i, 1] = w0 * w1 - a2
        X[i, 2] = w0 * w2 + a1
        X[i, 3] = w1 * w0 + a2
        X[i, 4] = w1 * w1 - ww
        X[i, 5] = w1 * w2 - a0
        X[i, 6] = w2 * w0 - a1
        X[i, 7] = w2 * w1 + a0
        X[i, 8] = w2 * w2 - ww
        X[i, 9] = sf[0]
        X[i, 10] = sf[1]
        X[i, 11] = sf[2]
        if grav:
            X[i, 9] -= gb[0]
            X[i, 10] -= gb[1]
            X[i, 11] -= gb[2]
            # advance gb by the rotation exp(-[om]x dt), om = omega + alpha dt/2 (Rodrigues)
            o0, o1, o2 = w0 + 0.5 * dt * a0, w1 + 0.5 * dt * a1, w2 + 0.5 * dt * a2
            on = np.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
            if on > 0.0:
                k0, k1, k2 = -o0 / on, -o1 / on, -o2 / on
                th = on * dt
                cth, sth = np.cos(th), np.sin(th)
                g0, g1, g2 = gb[0], gb[1], gb[2]
                kg = k0 * g0 + k1 * g1 + k2 * g2
                gb[0] = g0 * cth + (k1 * g2 - k2 * g1) * sth + k0 * kg * (1.0 - cth)
                gb[1] = g1 * cth + (k2 * g0 - k0 * g2) * sth + k1 * kg * (1.0 - cth)
                gb[2] = g2 * cth + (k0 * g1 - k1 * g0) * sth + k2 * kg * (1.0 - cth)


class ReadingModel:
    """The readings of one run of an array: true design, conditions and processes.

    Parameters
    ----------
    array : errbudget.Array
        The nominal array.
    real : errbudget.model.sources.RealizedErrors
        The static draw of the run.
    dt : float
        Sample interval, s.
    streams : sequence of numpy.random.SeedSequence
        The run's streams; process ``p`` draws from ``streams[p.process_stream]``.
    constant_omega : ndarray, shape (3,), optional
        The angular velocity of a constant rotation (rad/s): the true readings are
        then computed once, unless gravity turns with the body.

    Attributes
    ----------
    design : ndarray, shape (E, 12)
        ``G_true``.
    """

    def __init__(self, array, real, dt, streams, constant_omega=None):
        self.array, self.real, self.dt = array, real, float(dt)
        self.design = true_design(array, real)
        self._sf = np.asarray(real.specific_force, float)
        g = np.asarray(real.gravity, float)
        self._gb = g.copy() if np.any(g != 0) else np.zeros(0)  # body = world frame at t = 0
        self._y0 = None
        if constant_omega is not None and self._gb.size == 0:
            x0 = np.empty((1, 12))
            fill_x_true(np.reshape(constant_omega, (1, 3)), np.zeros((1, 3)), self._sf, self._gb, self.dt, x0)
            self._y0 = np.empty((1, array.n_elements))
            apply_design(x0, self.design, self._y0)
            self._y0 = self._y0[0]
        self._processes = []
        for s in SOURCES:
            if s.kind == "process":
                rng = None if s.process_stream < 0 else np.random.default_rng(streams[s.process_stream])  # < 0: none
                p = s.process(real.values, array, dt, rng)
                if p is not None:
                    self._processes.append(p)

    def draw(self, n0, m):
        """The random numbers of samples ``n0 .. n0 + m - 1``, for :meth:`readings`.

        Call in time order; it touches only the processes' own streams, so it may run in
        a background thread while the previous chunk is being estimated.

        Parameters
        ----------
        n0 : int
            Index of the first sample.
        m : int
            Samples.

        Returns
        -------
        tuple
            One entry per process (opaque).
        """
        return tuple(draw(n0, m) for draw, _ in self._processes)

    def additive(self, n0, m, drawn=None):
        """The processes' additive readings of a chunk (the readings' errors from noise and biases), in time order.

        Parameters
        ----------
        n0 : int
            Index of the chunk's first sample.
        m : int
            Samples.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2 (zeros without a process); the same numbers as in :meth:`readings`.
        """
        drawn = self.draw(n0, m) if drawn is None else drawn
        add = None
        for (_, value), z in zip(self._processes, drawn):
            v = value(n0, m, z)
            if add is None:
                add = v
            else:
                add += v
        return np.zeros((m, self.array.n_elements)) if add is None else add

    def readings(self, omega, alpha, n0=0, drawn=None):
        """The readings of a chunk of samples, in time order.

        Parameters
        ----------
        omega, alpha : ndarray, shape (m, 3)
            True angular velocity and acceleration, rad/s and rad/s^2.
        n0 : int
            Index of the chunk's first sample.
        drawn : tuple, optional
            :meth:`draw` for the same samples (default: drawn now).

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2.
        """
        m = len(omega)
        add = self.additive(n0, m, drawn) if self._processes else None  # a fresh array: added to in place
        if self._y0 is not None:
            if add is None:
                return np.broadcast_to(self._y0, (m, len(self._y0))).copy()
            add += self._y0
            return add
        X = np.empty((m, 12))
        fill_x_true(np.ascontiguousarray(omega), np.ascontiguousarray(alpha), self._sf, self._gb, self.dt, X)
        Y = np.empty((m, self.array.n_elements))
        apply_design(X, self.design, Y)
        if add is not None:
            Y += add
        return Y
