"""The reproduction table of the paper: every number it states, with ours beside it.

:func:`reproduction_rows` reads the results of ``errbudget paper all`` (every number
computed in :mod:`errbudget.experiments`); :func:`reproduction_cells`,
:func:`reproduction_markdown` and :func:`reproduction_csv` render the rows;
:mod:`errbudget.report.paper` writes them with the page (``index.html``).
"""
from __future__ import annotations

import numpy as np

from ..experiments.paper import RATIO_PERCENTILES
from ..experiments.resolution import PANELS
from ..model.paper import (ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, PAPER_FIG3A, PAPER_FIG4,
                           PAPER_RANDOM_DIRECTIONS_FACTOR, PAPER_SINGLE_SHOT, PAPER_SOURCE_ONLY_DRIFTS)
from .html import DASH, sig

__all__ = ["REPRODUCTION_COLUMNS", "axis_words", "between_words", "reproduction_cells", "reproduction_csv",
           "reproduction_markdown", "reproduction_rows"]

#: the columns of ``reproduction.csv``
REPRODUCTION_COLUMNS = ("id", "section", "quantity", "unit", "paper_low", "paper_high", "paper_note", "mc", "mc_err",
                        "analytic", "method", "mc_over_paper_low", "mc_over_paper_high", "analytic_over_paper_low",
                        "analytic_over_paper_high", "why")


def _ratio(ours, paper):
    """ours / paper; for a range (lo, hi) the range of ours / paper over it, ascending; None if either is None."""
    if ours is None or paper is None:
        return None
    if isinstance(paper, tuple):
        return (ours / paper[1], ours / paper[0])
    return ours / paper


def _row(rid, section, quantity, unit, paper, digits, note, mc, analytic, method, why, mc_err=None):
    mc = None if mc is None else float(mc)
    analytic = None if analytic is None else float(analytic)
    return {"id": rid, "section": section, "quantity": quantity, "unit": unit, "paper": paper,
            "paper_digits": digits, "paper_note": note, "mc": mc, "mc_err": None if mc_err is None else float(mc_err),
            "analytic": analytic, "method": method if analytic is not None else "",
            "mc_over_paper": _ratio(mc, paper), "analytic_over_paper": _ratio(analytic, paper), "why": why}


def _where(value, lo, hi):
    """'inside', 'below' or 'above' the interval [lo, hi]."""
    return "below" if value < lo else ("above" if value > hi else "inside")


def axis_words(name):
    """The drift pattern's axis name of a Fig. 3a run in words.

    Parameters
    ----------
    name : str
        ``settings["axis_name"]`` of a :class:`~errbudget.experiments.paper.Fig3aResult`.

    Returns
    -------
    str
        ``'along omega'`` for ``'along'``, else ``name``.
    """
    return {"along": "along omega"}.get(name, name)


def between_words(value, a, b):
    """Where ``value`` lies against the interval ``[min(a, b), max(a, b)]``, in words.

    Parameters
    ----------
    value, a, b : float

    Returns
    -------
    str
        ``'lies below both'``, ``'lies above both'`` or ``'lies between, closer to the lower end'``
        (or ``upper``).
    """
    lo, hi = min(a, b), max(a, b)
    if value < lo:
        return "lies below both"
    if value > hi:
        return "lies above both"
    return "lies between, closer to the " + ("lower" if value - lo < hi - value else "upper") + " end"


def _against(mc, err, analytic, k):
    """' Monte Carlo / analytic x (z standard errors).' or ''."""
    if not analytic or not err:
        return ""
    an = analytic["drift_per_day"][k]
    return f" Monte Carlo / analytic {mc / an:.4f}, {abs(mc - an) / err:.2g} standard errors of the fit apart."


