"""Equivalent degrees of freedom and chi-squared confidence intervals of Allan deviations.

Confidence intervals (:meth:`AllanDeviation.interval`) are the chi-squared intervals
of NIST SP 1065 Eq. 45 (allantools' ``confidence_interval``) with the equivalent
degrees of freedom (edf) for a stated noise type from :func:`edf_greenhall` (Greenhall
and Riley 2003, as Stable32; the default) or :func:`edf_simple` (SP 1065 Table 5). The
total's edf is its own, from the components' Allan covariance, Satterthwaite's for a
sum of independent components (:func:`edf_satterthwaite`), or, by name, one
component's (conservative when the components are correlated). How the two edf
methods compare, and the Monte-Carlo checks: :doc:`/theory/notes`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ..._validate import as_array, as_choice, as_float, as_int
from .core import MAX_PHASE, MIN_SAMPLES, check_alpha, check_component, check_factors, check_flag, pow2_exponent, \
    scaled_deviations

__all__ = ["EDF_METHOD", "ONE_SIGMA", "TOTAL_EDF", "TOTAL_EDFS", "AllanDeviation", "edf_greenhall", "edf_satterthwaite",
           "edf_simple"]

#: confidence level of one standard deviation, as allantools' ONE_SIGMA_CI
ONE_SIGMA = 0.682689492137
#: default ``method`` of :meth:`AllanDeviation.edf` and :meth:`AllanDeviation.interval`
EDF_METHOD = "greenhall"
#: default ``total_edf`` of the same: ``'auto'``, the total's own edf from the components' Allan covariance
#: when the curve has it (``'covariance'``), else one component's (``'one'``, conservative)
TOTAL_EDF = "auto"
#: the choices of ``total_edf``
TOTAL_EDFS = ("auto", "covariance", "independent", "one")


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

    The rows and :func:`edf_greenhall` differ most for flicker PM, where this row
    grows with N: prefer ``edf_greenhall`` there (the comparison, and a Monte Carlo
    of discrete 1/f phase noise: :doc:`/theory/notes`).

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
    N = float(as_int(n_phase, "n_phase", minimum=MIN_SAMPLES + 1, maximum=MAX_PHASE))
    m = check_factors(m).astype(float)
    if np.any(N - 2 * m < 2):
        raise InputError("m", "a factor needs at least 2 second differences (n_phase - 2 m >= 2; n_phase = "
                         f"{int(N)}), got m up to {int(m.max())}")
    alpha = check_alpha(alpha)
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
    figures equal allantools' ``edf_greenhall`` to rounding, and where allantools raises
    ``NotImplementedError`` (white PM with fewer than d + 1 strides,
    ``ceil(M / S) <= d``) this gives the paper's closed form.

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
    from it, where the simple formula is closer. The edf is large there (N / m
    points) and the interval narrow, so the difference matters little; at large m,
    where the edf is small, this algorithm is the more accurate. The figures of both:
    :doc:`/theory/notes`.
    """
    alpha = check_alpha(alpha, (2, 1, 0, -1, -2, -3, -4))
    try:
        d = as_int(d, "d", minimum=1, maximum=3)
    except ValueError:
        raise InputError("d", f"expected 1, 2 or 3 (the order of the difference), got {d!r}") from None
    if alpha + 2 * d <= 1:
        raise InputError("alpha", f"the variance of order d = {d} needs alpha + 2 d > 1 (it diverges for that "
                         f"noise), got alpha = {alpha}")
    N = as_int(n_phase, "n_phase", minimum=2, maximum=MAX_PHASE)
    overlapping = check_flag(overlapping, "overlapping")
    modified = check_flag(modified, "modified")
    m = check_factors(m)
    span = m * d + (m if modified else 1)  # L = m d + m / F, the filter's span
    if np.any(span > N):
        raise InputError("m", f"each factor needs one difference, n_phase >= m d + {'m' if modified else '1'} "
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
        e = pow2_exponent(np.max(np.abs(dev), axis=1)) if dev.size else np.zeros(len(dev), np.int64)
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
            raise InputError("total_edf", "'covariance' needs the Allan covariance (oadev/StreamingAllan with "
                             "covariance=True)")
        if which is not None:
            which = check_component(which, self.dev.shape[1])
        if method == "greenhall":
            edf = np.atleast_1d(edf_greenhall(check_alpha(alpha), 2, self.m, self.n_phase))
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
        ``total_edf='one'`` is the right (and conservative) choice.
        """
        from scipy.stats import chi2  # scipy.stats takes ~1 s to import: only when needed

        ci = as_float(ci, "ci")
        if not 0 < ci < 1:
            raise InputError("ci", f"expected a confidence level in (0, 1), got {ci!r}")
        which = check_component(which, self.dev.shape[1])
        dev = self.total if which == "total" else self.dev[:, which]
        edf = self.edf(alpha, method=method, which=which, total_edf=total_edf)
        lo = dev * np.sqrt(edf / chi2.ppf(0.5 + ci / 2, edf))  # dev outside the square root: no overflow
        hi = dev * np.sqrt(edf / chi2.ppf(0.5 - ci / 2, edf))
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise InputError("ci", f"the interval at ci = {ci:g} exceeds the float64 range (a curve near 1e308, or a "
                             "level too close to 1)")
        return lo, hi


def _eigen_factor(corr, dev):
    """``(sum lambda)^2 / sum lambda^2`` per point over the eigenvalues of the Allan covariance (from the
    correlation (k, C, C) and the deviations (k, C), on a power-of-two scale per point: scale-free): 1 for
    fully correlated components, C for independent ones of equal level."""
    d = scaled_deviations(dev)
    lam = np.clip(np.linalg.eigvalsh(corr * d[:, :, None] * d[:, None, :]), 0.0, None)
    s1, s2 = lam.sum(axis=1), (lam**2).sum(axis=1)
    return np.where(s2 > 0, s1**2 / np.where(s2 > 0, s2, 1.0), 1.0)


def _scaled_variances(dev):
    """``dev^2`` per point divided by a power of two per row (the Satterthwaite edf is scale-free):
    no overflow or underflow for deviations near the float range."""
    return scaled_deviations(dev) ** 2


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
        raise InputError("v", "expected variances >= 0")
    nu = as_array(edf, "edf", ndim=(1, 2))
    if nu.shape[0] != v.shape[0] or (nu.ndim == 2 and nu.shape != v.shape):
        raise InputError("edf", f"expected shape ({v.shape[0]},) or {v.shape}, got {nu.shape}")
    if np.any(nu <= 0):
        raise InputError("edf", "expected degrees of freedom > 0")
    nu = nu[:, None] if nu.ndim == 1 else nu
    nu = np.broadcast_to(nu, v.shape)
    mx = v.max(axis=1, keepdims=True) if v.size else np.zeros((len(v), 1))
    w = np.divide(v, mx, out=np.zeros_like(v), where=mx > 0)  # scale-free: no overflow
    den = np.sum(w * w / nu, axis=1)
    out = np.divide(np.sum(w, axis=1) ** 2, den, out=np.zeros(len(v)), where=den > 0)
    return np.where(den > 0, out, nu.max(axis=1) if v.size else out)


