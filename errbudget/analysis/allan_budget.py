"""The analytic Allan budget of omega_hat: the emulated gyroscope's Allan deviation, per source.

For a constant rotation omega, to first order, the error of omega_hat is a fixed
linear map of the readings' additive errors:

.. math::

    \\hat\\omega(t) - \\omega = J\\, n(t), \\qquad J = \\partial\\hat\\omega / \\partial y
    \\quad (3 \\times E),

so each noise process of the elements (:mod:`errbudget.model.noise`) reaches each
component of omega_hat as the same kind of process, scaled. Element e reads its
channel c(e) of a unit process times a coefficient ``a_e`` (its own channel, its
head's, or one channel shared by every head: :class:`errbudget.model.sources.BiasInstability`
and its kin); independent channels add in variance and the elements of a channel add
as vectors, so

.. math::

    \\sigma_i^2(\\tau) = \\sum_{\\rm terms} G_{ii}\\, \\sigma^2_{\\rm unit}(\\tau),
    \\qquad G = \\sum_c g_c g_c^T, \\quad g_c = \\sum_{e: c(e) = c} J_{:,e}\\, a_e,

with the unit process's Allan variance in closed form (exact for the simulator's
discrete series at ``tau = m dt``). Random head directions enter by their expectation
``E[b b^T] = I/3`` (as in :func:`errbudget.budget`), so a simulated run with one draw of
directions scatters about it. The paper's total deviation is ``sqrt(sum_i sigma_i^2)``.

Static errors (turn-on bias, position, misalignment, scale factor) are fixed in the body
frame, but what they multiply need not be: gravity, given in the world frame, turns in the
body frame at a constant rotation about ``u = omega/|omega|``,

.. math::

    g_b(t) = (g \\cdot u)\\, u + \\cos(|\\omega| t)\\, p + \\sin(|\\omega| t)\\, (p \\times u),
    \\qquad p = g - (g \\cdot u)\\, u,

and the readings are linear in the specific force ``s(t) = s_0 - g_b(t)``, so the
first-order error of a static error ``v`` is ``J_v(s(t)) v = m + a cos + b sin`` with
``m = J_v(s_c) v``, ``a = (J_v(s_c - p) - J_v(s_c)) v``, ``b = (J_v(s_c - p x u) - J_v(s_c)) v``
and ``s_c = s_0 - (g . u) u`` (exact: the Jacobian blocks are linear in s). The constant part
``m`` is the emulated gyroscope's constant bias (:attr:`AllanBudget.offsets`, the datasheet's
``constant_bias``: no Allan variance); the periodic part is a term of its own
(``'<source>:periodic'``) with the gains ``G = E[a a^T + b b^T]`` over the static draw and the
unit sinusoid's Allan variance in closed form (:class:`errbudget.model.noise.Periodic`). With
``seed`` the terms are those of the draw a run with that seed makes (to compare with that run).
Second-order terms (a static error times another) are left out.

The gyroscope's noise scales as ``1/|omega|`` (W is quadratic in omega), so the budget
is computed for a set of rates ``|omega|`` and, besides the given direction, on a grid
of directions (a Fibonacci sphere): :meth:`AllanBudget.avar` reduces over it to the
worst or the mean direction.

:meth:`AllanBudget.datasheet` gives the gyroscope datasheet figures (SI inside;
:mod:`errbudget.report.datasheet` renders them in gyroscope units).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import LinearisationWarning, ValidityWarning, validity_of, as_array, as_choice, as_float, as_int, as_positive, as_seed, as_vector, check_memory
from ..model.geometry import check_array
from ..model.noise import DT_RANGE, TAU_LIMIT, check_dt as _check_dt, check_time
from ..model.sources import SensorErrors, source
from .linear_budget import DOUBTFUL
from .sensitivity import _check_estimator, readings_jacobian, worst_axis_for

__all__ = ["AllanBudget", "AllanComparison", "AllanMismatchWarning", "AllanOffset", "AllanTerm", "EXACT_PARTS",
           "DT_RANGE", "FirstOrderWarning", "MINIMUM_RISE", "PROCESS_ALPHA", "TAU_LIMIT", "TAU_MAX",
           "compare_with_run", "mismatch_allowed", "GyroDatasheet", "TrajectoryAllan", "allan_budget", "sphere_directions",
           "trajectory_allan"]

class FirstOrderWarning(LinearisationWarning):
    """An analytic Allan budget where one sample of omega_hat errs by more than :data:`DOUBTFUL` of
    ``|omega|`` (:meth:`AllanBudget.sample_rms`): first order is doubtful (emitted by :func:`allan_budget`,
    also in its assumptions). A :class:`errbudget.LinearisationWarning` (hence a
    :class:`errbudget.ValidityWarning`)."""


class AllanMismatchWarning(ValidityWarning):
    """A simulated run's Allan deviation outside the analytic budget's intervals at more points than chance
    allows (:func:`compare_with_run`): the budget leaves out what the run has (a second-order term, a
    static error turning with a quantity the budget holds fixed, a process it does not model)."""


#: the longest averaging time the datasheet searches by default, s
TAU_MAX = 1e6
# TAU_LIMIT, the longest averaging time taken (1e20 s), and DT_RANGE, the sample intervals taken, are the noise
# processes' (errbudget.model.noise): one home for both
#: reductions over directions of :meth:`AllanBudget.avar`
OVER = ("given", "worst", "mean")
#: sqrt(2 ln 2 / pi): the flicker plateau of the Allan deviation per unit bias instability (IEEE Std 952)
FLICKER_FACTOR = float(np.sqrt(2.0 * np.log(2.0) / np.pi))
#: the datasheet's minimum is a minimum when the curve rises this fraction above it at a longer tau searched; else
#: the curve is flat (within the fitted flicker's ripple, < 5 %) or still falling to the end of the search
MINIMUM_RISE = 0.1


def sphere_directions(n):
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice), shape (n, 3).

    Parameters
    ----------
    n : int
        >= 1.
    """
    n = as_int(n, "n_directions", minimum=1, maximum=100000)
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + np.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


@dataclass
class AllanTerm:
    """One term of the budget: a noise process of one source, with its gains.

    Attributes
    ----------
    source : str
        The record of :data:`errbudget.model.sources.SOURCES`.
    process : str
        The kind of process (``'white'``, ``'flicker'``, ``'random_walk'``, ``'ramp'``,
        ``'gauss_markov'``, ``'quantisation'``).
    label : str
    model : object
        The unit process of :mod:`errbudget.model.noise` (its ``avar(tau, dt)``).
    gains : ndarray, shape (R, 3)
        ``G_ii`` at the given direction for each rate, (rad/s)^2 per unit Allan variance.
    grid_gains : ndarray, shape (R, D, 3)
        The same on the grid of directions.
    matrix : ndarray, shape (R, 3, 3)
        The whole ``G`` at the given direction (the components' covariance per unit
        Allan variance: they are correlated where it is not diagonal).
    """

    source: str
    process: str
    label: str
    model: object
    gains: np.ndarray
    grid_gains: np.ndarray
    matrix: np.ndarray

    @property
    def key(self):
        """``source`` for a source with one process, ``source:process`` otherwise (the bias drift's terms, the
        periodic terms of static errors): unique in a budget."""
        return self.source if self.source != "bias" and self.process != "periodic" else f"{self.source}:{self.process}"


@dataclass
class AllanOffset:
    """The constant offset of omega_hat from one static source (its part that does not turn).

    Attributes
    ----------
    source : str
        The record of :data:`errbudget.model.sources.SOURCES`.
    label : str
    matrix : ndarray, shape (R, 3, 3)
        Its second moment ``E[m m^T]`` at the given direction for each rate, (rad/s)^2 (over the
        random static draw; ``m m^T`` for given or realised values).
    grid : ndarray, shape (R, D, 3)
        The diagonal of the same on the grid of directions.
    """

    source: str
    label: str
    matrix: np.ndarray
    grid: np.ndarray


