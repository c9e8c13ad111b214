"""Motions: angular velocity and angular acceleration as functions of time.

A motion is evaluated at any times, in any order and in chunks, and always gives the
same numbers for the same times (its randomness is fixed when it is built), so that a
chunked simulation does not depend on the chunk size.

Every motion has ``sample(t) -> (omega, alpha)`` with ``t`` of shape (n,) in s and
``omega``, ``alpha`` of shape (n, 3) in rad/s and rad/s^2, body frame, and
``alpha = d omega / dt`` exactly (analytically, not by differences).

Magnitudes are refused at construction (ValueError naming the parameter) outside the
range where the simulator's arithmetic is exact to rounding: a non-zero ``|omega|``
must lie in ``[1e-100, 1e100]`` rad/s (:data:`OMEGA_RANGE`; ``W = omega omega^T - |omega|^2 I``
then stays within ``[1e-200, 1e200]`` 1/s^2, far from the overflow of ``|omega|^2`` at
1.3e154 rad/s and from its underflow below 1.5e-154 rad/s), and the scale of alpha
(``|omega| / timescale`` of :class:`RandomRotation`, the largest slope between the
samples of :class:`SampledTrajectory`) must not exceed ``1e100`` rad/s^2
(:data:`ALPHA_MAX`). Times are accepted up to ``|t| = 1e50`` s (:data:`TIME_MAX`,
far beyond any run; the phases of :class:`RandomRotation` and the cubes of the spline
of :class:`SampledTrajectory` stay finite), and the samples of a
:class:`SampledTrajectory` must be at least ``1e-50`` s apart.
"""
from __future__ import annotations

import copy
import functools
from importlib import resources

import numpy as np
from numba import njit

from ..errors import InputError, InputTypeError
from .._validate import as_array, as_float, as_int, as_nonnegative, as_positive, as_seed, as_vector, check_memory

__all__ = ["Motion", "ConstantRotation", "RandomRotation", "SampledTrajectory", "VibratingRotation", "paper_trajectory",
           "load_trajectory",
           "load_paper_omega", "TRAJECTORIES", "OMEGA_RANGE", "ALPHA_MAX", "MAX_MODES", "TIME_MAX"]

#: the accepted range of a non-zero ``|omega|``, rad/s (see the module docstring)
OMEGA_RANGE = (1e-100, 1e100)
#: the largest accepted scale of alpha, rad/s^2
ALPHA_MAX = 1e100
#: the most Fourier modes of a :class:`RandomRotation` (its cost per sample grows with them)
MAX_MODES = 100_000
#: the largest accepted |time| (and duration) of a motion, s
TIME_MAX = 1e50
_MIN_SPACING = 1e-50  # the closest samples of a SampledTrajectory, s


def _norms(v):
    """``|v|`` of each row of v (n, 3), without the overflow or underflow of ``v . v``."""
    v = np.asarray(v, dtype=float).reshape(-1, 3)
    m = np.abs(v).max(axis=1) if len(v) else np.zeros(0)
    safe = np.where(m > 0, m, 1.0)
    return m * np.sqrt(np.sum((v / safe[:, None]) ** 2, axis=1))


def _check_magnitude(value, name, what="|omega|"):
    """Refuse a non-zero magnitude (rad/s) outside :data:`OMEGA_RANGE`."""
    lo, hi = OMEGA_RANGE
    if value != 0 and not lo <= value <= hi:
        raise InputError(name, f"{what} = {value:.3g} rad/s is outside the accepted range [{lo:g}, {hi:g}] rad/s "
                         "(its square, in W, would underflow or overflow)")


def _rate(w):
    """``w`` checked as the ``|omega|`` of :meth:`Motion.at_rate` (rad/s, > 0, in :data:`OMEGA_RANGE`)."""
    w = as_positive(w, "w", "rad/s")
    _check_magnitude(w, "w")
    return w


