"""Writing files so that a result is never lost: a temporary file and a rename.

Every file errbudget writes (run results, reports, figures, configs) goes through
:func:`atomic_write`: the bytes go to a temporary file in the target's directory
(``.<name>.<random>.part``), are flushed to disk, and the file is renamed over the
target with :func:`os.replace` (atomic on POSIX and Windows). An interrupt or an
error at any moment leaves either the previous file or the new one, whole, and no
temporary file: the creation of the temporary file, the rename and the clean-up run
with the signals of :data:`HANDLED_SIGNALS` (SIGINT, SIGTERM, SIGHUP) held back, so an
interrupt cannot land between them (it is recorded there and delivered after).

The command line makes those three signals interrupts (:func:`sticky_signals`): each
raises :class:`Interrupted` (a KeyboardInterrupt carrying the signal's number), so
SIGTERM and SIGHUP unwind and clean up like Ctrl-C instead of ending the process on
the spot. The handler also records the signal: one that lands where Python drops
exceptions (a weakref callback, a ``__del__``: "Exception ignored in ...") is raised
again by :func:`check_interrupt`, called between the chunks of a run. Each rename is
recorded, with the signals held, in :func:`committed`: the command line compares it
with a command's outputs to tell "interrupted before the output was complete" from
"after" (its exit statuses: :mod:`errbudget.cli`).

An existing target is refused unless ``overwrite=True`` (``--force`` on the
command line), before anything is computed where the caller checks it early with
:func:`check_writable`.

:func:`replace_text` is the light form for the many small files that are only a cache of
work done (the parts of a sweep): the same rename, without the checks, the flush to disk
or the signals held (a part lost to a crash is computed again).
"""
from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import threading
from pathlib import Path
from .errors import InputError, InputTypeError

__all__ = ["HANDLED_SIGNALS", "Interrupted", "atomic_dir", "atomic_path", "atomic_write", "check_interrupt",
           "check_writable", "committed", "held", "hold_signals", "ignore_signals", "received", "release_signals",
           "replace_text", "restore_signals", "signal_name", "signals_held", "sticky_signals", "sticky_sigint",
           "write_bytes", "write_text"]

_HANDLED = ("SIGINT", "SIGTERM", "SIGHUP")
#: the signals that stop a command of errbudget's command line like Ctrl-C (those the platform has)
HANDLED_SIGNALS = tuple(getattr(signal, n) for n in _HANDLED if hasattr(signal, n))

_PENDING = [False]  # the first signal received by the sticky handler (its number; False: none), maybe swallowed
_COMMITTED = []  # absolute paths renamed into place by atomic_path / atomic_dir (see committed())
_HOLD = [0, []]  # depth of signals_held, and the signals the sticky handler received while held


class Interrupted(KeyboardInterrupt):
    """A signal of :data:`HANDLED_SIGNALS` received: KeyboardInterrupt, with the signal's number.

    Parameters
    ----------
    signum : int
        The signal (``signal.SIGINT``, ``SIGTERM`` or ``SIGHUP``).

    Attributes
    ----------
    signum : int
    """

    def __init__(self, signum=signal.SIGINT):
        self.signum = int(signum)
        super().__init__(self.signum)  # args: the number (pickles back)

    def __str__(self):
        return signal_name(self.signum)


def signal_name(signum):
    """``'SIGTERM'`` for ``signal.SIGTERM`` (the number as text for a signal without a name).

    Parameters
    ----------
    signum : int

    Returns
    -------
    str
    """
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def _sticky_handler(signum, frame):
    """Record the signal; raise :class:`Interrupted` unless signals are held (:func:`signals_held`), where it is
    raised when the hold ends."""
    if not _PENDING[0]:
        _PENDING[0] = int(signum)
    if _HOLD[0]:
        _HOLD[1].append(int(signum))
        return
    raise Interrupted(signum)


def _default_of(sig):
    """The handler Python leaves for ``sig`` when no-one chose one: default_int_handler for SIGINT, else SIG_DFL."""
    return signal.default_int_handler if sig == signal.SIGINT else signal.SIG_DFL


def sticky_signals(hold=False, saved=None):
    """Make SIGINT, SIGTERM and SIGHUP sticky: their handler records the signal and raises :class:`Interrupted`.

    Installed by the command line, in the main thread only, and only over Python's
    default for the signal (``default_int_handler`` for SIGINT, ``SIG_DFL`` for the
    others): a handler the caller chose, or an ignored signal (``nohup``'s SIGHUP),
    stays. Clears a recorded interrupt and the record of :func:`committed`.

    Parameters
    ----------
    hold : bool
        Start held (:func:`hold_signals`, set before the first handler is installed):
        a signal is only recorded until :func:`release_signals`.
    saved : dict, optional
        Filled (and returned) as the handlers are replaced.

    Returns
    -------
    dict
        ``{signal: previous handler}`` of those replaced (:func:`restore_signals` puts them back).
    """
    _PENDING[0] = False
    del _COMMITTED[:]
    del _HOLD[1][:]
    _HOLD[0] = 1 if hold else 0
    saved = {} if saved is None else saved
    if threading.current_thread() is not threading.main_thread():
        return saved
    for sig in HANDLED_SIGNALS:
        old = signal.getsignal(sig)
        if old is _default_of(sig):
            saved[sig] = old
            signal.signal(sig, _sticky_handler)
    return saved


