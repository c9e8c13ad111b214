"""The figures of the paper's experiments, drawn from their results.

Every function returns a :class:`matplotlib.figure.Figure` with its own canvas (no
pyplot, no backend is selected: a notebook's backend is left alone); save it with
:func:`errbudget.report.provenance.save_png`, which records the provenance in the PNG,
or embed it with :func:`errbudget.report.html.png_data_uri`. Every label and title is
taken from the result.

Conventions of every figure: constrained layout (nothing is clipped); text at least
9 pt at the figure's size (titles 11 pt, axis labels 10 pt, ticks, legends and
annotations 9 pt), whatever the caller's rcParams; a unit on every axis label and on
every reference line's legend entry; legends inside the axes only where they cover no
data, else below them; the paper's statements drawn where its text quotes them (the
3e4 s and 1.2e-7 rad/s/day of Fig. 3a, the 1e-5 to 1e-4 thresholds of Fig. 4b/c), and
our thresholds and tolerances beside them.
"""
from __future__ import annotations

import functools

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..experiments.resolution import PANELS, THRESHOLD_LEVELS
from ..model.paper import (ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, PAPER_FIG3A, PAPER_FIG4,
                           PAPER_RANDOM_DIRECTIONS_FACTOR)
from ..model.sources import DAY

__all__ = ["FONT", "directions_figure", "fig3a_figure", "fig3b_figure", "fig4_figure", "linearisation_figure"]

#: font sizes (pt) of the figures' text
FONT = {"title": 11, "label": 10, "tick": 9, "legend": 9, "note": 9}


def _new(width, height):
    """A Figure with constrained layout (its own canvas)."""
    return Figure(figsize=(width, height), layout="constrained")


def _style(ax, title, xlabel, ylabel):
    ax.set_title(title, fontsize=FONT["title"])
    ax.set_xlabel(xlabel, fontsize=FONT["label"])
    ax.set_ylabel(ylabel, fontsize=FONT["label"])
    ax.tick_params(labelsize=FONT["tick"])
    ax.grid(True, which="major", alpha=0.3)


@functools.lru_cache(maxsize=1024)
def _text_width(text, size):
    """Width of a text line in points (its glyphs' extent; mathtext is measured as written). Kept per (text, size):
    the path of the glyphs is slow to build, and the same labels return in every figure of a kind."""
    from matplotlib.textpath import TextPath

    return TextPath((0, 0), text, size=size).get_extents().width


def _legend_below(fig, handles):
    """The legend below the axes (constrained layout makes room for it: nothing is clipped).

    Two columns when every entry (handle, gap and label, measured) fits in half the
    figure's width, else one.
    """
    size = FONT["legend"]
    entry = max((_text_width(h.get_label(), size) for h in handles), default=0.0) + 4.5 * size  # handle and pads
    ncols = 2 if 2 * entry <= 0.96 * fig.get_figwidth() * 72 else 1
    return fig.legend(handles=handles, loc="outside lower center", ncols=ncols, fontsize=size, frameon=False)


def _label_lines(ax, lines, texts, obstacles, xlim, ylim):
    """Write each text on its line, at the point of the line's visible part farthest from the obstacles.

    Log-log axes. ``lines`` are (x, y) arrays, ``obstacles`` (x, y) arrays of points
    (data and other lines) the labels should not cover; distances are measured in the
    axes' fractions scaled by its width and height (inches), so the label lands in the
    emptiest stretch of its line, inside the axes. Each label placed is an obstacle of
    the next.
    """
    (x0, x1), (y0, y1) = xlim, ylim
    w, h = ax.figure.get_figwidth() * 0.8, ax.figure.get_figheight() * 0.6

    def uv(x, y):
        return (np.log(np.asarray(x) / x0) / np.log(x1 / x0) * w, np.log(np.asarray(y) / y0) / np.log(y1 / y0) * h)

    ou, ov = (np.concatenate(c) for c in zip(*[uv(x, y) for x, y in obstacles]))
    for (x, y), text in zip(lines, texts):
        x, y = np.asarray(x, float), np.asarray(y, float)
        u, v = uv(x, y)
        keep = (u > 0.05 * w) & (u < 0.95 * w) & (v > 0.05 * h) & (v < 0.95 * h)  # room for the text, inside
        if not keep.any():
            continue
        u, v, x, y = u[keep], v[keep], x[keep], y[keep]
        d = np.min(np.hypot(u[:, None] - ou[None, :], v[:, None] - ov[None, :]), axis=1)
        k = int(np.argmax(d))
        ax.text(x[k], y[k], text, color="0.3", fontsize=FONT["note"], ha="center", va="center",
                bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85})
        ou, ov = np.append(ou, u[k]), np.append(ov, v[k])


