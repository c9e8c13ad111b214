"""Datasheet figures of a gyro from its Allan deviation or its error series.

Power-law model of the Allan variance of a rate (IEEE Std 952-1997, Annex C; NIST
SP 1065 Table 4):

.. math::

    \\sigma^2(\\tau) = \\frac{N^2}{\\tau} + \\frac{R^2 \\tau^2}{2} + \\dots

with ``N`` the angle random walk (white rate noise, rad/s/sqrt(Hz) = rad/sqrt(s)) and
``R`` a linear drift of the rate (rad/s^2; ``R * DAY`` in rad/s/day). Each figure
states its method:

- :func:`angle_random_walk`: ``N = sigma(tau) sqrt(tau)`` averaged (weights: the
  equivalent degrees of freedom) over the white region, the points from the
  shortest tau whose local log-log slope stays within 0.25 of -1/2.
- :func:`bias_instability`: the minimum of the curve and its tau (also the IEEE
  flicker coefficient ``B = sigma_min / 0.664``).
- :func:`drift_from_allan`: a weighted least-squares fit of
  ``sigma^2 - N^2/tau = R^2 tau^2 / 2`` over the ramp region, the points at and beyond
  the minimum (weights ``edf / (2 sigma^4)``, the inverse variance of each
  ``sigma^2``; the white part is removed with the N found above).
- :class:`LineFit` / :func:`drift_from_fit`: the slope of a straight-line least-squares
  fit of the error against time, streamed, with its standard error for white noise.

A curve that is zero (a noiseless run) gives zero figures, not NaN: N = 0 when the
first point is 0, R = 0 when the ramp region is 0. The sums are taken on scaled
values (powers of two: exact), so series near the float range neither overflow nor
underflow.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_int, as_nonnegative, check_memory
from .allan.confidence import AllanDeviation
from .allan.core import check_component, pow2_exponent
from ..model.sources import DAY

__all__ = ["Datasheet", "LineFit", "StabilityRun", "angle_random_walk", "bias_instability", "datasheet",
           "drift_from_allan", "drift_from_fit", "stability_run"]


def _curve(adev, which):
    if not isinstance(adev, AllanDeviation):
        raise InputTypeError("adev", f"expected an AllanDeviation, got {type(adev).__name__}")
    which = check_component(which, np.shape(adev.dev)[1])
    dev = adev.total if which == "total" else adev.dev[:, which]
    return np.asarray(adev.tau, dtype=float), dev, np.asarray(adev.edf(0, which=which), dtype=float)


def _finite(value, what):
    if not np.all(np.isfinite(value)):
        raise InputError("adev", f"{what} exceeds the float64 range")
    return value


def angle_random_walk(adev, which="total"):
    """White-noise level N (angle random walk) from the -1/2 region of the curve.

    Parameters
    ----------
    adev : AllanDeviation
    which : 'total' or int
        The total deviation or one component (0 .. C - 1).

    Returns
    -------
    N : float
        rad/s/sqrt(Hz) (= rad/sqrt(s)) for a curve in rad/s; 0 when the curve's first
        point is 0 (no white noise at all).
    taus : (float, float)
        First and last tau of the region used, s.
    """
    tau, dev, edf = _curve(adev, which)
    if not dev[0] > 0:
        return 0.0, (float(tau[0]), float(tau[0]))
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero point ends the region (its slope is -inf)
        logd = np.log(dev)
        slope = np.diff(logd) / np.diff(np.log(tau))
    k = 1
    while k <= len(slope) and abs(slope[k - 1] + 0.5) <= 0.25:
        k += 1
    w = edf[:k]
    N = _finite(float(np.exp(np.sum(w * (logd[:k] + 0.5 * np.log(tau[:k]))) / np.sum(w))), "the white-noise level")
    return N, (float(tau[0]), float(tau[k - 1]))


def bias_instability(adev, which="total"):
    """The minimum of the Allan curve and where it is.

    Parameters
    ----------
    adev : AllanDeviation
    which : 'total' or int
        The total deviation or one component (0 .. C - 1).

    Returns
    -------
    sigma_min : float
        Unit of the curve (rad/s).
    tau_min : float
        s.
    B : float
        IEEE Std 952 bias-instability coefficient ``sigma_min / sqrt(2 ln 2 / pi)``
        (= ``sigma_min / 0.664``), rad/s.
    """
    tau, dev, _ = _curve(adev, which)
    k = int(np.argmin(dev))
    return float(dev[k]), float(tau[k]), float(dev[k] / np.sqrt(2 * np.log(2) / np.pi))


def drift_from_allan(adev, which="total", arw=None):
    """Rate drift from the ramp region of the curve (at and beyond its minimum).

    Parameters
    ----------
    adev : AllanDeviation
    which : 'total' or int
        The total deviation or one component (0 .. C - 1).
    arw : float, optional
        White-noise level to remove, rad/s/sqrt(Hz) (>= 0; default
        :func:`angle_random_walk`).

    Returns
    -------
    R : float
        Drift, rad/s^2 (0 when the ramp region shows none, or is 0); times DAY for
        rad/s/day.
    R_err : float
        Its standard error from the fit's weights, rad/s^2 (the points are treated
        as independent with the chi-squared variance of their edf; a point of
        variance 0 is given the weight of a variance ``1e-16`` times the region's
        largest, so that it cannot make the weights infinite).
    taus : (float, float)
        The region used, s.

    Notes
    -----
    The fit runs on ``sigma / max sigma`` and ``tau / tau_min`` (the result scaled
    back), so a curve near the float range neither overflows nor underflows.
    """
    tau, dev, edf = _curve(adev, which)
    N = angle_random_walk(adev, which)[0] if arw is None else as_nonnegative(arw, "arw", "rad/s/sqrt(Hz)")
    k = int(np.argmin(dev))
    t, d, e = tau[k:], dev[k:], edf[k:]
    region = (float(t[0]), float(t[-1]))
    dmax = float(d.max())
    if not dmax > 0:
        return 0.0, 0.0, region
    # in units of dmax and t[0]: sigma^2 = h tau^2 becomes s2 = h_n u^2 with h = h_n dmax^2 / t0^2
    u = t / t[0]
    s2 = (d / dmax) ** 2
    with np.errstate(over="ignore"):  # an arw beyond the curve removes it all (R = 0)
        white = ((N / dmax) / np.sqrt(t[0])) ** 2 / u
    resid = s2 - white
    w = e / (2 * np.maximum(s2, 1e-16) ** 2)
    h = np.sum(w * u**2 * resid) / np.sum(w * u**4)
    h_err = 1.0 / np.sqrt(np.sum(w * u**4))
    unit = dmax / t[0]
    R = float(np.sqrt(2 * max(h, 0.0)))
    R_err = float(h_err / R) if R > 0 else float(np.sqrt(2 * h_err))
    return _finite(R * unit, "the drift"), _finite(R_err * unit, "the drift's error"), region


@njit(cache=True, nogil=True)
def _fit_sums(t, e, t0, ts, es, sums, se, ste, see):
    """Add sum u, sum u^2 (sums[0:2]), sum v, sum u v, sum v^2 for u = (t - t0) ts, v = e es
    (ts, es powers of two: exact scaling); also the sum of ||v|| (sums[2])."""
    t0s = t0 * ts
    for i in range(t.shape[0]):
        u = t[i] * ts - t0s
        sums[0] += u
        sums[1] += u * u
        nrm = 0.0
        for c in range(e.shape[1]):
            v = e[i, c] * es
            se[c] += v
            ste[c] += u * v
            see[c] += v * v
            nrm += v * v
        sums[2] += np.sqrt(nrm)


class LineFit:
    """Streaming straight-line least squares ``e(t) = a + b t`` per component.

    Feed chunks with :meth:`update`; :meth:`slope` gives ``b`` and its standard error
    (for white residuals). Sums are taken about the first time given, for precision,
    on times and errors scaled by powers of two fixed by the first chunk (exact; no
    overflow for values near the float range); :attr:`mean_norm` is the mean of
    ``||e||`` over the samples.

    Parameters
    ----------
    n_components : int
        C (>= 1), the columns of the error fed in.
    """

    def __init__(self, n_components=3):
        self.C = as_int(n_components, "n_components", minimum=1, maximum=1 << 40)
        check_memory(8.0 * 3 * self.C, "n_components", f"the sums of {self.C} components")
        self._t0 = None
        self._te = self._ee = 0  # exponents of the scales 2^-te (times) and 2^-ee (errors)
        self._n = 0
        self._sums = np.zeros(3)  # sum u, sum u^2, sum ||e||
        self._se = np.zeros(self.C)
        self._ste = np.zeros(self.C)
        self._see = np.zeros(self.C)

    def update(self, t, e):
        """Add samples, in time order.

        Parameters
        ----------
        t : array_like, shape (n,)
            s.
        e : array_like, shape (n, C) (or (n,) for C = 1)
            The error at those times (e.g. rad/s).
        """
        t = np.ascontiguousarray(as_array(t, "t", ndim=1))
        e = as_array(e, "e", ndim=(1, 2))
        if e.ndim == 1 and self.C == 1:
            e = e[:, None]
        if e.shape != (len(t), self.C):
            raise InputError("e", f"expected shape ({len(t)}, {self.C}) (a row per time, a column per component), "
                             f"got {e.shape}")
        if not len(t):
            return
        if self._t0 is None:
            self._t0 = float(t[0])
            self._te = int(pow2_exponent(np.max(np.abs(t))))
            self._ee = int(pow2_exponent(np.max(np.abs(e))))
        self._n += len(t)
        _fit_sums(t, e, self._t0, np.ldexp(1.0, -self._te), np.ldexp(1.0, -self._ee), self._sums, self._se,
                  self._ste, self._see)

    @property
    def mean_norm(self):
        """Mean of ``||e||`` over the samples given."""
        return float(np.ldexp(self._sums[2] / max(self._n, 1), self._ee))

    def slope(self):
        """Slope ``b`` (unit of e per s) and its standard error, each shape (C,).

        Returns
        -------
        b, b_err : ndarray, shape (C,)

        Raises
        ------
        ValueError
            ``t``: fewer than 3 samples, fewer than two distinct times, or times (or
            errors) that grew beyond the float range after the first chunk.
        """
        return self._slope("t")

    def _slope(self, name):
        """:meth:`slope`, its errors naming ``name`` (``'t'``, or ``'fit'`` for :func:`datasheet`)."""
        n = self._n
        if n < 3:
            raise InputError(name, f"a straight-line fit needs at least 3 samples, got {n}")
        overflow = InputError(name, "the fit's sums overflow float64 (times or errors grew by more than 1e150 "
                              "times the "
                              "scale of the first chunk)")
        if not all(np.all(np.isfinite(v)) for v in (self._sums, self._se, self._ste, self._see)):
            raise overflow
        st, stt = self._sums[0], self._sums[1]
        with np.errstate(over="ignore", invalid="ignore"):
            sxx = stt - st**2 / n
            if not sxx > 0:
                raise InputError(name, "expected at least two distinct times (a slope needs a spread of t)")
            b = (self._ste - st * self._se / n) / sxx
            a = (self._se - b * st) / n
            sse = self._see - 2 * a * self._se - 2 * b * self._ste + n * a**2 + 2 * a * b * st + b**2 * stt
            b_err = np.sqrt(np.maximum(sse, 0.0) / (n - 2) / sxx)
            b, b_err = np.ldexp(b, self._ee - self._te), np.ldexp(b_err, self._ee - self._te)  # b = b_s 2^(ee - te)
        if not (np.all(np.isfinite(b)) and np.all(np.isfinite(b_err))):
            raise overflow
        return b, b_err


def drift_from_fit(t, error):
    """Slope of a straight-line fit of the error against time.

    Parameters
    ----------
    t : array_like, shape (n,)
        s.
    error : array_like, shape (n, C) or (n,)
        ``omega_hat - omega``, rad/s.

    Returns
    -------
    b : ndarray, shape (C,)
        rad/s^2 per component (times DAY for rad/s/day).
    b_err : ndarray, shape (C,)
        Standard errors for white residuals.

    Raises
    ------
    ValueError
        ``t``: fewer than 3 samples or fewer than two distinct times; ``error``: not
        one row per time, or no column.
    """
    t = as_array(t, "t", ndim=1)
    e = as_array(error, "error", ndim=(1, 2))
    e = e[:, None] if e.ndim == 1 else e
    if len(e) != len(t) or e.shape[1] == 0:
        raise InputError("error", f"expected shape ({len(t)}, C) or ({len(t)},) (a row per time), got {e.shape}")
    fit = LineFit(e.shape[1])
    fit.update(t, e)
    return fit.slope()


@dataclass
class Datasheet:
    """The datasheet figures of one run (total deviation unless stated).

    Attributes
    ----------
    arw : float
        Angle random walk N, rad/s/sqrt(Hz).
    arw_taus : (float, float)
        Region of the -1/2 slope used, s.
    sigma_min : float
        Minimum of the total Allan deviation, rad/s.
    tau_min : float
        Its tau, s.
    drift_allan_per_day : float
        Drift from the ramp region, rad/s/day.
    drift_allan_err_per_day : float
        Its standard error, rad/s/day.
    drift_fit_per_day : float or None
        Norm of the straight-line slope vector, rad/s/day (if a fit was given).
    drift_fit_err_per_day : float or None
        Its standard error (largest component's), rad/s/day.
    """

    arw: float
    arw_taus: tuple
    sigma_min: float
    tau_min: float
    drift_allan_per_day: float
    drift_allan_err_per_day: float
    drift_fit_per_day: float | None = None
    drift_fit_err_per_day: float | None = None


def datasheet(adev, fit=None):
    """All figures of :class:`Datasheet` from an Allan curve (and a :class:`LineFit`).

    Parameters
    ----------
    adev : AllanDeviation
        Of the error ``omega_hat - omega`` (or of omega_hat), rad/s.
    fit : LineFit or tuple (b, b_err), optional
        Straight-line fit of the same error: a :class:`LineFit`, or the slopes and
        their standard errors (each shape (C,), rad/s^2).

    Returns
    -------
    Datasheet
    """
    if not isinstance(adev, AllanDeviation):
        raise InputTypeError("adev", f"expected an AllanDeviation, got {type(adev).__name__}")
    if fit is not None:  # checked before the Allan figures are worked out
        if isinstance(fit, LineFit):
            b, be = fit._slope("fit")
        elif isinstance(fit, (tuple, list)) and len(fit) == 2:
            b, be = as_array(fit[0], "fit", ndim=1), as_array(fit[1], "fit", ndim=1)
            if b.shape != be.shape or b.size == 0:
                raise InputError("fit", f"expected (b, b_err) of equal shape (C,), got {b.shape} and {be.shape}")
        else:
            raise InputTypeError("fit", f"expected a LineFit or a tuple (b, b_err), got {type(fit).__name__}")
    N, ntaus = angle_random_walk(adev)
    smin, tmin, _ = bias_instability(adev)
    R, R_err, _ = drift_from_allan(adev, arw=N)
    df = dfe = None
    if fit is not None:
        df = float(np.hypot.reduce(b) * DAY)
        dfe = float(np.max(np.abs(be)) * DAY)
    return Datasheet(N, ntaus, smin, tmin, R * DAY, R_err * DAY, df, dfe)


_SIMULATE_KW = ("estimator", "prior", "seed", "chunk", "prior0")  #: what stability_run passes to iter_simulate


@dataclass
class StabilityRun:
    """The long-term stability of one simulated run (nothing per sample is kept).

    Attributes
    ----------
    adev : AllanDeviation
        Of the error ``omega_hat - omega``, rad/s.
    fit : LineFit
        Straight-line fit of the same error against time.
    sheet : Datasheet
        Figures from both.
    mean_error_norm : float
        Mean ``||omega_hat - omega||`` over the run, rad/s.
    sign_flips : int
        Samples with ``omega_hat . omega < 0``.
    samples : int
    """

    adev: AllanDeviation
    fit: LineFit
    sheet: Datasheet
    mean_error_norm: float
    sign_flips: int = 0
    samples: int = 0


def stability_run(array, motion, errors, duration, dt, taus="octave", progress=False, phase_buffer=None,
                  **simulate_kw):
    """Simulate a run and reduce it on the fly to its Allan deviation and drift fit.

    The error ``omega_hat - omega`` of each chunk of :func:`errbudget.iter_simulate`
    feeds a :class:`errbudget.allan.StreamingAllan` and a :class:`LineFit`, so memory
    stays bounded whatever the duration (T = 2e7 s, 8e7 samples, fits in well under
    2 GB; see benchmarks/bench_stability.py).

    Parameters
    ----------
    array, motion, errors, duration, dt
        As for :func:`errbudget.simulate` (s for duration and dt).
    taus : {'octave', 'decade'} or array_like
        Averaging times of the Allan deviation.
    progress : callable or False
        Called as ``progress(k)`` after each chunk of k samples (a bar's ``update``,
        e.g. ``tqdm(total=n).update``, fits); False (default): not called.
    phase_buffer : ndarray, shape (3, >= n + 1), optional
        Memory for the Allan deviation's phase, reused across runs
        (:class:`errbudget.allan.StreamingAllan`; one row per component of omega).
    **simulate_kw
        ``estimator``, ``prior``, ``seed``, ``chunk``, ``prior0`` (any other keyword is
        a TypeError naming it).

    Returns
    -------
    StabilityRun
    """
    from .allan.deviation import averaging_factors
    from .allan.streaming import StreamingAllan, check_phase_room
    from .simulation import iter_simulate

    if progress is not False and not callable(progress):
        raise InputTypeError("progress", "expected a callable (called with each chunk's sample count) or False, got "
                        f"{type(progress).__name__} {progress!r:.60}")
    for key in simulate_kw:
        if key not in _SIMULATE_KW:
            raise InputTypeError(key, f"not a keyword of stability_run (it passes {', '.join(_SIMULATE_KW)} to "
                            "errbudget.iter_simulate)")
    chunks = iter_simulate(array, motion, errors, duration, dt, **simulate_kw)  # checks duration and dt
    n = int(round(duration / dt))
    if n < 3:
        raise InputError("duration", f"{n} sample{'s' if n != 1 else ''} of dt = {dt:g} s; an Allan deviation needs at "
                         f"least 3 (duration >= 3 dt)")
    if n >= 1 << 53:
        raise InputError("duration", f"{n} samples of dt = {dt:g} s; an Allan deviation takes fewer than 2**53")
    check_phase_room(n, 3, averaging_factors(n, dt, taus), StreamingAllan.RAM_BYTES, None, phase_buffer, "duration")
    acc = StreamingAllan(dt, n, taus=taus, n_components=3, phase_buffer=phase_buffer)
    fit = LineFit(3)
    flips = 0
    try:
        for ch in chunks:
            flips += int(np.count_nonzero(np.einsum("ij,ij->i", ch.omega_hat, ch.omega) < 0))
            e = np.subtract(ch.omega_hat, ch.omega, out=ch.omega_hat)  # the chunk is ours
            acc.update(e)
            fit.update(ch.t, e)
            if progress is not False:
                progress(len(e))
        adev = acc.result()
    finally:
        acc.close()
    return StabilityRun(adev, fit, datasheet(adev, fit), fit.mean_norm, flips, n)
