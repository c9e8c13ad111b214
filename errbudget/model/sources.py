"""The error sources of an accelerometer array: one record per source.

Every source is off unless asked for. The reading of element ``e`` of sensor head
``k`` at time ``t_n`` is (the paper's model, Eqs. 5, 7 and the text of its Sec.
"Resolution analysis", made explicit for single-axis elements):

.. math::

    y_e(t_n) = (1 + \\kappa_e)\\,(M_k^T d_e)^T \\big(s + W(t_n)\\,(r_e + \\delta r\\, u_k)\\big)
               + \\sigma_e\\, z_{e,n} + \\beta_k(t_n)\\, d_e^T b_k

- ``sigma_e`` white noise per element (m/s^2); for a triad with isotropic noise this
  equals the paper's ``M_theta (a + eta)``, since a rotated isotropic Gaussian is
  the same Gaussian.
- ``beta_k(t_n) = rate * t_n + walk * sqrt(dt) * sum_{0<m<=n} z_m`` (m/s^2), starting
  at 0: the paper's ``beta(t_n) ~ N(beta(t_{n-1}) + beta_dot dt, sigma_walk^2)`` with
  ``sigma_walk = walk sqrt(dt)`` (the paper leaves it unstated; default 0).
- ``b_k`` the unit drift direction of head ``k``.
- ``delta_r u_k``: the true position is off the nominal one by ``delta_r`` along a
  unit ``u_k``, fixed in time; estimators use the nominal positions.
- ``M_k``: rotation by ``theta`` about a unit axis, fixed in time.
- ``kappa_e``: scale-factor error of element ``e``, drawn once, fixed in time.
- ``s``: a common specific force (linear acceleration, or gravity held fixed in the
  body frame), m/s^2, body frame, plus ``-R(t)^T g`` for a gravitational acceleration
  ``g`` given in the world frame (``gravity``): the body frame coincides with the
  world frame at t = 0 and turns with the motion. The paper leaves both out; with
  misalignment they give the large term ``theta |g|``.

One record per source
---------------------
Each entry of :data:`SOURCES` is a :class:`Source`: its parameters (names, units,
defaults, checks) and everything every layer needs to know about it. The layers
iterate over the table and never name a source:

- how it is drawn (:meth:`Source.realize`, from its own static random stream),
- how it enters the readings: static sources change the true design rows
  (:meth:`Source.apply_design`), processes add to the readings over time
  (:meth:`Source.process`), conditions set the specific force
  (:mod:`errbudget.model.readings` composes them),
- its symbolic term (:meth:`Source.apply_symbolic`), from which
  :mod:`errbudget.analysis.symbolic` builds the reading expression and
  :mod:`errbudget.analysis.compiled` its Jacobian block,
- its budget rows (:meth:`Source.moments`, used by :mod:`errbudget.analysis.linear_budget`),
- its configuration keys and their units (:attr:`Source.config_keys`,
  :meth:`Source.from_config`) and its one-line description (:meth:`Source.describe`).

:class:`SensorErrors` takes the parameters of every record as keywords.
"""
from __future__ import annotations

import dataclasses
import inspect
import math
import numbers
from dataclasses import dataclass

import numpy as np
from numba import njit

from .._validate import ImplausibleInputWarning, as_array, as_bool, as_choice, as_nonnegative, as_vector, warn_validity

__all__ = [
    "ALIASES",
    "DAY",
    "SOURCE_MAX",
    "PAPER_RESOLUTION",
    "PAPER_DRIFT_PER_DAY",
    "PLAUSIBLE",
    "Plausible",
    "STANDARD_GRAVITY",
    "BiasDrift",
    "BiasInstability",
    "ConfigKey",
    "GaussMarkov",
    "PATTERNS",
    "Quantisation",
    "RandomWalk",
    "Param",
    "RealizedErrors",
    "SOURCES",
    "SensorErrors",
    "Source",
    "noise_from_resolution",
    "rotation_about",
    "channel_columns",
    "process_gains",
    "random_head_gains",
    "source",
    "white_sigma",
    "white_sigma_of",
]

DAY = 86400.0  #: seconds per day, for drift rates given per day
STANDARD_GRAVITY = 9.80665  #: g, m/s^2 (the 'g' of accelerometer datasheets; the plausibility bounds use it)
PAPER_RESOLUTION = 7.6e-5  #: single-shot norm resolution of the paper's sensors, m/s^2
PAPER_DRIFT_PER_DAY = 5.9e-7  #: the paper's bias drift rate, m/s^2/day


def noise_from_resolution(resolution):
    """Per-component white noise from a single-shot norm resolution.

    The paper (Sec. "Long-term stability") models each component of a three-axis
    sensor with the same sigma, ``sigma = resolution / sqrt(3)``.

    Parameters
    ----------
    resolution : float
        Single-shot resolution of the norm of the acceleration vector, m/s^2 (>= 0).

    Returns
    -------
    float
        sigma per component, m/s^2.
    """
    return _bounded(as_nonnegative(resolution, "resolution", "m/s^2"), "resolution", "m/s^2") / np.sqrt(3.0)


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
    from .kinematics import skew

    a = as_array(axis, "axis")
    if a.ndim == 0 or a.shape[-1] != 3:
        raise ValueError(f"axis: expected shape (..., 3), got {a.shape}")
    m = np.abs(a).max(axis=-1, keepdims=True) if a.size else np.ones(a.shape[:-1] + (1,))
    if np.any(m == 0):
        raise ValueError("axis: a rotation axis is zero")
    a = a / m  # |a|^2 neither under- nor overflows
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    K = skew(a)
    th = as_array(angle, "angle")[..., None, None]
    return np.eye(3) + np.sin(th) * K + (1.0 - np.cos(th)) * (K @ K)


