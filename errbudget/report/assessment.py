"""The error-budget report: an :class:`~errbudget.experiments.assessment.Assessment` rendered.

:func:`report_view`
    Every number the report shows, as plain data (JSON-ready: floats, strings, lists);
    ``report.json`` is this view, and the HTML and Markdown pages are rendered from it
    alone (so each number on a page is one of the view's).
:mod:`errbudget.report.assessment_figures`
    The report's figures (matplotlib Figures; those of the estimators and the hybrid
    when the assessment compares estimators); their names are importable from here too.
:func:`write_report`
    ``index.html`` (self-contained: inline CSS, figures as base64 PNG), ``report.md``,
    ``report.json`` and the figures as PNG files, written into a temporary directory
    beside ``out`` and renamed to it when complete: an error or an interrupt leaves no
    partial directory. The marker file lists the files written; ``force`` replaces only
    such a directory, and only while it holds nothing else
    (:mod:`errbudget.report.report_dir`, whose names are importable from here too).
"""
from __future__ import annotations

import json
import math

import numpy as np

from ..units import from_si
from .assessment_figures import (array_figure, atom_window_figure, estimators_figure, gyroscope_figure, hybrid_figure,
                                 tolerance_figure, window_figure)
from .datasheet import GYRO_GRADES, gyroscope_text
from .html import PAGE_DPI
from .report_dir import REPORT_MARKER, check_report_dir, report_marker

__all__ = ["FIGURES", "REPORT_MARKER", "SEVERITIES", "array_figure", "check_report_dir", "estimators_figure",
           "gyroscope_figure", "gyroscope_text", "hybrid_figure", "report_marker", "report_view", "severity_of",
           "tolerance_figure", "verdict_lines", "verdict_view", "warnings_view", "window_figure", "write_report"]

#: the report's figures: file stem -> caption
FIGURES = {
    "array": "The array: each sensing element (dot) and its sensing direction (arrow), in three orthogonal "
             "projections of the body frame (m). Heads are numbered.",
    "gyroscope": "The emulated gyroscope: analytic Allan deviation per axis of omega_hat for each error source "
                 "(dashed) and their total (black), at the configured omega and dt, in rad/s (left axis) and deg/h "
                 "(right axis); shaded bands: the gyroscope grades of El-Sheimy & Youssef 2020, Table 1, each at "
                 "the Allan plateau 0.664 B of its drift; purple: the rate ramps R tau/sqrt(2) of the atomic "
                 "gyroscopes' drifts quoted in the paper's introduction (shaded) and their hypothesised limit "
                 "(dotted), where they reach the plot; with --mc, the simulated run and its 99 % interval.",
    "window": "Error against |omega| along the configured direction: rms of ||omega_hat - omega|| linearised "
              "(line) and by Monte Carlo (dots, one instant, every error redrawn). Shaded: the usable window "
              "(linearisation within 5 % and readings within range).",
    "tolerances": "Tolerances: the linearised total rms error against the size of each source (the others as "
                  "configured, this one alone varied), relative to the total without it; circles: the Monte-Carlo "
                  "check at the 10 % and 2x sizes.",
    "estimators": "Estimators compared on simulated runs against |omega| (the motion set to each rate): rms of "
                  "||omega_hat - omega|| over the second half of each run, averaged over the runs (dots joined); "
                  "dashed: the fused filter's Riccati steady state sqrt(tr P) for a constant rotation about the "
                  "motion's axis; dotted: W averaged over a trailing window and inverted by the paper's estimator "
                  "(true direction), over the fused filter's time constant and over the window best at the "
                  "configured rate.",
    "hybrid": "Allan deviation per axis of the error of the classical gyroscope alone, of the array alone (the "
              "fused filter) and of the hybrid that fuses them, over one run at the configured motion.",
    "atom_window": "The usable window of the atom heads along the configured direction: the linearised rms error "
                   "of one shot against |omega| (projection noise with the contrast under rotation, every other "
                   "source as configured); dashed: where the largest reading leaves its fringe (a_max of its set "
                   "point) and where the contrast falls below C0/e; shaded: the window; star: the best error.",
}
_REFERENCE = "rotated"  # the comparison's reference estimator (the paper's): the factors are against it


def _f(x):
    """A float for JSON: None for None, NaN and +-inf (JSON has no infinity; each such field's meaning of None is
    stated where it is read: no bound, no value)."""
    if x is None:
        return None
    x = float(x)
    return None if not math.isfinite(x) else x


def _heads(array):
    """The heads of an array: index and position (m)."""
    return [{"head": k, "position_m": _fl(p)} for k, p in enumerate(array.sensor_positions)]


def _fl(a):
    return [_f(v) for v in np.asarray(a, float).ravel()]


