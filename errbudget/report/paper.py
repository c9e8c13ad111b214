"""Reports of the paper's long-term stability experiments (Fig. 3a, Fig. 3b, random directions).

Each ``write_*`` renders a result of :mod:`errbudget.experiments.paper` as CSV, PNG and
Markdown, every number taken from the result (the paper's statements from the named
constants of the experiments, said to be the paper's), every file stamped with its
provenance (:mod:`errbudget.report.provenance`), each written atomically; existing
files are refused (all of a call's files checked before the first is written) unless
``overwrite=True``. ``*_markdown`` give the Markdown body alone, ``*_files`` the names
of the files a writer writes.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..experiments.paper import (ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, ATOMIC_GYRO_RECORDS,
                                 PAPER_FIG3A, PAPER_RANDOM_DIRECTIONS_FACTOR, RATIO_PERCENTILES)
from ..experiments.resolution import PANELS, PAPER_FIG4
from ..model.sources import DAY
from .figures import directions_figure, fig3a_figure, fig3b_figure
from .html import DASH, sig
from .provenance import check_outputs, provenance, save_png, snap_figure, write_csv, write_markdown, write_text

__all__ = ["FIG3B_STEP", "INDEX_FILES", "PAPER_FIG3_CAPTION_DRIFT", "PAPER_SINGLE_SHOT", "PAPER_SOURCE_ONLY_DRIFTS", "PARTS",
           "REPRODUCTION_COLUMNS", "directions_files", "directions_markdown", "fig3a_files", "fig3a_markdown",
           "fig3b_files", "fig3b_markdown", "index_files", "paper_figures", "paper_html", "reproduction_cells",
           "reproduction_csv", "reproduction_markdown", "reproduction_rows", "write_directions", "write_fig3a",
           "write_fig3b", "write_index"]


def _command(command, writer, result, **kw):
    """The command given, or a description of the Python call that writes ``result``."""
    if command is not None:
        return command
    extra = "".join(f", {k}={v!r}" for k, v in kw.items())
    return f"Python: errbudget.report.paper.{writer}({result.settings['call']}{extra})"


#: Fig. 3b's error series are written to multiples of this step times |omega| (rad/s): an error there is
#: omega_hat - omega, whose last digits are omega_hat's rounding, a few 1e-16 |omega| that the BLAS kernel changes
#: (measured: up to 3.4e-15 rad/s at |omega| = 1 rad/s); at 1e-9 |omega| a regeneration on another kernel changes
#: one of its 12000 numbers with a chance of about 0.6 %. 1e-9 rad/s is 5 digits of the paper's largest error.
FIG3B_STEP = 1e-9


def _drawn(result):
    """A copy of a result whose numbers are rounded to :data:`~errbudget.report.provenance.DIGITS` significant
    digits (:func:`~errbudget.report.provenance.rounded`), for its figure.

    A figure makes choices from its data (where a curve's label goes): drawn from the rounded
    numbers, they do not depend on the data's last bits (the BLAS kernel's).
    """
    import copy
    import dataclasses

    from .provenance import rounded

    def walk(v):
        if isinstance(v, np.ndarray):
            return rounded(v) if v.dtype.kind == "f" else v
        if isinstance(v, float):
            return float(rounded(v))
        if isinstance(v, dict):
            return {k: walk(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return type(v)(walk(x) for x in v)
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            c = copy.copy(v)
            for f in dataclasses.fields(v):
                object.__setattr__(c, f.name, walk(getattr(v, f.name)))
            return c
        return v

    return walk(result)


def _fig3b_rounded(result):
    """Fig. 3b's result with its numbers as ``fig3b.csv`` writes them (the errors to :data:`FIG3B_STEP`)."""
    import dataclasses

    from .provenance import rounded

    q = FIG3B_STEP * result.settings["w"]
    return dataclasses.replace(result, t=rounded(result.t), constant=rounded(result.constant, step=q),
                               random=rounded(result.random, step=q),
                               random_envelope=rounded(result.random_envelope, step=q))


def _out(out_dir, names, overwrite):
    """The output directory, created, after refusing any of ``names`` that exists (unless ``overwrite``)."""
    check_outputs(out_dir, names, overwrite)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return out


def fig3a_files(name="fig3a"):
    """The files :func:`write_fig3a` writes.

    Parameters
    ----------
    name : str
        Stem of the files.

    Returns
    -------
    list of str
        ``<name>.csv``, ``<name>_table.csv``, ``<name>.md``, ``<name>.png``.
    """
    return [f"{name}.csv", f"{name}_table.csv", f"{name}.md", f"{name}.png"]


def fig3b_files():
    """The files :func:`write_fig3b` writes.

    Returns
    -------
    list of str
        ``fig3b.csv``, ``fig3b.png``, ``fig3b.md``.
    """
    return ["fig3b.csv", "fig3b.png", "fig3b.md"]