@dataclass
class GyroDatasheet:
    """The emulated gyroscope's datasheet figures at one rate (SI; rendering in :mod:`errbudget.report.datasheet`).

    Attributes
    ----------
    rate : float
        ``|omega|``, rad/s.
    over : str
        The direction: ``'given'``, ``'worst'`` or ``'mean'``.
    which : str
        The curve: ``'axis'`` (the mean of the three components' Allan variances, a
        per-axis figure) or ``'total'`` (the paper's total deviation).
    angle_random_walk : float
        N, rad/s/sqrt(Hz) (= rad/sqrt(s)); 0 without white noise.
    bias_instability : float
        B of the flicker term, rad/s (its plateau is 0.664 B between ``flicker_taus``).
    flicker_taus : tuple of float or None
        The averaging times (s) over which the flicker term is flat within 5 %.
    rate_random_walk : float
        K, rad/s^2/sqrt(Hz) (= rad/s/sqrt(s)).
    rate_ramp : float
        R, rad/s^2.
    gauss_markov : list of (float, float)
        (sigma in rad/s, correlation time in s) of each Gauss-Markov term.
    quantisation : float
        IEEE Std 952's Q (rad): Allan variance ``3 Q^2 / tau^2``.
    tau_min, sigma_min : float
        The lowest Allan deviation over ``taus`` (s, rad/s): its minimum, unless
        ``minimum_at_edge``.
    minimum_at_edge : bool
        No minimum within the taus searched: the curve does not rise :data:`MINIMUM_RISE`
        (10 %) above its lowest value at any longer tau searched. It still falls at the
        longest tau (no drift or walk large enough to turn it up within the range), or it
        is flat there (:attr:`minimum_kind` ``'floor'``: e.g. a flicker floor whose flat
        range extends past the search, where ``tau_min`` only marks the fitted flicker's
        ripple, a few 1e-5 of the value, and means nothing).
    taus : ndarray
        The averaging times searched, s.
    dominant : list of (float, str)
        At each of ``taus``, the term with the largest Allan variance (its key).
    per_source : dict
        Key of each term -> (process, label, its coefficient in the gyroscope's unit of
        that process, SI).
    periodic : list of (str, float, float)
        (key, amplitude in rad/s, frequency in Hz) of each periodic term (a static error
        times gravity turning in the body frame): rms over the axes for ``'axis'``, the
        root sum over them for ``'total'``.
    constant_bias : float
        The constant (turn-on) bias of the emulated gyroscope, rad/s: the root sum of the
        static sources' constant offsets (rms over the axes, or over their sum for
        ``'total'``); no Allan variance.
    offsets : dict
        Key of each static source -> (label, its constant offset, rad/s).
    sample_error : float
        The rms error of one sample of omega_hat over ``|omega|`` (:meth:`AllanBudget.sample_rms`):
        what first order rests on.
    validity : str
        ``'valid'``, ``'doubtful'`` or ``'invalid'`` (:func:`errbudget._validate.validity_of`).
    validity_reason : str
    floor_from : float or None
        With ``minimum_at_edge``: the shortest tau (s) from which the curve stays within
        :data:`MINIMUM_RISE` of ``sigma_min`` to the end of the search; None otherwise.
    """

    rate: float
    over: str
    which: str
    angle_random_walk: float
    bias_instability: float
    flicker_taus: tuple | None
    rate_random_walk: float
    rate_ramp: float
    gauss_markov: list
    quantisation: float
    tau_min: float
    sigma_min: float
    minimum_at_edge: bool
    taus: np.ndarray
    dominant: list
    per_source: dict = field(default_factory=dict)
    periodic: list = field(default_factory=list)
    constant_bias: float = 0.0
    offsets: dict = field(default_factory=dict)
    sample_error: float = 0.0
    validity: str = "valid"
    validity_reason: str = ""
    floor_from: float | None = None

    def __repr__(self):
        """A few lines: the rate and curve, the headline figures in gyroscope units, the lowest value, the dominant
        terms (SI in the attributes; :func:`errbudget.report.datasheet.datasheet_text` renders them all)."""
        where = {"given": "the given direction", "worst": "the worst direction", "mean": "mean over directions"}
        head = (f"GyroDatasheet(|omega| = {self.rate:g} rad/s, {where.get(self.over, self.over)}, "
                f"{'per axis' if self.which == 'axis' else 'total'}:")
        return "\n  ".join([head] + _sheet_lines(self)) + ")"

    @property
    def minimum_kind(self):
        """What ``sigma_min`` is: ``'minimum'`` (the curve rises after it within the taus searched), ``'floor'``
        (flat within :data:`MINIMUM_RISE` over at least the last decade searched) or ``'falling'`` (it still falls
        at the longest tau searched: the lowest value is an upper bound on the minimum)."""
        if not self.minimum_at_edge:
            return "minimum"
        return "floor" if self.floor_from is not None and self.floor_from <= self.taus[-1] / 10 else "falling"

    @property
    def bias_instability_from_minimum(self):
        """``sigma_min / 0.664``, rad/s: the datasheet reading of the curve's minimum."""
        return self.sigma_min / FLICKER_FACTOR


def _gyro(x, unit):
    """A gyroscope figure in its datasheet unit, 3 significant digits."""
    from ..units import from_si

    return f"{from_si(float(x), unit):.3g} {unit}"


def _sheet_lines(ds):
    """The lines of :meth:`GyroDatasheet.__repr__` (and of :meth:`AllanBudget.__repr__`'s headline)."""
    figs = []
    if ds.angle_random_walk > 0:
        figs.append(f"ARW {_gyro(ds.angle_random_walk, 'deg/sqrt(h)')}")
    if ds.bias_instability > 0:
        figs.append(f"bias instability {_gyro(ds.bias_instability, 'deg/h')}")
    if ds.rate_random_walk > 0:
        figs.append(f"rate random walk {_gyro(ds.rate_random_walk, 'deg/h/sqrt(h)')}")
    if ds.rate_ramp > 0:
        figs.append(f"rate ramp {_gyro(ds.rate_ramp, 'deg/h^2')}")
    for sigma, tc in ds.gauss_markov:
        figs.append(f"Gauss-Markov {_gyro(sigma, 'deg/h')} (tc {tc:g} s)")
    if ds.quantisation > 0:
        figs.append(f"quantisation {_gyro(ds.quantisation, 'urad')}")
    for key, amp, f in ds.periodic:
        figs.append(f"periodic {key.split(':')[0]} {_gyro(amp, 'deg/h')} at {f:.3g} Hz")
    if ds.offsets:
        figs.append(f"constant bias {_gyro(ds.constant_bias, 'deg/h')}")
    kind = ds.minimum_kind
    low = _gyro(ds.sigma_min, "deg/h")
    last = float(ds.taus[-1]) if len(ds.taus) else float("nan")
    if kind == "minimum":
        low = f"minimum {low} at tau = {ds.tau_min:.4g} s"
    elif kind == "floor":
        low = f"floor {low} from tau = {ds.floor_from:.4g} s (no minimum up to {last:.4g} s)"
    else:
        low = f"lowest {low} at tau = {ds.tau_min:.4g} s (still falling: no minimum up to {last:.4g} s)"
    runs, cur = [], None
    for tau, key in ds.dominant:
        if key != cur:
            runs.append([key, tau, tau])
            cur = key
        runs[-1][2] = tau
    dom = ", ".join(f"{k} ({a:.3g}..{b:.3g} s)" for k, a, b in runs)
    valid = [] if ds.validity == "valid" else [f"{ds.validity.upper()}: {ds.validity_reason}"]
    return [", ".join(figs) or "no noise figure", low] + ([f"dominant: {dom}"] if dom else []) + valid


