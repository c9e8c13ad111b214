"""Overlapping Allan deviation of a whole rate series (:func:`oadev`), also in allantools' call form.

For a rate series ``y_0 .. y_{N-1}`` sampled every ``tau0`` (what allantools calls
``data_type="freq"``; here omega in rad/s) the phase is ``x_0 = 0``,
``x_j = tau0 sum_{i<j} (y_i - ref)`` (``N + 1`` points; removing a constant ``ref``
changes nothing but rounding) and the overlapping Allan deviation at
``tau = m tau0`` is (NIST SP 1065, Eq. 11)

.. math::

    \\sigma^2(\\tau) = \\frac{1}{2 \\tau^2 (N + 1 - 2m)}
        \\sum_{j=2m}^{N} (x_j - 2 x_{j-m} + x_{j-2m})^2 .

Averaging factors ``m`` follow allantools' ``tau_generator`` (:func:`averaging_factors`).
The sums are taken on ``y 2^-e`` (one power of two per column) and the phase in units
of ``tau0``, so that a series of 1e300 or 1e-300 neither overflows nor underflows
(:mod:`errbudget.analysis.allan.core`).
"""
from __future__ import annotations

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_array, as_choice, as_int, as_positive, check_memory
from .confidence import AllanDeviation
from .core import MAX_PHASE, MIN_SAMPLES, REF_SAMPLES, as_series, check_flag, column_scale, d2_sums, scaled_deviations

__all__ = ["COVARIANCE_MAX_COMPONENTS", "augment_pairs", "averaging_factors", "oadev", "record_from_sums", "run_factors",
           "split_covariance", "want_covariance"]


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
    n = as_int(n, "n", minimum=1, maximum=MAX_PHASE - 1)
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
            raise InputError("taus", f"expected 'octave', 'decade' or an array of times in s, got {taus!r}")
    else:
        t = as_array(taus, "taus", ndim=1)
        if t.size == 0:
            raise InputError("taus", "expected at least one averaging time, got an empty array")
        if np.any(t <= 0):
            raise InputError("taus", "averaging times must be > 0 s")
        with np.errstate(over="ignore"):  # a ratio beyond the float range is a factor beyond the run
            m = np.round(t / tau0)
    m = m[(m > 0) & (m < n_phase)]
    m = np.unique(m).astype(np.int64)
    m = m[n_phase - 2 * m > 1]
    with np.errstate(over="ignore"):
        top = np.float64(m[-1]) * tau0 if m.size else 0.0
    if not np.isfinite(top):
        raise InputError("tau0", f"the averaging times m tau0 overflow float64 (tau0 = {tau0:g} s, m up to {m[-1]})")
    return m


def run_factors(n, tau0, taus, name):
    """The averaging factors of a run of n samples (:func:`averaging_factors`); none is refused.

    Parameters
    ----------
    n : int
        Rate samples of the run.
    tau0 : float
        Sample interval, s.
    taus : {'octave', 'decade'} or array_like of float
        As :func:`averaging_factors`.
    name : str
        The parameter that gave ``n``, named when there are too few samples.

    Returns
    -------
    ndarray of int64, shape (k,)
        k >= 1.

    Raises
    ------
    ValueError
        ``name``: fewer than 3 samples; ``taus``: no averaging time fits the run.
    """
    ms = averaging_factors(n, tau0, taus)
    if ms.size == 0:
        if n < MIN_SAMPLES:
            raise InputError(name, f"expected at least {MIN_SAMPLES} samples for an Allan deviation, got {n} "
                             "(too few)")
        raise InputError("taus", f"no averaging time fits a run of {n} samples of {tau0:g} s (each needs "
                         f"tau0 <= tau < {n / 2 * tau0:g} s, to have 2 second differences)")
    return ms


#: ``covariance=None`` computes the Allan covariance for series of 2 to this many components (omega's 3; the
#: pair means grow as C^2)
COVARIANCE_MAX_COMPONENTS = 4