def directions_files():
    """The files :func:`write_directions` writes.

    Returns
    -------
    list of str
        ``directions.csv``, ``directions.md``, ``directions.png``.
    """
    return ["directions.csv", "directions.md", "directions.png"]


def _fmt(x, spec):
    return "" if x is None else format(x, spec)


# ------------------------------------------------------------------- Fig. 3a
def _reference_row(result):
    """Index of the run whose w is closest (log scale) to the paper's stated drift's w."""
    w = np.asarray(result.ws, float)
    return int(np.argmin(np.abs(np.log(w / PAPER_FIG3A["drift_w_rad_s"]))))


def _between(value, a, b):
    """Where value lies against the interval [min(a, b), max(a, b)], in words."""
    lo, hi = min(a, b), max(a, b)
    if value < lo:
        return "lies below both"
    if value > hi:
        return "lies above both"
    return "lies between, closer to the " + ("lower" if value - lo < hi - value else "upper") + " end"


def fig3a_markdown(result):
    """The Fig. 3a comparison with the paper, as Markdown.

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3aResult

    Returns
    -------
    str
    """
    st = result.settings
    rows = result.rows()
    ws = ", ".join(f"{w:g}" for w in result.ws)
    lines = [
        "# Fig. 3a: long-term stability of the paper's array",
        "",
        f"Paper layout, l = {st['l']:g} m; omega = w (1,1,1)/sqrt(3), w = {ws} rad/s; T = {st['duration']:g} s, "
        f"dt = {st['dt']:g} s; white noise {st['noise']:.4g} m/s^2 per component (resolution "
        f"{st['resolution']:g} m/s^2); bias drift {st['drift_per_day']:g} m/s^2/day, paper's worst-case pattern "
        f"(central sensor +u, the others -u) with u = {st['axis_text']}; estimator {st['estimator']}, prior "
        f"{st['prior']}; seed {st['seed']}. Allan deviation of omega_hat - omega (equal to that of omega_hat for a "
        "constant omega), total = sqrt(x^2 + y^2 + z^2). First-order drifts: "
        "errbudget.analysis.sensitivity (readings Jacobian times the drift of the readings).",
        "",
        "| w (rad/s) | ARW (rad/s/sqrt(Hz)) | tau of minimum (s) | first order (s) | minimum (rad/s) "
        "| drift, Allan ramp (rad/s/day) | drift, line fit (rad/s/day) | first order, this u | first order, worst u "
        "| first order, u along omega | ratio to next w |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['w_rad_s']:g} | {r['arw_rad_s_sqrtHz']:.3e} | {r['tau_min_s']:.3g} "
            f"| {r['tau_min_first_order_this_axis_s']:.3g} | {r['sigma_min_rad_s']:.3e} "
            f"| {r['drift_allan_rad_s_day']:.3e} ± {r['drift_allan_err']:.1e} "
            f"| {r['drift_fit_rad_s_day']:.4e} ± {r['drift_fit_err']:.1e} | {r['drift_first_order_this_axis']:.4e} "
            f"| {r['drift_first_order_worst_axis']:.4e} | {r['drift_first_order_along_omega']:.4e} "
            f"| {_fmt(r['drift_ratio_to_next_w'], '.3f')} |")
    p = PAPER_FIG3A
    k = _reference_row(result)
    ref = rows[k]
    w_ref = result.ws[k]
    c_worst = result.gains[k, 1] * st["l"] * w_ref  # drift = c beta_dot / (l w)
    c_along = result.gains[k, 2] * st["l"] * w_ref
    d_worst, d_along = ref["drift_first_order_worst_axis"], ref["drift_first_order_along_omega"]
    same_case = w_ref == p["drift_w_rad_s"] and st["l"] == p["drift_l_m"]
    case = "" if same_case else (f" (this run's w and l; the paper's value is for w = {p['drift_w_rad_s']:g} rad/s, "
                                 f"l = {p['drift_l_m']:g} m)")
    tw = [r["tau_min_first_order_worst_axis_s"] for r in rows]
    ta = [r["tau_min_first_order_along_omega_s"] for r in rows]
    tm = [r["tau_min_s"] for r in rows]
    e_lo, e_hi = result.ramp_edf()

    def span(v):
        return f"{min(v):.2g} s" if f"{min(v):.2g}" == f"{max(v):.2g}" else f"{min(v):.2g} to {max(v):.2g} s"

    ratio_w = p["drift_ratio_per_decade_of_w"]
    lines += [
        "",
        f"The paper: the bias limits the accuracy after about {p['tau_bias_limit_s']:.0e} s whatever w; at "
        f"w = {p['drift_w_rad_s']:g} rad/s, l = {p['drift_l_m']:g} m the drift is about {p['drift_per_day']:.1e} "
        f"rad/s/day; {ratio_w:g} times w gives {ratio_w:g} times less drift.",
        "",
        "Why the numbers differ, where they do:",
        "",
        "- *Which worst case.* The paper's pattern fixes the signs but not the axis u, and u matters: "
        f"to first order the drift of omega_hat is c beta_dot/(l w) with c = {c_worst:.4f} for the worst u and "
        f"c = {c_along:.4f} ({c_along / c_worst:.3f} of it) for u along omega "
        "(tests/test_simulate.py::test_worst_bias_axis_is_the_worst). "
        f"At w = {w_ref:g} rad/s, l = {st['l']:g} m that is {d_worst:.3g} against {d_along:.3g} rad/s/day{case}; "
        f"the paper's {p['drift_per_day']:.2g} {_between(p['drift_per_day'], d_worst, d_along)}. This table uses "
        f"the u named above (axis: {st['axis_name']}; `errbudget paper fig3a --axis worst|along`).",
        "- *Extraction.* The drift from the Allan ramp region uses the taus at and beyond the minimum "
        f"(edf {e_lo:.2g} to {e_hi:.2g}), hence its larger error bar; the straight-line fit of the error uses every "
        "sample. The paper does not say how it read its drift off the curve.",
        "- *tau of the minimum.* White noise falls as tau^-1/2 (sigma^2 = N^2/tau) and the drift grows as "
        "tau (sigma^2 = R^2 tau^2/2); both scale as 1/w, so the minimum, at tau = (N^2/R^2)^(1/3), does not "
        "depend on w, as the paper says. With N the measured angle random walk and R the first-order drift of "
        f"each run it is at {span(tw)} with the worst axis and at {span(ta)} with the axis along omega "
        f"({np.mean(ta) / np.mean(tw):.3f} times later); the paper's ~{p['tau_bias_limit_s']:.0e} s "
        f"{_between(p['tau_bias_limit_s'], np.mean(tw), np.mean(ta))}. Measured here: {span(tm)}"
        + ("; on an octave grid the measured minimum can only fall on a power of two times dt, and the curve is "
           "flat there." if st["taus"] == "octave" else "."),
        "",
        *_fig3a_analytic_lines(result),
        "Atomic gyroscopes (paper, introduction): bias drifts of "
        + ", ".join(f"{d:g}" for d in ATOMIC_GYRO_DRIFTS_PER_DAY)
        + f" rad/s/day; hypothesised limit ~{ATOMIC_GYRO_LIMIT_PER_DAY:g} rad/s/day, surpassed by "
        + " and ".join(f"{who} ({what}, as that reference reports)" for who, what in ATOMIC_GYRO_RECORDS) + ".",
        "",
    ]
    return "\n".join(lines)