def _unit_rows(rng, n, members=None):
    v = rng.standard_normal((n, 3) if members is None else (members, n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _lead(members):
    """The leading shape of stacked draws: () for one draw, (members,) for an ensemble."""
    return () if members is None else (members,)


def _directions(value, n, rng, name, members=None):
    """'random' or an (n, 3) array of directions -> unit rows (n, 3) (or (members, n, 3) drawn)."""
    if isinstance(value, str):
        if value != "random":
            raise ValueError(f"{name}: expected 'random' or an array of shape ({n}, 3), got {value!r}")
        return _unit_rows(rng, n, members)
    d = as_array(value, name, shape=(n, 3))
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm < 1e-12):
        raise ValueError(f"{name}: direction {int(np.argmin(nrm))} is zero")
    return d / nrm[:, None]


def _check_directions(value, name):
    """'random' or a finite (S, 3) array with no zero row (S is checked against the array later)."""
    if isinstance(value, str):
        if value != "random":
            raise ValueError(f"{name}: expected 'random' or an array of shape (S, 3), got {value!r}")
        return value
    d = as_array(value, name, ndim=2)
    if d.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (S, 3), got {d.shape}")
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm < 1e-12):
        raise ValueError(f"{name}: direction {int(np.argmin(nrm))} is zero")
    return d / nrm[:, None]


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
        object.__setattr__(self, "rate", _nonneg("rate", "m/s^2/s", "drift_rate")(self.rate))
        object.__setattr__(self, "walk", _nonneg("walk", "m/s^2/sqrt(s)", "accel_random_walk")(self.walk))
        if self.axis is not None:
            ax = as_vector(self.axis, "axis")
            big = np.max(np.abs(ax))
            if big == 0 or np.linalg.norm(ax / big) * big < 1e-12:  # scaled first: |1e154 (1,1,1)| overflows
                raise ValueError("axis: expected a non-zero vector")
            ax = ax / big
            object.__setattr__(self, "axis", ax / np.linalg.norm(ax))
        if isinstance(self.direction, str):
            if self.direction not in ("worst", "random", "same"):
                raise ValueError(f"direction: expected 'worst', 'random', 'same' or an (S, 3) array, "
                                 f"got {self.direction!r}")
        else:
            object.__setattr__(self, "direction", _check_directions(self.direction, "direction"))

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
        rate_per_day = _bounded(as_nonnegative(rate_per_day, "rate_per_day", "m/s^2/day"), "rate_per_day",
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
                return _unit_rows(rng, n_sensors, members)
            if self.direction == "worst":
                axis = self.axis if self.axis is not None else worst_axis
                if axis is None:
                    raise ValueError("axis: 'worst' needs an axis, or worst_axis from worst_bias_axis()")
            else:
                axis = self.axis if self.axis is not None else np.ones(3) / np.sqrt(3)
            d = self.signs(n_sensors)[:, None] * np.asarray(axis, dtype=float)
        else:
            d = self.direction
            if len(d) != n_sensors:
                raise ValueError(f"direction: expected shape ({n_sensors}, 3) (one per sensor head), got {d.shape}")
        return np.broadcast_to(d, _lead(members) + d.shape).copy()

    def __repr__(self):
        d = self.direction if isinstance(self.direction, str) else "given"
        ax = "" if self.axis is None else f", axis={np.array2string(self.axis, precision=4)}"
        return f"BiasDrift({self.rate * DAY:.4g} m/s^2/day, walk={self.walk:g} m/s^2/sqrt(s), {d}{ax})"


# ---------------------------------------------------------------------------- records
@dataclass(frozen=True)
class Param:
    """One keyword of :class:`SensorErrors`, owned by a source.

    Attributes
    ----------
    name : str
        The keyword.
    default : object
        Its default (the source is off at its default).
    type : str
        numpydoc type line.
    doc : str
        Meaning and unit.
    check : callable
        ``value -> validated value``; raises ValueError/TypeError naming the keyword.
    plausible : tuple of Plausible
        The plausible range of each figure of the keyword's value (its entry of
        :data:`PLAUSIBLE`; empty: no bound): :class:`SensorErrors` warns
        (:class:`errbudget.ImplausibleInputWarning`) for a value beyond it.
    """

    name: str
    default: object
    type: str
    doc: str
    check: object
    plausible: tuple = ()


@dataclass(frozen=True)
class ConfigKey:
    """One key of the ``[sensors]`` table of a configuration file.

    Attributes
    ----------
    key : str
    unit : str
    default : object
        The value when the key is absent, or None (no default: the source is off). No
        ``[sensors]`` key defaults to a paper's value: those come with ``preset = "paper"``.
    doc : str
    example : str
        A TOML value for the documentation (default: the default's).
    """

    key: str
    unit: str
    default: object
    doc: str
    example: str = ""

    def toml_example(self):
        """The key's line of example TOML, ``key = value``."""
        if self.example:
            value = self.example
        elif isinstance(self.default, str):
            value = f'"{self.default}"'
        else:
            value = repr(self.default)
        return f"{self.key} = {value}"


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


#: the largest size of an error source (SI: m/s^2, m, rad, relative): far beyond any sensor, and small
#: enough that its square, and its product with W at |omega| <= 1e100 rad/s, stay within float range
SOURCE_MAX = 1e50


def _bounded(a, name, unit):
    """``a`` (a number or an array, >= 0) refused above :data:`SOURCE_MAX`, naming ``name``."""
    if np.any(np.asarray(a) > SOURCE_MAX):
        raise ValueError(f"{name}: expected a value <= {SOURCE_MAX:g}{' ' + unit if unit else ''}, got "
                         f"{float(np.max(a)):g}")
    return a


def _nonneg(name, unit, kind=None):
    """The check of a size >= 0: a number (SI) or, with ``kind``, a quantity (:func:`errbudget.units.to_si`)."""
    def check(v):
        if kind is not None and not isinstance(v, (numbers.Real, np.ndarray)):
            from ..units import to_si

            v = to_si(v, kind, name, minimum=0.0)
        return _bounded(as_nonnegative(v, name, unit), name, unit)

    return check


def _optional_vector(name):
    return lambda v: None if v is None else as_vector(v, name)


def _cfg_number(value, label, unit="", minimum=0.0):
    """A finite real number >= minimum from a TOML value (not a boolean)."""
    try:
        finite = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(float(value))
    except OverflowError:  # an integer beyond float range
        finite = False
    if not finite:
        raise ValueError(f"{label}: expected a finite number{' (' + unit + ')' if unit else ''}, got {value!r:.60}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{label}: expected a value >= {minimum:g}{' ' + unit if unit else ''}, got {value!r:.60}")
    return float(value)


def _cfg_quantity(value, label, kind, plain_unit=None, per=None, of="", minimum=0.0):
    """A TOML value in the key's plain unit (SI, or ``plain_unit``), >= ``minimum`` (None: any sign): a plain
    number, or a string with a unit of ``kind`` converted to the plain unit (:func:`errbudget.units.to_unit`,
    rounded to 15 significant digits), so that the same figure written either way takes the same code path and
    gives the same float; with ``per``, also a list of ``per`` such values."""
    from ..units import DIMENSIONS, to_unit

    if per is not None and isinstance(value, (list, tuple)):
        if len(value) != per:
            raise ValueError(f"{label}: expected one value or {per} (one per element of {of}), got {len(value)}")
        return np.array([_cfg_quantity(v, label, kind, plain_unit, minimum=minimum) for v in value])
    if isinstance(value, str):
        try:
            return float(to_unit(value, kind, label, plain_unit or DIMENSIONS[kind].si, minimum=minimum))
        except TypeError as exc:
            raise ValueError(str(exc)) from None
    unit = plain_unit or DIMENSIONS[kind].si
    return _cfg_number(value, label, unit, minimum=minimum)


def _cfg_vector(value, label):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError(f"{label}: expected a list of 3 numbers, got {value!r}")
    return np.array([_cfg_number(v, label, minimum=None) for v in value])


def _cfg_choice(value, label, names):
    if not isinstance(value, str) or value not in names:
        raise ValueError(f"{label}: expected one of {', '.join(map(repr, names))}, got {value!r}")
    return value


class Source:
    """One error source (or reading condition): a row of :data:`SOURCES`.

    Its attributes are class attributes, set by each record.

    Attributes
    ----------
    name : str
        Key: budget rows, Jacobian blocks and random streams are named by it.
    kind : {'static', 'process', 'condition'}
        Static sources are drawn once and change the true design rows; processes add
        to the readings over time; conditions set the specific force.
    has_block : bool
        The source has symbols of its own, hence a Jacobian block.
    per : {'element', 'head', 'array'}
        What one block entry belongs to (its Jacobian block has ``dim`` entries per
        element, per head, or ``dim`` for the array).
    dim : int
        Entries of the block per element or head.
    stream : int
        Index of the source's static random stream (``SeedSequence.spawn``); fixed
        per source, so adding a source changes no other source's numbers.
    process_stream : int
        Processes: index of the run's stream their draws in time come from (the
        simulator's ``SeedSequence(seed).spawn``); fixed per source; -1 for a process
        that draws nothing in time (a constant such as the turn-on bias).
    params : tuple of Param
    config_keys : tuple of ConfigKey
    """

    name = ""
    kind = "static"
    per = "head"
    dim = 3
    has_block = True
    stream = -1
    process_stream = -1
    params = ()
    config_keys = ()

    # -- what is asked for
    def active(self, errors):
        """True if ``errors`` switch this source on.

        Parameters
        ----------
        errors : SensorErrors
        """
        raise NotImplementedError

    # -- drawing and the readings
    def realize(self, errors, array, rng, worst_axis=None, members=None):
        """Draw the source's static part for one array.

        Parameters
        ----------
        errors : SensorErrors
        array : errbudget.Array
        rng : numpy.random.Generator
            The source's own stream.
        worst_axis : ndarray, shape (3,), optional
            The axis of a 'worst' bias pattern left without one.
        members : int, optional
            Draw this many independent realisations at once (an ensemble): every
            value gets a leading axis of this length.

        Returns
        -------
        dict of ndarray
            Named values, merged into :class:`RealizedErrors`.
        """
        return {}

    def apply_design(self, values, array, positions, directions, gain):
        """Static sources: change the true positions, sensing directions and gains of the elements.

        Parameters
        ----------
        values : dict of ndarray
            The static draw (:meth:`realize`; stacked draws have a leading axis).
        array : errbudget.Array
        positions : ndarray, shape (..., E, 3)
            m.
        directions : ndarray, shape (..., E, 3)
            Unit sensing directions.
        gain : ndarray, shape (..., E)
            Gain of each element (1 without scale-factor error).

        Returns
        -------
        tuple of ndarray
            The changed ``(positions, directions, gain)``.
        """
        return positions, directions, gain

    def process(self, values, array, dt, rng):
        """Processes: the two steps of one run's additive readings, or None when they are zero.

        Parameters
        ----------
        values : dict of ndarray
            The run's static draw.
        array : errbudget.Array
        dt : float
            s.
        rng : numpy.random.Generator
            The process's own stream, drawn in time order.

        Returns
        -------
        (draw, value) or None
            ``draw(n0, m)`` draws the random numbers of samples ``n0 .. n0 + m - 1``
            (only from ``rng``: the simulator runs it in a background thread, ahead of
            the estimator); ``value(n0, m, drawn)`` turns them into the additive
            readings, ndarray (m, E), m/s^2. Both are called in time order.
        """
        return None

    def marginal(self, values, array, duration, rng):
        """Processes: additive readings at time ``duration`` for stacked draws (an ensemble).

        Parameters
        ----------
        values : dict of ndarray
            Stacked static draws (leading axis n).
        array : errbudget.Array
        duration : float
            s since the process started.
        rng : numpy.random.Generator

        Returns
        -------
        ndarray, shape (n, E), or None
            m/s^2.
        """
        return None

    # -- symbolic term
    def symbols(self):
        """The block's symbols for one element or head: a list of ``dim`` SymPy symbols."""
        import sympy as sp

        return list(sp.symbols(f"{self.name}_0:{self.dim}", real=True))

    def apply_symbolic(self, terms, sym):
        """Change the reading's terms by this source's symbols (SymPy).

        Parameters
        ----------
        terms : dict
            ``r`` (position), ``d`` (sensing direction), ``d0`` (nominal direction),
            ``s`` (specific force), ``gain``, ``add`` (additive part); changed in place.
        sym : list of sympy.Symbol
            :meth:`symbols`.
        """
        raise NotImplementedError

    def block_size(self, array):
        """Columns of the source's Jacobian block for an array.

        Parameters
        ----------
        array : errbudget.Array
        """
        n = {"element": array.n_elements, "head": array.n_sensors, "array": 1}[self.per]
        return n * self.dim

    # -- budget
    def moments(self, errors, values, J, ctx):
        """Rows of the linearised budget for n configurations.

        Parameters
        ----------
        errors : SensorErrors
        values : dict of ndarray
            One realisation (:meth:`realize`, directions given or drawn with seed 0).
        J : ndarray, shape (n, 3, block size)
            d omega_hat / d (this block) at zero error.
        ctx : dict
            ``average`` (samples of white-noise averaging), ``duration`` (s or None),
            ``worst_axes`` ((n, 3) or None), ``array``, ``s_force`` (m/s^2).

        Returns
        -------
        list of dict
            Each with ``source``, ``label``, ``size``, ``unit``, ``kind`` ('random' or
            'systematic'), ``covariance`` (n, 3, 3) and ``offset`` (n, 3).
        """
        return []

    def block_vector(self, values):
        """Static sources with a block: the block's values of one draw, shape (block size,), or None.

        ``d omega_hat = J_block @ block_vector`` to first order (the realised error of one run).

        Parameters
        ----------
        values : dict of ndarray
            One static draw (:meth:`realize`).
        """
        return None

    def allan_terms(self, errors, values, J, ctx):
        """Processes: the terms of the analytic Allan budget (:mod:`errbudget.analysis.allan_budget`).

        Parameters
        ----------
        errors : SensorErrors
        values : dict of ndarray
            One realisation (as for :meth:`moments`).
        J : ndarray, shape (n, 3, E)
            ``d omega_hat / d y`` at n configurations, rad/s per m/s^2.
        ctx : dict
            ``array``, ``dt`` (s), ``worst_axes`` ((n, 3) or None).

        Returns
        -------
        list of dict
            Each with ``source``, ``process`` (a kind of :mod:`errbudget.model.noise`),
            ``label``, ``model`` (the unit process) and ``gains`` (n, 3, 3): the Allan
            variance of component i of omega_hat is ``gains[:, i, i] * model.avar(tau)``.
            Static sources are constant offsets of omega_hat at a constant rotation (no
            Allan variance): none.
        """
        return []

    def check(self, errors):
        """Checks across the keywords of ``errors`` (ValueError naming one); the default checks nothing.

        Parameters
        ----------
        errors : SensorErrors
        """

    # -- configuration and text
    def from_config(self, table, array, where):
        """SensorErrors keywords from a ``[sensors]`` table (keys of :attr:`config_keys`).

        Parameters
        ----------
        table : dict
            The table as parsed from TOML.
        array : errbudget.Array
            The configuration's array (per-element values are checked against it).
        where : str
            Prefix of error messages, ``'config [sensors]'``.

        Returns
        -------
        dict
        """
        return {}

    def describe(self, errors):
        """A few words for a one-line description of ``errors``, or None when off.

        Parameters
        ----------
        errors : SensorErrors
        """
        return None


def _row(source, label, size, unit, kind, cov, offset):
    return {"source": source, "label": label, "size": float(size), "unit": unit, "kind": kind,
            "covariance": cov, "offset": offset}


def _gram(J, weights=None):
    """``J diag(weights) J^T`` for a stack J (n, 3, k), shape (n, 3, 3) (numpy's batched product loops
    over the n tiny matrices; this is one compiled pass)."""
    w = np.ones(J.shape[2]) if weights is None else np.ascontiguousarray(np.broadcast_to(weights, J.shape[2:]))
    if J.shape[0] <= 256:  # a few configurations: numpy (no numba start-up for a single budget)
        return (J * w) @ np.swapaxes(J, 1, 2)
    out = np.empty((J.shape[0], 3, 3))
    _gram_kernel(J, w, out)
    return out


@njit(cache=True, nogil=True)
def _gram_kernel(J, w, out):
    n, _, k = J.shape
    for c in range(n):
        for i in range(3):
            for j in range(i, 3):
                acc = 0.0
                for q in range(k):
                    acc += J[c, i, q] * w[q] * J[c, j, q]
                out[c, i, j] = acc
                out[c, j, i] = acc


def _random_cov(scale2, J):
    """``scale2 * J J^T`` for a stack J (n, 3, k)."""
    return scale2 * _gram(J)


def _systematic(J, v):
    """Offset ``J v`` (n, 3) and its outer product (n, 3, 3) for a stack J (n, 3, k), v (k,) or (n, k)."""
    m = np.einsum("nik,nk->ni", J, np.broadcast_to(v, J.shape[:1] + J.shape[2:]))
    return np.einsum("ni,nj->nij", m, m), m


def _check_noise(value):
    """One number >= 0, or one per element (shape (E,), checked against the array when drawn), m/s^2."""
    try:
        scalar = np.ndim(value) == 0 or isinstance(value, str)
    except ValueError:  # a ragged nested list: numpy cannot tell its dimensions
        raise TypeError(f"noise: expected a number or a flat list of numbers, got {value!r:.60}") from None
    if scalar:
        return _bounded(as_nonnegative(value, "noise", "m/s^2"), "noise", "m/s^2")
    a = _bounded(as_nonnegative(value, "noise", "m/s^2", scalar=False), "noise", "m/s^2")
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"noise: expected a number or one value per element (shape (E,)), got shape {a.shape}")
    return a