class Motion:
    """Base class of motions.

    Subclasses implement :meth:`sample`. ``duration`` is the longest time the motion
    is defined for (``inf`` when unbounded), s.
    """

    duration: float = np.inf
    constant: bool = False

    def sample(self, t):  # pragma: no cover - interface
        """Angular velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        raise NotImplementedError

    def at_rate(self, w):
        """The same motion at ``|omega| = w``: its direction as a function of time kept, its magnitude set.

        Parameters
        ----------
        w : float
            rad/s, > 0 (in :data:`OMEGA_RANGE`).

        Returns
        -------
        Motion

        Raises
        ------
        ValueError
            ``w`` out of range; a motion without a rate to set (named ``motion``).
        """
        raise InputError("motion", f"{self!r} has no |omega| to set")

    def check_duration(self, duration):
        """Raise ValueError if the motion is not defined up to ``duration`` (or it exceeds :data:`TIME_MAX`).

        Parameters
        ----------
        duration : float
            s.
        """
        duration = as_float(duration, "duration", "s")
        if not duration <= TIME_MAX:
            raise InputError("duration", f"{duration:g} s is beyond the motions' range of times ({TIME_MAX:g} s)")
        if duration > self.duration * (1 + 1e-12):
            raise InputError(
                "duration", f"{duration:g} s is longer than the motion {self!r}, defined for {self.duration:g} s"
            )


class ConstantRotation(Motion):
    """Rotation at a constant angular velocity (alpha = 0).

    Parameters
    ----------
    omega : array_like, shape (3,)
        Angular velocity in the body frame, rad/s.

    Examples
    --------
    The paper's Fig. 3a motion, ``omega = w (1, 1, 1)/sqrt(3)``:

    >>> m = ConstantRotation.paper(5.0)
    >>> np.round(m.omega, 4)
    array([2.8868, 2.8868, 2.8868])
    """

    constant = True

    def __init__(self, omega):
        self.omega = as_vector(omega, "omega")
        _check_magnitude(float(_norms(self.omega)[0]), "omega")

    @classmethod
    def paper(cls, w):
        """``omega = w (1, 1, 1)/sqrt(3)``, the paper's Fig. 3a motion.

        Parameters
        ----------
        w : float
            |omega|, rad/s (>= 0).
        """
        w = as_nonnegative(w, "w", "rad/s")
        _check_magnitude(w, "w")
        return cls(w * np.ones(3) / np.sqrt(3))

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``, as read-only broadcast views (no copy).

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        n = len(t)
        return np.broadcast_to(self.omega, (n, 3)), np.broadcast_to(np.zeros(3), (n, 3))

    def at_rate(self, w):
        """``ConstantRotation(w u)``, ``u`` this rotation's axis (see :meth:`Motion.at_rate`).

        Parameters
        ----------
        w : float
            ``|omega|``, rad/s (> 0).

        Returns
        -------
        ConstantRotation
        """
        w = _rate(w)
        norm = float(_norms(self.omega)[0])
        if not norm > 0:
            raise InputError("motion", f"{self!r} is at rest; it has no axis to rotate about at {w:g} rad/s")
        return ConstantRotation(self.omega / norm * w)

    def __repr__(self):
        return f"ConstantRotation(omega={np.array2string(self.omega, precision=4)} rad/s)"


class VibratingRotation(Motion):
    """A constant rotation with an angular vibration about a fixed axis: ``omega(t) = omega0 + u sum_j a_j cos(2 pi f_j t
    + phi_j)``.

    A platform's vibration as a sum of tones (a band-limited vibration: :meth:`band`), so that how a
    sampled, window-averaged, dead-time-interrupted sensor aliases it (:mod:`errbudget.analysis.dead_time`)
    is known in closed form, tone by tone.

    Parameters
    ----------
    omega0 : array_like, shape (3,)
        The mean angular velocity, rad/s.
    axis : array_like, shape (3,)
        The vibration's axis (normalised here).
    amplitudes, frequencies, phases : array_like, shape (k,)
        Each tone's amplitude (rad/s, >= 0), frequency (Hz, > 0) and phase (rad).

    Attributes
    ----------
    omega0, axis : ndarray, shape (3,)
    amplitudes, frequencies, phases : ndarray, shape (k,)
    """

    def __init__(self, omega0, axis, amplitudes, frequencies, phases):
        self.omega0 = as_vector(omega0, "omega0")
        u = as_vector(axis, "axis")
        if not np.linalg.norm(u) > 0:
            raise InputError("axis", "expected a non-zero vibration axis")
        self.axis = u / np.linalg.norm(u)
        self.amplitudes = as_array(amplitudes, "amplitudes", ndim=1)
        k = len(self.amplitudes)
        self.frequencies = as_array(frequencies, "frequencies", shape=(k,))
        self.phases = as_array(phases, "phases", shape=(k,))
        if np.any(self.amplitudes < 0):
            raise InputError("amplitudes", "expected amplitudes >= 0 rad/s")
        if np.any(self.frequencies <= 0):
            raise InputError("frequencies", "expected frequencies > 0 Hz")
        _check_magnitude(float(_norms(self.omega0)[0]), "omega0")

    @classmethod
    def band(cls, omega0, axis, rms, f_lo, f_hi, tones=64, seed=0):
        """A band-limited vibration: ``tones`` equal tones of rms ``rms`` in all, one in each of equal sub-bands of
        ``[f_lo, f_hi]`` (at a random frequency within it), random phases: a flat PSD ``rms^2 / (f_hi - f_lo)``.

        Parameters
        ----------
        omega0, axis : array_like, shape (3,)
        rms : float
            The vibration's rms, rad/s (>= 0).
        f_lo, f_hi : float
            The band, Hz (0 < f_lo < f_hi).
        tones : int
        seed : int

        Returns
        -------
        VibratingRotation
        """
        rms = as_nonnegative(rms, "rms", "rad/s")
        f_lo, f_hi = as_positive(f_lo, "f_lo", "Hz"), as_positive(f_hi, "f_hi", "Hz")
        if not f_hi > f_lo:
            raise InputError("f_hi", f"expected f_hi > f_lo = {f_lo:g} Hz, got {f_hi:g}")
        rng = np.random.default_rng(seed)
        edges = np.linspace(f_lo, f_hi, int(tones) + 1)
        f = edges[:-1] + np.diff(edges) * rng.random(int(tones))
        a = np.full(int(tones), rms * np.sqrt(2.0 / int(tones)))  # sum a^2 / 2 = rms^2
        return cls(omega0, axis, a, f, 2 * np.pi * rng.random(int(tones)))

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Times, s.

        Returns
        -------
        omega, alpha : ndarray, shape (n, 3)
            rad/s and rad/s^2.
        """
        t = np.asarray(t, float)
        ph = 2 * np.pi * self.frequencies * t[:, None] + self.phases
        v = np.cos(ph) @ self.amplitudes
        dv = -np.sin(ph) @ (2 * np.pi * self.frequencies * self.amplitudes)
        return self.omega0 + v[:, None] * self.axis, dv[:, None] * self.axis

    def __repr__(self):
        return (f"VibratingRotation(omega0={np.array2string(self.omega0, precision=4)} rad/s, "
                f"{len(self.amplitudes)} tones, rms {np.sqrt(np.sum(self.amplitudes**2) / 2):.3g} rad/s)")


