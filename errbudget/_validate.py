"""Validation at the boundary: one helper per kind of input.

Every error names the parameter, what was expected and what was found, and is an
:class:`~errbudget.errors.InputError` (a :class:`ValueError`; an
:class:`~errbudget.errors.InputTypeError`, a :class:`TypeError`, for a wrong type) carrying the
parameter's name and unit, so that a user never sees a bare traceback from inside numpy and a
caller re-labels it without reading its text. Public functions check their inputs with these
helpers once; the private helpers they call trust what they are given.

Validity warnings (one home): a figure that is computed but not valid for its input
is returned with a warning of a subclass of :class:`~errbudget.errors.ValidityWarning`
(:class:`LinearisationWarning`, :class:`SignFlipWarning`,
:class:`ImplausibleInputWarning`, :class:`ShortRunWarning`), emitted by
:func:`warn_validity` at the user's line, its message one line with the reason and
the figures (3 significant digits). :data:`DOUBTFUL` is the one threshold of first order.
"""
from __future__ import annotations

import numbers
import os

import numpy as np

from .errors import (ImplausibleInputWarning, InputError, InputTypeError, LinearisationWarning,  # noqa: F401
                     ShortRunWarning, SignFlipWarning, ValidityWarning)

__all__ = ["finite_real", "integer_digits", "as_array", "as_vector", "as_vectors", "as_positive", "as_nonnegative",
           "as_int", "as_float", "as_bool",
           "as_choice", "as_seed", "memory_limit", "check_memory", "format_bytes",
           "disk_limit", "check_disk", "work_limit", "check_work", "format_duration", "DOUBTFUL", "ValidityWarning",
           "LinearisationWarning", "SignFlipWarning", "ImplausibleInputWarning", "ShortRunWarning", "warn_validity",
           "CAUTION", "validity_of"]


