"""Provenance of every generated file, and the writers that stamp it.

Every file ``errbudget.report`` writes records which code made it and how:

- the errbudget version;
- the git commit of the *code*: the last commit that touched the package or
  ``pyproject.toml`` (``git log -1 -- errbudget pyproject.toml``), with a flag when
  ``git status`` shows uncommitted changes to them; None outside a git checkout.
  Not HEAD: committing regenerated reports does not change what regenerating them
  again writes;
- the command or call that made the file (the command line from ``errbudget``; from
  Python, a description of the call).

No dates or times: the same code and the same command give byte-identical CSV,
Markdown and text files. CSV and text files carry it as leading ``#`` lines (the
column names are the last ``#`` line, so ``numpy.loadtxt`` reads the numbers
directly), Markdown and HTML as an HTML comment on their first line (HTML-escaped:
:meth:`Provenance.markdown_comment`), PNG in its text metadata
(``Software``, ``Description``, ``Title``).

Byte-identical on any machine state too: the lowest digits of the numbers are not
the code's but the BLAS kernel's (OpenBLAS picks its kernel by CPU, or by
``OPENBLAS_CORETYPE``; Haswell's and SkylakeX's differ in the last bits of a matrix
product or of ``numpy.linalg.pinv``). In a quantity that is a difference of nearly
equal numbers, as an estimate's error is, those bits reach its 10th significant
digit (measured: up to 6e-10 relative in the Monte-Carlo figures of ``make paper``).
So :func:`write_csv` writes every number to :data:`DIGITS` significant digits
(:func:`rounded`), and :func:`save_png` draws a figure whose data are rounded the same
way (:func:`snap_figure`): last-bit differences then change a file only where a
number lies within them of a rounding boundary.

Every writer goes through :func:`errbudget._io.atomic_write` (a temporary file in the
target's directory, renamed over it when complete: an interrupt leaves the previous
file or the new one, whole) and refuses an existing file unless ``overwrite=True``;
:func:`check_outputs` refuses a set of them before the work that fills them.
"""
from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, InputTypeError
from .._io import atomic_write
from .._io import write_text as _io_write_text

__all__ = ["DIGITS", "PNG_DPI", "Provenance", "check_outputs", "code_commit", "provenance", "rounded", "save_png", "snap_figure",
           "write_csv", "write_markdown", "write_text"]

#: the paths whose last commit identifies the code (relative to the repository root)
_CODE_PATHS = ("errbudget", "pyproject.toml")

#: significant digits of every number :func:`write_csv` writes and :func:`snap_figure` draws. Chosen from the
#: differences measured between three ``make paper`` runs (OpenBLAS Haswell, the CPU's own kernel, the committed
#: files): the expected count of CSV numbers that a regeneration on another kernel changes (the sum over numbers
#: of difference / rounding step) is 0.6 at 8 digits, 0.06 at 7 and 0.006 at 6, Fig. 3b's error series aside
#: (absolute steps: :data:`errbudget.report.paper.FIG3B_STEP`). 6 is also what the reports' tables show
#: (``%.6g``), and far below a pixel.
DIGITS = 6


def _one_line(text):
    return " ".join(str(text).split())


@dataclass(frozen=True)
class Provenance:
    """Which code made a file, and how.

    Attributes
    ----------
    version : str
        errbudget's version.
    commit : str or None
        Last git commit of the code (40 hex digits), None outside a git checkout.
    dirty : bool
        The code has uncommitted changes (only meaningful with a commit).
    command : str
        The command line or call that made the file (one line).
    """

    version: str
    commit: str | None
    dirty: bool
    command: str

    @property
    def code(self):
        """``errbudget <version>, code commit <sha>[ with uncommitted changes]`` (str)."""
        if self.commit is None:
            where = "not from a git checkout"
        else:
            where = f"code commit {self.commit}" + (" with uncommitted changes" if self.dirty else "")
        return f"errbudget {self.version}, {where}"

    def lines(self):
        """The provenance as text lines, without comment marks.

        Returns
        -------
        list of str
            ``made by errbudget ...`` and ``command: ...``.
        """
        return [f"made by {self.code}", f"command: {self.command}"]

    def comment_lines(self):
        """The provenance as ``#`` lines (CSV, text files), newline-terminated.

        Returns
        -------
        str
        """
        return "".join(f"# {x}\n" for x in self.lines())

    def markdown_comment(self):
        """The provenance as one HTML comment line (Markdown and HTML files), newline-terminated.

        The text is HTML-escaped by ``markupsafe.escape`` (Jinja2's autoescape): ``<``,
        ``>``, ``&``, ``"`` and ``'`` become character references. An HTML comment ends only
        at ``-->`` or ``--!>`` and cannot nest (``<!--``), each of which needs a ``<`` or a
        ``>``: with none left, a command or path holding them cannot close the comment early
        (HTML Standard, "Comments": ``--`` alone is allowed inside, so ``--out`` stays as it
        is). The command is one line (:func:`provenance`), so the comment is one line too.

        Returns
        -------
        str
        """
        from markupsafe import escape

        return f"<!-- {escape('; '.join(self.lines()))} -->\n"

    def png_metadata(self, title=None):
        """PNG text metadata for :meth:`matplotlib.figure.Figure.savefig`.

        Parameters
        ----------
        title : str, optional
            The figure's title.

        Returns
        -------
        dict
            ``Software`` (version and commit), ``Description`` (the command) and
            ``Title`` when given.
        """
        meta = {"Software": self.code, "Description": f"command: {self.command}"}
        if title:
            meta["Title"] = _one_line(title)
        return meta


