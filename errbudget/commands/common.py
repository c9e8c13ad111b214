"""What the commands of :mod:`errbudget.cli` share: input errors as one line, the outputs they declare, options."""
from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

import click

__all__ = ["FORCE", "OUTPUTS", "TLS_OPTIONS", "UsageInputError", "check_outputs", "cluster_errors", "g",
           "input_errors", "interrupted", "invocation", "security_from_options", "tls", "vec", "will_write", "wrote"]


class UsageInputError(click.ClickException):
    """A bad input reported as ``Error: <message>`` on one line, exit code 2 (click's form of the library's
    :class:`errbudget.errors.InputError`, which :func:`input_errors` turns into this).

    Parameters
    ----------
    message : str
        Whitespace is collapsed to single spaces (one line).
    """

    exit_code = 2

    def __init__(self, message):
        super().__init__(" ".join(str(message).split()))


@contextlib.contextmanager
def input_errors():
    """Turn the library's ValueError/TypeError (and file errors) into :class:`UsageInputError`; an error raised while an
    interrupt was being handled stays the interrupt (exit status 128 + its signal, see :mod:`errbudget.cli`).

    Yields
    ------
    None
    """
    from .._io import Interrupted

    try:
        yield
    except (ValueError, TypeError) as exc:
        ki = interrupted(exc)
        if ki is not None:
            raise Interrupted(getattr(ki, "signum", signal.SIGINT)) from exc
        raise UsageInputError(str(exc)) from None
    except OSError as exc:
        ki = interrupted(exc)
        if ki is not None:
            raise Interrupted(getattr(ki, "signum", signal.SIGINT)) from exc
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        raise UsageInputError(f"{where}{exc.strerror or exc}") from None


def interrupted(exc, start="context"):
    """The KeyboardInterrupt ``exc`` was raised while handling (its context chain holds one), or None: e.g. zipfile's
    ``Can't close the ZIP file while there is an open writing handle`` after Ctrl-C inside an entry's close. With
    ``start='self'`` ``exc`` itself counts, and causes are followed too (click's Abort from a KeyboardInterrupt).

    Parameters
    ----------
    exc : BaseException
    start : {'context', 'self'}

    Returns
    -------
    KeyboardInterrupt or None
    """
    seen = set()
    todo = [exc] if start == "self" else [exc.__context__]
    while todo:
        e = todo.pop()
        if e is None or id(e) in seen:
            continue
        if isinstance(e, KeyboardInterrupt):
            return e
        seen.add(id(e))
        todo += [e.__context__, e.__cause__]
    return None


#: the outputs the running command declared (:func:`will_write`): (absolute path, as given)
OUTPUTS = []


def will_write(*paths):
    """Declare the files (or directories) the running command writes, once it has checked them.

    An interrupt that comes after every declared output is renamed into place
    (:func:`errbudget._io.committed`) leaves the output complete: exit status 0 (see the
    docstring of :mod:`errbudget.cli`). None entries are skipped.

    Parameters
    ----------
    *paths : path-like or None
    """
    for p in paths:
        if p is not None:
            OUTPUTS.append((os.path.abspath(p), str(p)))


def invocation():
    """The current command and the options given to it, ``errbudget simulate CONFIG --duration 50 ...``
    (the provenance of the file it writes; options left at None are not shown).

    Returns
    -------
    str
    """
    import shlex

    ctx = click.get_current_context()
    parts = ["errbudget", ctx.info_name]
    flags = {p.name: max(p.opts, key=len) for p in ctx.command.params if isinstance(p, click.Option)}
    for key, value in ctx.params.items():
        if value is None or value is False or key == "force":  # --force does not change what is written
            continue
        parts.append(shlex.quote(str(value)) if key == "config" else
                     flags.get(key, f"--{key.replace('_', '-')}") + ("" if value is True else f" {shlex.quote(str(value))}"))
    return " ".join(parts)


def g(x):
    """4 significant digits, exponent form: ``7.215e-05``.

    Parameters
    ----------
    x : float

    Returns
    -------
    str
    """
    return f"{x:.3e}"


def vec(v):
    """A vector as ``[7.215e-05, ...]`` (:func:`g` each).

    Parameters
    ----------
    v : sequence of float

    Returns
    -------
    str
    """
    return "[" + ", ".join(g(x) for x in v) + "]"


