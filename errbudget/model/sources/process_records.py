"""The records of the noise processes of the elements, one per :class:`~errbudget.model.sources.ProcessSpec`."""
from __future__ import annotations

import dataclasses

import numpy as np

from ...errors import InputError, InputTypeError, prefixed, relabel
from .base import Source
from .rows import budget_row
from .drift import BiasDrift
from .gains import process_gains
from .params import ConfigKey, Param, cfg_vector, lead_shape
from .plausibility import PLAUSIBLE
from .processes import BiasInstability, GaussMarkov, ProcessSpec, Quantisation, RandomWalk

__all__ = ["BIAS_INSTABILITY", "GAUSS_MARKOV", "QUANTISATION", "RANDOM_WALK"]


def _worst_signs(n_sensors):
    s = np.ones(n_sensors)
    s[1:] = -1.0
    return s


class _ProcessRecord(Source):
    """A noise process of the elements: one row of :data:`SOURCES` per process (see :class:`ProcessSpec`).

    It has no Jacobian block of its own: it adds to the readings, so it enters omega_hat
    through ``d omega_hat / d y`` (the white-noise block). Each element reads one channel
    (its own, its head's, or the one shared channel) of a unit process of
    :mod:`errbudget.model.noise`, times a coefficient.
    """

    kind, per, dim, has_block, stage = "process", "element", 1, False, "additive"

    def __init__(self, name, spec, stream, process_stream, doc, config_keys=()):
        self.name, self.spec, self.stream, self.process_stream = name, spec, stream, process_stream
        self.config_keys = config_keys
        plain = spec is not GaussMarkov  # a plain size needs no other parameter

        def check(v):
            if v is None or isinstance(v, spec):
                return v
            if isinstance(v, (ProcessSpec, BiasDrift)):
                raise InputTypeError(name, f"expected a {spec.__name__} or a size, got a {type(v).__name__}")
            if not plain:
                raise InputTypeError(name, f"expected a {spec.__name__}(size, tc=...), got {type(v).__name__} "
                                f"{v!r:.60}")
            try:
                return spec(v)
            except (TypeError, ValueError) as exc:  # the spec names 'size': name the keyword
                raise relabel(exc, {"size": name}) or prefixed(exc, name) from None

        self.params = (Param(name, None, f"{spec.__name__}{' or float or str' if plain else ''}, optional", doc,
                             check, PLAUSIBLE.get(name, ())),)

    def _keys(self):
        n = self.name
        return f"{n}_coef", f"{n}_channel", f"{n}_channels", f"{n}_model"

    def symbols(self):
        return []  # additive: it enters through the white-noise block, not a block of its own

    def block_size(self, array):
        return 0

    def apply_symbolic(self, terms, sym):
        pass

    def active(self, errors):
        p = getattr(errors, self.name)
        return p is not None and bool(np.any(np.asarray(p.size) > 0))

    def needs_worst_axis(self, errors):
        p = getattr(errors, self.name)
        return self.active(errors) and p.per_head and p.needs_worst_axis

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        E, S, lead = array.n_elements, array.n_sensors, lead_shape(members)
        kc, kch, kn, km = self._keys()
        p = getattr(errors, self.name)
        if p is None:
            return {kc: np.zeros(lead + (E,)), kch: np.arange(E), kn: E, km: None}
        size = np.asarray(p.size, float)
        if not p.per_head:
            if size.ndim == 1 and size.shape != (E,):
                raise InputError(self.name, f"expected one size or {E} (one per element), got shape {size.shape}")
            return {kc: np.broadcast_to(size, lead + (E,)).copy(), kch: np.arange(E), kn: E, km: p.model()}
        if size.ndim == 1 and size.shape != (S,):
            raise InputError(self.name, f"expected one size or {S} (one per head, pattern {p._pattern_repr()}), "
                             f"got shape {size.shape}")
        b = p.head_directions(S, rng, worst_axis, members)  # (lead, S, 3)
        k = array.sensor
        coef = np.broadcast_to(size, (S,))[k] * np.sum(array.directions * b[..., k, :], axis=-1)  # size_k d_e . b_k
        if p.common:
            return {kc: coef, kch: np.zeros(E, dtype=np.int64), kn: 1, km: p.model()}
        return {kc: coef, kch: k.astype(np.int64), kn: S, km: p.model()}

    def process(self, values, array, dt, rng):
        kc, kch, kn, km = self._keys()
        coef, channel = values[kc], values[kch]
        if not np.any(coef != 0):
            return None
        draw, unit = values[km].stream(np.ones(values[kn]), dt, rng)

        def value(n0, m, z):
            out = unit(n0, m, z)[:, channel]  # a fresh (m, E) array: each element its channel
            out *= coef
            return out

        return draw, value

    def gains(self, errors, values, J, ctx):
        """``G`` (n, 3, 3) of :func:`process_gains` for this process at n configurations (J (n, 3, E))."""
        p = getattr(errors, self.name)
        if p.per_head and isinstance(p.pattern, str) and p.pattern == "random":
            return process_gains(J, values, self.name, ctx["array"], random_sizes=p.size)
        if p.per_head and p.needs_worst_axis and ctx.get("worst_axes") is not None:
            S = ctx["array"].n_sensors
            return process_gains(J, values, self.name, ctx["array"], random_sizes=p.size,
                                 head_axes=np.broadcast_to(ctx["worst_axes"], (J.shape[0], 3)), signs=_worst_signs(S))
        return process_gains(J, values, self.name, ctx["array"])

    def allan_terms(self, errors, values, J, ctx):
        p = getattr(errors, self.name)
        return [{"source": self.name, "process": p.kind, "label": self.describe(errors), "model": p.model(),
                 "gains": self.gains(errors, values, J, ctx)}]

    def moments(self, errors, values, J, ctx):
        p = getattr(errors, self.name)
        model = p.model()
        T, dt = ctx.get("duration"), ctx.get("dt")
        var = model.second_moment(T, dt)
        if var is None:  # name only what is missing and needed (a probe value stands in for the other)
            need = [n for n, miss in (("duration (s)", T is None and model.second_moment(None, 1.0) is None),
                                      ("dt (s)", dt is None and model.second_moment(1.0, None) is None)) if miss]
            ctx["assumptions"].append(f"{self.name} left out: its variance at one sample needs "
                                      f"{' and '.join(need) or 'duration (s) and dt (s)'}")
            return []
        G = self.gains(errors, values, ctx["blocks"]["noise"], ctx)
        if self.name == "random_walk":  # formatted only here: T or dt may be None for the others
            when = f"after T = {T:g} s from zero"
        elif self.name == "quantisation":
            when = f"at dt = {dt:g} s"
        else:
            when = "at its full (stationary) variance"
        ctx["assumptions"].append(f"{self.name.replace('_', ' ')}: one sample {when}, not averaged")
        return [budget_row(self.name, self.describe(errors), float(np.sqrt(np.mean(np.asarray(p.size) ** 2))),
                           p.size_unit, "random", var * G, np.zeros(G.shape[:1] + (3,)))]

    def marginal(self, values, array, duration, rng):
        kc, kch, kn, km = self._keys()
        var = values[km].second_moment(duration, None)
        if var is None:
            raise InputError(self.name, "one sample of it needs a sample interval; use simulate()")
        coef = values[kc]  # (n, E)
        z = rng.standard_normal(coef.shape[:1] + (values[kn],))
        return np.sqrt(var) * z[:, values[kch]] * coef

    def from_config(self, table, array, where):
        if self.name not in table:
            return {}
        v, label = table[self.name], f"{where} {self.name}"
        if not isinstance(v, dict):
            v = {"size": v}
        fields = [f.name for f in dataclasses.fields(self.spec)]
        unknown = sorted(set(v) - set(fields))
        if unknown:
            raise InputError(label, f"unknown key {unknown[0]!r}; expected {', '.join(fields)}")
        kw = dict(v)
        if "axis" in kw:
            kw["axis"] = cfg_vector(kw["axis"], f"{label}.axis")
        if isinstance(kw.get("pattern"), list):
            kw["pattern"] = np.array([cfg_vector(d, f"{label}.pattern") for d in kw["pattern"]])
        try:
            return {self.name: self.spec(**kw)}
        except (TypeError, ValueError) as exc:  # the spec names its field
            if isinstance(exc, (InputError, InputTypeError)):
                raise InputError(f"{label}.{exc.parameter}", exc.message, exc.unit) from None
            raise ValueError(f"{label}.{exc}") from None

    def describe(self, errors):
        if not self.active(errors):
            return None
        p = getattr(errors, self.name)
        extra = f", {p._extra()}" if p._extra() else ""
        pattern = "" if not p.per_head else f", heads: {p._pattern_repr()}"
        return f"{self.name.replace('_', ' ')} {p._size_repr()} {p.size_unit}{extra}{pattern}"