def code_commit(root=None):
    """The last git commit of the code and whether it has uncommitted changes; never fails.

    Parameters
    ----------
    root : path-like, optional
        Repository root (default: the directory above the installed package).

    Returns
    -------
    commit : str or None
        ``git log -1 --format=%H -- errbudget pyproject.toml``; None outside a git
        checkout, without git, or when the package is not tracked there.
    dirty : bool
        ``git status --porcelain -- errbudget pyproject.toml`` lists something.
    """
    root = Path(__file__).resolve().parents[2] if root is None else Path(root)

    def git(*args):
        out = subprocess.run(["git", "-C", str(root), *args, "--", *_CODE_PATHS], capture_output=True, text=True,
                             timeout=30, check=False)
        return out.stdout.strip() if out.returncode == 0 else None

    try:
        sha = git("log", "-1", "--format=%H")
        if not sha:
            return None, False
        status = git("status", "--porcelain")
        return sha, bool(status)
    except Exception:  # noqa: BLE001 - provenance never makes a report fail
        return None, False


def provenance(command):
    """The provenance of a file made now by ``command``.

    Parameters
    ----------
    command : str
        The command line (``errbudget paper all``) or a description of the Python call.

    Returns
    -------
    Provenance
    """
    from .._version import __version__

    commit, dirty = code_commit()
    return Provenance(__version__, commit, dirty, _one_line(command))


def _prov(prov):
    if not isinstance(prov, Provenance):
        raise InputTypeError("prov", f"expected a Provenance, got {type(prov).__name__}")
    return prov