def _fig3a_analytic_lines(result):
    """The Markdown section comparing the Monte Carlo with the analytic Allan budget (empty without it)."""
    a = result.analytic
    if not a:
        return []
    rows = result.rows()
    lines = ["## The analytic Allan budget against the Monte Carlo", "",
             "The same curves from `errbudget.allan_budget` (first order, the compiled Jacobians and the closed-form "
             "Allan variances of white noise and of the ramp, exact for the sampled series at tau = m dt); their wall "
             "time against the Monte Carlo's is measured by benchmarks/bench_allan_budget.py.", "",
             "| w (rad/s) | ARW MC / analytic | drift analytic (rad/s/day) | drift MC line fit / analytic "
             "| tau of minimum MC / analytic (s) | minimum MC / analytic | minimum, analytic on 100 taus a decade |",
             "|---|---|---|---|---|---|---|"]
    for i, (w, r) in enumerate(zip(result.ws, rows)):
        lines.append(f"| {w:g} | {r['arw_rad_s_sqrtHz'] / a['arw'][i]:.4f} | {a['drift_per_day'][i]:.4e} "
                     f"| {r['drift_fit_rad_s_day'] / a['drift_per_day'][i]:.4f} "
                     f"| {r['tau_min_s']:.4g} / {a['tau_min'][i]:.4g} | {r['sigma_min_rad_s'] / a['sigma_min'][i]:.4f} "
                     f"| {a['sigma_min_fine'][i]:.4e} rad/s at {a['tau_min_fine'][i]:.4g} s |")
    tau = a["tau"]
    lines += ["", "Ratio Monte Carlo / analytic of the total deviation at every tau (the Monte Carlo's own one-sigma "
              "interval, relative, in brackets; its edf is the total's, from the Allan covariance of the three "
              "components):", "",
              "| tau (s) | " + " | ".join(f"w = {w:g}" for w in result.ws) + " |",
              "|---|" + "---|" * len(result.ws)]
    for k, t in enumerate(tau):
        cells = []
        for i, run in enumerate(result.runs):
            lo, hi = run.adev.interval()
            tot = run.adev.total
            cells.append(f"{tot[k] / a['total'][i][k]:.4f} [{lo[k] / tot[k]:.4f}, {hi[k] / tot[k]:.4f}]")
        lines.append(f"| {t:.4g} | " + " | ".join(cells) + " |")
    rel = ", ".join(f"{x:.2g}" for x in a["sample_rms_rel"])
    lines += ["", "The analytic curve is first order: one sample of omega_hat errs by "
              f"{rel} of |omega| at w = {', '.join(f'{w:g}' for w in result.ws)} rad/s, and what first order leaves "
              "out grows with that fraction (as does the self-contained prior's own error); where the Monte Carlo's "
              "own interval is narrower than the difference it makes (the short taus, whose edf is large), the "
              "ratio may lie outside it, as at the smallest w.", ""]
    return lines


