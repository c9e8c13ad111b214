"""Bias drift of the sensor heads (the paper's ``beta_k(t)``): its specification and its record."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_nonnegative, as_vector
from .base import Source, Tolerance
from .rows import budget_row, random_cov, systematic
from .gains import channel_columns, random_head_gains
from ..paper import PAPER_DRIFT_PER_DAY
from .params import (DAY, ConfigKey, Param, bounded, cfg_choice, cfg_quantity, cfg_vector,
                     check_directions, lead_shape, nonneg, unit_rows)
from .plausibility import PLAUSIBLE

__all__ = ["BIAS", "BiasDrift"]


@dataclass(frozen=True, eq=False)
class BiasDrift:
    """Bias drift of each sensor head, as in the paper.

    Parameters
    ----------
    rate : float or str
        Drift rate ``beta_dot``, m/s^2 per second (>= 0), or a quantity
        (``'5.9e-7 m/s^2/day'``, ``'1 ug/h'``; :func:`errbudget.units.to_si`). Use
        :meth:`per_day` for a plain number per day, as datasheets give it.
    walk : float or str, optional
        Random-walk coefficient of the bias, m/s^2/sqrt(s) (default 0; the paper does
        not state it), or a quantity. The step standard deviation is ``walk * sqrt(dt)``;
        it is :class:`RandomWalk` on the heads' pattern.
    direction : {'worst', 'random', 'same'} or array_like, shape (S, 3)
        Drift direction of each head. ``'worst'``: the paper's worst case, the
        reference head (index 0, the paper's central sensor) drifts along ``+axis``
        and every other head along ``-axis``; ``'random'``: an independent random
        unit vector per head; ``'same'``: all along ``axis`` (cancels exactly in W);
        an array gives them.
    axis : array_like, shape (3,), optional
        Direction used by ``'worst'`` and ``'same'``. The paper does not state its
        choice, and it matters: on the paper's layout at ``omega = w (1,1,1)/sqrt(3)``
        the drift of omega_hat is twice as large for an axis perpendicular to omega as
        for one along it. Default (None): for ``'worst'`` the axis that makes the
        first-order drift largest for the run's initial omega
        (:func:`errbudget.analysis.sensitivity.worst_bias_axis`, found by the
        simulator), so that 'worst' is the worst case of the pattern; for ``'same'``
        ``(1, 1, 1)/sqrt(3)``.
    """

    rate: float
    walk: float = 0.0
    direction: object = "worst"
    axis: object = None

    def __post_init__(self):
        object.__setattr__(self, "rate", nonneg("rate", "m/s^2/s", "drift_rate")(self.rate))
        object.__setattr__(self, "walk", nonneg("walk", "m/s^2/sqrt(s)", "accel_random_walk")(self.walk))
        if self.axis is not None:
            ax = as_vector(self.axis, "axis")
            big = np.max(np.abs(ax))
            if big == 0 or np.linalg.norm(ax / big) * big < 1e-12:  # scaled first: |1e154 (1,1,1)| overflows
                raise InputError("axis", "expected a non-zero vector")
            ax = ax / big
            object.__setattr__(self, "axis", ax / np.linalg.norm(ax))
        if isinstance(self.direction, str):
            if self.direction not in ("worst", "random", "same"):
                raise InputError("direction", "expected 'worst', 'random', 'same' or an (S, 3) array, "
                                 f"got {self.direction!r}")
        else:
            object.__setattr__(self, "direction", check_directions(self.direction, "direction"))

    @classmethod
    def per_day(cls, rate_per_day, **kw):
        """A drift given in m/s^2 per day (``rate = rate_per_day / DAY``).

        Parameters
        ----------
        rate_per_day : float
            m/s^2/day (>= 0).
        **kw
            ``walk``, ``direction``, ``axis`` as in :class:`BiasDrift`.
        """
        rate_per_day = bounded(as_nonnegative(rate_per_day, "rate_per_day", "m/s^2/day"), "rate_per_day",
                                "m/s^2/day")
        return cls(rate_per_day / DAY, **kw)

    @classmethod
    def paper(cls, **kw):
        """The paper's drift: 5.9e-7 m/s^2/day, worst-case directions.

        Parameters
        ----------
        **kw
            ``walk``, ``direction``, ``axis`` as in :class:`BiasDrift`.
        """
        return cls.per_day(PAPER_DRIFT_PER_DAY, **kw)

    @property
    def needs_worst_axis(self):
        """True if the 'worst' axis must be found for the run (``axis`` left None)."""
        return isinstance(self.direction, str) and self.direction == "worst" and self.axis is None

    @property
    def random_directions(self):
        """True for ``direction='random'``."""
        return isinstance(self.direction, str) and self.direction == "random"

    def signs(self, n_sensors):
        """The pattern's signs: +1 for head 0, -1 for the others ('worst'), all +1 ('same').

        Parameters
        ----------
        n_sensors : int
            S.

        Returns
        -------
        ndarray, shape (S,)
        """
        sign = np.ones(n_sensors)
        if isinstance(self.direction, str) and self.direction == "worst":
            sign[1:] = -1.0
        return sign

    def directions(self, n_sensors, rng, worst_axis=None, members=None):
        """Unit drift direction of each head, shape (S, 3).

        Parameters
        ----------
        n_sensors : int
            S.
        rng : numpy.random.Generator
            Draws the ``'random'`` directions.
        worst_axis : array_like, shape (3,), optional
            The axis of ``'worst'`` when ``axis`` is None.
        members : int, optional
            Draw this many independent sets at once: shape (members, S, 3).
        """
        if isinstance(self.direction, str):
            if self.direction == "random":
                return unit_rows(rng, n_sensors, members)
            if self.direction == "worst":
                axis = self.axis if self.axis is not None else worst_axis
                if axis is None:
                    raise InputError("axis", "'worst' needs an axis, or worst_axis from worst_bias_axis()")
            else:
                axis = self.axis if self.axis is not None else np.ones(3) / np.sqrt(3)
            d = self.signs(n_sensors)[:, None] * np.asarray(axis, dtype=float)
        else:
            d = self.direction
            if len(d) != n_sensors:
                raise InputError("direction", f"expected shape ({n_sensors}, 3) (one per sensor head), got {d.shape}")
        return np.broadcast_to(d, lead_shape(members) + d.shape).copy()

    def __repr__(self):
        d = self.direction if isinstance(self.direction, str) else "given"
        ax = "" if self.axis is None else f", axis={np.array2string(self.axis, precision=4)}"
        return f"BiasDrift({self.rate * DAY:.4g} m/s^2/day, walk={self.walk:g} m/s^2/sqrt(s), {d}{ax})"


def _check_bias(value):
    if value is not None and not isinstance(value, BiasDrift):
        raise InputTypeError("bias", f"expected a BiasDrift, got {type(value).__name__}")
    return value


class _Bias(Source):
    name, kind, per, dim, stream, process_stream = "bias", "process", "head", 3, 2, 2
    stage = "additive"
    tolerance = Tolerance("drift", "drift rate", "m/s^2/day", "bias", rank=3, search_max=1e3)
    params = (Param("bias", None, "BiasDrift, optional", "Bias drift per sensor head.", _check_bias,
                    PLAUSIBLE["bias"]),)
    config_keys = (ConfigKey("drift_per_day", "m/s^2/day", 0.0, "bias drift rate, 0 = off", "5.9e-7"),
                   ConfigKey("walk", "m/s^2/sqrt(s)", 0.0, "bias random walk"),
                   ConfigKey("drift_direction", "", "worst", "worst | random | same"),
                   ConfigKey("drift_axis", "", None, "axis of worst / same (default: the worst axis for the run)",
                             "[1, 1, 1]"))

    def active(self, errors):
        b = errors.bias
        return b is not None and (b.rate > 0 or b.walk > 0)

    def needs_worst_axis(self, errors):
        return errors.bias is not None and errors.bias.needs_worst_axis and self.active(errors)

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S, lead = array.n_sensors, lead_shape(members)
        b = errors.bias
        if b is None or not self.active(errors):  # BiasDrift(0): off, whatever its pattern
            return {"bias_rate": np.zeros(lead + (S,)), "bias_walk": np.zeros(lead + (S,)),
                    "bias_directions": np.zeros(lead + (S, 3))}
        return {"bias_rate": np.full(lead + (S,), b.rate), "bias_walk": np.full(lead + (S,), b.walk),
                "bias_directions": b.directions(S, rng, worst_axis, members)}

    @staticmethod
    def bias_map(values, array):
        """``B[e, k] = d_e . b_k`` for the head k of element e, else 0; shape (E, S) (or (n, E, S))."""
        bd = values["bias_directions"]
        k = array.sensor
        E, S = array.n_elements, array.n_sensors
        B = np.zeros(bd.shape[:-2] + (E, S))
        B[..., np.arange(E), k] = np.sum(array.directions * bd[..., k, :], axis=-1)
        return B

    def process(self, values, array, dt, rng):
        if not (np.any(values["bias_rate"] > 0) or np.any(values["bias_walk"] > 0)):
            return None
        k = array.sensor
        proj = np.sum(array.directions * values["bias_directions"][k], axis=1)  # d_e . b_k(e), (E,)
        rate = values["bias_rate"]
        wstep = values["bias_walk"] * np.sqrt(dt)
        has_walk = bool(np.any(wstep > 0))
        state = np.zeros(len(rate))

        ramp = rate[k] * proj  # the ramp each element reads, per second

        def draw(n0, m):
            return rng.standard_normal((m, len(rate))) if has_walk else None

        def value(n0, m, z):
            # beta_k(t) (d_e . b_k) for the head k of each element e; no BLAS (its threads would spin)
            out = np.multiply.outer((n0 + np.arange(m)) * dt, ramp)
            if has_walk:
                steps = wstep * z
                if n0 == 0:
                    steps[0] = 0.0  # beta(t_0) = 0
                # one running sum from the first sample, whatever the chunks: the carried state is the
                # sum's first term (state + cumsum(steps) would round differently at each chunk boundary)
                steps[0] += state
                walk = np.cumsum(steps, axis=0)
                state[:] = walk[-1]
                out += walk[:, k] * proj
            return out

        return draw, value

    def marginal(self, values, array, duration, rng):
        rate, walk = values["bias_rate"], values["bias_walk"]  # (n, S)
        beta = rate * duration + walk * np.sqrt(duration) * rng.standard_normal(rate.shape)
        k = array.sensor
        return beta[:, k] * np.sum(array.directions * values["bias_directions"][:, k], axis=-1)  # d_e . b_k(e)

    def apply_symbolic(self, terms, sym):
        terms["add"] = terms["add"] + sum(di * bi for di, bi in zip(terms["d0"], sym))

    def moments(self, errors, values, J, ctx):
        b, T = errors.bias, ctx["duration"]
        if T is None:
            ctx["assumptions"].append("bias drift left out: give duration (s) to include it")
            return []
        n, S = J.shape[0], J.shape[2] // 3
        beta, wsd = b.rate * T, b.walk * np.sqrt(T)
        rows = []
        zero = np.zeros((n, 3))
        if b.random_directions:
            if beta > 0:
                rows.append(budget_row("bias", f"bias drift, random directions, T = {T:g} s", beta, "m/s^2", "random",
                                       random_cov(beta**2 / 3, J), zero))
            walk_cov = random_cov(wsd**2 / 3, J)
        else:
            if b.needs_worst_axis:  # the pattern on each configuration's own worst axis
                u = b.signs(S)[None, :, None] * ctx["worst_axes"][:, None, :]  # (n, S, 3)
            else:
                u = np.broadcast_to(values["bias_directions"], (n, S, 3))
            if beta > 0:
                cov, m = systematic(J, beta * u.reshape(n, -1))
                pattern = b.direction if isinstance(b.direction, str) else "given"
                rows.append(budget_row("bias", f"bias drift ({pattern}), T = {T:g} s", beta, "m/s^2", "systematic",
                                       cov, m))
            cols = np.einsum("nisk,nsk->nis", J.reshape(n, 3, S, 3), u)  # one column per head
            walk_cov = wsd**2 * np.einsum("nis,njs->nij", cols, cols)
        if wsd > 0:
            rows.append(budget_row("bias_walk", f"bias random walk, T = {T:g} s", wsd, "m/s^2", "random", walk_cov, zero))
        ctx["assumptions"].append(f"bias: drift {b.rate * DAY:.3g} m/s^2/day over T = {T:g} s from zero, as in the "
                                  "simulator")
        return rows

    def allan_terms(self, errors, values, J, ctx):
        from ..noise import Ramp, RandomWalkProcess

        b, array = errors.bias, ctx["array"]
        S, n = array.n_sensors, J.shape[0]
        k = array.sensor
        terms = []
        for size, model, process, common in ((b.rate, Ramp(), "ramp", True),
                                             (b.walk, RandomWalkProcess(), "random_walk", False)):
            if size == 0:
                continue
            if b.random_directions:
                G = random_head_gains(J, array, size)
            else:
                if b.needs_worst_axis:
                    u = b.signs(S)[None, :, None] * np.broadcast_to(ctx["worst_axes"], (n, 3))[:, None, :]
                else:
                    u = np.broadcast_to(values["bias_directions"], (n, S, 3))
                coef = size * np.sum(array.directions * u[:, k, :], axis=-1)  # (n, E)
                ch, C = (np.zeros(len(k), dtype=np.int64), 1) if common else (k.astype(np.int64), S)
                cols = channel_columns(J, coef, ch, C)
                G = np.einsum("nic,njc->nij", cols, cols)
            label = (f"bias drift {b.rate * DAY:.4g} m/s^2/day" if process == "ramp"
                     else f"bias random walk {b.walk:.4g} m/s^2/sqrt(s)")
            terms.append({"source": "bias", "process": process, "label": label, "model": model, "gains": G})
        return terms

    def from_config(self, table, array, where):
        drift = cfg_quantity(table.get("drift_per_day", 0.0), f"{where} drift_per_day", "drift_rate",
                             plain_unit="m/s^2/day")
        walk = cfg_quantity(table.get("walk", 0.0), f"{where} walk", "accel_random_walk")
        direction = cfg_choice(table.get("drift_direction", "worst"), f"{where} drift_direction",
                               ("worst", "random", "same"))
        axis = cfg_vector(table["drift_axis"], f"{where} drift_axis") if "drift_axis" in table else None
        if axis is not None and np.linalg.norm(axis) == 0:
            raise InputError(f"{where} drift_axis", "expected a non-zero vector")
        if drift == 0 and walk == 0:
            return {"bias": None}
        return {"bias": BiasDrift.per_day(drift, walk=walk, direction=direction, axis=axis)}

    def describe(self, errors):
        b = errors.bias
        if not self.active(errors):
            return "no drift"
        d = b.direction if isinstance(b.direction, str) else "given directions"
        txt = f"drift {b.rate * DAY:.4g} m/s^2/day ({d})"
        if b.walk > 0:
            txt += f", bias walk {b.walk:.4g} m/s^2/sqrt(s)"
        return txt


#: the record of the bias drift
BIAS = _Bias()
