"""Validation at the boundary: one helper per kind of input.

Every error names the parameter, what was expected and what was found, and is a
:class:`ValueError` (or :class:`TypeError` for a wrong type), so that a user never
sees a bare traceback from inside numpy.
"""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["as_array", "as_vector", "as_vectors", "as_positive", "as_nonnegative", "as_int"]


def as_array(x, name, shape=None, ndim=None):
    """Convert ``x`` to a finite float ndarray, checking its shape.

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    shape : tuple of (int or None), optional
        Required shape; ``None`` entries match any length.
    ndim : int or tuple of int, optional
        Allowed numbers of dimensions.

    Returns
    -------
    ndarray of float64

    Raises
    ------
    TypeError
        If ``x`` cannot be read as numbers.
    ValueError
        If the shape is wrong or an entry is NaN or infinite.
    """
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected an array of numbers, got {type(x).__name__} ({exc})") from None
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if a.ndim not in allowed:
            raise ValueError(f"{name}: expected {' or '.join(map(str, allowed))} dimensions, got shape {a.shape}")
    if shape is not None:
        ok = a.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, a.shape))
        if not ok:
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: expected shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.size(a) - np.count_nonzero(np.isfinite(a)))
        raise ValueError(f"{name}: expected finite values, found {bad} NaN or infinite entr{'y' if bad == 1 else 'ies'}")
    return a


def as_vector(x, name):
    """A finite 3-vector, shape (3,).

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    """
    return as_array(x, name, shape=(3,))


def as_vectors(x, name):
    """A finite 3-vector or stack of 3-vectors, shape (3,) or (n, 3).

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    """
    a = as_array(x, name, ndim=(1, 2))
    if a.shape[-1] != 3:
        raise ValueError(f"{name}: expected shape (3,) or (n, 3), got {a.shape}")
    return a


def as_nonnegative(x, name, unit=""):
    """A finite number >= 0 (or array of them).

    Parameters
    ----------
    x : float or array_like
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its unit, for the message.
    """
    a = as_array(x, name)
    if np.any(a < 0):
        raise ValueError(f"{name}: expected a value >= 0{' ' + unit if unit else ''}, got {x!r}")
    return a if a.ndim else float(a)


def as_positive(x, name, unit=""):
    """A finite number > 0 (or array of them).

    Parameters
    ----------
    x : float or array_like
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its unit, for the message.
    """
    a = as_array(x, name)
    if np.any(a <= 0):
        raise ValueError(f"{name}: expected a value > 0{' ' + unit if unit else ''}, got {x!r}")
    return a if a.ndim else float(a)


def as_int(x, name, minimum=None):
    """An integer, optionally >= ``minimum``.

    Parameters
    ----------
    x : int
        An integer (or a float with an integer value).
    name : str
        The parameter's name, used in the error message.
    minimum : int, optional
    """
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        if isinstance(x, (float, np.floating)) and float(x).is_integer():
            x = int(x)
        else:
            raise TypeError(f"{name}: expected an integer, got {x!r}")
    x = int(x)
    if minimum is not None and x < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {x}")
    return x