def as_array(x, name, shape=None, ndim=None):
    """Convert ``x`` to a finite float ndarray, checking its shape.

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    shape : tuple of (int or None), optional
        Required shape; ``None`` entries match any length.
    ndim : int or tuple of int, optional
        Allowed numbers of dimensions.

    Returns
    -------
    ndarray of float64

    Raises
    ------
    TypeError
        If ``x`` cannot be read as numbers.
    ValueError
        If the shape is wrong or an entry is NaN or infinite.
    """
    try:
        a = np.asarray(x, dtype=float)
    except OverflowError:
        raise InputError(name, "an entry is too large for a float (beyond 1.8e308)") from None
    except (TypeError, ValueError) as exc:
        raise InputTypeError(name, f"expected an array of numbers, got {type(x).__name__} ({exc})") from None
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if a.ndim not in allowed:
            raise InputError(name, f"expected {' or '.join(map(str, allowed))} dimensions, got shape {a.shape}")
    if shape is not None:
        ok = a.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, a.shape))
        if not ok:
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise InputError(name, f"expected shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.size(a) - np.count_nonzero(np.isfinite(a)))
        raise InputError(name, f"expected finite values, found {bad} NaN or infinite entr{'y' if bad == 1 else 'ies'}")
    return a


def as_vector(x, name):
    """A finite 3-vector, shape (3,).

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    """
    return as_array(x, name, shape=(3,))


def as_vectors(x, name):
    """A finite 3-vector or stack of 3-vectors, shape (3,) or (n, 3).

    Parameters
    ----------
    x : array_like
    name : str
        The parameter's name, used in the error message.
    """
    a = as_array(x, name, ndim=(1, 2))
    if a.shape[-1] != 3:
        raise InputError(name, f"expected shape (3,) or (n, 3), got {a.shape}")
    return a


def as_nonnegative(x, name, unit="", scalar=True):
    """A finite number >= 0 (or, with ``scalar=False``, an array of them).

    Parameters
    ----------
    x : float or array_like
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its unit, for the message.
    scalar : bool
        Refuse anything but a single number (a list, an array, a string...).
    """
    a = as_float(x, name, unit) if scalar else as_array(x, name)
    if np.any(a < 0):
        raise InputError(name, f"expected a value >= 0{' ' + unit if unit else ''}, got {x!r}", unit or None)
    return a if np.ndim(a) else float(a)


def as_positive(x, name, unit="", scalar=True):
    """A finite number > 0 (or, with ``scalar=False``, an array of them).

    Parameters
    ----------
    x : float or array_like
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its unit, for the message.
    scalar : bool
        Refuse anything but a single number (a list, an array, a string...).
    """
    a = as_float(x, name, unit) if scalar else as_array(x, name)
    if np.any(a <= 0):
        raise InputError(name, f"expected a value > 0{' ' + unit if unit else ''}, got {x!r}", unit or None)
    return a if np.ndim(a) else float(a)


def as_int(x, name, minimum=None, maximum=None):
    """An integer, optionally >= ``minimum``.

    Parameters
    ----------
    x : int
        An integer (or a float with an integer value).
    name : str
        The parameter's name, used in the error message.
    minimum, maximum : int, optional
        Bounds, inclusive.
    """
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        if isinstance(x, (float, np.floating)) and float(x).is_integer():
            x = int(x)
        else:
            raise InputTypeError(name, f"expected an integer, got {x!r}")
    x = int(x)
    if minimum is not None and x < minimum:
        raise InputError(name, f"expected an integer >= {minimum}, got {x}")
    if maximum is not None and x > maximum:
        raise InputError(name, f"expected an integer <= {maximum}, got {x}")
    return x


def finite_real(x):
    """Read one real number: the package's one number parser (:func:`as_float`, the configuration's
    ``number`` and ``cfg_number``, :mod:`errbudget.units`' plain numbers call it and word its refusal).

    Parameters
    ----------
    x : object
        A real number: an int or float, numpy's, a Fraction (not a bool, a string, a list or an array).

    Returns
    -------
    (float or None, str or None)
        The float and None; else the reason it is not a finite real number: ``(None, 'type')`` (not a real
        number, or a bool), ``(None, 'overflow')`` (an integer beyond the float range) or ``(v, 'nonfinite')``
        (NaN or infinite).
    """
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        return None, "type"
    try:
        v = float(x)
    except OverflowError:  # an integer beyond the float range
        return None, "overflow"
    if not np.isfinite(v):
        return v, "nonfinite"
    return v, None


def integer_digits(x):
    """The number of decimal digits of an integer too large for a float, for messages.

    Parameters
    ----------
    x : int

    Returns
    -------
    int
    """
    return len(str(abs(int(x))))


def as_float(x, name, unit=""):
    """A single finite real number (not a bool, a string, a list or an array).

    Parameters
    ----------
    x : float
    name : str
        The parameter's name, used in the error message.
    unit : str
        Its unit, for the message.

    Returns
    -------
    float
    """
    if isinstance(x, np.ndarray) and x.ndim == 0 and x.dtype.kind in "fiu":
        x = x.item()
    v, why = finite_real(x)
    if why == "type":
        raise InputTypeError(name, f"expected a number{' in ' + unit if unit else ''}, got {type(x).__name__} "
                                   f"{x!r:.60}", unit or None)
    if why == "overflow":
        raise InputError(name, f"{x!r:.60} is too large for a float", unit or None)
    if why == "nonfinite":
        raise InputError(name, f"expected a finite number, got {v!r}", unit or None)
    return v


def as_bool(x, name):
    """``True`` or ``False`` (also numpy's); anything else (``"false"``, 0, None) is refused.

    Parameters
    ----------
    x : bool
    name : str
        The parameter's name, used in the error message.

    Returns
    -------
    bool
    """
    if not isinstance(x, (bool, np.bool_)):
        raise InputTypeError(name, f"expected true or false, got {type(x).__name__} {x!r:.60}")
    return bool(x)


def as_choice(x, name, choices):
    """One of a fixed set of strings.

    Parameters
    ----------
    x : str
    name : str
        The parameter's name, used in the error message.
    choices : iterable of str

    Returns
    -------
    str
    """
    choices = tuple(choices)
    if not isinstance(x, str) or x not in choices:
        raise InputError(name, f"expected one of {', '.join(map(repr, choices))}, got {x!r:.60}")
    return x


def as_seed(seed, name="seed"):
    """The ``numpy.random.SeedSequence`` of a seed.

    Parameters
    ----------
    seed : int or sequence of int or numpy.random.SeedSequence
        A non-negative integer (or a sequence of them), or a SeedSequence (copied from
        its entropy, spawn key and pool size, so that spawning from the result leaves
        the caller's object unchanged: the same SeedSequence, the same numbers). ``None`` (fresh entropy, never the same
        numbers twice) is refused.
    name : str
        The parameter's name, used in the error message.

    Returns
    -------
    numpy.random.SeedSequence
    """
    if isinstance(seed, np.random.SeedSequence):  # a fresh copy: spawning from it never changes the caller's
        return np.random.SeedSequence(seed.entropy, spawn_key=seed.spawn_key, pool_size=seed.pool_size)
    ints = seed if isinstance(seed, (list, tuple)) and seed else [seed]
    for v in ints:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (numbers.Integral, np.integer)):
            raise InputTypeError(name, f"expected a non-negative integer, a sequence of them or a "
                            f"numpy.random.SeedSequence, got {type(seed).__name__} {seed!r:.60}")
        if v < 0:
            raise InputError(name, f"expected a non-negative integer, got {seed!r:.60}")
    return np.random.SeedSequence([int(v) for v in ints] if isinstance(seed, (list, tuple)) else int(seed))