def check_outputs(out_dir, names, overwrite=False, name="out_dir"):
    """Refuse, before the work that would fill them, outputs that exist already.

    Called by every ``write_*`` of :mod:`errbudget.report` before it writes its first
    file (so that a refused call writes none), and by ``errbudget paper`` before it
    runs the experiment (no hour-long run is wasted on a refusal).

    Parameters
    ----------
    out_dir : path-like
        The directory of the files.
    names : iterable of str
        The file names that would be written there.
    overwrite : bool
        Allow replacing existing files.
    name : str
        The parameter or option named in the message.

    Returns
    -------
    list of Path
        ``out_dir / n`` for each name, in order.

    Raises
    ------
    ValueError
        ``out_dir`` exists and is not a directory, or (unless ``overwrite``) some of
        the files exist; the message names them.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(name, f"{str(out)!r} exists and is not a directory")
    paths = [out / n for n in names]
    for p in paths:
        if p.is_dir():
            raise InputError(name, f"{str(p)!r} is a directory")
    if not overwrite:
        there = [p.name for p in paths if p.exists() or p.is_symlink()]
        if there:
            shown = ", ".join(there[:6]) + (f" and {len(there) - 6} more" if len(there) > 6 else "")
            raise InputError(name, f"{str(out)!r} already holds {shown} (overwrite with --force, or "
                             "overwrite=True)")
    return paths


def rounded(x, digits=DIGITS, step=None):
    """Numbers rounded to ``digits`` significant digits: the values :func:`write_csv` writes.

    Each number is rounded in decimal (its text ``%.{digits-1}e`` read back), so the
    result is a function of the number alone, and ``-0.0`` becomes ``0.0``.

    Parameters
    ----------
    x : array_like
    digits : int
        Significant digits, 1 to 17.
    step : float, optional
        First round to a multiple of this absolute step (in the unit of ``x``): for a
        quantity whose precision is absolute, as an error ``omega_hat - omega`` whose low
        digits are ``omega_hat``'s rounding whatever its own size.

    Returns
    -------
    ndarray of float
        Shape of ``x``.
    """
    x = np.array(x, dtype=float)
    if step is not None:
        x = np.round(x / step) * step
    out = np.array([float(f"{v:.{digits - 1}e}") for v in x.ravel()]).reshape(x.shape)
    return out + 0.0  # no negative zero


def write_csv(path, columns, names, prov, overwrite=False, digits=DIGITS, steps=None):
    """Write columns of numbers as CSV with the provenance as leading ``#`` lines.

    Every number is written to ``digits`` significant digits (:func:`rounded`; see the
    module docstring for why). Written atomically (:func:`errbudget._io.atomic_write`:
    a temporary file in the same directory, renamed over ``path`` when complete).

    Parameters
    ----------
    path : path-like
    columns : sequence of array_like, each shape (n,)
        The columns (same length).
    names : sequence of str
        Column names (with units), written as the last ``#`` line.
    prov : Provenance
    overwrite : bool
        Replace an existing file (else it is refused with a ValueError).
    digits : int
        Significant digits (default :data:`DIGITS`).
    steps : sequence of (float or None), optional
        Per column, an absolute step to round to first (:func:`rounded`), or None.

    Returns
    -------
    Path
    """
    path = Path(path)
    steps = [None] * len(columns) if steps is None else list(steps)
    data = np.column_stack([rounded(c, digits, q) for c, q in zip(columns, steps, strict=True)])
    head = _prov(prov).comment_lines()
    with atomic_write(path, "w", overwrite, "path") as f:
        f.write(head)
        np.savetxt(f, data, fmt=f"%.{digits - 1}e", delimiter=",", header=",".join(names), comments="# ")
    return path


def snap_figure(fig, digits=DIGITS):
    """Round the data a figure draws to ``digits`` significant digits (:func:`rounded`), in place.

    Lines, collections (error bars, shaded bands, markers), rectangles and polygons,
    text positions and the axes' limits: last-bit differences of the data (another BLAS
    kernel) then draw the same pixels. Artists of other kinds, and data that are not
    numbers, are left as they are.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    digits : int

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon, Rectangle

    def r(v):
        return rounded(v, digits)

    for ax in fig.axes:
        for line in ax.lines:
            try:
                line.set_data(r(line.get_xdata()), r(line.get_ydata()))
            except (TypeError, ValueError):
                pass
        for c in ax.collections:
            try:
                if isinstance(c, LineCollection):
                    c.set_segments([r(s) for s in c.get_segments()])
                else:
                    for path in c.get_paths():
                        if not path.vertices.flags.writeable:
                            continue
                        path.vertices[...] = r(path.vertices)
                off = c.get_offsets()
                if np.size(off):
                    c.set_offsets(r(off))
            except (TypeError, ValueError, AttributeError):
                pass
        for patch in ax.patches:
            if isinstance(patch, Rectangle):
                x, y = r(patch.get_xy())
                patch.set_bounds(x, y, *r([patch.get_width(), patch.get_height()]))
            elif isinstance(patch, Polygon):
                patch.set_xy(r(patch.get_xy()))
        for t in ax.texts:
            try:
                t.set_position(tuple(r(t.get_position())))
            except (TypeError, ValueError):
                pass
        ax.set_xlim(*r(ax.get_xlim()))
        ax.set_ylim(*r(ax.get_ylim()))
    return fig


def write_text(path, text, prov, comment="# ", overwrite=False):
    """Write a text file whose first lines are the provenance as comments (atomically).

    Parameters
    ----------
    path : path-like
    text : str
        The body.
    prov : Provenance
    comment : str
        Comment mark of the provenance lines.
    overwrite : bool
        Replace an existing file (else it is refused with a ValueError).

    Returns
    -------
    Path
    """
    path = Path(path)
    head = "".join(f"{comment}{x}\n" for x in _prov(prov).lines())
    _io_write_text(path, head + text, overwrite, "path")
    return path


def write_markdown(path, text, prov, overwrite=False):
    """Write Markdown with the provenance as an HTML comment on the first line (atomically).

    Parameters
    ----------
    path : path-like
    text : str
    prov : Provenance
    overwrite : bool
        Replace an existing file (else it is refused with a ValueError).

    Returns
    -------
    Path
    """
    path = Path(path)
    _io_write_text(path, _prov(prov).markdown_comment() + text, overwrite, "path")
    return path


#: dots per inch of the PNG files (:func:`save_png`)
PNG_DPI = 120


def save_png(fig, path, prov, dpi=PNG_DPI, overwrite=False):
    """Save a :class:`matplotlib.figure.Figure` as PNG with the provenance in its metadata (atomically).

    The title metadata is the first axes' title (or the figure's suptitle). The figure's
    data are rounded first (:func:`snap_figure`, in place). The PNG is rendered into the
    temporary file of :func:`errbudget._io.atomic_write`, renamed over ``path`` when
    complete.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path-like
    prov : Provenance
    dpi : int
    overwrite : bool
        Replace an existing file (else it is refused with a ValueError).

    Returns
    -------
    Path
    """
    path = Path(path)
    title = fig.get_suptitle()
    if not title and fig.axes:
        title = fig.axes[0].get_title()
    meta = _prov(prov).png_metadata(title)
    snap_figure(fig)
    with atomic_write(path, "wb", overwrite, "path") as fh:
        fig.savefig(fh, dpi=dpi, format="png", metadata=meta)
    return path