def white_sigma_of(values, dt):
    """White noise per sample of each element (m/s^2), shape (..., E): ``noise``, or ``N / sqrt(dt)`` of
    ``noise_density`` (:func:`errbudget.units.white_sigma`; N already IEEE 952's).

    Parameters
    ----------
    values : dict
        A static draw (``sigma`` and ``white_density``).
    dt : float or None
        Sample interval, s (needed only for a density).
    """
    dens = values["white_density"]
    if not np.any(dens > 0):
        return values["sigma"]
    return values["sigma"] + dens / np.sqrt(dt)


def white_sigma(errors, array, dt):
    """The white noise per element and sample of a design, m/s^2, shape (E,): its ``noise`` or ``noise_density`` at
    ``dt`` (what the fused filters' noise covariances are built from, :func:`white_sigma_of` of its static draw).

    Parameters
    ----------
    errors : SensorErrors
    array : errbudget.Array
    dt : float
        s.

    Returns
    -------
    ndarray, shape (E,)
    """
    return white_sigma_of(source("noise").realize(errors, array, np.random.default_rng(0)), dt)


def _check_density(value):
    """One noise density >= 0 (m/s^2/sqrt(Hz), or a string with a unit), or one per element."""
    from ..units import to_si

    if isinstance(value, bool):
        raise TypeError("noise_density: expected a number or a quantity, got a bool")
    a = _bounded(to_si(value, "noise_density", "noise_density", minimum=0.0), "noise_density", "m/s^2/sqrt(Hz)")
    if np.ndim(a) > 1 or (np.ndim(a) == 1 and np.size(a) == 0):
        raise ValueError(f"noise_density: expected a number or one value per element (shape (E,)), got shape "
                         f"{np.shape(a)}")
    return a if np.ndim(a) == 0 else np.asarray(a, float)


def _check_convention(value):
    from ..units import NOISE_CONVENTIONS

    return as_choice(value, "noise_convention", NOISE_CONVENTIONS)


class _Noise(Source):
    name, kind, per, dim, stream, process_stream = "noise", "process", "element", 1, 1, 1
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
            raise ValueError("noise_density: give either noise (m/s^2 per sample) or noise_density "
                             "(m/s^2/sqrt(Hz)), not both")

    def active(self, errors):
        return any(v is not None and bool(np.any(np.asarray(v) > 0)) for v in (errors.noise, errors.noise_density))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        from ..units import white_density, white_sigma

        E = array.n_elements
        out = {}
        for key, v in (("sigma", errors.noise), ("white_density", errors.noise_density)):
            if np.ndim(v) > 1 or (np.ndim(v) == 1 and np.shape(v) != (E,)):
                name = "noise" if key == "sigma" else "noise_density"
                raise ValueError(f"{name}: expected a float or {E} values (one per element), got shape {np.shape(v)}")
            a = np.zeros(E) if v is None else np.broadcast_to(np.asarray(v, float), (E,))
            if key == "white_density" and v is not None:  # IEEE 952's N, whatever the reading
                a = white_density(white_sigma(a, 1.0, errors.noise_convention), 1.0)
            out[key] = np.broadcast_to(a, _lead(members) + (E,)).copy()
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
            raise ValueError("noise_density: one sample of white noise given as a density needs a sample "
                             "interval; give noise (m/s^2 per sample) or use simulate()")
        sigma = values["sigma"]  # (n, E)
        return sigma * rng.standard_normal(sigma.shape)

    def apply_symbolic(self, terms, sym):
        terms["add"] = terms["add"] + sym[0]

    def density(self, values, dt):
        """IEEE 952's N of each element (m/s^2/sqrt(Hz)), shape (E,): given, or ``sigma sqrt(dt)``."""
        return np.where(values["white_density"] > 0, values["white_density"], values["sigma"] * np.sqrt(dt))

    def allan_terms(self, errors, values, J, ctx):
        from .noise import White

        N = self.density(values, ctx["dt"])
        return [{"source": "noise", "process": "white", "label": self.describe(errors), "model": White(),
                 "gains": _gram(J, N**2)}]

    def moments(self, errors, values, J, ctx):
        average = ctx["average"]
        if np.any(values["white_density"] > 0) and ctx.get("dt") is None:
            raise ValueError("dt: white noise given as a density (noise_density) needs the sample interval dt (s) "
                             "for the budget of a sample")
        sigma = white_sigma_of(values, ctx.get("dt"))
        cov = _gram(J, sigma**2 / average)
        label = "white noise" + (f" (mean of {average} samples)" if average > 1 else " (one sample)")
        return [_row("noise", label, float(np.sqrt(np.mean(sigma**2))), "m/s^2", "random", cov,
                     np.zeros(J.shape[:1] + (3,)))]

    def from_config(self, table, array, where):
        given = [k for k in ("resolution", "noise", "noise_density") if k in table]
        if len(given) > 1:
            raise ValueError(f"{where} {given[1]}: give either resolution (m/s^2, norm), noise (m/s^2 per element "
                             f"and sample) or noise_density (m/s^2/sqrt(Hz)), not {' and '.join(given)}")
        conv = {}
        if "noise_convention" in table:
            conv = {"noise_convention": _cfg_choice(table["noise_convention"], f"{where} noise_convention",
                                                    ("ieee952", "asd_one_sided"))}
        if "noise_density" in table:
            return {"noise_density": _cfg_quantity(table["noise_density"], f"{where} noise_density",
                                                   "noise_density", per=array.n_elements, of=array.name), **conv}
        if conv:
            raise ValueError(f"{where} noise_convention: applies to noise_density only")
        if "noise" in table:
            value = table["noise"]
            if isinstance(value, (list, tuple)):
                if len(value) != array.n_elements:
                    raise ValueError(f"{where} noise: expected one number or {array.n_elements} numbers "
                                     f"(one per element of {array.name}), got {len(value)}")
                return {"noise": np.array([_cfg_quantity(v, f"{where} noise", "acceleration") for v in value])}
            return {"noise": _cfg_quantity(value, f"{where} noise", "acceleration")}
        if "resolution" not in table:
            return {}  # no white noise: a [sensors] table gives its own (preset = "paper" the paper's)
        res = _cfg_quantity(table["resolution"], f"{where} resolution", "acceleration")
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