def _fig3a_rows(res):
    """Rows of the tau of the minimum, the minimum, the drift at the paper's w, the factor ten (one Fig. 3a run)."""
    st, rows, a = res.settings, res.rows(), res.analytic
    axis = st["axis_name"]
    sec = f"Long-term stability, Fig. 3a (drift axis {axis_words(axis)})"
    p = PAPER_FIG3A
    k = res.reference_index()
    w = res.ws[k]
    r = rows[k]
    out = []
    taus = sorted({x["tau_min_s"] for x in rows})
    same = ("the same for every w, as the paper says" if len(taus) == 1 else
            f"from {taus[0]:.3g} to {taus[-1]:.3g} s over w")
    tw, ta = r["tau_min_first_order_worst_axis_s"], r["tau_min_first_order_along_omega_s"]
    grid = (" The Monte Carlo's minimum can only fall on its octave grid of taus (a power of two times dt), where the "
            "curve is flat;" if st["taus"] == "octave" else " The Monte Carlo's minimum is on its grid of taus;")
    out.append(_row(
        f"fig3a-{axis}-tau-min", sec, f"tau after which the bias limits the accuracy (minimum of the Allan deviation), "
        f"w = {w:g} rad/s", "s", p["tau_bias_limit_s"], 1, "about, whatever w", r["tau_min_s"],
        a["tau_min_fine"][k] if a else None, "analytic Allan budget, 100 taus a decade",
        "The paper fixes the pattern's signs (central head +u, the others -u), not its axis u. White noise "
        "(N^2/tau) and the ramp (R^2 tau^2/2) put the minimum at (N^2/R^2)^(1/3): "
        f"{tw:.3g} s for the worst u, {ta:.3g} s for u along omega (N measured, R first order); the paper's "
        f"~{p['tau_bias_limit_s']:.0e} s {between_words(p['tau_bias_limit_s'], tw, ta)}.{grid} measured: {same}."))
    out.append(_row(
        f"fig3a-{axis}-sigma-min", sec, f"minimum of the total Allan deviation, w = {w:g} rad/s", "rad/s", None, 1,
        "only drawn, in its Fig. 3a", r["sigma_min_rad_s"], a["sigma_min_fine"][k] if a else None,
        "analytic Allan budget, 100 taus a decade",
        "No value in the paper's text to compare with. Both terms scale as 1/w, so the minimum does too"
        + (f"; Monte Carlo over analytic on the same taus: {r['sigma_min_rad_s'] / a['sigma_min'][k]:.4f}." if a
           else ".")))
    c_worst, c_along = res.drift_coefficients(k)
    d_worst, d_along = r["drift_first_order_worst_axis"], r["drift_first_order_along_omega"]
    case = ("" if (w == p["drift_w_rad_s"] and st["l"] == p["drift_l_m"]) else
            f" (this run's w and l; the paper's value is for w = {p['drift_w_rad_s']:g} rad/s, l = {p['drift_l_m']:g} m)")
    out.append(_row(
        f"fig3a-{axis}-drift", sec, f"drift of omega_hat at w = {w:g} rad/s, l = {st['l']:g} m", "rad/s/day",
        p["drift_per_day"], 2, "about; the worst case, axis u not given", r["drift_fit_rad_s_day"],
        a["drift_per_day"][k] if a else None, "analytic Allan budget, first order",
        "The paper's pattern fixes the signs, not the axis u, and u matters: to first order the drift is "
        f"c beta_dot/(l w) with c = {c_worst:.4f} for the worst u and {c_along:.4f} for u along omega, "
        f"{d_worst:.3g} and {d_along:.3g} rad/s/day here{case}; the paper's {p['drift_per_day']:.2g} "
        f"{between_words(p['drift_per_day'], d_worst, d_along)}. Monte Carlo: straight-line fit of the error (its "
        f"standard error shown); from the Allan ramp region {r['drift_allan_rad_s_day']:.3g} +- "
        f"{r['drift_allan_err']:.2g}.{_against(r['drift_fit_rad_s_day'], r['drift_fit_err'], a, k)} The paper says "
        "neither which u it used nor how it read the drift off its curve.", mc_err=r["drift_fit_err"]))
    for i in range(len(rows) - 1):
        r0, r1 = rows[i], rows[i + 1]
        d0, d1 = r0["drift_fit_rad_s_day"], r1["drift_fit_rad_s_day"]
        ratio = d0 / d1
        e0, e1 = r0["drift_fit_err"], r1["drift_fit_err"]
        law = res.ws[i + 1] / res.ws[i]
        an = a["drift_per_day"][i] / a["drift_per_day"][i + 1] if a else None
        why = (f"To first order the drift is exactly proportional to 1/w (c beta_dot/(l w)), hence {law:g}. The "
               f"Monte Carlo ratio is that of two straight-line fits ({d0:.4g} and {d1:.4g} rad/s/day"
               + (f", standard errors {e0:.2g} and {e1:.2g}" if e0 is not None and e1 is not None else "")
               + f"), {ratio - law:+.2g} from {law:g}. The runs share their seed (paired: the same noise, scaled by "
               "1/w to first order), so the fits' errors largely cancel in the ratio and are not combined here.")
        out.append(_row(
            f"fig3a-{axis}-ratio-{i}", sec, f"drift at w = {res.ws[i]:g} over drift at w = {res.ws[i + 1]:g} rad/s",
            "1", law, 2, "'increasing omega by a factor of ten ... improves the drift by ten'" if law == 10 else
            "the law the paper states (drift ~ 1/w)", ratio, an, "analytic Allan budget, first order", why))
    return out


