"""The fringe of atom-interferometer heads (stage ``'output'``): wraps by whole fringes, unwrapping, hybrid heads.

A light-pulse atom interferometer knows its phase modulo 2 pi: a pure head reads its
acceleration modulo ``2 a_max`` about a set point (:class:`Fringe`); a hybrid head's classical
accelerometer sets each shot's set point, and the atom measurement corrects its bias
(J. Lautier et al., Appl. Phys. Lett. 105 (2014) 144102; S. Templier et al., Sci. Adv. 8 (2022)
eadd3854). The record ``fringe`` gives the run's :class:`Fringe`
(:class:`errbudget.model.readings.ReadingModel` applies it, in time order) and warns in the
budget where a pure head's reading at a configuration leaves its fringe.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .atom_head import atom_of
from .base import NoBlock

__all__ = ["FRINGE", "Fringe"]


class Fringe:
    """Stage 5 of atom heads: the fringe of each element, in time order, counting its wraps.

    A pure head reads ``set + wrap(a - set)`` (``wrap`` into ``[-a_max, a_max)``), unwrapped where
    successive readings jump by more than ``a_max`` when :attr:`AtomHead.unwrap`. A hybrid head's
    classical reading ``c`` (the window-mean force plus the sensors' other error processes) tracks
    the fringe: the atom reading ``a`` resolves ``r = wrap(a - c_hat)`` about ``c_hat = c - b``,
    ``b`` the bias estimate, which each shot corrects, ``b += G (c - (c_hat + r) - b)``; the output
    is ``c - b`` (with the default gain ``G = 1``: the atom reading ``c_hat + r`` itself, its fringe
    resolved). A wrap then needs the classical error to change by more than ``a_max`` (less the
    atom's noise) from one shot to the next.

    Parameters
    ----------
    head : errbudget.model.atom.AtomHead
    n_elements : int

    Attributes
    ----------
    wrapped : int
        Readings whose phase left the fringe (wrapped by whole fringes before any unwrapping).
    left : int
        Of those, the readings still off by whole fringes in the output.
    count : int
        Readings mapped.
    """

    def __init__(self, head, n_elements):
        self.head = head
        self.period = 2.0 * head.a_max
        self.set_point = np.broadcast_to(np.asarray(head.set_point, float), (n_elements,))
        self.wrapped = self.left = self.count = 0
        self._last = None  # the last output of each element (unwrap)
        self._bias = np.zeros(n_elements)  # a hybrid head's bias estimate of each element

    def _wrap(self, d):
        """``d`` into ``[-a_max, a_max)``, and the whole fringes removed (ints)."""
        k = np.floor(d / self.period + 0.5)
        return d - k * self.period, k

    def __call__(self, atom, classical=None):
        """The output readings of a chunk.

        Parameters
        ----------
        atom : ndarray, shape (m, E)
            The atom readings before the fringe (the window mean with the atom's errors, and for a
            pure head the sensors' other errors too), m/s^2.
        classical : ndarray, shape (m, E), optional
            A hybrid head's classical readings.

        Returns
        -------
        ndarray, shape (m, E)
            m/s^2.
        """
        self.count += atom.size
        if not self.head.hybrid:
            r, k = self._wrap(atom - self.set_point)
            y = r + self.set_point
            self.wrapped += int(np.count_nonzero(k))
            if self.head.unwrap:  # in time order, each reading about the last output (the chunk's first too)
                if self._last is None:
                    y = np.unwrap(y, period=self.period, axis=0)
                else:
                    y = np.unwrap(np.vstack([self._last, y]), period=self.period, axis=0)[1:]
                self._last = y[-1].copy()
            self.left += int(np.count_nonzero(np.abs(y - atom) > 0.5 * self.period))
            return y
        y = np.empty_like(atom)
        k = _hybrid(np.ascontiguousarray(atom), np.ascontiguousarray(classical), self._bias, self.period,
                    self.head.hybrid_gain, y)
        self.wrapped += k
        self.left += k
        return y


@njit(cache=True, nogil=True)
def _hybrid(atom, classical, bias, period, gain, y):
    """A hybrid head's shots in time order: the atom reading resolved about the classical prediction, the bias
    corrected (``bias`` (E,) updated in place); returns the shots that wrapped."""
    wraps = 0
    m, E = atom.shape
    for i in range(m):
        for e in range(E):
            c_hat = classical[i, e] - bias[e]
            d = atom[i, e] - c_hat
            k = np.floor(d / period + 0.5)
            if k != 0.0:
                wraps += 1
            a_hat = c_hat + d - k * period
            bias[e] += gain * (classical[i, e] - a_hat - bias[e])
            y[i, e] = classical[i, e] - bias[e]
    return wraps


class _Fringe(NoBlock):
    name, kind, per, dim = "fringe", "static", "element", 0
    stage, in_formula = "output", False

    def active(self, errors):
        return errors.atom_head is not None

    def moments(self, errors, values, J, ctx):
        """No row (a wrap is not linear): a :class:`~errbudget.FringeWrapWarning` where a pure head's reading at a
        configuration lies beyond its fringe."""
        head = atom_of(values)
        if head is None or head.hybrid:
            return []
        from ...errors import FringeWrapWarning
        from ..._validate import warn_validity
        from ...model.kinematics import omega_squared, skew

        arr = ctx["array"]
        w, a = np.asarray(ctx["omega"], float), np.asarray(ctx["alpha"], float)
        W = skew(a) + omega_squared(w)  # (n, 3, 3)
        f = np.einsum("nij,ej->nei", W, arr.positions) + np.asarray(ctx["s_force"], float)[..., None, :]
        y = np.einsum("nei,ei->ne", f, arr.directions)
        off = np.abs(y - np.broadcast_to(np.asarray(head.set_point, float), (arr.n_elements,))) > head.a_max
        if np.any(off):
            i = int(np.flatnonzero(off.any(axis=1))[0])
            warn_validity(f"fringe: at omega = {np.array2string(w[i], precision=4)} rad/s {int(off[i].sum())} of "
                          f"{arr.n_elements} atom readings lie beyond a_max = {head.a_max:.4g} m/s^2 of their set "
                          f"point (up to {np.max(np.abs(y[i] - head.set_point)) / head.a_max:.3g} a_max): a pure "
                          "head reads them wrapped by whole fringes, which the rows do not describe (a hybrid head or "
                          "set points at the readings)", FringeWrapWarning)
        return []

    def output(self, values, array):
        """The fringe of a run (:class:`Fringe`), or None without atom heads."""
        head = atom_of(values)
        return None if head is None else Fringe(head, array.n_elements)

    def describe(self, errors):
        if not self.active(errors):
            return None
        h = errors.atom_head
        if h.hybrid:
            return f"fringe tracked by a classical accelerometer (gain {h.hybrid_gain:.3g})"
        return f"fringe +-{h.a_max:.3g} m/s^2 about the set point" + (", unwrapped" if h.unwrap else "")


#: the record of the atom heads' fringe
FRINGE = _Fringe()
