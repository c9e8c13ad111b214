"""What the deviations, their confidence intervals and the streamed form share.

The power-of-two scaling that keeps a series near the float range from overflowing
(the Allan deviation is linear in the series, so the sums are taken on ``y 2^-e`` and
scaled back: exact for normal numbers), the compiled sum of squared second
differences, and the checks of the arguments the three modules take alike. Helpers
for :mod:`errbudget.analysis.allan`'s modules: their arguments are checked by the
public function that calls them, unless the helper is itself a check.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from ...errors import InputError, InputTypeError
from ..._validate import as_array, as_int

__all__ = ["MAX_PHASE", "MIN_SAMPLES", "REF_SAMPLES", "as_series", "check_alpha", "check_component", "check_factors",
           "check_flag", "column_scale", "d2_sums", "pow2_exponent", "scaled_deviations", "sq2"]

#: samples whose mean is removed before the phase sum (rounding only)
REF_SAMPLES = 4096
#: N + 1 - 2 m > 1 at m = 1: at least 2 second differences
MIN_SAMPLES = 3
#: phase points: a count beyond exact float integers is no run
MAX_PHASE = 1 << 53


def pow2_exponent(mx):
    """Per entry of ``mx`` (>= 0), the e with ``mx 2^-e`` in [0.5, 1) (0 where mx = 0).

    Clamped to [-1021, 1021], so that ``2^-e`` is a normal number and multiplying by
    it is exact.

    Parameters
    ----------
    mx : float or array_like
        Magnitudes, >= 0.

    Returns
    -------
    int64 or ndarray of int64
        Same shape as ``mx``.
    """
    e = np.frexp(np.asarray(mx, dtype=float))[1]
    return np.clip(np.where(np.asarray(mx) > 0, e, 0), -1021, 1021).astype(np.int64)


def column_scale(y):
    """The power of two per column of a finite series that brings its largest magnitude to [0.5, 1).

    Parameters
    ----------
    y : ndarray, shape (N, C)
        A finite series (checked by the caller).

    Returns
    -------
    s : ndarray, shape (C,)
        ``2^-e``.
    e : ndarray of int64, shape (C,)
        The exponents (:func:`pow2_exponent`).
    """
    mx = np.zeros(y.shape[1])
    if y.flags.c_contiguous:  # one compiled pass, in lanes (numpy's max along axis 0 of an (N, 3) array is slow)
        _absmax_rows(y.reshape(-1), y.shape[1], mx)
    else:
        _absmax_columns(y, mx)
    e = pow2_exponent(mx)
    return np.ldexp(1.0, -e), e


@njit(cache=True, nogil=True, fastmath={"nnan", "ninf", "nsz"})  # finite input (checked): max is exact
def _absmax_rows(flat, C, out):
    """out[c] = max |y[i, c]| for a C-ordered (N, C) series given flat: 8 rows at a time in 8 C lanes."""
    n = flat.shape[0] // C
    lanes = 8 * C
    acc = np.zeros(lanes)
    full = (n // 8) * lanes
    for i0 in range(0, full, lanes):
        for q in range(lanes):
            v = abs(flat[i0 + q])
            if v > acc[q]:
                acc[q] = v
    for q in range(lanes):
        out[q % C] = max(out[q % C], acc[q])
    for k in range(full, flat.shape[0]):
        out[k % C] = max(out[k % C], abs(flat[k]))


@njit(cache=True, nogil=True)
def _absmax_columns(y, out):
    """out[c] = max_i |y[i, c]| of any strided (N, C) series, column by column."""
    for c in range(y.shape[1]):
        col = y[:, c]
        m = 0.0
        for i in range(col.shape[0]):
            v = abs(col[i])
            m = v if v > m else m
        out[c] = m


def check_component(which, n_components):
    """``which``, checked: the total deviation or one component.

    Parameters
    ----------
    which : 'total' or int
        ``'total'`` or a column index 0 .. ``n_components - 1``.
    n_components : int
        Columns of the curve.

    Returns
    -------
    'total' or int

    Raises
    ------
    TypeError, ValueError
        Naming ``which``.
    """
    want = f"'total' or a component index 0 .. {n_components - 1}"
    if isinstance(which, str):
        if which != "total":
            raise InputError("which", f"expected {want}, got {which!r:.60}")
        return which
    try:
        return as_int(which, "which", minimum=0, maximum=n_components - 1)
    except TypeError:
        raise InputTypeError("which", f"expected {want}, got {type(which).__name__} {which!r:.60}") from None
    except ValueError:
        raise InputError("which", f"expected {want}, got {which!r}") from None


def check_alpha(alpha, choices=(2, 1, 0, -1, -2)):
    """A power-law noise exponent of the rate PSD, checked.

    Parameters
    ----------
    alpha : int
        The exponent.
    choices : tuple of int
        The exponents allowed.

    Returns
    -------
    int

    Raises
    ------
    TypeError, ValueError
        Naming ``alpha``.
    """
    want = f"one of {', '.join(map(str, choices))} (power-law noise exponent of the rate PSD)"
    try:
        alpha = as_int(alpha, "alpha")
    except TypeError:
        raise InputTypeError("alpha", f"expected {want}, got {type(alpha).__name__} {alpha!r:.60}") from None
    if alpha not in choices:
        raise InputError("alpha", f"expected {want}, got {alpha!r:.60}")
    return alpha


def check_flag(x, name):
    """A flag that must be a bool (numpy's too), checked.

    Parameters
    ----------
    x : bool
        The flag.
    name : str
        The parameter's name, for the TypeError.

    Returns
    -------
    bool
    """
    if not isinstance(x, (bool, np.bool_)):
        raise InputTypeError(name, f"expected True or False, got {type(x).__name__} {x!r:.60}")
    return bool(x)


def check_factors(m):
    """Averaging factor(s), checked: integers in 1 .. 2^53, shape () or (k,) (no bools, no empty array).

    Parameters
    ----------
    m : int or array_like of int
        The factors.

    Returns
    -------
    ndarray of int64, shape () or (k,)

    Raises
    ------
    TypeError, ValueError
        Naming ``m``.
    """
    if isinstance(m, (bool, np.bool_)) or (isinstance(m, np.ndarray) and m.dtype == bool):
        raise InputTypeError("m", f"expected integer averaging factors, got {m!r:.60}")
    m = as_array(m, "m", ndim=(0, 1))
    if m.size == 0:
        raise InputError("m", "expected at least one averaging factor, got an empty array")
    if np.any(m != np.round(m)) or np.any(m < 1) or np.any(m > MAX_PHASE):
        raise InputError("m", f"expected integers in 1 .. 2^53, got {m!r:.60}")
    return m.astype(np.int64)


def as_series(y, name="y"):
    """A rate series as a 2-D array, one column per component (a 1-D series is one column).

    Parameters
    ----------
    y : array_like, shape (N,) or (N, C)
        Finite samples.
    name : str
        The parameter's name, for the errors.

    Returns
    -------
    ndarray, shape (N, C)
        C >= 1.
    """
    y = as_array(y, name, ndim=(1, 2))
    y = y[:, None] if y.ndim == 1 else y
    if y.shape[1] == 0:
        raise InputError(name, f"expected at least one column (component), got shape {y.shape}")
    return y


def scaled_deviations(dev):
    """``|dev|`` per point divided by a power of two per row (exact; its squares neither over- nor underflow).

    Parameters
    ----------
    dev : array_like, shape (k, C)
        Deviations per point and component.

    Returns
    -------
    ndarray, shape (k, C)
    """
    dev = np.abs(np.asarray(dev, dtype=float))
    e = pow2_exponent(np.max(dev, axis=1)) if dev.size else np.zeros(len(dev), np.int64)
    return np.ldexp(dev, -e[:, None])


_FM = {"reassoc", "contract"}  # lets LLVM vectorise the sums (their order changes at rounding level)


@njit(cache=True, nogil=True, fastmath=_FM)
def sq2(a, b, c):
    """sum_q (c[q] - 2 b[q] + a[q])^2 over equal-length 1-D arrays (x_{j-2m}, x_{j-m}, x_j)."""
    acc = 0.0
    for q in range(a.shape[0]):
        d = c[q] - 2.0 * b[q] + a[q]
        acc += d * d
    return acc


@njit(cache=True, parallel=True)
def d2_sums(xT, ms, out):
    """out[k, c] = sum_{j >= 2 m_k} (x_j - 2 x_{j - m_k} + x_{j - 2 m_k})^2 for phase xT (C, n)."""
    n = xT.shape[1]
    for k in prange(ms.shape[0]):
        m = ms[k]
        for c in range(xT.shape[0]):
            r = xT[c]
            out[k, c] = sq2(r[: n - 2 * m], r[m: n - m], r[2 * m:])