def _source_only_rows(res):
    """Rows of the drifts the LaTeX source states only in a commented-out paragraph (first order; no run)."""
    sec = "Long-term stability, LaTeX source only"
    (w5, l2, d52), (_, _, d12), (_, _, d11) = PAPER_SOURCE_ONLY_DRIFTS
    p5 = PAPER_FIG3A["drift_per_day"]
    out = []
    for x in res.source_only_drifts():
        w, l, d, worst, along = (x[k] for k in ("w_rad_s", "l_m", "paper_rad_s_day", "worst_rad_s_day",
                                                "along_rad_s_day"))
        out.append(_row(
            f"source-drift-w{w:g}-l{l:g}", sec, f"drift of omega_hat at w = {w:g} rad/s, l = {l:g} m (worst case)",
            "rad/s/day", d, 2, "in a paragraph commented out of the LaTeX source", None, worst,
            "first order, worst axis",
            "Not in the published text: a commented-out paragraph of the LaTeX source (the published one keeps "
            f"{p5:.2g} at w = 5 rad/s, l = 1 m alone). No Monte Carlo run at this w and l; to first order "
            f"{worst:.3g} rad/s/day with the worst u, {along:.3g} with u along omega. The source's values do not "
            f"scale as 1/(l w) among themselves (w = {w5:g} rad/s: l = 1 -> {l2:g} m divides them by "
            f"{p5 / d52:.2f}, not {l2:g}; l = 1 m: w = 1 -> {w5:g} rad/s by {d11 / p5:.2f}, not {w5:g}); why is not "
            "established."))
    return out


def _directions_rows(res):
    f = res.factors()
    st = res.settings
    sec = "Long-term stability, random drift directions"
    rs = np.asarray(res.random_sets)
    n = len(rs)
    se = res.rms_ratio_se()
    sq2 = PAPER_RANDOM_DIRECTIONS_FACTOR
    common = f"{n} sets of each kind (seed {st['seed']}), first-order drifts at w = {res.w:g} rad/s, l = {res.l:g} m"
    return [
        _row("directions-rms", sec, "improvement of random drift directions on the worst case, read as a ratio of "
             "rms drifts (pattern with a random axis / independent random directions)", "1", sq2, 4,
             "'on average ... a factor of sqrt(2)'", f["pattern_rms_over_random_rms"], None, "",
             f"{common}. The pattern's head differences b_k - b_0 = -2u have squared length "
             f"{res.pattern_sq_difference:.3g}, independent unit vectors {res.random_sq_difference:.3g} on average "
             f"(the square root of their ratio: {f['expected_rms_ratio']:.3f}). Sampling standard error of the "
             f"ratio {se:.2g} (delta method): {abs(f['pattern_rms_over_random_rms'] - sq2) / se:.1f} standard "
             "errors from sqrt(2). The paper does not say which average it means.", mc_err=se),
        _row("directions-worst-mean", sec, "improvement of random drift directions on the worst case, read as the "
             "worst case (the pattern on its worst axis) over the mean drift of random sets", "1", sq2, 4,
             "'on average ... a factor of sqrt(2)'", f["worst_over_mean_random"], None, "",
             f"{common}. Larger than sqrt(2): the pattern's own drift varies by a factor {f['worst_over_along']:.3g} "
             f"with its axis (worst over along omega). Per set, worst/random has median "
             f"{f['worst_over_random_median']:.3f}, {RATIO_PERCENTILES[0]:g}-{RATIO_PERCENTILES[1]:g} % range "
             f"{f['worst_over_random_p5']:.3f} to {f['worst_over_random_p95']:.3f}; "
             f"{int(np.sum(rs > res.worst))} of the {n} random sets drift more than the paper's worst case."),
    ]


