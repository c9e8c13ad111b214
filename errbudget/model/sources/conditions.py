"""The conditions of a reading: the specific force, gravity, and the sensors' range (no error)."""
from __future__ import annotations

import numpy as np

from ...errors import InputError
from ..._validate import as_nonnegative
from .base import NoBlock, Source, column
from .params import ConfigKey, Param, bounded, cfg_quantity, cfg_vector, optional_vector

__all__ = ["GRAVITY", "RANGE", "SPECIFIC_FORCE"]


class _SpecificForce(Source):
    name, kind, per, dim, stream = "specific_force", "condition", "array", 3, 4
    stage = "force"
    params = (Param("specific_force", None, "array_like, shape (3,), optional",
                    "Common specific force at the body origin, constant in the body frame, m/s^2 (a linear "
                    "acceleration; gravity on a body that does not turn); default zero as in the paper.",
                    optional_vector("specific_force")),)
    config_keys = (ConfigKey("specific_force", "m/s^2", None, "constant in the body frame", "[0, 0, 0]"),)

    def active(self, errors):
        return errors.specific_force is not None and bool(np.any(errors.specific_force != 0))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"specific_force": np.zeros(3) if errors.specific_force is None else errors.specific_force.copy()}

    def apply_symbolic(self, terms, sym):
        terms["s"] = terms["s"] + column(sym)

    def from_config(self, table, array, where):
        if "specific_force" not in table:
            return {}
        return {"specific_force": cfg_vector(table["specific_force"], f"{where} specific_force")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        return f"specific force {np.array2string(errors.specific_force, precision=4)} m/s^2"


class _Gravity(NoBlock):  # enters through the specific force (its block), not a block of its own
    name, kind, per, dim, stream = "gravity", "condition", "array", 3, 5
    stage = "force"
    params = (Param("gravity", None, "array_like, shape (3,), optional",
                    "Gravitational acceleration in the world frame, m/s^2, e.g. ``(0, 0, -9.81)``. The sensors "
                    "feel ``-R(t)^T g``, with the attitude ``R(0) = I`` following the motion (exact for a constant "
                    "rotation, second order in dt otherwise).", optional_vector("gravity")),)
    config_keys = (ConfigKey("gravity", "m/s^2", None, "world frame (turns with the body); default none",
                             "[0, 0, -9.81]"),)

    def active(self, errors):
        return errors.gravity is not None and bool(np.any(errors.gravity != 0))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"gravity": np.zeros(3) if errors.gravity is None else errors.gravity.copy()}

    def from_config(self, table, array, where):
        if "gravity" not in table:
            return {}
        return {"gravity": cfg_vector(table["gravity"], f"{where} gravity")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        return f"gravity {np.array2string(errors.gravity, precision=4)} m/s^2 (world frame)"


def _check_range(value):
    """The accelerometers' range: None (unlimited) or a float > 0 (m/s^2; a quantity string allowed)."""
    if value is None:
        return None
    if isinstance(value, str):
        from ...units import to_si

        value = to_si(value, "acceleration", "full_scale", strictly_positive=True)
    x = as_nonnegative(value, "full_scale", "m/s^2")
    if not x > 0:
        raise InputError("full_scale", f"expected a range > 0 m/s^2 (None: unlimited), got {value!r}")
    return bounded(x, "full_scale", "m/s^2")


class _Range(NoBlock):
    """The accelerometers' measurement range: a property of the sensors, not an error.

    Each element reads within ``+-full_scale``. The simulator does not clip (a reading
    beyond the range is not modelled); the error-budget report finds the rate above
    which the ideal readings leave it (:func:`errbudget.experiments.assessment.range_limit`).
    """

    name, kind, per, dim = "range", "condition", "array", 0
    stage, in_formula = "output", False
    params = (Param("full_scale", None, "float or str, optional",
                    "Measurement range of every element, m/s^2 (or a quantity, ``'10 g'``): it reads within "
                    "``+-full_scale``; None (default) is unlimited. Not an error: the simulator does not clip; the "
                    "report finds the rate above which the readings leave it.", _check_range),)
    config_keys = (ConfigKey("range", "m/s^2", None, "measurement range of each element, +-range (not simulated: "
                             "the report's upper rate limit)", '"10 g"'),)

    def active(self, errors):
        return False  # changes no reading

    def from_config(self, table, array, where):
        if "range" not in table:
            return {}
        return {"full_scale": cfg_quantity(table["range"], f"{where} range", "acceleration")}

    def describe(self, errors):
        return None if errors.full_scale is None else f"range +-{errors.full_scale:.4g} m/s^2"


#: the records of the conditions
SPECIFIC_FORCE, GRAVITY, RANGE = _SpecificForce(), _Gravity(), _Range()