def sticky_sigint():
    """The former name of :func:`sticky_signals` (it now covers SIGTERM and SIGHUP too); returns nothing."""
    sticky_signals()


def restore_signals(saved):
    """Put back the handlers :func:`sticky_signals` replaced, end every hold and clear a recorded interrupt (it has
    been handled: the command line has turned it into its exit status).

    Parameters
    ----------
    saved : dict
        ``{signal: handler}`` as :func:`sticky_signals` returned it.
    """
    if threading.current_thread() is threading.main_thread():
        for sig, old in saved.items():
            signal.signal(sig, old)
    _HOLD[0] = 0
    del _HOLD[1][:]
    _PENDING[0] = False


def ignore_signals():
    """The sticky handlers replaced by SIG_IGN: the command line's last step once its exit status is decided (a
    process about to end). Python's finalization puts SIG_DFL back where it set a handler (but not over SIG_IGN):
    a signal in its last milliseconds would then kill the process, with a status that tells nothing of the output."""
    if threading.current_thread() is threading.main_thread():
        for sig in HANDLED_SIGNALS:
            if signal.getsignal(sig) is _sticky_handler:
                signal.signal(sig, signal.SIG_IGN)


def received():
    """The first signal the sticky handler received since :func:`sticky_signals` (its number), or None."""
    return _PENDING[0] or None


def check_interrupt():
    """Raise :class:`Interrupted` if a sticky signal was received (see :func:`sticky_signals`)."""
    if _PENDING[0]:
        raise Interrupted(_PENDING[0])


def committed():
    """The files and directories renamed into place since :func:`sticky_signals`, as absolute paths, in order.

    Recorded with the rename, while the signals are held (:func:`signals_held`): a
    path is in this list if and only if its new contents are in place, whatever
    moment an interrupt came at. The command line compares it with the outputs a
    command declared to tell an interrupt after the output was complete from one
    before.
    """
    return list(_COMMITTED)


def _record_commit(path):
    _COMMITTED.append(os.path.abspath(path))