def _fig4_rows(study):
    st, cf = study.settings, study.closed_forms
    lo, hi = PAPER_FIG4["threshold_range"]
    m = st["threshold_mag"]
    out = []
    names = {"b": ("position error delta_r", "m"), "c": ("misalignment theta", "rad"),
             "c_gravity": ("misalignment theta with gravity", "rad")}
    for panel, t in study.thresholds.items():
        what, unit = names.get(panel, (PANELS[panel][2], PANELS[panel][1]))
        sec = f"Resolution analysis, Fig. 4{panel}"
        for i, q in enumerate(st["levels"]):
            x_mc, x_lin = t["mc"][i], t["linear"][i]
            ref = x_mc if x_mc is not None else x_lin
            pos = "not reached on the grid" if ref is None else f"{_where(ref, lo, hi)} the paper's range"
            why = (f"The paper does not define its threshold; ours is where the mean error reaches {q:g} times its "
                   f"noise-only value (log-log interpolation), at l = {st['l']:g} m, |omega| = {m:g} rad/s, on the "
                   f"paper's random motion; {pos}. Monte Carlo interpolated on the thresholds' grid, linearised on "
                   "one four times finer (errbudget.experiments.resolution.thresholds).")
            if panel == "c_gravity":
                gf = study.gravity_factor["mc"][i]
                why += (f" Gravity ({st['gravity']:g} m/s^2), which the paper leaves out, makes the misalignment term "
                        f"{cf['gravity_factor']:.3g} times larger for a constant omega along (1,1,1) (closed form)"
                        + (f"; on the random motion the threshold falls by {gf:.3g} (Monte Carlo)." if gf else "."))
            out.append(_row(f"fig4-{panel}-threshold-{q:g}", sec,
                            f"threshold of {what} (error x {q:g} its noise-only value), l = {st['l']:g} m", unit,
                            (lo, hi), 1, "'between 1e-5 and 1e-4'" + (" (without gravity)" if panel == "c_gravity"
                                                                         else ""),
                            x_mc, x_lin, "linearised", why))
    a = study.panels.get("a")
    if a is not None and len(a.values) > 1:
        sec = "Resolution analysis, Fig. 4a"
        j = int(np.argmin(np.abs(np.log(a.values / PAPER_SINGLE_SHOT["aaa_l_m"]))))
        from ..analysis.symbolic import paper_constant_c

        c = float(paper_constant_c())
        for i, w in enumerate(a.magnitudes):
            r_mc = (a.mc[i, -1] * a.values[-1]) / (a.mc[i, 0] * a.values[0])
            r_lin = (a.linear[i, -1] * a.values[-1]) / (a.linear[i, 0] * a.values[0])
            out.append(_row(
                f"fig4a-l-law-w{w:g}", sec, f"error x l at l = {a.values[-1]:.3g} m over at l = {a.values[0]:.3g} m, "
                f"|omega| = {w:g} rad/s (Eq. omega_resolution: error ~ 1/l)", "1", 1.0, 1, "the law, no number",
                r_mc, r_lin, "linearised",
                f"Mean error over {a.settings['runs']} runs of {a.settings['duration']:g} s on the paper's random "
                "motion. Run r uses seed r at every l (paired runs: the same noise), so the ratio tests the law "
                f"itself rather than sampling: Monte Carlo {r_mc:.6g}, linearised {r_lin:.6g}."))
        l_aaa = a.values[j]
        for i, w in enumerate(a.magnitudes):
            first = c * st["resolution"] / (l_aaa * w)
            out.append(_row(
                f"fig4a-single-shot-w{w:g}", sec, f"single-shot resolution of the AAA: mean error at l = "
                f"{l_aaa:.3g} m, |omega| = {w:g} rad/s", "rad/s", PAPER_SINGLE_SHOT["aaa_rad_s"], 1,
                f"'~1e-5 even for very large arrays with l = {PAPER_SINGLE_SHOT['aaa_l_m']:g} m'",
                a.mc[i, j], a.linear[i, j], "linearised",
                "The paper's ~1e-5 rad/s is an order of magnitude read off its Fig. 4a, at an |omega| it does not "
                f"name; ours scales as 1/|omega| (first order for a constant omega along (1,1,1): {c:.4f} "
                f"res/(l |omega|) = {first:.3g} rad/s).", mc_err=a.mc_err[i, j]))
    return out