#: the coefficient of a unit process in its own unit: coefficient^2 = G (the gains), for every kind but the
#: quantisation (Q^2 = G / 12: the unit process is a step q, IEEE 952's Q = q / sqrt(12))
def _coefficient(process, g):
    return float(np.sqrt(g / 12.0)) if process == "quantisation" else float(np.sqrt(g))


@dataclass
class AllanBudget:
    """The analytic Allan budget of omega_hat (see the module docstring).

    Attributes
    ----------
    array_name : str
    estimator : str
    rates : ndarray, shape (R,)
        ``|omega|``, rad/s.
    direction : ndarray, shape (3,)
        The given unit direction of omega.
    grid : ndarray, shape (D, 3)
        Unit directions for the worst and the mean.
    dt : float
        Sample interval, s (the discrete Allan variances are exact at ``tau = m dt``).
    terms : list of AllanTerm
    assumptions : list of str
    offsets : list of AllanOffset
        The static sources' constant offsets (no Allan variance).
    duration : float or None
        The run the budget stands for, s (the first-order check's random walk and ramp).
    """

    array_name: str
    estimator: str
    rates: np.ndarray
    direction: np.ndarray
    grid: np.ndarray
    dt: float
    terms: list
    assumptions: list
    offsets: list = field(default_factory=list)
    duration: float | None = None

    def __repr__(self):
        """A few lines: the array, estimator and dt, the rates and direction, the sources, and the per-axis headline
        figures at the first (and last) rate; the arrays are attributes."""
        u = ", ".join(f"{x:.3g}" for x in np.asarray(self.direction, float))
        rates = ", ".join(f"{r:g}" for r in np.asarray(self.rates, float)[:6]) + (", ..." if len(self.rates) > 6
                                                                                   else "")
        lines = [f"AllanBudget({self.array_name!r}, estimator {self.estimator!r}, dt = {self.dt:g} s",
                 f"rates {rates} rad/s along ({u}); {len(self.grid)} grid directions",
                 "sources: " + (", ".join(f"{t.key} ({t.process})" for t in self.terms) or "none")]
        for r in sorted({0, len(self.rates) - 1}) if self.terms else ():
            try:
                ds = self.datasheet(r)
            except ValueError:  # a curve beyond the float range: the attributes still hold the budget
                continue
            lines.append(f"at {ds.rate:g} rad/s, per axis: " + _sheet_lines(ds)[0])
        return "\n  ".join(lines) + ")"

    # -- queries
    def sample_rms(self, duration=None):
        """The rms error of one sample of omega_hat at the given direction, rad/s, shape (R,).

        ``sqrt(sum_terms tr(G) E[y^2])`` with each unit process's second moment
        (:meth:`errbudget.model.noise.NoiseProcess.second_moment`): white noise and the
        quantisation at ``dt``, the stationary processes at their full variance, the random
        walk and the ramp after ``duration`` (left out without it), the periodic terms at
        half their squared amplitude, and the static errors' constant offsets.

        Parameters
        ----------
        duration : float, optional
            s (> 0, at most :data:`TAU_LIMIT`).

        Returns
        -------
        ndarray, shape (R,)
            rad/s.
        """
        T = None if duration is None else check_time(as_positive(duration, "duration", "s"), "duration")
        ms = np.zeros(len(self.rates))
        for t in self.terms:
            v = t.model.second_moment(T, self.dt)
            if v is not None:
                ms += t.gains.sum(axis=1) * v
        for o in self.offsets:  # the static errors' constant part
            ms += np.trace(o.matrix, axis1=1, axis2=2)
        return np.sqrt(ms)

    def validity(self, rate_index):
        """Whether first order holds at one rate: one sample's rms error over ``|omega|`` (:meth:`sample_rms` after
        :attr:`duration`), read by :func:`errbudget._validate.validity_of`.

        Parameters
        ----------
        rate_index : int
            Index into :attr:`rates`.

        Returns
        -------
        (str, str, float)
            ``'valid'``, ``'doubtful'`` or ``'invalid'``, the reason, and the relative error.
        """
        r = as_int(rate_index, "rate_index", minimum=0, maximum=len(self.rates) - 1)
        rel = float(self.sample_rms(self.duration)[r] / self.rates[r])
        return (*validity_of(rel), rel)

    def keys(self):
        """The keys of the terms (:attr:`AllanTerm.key`), in order."""
        return [t.key for t in self.terms]

    def _select(self, source):
        if source is None:
            return list(self.terms)
        keys = self.keys()
        sel = [t for t in self.terms if t.key == source or t.source == source or t.process == source]
        if not sel:
            raise ValueError(f"source: expected one of {keys} (or a source or process name), got {source!r:.60}")
        return sel

    def _tau(self, tau):
        tau = np.atleast_1d(as_array(tau, "tau")).astype(float)
        if tau.ndim != 1 or tau.size == 0 or not np.all(tau > 0):
            raise ValueError("tau: expected averaging times > 0 s, shape (k,)")
        if np.max(tau) > TAU_LIMIT:
            raise ValueError(f"tau: expected averaging times <= {TAU_LIMIT:g} s, got {float(np.max(tau)):g}")
        return tau

    def _unit(self, terms, tau, envelope=False):
        """The unit processes' Allan variances (T, R, k) at tau (multiples of dt; a periodic term's
        frequency is the rate's; ``envelope``: a periodic term's upper envelope, without its notches)."""
        R = len(self.rates)
        return np.stack([np.broadcast_to(t.model.envelope(tau, self.dt) if envelope and hasattr(t.model, "envelope")
                                         else t.model.avar(tau, self.dt), (R, len(tau))) for t in terms])

    def _check_grid(self, over):
        if over != "given" and len(self.grid) == 0:
            raise ValueError(f"over: {over!r} needs the grid of directions, and every grid direction was dropped "
                             "(the estimator's linearisation is singular there); use over='given'")

    @staticmethod
    def _finite(v, tau):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"tau: the Allan variance up to tau = {float(np.max(tau)):g} s exceeds the float64 "
                             "range")
        return v

    def avar(self, tau, source=None, over="given", which="total", envelope=False):
        """The Allan variance of omega_hat, rad^2/s^2.

        Parameters
        ----------
        tau : float or array_like, shape (k,)
            Averaging times, s: multiples of ``dt`` (the sampled series has no others),
            up to :data:`TAU_LIMIT`.
        source : str, optional
            One term (a key of :meth:`keys`, a source or a process name); default all.
        over : {'given', 'worst', 'mean'}
            The given direction, the worst direction of the grid at each tau (largest
            Allan variance of ``which`` summed over the selected terms), or the mean over
            the grid.
        which : {'total', 'axis', 0, 1, 2}
            The paper's total (sum of the three components), their mean (per axis), or
            one component.
        envelope : bool
            Periodic terms by their upper envelope (:meth:`errbudget.model.noise.Periodic.envelope`,
            without the notches at whole periods), as the datasheet reads them.

        Returns
        -------
        ndarray, shape (R, k)
        """
        tau = self._tau(tau)
        over = as_choice(over, "over", OVER)
        self._check_grid(over)
        sel = self._select(source)
        if not sel:  # no process: zero
            return np.zeros((len(self.rates), len(tau)))
        g = np.stack([t.gains if over == "given" else t.grid_gains for t in sel])  # (T, R, [D,] 3)
        g = _reduce_components(g, which)  # (T, R[, D])
        with np.errstate(over="ignore", invalid="ignore"):
            unit = self._unit(sel, tau, envelope)  # (T, R, k)
            if over == "given":
                return self._finite(np.einsum("tr,trk->rk", g, unit), tau)
            per_dir = np.einsum("trd,trk->rdk", g, unit)
            return self._finite(per_dir.max(axis=1) if over == "worst" else per_dir.mean(axis=1), tau)

    def adev(self, tau, source=None, over="given", which="total"):
        """The Allan deviation of omega_hat, rad/s: ``sqrt(avar(...))``.

        Parameters
        ----------
        tau : float or array_like, shape (k,)
            Averaging times, s.
        source : str, optional
            One term (see :meth:`avar`); default all.
        over : {'given', 'worst', 'mean'}
        which : {'total', 'axis', 0, 1, 2}

        Returns
        -------
        ndarray, shape (R, k)
        """
        return np.sqrt(self.avar(tau, source, over, which))

    def taus(self, tau_max=None, per_decade=20):
        """A log-spaced grid of averaging times from ``dt``, s.

        Parameters
        ----------
        tau_max : float, optional
            Default: :data:`TAU_MAX` (1e6 s, 11.6 days) or 1e6 ``dt`` if longer.
        per_decade : int
        """
        tau_max = max(TAU_MAX, 1e6 * self.dt) if tau_max is None else as_positive(tau_max, "tau_max", "s")
        if tau_max > TAU_LIMIT:
            raise ValueError(f"tau_max: expected a time <= {TAU_LIMIT:g} s, got {tau_max:g}")
        if tau_max <= self.dt:
            raise ValueError(f"tau_max: expected a time > dt = {self.dt:g} s, got {tau_max:g}")
        k = as_int(per_decade, "per_decade", minimum=1, maximum=1000)
        n = int(np.ceil(np.log10(tau_max / self.dt) * k)) + 1
        return self.dt * np.unique(np.round(np.logspace(0, np.log10(tau_max / self.dt), n)))

    def dominant(self, tau, over="given", which="total"):
        """The term with the largest Allan variance at each tau.

        Parameters
        ----------
        tau : float or array_like, shape (k,)
            s.
        over : {'given', 'worst', 'mean'}
        which : {'total', 'axis', 0, 1, 2}

        Returns
        -------
        list of list of str
            R lists of k keys (:meth:`keys`).
        """
        tau = self._tau(tau)
        if not self.terms:
            raise ValueError("errors: no noise process given, so no term dominates the Allan variance (its static "
                             "errors have none)")
        per = np.stack([self.avar(tau, t.key, over, which, envelope=True) for t in self.terms])  # (T, R, k)
        keys = self.keys()
        return [[keys[i] for i in row] for row in np.argmax(per, axis=0)]

    def datasheet(self, rate_index=0, over="given", which="axis", tau_max=None):
        """The gyroscope datasheet figures at one rate.

        Parameters
        ----------
        rate_index : int
            Index into :attr:`rates`.
        over : {'given', 'worst', 'mean'}
            The given direction; the grid direction whose curve is highest at its own
            minimum (every figure then at that one direction); or the mean of the
            Allan variances over the grid.
        which : {'axis', 'total'}
            Per axis (the mean of the three components' Allan variances), or the
            paper's total.
        tau_max : float, optional
            The longest averaging time searched for the minimum (default
            :data:`TAU_MAX` or 1e6 dt if longer).

        Returns
        -------
        GyroDatasheet
        """
        r = as_int(rate_index, "rate_index", minimum=0, maximum=len(self.rates) - 1)
        over = as_choice(over, "over", OVER)
        which = as_choice(which, "which", ("axis", "total"))
        self._check_grid(over)
        taus = self.taus(tau_max)
        if not self.terms:
            raise ValueError("errors: no noise process given, so there is no datasheet")
        with np.errstate(over="ignore", invalid="ignore"):  # periodic terms by their envelope: no notch is a floor
            unit = self._finite(self._unit(self.terms, taus, envelope=True)[:, r], taus)  # (T, k)
        if over == "given":
            g = np.array([float(_reduce_components(t.gains[r], which)) for t in self.terms])
        else:
            gd = np.stack([_reduce_components(t.grid_gains[r], which) for t in self.terms])  # (T, D)
            if over == "mean":
                g = gd.mean(axis=1)
            else:  # the direction whose curve is highest at its own minimum: every figure at that direction
                d = int(np.argmax((np.einsum("td,tk->dk", gd, unit)).min(axis=1)))
                g = gd[:, d]
        with np.errstate(over="ignore", invalid="ignore"):
            per = self._finite(g[:, None] * unit, taus)  # (T, k)
            total = np.sqrt(self._finite(per.sum(axis=0), taus))
        k = int(np.argmin(total))
        rise = (1.0 + MINIMUM_RISE) * total[k]
        at_edge = bool(total[-1] <= rise)  # no rise of MINIMUM_RISE after the lowest value: no minimum in the range
        floor_from = None
        if at_edge:
            above = np.flatnonzero(total > rise)
            floor_from = float(taus[0 if above.size == 0 else int(above[-1]) + 1])
        keys = self.keys()
        coef, gm, periodic, flicker_taus = {}, [], [], None
        sums = dict.fromkeys(("white", "flicker", "random_walk", "ramp", "quantisation"), 0.0)
        for t, gt in zip(self.terms, g):
            coef[t.key] = (t.process, t.label, _coefficient(t.process, gt))
            if t.process == "gauss_markov":
                gm.append((float(np.sqrt(gt)), float(t.model.tc)))
            elif t.process == "periodic":
                periodic.append((t.key, float(np.sqrt(gt)), float(self.rates[r] / (2 * np.pi))))
            else:
                sums[t.process] += gt
            if t.process == "flicker":
                flicker_taus = (float(t.model.tau_min), float(t.model.tau_max))
        dom = [keys[i] for i in np.argmax(per, axis=0)]
        offsets = {}
        for o in self.offsets:
            if over == "given":
                v = float(_reduce_components(np.diag(o.matrix[r]), which))
            else:
                gd = _reduce_components(o.grid[r], which)
                v = float(gd.mean() if over == "mean" else gd[d])
            offsets[o.source] = (o.label, float(np.sqrt(max(v, 0.0))))
        constant = float(np.sqrt(sum(v**2 for _, v in offsets.values())))
        validity, reason, rel = self.validity(r)
        return GyroDatasheet(float(self.rates[r]), over, which, _coefficient("white", sums["white"]),
                             _coefficient("flicker", sums["flicker"]), flicker_taus,
                             _coefficient("random_walk", sums["random_walk"]), _coefficient("ramp", sums["ramp"]), gm,
                             _coefficient("quantisation", sums["quantisation"]), float(taus[k]), float(total[k]),
                             at_edge, taus, list(zip(taus.tolist(), dom)), coef, periodic, constant, offsets, rel,
                             validity, reason, floor_from)


