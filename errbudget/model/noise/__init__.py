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
:class:`RandomWalkProcess` -- acceleration random walk, coefficient ``K`` (m/s^2/sqrt(s) =
    m/s^3/sqrt(Hz)): ``y_0 = 0``, ``y_n = y_{n-1} + K sqrt(dt) z_n``. Continuous
    ``AVAR = K^2 tau / 3`` (Annex C); the sum ``sum_{i<m} (y_{i+m} - y_i)`` weighs step
    ``l`` (``1 <= l < 2m``) by ``min(l, 2m - l)``, so the exact discrete AVAR is
    ``K^2 dt m (2 m^2 + 1) / 3 / (2 m^2) = K^2 tau / 3 + K^2 dt / (6 m)``.
:class:`Ramp` -- rate ramp, coefficient ``R`` (m/s^2/s): ``y_n = R t_n``, deterministic.
    ``AVAR = R^2 tau^2 / 2`` (Annex C), exact.
:class:`GaussMarkovProcess` -- exponentially correlated noise, coefficient ``sigma`` (m/s^2),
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
:class:`QuantisationProcess` -- the accelerometer outputs velocity increments in steps of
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

The modules: :mod:`~errbudget.model.noise.theory` (the closed forms and the checks of times),
:mod:`~errbudget.model.noise.base` (:class:`NoiseProcess` and the streaming parts),
:mod:`~errbudget.model.noise.processes` (the records but flicker) and
:mod:`~errbudget.model.noise.flicker` (:class:`Flicker`); every name is imported from the package.
The records whose name a source specification of :mod:`errbudget.model.sources` has too end in
``Process`` (:class:`RandomWalkProcess`, :class:`GaussMarkovProcess`, :class:`QuantisationProcess`).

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

from .base import NoiseProcess
from .flicker import Flicker
from .processes import GaussMarkovProcess, Periodic, QuantisationProcess, RandomWalkProcess, Ramp, White
from . import theory
from .theory import avar_from_autocovariance, check_dt, check_tau, check_time, gauss_markov_avar

# the package's data, documented under its name (each is its module's object)
#: the sample intervals taken, s (:mod:`~errbudget.model.noise.theory`)
DT_RANGE = theory.DT_RANGE
#: the longest averaging time taken, s
TAU_LIMIT = theory.TAU_LIMIT
#: AVAR / B^2 of ideal flicker noise (ADEV 0.664 B)
FLICKER_FACTOR = theory.FLICKER_FACTOR

__all__ = [
    "FLICKER_FACTOR",
    "NoiseProcess",
    "White",
    "Flicker",
    "RandomWalkProcess",
    "Ramp",
    "GaussMarkovProcess",
    "QuantisationProcess",
    "Periodic",
    "PROCESSES",
    "avar_from_autocovariance",
    "gauss_markov_avar",
    "DT_RANGE",
    "TAU_LIMIT",
    "check_dt",
    "check_tau",
    "check_time",
]

#: the records by name
PROCESSES = {cls.name: cls for cls in (White, Flicker, RandomWalkProcess, Ramp, GaussMarkovProcess,
                                        QuantisationProcess)}

# every public class and function is documented (and pickled) under the package's name, as before the split
for _name in __all__:
    _obj = globals()[_name]
    if isinstance(_obj, type) or callable(_obj) and hasattr(_obj, "__code__"):
        _obj.__module__ = __name__
del _name, _obj