# --------------------------------------------------------------------------------------------- the view
def report_view(assessment, inputs, prov, date=None):
    """Every number and text of the report, as JSON-ready data.

    Parameters
    ----------
    assessment : errbudget.experiments.assessment.Assessment
    inputs : dict
        What the configuration gave: ``source`` (str or None), ``sensors`` (list of
        dicts ``key``, ``given`` (as written), ``si`` (float or list), ``unit``),
        ``motion`` (str).
    prov : errbudget.report.provenance.Provenance
    date : str, optional
        ISO date of the run (the report's only time stamp).

    Returns
    -------
    dict
    """
    from ..experiments.assessment import GROWTH
    from ..model.paper import ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY

    A = assessment
    arr = A.array
    pos = np.asarray(arr.positions, float)
    centre = pos.mean(axis=0)
    b = A.budget
    rate = float(np.linalg.norm(A.omega))
    view = {
        "title": f"Error budget: {arr.name}",
        "provenance": {"version": prov.version, "commit": prov.commit, "dirty": prov.dirty, "command": prov.command,
                       "date": date, "code": prov.code},
        "inputs": {
            "config": inputs.get("source"),
            "array": {"name": arr.name, "n_sensors": int(len(arr.sensor_positions)),
                      "n_elements": int(arr.n_elements),
                      "radius_m": _f(np.max(np.linalg.norm(pos - centre, axis=1))),
                      "heads": _heads(arr)},
            "sensors": inputs.get("sensors", []),
            "motion": inputs.get("motion", ""),
            "omega_rad_s": _fl(A.omega), "alpha_rad_s2": _fl(A.alpha), "rate_rad_s": rate,
            "estimator": A.settings["estimator"], "prior": _configured_prior(A),
            "linear_estimator": A.settings.get("linear_estimator", A.settings["estimator"]),
            "duration_s": A.settings["duration"], "dt_s": A.settings["dt"], "seed": A.settings["seed"],
            "full_scale_m_s2": _f(A.settings["full_scale"]), "mc": A.settings["mc"],
            "averaging_s": _f(A.settings.get("averaging", A.settings["dt"])),
            "defaults": list(inputs.get("defaults", [])),
        },
        "budget": {
            "rate_rad_s": rate,
            "rows": [{"source": r.source, "label": r.label, "size": _f(r.size), "unit": r.unit, "kind": r.kind,
                      "rms_rad_s": _f(r.rms_norm), "share": _f(r.share)} for r in b.rows],
            "total_rms_rad_s": _f(b.total_rms),
            "random_rms_rad_s": _f(np.sqrt(np.trace(b.random_covariance))),
            "systematic_rad_s": _f(np.linalg.norm(b.offset)),
            "relative_error": _f(A.relative_error),
            "assumptions": list(b.assumptions),
            "run": {"samples": int(A.run_summary["samples"]), "of_samples": int(A.run_summary["of_samples"]),
                    "mean_error_norm_rad_s": _f(A.run_summary["mean_error_norm"]),
                    "rms_error_rad_s": None if A.run_summary["rms_error"] is None else _fl(A.run_summary["rms_error"]),
                    "sign_flips": int(A.run_summary["sign_flips"])},
        },
        "gyroscope": _gyro_view(A.gyroscope),
        "window": {**_window_view(A.window), "averaging_s": _f(A.settings.get("averaging", A.settings["dt"]))},
        "tolerances": [_tolerance_view(t, GROWTH) for t in A.tolerances],
        "growth": list(GROWTH),
        "geometry": _geometry_view(A.geometry),
        "estimators": _estimators_view(A.estimators, _configured_prior(A)),
        "hybrid": _hybrid_view(A.hybrid),
        "atom_window": _atom_window_view(A.atom_window, rate),
        "warnings": warnings_view(A.warnings, A.window),
        "references": {"grades_source": "El-Sheimy & Youssef 2020, Table 1",
                       "atomic_source": "the paper's introduction",
                       "grades": [{"grade": g[0], "drift": g[1], "random_walk": g[3]} for g in GYRO_GRADES],
                       "atomic_drifts_rad_s_day": list(ATOMIC_GYRO_DRIFTS_PER_DAY),
                       "atomic_limit_rad_s_day": ATOMIC_GYRO_LIMIT_PER_DAY},
        "figures": [{"name": k, "file": f"{k}.png", "caption": FIGURES[k]} for k in _figure_names(A)],
    }
    verdict = verdict_view(A, view)
    verdict["lines"] = verdict_lines(verdict)
    return {"title": view.pop("title"), "verdict": verdict, **view}  # the verdict first, as on the pages