@contextlib.contextmanager
def signals_held(signals=None):
    """Signals (default: :data:`HANDLED_SIGNALS`) held back for the duration and delivered when it ends (main
    thread only).

    Where the sticky handler is installed (:func:`sticky_signals`, the command line) it
    only records a signal while a hold is open, and the end of the outermost hold raises
    :class:`Interrupted` for the first one recorded: no handler is swapped, so no
    moment exists where a signal escapes the hold. Elsewhere the Python-level handler is
    swapped for one that records (not ``pthread_sigmask``: the kernel would hand a
    process-directed signal to another thread, whose C handler still trips the main
    thread's handler) and the first signal is delivered to the previous handler when
    the block ends: a Python handler is called (``default_int_handler``:
    KeyboardInterrupt, now), a default action is taken by sending the signal again
    (SIGTERM's: the process ends, after the block); an ignored signal is not touched.

    Parameters
    ----------
    signals : iterable of int, optional
        The signals to hold (default :data:`HANDLED_SIGNALS`).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []
    swapped = {}
    record = lambda signum, frame: got.append(signum)  # noqa: E731
    _HOLD[0] += 1
    try:
        for sig in HANDLED_SIGNALS if signals is None else signals:
            handler = signal.getsignal(sig)
            if handler is not _sticky_handler and handler not in (signal.SIG_IGN, None):
                swapped[sig] = signal.signal(sig, record)
        yield
    finally:
        for sig, handler in swapped.items():
            signal.signal(sig, handler)
        _HOLD[0] -= 1
        if got:
            sig = got[0]
            handler = swapped[sig]
            if callable(handler):
                handler(sig, None)  # default_int_handler (or the caller's): raises now
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), sig)
        if _HOLD[0] == 0 and _HOLD[1]:
            sig = _HOLD[1][0]
            del _HOLD[1][:]
            raise Interrupted(sig)


def hold_signals():
    """From now on the sticky handler only records a signal (:func:`received`), until :func:`release_signals`.

    The command line holds them while click parses and from the command's end on: no
    signal can then raise in click's code or change the exit status once it is decided
    (:func:`restore_signals` ends every hold).
    """
    _HOLD[0] += 1


def held():
    """Whether the signals are held (:func:`hold_signals`)."""
    return _HOLD[0] > 0


def release_signals():
    """End one :func:`hold_signals`; at the last, raise :class:`Interrupted` for a signal received while held."""
    _HOLD[0] = max(_HOLD[0] - 1, 0)
    if _HOLD[0] == 0 and _HOLD[1]:
        sig = _HOLD[1][0]
        del _HOLD[1][:]
        raise Interrupted(sig)


_signals_held = signals_held  # its former name, for callers not yet moved to the public one
_sigint_held = signals_held  # an older name (it held SIGINT only)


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
        raise InputTypeError(name, f"expected a path (str or os.PathLike), got {type(path).__name__} {path!r:.60}")
    text = os.fspath(path)
    if not isinstance(text, str):
        raise InputTypeError(name, f"expected a str path, got {type(text).__name__} {text!r:.60}")
    if "\x00" in text:
        raise InputError(name, f"{text!r:.80} holds a NUL byte, which no file name can")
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
                raise InputError(name, f"{what} it exceeds the {name_max} bytes a name can have in "
                                 f"{str(base)!r}")
        full = len(os.fsencode(os.path.abspath(text))) + _PART_EXTRA
        path_max = _limit(base, "PC_PATH_MAX", 4096)
        if full >= path_max:
            raise InputError(name, f"the path is {full - _PART_EXTRA} bytes long (with the temporary file's "
                             f"{_PART_EXTRA} more, {full}); its file system takes fewer than {path_max}")
    if path.is_dir():
        raise InputError(name, f"{str(path)!r} is a directory")
    if path.exists() or path.is_symlink():
        if not overwrite:
            raise InputError(name, f"{str(path)!r} exists (overwrite it with --force, or overwrite=True)")
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        raise InputError(name, f"{str(parent)!r} is not a directory")
    base, _ = _nearest_existing(path.parent)
    if not base.is_dir():
        raise InputError(name, f"{str(base)!r} is not a directory")
    try:  # the one reliable test (root passes every permission check; /proc refuses any new file)
        with signals_held():
            fd, probe = tempfile.mkstemp(prefix=".errbudget-check.", suffix=".part", dir=base)
            os.close(fd)
            os.unlink(probe)
    except OSError as exc:
        raise InputError(name, f"cannot create a file in {str(base)!r} ({exc.strerror or exc})") from None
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
        raise InputError("mode", f"expected 'wb' or 'w', got {mode!r}")
    with atomic_path(path, overwrite, name) as tmp:
        with (open(tmp, mode) if mode == "wb" else open(tmp, mode, encoding="utf-8", newline="\n")) as fh:
            yield fh


@contextlib.contextmanager
def atomic_path(path, overwrite=False, name="path"):
    """The path of a temporary file in ``path``'s directory, renamed over ``path`` when the block completes.

    The one mechanism of every file errbudget writes (:func:`atomic_write` opens it; a
    writer that opens files by name, such as HDF5, takes the path itself): the temporary
    file ``.<name>.<random>.part`` is flushed to disk (fsync) and renamed with the signals
    held back (:func:`signals_held`; the rename is recorded in :func:`committed`); an error
    or an interrupt at any moment removes it and leaves ``path`` as it was.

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
    tmp, done = None, False
    try:
        with signals_held():  # its name is known (for the clean-up) once it exists
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
            os.close(fd)
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        with signals_held():
            if not overwrite and (path.exists() or path.is_symlink()):
                raise InputError(name, f"{str(path)!r} appeared while it was being written; not replaced")
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, path)
            done = True
            _record_commit(path)
    finally:
        if not done and tmp is not None:
            try:
                with signals_held():
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(tmp)
            finally:  # a second signal that came before the hold began
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)


@contextlib.contextmanager
def atomic_dir(path):
    """A temporary directory beside ``path``, put in its place when the block completes (whole or not at all).

    For results that are directories (a report, a Zarr store): the block fills the
    temporary ``.<name>.<random>.part`` directory; on success an existing ``path`` is moved
    aside, the new one renamed into place and the old one removed (with the signals held
    back; the rename is recorded in :func:`committed`);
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
        raise InputError("path", f"{str(path)!r} is the root directory; a directory result needs a name of its own")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp, done = None, False
    try:
        with signals_held():  # its name is known (for the clean-up) once it exists
            tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent))
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        with signals_held():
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
            _record_commit(path)
            if old is not None:  # held too: an interrupt here would leave the .old directory
                shutil.rmtree(old, ignore_errors=True)
    finally:
        if not done and tmp is not None:
            with signals_held():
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


def replace_text(path, text):
    """Write a small file whole or not at all, without flushing it to disk: a temporary file
    (``<name>.<pid>.tmp``) renamed over ``path``.

    For files that are only a cache of work done, written by the thousand (the parts of a
    sweep, :mod:`errbudget.sweeps`): a file lost to a crash of the machine is computed again,
    and one that does not parse counts as missing. Unlike :func:`atomic_path` it checks
    nothing beforehand, replaces an existing file, holds no signal and records no commit:
    :func:`atomic_path` reads the umask from ``/proc`` and probes the directory for each
    file, which would cost a sweep of many small points several times its parts' writes.

    Parameters
    ----------
    path : pathlib.Path
    text : str

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)
    return path
