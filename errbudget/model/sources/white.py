"""White noise of the elements: ``noise`` (per sample) or ``noise_density`` (independent of dt)."""
from __future__ import annotations

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_choice, as_nonnegative
from .base import Source
from .rows import budget_row, gram
from .params import ConfigKey, Param, bounded, cfg_choice, cfg_quantity, lead_shape, noise_from_resolution
from .plausibility import PLAUSIBLE

__all__ = ["NOISE", "white_sigma_of"]


def _check_noise(value):
    """One number >= 0, or one per element (shape (E,), checked against the array when drawn), m/s^2."""
    try:
        scalar = np.ndim(value) == 0 or isinstance(value, str)
    except ValueError:  # a ragged nested list: numpy cannot tell its dimensions
        raise InputTypeError("noise", f"expected a number or a flat list of numbers, got {value!r:.60}") from None
    if scalar:
        return bounded(as_nonnegative(value, "noise", "m/s^2"), "noise", "m/s^2")
    a = bounded(as_nonnegative(value, "noise", "m/s^2", scalar=False), "noise", "m/s^2")
    if a.ndim != 1 or a.size == 0:
        raise InputError("noise", f"expected a number or one value per element (shape (E,)), got shape {a.shape}")
    return a


def white_sigma_of(values, dt):
    """White noise per sample of each element (m/s^2), shape (..., E): ``noise``, or ``N / sqrt(dt)`` of
    ``noise_density`` (:func:`errbudget.units.white_sigma`, the one conversion; N already IEEE 952's).

    Parameters
    ----------
    values : dict
        A static draw (``sigma`` and ``white_density``).
    dt : float or None
        Sample interval, s (needed only for a density).
    """
    from ...units import white_sigma

    dens = values["white_density"]
    if not np.any(dens > 0):
        return values["sigma"]
    return values["sigma"] + white_sigma(dens, dt)


def _check_density(value):
    """One noise density >= 0 (m/s^2/sqrt(Hz), or a string with a unit), or one per element."""
    from ...units import to_si

    if isinstance(value, bool):
        raise InputTypeError("noise_density", "expected a number or a quantity, got a bool")
    a = bounded(to_si(value, "noise_density", "noise_density", minimum=0.0), "noise_density", "m/s^2/sqrt(Hz)")
    if np.ndim(a) > 1 or (np.ndim(a) == 1 and np.size(a) == 0):
        raise InputError("noise_density", "expected a number or one value per element (shape (E,)), got shape "
                         f"{np.shape(a)}")
    return a if np.ndim(a) == 0 else np.asarray(a, float)


def _check_convention(value):
    from ...units import NOISE_CONVENTIONS

    return as_choice(value, "noise_convention", NOISE_CONVENTIONS)


