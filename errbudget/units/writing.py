"""SI values written in datasheet units (:func:`from_si`, :func:`convert`, :func:`format_quantity`,
:func:`kind_of_unit`) and the white-noise conversions (:func:`white_sigma`, :func:`white_density`; the
conventions: :mod:`errbudget.units`)."""
from __future__ import annotations

from decimal import Decimal, localcontext

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_choice, finite_real, integer_digits
from .reading import (DECIMAL_CONTEXT, DIMENSIONS, NOISE_CONVENTIONS, SQRT2, describe_dimensionality, divide_by,
                      kind_dimensionalities, multiply_by, parse_unit, unit_factor)

__all__ = ["from_si", "convert", "format_quantity", "kind_of_unit", "white_sigma", "white_density"]


# ----------------------------------------------------------------------------- from_si, convert, format
def _numbers(value, name):
    if isinstance(value, (bool, np.bool_)):
        raise InputTypeError(name, f"expected a number, got bool {value!r}")
    v, why = finite_real(value)  # the one number parser
    if why == "overflow":
        raise InputError(name, f"expected a finite number, got an integer of {integer_digits(value)} digits")
    if why == "nonfinite":
        raise InputError(name, f"expected a finite number, got {v!r}")
    if why is None:
        return v
    if isinstance(value, np.ndarray) and value.dtype.kind == "b":
        raise InputTypeError(name, "expected numbers, got an array of bool")
    if isinstance(value, (list, tuple, np.ndarray)):
        return as_array(value, name)
    raise InputTypeError(name, f"expected a number or an array of numbers, got {type(value).__name__} {value!r:.60}")


def _unit_arg(unit, name):
    if not isinstance(unit, str):
        raise InputTypeError(name, f"expected a unit string, got {type(unit).__name__} {unit!r:.60}")
    return unit_factor(unit, name, unit)


def kind_of_unit(unit):
    """The kind of quantity (a key of :data:`DIMENSIONS`) whose dimension ``unit`` has, or None.

    Parameters
    ----------
    unit : str
        A unit (``'m/s^2/day'``, ``'ug/sqrt(Hz)'``, ``''`` for a plain number).

    Returns
    -------
    str or None

    Examples
    --------
    >>> kind_of_unit("m/s^2/day"), kind_of_unit("deg/h"), kind_of_unit("m*s")
    ('drift_rate', 'angular_rate', None)
    """
    if not isinstance(unit, str):
        raise InputTypeError("unit", f"expected a str, got {type(unit).__name__}")
    try:
        dims = parse_unit(unit)[1]
    except Exception:
        return None
    kind = kind_dimensionalities().get(dims)
    return None if kind is None else next(k for k, v in DIMENSIONS.items() if v is kind)


def from_si(value, unit):
    """An SI value expressed in ``unit``: the quotient by the unit's factor, or its 15-digit decimal if that reads back.

    Parameters
    ----------
    value : float or array_like
        SI (the coherent SI unit of ``unit``'s dimension).
    unit : str
        A unit string, as :func:`to_si` reads them (``'deg/sqrt(h)'``, ``'ug/rtHz'``).

    Returns
    -------
    float or ndarray of float
        The 15-digit decimal of the quotient ``x / factor`` when :func:`to_si` reads it back as ``x`` (so that
        9.80665e-6 m/s^2 is 1.0 ug, not 1.0000000000000002, and ``to_si('0.15 deg/sqrt(h)')`` is 0.15 deg/sqrt(h),
        not 0.14999999999999986), else the quotient itself, correctly rounded:
        ``to_si(f"{from_si(x, u)!r} {u}", ...)`` is ``x`` exactly when ``x`` has at most 15 significant digits.

    Raises
    ------
    ValueError
        Naming ``unit``: a unit errbudget cannot read, or of no kind of :data:`DIMENSIONS` (``'ab'``, an area
        squared); naming ``value``: a result beyond the float range (``from_si(4, '1e-400 ug')``).

    Examples
    --------
    >>> from_si(9.80665e-6, "ug")
    1.0
    """
    return _from_si(_numbers(value, "value"), unit, "value", "unit")


def _from_si(v, unit, vname, uname):
    """:func:`from_si` of checked numbers ``v``, naming ``vname`` and ``uname`` in its errors."""
    factor, dims = _unit_arg(unit, uname)
    if dims not in kind_dimensionalities():  # 'ab' (an area to pint), 'gram': no quantity errbudget has
        raise InputError(uname, f"expected a unit of a quantity errbudget reads ({', '.join(DIMENSIONS)}), got "
                         f"{unit!r} ({describe_dimensionality(dims)})")
    out = (np.array([_from_si1(x, factor) for x in v.ravel().tolist()]).reshape(v.shape) if np.ndim(v)
           else _from_si1(v, factor))
    return _finite_result(out, v, unit, vname)


def _finite_result(out, v, unit, vname):
    """``out`` (v in ``unit``), refused naming ``vname`` if a finite ``v`` became infinite (beyond 1.8e308)."""
    if not np.all(np.isfinite(out)):
        i = int(np.argmin(np.isfinite(np.ravel(out))))
        raise InputError(vname, f"{float(np.ravel(v)[i]):.6g} is beyond the float range (1.8e308) in {unit!r}")
    return out


def _from_si1(x, factor):
    q = divide_by(x, factor)
    short = float(f"{q:.15g}")  # 1 ug, 0.15 deg/sqrt(h): the short decimal when to_si reads it back to x
    return short if short != q and multiply_by(repr(short), factor) == multiply_by(x, Decimal(1)) else q