def _reduce_components(g, which):
    """Gains (..., 3) -> (...) for ``which``."""
    if isinstance(which, str):
        which = as_choice(which, "which", ("total", "axis"))
        return g.sum(axis=-1) if which == "total" else g.mean(axis=-1)
    i = as_int(which, "which", minimum=0, maximum=2)
    return g[..., i]


#: the power-law noise type (alpha of the rate PSD, NIST SP 1065) whose edf a point dominated by a process takes
#: (a ramp and a sinusoid are deterministic: their points take random-walk FM's edf, the smallest, hence the widest
#: interval)
PROCESS_ALPHA = {"white": 0, "flicker": -1, "random_walk": -2, "ramp": -2, "quantisation": 2, "periodic": -2}


@dataclass
class AllanComparison:
    """A measured Allan deviation (a simulated run) against the analytic budget, point by point.

    Attributes
    ----------
    tau : ndarray, shape (k,)
        s.
    measured, analytic : ndarray, shape (k,)
        The deviation of ``which`` (rad/s): the run's, the budget's.
    edf : ndarray, shape (k,)
        Equivalent degrees of freedom of each measured point: Greenhall's
        (:func:`errbudget.analysis.allan.edf_greenhall`) for the noise type of the
        point's dominant term (:data:`PROCESS_ALPHA`; Gauss-Markov: random-walk FM below
        its correlation time, white FM above), and for the total the edf of a sum of the
        correlated components, ``nu (sum lambda)^2 / sum lambda^2`` over the eigenvalues
        of the budget's 3 x 3 covariance at that tau.
    lo, hi : ndarray, shape (k,)
        The chi-squared interval of the measured point at level ``ci`` (rad/s).
    dominant : list of str
    ci : float
    min_edf : float
    """

    tau: np.ndarray
    measured: np.ndarray
    analytic: np.ndarray
    edf: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    dominant: list
    ci: float
    min_edf: float

    @property
    def used(self):
        """Points with ``edf >= min_edf`` (bool, (k,))."""
        return self.edf >= self.min_edf

    @property
    def inside(self):
        """The analytic value inside the measured point's interval (bool, (k,))."""
        return (self.analytic >= self.lo) & (self.analytic <= self.hi)

    @property
    def n_used(self):
        return int(self.used.sum())

    @property
    def n_outside(self):
        """Used points whose interval misses the analytic value."""
        return int((self.used & ~self.inside).sum())

    @property
    def expected_outside(self):
        """``(1 - ci) n_used``: what the level leaves outside by chance."""
        return (1.0 - self.ci) * self.n_used

    @property
    def ratio(self):
        """``analytic / measured`` (k,)."""
        return self.analytic / self.measured

    def worst_ratio(self):
        """The used point's ratio farthest from 1 (in log), or nan without one."""
        r = self.ratio[self.used]
        return float(r[np.argmax(np.abs(np.log(r)))]) if r.size else float("nan")