class _Noise(Source):
    name, kind, per, dim, stream, process_stream = "noise", "process", "element", 1, 1, 1
    stage = "additive"
    params = (Param("noise", None, "float or array_like, shape (E,), optional",
                    "White-noise standard deviation of each element per sample, m/s^2 (>= 0). A float applies "
                    "to every element. See :func:`noise_from_resolution`; ``noise_density`` instead gives it "
                    "independent of the sample interval.",
                    lambda v: None if v is None else _check_noise(v), PLAUSIBLE["noise"]),
              Param("noise_density", None, "float or str or array_like, shape (E,), optional",
                    "White-noise density of each element, m/s^2/sqrt(Hz) (or a quantity, ``'25 ug/sqrt(Hz)'``), "
                    "read with ``noise_convention`` (instead of ``noise``): the per-sample sigma is "
                    "``N / sqrt(dt)`` (:func:`errbudget.units.white_sigma`).",
                    lambda v: None if v is None else _check_density(v), PLAUSIBLE["noise_density"]),
              Param("noise_convention", "ieee952", "{'ieee952', 'asd_one_sided'}, optional",
                    "How ``noise_density`` is read: IEEE Std 952's N (``sigma_Allan(tau) = N / sqrt(tau)``), or "
                    "a one-sided amplitude spectral density (``N = ASD / sqrt(2)``).", _check_convention))
    config_keys = (ConfigKey("resolution", "m/s^2", None,
                             "single-shot norm resolution: noise = resolution/sqrt(3)", "7.6e-5"),
                   ConfigKey("noise", "m/s^2", None, "white noise per element and sample (instead of resolution); "
                             "one number or one per element", "4.39e-5"),
                   ConfigKey("noise_density", "m/s^2/sqrt(Hz)", None, "white-noise density per element (instead "
                             "of resolution or noise), independent of dt", '"25 ug/sqrt(Hz)"'),
                   ConfigKey("noise_convention", "", "ieee952", "ieee952 (N of IEEE Std 952) | asd_one_sided "
                             "(a one-sided ASD: N = ASD/sqrt(2))"))

    def check(self, errors):
        if errors.noise is not None and errors.noise_density is not None:
            raise InputError("noise_density", "give either noise (m/s^2 per sample) or noise_density "
                             "(m/s^2/sqrt(Hz)), not both")

    def active(self, errors):
        return any(v is not None and bool(np.any(np.asarray(v) > 0)) for v in (errors.noise, errors.noise_density))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        from ...units import white_density, white_sigma

        E = array.n_elements
        out = {}
        for key, v in (("sigma", errors.noise), ("white_density", errors.noise_density)):
            if np.ndim(v) > 1 or (np.ndim(v) == 1 and np.shape(v) != (E,)):
                name = "noise" if key == "sigma" else "noise_density"
                raise InputError(name, f"expected a float or {E} values (one per element), got shape {np.shape(v)}")
            a = np.zeros(E) if v is None else np.broadcast_to(np.asarray(v, float), (E,))
            if key == "white_density" and v is not None:  # IEEE 952's N, whatever the reading
                a = white_density(white_sigma(a, 1.0, errors.noise_convention), 1.0)
            out[key] = np.broadcast_to(a, lead_shape(members) + (E,)).copy()
        return out

    def process(self, values, array, dt, rng):
        sigma = white_sigma_of(values, dt)
        if not np.any(sigma > 0):
            return None

        def draw(n0, m):
            return rng.standard_normal((m, len(sigma)))

        def value(n0, m, z):
            z *= sigma
            return z

        return draw, value

    def marginal(self, values, array, duration, rng):
        if np.any(values["white_density"] > 0):
            raise InputError("noise_density", "one sample of white noise given as a density needs a sample "
                             "interval; give noise (m/s^2 per sample) or use simulate()")
        sigma = values["sigma"]  # (n, E)
        return sigma * rng.standard_normal(sigma.shape)

    def apply_symbolic(self, terms, sym):
        terms["add"] = terms["add"] + sym[0]

    def density(self, values, dt):
        """IEEE 952's N of each element (m/s^2/sqrt(Hz)), shape (E,): given, or ``sigma sqrt(dt)``
        (:func:`errbudget.units.white_density`)."""
        from ...units import white_density

        return np.where(values["white_density"] > 0, values["white_density"], white_density(values["sigma"], dt))

    def allan_terms(self, errors, values, J, ctx):
        from ..noise import White

        N = self.density(values, ctx["dt"])
        return [{"source": "noise", "process": "white", "label": self.describe(errors), "model": White(),
                 "gains": gram(J, N**2)}]

    def moments(self, errors, values, J, ctx):
        average = ctx["average"]
        if np.any(values["white_density"] > 0) and ctx.get("dt") is None:
            raise InputError("dt", "white noise given as a density (noise_density) needs the sample interval dt (s) "
                             "for the budget of a sample")
        sigma = white_sigma_of(values, ctx.get("dt"))
        cov = gram(J, sigma**2 / average)
        label = "white noise" + (f" (mean of {average} samples)" if average > 1 else " (one sample)")
        return [budget_row("noise", label, float(np.sqrt(np.mean(sigma**2))), "m/s^2", "random", cov,
                           np.zeros(J.shape[:1] + (3,)))]

    def from_config(self, table, array, where):
        given = [k for k in ("resolution", "noise", "noise_density") if k in table]
        if len(given) > 1:
            raise InputError(f"{where} {given[1]}", "give either resolution (m/s^2, norm), noise (m/s^2 per element "
                             f"and sample) or noise_density (m/s^2/sqrt(Hz)), not {' and '.join(given)}")
        conv = {}
        if "noise_convention" in table:
            conv = {"noise_convention": cfg_choice(table["noise_convention"], f"{where} noise_convention",
                                                   ("ieee952", "asd_one_sided"))}
        if "noise_density" in table:
            return {"noise_density": cfg_quantity(table["noise_density"], f"{where} noise_density",
                                                  "noise_density", per=array.n_elements, of=array.name), **conv}
        if conv:
            raise InputError(f"{where} noise_convention", "applies to noise_density only")
        if "noise" in table:
            value = table["noise"]
            if isinstance(value, (list, tuple)):
                if len(value) != array.n_elements:
                    raise InputError(f"{where} noise", f"expected one number or {array.n_elements} numbers "
                                     f"(one per element of {array.name}), got {len(value)}")
                return {"noise": np.array([cfg_quantity(v, f"{where} noise", "acceleration") for v in value])}
            return {"noise": cfg_quantity(value, f"{where} noise", "acceleration")}
        if "resolution" not in table:
            return {}  # no white noise: a [sensors] table gives its own (preset = "paper" the paper's)
        res = cfg_quantity(table["resolution"], f"{where} resolution", "acceleration")
        return {"noise": noise_from_resolution(res)}

    def describe(self, errors):
        noise = errors.noise
        if not self.active(errors):
            return "no white noise"
        if errors.noise_density is not None:
            d = errors.noise_density
            txt = f"{float(d):.4g}" if np.ndim(d) == 0 else f"{np.min(d):.4g}..{np.max(d):.4g}"
            conv = "" if errors.noise_convention == "ieee952" else " (one-sided ASD)"
            return f"noise density {txt} m/s^2/sqrt(Hz) per element{conv}"
        if np.ndim(noise) == 0:
            return f"noise {float(noise):.4g} m/s^2 per element (resolution {float(noise) * np.sqrt(3):.4g} m/s^2)"
        return f"noise {np.min(noise):.4g}..{np.max(noise):.4g} m/s^2 per element"


#: the record of the white noise
NOISE = _Noise()