def _check_bias(value):
    if value is not None and not isinstance(value, BiasDrift):
        raise TypeError(f"bias: expected a BiasDrift, got {type(value).__name__}")
    return value


class _Bias(Source):
    name, kind, per, dim, stream, process_stream = "bias", "process", "head", 3, 2, 2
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

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S, lead = array.n_sensors, _lead(members)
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
                rows.append(_row("bias", f"bias drift, random directions, T = {T:g} s", beta, "m/s^2", "random",
                                 _random_cov(beta**2 / 3, J), zero))
            walk_cov = _random_cov(wsd**2 / 3, J)
        else:
            if b.needs_worst_axis:  # the pattern on each configuration's own worst axis
                u = b.signs(S)[None, :, None] * ctx["worst_axes"][:, None, :]  # (n, S, 3)
            else:
                u = np.broadcast_to(values["bias_directions"], (n, S, 3))
            if beta > 0:
                cov, m = _systematic(J, beta * u.reshape(n, -1))
                rows.append(_row("bias", f"bias drift ({b.direction if isinstance(b.direction, str) else 'given'}), "
                                 f"T = {T:g} s", beta, "m/s^2", "systematic", cov, m))
            cols = np.einsum("nisk,nsk->nis", J.reshape(n, 3, S, 3), u)  # one column per head
            walk_cov = wsd**2 * np.einsum("nis,njs->nij", cols, cols)
        if wsd > 0:
            rows.append(_row("bias_walk", f"bias random walk, T = {T:g} s", wsd, "m/s^2", "random", walk_cov, zero))
        ctx["assumptions"].append(f"bias: drift {b.rate * DAY:.3g} m/s^2/day over T = {T:g} s from zero, as in the "
                                  "simulator")
        return rows

    def allan_terms(self, errors, values, J, ctx):
        from .noise import Ramp, RandomWalk as _RW

        b, array = errors.bias, ctx["array"]
        S, n = array.n_sensors, J.shape[0]
        k = array.sensor
        terms = []
        for size, model, process, common in ((b.rate, Ramp(), "ramp", True), (b.walk, _RW(), "random_walk", False)):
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
        drift = _cfg_quantity(table.get("drift_per_day", 0.0), f"{where} drift_per_day", "drift_rate",
                              plain_unit="m/s^2/day")
        walk = _cfg_quantity(table.get("walk", 0.0), f"{where} walk", "accel_random_walk")
        direction = _cfg_choice(table.get("drift_direction", "worst"), f"{where} drift_direction",
                                ("worst", "random", "same"))
        axis = _cfg_vector(table["drift_axis"], f"{where} drift_axis") if "drift_axis" in table else None
        if axis is not None and np.linalg.norm(axis) == 0:
            raise ValueError(f"{where} drift_axis: expected a non-zero vector")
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