def compare_with_run(budget, adev, which="total", ci=0.99, min_edf=10.0, rate_index=0):
    """Compare a simulated run's Allan deviation with the analytic budget at the run's taus.

    Parameters
    ----------
    budget : AllanBudget
        Of the run's array, errors, rotation (the given direction) and ``dt``.
    adev : errbudget.analysis.allan.AllanDeviation
        Of ``omega_hat - omega`` of the run (three components).
    which : {'total', 0, 1, 2}
    ci : float
        Confidence level of the intervals, in (0, 1).
    min_edf : float
        Points with fewer degrees of freedom are reported but not counted.
    rate_index : int

    Returns
    -------
    AllanComparison

    Warns
    -----
    FirstOrderWarning
        When one sample of omega_hat errs by more than :data:`DOUBTFUL` of ``|omega|``
        over the run (:meth:`AllanBudget.sample_rms` after the run's length).
    """
    from scipy.stats import chi2

    from .allan import AllanDeviation, edf_greenhall

    if not isinstance(budget, AllanBudget):
        raise TypeError(f"budget: expected an AllanBudget, got {type(budget).__name__}")
    if not isinstance(adev, AllanDeviation):
        raise TypeError(f"adev: expected an AllanDeviation, got {type(adev).__name__}")
    ci = as_float(ci, "ci")
    if not 0 < ci < 1:
        raise ValueError(f"ci: expected a level in (0, 1), got {ci!r}")
    min_edf = as_float(min_edf, "min_edf")
    if not budget.terms:
        raise ValueError("budget: its errors have no noise process, so it has no Allan deviation to compare with")
    r = as_int(rate_index, "rate_index", minimum=0, maximum=len(budget.rates) - 1)
    tau = np.asarray(adev.tau, float)
    m = np.asarray(adev.m)
    if adev.dev.shape[1] != 3:
        raise ValueError(f"adev: expected three components, got {adev.dev.shape[1]}")
    if not np.allclose(tau / budget.dt, m, rtol=1e-9):
        raise ValueError(f"adev: its tau0 differs from the budget's dt = {budget.dt:g} s")
    T = (int(adev.n_phase) - 1) * budget.dt
    rel = float(budget.sample_rms(T)[r] / budget.rates[r])
    if rel > DOUBTFUL:
        warnings.warn(f"first order is doubtful over this run: one sample of omega_hat errs by {rel:.3g} of |omega| "
                      f"= {budget.rates[r]:.3g} rad/s after {T:g} s (more than {DOUBTFUL:g}); the comparison measures "
                      "the nonlinearity", FirstOrderWarning, stacklevel=2)
    unit = budget._unit(budget.terms, tau)[:, r]  # (T, k)
    C = np.einsum("tij,tk->kij", np.stack([t.matrix[r] for t in budget.terms]), unit)  # (k, 3, 3)
    per = np.stack([np.trace(t.matrix[r]) * u for t, u in zip(budget.terms, unit)])  # (T, k)
    dom = np.argmax(per, axis=0)
    alpha = np.array([_alpha_of(budget.terms[d], t) for d, t in zip(dom, tau)])
    nu = np.array([edf_greenhall(a, 2, int(q), int(adev.n_phase)) for a, q in zip(alpha, m)])
    if isinstance(which, str):
        as_choice(which, "which", ("total",))
        lam = np.clip(np.linalg.eigvalsh(C), 0, None)
        s1, s2 = lam.sum(axis=1), (lam**2).sum(axis=1)
        edf = nu * np.where(s2 > 0, s1**2 / np.where(s2 > 0, s2, 1.0), 1.0)
        measured, analytic = np.asarray(adev.total), np.sqrt(np.trace(C, axis1=1, axis2=2))
    else:
        i = as_int(which, "which", minimum=0, maximum=2)
        edf, measured, analytic = nu, np.asarray(adev.dev[:, i]), np.sqrt(C[:, i, i])
    lo = measured * np.sqrt(edf / chi2.ppf(0.5 + ci / 2, edf))
    hi = measured * np.sqrt(edf / chi2.ppf(0.5 - ci / 2, edf))
    keys = budget.keys()
    out = AllanComparison(tau, measured, analytic, edf, lo, hi, [keys[d] for d in dom], ci, float(min_edf))
    allowed = mismatch_allowed(out.n_used, ci)
    if out.n_outside > allowed:
        k = int(np.flatnonzero(out.used & ~out.inside)[np.argmax(np.abs(np.log(out.ratio[out.used & ~out.inside])))])
        warnings.warn(f"the simulated run's Allan deviation lies outside the analytic budget's {ci:.0%} intervals at "
                      f"{out.n_outside} of {out.n_used} points with edf >= {min_edf:g} (chance allows {allowed}); the "
                      f"worst is {out.ratio[k]:.3g} times the budget at tau = {tau[k]:g} s (dominated there by "
                      f"{out.dominant[k]!r}): the budget leaves out what the run has", AllanMismatchWarning,
                      stacklevel=2)
    return out


def mismatch_allowed(n_used, ci):
    """The most points outside their ``ci`` intervals that chance explains: the 99.9 % quantile of
    ``Binomial(n_used, 1 - ci)`` (the points are taken as independent; neighbouring taus are correlated,
    which widens the real spread, so this errs towards warning).

    Parameters
    ----------
    n_used : int
    ci : float
        In (0, 1).

    Returns
    -------
    int
    """
    from scipy.stats import binom

    return int(binom.ppf(0.999, int(n_used), 1.0 - float(ci))) if n_used > 0 else 0


def _alpha_of(term, tau):
    if term.process == "gauss_markov":
        return -2 if tau < term.model.tc else 0
    return PROCESS_ALPHA[term.process]


