"""The records of the analytic Allan budget: its terms, offsets, the budget itself and the gyroscope datasheet.

:func:`errbudget.analysis.allan_budget.allan_budget` makes an :class:`AllanBudget`; every name
is imported from :mod:`errbudget.analysis.allan_budget`, where it is documented.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import AllanMismatchWarning, FirstOrderWarning, InputError
from .._validate import as_array, as_choice, as_int, as_positive, validity_of
from ..model.noise import TAU_LIMIT, check_time

__all__ = ["AllanBudget", "AllanMismatchWarning", "AllanOffset", "AllanTerm", "FLICKER_FACTOR", "FirstOrderWarning",
           "GyroDatasheet", "MINIMUM_RISE", "OVER", "TAU_MAX", "sphere_directions"]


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
            raise InputError("source", f"expected one of {keys} (or a source or process name), got {source!r:.60}")
        return sel

    def _tau(self, tau):
        tau = np.atleast_1d(as_array(tau, "tau")).astype(float)
        if tau.ndim != 1 or tau.size == 0 or not np.all(tau > 0):
            raise InputError("tau", "expected averaging times > 0 s, shape (k,)")
        if np.max(tau) > TAU_LIMIT:
            raise InputError("tau", f"expected averaging times <= {TAU_LIMIT:g} s, got {float(np.max(tau)):g}")
        return tau

    def _unit(self, terms, tau, envelope=False):
        """The unit processes' Allan variances (T, R, k) at tau (multiples of dt; a periodic term's
        frequency is the rate's; ``envelope``: a periodic term's upper envelope, without its notches)."""
        R = len(self.rates)
        return np.stack([np.broadcast_to(t.model.envelope(tau, self.dt) if envelope and hasattr(t.model, "envelope")
                                         else t.model.avar(tau, self.dt), (R, len(tau))) for t in terms])

    def _check_grid(self, over):
        if over != "given" and len(self.grid) == 0:
            raise InputError("over", f"{over!r} needs the grid of directions, and every grid direction was dropped "
                             "(the estimator's linearisation is singular there); use over='given'")

    @staticmethod
    def _finite(v, tau):
        if not np.all(np.isfinite(v)):
            raise InputError("tau", f"the Allan variance up to tau = {float(np.max(tau)):g} s exceeds the float64 "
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
            raise InputError("tau_max", f"expected a time <= {TAU_LIMIT:g} s, got {tau_max:g}")
        if tau_max <= self.dt:
            raise InputError("tau_max", f"expected a time > dt = {self.dt:g} s, got {tau_max:g}")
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
            raise InputError("errors", "no noise process given, so no term dominates the Allan variance (its static "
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
            raise InputError("errors", "no noise process given, so there is no datasheet")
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