def _normalised(v, dv, magnitude, t):
    """``omega = m v/|v|`` and its time derivative, for v, dv of shape (n, 3) at times t (n,).

    A zero ``v`` (no direction to normalise) is refused, naming its time.
    """
    nv = np.linalg.norm(v, axis=1, keepdims=True)
    zero = np.flatnonzero(nv[:, 0] == 0)
    if zero.size:
        raise InputError("t", f"the interpolated omega is zero at t = {t[zero[0]]:g} s, so its direction (and "
                         f"omega = magnitude v/|v|) is undefined there")
    u = v / nv
    du = (dv - u * np.sum(u * dv, axis=1, keepdims=True)) / nv
    return magnitude * u, magnitude * du


@njit(cache=True, nogil=True)
def _fourier_sample(t, a, b, nu, magnitude, out_w, out_a):
    """``omega = m v/|v|`` and its exact derivative for the Fourier series of :class:`RandomRotation`.

    One row at a time, the modes summed in their order: a row's numbers do not depend on
    the number of rows (a BLAS product picks its kernel, and so its rounding, by the
    matrix sizes), so a chunked simulation does not depend on the chunk size. Returns the
    index of the first row with ``v = 0`` (no direction), or -1.
    """
    K = nu.shape[0]
    for i in range(t.shape[0]):
        v0 = v1 = v2 = 0.0
        d0 = d1 = d2 = 0.0
        for k in range(K):
            ph = t[i] * nu[k]
            c = np.cos(ph)
            s = np.sin(ph)
            v0 += c * a[k, 0] + s * b[k, 0]
            v1 += c * a[k, 1] + s * b[k, 1]
            v2 += c * a[k, 2] + s * b[k, 2]
            cn = c * nu[k]
            sn = s * nu[k]
            d0 += cn * b[k, 0] - sn * a[k, 0]
            d1 += cn * b[k, 1] - sn * a[k, 1]
            d2 += cn * b[k, 2] - sn * a[k, 2]
        nv = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if nv == 0.0:
            return i
        u0, u1, u2 = v0 / nv, v1 / nv, v2 / nv
        ud = u0 * d0 + u1 * d1 + u2 * d2
        out_w[i, 0] = magnitude * u0
        out_w[i, 1] = magnitude * u1
        out_w[i, 2] = magnitude * u2
        out_a[i, 0] = magnitude * ((d0 - u0 * ud) / nv)
        out_a[i, 1] = magnitude * ((d1 - u1 * ud) / nv)
        out_a[i, 2] = magnitude * ((d2 - u2 * ud) / nv)
    return -1