def _power_of_ten(values):
    """(factor, exponent) so that ``values * factor`` has its largest magnitude in [1, 1000)."""
    m = float(np.nanmax(np.abs(values))) if np.size(values) else 0.0
    if not np.isfinite(m) or m == 0:
        return 1.0, 0
    k = int(np.floor(np.log10(m) / 3) * 3)
    return 10.0 ** -k, k


_PREFIX = {0: "", -3: "m", -6: "\u00b5", -9: "n", -12: "p", 3: "k"}


def _scaled_unit(values, unit):
    """(factor, unit text) for showing ``values`` (in ``unit``) with an SI prefix or a power of ten."""
    f, k = _power_of_ten(values)
    if k in _PREFIX:
        return f, _PREFIX[k] + unit
    return f, f"$10^{{{k}}}$ {unit}"


# ------------------------------------------------------------------- Fig. 3a
def fig3a_figure(result):
    """Log-log figure of the total Allan deviations with the paper's and the atomic gyros' references.

    Points: the Monte Carlo with its one-sigma intervals; lines: the analytic Allan
    budget (first order); grey dashed: the Allan deviation of a rate ramp ``D/DAY
    tau/sqrt(2)`` for the atomic gyroscopes' drifts D (rad/s/day), dotted: their
    hypothesised limit; dash-dotted: the paper's drift at w = 5 rad/s (1.2e-7 rad/s/day)
    and its ~3e4 s after which the bias limits the accuracy.

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3aResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    st = result.settings
    fig = _new(7.5, 6.4)
    ax = fig.add_subplot()
    tau = result.runs[0].adev.tau
    handles, colours = [], {}
    a = result.analytic
    for i, (w, r) in enumerate(zip(result.ws, result.runs)):
        lo, hi = r.adev.interval()
        tot = r.adev.total
        eb = ax.errorbar(tau, tot, yerr=[tot - lo, hi - tot], fmt="o", ms=3.5, capsize=2, lw=1,
                         label=f"w = {w:g} rad/s: Monte Carlo, 1-sigma")
        colours[w] = eb[0].get_color()
        handles.append(eb)
        if a:
            ax.plot(a["tau"], a["total"][i], color=colours[w], lw=1.3)
    if a:
        handles.append(Line2D([], [], color="0.2", lw=1.3, label="analytic Allan budget (lines)"))
    lo_y = min(r.adev.total.min() for r in result.runs) / 10
    hi_y = max(r.adev.total.max() for r in result.runs) * 3
    t0, t1 = float(tau[0]), float(tau[-1])
    xlim, ylim = (t0 / 1.5, t1 * 1.5), (lo_y, hi_y)
    tt = np.geomspace(t0, t1, 80)
    ramp = [d / DAY / np.sqrt(2) * tt for d in ATOMIC_GYRO_DRIFTS_PER_DAY]  # Allan deviation of a rate ramp
    for y in ramp:
        ax.plot(tt, y, color="0.65", lw=0.9, ls="--")
    ds = ATOMIC_GYRO_DRIFTS_PER_DAY
    handles.append(Line2D([], [], color="0.65", lw=0.9, ls="--",
                          label=f"atomic gyros' drifts {min(ds):.0e} to {max(ds):.0e} rad/s/day"))
    limit = ATOMIC_GYRO_LIMIT_PER_DAY / DAY / np.sqrt(2) * tt
    handles += ax.plot(tt, limit, color="k", lw=1.3, ls=":",
                       label=f"atomic-gyro limit (hypothesised) {ATOMIC_GYRO_LIMIT_PER_DAY:.0e} rad/s/day")
    p = PAPER_FIG3A
    c5 = colours.get(p["drift_w_rad_s"], "tab:red")
    pdrift = p["drift_per_day"] / DAY / np.sqrt(2) * tt
    handles += ax.plot(tt, pdrift, color=c5, lw=1.3, ls="-.",
                       label=f"paper: {p['drift_per_day']:.1e} rad/s/day at w = {p['drift_w_rad_s']:g} rad/s")
    handles.append(ax.axvline(p["tau_bias_limit_s"], color="tab:red", lw=1.2, ls=(0, (6, 3)),
                              label=f"paper: the bias limits after ~{p['tau_bias_limit_s']:.0e} s"))
    obstacles = [(tau, r.adev.total) for r in result.runs] + [(tt, limit), (tt, pdrift)]
    obstacles += [(np.full(20, p["tau_bias_limit_s"]), np.geomspace(lo_y, hi_y, 20))]
    _label_lines(ax, [(tt, y) for y in ramp], [f"{d:.0e}" for d in ds], obstacles, xlim, ylim)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    axis = {"along": "along omega"}.get(st["axis_name"], st["axis_name"])
    _style(ax, f"Fig. 3a: total Allan deviation, l = {st['l']:g} m, drift axis {axis}",
           "averaging time tau (s)", "total Allan deviation of omega_hat (rad/s)")
    _legend_below(fig, handles)
    return fig


# ------------------------------------------------------------------- Fig. 3b
def fig3b_figure(result):
    """omega_x error against time for the constant and the random motion (no white noise).

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3bResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    st = result.settings
    fig = _new(7.5, 4.8)
    ax = fig.add_subplot()
    days = result.t / DAY
    f, unit = _scaled_unit(np.concatenate([result.constant, result.random_envelope]), "rad/s")
    env = np.abs(result.random_envelope) * f
    ax.fill_between(days, -env, env, color="tab:orange", alpha=0.18, lw=0,
                    label=f"random motion: largest |error| within each kept interval ({unit})")
    ax.plot(days, result.random * f, lw=0.6, color="tab:orange", label="random motion (the paper's Fig. 2 trajectory)")
    ax.plot(days, result.constant * f, lw=1.8, color="tab:blue",
            label=f"constant omega = {st['w']:g} (1,1,1)/sqrt(3) rad/s: a ramp, "
                  f"{result.slope() * DAY:.3g} rad/s/day")
    ax.axhline(0.0, color="0.3", lw=0.6)
    ax.ticklabel_format(axis="both", style="plain", useOffset=False)
    _style(ax, f"Fig. 3b: omega_x error without white noise, l = {st['l']:g} m, |omega| = {st['w']:g} rad/s",
           "time t (days)", f"omega_x error ({unit})")
    _legend_below(fig, ax.get_legend_handles_labels()[0])
    return fig


