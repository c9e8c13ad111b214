"""Report of the paper's scaling law (``scaling.txt``), from :func:`errbudget.experiments.scaling.paper_rows`.

The file is text that ``numpy.loadtxt`` reads as a table: its provenance and the run's
description are ``#`` lines, then one row per w (w in rad/s, the mean error in rad/s,
the scaling-law constant).
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .provenance import check_outputs, provenance, write_text

__all__ = ["scaling_files", "scaling_table", "write_scaling"]


def _run(rows):
    if not rows:
        raise InputError("rows", "expected at least one row of paper_rows()")
    keys = ("l", "duration", "dt", "seed", "resolution", "estimator", "prior", "array", "sensors", "call")
    first = {k: rows[0][k] for k in keys}
    for r in rows[1:]:
        if any(r[k] != first[k] for k in keys):
            raise InputError("rows", "expected the rows of one paper_rows() call (the same run settings)")
    return first


def scaling_table(rows):
    """The table of the scaling law as text lines: a header, then one line per w.

    Parameters
    ----------
    rows : list of dict
        :func:`errbudget.experiments.scaling.paper_rows`.

    Returns
    -------
    list of str
        The header (column names; the constant is ``err*l*w/<resolution>``) and the rows.
    """
    res = _run(rows)["resolution"]
    head = f"{'w_rad_s':>8}  {'mean_err_rad_s':>14}  {'err*l*w/' + format(res, 'g'):>14}"
    body = [f"{r['w']:>8g}  {r['mean_error']:>14.3e}  {r['scaling']:>14.4f}" for r in rows]
    return [head] + body


def scaling_files():
    """The files :func:`write_scaling` writes.

    Returns
    -------
    list of str
        ``['scaling.txt']``.
    """
    return ["scaling.txt"]


def write_scaling(rows, out_dir, command=None, overwrite=False):
    """Write ``scaling.txt``: the run's description and the table, with provenance (atomically).

    Parameters
    ----------
    rows : list of dict
        :func:`errbudget.experiments.scaling.paper_rows`.
    out_dir : path-like
        Created if missing.
    command : str, optional
        The command line that made the file (default: a description of this call).
    overwrite : bool
        Replace an existing ``scaling.txt`` (else a ValueError naming ``out_dir``).

    Returns
    -------
    list of Path
        ``[out_dir / 'scaling.txt']``.
    """
    run = _run(rows)
    check_outputs(out_dir, scaling_files(), overwrite)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    prov = provenance(command if command is not None else
                      f"Python: errbudget.report.scaling.write_scaling({run['call']})")
    head, *body = scaling_table(rows)
    notes = [
        f"# paper scaling: {run['array']}, omega = w (1,1,1)/sqrt(3)",
        f"# sensors: {run['sensors']}",
        f"# run: duration {run['duration']:g} s, dt {run['dt']:g} s ({rows[0]['samples']} samples), estimator "
        f"{run['estimator']}, prior {run['prior']}, seed {run['seed']}",
        f"# err*l*w/{run['resolution']:g}: mean error norm x l x w / resolution (paper's scaling-law constant), "
        f"l = {run['l']:g} m",
        "# " + head.lstrip(),
    ]
    return [write_text(out / "scaling.txt", "\n".join(notes + body) + "\n", prov, overwrite=overwrite)]