class RandomRotation(Motion):
    """A smooth random rotation at fixed ``|omega|``, seeded.

    The direction is ``v(t)/|v(t)|`` with ``v`` a random Fourier series,

    .. math:: v(t) = \\sum_{k=1}^{K} a_k \\cos(\\nu_k t) + b_k \\sin(\\nu_k t),
              \\quad a_k, b_k \\sim N(0, I_3/K),\\ \\nu_k = |N(0,1)|/\\tau,

    and ``omega = magnitude * v/|v|``; alpha is its exact derivative. Each sample is
    computed on its own, in a fixed order (a compiled loop), so the numbers of a time do
    not depend on how many times are sampled at once.

    Parameters
    ----------
    magnitude : float
        ``|omega|``, rad/s, in ``[1e-100, 1e100]`` (:data:`OMEGA_RANGE`).
    timescale : float, optional
        ``tau``, s: the direction turns by about one radian per ``tau`` (default 50 s,
        close to the paper's trajectory read at 0.1 s per row); ``magnitude/timescale``,
        the scale of alpha, at most ``1e100`` rad/s^2 (:data:`ALPHA_MAX`).
    n_modes : int, optional
        K, number of Fourier modes (default 8; at most :data:`MAX_MODES`; the cost of a
        sample grows as K).
    seed : int or sequence of int or numpy.random.SeedSequence, optional
        Fixes the trajectory (:func:`errbudget._validate.as_seed`: a non-negative
        integer, a list of them, or a SeedSequence).

    Raises
    ------
    ValueError
        A magnitude or timescale out of range, too many modes (also when the
        coefficients would exceed the memory budget, :func:`errbudget._validate.check_memory`),
        a negative seed (each named).
    TypeError
        A parameter of the wrong type (named), e.g. ``seed='x'`` or ``seed=1.5``.
    """

    def __init__(self, magnitude=1.0, timescale=50.0, n_modes=8, seed=0):
        self.magnitude = as_positive(magnitude, "magnitude", "rad/s")
        _check_magnitude(self.magnitude, "magnitude")
        self.timescale = as_positive(timescale, "timescale", "s")
        if not self.magnitude / self.timescale <= ALPHA_MAX:
            raise InputError("timescale", f"|omega|/timescale = {self.magnitude / self.timescale:.3g} rad/s^2, the "
                             f"scale of alpha, exceeds {ALPHA_MAX:g} rad/s^2")
        K = as_int(n_modes, "n_modes", minimum=1, maximum=MAX_MODES)
        check_memory(7.0 * 8.0 * K, "n_modes", f"a random rotation of {K} Fourier modes")
        rng = np.random.default_rng(as_seed(seed, "seed"))
        self._a = rng.standard_normal((K, 3)) / np.sqrt(K)
        self._b = rng.standard_normal((K, 3)) / np.sqrt(K)
        self._nu = np.abs(rng.standard_normal(K)) / self.timescale

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.

        Raises
        ------
        ValueError
            Non-finite times, or a time where the series ``v`` is exactly zero (no
            direction; probability zero), named ``t``.
        """
        t = np.ascontiguousarray(as_array(t, "t", ndim=1))
        if t.size and not np.abs(t).max() <= TIME_MAX:
            raise InputError("t", f"times up to {np.abs(t).max():g} s are beyond the motions' range ({TIME_MAX:g} s)")
        w, a = np.empty((len(t), 3)), np.empty((len(t), 3))
        bad = _fourier_sample(t, self._a, self._b, self._nu, self.magnitude, w, a)
        if bad >= 0:
            raise InputError("t", f"the random series v(t) is zero at t = {t[bad]:g} s, so the direction of omega is "
                             "undefined there")
        return w, a

    def at_rate(self, w):
        """The same random direction at ``|omega| = w`` (see :meth:`Motion.at_rate`); alpha scales with ``w``.

        Parameters
        ----------
        w : float
            ``|omega|``, rad/s (> 0).

        Returns
        -------
        RandomRotation
        """
        w = _rate(w)
        if not w / self.timescale <= ALPHA_MAX:
            raise InputError("w", f"|omega|/timescale = {w / self.timescale:.3g} rad/s^2 exceeds {ALPHA_MAX:g} rad/s^2")
        out = copy.copy(self)
        out.magnitude = w
        return out

    def __repr__(self):
        return f"RandomRotation(|omega|={self.magnitude:g} rad/s, timescale={self.timescale:g} s)"


class SampledTrajectory(Motion):
    """A trajectory given as samples, resampled by a cubic spline.

    Parameters
    ----------
    t : array_like, shape (m,)
        Sample times, strictly increasing, s.
    omega : array_like, shape (m, 3)
        Angular velocity at those times, rad/s.
    magnitude : float, optional
        If given, ``omega`` is rescaled to this fixed ``|omega|`` (rad/s, in
        :data:`OMEGA_RANGE`) after interpolation (``omega = m v/|v|``), so that a
        unit-norm trajectory keeps its norm between the samples. Every sample must then
        have a direction (a zero sample is refused, named ``omega``).
    name : str, optional
        A label for summaries.

    Raises
    ------
    ValueError
        Bad shapes or values (named): fewer than 4 samples, times not strictly
        increasing, closer than 1e-50 s or beyond :data:`TIME_MAX`, a non-zero ``|omega|``
        sample outside :data:`OMEGA_RANGE`, a slope ``|Delta omega|/Delta t`` between
        samples above :data:`ALPHA_MAX`, a zero sample with ``magnitude``.

    Notes
    -----
    alpha is the exact derivative of the interpolant (of the normalised one when
    ``magnitude`` is given). Times outside ``[t[0], t[-1]]`` are refused, and so is a
    time where the interpolant passes exactly through zero when ``magnitude`` is given.
    """

    def __init__(self, t, omega, magnitude=None, name="sampled"):
        t = as_array(t, "t", ndim=1)
        w = as_array(omega, "omega", shape=(len(t), 3))
        if len(t) < 4:
            raise InputError("t", f"need at least 4 samples for a cubic spline, got {len(t)}")
        with np.errstate(over="ignore", invalid="ignore"):
            dt = np.diff(t)
            if np.any(dt <= 0):
                raise InputError("t", "sample times must be strictly increasing")
            if not (np.abs(t[0]) <= TIME_MAX and np.abs(t[-1]) <= TIME_MAX):
                raise InputError("t", f"the times span {t[0]:g} .. {t[-1]:g} s, beyond the motions' range "
                                 f"(|t| <= {TIME_MAX:g} s)")
            if np.min(dt) < _MIN_SPACING:
                raise InputError("t", f"samples {np.min(dt):g} s apart; a spline needs them at least "
                                 f"{_MIN_SPACING:g} s apart")
            norms = _norms(w)
            out = np.flatnonzero((norms != 0) & ((norms < OMEGA_RANGE[0]) | (norms > OMEGA_RANGE[1])))
            if out.size:
                _check_magnitude(float(norms[out[0]]), "omega", f"|omega| of sample {int(out[0])}")
            slope = float(np.max(_norms(np.diff(w, axis=0)) / dt))
        if not slope <= ALPHA_MAX:
            raise InputError("t", f"omega changes by up to {slope:.3g} rad/s^2 between samples, beyond "
                             f"{ALPHA_MAX:g} rad/s^2")
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.duration = self.t1 - self.t0
        self.magnitude = None if magnitude is None else as_positive(magnitude, "magnitude", "rad/s")
        if self.magnitude is not None:
            _check_magnitude(self.magnitude, "magnitude")
            zero = np.flatnonzero(norms == 0)
            if zero.size:
                raise InputError("omega", f"sample {int(zero[0])} (t = {t[zero[0]]:g} s) is zero: it has no direction "
                                 f"to rescale to |omega| = {self.magnitude:g} rad/s")
        if not isinstance(name, str):
            raise InputTypeError("name", f"expected a string, got {type(name).__name__}")
        self.name = name
        from scipy.interpolate import CubicSpline  # here: slow to import, and only a trajectory needs it

        self._spline = CubicSpline(t - self.t0, w, axis=0)
        self._dspline = self._spline.derivative()

    def sample(self, t):
        """Angular velocity and acceleration at times ``t``, counted from the first sample.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times, s.

        Returns
        -------
        omega : ndarray, shape (n, 3)
            rad/s, body frame.
        alpha : ndarray, shape (n, 3)
            rad/s^2, ``d omega / dt``.
        """
        t = as_array(t, "t", ndim=1)
        if t.size and (t.min() < -1e-9 or t.max() > self.duration * (1 + 1e-12) + 1e-9):
            raise InputError("t", f"times must lie in [0, {self.duration:g}] s for {self!r}")
        v, dv = self._spline(t), self._dspline(t)
        if self.magnitude is None:
            return v, dv
        return _normalised(v, dv, self.magnitude, t)

    def at_rate(self, w):
        """The same trajectory at ``|omega| = w`` (see :meth:`Motion.at_rate`).

        With ``magnitude`` the magnitude is replaced; without, omega and alpha are scaled
        by ``w / max |omega|`` over the samples (the shape of ``|omega(t)|`` kept).

        Parameters
        ----------
        w : float
            ``|omega|``, rad/s (> 0).

        Returns
        -------
        SampledTrajectory
        """
        w = _rate(w)
        out = copy.copy(self)
        if self.magnitude is not None:
            out.magnitude = w
            return out
        samples = self._spline(self._spline.x)
        peak = float(np.max(_norms(samples)))
        if not peak > 0:
            raise InputError("motion", f"{self!r} is at rest at every sample; it has no rate to scale")
        from scipy.interpolate import CubicSpline

        out._spline = CubicSpline(self._spline.x, samples * (w / peak), axis=0)
        out._dspline = out._spline.derivative()
        return out

    def __repr__(self):
        m = "" if self.magnitude is None else f", |omega|={self.magnitude:g} rad/s"
        return f"SampledTrajectory({self.name}, {self.duration:g} s{m})"


def load_paper_omega():
    """The paper's random trajectory as published (Fig. 2 data, file ``Fig3``).

    Returns
    -------
    ndarray, shape (20001, 3)
        Unit angular-velocity vectors, rad/s (a new array each call; the file is parsed
        once per process). See ``errbudget/data/README.md``.
    """
    return _paper_omega_rows().copy()


@functools.lru_cache(maxsize=1)
def _paper_omega_rows():
    text = resources.files("errbudget").joinpath("data/paper_fig3_omega.csv").read_text()
    rows = [line.strip().strip("[]").split() for line in text.splitlines()[1:] if line.strip()]
    return np.array(rows, dtype=float)


def paper_trajectory(magnitude=1.0, duration=2000.0):
    """The paper's random motion (its Fig. 2), scaled to ``|omega| = magnitude``.

    Parameters
    ----------
    magnitude : float, optional
        Fixed ``|omega|``, rad/s (default 1).
    duration : float, optional
        Time spanned by the 20,001 published rows, s. The paper does not state the
        sample interval; the default 2000 s is the length of its random-motion runs
        (Fig. 4: T = 2e3 s), i.e. 0.1 s per row.

    Returns
    -------
    SampledTrajectory
    """
    magnitude = as_positive(magnitude, "magnitude", "rad/s")
    duration = as_positive(duration, "duration", "s")
    w = load_paper_omega()
    if not duration <= TIME_MAX or not duration / (len(w) - 1) >= _MIN_SPACING:
        raise InputError("duration", f"{duration:g} s for the {len(w)} rows: expected at most {TIME_MAX:g} s, with "
                         f"rows at least {_MIN_SPACING:g} s apart")
    t = np.linspace(0.0, duration, len(w))
    return SampledTrajectory(t, w, magnitude=magnitude, name="paper Fig. 2")


#: packaged trajectories, by name (see errbudget/data/README.md)
TRAJECTORIES = {"paper": paper_trajectory}


def load_trajectory(name, magnitude=1.0, duration=2000.0):
    """A packaged trajectory by name.

    Parameters
    ----------
    name : str
        One of :data:`TRAJECTORIES`: ``'paper'`` (the seed paper's Fig. 2 motion).
    magnitude : float, optional
        Fixed ``|omega|``, rad/s.
    duration : float, optional
        Time spanned by the published rows, s.

    Returns
    -------
    SampledTrajectory
    """
    if not isinstance(name, str):
        raise InputTypeError("name", f"expected a string, one of {sorted(TRAJECTORIES)}, got {type(name).__name__}")
    try:
        make = TRAJECTORIES[name]
    except KeyError:
        raise InputError("name", f"expected one of {sorted(TRAJECTORIES)}, got {name!r}") from None
    return make(magnitude=magnitude, duration=duration)