def _atomic_single_shot_rows(study):
    """The atomic gyroscopes' single-shot resolution against the AAA's (Fig. 4a at the l nearest the paper's 2 m)."""
    a = study.panels.get("a")
    if a is None:
        return []
    j = int(np.argmin(np.abs(np.log(a.values / PAPER_SINGLE_SHOT["aaa_l_m"]))))
    l_aaa = a.values[j]
    i1 = int(np.argmin(np.abs(np.log(np.asarray(a.magnitudes) / 1.0))))
    lo_a, hi_a = PAPER_SINGLE_SHOT["atomic_rad_s"]
    return [_row(
        "atomic-single-shot", "Comparison with atomic gyroscopes",
        f"single-shot resolution of atomic gyroscopes against the AAA's (l = {l_aaa:.3g} m, "
        f"|omega| = {a.magnitudes[i1]:g} rad/s)", "rad/s", (lo_a, hi_a), 1, "'~1e-8 - 1e-9' (its Ref. Savoie 2018)",
        a.mc[i1, j], a.linear[i1, j], "linearised",
        "Not a discrepancy: the paper's point that atomic gyroscopes' single shot is better than the AAA's, by the "
        "ratio shown (ours / theirs); it proposes more accelerometers or hybridising with classical sensors.",
        mc_err=a.mc_err[i1, j])]


def _scaling_rows(rows):
    from ..analysis.symbolic import paper_constant_c

    c = float(paper_constant_c())
    sec = "Resolution analysis, Eq. omega_resolution (scaling law)"
    r0 = rows[0]
    common = (f"constant omega = w (1,1,1)/sqrt(3), T = {r0['duration']:g} s ({r0['samples']} samples), seed "
              f"{r0['seed']}, white noise only")
    out = [_row(f"scaling-c-w{r['w']:g}", sec, f"mean error x l x w / res at w = {r['w']:g} rad/s", "1", None, 1,
                "a proportionality, no constant", r["scaling"], c, "first order, closed form",
                f"The paper's Eq. omega_resolution states only proportionality; c is ours ({common}); the first-order "
                f"value is errbudget.analysis.symbolic.paper_constant_c. Difference {100 * (r['scaling'] / c - 1):+.2f} %; "
                "paper_rows does not record the sampling error of the mean.") for r in rows]
    if len(rows) > 1:
        lo, hi = rows[0], rows[-1]
        same = [r["w"] for r in rows[1:] if r["scaling"] == rows[1]["scaling"]]
        out.append(_row(
            "scaling-constancy", sec, f"mean error x l x w at w = {lo['w']:g} over at w = {hi['w']:g} rad/s", "1", 1.0,
            1, "the law: error ~ 1/w", lo["scaling"] / hi["scaling"], 1.0, "first order, exactly 1",
            "Every w uses the same seed, so a linear estimate would give the same constant at every w exactly"
            + (f" (as w = {', '.join(f'{w:g}' for w in same)} rad/s do)" if len(same) > 1 else "")
            + f"; the difference at w = {lo['w']:g} rad/s is therefore the non-linear part of the estimation "
            "(estimator and self-contained prior), not sampling."))
    return out


