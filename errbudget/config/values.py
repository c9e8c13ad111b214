"""The checks of a configuration's values: numbers (with units), integers, names, rows, tables, keys.

Each raises a ValueError whose message starts with the label it is given
(``config [run] dt: ...``).
"""
from __future__ import annotations

import numbers

import numpy as np
from .._validate import finite_real, integer_digits
from ..errors import InputError

__all__ = ["UNIT_KINDS", "check_keys", "check_used", "choices", "integer", "matrix", "number", "string", "table",
           "vector"]


def choices(names):
    """The names as text for a message: ``'a', 'b'``.

    Parameters
    ----------
    names : iterable of str

    Returns
    -------
    str
    """
    return ", ".join(repr(n) for n in names)


def check_keys(table, allowed, where):
    """Refuse keys of ``table`` that are not in ``allowed``.

    Parameters
    ----------
    table : dict
    allowed : sequence of str
    where : str
        Names the table in the message (``config [run]``).

    Raises
    ------
    ValueError
        Naming the first unknown key.
    """
    for key in table:
        if key not in allowed:
            raise InputError(f"{where} {key}", f"unknown key; expected one of {choices(allowed)}")


def check_used(table, used, where, what):
    """Refuse keys of ``table`` that the chosen layout/kind does not use.

    Parameters
    ----------
    table : dict
    used : sequence of str
        The keys the layout or kind uses.
    where : str
        Names the table in the message.
    what : str
        Names the layout or kind (``layout 'paper'``).

    Raises
    ------
    ValueError
        Naming the first key not used.
    """
    for key in table:
        if key not in used:
            hint = f"keys for {what}: {choices(used)}" if used else f"{what} takes no other keys"
            raise InputError(f"{where} {key}", f"not used by {what} ({hint})")


#: the plain unit of a key -> the kind of quantity a string with a unit may give for it (errbudget.units)
UNIT_KINDS = {"s": "time", "m": "length", "rad/s": "angular_rate"}


def number(value, label, *, minimum=None, strict=False, unit=""):
    """A finite real number (TOML integer or float, not a boolean; read by :func:`errbudget._validate.finite_real`),
    optionally bounded; for a key with a unit,
    also a string with a unit (``"2000 s"``, ``"5 cm"``, ``"0.01 deg/h"``), converted to the key's unit
    (:func:`errbudget.units.to_unit`: rounded to 15 significant digits, so that the same figure written
    either way gives the same float).

    Parameters
    ----------
    value : int, float or str
    label : str
        Names the key in messages.
    minimum : float, optional
        The lower bound (inclusive; exclusive with ``strict``).
    strict : bool
    unit : str
        The key's plain unit (``'s'``, ``'m'``, ``'rad/s'`` take strings with units).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming ``label``: not a finite number, or below the bound.
    """
    if isinstance(value, str) and unit in UNIT_KINDS:
        from ..units import to_unit

        value = to_unit(value, UNIT_KINDS[unit], label, unit)
    x, why = finite_real(value)
    if why == "type":
        raise InputError(label, f"expected a number{' (' + unit + ')' if unit else ''}, got {value!r}")
    if why == "overflow":
        raise InputError(label, f"expected a finite number, got an integer of {integer_digits(value)} digits")
    if why == "nonfinite":
        raise InputError(label, f"expected a finite number, got {value!r}")
    if minimum is not None and (x <= minimum if strict else x < minimum):
        op = ">" if strict else ">="
        raise InputError(label, f"expected a value {op} {minimum:g}{' ' + unit if unit else ''}, got {value!r}")
    return x


def integer(value, label, *, minimum=None):
    """An integer (not a boolean), optionally bounded.

    Parameters
    ----------
    value : int
    label : str
        Names the key in messages.
    minimum : int, optional
        The lower bound (inclusive).

    Returns
    -------
    int
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(label, f"expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise InputError(label, f"expected an integer >= {minimum}, got {value!r}")
    return int(value)


def string(value, label, names):
    """A string, one of ``names``.

    Parameters
    ----------
    value : str
    label : str
        Names the key in messages.
    names : sequence of str

    Returns
    -------
    str
    """
    if not isinstance(value, str):
        raise InputError(label, f"expected a string, one of {choices(names)}, got {value!r}")
    if value not in names:
        raise InputError(label, f"expected one of {choices(names)}, got {value!r}")
    return value


def matrix(value, label, cols=3, unit=""):
    """A list of rows of ``cols`` finite numbers (or, with a ``unit``, quantities) -> ndarray (n, cols).

    Parameters
    ----------
    value : list of list
    label : str
        Names the key in messages.
    cols : int
    unit : str
        As for :func:`number`.

    Returns
    -------
    numpy.ndarray
    """
    if not isinstance(value, (list, tuple)) or not value:
        raise InputError(label, f"expected a non-empty list of [{', '.join(['x'] * cols)}] rows, got {value!r}")
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != cols:
            raise InputError(label, f"row {i}: expected a list of {cols} numbers, got {row!r}")
    return np.array([[number(v, f"{label}: row {i}", unit=unit) for v in row] for i, row in enumerate(value)],
                    dtype=float)


def vector(value, label, unit=""):
    """A list of three finite numbers (or, with a ``unit``, quantities) -> ndarray (3,).

    Parameters
    ----------
    value : list
    label : str
        Names the key in messages.
    unit : str
        As for :func:`number`.

    Returns
    -------
    numpy.ndarray
    """
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise InputError(label, f"expected a list of 3 numbers, got {value!r}")
    return np.array([number(v, label, unit=unit) for v in value])


def table(value, label):
    """A TOML table (a dict).

    Parameters
    ----------
    value : dict
    label : str
        Names the table in messages.

    Returns
    -------
    dict
    """
    if not isinstance(value, dict):
        raise InputError(label, f"expected a table, got {type(value).__name__} {value!r}")
    return value
