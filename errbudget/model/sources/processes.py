"""The specifications of the noise processes of the elements: a size and a pattern each.

:class:`BiasInstability`, :class:`RandomWalk`, :class:`GaussMarkov` and :class:`Quantisation`
are what a user gives (``SensorErrors(gauss_markov=GaussMarkov('10 ug', tc='300 s'))``); each
holds the unit-amplitude process of :mod:`errbudget.model.noise` it streams
(:meth:`ProcessSpec.model`: :class:`~errbudget.model.noise.Flicker`,
:class:`~errbudget.model.noise.RandomWalkProcess`, :class:`~errbudget.model.noise.GaussMarkovProcess`,
:class:`~errbudget.model.noise.QuantisationProcess`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, InputTypeError
from ..._validate import as_bool, as_vector
from .drift import BiasDrift
from .params import bounded, check_directions

__all__ = ["PATTERNS", "BiasInstability", "GaussMarkov", "ProcessSpec", "Quantisation", "RandomWalk"]


#: the patterns of a bias-like process: independent per element, or the paper's per-head patterns
PATTERNS = ("independent", "worst", "random", "same")


def _check_pattern(pattern, name):
    if isinstance(pattern, str):
        if pattern not in PATTERNS:
            raise InputError(name, f"expected one of {', '.join(map(repr, PATTERNS))} or an (S, 3) array of "
                             f"directions, got {pattern!r:.60}")
        return pattern
    return check_directions(pattern, name)


def _check_axis(axis, name):
    if axis is None:
        return None
    ax = as_vector(axis, name)
    big = np.max(np.abs(ax))
    if big == 0:
        raise InputError(name, "expected a non-zero vector")
    ax = ax / big
    return ax / np.linalg.norm(ax)


def _check_size(value, name, kind):
    """A size of a process: one number >= 0 (SI, or a string with a unit of ``kind``), or one per element/head."""
    from ...units import to_si

    if isinstance(value, bool):
        raise InputTypeError(name, "expected a number or a quantity, got a bool")
    a = to_si(value, kind, name, minimum=0.0)
    a = bounded(a, name, "SI")
    if np.ndim(a) > 1 or (np.ndim(a) == 1 and np.size(a) == 0):
        raise InputError(name, "expected one value, or one per element or head (shape (E,) or (S,)), got shape "
                         f"{np.shape(a)}")
    return a if np.ndim(a) == 0 else np.asarray(a, float)


@dataclass(frozen=True, eq=False, repr=False)
class ProcessSpec:
    """The size and pattern of a process (the fields every process specification shares).

    ``pattern='independent'``: every element has its own, independent process of the
    given size (one number, or one per element). A head pattern (``'worst'``,
    ``'random'``, ``'same'`` or an (S, 3) array of unit directions, as for
    :class:`BiasDrift`) gives each head k one scalar process ``beta_k(t)`` along a unit
    vector ``b_k``, read by its element e as ``(d_e . b_k) beta_k(t)``: independent
    between heads, or one process shared by every head (``common=True``, where the
    pattern's signs matter: ``'worst'`` is the paper's +b on head 0, -b on the others).

    Parameters
    ----------
    size : float or str or array_like
        The process's size, in :attr:`size_unit` (or a quantity): one value, or one per
        element (per head for a head pattern).
    pattern : {'independent', 'worst', 'random', 'same'} or array_like, shape (S, 3)
        See above (keyword-only).
    axis : array_like, shape (3,), optional
        The axis of ``'worst'`` and ``'same'``, as for :class:`BiasDrift` (keyword-only).
    common : bool
        One process shared by every head (keyword-only; head patterns only).
    """

    size: object
    pattern: object = dataclasses.field(default="independent", kw_only=True)
    axis: object = dataclasses.field(default=None, kw_only=True)
    common: bool = dataclasses.field(default=False, kw_only=True)
    kind = ""  # the process of errbudget.model.noise
    size_kind = ""  # the units kind of size
    size_unit = ""

    def _init_pattern(self):
        object.__setattr__(self, "size", _check_size(self.size, "size", self.size_kind))
        object.__setattr__(self, "pattern", _check_pattern(self.pattern, "pattern"))
        object.__setattr__(self, "axis", _check_axis(self.axis, "axis"))
        object.__setattr__(self, "common", as_bool(self.common, "common"))
        if not self.per_head and self.common:
            raise InputError("common", "a process shared by every head needs a head pattern ('worst', 'random', "
                             "'same' or directions), not 'independent'")

    @property
    def per_head(self):
        """True for a head pattern (one process per head, or one for all)."""
        return not (isinstance(self.pattern, str) and self.pattern == "independent")

    @property
    def needs_worst_axis(self):
        """True if the 'worst' axis must be found for the run (``axis`` left None)."""
        return isinstance(self.pattern, str) and self.pattern == "worst" and self.axis is None

    def head_directions(self, n_sensors, rng, worst_axis=None, members=None):
        """Unit vector ``b_k`` of each head, shape (S, 3) (or (members, S, 3)); see :meth:`BiasDrift.directions`.

        Parameters
        ----------
        n_sensors : int
            S.
        rng : numpy.random.Generator
            Draws the ``'random'`` directions.
        worst_axis : array_like, shape (3,), optional
            The axis of ``'worst'`` when ``axis`` is None.
        members : int, optional
            Stacked draws (an ensemble).
        """
        return BiasDrift(0.0, direction=self.pattern, axis=self.axis).directions(n_sensors, rng, worst_axis, members)

    def model(self):
        """The unit-amplitude process of :mod:`errbudget.model.noise` (made once, by the specification's checks)."""
        return self._model

    def _extra(self):
        """The specification's own parameters, as text (``''`` when none)."""
        return ""

    def __repr__(self):
        extra = f", {self._extra()}" if self._extra() else ""
        pattern = f", {self._pattern_repr()}" if self.per_head else ""  # independent per element: the default
        return f"{type(self).__name__}({self._size_repr()} {self.size_unit}{extra}{pattern})"

    def _pattern_repr(self):
        p = self.pattern if isinstance(self.pattern, str) else "given"
        ax = "" if self.axis is None else f", axis={np.array2string(self.axis, precision=4)}"
        return f"{p}{', common' if self.common else ''}{ax}"

    def _size_repr(self):
        s = self.size
        return f"{float(s):.4g}" if np.ndim(s) == 0 else f"{np.min(s):.4g}..{np.max(s):.4g}"


def _time(value, name, default):
    from ...units import to_si

    if value is None:
        return default
    if isinstance(value, bool):
        raise InputTypeError(name, "expected a time (s or a quantity such as '100 s'), got a bool")
    t = to_si(value, "time", name, strictly_positive=True)
    if np.ndim(t) != 0:
        raise InputError(name, f"expected one time, got shape {np.shape(t)}")
    return bounded(float(t), name, "s")


@dataclass(frozen=True, eq=False, repr=False)
class BiasInstability(ProcessSpec):
    """Bias instability (flicker noise) of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``B``, m/s^2 (or a quantity, ``'15 ug'``): the Allan deviation's flicker plateau is
        ``sqrt(2 ln 2 / pi) B = 0.664 B`` (IEEE Std 952). One value, or one per element
        (per head for a head pattern).
    tau_min, tau_max : float or str, optional
        The averaging times (s) between which the streamed approximation (a sum of
        Gauss-Markov processes, :class:`errbudget.model.noise.Flicker`) keeps the
        plateau within 5 %; defaults as there.
    pattern, axis, common
        See :class:`ProcessSpec` (default: independent per element).
    """

    tau_min: object = None
    tau_max: object = None
    kind, size_kind, size_unit = "flicker", "acceleration", "m/s^2"

    def __post_init__(self):
        from ..noise import Flicker

        self._init_pattern()
        d = Flicker()
        lo = _time(self.tau_min, "tau_min", d.tau_min)
        hi = _time(self.tau_max, "tau_max", d.tau_max)
        object.__setattr__(self, "tau_min", lo)
        object.__setattr__(self, "tau_max", hi)
        object.__setattr__(self, "_model", Flicker(lo, hi))  # checks tau_min < tau_max

    def _extra(self):
        return f"flicker flat {self.tau_min:g}..{self.tau_max:g} s"


@dataclass(frozen=True, eq=False, repr=False)
class RandomWalk(ProcessSpec):
    """Acceleration random walk of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``K``, m/s^2/sqrt(s) = m/s^3/sqrt(Hz) (or a quantity): the bias is ``K W(t)``
        for a Wiener process W from 0 at t = 0; Allan variance ``K^2 tau / 3``.
    pattern, axis, common
        See :class:`ProcessSpec`. :class:`BiasDrift`'s ``walk`` is the same process on
        its head pattern.
    """

    kind, size_kind, size_unit = "random_walk", "accel_random_walk", "m/s^2/sqrt(s)"

    def __post_init__(self):
        from ..noise import RandomWalkProcess

        self._init_pattern()
        object.__setattr__(self, "_model", RandomWalkProcess())



@dataclass(frozen=True, eq=False, repr=False)
class GaussMarkov(ProcessSpec):
    """First-order Gauss-Markov bias of every element (or head).

    Parameters
    ----------
    size : float or str or array_like
        ``sigma``, m/s^2 (or a quantity): the stationary standard deviation.
    tc : float or str
        Correlation time, s (> 0, or a quantity such as ``'100 s'``).
    pattern, axis, common
        See :class:`ProcessSpec`.
    """

    tc: object = None
    kind, size_kind, size_unit = "gauss_markov", "acceleration", "m/s^2"

    def __post_init__(self):
        from ..noise import GaussMarkovProcess

        self._init_pattern()
        if self.tc is None:
            raise InputTypeError("tc", "GaussMarkov needs a correlation time tc (s), e.g. GaussMarkov('0.1 mg', "
                                 "tc='100 s')")
        tc = _time(self.tc, "tc", None)
        object.__setattr__(self, "tc", tc)
        object.__setattr__(self, "_model", GaussMarkovProcess(tc))

    def _extra(self):
        return f"tc {self.tc:g} s"


@dataclass(frozen=True, eq=False, repr=False)
class Quantisation(ProcessSpec):
    """Quantisation of every element's velocity increment.

    Parameters
    ----------
    size : float or str or array_like
        ``q``, m/s (or a quantity, ``'1 mm/s'``): the step of the velocity increment the
        element outputs each sample. The reading's error is ``(e_n - e_{n-1}) / dt`` with
        ``e_n`` independent and uniform in ``(-q/2, q/2)``; Allan variance
        ``3 Q^2 / tau^2`` with IEEE Std 952's ``Q = q / sqrt(12)``.
    pattern : {'independent'}
        Quantisation belongs to each element's output: independent only.
    axis : None
        Unused (the head patterns do not apply).
    common : bool
        False (the head patterns do not apply).
    """

    kind, size_kind, size_unit = "quantisation", "velocity", "m/s"

    def __post_init__(self):
        from ..noise import QuantisationProcess

        self._init_pattern()
        if self.per_head:
            raise InputError("pattern", "quantisation is a property of each element's output: 'independent' only")
        object.__setattr__(self, "_model", QuantisationProcess())
