"""Reading a configuration file: a regular file of bounded size, in UTF-8, an error naming where it is not."""
from __future__ import annotations

import os
import re
import stat
from pathlib import Path
from ..errors import InputError, InputTypeError

__all__ = ["MAX_FILE_BYTES", "as_path", "read_text"]

#: the largest configuration or ``[array] file`` read, bytes (64 MiB)
MAX_FILE_BYTES = 64 << 20


def as_path(value, name):
    """A path argument (str or os.PathLike of str) as a Path.

    Parameters
    ----------
    value : str or os.PathLike
    name : str
        The parameter named in the error.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    TypeError
        Naming ``name``, for anything else (bytes, a number, None...).
    """
    if not isinstance(value, (str, os.PathLike)) or isinstance(os.fspath(value), bytes):
        raise InputTypeError(name, f"expected a file path (str or os.PathLike), got {type(value).__name__} "
                             f"{value!r:.60}")
    return Path(value)


def read_text(path, label):
    """The text of a configuration file: a regular file of at most MAX_FILE_BYTES, in UTF-8.

    Checked with ``os.stat`` before it is opened (a FIFO would block the open, a device
    such as /dev/zero never ends), opened non-blocking and checked again on the open file.

    Parameters
    ----------
    path : pathlib.Path
    label : str
        Names the file in errors (``config 'run.toml'``).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        Naming ``label``: not readable, not a regular file, larger than
        :data:`MAX_FILE_BYTES`, not UTF-8 (its line, section and key).
    """
    try:
        st = os.stat(path)
        _check_regular(st, path, label)
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        try:
            _check_regular(os.fstat(fd), path, label)  # the file opened is the file checked
            with os.fdopen(fd, "rb") as fh:
                fd = None
                raw = fh.read(MAX_FILE_BYTES + 1)
        finally:
            if fd is not None:
                os.close(fd)
    except OSError as exc:
        raise InputError(label, f"cannot read it ({exc.strerror or exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(label, f"larger than the limit of {MAX_FILE_BYTES} bytes (64 MiB)")
    return _decode(raw, label)


def _check_regular(st, path, label):
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode) else
                "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else
                "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise InputError(label, f"expected a regular file, got {kind}")
    if st.st_size > MAX_FILE_BYTES:
        raise InputError(label, f"{st.st_size} bytes, larger than the limit of {MAX_FILE_BYTES} bytes (64 MiB)")


_HEADER = re.compile(r"^\s*\[+\s*([^\]]*?)\s*\]+")
_KEY = re.compile(r"^\s*([A-Za-z0-9_.\-\"' ]+?)\s*=")


def _decode(raw, label):
    """UTF-8 text of ``raw``; an error names the file and, for a bad byte, its line, section and key."""
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise InputError(label, "not UTF-8 text (it starts with a UTF-16 byte-order mark); save it as UTF-8")
    if b"\x00" in raw:
        line = raw[:raw.index(b"\x00")].count(b"\n") + 1
        raise InputError(label, f"not UTF-8 text (NUL bytes from line {line}: UTF-16 or binary?); save it as UTF-8")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[:exc.start].decode("utf-8", errors="replace").split("\n")
        section = None
        for ln in before:
            m = _HEADER.match(ln)
            if m:
                section = m.group(1)
        m = _KEY.match(before[-1])
        where = (f", in [{section}]" if section is not None else ", before any section") \
            + (f" {m.group(1).strip()}" if m else "")
        raise InputError(label, f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at line {len(before)}, column "
                         f"{len(before[-1]) + 1}{where}); save it as UTF-8") from None