class _Position(Source):
    name, kind, per, dim, stream = "position", "static", "head", 3, 0
    params = (Param("position_error", 0.0, "float, optional",
                    "``delta_r``, m (>= 0): each head's true position is off by this distance.",
                    _nonneg("position_error", "m", "length"), PLAUSIBLE["position_error"]),
              Param("position_directions", "random", "'random' or array_like, shape (S, 3)",
                    "Directions ``u_k`` of the position errors (default random unit vectors).",
                    lambda v: _check_directions(v, "position_directions")))
    config_keys = (ConfigKey("position_error", "m", 0.0, "delta_r of every head, random directions"),)

    def active(self, errors):
        return errors.position_error > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S = array.n_sensors
        if errors.position_error == 0:
            return {"position_offsets": np.zeros(_lead(members) + (S, 3))}
        u = _directions(errors.position_directions, S, rng, "position_directions", members)
        return {"position_offsets": errors.position_error * np.broadcast_to(u, _lead(members) + (S, 3))}

    def apply_design(self, values, array, positions, directions, gain):
        return positions + values["position_offsets"][..., array.sensor, :], directions, gain

    def apply_symbolic(self, terms, sym):
        terms["r"] = terms["r"] + _col(sym)

    def block_vector(self, values):
        return values["position_offsets"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        dr = errors.position_error
        if isinstance(errors.position_directions, str):
            return [_row("position", "position error, random directions", dr, "m", "random",
                         _random_cov(dr**2 / 3, J), np.zeros(J.shape[:1] + (3,)))]
        cov, m = _systematic(J, values["position_offsets"].reshape(-1))
        return [_row("position", "position error, given directions", dr, "m", "systematic", cov, m)]

    def from_config(self, table, array, where):
        return {"position_error": _cfg_quantity(table.get("position_error", 0.0), f"{where} position_error", "length")}

    def describe(self, errors):
        return f"position error {errors.position_error:.4g} m" if self.active(errors) else None


class _Misalignment(Source):
    name, kind, per, dim, stream = "misalignment", "static", "head", 3, 1
    params = (Param("misalignment", 0.0, "float, optional",
                    "``theta``, rad (>= 0): each head is rotated by this angle.", _nonneg("misalignment", "rad", "angle"),
                    PLAUSIBLE["misalignment"]),
              Param("misalignment_axes", "random", "'random' or array_like, shape (S, 3)",
                    "Rotation axes (default random unit vectors).",
                    lambda v: _check_directions(v, "misalignment_axes")))
    config_keys = (ConfigKey("misalignment", "rad", 0.0, "theta of every head, random axes"),)

    def active(self, errors):
        return errors.misalignment > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        S, lead = array.n_sensors, _lead(members)
        if errors.misalignment == 0:
            return {"rotations": np.broadcast_to(np.eye(3), lead + (S, 3, 3)).copy(),
                    "misalignment_vectors": np.zeros(lead + (S, 3))}
        axes = np.broadcast_to(_directions(errors.misalignment_axes, S, rng, "misalignment_axes", members),
                               lead + (S, 3))
        return {"rotations": rotation_about(axes, errors.misalignment),
                "misalignment_vectors": errors.misalignment * axes}

    def apply_design(self, values, array, positions, directions, gain):
        rot = values["rotations"][..., array.sensor, :, :]
        return positions, np.einsum("...eji,...ej->...ei", rot, directions), gain  # M_k^T d_e

    def apply_symbolic(self, terms, sym):
        terms["d"] = terms["d"] - _col(sym).cross(terms["d"])

    def block_vector(self, values):
        return values["misalignment_vectors"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        th = errors.misalignment
        s = ctx["s_force"]
        extra = f", with |s| = {np.linalg.norm(s):.3g} m/s^2" if np.any(s != 0) else ""
        if isinstance(errors.misalignment_axes, str):
            return [_row("misalignment", "misalignment, random axes" + extra, th, "rad", "random",
                         _random_cov(th**2 / 3, J), np.zeros(J.shape[:1] + (3,)))]
        cov, m = _systematic(J, values["misalignment_vectors"].reshape(-1))
        return [_row("misalignment", "misalignment, given axes" + extra, th, "rad", "systematic", cov, m)]

    def from_config(self, table, array, where):
        return {"misalignment": _cfg_quantity(table.get("misalignment", 0.0), f"{where} misalignment", "angle")}

    def describe(self, errors):
        return f"misalignment {errors.misalignment:.4g} rad" if self.active(errors) else None


class _ScaleFactor(Source):
    name, kind, per, dim, stream = "scale_factor", "static", "element", 1, 3
    params = (Param("scale_factor", 0.0, "float, optional",
                    "rms scale-factor error of each element, dimensionless (>= 0; 1e-4 = 100 ppm): element e "
                    "reads ``(1 + kappa_e)`` times its input, ``kappa_e ~ N(0, scale_factor^2)`` drawn once.",
                    _nonneg("scale_factor", "", "dimensionless"), PLAUSIBLE["scale_factor"]),)
    config_keys = (ConfigKey("scale_factor", "1", 0.0, "rms scale-factor error per element (1e-4 = 100 ppm)"),)

    def active(self, errors):
        return errors.scale_factor > 0

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"scale_factors": errors.scale_factor * rng.standard_normal(_lead(members) + (array.n_elements,))}

    def apply_design(self, values, array, positions, directions, gain):
        return positions, directions, gain * (1.0 + values["scale_factors"])

    def apply_symbolic(self, terms, sym):
        terms["gain"] = terms["gain"] * (1 + sym[0])

    def block_vector(self, values):
        return values["scale_factors"].reshape(-1)

    def moments(self, errors, values, J, ctx):
        k = errors.scale_factor
        return [_row("scale_factor", "scale-factor error, random", k, "", "random", _random_cov(k**2, J),
                     np.zeros(J.shape[:1] + (3,)))]

    def from_config(self, table, array, where):
        return {"scale_factor": _cfg_quantity(table.get("scale_factor", 0.0), f"{where} scale_factor", "dimensionless")}

    def describe(self, errors):
        return f"scale factor {errors.scale_factor:.4g} rms" if self.active(errors) else None


class _SpecificForce(Source):
    name, kind, per, dim, stream = "specific_force", "condition", "array", 3, 4
    params = (Param("specific_force", None, "array_like, shape (3,), optional",
                    "Common specific force at the body origin, constant in the body frame, m/s^2 (a linear "
                    "acceleration; gravity on a body that does not turn); default zero as in the paper.",
                    _optional_vector("specific_force")),)
    config_keys = (ConfigKey("specific_force", "m/s^2", None, "constant in the body frame", "[0, 0, 0]"),)

    def active(self, errors):
        return errors.specific_force is not None and bool(np.any(errors.specific_force != 0))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"specific_force": np.zeros(3) if errors.specific_force is None else errors.specific_force.copy()}

    def apply_symbolic(self, terms, sym):
        terms["s"] = terms["s"] + _col(sym)

    def from_config(self, table, array, where):
        if "specific_force" not in table:
            return {}
        return {"specific_force": _cfg_vector(table["specific_force"], f"{where} specific_force")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        return f"specific force {np.array2string(errors.specific_force, precision=4)} m/s^2"


class _Gravity(Source):
    name, kind, per, dim, stream = "gravity", "condition", "array", 3, 5
    has_block = False
    params = (Param("gravity", None, "array_like, shape (3,), optional",
                    "Gravitational acceleration in the world frame, m/s^2, e.g. ``(0, 0, -9.81)``. The sensors "
                    "feel ``-R(t)^T g``, with the attitude ``R(0) = I`` following the motion (exact for a constant "
                    "rotation, second order in dt otherwise).", _optional_vector("gravity")),)
    config_keys = (ConfigKey("gravity", "m/s^2", None, "world frame (turns with the body); default none",
                             "[0, 0, -9.81]"),)

    def active(self, errors):
        return errors.gravity is not None and bool(np.any(errors.gravity != 0))

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        return {"gravity": np.zeros(3) if errors.gravity is None else errors.gravity.copy()}

    def symbols(self):
        return []  # enters through the specific force (its block), not a block of its own

    def block_size(self, array):
        return 0

    def apply_symbolic(self, terms, sym):
        pass

    def from_config(self, table, array, where):
        if "gravity" not in table:
            return {}
        return {"gravity": _cfg_vector(table["gravity"], f"{where} gravity")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        return f"gravity {np.array2string(errors.gravity, precision=4)} m/s^2 (world frame)"


def _check_range(value):
    """The accelerometers' range: None (unlimited) or a float > 0 (m/s^2; a quantity string allowed)."""
    if value is None:
        return None
    if isinstance(value, str):
        from ..units import to_si

        value = to_si(value, "acceleration", "full_scale", strictly_positive=True)
    x = as_nonnegative(value, "full_scale", "m/s^2")
    if not x > 0:
        raise ValueError(f"full_scale: expected a range > 0 m/s^2 (None: unlimited), got {value!r}")
    return _bounded(x, "full_scale", "m/s^2")


class _Range(Source):
    """The accelerometers' measurement range: a property of the sensors, not an error.

    Each element reads within ``+-full_scale``. The simulator does not clip (a reading
    beyond the range is not modelled); the error-budget report finds the rate above
    which the ideal readings leave it (:func:`errbudget.experiments.assessment.range_limit`).
    """

    name, kind, per, dim = "range", "condition", "array", 0
    has_block = False
    params = (Param("full_scale", None, "float or str, optional",
                    "Measurement range of every element, m/s^2 (or a quantity, ``'10 g'``): it reads within "
                    "``+-full_scale``; None (default) is unlimited. Not an error: the simulator does not clip; the "
                    "report finds the rate above which the readings leave it.", _check_range),)
    config_keys = (ConfigKey("range", "m/s^2", None, "measurement range of each element, +-range (not simulated: "
                             "the report's upper rate limit)", '"10 g"'),)

    def active(self, errors):
        return False  # changes no reading

    def symbols(self):
        return []

    def block_size(self, array):
        return 0

    def apply_symbolic(self, terms, sym):
        pass

    def from_config(self, table, array, where):
        if "range" not in table:
            return {}
        return {"full_scale": _cfg_quantity(table["range"], f"{where} range", "acceleration")}

    def describe(self, errors):
        return None if errors.full_scale is None else f"range +-{errors.full_scale:.4g} m/s^2"


# ---------------------------------------------------------------------------- noise processes of the elements
#: the patterns of a bias-like process: independent per element, or the paper's per-head patterns
PATTERNS = ("independent", "worst", "random", "same")


def _check_pattern(pattern, name):
    if isinstance(pattern, str):
        if pattern not in PATTERNS:
            raise ValueError(f"{name}: expected one of {', '.join(map(repr, PATTERNS))} or an (S, 3) array of "
                             f"directions, got {pattern!r:.60}")
        return pattern
    return _check_directions(pattern, name)


def _check_axis(axis, name):
    if axis is None:
        return None
    ax = as_vector(axis, name)
    big = np.max(np.abs(ax))
    if big == 0:
        raise ValueError(f"{name}: expected a non-zero vector")
    ax = ax / big
    return ax / np.linalg.norm(ax)


def _check_size(value, name, kind):
    """A size of a process: one number >= 0 (SI, or a string with a unit of ``kind``), or one per element/head."""
    from ..units import to_si

    if isinstance(value, bool):
        raise TypeError(f"{name}: expected a number or a quantity, got a bool")
    a = to_si(value, kind, name, minimum=0.0)
    a = _bounded(a, name, "SI")
    if np.ndim(a) > 1 or (np.ndim(a) == 1 and np.size(a) == 0):
        raise ValueError(f"{name}: expected one value, or one per element or head (shape (E,) or (S,)), got shape "
                         f"{np.shape(a)}")
    return a if np.ndim(a) == 0 else np.asarray(a, float)


@dataclass(frozen=True, eq=False, repr=False)
class _ProcessSpec:
    """The size and pattern of a process (the fields every process specification shares).

    ``pattern='independent'``: every element has its own, independent process of the
    given size (one number, or one per element). A head pattern (``'worst'``,
    ``'random'``, ``'same'`` or an (S, 3) array of unit directions, as for
    :class:`BiasDrift`) gives each head k one scalar process ``beta_k(t)`` along a unit
    vector ``b_k``, read by its element e as ``(d_e . b_k) beta_k(t)``: independent
    between heads, or one process shared by every head (``common=True``, where the
    pattern's signs matter: ``'worst'`` is the paper's +b on head 0, -b on the others).
    """

    size: object
    pattern: object = dataclasses.field(default="independent", kw_only=True)
    axis: object = dataclasses.field(default=None, kw_only=True)
    common: bool = dataclasses.field(default=False, kw_only=True)
    kind = ""  # the process of errbudget.model.noise
    size_kind = ""  # the units kind of size
    size_unit = ""

    def _init_pattern(self):
        object.__setattr__(self, "size", _check_size(self.size, "size", self.size_kind))
        object.__setattr__(self, "pattern", _check_pattern(self.pattern, "pattern"))
        object.__setattr__(self, "axis", _check_axis(self.axis, "axis"))
        object.__setattr__(self, "common", as_bool(self.common, "common"))
        if not self.per_head and self.common:
            raise ValueError("common: a process shared by every head needs a head pattern ('worst', 'random', "
                             "'same' or directions), not 'independent'")

    @property
    def per_head(self):
        """True for a head pattern (one process per head, or one for all)."""
        return not (isinstance(self.pattern, str) and self.pattern == "independent")

    @property
    def needs_worst_axis(self):
        """True if the 'worst' axis must be found for the run (``axis`` left None)."""
        return isinstance(self.pattern, str) and self.pattern == "worst" and self.axis is None

    def head_directions(self, n_sensors, rng, worst_axis=None, members=None):
        """Unit vector ``b_k`` of each head, shape (S, 3) (or (members, S, 3)); see :meth:`BiasDrift.directions`."""
        return BiasDrift(0.0, direction=self.pattern, axis=self.axis).directions(n_sensors, rng, worst_axis, members)

    def model(self):
        """The unit-amplitude process of :mod:`errbudget.model.noise` (made once, by the specification's checks)."""
        return self._model

    def _extra(self):
        """The specification's own parameters, as text (``''`` when none)."""
        return ""

    def __repr__(self):
        extra = f", {self._extra()}" if self._extra() else ""
        pattern = f", {self._pattern_repr()}" if self.per_head else ""  # independent per element: the default
        return f"{type(self).__name__}({self._size_repr()} {self.size_unit}{extra}{pattern})"

    def _pattern_repr(self):
        p = self.pattern if isinstance(self.pattern, str) else "given"
        ax = "" if self.axis is None else f", axis={np.array2string(self.axis, precision=4)}"
        return f"{p}{', common' if self.common else ''}{ax}"

    def _size_repr(self):
        s = self.size
        return f"{float(s):.4g}" if np.ndim(s) == 0 else f"{np.min(s):.4g}..{np.max(s):.4g}"


def _time(value, name, default):
    from ..units import to_si

    if value is None:
        return default
    if isinstance(value, bool):
        raise TypeError(f"{name}: expected a time (s or a quantity such as '100 s'), got a bool")
    t = to_si(value, "time", name, strictly_positive=True)
    if np.ndim(t) != 0:
        raise ValueError(f"{name}: expected one time, got shape {np.shape(t)}")
    return _bounded(float(t), name, "s")


@dataclass(frozen=True, eq=False, repr=False)
class BiasInstability(_ProcessSpec):
    """Bias instability (flicker noise) of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``B``, m/s^2 (or a quantity, ``'15 ug'``): the Allan deviation's flicker plateau is
        ``sqrt(2 ln 2 / pi) B = 0.664 B`` (IEEE Std 952). One value, or one per element
        (per head for a head pattern).
    tau_min, tau_max : float or str, optional
        The averaging times (s) between which the streamed approximation (a sum of
        Gauss-Markov processes, :class:`errbudget.model.noise.Flicker`) keeps the
        plateau within 5 %; defaults as there.
    pattern, axis, common
        See :class:`_ProcessSpec` (default: independent per element).
    """

    tau_min: object = None
    tau_max: object = None
    kind, size_kind, size_unit = "flicker", "acceleration", "m/s^2"

    def __post_init__(self):
        from .noise import Flicker

        self._init_pattern()
        d = Flicker()
        lo = _time(self.tau_min, "tau_min", d.tau_min)
        hi = _time(self.tau_max, "tau_max", d.tau_max)
        object.__setattr__(self, "tau_min", lo)
        object.__setattr__(self, "tau_max", hi)
        object.__setattr__(self, "_model", Flicker(lo, hi))  # checks tau_min < tau_max

    def _extra(self):
        return f"flicker flat {self.tau_min:g}..{self.tau_max:g} s"


@dataclass(frozen=True, eq=False, repr=False)
class RandomWalk(_ProcessSpec):
    """Acceleration random walk of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``K``, m/s^2/sqrt(s) = m/s^3/sqrt(Hz) (or a quantity): the bias is ``K W(t)``
        for a Wiener process W from 0 at t = 0; Allan variance ``K^2 tau / 3``.
    pattern, axis, common
        See :class:`_ProcessSpec`. :class:`BiasDrift`'s ``walk`` is the same process on
        its head pattern.
    """

    kind, size_kind, size_unit = "random_walk", "accel_random_walk", "m/s^2/sqrt(s)"

    def __post_init__(self):
        from .noise import RandomWalk as _RW

        self._init_pattern()
        object.__setattr__(self, "_model", _RW())



@dataclass(frozen=True, eq=False, repr=False)
class GaussMarkov(_ProcessSpec):
    """First-order Gauss-Markov bias of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``sigma``, m/s^2 (or a quantity): the stationary standard deviation.
    tc : float or str
        Correlation time, s (> 0, or a quantity such as ``'100 s'``).
    pattern, axis, common
        See :class:`_ProcessSpec`.
    """

    tc: object = None
    kind, size_kind, size_unit = "gauss_markov", "acceleration", "m/s^2"

    def __post_init__(self):
        from .noise import GaussMarkov as _GM

        self._init_pattern()
        if self.tc is None:
            raise TypeError("tc: GaussMarkov needs a correlation time tc (s), e.g. GaussMarkov('0.1 mg', tc='100 s')")
        tc = _time(self.tc, "tc", None)
        object.__setattr__(self, "tc", tc)
        object.__setattr__(self, "_model", _GM(tc))

    def _extra(self):
        return f"tc {self.tc:g} s"


@dataclass(frozen=True, eq=False, repr=False)
class Quantisation(_ProcessSpec):
    """Quantisation of every element's velocity increment.

    Parameters
    ----------
    size : float or str or array_like
        ``q``, m/s (or a quantity, ``'1 mm/s'``): the step of the velocity increment the
        element outputs each sample. The reading's error is ``(e_n - e_{n-1}) / dt`` with
        ``e_n`` independent and uniform in ``(-q/2, q/2)``; Allan variance
        ``3 Q^2 / tau^2`` with IEEE Std 952's ``Q = q / sqrt(12)``.
    pattern : {'independent'}
        Quantisation belongs to each element's output: independent only.
    axis : None
        Unused (the head patterns do not apply).
    common : bool
        False (the head patterns do not apply).
    """

    kind, size_kind, size_unit = "quantisation", "velocity", "m/s"

    def __post_init__(self):
        from .noise import Quantisation as _Q

        self._init_pattern()
        if self.per_head:
            raise ValueError("pattern: quantisation is a property of each element's output: 'independent' only")
        object.__setattr__(self, "_model", _Q())



def channel_columns(J, coef, channel, n_channels):
    """The column of each channel of a process: ``col[:, :, c] = sum_{e: channel[e] = c} J[:, :, e] coef[:, e]``.

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
        ``d omega_hat / d y``, rad/s per m/s^2.
    coef : ndarray, shape (E,) or (n, E)
        What element e reads of its channel's unit process (m/s^2 per unit).
    channel : ndarray of int, shape (E,)
        The channel of each element.
    n_channels : int

    Returns
    -------
    ndarray, shape (n, 3, C)
    """
    n, _, E = J.shape
    Jc = J * np.broadcast_to(coef, (n, E))[:, None, :]
    if n_channels == E and np.array_equal(channel, np.arange(E)):
        return Jc
    cols = np.zeros((n, 3, n_channels))
    for e in range(E):  # E is small: a plain loop, a fixed order of summation
        cols[:, :, channel[e]] += Jc[:, :, e]
    return cols


def random_head_gains(J, array, size_heads):
    """``E[sum_k size_k^2 (V_k b_k)(V_k b_k)^T]`` over independent random unit ``b_k``: shape (n, 3, 3).

    ``V_k = sum_{e in head k} J_e d_e^T`` (3 x 3) and ``E[b b^T] = I/3``; the same whether
    the heads' processes are independent or one shared process (the directions are
    independent of each other).

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
    array : errbudget.Array
    size_heads : float or ndarray, shape (S,)
    """
    n, S = J.shape[0], array.n_sensors
    V = np.zeros((n, S, 3, 3))
    JD = np.einsum("nie,ej->neij", J, array.directions)
    for e in range(array.n_elements):
        V[:, array.sensor[e]] += JD[:, e]
    s2 = np.broadcast_to(np.asarray(size_heads, float) ** 2, (S,))
    return np.einsum("k,nkij,nklj->nil", s2 / 3.0, V, V)


def process_gains(J, values, name, array, random_sizes=None, head_axes=None, signs=None):
    """Second-moment gains ``G = sum_c col_c col_c^T`` (n, 3, 3) of a process's channels.

    The Allan variance of component i of omega_hat is ``G_ii avar(tau)`` and its
    covariance ``G var`` for a unit process with Allan variance ``avar`` and variance
    ``var`` (first order, independent channels).

    Parameters
    ----------
    J : ndarray, shape (n, 3, E)
    values : dict
        The static draw (``<name>_coef``, ``<name>_channel``, ``<name>_channels``).
    name : str
    array : errbudget.Array
    random_sizes : float or ndarray, shape (S,), optional
        Random head directions: the expectation over them, with these sizes.
    head_axes : ndarray, shape (n, 3), optional
        A 'worst' pattern on each configuration's own axis (with ``signs`` (S,) and the
        sizes in ``random_sizes``' place: ``coef_e = size_k sign_k (d_e . axis)``).
    signs : ndarray, shape (S,), optional
    """
    if random_sizes is not None and head_axes is None:
        return random_head_gains(J, array, random_sizes)
    coef, channel, C = values[f"{name}_coef"], values[f"{name}_channel"], values[f"{name}_channels"]
    if head_axes is not None:
        k = array.sensor
        size = np.broadcast_to(np.asarray(random_sizes, float), (array.n_sensors,))
        coef = (size * signs)[k] * (head_axes @ array.directions.T)  # (n, E)
    cols = channel_columns(J, coef, channel, C)
    return np.einsum("nic,njc->nij", cols, cols)


def _worst_signs(n_sensors):
    s = np.ones(n_sensors)
    s[1:] = -1.0
    return s


class _ProcessRecord(Source):
    """A noise process of the elements: one row of :data:`SOURCES` per process (see :class:`_ProcessSpec`).

    It has no Jacobian block of its own: it adds to the readings, so it enters omega_hat
    through ``d omega_hat / d y`` (the white-noise block). Each element reads one channel
    (its own, its head's, or the one shared channel) of a unit process of
    :mod:`errbudget.model.noise`, times a coefficient.
    """

    kind, per, dim, has_block = "process", "element", 1, False

    def __init__(self, name, spec, stream, process_stream, doc, config_keys=()):
        self.name, self.spec, self.stream, self.process_stream = name, spec, stream, process_stream
        self.config_keys = config_keys
        plain = spec is not GaussMarkov  # a plain size needs no other parameter

        def check(v):
            if v is None or isinstance(v, spec):
                return v
            if isinstance(v, (_ProcessSpec, BiasDrift)):
                raise TypeError(f"{name}: expected a {spec.__name__} or a size, got a {type(v).__name__}")
            if not plain:
                raise TypeError(f"{name}: expected a {spec.__name__}(size, tc=...), got {type(v).__name__} "
                                f"{v!r:.60}")
            try:
                return spec(v)
            except (TypeError, ValueError) as exc:  # the spec names 'size': name the keyword
                raise type(exc)(f"{name}: {str(exc).removeprefix('size: ')}") from None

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

    def realize(self, errors, array, rng, worst_axis=None, members=None):
        E, S, lead = array.n_elements, array.n_sensors, _lead(members)
        kc, kch, kn, km = self._keys()
        p = getattr(errors, self.name)
        if p is None:
            return {kc: np.zeros(lead + (E,)), kch: np.arange(E), kn: E, km: None}
        size = np.asarray(p.size, float)
        if not p.per_head:
            if size.ndim == 1 and size.shape != (E,):
                raise ValueError(f"{self.name}: expected one size or {E} (one per element), got shape {size.shape}")
            return {kc: np.broadcast_to(size, lead + (E,)).copy(), kch: np.arange(E), kn: E, km: p.model()}
        if size.ndim == 1 and size.shape != (S,):
            raise ValueError(f"{self.name}: expected one size or {S} (one per head, pattern {p._pattern_repr()}), "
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
        return [_row(self.name, self.describe(errors), float(np.sqrt(np.mean(np.asarray(p.size) ** 2))),
                     p.size_unit, "random", var * G, np.zeros(G.shape[:1] + (3,)))]

    def marginal(self, values, array, duration, rng):
        kc, kch, kn, km = self._keys()
        var = values[km].second_moment(duration, None)
        if var is None:
            raise ValueError(f"{self.name}: one sample of it needs a sample interval; use simulate()")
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
            raise ValueError(f"{label}: unknown key {unknown[0]!r}; expected {', '.join(fields)}")
        kw = dict(v)
        if "axis" in kw:
            kw["axis"] = _cfg_vector(kw["axis"], f"{label}.axis")
        if isinstance(kw.get("pattern"), list):
            kw["pattern"] = np.array([_cfg_vector(d, f"{label}.pattern") for d in kw["pattern"]])
        try:
            return {self.name: self.spec(**kw)}
        except (TypeError, ValueError) as exc:  # the spec names its field
            raise ValueError(f"{label}.{exc}") from None

    def describe(self, errors):
        if not self.active(errors):
            return None
        p = getattr(errors, self.name)
        extra = f", {p._extra()}" if p._extra() else ""
        pattern = "" if not p.per_head else f", heads: {p._pattern_repr()}"
        return f"{self.name.replace('_', ' ')} {p._size_repr()} {p.size_unit}{extra}{pattern}"


def _check_turn_on(value):
    """A turn-on bias: one rms (m/s^2 or a quantity, >= 0) or the offsets of the elements (shape (E,), any sign)."""
    from ..units import to_si

    if isinstance(value, bool):
        raise TypeError("turn_on_bias: expected a number, a quantity or one offset per element, got a bool")
    try:
        scalar = np.ndim(value) == 0 or isinstance(value, str)
    except ValueError:  # a ragged nested list
        raise TypeError(f"turn_on_bias: expected a number or a flat list of numbers, got {value!r:.60}") from None
    if scalar:
        return float(_bounded(to_si(value, "acceleration", "turn_on_bias", minimum=0.0), "turn_on_bias", "m/s^2"))
    a = np.asarray(to_si(list(value) if not isinstance(value, np.ndarray) else value, "acceleration",
                         "turn_on_bias"), float)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"turn_on_bias: expected one rms or one offset per element (shape (E,)), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("turn_on_bias: expected finite offsets (m/s^2)")
    _bounded(np.abs(a), "turn_on_bias", "m/s^2")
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
        E, lead = array.n_elements, _lead(members)
        v = errors.turn_on_bias
        if v is None:
            return {"turn_on_offsets": np.zeros(lead + (E,))}
        if self.fixed(errors):
            if v.shape != (E,):
                raise ValueError(f"turn_on_bias: expected one rms or {E} offsets (one per element), got shape "
                                 f"{v.shape}")
            return {"turn_on_offsets": np.broadcast_to(v, lead + (E,)).copy()}
        return {"turn_on_offsets": v * rng.standard_normal(lead + (E,))}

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
            cov, m = _systematic(Jn, values["turn_on_offsets"])
            size = float(np.sqrt(np.mean(errors.turn_on_bias ** 2)))
            return [_row(self.name, "turn-on bias, given offsets", size, "m/s^2", "systematic", cov, m)]
        rms = float(errors.turn_on_bias)
        return [_row(self.name, "turn-on bias (bias repeatability), random per element", rms, "m/s^2", "random",
                     _random_cov(rms**2, Jn), zero)]

    def from_config(self, table, array, where):
        given = [k for k in ("turn_on_bias", "bias_repeatability") if k in table]
        if not given:
            return {}
        if len(given) > 1:
            raise ValueError(f"{where} bias_repeatability: give either turn_on_bias or bias_repeatability (the "
                             "datasheet's name of the same rms), not both")
        key = given[0]
        value = table[key]
        if isinstance(value, (list, tuple)):
            if key == "bias_repeatability":
                raise ValueError(f"{where} bias_repeatability: expected one rms (a datasheet figure); give the "
                                 "offsets of the elements as turn_on_bias")
            if len(value) != array.n_elements:
                raise ValueError(f"{where} turn_on_bias: expected one rms or {array.n_elements} offsets (one per "
                                 f"element of {array.name}), got {len(value)}")
            return {"turn_on_bias": _cfg_quantity(value, f"{where} turn_on_bias", "acceleration",
                                                  per=array.n_elements, of=array.name, minimum=None)}
        return {"turn_on_bias": _cfg_quantity(value, f"{where} {key}", "acceleration")}

    def describe(self, errors):
        if not self.active(errors):
            return None
        if self.fixed(errors):
            return f"turn-on bias given per element (rms {np.sqrt(np.mean(errors.turn_on_bias**2)):.4g} m/s^2)"
        return f"turn-on bias {float(errors.turn_on_bias):.4g} m/s^2 rms (bias repeatability)"


def _col(sym):
    import sympy as sp

    return sp.Matrix(sym)


#: every error source and reading condition, in block order
SOURCES = (_Noise(), _Bias(), _Position(), _Misalignment(), _ScaleFactor(), _SpecificForce(), _Gravity(), _Range(),
           _ProcessRecord("bias_instability", BiasInstability, 8, 4,
                          "Bias instability (flicker) of the elements: a :class:`BiasInstability`, or its size B "
                          "(m/s^2 or a quantity; Allan plateau 0.664 B), independent per element.",
                          (ConfigKey("bias_instability", "m/s^2", None, "B (flicker; Allan plateau 0.664 B), or a "
                                     "table {size, tau_min, tau_max, pattern, axis, common}", '"15 ug"'),)),
           _ProcessRecord("random_walk", RandomWalk, 9, 5,
                          "Acceleration random walk of the elements: a :class:`RandomWalk`, or its size K "
                          "(m/s^2/sqrt(s) or a quantity), independent per element.",
                          (ConfigKey("random_walk", "m/s^2/sqrt(s)", None, "K of every element, or a table {size, "
                                     "pattern, axis, common}", '"0.03 ug/sqrt(s)"'),)),
           _ProcessRecord("gauss_markov", GaussMarkov, 10, 6,
                          "First-order Gauss-Markov bias of the elements: a :class:`GaussMarkov` (sigma, tc).",
                          (ConfigKey("gauss_markov", "", None, "a table {size (m/s^2), tc (s), pattern, axis, "
                                     "common}", '{ size = "10 ug", tc = "300 s" }'),)),
           _ProcessRecord("quantisation", Quantisation, 11, 7,
                          "Velocity-increment quantisation of the elements: a :class:`Quantisation`, or its step q "
                          "(m/s or a quantity).",
                          (ConfigKey("quantisation", "m/s", None, "velocity-increment step q of every element",
                                     '"1 um/s"'),)), _TurnOnBias())
_BY_NAME = {s.name: s for s in SOURCES}
_PARAMS = {p.name: p for s in SOURCES for p in s.params}
N_STATIC_STREAMS = 16  # static streams reserved (a source's stream index is fixed; spawn's first children do
# not depend on how many are spawned, so raising it changes no source's numbers)


def source(name):
    """The record of a source by name (ValueError naming ``name`` otherwise).

    Parameters
    ----------
    name : str
        One of the names of :data:`SOURCES`.

    Returns
    -------
    Source
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a string, one of {sorted(_BY_NAME)}, got {type(name).__name__}")
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"name: expected one of {sorted(_BY_NAME)}, got {name!r:.60}") from None


#: other names of keywords of :class:`SensorErrors`: a datasheet's name -> the keyword (the value is the same)
ALIASES = {"bias_repeatability": "turn_on_bias"}


def _resolve_aliases(kw):
    """``kw`` with each alias (:data:`ALIASES`) renamed to its keyword (ValueError if both are given)."""
    out = dict(kw)
    for alias, key in ALIASES.items():
        if alias in out:
            if key in out:
                raise ValueError(f"{alias}: give either {key} or {alias} (the datasheet's name of the same figure), "
                                 "not both")
            value = out.pop(alias)
            if value is not None and not (np.ndim(value) == 0 or isinstance(value, str)):
                raise ValueError(f"{alias}: expected one rms (a datasheet figure), got shape {np.shape(value)}; give "
                                 f"the offsets of the elements as {key}")
            out[key] = value
    return out


def _params_doc():
    lines = []
    for p in _PARAMS.values():
        lines.append(f"{p.name} : {p.type}")
        lines.append(f"    {p.doc}")
    for alias, key in ALIASES.items():
        lines.append(f"{alias} : float or str, optional")
        lines.append(f"    The datasheet's name of ``{key}`` (one rms); give one of the two.")
    return "\n    ".join(lines)


class SensorErrors:
    """The error sources of an array's sensors; every one is off unless given.

    The keywords are the parameters of the records of :data:`SOURCES` (one record per
    source), all keyword-only.

    Parameters
    ----------
    {params}

    Raises
    ------
    TypeError
        For an unknown keyword or a value of the wrong type (named).
    ValueError
        For a bad value (named).

    Warns
    -----
    ImplausibleInputWarning
        For a value beyond the plausible range of its kind (:data:`PLAUSIBLE`, e.g.
        white noise above 1 g per sample): kept as given, most likely a unit slip;
        :meth:`implausible` gives the same lines. :meth:`replace` warns about the
        changed keywords only.

    Examples
    --------
    The paper's sensors (Sec. "Long-term stability"):

    >>> e = SensorErrors.paper()
    >>> round(float(e.noise), 10), round(e.bias.rate * DAY, 10)
    (4.38786e-05, 5.9e-07)
    """

    def __init__(self, **kw):
        self._build(kw, None)

    def _build(self, kw, changed):
        """Check and set the keywords ``kw``; warn about implausible values of the keys ``changed`` (None: all)."""
        kw = _resolve_aliases(kw)
        if changed is not None:
            changed = {ALIASES.get(k, k) for k in changed}
        for key in kw:
            if key not in _PARAMS:
                raise TypeError(f"{key}: unknown error parameter; expected one of {', '.join(_PARAMS)}")
        for name, p in _PARAMS.items():
            value = kw.get(name, p.default)
            object.__setattr__(self, name, p.check(value) if value is not None or p.default is not None
                               else None)
        for s in SOURCES:
            s.check(self)
        for text in self.implausible(changed):
            warn_validity(text, ImplausibleInputWarning)

    def implausible(self, keys=None):
        """The lines of the values beyond their plausible range (:data:`PLAUSIBLE`), one per figure.

        :class:`SensorErrors` warns with each of them
        (:class:`errbudget.ImplausibleInputWarning`) when it is built; this gives them
        as data (for a report).

        Parameters
        ----------
        keys : iterable of str, optional
            Only these keywords (default: every one).

        Returns
        -------
        list of str
            Empty when every value is plausible.
        """
        out = []
        for name, p in _PARAMS.items():
            value = getattr(self, name)
            if value is None or (keys is not None and name not in keys):
                continue
            out += [m for m in (b.message(value) for b in p.plausible) if m]
        return out

    def __setattr__(self, name, value):
        raise AttributeError("SensorErrors is immutable; use replace(**changes)")

    def replace(self, **changes):
        """A copy with some parameters changed.

        Parameters
        ----------
        **changes
            Keywords of :class:`SensorErrors`.

        Returns
        -------
        SensorErrors
        """
        new = object.__new__(SensorErrors)
        new._build({**self.as_dict(), **changes}, set(changes))  # the values kept are not warned about again
        return new

    def as_dict(self):
        """The parameters as given (after their checks), as a dict of keyword -> value."""
        return {name: getattr(self, name) for name in _PARAMS}

    def __repr__(self):
        parts = []
        for name, p in _PARAMS.items():
            v = getattr(self, name)
            if v is None or (isinstance(v, (str, float)) and v == p.default):
                continue
            text = ("[" + ", ".join(f"{x:.6g}" for x in np.ravel(v)) + "]" if isinstance(v, np.ndarray) and v.ndim == 1
                    else np.array2string(v, precision=4, separator=", ", max_line_width=10**6)
                    if isinstance(v, np.ndarray) else repr(v))
            parts.append(f"{name}={text}")
        return f"SensorErrors({', '.join(parts)})"

    @classmethod
    def paper(cls, noise=True, bias=True, **kw):
        """The paper's sensors: sigma = 7.6e-5/sqrt(3) m/s^2, drift 5.9e-7 m/s^2/day (worst case).

        Parameters
        ----------
        noise, bias : bool
            Include the paper's white noise, its bias drift.
        **kw
            Further keywords of :class:`SensorErrors`.
        """
        return cls(noise=noise_from_resolution(PAPER_RESOLUTION) if noise else None,
                   bias=BiasDrift.paper() if bias else None, **kw)

    def active_sources(self):
        """The records of the sources these errors switch on, in block order (list of Source)."""
        return [s for s in SOURCES if s.active(self)]

    @property
    def needs_worst_axis(self):
        """True if a 'worst' pattern without an axis (of the bias drift, or of a process on the heads) must be
        given its axis for a run (the worst axis of the paper's drift pattern,
        :func:`errbudget.analysis.sensitivity.worst_axis_for`)."""
        if self.bias is not None and self.bias.needs_worst_axis and _BY_NAME["bias"].active(self):
            return True
        return any(isinstance(s, _ProcessRecord) and s.active(self) and getattr(self, s.name).per_head
                   and getattr(self, s.name).needs_worst_axis for s in SOURCES)

    def realize(self, array, rng, worst_axis=None, members=None):
        """Draw the static random parts (directions, axes, scale factors) for one array.

        Parameters
        ----------
        array : errbudget.Array
        rng : numpy.random.Generator
            Parent of each source's own stream (``rng.spawn``; index fixed per source).
        worst_axis : array_like, shape (3,), optional
            The axis of a ``'worst'`` bias drift left without one
            (:func:`errbudget.analysis.sensitivity.worst_bias_axis`).
        members : int, optional
            Draw this many independent realisations at once (an ensemble): the values
            of the sources get a leading axis of this length (the conditions, specific
            force and gravity, stay (3,)).

        Returns
        -------
        RealizedErrors
        """
        streams = rng.spawn(N_STATIC_STREAMS)
        values = {}
        for s in SOURCES:
            values.update(s.realize(self, array, streams[s.stream], worst_axis, members))
        return RealizedErrors(values)


SensorErrors.__doc__ = SensorErrors.__doc__.replace("{params}", _params_doc())
SensorErrors.__init__.__signature__ = inspect.Signature(
    [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    + [inspect.Parameter(p.name, inspect.Parameter.KEYWORD_ONLY, default=p.default) for p in _PARAMS.values()]
    + [inspect.Parameter(a, inspect.Parameter.KEYWORD_ONLY, default=None) for a in ALIASES])


class RealizedErrors:
    """One draw of an array's static errors: every direction fixed.

    Values by name, also readable as attributes (each source's :meth:`Source.realize`):
    ``sigma`` (E,) white noise per element, m/s^2; ``bias_rate`` (S,) m/s^2/s;
    ``bias_walk`` (S,) m/s^2/sqrt(s); ``bias_directions`` (S, 3) unit drift directions;
    ``position_offsets`` (S, 3) ``delta_r u_k``, m; ``rotations`` (S, 3, 3) misalignment
    ``M_k`` and ``misalignment_vectors`` (S, 3) their rotation vectors, rad;
    ``scale_factors`` (E,); ``specific_force`` (3,) body frame, m/s^2; ``gravity`` (3,)
    world frame, m/s^2.

    Parameters
    ----------
    values : dict of ndarray
    """

    def __init__(self, values):
        self.values = dict(values)

    def __getattr__(self, name):
        try:
            return self.__dict__["values"][name]
        except KeyError:
            raise AttributeError(name) from None

    def bias_map(self, array):
        """``B[e, k] = d_e . b_k`` for the head k of element e, else 0; shape (E, S).

        Parameters
        ----------
        array : errbudget.Array
        """
        return _Bias.bias_map(self.values, array)

    @property
    def has_bias(self):
        """True if any head drifts."""
        return bool(np.any(self.bias_rate > 0) or np.any(self.bias_walk > 0))
