"""Per-element cross-axis sensitivity: each element also reads a fraction of the specific force across its axis.

A single-axis element sensing along ``d_e`` reads, besides ``d_e^T f``, the fractions ``c_e1`` and ``c_e2`` of
the specific force ``f`` at it along two axes ``p_e1``, ``p_e2`` perpendicular to ``d_e``:

.. math:: y_e = (d_e + c_{e1}\\, p_{e1} + c_{e2}\\, p_{e2})^T f,

``c_e1, c_e2 ~ N(0, cross_axis^2)`` independent, drawn once per run and fixed in time (for a triad, each of
the three elements of a head has its two). ``(p_e1, p_e2, d_e)`` is a right-handed orthonormal basis fixed by
the nominal direction (:func:`cross_axes`); as the two coefficients are independent with the same rms, the
choice of the basis changes no statistic, only which draw a seed gives. The source is static, stage
``'geometry'``: it changes the true sensing direction of each element (:meth:`Source.apply_design`),
after the head's misalignment (the cross-axis axes are the nominal ones; the difference is second order).

Its Jacobian block has three entries per element, the in-plane vector ``v_e = c_e1 p_e1 + c_e2 p_e2``: the
symbolic term is ``d <- d + (I - d0 d0^T) v`` (a form that needs no basis), so the block's columns are
already projected onto the plane and ``E[v v^T] = cross_axis^2 (I - d0 d0^T)`` gives the covariance
``cross_axis^2 J J^T``, the same formula as an isotropic 3-vector.
"""
from __future__ import annotations

import numpy as np

from .base import Source, Tolerance, column
from .rows import budget_row, random_cov
from .params import ConfigKey, Param, cfg_quantity, lead_shape, nonneg
from .plausibility import Plausible

__all__ = ["CROSS_AXIS", "cross_axes"]


def cross_axes(directions):
    """The two cross axes of each element: unit ``p1, p2`` perpendicular to ``d`` with ``p1 x p2 = d``.

    ``p1`` is the body axis least aligned with ``d`` (the first such axis on a tie) with its part along ``d``
    removed, normalised; ``p2 = d x p1``. For an element along x this gives y and z; along y, x and -z;
    along z, x and y.

    Parameters
    ----------
    directions : ndarray, shape (E, 3)
        Unit sensing directions.

    Returns
    -------
    ndarray, shape (E, 2, 3)
        ``out[e, j]`` is ``p_{e,j+1}``.
    """
    d = np.asarray(directions, float)
    a = np.eye(3)[np.argmin(np.abs(d), axis=-1)]
    p1 = a - np.sum(a * d, axis=-1, keepdims=True) * d
    p1 /= np.linalg.norm(p1, axis=-1, keepdims=True)
    return np.stack([p1, np.cross(d, p1)], axis=-2)


class _CrossAxis(Source):
    name, kind, per, dim, stream = "cross_axis", "static", "element", 3, 13
    constant, offset_block = True, "cross_axis"
    tolerance = Tolerance("cross_axis", "cross-axis sensitivity", "1", "cross_axis", rank=5, search_max=1.0)
    params = (Param("cross_axis", 0.0, "float, optional",
                    "rms cross-axis sensitivity of each element, dimensionless (>= 0; 0.01 = 1 %): element e also "
                    "reads ``c_e1 p_e1 + c_e2 p_e2`` times the specific force at it, along two axes perpendicular "
                    "to its own, ``c_ej ~ N(0, cross_axis^2)`` drawn once.",
                    nonneg("cross_axis", "", "dimensionless"),
                    (Plausible("cross_axis", 0.1, "", ("%", 0.01), "an accelerometer's cross-axis sensitivity",
                               "MEMS datasheets give 0.1 to 2 % of cross-axis sensitivity, navigation-grade sensors "
                               "less; 10 % is a broken sensor or a misread unit",
                               lambda v: f"{v:.3g} % ({v * 1e-2:.3g})"),)),)
    config_keys = (ConfigKey("cross_axis", "1", 0.0, "rms cross-axis sensitivity per element and cross axis "
                             "(0.01 = 1 %)"),)

    def active(self, errors):
        return errors.cross_axis > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        shape = lead_shape(members) + (array.n_elements, 2)
        if errors.cross_axis == 0:
            return {"cross_axis_coefficients": np.zeros(shape), "cross_axis_vectors": np.zeros(shape[:-1] + (3,))}
        c = errors.cross_axis * rng.standard_normal(shape)
        return {"cross_axis_coefficients": c,
                "cross_axis_vectors": np.einsum("...ej,ejk->...ek", c, cross_axes(array.directions))}

    def apply_design(self, values, array, positions, directions, gain):
        v = values["cross_axis_vectors"]
        if not np.any(v):  # off: the directions exactly as they were
            return positions, directions, gain
        return positions, directions + v, gain

    def apply_symbolic(self, terms, sym):
        v, d0 = column(sym), terms["d0"]
        terms["d"] = terms["d"] + v - (d0.T * v)[0, 0] * d0

    def block_vector(self, values):
        return values["cross_axis_vectors"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        c = errors.cross_axis
        return [budget_row("cross_axis", "cross-axis sensitivity, random", c, "", "random", random_cov(c**2, J),
                           np.zeros(J.shape[:1] + (3,)))]

    def from_config(self, table, array, where):
        return {"cross_axis": cfg_quantity(table.get("cross_axis", 0.0), f"{where} cross_axis", "dimensionless")}

    def describe(self, errors):
        return f"cross-axis {errors.cross_axis:.4g} rms" if self.active(errors) else None


#: the record of the cross-axis sensitivity
CROSS_AXIS = _CrossAxis()
