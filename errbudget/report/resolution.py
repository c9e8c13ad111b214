"""Reports of the paper's resolution analysis (its Fig. 4).

:func:`write_fig4_panel` renders one :class:`errbudget.experiments.resolution.Fig4Result`
(CSV and PNG); :func:`write_fig4` the whole
:class:`errbudget.experiments.resolution.Fig4Study` (every panel, the linearisation
curve and ``fig4.md`` with the thresholds and the closed forms). Every number comes
from the study; the paper's statements from
:data:`errbudget.model.paper.PAPER_FIG4`. Files are written atomically and
existing ones refused unless ``overwrite=True`` (all of a call's files checked before
the first is written); ``fig4_files`` and ``fig4_panel_files`` name them.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..experiments.resolution import PANELS
from ..model.paper import PAPER_FIG4
from .figures import fig4_figure, linearisation_figure
from .provenance import check_outputs, provenance, save_png, write_csv, write_markdown

__all__ = ["fig4_figures", "fig4_files", "fig4_markdown", "fig4_panel_files", "level_label", "write_fig4",
           "write_fig4_panel"]


def _out(out_dir, names, overwrite):
    """The output directory, created, after refusing any of ``names`` that exists (unless ``overwrite``)."""
    check_outputs(out_dir, names, overwrite)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return out


def fig4_panel_files(panel):
    """The files :func:`write_fig4_panel` writes for a panel.

    Parameters
    ----------
    panel : str
        A key of :data:`errbudget.experiments.resolution.PANELS`.

    Returns
    -------
    list of str
        ``fig4<panel>.csv``, ``fig4<panel>.png``.
    """
    return [f"fig4{panel}.csv", f"fig4{panel}.png"]


def fig4_files(panels=None):
    """The files :func:`write_fig4` writes.

    Parameters
    ----------
    panels : iterable of str, optional
        The study's panels (default: every key of
        :data:`errbudget.experiments.resolution.PANELS`, as :func:`errbudget.experiments.resolution.fig4_study`
        computes them).

    Returns
    -------
    list of str
        ``fig4<panel>.csv``, ``fig4<panel>.png`` per panel, then ``linearisation.csv``,
        ``linearisation.png``, ``fig4.md``.
    """
    names = [n for p in (PANELS if panels is None else panels) for n in fig4_panel_files(p)]
    return names + ["linearisation.csv", "linearisation.png", "fig4.md"]


def level_label(level):
    """A threshold level as text: ``x 1.1 (+10 %)``.

    Parameters
    ----------
    level : float
        Factor on the noise-only mean error.

    Returns
    -------
    str
    """
    return f"x {level:g} (+{100 * (level - 1):g} %)"


def write_fig4_panel(result, out_dir, command=None, prov=None, overwrite=False, figure=None):
    """Write ``fig4<panel>.csv`` and ``fig4<panel>.png`` (each atomically).

    Parameters
    ----------
    result : errbudget.experiments.resolution.Fig4Result
    out_dir : path-like
    command : str, optional
        The command line that made the files (default: a description of this call).
    prov : errbudget.report.provenance.Provenance, optional
        Use this provenance instead (``command`` is then ignored).
    overwrite : bool
        Replace existing files; else, if either exists, nothing is written
        (ValueError naming ``out_dir``).
    figure : matplotlib.figure.Figure, optional
        The panel's figure (default: :func:`errbudget.report.figures.fig4_figure` of
        ``result`` alone, without the study's thresholds; :func:`write_fig4` passes the
        figure of :func:`fig4_figures`).

    Returns
    -------
    list of Path
    """
    out = _out(out_dir, fig4_panel_files(result.panel), overwrite)
    if prov is None:
        prov = provenance(command if command is not None else
                          f"Python: errbudget.report.resolution.write_fig4_panel({result.settings['call']})")
    name = f"fig4{result.panel}"
    cols, head = [result.values], [PANELS[result.panel][0]]
    for i, w in enumerate(result.magnitudes):
        cols += [result.mc[i], result.mc_err[i], result.linear[i]]
        head += [f"mc_w{w:g}", f"mc_err_w{w:g}", f"linear_w{w:g}"]
    return [write_csv(out / f"{name}.csv", cols, head, prov, overwrite=overwrite),
            save_png(fig4_figure(result) if figure is None else figure, out / f"{name}.png", prov,
                     overwrite=overwrite)]


def fig4_figures(study):
    """Every figure of a Fig. 4 study, with the thresholds and the tolerance marked.

    Panels b, c and c_gravity show the paper's threshold range and the Monte-Carlo
    thresholds of :attr:`~errbudget.experiments.resolution.Fig4Study.thresholds`; panel a
    the first-order law ``c res / (l |omega|)`` with c of
    :func:`errbudget.analysis.symbolic.paper_constant_c`; the linearisation curve its
    tolerance band and :attr:`~errbudget.experiments.resolution.Fig4Study.linear_down_to`.

    Parameters
    ----------
    study : errbudget.experiments.resolution.Fig4Study

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``fig4<panel>`` per panel, then ``linearisation`` (the stems of their PNG files).
    """
    from ..analysis.symbolic import paper_constant_c

    st = study.settings
    figs = {}
    for panel, r in study.panels.items():
        kw = {}
        if panel in study.thresholds:
            kw.update(thresholds=study.thresholds[panel], threshold_mag=st["threshold_mag"])
        if panel == "a":
            kw.update(scaling_constant=float(paper_constant_c()), resolution=st["resolution"])
        figs[f"fig4{panel}"] = fig4_figure(r, **kw)
    mags, ratio = study.linearisation
    figs["linearisation"] = linearisation_figure(mags, ratio, st["tolerance"], st["l"], down_to=study.linear_down_to)
    return figs


def _x(value, unit):
    return "not reached" if value is None else f"{value:.3g} {unit}"


def _f(value):
    return "n/a" if value is None else f"{value:.3g}"


def fig4_markdown(study):
    """The Fig. 4 report (``fig4.md``) without its provenance line.

    Parameters
    ----------
    study : errbudget.experiments.resolution.Fig4Study

    Returns
    -------
    str
    """
    st = study.settings
    mags = ", ".join(f"{m:g}" for m in st["magnitudes"])
    lines = ["# Fig. 4: resolution analysis, Monte Carlo and linearised", "",
             f"Paper layout, paper white noise ({st['sigma']:.4g} m/s^2 per component, resolution "
             f"{st['resolution']:g} m/s^2), the paper's random motion at fixed |omega| = {mags} rad/s, "
             f"{st['runs']} runs of T = {st['duration']:g} s, dt = {st['dt']:g} s, self-contained prior (Monte "
             f"Carlo); the linearised route uses the same trajectory (every {st['stride']}th sample) and the same "
             f"static errors; l = {st['l']:g} m for panels b and c, gravity {st['gravity']:g} m/s^2 in c_gravity."
             + (" Reduced scale (`--quick`): a check, not the paper." if st["quick"] else ""), ""]
    for panel, r in study.panels.items():
        dev, se = r.deviation()
        lines.append(f"- panel {panel}: largest |linear/MC - 1| = {dev:.3f} (MC standard error up to "
                     f"{se:.3f} relative)")
    levels = st["levels"]
    lines += ["", f"Thresholds at l = {st['l']:g} m, |omega| = {st['threshold_mag']:g} rad/s: where the mean error "
              "exceeds its noise-only value by the factors " + " and ".join(level_label(q) for q in levels)
              + " (log-log interpolation).", "",
              "| panel | method | " + " | ".join(level_label(q) for q in levels) + " |",
              "|---|---|" + "---|" * len(levels)]
    for panel, t in study.thresholds.items():
        unit = PANELS[panel][1]
        for method in ("linear", "mc"):
            lines.append(f"| {panel} | {method} | " + " | ".join(_x(x, unit) for x in t[method]) + " |")
    cf = study.closed_forms
    n, pos, mis, grav = cf["noise"], cf["position"], cf["misalignment"], cf["misalignment_gravity"]
    lo, hi = PAPER_FIG4["threshold_range"]
    gf = study.gravity_factor
    measured = "; ".join(f"{level_label(q)}: {_f(gf['linear'][i])} linearised, {_f(gf['mc'][i])} Monte Carlo"
                         for i, q in enumerate(levels))
    lines += ["", f"The paper: for l = {PAPER_FIG4['l_m']:g} m the thresholds of delta_r and theta lie between "
              f"{lo:.0e} and {hi:.0e} (m, rad), and larger |omega| makes the deviation worse. Closed forms of the "
              "first-order terms on this layout (omega along (1,1,1); errbudget.analysis.symbolic): rms "
              f"{pos['expr']} {pos['per']} ({pos['value']:.4g}) and {mis['expr']} {mis['per']} ({mis['value']:.4g}), "
              f"against the noise rms {n['expr']} {n['per']} ({n['value']:.4g}); with gravity g the misalignment "
              f"term is {cf['misalignment_full']} (w = |omega|), ~ {grav['expr']} {grav['per']} "
              f"({grav['value']:.4g}) for g >> l |omega|^2. At |omega| = {cf['w']:g} rad/s, l = {cf['l']:g} m, "
              f"g = {cf['g']:g} m/s^2 that is {cf['gravity_factor']:.3g} times the term without gravity, so for a "
              "constant omega along (1,1,1) the theta threshold would fall by about that factor; measured here on "
              f"the paper's random motion (theta threshold without gravity over with): {measured}.", ""]
    lm, _ = study.linearisation
    tol = st["tolerance"]
    d = np.array2string(st["linearisation_direction"], precision=4)
    if study.linear_down_to is not None:
        lines.append(f"Linearisation (ratio of standard deviations within {100 * tol:g} %, omega along {d}, "
                     f"{st['n_linearisation']} ensemble members) holds down to |omega| = {study.linear_down_to:.3g} "
                     f"rad/s on this grid ({lm.min():.3g} to {lm.max():.3g} rad/s, linearisation.png); below, "
                     "|omega|^2 l approaches the noise of W and the square roots of the estimator are no longer "
                     "linear.")
    else:
        lines.append(f"Linearisation (ratio within {100 * tol:g} %) fails on the whole grid.")
    lines.append("")
    return "\n".join(lines)


def write_fig4(study, out_dir, command=None, overwrite=False):
    """Write every panel, ``linearisation.csv``/``.png`` and ``fig4.md`` (each atomically).

    Parameters
    ----------
    study : errbudget.experiments.resolution.Fig4Study
    out_dir : path-like
    command : str, optional
        The command line that made the files (default: a description of this call).
    overwrite : bool
        Replace existing files; else, if any of them exists, nothing is written
        (ValueError naming ``out_dir``).

    Returns
    -------
    list of Path
        ``fig4<panel>.csv``, ``fig4<panel>.png`` per panel, then ``linearisation.csv``,
        ``linearisation.png``, ``fig4.md``.
    """
    out = _out(out_dir, fig4_files(study.panels), overwrite)
    prov = provenance(command if command is not None else
                      f"Python: errbudget.report.resolution.write_fig4({study.settings['call']})")
    figs = fig4_figures(study)
    paths = []
    for panel, r in study.panels.items():
        paths += write_fig4_panel(r, out, prov=prov, overwrite=overwrite, figure=figs[f"fig4{panel}"])
    mags, ratio = study.linearisation
    paths.append(write_csv(out / "linearisation.csv", [mags, *ratio.T],
                           ["omega_rad_s", "ratio_x", "ratio_y", "ratio_z"], prov, overwrite=overwrite))
    paths.append(save_png(figs["linearisation"], out / "linearisation.png", prov, overwrite=overwrite))
    paths.append(write_markdown(out / "fig4.md", fig4_markdown(study), prov, overwrite=overwrite))
    return paths