# ------------------------------------------------------------------------------------------------ the verdict
#: the severities of the report's warnings, most severe first: key -> how the pages name it
SEVERITIES = {"error": "error: figure invalid", "warning": "warning", "note": "note"}
#: the severity of each kind of warning: the report's own kinds, and the classes of the warnings caught while the
#: numbers were computed (any other kind is a 'warning')
_SEVERITY = {"linearisation": "error", "LinearisationWarning": "error", "FirstOrderWarning": "error",
             "window": "error", "sign flips": "error", "SignFlipWarning": "error",
             "tolerance": "warning", "hybrid": "warning",
             "drift": "note", "filter": "note", "RelaxationWarning": "note", "quantisation": "note"}


def severity_of(kind):
    """The severity of a warning of the report, a key of :data:`SEVERITIES`.

    ``'error'`` (a figure of the report is invalid at the configured rate: the linearisation fails there, the rate
    is outside the usable window, or the simulated run lost the sign of omega), ``'warning'`` (the figures hold,
    but the design misses a target: a tolerance exceeded, the hybrid above both its sources) or ``'note'`` (how a
    figure is to be read: a drift given as a floor, a filter's sections, an inaccurate relaxation, quantisation left
    out of the window and the tolerances).

    Parameters
    ----------
    kind : str
        The warning's kind: one of the report's own (``'linearisation'``, ``'window'``, ...) or a warning class's
        name (``'LinearisationWarning'``).

    Returns
    -------
    str
    """
    return _SEVERITY.get(kind, "warning")


#: warnings of one underlying cause, whatever raised them: kind -> cause (any other kind is a cause of its own)
_CAUSE = {"linearisation": "linearisation", "LinearisationWarning": "linearisation",
          "FirstOrderWarning": "linearisation", "sign flips": "sign flips", "SignFlipWarning": "sign flips"}
#: where the report's own warnings come from: kind -> the check
_OWN = {"linearisation": "the report's check of the linearised budget against Monte Carlo at the configured rate",
        "window": "the report's error against |omega|", "tolerance": "the report's tolerances",
        "sign flips": "the report's simulated run", "drift": "the report's reading of the sensors",
        "filter": "the report's choice of estimator", "hybrid": "the report's hybrid Allan deviation",
        "quantisation": "the report's error against |omega| and tolerances"}


def _raised_by(kind, message):
    """Where a warning of the report was raised (a report check or the library function that warned)."""
    if kind in _OWN:
        return _OWN[kind]
    if kind == "LinearisationWarning":
        return ("errbudget.simulate, the simulated run" if message.startswith("linearisation invalid over this run")
                else "errbudget.budget, the linearised budget")
    return {"FirstOrderWarning": "errbudget.allan_budget, the analytic Allan budget",
            "SignFlipWarning": "errbudget.simulate, the simulated run",
            "RelaxationWarning": "errbudget.design.optimize, the optimal array's relaxation"}.get(
        kind, f"{kind}, raised while the numbers were computed")


def warnings_view(warnings_list, window=None):
    """The report's warnings, one entry per underlying cause, most severe first.

    The same problem raised in several places (a linearisation that fails at the configured rate is found by the
    report's own check, by the linearised budget, by the analytic Allan budget and by the simulated run, and puts
    the configured rate below the usable window) is one entry that lists where it was raised; its severity is the
    highest of them (:func:`severity_of`).

    Parameters
    ----------
    warnings_list : list of (str, str)
        ``(kind, message)`` as :attr:`errbudget.experiments.assessment.Assessment.warnings`.
    window : errbudget.experiments.rate_window.RateWindow, optional
        The assessment's window: a ``'window'`` warning of a configured rate below the rate where the
        linearisation fails is of the linearisation's cause (one above the range limit is not).

    Returns
    -------
    list of dict
        ``kind`` and ``message`` (the first warning of the cause: the report's own, where it has one),
        ``cause``, ``severity`` (a key of :data:`SEVERITIES`), ``severity_label``, ``raised_by`` (list of str, one
        per place), ``also`` (the others of the same cause: ``{kind, raised_by, message}``).
    """
    groups = {}
    below = window is not None and window.window is not None and window.configured < window.linear_below
    for kind, message in warnings_list:
        cause = _CAUSE.get(kind, kind if kind in _OWN else f"{kind}: {message}")
        if kind == "window" and below:
            cause = "linearisation"
        groups.setdefault(cause, []).append((kind, message))
    rank = list(SEVERITIES)
    out = []
    for cause, items in groups.items():
        items = sorted(items, key=lambda km: km[0] not in _OWN)  # the report's own statement first (stable)
        sev = min((severity_of(k) for k, _ in items), key=rank.index)
        where = list(dict.fromkeys(_raised_by(k, m) for k, m in items))
        out.append({"kind": items[0][0], "message": items[0][1], "cause": cause.split(": ")[0],
                    "severity": sev, "severity_label": SEVERITIES[sev], "raised_by": where,
                    "also": [{"kind": k, "raised_by": _raised_by(k, m), "message": m} for k, m in items[1:]]})
    return sorted(out, key=lambda w: rank.index(w["severity"]))


