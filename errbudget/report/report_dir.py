"""The directory of an error-budget report: its marker file and what may replace it.

:func:`errbudget.report.assessment.write_report` writes a report into a directory of its
own, with the marker :data:`REPORT_MARKER` listing the files it wrote; ``force`` replaces
only such a directory, and only while it holds nothing else (:func:`check_report_dir`).
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from ..errors import InputError

__all__ = ["REPORT_MARKER", "check_report_dir", "report_marker"]

#: the marker file of a report directory, written last into it by
#: :func:`errbudget.report.assessment.write_report`: JSON naming the errbudget that wrote it and every file it
#: wrote there. ``force`` replaces a directory only while it holds the marker and
#: no other file than those it lists (:func:`check_report_dir`).
REPORT_MARKER = ".errbudget-report"
#: the largest marker read (bytes): one lists about ten names
_MARKER_MAX = 1 << 16


def report_marker(out):
    """The files a report directory's marker (:data:`REPORT_MARKER`) says errbudget wrote there.

    Parameters
    ----------
    out : str or os.PathLike
        The directory.

    Returns
    -------
    list of str or None
        The file names the marker lists; None when there is no marker, or it is not a
        regular file (a link, a directory), larger than 64 KiB, or not a marker
        (JSON with ``"errbudget": "report"`` and a list ``files`` of plain file names).
    """
    import stat

    p = Path(out) / REPORT_MARKER
    try:
        st = os.lstat(p)
        if not stat.S_ISREG(st.st_mode) or st.st_size > _MARKER_MAX:
            return None
        doc = json.loads(p.read_bytes()[:_MARKER_MAX])
    except (OSError, ValueError):
        return None
    files = doc.get("files") if isinstance(doc, dict) and doc.get("errbudget") == "report" else None
    if not isinstance(files, list) or not all(isinstance(f, str) and f not in ("", ".", "..", REPORT_MARKER)
                                              and "/" not in f and "\0" not in f for f in files):
        return None
    return files


def _foreign_entries(out, entries):
    """The entries of ``out`` that errbudget did not write there: all of them without a marker; else those the
    marker does not list, and any listed name that is not a regular file (a link, a directory)."""
    import stat

    listed = report_marker(out)
    if listed is None:
        return entries
    allowed = set(listed) | {REPORT_MARKER}
    foreign = []
    for e in entries:
        try:
            regular = stat.S_ISREG(os.lstat(Path(out) / e).st_mode)
        except OSError:  # gone meanwhile: nothing to delete
            continue
        if e not in allowed or not regular:
            foreign.append(e)
    return foreign


def _names(entries, out, n=8):
    shown = [e + ("/" if (Path(out) / e).is_dir() and not (Path(out) / e).is_symlink() else "") for e in entries[:n]]
    return ", ".join(repr(e) for e in shown) + (f" and {len(entries) - n} more" if len(entries) > n else "")


def check_report_dir(out, force, name="out"):
    """Refuse a report directory that cannot be written, or must not be replaced, before the work.

    What may be replaced: an empty directory, or, with ``force``, a previous report: a
    directory holding the marker :data:`REPORT_MARKER` that
    :func:`errbudget.report.assessment.write_report` writes
    and no file but those it lists (regular files, not links or directories). Any other
    content is refused, ``force`` or not, so that no file errbudget did not write is
    ever deleted. The current directory and its parents are refused: replaced, they
    would leave every shell inside a deleted directory.

    Parameters
    ----------
    out : str or os.PathLike
    force : bool
        Accept a previous report (it will be replaced whole).
    name : str
        The parameter's name in messages.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        A file at ``out``; ``out`` is the current directory or one of its parents; a
        non-empty directory without ``force``; with ``force``, a directory holding files
        errbudget did not write (the message lists them); a place where no directory can
        be made (tried: a temporary directory made and removed in the nearest existing
        parent).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(name, f"{out} is a file, not a directory")
    here, target = Path.cwd().resolve(), out.resolve()
    if target == here or target in here.parents:
        raise InputError(name, f"{str(out)!r} is the current directory or one of its parents; the report is "
                         "written into a directory of its own, replaced whole (give a new one, e.g. "
                         "errbudget-report)")
    if out.is_dir():
        entries = sorted(os.listdir(out))
        if entries and not force:
            raise InputError(name, f"{out} exists and is not empty (refused; --force replaces a previous report)")
        foreign = _foreign_entries(out, entries) if entries else []
        if foreign:
            why = ("it has no errbudget report marker " + REPORT_MARKER if report_marker(out) is None
                   else f"its marker {REPORT_MARKER} does not list them as errbudget's")
            raise InputError(name, f"{out} holds files errbudget did not write: {_names(foreign, out)} ({why}); "
                             "--force replaces only a previous report, so this directory is left as it is (give "
                             "another directory, or move these files)")
    probe = target.parent
    while not probe.exists():
        probe = probe.parent
    try:  # a real try (permission bits say nothing to root, nor about a read-only or virtual file system)
        os.rmdir(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".probe", dir=probe))
    except OSError as exc:
        raise InputError(name, f"{out} cannot be written ({exc.strerror or exc} in {probe})") from None
    return out
