"""Overlapping Allan deviation of rate series, whole or streamed, with confidence intervals.

For a rate series ``y_0 .. y_{N-1}`` sampled every ``tau0`` (what allantools calls
``data_type="freq"``; here omega in rad/s) the phase is ``x_0 = 0``,
``x_j = tau0 sum_{i<j} (y_i - ref)`` (``N + 1`` points; removing a constant ``ref``
changes nothing but rounding) and the overlapping Allan deviation at
``tau = m tau0`` is (NIST SP 1065, Eq. 11)

.. math::

    \\sigma^2(\\tau) = \\frac{1}{2 \\tau^2 (N + 1 - 2m)}
        \\sum_{j=2m}^{N} (x_j - 2 x_{j-m} + x_{j-2m})^2 .

The paper's *total* Allan deviation (its Fig. 3a) is
``sigma = sqrt(sigma_x^2 + sigma_y^2 + sigma_z^2)``.

Averaging factors ``m`` follow allantools' ``tau_generator``: ``'octave'`` gives
``1, 2, 4, ... <= N + 1``, ``'decade'`` ``1, 2, 4, 10, 20, 40, ...``; given taus (s) are
rounded to ``m = round(tau/tau0)``; duplicates are dropped and, as allantools does,
factors with fewer than 2 second differences (``N + 1 - 2m <= 1``) are removed.

:func:`oadev` takes a whole array; :class:`StreamingAllan` takes a run chunk by chunk
in bounded memory: the short factors are summed on the fly from a small ring buffer,
the long ones at the end from the stored phase, kept in memory up to a limit and in a
temporary file beyond it.

Range: the deviation is linear in y (``oadev(c y) = |c| oadev(y)``), so the sums are
taken on ``y 2^-e`` (one power of two per column, from its largest magnitude) and the
result is scaled back: exact for normal numbers (the figures are bitwise those of the
unscaled sums), and a series of 1e300 or 1e-300 neither overflows nor underflows.
The phase is kept in units of ``tau0`` (``tau0`` enters only ``tau = m tau0``). A
deviation that itself exceeds the float range is refused (``y``).

:func:`oadev` also takes allantools' call form, ``oadev(data, rate=..., data_type=...,
taus=...)``, and then returns allantools' ``(taus, dev, err, n)`` with its numbers.

Confidence intervals (:meth:`AllanDeviation.interval`) are the chi-squared intervals
of SP 1065 Eq. 45 (allantools' ``confidence_interval``) with the equivalent degrees of
freedom (edf) for a stated noise type from :func:`edf_greenhall` (Greenhall and Riley
2003, as Stable32; the default) or :func:`edf_simple` (SP 1065 Table 5). The total's
edf is its own, Satterthwaite's for a sum of independent components
(:func:`edf_satterthwaite`), or, by name, one component's (conservative when the
components are correlated). Monte-Carlo checks: tests/test_allan_edf.py and
benchmarks/edf_check.py.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .._validate import as_array, as_choice, as_float, as_int, as_positive, check_memory, format_bytes, memory_limit

__all__ = ["COVARIANCE_MAX_COMPONENTS", "AllanDeviation", "StreamingAllan", "averaging_factors", "edf_greenhall", "edf_satterthwaite", "edf_simple",
           "oadev"]

#: confidence level of one standard deviation, as allantools' ONE_SIGMA_CI
ONE_SIGMA = 0.682689492137
#: default ``method`` of :meth:`AllanDeviation.edf` and :meth:`AllanDeviation.interval`
EDF_METHOD = "greenhall"
#: default ``total_edf`` of the same: ``'auto'``, the total's own edf from the components' Allan covariance
#: when the curve has it (``'covariance'``), else one component's (``'one'``, conservative)
TOTAL_EDF = "auto"
#: the choices of ``total_edf``
TOTAL_EDFS = ("auto", "covariance", "independent", "one")
_REF_SAMPLES = 4096  # samples whose mean is removed before the phase sum (rounding only)
_MIN_SAMPLES = 3  # N + 1 - 2 m > 1 at m = 1: at least 2 second differences
_MAX_PHASE = 1 << 53  # phase points: a count beyond exact float integers is no run


def _pow2_exponent(mx):
    """Per entry of ``mx`` (>= 0), the e with ``mx 2^-e`` in [0.5, 1) (0 where mx = 0), clamped to
    [-1021, 1021] so that ``2^-e`` is a normal number and multiplying by it is exact."""
    e = np.frexp(np.asarray(mx, dtype=float))[1]
    return np.clip(np.where(np.asarray(mx) > 0, e, 0), -1021, 1021).astype(np.int64)


def _column_scale(y):
    """``(s, e)``: ``s = 2^-e`` per column of a series (C,), from each column's largest magnitude."""
    mx = np.zeros(y.shape[1])
    if y.flags.c_contiguous:  # one compiled pass (numpy's max along axis 0 of an (N, 3) array is ~25 times slower)
        _absmax_rows(y.reshape(-1), y.shape[1], mx)
    else:
        _absmax_columns(y, mx)
    e = _pow2_exponent(mx)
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


def _component(which, n_components):
    """``which`` ('total' or a column index 0 .. C - 1), checked; returns 'total' or an int."""
    want = f"'total' or a component index 0 .. {n_components - 1}"
    if isinstance(which, str):
        if which != "total":
            raise ValueError(f"which: expected {want}, got {which!r:.60}")
        return which
    try:
        return as_int(which, "which", minimum=0, maximum=n_components - 1)
    except TypeError:
        raise TypeError(f"which: expected {want}, got {type(which).__name__} {which!r:.60}") from None
    except ValueError:
        raise ValueError(f"which: expected {want}, got {which!r}") from None


def averaging_factors(n, tau0, taus="octave"):
    """Averaging factors ``m`` (``tau = m tau0``) for ``n`` rate samples, as allantools.

    Parameters
    ----------
    n : int
        Number of rate samples N.
    tau0 : float
        Sample interval, s.
    taus : {'octave', 'decade'} or array_like of float
        Keyword, or averaging times in s.

    Returns
    -------
    ndarray of int64, shape (k,)
        Sorted, unique, with ``1 <= m`` and at least 2 second differences each
        (empty for fewer than 3 samples, or when no given tau qualifies).
    """
    n = as_int(n, "n", minimum=1, maximum=_MAX_PHASE - 1)
    tau0 = as_positive(tau0, "tau0", "s")
    n_phase = n + 1
    if isinstance(taus, str):
        if taus == "octave":
            maxn = int(np.floor(np.log2(n_phase)))
            m = 2.0 ** np.arange(maxn + 1)
        elif taus == "decade":
            maxn = int(np.floor(np.log10(n_phase)))
            m = np.array([f * 10.0**k for k in range(maxn + 1) for f in (1, 2, 4)])
        else:
            raise ValueError(f"taus: expected 'octave', 'decade' or an array of times in s, got {taus!r}")
    else:
        t = as_array(taus, "taus", ndim=1)
        if t.size == 0:
            raise ValueError("taus: expected at least one averaging time, got an empty array")
        if np.any(t <= 0):
            raise ValueError("taus: averaging times must be > 0 s")
        with np.errstate(over="ignore"):  # a ratio beyond the float range is a factor beyond the run
            m = np.round(t / tau0)
    m = m[(m > 0) & (m < n_phase)]
    m = np.unique(m).astype(np.int64)
    m = m[n_phase - 2 * m > 1]
    with np.errstate(over="ignore"):
        top = np.float64(m[-1]) * tau0 if m.size else 0.0
    if not np.isfinite(top):
        raise ValueError(f"tau0: the averaging times m tau0 overflow float64 (tau0 = {tau0:g} s, m up to {m[-1]})")
    return m