def _validity(warnings_view):
    """The validity line's data: status and the count of the warnings by severity."""
    counts = {k: 0 for k in SEVERITIES}
    for w in warnings_view:
        counts[w.get("severity") or severity_of(w["kind"])] += 1
    status = ("invalid at the configured rate" if counts["error"] else "valid with warnings" if counts["warning"]
              else "valid")
    return {"status": status, "counts": counts}


def verdict_view(assessment, view):
    """The verdict at the top of the report: its five figures as data (:func:`verdict_lines` renders them).

    Parameters
    ----------
    assessment : errbudget.experiments.assessment.Assessment
    view : dict
        Its :func:`report_view` (the window, tolerances and warnings are read from it, so the verdict shows the
        page's numbers).

    Returns
    -------
    dict
        ``gyroscope``: the per-axis datasheet's headline figures in gyroscope units with their grades
        (:func:`errbudget.report.datasheet.grade_of`): ``arw_deg_sqrt_h``, ``arw_grade``,
        ``bias_instability_deg_h``, ``bias_instability_grade`` and ``bias_instability_from`` (``'flicker'``: the
        flicker term's B; ``'minimum'``: the curve's minimum over 0.664; ``'floor'``: its floor, flat to the end of
        the search, over 0.664; ``'bound'``: the curve still falls at the longest tau searched, its lowest value over
        0.664, an upper bound), ``rate_rad_s``; the static errors' ``constant_bias_deg_h`` and the largest
        ``periodic_deg_h`` amplitude (gravity turning in the body frame), None without them; the datasheet's
        ``validity`` (first order at the configured rate); None for a figure that is zero.
        ``window``: ``rad_s`` (``[lo, hi]``, hi None without a range; None when empty), ``configured_rad_s``,
        ``configured_inside``. ``dominant``: ``{key, from_s, to_s}`` per range of tau. ``tolerance``: the source
        with the least margin (its 10 % size over its configured size): ``source``, ``label``, ``unit``,
        ``size_10pct``, ``current``, ``fraction`` (current over the 10 % size), ``exceeded``; with no source
        configured, ``source`` None and ``sizes`` (every source's 10 % size). ``validity``: ``status`` (``'valid'``,
        ``'valid with warnings'``, ``'invalid at the configured rate'``) and ``counts`` by severity
        (:data:`SEVERITIES`).
    """
    from .datasheet import dominant_runs, grade_of

    ds = assessment.gyroscope.axis
    arw = from_si(ds.angle_random_walk, "deg/sqrt(h)") if ds.angle_random_walk > 0 else None
    if ds.bias_instability > 0:
        bi, bi_from = from_si(ds.bias_instability, "deg/h"), "flicker"
    elif ds.sigma_min > 0:
        bi = from_si(ds.bias_instability_from_minimum, "deg/h")
        bi_from = {"minimum": "minimum", "floor": "floor", "falling": "bound"}[ds.minimum_kind]
    else:
        bi, bi_from = None, None
    gyro = {"rate_rad_s": _f(ds.rate), "arw_deg_sqrt_h": _f(arw), "arw_grade": None if arw is None else grade_of(arw, 4),
            "bias_instability_deg_h": _f(bi), "bias_instability_from": bi_from,
            "bias_instability_grade": None if bi is None else grade_of(bi, 2),
            "constant_bias_deg_h": _f(from_si(ds.constant_bias, "deg/h")) if ds.offsets else None,
            "periodic_deg_h": _f(max(from_si(a, "deg/h") for _, a, _ in ds.periodic)) if ds.periodic else None,
            "validity": ds.validity}
    w = view["window"]
    window = {"rad_s": w["window_rad_s"], "configured_rad_s": w["configured_rad_s"],
              "configured_inside": bool(w["configured_in_window"])}
    dominant = [{"key": k, "from_s": _f(a), "to_s": _f(b)} for k, a, b in dominant_runs(ds)]
    tol = {"source": None, "sizes": [{"source": t["source"], "label": t["label"], "unit": t["unit"],
                                      "size_10pct": t["size_10pct"]} for t in view["tolerances"]]}
    set_ = [t for t in view["tolerances"] if t["current"] and t["size_10pct"]]
    if set_:
        t = max(set_, key=lambda t: t["current"] / t["size_10pct"])
        tol = {"source": t["source"], "label": t["label"], "unit": t["unit"], "size_10pct": t["size_10pct"],
               "current": t["current"], "fraction": _f(t["current"] / t["size_10pct"]), "exceeded": t["exceeded"]}
    return {"gyroscope": gyro, "window": window, "dominant": dominant, "tolerance": tol,
            "validity": _validity(view["warnings"])}


