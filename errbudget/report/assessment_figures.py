"""The error-budget report's figures (matplotlib Figures, drawn from an
:class:`~errbudget.experiments.assessment.Assessment` or its parts).

:mod:`errbudget.report.assessment` writes them as PNG files and into its pages; their
captions are :data:`errbudget.report.assessment.FIGURES`.
"""
from __future__ import annotations

import math

import numpy as np

from .datasheet import gyroscope_text

__all__ = ["array_figure", "atom_window_figure", "estimators_figure", "gyroscope_figure", "hybrid_figure", "tolerance_figure",
           "window_figure"]

_FIG_SIZE = (7.0, 4.6)  # inches: shown at 100 % width of a 60 rem page; fonts >= 9 pt




def _figure(size=_FIG_SIZE):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig


def array_figure(array):
    """Three orthogonal projections of the array: elements, their sensing directions, head numbers.

    Parameters
    ----------
    array : errbudget.Array

    Returns
    -------
    matplotlib.figure.Figure
    """
    pos = np.asarray(array.positions, float)
    d = np.asarray(array.directions, float)
    heads = np.asarray(array.sensor_positions, float)
    span = float(np.max(np.ptp(pos, axis=0))) or 1.0
    fig = _figure((9.0, 3.4))
    axes = fig.subplots(1, 3)
    for ax, (i, j) in zip(axes, ((0, 1), (0, 2), (1, 2))):
        ax.quiver(pos[:, i], pos[:, j], d[:, i], d[:, j], angles="xy", scale_units="xy", scale=4 / span,
                  color="tab:blue", width=0.006)
        ax.plot(pos[:, i], pos[:, j], "o", color="k", ms=4)
        at = {}  # heads that project onto one point share one label
        for k, h in enumerate(heads):
            at.setdefault((round(h[i] / span, 6), round(h[j] / span, 6)), []).append(k)
        for (x, y), ks in at.items():
            ax.annotate(",".join(map(str, ks)), (x * span, y * span), textcoords="offset points", xytext=(4, 4),
                        fontsize=9)
        ax.set_xlabel(f"{'xyz'[i]} (m)", fontsize=10)
        ax.set_ylabel(f"{'xyz'[j]} (m)", fontsize=10)
        ax.set_aspect("equal", adjustable="box")
        m = 0.35 * span
        ax.set_xlim(pos[:, i].min() - m, pos[:, i].max() + m)
        ax.set_ylim(pos[:, j].min() - m, pos[:, j].max() + m)
        ax.tick_params(labelsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_title(f"{'xyz'[i]}-{'xyz'[j]} projection", fontsize=10)
    fig.suptitle(f"{array.name}: {len(heads)} heads, {len(pos)} elements", fontsize=11)
    return fig


def gyroscope_figure(assessment):
    """The emulated gyroscope's Allan deviation per axis (:func:`errbudget.report.datasheet.allan_figure`), with
    the Monte-Carlo run and its 99 % interval when the assessment has one.

    Parameters
    ----------
    assessment : errbudget.experiments.assessment.Assessment

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .datasheet import allan_figure

    g = assessment.gyroscope
    return allan_figure(g.allan, 0, "given", "axis", comparison=g.comparison)


def window_figure(window):
    """Error against ``|omega|``: linearised and Monte Carlo, the breakdown, the range limit, the window.

    Parameters
    ----------
    window : errbudget.experiments.rate_window.RateWindow

    Returns
    -------
    matplotlib.figure.Figure
    """
    w = window
    fig = _figure()
    ax = fig.add_subplot()
    ax.loglog(w.rates, w.linear, "-", color="tab:blue", lw=2, label="linearised rms error")
    ax.errorbar(w.rates, w.mc, yerr=2 * w.mc_sd, fmt="o", color="tab:red", ms=4,
                label=f"Monte Carlo ({w.members} members, 2 s.e.)")
    ax.loglog(w.rates, 0.1 * w.rates, ":", color="gray", lw=1.2, label="10 % of |omega| (rad/s)")
    if w.window is not None:
        lo, hi = w.window
        text = f"{lo:.3g}..{hi:.3g} rad/s" if math.isfinite(hi) else f"above {lo:.3g} rad/s (no range given)"
        ax.axvspan(max(lo, w.rates[0]), min(hi, w.rates[-1]), color="tab:green", alpha=0.12,
                   label=f"usable window: {text}")
    if math.isfinite(w.linear_below) and w.linear_below > w.rates[0]:
        ax.axvline(w.linear_below, color="tab:blue", ls="--", lw=1.2,
                   label=f"linearisation fails below {w.linear_below:.3g} rad/s")
    if w.full_scale is not None and math.isfinite(w.range_above) and w.range_above > 0:
        ax.axvline(w.range_above, color="tab:orange", ls="--", lw=1.2,
                   label=f"range {w.full_scale:.3g} m/s^2 left above {w.range_above:.3g} rad/s")
    ax.axvline(w.configured, color="k", lw=0.8, alpha=0.6, label=f"configured {w.configured:.3g} rad/s")
    _error_axes(ax, "Error against |omega| and the usable window", "upper right")
    return fig


def _error_axes(ax, title, legend):
    """The labels, grid and legend of an error-against-|omega| plot."""
    ax.set_xlabel("|omega| (rad/s)", fontsize=10)
    ax.set_ylabel("rms of ||omega_hat - omega|| (rad/s)", fontsize=10)
    ax.set_title(title, fontsize=11)
    ax.tick_params(labelsize=9)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8.5, loc=legend, framealpha=0.9)


def atom_window_figure(window, configured=None):
    """The usable window of an atom-head array: its error against ``|omega|``, the edges, the best point.

    Parameters
    ----------
    window : errbudget.analysis.usable_window.UsableWindow
    configured : float, optional
        The configured rate, rad/s (a vertical line).

    Returns
    -------
    matplotlib.figure.Figure
    """
    w = window
    fig = _figure()
    ax = fig.add_subplot()
    ax.loglog(w.rates, w.sigma, "-", color="tab:blue", lw=2, label="linearised rms error (projection noise, contrast)")
    ax.loglog(w.rates, 0.1 * w.rates, ":", color="gray", lw=1.2, label="10 % of |omega|")
    lo = w.omega_min if math.isfinite(w.omega_min) else w.rates[0]
    if w.open:
        ax.axvspan(max(lo, w.rates[0]), min(w.omega_top, w.rates[-1]), color="tab:green", alpha=0.12,
                   label=f"usable window {lo:.3g}..{w.omega_top:.3g} rad/s")
    if math.isfinite(w.omega_max_range):
        ax.axvline(w.omega_max_range, color="tab:orange", ls="--", lw=1.2,
                   label=f"fringe range left above {w.omega_max_range:.3g} rad/s")
    if math.isfinite(w.omega_max_contrast):
        ax.axvline(w.omega_max_contrast, color="tab:purple", ls="--", lw=1.2,
                   label=f"contrast below C0/e above {w.omega_max_contrast:.3g} rad/s")
    if math.isfinite(w.best_sigma):
        ax.plot([w.best_rate], [w.best_sigma], "*", color="tab:red", ms=12,
                label=f"best: {w.best_sigma:.3g} rad/s at {w.best_rate:.3g} rad/s")
    if configured is not None:
        ax.axvline(configured, color="k", lw=0.8, alpha=0.6, label=f"configured {configured:.3g} rad/s")
    _error_axes(ax, "The usable window of the atom heads", "best")
    return fig


def tolerance_figure(assessment):
    """Growth of the linearised total with each tolerance source's size (:attr:`Tolerance.curve`), with the
    Monte-Carlo checks.

    Parameters
    ----------
    assessment : errbudget.experiments.assessment.Assessment

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..experiments.assessment import GROWTH

    tols = [t for t in assessment.tolerances if len(t.curve[0])]
    rows = max(1, math.ceil(len(tols) / 2))
    fig = _figure((7.5, 2.6 * rows))
    axes = np.atleast_1d(fig.subplots(rows, 2, squeeze=False)).ravel()
    for ax, t in zip(axes, tols):
        ax.semilogx(*t.curve, color="tab:blue", lw=1.8, label="linearised")
        for g in GROWTH:
            ax.axhline(g, color="gray", ls=":", lw=1)
            if g in t.mc_growth:
                m, sd = t.mc_growth[g]
                ax.errorbar([t.sizes[g]], [m], yerr=[2 * sd], fmt="o", color="tab:red", ms=5,
                            label="Monte Carlo (2 s.e.)" if g == GROWTH[0] else None)
        if t.current > 0:
            ax.axvline(t.current, color="k", lw=0.9, label=f"configured {t.current:.3g} {t.unit}")
        ax.set_xlabel(f"{t.label} ({t.unit})", fontsize=9.5)
        ax.set_ylabel("total / total without it", fontsize=9)
        ax.set_ylim(0.9, 4)
        ax.tick_params(labelsize=8.5)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8, loc="upper left")
    for ax in axes[len(tols):]:
        ax.set_visible(False)
    fig.suptitle("Tolerances: growth of the total rms error of omega_hat", fontsize=11)
    return fig