def _factors(n, tau0, taus, name):
    """The factors of a run of n samples; none (too few samples, no tau that fits) is refused."""
    ms = averaging_factors(n, tau0, taus)
    if ms.size == 0:
        if n < _MIN_SAMPLES:
            raise ValueError(f"{name}: expected at least {_MIN_SAMPLES} samples for an Allan deviation, got {n} "
                             "(too few)")
        raise ValueError(f"taus: no averaging time fits a run of {n} samples of {tau0:g} s (each needs "
                         f"tau0 <= tau < {n / 2 * tau0:g} s, to have 2 second differences)")
    return ms


def _alpha(alpha, choices=(2, 1, 0, -1, -2)):
    """A power-law noise exponent among ``choices``, checked."""
    want = f"one of {', '.join(map(str, choices))} (power-law noise exponent of the rate PSD)"
    try:
        alpha = as_int(alpha, "alpha")
    except TypeError:
        raise TypeError(f"alpha: expected {want}, got {type(alpha).__name__} {alpha!r:.60}") from None
    if alpha not in choices:
        raise ValueError(f"alpha: expected {want}, got {alpha!r:.60}")
    return alpha


def _flag(x, name):
    if not isinstance(x, (bool, np.bool_)):
        raise TypeError(f"{name}: expected True or False, got {type(x).__name__} {x!r:.60}")
    return bool(x)


def _factor_array(m):
    """Averaging factor(s): integers >= 1, shape () or (k,), as int64 (no bools, no empty array)."""
    if isinstance(m, (bool, np.bool_)) or (isinstance(m, np.ndarray) and m.dtype == bool):
        raise TypeError(f"m: expected integer averaging factors, got {m!r:.60}")
    m = as_array(m, "m", ndim=(0, 1))
    if m.size == 0:
        raise ValueError("m: expected at least one averaging factor, got an empty array")
    if np.any(m != np.round(m)) or np.any(m < 1) or np.any(m > _MAX_PHASE):
        raise ValueError(f"m: expected integers in 1 .. 2^53, got {m!r:.60}")
    return m.astype(np.int64)


def edf_simple(n_phase, m, alpha=0):
    """Equivalent degrees of freedom of the overlapping Allan variance (NIST SP 1065, Table 5).

    The simple empirical formulae of W. J. Riley, *Handbook of Frequency Stability
    Analysis*, NIST Special Publication 1065 (2008), Table 5 (after Howe, Allan and
    Barnes 1981 and Stein 1985), with ``N`` the number of **phase** points
    (``n_phase``, N + 1 for N rate samples) and ``m`` the averaging factor:

    ==========  =====  ================================================================================
    noise       alpha  edf
    ==========  =====  ================================================================================
    white PM    2      ``(N + 1)(N - 2m) / (2 (N - m))``
    flicker PM  1      ``exp(sqrt(ln((N - 1)/(2m)) ln((2m + 1)(N - 1)/4)))``
    white FM    0      ``(3 (N - 1)/(2m) - 2 (N - 2)/N) 4m^2 / (4m^2 + 5)``
    flicker FM  -1     ``2 (N - 2)^2 / (2.3 N - 4.9)`` at m = 1, ``5 N^2 / (4m (N + 3m))`` for m >= 2
    RW FM       -2     ``(N - 2) / (m (N - 3)^2) ((N - 1)^2 - 3m (N - 1) + 4m^2)``
    ==========  =====  ================================================================================

    N counts phase points: so read, a single second difference (N = 2m + 1) gets
    1 from the white-PM, flicker-PM and flicker-FM rows and 1.04 from the white-FM
    one (m = 1), and two white-PM differences get 2 - 1/(m + 2) (exact: 2); read as
    rate samples these would be 0, 0.67 and 1. allantools' ``edf_simple`` (2024.6)
    has the same rows except the flicker-FM one at m = 1, where it lacks the square
    on ``N - 2`` and gives about 0.87 for any N; SP 1065 has the square (about
    0.87 N), as here.

    Against :func:`edf_greenhall` (N = 1025, m = 1 .. 256; tests/test_allan_edf.py)
    the rows agree to 0.96 .. 1.02 (white PM), 0.85 .. 1.13 (white FM), 0.95 .. 1.16
    (flicker FM), 0.90 .. 1.31 (random-walk FM), and 0.75 .. 1.41 for flicker PM,
    which grows to 3.5 at N = 1e5: a Monte Carlo of discrete 1/f phase noise
    (N = 16385) lies between the two, Greenhall 5 .. 18 % below it and this row up to
    twice above it, so prefer ``edf_greenhall`` for flicker PM.

    Parameters
    ----------
    n_phase : int
        Number of phase points, N + 1 for N rate samples (4 .. 2^53).
    m : int or ndarray
        Averaging factor(s): integers >= 1 with at least 2 second differences,
        ``n_phase - 2 m >= 2``.
    alpha : {2, 1, 0, -1, -2}
        Power-law exponent of the rate PSD: 2 white phase, 1 flicker phase, 0 white
        rate (white noise of omega: the default), -1 flicker rate, -2 random-walk rate.

    Returns
    -------
    float or ndarray
        Positive and finite on that domain.
    """
    N = float(as_int(n_phase, "n_phase", minimum=_MIN_SAMPLES + 1, maximum=_MAX_PHASE))
    m = _factor_array(m).astype(float)
    if np.any(N - 2 * m < 2):
        raise ValueError(f"m: a factor needs at least 2 second differences (n_phase - 2 m >= 2; n_phase = "
                         f"{int(N)}), got m up to {int(m.max())}")
    alpha = _alpha(alpha)
    if alpha == 2:
        edf = (N + 1) * (N - 2 * m) / (2 * (N - m))
    elif alpha == 0:
        edf = ((3 * (N - 1) / (2 * m)) - (2 * (N - 2) / N)) * ((4 * m**2) / ((4 * m**2) + 5))
    elif alpha == 1:
        edf = np.exp(np.sqrt(np.log((N - 1) / (2 * m)) * np.log((2 * m + 1) * (N - 1) / 4)))
    elif alpha == -1:
        edf = np.where(m == 1, 2 * (N - 2) ** 2 / (2.3 * N - 4.9), 5 * N**2 / (4 * m * (N + 3 * m)))
    else:  # -2
        edf = (N - 2) / (m * (N - 3) ** 2) * ((N - 1) ** 2 - 3 * m * (N - 1) + 4 * m**2)
    return edf if edf.ndim else float(edf)


# ------------------------------------------------- Greenhall & Riley (2003) edf
# C. A. Greenhall and W. J. Riley, "Uncertainty of stability variances based on finite
# differences", Proc. 35th PTTI Meeting (2003), pp. 267-278. The tables are the paper's
# Tables 1-3: rows alpha = 2, 1, 0, -1, -2, -3, -4; columns d = 1, 2, 3; (a0, a1) or (b0, b1).
_GH_TABLE1 = (  # modified variances (F = 1)
    ((2 / 3, 1 / 3), (7 / 9, 1 / 2), (22 / 25, 2 / 3)),
    ((0.840, 0.345), (0.997, 0.616), (1.141, 0.843)),
    ((1.079, 0.368), (1.033, 0.607), (1.184, 0.848)),
    (None, (1.048, 0.534), (1.180, 0.816)),
    (None, (1.302, 0.535), (1.175, 0.777)),
    (None, None, (1.194, 0.703)),
    (None, None, (1.489, 0.702)),
)
_GH_TABLE2 = (  # unmodified variances (F = m)
    ((3 / 2, 1 / 2), (35 / 18, 1.0), (231 / 100, 3 / 2)),
    ((78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)),
    ((2 / 3, 1 / 6), (2 / 3, 1 / 3), (7 / 9, 1 / 2)),
    (None, (0.852, 0.375), (0.997, 0.617)),
    (None, (1.079, 0.368), (1.033, 0.607)),
    (None, None, (1.053, 0.553)),
    (None, None, (1.302, 0.535)),
)
_GH_TABLE3 = ((6.0, 4.0), (15.23, 12.0), (47.8, 40.0))  # alpha = 1, unmodified: (b0, b1)
_GH_JMAX = 100  # the paper's J_max: beyond it, the tables or a rescaled sum
_BINOM = {1: (2.0, -1.0), 2: (6.0, -4.0, 1.0), 3: (20.0, -15.0, 6.0, -1.0)}  # (-1)^k C(2d, d + k), k = 0 .. d