def allan_budget(array, errors, omega=None, rates=None, direction=None, estimator="rotated", dt=0.25,
                 n_directions=200, duration=None, seed=None):
    """The analytic Allan budget of omega_hat at a constant rotation (see the module docstring).

    Parameters
    ----------
    array : errbudget.Array
    errors : SensorErrors
        Its processes (white noise, bias drift and walk, bias instability, random
        walk, Gauss-Markov, quantisation) make the terms; static sources have none.
    omega : array_like, shape (3,), optional
        The rotation, rad/s (non-zero): one rate ``|omega|`` in its direction.
    rates : array_like, shape (R,), optional
        Rates ``|omega|`` (rad/s, > 0) instead of ``omega``, along ``direction``.
    direction : array_like, shape (3,), optional
        With ``rates``: the direction of omega (default ``(1, 1, 1)/sqrt(3)``).
    estimator : str
        A name of :data:`errbudget.estimation.protocol.ESTIMATORS`.
    dt : float
        Sample interval, s (default 0.25, the simulator's): white noise given per
        sample has density ``sigma sqrt(dt)``, and the Allan variances are exact for
        the simulated series at ``tau = m dt``.
    n_directions : int
        Directions of the grid for the worst and the mean (default 200).
    duration : float, optional
        The length of the run the budget stands for, s (> 0, at most :data:`TAU_LIMIT`): the first-order check
        (:meth:`AllanBudget.sample_rms`) then includes the random walk and the ramp
        after that time (without it they are left out of the check).
    seed : int or sequence of int or numpy.random.SeedSequence, optional
        The static errors' terms (constant offsets, periodic terms) for the draw that
        :func:`errbudget.simulate` with this seed makes (to compare with that run); default
        their expectation over the random draws (the design's budget). Processes with
        random head directions keep their expectation either way.

    Returns
    -------
    AllanBudget

    Raises
    ------
    ValueError, TypeError
        Naming the parameter (``omega`` where the estimator's linearisation is
        singular).

    Examples
    --------
    >>> import errbudget as eb
    >>> b = eb.allan_budget(eb.Array.paper(1.0), eb.SensorErrors.paper(), [0.5, 0.5, 0.5])
    >>> b.keys()
    ['noise', 'bias:ramp']
    """
    check_array(array)
    if not isinstance(errors, SensorErrors):
        raise TypeError(f"errors: expected SensorErrors, got {type(errors).__name__}")
    est = _check_estimator(estimator)
    est.check(array)
    dt = _check_dt(dt)
    T = None if duration is None else check_time(as_positive(duration, "duration", "s"), "duration")
    if (omega is None) == (rates is None):
        raise ValueError("omega: give either omega (rad/s, shape (3,)) or rates (|omega|, rad/s) with a direction")
    if omega is not None:
        if direction is not None:
            raise ValueError("direction: give it with rates, not with omega")
        w = as_vector(omega, "omega")
        speed = float(np.hypot.reduce(w))
        if not speed > 0:
            raise ValueError("omega: |omega| = 0; the gyroscope's budget needs a rotation")
        rates_a, u = np.array([speed]), w / speed
    else:
        rates_a = np.atleast_1d(as_positive(rates, "rates", "rad/s", scalar=False)).astype(float)
        if rates_a.ndim != 1 or rates_a.size == 0:
            raise ValueError(f"rates: expected one or more rates, shape (R,), got {rates_a.shape}")
        u = np.ones(3) / np.sqrt(3.0) if direction is None else as_vector(direction, "direction")
        nu = float(np.hypot.reduce(u))
        if not nu > 0:
            raise ValueError("direction: expected a non-zero vector")
        u = u / nu
    grid = sphere_directions(n_directions)
    R, D = len(rates_a), len(grid)
    dirs = np.concatenate([u[None], grid])  # (1 + D, 3)
    w_all = (rates_a[:, None, None] * dirs[None]).reshape(-1, 3)  # rate-major
    assumptions = ["constant rotation, first order in every process and static error; independent channels add "
                   "in variance; not modelled: a rotation that changes (errbudget.trajectory_allan), the readings' "
                   "range"]
    sigma = None
    if est.consumes == "readings":
        from ..model.sources import white_sigma_of

        try:
            real0 = errors.realize(array, np.random.default_rng(0), np.ones(3) / np.sqrt(3))
        except ValueError as exc:
            raise ValueError(f"errors: {exc}") from None
        s = white_sigma_of(real0.values, dt)
        sigma = s if np.all(s > 0) else None
    with np.errstate(all="ignore"):  # the given direction is refused if singular, grid directions dropped
        try:
            J = readings_jacobian(array, w_all, est, sigma).reshape(R, 1 + D, 3, -1)
            ok = np.ones(1 + D, bool)
        except ValueError:
            J, ok = _grid_jacobians(array, w_all, est, sigma, R, D)
    if not ok.all():
        assumptions.append(f"{int((~ok).sum())} of {D} grid directions dropped: the estimator's linearisation is "
                           "singular there")
    rows_ok = np.broadcast_to(ok, (R, 1 + D)).reshape(-1)
    worst = worst_axis_for(errors, array, w_all[rows_ok], est)
    if worst is not None and not rows_ok.all():  # the dropped directions' rows are never read: any axis
        full = np.broadcast_to(worst[0], (len(w_all), 3)).copy()
        full[rows_ok] = worst
        worst = full
    try:
        real = errors.realize(array, np.random.default_rng(0), None if worst is None else worst[0])
    except ValueError as exc:  # a size of the wrong length for this array: the errors do not fit it
        raise ValueError(f"errors: {exc}") from None
    ctx = {"array": array, "dt": dt, "worst_axes": worst}
    E = array.n_elements
    terms = []
    with np.errstate(over="ignore", invalid="ignore"):  # gains beyond float range: refused or dropped below
        raw = [t for src in errors.active_sources() for t in src.allan_terms(errors, real.values, J.reshape(-1, 3, E),
                                                                             ctx)]
        static_raw, offsets_raw = _static_terms(array, errors, est, rates_a, dirs, w_all, real, seed, u, ctx,
                                                assumptions)
    raw += static_raw
    for t in raw:
        diag = np.einsum("nii->ni", t["gains"]).reshape(R, 1 + D, 3)
        grid_g = diag[:, 1:][:, ok[1:]]
        terms.append(AllanTerm(t["source"], t["process"], t["label"], t["model"], diag[:, 0].copy(),
                               grid_g.copy(), t["gains"].reshape(R, 1 + D, 3, 3)[:, 0].copy()))
    bad_given = [t for t in terms if not np.all(np.isfinite(t.matrix))]
    if bad_given:
        raise ValueError(f"omega: the linearisation at the given direction "
                         f"{np.array2string(u, precision=6)} is (nearly) singular for the {est.name!r} estimator: the "
                         f"gains of {bad_given[0].key!r} exceed the float range (a direction in or near a plane where "
                         "the estimator loses omega); the simulator gives the error there")
    if terms:
        keep = np.all([np.all(np.isfinite(t.grid_gains), axis=(0, 2)) for t in terms], axis=0)  # (D',)
        if not keep.all():
            assumptions.append(f"{int((~keep).sum())} more grid directions dropped: their gains exceed the float range")
            for t in terms:
                t.grid_gains = t.grid_gains[:, keep]
            grid_kept = grid[ok[1:]][keep]
        else:
            grid_kept = grid[ok[1:]]
    else:
        grid_kept = grid[ok[1:]]
    if not terms:
        assumptions.append("no noise process given: the Allan deviation is zero")
    offsets = []
    for o in offsets_raw:
        M = o["matrix"].reshape(R, 1 + D, 3, 3)
        grid_o = np.einsum("rdii->rdi", M[:, 1:][:, ok[1:]])
        if terms and not keep.all():
            grid_o = grid_o[:, keep]
        offsets.append(AllanOffset(o["source"], o["label"], M[:, 0].copy(), grid_o.copy()))
    out = AllanBudget(array.name, est.name, rates_a, u, grid_kept, dt, terms, assumptions, offsets, T)
    rel = out.sample_rms(T) / rates_a
    if np.any(rel > DOUBTFUL):
        i = int(np.argmax(rel))
        what = ("the random walk and the ramp left out: give duration" if T is None else
                f"the random walk and the ramp after {T:g} s")
        msg = (f"first order is doubtful: one sample of omega_hat errs by {rel[i]:.3g} of |omega| = "
               f"{rates_a[i]:.3g} rad/s (more than {DOUBTFUL:g}; the stationary processes at their full variance, "
               f"{what}); the simulator gives the error there")
        assumptions.append(msg)
        warnings.warn(msg, FirstOrderWarning, stacklevel=2)
    return out