def write_fig3a(result, out_dir, name="fig3a", command=None, overwrite=False):
    """Write ``<name>.csv`` (curves), ``<name>_table.csv``, ``<name>.md`` and ``<name>.png``.

    Each file is written atomically (a temporary file renamed over it).

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3aResult
    out_dir : path-like
        Created if missing.
    name : str
        Stem of the files.
    command : str, optional
        The command line that made the files (default: a description of this call).
    overwrite : bool
        Replace existing files; else, if any of the four exists, nothing is written
        (ValueError naming ``out_dir``).

    Returns
    -------
    list of Path
        The four files, in that order.
    """
    out = _out(out_dir, fig3a_files(name), overwrite)
    prov = provenance(_command(command, "write_fig3a", result, name=name))
    tau = result.runs[0].adev.tau
    cols, names = [tau], ["tau_s"]
    for w, r in zip(result.ws, result.runs):
        lo, hi = r.adev.interval()
        cols += [r.adev.total, lo, hi, *r.adev.dev.T]
        names += [f"total_w{w:g}", f"lo_w{w:g}", f"hi_w{w:g}", f"x_w{w:g}", f"y_w{w:g}", f"z_w{w:g}"]
    if result.analytic:
        for i, w in enumerate(result.ws):
            cols.append(result.analytic["total"][i])
            names.append(f"analytic_w{w:g}")
    paths = [write_csv(out / f"{name}.csv", cols, names, prov, overwrite=overwrite)]
    rows = result.rows()
    keys = list(rows[0])
    body = "# " + ",".join(keys) + "\n" + "".join(
        ",".join(_fmt(r[k], ".6g") for k in keys) + "\n" for r in rows)
    paths.append(write_text(out / f"{name}_table.csv", body, prov, overwrite=overwrite))
    paths.append(write_markdown(out / f"{name}.md", fig3a_markdown(result), prov, overwrite=overwrite))
    paths.append(save_png(fig3a_figure(_drawn(result)), out / f"{name}.png", prov, overwrite=overwrite))
    return paths


# ------------------------------------------------------------------- Fig. 3b
def fig3b_markdown(result):
    """The Fig. 3b description, as Markdown.

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3bResult

    Returns
    -------
    str
    """
    st = result.settings
    half = len(result.t) // 2
    env = np.abs(result.random_envelope)
    u = np.array2string(st["axis"], precision=4)
    return "\n".join([
        "# Fig. 3b: error of omega_x without white noise",
        "",
        f"Paper layout, l = {st['l']:g} m, |omega| = {st['w']:g} rad/s, T = {st['duration']:g} s, "
        f"dt = {st['dt']:g} s, bias drift {st['drift_per_day']:g} m/s^2/day, the paper's pattern with the axis "
        f"u = {u} that makes the omega_x drift largest at omega = {st['w']:g} (1,1,1)/sqrt(3), no white noise; "
        f"prior {st['prior']}, seed {st['seed']}; every {st['stride']}th sample kept.",
        "",
        f"- Constant rotation: the error is a ramp, {result.slope() * DAY:.4e} rad/s/day in omega_x; "
        "the drift behaves as for a classical sensor.",
        f"- Random motion: the paper's published trajectory (its Fig. 2), its {st['trajectory_rows']:,} rows spread "
        "over the run's T (the paper does not state their interval). The drift is projected on a direction that "
        f"keeps changing: the error changes sign {result.sign_changes()} times among the kept samples and its "
        f"envelope grows with time (largest |omega_x error| {env[:half].max():.3e} rad/s in the first half of the "
        f"run, {env[half:].max():.3e} in the second, against {np.abs(result.constant).max():.3e} at the end of the "
        "constant rotation), 'white noise that becomes progressively more severe', as the paper describes.",
        "",
    ])


def write_fig3b(result, out_dir, command=None, overwrite=False):
    """Write ``fig3b.csv``, ``fig3b.png`` and ``fig3b.md`` (each atomically).

    Parameters
    ----------
    result : errbudget.experiments.paper.Fig3bResult
    out_dir : path-like
    command : str, optional
        The command line that made the files (default: a description of this call).
    overwrite : bool
        Replace existing files; else, if any of them exists, nothing is written
        (ValueError naming ``out_dir``).

    Returns
    -------
    list of Path
    """
    out = _out(out_dir, fig3b_files(), overwrite)
    prov = provenance(_command(command, "write_fig3b", result))
    drawn = _fig3b_rounded(result)
    return [
        write_csv(out / "fig3b.csv", [drawn.t, drawn.constant, drawn.random, drawn.random_envelope],
                  ["t_s", "err_x_constant_rad_s", "err_x_random_rad_s", "envelope_random_rad_s"], prov,
                  overwrite=overwrite),
        save_png(fig3b_figure(drawn), out / "fig3b.png", prov, overwrite=overwrite),
        write_markdown(out / "fig3b.md", fig3b_markdown(result), prov, overwrite=overwrite),
    ]