def _gh_sw(t, alpha):
    """The paper's Eq. (7): generalized autocovariance of the phase for PSD exponent alpha (up to a
    constant factor): -|t| (alpha 2), |t|^(3 - alpha) (alpha 0, -2, -4), t^(3 - alpha) ln|t| (alpha 1, -1, -3)."""
    a = np.abs(t)
    if alpha == 2:
        return -a
    p = 3 - alpha
    if alpha % 2 == 0:
        return a**p
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a > 0, t**p * np.log(np.where(a > 0, a, 1.0)), 0.0)


def _gh_sx(t, F, alpha):
    """Eq. (8): autocovariance of the phase averaged over 1/F (in units of tau): F^2 times the second
    difference of sw at step 1/F; for F = inf, sw of alpha + 2."""
    if np.isinf(F):
        return _gh_sw(t, alpha + 2)
    h = 1.0 / F
    return F * F * (2.0 * _gh_sw(t, alpha) - _gh_sw(t - h, alpha) - _gh_sw(t + h, alpha))


def _gh_sz(t, F, alpha, d):
    """Eq. (9): autocovariance of the d-th differences at lag t (units of tau),
    sum_{k=-d}^{d} (-1)^k C(2d, d + k) sx(t + k)."""
    c = _BINOM[d]
    z = c[0] * _gh_sx(t, F, alpha)
    for k in range(1, d + 1):
        z = z + c[k] * (_gh_sx(t - k, F, alpha) + _gh_sx(t + k, F, alpha))
    return z


def _gh_basic_sum(J, M, S, F, alpha, d):
    """Eq. (10): sz(0)^2 + 2 sum_{j=1}^{J-1} (1 - j/M) sz(j/S)^2 + (1 - J/M) sz(J/S)^2."""
    j = np.arange(1, int(J), dtype=float)
    zj = _gh_sz(j / S, F, alpha, d)
    zJ = _gh_sz(float(J) / S, F, alpha, d)
    return _gh_sz(0.0, F, alpha, d) ** 2 + (1.0 - J / M) * zJ**2 + 2.0 * np.sum((1.0 - j / M) * zj**2)


def _gh_edf_one(alpha, d, m, N, overlapping, modified):
    """The paper's algorithm (Section 5) for one averaging factor m; N phase points."""
    F = 1 if modified else m  # filter factor
    S = m if overlapping else 1  # stride factor
    L = m / F + m * d  # span of the filter, in phase samples
    M = 1 + np.floor(S * (N - L) / m)  # number of terms
    J = min(M, (d + 1) * S)
    r = M / S
    row = 2 - alpha

    def direct(J_, M_, S_, F_, scale=None):  # 1/edf = BasicSum / (sz(0)^2 M), or / (scale M) given
        z0sq = _gh_sz(0.0, F_, alpha, d) ** 2 if scale is None else scale
        return _gh_basic_sum(J_, M_, S_, F_, alpha, d) / (z0sq * M_)

    if modified:  # case 1: F = 1, every alpha
        if J <= _GH_JMAX:
            inv = direct(J, M, S, 1)
        elif r > d + 1:
            a0, a1 = _GH_TABLE1[row][d - 1]
            inv = (a0 - a1 / r) / r
        else:
            inv = direct(_GH_JMAX, _GH_JMAX, _GH_JMAX / r, 1)
    elif alpha <= 0:  # case 2: F = m, alpha <= 0
        if J <= _GH_JMAX:
            inv = direct(J, M, S, m if m * (d + 1) <= _GH_JMAX else np.inf)
        elif r > d + 1:
            a0, a1 = _GH_TABLE2[row][d - 1]
            inv = (a0 - a1 / r) / r
        else:
            inv = direct(_GH_JMAX, _GH_JMAX, _GH_JMAX / r, np.inf)
    elif alpha == 1:  # case 3: F = m, flicker PM
        if J <= _GH_JMAX:
            inv = direct(J, M, S, m)
        else:
            b0, b1 = _GH_TABLE3[d - 1]
            b = (b0 + b1 * np.log(m)) ** 2
            if r > d + 1:
                a0, a1 = _GH_TABLE2[row][d - 1]
                inv = (a0 - a1 / r) / (b * r)
            else:
                mp = _GH_JMAX / r
                inv = direct(_GH_JMAX, _GH_JMAX, mp, mp, scale=b)
    else:  # case 4: F = m, white PM: sz(j/S) vanishes but at j = k S, |k| <= d
        c = np.array(_BINOM[d]) / _BINOM[d][0]
        K = int(np.ceil(r))
        k = np.arange(1, min(d, K - 1) + 1)
        inv = (1.0 + 2.0 * np.sum((1.0 - k / r) * c[k] ** 2)) / M  # = (a0 - a1/r)/M once K > d
    return 1.0 / inv


def edf_greenhall(alpha, d, m, n_phase, overlapping=True, modified=False):
    """Equivalent degrees of freedom of a finite-difference variance (Greenhall and Riley 2003).

    The algorithm of C. A. Greenhall and W. J. Riley, "Uncertainty of stability
    variances based on finite differences", Proc. 35th PTTI Meeting (2003), the one
    Stable32 uses: for power-law phase noise of PSD exponent ``alpha`` (of the rate),
    the edf ``2 E[V]^2 / var V`` of the estimator V from its exact covariance
    (the paper's Eqs. 7-11, a sum of at most 100 terms), or from the asymptotic
    Tables 1-3 where that sum would be longer. Computed as the paper sets it out; the
    figures equal allantools' ``edf_greenhall`` to ~1e-13 (tests/test_allan_edf.py),
    and where allantools raises ``NotImplementedError`` (white PM with fewer than d + 1
    strides, ``ceil(M / S) <= d``) this gives the paper's closed form.

    Parameters
    ----------
    alpha : {2, 1, 0, -1, -2, -3, -4}
        Power-law exponent of the rate PSD (2 white PM, 1 flicker PM, 0 white FM,
        -1 flicker FM, -2 random-walk FM, -3, -4); ``alpha + 2 d > 1``.
    d : {1, 2, 3}
        Order of the phase difference: 2 for the Allan variance, 3 Hadamard.
    m : int or array_like of int, shape () or (k,)
        Averaging factor(s), ``tau = m tau0``, >= 1.
    n_phase : int
        Number of phase points N (N + 1 for N rate samples); each m needs at least
        one difference, ``n_phase >= m d + 1`` (``m d + m`` when modified).
    overlapping : bool
        Fully overlapping estimator (stride tau0; default, as :func:`oadev`), else
        stride tau.
    modified : bool
        Modified variance (phase averaged over tau: mvar, mod Hadamard), else the plain one.

    Returns
    -------
    float or ndarray, shape (k,)
        Positive and finite.

    Examples
    --------
    White rate noise, overlapping Allan variance of 1024 rate samples (1025 phase
    points) at m = 64 (SP 1065's simple formula: 22.0):

    >>> round(edf_greenhall(0, 2, 64, 1025), 2)
    21.8

    Notes
    -----
    The paper's model for the unmodified variances averages the phase over tau0
    (filter factor F = m) while ``m (d + 1) <= 100``, and takes it unfiltered (F = inf)
    beyond. For a rate series of independent samples (discrete white FM: the phase a
    sampled random walk) the exact edf (``tr(B)^2 / tr(B^2)``, B the covariance of
    the second differences) is that of F = inf; at small m the F = m model differs
    from it (Allan variance, white FM, 257 phase points: +17 % at m = 1, -12 % at
    m = 4, -3 % at m = 32; exact to 1e-4 from m = 34 on), where the simple formula is
    within 1.5 %; a Monte Carlo of flicker FM (Kasdin-Walter, 4096 samples) shows the
    same pattern (Monte Carlo / this edf 0.90, 1.11, 1.07 at m = 1, 2, 4, within 3 %
    from m = 8). The edf is large there (N / m points) and the interval narrow, so
    the difference matters little; at large m, where the edf is small, this
    algorithm is the more accurate (random-walk FM at m = 64 of 257: 1e-4 against
    -10 % for the simple formula). Figures: tests/test_allan_edf.py.
    """
    alpha = _alpha(alpha, (2, 1, 0, -1, -2, -3, -4))
    try:
        d = as_int(d, "d", minimum=1, maximum=3)
    except ValueError:
        raise ValueError(f"d: expected 1, 2 or 3 (the order of the difference), got {d!r}") from None
    if alpha + 2 * d <= 1:
        raise ValueError(f"alpha: the variance of order d = {d} needs alpha + 2 d > 1 (it diverges for that "
                         f"noise), got alpha = {alpha}")
    N = as_int(n_phase, "n_phase", minimum=2, maximum=_MAX_PHASE)
    overlapping = _flag(overlapping, "overlapping")
    modified = _flag(modified, "modified")
    m = _factor_array(m)
    span = m * d + (m if modified else 1)  # L = m d + m / F, the filter's span
    if np.any(span > N):
        raise ValueError(f"m: each factor needs one difference, n_phase >= m d + {'m' if modified else '1'} "
                         f"(n_phase = {N}, d = {d}), got m up to {int(m.max())}")
    edf = np.array([_gh_edf_one(alpha, d, int(k), N, overlapping, modified) for k in m.reshape(-1)])
    return edf.reshape(m.shape) if m.ndim else float(edf[0])


