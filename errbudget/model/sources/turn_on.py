"""The turn-on bias of the elements (the datasheets' bias repeatability): constant within a run."""
from __future__ import annotations

import numpy as np

from ...errors import InputError, InputTypeError
from .base import Source, Tolerance
from .rows import budget_row, random_cov, systematic
from .params import ConfigKey, Param, bounded, cfg_quantity, lead_shape
from .plausibility import PLAUSIBLE

__all__ = ["TURN_ON_BIAS"]


def _check_turn_on(value):
    """A turn-on bias: one rms (m/s^2 or a quantity, >= 0) or the offsets of the elements (shape (E,), any sign)."""
    from ...units import to_si

    if isinstance(value, bool):
        raise InputTypeError("turn_on_bias", "expected a number, a quantity or one offset per element, got a bool")
    try:
        scalar = np.ndim(value) == 0 or isinstance(value, str)
    except ValueError:  # a ragged nested list
        raise InputTypeError("turn_on_bias", f"expected a number or a flat list of numbers, got "
                             f"{value!r:.60}") from None
    if scalar:
        return float(bounded(to_si(value, "acceleration", "turn_on_bias", minimum=0.0), "turn_on_bias", "m/s^2"))
    a = np.asarray(to_si(list(value) if not isinstance(value, np.ndarray) else value, "acceleration",
                         "turn_on_bias"), float)
    if a.ndim != 1 or a.size == 0:
        raise InputError("turn_on_bias", "expected one rms or one offset per element (shape (E,)), got shape "
                         f"{a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError("turn_on_bias", "expected finite offsets (m/s^2)")
    bounded(np.abs(a), "turn_on_bias", "m/s^2")
    return a


class _TurnOnBias(Source):
    """The turn-on bias of every element: constant within a run, different from one turn-on to the next.

    Datasheets give it as the *bias repeatability* (turn-on to turn-on, 1 sigma; e.g. the Colibrys MS1010's
    1.2 mg). It is what calibration at start-up removes and what an uncalibrated array keeps: usually its
    largest term. Element e reads ``b_e``, drawn once per run (``b_e ~ N(0, rms^2)``, independent per
    element, from the source's own static stream), or the given offsets. It is additive, so it reaches
    omega_hat through ``d omega_hat / d y`` (the white-noise block) as a constant offset: no Allan
    variance, a constant bias of the emulated gyroscope (the datasheet's turn-on bias).
    """

    name, kind, per, dim, has_block, stream, process_stream = "turn_on_bias", "process", "element", 1, False, 12, -1
    stage, constant, offset_block = "additive", True, "noise"
    tolerance = Tolerance("turn_on_bias", "turn-on bias (bias repeatability)", "m/s^2", "turn_on_bias", rank=4,
                          search_max=1e3)
    params = (Param("turn_on_bias", None, "float or str or array_like, shape (E,), optional",
                    "Turn-on bias of the elements, m/s^2 (or a quantity, ``'1.2 mg'``): one number is the rms "
                    "(the datasheet's bias repeatability, 1 sigma), each element's offset drawn once per run, "
                    "independent per element; one value per element (any sign) is the offsets themselves "
                    "(a given, e.g. measured, vector). Constant within a run.", _check_turn_on,
                    PLAUSIBLE["turn_on_bias"]),)
    config_keys = (ConfigKey("turn_on_bias", "m/s^2", None, "turn-on bias: rms per element (random each run), or "
                             "one offset per element (fixed)", '"1.2 mg"'),
                   ConfigKey("bias_repeatability", "m/s^2", None, "the datasheet's name of turn_on_bias (an rms, "
                             "1 sigma, turn-on to turn-on)", '"1.2 mg"'))

    def active(self, errors):
        v = errors.turn_on_bias
        return v is not None and bool(np.any(np.asarray(v) != 0))

    @staticmethod
    def fixed(errors):
        """True if the offsets are given (a vector), False for an rms (random offsets)."""
        return np.ndim(errors.turn_on_bias) == 1

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        E, lead = array.n_elements, lead_shape(members)
        v = errors.turn_on_bias
        if v is None:
            return {"turn_on_offsets": np.zeros(lead + (E,))}
        if self.fixed(errors):
            if v.shape != (E,):
                raise InputError("turn_on_bias", f"expected one rms or {E} offsets (one per element), got shape "
                                 f"{v.shape}")
            return {"turn_on_offsets": np.broadcast_to(v, lead + (E,)).copy()}
        return {"turn_on_offsets": v * rng.standard_normal(lead + (E,))}

    def offset_vector(self, values):
        return values["turn_on_offsets"]

    def process(self, values, array, dt, rng):
        off = values["turn_on_offsets"]
        if not np.any(off != 0):
            return None

        def draw(n0, m):
            return None

        def value(n0, m, z):
            return np.broadcast_to(off, (m, len(off))).copy()  # a fresh array: the model adds to it in place

        return draw, value

    def marginal(self, values, array, duration, rng):
        return values["turn_on_offsets"]

    def symbols(self):
        return []  # additive: through the white-noise block

    def block_size(self, array):
        return 0

    def apply_symbolic(self, terms, sym):
        pass

    def moments(self, errors, values, J, ctx):
        Jn = ctx["blocks"]["noise"]
        zero = np.zeros(Jn.shape[:1] + (3,))
        if self.fixed(errors):
            cov, m = systematic(Jn, values["turn_on_offsets"])
            size = float(np.sqrt(np.mean(errors.turn_on_bias ** 2)))
            return [budget_row(self.name, "turn-on bias, given offsets", size, "m/s^2", "systematic", cov, m)]
        rms = float(errors.turn_on_bias)
        return [budget_row(self.name, "turn-on bias (bias repeatability), random per element", rms, "m/s^2", "random",
                           random_cov(rms**2, Jn), zero)]

    def from_config(self, table, array, where):
        given = [k for k in ("turn_on_bias", "bias_repeatability") if k in table]
        if not given:
            return {}
        if len(given) > 1:
            raise InputError(f"{where} bias_repeatability", "give either turn_on_bias or bias_repeatability (the "
                             "datasheet's name of the same rms), not both")
        key = given[0]
        value = table[key]
        if isinstance(value, (list, tuple)):
            if key == "bias_repeatability":
                raise InputError(f"{where} bias_repeatability", "expected one rms (a datasheet figure); give the "
                                 "offsets of the elements as turn_on_bias")
            if len(value) != array.n_elements:
                raise InputError(f"{where} turn_on_bias", f"expected one rms or {array.n_elements} offsets (one per "
                                 f"element of {array.name}), got {len(value)}")
            return {"turn_on_bias": cfg_quantity(value, f"{where} turn_on_bias", "acceleration",
                                                 per=array.n_elements, of=array.name, minimum=None)}
        return {"turn_on_bias": cfg_quantity(value, f"{where} {key}", "acceleration")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        if self.fixed(errors):
            return f"turn-on bias given per element (rms {np.sqrt(np.mean(errors.turn_on_bias**2)):.4g} m/s^2)"
        return f"turn-on bias {float(errors.turn_on_bias):.4g} m/s^2 rms (bias repeatability)"


#: the record of the turn-on bias
TURN_ON_BIAS = _TurnOnBias()