def convert(value, from_unit, to_unit):
    """A value from one unit to another of the same dimension, rounded to 15 significant digits like :func:`to_si`.

    Parameters
    ----------
    value : float or array_like
        In ``from_unit``.
    from_unit, to_unit : str
        Unit strings (``'ug/sqrt(Hz)'``, ``'m/s^2/sqrt(Hz)'``).

    Returns
    -------
    float or ndarray of float
        In ``to_unit``.

    Examples
    --------
    >>> convert(0.01, "deg/h", "urad/s")
    0.0484813681109536
    """
    v = _numbers(value, "value")
    f_from, d_from = _unit_arg(from_unit, "from_unit")
    f_to, d_to = _unit_arg(to_unit, "to_unit")
    if d_from != d_to:
        raise InputError("to_unit", f"expected a unit of the dimension of {from_unit!r} ({describe_dimensionality(d_from)}), got "
                         f"{to_unit!r} ({describe_dimensionality(d_to)})")
    with localcontext(DECIMAL_CONTEXT):
        ratio = f_from / f_to
    out = np.array([multiply_by(x, ratio) for x in v.ravel().tolist()]).reshape(v.shape) if np.ndim(v) else multiply_by(v, ratio)
    return _finite_result(out, v, to_unit, "value")


def format_quantity(value_si, unit, digits=3):
    """An SI value as a string in ``unit``: ``'0.0123 deg/sqrt(h)'``.

    Parameters
    ----------
    value_si : float
        SI.
    unit : str
        The unit to write it in (as written in the result).
    digits : int
        Significant digits (``'g'`` format; 17 round-trips every float, and a value that is a 15-digit decimal is
        written with those 15 digits at most).

    Returns
    -------
    str

    Examples
    --------
    >>> format_quantity(2.4516625e-4, "ug/sqrt(Hz)")
    '25 ug/sqrt(Hz)'
    """
    from .._validate import as_int

    digits = as_int(digits, "digits", minimum=1, maximum=17)
    v = _from_si(_numbers(value_si, "value_si"), unit, "value_si", "unit")
    if np.ndim(v):
        raise InputTypeError("value_si", f"expected a single number, got an array of shape {np.shape(v)}")
    if digits > 15 and float(f"{v:.15g}") == v:  # a 15-digit decimal: its digits, not the binary's noise after them
        digits = 15
    return f"{v:.{digits}g} {unit}" if unit else f"{v:.{digits}g}"


# ----------------------------------------------------------------------------- white noise
def _noise_args(x, dt, convention, xname):
    convention = as_choice(convention, "convention", NOISE_CONVENTIONS)
    x = _numbers(x, xname)
    dt = _numbers(dt, "dt")
    try:
        np.broadcast_shapes(np.shape(x), np.shape(dt))
    except ValueError:
        raise InputError("dt", f"expected a shape that broadcasts with {xname}'s {np.shape(x)}, got {np.shape(dt)}") \
            from None
    if np.any(x < 0):
        raise InputError(xname, f"expected a value >= 0, got {x!r:.60}")
    if np.any(dt <= 0):
        raise InputError("dt", f"expected a sample interval > 0 s, got {dt!r:.60}")
    return x, dt, convention


def white_sigma(density, dt, convention="ieee952"):
    """The per-sample standard deviation of white noise of a given density, sampled at interval ``dt``.

    Parameters
    ----------
    density : float or array_like
        The density, SI (m/s^2/sqrt(Hz), rad/s/sqrt(Hz), ...), >= 0.
    dt : float or array_like
        Sample interval, s, > 0 (broadcast with ``density``).
    convention : {'ieee952', 'asd_one_sided'}
        How to read ``density`` (module docstring): the IEEE 952 coefficient N (``sigma = N / sqrt(dt)``, the
        Allan deviation at tau is ``N / sqrt(tau)``) or the one-sided amplitude spectral density
        (``sigma = ASD / sqrt(2 dt)``, i.e. ``N = ASD / sqrt(2)``).

    Returns
    -------
    float or ndarray of float
        sigma, the unit of ``density`` times sqrt(Hz).

    Examples
    --------
    >>> white_sigma(1e-3, 0.01), white_sigma(1e-3, 0.01, "asd_one_sided")
    (0.01, 0.0070710678118654745)
    """
    density, dt, convention = _noise_args(density, dt, convention, "density")
    with np.errstate(over="ignore"):
        sigma = density / np.sqrt(dt)
    if convention == "asd_one_sided":
        sigma = sigma / SQRT2
    _finite_noise(sigma, "density", "density / sqrt(dt)")
    return sigma if np.ndim(sigma) else float(sigma)


def _finite_noise(out, xname, what):
    if not np.all(np.isfinite(out)):
        raise InputError(xname, f"{what} is beyond the float range (1.8e308)")


def white_density(sigma, dt, convention="ieee952"):
    """The density of white noise whose samples at interval ``dt`` have standard deviation ``sigma``.

    The inverse of :func:`white_sigma`.

    Parameters
    ----------
    sigma : float or array_like
        Per-sample standard deviation, >= 0.
    dt : float or array_like
        Sample interval, s, > 0.
    convention : {'ieee952', 'asd_one_sided'}
        The reading of the density returned: ``N = sigma sqrt(dt)`` or ``ASD = sigma sqrt(2 dt)``.

    Returns
    -------
    float or ndarray of float
        The density, the unit of ``sigma`` per sqrt(Hz).
    """
    sigma, dt, convention = _noise_args(sigma, dt, convention, "sigma")
    with np.errstate(over="ignore"):
        density = sigma * np.sqrt(dt)
        if convention == "asd_one_sided":
            density = density * SQRT2
    _finite_noise(density, "sigma", "sigma sqrt(dt)")
    return density if np.ndim(density) else float(density)
