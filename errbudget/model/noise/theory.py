"""The closed forms of the noise processes' Allan variances and the checks of times and sample intervals.

The derivations are the package's docstring (:mod:`errbudget.model.noise`).
"""
from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from ..._validate import as_array, as_float, as_nonnegative, as_positive

__all__ = ["DT_RANGE", "FLICKER_FACTOR", "TAU_LIMIT", "X_TINY", "averaging_factors", "avar_from_autocovariance",
           "check_dt", "check_tau", "check_tc", "check_time", "g_over_x2", "gauss_markov_avar", "gm_discrete"]

#: the sample intervals taken, s: far beyond any accelerometer or gyroscope, and such that 1/dt^2 (white noise,
#: quantisation) and a process's value per sample stay within float range (the analytic Allan budget's too)
DT_RANGE = (1e-12, 1e12)
#: the longest averaging time taken, s (3e12 years: beyond any run, and its squares stay in float range)
TAU_LIMIT = 1e20

FLICKER_FACTOR = 2.0 * math.log(2.0) / math.pi  #: AVAR / B^2 of ideal flicker noise (ADEV 0.664 B)

# ------------------------------------------------------------------ stable special functions
# G(x) = 2x - 3 + 4 e^-x - e^-2x = sum_{k>=3} (-1)^k (4 - 2^k) x^k / k!   (the terms up to x^2 cancel)
_G_SERIES = np.array([(-1) ** k * (4.0 - 2.0**k) / math.factorial(k) for k in range(3, 31)])[::-1]
# sinh(a) - a = sum_{k odd >= 3} a^k / k!
_SINH_SERIES = np.array([1.0 / math.factorial(k) if k % 2 else 0.0 for k in range(3, 23)])[::-1]


def g_over_x2(x):
    """``G(x) / x^2`` for x >= 0 (the unit Gauss-Markov AVAR at ``x = tau / tc``), no cancellation.

    Parameters
    ----------
    x : array_like
        ``tau / tc`` (>= 0).

    Returns
    -------
    ndarray
        Of the shape of ``x``.
    """
    x = np.asarray(x, float)
    shape = x.shape
    x = x.reshape(-1)
    out = np.empty_like(x)
    small = x < 1.0
    xs = x[small]
    out[small] = xs * np.polyval(_G_SERIES, xs)  # x * (2/3 - x/2 + ...)
    xl = x[~small]
    huge = xl > 1e150  # x^2 beyond the float range (tau >> tc): G(x)/x^2 is 2/x to 1e-150 relative
    xm = xl[~huge]
    out[np.flatnonzero(~small)[~huge]] = (2.0 * xm - 3.0 + 4.0 * np.exp(-xm) - np.exp(-2.0 * xm)) / (xm * xm)
    out[np.flatnonzero(~small)[huge]] = 2.0 / xl[huge]
    return out.reshape(shape)


def _exp_sinh_minus(a):
    """``e^{-a} (sinh a - a)`` for a >= 0 (scalar, inf included), no cancellation, no overflow."""
    if a < 1.0:
        return math.exp(-a) * a**3 * float(np.polyval(_SINH_SERIES, a))
    if a > 745.0:  # e^-a is 0 in float64 (a e^-a too, but inf * 0 is NaN)
        return 0.5 * (-math.expm1(-2.0 * a))
    return 0.5 * (-math.expm1(-2.0 * a)) - a * math.exp(-a)