# ------------------------------------------------------------------------ memory
DEFAULT_MEMORY_LIMIT = 8 << 30  #: bytes a single allocation plan may take (``$ERRBUDGET_MEMORY_LIMIT`` overrides)


def memory_limit():
    """The memory budget of one result, bytes: ``$ERRBUDGET_MEMORY_LIMIT`` (a number of bytes, or with a
    suffix K, M, G, T), else :data:`DEFAULT_MEMORY_LIMIT` (8 GiB).

    Returns
    -------
    int
    """
    raw = os.environ.get("ERRBUDGET_MEMORY_LIMIT", "").strip()
    if not raw:
        return DEFAULT_MEMORY_LIMIT
    scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}
    mult = scale.get(raw[-1].upper(), 1)
    try:
        v = float(raw[:-1] if mult > 1 else raw) * mult
    except ValueError:
        raise InputError("ERRBUDGET_MEMORY_LIMIT", f"expected a number of bytes (e.g. 4G), got {raw!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError("ERRBUDGET_MEMORY_LIMIT", f"expected a positive number of bytes, got {raw!r}")
    return int(v)


def format_bytes(n):
    """``n`` bytes as ``'87.3 TiB'``.

    Parameters
    ----------
    n : float
        Bytes.

    Returns
    -------
    str
    """
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1024
    raise AssertionError  # pragma: no cover


def check_memory(nbytes, name, what, hint=""):
    """Refuse, before allocating, a plan that would take more than :func:`memory_limit`.

    Parameters
    ----------
    nbytes : float
        The bytes it would take (a float: a plan too large for an int is refused too).
    name : str
        The parameter that sets the size (named in the message).
    what : str
        What would be allocated, e.g. ``'a run of 4e12 samples kept in memory'``.
    hint : str
        How to do without (e.g. ``'iter_simulate streams it'``).

    Raises
    ------
    ValueError
        ``name: <what> needs <size> (limit <limit>; ERRBUDGET_MEMORY_LIMIT sets it)``.
    """
    limit = memory_limit()
    if not nbytes <= limit:  # also NaN
        raise InputError(name, f"{what} needs {format_bytes(nbytes)} (limit {format_bytes(limit)}; "
                         f"ERRBUDGET_MEMORY_LIMIT sets it){'; ' + hint if hint else ''}")


# ------------------------------------------------------------------------ disk and work (estimates before work)
#: samples one call may simulate or draw (``$ERRBUDGET_WORK_LIMIT`` overrides): 1e11, about 4.2 h at
#: :data:`WORK_RATE` (the paper's full-scale runs are of 8e6 samples at most, a report's comparison of 8 runs x 12 rates
#: x 4 estimators of 2000 s at 4 Hz 3.1e6)
DEFAULT_WORK_LIMIT = 1e11
#: samples a second of one run (``rotated`` estimator, the paper's array and sensors, one core; measured on the
#: development machine: 6.6e6 a second, ``fused`` 2.5e6): the rate by which a refusal states the time the work would take
WORK_RATE = 6.6e6
#: the margin of the disk left free by default: a tenth of the free space, at most 1 GiB
DISK_MARGIN = 1 << 30


def _env_amount(var, default, suffixes):
    """A positive number from the environment variable ``var`` (with an optional suffix of ``suffixes``), else
    ``default``."""
    raw = os.environ.get(var, "").strip()
    if not raw:
        return default
    mult = suffixes.get(raw[-1].upper(), 1)
    try:
        v = float(raw[:-1] if mult > 1 else raw) * mult
    except ValueError:
        raise InputError(var, f"expected a positive number (e.g. 4G), got {raw!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError(var, f"expected a positive number, got {raw!r}")
    return v


def disk_limit(path):
    """The bytes a file written at ``path`` may take: ``$ERRBUDGET_DISK_LIMIT`` (bytes, or with a suffix K, M, G,
    T), never more than the free space of the file's directory; by default that free space less a margin
    (a tenth of it, at most :data:`DISK_MARGIN`, 1 GiB).

    Parameters
    ----------
    path : str or path-like
        The file to be written (its directory, or the nearest existing parent, is measured).

    Returns
    -------
    (int, str)
        The limit in bytes and the directory measured.
    """
    import shutil

    where = os.path.dirname(os.path.abspath(os.fspath(path))) or os.sep
    while not os.path.isdir(where) and os.path.dirname(where) != where:
        where = os.path.dirname(where)
    free = shutil.disk_usage(where).free
    default = free - min(DISK_MARGIN, free // 10)
    given = _env_amount("ERRBUDGET_DISK_LIMIT", None, {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40})
    return int(default if given is None else min(given, free)), where


def check_disk(nbytes, path, name, what, hint=""):
    """Refuse, before the work, a file that would take more of the disk than :func:`disk_limit`.

    Parameters
    ----------
    nbytes : float
        The bytes the file would take.
    path : str or path-like
        The file.
    name : str
        The parameter that sets the size (named in the message).
    what : str
        What would be written, e.g. ``'a NetCDF run of 4e12 samples'``.
    hint : str
        How to do without.

    Raises
    ------
    ValueError
        ``name: <what> needs <size> in <dir> (limit <limit>; ERRBUDGET_DISK_LIMIT sets it)``.
    """
    limit, where = disk_limit(path)
    if not nbytes <= limit:  # also NaN
        raise InputError(name, f"{what} needs {format_bytes(nbytes)} in {where} (limit {format_bytes(limit)}, the "
                         f"free space less a margin; ERRBUDGET_DISK_LIMIT sets it){'; ' + hint if hint else ''}")


def work_limit():
    """The samples one call may simulate or draw: ``$ERRBUDGET_WORK_LIMIT`` (a number, or with a suffix K, M, G, T
    for 1e3 ... 1e12), else :data:`DEFAULT_WORK_LIMIT` (1e11, about 4.2 h at :data:`WORK_RATE`).

    Returns
    -------
    float
    """
    return float(_env_amount("ERRBUDGET_WORK_LIMIT", DEFAULT_WORK_LIMIT, {"K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12}))


def format_duration(seconds):
    """``seconds`` as ``'4.2 h'``, ``'46 days'``, ``'1.3e+04 years'``.

    Parameters
    ----------
    seconds : float

    Returns
    -------
    str
    """
    s = float(seconds)
    for unit, size in (("years", 365.25 * 86400), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if s >= size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.2g} s"


def check_work(n_samples, name, what, hint=""):
    """Refuse, before the work, a plan of more samples than :func:`work_limit`, with the time it would take.

    Parameters
    ----------
    n_samples : float
        The samples it would simulate or draw (a float: a plan too large for an int is refused too).
    name : str
        The parameter that sets the size (named in the message).
    what : str
        What would be done, e.g. ``'a run of 4e12 samples'``.
    hint : str
        How to do less.

    Raises
    ------
    ValueError
        ``name: <what> needs <n> samples, about <time> (limit <limit>; ERRBUDGET_WORK_LIMIT sets it)``.
    """
    limit = work_limit()
    if not n_samples <= limit:  # also NaN
        raise InputError(name, f"{what} needs {n_samples:.3g} samples, about {format_duration(n_samples / WORK_RATE)} "
                         f"at {WORK_RATE:.2g} a second (limit {limit:.3g}; ERRBUDGET_WORK_LIMIT sets it)"
                         f"{'; ' + hint if hint else ''}")


# ------------------------------------------------------------------------ validity warnings
#: the fraction of ``|omega|`` beyond which an error of omega_hat makes first order doubtful: the estimator's
#: second-order terms are of relative size (error / |omega|), so at 10 % they bias the result by about 1 %
#: of |omega| and the linearised figures stop describing it (the one home of this threshold)
DOUBTFUL = 0.1
#: below :data:`DOUBTFUL`, the fraction of ``|omega|`` beyond which second-order terms, of relative size about
#: ``(error / |omega|)^2``, reach a percent of an Allan deviation (measured: the white-noise Allan deviation of
#: eight triads on a 10 cm cube is 1.1-1.5 % above first order at 7.6 %, 0.1 % at 1.9 %): figures are marked
#: doubtful between the two
CAUTION = 0.03


def validity_of(relative):
    """The validity of a first-order figure from the relative error of one sample of omega_hat.

    Parameters
    ----------
    relative : float
        rms error of one sample over ``|omega|``.

    Returns
    -------
    (str, str)
        ``('valid' | 'doubtful' | 'invalid', reason)``.
    """
    r = float(relative)
    pct = f"{100 * r:.3g} %" if r < 10 else f"{r:.3g} times"
    if not r <= DOUBTFUL:
        return "invalid", (f"first order fails: one sample of omega_hat errs by {pct} of |omega| (more than "
                           f"{100 * DOUBTFUL:g} %): these figures are not the estimator's; the simulator gives the error")
    if r > CAUTION:
        return "doubtful", (f"one sample of omega_hat errs by {pct} of |omega| (over {100 * CAUTION:g} %): "
                            f"second-order terms of about {100 * r * r:.2g} % and more are left out")
    return "valid", f"first order holds: one sample of omega_hat errs by {pct} of |omega|"


def _package_dir():
    return os.path.dirname(os.path.abspath(__file__)) + os.sep


def warn_validity(message, category=ValidityWarning):
    """Emit a validity warning attributed to the first caller outside errbudget.

    Parameters
    ----------
    message : str
        One line: the reason and the figures.
    category : type
        A subclass of :class:`ValidityWarning`.

    Notes
    -----
    The stack level is that of the first frame whose code is not in the errbudget
    package, so that the warning points at the user's line (and Python's default
    filter shows it once per line of the user's code and message).
    """
    import sys
    import warnings

    if not (isinstance(category, type) and issubclass(category, ValidityWarning)):
        raise InputTypeError("category", f"expected a subclass of ValidityWarning, got {category!r:.60}")
    pkg = _package_dir()
    level, f = 1, sys._getframe(0)
    while f is not None and os.path.abspath(f.f_code.co_filename).startswith(pkg):
        f = f.f_back
        level += 1
    warnings.warn(" ".join(str(message).split()), category, stacklevel=level)
