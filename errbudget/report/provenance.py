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
Markdown and text files. CSV and text files carry it as leading ``# `` lines (the
column names are the last ``# `` line, so ``numpy.loadtxt`` reads the numbers
directly), Markdown as an HTML comment on its first line, PNG in its text metadata
(``Software``, ``Description``, ``Title``).
"""
from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Provenance", "code_commit", "provenance", "save_png", "write_csv", "write_markdown", "write_text"]

#: the paths whose last commit identifies the code (relative to the repository root)
_CODE_PATHS = ("errbudget", "pyproject.toml")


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
        """The provenance as ``# `` lines (CSV, text files), newline-terminated.

        Returns
        -------
        str
        """
        return "".join(f"# {x}\n" for x in self.lines())

    def markdown_comment(self):
        """The provenance as one HTML comment line (Markdown), newline-terminated.

        Returns
        -------
        str
        """
        return "<!-- " + "; ".join(self.lines()).replace("-->", "- ->") + " -->\n"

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
        raise TypeError(f"prov: expected a Provenance, got {type(prov).__name__}")
    return prov


def write_csv(path, columns, names, prov):
    """Write columns of numbers as CSV with the provenance as leading ``# `` lines.

    Parameters
    ----------
    path : path-like
    columns : sequence of array_like, each shape (n,)
        The columns (same length).
    names : sequence of str
        Column names (with units), written as the last ``# `` line.
    prov : Provenance

    Returns
    -------
    Path
    """
    path = Path(path)
    data = np.column_stack([np.asarray(c, float) for c in columns])
    with open(path, "w", newline="\n") as f:
        f.write(_prov(prov).comment_lines())
        np.savetxt(f, data, delimiter=",", header=",".join(names), comments="# ")
    return path


def write_text(path, text, prov, comment="# "):
    """Write a text file whose first lines are the provenance as comments.

    Parameters
    ----------
    path : path-like
    text : str
        The body.
    prov : Provenance
    comment : str
        Comment mark of the provenance lines.

    Returns
    -------
    Path
    """
    path = Path(path)
    head = "".join(f"{comment}{x}\n" for x in _prov(prov).lines())
    with open(path, "w", newline="\n") as f:
        f.write(head + text)
    return path


def write_markdown(path, text, prov):
    """Write Markdown with the provenance as an HTML comment on the first line.

    Parameters
    ----------
    path : path-like
    text : str
    prov : Provenance

    Returns
    -------
    Path
    """
    path = Path(path)
    with open(path, "w", newline="\n") as f:
        f.write(_prov(prov).markdown_comment() + text)
    return path


def save_png(fig, path, prov, dpi=120):
    """Save a :class:`matplotlib.figure.Figure` as PNG with the provenance in its metadata.

    The title metadata is the first axes' title (or the figure's suptitle).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path-like
    prov : Provenance
    dpi : int

    Returns
    -------
    Path
    """
    path = Path(path)
    title = fig.get_suptitle()
    if not title and fig.axes:
        title = fig.axes[0].get_title()
    fig.savefig(path, dpi=dpi, format="png", metadata=_prov(prov).png_metadata(title))
    return path