def estimators_figure(comparison):
    """The estimators' error against ``|omega|`` on simulated runs, with the fused filter's Riccati steady state.

    Parameters
    ----------
    comparison : errbudget.experiments.estimators.EstimatorComparison

    Returns
    -------
    matplotlib.figure.Figure
    """
    c = comparison
    fig = _figure()
    ax = fig.add_subplot()
    for n in c.estimators:
        ax.loglog(c.rates, c.rms_error[n], "o-", ms=4, lw=1.4, label=n)
    if c.riccati_rms is not None:
        ax.loglog(c.rates, c.riccati_rms, "--", color="k", lw=1.2, label="fused: Riccati steady state")
    a = c.averaging
    if a is not None:
        ax.loglog(c.rates, a.filter_rms, ":", marker="v", ms=4, color="tab:gray", lw=1.4,
                  label="W averaged over the fused filter's time constant")
        ax.loglog(c.rates, a.tuned_rms, ":", marker="^", ms=4, color="tab:brown", lw=1.4,
                  label=f"W averaged over {a.tuned_window:g} s (best at the configured rate)")
    ax.axvline(c.configured, color="k", lw=0.8, alpha=0.6, label=f"configured {c.configured:.3g} rad/s")
    ax.set_xlabel("|omega| (rad/s)", fontsize=10)
    ax.set_ylabel("rms of ||omega_hat - omega|| (rad/s)", fontsize=10)
    ax.set_title(f"Estimators on simulated runs ({c.settings['runs']} runs of {c.settings['duration']:g} s a point)",
                 fontsize=11)
    ax.tick_params(labelsize=9)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8.5, framealpha=0.9, loc="best")
    return fig


def hybrid_figure(hybrid):
    """Allan deviation of the gyroscope alone, the array alone and the hybrid.

    Parameters
    ----------
    hybrid : errbudget.experiments.estimators.HybridAllan

    Returns
    -------
    matplotlib.figure.Figure
    """
    h = hybrid
    fig = _figure()
    ax = fig.add_subplot()
    ax.loglog(h.tau, h.gyro, "s-", ms=4, color="tab:orange", label="gyroscope alone")
    ax.loglog(h.tau, h.array, "o-", ms=4, color="tab:blue", label="array alone (fused)")
    ax.loglog(h.tau, h.hybrid, "D-", ms=4, color="k", label="hybrid")
    ax.set_xlabel("tau (s)", fontsize=10)
    ax.set_ylabel("Allan deviation per axis (rad/s)", fontsize=10)
    ax.set_title(f"The hybrid at |omega| = {h.rate:.3g} rad/s\n{gyroscope_text(h.gyroscope)}", fontsize=10)
    ax.tick_params(labelsize=9)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8.5, framealpha=0.9)
    return fig