def _unit(unit):
    """`` unit`` after a number; nothing for a dimensionless ``'1'``."""
    return "" if unit in ("1", "") else f" {unit}"


def verdict_lines(verdict):
    """The verdict's five lines as text (the same on the HTML page, in the Markdown and in the JSON).

    Parameters
    ----------
    verdict : dict
        :func:`verdict_view`.

    Returns
    -------
    list of dict
        ``{key, label, text}``: ``gyroscope``, ``window``, ``dominant``, ``tolerance``, ``validity``.
    """
    from .html import sig

    g, w, t, v = verdict["gyroscope"], verdict["window"], verdict["tolerance"], verdict["validity"]
    parts = []
    if g["arw_deg_sqrt_h"] is not None:
        parts.append(f"angle random walk {sig(g['arw_deg_sqrt_h'], 3)} deg/sqrt(h): {g['arw_grade']}")
    if g["bias_instability_deg_h"] is not None:
        how = {"flicker": "", "minimum": " (from the Allan minimum)", "floor": " (from the Allan floor)",
               "bound": " at most (no Allan minimum within the taus searched)"}[g["bias_instability_from"]]
        parts.append(f"bias instability {sig(g['bias_instability_deg_h'], 3)} deg/h{how}: "
                     f"{g['bias_instability_grade']}")
    if g.get("constant_bias_deg_h") is not None:
        parts.append(f"constant bias {sig(g['constant_bias_deg_h'], 3)} deg/h")
    if g.get("periodic_deg_h") is not None:
        parts.append(f"periodic error up to {sig(g['periodic_deg_h'], 3)} deg/h at the rotation frequency")
    gyro = ("; ".join(parts) or "no noise process") + (f" (per axis at |omega| = {sig(g['rate_rad_s'], 3)} rad/s; "
                                                        "grades of El-Sheimy & Youssef 2020, Table 1)")
    if g.get("validity", "valid") != "valid":
        gyro = f"{g['validity'].upper()} (first order): " + gyro
    if w["rad_s"] is None:
        win = "empty: no rate is both accurate and in range"
    else:
        lo, hi = w["rad_s"]
        win = (f"{sig(lo, 3)} to {sig(hi, 3)} rad/s" if hi is not None else
               f"above {sig(lo, 3)} rad/s (no upper limit: no range given)")
        win += (f"; the configured {sig(w['configured_rad_s'], 3)} rad/s is "
                + ("inside" if w["configured_inside"] else "outside"))
    dom = ", ".join(f"{d['key']} ({sig(d['from_s'], 3)} to {sig(d['to_s'], 3)} s)" for d in verdict["dominant"])
    if t["source"] is None:
        tol = "none of these sources configured; the size of each that adds 10 %: " + ", ".join(
            f"{s['label']} {sig(s['size_10pct'], 3)}{_unit(s['unit'])}" for s in t["sizes"]
            if s["size_10pct"] is not None)
    else:
        u = _unit(t["unit"])
        tol = (f"{t['label']}, which adds 10 % at {sig(t['size_10pct'], 3)}{u}; configured {sig(t['current'], 3)}{u}, "
               f"{sig(100 * t['fraction'], 3)} % of that ({'exceeded' if t['exceeded'] else 'within'})")
    c = v["counts"]
    val = f"{v['status']} ({', '.join(f'{n} {k}' + ('s' if n != 1 else '') for k, n in c.items())})"
    return [{"key": "gyroscope", "label": "Emulated gyroscope", "text": gyro},
            {"key": "window", "label": "Usable window", "text": win},
            {"key": "dominant", "label": "Dominant term", "text": dom or "none"},
            {"key": "tolerance", "label": "Tightest tolerance", "text": tol},
            {"key": "validity", "label": "Validity", "text": val}]


_SHEET = (("angle_random_walk", "angle random walk N", "rad/s/sqrt(Hz)", "deg/sqrt(h)"),
          ("bias_instability", "bias instability B (flicker)", "rad/s", "deg/h"),
          ("rate_random_walk", "rate random walk K", "rad/s^2/sqrt(Hz)", "deg/h/sqrt(h)"),
          ("rate_ramp", "rate ramp R", "rad/s^2", "deg/h^2"),
          ("quantisation", "angle quantisation Q", "rad", "urad"),
          ("sigma_min", "minimum of the Allan deviation", "rad/s", "deg/h"))