def _atomic_rows(res):
    st, rows, a = res.settings, res.rows(), res.analytic
    sec = "Comparison with atomic gyroscopes"
    k = res.reference_index()
    r, w = rows[k], res.ws[k]
    lim = ATOMIC_GYRO_LIMIT_PER_DAY
    p5 = PAPER_FIG3A["drift_per_day"]
    c_worst, c_along = res.drift_coefficients(k)
    rate = st["drift_per_day"]
    out = [_row(
        "atomic-limit", sec, f"hypothesised stability limit of atomic gyroscopes against our drift at w = {w:g} "
        f"rad/s, l = {st['l']:g} m (drift axis {axis_words(st['axis_name'])})", "rad/s/day", lim, 1, "'~7e-8'",
        r["drift_fit_rad_s_day"], a["drift_per_day"][k] if a else None, "analytic Allan budget, first order",
        f"The paper's conclusion says the AAA's long-term stability surpasses this limit; its own {p5:.2g} rad/s/day "
        f"at w = 5 rad/s, l = 1 m is {p5 / lim:.2f} times it. To first order (drift c beta_dot/(l w)) the limit is "
        f"reached for l w >= {c_worst * rate / lim:.3g} m rad/s with the worst u, {c_along * rate / lim:.3g} with u "
        "along omega.", mc_err=r["drift_fit_err"])]
    lo, hi = min(ATOMIC_GYRO_DRIFTS_PER_DAY), max(ATOMIC_GYRO_DRIFTS_PER_DAY)
    for i, (wi, ri) in enumerate(zip(res.ws, rows)):
        d = ri["drift_fit_rad_s_day"]
        pos = _where(d, lo, hi)
        out.append(_row(
            f"atomic-range-w{wi:g}", sec, f"bias drifts of atomic gyroscopes against our drift at w = {wi:g} rad/s "
            f"(drift axis {axis_words(st['axis_name'])})", "rad/s/day", (lo, hi), 1, "'~1e-5 - 1e-9'", d,
            a["drift_per_day"][i] if a else None, "analytic Allan budget, first order",
            f"Ours lies {pos} the atomic gyroscopes' range"
            + (" (the paper: with l = 1 m the AAA is not suitable for small |omega| over a long time)."
               if pos == "above" else "."), mc_err=ri["drift_fit_err"]))
    return out


def reproduction_rows(fig3a=None, fig3a_along=None, fig3b=None, directions=None, scaling=None, fig4=None):
    """One row per number the paper states, with ours beside it (from the results of ``errbudget paper all``).

    Every part is optional: the rows of a part not given are left out.

    Parameters
    ----------
    fig3a, fig3a_along : errbudget.experiments.paper.Fig3aResult, optional
        Fig. 3a with the drift pattern on the worst axis, and along omega.
    fig3b : errbudget.experiments.paper.Fig3bResult, optional
        Not used by the table (the paper states no number of Fig. 3b); accepted so that
        every part can be passed.
    directions : errbudget.experiments.paper.DirectionsResult, optional
    scaling : list of dict, optional
        :func:`errbudget.experiments.scaling.paper_rows`.
    fig4 : errbudget.experiments.resolution.Fig4Study, optional

    Returns
    -------
    list of dict
        ``id``, ``section``, ``quantity``, ``unit``; ``paper`` (float, a (low, high)
        range, or None where the paper gives no number), ``paper_digits`` (the digits it
        states), ``paper_note`` (how it states it); ``mc`` (Monte Carlo: simulated runs;
        sampled direction sets for the directions study) and ``mc_err`` (its standard
        error where known); ``analytic`` and ``method`` (the toolkit's analytic,
        first-order or linearised value); ``mc_over_paper``, ``analytic_over_paper``
        (ours / paper, a range for a range, None without one of them); ``why`` (why they
        differ, from the results; where the cause is not established, the text says so).
    """
    rows = []
    if fig3a is not None:
        rows += _fig3a_rows(fig3a) + _source_only_rows(fig3a)
    if fig3a_along is not None:
        rows += _fig3a_rows(fig3a_along)
    if directions is not None:
        rows += _directions_rows(directions)
    if fig4 is not None:
        rows += _fig4_rows(fig4)
    if scaling:
        rows += _scaling_rows(scaling)
    if fig3a is not None:
        rows += _atomic_rows(fig3a)
    if fig4 is not None:
        rows += _atomic_single_shot_rows(fig4)
    return rows


