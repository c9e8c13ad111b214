"""The unit noise processes of IEEE Std 952 (and the periodic term of a static error times turning gravity).

The names end in ``Process`` where a source's specification of
:mod:`errbudget.model.sources` has the plain name (:class:`errbudget.model.sources.RandomWalk` is a
size and a pattern; :class:`RandomWalkProcess` the unit process it streams).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_array, as_nonnegative
from ...units import white_sigma
from .base import ChunkOrder, NoiseProcess, ar1_stream
from .theory import X_TINY, averaging_factors, check_dt, check_tau, check_tc, g_over_x2, gm_discrete

__all__ = ["GaussMarkovProcess", "Periodic", "QuantisationProcess", "RandomWalkProcess", "Ramp", "White"]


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
        return None if dt is None else 1.0 / dt  # sigma^2 = N^2 / dt (errbudget.units.white_sigma, squared)

    def _stream(self, scale, dt, rng):
        gain = white_sigma(scale, dt)  # N / sqrt(dt): the one conversion
        C = len(scale)
        order = ChunkOrder()

        def draw(n0, m):
            return rng.standard_normal((m, C))

        def value(n0, m, z):
            order(n0, m)
            return z * gain

        return draw, value


@dataclass(frozen=True, repr=False)
class RandomWalkProcess(NoiseProcess):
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
        order = ChunkOrder()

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
        order = ChunkOrder()

        def draw(n0, m):
            return None

        def value(n0, m, drawn):
            order(n0, m)
            return np.multiply.outer((n0 + np.arange(m)) * dt, scale)

        return draw, value


@dataclass(frozen=True, repr=False)
class QuantisationProcess(NoiseProcess):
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
                raise InputTypeError("q", f"expected a number or an array of numbers in m/s, got {type(q).__name__}")
            try:
                a = np.asarray(q, float)
            except (TypeError, ValueError):
                raise InputTypeError("q", f"expected a number or an array of numbers in m/s, got {q!r:.60}") from None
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
        order = ChunkOrder()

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
class GaussMarkovProcess(NoiseProcess):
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
        object.__setattr__(self, "tc", check_tc(self.tc))

    def _avar(self, tau):
        with np.errstate(over="ignore"):  # tau / tc beyond 1.8e308: inf, whose AVAR 2/x is 0
            return g_over_x2(tau / self.tc)

    def _avar_discrete(self, m, dt):
        return gm_discrete(m, dt / self.tc)

    def _second_moment(self, t, dt):
        return 1.0  # stationary

    def _stream(self, scale, dt, rng):
        return ar1_stream([self.tc], [1.0], scale, dt, rng)

    def __repr__(self):
        return f"GaussMarkovProcess(tc={self.tc!r})"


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
            raise InputError("omega", f"expected angular frequencies > 0 rad/s, got {w!r}")
        object.__setattr__(self, "omega", w)

    def _avar(self, tau):
        x = 0.5 * np.multiply.outer(self.omega, tau)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # the ends: just below
            out = np.sin(x) ** 4 / (x * x)
        tiny = x < X_TINY  # x^2 underflows (0/0 at x = 0): sin^4(x) / x^2 is x^2 to 1e-200 relative
        if np.any(tiny) or not np.all(np.isfinite(x)):
            # omega tau beyond the float range: the curve is at most 1/x^2, 0 in float64
            out = np.where(tiny, x * x, np.where(np.isfinite(x), out, 0.0))
        return out

    def _avar_discrete(self, m, dt):
        with np.errstate(over="ignore"):  # refused just below
            th = np.multiply.outer(self.omega, np.ones_like(m)) * dt
        if not np.all(np.isfinite(th)):
            raise InputError("omega", f"omega dt beyond the float range (omega up to {float(np.max(self.omega)):g} "
                             f"rad/s, dt = {dt:g} s)")
        half = np.sin(0.5 * th)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # a tiny theta: just below
            out = np.sin(0.5 * th * m) ** 4 / (m * m * half * half)
        tiny = np.abs(half) < X_TINY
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
                x = 0.5 * np.multiply.outer(self.omega, check_tau(tau))
                bound = 1.0 / (x * x)
            else:
                m = averaging_factors(tau, check_dt(dt))
                th = np.multiply.outer(self.omega, np.ones_like(m)) * dt
                x = 0.5 * th * m
                bound = 1.0 / (m * np.sin(0.5 * th)) ** 2
        return np.where(x < 0.5 * np.pi, exact, bound)

    def _stream(self, scale, dt, rng):
        if self.omega.ndim:
            raise InputError("omega", "a stream has one frequency")
        order = ChunkOrder()
        w = float(self.omega)

        def draw(n0, m):
            return None

        def value(n0, m, drawn):
            order(n0, m)
            return np.multiply.outer(np.cos(w * (n0 + np.arange(m)) * dt), scale)

        return draw, value

    def __repr__(self):
        return f"Periodic(omega={np.array2string(np.atleast_1d(self.omega), precision=6, separator=', ')})"