@dataclass
class AllanDeviation:
    """An overlapping Allan deviation curve.

    Attributes
    ----------
    tau : ndarray, shape (k,)
        Averaging times, s.
    m : ndarray of int, shape (k,)
        Averaging factors, ``tau = m tau0``.
    n_terms : ndarray of int, shape (k,)
        Number of second differences behind each point, ``N + 1 - 2 m``.
    n_phase : int
        Phase points, N + 1.
    dev : ndarray, shape (k, C)
        Allan deviation of each component, in the unit of the series (rad/s).
    corr : ndarray, shape (k, C, C) or None
        The components' Allan correlation, when computed (``covariance`` of
        :func:`oadev` and :class:`StreamingAllan`): ``cov_ab / (dev_a dev_b)`` with the
        Allan covariance ``cov_ab = (avar(y_a + y_b) - avar(y_a) - avar(y_b)) / 2``
        (scale-free: it is kept for curves whose squares overflow; :attr:`cov`).
    """

    tau: np.ndarray
    m: np.ndarray
    n_terms: np.ndarray
    n_phase: int
    dev: np.ndarray
    corr: np.ndarray | None = None

    @property
    def cov(self):
        """The Allan covariance ``corr_ab dev_a dev_b``, shape (k, C, C) (in the unit of the series
        squared), or None when not computed."""
        if self.corr is None:
            return None
        d = np.asarray(self.dev, dtype=float)
        with np.errstate(over="ignore"):
            return self.corr * d[:, :, None] * d[:, None, :]

    @property
    def total(self):
        """The paper's total deviation ``sqrt(sum_c dev_c^2)``, shape (k,) (summed on a power-of-two
        scale per point: no overflow for a curve near the float range, bitwise the plain sum otherwise)."""
        dev = np.asarray(self.dev, dtype=float)
        e = _pow2_exponent(np.max(np.abs(dev), axis=1)) if dev.size else np.zeros(len(dev), np.int64)
        return np.ldexp(np.sqrt(np.sum(np.ldexp(dev, -e[:, None]) ** 2, axis=1)), e)

    def edf(self, alpha=0, method=EDF_METHOD, which=None, total_edf=TOTAL_EDF):
        """Equivalent degrees of freedom per point for noise type ``alpha``.

        Parameters
        ----------
        alpha : {2, 1, 0, -1, -2}
            Power-law exponent of the rate PSD (0: white rate noise).
        method : {'greenhall', 'simple'}
            :func:`edf_greenhall` (d = 2, overlapping; the default) or the simple
            formulae of SP 1065 Table 5 (:func:`edf_simple`).
        which : None, 'total' or int
            None or a component index: one component's edf (the same for every
            component: same N, m and alpha); ``'total'``: the edf of the total
            deviation's variance, see ``total_edf``.
        total_edf : {'auto', 'covariance', 'independent', 'one'}
            For ``which='total'``: ``'covariance'`` the edf of the sum of correlated
            components, ``nu (sum lambda)^2 / sum lambda^2`` over the eigenvalues
            lambda of the Allan covariance :attr:`cov` at each tau (the components'
            independent combinations, each with one component's edf nu, added by
            Satterthwaite's rule); ``'independent'`` Satterthwaite's edf of
            independent components (:func:`edf_satterthwaite`, the estimated
            ``dev_c^2`` as weights: up to C times one component's, too many when the
            components are correlated); ``'one'`` one component's edf (conservative:
            right when they are fully correlated); ``'auto'`` (default)
            ``'covariance'`` when :attr:`cov` is there, else ``'one'``.

        Returns
        -------
        ndarray, shape (k,)
        """
        method = as_choice(method, "method", ("greenhall", "simple"))
        total_edf = as_choice(total_edf, "total_edf", TOTAL_EDFS)
        if total_edf == "auto":
            total_edf = "covariance" if self.corr is not None else "one"
        if total_edf == "covariance" and self.corr is None:
            raise ValueError("total_edf: 'covariance' needs the Allan covariance (oadev/StreamingAllan with "
                             "covariance=True)")
        if which is not None:
            which = _component(which, self.dev.shape[1])
        if method == "greenhall":
            edf = np.atleast_1d(edf_greenhall(_alpha(alpha), 2, self.m, self.n_phase))
        else:
            edf = np.atleast_1d(edf_simple(self.n_phase, self.m, alpha))
        if which == "total" and total_edf == "independent":
            edf = edf_satterthwaite(_scaled_variances(self.dev), edf)
        elif which == "total" and total_edf == "covariance":
            edf = edf * _eigen_factor(self.corr, self.dev)
        return np.asarray(edf, dtype=float)

    def interval(self, ci=ONE_SIGMA, alpha=0, which="total", method=EDF_METHOD, total_edf=TOTAL_EDF):
        """Chi-squared confidence interval of each point (NIST SP 1065 Eq. 45).

        Parameters
        ----------
        ci : float
            Confidence level in (0, 1); default one sigma (0.683).
        alpha : int
            Noise type for the degrees of freedom (see :meth:`edf`).
        which : 'total' or int
            The total deviation, or a component index 0 .. C - 1.
        method : {'greenhall', 'simple'}
            How the edf is computed (:meth:`edf`); default Greenhall and Riley's.
        total_edf : {'auto', 'covariance', 'independent', 'one'}
            For ``'total'``: see :meth:`edf` (default: from the Allan covariance when
            the curve has it, else one component's).

        Returns
        -------
        lo, hi : ndarray, shape (k,)
            Bounds, in the unit of the series.

        Notes
        -----
        ``sigma_total^2 = sum_c sigma_c^2``; each ``sigma_c^2`` is about
        ``v_c chi^2_{nu_c} / nu_c``. For independent components their sum is
        approximated by one scaled chi-squared of ``(sum v_c)^2 / sum (v_c^2 / nu_c)``
        degrees of freedom (Satterthwaite 1946), C times one component's when the C
        components have the same level. Correlation between the components (common
        noise seen by every axis) makes the sum's variance larger and its edf smaller,
        down to one component's edf when they are fully correlated: then
        ``total_edf='one'`` is the right (and conservative) choice. The default up to
        this version was ``'one'`` with the simple formulae.
        """
        from scipy.stats import chi2  # scipy.stats takes ~1 s to import: only when needed

        ci = as_float(ci, "ci")
        if not 0 < ci < 1:
            raise ValueError(f"ci: expected a confidence level in (0, 1), got {ci!r}")
        which = _component(which, self.dev.shape[1])
        dev = self.total if which == "total" else self.dev[:, which]
        edf = self.edf(alpha, method=method, which=which, total_edf=total_edf)
        lo = dev * np.sqrt(edf / chi2.ppf(0.5 + ci / 2, edf))  # dev outside the square root: no overflow
        hi = dev * np.sqrt(edf / chi2.ppf(0.5 - ci / 2, edf))
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError(f"ci: the interval at ci = {ci:g} exceeds the float64 range (a curve near 1e308, or a "
                             "level too close to 1)")
        return lo, hi


