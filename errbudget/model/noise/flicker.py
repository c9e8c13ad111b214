"""Flicker noise (bias instability) as a fitted sum of Gauss-Markov terms."""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...errors import InputError
from ..._validate import as_int, as_positive
from .base import NoiseProcess, ar1_stream
from .theory import FLICKER_FACTOR, check_tau, g_over_x2, gm_discrete

__all__ = ["Flicker"]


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
        rows = g_over_x2(tau[:, None] / tc[None, :])
    else:
        m = np.unique(np.rint(tau / dt))
        rows = np.stack([gm_discrete(m, dt / t) for t in tc], axis=1)
    from scipy.optimize import nnls  # here: scipy.optimize is slow to import, and only flicker needs it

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
            raise InputError("tau_min", f"expected tau_min < tau_max, got tau_min = {lo!r} s, tau_max = {hi!r} s")
        if hi / lo > 1e30:
            raise InputError("tau_max", f"expected at most 30 decades above tau_min, got {hi / lo:.3g}")
        p = as_int(self.per_decade, "per_decade", minimum=1, maximum=10)
        dt = None if self.dt is None else as_positive(self.dt, "dt", "s")
        if dt is not None and lo < dt:
            raise InputError("tau_min", f"expected tau_min >= dt = {dt!r} s, got {lo!r} s")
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
        return np.full(np.shape(check_tau(tau)), FLICKER_FACTOR)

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
        out = g_over_x2(t[:, None] / self.tc[None, :]) @ self.variances
        return out.reshape(np.shape(tau))

    def _avar_discrete(self, m, dt):
        mm = np.atleast_1d(m)
        out = np.zeros(mm.shape)
        for tc, w in zip(self.tc, self.variances):
            out += w * gm_discrete(mm, dt / tc)
        return out.reshape(np.shape(m))

    def _second_moment(self, t, dt):
        return float(np.sum(self.variances))  # stationary: the sum of its terms

    def _stream(self, scale, dt, rng):
        if self.dt is not None and not math.isclose(dt, self.dt, rel_tol=1e-12):
            raise InputError("dt", f"this Flicker was fitted for dt = {self.dt!r} s, got {dt!r} s (make one with "
                             f"Flicker(..., dt={dt!r}), or dt=None for any dt)")
        return ar1_stream(self.tc, self.variances, scale, dt, rng)

    def __repr__(self):
        extra = "" if self.dt is None else f", dt={self.dt!r}"
        return (f"Flicker(tau_min={self.tau_min!r}, tau_max={self.tau_max!r}, per_decade={self.per_decade!r}"
                f"{extra})")