def _static_terms(array, errors, est, rates, dirs, w_all, real, seed, u, ctx, assumptions):
    """The static errors at a constant rotation: their periodic terms (a list of :func:`allan_budget`'s raw terms)
    and their constant offsets (dicts with ``source``, ``label``, ``matrix`` (n, 3, 3)); see the module docstring.

    ``w_all`` (n, 3) are the rows (rate-major over ``dirs``); ``seed`` None takes the expectation over the random
    draw (each source's budget rows, :meth:`errbudget.model.sources.Source.moments`, with the blocks of the
    periodic part in place of J: the rows are linear in J), a seed the draw of that run.
    """
    static = [src for src in errors.active_sources() if src.kind == "static" or src.name == "turn_on_bias"]
    if not static:
        assumptions.append("no static error given (turn-on bias, position, misalignment, scale factor): no constant "
                           "bias, no periodic term")
        return [], []
    if est.consumes != "W":
        assumptions.append(f"static errors left out: the {est.name!r} estimator has no compiled Jacobians of them "
                           "(use the simulator)")
        return [], []
    from .compiled import compiled_for

    comp = compiled_for(array, est.name)
    n = len(w_all)
    s0 = np.zeros(3) if errors.specific_force is None else np.asarray(errors.specific_force, float)
    g = np.zeros(3) if errors.gravity is None else np.asarray(errors.gravity, float)
    D1 = len(dirs)
    ud = np.tile(dirs, (len(rates), 1))  # (n, 3): the direction of each row
    g_par = (ud @ g)[:, None] * ud
    p = g - g_par
    q = np.cross(p, ud)
    sc = s0 - g_par
    _, Jc = comp.jacobians_many(w_all, None, sc)
    turning = bool(np.any(np.abs(p) > 0))
    if turning:
        _, Ja = comp.jacobians_many(w_all, None, sc - p)
        _, Jb = comp.jacobians_many(w_all, None, sc - q)
    realised = None
    if seed is not None:
        from ..model.motion import ConstantRotation
        from .simulation import static_errors

        realised = static_errors(array, ConstantRotation(rates[0] * u), errors, seed, est.name).values
    ctx = {**ctx, "average": 1, "duration": None, "s_force": sc, "assumptions": []}

    from ..model.noise import Periodic

    def outer(m):
        return np.einsum("ni,nj->nij", m, m)

    def second_moment(src, blk):
        """E[m m^T] (n, 3, 3) of the offset ``blk @ v`` over the random draw."""
        rows = src.moments(errors, real.values, blk, {**ctx, "blocks": {**Jc, "noise": blk}})
        return sum((r["covariance"] + outer(r["offset"])) for r in rows)

    def block(src, J):
        return J["noise"] if src.name == "turn_on_bias" else J[src.name]

    def turns(src):
        """The source multiplies the specific force (not the position error, W r; not the turn-on bias)."""
        if not turning or src.name == "turn_on_bias":
            return False
        d = np.max(np.abs(Ja[src.name] - Jc[src.name])) + np.max(np.abs(Jb[src.name] - Jc[src.name]))
        return bool(d > 1e-12 * (np.max(np.abs(Jc[src.name])) + np.max(np.abs(Ja[src.name]))))

    offsets, periodic = [], []
    if realised is None:  # independent draws: each source's terms add in variance
        for src in static:
            label = src.describe(errors)
            offsets.append({"source": src.name, "label": label, "matrix": second_moment(src, block(src, Jc))})
            if turns(src):
                G = (second_moment(src, Ja[src.name] - Jc[src.name])
                     + second_moment(src, Jb[src.name] - Jc[src.name]))
                periodic.append({"source": src.name, "process": "periodic",
                                 "label": f"{label} x gravity turning at |omega|", "model": Periodic(rates),
                                 "gains": G})
    else:  # one draw: its offsets add as vectors, its sinusoids (one frequency) coherently
        def v_of(src):
            return realised["turn_on_offsets"] if src.name == "turn_on_bias" else src.block_vector(realised)

        m = sum(np.einsum("nik,k->ni", block(src, Jc), v_of(src)) for src in static)
        offsets.append({"source": "static", "label": "static errors, the run's draw", "matrix": outer(m)})
        moving = [src for src in static if turns(src)]
        if moving:
            a = sum(np.einsum("nik,k->ni", Ja[src.name] - Jc[src.name], v_of(src)) for src in moving)
            b = sum(np.einsum("nik,k->ni", Jb[src.name] - Jc[src.name], v_of(src)) for src in moving)
            periodic.append({"source": "static", "process": "periodic",
                             "label": f"{', '.join(src.name.replace('_', ' ') for src in moving)} x gravity turning "
                                      "at |omega|, the run's draw", "model": Periodic(rates),
                             "gains": outer(a) + outer(b)})
    names = ", ".join(src.name.replace("turn_on", "turn-on").replace("_", " ") for src in static)
    what = "the expectation over their random draw" if realised is None else "the draw of the run with this seed"
    if turning:
        assumptions.append(f"static errors ({names}): constant offsets (the constant bias, no Allan variance) and, "
                           f"where they multiply gravity turning in the body frame, sinusoids at |omega|/(2 pi) "
                           f"(closed form), {what}; static error x static error (second order) left out")
    else:
        assumptions.append(f"static errors ({names}): constant offsets (the constant bias, no Allan variance), "
                           f"{what}; nothing turns in the body frame (no gravity)")
    return periodic, offsets


def _grid_jacobians(array, w_all, est, sigma, R, D):
    """Jacobians direction by direction, marking the grid's where the linearisation is singular (the given
    direction's, index 0, is refused: a ValueError naming omega)."""
    E = array.n_elements
    J = np.zeros((R, 1 + D, 3, E))
    ok = np.ones(1 + D, bool)
    w = w_all.reshape(R, 1 + D, 3)
    J[:, 0] = readings_jacobian(array, w[:, 0], est, sigma)
    for d in range(1, 1 + D):
        try:
            J[:, d] = readings_jacobian(array, w[:, d], est, sigma)
        except ValueError:
            ok[d] = False
    return J, ok


# ----------------------------------------------------------------------------- time-varying motion
#: parts of :class:`TrajectoryAllan` that are exact (to first order) and those approximate
EXACT_PARTS = ("white", "deterministic")


@dataclass
class TrajectoryAllan:
    """The linearised route along a trajectory (:func:`trajectory_allan`).

    Attributes
    ----------
    tau : ndarray, shape (k,)
        Averaging times, s.
    m : ndarray of int, shape (k,)
    n_terms : ndarray of int, shape (k,)
        Second differences behind each point.
    series : errbudget.analysis.allan.AllanDeviation
        The Allan deviation of one realisation of the linearised error series
        ``J(t) n(t)`` (plus the deterministic part), from the same random streams as
        :func:`errbudget.simulate` with the same seed (so it can be compared with the
        simulated run sample by sample).
    parts : dict of ndarray, each (k, 3)
        The expected Allan variance per component: ``'white'`` (exact: the sum over the
        windows of the time-varying variance ``sum_e J_ie(t)^2 sigma_e^2``),
        ``'deterministic'`` (exact: the bias ramp and the static errors through
        ``J(t)``, a series without randomness), and one entry per other process
        (approximate: its time-mean gain ``mean_t G_ii(t)`` times its unit Allan
        variance, exact only when J does not change).
    exact : tuple of str
        The keys of ``parts`` that are exact.
    error : ndarray, shape (n, 3)
        The linearised error series, rad/s.
    """

    tau: np.ndarray
    m: np.ndarray
    n_terms: np.ndarray
    series: object
    parts: dict
    exact: tuple
    error: np.ndarray

    def expected(self, which="total", parts=None):
        """The expected Allan variance, rad^2/s^2, shape (k,) (or (k, 3) for ``which='components'``).

        Parameters
        ----------
        which : {'total', 'axis', 'components'}
        parts : list of str, optional
            Keys of :attr:`parts` (default all).
        """
        keys = list(self.parts) if parts is None else list(parts)
        bad = [k for k in keys if k not in self.parts]
        if bad:
            raise ValueError(f"parts: expected keys of {sorted(self.parts)}, got {bad[0]!r:.60}")
        v = sum((self.parts[k] for k in keys), np.zeros((len(self.tau), 3)))
        which = as_choice(which, "which", ("total", "axis", "components"))
        return v.sum(axis=1) if which == "total" else v.mean(axis=1) if which == "axis" else v