#: the records of the noise processes, in block order
BIAS_INSTABILITY = _ProcessRecord(
    "bias_instability", BiasInstability, 8, 4,
    "Bias instability (flicker) of the elements: a :class:`BiasInstability`, or its size B "
    "(m/s^2 or a quantity; Allan plateau 0.664 B), independent per element.",
    (ConfigKey("bias_instability", "m/s^2", None, "B (flicker; Allan plateau 0.664 B), or a "
               "table {size, tau_min, tau_max, pattern, axis, common}", '"15 ug"'),))
RANDOM_WALK = _ProcessRecord(
    "random_walk", RandomWalk, 9, 5,
    "Acceleration random walk of the elements: a :class:`RandomWalk`, or its size K "
    "(m/s^2/sqrt(s) or a quantity), independent per element.",
    (ConfigKey("random_walk", "m/s^2/sqrt(s)", None, "K of every element, or a table {size, "
               "pattern, axis, common}", '"0.03 ug/sqrt(s)"'),))
GAUSS_MARKOV = _ProcessRecord(
    "gauss_markov", GaussMarkov, 10, 6,
    "First-order Gauss-Markov bias of the elements: a :class:`GaussMarkov` (sigma, tc).",
    (ConfigKey("gauss_markov", "", None, "a table {size (m/s^2), tc (s), pattern, axis, "
               "common}", '{ size = "10 ug", tc = "300 s" }'),))
QUANTISATION = _ProcessRecord(
    "quantisation", Quantisation, 11, 7,
    "Velocity-increment quantisation of the elements: a :class:`Quantisation`, or its step q "
    "(m/s or a quantity).",
    (ConfigKey("quantisation", "m/s", None, "velocity-increment step q of every element",
               '"1 um/s"'),))