def _show_range(x, digits, sep=" to "):
    if x is None:
        return None
    if isinstance(x, tuple):
        return f"{sig(x[0], digits)}{sep}{sig(x[1], digits)}"
    return sig(x, digits)


def reproduction_cells(row):
    """A row's numbers as shown in the page and in ``reproduction.md``.

    Parameters
    ----------
    row : dict
        A row of :func:`reproduction_rows`.

    Returns
    -------
    dict of str to str
        ``paper`` (the paper's digits; ``not stated``), ``mc`` and ``analytic`` (4
        significant digits, ``mc`` with ``± <standard error>`` to 2 digits where known;
        ``–`` without), ``mc_over_paper`` and ``analytic_over_paper`` (4 digits; ``a to
        b`` for a range; ``–``), in the notation of :func:`errbudget.report.html.sig`.
    """
    mc = _show_range(row["mc"], 4)
    if mc is not None and row["mc_err"] is not None:
        mc += f" ± {sig(row['mc_err'], 2)}"
    return {"paper": _show_range(row["paper"], row["paper_digits"]) or "not stated",
            "mc": mc or DASH, "analytic": _show_range(row["analytic"], 4) or DASH,
            "mc_over_paper": _show_range(row["mc_over_paper"], 4) or DASH,
            "analytic_over_paper": _show_range(row["analytic_over_paper"], 4) or DASH}


def reproduction_markdown(rows):
    """The reproduction table as Markdown (``reproduction.md`` without its provenance line).

    Parameters
    ----------
    rows : list of dict
        :func:`reproduction_rows`.

    Returns
    -------
    str
    """
    def esc(t):
        return str(t).replace("|", "\\|")

    lines = ["# Reproduction of Shettell & Dumke: every number the paper states, and ours", "",
             "Monte Carlo: simulated runs (for the random directions: sampled direction sets, first-order drifts); "
             "analytic: the toolkit's analytic, first-order or linearised value (method named). Ratios are ours / "
             "the paper's; for a range, the range of the ratio over it.", "",
             "| quantity | unit | paper | ours: Monte Carlo | ours: analytic | MC / paper | analytic / paper "
             "| why they differ |", "|---|---|---|---|---|---|---|---|"]
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            lines.append(f"| **{esc(section)}** | | | | | | | |")
        c = reproduction_cells(r)
        analytic = c["analytic"] + (f" ({r['method']})" if r["method"] else "")
        paper = c["paper"] + f" ({r['paper_note']})" if r["paper"] is not None else f"not stated: {r['paper_note']}"
        lines.append(f"| {esc(r['quantity'])} | {esc(r['unit'])} | {esc(paper)} "
                     f"| {c['mc']} | {esc(analytic)} | {c['mc_over_paper']} | {c['analytic_over_paper']} "
                     f"| {esc(r['why'])} |")
    lines.append("")
    return "\n".join(lines)


def reproduction_csv(rows):
    """The reproduction table as CSV text (``reproduction.csv`` without its provenance lines).

    Parameters
    ----------
    rows : list of dict
        :func:`reproduction_rows`.

    Returns
    -------
    str
        The column names (:data:`REPRODUCTION_COLUMNS`) as a ``# `` line, then one
        line per row: numbers to 6 significant digits (empty where there is none; a
        single value has ``low == high``), texts quoted.
    """
    import csv
    import io

    def num(x):
        return "" if x is None else format(float(x), ".6g")

    def lohi(x):
        if x is None:
            return ["", ""]
        return [num(x[0]), num(x[1])] if isinstance(x, tuple) else [num(x), num(x)]

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([r["id"], r["section"], r["quantity"], r["unit"], *lohi(r["paper"]), r["paper_note"], num(r["mc"]),
                    num(r["mc_err"]), num(r["analytic"]), r["method"], *lohi(r["mc_over_paper"]),
                    *lohi(r["analytic_over_paper"]), r["why"]])
    return "# " + ",".join(REPRODUCTION_COLUMNS) + "\n" + buf.getvalue()