def _eigen_factor(corr, dev):
    """``(sum lambda)^2 / sum lambda^2`` per point over the eigenvalues of the Allan covariance (from the
    correlation (k, C, C) and the deviations (k, C), on a power-of-two scale per point: scale-free): 1 for
    fully correlated components, C for independent ones of equal level."""
    d = _scaled_deviations(dev)
    lam = np.clip(np.linalg.eigvalsh(corr * d[:, :, None] * d[:, None, :]), 0.0, None)
    s1, s2 = lam.sum(axis=1), (lam**2).sum(axis=1)
    return np.where(s2 > 0, s1**2 / np.where(s2 > 0, s2, 1.0), 1.0)


#: ``covariance=None`` computes the Allan covariance for series of 2 to this many components (omega's 3; the
#: pair means grow as C^2)
COVARIANCE_MAX_COMPONENTS = 4


def _want_covariance(covariance, C):
    if covariance is None:
        return 2 <= C <= COVARIANCE_MAX_COMPONENTS
    return _flag(covariance, "covariance") and C > 1


def _pairs(C):
    """The pairs (a, b), a < b, of C columns, in order."""
    return [(a, b) for a in range(C) for b in range(a + 1, C)]


def _augment(y):
    """``y`` (N, C) with the pair means ``(y_a + y_b) / 2`` appended (no overflow): (N, C + C (C - 1) / 2)."""
    C = y.shape[1]
    if C < 2:
        return y
    return np.hstack([y] + [(0.5 * y[:, a] + 0.5 * y[:, b])[:, None] for a, b in _pairs(C)])


def _split_covariance(adev, C):
    """The record of the first C columns, with the Allan correlation from the pair means' variances:
    ``cov_ab = (4 avar((y_a + y_b) / 2) - avar(y_a) - avar(y_b)) / 2`` (on a power-of-two scale per point)."""
    dev = np.asarray(adev.dev, dtype=float)
    var = _scaled_deviations(dev) ** 2  # one scale per point for all columns: the ratios are exact
    corr = np.zeros((len(dev), C, C))
    sd = np.sqrt(var[:, :C])
    for c in range(C):
        corr[:, c, c] = np.where(sd[:, c] > 0, 1.0, 0.0)
    for k, (a, b) in enumerate(_pairs(C)):
        cab = 0.5 * (4.0 * var[:, C + k] - var[:, a] - var[:, b])
        den = sd[:, a] * sd[:, b]
        corr[:, a, b] = corr[:, b, a] = np.clip(np.where(den > 0, cab / np.where(den > 0, den, 1.0), 0.0), -1, 1)
    return AllanDeviation(adev.tau, adev.m, adev.n_terms, adev.n_phase, dev[:, :C].copy(), corr)


def _scaled_deviations(dev):
    """``dev`` per point divided by a power of two per row (exact; its squares neither over- nor underflow)."""
    dev = np.abs(np.asarray(dev, dtype=float))
    e = _pow2_exponent(np.max(dev, axis=1)) if dev.size else np.zeros(len(dev), np.int64)
    return np.ldexp(dev, -e[:, None])


def _scaled_variances(dev):
    """``dev^2`` per point divided by a power of two per row (the Satterthwaite edf is scale-free):
    no overflow or underflow for deviations near the float range."""
    return _scaled_deviations(dev) ** 2


def edf_satterthwaite(v, edf):
    """Satterthwaite's edf of a sum of independent scaled chi-squared variances.

    For ``V = sum_c V_c`` with independent ``V_c ~ v_c chi^2_{nu_c} / nu_c``,
    ``V`` is approximated by ``E[V] chi^2_nu / nu`` with the same mean and variance
    (F. E. Satterthwaite, Biometrics Bulletin 2, 110, 1946; the Welch-Satterthwaite
    formula of the GUM, JCGM 100 Eq. G.2b):

    .. math::

        \\nu = \\frac{(\\sum_c v_c)^2}{\\sum_c v_c^2 / \\nu_c} .

    With estimates for ``v_c`` (as :meth:`AllanDeviation.edf` does) it is the usual
    plug-in approximation. It lies between ``min_c nu_c`` and ``sum_c nu_c``.

    Parameters
    ----------
    v : array_like, shape (k, C)
        The components' variances (any common scale per row), >= 0.
    edf : array_like, shape (k,) or (k, C)
        Each component's degrees of freedom, > 0 (one per row: the same for all C).

    Returns
    -------
    ndarray, shape (k,)
        Where a row's variances are all 0, its edf is the largest ``nu_c`` (no weight
        to go by; the sum is 0 then and so is its interval).

    Examples
    --------
    Three components of equal level: three times the edf.

    >>> edf_satterthwaite([[1.0, 1.0, 1.0]], [10.0])
    array([30.])
    """
    v = as_array(v, "v", ndim=2)
    if np.any(v < 0):
        raise ValueError("v: expected variances >= 0")
    nu = as_array(edf, "edf", ndim=(1, 2))
    if nu.shape[0] != v.shape[0] or (nu.ndim == 2 and nu.shape != v.shape):
        raise ValueError(f"edf: expected shape ({v.shape[0]},) or {v.shape}, got {nu.shape}")
    if np.any(nu <= 0):
        raise ValueError("edf: expected degrees of freedom > 0")
    nu = nu[:, None] if nu.ndim == 1 else nu
    nu = np.broadcast_to(nu, v.shape)
    mx = v.max(axis=1, keepdims=True) if v.size else np.zeros((len(v), 1))
    w = np.divide(v, mx, out=np.zeros_like(v), where=mx > 0)  # scale-free: no overflow
    den = np.sum(w * w / nu, axis=1)
    out = np.divide(np.sum(w, axis=1) ** 2, den, out=np.zeros(len(v)), where=den > 0)
    return np.where(den > 0, out, nu.max(axis=1) if v.size else out)


# ----------------------------------------------------------------- kernels
_FM = {"reassoc", "contract"}  # lets LLVM vectorise the sums (their order changes at rounding level)


@njit(cache=True, nogil=True, fastmath=_FM)
def _sq2(a, b, c):
    """sum_q (c[q] - 2 b[q] + a[q])^2 over equal-length 1-D arrays (x_{j-2m}, x_{j-m}, x_j)."""
    acc = 0.0
    for q in range(a.shape[0]):
        d = c[q] - 2.0 * b[q] + a[q]
        acc += d * d
    return acc


@njit(cache=True, parallel=True)
def _d2_sums(xT, ms, out):
    """out[k, c] = sum_{j >= 2 m_k} (x_j - 2 x_{j - m_k} + x_{j - 2 m_k})^2 for phase xT (C, n)."""
    n = xT.shape[1]
    for k in prange(ms.shape[0]):
        m = ms[k]
        for c in range(xT.shape[0]):
            r = xT[c]
            out[k, c] = _sq2(r[: n - 2 * m], r[m: n - m], r[2 * m:])