#: the label of the datasheet's lowest Allan deviation by what it is (GyroDatasheet.minimum_kind)
_LOWEST = {"minimum": ("minimum of the Allan deviation", "at tau"),
           "floor": ("floor of the Allan deviation (flat to the longest tau searched: no minimum)", "flat from tau"),
           "falling": ("lowest Allan deviation searched (the curve still falls: no minimum)", "at tau, the longest searched")}


def _sheet_view(ds):
    rows = []
    kind = ds.minimum_kind
    for key, label, unit, gunit in _SHEET:
        v = float(getattr(ds, key))
        if key == "sigma_min":
            label = _LOWEST[kind][0]
        if v > 0 or key == "sigma_min":
            rows.append({"key": key, "label": label, "si": v, "unit": unit, "gyro": from_si(v, gunit),
                         "gyro_unit": gunit})
    rows.append({"key": "tau_min", "label": _LOWEST[kind][1], "unit": "s", "gyro": None, "gyro_unit": "",
                 "si": float(ds.floor_from if kind == "floor" else ds.tau_min)})
    for key, amp, f in ds.periodic:  # static errors x gravity turning in the body frame
        src = key.split(":")[0].replace("_", " ")
        rows.append({"key": key, "label": f"periodic: {src} x gravity, amplitude at {f:.4g} Hz", "si": float(amp),
                     "unit": "rad/s", "gyro": from_si(amp, "deg/h"), "gyro_unit": "deg/h"})
    if ds.offsets:
        rows.append({"key": "constant_bias", "label": "constant (turn-on) bias, no Allan variance",
                     "si": float(ds.constant_bias), "unit": "rad/s", "gyro": from_si(ds.constant_bias, "deg/h"),
                     "gyro_unit": "deg/h"})
    if ds.rate_ramp > 0:
        rows.append({"key": "drift_per_day", "label": "drift (rate ramp)", "si": from_si(ds.rate_ramp, "rad/s/day"),
                     "unit": "rad/s/day", "gyro": from_si(ds.rate_ramp, "deg/h^2"), "gyro_unit": "deg/h^2"})
    return {"rate_rad_s": float(ds.rate), "which": ds.which, "rows": rows, "minimum_at_edge": bool(ds.minimum_at_edge),
            "validity": ds.validity, "validity_reason": ds.validity_reason, "sample_error": float(ds.sample_error),
            "minimum_kind": kind, "tau_max_s": float(ds.taus[-1]),
            "per_source": [{"key": k, "process": p, "label": lab, "coefficient_si": _f(c)}
                           for k, (p, lab, c) in ds.per_source.items()]}


def _gyro_view(g):
    out = {"axis": _sheet_view(g.axis), "total": _sheet_view(g.total), "mc": None}
    if g.comparison is not None:
        c = g.comparison
        out["mc"] = {"tau_s": _fl(c.tau), "measured_rad_s": _fl(c.measured), "analytic_rad_s": _fl(c.analytic),
                     "lo_rad_s": _fl(c.lo), "hi_rad_s": _fl(c.hi), "ci": c.ci, "n_used": c.n_used,
                     "n_outside": c.n_outside, "expected_outside": _f(c.expected_outside),
                     "worst_ratio": _f(c.worst_ratio()), "mean_error_norm_rad_s": _f(g.run.mean_error_norm)}
    return out


def _window_view(w):
    from ..experiments.assessment import AGREE

    win = w.window
    return {"rates_rad_s": _fl(w.rates), "linear_rad_s": _fl(w.linear), "mc_rad_s": _fl(w.mc),
            "mc_sd_rad_s": _fl(w.mc_sd), "ratio": _fl(w.ratio), "members": w.members,
            "linear_below_rad_s": _f(w.linear_below), "linear_holds_everywhere": w.linear_holds_everywhere,
            "full_scale_m_s2": _f(w.full_scale), "range_above_rad_s": _f(w.range_above),
            "peak_reading_m_s2": _fl(w.peak_reading), "configured_rad_s": _f(w.configured),
            "window_rad_s": None if win is None else [_f(win[0]), _f(win[1])], "agree": AGREE,
            "configured_in_window": w.configured_in_window}


def _atom_window_view(w, rate):
    """The usable window of atom heads (:class:`~errbudget.analysis.usable_window.UsableWindow`), or None."""
    if w is None:
        return None
    d = w.to_dict()
    inside = bool(w.open and (0.0 if not math.isfinite(w.omega_min) else w.omega_min) <= rate <= w.omega_top)
    return {**{k: _f(v) if isinstance(v, float) else v for k, v in d.items()}, "configured_inside": inside,
            "assumptions": list(w.assumptions)}