def trajectory_allan(array, motion, errors, duration, dt=0.25, estimator="rotated", seed=0, taus="octave",
                     chunk=4096):
    """The Allan deviation of omega_hat along a trajectory, by the linearised route.

    ``omega_hat(t) - omega(t) = J(t) n(t) + J_static(t) v``, with ``J(t) = d omega_hat /
    d y`` from the compiled Jacobians at the trajectory's ``omega(t), alpha(t)`` and specific
    force ``s(t)`` (gravity turning with the body as in the simulator, so that the static
    errors that multiply it are periodic here too)
    (:class:`errbudget.analysis.compiled.CompiledArray`), ``n(t)`` the sensors' additive
    processes drawn from the streams :func:`errbudget.simulate` draws them from (same
    seed, same numbers), and the static errors ``v`` through their own blocks.

    Parameters
    ----------
    array : errbudget.Array
    motion : errbudget.model.motion.Motion
    errors : SensorErrors
    duration, dt : float
        s, as for :func:`errbudget.simulate`.
    estimator : {'rotated', 'naive', 'nullspace', 'nullspace_trace'}
    seed : int or sequence of int or numpy.random.SeedSequence
    taus : str or array_like
        As for :func:`errbudget.analysis.allan.oadev`.
    chunk : int
        Samples per evaluation of the Jacobians.

    Returns
    -------
    TrajectoryAllan

    Raises
    ------
    ValueError, TypeError
        Naming the parameter; ``motion``: ``|omega| = 0`` at a sample (the estimator's
        first-order sensitivity needs a direction of omega), or a singular linearisation.
    """
    from ..model.readings import ReadingModel
    from .allan import oadev
    from .compiled import compiled_for
    from .simulation import N_STREAMS, _check_models, _realize, sample_count

    errors = _check_models(array, motion, errors)
    est = _check_estimator(estimator)
    if est.consumes != "W":
        raise ValueError(f"estimator: the trajectory route uses the compiled Jacobians of an estimator from W, not "
                         f"{est.name!r}")
    n = sample_count(duration, dt)
    dt = _check_dt(dt)
    if n < 3:
        raise ValueError(f"duration: {n} sample(s) of dt = {dt:g} s; an Allan deviation needs at least 3")
    check_memory(8.0 * n * 3 * 4, "duration", f"the error series of {n:.4g} samples (three components, kept with "
                 "their white variance, deterministic part and phase)")
    motion.check_duration((n - 1) * dt)
    chunk = as_int(chunk, "chunk", minimum=1, maximum=1 << 20)
    streams = as_seed(seed).spawn(N_STREAMS)
    real = _realize(array, motion, errors, streams, est.name)
    model = ReadingModel(array, real, dt, streams)
    from ..model.readings import fill_x_true

    comp = compiled_for(array, est.name)
    sf = np.asarray(real.specific_force, float)
    g = np.asarray(real.gravity, float)
    gb = g.copy() if np.any(g != 0) else np.zeros(0)  # gravity in the body frame, turned sample by sample
    vals = real.values
    k = array.sensor
    ramp = None
    if errors.bias is not None and errors.bias.rate > 0:
        ramp = vals["bias_rate"][k] * np.sum(array.directions * vals["bias_directions"][k], axis=1)  # (E,)
    from ..model.sources import white_sigma_of

    sig2 = white_sigma_of(vals, dt) ** 2  # (E,)
    static = [(src.name, src.block_vector(vals)) for src in errors.active_sources()
              if src.kind == "static" and src.block_vector(vals) is not None and np.any(src.block_vector(vals) != 0)]
    w0 = motion.sample(np.zeros(1))[0][0]
    worst = worst_axis_for(errors, array, w0, est.name)
    ctx = {"array": array, "dt": dt, "worst_axes": None if worst is None else worst[None]}
    colored = [s for s in errors.active_sources() if s.kind == "process"]
    err = np.empty((n, 3))
    det = np.zeros((n, 3))
    v_white = np.empty((n, 3))
    gsum, models = {}, {}
    for n0 in range(0, n, chunk):
        m = min(chunk, n - n0)
        t = (n0 + np.arange(m)) * dt
        om, al = motion.sample(t)
        om, al = np.ascontiguousarray(om, float), np.ascontiguousarray(al, float)
        at_rest = np.all(om == 0, axis=1)
        if np.any(at_rest):  # the Jacobians' own refusal would name their omega, not a parameter of this function
            i = int(np.flatnonzero(at_rest)[0])
            raise ValueError(f"motion: |omega| = 0 at t = {t[i]:g} s; the {est.name!r} estimator's first-order "
                             "sensitivity needs a direction of omega (the centripetal estimators do not observe "
                             "omega at rest), so the linearised route has no Allan deviation there; use "
                             "errbudget.simulate and errbudget.analysis.allan.oadev of its error")
        X = np.empty((m, 12))
        fill_x_true(om, al, sf, gb, dt, X)  # the specific force of each sample, gravity turning with the body
        with np.errstate(all="ignore"):  # a singular linearisation: refused just below
            _, J = comp.jacobians_many(om, al, X[:, 9:12])
        Jn = J["noise"]  # (m, 3, E)
        if not np.all(np.isfinite(Jn)):
            i = int(np.flatnonzero(~np.all(np.isfinite(Jn.reshape(m, -1)), axis=1))[0])
            raise ValueError(f"motion: at t = {t[i]:g} s, omega = {np.array2string(np.asarray(om[i]), precision=6)} "
                             f"rad/s, the {est.name!r} estimator has no finite first-order sensitivity (singular "
                             "there); the simulator gives the error")
        add = model.additive(n0, m)
        err[n0:n0 + m] = np.einsum("nie,ne->ni", Jn, add)
        v_white[n0:n0 + m] = np.einsum("nie,e->ni", Jn**2, sig2)
        for name, v in static:  # not in the readings' additive part: added to the error series
            det[n0:n0 + m] += J[name] @ v
        err[n0:n0 + m] += det[n0:n0 + m]
        if ramp is not None:  # in the additive part already: only in the deterministic series
            det[n0:n0 + m] += np.einsum("nie,e->ni", Jn, ramp) * t[:, None]
        for src in colored:
            for term in src.allan_terms(errors, vals, Jn, ctx):
                if term["process"] in ("white", "ramp"):
                    continue  # exact parts
                key = term["source"] if term["source"] != "bias" else f"bias:{term['process']}"
                g = np.einsum("nii->ni", term["gains"]).sum(axis=0)
                gsum[key] = gsum.get(key, 0.0) + g
                models[key] = term["model"]
    series = oadev(err, dt, taus)
    ms, N = np.asarray(series.m), n
    # white, exact: E sigma^2(m) = sum_{j=2m}^{N} (C_j - C_{j-2m}) / (2 m^2 (N + 1 - 2m)), C the cumulative variance
    C = np.concatenate([np.zeros((1, 3)), np.cumsum(v_white, axis=0)])
    white = np.stack([(C[2 * q:].sum(axis=0) - C[:N + 1 - 2 * q].sum(axis=0)) / (2.0 * q * q * (N + 1 - 2 * q))
                      for q in ms])
    parts = {"white": white}
    det_dev = oadev(det, dt, series.m * dt) if np.any(det != 0) else None
    parts["deterministic"] = np.zeros_like(white) if det_dev is None else np.asarray(det_dev.dev) ** 2
    for key, g in gsum.items():
        parts[key] = (g / n)[None, :] * models[key].avar(ms * dt, dt)[:, None]
    return TrajectoryAllan(np.asarray(series.tau), ms, np.asarray(series.n_terms), series, parts, EXACT_PARTS, err)

