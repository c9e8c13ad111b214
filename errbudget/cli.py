"""The ``errbudget`` command.

``errbudget simulate [CONFIG.toml]``
    One run from a TOML configuration (:mod:`errbudget.config`; no file = the
    paper's run), written to an ``.npz`` file, with a summary on stdout.
``errbudget report [CONFIG.toml] --out DIR``
    The error-budget report of a configuration: ``DIR/index.html`` (self-contained),
    ``report.md``, ``report.json`` and the figures (:mod:`errbudget.report.assessment`).
``errbudget sweep SWEEP.toml --out results.nc``
    A parameter sweep on Dask (:mod:`errbudget.sweeps`), resumable, as NetCDF or Zarr.
``errbudget paper fig3a|fig3b|directions|scaling|fig4|all``
    The seed paper's experiments (:mod:`errbudget.experiments.paper`), written as CSV, PNG and
    Markdown to ``reports/paper`` (``make paper`` runs ``all --force`` at full scale).
``errbudget --version``
    The version.

Errors in the input (ValueError, TypeError, OSError from the library or the
configuration) are shown as one line ``Error: ...`` with exit code 2. A sweep whose
every point failed is one line ``Error: ...`` too, with exit code 1.

Every file is written atomically (a temporary file in the target's directory, renamed
over it when complete): an interrupt or an error at any moment leaves the previous
file or the new one, whole, and no partial file. An existing output is refused unless
``--force`` is given, before anything is computed (``paper`` checks every file the
command would write, ``paper all`` those of all its parts).

Exit statuses. SIGINT (Ctrl-C), SIGTERM and SIGHUP are handled alike: the command stops,
removes its temporary files and ends with a status that says what happened to its
output, and one line on stderr that says it in words:

======================  ================================================================
status                  meaning
======================  ================================================================
0                       done: every output written whole (also when a signal came after
                        the last output was renamed into place: "Interrupted (SIGTERM)
                        after the output was complete: run.nc written.")
1                       a sweep whose every point failed (``Error:`` line); a click
                        ``Aborted!`` without a signal
2                       input refused (one ``Error:`` line), before anything is written
128 + N                 interrupted by signal N before the output was complete: 130
                        SIGINT, 143 SIGTERM, 129 SIGHUP. The output was not written (a
                        previous file is left as it was) and no temporary file remains;
                        the line names the outputs not written (and, for a command of
                        several files, those written before the interrupt)
======================  ================================================================

The status is decided from two records, not from where the signal landed: the first
signal received, and the renames done (``errbudget._io.committed``, recorded while the
signals are held) against the outputs the command declared. In click's own code (the
parsing, the exit) the signals are held and only recorded; once the status is decided
and said they are ignored. A signal that comes while Python itself starts, before
``errbudget/__main__`` has set the handlers (a few hundredths of a second), has Python's
default effect: the process is killed by it, which a shell shows as the same 128 + N
(Python's ``subprocess`` as -N), or for SIGINT ends with a KeyboardInterrupt traceback;
nothing has been written then. An ignored signal (``nohup``'s SIGHUP) stays ignored.
"""
from __future__ import annotations

import errno
import signal
import sys
import warnings

import click

from ._version import __version__
from .commands.common import OUTPUTS as _OUTPUTS
from .commands.common import UsageInputError
from .commands.common import input_errors as _input_errors  # noqa: F401  (tests/test_cli.py)
from .commands.common import interrupted as _interrupted
from .commands.paper import (all_cmd, directions_cmd, fig3a_cmd, fig3b_cmd, fig4_cmd,  # noqa: F401  (cli.fig3a_cmd)
                             paper_group, scaling_cmd)
from .commands.run import budget_cmd, datasheet_cmd, report_cmd, simulate_cmd
from .commands.sweep_design import design_cmd, sweep_cmd

__all__ = ["UsageInputError", "main"]


# ------------------------------------------------------------------------------ signals and exit statuses
def _names(shown):
    """Paths for a one-line message: all of them, or the first three and how many more."""
    shown = list(dict.fromkeys(shown))
    return ", ".join(shown) if len(shown) <= 4 else ", ".join(shown[:3]) + f" and {len(shown) - 3} more"


