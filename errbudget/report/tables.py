"""Text and Markdown tables rendered from results (the results themselves are data).

:func:`budget_text`, :func:`budget_markdown`
    A :class:`errbudget.analysis.linear_budget.Budget`: one row per source, largest
    first, with its rms per component (rad/s), its share and the total.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputTypeError
from .._validate import validity_of

__all__ = ["budget_markdown", "budget_text"]


def _unit(u):
    return u if u else "(1)"


def _validity_mark(b):
    """``'INVALID: ...'`` or ``'DOUBTFUL: ...'`` for a budget whose total is not small against |omega|, else ``''``."""
    validity, reason = validity_of(b.relative_error)
    if validity == "valid":
        return ""
    return f"{validity.upper()}: {reason.replace('one sample of omega_hat errs', 'the total errs')}"


def _budget(budget):
    """``budget`` if it is a :class:`errbudget.analysis.linear_budget.Budget`; a TypeError naming it otherwise."""
    from ..analysis.linear_budget import Budget

    if not isinstance(budget, Budget):
        raise InputTypeError("budget", "expected an errbudget.Budget (from errbudget.budget), got "
                             f"{type(budget).__name__} "
                        f"{budget!r:.60}")
    return budget


def budget_text(budget):
    """A plain-text table of a budget.

    Parameters
    ----------
    budget : errbudget.Budget

    Returns
    -------
    str

    Raises
    ------
    TypeError
        ``budget`` is not a Budget.
    """
    b = _budget(budget)
    head = f"{'source':<50} {'size':>16} {'kind':>10} {'x':>10} {'y':>10} {'z':>10} {'||.||':>10} {'share':>7}"
    lines = [f"error budget at |omega| = {np.linalg.norm(b.omega):.4g} rad/s (rad/s, rms)"]
    mark = _validity_mark(b)
    if mark:  # in the table's own head, not in a footnote
        lines.append(mark)
    lines += [head, "-" * len(head)]
    for r in b.rows:
        lines.append(f"{r.label:<50} {r.size:>9.3g} {_unit(r.unit):<6} {r.kind:>10} {r.rms[0]:>10.3e} "
                     f"{r.rms[1]:>10.3e} {r.rms[2]:>10.3e} {r.rms_norm:>10.3e} {100 * r.share:>6.1f}%")
    d = np.sqrt(np.diag(b.covariance))
    lines.append(f"{'total (root sum square)':<50} {'':>16} {'':>10} {d[0]:>10.3e} {d[1]:>10.3e} {d[2]:>10.3e} "
                 f"{b.total_rms:>10.3e}")
    lines += ["note: " + a for a in b.assumptions]
    return "\n".join(lines)


def budget_markdown(budget):
    """A Markdown table of a budget.

    Parameters
    ----------
    budget : errbudget.Budget

    Returns
    -------
    str

    Raises
    ------
    TypeError
        ``budget`` is not a Budget.
    """
    b = _budget(budget)
    lines = [f"Error budget at |omega| = {np.linalg.norm(b.omega):.4g} rad/s (rms, rad/s)", ""]
    mark = _validity_mark(b)
    if mark:
        lines += ["**" + mark.replace(":", "**:", 1), ""]
    lines += ["| source | size | kind | x | y | z | norm | share |", "|---|---|---|---|---|---|---|---|"]
    for r in b.rows:
        lines.append(f"| {r.label} | {r.size:.3g} {_unit(r.unit)} | {r.kind} | {r.rms[0]:.3e} | {r.rms[1]:.3e} | "
                     f"{r.rms[2]:.3e} | {r.rms_norm:.3e} | {100 * r.share:.1f} % |")
    d = np.sqrt(np.diag(b.covariance))
    lines.append(f"| **total** | | | {d[0]:.3e} | {d[1]:.3e} | {d[2]:.3e} | **{b.total_rms:.3e}** | |")
    lines += [""] + [f"- {a}" for a in b.assumptions]
    return "\n".join(lines)