def _estimators_view(c, prior_text):
    from ..estimation.priors import PRIORS

    if c is None:
        return None
    rows = []
    for n in c.estimators:
        rows.append({"name": n, "mean_rad_s": _fl(c.mean_error[n]), "mean_se_rad_s": _fl(c.mean_error_se[n]),
                     "rms_rad_s": _fl(c.rms_error[n])})
    ref = _REFERENCE if _REFERENCE in c.estimators else None
    factors = {} if ref is None else {n: _fl(c.factor(n, ref)) for n in c.estimators if n != ref}
    k = int(np.argmin(np.abs(c.rates - c.configured)))
    return {"rates_rad_s": _fl(c.rates), "estimators": rows, "names": list(c.estimators),
            "riccati_rms_rad_s": None if c.riccati_rms is None else _fl(c.riccati_rms),
            "configured_rad_s": _f(c.configured), "configured_index": k, "best": c.best(),
            "reference": ref, "factors": factors, "runs": c.settings["runs"], "duration_s": c.settings["duration"],
            "dt_s": c.settings["dt"], "seed": c.settings["seed"],
            # the runs' prior is the configured one; the comparison keeps a prior object only as its repr (in SI)
            "prior": c.settings["prior"] if c.settings["prior"] in PRIORS else prior_text,
            "averaging": _averaging_view(c, k)}


def _averaging_view(c, k):
    """The fused filter's comparison at equal memory (:class:`~errbudget.experiments.estimators.AveragedW`), with
    each average's mean error over the fused filter's at every rate (> 1: the filter is better)."""
    a = c.averaging
    if a is None:
        return None
    fused = np.asarray(c.mean_error["fused"], float)
    return {"filter_window_s": _fl(a.filter_window), "filter_mean_rad_s": _fl(a.filter_mean),
            "filter_se_rad_s": _fl(a.filter_se), "filter_rms_rad_s": _fl(a.filter_rms),
            "tuned_window_s": _f(a.tuned_window), "tuned_mean_rad_s": _fl(a.tuned_mean),
            "tuned_se_rad_s": _fl(a.tuned_se), "tuned_rms_rad_s": _fl(a.tuned_rms),
            "filter_over_fused": _fl(a.filter_mean / fused), "tuned_over_fused": _fl(a.tuned_mean / fused),
            "scan_windows_s": _fl(a.scan_windows), "scan_count": int(len(a.scan_windows)),
            "scan_mean_rad_s": _fl(a.scan_mean), "tune_seed": int(a.tune_seed),
            "fused_rad_s": _fl(fused), "fused_mean_rad_s": _f(fused[k])}


def _configured_prior(A):
    """The configured prior as the pages show it: a classical gyroscope by its datasheet figures
    (:func:`gyroscope_text`; the hybrid section keeps the object), else the assessment's text of it."""
    from ..model.gyro import Gyroscope

    g = getattr(A.hybrid, "gyroscope", None)
    return gyroscope_text(g) if isinstance(g, Gyroscope) else A.settings["prior"]


def _hybrid_view(h):
    if h is None:
        return None
    below = h.below_both_at_crossings()
    return {"tau_s": _fl(h.tau), "gyro_rad_s": _fl(h.gyro), "array_rad_s": _fl(h.array),
            "hybrid_rad_s": _fl(h.hybrid), "ratio": _fl(h.ratio), "worst_ratio": _f(np.max(h.ratio)),
            "worst_tau_s": _f(h.tau[int(np.argmax(h.ratio))]),
            "crossings_s": [[_f(h.tau[i]), _f(h.tau[i + 1])] for i in h.crossings],
            "below_both_at_crossings": below, "gyroscope": gyroscope_text(h.gyroscope), "rate_rad_s": _f(h.rate),
            "samples": int(h.settings["samples"]), "duration_s": h.settings["duration"]}


def _tolerance_view(t, growth):
    row = {"source": t.source, "label": t.label, "unit": t.unit, "current": _f(t.current),
           "base_total_rad_s": _f(t.base_total), "current_growth": _f(t.current_growth), "exceeded": t.exceeded}
    for g, name in zip(growth, ("10pct", "2x")):
        mc = t.mc_growth.get(g)
        row[f"size_{name}"] = _f(t.sizes.get(g))
        row[f"mc_growth_{name}"] = None if mc is None else _f(mc[0])
        row[f"mc_growth_sd_{name}"] = None if mc is None else _f(mc[1])
        row[f"mc_size_{name}"] = _f(t.mc_sizes.get(g))
        row[f"ratio_{name}"] = _f(t.ratio(g))
    return row