def want_covariance(covariance, C):
    """Whether the Allan covariance of C components is computed.

    Parameters
    ----------
    covariance : bool or None
        As :func:`oadev`'s (None: for 2 to :data:`COVARIANCE_MAX_COMPONENTS` components).
    C : int
        Components of the series.

    Returns
    -------
    bool
    """
    if covariance is None:
        return 2 <= C <= COVARIANCE_MAX_COMPONENTS
    return check_flag(covariance, "covariance") and C > 1


def _pairs(C):
    """The pairs (a, b), a < b, of C columns, in order."""
    return [(a, b) for a in range(C) for b in range(a + 1, C)]


def augment_pairs(y):
    """A series with the pair means of its columns appended (for the Allan covariance).

    Parameters
    ----------
    y : ndarray, shape (N, C)
        The series.

    Returns
    -------
    ndarray, shape (N, C + C (C - 1) / 2)
        ``y``, then ``(y_a + y_b) / 2`` (no overflow) for each pair a < b in order
        (``y`` itself for C = 1).
    """
    C = y.shape[1]
    if C < 2:
        return y
    return np.hstack([y] + [(0.5 * y[:, a] + 0.5 * y[:, b])[:, None] for a, b in _pairs(C)])


def split_covariance(adev, C):
    """The curve of the first C columns of an augmented series (:func:`augment_pairs`), with their correlation.

    The Allan covariance comes from the pair means' variances,
    ``cov_ab = (4 avar((y_a + y_b) / 2) - avar(y_a) - avar(y_b)) / 2`` (on a power-of-two
    scale per point).

    Parameters
    ----------
    adev : AllanDeviation
        The curve of the augmented series, ``C + C (C - 1) / 2`` columns.
    C : int
        Components of the original series.

    Returns
    -------
    AllanDeviation
        With ``corr`` set, shape (k, C, C).
    """
    dev = np.asarray(adev.dev, dtype=float)
    var = scaled_deviations(dev) ** 2  # one scale per point for all columns: the ratios are exact
    corr = np.zeros((len(dev), C, C))
    sd = np.sqrt(var[:, :C])
    for c in range(C):
        corr[:, c, c] = np.where(sd[:, c] > 0, 1.0, 0.0)
    for k, (a, b) in enumerate(_pairs(C)):
        cab = 0.5 * (4.0 * var[:, C + k] - var[:, a] - var[:, b])
        den = sd[:, a] * sd[:, b]
        corr[:, a, b] = corr[:, b, a] = np.clip(np.where(den > 0, cab / np.where(den > 0, den, 1.0), 0.0), -1, 1)
    return AllanDeviation(adev.tau, adev.m, adev.n_terms, adev.n_phase, dev[:, :C].copy(), corr)


def _phase(y, scale):
    """Phase points of a rate series in units of tau0, of ``y scale`` (``scale`` a power of two per
    column), shape (C, N + 1); reference = mean of the first samples."""
    ys = y * scale
    ys -= ys[:REF_SAMPLES].mean(axis=0)
    x = np.empty((len(y) + 1, y.shape[1]))
    x[0] = 0.0
    np.cumsum(ys, axis=0, out=x[1:])
    return np.ascontiguousarray(x.T)


