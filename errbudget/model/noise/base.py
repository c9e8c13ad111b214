"""The base of the unit noise processes (:class:`NoiseProcess`) and their shared streaming parts."""
from __future__ import annotations

import numpy as np
from numba import njit

from ...errors import InputError, InputTypeError
from ..._validate import as_array, as_int, check_memory
from .theory import averaging_factors, check_dt, check_tau, check_time

__all__ = ["ChunkOrder", "NoiseProcess", "ar1_stream", "check_rng", "check_scale"]


def check_scale(scale):
    """Amplitudes >= 0, one per channel (a ValueError naming ``scale``).

    Parameters
    ----------
    scale : float or array_like, shape (C,)

    Returns
    -------
    ndarray, shape (C,)
        A copy.
    """
    s = as_array(scale, "scale", ndim=(0, 1))
    if np.any(s < 0):
        raise InputError("scale", f"expected amplitudes >= 0 (one per channel), got {s.min()!r}")
    return np.atleast_1d(s).copy()


def check_rng(rng):
    """A :class:`numpy.random.Generator` (a TypeError naming ``rng`` otherwise).

    Parameters
    ----------
    rng : numpy.random.Generator

    Returns
    -------
    numpy.random.Generator
    """
    if not isinstance(rng, np.random.Generator):
        raise InputTypeError("rng", f"expected a numpy.random.Generator, got {type(rng).__name__}")
    return rng


class ChunkOrder:
    """Checks that ``value`` is called chunk after chunk in time order from sample 0."""

    def __init__(self):
        self.next = 0

    def __call__(self, n0, m):
        if n0 != self.next:
            raise InputError("n0", f"expected the chunk that starts at sample {self.next} (time order), got {n0}")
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


def ar1_stream(tc, variances, scale, dt, rng):
    """``(draw, value)`` of ``scale * sum_j sqrt(variances_j) AR1(tc_j)`` for C channels.

    Parameters
    ----------
    tc : array_like, shape (K,)
        Correlation times of the terms, s.
    variances : array_like, shape (K,)
        Their variances per unit amplitude.
    scale : ndarray, shape (C,)
        Amplitude of each channel.
    dt : float
        s.
    rng : numpy.random.Generator

    Returns
    -------
    (callable, callable)
        As :meth:`NoiseProcess.stream`.
    """
    with np.errstate(over="ignore"):  # dt / tc beyond the float range: inf, phi = 0, innov = 1 (white), exactly
        a = dt / np.asarray(tc, float)
    phi = np.exp(-a)
    innov = np.sqrt(-np.expm1(-2.0 * a))  # sqrt(1 - phi^2), accurate for dt << tc
    amp = np.sqrt(np.asarray(variances, float))
    C, K = len(scale), len(phi)
    state = np.zeros((C, K))
    order = ChunkOrder()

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
            tau = check_tau(tau)
            with np.errstate(over="ignore", divide="ignore"):
                out = self._avar(tau)
        else:
            dt = check_dt(dt)
            out = self._avar_discrete(averaging_factors(tau, dt), dt)
        if not np.all(np.isfinite(out)):  # 1/tau, 3/tau^2 beyond the float range at a subnormal tau
            t = np.atleast_1d(np.asarray(tau, float))  # out is (k,) or, for several frequencies, (R, k)
            bad = t[~np.all(np.isfinite(np.reshape(out, (-1, t.size))), axis=0)][0]
            raise InputError("tau", f"the {self.name} Allan variance at {float(bad):g} s is beyond the float range")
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
        scale = check_scale(scale)
        dt = check_dt(dt)
        return self._stream(scale, dt, check_rng(rng))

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
        C = np.size(check_scale(scale))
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
        dt = None if dt is None else check_dt(dt)
        return self._second_moment(t, dt)

    def _second_moment(self, t, dt):  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self):
        return f"{type(self).__name__}()"
