"""The plausible ranges of the sources' sizes: beyond them a value is kept and warned about.

Each :class:`Plausible` bounds one figure of a keyword of :class:`~errbudget.model.sources.SensorErrors`;
:data:`PLAUSIBLE` holds them by keyword and each record's :class:`~errbudget.model.sources.params.Param`
declares its entry.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import DAY, STANDARD_GRAVITY

__all__ = ["PLAUSIBLE", "Plausible"]


@dataclass(frozen=True)
class Plausible:
    """The plausible range of one figure of a :class:`SensorErrors` keyword.

    A value above ``limit`` is kept (it may be meant, e.g. a stress test) and warned
    about with an :class:`errbudget.ImplausibleInputWarning`: most such values are a
    unit slip (micro-g given as m/s^2, a rate per day given per second, ppm given as
    a fraction).

    Attributes
    ----------
    figure : str
        The figure, as named in the message (the keyword, or ``keyword.attribute``).
    limit : float
        The largest plausible value, in ``unit`` (SI).
    unit : str
        SI unit of the figure (``''``: dimensionless).
    shown : tuple of (str, float)
        The unit the figure is also shown in and its size in ``unit``
        (``('g', 9.80665)``).
    what : str
        What the value would be implausible for (``"an accelerometer's white noise per
        sample"``).
    reason : str
        Why the bound: the range of real sensors.
    hint : callable
        ``value -> text`` after "did you mean": the value the number probably meant.
    get : str
        The attribute of the keyword's value that holds the figure (``'rate'`` of a
        :class:`BiasDrift`, ``'size'`` of a process); ``''``: the value itself.
    note : callable, optional
        ``value -> text`` added after the figure (e.g. the single-shot resolution of
        a noise).
    """

    figure: str
    limit: float
    unit: str
    shown: tuple
    what: str
    reason: str
    hint: object
    get: str = ""
    note: object = None

    def value_of(self, value):
        """The figure of a keyword's checked value: a float (the largest entry of an array), or None.

        Parameters
        ----------
        value : object
            The keyword's value after its check (a number, an array, a BiasDrift, a process).
        """
        v = getattr(value, self.get) if self.get else value
        if v is None:
            return None
        a = np.abs(np.asarray(v, dtype=float))  # the largest magnitude (a signed vector of offsets)
        return float(np.max(a)) if a.size else None

    def message(self, value):
        """The warning line for ``value`` (its figure), or ``''`` within the bound.

        Parameters
        ----------
        value : object
            The keyword's value after its check.

        Returns
        -------
        str
        """
        v = self.value_of(value)
        if v is None or not v > self.limit:
            return ""
        name, size = self.shown
        unit = f" {self.unit}" if self.unit else ""
        raw = getattr(value, self.get) if self.get else value
        many = np.size(raw) > 1
        note = self.note(v) if self.note is not None else ""
        also = f" is {v / size:.3g} {name}" if name != self.unit else ""
        return (f"{self.figure} {v:.3g}{unit}{' (the largest of ' + str(np.size(raw)) + ' values)' if many else ''}"
                f"{note}{also}: implausible for {self.what} (above {self.limit / size:.3g} {name}: "
                f"{self.reason}); kept as given; did you mean {self.hint(v)}?"
                + (f" A plain number is read in {self.unit}." if self.unit else ""))


_SQRT3 = float(np.sqrt(3.0))
_UG = STANDARD_GRAVITY * 1e-6  # one micro-g, m/s^2


def _in_ug(per=""):
    """A hint that reads the number in micro-g (``per``: the rest of the unit)."""
    return lambda v: f"{v:.3g} ug{per} ({v * _UG:.3g} m/s^2{per})"


#: the plausible range of each keyword of :class:`SensorErrors` with a size, by keyword (a tuple of
#: :class:`Plausible`, one per figure); each record's :class:`Param` declares its entry
#: (``Param.plausible``). A value beyond its bound is kept and warned about
#: (:class:`errbudget.ImplausibleInputWarning`), never refused (:data:`SOURCE_MAX` refuses).
PLAUSIBLE = {
    "noise": (Plausible(
        "noise", STANDARD_GRAVITY, "m/s^2", ("g", STANDARD_GRAVITY), "an accelerometer's white noise per sample",
        "accelerometers read micro-g to milli-g of white noise per sample; at 1 g the sensor reads noise, not motion",
        lambda v: f"{v:.3g} ug ({v * _UG:.3g} m/s^2; a resolution of {_SQRT3 * v:.3g} ug)",
        note=lambda v: f" per element and sample (a single-shot resolution of {_SQRT3 * v:.3g} m/s^2, "
                       f"{_SQRT3 * v / STANDARD_GRAVITY:.3g} g)"),),
    "noise_density": (Plausible(
        "noise_density", STANDARD_GRAVITY, "m/s^2/sqrt(Hz)", ("g/sqrt(Hz)", STANDARD_GRAVITY),
        "an accelerometer's white-noise density",
        "MEMS accelerometers have 10 ug to 1 mg/sqrt(Hz), navigation-grade ones less than 10 ug/sqrt(Hz)",
        lambda v: f"'{v:.3g} ug/sqrt(Hz)' ({v * _UG:.3g} m/s^2/sqrt(Hz))"),),
    "bias": (Plausible(
        "bias.rate", STANDARD_GRAVITY / DAY, "m/s^2/s", ("g/day", STANDARD_GRAVITY / DAY),
        "an accelerometer's bias drift",
        "biases drift by micro-g to milli-g a day; 1 g a day is a sensor off its range within a day",
        lambda v: f"BiasDrift.per_day({v:.3g}), {v:.3g} m/s^2 per day (BiasDrift's rate is per second)",
        get="rate"),
        Plausible(
        "bias.walk", STANDARD_GRAVITY / np.sqrt(DAY), "m/s^2/sqrt(s)",
        ("g/sqrt(day)", STANDARD_GRAVITY / np.sqrt(DAY)),
        "an accelerometer's bias random walk",
        "a walk that reaches 1 g rms within a day is a sensor off its range; real ones walk by micro-g/sqrt(s)",
        _in_ug("/sqrt(s)"), get="walk")),
    "position_error": (Plausible(
        "position_error", 1.0, "m", ("m", 1.0), "a sensor head's position error",
        "heads are placed to a millimetre or better; an error of a metre is another array, not an error of this one",
        lambda v: f"{v:.3g} mm ({v * 1e-3:.3g} m)"),),
    "misalignment": (Plausible(
        "misalignment", 0.1, "rad", ("deg", np.pi / 180.0), "a sensor head's misalignment",
        "heads are aligned to milliradians; beyond 0.1 rad the small-angle model of the budget fails too",
        lambda v: f"{v:.3g} mrad ({v * 1e-3:.3g} rad) or {v:.3g} deg ({np.radians(v):.3g} rad)"),),
    "scale_factor": (Plausible(
        "scale_factor", 0.1, "", ("%", 0.01), "an accelerometer's scale-factor error",
        "calibrated accelerometers err by 10 to 1000 ppm; 10 % is an uncalibrated or broken sensor",
        lambda v: f"{v:.3g} ppm ({v * 1e-6:.3g})"),),
    "bias_instability": (Plausible(
        "bias_instability", STANDARD_GRAVITY, "m/s^2", ("g", STANDARD_GRAVITY), "an accelerometer's bias instability",
        "bias instabilities are of micro-g to milli-g", _in_ug(), get="size"),),
    "random_walk": (Plausible(
        "random_walk", STANDARD_GRAVITY / np.sqrt(DAY), "m/s^2/sqrt(s)",
        ("g/sqrt(day)", STANDARD_GRAVITY / np.sqrt(DAY)),
        "an accelerometer's random walk",
        "a walk that reaches 1 g rms within a day is a sensor off its range; real ones walk by micro-g/sqrt(s)",
        _in_ug("/sqrt(s)"), get="size"),),
    "gauss_markov": (Plausible(
        "gauss_markov", STANDARD_GRAVITY, "m/s^2", ("g", STANDARD_GRAVITY), "an accelerometer's correlated bias",
        "correlated biases are of micro-g to milli-g", _in_ug(), get="size"),),
    "turn_on_bias": (Plausible(
        "turn_on_bias", STANDARD_GRAVITY, "m/s^2", ("g", STANDARD_GRAVITY), "an accelerometer's turn-on bias",
        "turn-on biases (bias repeatability) are of micro-g to tens of milli-g", _in_ug()),),
    "quantisation": (Plausible(
        "quantisation", 1.0, "m/s", ("m/s", 1.0), "an accelerometer's velocity quantum",
        "velocity increments are quantised to micrometres to millimetres per second; a step of 1 m/s is 1 g over "
        "0.1 s", lambda v: f"{v:.3g} mm/s ({v * 1e-3:.3g} m/s)", get="size"),),
}
