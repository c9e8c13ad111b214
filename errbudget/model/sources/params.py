"""The parameters of the error sources: their keywords, configuration keys, units and checks.

:class:`Param` is one keyword of :class:`~errbudget.model.sources.SensorErrors`, :class:`ConfigKey` one key of a
configuration's ``[sensors]`` table; the helpers below are the checks the records' parameters share (a size
>= 0 in SI or as a quantity, bounded by :data:`SOURCE_MAX`; directions; the numbers of a TOML table).
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_array, as_nonnegative, as_vector, finite_real

__all__ = ["DAY", "STANDARD_GRAVITY", "SOURCE_MAX", "ConfigKey", "Param",
           "bounded", "cfg_choice", "cfg_number", "cfg_quantity", "cfg_vector", "check_directions", "directions_of",
           "lead_shape", "noise_from_resolution", "nonneg", "optional_vector", "unit_rows"]

DAY = 86400.0  #: seconds per day, for drift rates given per day
STANDARD_GRAVITY = 9.80665  #: g, m/s^2 (the 'g' of accelerometer datasheets; the plausibility bounds use it)


#: the largest size of an error source (SI: m/s^2, m, rad, relative): far beyond any sensor, and small
#: enough that its square, and its product with W at |omega| <= 1e100 rad/s, stay within float range
SOURCE_MAX = 1e50


def bounded(a, name, unit):
    """``a`` (a number or an array, >= 0) refused above :data:`SOURCE_MAX`, naming ``name``.

    Parameters
    ----------
    a : float or ndarray
        SI.
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its SI unit, for the message.

    Returns
    -------
    float or ndarray
        ``a`` itself.
    """
    if np.any(np.asarray(a) > SOURCE_MAX):
        raise InputError(name, f"expected a value <= {SOURCE_MAX:g}{' ' + unit if unit else ''}, got "
                         f"{float(np.max(a)):g}")
    return a


def nonneg(name, unit, kind=None):
    """The check of a size >= 0: a number (SI) or, with ``kind``, a quantity (:func:`errbudget.units.to_si`).

    Parameters
    ----------
    name : str
        The keyword, named by the check's errors.
    unit : str
        Its SI unit.
    kind : str, optional
        A kind of :data:`errbudget.units.DIMENSIONS`: a string with a unit is read too.

    Returns
    -------
    callable
        ``value -> float`` (SI).
    """
    def check(v):
        if kind is not None and not isinstance(v, (numbers.Real, np.ndarray)):
            from ...units import to_si

            v = to_si(v, kind, name, minimum=0.0)
        return bounded(as_nonnegative(v, name, unit), name, unit)

    return check


def optional_vector(name):
    """The check of an optional 3-vector: None, or a finite vector of shape (3,).

    Parameters
    ----------
    name : str
        The keyword, named by the check's errors.

    Returns
    -------
    callable
        ``value -> None or ndarray, shape (3,)``.
    """
    return lambda v: None if v is None else as_vector(v, name)


def cfg_number(value, label, unit="", minimum=0.0):
    """A finite real number >= minimum from a TOML value (not a boolean; read by
    :func:`errbudget._validate.finite_real`).

    Parameters
    ----------
    value : object
        The TOML value.
    label : str
        Prefix of the error messages (``'config [sensors] noise'``).
    unit : str, optional
        The plain unit, for the messages.
    minimum : float or None, optional
        The smallest value taken (None: any).

    Returns
    -------
    float
    """
    if finite_real(value)[1] is not None:
        raise InputError(label, f"expected a finite number{' (' + unit + ')' if unit else ''}, got {value!r:.60}")
    if minimum is not None and value < minimum:
        raise InputError(label, f"expected a value >= {minimum:g}{' ' + unit if unit else ''}, got {value!r:.60}")
    return float(value)


def cfg_quantity(value, label, kind, plain_unit=None, per=None, of="", minimum=0.0):
    """A TOML value in the key's plain unit (SI, or ``plain_unit``), >= ``minimum`` (None: any sign).

    A plain number, or a string with a unit of ``kind`` converted to the plain unit
    (:func:`errbudget.units.to_unit`, rounded to 15 significant digits), so that the same figure written
    either way takes the same code path and gives the same float; with ``per``, also a list of ``per``
    such values.

    Parameters
    ----------
    value : object
        The TOML value.
    label : str
        Prefix of the error messages.
    kind : str
        A kind of :data:`errbudget.units.DIMENSIONS`.
    plain_unit : str, optional
        The unit of a plain number (default the kind's SI unit).
    per : int, optional
        A list of this many values is taken too (one per element).
    of : str, optional
        What the list's entries belong to, for the message (the array's name).
    minimum : float or None, optional
        The smallest value taken (None: any sign).

    Returns
    -------
    float or ndarray, shape (per,)
    """
    from ...units import DIMENSIONS, to_unit

    if per is not None and isinstance(value, (list, tuple)):
        if len(value) != per:
            raise InputError(label, f"expected one value or {per} (one per element of {of}), got {len(value)}")
        return np.array([cfg_quantity(v, label, kind, plain_unit, minimum=minimum) for v in value])
    if isinstance(value, str):
        try:
            return float(to_unit(value, kind, label, plain_unit or DIMENSIONS[kind].si, minimum=minimum))
        except InputTypeError as exc:  # a configuration's bad value is a ValueError, its parameter kept
            raise InputError(exc.parameter, exc.message, exc.unit) from None
        except TypeError as exc:
            raise ValueError(str(exc)) from None
    unit = plain_unit or DIMENSIONS[kind].si
    return cfg_number(value, label, unit, minimum=minimum)


def cfg_vector(value, label):
    """A list of 3 finite numbers from a TOML value.

    Parameters
    ----------
    value : object
        The TOML value.
    label : str
        Prefix of the error messages.

    Returns
    -------
    ndarray, shape (3,)
    """
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise InputError(label, f"expected a list of 3 numbers, got {value!r}")
    return np.array([cfg_number(v, label, minimum=None) for v in value])


def cfg_choice(value, label, names):
    """One of ``names`` from a TOML value.

    Parameters
    ----------
    value : object
        The TOML value.
    label : str
        Prefix of the error messages.
    names : tuple of str
        The choices.

    Returns
    -------
    str
    """
    if not isinstance(value, str) or value not in names:
        raise InputError(label, f"expected one of {', '.join(map(repr, names))}, got {value!r}")
    return value


def unit_rows(rng, n, members=None):
    """Random unit vectors: shape (n, 3), or (members, n, 3).

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
    members : int, optional
        Stacked draws (an ensemble).

    Returns
    -------
    ndarray
    """
    v = rng.standard_normal((n, 3) if members is None else (members, n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def lead_shape(members):
    """The leading shape of stacked draws: () for one draw, (members,) for an ensemble.

    Parameters
    ----------
    members : int or None

    Returns
    -------
    tuple
    """
    return () if members is None else (members,)


def directions_of(value, n, rng, name, members=None):
    """'random' or an (n, 3) array of directions -> unit rows (n, 3) (or (members, n, 3) drawn).

    Parameters
    ----------
    value : str or ndarray, shape (n, 3)
        ``'random'`` or the directions (checked by :func:`check_directions`).
    n : int
        Rows expected.
    rng : numpy.random.Generator
        Draws the random ones.
    name : str
        The keyword, named by the errors.
    members : int, optional
        Stacked draws (an ensemble).

    Returns
    -------
    ndarray
    """
    if isinstance(value, str):
        if value != "random":
            raise InputError(name, f"expected 'random' or an array of shape ({n}, 3), got {value!r}")
        return unit_rows(rng, n, members)
    d = as_array(value, name, shape=(n, 3))
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm < 1e-12):
        raise InputError(name, f"direction {int(np.argmin(nrm))} is zero")
    return d / nrm[:, None]


def check_directions(value, name):
    """'random' or a finite (S, 3) array with no zero row (S is checked against the array later).

    Parameters
    ----------
    value : str or array_like, shape (S, 3)
    name : str
        The keyword, named by the errors.

    Returns
    -------
    str or ndarray, shape (S, 3)
        ``'random'``, or the unit rows.
    """
    if isinstance(value, str):
        if value != "random":
            raise InputError(name, f"expected 'random' or an array of shape (S, 3), got {value!r}")
        return value
    d = as_array(value, name, ndim=2)
    if d.shape[1] != 3:
        raise InputError(name, f"expected shape (S, 3), got {d.shape}")
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm < 1e-12):
        raise InputError(name, f"direction {int(np.argmin(nrm))} is zero")
    return d / nrm[:, None]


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
    return bounded(as_nonnegative(resolution, "resolution", "m/s^2"), "resolution", "m/s^2") / np.sqrt(3.0)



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