@njit(cache=True, nogil=True)
def _ring_update(ring, j0, npts, ms, S):
    """Add the second differences ending at phase points j0 .. j0 + npts - 1.

    ``ring`` (C, L) holds phase point j at column j % L; each factor is summed over
    runs of j in which none of the three columns wraps (plain slices for :func:`_sq2`).
    """
    C, L = ring.shape
    end = j0 + npts
    for k in range(ms.shape[0]):
        m = ms[k]
        j = max(j0, 2 * m)
        while j < end:
            i2 = j % L
            i1 = (j - m) % L
            i0 = (j - 2 * m) % L
            seg = min(end - j, L - i2, L - i1, L - i0)
            for c in range(C):
                r = ring[c]
                S[k, c] += _sq2(r[i0: i0 + seg], r[i1: i1 + seg], r[i2: i2 + seg])
            j += seg


@njit(cache=True, nogil=True)
def _stream_phase(y, ref, scale, last, ring, j0, out):
    """Phase of a piece, x_j = x_{j-1} + (y scale - ref) (the order of numpy's cumsum; ``scale`` a power
    of two per column, ``ref`` in scaled units), into the ring (C, L) at columns j % L and into out
    (C, npts); last (C,) carries x across pieces."""
    C, L = ring.shape
    for c in range(C):
        x = last[c]
        rc = ring[c]
        oc = out[c]
        s = scale[c]
        col = j0 % L
        for i in range(y.shape[0]):
            x += y[i, c] * s - ref[c]
            rc[col] = x
            oc[i] = x
            col += 1
            if col == L:
                col = 0
        last[c] = x


def _phase(y, scale):
    """Phase points of a rate series in units of tau0, of ``y scale`` (``scale`` a power of two per
    column), shape (C, N + 1); reference = mean of the first samples."""
    ys = y * scale
    ys -= ys[:_REF_SAMPLES].mean(axis=0)
    x = np.empty((len(y) + 1, y.shape[1]))
    x[0] = 0.0
    np.cumsum(ys, axis=0, out=x[1:])
    return np.ascontiguousarray(x.T)


def _as_series(y, name="y"):
    y = as_array(y, name, ndim=(1, 2))
    y = y[:, None] if y.ndim == 1 else y
    if y.shape[1] == 0:
        raise ValueError(f"{name}: expected at least one column (component), got shape {y.shape}")
    return y


def _result(S, ms, n, tau0, exponent):
    """The record from the sums S of squared second differences of the phase (units of tau0, scaled
    by 2^-exponent per column)."""
    n_terms = (n + 1) - 2 * ms
    with np.errstate(over="ignore", invalid="ignore"):  # refused just below
        dev = np.ldexp(np.sqrt(S / (2.0 * n_terms[:, None])) / ms[:, None], exponent[None, :])
    if not np.all(np.isfinite(dev)):
        raise ValueError("y: the Allan deviation exceeds the float64 range (a series near 1e308, or one that "
                         "grew by more than 1e150 times the scale of its first samples)")
    return AllanDeviation(ms * tau0, ms, n_terms, n + 1, dev)


def oadev(y=None, tau0=None, taus="octave", *, rate=None, data_type=None, data=None, covariance=None):
    """Overlapping Allan deviation of a whole rate series (or allantools' call form).

    Two call forms:

    - ``oadev(y, tau0, taus="octave")`` (this module's): a rate series and its
      sample interval in s; returns an :class:`AllanDeviation`.
    - ``oadev(data, rate=..., data_type=..., taus=...)`` (allantools'
      ``oadev(data, rate=1.0, data_type="phase", taus=None)``), chosen by passing
      ``rate`` or ``data_type`` by keyword; returns allantools' tuple
      ``(taus, dev, err, n)`` with allantools' numbers (to ~1e-14,
      tests/test_allan_edf.py): ``rate`` in Hz (default 1), ``data_type`` ``'phase'``
      (allantools' default: ``data`` is the phase, e.g. rad, and ``dev`` is in its
      unit per s) or ``'freq'`` (a rate series, as this module's form); ``taus`` as
      allantools: None or ``[]`` (octave), ``'octave'``, ``'decade'``, ``'all'``
      (every m), ``'log10'`` (about 10 per decade) or times in s, rounded to
      ``m = round(tau rate)``; factors outside ``1 <= m < N_phase`` and those with
      fewer than 2 second differences are dropped (none left: ValueError ``taus``).
      ``taus`` is ``m / rate``; ``n`` the number of second differences,
      ``N_phase - 2m`` (float, as allantools); ``err = dev / sqrt(n)`` (allantools'
      rough error bar; :meth:`AllanDeviation.interval` gives chi-squared intervals).
      Unlike allantools, non-finite data are refused (``data``), not trimmed, and a
      2-D ``data`` (N, C) gives ``dev`` and ``err`` of shape (k, C).

    The second positional argument is always ``tau0`` (s), never allantools' ``rate``.

    Parameters
    ----------
    y : array_like, shape (N,) or (N, C)
        Rate samples (for errbudget: omega_hat or its error, rad/s), one column per
        component; in allantools' form, its ``data``.
    tau0 : float
        Sample interval, s (this module's form).
    taus : {'octave', 'decade'} or array_like
        See :func:`averaging_factors` (this module's form); allantools' choices above
        in its form.
    rate : float, optional
        Sample rate, Hz (allantools' form).
    data_type : {'phase', 'freq'}, optional
        What ``data`` is (allantools' form; default ``'phase'``).
    data : array_like, shape (N,) or (N, C), optional
        The series under allantools' keyword name, instead of ``y`` (give one).
    covariance : bool or None
        This module's form: also the components' Allan covariance
        (:attr:`AllanDeviation.cov`, from the pair means ``(y_a + y_b) / 2``: about
        ``(C + 1) / 2`` times the work), for the total's edf. None (default): for 2 to
        :data:`COVARIANCE_MAX_COMPONENTS` components.

    Returns
    -------
    AllanDeviation
        This module's form: ``dev`` has shape (k, C) (C = 1 for a 1-D series).
    (taus, dev, err, n) : tuple of ndarray
        allantools' form: shapes (k,), (k,) or (k, C), as ``dev``, (k,).

    Raises
    ------
    ValueError
        ``y``/``data``: fewer than 3 samples, no column, a non-finite entry, or a
        deviation beyond the float range; ``taus``: no averaging time fits the run;
        ``data_type``: neither 'phase' nor 'freq'; ``rate``/``tau0``: not > 0.
    TypeError
        ``rate``: given with ``tau0``; ``tau0``: neither it nor ``rate``/``data_type``
        given; ``data``: given with ``y``.

    Examples
    --------
    White rate noise of 1 per sample at tau0 = 1 s: sigma(tau) = 1/sqrt(tau).

    >>> y = np.random.default_rng(0).standard_normal(100000)
    >>> a = oadev(y, 1.0)
    >>> np.round(a.dev[:3, 0] * np.sqrt(a.tau[:3]), 2)
    array([1., 1., 1.])

    The same in allantools' form:

    >>> taus, dev, err, n = oadev(y, rate=1.0, data_type="freq")
    >>> bool(np.allclose(dev, a.dev[:, 0], rtol=1e-12)), n[:2]
    (True, array([99999., 99997.]))
    """
    if data is not None:
        if y is not None:
            raise TypeError("data: give the series once, as the first argument or as data=, not both")
        y = data
    if y is None:
        raise TypeError("y: missing the series (the first argument)")
    if rate is not None or data_type is not None:
        if tau0 is not None:
            raise TypeError("rate: give either tau0 (s; this module's form, returns an AllanDeviation) or rate= (Hz) "
                            "and data_type= (allantools' form, returns (taus, dev, err, n)), not both")
        return _oadev_allantools(y, 1.0 if rate is None else rate, "phase" if data_type is None else data_type, taus)
    if tau0 is None:
        raise TypeError("tau0: expected the sample interval in s (or rate= in Hz and data_type= for allantools' "
                        "call form)")
    if isinstance(taus, str) and taus in ("phase", "freq"):
        raise ValueError(f"taus: {taus!r} is a data_type: allantools' form takes rate= (Hz) and data_type= by "
                         "keyword (the second positional argument here is tau0, s)")
    y = _as_series(y)
    tau0 = as_positive(tau0, "tau0", "s")
    if len(y) < _MIN_SAMPLES:
        raise ValueError(f"y: expected at least {_MIN_SAMPLES} samples for an Allan deviation, got {len(y)} "
                         "(too few)")
    ms = _factors(len(y), tau0, taus, "y")
    C = y.shape[1]
    if _want_covariance(covariance, C):
        check_memory(8.0 * len(y) * C * (C + 1), "covariance", f"the pair means of {C} components")
        return _split_covariance(_oadev_columns(_augment(y), tau0, ms), C)
    return _oadev_columns(y, tau0, ms)