FORCE = click.option("--force", is_flag=True, help="Overwrite existing output files (refused otherwise).")


def check_outputs(out_dir, names, force):
    """Refuse, before the run, files of a ``paper`` command that exist (unless ``--force``).

    Parameters
    ----------
    out_dir : pathlib.Path
    names : sequence of str
        The files' names in ``out_dir``.
    force : bool
    """
    from ..report.provenance import check_outputs

    will_write(*check_outputs(out_dir, names, force, "option --out"))


TLS_OPTIONS = (("tls_ca_file", "--tls-ca-file"), ("tls_cert", "--tls-cert"), ("tls_key", "--tls-key"))


def tls(f):
    """The --tls-ca-file, --tls-cert, --tls-key options of a command with --scheduler (those of ``dask worker``).

    Parameters
    ----------
    f : callable
        The command's function.

    Returns
    -------
    callable
    """
    f = click.option("--tls-key", type=click.Path(dir_okay=False, path_type=Path), default=None, metavar="FILE",
                     help="Its private key (PEM), unless it is in the --tls-cert file.")(f)
    f = click.option("--tls-cert", type=click.Path(dir_okay=False, path_type=Path), default=None, metavar="FILE",
                     help="This client's certificate (PEM), signed by that CA.")(f)
    f = click.option("--tls-ca-file", type=click.Path(dir_okay=False, path_type=Path), default=None,
                     metavar="FILE", help="With a --scheduler tls://HOST:PORT: the cluster's CA certificate (PEM); "
                     "connect "
                     "with it, --tls-cert and --tls-key (mutual TLS). Default: Dask's configuration "
                     "(the distributed.comm.tls keys).")(f)
    return f


def security_from_options(scheduler, tls_ca_file, tls_cert, tls_key):
    """The ``security=`` of :func:`errbudget.sweeps.sweep` from the options: None (Dask's configuration) when no
    --tls-ca-file, --tls-cert or --tls-key option is given, else mutual TLS with the given files, encryption
    required.

    Parameters
    ----------
    scheduler : str or None
    tls_ca_file, tls_cert, tls_key : pathlib.Path or None

    Returns
    -------
    distributed.security.Security or None
    """
    given = {opt: v for (key, opt), v in zip(TLS_OPTIONS, (tls_ca_file, tls_cert, tls_key)) if v is not None}
    if not given:
        return None
    first = next(iter(given))
    if scheduler is None:
        raise ValueError(f"option {first}: needs --scheduler (the local cluster makes its own credentials)")
    if tls_cert is None:
        raise ValueError(f"option {first}: needs --tls-cert (this client's certificate) and --tls-ca-file")
    if tls_ca_file is None:
        raise ValueError("option --tls-cert: needs --tls-ca-file (the CA that signed the cluster's certificates)")
    from distributed.security import Security

    return Security(require_encryption=True, tls_ca_file=str(tls_ca_file), tls_client_cert=str(tls_cert),
                    tls_client_key=None if tls_key is None else str(tls_key))


def cluster_errors(given_tls):
    """A context: the library's ``scheduler:`` / ``security:`` / ``out:`` errors as the options'.

    Parameters
    ----------
    given_tls : bool
        Whether a --tls-* option was given (else the security is Dask's configuration).

    Returns
    -------
    contextlib.AbstractContextManager
    """
    from ..errors import relabel

    labels = {"scheduler": "option --scheduler", "out": "option --out"}
    if given_tls:
        labels.update({"security.tls_ca_file": "option --tls-ca-file",
                       "security.tls_client_cert": "option --tls-cert (or --tls-key)"})
    else:
        labels.update({"security.tls_ca_file": "Dask's configuration distributed.comm.tls.ca-file",
                       "security.tls_client_cert": "Dask's configuration distributed.comm.tls.client.cert"})

    @contextlib.contextmanager
    def ctx():
        try:
            yield
        except ValueError as exc:
            new = relabel(exc, labels)
            if new is None:
                raise
            raise new from None
    return ctx()


def wrote(paths):
    """Say on stdout which files were written: ``written: a.csv, b.md``.

    Parameters
    ----------
    paths : iterable of path-like
    """
    click.echo("written: " + ", ".join(str(p) for p in paths))
