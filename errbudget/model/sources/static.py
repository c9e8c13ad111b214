"""The static geometric errors of the heads and elements: position, misalignment, scale factor.

Each is drawn once per run from the source's own stream and changes the true design rows
(:meth:`~errbudget.model.sources.base.Source.apply_design`), stage ``'geometry'``.
"""
from __future__ import annotations

import numpy as np

from ...errors import InputError
from ..._validate import as_array
from .base import Source, Tolerance, column
from .rows import budget_row, random_cov, systematic
from .params import ConfigKey, Param, cfg_quantity, check_directions, directions_of, lead_shape, nonneg
from .plausibility import PLAUSIBLE

__all__ = ["MISALIGNMENT", "POSITION", "SCALE_FACTOR", "rotation_about"]


def rotation_about(axis, angle):
    """Rotation matrices by ``angle`` about unit ``axis`` (Rodrigues).

    Parameters
    ----------
    axis : ndarray, shape (..., 3)
        Rotation axes (normalised here).
    angle : float or ndarray, shape (...)
        rad.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    from ..kinematics import skew

    a = as_array(axis, "axis")
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError("axis", f"expected shape (..., 3), got {a.shape}")
    m = np.abs(a).max(axis=-1, keepdims=True) if a.size else np.ones(a.shape[:-1] + (1,))
    if np.any(m == 0):
        raise InputError("axis", "a rotation axis is zero")
    a = a / m  # |a|^2 neither under- nor overflows
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    K = skew(a)
    th = as_array(angle, "angle")[..., None, None]
    return np.eye(3) + np.sin(th) * K + (1.0 - np.cos(th)) * (K @ K)


class _Position(Source):
    name, kind, per, dim, stream = "position", "static", "head", 3, 0
    constant, offset_block = True, "position"
    tolerance = Tolerance("position_error", "position error", "m", "position_error", rank=0, search_max=10.0)
    params = (Param("position_error", 0.0, "float, optional",
                    "``delta_r``, m (>= 0): each head's true position is off by this distance.",
                    nonneg("position_error", "m", "length"), PLAUSIBLE["position_error"]),
              Param("position_directions", "random", "'random' or array_like, shape (S, 3)",
                    "Directions ``u_k`` of the position errors (default random unit vectors).",
                    lambda v: check_directions(v, "position_directions")))
    config_keys = (ConfigKey("position_error", "m", 0.0, "delta_r of every head, random directions"),)

    def active(self, errors):
        return errors.position_error > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S = array.n_sensors
        if errors.position_error == 0:
            return {"position_offsets": np.zeros(lead_shape(members) + (S, 3))}
        u = directions_of(errors.position_directions, S, rng, "position_directions", members)
        return {"position_offsets": errors.position_error * np.broadcast_to(u, lead_shape(members) + (S, 3))}

    def apply_design(self, values, array, positions, directions, gain):
        return positions + values["position_offsets"][..., array.sensor, :], directions, gain

    def apply_symbolic(self, terms, sym):
        terms["r"] = terms["r"] + column(sym)

    def block_vector(self, values):
        return values["position_offsets"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        dr = errors.position_error
        if isinstance(errors.position_directions, str):
            return [budget_row("position", "position error, random directions", dr, "m", "random",
                               random_cov(dr**2 / 3, J), np.zeros(J.shape[:1] + (3,)))]
        cov, m = systematic(J, values["position_offsets"].reshape(-1))
        return [budget_row("position", "position error, given directions", dr, "m", "systematic", cov, m)]

    def from_config(self, table, array, where):
        return {"position_error": cfg_quantity(table.get("position_error", 0.0), f"{where} position_error", "length")}

    def describe(self, errors):
        return f"position error {errors.position_error:.4g} m" if self.active(errors) else None


class _Misalignment(Source):
    name, kind, per, dim, stream = "misalignment", "static", "head", 3, 1
    constant, offset_block = True, "misalignment"
    tolerance = Tolerance("misalignment", "misalignment", "rad", "misalignment", rank=1, search_max=1.0)
    params = (Param("misalignment", 0.0, "float, optional",
                    "``theta``, rad (>= 0): each head is rotated by this angle.", nonneg("misalignment", "rad", "angle"),
                    PLAUSIBLE["misalignment"]),
              Param("misalignment_axes", "random", "'random' or array_like, shape (S, 3)",
                    "Rotation axes (default random unit vectors).",
                    lambda v: check_directions(v, "misalignment_axes")))
    config_keys = (ConfigKey("misalignment", "rad", 0.0, "theta of every head, random axes"),)

    def active(self, errors):
        return errors.misalignment > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S, lead = array.n_sensors, lead_shape(members)
        if errors.misalignment == 0:
            return {"rotations": np.broadcast_to(np.eye(3), lead + (S, 3, 3)).copy(),
                    "misalignment_vectors": np.zeros(lead + (S, 3))}
        axes = np.broadcast_to(directions_of(errors.misalignment_axes, S, rng, "misalignment_axes", members),
                               lead + (S, 3))
        return {"rotations": rotation_about(axes, errors.misalignment),
                "misalignment_vectors": errors.misalignment * axes}

    def apply_design(self, values, array, positions, directions, gain):
        rot = values["rotations"][..., array.sensor, :, :]
        return positions, np.einsum("...eji,...ej->...ei", rot, directions), gain  # M_k^T d_e

    def apply_symbolic(self, terms, sym):
        terms["d"] = terms["d"] - column(sym).cross(terms["d"])

    def block_vector(self, values):
        return values["misalignment_vectors"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        th = errors.misalignment
        s = ctx["s_force"]
        extra = f", with |s| = {np.linalg.norm(s):.3g} m/s^2" if np.any(s != 0) else ""
        if isinstance(errors.misalignment_axes, str):
            return [budget_row("misalignment", "misalignment, random axes" + extra, th, "rad", "random",
                               random_cov(th**2 / 3, J), np.zeros(J.shape[:1] + (3,)))]
        cov, m = systematic(J, values["misalignment_vectors"].reshape(-1))
        return [budget_row("misalignment", "misalignment, given axes" + extra, th, "rad", "systematic", cov, m)]

    def from_config(self, table, array, where):
        return {"misalignment": cfg_quantity(table.get("misalignment", 0.0), f"{where} misalignment", "angle")}

    def describe(self, errors):
        return f"misalignment {errors.misalignment:.4g} rad" if self.active(errors) else None


class _ScaleFactor(Source):
    name, kind, per, dim, stream = "scale_factor", "static", "element", 1, 3
    constant, offset_block = True, "scale_factor"
    tolerance = Tolerance("scale_factor", "scale factor", "1", "scale_factor", rank=2, search_max=1.0)
    params = (Param("scale_factor", 0.0, "float, optional",
                    "rms scale-factor error of each element, dimensionless (>= 0; 1e-4 = 100 ppm): element e "
                    "reads ``(1 + kappa_e)`` times its input, ``kappa_e ~ N(0, scale_factor^2)`` drawn once.",
                    nonneg("scale_factor", "", "dimensionless"), PLAUSIBLE["scale_factor"]),)
    config_keys = (ConfigKey("scale_factor", "1", 0.0, "rms scale-factor error per element (1e-4 = 100 ppm)"),)

    def active(self, errors):
        return errors.scale_factor > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"scale_factors": errors.scale_factor * rng.standard_normal(lead_shape(members) + (array.n_elements,))}

    def apply_design(self, values, array, positions, directions, gain):
        return positions, directions, gain * (1.0 + values["scale_factors"])

    def apply_symbolic(self, terms, sym):
        terms["gain"] = terms["gain"] * (1 + sym[0])

    def block_vector(self, values):
        return values["scale_factors"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        k = errors.scale_factor
        return [budget_row("scale_factor", "scale-factor error, random", k, "", "random", random_cov(k**2, J),
                           np.zeros(J.shape[:1] + (3,)))]

    def from_config(self, table, array, where):
        return {"scale_factor": cfg_quantity(table.get("scale_factor", 0.0), f"{where} scale_factor", "dimensionless")}

    def describe(self, errors):
        return f"scale factor {errors.scale_factor:.4g} rms" if self.active(errors) else None


#: the records of the static geometric errors
POSITION, MISALIGNMENT, SCALE_FACTOR = _Position(), _Misalignment(), _ScaleFactor()
