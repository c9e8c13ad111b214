"""Reports of the paper's long-term stability experiments (Fig. 3a, Fig. 3b, random directions) and its page.

Each ``write_*`` renders a result of :mod:`errbudget.experiments.paper` as CSV, PNG and
Markdown, every number taken from the result (the paper's statements from the named
constants of the experiments, said to be the paper's), every file stamped with its
provenance (:mod:`errbudget.report.provenance`), each written atomically; existing
files are refused (all of a call's files checked before the first is written) unless
``overwrite=True``. ``*_markdown`` give the Markdown body alone, ``*_files`` the names
of the files a writer writes. :func:`write_index` writes the reproduction page with the
table of :mod:`errbudget.report.reproduction` (its names are importable from here too).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputTypeError
from ..experiments.paper import RATIO_PERCENTILES
from ..model.paper import (ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, ATOMIC_GYRO_RECORDS,
                           PAPER_FIG3_CAPTION_DRIFT, PAPER_FIG3A, PAPER_RANDOM_DIRECTIONS_FACTOR, PAPER_SINGLE_SHOT,
                           PAPER_SOURCE_ONLY_DRIFTS)
from ..model.sources import DAY
from .figures import directions_figure, fig3a_figure, fig3b_figure
from .provenance import PNG_DPI, check_outputs, provenance, save_png, snap_figure, write_csv, write_markdown, write_text
from .reproduction import (REPRODUCTION_COLUMNS, axis_words, between_words, reproduction_cells, reproduction_csv,
                           reproduction_markdown, reproduction_rows)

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
#: omega_hat - omega, whose last digits are omega_hat's rounding, which the BLAS kernel changes; 1e-9 rad/s is
#: 5 digits of the paper's largest error (the choice and its measurement: docs/theory/reproducibility.rst)
FIG3B_STEP = 1e-9

#: the files :func:`write_index` writes
INDEX_FILES = ("index.html", "reproduction.csv", "reproduction.md")
#: the parts of ``errbudget paper all`` the page is built from, in its order: keyword -> title
PARTS = {"fig3a": "Fig. 3a, drift axis worst", "fig3a_along": "Fig. 3a, drift axis along omega",
         "fig3b": "Fig. 3b", "directions": "random directions", "scaling": "scaling law", "fig4": "Fig. 4"}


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


def index_files():
    """The files :func:`write_index` writes.

    Returns
    -------
    list of str
        ``index.html``, ``reproduction.csv``, ``reproduction.md``.
    """
    return list(INDEX_FILES)


# ------------------------------------------------------------------- Fig. 3a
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
    k = result.reference_index()
    ref = rows[k]
    w_ref = result.ws[k]
    c_worst, c_along = result.drift_coefficients(k)  # drift = c beta_dot / (l w)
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
        f"the paper's {p['drift_per_day']:.2g} {between_words(p['drift_per_day'], d_worst, d_along)}. This table uses "
        f"the u named above (axis: {st['axis_name']}; `errbudget paper fig3a --axis worst|along`).",
        "- *Extraction.* The drift from the Allan ramp region uses the taus at and beyond the minimum "
        f"(edf {e_lo:.2g} to {e_hi:.2g}), hence its larger error bar; the straight-line fit of the error uses every "
        "sample. The paper does not say how it read its drift off the curve.",
        "- *tau of the minimum.* White noise falls as tau^-1/2 (sigma^2 = N^2/tau) and the drift grows as "
        "tau (sigma^2 = R^2 tau^2/2); both scale as 1/w, so the minimum, at tau = (N^2/R^2)^(1/3), does not "
        "depend on w, as the paper says. With N the measured angle random walk and R the first-order drift of "
        f"each run it is at {span(tw)} with the worst axis and at {span(ta)} with the axis along omega "
        f"({np.mean(ta) / np.mean(tw):.3f} times later); the paper's ~{p['tau_bias_limit_s']:.0e} s "
        f"{between_words(p['tau_bias_limit_s'], np.mean(tw), np.mean(ta))}. Measured here: {span(tm)}"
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
    out = []
    for spec in _figure_specs(fig3a, fig3a_along, fig3b, directions, fig4):
        fig = spec.pop("draw")()
        snap_figure(fig)  # drawn from rounded data, as save_png draws the files
        out.append({**spec, "figure": fig})
    return out


def _figure_specs(fig3a, fig3a_along, fig3b, directions, fig4):
    """:func:`paper_figures`' items with ``draw`` (a callable returning the Figure) for ``figure``: a figure is
    drawn only when asked for."""
    from .figures import fig3b_figure as _f3b
    from .resolution import fig4_figures

    out = []
    for res, name in ((fig3a, "fig3a"), (fig3a_along, "fig3a_along")):
        if res is None:
            continue
        st = res.settings
        out.append({"id": name, "file": f"{name}.png", "draw": lambda res=res: fig3a_figure(_drawn(res)),
                    "title": f"Fig. 3a, drift axis {axis_words(st['axis_name'])}",
                    "caption": f"Total Allan deviation of omega_hat for omega = w (1,1,1)/sqrt(3), w = "
                               f"{', '.join(f'{w:g}' for w in res.ws)} rad/s, l = {st['l']:g} m, T = "
                               f"{st['duration']:g} s, dt = {st['dt']:g} s; drift pattern axis: {st['axis_text']}. "
                               "Points: Monte Carlo with one-sigma intervals; lines: the analytic Allan budget; grey "
                               "dashed: the Allan deviation of the atomic gyroscopes' drifts (labels in rad/s/day), "
                               "dotted: their hypothesised limit; dash-dotted: the paper's drift at w = 5 rad/s; "
                               "vertical: the paper's ~3e4 s after which the bias limits the accuracy."})
    if fig3b is not None:
        st = fig3b.settings
        out.append({"id": "fig3b", "file": "fig3b.png", "draw": lambda: _f3b(_fig3b_rounded(fig3b)), "title": "Fig. 3b",
                    "caption": f"Error of omega_x without white noise, l = {st['l']:g} m, |omega| = {st['w']:g} "
                               f"rad/s, T = {st['duration']:g} s: the constant rotation's error is a ramp; on the "
                               "paper's random motion (its Fig. 2 trajectory, spread over T) it changes sign "
                               f"{fig3b.sign_changes()} times among the kept samples and its envelope (shaded) grows "
                               "with time."})
    if directions is not None:
        f = directions.factors()
        out.append({"id": "directions", "file": "directions.png", "draw": lambda: directions_figure(_drawn(directions)),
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
        drawn = {}

        def fig4_draw(name):  # the study's figures are drawn together, once
            if not drawn:
                drawn.update(fig4_figures(fig4))
            return drawn[name]

        for name in [f"fig4{panel}" for panel in fig4.panels] + ["linearisation"]:  # fig4_figures' order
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
            out.append({"id": name, "file": f"{name}.png", "draw": lambda name=name: fig4_draw(name), "title": title,
                        "caption": cap})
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


def paper_html(prov, pngs=None, **results):
    """The paper's reproduction page (``index.html``): the table and every figure, self-contained.

    Parameters
    ----------
    prov : errbudget.report.provenance.Provenance
        Shown in the footer (and written as the first line by :func:`write_index`).
    **results
        The parts of ``errbudget paper all`` by name (:data:`PARTS`: ``fig3a``,
        ``fig3a_along``, ``fig3b``, ``directions``, ``scaling``, ``fig4``); a part not
        given is named in a warning on the page.
    pngs : dict of str to bytes, optional
        The PNG files already written for these ``results`` (file name, as
        :func:`paper_figures`' ``file``, to the file's bytes, as
        :func:`~errbudget.report.provenance.save_png` writes them): embedded as they
        are instead of drawn again. Figures not in it are drawn.

    Returns
    -------
    str
        The page, figures embedded as PNG ``data:`` URIs; no date.
    """
    from .html import PAGE_DPI, png_data_uri, png_pixels, png_uri, render

    unknown = sorted(set(results) - set(PARTS))
    if unknown:
        raise InputTypeError("results", f"unexpected part(s) {', '.join(unknown)}; expected some of {', '.join(PARTS)}")
    rows = reproduction_rows(**results)
    sections = []
    for r in rows:
        if not sections or sections[-1]["title"] != r["section"]:
            sections.append({"title": r["section"], "rows": []})
        sections[-1]["rows"].append({**r, "cells": reproduction_cells(r)})
    figs = []
    for f in _figure_specs(*(results.get(k) for k in ("fig3a", "fig3a_along", "fig3b", "directions", "fig4"))):
        draw = f.pop("draw")
        if pngs is not None and f["file"] in pngs:  # the file written for these results: shown at the page's dpi
            data = pngs[f["file"]]
            (w, h), uri = (v / PNG_DPI for v in png_pixels(data)), png_uri(data)
        else:
            fig = draw()
            snap_figure(fig)  # drawn from rounded data, as save_png draws the files
            (w, h), uri = fig.get_size_inches(), png_data_uri(fig)
        figs.append({**f, "uri": uri, "width": int(round(w * PAGE_DPI)), "height": int(round(h * PAGE_DPI))})
    runs = [(PARTS[k], v.settings["call"] if hasattr(v, "settings") else v[0]["call"])
            for k, v in results.items() if v is not None and (hasattr(v, "settings") or v)]
    missing = [PARTS[k] for k in PARTS if results.get(k) is None]
    return render("paper.html", prov=prov, sections=sections, figures=figs, runs=runs, missing=missing,
                  scale_notes=_scale_notes(**results), caption_drift=PAPER_FIG3_CAPTION_DRIFT,
                  text_drift=(results["fig3a"].settings["drift_per_day"] if results.get("fig3a") is not None
                              else None))


def write_index(out_dir, command=None, overwrite=False, pngs=None, **results):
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
    pngs : dict of str to bytes, optional
        The PNG files written for these results, embedded as they are (:func:`paper_html`).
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
    html_text = paper_html(prov, pngs=pngs, **results)
    return [write_html(out / "index.html", html_text, prov, overwrite=overwrite),
            write_text(out / "reproduction.csv", reproduction_csv(rows), prov, overwrite=overwrite),
            write_markdown(out / "reproduction.md", reproduction_markdown(rows), prov, overwrite=overwrite)]