def record_from_sums(S, ms, n, tau0, exponent):
    """The Allan deviation curve from the sums of squared second differences of the phase.

    Parameters
    ----------
    S : ndarray, shape (k, C)
        The sums per factor and column, of the phase in units of tau0 scaled by
        ``2^-exponent`` per column.
    ms : ndarray of int64, shape (k,)
        The averaging factors.
    n : int
        Rate samples N.
    tau0 : float
        Sample interval, s.
    exponent : ndarray of int64, shape (C,)
        The power of two of each column (:func:`~errbudget.analysis.allan.core.column_scale`).

    Returns
    -------
    AllanDeviation

    Raises
    ------
    ValueError
        ``y``: a deviation beyond the float range.
    """
    n_terms = (n + 1) - 2 * ms
    with np.errstate(over="ignore", invalid="ignore"):  # refused just below
        dev = np.ldexp(np.sqrt(S / (2.0 * n_terms[:, None])) / ms[:, None], exponent[None, :])
    if not np.all(np.isfinite(dev)):
        raise InputError("y", "the Allan deviation exceeds the float64 range (a series near 1e308, or one that "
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
      ``(taus, dev, err, n)`` with allantools' numbers (to rounding,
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
            raise InputTypeError("data", "give the series once, as the first argument or as data=, not both")
        y = data
    if y is None:
        raise InputTypeError("y", "missing the series (the first argument)")
    if rate is not None or data_type is not None:
        if tau0 is not None:
            raise InputTypeError("rate", "give either tau0 (s; this module's form, returns an AllanDeviation) or "
                                 "rate= (Hz) "
                            "and data_type= (allantools' form, returns (taus, dev, err, n)), not both")
        return _oadev_allantools(y, 1.0 if rate is None else rate, "phase" if data_type is None else data_type, taus)
    if tau0 is None:
        raise InputTypeError("tau0", "expected the sample interval in s (or rate= in Hz and data_type= for allantools' "
                        "call form)")
    if isinstance(taus, str) and taus in ("phase", "freq"):
        raise InputError("taus", f"{taus!r} is a data_type: allantools' form takes rate= (Hz) and data_type= by "
                         "keyword (the second positional argument here is tau0, s)")
    y = as_series(y)
    tau0 = as_positive(tau0, "tau0", "s")
    if len(y) < MIN_SAMPLES:
        raise InputError("y", f"expected at least {MIN_SAMPLES} samples for an Allan deviation, got {len(y)} "
                         "(too few)")
    ms = run_factors(len(y), tau0, taus, "y")
    C = y.shape[1]
    if want_covariance(covariance, C):
        check_memory(8.0 * len(y) * C * (C + 1), "covariance", f"the pair means of {C} components")
        return split_covariance(_oadev_columns(augment_pairs(y), tau0, ms), C)
    return _oadev_columns(y, tau0, ms)


def _oadev_columns(y, tau0, ms):
    scale, e = column_scale(y)
    S = np.zeros((len(ms), y.shape[1]))
    d2_sums(_phase(y, scale), ms, S)
    return record_from_sums(S, ms, len(y), tau0, e)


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
            raise InputError("taus", "expected None, 'octave', 'decade', 'all', 'log10' or an array of times in s, "
                             f"got {taus!r:.60}")
    else:
        t = as_array(taus, "taus", ndim=(0, 1)).reshape(-1)
        with np.errstate(over="ignore"):
            m = np.round(t * rate)
    m = np.unique(m[(m > 0) & (m < n_phase)]).astype(np.int64)
    m = m[n_phase - 2 * m > 1]
    if m.size == 0:
        raise InputError("taus", f"no averaging time fits {n_phase} phase points at {rate:g} Hz (each needs "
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
        raise InputError("data", f"expected at least one column (component), got shape {z.shape}")
    freq = data_type == "freq"
    n_phase = len(z) + 1 if freq else len(z)
    if n_phase < MIN_SAMPLES + 1:
        raise InputError("data", f"expected at least {MIN_SAMPLES} frequency samples or {MIN_SAMPLES + 1} phase "
                         f"points for an Allan deviation, got {len(z)} ({data_type}; too few)")
    if n_phase > MAX_PHASE:
        raise InputError("data", f"expected at most 2^53 phase points, got {n_phase}")
    ms = _allantools_factors(n_phase, rate, taus)
    scale, e = column_scale(z)
    if freq:  # phase in units of 1/rate (as this module's form)
        xT, unit = _phase(z, scale), 1.0
    else:  # the phase as given, on a power-of-two scale per column
        xT, unit = np.ascontiguousarray((z * scale).T), rate
    S = np.zeros((len(ms), z.shape[1]))
    d2_sums(xT, ms, S)
    n = (n_phase - 2 * ms).astype(float)
    with np.errstate(over="ignore", invalid="ignore"):  # refused just below
        dev = np.ldexp(np.sqrt(S / (2.0 * n[:, None])) / ms[:, None], e[None, :]) * unit
        err = dev / np.sqrt(n)[:, None]
    if not np.all(np.isfinite(dev)):
        raise InputError("data", "the Allan deviation exceeds the float64 range (a series near 1e308, or phase data "
                         "at a rate that takes it beyond)")
    if flat:
        dev, err = dev[:, 0], err[:, 0]
    return ms / rate, dev, err, n