def _oadev_columns(y, tau0, ms):
    scale, e = _column_scale(y)
    S = np.zeros((len(ms), y.shape[1]))
    _d2_sums(_phase(y, scale), ms, S)
    return _result(S, ms, len(y), tau0, e)


def _allantools_factors(n_phase, rate, taus):
    """allantools' averaging factors (its ``tau_generator`` and ``remove_small_ns``) for n_phase phase
    points: int64, sorted, unique, 1 <= m < n_phase and n_phase - 2 m >= 2."""
    if taus is None or (isinstance(taus, (list, tuple)) and len(taus) == 0):
        taus = "octave"
    if isinstance(taus, str):
        if taus == "octave":
            m = 2.0 ** np.arange(int(np.floor(np.log2(n_phase))) + 1)
        elif taus == "decade":
            m = np.array([f * 10.0**k for k in range(int(np.floor(np.log10(n_phase))) + 1) for f in (1, 2, 4)])
        elif taus == "all":
            m = np.arange(1.0, n_phase + 1)
        elif taus == "log10":
            top = np.log10(n_phase)
            m = np.round((1.0 / rate) * np.logspace(0, top, int(10 * top), base=10.0) * rate)
        else:
            raise ValueError(f"taus: expected None, 'octave', 'decade', 'all', 'log10' or an array of times in s, "
                             f"got {taus!r:.60}")
    else:
        t = as_array(taus, "taus", ndim=(0, 1)).reshape(-1)
        with np.errstate(over="ignore"):
            m = np.round(t * rate)
    m = np.unique(m[(m > 0) & (m < n_phase)]).astype(np.int64)
    m = m[n_phase - 2 * m > 1]
    if m.size == 0:
        raise ValueError(f"taus: no averaging time fits {n_phase} phase points at {rate:g} Hz (each needs "
                         f"1/rate <= tau < {(n_phase - 1) / 2 / rate:g} s, to have 2 second differences)")
    return m


def _oadev_allantools(data, rate, data_type, taus):
    """oadev in allantools' call form: (taus, dev, err, n)."""
    rate = as_positive(rate, "rate", "Hz")
    data_type = as_choice(data_type, "data_type", ("phase", "freq"))
    z = as_array(data, "data", ndim=(1, 2))
    flat = z.ndim == 1
    z = z[:, None] if flat else z
    if z.shape[1] == 0:
        raise ValueError(f"data: expected at least one column (component), got shape {z.shape}")
    freq = data_type == "freq"
    n_phase = len(z) + 1 if freq else len(z)
    if n_phase < _MIN_SAMPLES + 1:
        raise ValueError(f"data: expected at least {_MIN_SAMPLES} frequency samples or {_MIN_SAMPLES + 1} phase "
                         f"points for an Allan deviation, got {len(z)} ({data_type}; too few)")
    if n_phase > _MAX_PHASE:
        raise ValueError(f"data: expected at most 2^53 phase points, got {n_phase}")
    ms = _allantools_factors(n_phase, rate, taus)
    scale, e = _column_scale(z)
    if freq:  # phase in units of 1/rate (as this module's form)
        xT, unit = _phase(z, scale), 1.0
    else:  # the phase as given, on a power-of-two scale per column
        xT, unit = np.ascontiguousarray((z * scale).T), rate
    S = np.zeros((len(ms), z.shape[1]))
    _d2_sums(xT, ms, S)
    n = (n_phase - 2 * ms).astype(float)
    with np.errstate(over="ignore", invalid="ignore"):  # refused just below
        dev = np.ldexp(np.sqrt(S / (2.0 * n[:, None])) / ms[:, None], e[None, :]) * unit
        err = dev / np.sqrt(n)[:, None]
    if not np.all(np.isfinite(dev)):
        raise ValueError("data: the Allan deviation exceeds the float64 range (a series near 1e308, or phase data "
                         "at a rate that takes it beyond)")
    if flat:
        dev, err = dev[:, 0], err[:, 0]
    return ms / rate, dev, err, n


def _check_phase_room(n, C, ms, ram_bytes, spill_dir, phase_buffer, name):
    """Where :class:`StreamingAllan` keeps the phase of n samples x C: None (in memory: a buffer given,
    or within ``ram_bytes`` and the memory budget), else the directory of its temporary file, refused
    (naming ``name``) when the disk has not the room."""
    if phase_buffer is not None or not np.any(2 * np.asarray(ms) > StreamingAllan._SHORT):
        return None
    nbytes = 8.0 * (n + 1) * C
    if nbytes <= min(ram_bytes, memory_limit()):
        return None
    where = tempfile.gettempdir() if spill_dir is None else os.fspath(spill_dir)
    free = shutil.disk_usage(where).free
    if nbytes > free:
        raise ValueError(f"{name}: the phase of {n} samples x {C} components needs {format_bytes(nbytes)} on disk "
                         f"in {where} ({format_bytes(free)} free){'; spill_dir sets the directory' if name == 'n' else ''}")
    return where