# ------------------------------------------------------- random directions
def directions_markdown(result):
    """The random-directions measurement, as Markdown.

    Parameters
    ----------
    result : errbudget.experiments.paper.DirectionsResult

    Returns
    -------
    str
    """
    f = result.factors()
    st = result.settings
    pr = result.pattern_random_axis
    return "\n".join([
        "# Random drift directions against the worst case",
        "",
        f"Paper layout, l = {result.l:g} m, omega = {result.w:g} (1,1,1)/sqrt(3) rad/s, drift "
        f"{st['drift_per_day']:g} m/s^2/day on every sensor; {f['n']} direction sets (seed {st['seed']}). Each "
        "drift is the first-order sensitivity of omega_hat (errbudget.analysis.sensitivity: the readings Jacobian "
        f"of the {st['estimator']} estimator times the readings' drift), not a simulated run; the drift is linear "
        "in the bias.",
        "",
        "| case | drift of omega_hat (rad/s/day) |",
        "|---|---|",
        f"| paper's pattern, worst axis | {result.worst:.4e} |",
        f"| paper's pattern, axis along omega | {result.along:.4e} |",
        f"| paper's pattern, random axis: mean (std) | {pr.mean():.4e} ({pr.std(ddof=1):.2e}) |",
        f"| independent random directions: mean (std) | {f['random_mean']:.4e} ({f['random_std']:.2e}) |",
        "",
        f"- worst / mean of random sets: **{f['worst_over_mean_random']:.3f}**; per set, worst/random has "
        f"median {f['worst_over_random_median']:.3f}, {RATIO_PERCENTILES[0]:g}-{RATIO_PERCENTILES[1]:g} % range "
        f"{f['worst_over_random_p5']:.3f} - "
        f"{f['worst_over_random_p95']:.3f}.",
        f"- pattern with a random axis against random sets: ratio of means "
        f"{f['pattern_mean_over_random_mean']:.3f}, ratio of rms **{f['pattern_rms_over_random_rms']:.3f}** "
        f"(the paper's factor sqrt(2) = {PAPER_RANDOM_DIRECTIONS_FACTOR:.3f}).",
        "",
        "The paper's sqrt(2) is the rms ratio: in its pattern every difference b_k - b_0 = -2u has "
        f"squared length {result.pattern_sq_difference:.3g}, against {result.random_sq_difference:.3g} on average "
        f"for these independent unit vectors: sqrt of the ratio {f['expected_rms_ratio']:.3f}. Against the true "
        f"worst axis the improvement is larger, {f['worst_over_mean_random']:.2f} on average, because the "
        f"pattern's drift itself varies by a factor {f['worst_over_along']:.3g} with its axis (worst over along "
        "omega).",
        "",
    ])


def write_directions(result, out_dir, command=None, overwrite=False):
    """Write ``directions.csv`` (every set's drift), ``directions.md`` and ``directions.png`` (each atomically).

    The figure is :func:`errbudget.report.figures.directions_figure`: the histogram of
    the per-set drift with the worst case and the means marked.

    Parameters
    ----------
    result : errbudget.experiments.paper.DirectionsResult
    out_dir : path-like
    command : str, optional
        The command line that made the files (default: a description of this call).
    overwrite : bool
        Replace existing files; else, if any of them exists, nothing is written
        (ValueError naming ``out_dir``).

    Returns
    -------
    list of Path
    """
    out = _out(out_dir, directions_files(), overwrite)
    prov = provenance(_command(command, "write_directions", result))
    return [
        write_csv(out / "directions.csv", [result.pattern_random_axis, result.random_sets],
                  ["pattern_random_axis_rad_s_day", "random_sets_rad_s_day"], prov, overwrite=overwrite),
        write_markdown(out / "directions.md", directions_markdown(result), prov, overwrite=overwrite),
        save_png(directions_figure(_drawn(result)), out / "directions.png", prov, overwrite=overwrite),
    ]


