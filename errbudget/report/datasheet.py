"""The emulated gyroscope's datasheet, rendered from an analytic Allan budget (the budget is data).

:func:`accelerometer_rows`
    The accelerometer datasheet the budget came from: each noise process of
    :class:`errbudget.SensorErrors` in accelerometer units.
:func:`datasheet_rows`, :func:`datasheet_text`
    A :class:`errbudget.analysis.allan_budget.GyroDatasheet` per rate in gyroscope
    units (deg/sqrt(h), deg/h, deg/h/sqrt(h), deg/h^2, rad/s/day), beside the
    accelerometer's figures.
:func:`allan_figure`
    The analytic Allan deviation per source and the total (a matplotlib Figure), one
    panel per rate.
:func:`gyroscope_text`
    A classical gyroscope (:class:`errbudget.Gyroscope`) by its datasheet figures.

Units are converted with :func:`errbudget.units.from_si`.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError, InputTypeError
from ..units import from_si, white_density

__all__ = ["GRADES_SOURCE", "GRADE_COLOURS", "GYRO_GRADES", "GYRO_UNITS", "accelerometer_rows", "allan_figure",
           "datasheet_dict", "datasheet_rows", "datasheet_text",
           "dominant_runs", "grade_of", "gyroscope_text", "minimum_rows"]

#: the gyroscope units of the datasheet figures (SI -> these)
GYRO_UNITS = {
    "angle_random_walk": ("deg/sqrt(h)", "rad/s/sqrt(Hz)"),
    "bias_instability": ("deg/h", "rad/s"),
    "rate_random_walk": ("deg/h/sqrt(h)", "rad/s^2/sqrt(Hz)"),
    "rate_ramp": ("deg/h^2", "rad/s/day"),
    "quantisation": ("urad", "arcsec"),
}

#: Gyroscope grades, quoted from N. El-Sheimy and A. Youssef, "Inertial sensors technologies
#: for navigation applications: state of the art and future trends", Satellite Navigation 1, 2
#: (2020), Table 1 "A summary of IMUs classification as per performance" (itself "from [1]"),
#: https://doi.org/10.1186/s43020-019-0001-5 ; the table:
#: https://satellite-navigation.springeropen.com/articles/10.1186/s43020-019-0001-5/tables/1
#: (by its key, very likely the paper's reference el2020inertial; the paper's bibliography is not at hand).
#: Per grade: the table's text, then (lo, hi) as errbudget reads it (None: no bound given).
#: "Gyroscope drift" in deg/h; "Gyroscope random walk" in deg/sqrt(h). Readings that are ours:
#: navigation drift "< 0.01" has no lower bound; the navigation random walk is printed
#: "0.05- < 0.02", read here as at most 0.05; "Several deg/sqrt(h)" (tactical) is read as
#: 1..10; the commercial drift 0.1 deg/s (= 360 deg/h) is one typical value, and the table
#: gives no commercial random walk.
GYRO_GRADES = (
    # grade,       drift text,          drift (lo, hi) deg/h,  random-walk text,        ARW (lo, hi) deg/sqrt(h)
    ("strategic",  "0.0001-0.001 deg/h", (1e-4, 1e-3),          "< 0.002 deg/sqrt(h)",   (None, 0.002)),
    ("navigation", "< 0.01 deg/h",       (None, 1e-2),          "0.05- < 0.02 deg/sqrt(h)", (None, 0.05)),
    ("tactical",   "1-10 deg/h",         (1.0, 10.0),           "Several deg/sqrt(h)",   (1.0, 10.0)),
    ("commercial", "0.1 deg/s",          (360.0, 360.0),        "(not given)",           (None, None)),
)


def grade_of(value, column):
    """Where ``value`` falls among the grades' ranges (column 2: drift, 4: random walk), best first.

    Parameters
    ----------
    value : float
        deg/h (drift) or deg/sqrt(h) (random walk).
    column : int
        2 or 4, the column of :data:`GYRO_GRADES`.

    Returns
    -------
    str
        ``'tactical'``, ``'between navigation and tactical'``, ``'beyond commercial'`` ...
    """
    grades = [(g[0], g[column]) for g in GYRO_GRADES if g[column][1] is not None]
    lo0 = grades[0][1][0]
    if lo0 is not None and value < lo0:
        return f"better than {grades[0][0]}"
    for name, (lo, hi) in grades:
        if (lo is None or value >= lo) and value <= hi:
            return name
    for (n1, (_, hi1)), (n2, (lo2, _)) in zip(grades, grades[1:]):
        if lo2 is not None and hi1 < value < lo2:
            return f"between {n1} and {n2}"
    return f"beyond {grades[-1][0]}"


_PROCESS_GYRO_UNIT = {"white": "deg/sqrt(h)", "flicker": "deg/h", "random_walk": "deg/h/sqrt(h)", "ramp": "deg/h^2",
                      "gauss_markov": "deg/h", "quantisation": "urad", "periodic": "deg/h"}


def _fmt(x, unit=None, digits=3):
    v = x if unit is None else from_si(x, unit)
    return "0" if v == 0 else f"{v:.{digits}g}"


def accelerometer_rows(errors, dt):
    """The accelerometer's noise processes in datasheet units.

    Parameters
    ----------
    errors : errbudget.SensorErrors
    dt : float
        Sample interval, s (white noise given per sample is shown as a density
        ``sigma sqrt(dt)``).

    Returns
    -------
    list of (str, str)
        (figure, value with unit), one per process switched on.
    """
    rows = []
    if errors.noise_density is not None or errors.noise is not None:
        if errors.noise_density is not None:
            d = np.atleast_1d(errors.noise_density).astype(float)
            conv = errors.noise_convention
            note = "IEEE 952 N" if conv == "ieee952" else "one-sided ASD"
        else:
            d = white_density(np.atleast_1d(errors.noise).astype(float), dt)
            note = f"from {float(np.max(errors.noise)):.3g} m/s^2 per sample at dt = {dt:g} s"
        rows.append(("white noise density", f"{_rng(d, 'ug/sqrt(Hz)')} ug/sqrt(Hz) ({note})"))
    b = errors.bias
    if b is not None and b.rate > 0:
        rows.append(("bias drift rate", f"{_fmt(b.rate, 'ug/day')} ug/day = {_fmt(b.rate, 'm/s^2/day')} m/s^2/day "
                                        f"({b.direction if isinstance(b.direction, str) else 'given'})"))
    if b is not None and b.walk > 0:
        rows.append(("bias random walk (heads)", f"{_fmt(b.walk, 'ug/sqrt(s)')} ug/sqrt(s)"))
    for name, label, unit in (("bias_instability", "bias instability B", "ug"),
                              ("random_walk", "acceleration random walk K", "ug/sqrt(s)"),
                              ("gauss_markov", "Gauss-Markov sigma", "ug"),
                              ("quantisation", "velocity quantisation q", "um/s")):
        p = getattr(errors, name)
        if p is None or not np.any(np.asarray(p.size) > 0):
            continue
        extra = ""
        if name == "gauss_markov":
            extra = f", tc = {p.tc:g} s"
        elif name == "bias_instability":
            extra = f", flat {p.tau_min:g}..{p.tau_max:g} s"
        if p.per_head:
            extra += f", pattern {p._pattern_repr()}"
        rows.append((label, f"{_rng(np.atleast_1d(p.size), unit)} {unit}{extra}"))
    return rows


def _rng(a, unit):
    a = np.asarray(a, float)
    lo, hi = from_si(float(a.min()), unit), from_si(float(a.max()), unit)
    return f"{lo:.3g}" if lo == hi else f"{lo:.3g}..{hi:.3g}"


def datasheet_rows(ds):
    """The figures of one datasheet in gyroscope units.

    Parameters
    ----------
    ds : errbudget.analysis.allan_budget.GyroDatasheet

    Returns
    -------
    list of (str, str)
    """
    rows = [("validity", f"{ds.validity.upper()}: {ds.validity_reason}"),
            ("rate |omega|", f"{ds.rate:g} rad/s"),
            ("direction", {"given": "given", "worst": "worst of the grid", "mean": "mean over directions"}[ds.over]),
            ("curve", "per axis (mean of x, y, z)" if ds.which == "axis" else "the paper's total")]
    if ds.angle_random_walk > 0:
        rows.append(("angle random walk", f"{_fmt(ds.angle_random_walk, 'deg/sqrt(h)')} deg/sqrt(h) = "
                                          f"{_fmt(ds.angle_random_walk)} rad/s/sqrt(Hz)"))
    if ds.bias_instability > 0:
        lo, hi = ds.flicker_taus
        rows.append(("bias instability (flicker)", f"{_fmt(ds.bias_instability, 'deg/h')} deg/h "
                                                   f"(flat {lo:g}..{hi:g} s)"))
    if ds.rate_random_walk > 0:
        rows.append(("rate random walk", f"{_fmt(ds.rate_random_walk, 'deg/h/sqrt(h)')} deg/h/sqrt(h)"))
    if ds.rate_ramp > 0:
        rows.append(("rate ramp", f"{_fmt(ds.rate_ramp, 'deg/h^2')} deg/h^2 = {_fmt(ds.rate_ramp, 'rad/s/day')} "
                                  "rad/s/day"))
    for s, tc in ds.gauss_markov:
        rows.append(("Gauss-Markov", f"{_fmt(s, 'deg/h')} deg/h, tc = {tc:g} s"))
    if ds.quantisation > 0:
        rows.append(("angle quantisation Q", f"{_fmt(ds.quantisation, 'urad')} urad"))
    for key, amp, f in ds.periodic:
        rows.append((f"periodic ({key.split(':')[0].replace('_', ' ')})",
                     f"{_fmt(amp, 'deg/h')} deg/h = {_fmt(amp)} rad/s amplitude at {f:.4g} Hz (the rotation's)"))
    if ds.offsets:
        parts = ", ".join(f"{k.replace('turn_on', 'turn-on').replace('_', ' ')} {_fmt(v, 'deg/h')}"
                          for k, (_, v) in ds.offsets.items())
        rows.append(("constant (turn-on) bias", f"{_fmt(ds.constant_bias, 'deg/h')} deg/h = {_fmt(ds.constant_bias)} "
                                                f"rad/s rms, no Allan variance ({parts} deg/h)"))
    rows += minimum_rows(ds)
    rows.append(("dominant term", _dominant_text(ds)))
    return rows


def minimum_rows(ds):
    """The datasheet's lowest Allan deviation and the bias instability read from it, as what they are.

    A minimum (the curve rises after it within the taus searched) is shown with its tau; a floor (flat within
    :data:`errbudget.analysis.allan_budget.MINIMUM_RISE` to the end of the search) as a floor from the tau where it
    starts, since the tau of its lowest point is only the fitted flicker's ripple; a curve that still falls at the
    longest tau searched as that lowest value, an upper bound (:attr:`GyroDatasheet.minimum_kind`).

    Parameters
    ----------
    ds : errbudget.analysis.allan_budget.GyroDatasheet

    Returns
    -------
    list of (str, str)
        Two rows: the lowest value, the bias instability from it (deg/h and rad/s).
    """
    from ..analysis.allan_budget import MINIMUM_RISE

    low = f"{_fmt(ds.sigma_min, 'deg/h')} deg/h = {_fmt(ds.sigma_min)} rad/s"
    bi = f"{_fmt(ds.bias_instability_from_minimum, 'deg/h')} deg/h"
    last = float(ds.taus[-1])
    kind = ds.minimum_kind
    if kind == "minimum":
        return [("minimum of the Allan deviation", f"{low} at tau = {ds.tau_min:.4g} s"),
                ("bias instability from the minimum", f"{bi} (sigma_min / 0.664)")]
    if kind == "floor":
        return [("floor of the Allan deviation", f"{low}, flat within {100 * MINIMUM_RISE:g} % from tau = "
                                                 f"{ds.floor_from:.4g} s to the longest searched, {last:.4g} s: no "
                                                 "minimum in that range"),
                ("bias instability from the floor", f"{bi} (floor / 0.664)")]
    return [("lowest Allan deviation searched", f"{low} at tau = {ds.tau_min:.4g} s, the longest searched: the curve "
                                                "still falls there, so no minimum in the range"),
            ("bias instability at most", f"{bi} (the lowest value / 0.664: an upper bound)")]


def dominant_runs(ds):
    """The dominant term over tau as runs: the key of each term and the range of tau where it dominates.

    Parameters
    ----------
    ds : errbudget.analysis.allan_budget.GyroDatasheet

    Returns
    -------
    list of (str, float, float)
        ``(key, first tau, last tau)`` (s) of each run, in order of tau.
    """
    parts, start, cur, prev = [], None, None, None
    for tau, key in ds.dominant:
        if key != cur:
            if cur is not None:
                parts.append((cur, start, prev))
            cur, start = key, tau
        prev = tau
    if cur is not None:
        parts.append((cur, start, prev))
    return parts


def _dominant_text(ds):
    """Runs of the dominant term over tau: ``noise (0.25..100 s), bias:ramp (100..1e+06 s)``."""
    return ", ".join(f"{k} ({a:.3g}..{b:.3g} s)" for k, a, b in dominant_runs(ds))


def datasheet_text(budget, datasheets, errors):
    """The accelerometer's figures and the emulated gyroscope's, as plain text.

    Parameters
    ----------
    budget : errbudget.analysis.allan_budget.AllanBudget
    datasheets : list of GyroDatasheet
        One per rate.
    errors : errbudget.SensorErrors
        The accelerometers' errors the budget was made from.

    Returns
    -------
    str
    """
    from ..analysis.allan_budget import AllanBudget, GyroDatasheet
    from ..model.sources import SensorErrors

    if not isinstance(budget, AllanBudget):
        raise InputTypeError("budget", f"expected an AllanBudget (errbudget.allan_budget), got {type(budget).__name__}")
    if not isinstance(datasheets, (list, tuple)) or not all(isinstance(d, GyroDatasheet) for d in datasheets):
        raise InputTypeError("datasheets", "expected a list of GyroDatasheet (AllanBudget.datasheet), got "
                        f"{type(datasheets).__name__}")
    if not isinstance(errors, SensorErrors):
        raise InputTypeError("errors", f"expected the SensorErrors of the budget, got {type(errors).__name__}")
    lines = [f"errbudget datasheet: array {budget.array_name}, estimator {budget.estimator!r}, dt = {budget.dt:g} s", "",
             "Accelerometer (each element):"]
    acc = accelerometer_rows(errors, budget.dt)
    w = max([len(a) for a, _ in acc] + [10])
    lines += [f"  {a:<{w}}  {b}" for a, b in acc] or ["  no noise process"]
    for ds in datasheets:
        rows = datasheet_rows(ds)
        w = max(len(a) for a, _ in rows)
        mark = {"valid": "", "doubtful": " [DOUBTFUL: see validity]",
                "invalid": " [INVALID: these figures are not the estimator's]"}[ds.validity]
        lines += ["", f"Emulated gyroscope at |omega| = {ds.rate:g} rad/s:{mark}"]
        lines += [f"  {a:<{w}}  {b}" for a, b in rows]
        per = [(k, v) for k, v in ds.per_source.items()]
        lines.append("  per source:")
        for key, (process, label, c) in per:
            unit = _PROCESS_GYRO_UNIT[process]
            lines.append(f"    {key:<22} {process:<13} {_fmt(c, unit)} {unit}   ({label})")
    lines += ["", "Assumptions: " + "; ".join(budget.assumptions)]
    return "\n".join(lines) + "\n"


def datasheet_dict(budget, datasheets, errors, defaults=()):
    """The datasheets as data for JSON: SI figures, each rate's validity in its own entry.

    Parameters
    ----------
    budget : errbudget.analysis.allan_budget.AllanBudget
    datasheets : list of GyroDatasheet
    errors : errbudget.SensorErrors
    defaults : sequence of str
        The values taken from defaults (:attr:`errbudget.config.RunConfig.defaults`); empty: none.

    Returns
    -------
    dict
        ``array``, ``estimator``, ``dt`` (s), ``accelerometer`` (figure -> text), ``rates`` (one dict per
        rate: ``rate`` (rad/s), ``validity``, ``validity_reason``, ``sample_error`` (over |omega|), the
        figures in SI with their unit in the key (``angle_random_walk_rad_per_sqrt_s``, ...), ``periodic``,
        ``offsets``, ``dominant``), ``assumptions``, ``defaults``.

    Raises
    ------
    TypeError
        Naming the parameter: ``defaults`` not a sequence of str (None, one str, a number...); the others
        as :func:`datasheet_text`.
    """
    datasheet_text(budget, datasheets, errors)  # the same checks of the arguments
    defaults = _check_defaults(defaults)
    rates = []
    for ds in datasheets:
        rates.append({
            "rate_rad_s": ds.rate, "validity": ds.validity, "validity_reason": ds.validity_reason,
            "sample_error": ds.sample_error, "direction": ds.over, "curve": ds.which,
            "angle_random_walk_rad_per_sqrt_s": ds.angle_random_walk, "bias_instability_rad_s": ds.bias_instability,
            "flicker_taus_s": ds.flicker_taus, "rate_random_walk_rad_per_s_sqrt_s": ds.rate_random_walk,
            "rate_ramp_rad_s2": ds.rate_ramp, "gauss_markov": [{"sigma_rad_s": a, "tc_s": b} for a, b in ds.gauss_markov],
            "quantisation_rad": ds.quantisation, "minimum_rad_s": ds.sigma_min, "minimum_tau_s": ds.tau_min,
            "minimum_at_edge": ds.minimum_at_edge,
            "periodic": [{"term": k, "amplitude_rad_s": a, "frequency_hz": f} for k, a, f in ds.periodic],
            "constant_bias_rad_s": ds.constant_bias,
            "offsets_rad_s": {k: v for k, (_, v) in ds.offsets.items()},
            "dominant": [{"from_s": a, "to_s": b, "term": k} for k, a, b in dominant_runs(ds)],
            "per_source": {k: {"process": p, "label": lab, "coefficient_si": c} for k, (p, lab, c) in
                           ds.per_source.items()}})
    return {"array": budget.array_name, "estimator": budget.estimator, "dt_s": budget.dt,
            "accelerometer": dict(accelerometer_rows(errors, budget.dt)), "rates": rates,
            "assumptions": list(budget.assumptions), "defaults": defaults}


def _check_defaults(defaults):
    """``defaults`` as a list of str, or a TypeError naming it (a str is one value, not a sequence of them)."""
    if isinstance(defaults, (str, bytes)) or not isinstance(defaults, (list, tuple)):
        raise InputTypeError("defaults", "expected a sequence of str (a list or a tuple; empty for none), got "
                        f"{type(defaults).__name__}")
    bad = [type(d).__name__ for d in defaults if not isinstance(d, str)]
    if bad:
        raise InputTypeError("defaults", f"expected a sequence of str, got an entry of type {bad[0]}")
    return list(defaults)


#: the colours of the grade bands of :func:`allan_figure`
GRADE_COLOURS = {"strategic": "tab:green", "navigation": "tab:cyan", "tactical": "tab:orange", "commercial": "tab:gray"}
#: where the grades come from (the bands' legend says it)
GRADES_SOURCE = "El-Sheimy & Youssef 2020, Table 1"


def allan_figure(budget, rate_index=0, over="given", which="total", tau_max=None, comparison=None, references=True):
    """Log-log figure of the analytic Allan deviation of omega_hat: each term, the total, the references.

    The left axis is in rad/s, the right one the same deviation in deg/h (the datasheet
    unit of a bias instability). Every curve and band has an entry in the legend, which
    sits below the plot: the grade bands by their grade and the drift the table gives
    (:data:`GYRO_GRADES`, :data:`GRADES_SOURCE`), each drawn at its Allan plateau
    ``0.664 x drift``. A rate where first order fails (or is doubtful) says so in its
    panel, in red, and in its title (:attr:`errbudget.analysis.allan_budget.GyroDatasheet.validity`).

    Parameters
    ----------
    budget : errbudget.analysis.allan_budget.AllanBudget
    rate_index : int or sequence of int or None
        The rate (index into ``budget.rates``) drawn; several: one panel per rate,
        each titled with its |omega| (two columns, a shared y range); None: every rate.
    over : {'given', 'worst', 'mean'}
    which : {'total', 'axis'}
        The paper's total deviation, or per axis (the mean of the three components'
        Allan variances, ``total / sqrt(3)`` exactly).
    tau_max : float, optional
        s.
    comparison : errbudget.analysis.allan_budget.AllanComparison, optional
        A simulated run's total deviation against the budget: its points and interval
        are drawn (scaled to ``which``). One rate only.
    references : bool
        Shade the gyroscope grades' bias-instability plateaus (:data:`GYRO_GRADES`,
        ``0.664 B``) and the rate ramps of the atomic gyroscopes of the paper's
        introduction, where they fall within the plot.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        ``rate_index`` out of range or empty; ``comparison`` with several rates.
    """
    import math

    from matplotlib.figure import Figure

    from .._validate import as_int

    n_rates = len(budget.rates)
    if rate_index is None:
        indices = list(range(n_rates))
    elif isinstance(rate_index, (list, tuple, range, np.ndarray)):
        indices = [as_int(r, "rate_index", minimum=0, maximum=n_rates - 1) for r in rate_index]
        if not indices:
            raise InputError("rate_index", "expected at least one rate index")
    else:
        indices = [as_int(rate_index, "rate_index", minimum=0, maximum=n_rates - 1)]
    if comparison is not None and len(indices) > 1:
        raise InputError("comparison", f"one simulated run compares with one rate, got {len(indices)} rates")
    taus = budget.taus(tau_max)
    tot = budget.adev(taus, None, over, which)[indices]  # (k, n)
    ylim = (np.min(tot) / 30, np.max(tot) * 30)  # shared: the panels compare at a glance
    where = {"given": "", "worst": ", worst direction", "mean": ", mean over directions"}[over]
    if len(indices) == 1:
        fig = Figure(figsize=(7.5, 6.4), layout="constrained")
        ax = fig.add_subplot()
        handles = _allan_panel(ax, budget, indices[0], over, which, taus, comparison, references, ylim)
        ax.set_title(f"{budget.array_name}: emulated gyroscope at |omega| = {budget.rates[indices[0]]:.3g} rad/s"
                     f"{where}, dt = {budget.dt:g} s{_validity_note(budget, indices[0])}", fontsize=10.5)
    else:
        cols = 2
        rows = math.ceil(len(indices) / cols)
        fig = Figure(figsize=(13.0, 4.6 * rows + 2.4), layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False)  # the same limits in each (set there), every axis labelled
        seen = {}
        for ax, r in zip(axes.flat, indices):
            for h, lab in _allan_panel(ax, budget, r, over, which, taus, None, references, ylim):
                seen.setdefault(lab.replace(" (below the plotted range)", ""), (h, lab))
            ax.set_title(f"|omega| = {budget.rates[r]:.3g} rad/s{_validity_note(budget, r)}", fontsize=10.5)
        for ax in axes.flat[len(indices):]:
            ax.set_visible(False)
        handles = list(seen.values())  # the panels share their terms and bands: one legend for all
        fig.suptitle(f"{budget.array_name}: emulated gyroscope at {len(indices)} rates (one panel each){where}, "
                     f"dt = {budget.dt:g} s", fontsize=11.5)
    fig.legend([h for h, _ in handles], [lab for _, lab in handles], loc="outside lower center",
               ncols=1 if len(indices) == 1 else 2, fontsize=8, frameon=False)
    return fig


def _validity_note(budget, r):
    """`` (INVALID: first order fails)`` for the title of a rate where first order does not hold, else ``''``."""
    v = budget.validity(r)[0]
    return {"valid": "", "doubtful": " (DOUBTFUL: second order left out)", "invalid": " (INVALID: first order fails)"}[v]


def _allan_panel(ax, budget, rate_index, over, which, taus, comparison, references, ylim):
    """One rate's curves on ``ax``: each term, the total, a run's comparison, the references, labels and its deg/h
    axis; returns the legend's ``(artist, label)`` entries."""
    import math

    from matplotlib.patches import Patch

    from ..model.paper import ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY

    handles = []  # (artist, label): every entry of the legend, in order
    tot = budget.adev(taus, None, over, which)[rate_index]
    y_lo, y_hi = ylim
    for t in budget.terms:
        dev = budget.adev(taus, t.key, over, which)[rate_index]
        label = f"{t.key} ({t.process})"
        (line,) = ax.loglog(taus, dev, lw=1.5, ls="--", label=label)
        handles.append((line, label + (" (below the plotted range)" if np.max(dev) < y_lo else "")))
    (line,) = ax.loglog(taus, tot, color="k", lw=2.2, label="total (analytic)")
    handles.append((line, "total (analytic)"))
    if comparison is not None:
        c = comparison
        k = math.sqrt(3.0) if which == "axis" else 1.0
        ax.fill_between(c.tau, c.lo / k, c.hi / k, color="tab:red", alpha=0.25, lw=0)
        handles.append((Patch(facecolor="tab:red", alpha=0.4, edgecolor="tab:red"),
                        f"Monte Carlo {100 * c.ci:g} % interval"))
        (pts,) = ax.loglog(c.tau, c.measured / k, "o", color="tab:red", ms=3.5)
        handles.append((pts, "Monte Carlo run"))
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlim(taus[0], taus[-1])
    deg_h = 1.0 / from_si(1.0, "deg/h")  # rad/s per deg/h
    if references:
        lo_d, hi_d = min(ATOMIC_GYRO_DRIFTS_PER_DAY), max(ATOMIC_GYRO_DRIFTS_PER_DAY)
        if hi_d / 86400.0 * taus[-1] / math.sqrt(2) > y_lo:  # the atomic gyroscopes' ramps, where they show
            ax.fill_between(taus, lo_d / 86400.0 * taus / math.sqrt(2), hi_d / 86400.0 * taus / math.sqrt(2),
                            color="tab:purple", alpha=0.10, lw=0)
            handles.append((Patch(facecolor="tab:purple", alpha=0.35, edgecolor="tab:purple"),
                            f"atomic gyroscopes' drifts, {lo_d:g} to {hi_d:g} rad/s/day (rate ramp; the paper's "
                            "introduction)"))
        if ATOMIC_GYRO_LIMIT_PER_DAY / 86400.0 * taus[-1] / math.sqrt(2) > y_lo:  # only what shows is in the legend
            (lim,) = ax.loglog(taus, ATOMIC_GYRO_LIMIT_PER_DAY / 86400.0 * taus / math.sqrt(2), ":",
                               color="tab:purple", lw=1.5)
            handles.append((lim, f"atomic-gyroscope limit, {ATOMIC_GYRO_LIMIT_PER_DAY:g} rad/s/day (rate ramp)"))
        for name, text, (lo, hi), _, _ in GYRO_GRADES:  # the Allan plateau 0.664 B of each grade's drift range
            lo_v = (lo if lo is not None else hi / 10) * deg_h * 0.664
            hi_v = hi * deg_h * 0.664
            if lo_v == hi_v:
                lo_v, hi_v = lo_v / 1.5, hi_v * 1.5
            if hi_v < y_lo or lo_v > y_hi:
                continue
            colour = GRADE_COLOURS[name]
            ax.axhspan(lo_v, hi_v, color=colour, alpha=0.14, lw=0)
            y_text = math.sqrt(max(lo_v, y_lo * 1.5) * min(hi_v, y_hi / 1.5))
            ax.text(taus[0] * 1.3, y_text, f"{name} grade", fontsize=8.5, va="center", color=colour, clip_on=True)
            handles.append((Patch(facecolor=colour, alpha=0.4, edgecolor=colour),
                            f"{name} grade: gyroscope drift {text} ({GRADES_SOURCE}), at 0.664 x drift"))
    ax.set_xlabel("averaging time tau (s)", fontsize=10)
    ax.set_ylabel("Allan deviation of omega_hat (rad/s), " + ("per axis" if which == "axis" else "total"),
                  fontsize=10)
    right = ax.secondary_yaxis("right", functions=(lambda y: y / deg_h, lambda y: y * deg_h))
    right.set_ylabel("the same Allan deviation (deg/h)", fontsize=10)
    right.tick_params(labelsize=9)
    ax.tick_params(labelsize=9)
    ax.grid(True, which="both", alpha=0.25)
    v, reason, _ = budget.validity(rate_index)
    if v != "valid":  # in the panel itself, not in a caption
        ax.text(0.5, 0.97, f"{v.upper()}: {reason.split(':')[0]}", transform=ax.transAxes, ha="center", va="top",
                fontsize=9, color="tab:red", wrap=True,
                bbox={"facecolor": "white", "edgecolor": "tab:red", "alpha": 0.85, "boxstyle": "round"})
    return handles


#: a classical gyroscope's figures in datasheet units: attribute -> (name, unit)
_GYRO_FIGURES = (("arw", "angle random walk", "deg/sqrt(h)"), ("bias_instability", "bias instability", "deg/h"),
                 ("rate_random_walk", "rate random walk", "deg/h/sqrt(h)"), ("drift", "rate ramp", "deg/h^2"),
                 ("bias", "constant bias", "deg/h"))


def gyroscope_text(gyroscope):
    """A classical gyroscope (:class:`errbudget.Gyroscope`) by its datasheet figures in datasheet units.

    Parameters
    ----------
    gyroscope : errbudget.Gyroscope

    Returns
    -------
    str
        ``'classical gyroscope: angle random walk 0.125 deg/sqrt(h), bias instability 1 deg/h'`` (the non-zero
        figures, 3 significant digits).
    """
    parts = [f"{name} {from_si(getattr(gyroscope, key), unit):.3g} {unit}" for key, name, unit in _GYRO_FIGURES
             if getattr(gyroscope, key) > 0]
    return "classical gyroscope: " + (", ".join(parts) if parts else "no error")