class StreamingAllan:
    """Overlapping Allan deviation of a run given chunk by chunk, in bounded memory.

    Parameters
    ----------
    tau0 : float
        Sample interval, s.
    n : int
        Total number of rate samples the run will have (fixes the averaging factors).
    taus : {'octave', 'decade'} or array_like
        See :func:`averaging_factors`.
    n_components : int
        Columns of each chunk (3 for omega).
    ram_bytes : float
        Memory for the stored phase (default 512 MB): up to this size (and the memory
        budget, :func:`errbudget._validate.memory_limit`) the phase of the whole run is
        kept in memory, beyond it in a temporary file (refused up front, naming ``n``,
        when the disk has not the room).
    spill_dir : str or os.PathLike, optional
        An existing directory for that file (default: the system's temporary directory).
    phase_buffer : ndarray, shape (C', >= n + 1), optional
        Memory to keep the phase in, instead of allocating it (for several runs in a
        row: fresh memory costs a page fault per 4 KiB on first touch); ``C' = C`` or,
        with ``covariance``, ``C (C + 1) / 2`` (6 for C = 3).
    covariance : bool or None
        Also the components' Allan covariance (:attr:`AllanDeviation.cov`): the pair
        means ``(y_a + y_b) / 2`` are accumulated as further columns. None (default):
        for 2 to :data:`COVARIANCE_MAX_COMPONENTS` components.

    Notes
    -----
    Short factors (``2 m <= 2^15``) are summed as the chunks arrive, from a ring
    buffer of the last ``2^16 + 2^16`` phase points that stays in cache; longer ones
    need points far back and are summed by :meth:`result` from the stored phase, with
    the compiled, parallel kernel of :func:`oadev` (in memory) or in blocks of 2^18
    rows read from the file. The phase reference is the mean of the first 4096
    samples, as in :func:`oadev`, so the two agree to rounding (1e-14 relative); the
    power-of-two scale of each column comes from the samples held back for it (at
    least the first 4096), so a run whose later samples grow by more than ~1e150
    times overflows and is refused by :meth:`result` (``y``).
    Memory: the ring (3 MB for C = 3), the stored phase up to ``ram_bytes``, and 3
    blocks (18 MB) while the file is read.

    Examples
    --------
    >>> y = np.random.default_rng(1).standard_normal((10000, 3))
    >>> acc = StreamingAllan(1.0, len(y), n_components=3)
    >>> for part in np.array_split(y, 7):
    ...     acc.update(part)
    >>> np.allclose(acc.result().dev, oadev(y, 1.0).dev, rtol=1e-12)
    True
    """

    _BLOCK = 1 << 18
    _PIECE = 1 << 16
    _SHORT = 1 << 15  # factors with 2 m <= _SHORT are summed from the ring
    RAM_BYTES = 512e6  #: the default of ``ram_bytes``

    def __init__(self, tau0, n, taus="octave", n_components=3, ram_bytes=RAM_BYTES, spill_dir=None,
                 phase_buffer=None, covariance=None):
        self.tau0 = as_positive(tau0, "tau0", "s")
        self.n = as_int(n, "n", minimum=1, maximum=_MAX_PHASE - 1)
        self.n_out = as_int(n_components, "n_components", minimum=1, maximum=1 << 40)
        self.covariance = _want_covariance(covariance, self.n_out)
        if self.covariance and self.n_out > 1000:
            raise ValueError(f"covariance: the covariance of {self.n_out} components takes "
                             f"{self.n_out * (self.n_out + 1) // 2} columns; give covariance=False")
        self.C = self.n_out * (self.n_out + 1) // 2 if self.covariance else self.n_out
        self.ms = _factors(self.n, self.tau0, taus, "n")
        ram_bytes = as_positive(ram_bytes, "ram_bytes", "bytes")
        if spill_dir is not None:
            if not isinstance(spill_dir, (str, os.PathLike)):
                raise TypeError(f"spill_dir: expected a directory path, got {type(spill_dir).__name__} "
                                f"{spill_dir!r:.60}")
            if not os.path.isdir(spill_dir):
                raise ValueError(f"spill_dir: {os.fspath(spill_dir)!r} is not a directory")
        buf = phase_buffer
        if buf is not None:
            if not isinstance(buf, np.ndarray):
                raise TypeError(f"phase_buffer: expected a float64 ndarray, got {type(buf).__name__}")
            if buf.dtype != np.float64 or buf.ndim != 2 or buf.shape[0] != self.C or buf.shape[1] < self.n + 1 \
                    or not buf.flags.writeable:
                raise ValueError(f"phase_buffer: expected a writeable float64 array of shape ({self.C}, >= "
                                 f"{self.n + 1}), got {buf.dtype} {buf.shape}")
        short = 2 * self.ms <= self._SHORT
        self._ms_ring, self._ms_long = self.ms[short], self.ms[~short]
        self._L = int(min(self._SHORT + self._PIECE, self.n + 1))
        check_memory(8.0 * self.C * (self._L + len(self.ms) + 2), "n_components",
                     f"the ring buffer of {self.C} components")
        self._ring = np.zeros((self.C, self._L))
        self._S_ring = np.zeros((len(self._ms_ring), self.C))
        self._j = 1  # next phase index to write (x_0 = 0 is in the ring)
        self._last = np.zeros(self.C)  # phase of the last point written
        self._ref = None
        self._scale = self._exp = None  # power of two per column (from the first samples; see oadev)
        self._first = []
        self._phase = self._file = None
        if self._ms_long.size:
            where = _check_phase_room(self.n, self.C, self.ms, ram_bytes, spill_dir, buf, "n")
            if buf is not None:
                self._phase = buf[:, : self.n + 1]
                self._phase[:, 0] = 0.0
            elif where is None:
                self._phase = np.zeros((self.C, self.n + 1))
            else:
                fd, self._path = tempfile.mkstemp(prefix="errbudget-allan-", suffix=".f64", dir=spill_dir)
                self._file = os.fdopen(fd, "w+b")
                self._file.write(np.zeros(self.C).tobytes())

    @property
    def count(self):
        """Rate samples received so far."""
        return self._j - 1

    def update(self, y):
        """Add the next chunk of rate samples.

        Parameters
        ----------
        y : array_like, shape (c, C) or (c,)
            Rate samples in time order (one column per component), e.g. rad/s.
        """
        y = _as_series(y)
        if y.shape[1] != self.n_out:
            raise ValueError(f"y: expected {self.n_out} columns, got shape {y.shape}")
        if self.covariance:
            y = _augment(y)
        if self.count + sum(len(a) for a in self._first) + len(y) > self.n:
            raise ValueError(f"y: more samples than the n = {self.n} announced")
        if not len(y):
            return
        if self._ref is None:
            # the reference needs the first samples; hold chunks back until there are enough
            self._first.append(y.copy())
            if sum(len(a) for a in self._first) < min(_REF_SAMPLES, self.n):
                return
            y = self._start()
        for a in range(0, len(y), self._PIECE):
            self._add(y[a:a + self._PIECE])

    def _start(self):
        """The scale and the reference from the chunks held back; returns them stacked."""
        y = np.vstack(self._first)
        self._first = []
        self._scale, self._exp = _column_scale(y)
        self._ref = (y[:_REF_SAMPLES] * self._scale).mean(axis=0)
        return y

    def _add(self, y):
        j0, npts = self._j, len(y)
        if self._phase is not None:
            out = self._phase[:, j0:j0 + npts]  # written in place
        else:
            out = np.empty((self.C, npts))
        _stream_phase(y, self._ref, self._scale, self._last, self._ring, j0, out)
        _ring_update(self._ring, j0, npts, self._ms_ring, self._S_ring)
        if self._file is not None:
            self._file.write(np.ascontiguousarray(out.T).tobytes())
        self._j += npts

    def result(self):
        """The Allan deviation of everything received; all n samples must have arrived.

        Returns
        -------
        AllanDeviation
        """
        if self._first:  # fewer samples than the reference window: flush them
            self._add(self._start())
        if self.count != self.n:
            raise ValueError(f"n: announced {self.n} samples, received {self.count}")
        S = np.zeros((len(self.ms), self.C))
        S[: len(self._ms_ring)] = self._S_ring  # ms is sorted: the short factors come first
        long_rows = slice(len(self._ms_ring), len(self.ms))
        if self._phase is not None:
            part = np.zeros((len(self._ms_long), self.C))
            _d2_sums(self._phase, self._ms_long, part)
            S[long_rows] = part
        elif self._file is not None:
            self._file.flush()
            npts, row = self.n + 1, 8 * self.C
            for k, m in enumerate(self._ms_long, start=len(self._ms_ring)):
                for a in range(2 * m, npts, self._BLOCK):
                    b = min(a + self._BLOCK, npts)
                    blk = [np.fromfile(self._path, dtype=np.float64, count=(b - a) * self.C,
                                       offset=(a - s) * row).reshape(b - a, self.C).T.copy() for s in (2 * m, m, 0)]
                    for c in range(self.C):
                        S[k, c] += _sq2(blk[0][c], blk[1][c], blk[2][c])
        out = _result(S, self.ms, self.n, self.tau0, self._exp)
        return _split_covariance(out, self.n_out) if self.covariance else out

    def close(self):
        """Release the stored phase and remove the temporary file, if any."""
        self._phase = None
        if self._file is not None:
            self._file.close()
            os.unlink(self._path)
            self._file = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass
