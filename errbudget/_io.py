"""Writing files so that a result is never lost: a temporary file and a rename.

Every file errbudget writes (run results, reports, figures, configs) goes through
:func:`atomic_write`: the bytes go to a temporary file in the target's directory
(``.<name>.<random>.part``), are flushed to disk, and the file is renamed over the
target with :func:`os.replace` (atomic on POSIX and Windows). An interrupt or an
error at any moment leaves either the previous file or the new one, whole, and no
temporary file: the clean-up and the rename run with SIGINT held back, so a Ctrl-C
cannot land between them (SIGINT is recorded there and delivered after).

A Ctrl-C can also land where Python drops exceptions (a weakref callback, a ``__del__``:
"Exception ignored in ..."), and a long run would then go on as if nothing had been pressed.
:func:`sticky_sigint` (installed by the command line) records the interrupt as well as raising
it, and :func:`check_interrupt`, called between the chunks of a run, raises it again there.

An existing target is refused unless ``overwrite=True`` (``--force`` on the
command line), before anything is computed where the caller checks it early with
:func:`check_writable`.
"""
from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import threading
from pathlib import Path

__all__ = ["atomic_dir", "atomic_path", "atomic_write", "check_interrupt", "check_writable", "sticky_sigint",
           "write_bytes", "write_text"]

_PENDING = [False]  # a Ctrl-C received by sticky_sigint's handler (and maybe swallowed where it landed)


def _sticky_handler(signum, frame):
    _PENDING[0] = True
    raise KeyboardInterrupt


def sticky_sigint():
    """Make SIGINT sticky for this process: its handler records it and raises KeyboardInterrupt.

    Installed only over Python's default handler, in the main thread (a handler the
    caller chose, or an ignored SIGINT, stays); clears a recorded interrupt.
    """
    _PENDING[0] = False
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _sticky_handler)


def check_interrupt():
    """Raise KeyboardInterrupt if a sticky SIGINT was received (see :func:`sticky_sigint`)."""
    if _PENDING[0]:
        raise KeyboardInterrupt


@contextlib.contextmanager
def _sigint_held():
    """SIGINT held back for the duration and delivered when it ends (main thread only).

    The Python-level handler is swapped for one that only records the signal (not
    ``pthread_sigmask``: the kernel would hand a process-directed SIGINT to another
    thread, whose C handler still trips the main thread's KeyboardInterrupt).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []
    old = signal.signal(signal.SIGINT, lambda signum, frame: got.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if got:
            if callable(old):
                old(signal.SIGINT, None)  # default_int_handler: KeyboardInterrupt, now
            elif old == signal.SIG_DFL:
                os.kill(os.getpid(), signal.SIGINT)


#: bytes the temporary file's name adds to the target's: ``.<name>.<8 random>.part`` (:func:`atomic_path`)
_PART_EXTRA = len("." + "." + "x" * 8 + ".part")


def _nearest_existing(path):
    """The nearest ancestor of ``path`` (absolute) that exists, and the components below it, top first."""
    path = Path(os.path.abspath(path))
    below = []
    cur = path
    while not os.path.lexists(cur) and cur.parent != cur:
        below.append(cur.name)
        cur = cur.parent
    return cur, below[::-1]


def _limit(directory, key, default):
    try:
        return int(os.pathconf(directory, key))
    except (OSError, ValueError):
        return default


def check_writable(path, overwrite=False, name="path"):
    """Refuse an output path before the work that would fill it.

    Parameters
    ----------
    path : str or path-like
    overwrite : bool
        Allow replacing an existing file.
    name : str
        The parameter or option named in the message.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    TypeError
        ``path`` is not a str or path-like.
    ValueError
        ``path`` exists and ``overwrite`` is false, or it is a directory, or its
        parent is not a directory; it holds a NUL byte; a component of it (the file's
        name with the temporary file's ``.<name>.<random>.part`` around it) is longer
        than its file system takes, or the whole path is; or its nearest existing
        directory does not take a new file (no permission, a read-only or pseudo file
        system such as ``/proc``: a file is created there and removed to find out).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a path (str or os.PathLike), got {type(path).__name__} {path!r:.60}")
    text = os.fspath(path)
    if not isinstance(text, str):
        raise TypeError(f"{name}: expected a str path, got {type(text).__name__} {text!r:.60}")
    if "\x00" in text:
        raise ValueError(f"{name}: {text!r:.80} holds a NUL byte, which no file name can")
    path = Path(text)
    if path.name:  # lengths first: stat() of an over-long name is itself an error
        base, below = _nearest_existing(path)
        name_max = _limit(base, "PC_NAME_MAX", 255)
        for i, part in enumerate(below):
            n = len(os.fsencode(part)) + (_PART_EXTRA if i == len(below) - 1 else 0)
            if n > name_max:
                what = (f"the file name {part[:40]!r}... is {n - _PART_EXTRA} bytes long; with the temporary "
                        f"file's {_PART_EXTRA} more" if i == len(below) - 1 else f"the directory name "
                        f"{part[:40]!r}... is {n} bytes long;")
                raise ValueError(f"{name}: {what} it exceeds the {name_max} bytes a name can have in "
                                 f"{str(base)!r}")
        full = len(os.fsencode(os.path.abspath(text))) + _PART_EXTRA
        path_max = _limit(base, "PC_PATH_MAX", 4096)
        if full >= path_max:
            raise ValueError(f"{name}: the path is {full - _PART_EXTRA} bytes long (with the temporary file's "
                             f"{_PART_EXTRA} more, {full}); its file system takes fewer than {path_max}")
    if path.is_dir():
        raise ValueError(f"{name}: {str(path)!r} is a directory")
    if path.exists() or path.is_symlink():
        if not overwrite:
            raise ValueError(f"{name}: {str(path)!r} exists (overwrite it with --force, or overwrite=True)")
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        raise ValueError(f"{name}: {str(parent)!r} is not a directory")
    base, _ = _nearest_existing(path.parent)
    if not base.is_dir():
        raise ValueError(f"{name}: {str(base)!r} is not a directory")
    try:  # the one reliable test (root passes every permission check; /proc refuses any new file)
        with _sigint_held():
            fd, probe = tempfile.mkstemp(prefix=".errbudget-check.", suffix=".part", dir=base)
            os.close(fd)
            os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{name}: cannot create a file in {str(base)!r} ({exc.strerror or exc})") from None
    return path


@contextlib.contextmanager
def atomic_write(path, mode="wb", overwrite=False, name="path"):
    """A file object whose contents replace ``path`` only when the block completes.

    Parameters
    ----------
    path : str or path-like
        The target (its directory is created if missing).
    mode : {'wb', 'w'}
        Binary, or text (UTF-8, ``\\n`` line ends).
    overwrite : bool
        Allow replacing an existing file (checked again at the rename).
    name : str
        The parameter or option named in an error.

    Yields
    ------
    file object
        Open on the temporary file.

    Raises
    ------
    ValueError
        See :func:`check_writable`.
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"mode: expected 'wb' or 'w', got {mode!r}")
    with atomic_path(path, overwrite, name) as tmp:
        with (open(tmp, mode) if mode == "wb" else open(tmp, mode, encoding="utf-8", newline="\n")) as fh:
            yield fh


@contextlib.contextmanager
def atomic_path(path, overwrite=False, name="path"):
    """The path of a temporary file in ``path``'s directory, renamed over ``path`` when the block completes.

    The one mechanism of every file errbudget writes (:func:`atomic_write` opens it; a
    writer that opens files by name, such as HDF5, takes the path itself): the temporary
    file ``.<name>.<random>.part`` is flushed to disk (fsync) and renamed with SIGINT held
    back; an error or an interrupt at any moment removes it and leaves ``path`` as it was.

    Parameters
    ----------
    path : path-like
    overwrite : bool
        Replace an existing file (else it is refused, before and at the rename).
    name : str
        The parameter's name in error messages.

    Yields
    ------
    str
        The temporary file's path (created empty).

    Raises
    ------
    ValueError
        See :func:`check_writable`; or ``path`` appeared during the write without ``overwrite``.
    """
    path = check_writable(path, overwrite, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    done = False
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        with _sigint_held():
            if not overwrite and (path.exists() or path.is_symlink()):
                raise ValueError(f"{name}: {str(path)!r} appeared while it was being written; not replaced")
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, path)
            done = True
    finally:
        if not done:
            with _sigint_held():
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)


@contextlib.contextmanager
def atomic_dir(path):
    """A temporary directory beside ``path``, put in its place when the block completes (whole or not at all).

    For results that are directories (a report, a Zarr store): the block fills the
    temporary ``.<name>.<random>.part`` directory; on success an existing ``path`` is moved
    aside, the new one renamed into place (with SIGINT held back) and the old one removed;
    an error or an interrupt removes the temporary directory and leaves ``path`` as it was.
    The caller decides beforehand whether ``path`` may be replaced.

    ``path`` is made absolute first (``os.path.abspath``: ``.`` and ``..`` resolved, links
    kept), so the temporary names and the directory they are made in are those of the
    directory named, whatever its spelling (``.`` used to give ``..<random>.part`` inside
    it). The file system's root cannot be replaced (a ValueError); the current directory
    or one of its parents can only be refused beforehand by the caller (renamed, a shell
    inside it would be left in a deleted directory; :func:`os.replace` of the current
    directory itself fails on most systems).

    Parameters
    ----------
    path : path-like

    Yields
    ------
    pathlib.Path
        The temporary directory (made with mode 0755 & ~umask).

    Raises
    ------
    ValueError
        ``path`` is the root directory.
    """
    import shutil

    path = Path(os.path.abspath(path))
    if path.parent == path:
        raise ValueError(f"path: {str(path)!r} is the root directory; a directory result needs a name of its own")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent))
    done = False
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        with _sigint_held():
            old = None
            try:
                if path.exists() or path.is_symlink():
                    old = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".old", dir=path.parent))
                    os.replace(path, old / path.name)
                os.replace(tmp, path)
                done = True
            except BaseException:  # put the previous one back, and leave no empty .old directory
                if old is not None:
                    if os.path.lexists(old / path.name) and not os.path.lexists(path):
                        os.replace(old / path.name, path)
                    if not os.path.lexists(old / path.name):
                        os.rmdir(old)
                raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        if not done:
            shutil.rmtree(tmp, ignore_errors=True)


def _umask():
    """The process's umask (mkstemp creates 0600; a result file gets the usual 0666 & ~umask).

    Read from ``/proc/self/status`` where there is one: setting it to read it back
    (``os.umask``) would briefly give any other thread's new files mode 0666.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    m = os.umask(0o077)  # elsewhere: the briefest window, and a restrictive one
    os.umask(m)
    return m


def write_bytes(path, data, overwrite=False, name="path"):
    """Write ``data`` to ``path`` atomically (:func:`atomic_write`).

    Parameters
    ----------
    path : str or path-like
    data : bytes
    overwrite : bool
    name : str
        The parameter or option named in an error.

    Returns
    -------
    pathlib.Path
    """
    with atomic_write(path, "wb", overwrite, name) as fh:
        fh.write(data)
    return Path(path)


def write_text(path, text, overwrite=False, name="path"):
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`atomic_write`).

    Parameters
    ----------
    path : str or path-like
    text : str
    overwrite : bool
    name : str
        The parameter or option named in an error.

    Returns
    -------
    pathlib.Path
    """
    return write_bytes(path, text.encode("utf-8"), overwrite, name)  # as mode 'w': UTF-8, no newline translation
