"""A classical three-axis gyroscope: omega plus the datasheet's noise processes, per axis.

The reading of each axis is ``g = omega + b + e(t)``, rad/s, with ``b`` a constant bias
and ``e`` the sum of the noise processes of IEEE Std 952-1997 (Annex C, the same records
as an accelerometer element's, :mod:`errbudget.model.noise`, in rad/s):

=====================  ====================  ===========================================
attribute              IEEE 952              process
=====================  ====================  ===========================================
``arw``                N, rad/sqrt(s)        white rate noise (angle random walk)
``bias_instability``   B, rad/s              flicker (sum of Gauss-Markov terms; ADEV
                                             floor ``0.664 B``)
``rate_random_walk``   K, rad/s/sqrt(s)      random walk of the bias
``drift``              R, rad/s^2            rate ramp
=====================  ====================  ===========================================

The three axes are independent, each with its own streams (spawned from the run's);
the series do not depend on the chunking. A datasheet's figures in its own units are read
with :meth:`Gyroscope.from_datasheet` (``"0.125 deg/sqrt(h)"``, ``"1 deg/h"``).
:meth:`Gyroscope.tactical` is the Honeywell HG1700 (tactical grade): ARW 0.125
deg/sqrt(h) (maximum) and gyro bias 1 deg/h (1 sigma). Those are the figures of
Honeywell's HG1700 brochure N61-1619-000-001, as quoted by NavToolkit's ``hg1700_model``.
The brochure's bias figure is taken here as the bias instability B. That is an
assumption: a repeatability would be a constant bias instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError, InputTypeError
from .._validate import as_nonnegative
from .noise import Flicker, RandomWalkProcess, Ramp, White, check_dt as _check_dt, check_tau as _check_tau

__all__ = ["Gyroscope"]

_FIELDS = (("arw", "angle_random_walk", "rad/sqrt(s)"), ("bias_instability", "angular_rate", "rad/s"),
           ("rate_random_walk", "rate_random_walk", "rad/s/sqrt(s)"), ("drift", "rate_ramp", "rad/s^2"),
           ("bias", "angular_rate", "rad/s"))


@dataclass(frozen=True)
class Gyroscope:
    """A three-axis gyroscope's errors (see the module docstring); every figure >= 0, the same on each axis.

    Every figure is at most :data:`errbudget.model.sources.SOURCE_MAX` (1e50 SI, far beyond any
    gyroscope: its Allan variance stays within float range at every averaging time taken).

    Attributes
    ----------
    arw : float
        Angle random walk N, rad/sqrt(s) (= rad/s/sqrt(Hz)).
    bias_instability : float
        B, rad/s.
    rate_random_walk : float
        K, rad/s/sqrt(s).
    drift : float
        Rate ramp R, rad/s^2.
    bias : float
        Constant bias of every axis, rad/s.
    """

    arw: float = 0.0
    bias_instability: float = 0.0
    rate_random_walk: float = 0.0
    drift: float = 0.0
    bias: float = 0.0

    def __post_init__(self):
        from .sources import SOURCE_MAX

        for name, _, unit in _FIELDS:
            v = as_nonnegative(getattr(self, name), name, unit)
            if v > SOURCE_MAX:
                raise InputError(name, f"expected a value <= {SOURCE_MAX:g} {unit}, got {v:g}")
            object.__setattr__(self, name, v)

    @classmethod
    def from_datasheet(cls, **figures):
        """A gyroscope from datasheet figures with their units.

        Parameters
        ----------
        **figures
            ``arw``, ``bias_instability``, ``rate_random_walk``, ``drift``, ``bias``: numbers
            (SI) or strings with units (``arw="0.125 deg/sqrt(h)"``, ``bias_instability="1 deg/h"``).

        Returns
        -------
        Gyroscope
        """
        from ..units import to_si

        kinds = {name: kind for name, kind, _ in _FIELDS}
        unknown = sorted(set(figures) - set(kinds))
        if unknown:
            raise InputError(f"{unknown[0]}", f"not a gyroscope figure (expected {', '.join(kinds)})")
        return cls(**{k: to_si(v, kinds[k], k, minimum=0.0) for k, v in figures.items()})

    @classmethod
    def tactical(cls):
        """The Honeywell HG1700 (tactical grade): ARW 0.125 deg/sqrt(h), bias instability 1 deg/h.

        Returns
        -------
        Gyroscope
        """
        return cls.from_datasheet(arw="0.125 deg/sqrt(h)", bias_instability="1 deg/h")

    def processes(self):
        """The noise processes and their amplitudes.

        Returns
        -------
        list of (NoiseProcess, float)
            Only those with a non-zero amplitude, in a fixed order (their streams' order).
        """
        out = [(White(), self.arw), (Flicker(), self.bias_instability), (RandomWalkProcess(), self.rate_random_walk),
               (Ramp(), self.drift)]
        return [(p, s) for p, s in out if s > 0]

    def adev(self, tau, dt=None):
        """The Allan deviation of each axis's error (the processes add in variance; the bias has none).

        Parameters
        ----------
        tau : array_like, shape (k,)
            s (> 0, at most :data:`errbudget.model.noise.TAU_LIMIT`).
        dt : float, optional
            s: the exact discrete value of the sampled series (see
            :meth:`errbudget.model.noise.NoiseProcess.avar`; in its ``DT_RANGE``).

        Returns
        -------
        ndarray, shape (k,)
            rad/s.
        """
        tau = np.atleast_1d(_check_tau(tau))
        if dt is not None:
            dt = _check_dt(dt)
        total = np.zeros_like(tau)
        for proc, scale in self.processes():
            total = total + scale**2 * proc.avar(tau, dt)
        return np.sqrt(total)

    def stream(self, dt, rng):
        """The gyroscope's errors, chunk after chunk.

        Parameters
        ----------
        dt : float
            s, in :data:`errbudget.model.noise.DT_RANGE`.
        rng : numpy.random.Generator
            The gyroscope's stream; each process gets its own, spawned from it.

        Returns
        -------
        callable
            ``errors(n0, m)``: ndarray (m, 3), rad/s, the errors of samples ``n0 .. n0 + m - 1``
            (called in time order from ``n0 = 0``; the series does not depend on the chunking).
        """
        dt = _check_dt(dt)
        if not isinstance(rng, np.random.Generator):
            raise InputTypeError("rng", f"expected a numpy.random.Generator, got {type(rng).__name__}")
        procs = self.processes()
        seeds = rng.bit_generator.seed_seq.spawn(len(procs)) if procs else []
        streams = [p.stream(np.full(3, s), dt, np.random.default_rng(ss)) for (p, s), ss in zip(procs, seeds)]

        def errors(n0, m):
            out = np.full((m, 3), self.bias)
            for draw, value in streams:
                out += value(n0, m, draw(n0, m))
            return out

        return errors

    def describe(self):
        """One line: the non-zero figures in datasheet units.

        Returns
        -------
        str
        """
        from ..units import format_quantity

        units = {"arw": "deg/sqrt(h)", "bias_instability": "deg/h", "rate_random_walk": "deg/h/sqrt(h)",
                 "drift": "deg/h^2", "bias": "deg/h"}
        parts = [f"{name} {format_quantity(getattr(self, name), units[name])}" for name, _, _ in _FIELDS
                 if getattr(self, name) > 0]
        return "gyroscope: " + (", ".join(parts) if parts else "perfect")