def _exit_status(rv, exc, sig):
    """The exit status of the command and the line to print on stderr (or None), from how it ended.

    Parameters
    ----------
    rv : object
        What the command returned (an int: click's exit code, of ``--help`` or ``ctx.exit``).
    exc : BaseException or None
        What it raised.
    sig : int or None
        The first signal received (:func:`errbudget._io.received`).
    """
    from ._io import committed, signal_name

    if exc is None:
        code = rv if isinstance(rv, int) and not isinstance(rv, bool) else 0
        if sig is not None and code == 0:  # it came while the command was ending: its work is done
            what = f": {_names(s for _, s in _OUTPUTS)} written" if _OUTPUTS else ""
            return 0, f"Interrupted ({signal_name(sig)}) after the command had finished{what}."
        return code, None
    ki = _interrupted(exc, start="self")
    if sig is None and ki is not None:
        sig = getattr(ki, "signum", signal.SIGINT)  # raised in this process, not sent (a test)
    if sig is not None:
        done = set(committed())
        written = [s for a, s in _OUTPUTS if a in done]
        missing = [s for a, s in _OUTPUTS if a not in done]
        name = signal_name(sig)
        if _OUTPUTS and not missing:
            return 0, f"Interrupted ({name}) after the output was complete: {_names(written)} written."
        if not _OUTPUTS:
            return 128 + sig, f"Interrupted ({name}): stopped before the end; no file written."
        line = f"Interrupted ({name}): {_names(missing)} not written (any previous file left as it was)"
        if written:
            line += f"; written before the interrupt: {_names(written)}"
        return 128 + sig, line + "."
    if isinstance(exc, click.ClickException):
        exc.show()
        return exc.exit_code, None
    if isinstance(exc, click.Abort):
        return 1, "Aborted!"
    if isinstance(exc, OSError) and exc.errno == errno.EPIPE:  # as click: stdout closed by the reader (| head)
        wrap = getattr(click.utils, "_PacifyFlushWrapper", None)
        if wrap is not None:
            sys.stdout, sys.stderr = wrap(sys.stdout), wrap(sys.stderr)
        return 1, None
    raise exc


def _quiet_interrupts(hook):
    """``sys.unraisablehook`` that drops an interrupt raised where Python cannot propagate it (a weakref callback,
    a ctypes callback of numba's compiler: "Exception ignored in ..."): the handler has recorded it and the run
    raises it again at its next chunk (:func:`errbudget._io.check_interrupt`). Anything else goes to ``hook``."""
    from ._io import received

    def quiet(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt) and received():
            return
        hook(unraisable)

    return quiet


class _Main(click.Group):
    """The ``errbudget`` group, whose :meth:`main` maps every ending to a documented exit status.

    SIGINT, SIGTERM and SIGHUP are sticky interrupts (:func:`errbudget._io.sticky_signals`)
    held back (recorded only) while click parses the command line and after the command
    returns; they are live only inside :meth:`invoke`. So wherever one lands (in click's
    code, in the rename, after it, while the exit status is decided) the status follows
    from two records: the first signal received and the outputs renamed into place
    (:func:`errbudget._io.committed`) against those the command declared
    (:func:`_will_write`).
    """

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        from . import _io

        own = args is None  # this process's command line: it ends here, with the status decided below
        del _OUTPUTS[:]
        saved, rv, exc = {}, None, None
        unraisable = sys.unraisablehook
        sys.unraisablehook = _quiet_interrupts(unraisable)
        try:
            if not (own and _io.held()):  # else errbudget/__main__ has set them, before its imports
                _io.sticky_signals(hold=True, saved=saved)  # a signal from here to invoke() is recorded, raised there
            rv = super().main(args, prog_name, complete_var, False, **extra)
        except BaseException as e:  # noqa: BLE001 - every ending gets its status (a bug re-raised below)
            exc = e
        _io.hold_signals()  # again: invoke() may have been left between its end and its hold
        try:
            code, line = _exit_status(rv, exc, _io.received())
            if line is None and code == 0 and _io.received():  # a signal while the status was decided
                line = _exit_status(rv, exc, _io.received())[1]
            if line:
                click.echo(line, err=True)  # a signal from here on is recorded and ignored: the status stands
        finally:
            if own:  # ignored from here to the end (Python's finalization would put SIG_DFL back: killed by it)
                _io.ignore_signals()
            else:  # called in-process (a test's CliRunner): the caller's handlers back
                _io.restore_signals(saved)
                sys.unraisablehook = unraisable
        sys.exit(code)

    def invoke(self, ctx):
        from . import _io

        try:
            _io.release_signals()  # a signal recorded while click parsed is raised here
            return super().invoke(ctx)
        finally:
            _io.hold_signals()


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]}, invoke_without_command=True)
@click.version_option(__version__, "--version", prog_name="errbudget")
@click.pass_context
def main(ctx):
    """Error budgets for accelerometer arrays used as gyroscopes (after Shettell & Dumke)."""
    if ctx.invoked_subcommand is None:  # bare ``errbudget``: the help, exit 0 (not click's usage error)
        click.echo(ctx.get_help())
    ctx.with_resource(warnings.catch_warnings())  # restored when the command ends
    warnings.showwarning = _show_warning  # (SIGINT, SIGTERM, SIGHUP: _Main.main)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """A warning as one line on stderr, ``Warning: <message>`` (not Python's file:line: Category: form)."""
    click.echo(f"Warning: {' '.join(str(message).split())}", err=True)


for _cmd in (simulate_cmd, budget_cmd, datasheet_cmd, report_cmd, sweep_cmd, design_cmd, paper_group):
    main.add_command(_cmd)
del _cmd

if __name__ == "__main__":  # pragma: no cover
    main()