# --------------------------------------------------------- random directions
def directions_figure(result):
    """Histogram of the per-set drift of omega_hat for random drift directions, against the worst case.

    Two histograms on the same bins: independent random directions on every head, and
    the paper's pattern with a random axis; vertical lines: the pattern on its worst
    axis (the worst case), the pattern with its axis along omega, and the means of both
    kinds; the ratios (worst over the mean of random sets, the rms ratio against the
    paper's sqrt(2)) and the number of random sets beyond the worst case are written in
    the axes.

    Parameters
    ----------
    result : errbudget.experiments.paper.DirectionsResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    fc = result.factors()
    rs, pr = np.asarray(result.random_sets, float), np.asarray(result.pattern_random_axis, float)
    top = max(rs.max(), pr.max(), result.worst) * 1.04
    k = int(np.floor(np.log10(top))) if top > 0 else 0
    f = 10.0 ** -k
    unit = "rad/s/day" if k == 0 else f"$10^{{{k}}}$ rad/s/day"
    fig = _new(7.5, 6.0)
    ax = fig.add_subplot()
    bins = np.linspace(0.0, top * f, 41)
    ax.hist(rs * f, bins=bins, histtype="stepfilled", color="tab:blue", alpha=0.35,
            label=f"random directions on every head ({len(rs)} sets)")
    ax.hist(pr * f, bins=bins, histtype="step", color="tab:green", lw=1.6,
            label=f"paper's pattern, random axis ({len(pr)} sets)")
    v = [(result.worst, "tab:red", "-", "worst case (pattern, worst axis)"),
         (result.along, "tab:red", ":", "pattern, axis along omega"),
         (rs.mean(), "tab:blue", "--", "mean, random directions"),
         (pr.mean(), "tab:green", "--", "mean, pattern with random axis")]
    for x, colour, ls, text in v:
        ax.axvline(x * f, color=colour, ls=ls, lw=1.5, label=f"{text}: {x:.3g} rad/s/day")
    y1 = ax.get_ylim()[1]
    ax.set_ylim(0.0, y1 * 1.9)  # room above the bars for the arrow and the note
    y = y1 * 1.12
    ax.annotate("", xy=(result.worst * f, y), xytext=(rs.mean() * f, y),
                arrowprops={"arrowstyle": "<->", "color": "0.25", "lw": 1.2})
    ax.text(0.5 * (result.worst + rs.mean()) * f, y * 1.02, f"x {fc['worst_over_mean_random']:.2f}", ha="center",
            va="bottom", fontsize=FONT["note"], color="0.2")
    beyond = int(np.sum(rs > result.worst))
    note = (f"worst / mean of random sets: {fc['worst_over_mean_random']:.3f}\n"
            f"rms(pattern, random axis) / rms(random sets): {fc['pattern_rms_over_random_rms']:.3f}\n"
            f"paper: random directions improve on the worst case by\nsqrt(2) = {PAPER_RANDOM_DIRECTIONS_FACTOR:.3f} "
            f"on average\nrandom sets above the worst case: {beyond} of {len(rs)}")
    ax.text(0.015, 0.975, note, transform=ax.transAxes, ha="left", va="top", fontsize=FONT["note"],
            bbox={"boxstyle": "round,pad=0.4", "fc": "white", "ec": "0.7"})
    ax.set_xlim(0.0, top * f)
    ax.ticklabel_format(axis="y", style="plain", useOffset=False)
    _style(ax, f"Random drift directions: l = {result.l:g} m, |omega| = {result.w:g} rad/s (first-order drifts)",
           f"drift of omega_hat per direction set ({unit})", "direction sets per bin (count)")
    _legend_below(fig, ax.get_legend_handles_labels()[0])
    return fig


# ------------------------------------------------------------------- Fig. 4
def fig4_figure(result, thresholds=None, threshold_mag=None, paper_range=None, scaling_constant=None,
                resolution=None):
    """One Fig. 4 panel: Monte Carlo (points with standard errors) and linearised (lines).

    Parameters
    ----------
    result : errbudget.experiments.resolution.Fig4Result
    thresholds : dict, optional
        This panel's :func:`errbudget.experiments.resolution.thresholds`: the Monte-Carlo
        crossings of each level of :data:`~errbudget.experiments.resolution.THRESHOLD_LEVELS`
        are drawn as vertical lines (m or rad).
    threshold_mag : float, optional
        ``|omega|`` of the thresholds, rad/s (for the legend).
    paper_range : (float, float), optional
        The interval the paper gives for the threshold, shaded (m or rad; default: the
        paper's 1e-5 to 1e-4 for panels b, c and c_gravity, none for a).
    scaling_constant : float, optional
        Panel a: draw the first-order law ``c res / (l |omega|)`` with this c for every
        ``|omega|`` (needs ``resolution``).
    resolution : float, optional
        The accelerometers' single-shot resolution res, m/s^2.

    Returns
    -------
    matplotlib.figure.Figure
    """
    key, unit, text = PANELS[result.panel]
    st = result.settings
    fig = _new(7.5, 6.0)
    ax = fig.add_subplot()
    handles = []
    for i, w in enumerate(result.magnitudes):
        line, = ax.plot(result.values, result.linear[i], lw=1.3)
        ax.errorbar(result.values, result.mc[i], yerr=result.mc_err[i], fmt="o", ms=4.5, color=line.get_color())
        handles.append(Line2D([], [], color=line.get_color(), marker="o", ms=4.5, lw=1.3,
                              label=f"|omega| = {w:g} rad/s"))
        if result.panel == "a" and scaling_constant is not None and resolution is not None:
            ax.plot(result.values, scaling_constant * resolution / (result.values * w), color=line.get_color(),
                    lw=1.0, ls=(0, (2, 2)))
    handles += [Line2D([], [], color="0.2", lw=1.3, label="linearised (lines)"),
                Line2D([], [], color="0.2", marker="o", ms=4.5, ls="none", label="Monte Carlo +-1 s.e. (points)")]
    if result.panel == "a" and scaling_constant is not None and resolution is not None:
        handles.append(Line2D([], [], color="0.2", lw=1.0, ls=(0, (2, 2)),
                              label=f"first order: {scaling_constant:.4f} res/(l |omega|) rad/s, constant omega"))
    if paper_range is None and result.panel != "a":
        paper_range = PAPER_FIG4["threshold_range"]
    if paper_range is not None:
        lo, hi = paper_range
        what = " (no gravity)" if result.panel == "c_gravity" else ""
        handles.append(ax.axvspan(lo, hi, color="tab:purple", alpha=0.12, lw=0,
                                  label=f"paper: threshold {lo:.0e} to {hi:.0e} {unit}{what}"))
    if thresholds is not None:
        at = "" if threshold_mag is None else f" at |omega| = {threshold_mag:g} rad/s"
        for q, x, ls in zip(THRESHOLD_LEVELS, thresholds["mc"], ("--", "-.")):
            if x is not None:
                handles.append(ax.axvline(x, color="tab:purple", lw=1.3, ls=ls,
                                          label=f"ours: error +{100 * (q - 1):g} %{at}: {x:.2e} {unit}"))
    ax.set_xscale("log")
    ax.set_yscale("log")
    where = "" if result.panel == "a" else f", l = {st['l']:g} m"
    _style(ax, f"Fig. 4{result.panel}: error against {text}{where}, {st['runs']} runs of {st['duration']:g} s",
           f"{text} ({unit})", "mean ||omega_hat - omega|| (rad/s)")
    _legend_below(fig, handles)
    return fig


def linearisation_figure(magnitudes, ratio, tolerance, l, down_to=None):
    """Monte-Carlo std over linearised std of each component against ``|omega|``.

    Parameters
    ----------
    magnitudes : ndarray, shape (k,)
        ``|omega|``, rad/s.
    ratio : ndarray, shape (k, 3)
        The ratios (:func:`errbudget.experiments.resolution.linearisation_curve`).
    tolerance : float
        Drawn as the band ``1 +- tolerance``.
    l : float
        Separation of the paper's layout, m (for the title).
    down_to : float, optional
        Smallest ``|omega|`` (rad/s) where every component is within the tolerance,
        drawn as a vertical line (:attr:`errbudget.experiments.resolution.Fig4Study.linear_down_to`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    magnitudes, ratio = np.asarray(magnitudes, float), np.asarray(ratio, float)
    fig = _new(7.5, 5.2)
    ax = fig.add_subplot()
    band = ax.axhspan(1 - tolerance, 1 + tolerance, color="0.5", alpha=0.2, lw=0,
                      label=f"tolerance: ratio within 1 +- {tolerance:g} ({100 * tolerance:g} %)")
    ax.axhline(1.0, color="k", lw=0.8)
    for c, name in enumerate("xyz"):
        ax.plot(magnitudes, ratio[:, c], "o-", ms=3.5, lw=1.2, label=f"omega_{name}")
    handles = ax.get_legend_handles_labels()[0]
    if down_to is not None:
        handles.append(ax.axvline(down_to, color="tab:red", lw=1.3, ls="--",
                                  label=f"linearisation holds down to |omega| = {down_to:.3g} rad/s"))
    ax.set_xscale("log")
    _style(ax, f"Where linearisation breaks down: paper layout, l = {l:g} m, paper noise",
           "|omega| (rad/s)", "Monte-Carlo std / linearised std (dimensionless)")
    _legend_below(fig, [h for h in handles if h is not band] + [band])
    return fig