# ------------------------------------------------ the reproduction table and page
#: drifts of omega_hat (rad/s/day) the paper's LaTeX source states only in a paragraph commented out
#: before the published one (which keeps 1.2e-7 at w = 5 rad/s, l = 1 m alone): (w rad/s, l m, drift)
PAPER_SOURCE_ONLY_DRIFTS = ((5.0, 2.0, 4.3e-8), (1.0, 2.0, 2.9e-7), (1.0, 1.0, 4.3e-7))
#: single-shot resolutions the paper quotes (Sec. "Resolution analysis", its Fig. 4a): the AAA's
#: ~1e-5 rad/s "even for very large arrays with l = 2.0 m", the atomic gyroscopes' 1e-9 to 1e-8 rad/s
PAPER_SINGLE_SHOT = {"aaa_rad_s": 1e-5, "aaa_l_m": 2.0, "atomic_rad_s": (1e-9, 1e-8)}
#: the drift rate in the caption of the paper's Fig. 3, m/s^2/day (its text and our runs: 5.9e-7)
PAPER_FIG3_CAPTION_DRIFT = 6e-7
#: the files :func:`write_index` writes
INDEX_FILES = ("index.html", "reproduction.csv", "reproduction.md")
#: the parts of ``errbudget paper all`` the page is built from, in its order: keyword -> title
PARTS = {"fig3a": "Fig. 3a, drift axis worst", "fig3a_along": "Fig. 3a, drift axis along omega",
         "fig3b": "Fig. 3b", "directions": "random directions", "scaling": "scaling law", "fig4": "Fig. 4"}
#: the columns of ``reproduction.csv``
REPRODUCTION_COLUMNS = ("id", "section", "quantity", "unit", "paper_low", "paper_high", "paper_note", "mc", "mc_err",
                        "analytic", "method", "mc_over_paper_low", "mc_over_paper_high", "analytic_over_paper_low",
                        "analytic_over_paper_high", "why")


def index_files():
    """The files :func:`write_index` writes.

    Returns
    -------
    list of str
        ``index.html``, ``reproduction.csv``, ``reproduction.md``.
    """
    return list(INDEX_FILES)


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


