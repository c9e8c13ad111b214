"""Noise processes of one accelerometer element: closed-form Allan variances and streaming generators.

Each record models one scalar channel with *unit amplitude*: the process a channel
reads is ``scale * unit process`` (``scale >= 0``, one per channel, in the unit of
the record's coefficient), so its Allan variance is ``scale**2 * avar(tau)``. The
processes are rate-like series: the value ``y_n`` at ``t_n = n dt`` (``n = 0, 1, ...``)
is the additive error of the reading at ``t_n``, m/s^2.

Allan variance
--------------
The overlapping Allan variance at ``tau = m dt`` (NIST SP 1065, Eq. 11; allantools'
``oadev(y, rate=1/dt, data_type="freq")``) estimates

.. math::

    \\sigma^2(m) = \\frac{1}{2 m^2}\\,
        E\\Big[\\Big(\\sum_{i<m} (y_{i+m} - y_i)\\Big)^2\\Big] .

For a stationary series with autocovariance ``R(k)`` let ``D(n) = Var(sum_{i<n} y_i)
= sum_{|k|<n} (n - |k|) R(k)`` (``D(0) = 0``). The two adjacent sums ``U``, ``V`` of
``m`` samples have ``Var U = Var V = D(m)`` and ``Var(U + V) = D(2m)``, so
``Var(V - U) = 4 D(m) - D(2m)`` and

.. math::

    \\sigma^2(m) = \\frac{4 D(m) - D(2m)}{2 m^2}
      = \\frac{1}{2 m^2} \\sum_{|k|<m} (m - |k|)\\,\\big(2R(k) - R(k+m) - R(k-m)\\big),

which :func:`avar_from_autocovariance` evaluates for any ``R`` (both forms are the same
sum regrouped). The series' own ``avar(tau, dt)`` is this *exact discrete* value at
``tau = m dt``; ``avar(tau)`` (no ``dt``) is the continuous-time closed form of the
literature, its limit for ``m >> 1``. They are equal for white noise, the ramp and
quantisation; otherwise they differ, at a fixed tau, by ``O(1/m^2)`` relative: the random
walk's ``K^2 dt / (6 m)``; for Gauss-Markov the same at ``tau << tc`` and
``(dt/tc)^2 / 12`` at ``tau >> tc``; the flicker sum inherits these (its flat range
below says by how much).

The processes (IEEE Std 952-1997, Annex C; coefficients in its notation)
------------------------------------------------------------------------
:class:`White` -- velocity random walk, coefficient ``N`` (m/s^2/sqrt(Hz)):
    ``y_n = (N / sqrt(dt)) z_n``, ``z_n ~ N(0, 1)`` iid. ``AVAR = N^2 / tau`` (Annex C;
    NIST SP 1065: white FM, ``h_0 / (2 tau)`` with the one-sided ``h_0 = 2 N^2``), exact
    at every ``tau = m dt``.
:class:`Flicker` -- bias instability, coefficient ``B`` (m/s^2): ideal 1/f noise
    (IEEE 952's two-sided ``S(f) = B^2 / (2 pi f)``) has the flat
    ``AVAR = (2 ln 2 / pi) B^2`` (NIST SP 1065: flicker FM, ``2 ln 2 h_-1`` with the one-sided
    ``h_-1 = B^2 / pi``), ``ADEV = 0.664 B``. A 1/f process cannot be streamed exactly;
    it is approximated by a sum of ``K`` independent first-order Gauss-Markov terms
    (below) with correlation times log-spaced, ``per_decade`` a decade, from half a
    decade below ``tau_min`` to half a decade above ``tau_max``, and variances fitted
    by non-negative least squares (:func:`scipy.optimize.nnls`, relative residuals) so
    that the continuous AVAR of the sum (or, for a record given ``dt``, its exact
    discrete AVAR) is ``(2 ln 2 / pi)`` on a grid of 40 taus a decade over
    ``[tau_min, tau_max]``. (Equal variances ``ln(r) / pi`` for a ratio ``r`` between
    adjacent correlation times give exactly a 1/f spectrum in the middle of the band,
    since ``int_0^inf AVAR_GM(x) dx/x = 2 ln 2``; the fit corrects the band's ends.)
    Measured (the tests check these): with the defaults (``tau_min = 1 s``,
    ``tau_max = 1e5 s``, ``per_decade = 2``: ``K = 13`` terms) the continuous ADEV of
    the sum stays within 0.42 % of ``0.664 B`` over ``[tau_min, tau_max]``
    (``per_decade = 1``: 1.2 %, K = 7; ``per_decade = 3``: 0.28 %, K = 17). Sampled at
    ``dt`` the series has the exact discrete ADEV, which departs from the continuous one
    at short tau: within 0.7 % of the plateau when ``tau_min = 10 dt``, but 4.3 % at
    ``tau_min = 4 dt`` (the paper's ``dt = 0.25 s``). A record fitted for its sampling
    interval (``Flicker(..., dt=dt)``) fits the exact discrete AVAR instead: within
    0.15 % at ``tau_min = 4 dt``, 0.4 % at ``tau_min = 10 dt`` and more, 0.94 % even at
    ``tau_min = dt``. Outside the range the sum is no flicker noise: below ``tau_min``
    its AVAR falls like a random walk's (``~ tau``: log-log slope +0.99 at 1e-3 s with
    the defaults), above ``tau_max`` like white noise (``~ 1/tau``, slope -1.00 at 1e8 s);
    its ADEV stays within 5 % of the plateau from ``0.56 tau_min`` to ``5.8 tau_max``
    and within 2 % from ``0.75 tau_min`` to ``4 tau_max`` (defaults, continuous form).
    :attr:`Flicker.max_deviation` and :meth:`Flicker.deviation` give the figures of any
    instance. The defaults: ``tau_max = 1e5 s`` keeps the floor over the longest
    averaging times a run of the paper's length (2e6 s) resolves with confidence;
    ``tau_min = 1 s`` lies where white noise dominates a real accelerometer's Allan
    deviation (the paper's white noise, ``4.4e-5 m/s^2`` per sample at ``dt = 0.25 s``,
    has an ADEV of ``2.2e-5 m/s^2`` at 1 s).
:class:`RandomWalk` -- acceleration random walk, coefficient ``K`` (m/s^2/sqrt(s) =
    m/s^3/sqrt(Hz)): ``y_0 = 0``, ``y_n = y_{n-1} + K sqrt(dt) z_n``. Continuous
    ``AVAR = K^2 tau / 3`` (Annex C); the sum ``sum_{i<m} (y_{i+m} - y_i)`` weighs step
    ``l`` (``1 <= l < 2m``) by ``min(l, 2m - l)``, so the exact discrete AVAR is
    ``K^2 dt m (2 m^2 + 1) / 3 / (2 m^2) = K^2 tau / 3 + K^2 dt / (6 m)``.
:class:`Ramp` -- rate ramp, coefficient ``R`` (m/s^2/s): ``y_n = R t_n``, deterministic.
    ``AVAR = R^2 tau^2 / 2`` (Annex C), exact.
:class:`GaussMarkov` -- exponentially correlated noise, coefficient ``sigma`` (m/s^2),
    correlation time ``tc`` (s): the exact discretisation ``y_0 ~ N(0, sigma^2)``
    (stationary start), ``y_{n+1} = phi y_n + sigma sqrt(1 - phi^2) z_n``,
    ``phi = exp(-dt / tc)``; ``R(k) = sigma^2 phi^|k|``. Continuous (Annex C, with its
    amplitude ``q_c^2 = 2 sigma^2 / tc``), ``x = tau / tc``:

    .. math::

        \\sigma^2(\\tau) = \\frac{2 \\sigma^2 T_c}{\\tau}\\Big[1 - \\frac{T_c}{2\\tau}
            \\big(3 - 4 e^{-\\tau/T_c} + e^{-2\\tau/T_c}\\big)\\Big]
          = \\sigma^2\\,\\frac{G(x)}{x^2},\\quad
          G(x) = 2x - 3 + 4 e^{-x} - e^{-2x},

    white noise ``N^2 = 2 sigma^2 tc`` for ``tau >> tc``, random walk
    ``K^2 = 2 sigma^2 / tc`` for ``tau << tc``. The exact discrete AVAR (the geometric sums
    of ``R(k)`` in closed form, ``a = dt / tc``, ``c = 1 - e^{-a}``):

    .. math::

        \\sigma^2(m) = \\sigma^2\\,\\frac{2 m\\, e^{-a} (\\sinh a - a) + e^{-a} G(m a)}{(m c)^2},

    ``sigma^2 (1 - phi)`` at ``m = 1``; it tends to the continuous form as ``a -> 0`` at
    fixed ``tau``. Both are evaluated in O(1) per tau without cancellation (series of
    ``G`` and ``sinh a - a`` for small arguments).
:class:`Quantisation` -- the accelerometer outputs velocity increments in steps of
    ``q`` (m/s); the reading error is ``(e_n - e_{n-1}) / dt`` with ``e_n`` iid uniform in
    ``(-q/2, q/2)`` (``e_{-1}`` drawn too). The sum over ``m`` telescopes to
    ``(e_{2m-1} - 2 e_{m-1} + e_{-1}) / dt``, so ``AVAR = 6 (q^2/12) / (2 tau^2) =
    q^2 / (4 tau^2) = 3 Q^2 / tau^2`` with IEEE 952's ``Q = q / sqrt(12)`` (Annex C), exact
    at every ``tau = m dt``.

Streaming
---------
``process.stream(scale, dt, rng)`` returns ``(draw, value)``: ``draw(n0, m)`` draws from
``rng`` (and nothing else: it may run in a background thread ahead of the consumer)
the random numbers of samples ``n0 .. n0 + m - 1``; ``value(n0, m, drawn)`` turns them
into the ``(m, C)`` series, carrying the process state from chunk to chunk. Both are
called in time order from ``n0 = 0``. The series does not depend on the chunking, to
the bit: the random numbers are drawn in sample order, the Gauss-Markov recursion runs
in a compiled loop whose state is carried exactly, and the random walk is one running
sum whose carried state enters as its first term. Cost: one random number per sample,
channel and Gauss-Markov term (the flicker's default 13); measured 0.4 s for 2e5 samples
of 12 channels of the default flicker on one core (the paper's 8e6 samples: ~17 s).

>>> import numpy as np
>>> from errbudget.model.noise import Flicker, White
>>> y = White().sample([1e-4, 2e-4], dt=0.25, n=1000, rng=np.random.default_rng(1))
>>> y.shape
(1000, 2)
>>> float(White().avar(np.array([2.0]))[0])  # N^2 / tau at unit N
0.5
>>> f = Flicker()
>>> len(f.tc), bool(f.max_deviation < 0.005)
(13, True)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit
from scipy.optimize import nnls

from .._validate import as_array, as_float, as_int, as_nonnegative, as_positive, check_memory

__all__ = [
    "FLICKER_FACTOR",
    "NoiseProcess",
    "White",
    "Flicker",
    "RandomWalk",
    "Ramp",
    "GaussMarkov",
    "Quantisation",
    "Periodic",
    "PROCESSES",
    "avar_from_autocovariance",
    "gauss_markov_avar",
    "DT_RANGE",
    "TAU_LIMIT",
    "check_dt",
    "check_time",
]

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


def _g_over_x2(x):
    """``G(x) / x^2`` for x >= 0 (the unit Gauss-Markov AVAR at ``x = tau / tc``), no cancellation."""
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
    tc = _check_tc(tc)
    if dt is None:
        tau = _check_tau(tau)
        with np.errstate(over="ignore"):  # tau / tc beyond 1.8e308: inf, whose AVAR 2/x is 0
            return _g_over_x2(tau / tc)
    dt = _check_dt(dt)
    m = _factors(tau, dt)
    return _gm_discrete(m, dt / tc)


def _gm_discrete(m, a):
    """Exact discrete AVAR of a unit AR(1) with ``phi = e^{-a}`` at averaging factors ``m`` (float array)."""
    c = -math.expm1(-a)
    h = _exp_sinh_minus(a)
    ratio = a / c  # (a/c)^2 G(ma)/(ma)^2 = G(ma)/(mc)^2
    if a > 745.0:  # e^-a is 0 in float64 (and (a/c)^2 may overflow): the AR(1) is white at this dt
        return 2.0 * h / (m * c * c)
    if a < _A_TINY:  # h ~ a^3/6 and c^2 ~ a^2 underflow (tc >> dt): h / c^2 = e^-a a (a/c)^2 (sinh a - a)/a^3
        h_c2 = math.exp(-a) * a * ratio * ratio * float(np.polyval(_SINH_SERIES, a))
        return 2.0 * h_c2 / m + math.exp(-a) * ratio * ratio * _g_over_x2(m * a)
    return 2.0 * h / (m * c * c) + math.exp(-a) * ratio * ratio * _g_over_x2(m * a)


#: below this ``omega tau / 2`` (or ``sin(omega dt / 2)``) the periodic AVAR's denominator would underflow
_X_TINY = 1e-100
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
        raise ValueError(f"m: expected a non-empty 1-d array of integers >= 1, got {m!r:.80}")
    need = 2 * int(m.max())
    if len(acov) < need:
        raise ValueError(f"acov: expected at least 2 max(m) = {need} lags, got {len(acov)}")
    r = acov[:need]
    # D(n) - D(n-1) = R(0) + 2 sum_{0<k<n} R(k) = 2 C(n-1) - R(0), C(j) = sum_{k<=j} R(k)
    inc = 2.0 * np.cumsum(r) - r[0]
    D = np.concatenate(([0.0], np.cumsum(inc)))  # D[n], n = 0 .. need
    mf = m.astype(float)
    return (4.0 * D[m] - D[2 * m]) / (2.0 * mf * mf)


# ------------------------------------------------------------------ validation helpers
def _check_tc(tc):
    tc = as_float(tc, "tc", "s")
    if not tc > 0:
        raise ValueError(f"tc: expected a correlation time > 0 s, got {tc!r}")
    return tc


def _check_tau(tau):
    tau = as_array(tau, "tau", ndim=(0, 1))
    if np.any(tau <= 0):
        raise ValueError(f"tau: expected averaging times > 0 s, got {tau.min()!r}")
    if np.any(tau > TAU_LIMIT):
        raise ValueError(f"tau: expected averaging times <= {TAU_LIMIT:g} s, got {float(tau.max()):g}")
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
        raise ValueError(f"{name}: expected a sample interval in [{lo:g}, {hi:g}] s, got {dt:g}")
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
        raise ValueError(f"{name}: expected a time <= {TAU_LIMIT:g} s, got {t:g}")
    return t


_check_dt = check_dt


def _factors(tau, dt):
    """The averaging factors ``m = tau / dt`` (float array of integers >= 1); tau must be multiples of dt."""
    tau = _check_tau(tau)
    m = np.rint(tau / dt)
    bad = (m < 1) | (np.abs(tau / dt - m) > 1e-9 * np.maximum(m, 1.0))
    if np.any(bad):
        raise ValueError(f"tau: expected multiples m dt (m >= 1) of dt = {dt!r} s, got "
                         f"{float(np.atleast_1d(tau)[np.atleast_1d(bad)][0])!r} s")
    return m


def _check_scale(scale):
    s = as_array(scale, "scale", ndim=(0, 1))
    if np.any(s < 0):
        raise ValueError(f"scale: expected amplitudes >= 0 (one per channel), got {s.min()!r}")
    return np.atleast_1d(s).copy()


def _check_rng(rng):
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    return rng


class _Order:
    """Checks that ``value`` is called chunk after chunk in time order from sample 0."""

    def __init__(self):
        self.next = 0

    def __call__(self, n0, m):
        if n0 != self.next:
            raise ValueError(f"n0: expected the chunk that starts at sample {self.next} (time order), got {n0}")
        self.next = n0 + m


# ------------------------------------------------------------------ the AR(1) time loop
@njit(cache=True, nogil=True)
def _ar1_sum(z, phi, innov, amp, state, first, out):
    """Sum of K independent unit AR(1) terms per channel, in time order.

    z (m, C, K) standard normals; phi, innov = sqrt(1 - phi^2), amp = sqrt(variance) (K,);
    state (C, K) unit states of the last sample (updated); first: the chunk holds
    sample 0 (drawn from the stationary law); out (m, C).
    """
    m, C, K = z.shape
    for n in range(m):
        for c in range(C):
            acc = 0.0
            for j in range(K):
                if first and n == 0:
                    x = z[0, c, j]
                else:
                    x = phi[j] * state[c, j] + innov[j] * z[n, c, j]
                state[c, j] = x
                acc += amp[j] * x
            out[n, c] = acc


def _ar1_stream(tc, variances, scale, dt, rng):
    """``(draw, value)`` of ``scale * sum_j sqrt(variances_j) AR1(tc_j)`` for C channels."""
    with np.errstate(over="ignore"):  # dt / tc beyond the float range: inf, phi = 0, innov = 1 (white), exactly
        a = dt / np.asarray(tc, float)
    phi = np.exp(-a)
    innov = np.sqrt(-np.expm1(-2.0 * a))  # sqrt(1 - phi^2), accurate for dt << tc
    amp = np.sqrt(np.asarray(variances, float))
    C, K = len(scale), len(phi)
    state = np.zeros((C, K))
    order = _Order()

    def draw(n0, m):
        return rng.standard_normal((m, C, K))

    def value(n0, m, z):
        order(n0, m)
        out = np.empty((m, C))
        _ar1_sum(np.ascontiguousarray(z), phi, innov, amp, state, n0 == 0, out)
        out *= scale
        return out

    return draw, value


# ------------------------------------------------------------------ the records
class NoiseProcess:
    """A unit-amplitude noise process of one scalar channel (base of the records).

    Attributes
    ----------
    name : str
        Short name (``'white'``, ``'flicker'``, ...).
    coefficient : str
        The symbol of the amplitude ``scale`` (IEEE Std 952-1997 Annex C: ``N``, ``B``,
        ``K``, ``R``, ``Q``; here ``sigma`` for Gauss-Markov and ``q`` for the
        quantisation step).
    unit : str
        The unit of the coefficient.
    description : str
        What it is, in the standard's words.
    slope : float or None
        The log-log slope of AVAR(tau) (a power law), None where it varies.
    deterministic : bool
        True if the process draws no random numbers.
    draws_per_sample : int
        Random numbers drawn per sample and channel.
    """

    name = ""
    coefficient = ""
    unit = ""
    description = ""
    slope = None
    deterministic = False
    draws_per_sample = 1
    #: a bound on the arrays of n x C floats a :meth:`sample` of n samples at once holds at its peak (measured with
    #: tracemalloc: 1.4 to 3 for the processes, 5 for the quantisation, 14 for flicker noise); with a chunk of m
    #: samples, two of n x C (the chunks and the result) and the rest of m x C
    sample_arrays = 3

    def avar(self, tau, dt=None):
        """Allan variance of the unit process.

        Parameters
        ----------
        tau : array_like, shape (k,)
            Averaging times, s (> 0, <= :data:`TAU_LIMIT`).
        dt : float, optional
            Sampling interval, s, in :data:`DT_RANGE`. None: the continuous-time closed
            form; given: the exact expected overlapping AVAR of the sampled series at
            ``tau = m dt`` (``tau`` must be such multiples).

        Returns
        -------
        ndarray, shape (k,)
            AVAR per unit coefficient, (m/s^2)^2 per ``unit^2``: multiply by ``scale^2``.

        Raises
        ------
        ValueError
            Naming ``tau`` or ``dt`` outside those ranges, or ``tau`` where the variance is
            beyond the float range (white noise's ``1/tau`` at a subnormal ``tau``).
        """
        if dt is None:
            tau = _check_tau(tau)
            with np.errstate(over="ignore", divide="ignore"):
                out = self._avar(tau)
        else:
            dt = _check_dt(dt)
            out = self._avar_discrete(_factors(tau, dt), dt)
        if not np.all(np.isfinite(out)):  # 1/tau, 3/tau^2 beyond the float range at a subnormal tau
            t = np.atleast_1d(np.asarray(tau, float))  # out is (k,) or, for several frequencies, (R, k)
            bad = t[~np.all(np.isfinite(np.reshape(out, (-1, t.size))), axis=0)][0]
            raise ValueError(f"tau: the {self.name} Allan variance at {float(bad):g} s is beyond the float range")
        return out

    def adev(self, tau, dt=None):
        """Allan deviation of the unit process, ``sqrt(avar(tau, dt))``.

        Parameters
        ----------
        tau : array_like, shape (k,)
            Averaging times, s (> 0).
        dt : float, optional
            Sampling interval, s (see :meth:`avar`).

        Returns
        -------
        ndarray, shape (k,)
            m/s^2 per unit coefficient.
        """
        return np.sqrt(self.avar(tau, dt))

    def stream(self, scale, dt, rng):
        """The two steps of a streamed realisation of ``scale * unit process``.

        Parameters
        ----------
        scale : array_like, shape (C,)
            Amplitude (the coefficient) of each channel, in :attr:`unit` (>= 0); a
            float gives one channel.
        dt : float
            Sampling interval, s, in :data:`DT_RANGE`.
        rng : numpy.random.Generator
            The process's own stream, read only by ``draw``, in time order.

        Returns
        -------
        draw : callable
            ``draw(n0, m)``: the random numbers of samples ``n0 .. n0 + m - 1`` (or None),
            drawn only from ``rng`` and holding no state (it may run in a background
            thread ahead of ``value``).
        value : callable
            ``value(n0, m, drawn)``: ndarray (m, C), m/s^2, the process at
            ``t_n = n dt``; carries the state from chunk to chunk. Both are called
            chunk after chunk in time order from ``n0 = 0``; the series does not depend
            on the chunking (bitwise).
        """
        scale = _check_scale(scale)
        dt = _check_dt(dt)
        return self._stream(scale, dt, _check_rng(rng))

    def sample(self, scale, dt, n, rng, chunk=None):
        """A whole realisation, ``n`` samples, from :meth:`stream` (chunk by chunk).

        Parameters
        ----------
        scale : array_like, shape (C,)
            Amplitude of each channel, in :attr:`unit` (>= 0).
        dt : float
            Sampling interval, s (> 0).
        n : int
            Number of samples (>= 1).
        rng : numpy.random.Generator
            The random stream.
        chunk : int, optional
            Samples per chunk (default: all at once); the result does not depend on it.

        Returns
        -------
        ndarray, shape (n, C)
            m/s^2.
        """
        n = as_int(n, "n", minimum=1)
        chunk = n if chunk is None else as_int(chunk, "chunk", minimum=1)
        C = np.size(_check_scale(scale))
        m = min(chunk, n)
        check_memory(8.0 * C * (2.0 * n + max(self.sample_arrays - 2, 1) * m), "n",
                     f"a realisation of {n:.4g} samples x {C} channels (chunks of {m:.4g})",
                     hint="stream() draws it chunk by chunk")
        draw, value = self.stream(scale, dt, rng)
        parts = []
        for n0 in range(0, n, chunk):
            m = min(chunk, n - n0)
            parts.append(value(n0, m, draw(n0, m)))
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    # the records implement these
    def _avar(self, tau):  # pragma: no cover - abstract
        raise NotImplementedError

    def _avar_discrete(self, m, dt):
        return self._avar(m * dt)

    def _stream(self, scale, dt, rng):  # pragma: no cover - abstract
        raise NotImplementedError

    def second_moment(self, t=None, dt=None):
        """``E[y(t)^2]`` of one sample of the unit process, or None when it needs ``t`` or ``dt``.

        Parameters
        ----------
        t : float, optional
            Time of the sample, s, in ``[0, TAU_LIMIT]`` (the random walk and the ramp start from 0 at
            t = 0).
        dt : float, optional
            Sampling interval, s, in :data:`DT_RANGE` (white noise and the quantisation need it).

        Returns
        -------
        float or None
            (m/s^2)^2 per unit coefficient squared.

        Raises
        ------
        TypeError
            Naming ``t`` or ``dt`` that is not one number.
        ValueError
            Naming ``t`` or ``dt`` outside those ranges (NaN and inf included), whether or not the process
            reads it.
        """
        t = None if t is None else check_time(t)
        dt = None if dt is None else _check_dt(dt)
        return self._second_moment(t, dt)

    def _second_moment(self, t, dt):  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self):
        return f"{type(self).__name__}()"


@dataclass(frozen=True, repr=False)
class White(NoiseProcess):
    """White noise (velocity random walk, IEEE 952's ``N``), ``y_n = (N / sqrt(dt)) z_n``.

    ``AVAR = N^2 / tau``, exact for the sampled series at every ``tau = m dt``.
    """

    name = "white"
    coefficient = "N"
    unit = "m/s^2/sqrt(Hz)"
    description = "white noise (velocity random walk)"
    slope = -1.0

    def _avar(self, tau):
        return 1.0 / tau

    def _second_moment(self, t, dt):
        return None if dt is None else 1.0 / dt  # sigma = N / sqrt(dt)

    def _stream(self, scale, dt, rng):
        gain = scale / math.sqrt(dt)
        C = len(scale)
        order = _Order()

        def draw(n0, m):
            return rng.standard_normal((m, C))

        def value(n0, m, z):
            order(n0, m)
            return z * gain

        return draw, value


@dataclass(frozen=True, repr=False)
class RandomWalk(NoiseProcess):
    """Acceleration random walk (IEEE 952's ``K``): ``y_0 = 0``, ``y_n = y_{n-1} + K sqrt(dt) z_n``.

    Continuous ``AVAR = K^2 tau / 3``; exact discrete ``K^2 tau / 3 + K^2 dt / (6 m)``.
    """

    name = "random_walk"
    coefficient = "K"
    unit = "m/s^2/sqrt(s)"
    description = "acceleration random walk (rate random walk)"
    slope = 1.0

    def _avar(self, tau):
        return tau / 3.0

    def _avar_discrete(self, m, dt):
        return dt * (2.0 * m * m + 1.0) / (6.0 * m)

    def _second_moment(self, t, dt):
        return None if t is None else float(t)  # K^2 t from 0 at t = 0

    def _stream(self, scale, dt, rng):
        gain = scale * math.sqrt(dt)
        C = len(scale)
        state = np.zeros(C)
        order = _Order()

        def draw(n0, m):
            return rng.standard_normal((m, C))

        def value(n0, m, z):
            order(n0, m)
            steps = z * gain
            if n0 == 0:
                steps[0] = 0.0  # y_0 = 0
            # one running sum from sample 0 whatever the chunks: the carried state is its first term
            steps[0] += state
            walk = np.cumsum(steps, axis=0)
            state[:] = walk[-1]
            return walk

        return draw, value


@dataclass(frozen=True, repr=False)
class Ramp(NoiseProcess):
    """Rate ramp (IEEE 952's ``R``): ``y_n = R t_n``, deterministic; ``AVAR = R^2 tau^2 / 2`` (exact)."""

    name = "ramp"
    coefficient = "R"
    unit = "m/s^2/s"
    description = "rate ramp (drift rate)"
    slope = 2.0
    deterministic = True
    draws_per_sample = 0

    def _avar(self, tau):
        return 0.5 * tau * tau

    def _second_moment(self, t, dt):
        return None if t is None else float(t) ** 2  # (R t)^2

    def _stream(self, scale, dt, rng):
        order = _Order()

        def draw(n0, m):
            return None

        def value(n0, m, drawn):
            order(n0, m)
            return np.multiply.outer((n0 + np.arange(m)) * dt, scale)

        return draw, value


@dataclass(frozen=True, repr=False)
class Quantisation(NoiseProcess):
    """Quantisation of the velocity increments in steps of ``q`` (m/s).

    The reading error is ``(e_n - e_{n-1}) / dt``, ``e_n`` iid uniform in ``(-q/2, q/2)``;
    ``AVAR = q^2 / (4 tau^2) = 3 Q^2 / tau^2`` with IEEE 952's ``Q = q / sqrt(12)``, exact
    at every ``tau = m dt``.
    """

    name = "quantisation"
    coefficient = "q"
    unit = "m/s"
    sample_arrays = 6
    description = "velocity quantisation (step q; IEEE 952's Q = q/sqrt(12))"
    slope = -2.0

    @staticmethod
    def ieee_q(q):
        """IEEE 952's quantisation coefficient ``Q = q / sqrt(12)`` of a step ``q``.

        Parameters
        ----------
        q : float or array_like
            Step of the velocity increment, m/s (finite, >= 0).

        Returns
        -------
        float or ndarray
            ``Q``, m/s (``AVAR = 3 Q^2 / tau^2``), of the shape of ``q``.

        Raises
        ------
        TypeError
            Naming ``q`` that is not a number or an array of numbers.
        ValueError
            Naming ``q`` NaN, infinite or negative.
        """
        if np.ndim(q):
            if not isinstance(q, (list, tuple, np.ndarray)):
                raise TypeError(f"q: expected a number or an array of numbers in m/s, got {type(q).__name__}")
            try:
                a = np.asarray(q, float)
            except (TypeError, ValueError):
                raise TypeError(f"q: expected a number or an array of numbers in m/s, got {q!r:.60}") from None
            return as_nonnegative(a, "q", "m/s", scalar=False) / math.sqrt(12.0)
        return as_nonnegative(q, "q", "m/s") / math.sqrt(12.0)

    def _avar(self, tau):
        return 0.25 / (tau * tau)

    def _second_moment(self, t, dt):
        return None if dt is None else 1.0 / (6.0 * dt * dt)  # (e_n - e_{n-1}) / dt, var e = 1/12

    def _stream(self, scale, dt, rng):
        gain = scale / dt
        C = len(scale)
        prev = np.zeros(C)  # e_{n0-1}, unit step
        order = _Order()

        def draw(n0, m):
            return rng.random((m + 1 if n0 == 0 else m, C))  # at n0 = 0 also e_{-1}

        def value(n0, m, u):
            order(n0, m)
            e = u - 0.5
            if n0 == 0:
                prev[:] = e[0]
                e = e[1:]
            last = np.concatenate((prev[None, :], e[:-1]))
            prev[:] = e[-1]
            return (e - last) * gain

        return draw, value


@dataclass(frozen=True, repr=False)
class GaussMarkov(NoiseProcess):
    """First-order Gauss-Markov noise (exponentially correlated): stationary AR(1), ``sigma`` and ``tc``.

    ``y_0 ~ N(0, sigma^2)``, ``y_{n+1} = phi y_n + sigma sqrt(1 - phi^2) z_n``,
    ``phi = exp(-dt / tc)``; AVAR from :func:`gauss_markov_avar`.

    Attributes
    ----------
    tc : float
        Correlation time, s (> 0).
    """

    tc: float
    name = "gauss_markov"
    coefficient = "sigma"
    unit = "m/s^2"
    description = "first-order Gauss-Markov (exponentially correlated) noise"

    def __post_init__(self):
        object.__setattr__(self, "tc", _check_tc(self.tc))

    def _avar(self, tau):
        with np.errstate(over="ignore"):  # tau / tc beyond 1.8e308: inf, whose AVAR 2/x is 0
            return _g_over_x2(tau / self.tc)

    def _avar_discrete(self, m, dt):
        return _gm_discrete(m, dt / self.tc)

    def _second_moment(self, t, dt):
        return 1.0  # stationary

    def _stream(self, scale, dt, rng):
        return _ar1_stream([self.tc], [1.0], scale, dt, rng)

    def __repr__(self):
        return f"GaussMarkov(tc={self.tc!r})"


@dataclass(frozen=True, repr=False)
class Periodic(NoiseProcess):
    """A sinusoid of unit amplitude at the angular frequency ``omega``, ``y_n = cos(omega t_n + phi)``.

    Not a noise: a static error times a quantity that turns in the body frame (gravity under
    a rotation at ``|omega|``) reads as a sinusoid at the rotation's frequency. Its Allan
    variance, averaged over the phase ``phi`` (uniform; the overlapping estimator over many
    periods averages it), is in closed form: the mean of ``m`` samples is
    ``D cos(...)``, ``D = sin(m theta / 2) / (m sin(theta / 2))``, ``theta = omega dt``, and two
    adjacent means differ in phase by ``m theta``, so

    .. math::

        \\sigma^2(\\tau = m\\,dt) = \\frac{\\sin^4(m\\theta/2)}{m^2 \\sin^2(\\theta/2)}
        \\quad\\to\\quad \\frac{\\sin^4(\\omega\\tau/2)}{(\\omega\\tau/2)^2} \\ (dt \\to 0)

    (the continuous form is NIST SP 1065's for a sinusoid, ``A^2 sin^4(pi f tau) / (pi f tau)^2``).
    It peaks at ``tau ~ 0.37`` of the period (0.725 of ``A^2``) and falls as ``1/tau^2`` with zeros
    at whole periods. The coefficient is the amplitude ``A`` (the unit of the readings). Several
    frequencies at once (one per rate of a budget): ``omega`` of shape (R,), and :meth:`avar`
    returns (R, k).

    Attributes
    ----------
    omega : float or ndarray, shape (R,)
        Angular frequency, rad/s (> 0).
    """

    omega: object
    name = "periodic"
    coefficient = "A"
    unit = "m/s^2"
    description = "a sinusoid (a static error times a quantity turning in the body frame)"
    deterministic = True
    draws_per_sample = 0

    def __post_init__(self):
        w = np.asarray(as_array(self.omega, "omega", ndim=(0, 1)), float)
        if not np.all(w > 0):
            raise ValueError(f"omega: expected angular frequencies > 0 rad/s, got {w!r}")
        object.__setattr__(self, "omega", w)

    def _avar(self, tau):
        x = 0.5 * np.multiply.outer(self.omega, tau)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # the ends: just below
            out = np.sin(x) ** 4 / (x * x)
        tiny = x < _X_TINY  # x^2 underflows (0/0 at x = 0): sin^4(x) / x^2 is x^2 to 1e-200 relative
        if np.any(tiny) or not np.all(np.isfinite(x)):
            # omega tau beyond the float range: the curve is at most 1/x^2, 0 in float64
            out = np.where(tiny, x * x, np.where(np.isfinite(x), out, 0.0))
        return out

    def _avar_discrete(self, m, dt):
        with np.errstate(over="ignore"):  # refused just below
            th = np.multiply.outer(self.omega, np.ones_like(m)) * dt
        if not np.all(np.isfinite(th)):
            raise ValueError(f"omega: omega dt beyond the float range (omega up to {float(np.max(self.omega)):g} "
                             f"rad/s, dt = {dt:g} s)")
        half = np.sin(0.5 * th)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # a tiny theta: just below
            out = np.sin(0.5 * th * m) ** 4 / (m * m * half * half)
        tiny = np.abs(half) < _X_TINY
        if np.any(tiny):  # (m sin(theta/2))^2 underflows: D = sin(m theta/2) / (m sin(theta/2)) is bounded
            with np.errstate(invalid="ignore", divide="ignore"):
                s = np.sin(0.5 * th * m)
                d = np.where(half == 0.0, 1.0, s / (m * half))  # D -> 1 as theta -> 0
            out = np.where(tiny, d * d * s * s, out)
        return out

    def _second_moment(self, t, dt):
        return 0.5  # the mean of cos^2 over the phase

    def envelope(self, tau, dt=None):
        """The curve's upper envelope: :meth:`avar` up to its first half period, then its bound ``1/x^2``.

        The Allan variance of a sinusoid has zeros at whole periods; a datasheet figure (the
        minimum, the dominant term) read at a zero would be a notch of one frequency, not a
        floor. With ``x = omega tau / 2`` the envelope is ``sin^4(x) / x^2`` for ``x < pi/2``
        and ``1/x^2`` beyond (equal at ``pi/2``; the discrete form likewise with
        ``m sin(theta/2)`` for ``x``).

        Parameters
        ----------
        tau : array_like, shape (k,)
            s.
        dt : float, optional
            As for :meth:`avar`.

        Returns
        -------
        ndarray, shape (k,) or (R, k)
        """
        exact = self.avar(tau, dt)
        with np.errstate(divide="ignore", over="ignore"):  # the bound is read only from x >= pi/2 on, finite there
            if dt is None:
                x = 0.5 * np.multiply.outer(self.omega, _check_tau(tau))
                bound = 1.0 / (x * x)
            else:
                m = _factors(tau, _check_dt(dt))
                th = np.multiply.outer(self.omega, np.ones_like(m)) * dt
                x = 0.5 * th * m
                bound = 1.0 / (m * np.sin(0.5 * th)) ** 2
        return np.where(x < 0.5 * np.pi, exact, bound)

    def _stream(self, scale, dt, rng):
        if self.omega.ndim:
            raise ValueError("omega: a stream has one frequency")
        order = _Order()
        w = float(self.omega)

        def draw(n0, m):
            return None

        def value(n0, m, drawn):
            order(n0, m)
            return np.multiply.outer(np.cos(w * (n0 + np.arange(m)) * dt), scale)

        return draw, value

    def __repr__(self):
        return f"Periodic(omega={np.array2string(np.atleast_1d(self.omega), precision=6, separator=', ')})"


_FIT_PER_DECADE = 40  # fit points a decade
_CHECK_PER_DECADE = 200  # points a decade of the measured deviation


@lru_cache(maxsize=64)
def _flicker_fit(tau_min, tau_max, per_decade, dt):
    """Correlation times and variances (unit B) of the sum of Gauss-Markov terms; cached.

    The variances minimise the squared relative deviation of the sum's AVAR from the
    plateau at 40 taus a decade over the range: of the continuous form (dt None), or of the
    exact discrete one at the multiples of dt nearest those taus.
    """
    decades = math.log10(tau_max / tau_min)
    J = int(math.ceil((decades + 1.0) * per_decade - 1e-9))
    # from half a decade below tau_min to (at least) half a decade above tau_max
    tc = tau_min * 10.0 ** ((np.arange(J + 1) - 0.5 * per_decade) / per_decade)
    n_fit = max(int(math.ceil(_FIT_PER_DECADE * decades)), 8) + 1
    tau = np.geomspace(tau_min, tau_max, n_fit)
    if dt is None:
        rows = _g_over_x2(tau[:, None] / tc[None, :])
    else:
        m = np.unique(np.rint(tau / dt))
        rows = np.stack([_gm_discrete(m, dt / t) for t in tc], axis=1)
    w, _ = nnls(rows / FLICKER_FACTOR, np.ones(rows.shape[0]))
    keep = w > 0
    return tc[keep], w[keep]


@dataclass(frozen=True, repr=False)
class Flicker(NoiseProcess):
    """Flicker noise (bias instability, IEEE 952's ``B``), approximated by a sum of Gauss-Markov terms.

    Ideal ``AVAR = (2 ln 2 / pi) B^2`` (:meth:`ideal_avar`, ADEV ``0.664 B``) over the flat
    range ``[tau_min, tau_max]``; the module docstring gives the construction, the
    measured flatness and the fall-off outside the range. The fit's result is read from
    :attr:`tc`, :attr:`variances` and :attr:`max_deviation`.

    Attributes
    ----------
    tau_min, tau_max : float
        The flat range, s (``0 < tau_min < tau_max``). Defaults 1 s and 1e5 s.
    per_decade : int
        Gauss-Markov terms a decade (1 .. 10; default 2).
    dt : float or None
        Sampling interval, s, the weights are fitted for (``tau_min >= dt``): the exact
        discrete ADEV of the sampled series is then the flat one, and :meth:`stream`
        accepts only this ``dt``. None (default): the continuous closed form is fitted,
        and any ``dt`` streams (flat within 0.7 % from ``tau_min >= 10 dt``).
    """

    tau_min: float = 1.0
    tau_max: float = 1e5
    per_decade: int = 2
    dt: float = None
    name = "flicker"
    coefficient = "B"
    unit = "m/s^2"
    sample_arrays = 15
    description = "flicker noise (bias instability), sum of Gauss-Markov terms"
    slope = None

    def __post_init__(self):
        lo = as_positive(self.tau_min, "tau_min", "s")
        hi = as_positive(self.tau_max, "tau_max", "s")
        if not lo < hi:
            raise ValueError(f"tau_min: expected tau_min < tau_max, got tau_min = {lo!r} s, tau_max = {hi!r} s")
        if hi / lo > 1e30:
            raise ValueError(f"tau_max: expected at most 30 decades above tau_min, got {hi / lo:.3g}")
        p = as_int(self.per_decade, "per_decade", minimum=1, maximum=10)
        dt = None if self.dt is None else as_positive(self.dt, "dt", "s")
        if dt is not None and lo < dt:
            raise ValueError(f"tau_min: expected tau_min >= dt = {dt!r} s, got {lo!r} s")
        tc, w = _flicker_fit(lo, hi, p, dt)
        tc, w = tc.copy(), w.copy()
        tc.flags.writeable = False
        w.flags.writeable = False
        for k, v in (("tau_min", lo), ("tau_max", hi), ("per_decade", p), ("dt", dt), ("_tc", tc), ("_variances", w)):
            object.__setattr__(self, k, v)
        n = max(int(math.ceil(_CHECK_PER_DECADE * math.log10(hi / lo))), 8) + 1
        tau = np.geomspace(lo, hi, n)
        if dt is not None:
            tau = dt * np.unique(np.rint(tau / dt))
        dev = self.deviation(tau, dt)
        object.__setattr__(self, "_max_deviation", float(np.max(np.abs(dev))))

    @property
    def tc(self):
        """Correlation times of the Gauss-Markov terms, s: ndarray, shape (K,) (read-only)."""
        return self._tc

    @property
    def variances(self):
        """Variances of the terms per unit ``B^2``: ndarray, shape (K,) (read-only); the unit process
        is ``sum_j sqrt(variances_j) AR1_j``."""
        return self._variances

    @property
    def max_deviation(self):
        """Largest ``|ADEV / (0.664 B) - 1|`` over ``[tau_min, tau_max]`` (200 taus a decade) of the
        fitted form: the continuous one, or the discrete one at :attr:`dt`: float."""
        return self._max_deviation

    @property
    def draws_per_sample(self):
        """Random numbers per sample and channel: one per Gauss-Markov term."""
        return len(self.tc)

    def ideal_avar(self, tau):
        """The ideal flicker AVAR per unit ``B^2``: ``2 ln 2 / pi`` at every tau.

        Parameters
        ----------
        tau : array_like, shape (k,)
            Averaging times, s (> 0).

        Returns
        -------
        ndarray, shape (k,)
            ``FLICKER_FACTOR`` (0.4413), (m/s^2)^2 per (m/s^2)^2.
        """
        return np.full(np.shape(_check_tau(tau)), FLICKER_FACTOR)

    def deviation(self, tau, dt=None):
        """Relative deviation of the approximation's ADEV from the ideal ``0.664 B``.

        Parameters
        ----------
        tau : array_like, shape (k,)
            Averaging times, s (> 0; multiples of ``dt`` when it is given).
        dt : float, optional
            Sampling interval, s: the exact discrete AVAR (see :meth:`avar`).

        Returns
        -------
        ndarray, shape (k,)
            ``sqrt(avar / ideal_avar) - 1``.
        """
        return np.sqrt(self.avar(tau, dt) / FLICKER_FACTOR) - 1.0

    def _avar(self, tau):
        t = np.atleast_1d(tau)
        out = _g_over_x2(t[:, None] / self.tc[None, :]) @ self.variances
        return out.reshape(np.shape(tau))

    def _avar_discrete(self, m, dt):
        mm = np.atleast_1d(m)
        out = np.zeros(mm.shape)
        for tc, w in zip(self.tc, self.variances):
            out += w * _gm_discrete(mm, dt / tc)
        return out.reshape(np.shape(m))

    def _second_moment(self, t, dt):
        return float(np.sum(self.variances))  # stationary: the sum of its terms

    def _stream(self, scale, dt, rng):
        if self.dt is not None and not math.isclose(dt, self.dt, rel_tol=1e-12):
            raise ValueError(f"dt: this Flicker was fitted for dt = {self.dt!r} s, got {dt!r} s (make one with "
                             f"Flicker(..., dt={dt!r}), or dt=None for any dt)")
        return _ar1_stream(self.tc, self.variances, scale, dt, rng)

    def __repr__(self):
        extra = "" if self.dt is None else f", dt={self.dt!r}"
        return (f"Flicker(tau_min={self.tau_min!r}, tau_max={self.tau_max!r}, per_decade={self.per_decade!r}"
                f"{extra})")


#: the records by name
PROCESSES = {cls.name: cls for cls in (White, Flicker, RandomWalk, Ramp, GaussMarkov, Quantisation)}