def _geometry_view(geo):
    d = geo.get("optimal")
    out = {k: _f(geo.get(k)) for k in ("crb_rms", "linear_rms", "mc_rms", "efficiency_linear", "efficiency_mc",
                                        "rms_average", "optimal_rms_average", "gain", "sphere_radius")}
    out["note"] = geo.get("note", "")
    out["layouts"] = [{**r, "rms_bound_rad_s": _f(r["rms_bound_rad_s"]), "ratio_to_array": _f(r["ratio_to_array"])}
                      for r in geo.get("layouts", [])]
    out["optimal"] = None
    out["already_optimal"] = None
    if d is not None:
        from ..analysis.design import ALREADY_OPTIMAL

        gap = getattr(d, "gap", None)
        out["optimal"] = {"name": d.array.name, "status": getattr(d, "status", None),
                          "solver": getattr(d, "solver", None), "verified": bool(getattr(d, "verified", False)),
                          "gap": None if gap is None else _f(gap), "heads": _heads(d.array)}
        out["already_optimal"] = out["gain"] is not None and out["gain"] <= ALREADY_OPTIMAL
        out["already_optimal_limit"] = ALREADY_OPTIMAL
    return out


# ------------------------------------------------------------------------------------------------ writers
#: the figures only an assessment that compares estimators has: name -> its attribute of the Assessment
_OPTIONAL_FIGURES = ("estimators", "hybrid", "atom_window")


def _figure_names(assessment):
    """The report's figures for this assessment, in :data:`FIGURES` order."""
    return [k for k in FIGURES if k not in _OPTIONAL_FIGURES or getattr(assessment, k) is not None]


def _figures(assessment):
    make = {"array": lambda a: array_figure(a.array), "gyroscope": gyroscope_figure,
            "window": lambda a: window_figure(a.window), "tolerances": tolerance_figure,
            "estimators": lambda a: estimators_figure(a.estimators), "hybrid": lambda a: hybrid_figure(a.hybrid),
            "atom_window": lambda a: atom_window_figure(a.atom_window, float(np.linalg.norm(a.omega)))}
    return {k: make[k](assessment) for k in _figure_names(assessment)}


def _png(fig, prov, dpi=PAGE_DPI):
    """A figure as PNG bytes with the provenance in its metadata (as :func:`errbudget.report.provenance.save_png`)."""
    import io

    title = fig.get_suptitle() or (fig.axes[0].get_title() if fig.axes else "")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata=prov.png_metadata(title))
    return buf.getvalue()


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON: {type(o).__name__}")


def write_report(assessment, out, inputs, prov, date=None, force=False):
    """Write the report into the directory ``out``: index.html, report.md, report.json and the figures.

    The files go into a temporary directory beside ``out`` (:func:`errbudget._io.atomic_dir`),
    with the marker :data:`~errbudget.report.report_dir.REPORT_MARKER` listing them, written last; the directory is
    renamed to ``out`` once complete.

    Parameters
    ----------
    assessment : errbudget.experiments.assessment.Assessment
    out : str or os.PathLike
        The directory: created; an existing non-empty one is refused unless ``force``
        and it is a previous report (:func:`~errbudget.report.report_dir.check_report_dir`), which is then replaced
        whole, only once the new one is complete.
    inputs : dict
        See :func:`report_view`.
    prov : errbudget.report.provenance.Provenance
    date : str, optional
    force : bool

    Returns
    -------
    list of pathlib.Path
        The files of the report (in ``out``), sorted; the marker aside.

    Raises
    ------
    ValueError
        ``out``: see :func:`~errbudget.report.report_dir.check_report_dir` (checked before the work, and again just
        before the new directory replaces the old one).
    OSError
        ``out``: its parent is not writable.
    """
    from .._io import atomic_dir
    from .html import png_uri, render

    out = check_report_dir(out, force)
    view = report_view(assessment, inputs, prov, date)
    figs = _figures(assessment)
    names = []
    with atomic_dir(out) as tmp:
        def put(name, data):
            (tmp / name).write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
            names.append(name)

        images = {}
        for name, fig in figs.items():  # rendered once: the file and the page's image are the same bytes
            data = _png(fig, prov)
            put(f"{name}.png", data)
            images[name] = png_uri(data)
        put("report.json", json.dumps(view, indent=1, default=_json_default, allow_nan=False) + "\n")
        head = prov.markdown_comment()  # the provenance as the first line, as every Markdown file of errbudget
        put("report.md", head + render("report.md", v=view, prov=prov))
        put("index.html", head + render("report.html", v=view, images=images, prov=prov))
        marker = {"errbudget": "report", "made_by": prov.code, "version": prov.version, "commit": prov.commit,
                  "files": sorted(names),
                  "note": f"errbudget report --force replaces this directory only while it holds this file "
                          f"({REPORT_MARKER}) and no other file than those listed"}
        (tmp / REPORT_MARKER).write_text(json.dumps(marker, indent=1) + "\n", encoding="utf-8")
        check_report_dir(out, force)  # again: files may have been put there while the report was made
    return [out / n for n in sorted(names)]