def gauss_markov_avar(tau, tc, dt=None):
    """Allan variance of a unit-variance first-order Gauss-Markov process, closed form.

    .. math::

        \\sigma^2(\\tau) = \\frac{G(x)}{x^2},\\ x = \\tau / T_c \\quad (dt = None);\\qquad
        \\sigma^2(m) = \\frac{2 m e^{-a}(\\sinh a - a) + e^{-a} G(m a)}{(m c)^2} \\quad (\\tau = m\\, dt),

    with ``G(x) = 2x - 3 + 4 e^{-x} - e^{-2x}``, ``a = dt / tc``, ``c = 1 - e^{-a}``
    (IEEE Std 952-1997 Annex C for the continuous form; the discrete one sums the AR(1)
    autocovariance ``phi^|k|`` in closed form). O(1) per tau, accurate to a few ulp
    over the whole range of ``tau / tc`` and ``dt / tc``.

    Parameters
    ----------
    tau : ndarray, shape (k,)
        Averaging times, s (> 0; multiples of ``dt`` when ``dt`` is given).
    tc : float
        Correlation time, s (> 0).
    dt : float, optional
        Sampling interval, s: the exact AVAR of the sampled AR(1) series.

    Returns
    -------
    ndarray, shape (k,)
        AVAR per unit variance (multiply by ``sigma^2``).
    """
    tc = check_tc(tc)
    if dt is None:
        tau = check_tau(tau)
        with np.errstate(over="ignore"):  # tau / tc beyond 1.8e308: inf, whose AVAR 2/x is 0
            return g_over_x2(tau / tc)
    dt = check_dt(dt)
    m = averaging_factors(tau, dt)
    return gm_discrete(m, dt / tc)


def gm_discrete(m, a):
    """Exact discrete AVAR of a unit AR(1) with ``phi = e^{-a}`` at averaging factors ``m`` (float array).

    Parameters
    ----------
    m : ndarray
        Averaging factors (>= 1, as floats).
    a : float
        ``dt / tc`` (> 0).

    Returns
    -------
    ndarray
        Of the shape of ``m``.
    """
    c = -math.expm1(-a)
    h = _exp_sinh_minus(a)
    ratio = a / c  # (a/c)^2 G(ma)/(ma)^2 = G(ma)/(mc)^2
    if a > 745.0:  # e^-a is 0 in float64 (and (a/c)^2 may overflow): the AR(1) is white at this dt
        return 2.0 * h / (m * c * c)
    if a < _A_TINY:  # h ~ a^3/6 and c^2 ~ a^2 underflow (tc >> dt): h / c^2 = e^-a a (a/c)^2 (sinh a - a)/a^3
        h_c2 = math.exp(-a) * a * ratio * ratio * float(np.polyval(_SINH_SERIES, a))
        return 2.0 * h_c2 / m + math.exp(-a) * ratio * ratio * g_over_x2(m * a)
    return 2.0 * h / (m * c * c) + math.exp(-a) * ratio * ratio * g_over_x2(m * a)


#: below this ``omega tau / 2`` (or ``sin(omega dt / 2)``) the periodic AVAR's denominator would underflow
X_TINY = 1e-100
#: below this dt / tc the discrete Gauss-Markov AVAR divides before it squares (e^-a (sinh a - a) ~ a^3 / 6 is
#: still a normal float above it)
_A_TINY = 1e-90


def avar_from_autocovariance(acov, m):
    """Exact overlapping Allan variance of a stationary rate series from its autocovariance.

    .. math::

        \\sigma^2(m) = \\frac{4 D(m) - D(2m)}{2 m^2},\\qquad
        D(n) = \\sum_{|k|<n} (n - |k|)\\, R(k)

    (``D(n)`` is the variance of a sum of ``n`` consecutive samples; the module
    docstring derives it). All ``m`` come from one pass of cumulative sums:
    O(L) time and memory for ``L = len(acov)``, whatever the number of factors (so
    ``m`` up to ~1e6 costs a few tens of ms). Rounding: ``D`` is accumulated by
    ``np.cumsum`` (relative error ~ ``L * eps``) and ``4 D(m) - D(2m)`` cancels when
    ``R`` is nearly constant over ``2m`` lags (a correlation time ``tc >> m dt`` loses
    about ``log10(tc / (m dt))`` digits); the closed forms of the records do not.

    Parameters
    ----------
    acov : array_like, shape (L,)
        ``R(0), R(1), ...``: the autocovariance at lags ``0 .. L-1``, unit^2;
        ``L >= 2 max(m)``.
    m : array_like of int, shape (k,)
        Averaging factors (>= 1).

    Returns
    -------
    ndarray, shape (k,)
        AVAR at ``tau = m dt``, unit^2.

    Examples
    --------
    White noise of unit variance: ``1/m``.

    >>> import numpy as np
    >>> avar_from_autocovariance(np.r_[1.0, np.zeros(15)], [1, 2, 8]).tolist()
    [1.0, 0.5, 0.125]
    """
    acov = as_array(acov, "acov", ndim=1)
    m = np.atleast_1d(np.asarray(m))
    if m.ndim != 1 or m.dtype.kind not in "iu" or m.size == 0 or np.any(m < 1):
        raise InputError("m", f"expected a non-empty 1-d array of integers >= 1, got {m!r:.80}")
    need = 2 * int(m.max())
    if len(acov) < need:
        raise InputError("acov", f"expected at least 2 max(m) = {need} lags, got {len(acov)}")
    r = acov[:need]
    # D(n) - D(n-1) = R(0) + 2 sum_{0<k<n} R(k) = 2 C(n-1) - R(0), C(j) = sum_{k<=j} R(k)
    inc = 2.0 * np.cumsum(r) - r[0]
    D = np.concatenate(([0.0], np.cumsum(inc)))  # D[n], n = 0 .. need
    mf = m.astype(float)
    return (4.0 * D[m] - D[2 * m]) / (2.0 * mf * mf)