def _axis_words(name):
    """The drift pattern's axis name of a Fig. 3a run in words ('along' -> 'along omega')."""
    return {"along": "along omega"}.get(name, name)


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
    sec = f"Long-term stability, Fig. 3a (drift axis {_axis_words(axis)})"
    p = PAPER_FIG3A
    k = _reference_row(res)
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
        f"~{p['tau_bias_limit_s']:.0e} s {_between(p['tau_bias_limit_s'], tw, ta)}.{grid} measured: {same}."))
    out.append(_row(
        f"fig3a-{axis}-sigma-min", sec, f"minimum of the total Allan deviation, w = {w:g} rad/s", "rad/s", None, 1,
        "only drawn, in its Fig. 3a", r["sigma_min_rad_s"], a["sigma_min_fine"][k] if a else None,
        "analytic Allan budget, 100 taus a decade",
        "No value in the paper's text to compare with. Both terms scale as 1/w, so the minimum does too"
        + (f"; Monte Carlo over analytic on the same taus: {r['sigma_min_rad_s'] / a['sigma_min'][k]:.4f}." if a
           else ".")))
    c_worst = res.gains[k, 1] * st["l"] * w
    c_along = res.gains[k, 2] * st["l"] * w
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
        f"{_between(p['drift_per_day'], d_worst, d_along)}. Monte Carlo: straight-line fit of the error (its "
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
    from ..analysis.sensitivity import worst_bias_axis
    from ..experiments.paper import first_order_drift, pattern_directions
    from ..model.geometry import Array
    from ..model.motion import ConstantRotation

    rate = res.settings["drift_per_day"] / DAY
    sec = "Long-term stability, LaTeX source only"
    (w5, l2, d52), (_, _, d12), (_, _, d11) = PAPER_SOURCE_ONLY_DRIFTS
    p5 = PAPER_FIG3A["drift_per_day"]
    out = []
    for w, l, d in PAPER_SOURCE_ONLY_DRIFTS:
        arr = Array.paper(l)
        omega = ConstantRotation.paper(w).omega
        u = np.stack([worst_bias_axis(arr, omega)[0], omega])
        worst, along = first_order_drift(arr, omega, pattern_directions(arr, u), rate) * DAY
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
    pr, rs = np.asarray(res.pattern_random_axis), np.asarray(res.random_sets)
    n = len(rs)
    p2, s2 = pr**2, rs**2
    rel = 0.5 * np.sqrt(p2.var(ddof=1) / (len(p2) * p2.mean() ** 2) + s2.var(ddof=1) / (n * s2.mean() ** 2))
    se = float(rel * f["pattern_rms_over_random_rms"])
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
    k = _reference_row(res)
    r, w = rows[k], res.ws[k]
    lim = ATOMIC_GYRO_LIMIT_PER_DAY
    p5 = PAPER_FIG3A["drift_per_day"]
    c_worst = res.gains[k, 1] * st["l"] * w
    c_along = res.gains[k, 2] * st["l"] * w
    rate = st["drift_per_day"]
    out = [_row(
        "atomic-limit", sec, f"hypothesised stability limit of atomic gyroscopes against our drift at w = {w:g} "
        f"rad/s, l = {st['l']:g} m (drift axis {_axis_words(st['axis_name'])})", "rad/s/day", lim, 1, "'~7e-8'",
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
            f"(drift axis {_axis_words(st['axis_name'])})", "rad/s/day", (lo, hi), 1, "'~1e-5 - 1e-9'", d,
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


def _settings_text(res, keys):
    st = res.settings
    return ", ".join(f"{k} = {st[k]:g}" if isinstance(st[k], float) else f"{k} = {st[k]}" for k in keys if k in st)


def paper_figures(fig3a=None, fig3a_along=None, fig3b=None, directions=None, scaling=None, fig4=None):
    """Every figure of the paper's report, with its file name and caption.

    Parameters
    ----------
    fig3a, fig3a_along, fig3b, directions, scaling, fig4 : optional
        The results, as in :func:`reproduction_rows` (``scaling`` has no figure).

    Returns
    -------
    list of dict
        ``id`` (the file's stem), ``file`` (the PNG the writers write), ``title``,
        ``caption`` and ``figure`` (a matplotlib Figure), in the page's order.
    """
    from .figures import fig3b_figure as _f3b
    from .resolution import fig4_figures

    out = []
    for res, name in ((fig3a, "fig3a"), (fig3a_along, "fig3a_along")):
        if res is None:
            continue
        st = res.settings
        out.append({"id": name, "file": f"{name}.png", "figure": fig3a_figure(_drawn(res)),
                    "title": f"Fig. 3a, drift axis {_axis_words(st['axis_name'])}",
                    "caption": f"Total Allan deviation of omega_hat for omega = w (1,1,1)/sqrt(3), w = "
                               f"{', '.join(f'{w:g}' for w in res.ws)} rad/s, l = {st['l']:g} m, T = "
                               f"{st['duration']:g} s, dt = {st['dt']:g} s; drift pattern axis: {st['axis_text']}. "
                               "Points: Monte Carlo with one-sigma intervals; lines: the analytic Allan budget; grey "
                               "dashed: the Allan deviation of the atomic gyroscopes' drifts (labels in rad/s/day), "
                               "dotted: their hypothesised limit; dash-dotted: the paper's drift at w = 5 rad/s; "
                               "vertical: the paper's ~3e4 s after which the bias limits the accuracy."})
    if fig3b is not None:
        st = fig3b.settings
        out.append({"id": "fig3b", "file": "fig3b.png", "figure": _f3b(_fig3b_rounded(fig3b)), "title": "Fig. 3b",
                    "caption": f"Error of omega_x without white noise, l = {st['l']:g} m, |omega| = {st['w']:g} "
                               f"rad/s, T = {st['duration']:g} s: the constant rotation's error is a ramp; on the "
                               "paper's random motion (its Fig. 2 trajectory, spread over T) it changes sign "
                               f"{fig3b.sign_changes()} times among the kept samples and its envelope (shaded) grows "
                               "with time."})
    if directions is not None:
        f = directions.factors()
        out.append({"id": "directions", "file": "directions.png", "figure": directions_figure(_drawn(directions)),
                    "title": "Random drift directions",
                    "caption": f"First-order drift of omega_hat for {f['n']} random direction sets of each kind at "
                               f"|omega| = {directions.w:g} rad/s, l = {directions.l:g} m: independent random "
                               "directions on every head, and the paper's pattern with a random axis; the worst case "
                               "(the pattern on its worst axis) and the means are marked. The paper's sqrt(2) is "
                               f"compared with the rms ratio ({f['pattern_rms_over_random_rms']:.3f}) and with worst "
                               f"over the mean of random sets ({f['worst_over_mean_random']:.3f})."})
    if fig4 is not None:
        st = fig4.settings
        caps = {"a": "Mean error against the separation l, white noise only; dotted: the first-order law "
                     f"c res/(l |omega|) for a constant omega along (1,1,1) (res = {st['resolution']:g} m/s^2).",
                "b": "Mean error against the position error delta_r at l = 1 m; shaded: the paper's threshold range; "
                     "vertical lines: our Monte-Carlo thresholds.",
                "c": "Mean error against the misalignment theta at l = 1 m; shaded: the paper's threshold range; "
                     "vertical lines: our Monte-Carlo thresholds.",
                "c_gravity": "As c with gravity (9.81 m/s^2), which the paper leaves out; the shaded range is the "
                             "paper's, for its model without gravity."}
        for name, fig in fig4_figures(fig4).items():
            panel = name[4:] if name.startswith("fig4") else None
            if panel is not None:
                cap = (caps.get(panel, "") + f" Paper layout, its random motion at fixed |omega|, {st['runs']} runs "
                       f"of {st['duration']:g} s; points: Monte Carlo (+-1 standard error), lines: linearised.")
                title = f"Fig. 4{panel}"
            else:
                d = fig4.linear_down_to
                cap = (f"Monte-Carlo standard deviation of each component of omega_hat over the linearised one, "
                       f"{st['n_linearisation']} ensemble members per |omega|; shaded: the "
                       f"{100 * st['tolerance']:g} % tolerance; "
                       + (f"linearisation holds down to {d:.3g} rad/s." if d is not None else
                          "linearisation fails on the whole grid."))
                title = "Where linearisation breaks down"
            out.append({"id": name, "file": f"{name}.png", "figure": fig, "title": title, "caption": cap})
    for item in out:  # drawn from rounded data, as save_png draws the files
        snap_figure(item["figure"])
    return out


def _scale_notes(fig3a=None, fig3a_along=None, fig3b=None, directions=None, scaling=None, fig4=None):
    """What differs from the paper's scale (for the page's warning), as sentences."""
    notes = []
    for res, name in ((fig3a, "Fig. 3a"), (fig3a_along, "Fig. 3a (along omega)"), (fig3b, "Fig. 3b")):
        if res is not None and res.settings["duration"] != 2e6:
            notes.append(f"{name}: T = {res.settings['duration']:g} s (the paper: 2e6 s).")
    if fig4 is not None and fig4.settings["quick"]:
        notes.append(f"Fig. 4: {fig4.settings['runs']} runs of {fig4.settings['duration']:g} s, coarse grids (the "
                     "paper: 25 runs of 2e3 s).")
    if directions is not None and len(directions.random_sets) < 1000:
        notes.append(f"Random directions: {len(directions.random_sets)} sets (errbudget paper all: 1000).")
    return notes


def paper_html(prov, **results):
    """The paper's reproduction page (``index.html``): the table and every figure, self-contained.

    Parameters
    ----------
    prov : errbudget.report.provenance.Provenance
        Shown in the footer (and written as the first line by :func:`write_index`).
    **results
        The parts of ``errbudget paper all`` by name (:data:`PARTS`: ``fig3a``,
        ``fig3a_along``, ``fig3b``, ``directions``, ``scaling``, ``fig4``); a part not
        given is named in a warning on the page.

    Returns
    -------
    str
        The page, figures embedded as PNG ``data:`` URIs; no date.
    """
    from .html import png_data_uri, render

    unknown = sorted(set(results) - set(PARTS))
    if unknown:
        raise TypeError(f"results: unexpected part(s) {', '.join(unknown)}; expected some of {', '.join(PARTS)}")
    rows = reproduction_rows(**results)
    sections = []
    for r in rows:
        if not sections or sections[-1]["title"] != r["section"]:
            sections.append({"title": r["section"], "rows": []})
        sections[-1]["rows"].append({**r, "cells": reproduction_cells(r)})
    figs = []
    for f in paper_figures(**results):
        fig = f.pop("figure")
        w, h = fig.get_size_inches()
        figs.append({**f, "uri": png_data_uri(fig), "width": int(round(w * 110)), "height": int(round(h * 110))})
    runs = [(PARTS[k], v.settings["call"] if hasattr(v, "settings") else v[0]["call"])
            for k, v in results.items() if v is not None and (hasattr(v, "settings") or v)]
    missing = [PARTS[k] for k in PARTS if results.get(k) is None]
    return render("paper.html", prov=prov, sections=sections, figures=figs, runs=runs, missing=missing,
                  scale_notes=_scale_notes(**results), caption_drift=PAPER_FIG3_CAPTION_DRIFT,
                  text_drift=(results["fig3a"].settings["drift_per_day"] if results.get("fig3a") is not None
                              else None))


def write_index(out_dir, command=None, overwrite=False, **results):
    """Write ``index.html`` (the reproduction page), ``reproduction.csv`` and ``reproduction.md`` (atomically).

    Parameters
    ----------
    out_dir : path-like
        Created if missing.
    command : str, optional
        The command line that made the files (default: a description of this call).
    overwrite : bool
        Replace existing files; else, if any of them exists, nothing is written
        (ValueError naming ``out_dir``).
    **results
        The parts of ``errbudget paper all``, as in :func:`paper_html`.

    Returns
    -------
    list of Path
        ``index.html``, ``reproduction.csv``, ``reproduction.md``.
    """
    from .html import write_html

    out = _out(out_dir, index_files(), overwrite)
    if command is None:
        calls = [v.settings["call"] if hasattr(v, "settings") else v[0]["call"] for v in results.values()
                 if v is not None and (hasattr(v, "settings") or v)]
        command = "Python: errbudget.report.paper.write_index(" + ", ".join(calls) + ")"
    prov = provenance(command)
    rows = reproduction_rows(**results)
    html_text = paper_html(prov, **results)
    return [write_html(out / "index.html", html_text, prov, overwrite=overwrite),
            write_text(out / "reproduction.csv", reproduction_csv(rows), prov, overwrite=overwrite),
            write_markdown(out / "reproduction.md", reproduction_markdown(rows), prov, overwrite=overwrite)]