# ------------------------------------------------------------------ validation helpers
def check_tc(tc):
    """A correlation time > 0 s (a ValueError naming ``tc``).

    Parameters
    ----------
    tc : float
        s.

    Returns
    -------
    float
    """
    tc = as_float(tc, "tc", "s")
    if not tc > 0:
        raise InputError("tc", f"expected a correlation time > 0 s, got {tc!r}")
    return tc


def check_tau(tau):
    """Averaging times in ``(0, TAU_LIMIT]`` s (a ValueError naming ``tau``).

    Parameters
    ----------
    tau : float or array_like, shape (k,)
        s.

    Returns
    -------
    ndarray
    """
    tau = as_array(tau, "tau", ndim=(0, 1))
    if np.any(tau <= 0):
        raise InputError("tau", f"expected averaging times > 0 s, got {tau.min()!r}")
    if np.any(tau > TAU_LIMIT):
        raise InputError("tau", f"expected averaging times <= {TAU_LIMIT:g} s, got {float(tau.max()):g}")
    return tau


def check_dt(dt, name="dt"):
    """A sample interval in :data:`DT_RANGE` (the one check of it: the analytic Allan budget's too).

    Parameters
    ----------
    dt : float
        s.
    name : str
        The parameter's name, used in the error message.

    Returns
    -------
    float
        s.

    Raises
    ------
    TypeError, ValueError
        Naming ``name``: not one number; NaN, infinite, or outside :data:`DT_RANGE`.
    """
    dt = as_positive(dt, name, "s")
    lo, hi = DT_RANGE
    if not lo <= dt <= hi:
        raise InputError(name, f"expected a sample interval in [{lo:g}, {hi:g}] s, got {dt:g}")
    return dt


def check_time(t, name="t"):
    """A time since the start of a run (a duration), in ``[0, TAU_LIMIT]`` (the ramp's ``t^2`` stays in range).

    Parameters
    ----------
    t : float
        s.
    name : str
        The parameter's name, used in the error message.

    Returns
    -------
    float
        s.

    Raises
    ------
    TypeError, ValueError
        Naming ``name``: not one number; NaN, infinite, negative, or above :data:`TAU_LIMIT`.
    """
    t = as_nonnegative(t, name, "s")
    if t > TAU_LIMIT:
        raise InputError(name, f"expected a time <= {TAU_LIMIT:g} s, got {t:g}")
    return t



def averaging_factors(tau, dt):
    """The averaging factors ``m = tau / dt`` (float array of integers >= 1); tau must be multiples of dt.

    Parameters
    ----------
    tau : array_like, shape (k,)
        s.
    dt : float
        s (checked).

    Returns
    -------
    ndarray, shape (k,)
    """
    tau = check_tau(tau)
    m = np.rint(tau / dt)
    bad = (m < 1) | (np.abs(tau / dt - m) > 1e-9 * np.maximum(m, 1.0))
    if np.any(bad):
        raise InputError("tau", f"expected multiples m dt (m >= 1) of dt = {dt!r} s, got "
                         f"{float(np.atleast_1d(tau)[np.atleast_1d(bad)][0])!r} s")
    return m
