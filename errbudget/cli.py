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

import contextlib
import errno
import os
import signal
import sys
import warnings
from pathlib import Path

import click
import numpy as np

from ._version import __version__
from .estimation.priors import PRIORS
from .estimation.protocol import METHODS

__all__ = ["InputError", "main"]


class InputError(click.ClickException):
    """A bad input reported as ``Error: <message>`` on one line, exit code 2.

    Parameters
    ----------
    message : str
        Whitespace is collapsed to single spaces (one line).
    """

    exit_code = 2

    def __init__(self, message):
        super().__init__(" ".join(str(message).split()))


@contextlib.contextmanager
def _input_errors():
    """Turn the library's ValueError/TypeError (and file errors) into :class:`InputError`; an error raised while an
    interrupt was being handled stays the interrupt (exit status 128 + its signal, see the module docstring)."""
    from ._io import Interrupted

    try:
        yield
    except (ValueError, TypeError) as exc:
        ki = _interrupted(exc)
        if ki is not None:
            raise Interrupted(getattr(ki, "signum", signal.SIGINT)) from exc
        raise InputError(str(exc)) from None
    except OSError as exc:
        ki = _interrupted(exc)
        if ki is not None:
            raise Interrupted(getattr(ki, "signum", signal.SIGINT)) from exc
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        raise InputError(f"{where}{exc.strerror or exc}") from None


def _interrupted(exc, start="context"):
    """The KeyboardInterrupt ``exc`` was raised while handling (its context chain holds one), or None: e.g. zipfile's
    ``Can't close the ZIP file while there is an open writing handle`` after Ctrl-C inside an entry's close. With
    ``start='self'`` ``exc`` itself counts, and causes are followed too (click's Abort from a KeyboardInterrupt)."""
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


# ------------------------------------------------------------------------------ signals and exit statuses
#: the outputs the running command declared (:func:`_will_write`): (absolute path, as given)
_OUTPUTS = []


def _will_write(*paths):
    """Declare the files (or directories) the running command writes, once it has checked them.

    An interrupt that comes after every declared output is renamed into place
    (:func:`errbudget._io.committed`) leaves the output complete: exit status 0 (see the
    module docstring). None entries are skipped.
    """
    for p in paths:
        if p is not None:
            _OUTPUTS.append((os.path.abspath(p), str(p)))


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


def _invocation():
    """The current command and the options given to it, ``errbudget simulate CONFIG --duration 50 ...``
    (the provenance of the file it writes; options left at None are not shown)."""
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


def _g(x):
    """4 significant digits, exponent form: ``7.215e-05``."""
    return f"{x:.3e}"


def _vec(v):
    return "[" + ", ".join(_g(x) for x in v) + "]"


_FORCE = click.option("--force", is_flag=True, help="Overwrite existing output files (refused otherwise).")


def _check_outputs(out_dir, names, force):
    """Refuse, before the run, files of a ``paper`` command that exist (unless ``--force``)."""
    from .report.provenance import check_outputs

    _will_write(*check_outputs(out_dir, names, force, "option --out"))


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


@main.command("simulate", short_help="One run from a TOML config, saved to .npz, .csv or .nc (NetCDF).")
@click.argument("config", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--out", "out", type=click.Path(dir_okay=False, path_type=Path), default="errbudget-run.npz",
              show_default=True, help="Result file, by its extension: .npz or .csv (the run kept in memory), or .nc "
              "(NetCDF4, written chunk by chunk as the run goes: bounded memory for a run of any length).")
@click.option("--duration", type=float, default=None, help="Run length T, s (overrides [run] duration).")
@click.option("--dt", type=float, default=None, help="Sample interval, s (overrides [run] dt).")
@click.option("--seed", type=int, default=None, help="Random seed (overrides [run] seed).")
@click.option("--estimator", type=click.Choice(sorted(METHODS)), default=None,
              help="Estimator (overrides [run] estimator).")
@click.option("--prior", type=click.Choice(PRIORS), default=None,
              help="A-priori direction (overrides [run] prior; 'gyro' uses [run] gyro_noise, rad/s).")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
@_FORCE
def simulate_cmd(config, out, duration, dt, seed, estimator, prior, no_progress, force):
    """Simulate one run from CONFIG (TOML; default: the paper's run) and save it.

    The summary gives the error omega_hat - omega in rad/s: the mean of its norm, its
    rms and mean per component, and the number of samples with omega_hat . omega < 0
    (sign flips). An existing --out file is refused (before the run) unless --force.
    The file records the configuration (errbudget.results.load_config_of rebuilds the
    run from it) and the provenance (version, code commit, command).
    """
    from ._io import check_writable
    from .config import load_config

    with _input_errors():
        path = Path(out)
        overrides = {"duration": duration, "dt": dt, "seed": seed, "estimator": estimator, "prior": prior}
        cfg = load_config(config, overrides=overrides)  # first: a bad config is told before the heavy imports
        from .analysis.simulation import STREAM_FORMATS, check_result_path, simulate_to_file
        from .report.provenance import provenance

        check_result_path(path, "option --out")  # before the run, not after it
        check_writable(path, force, "option --out")
        _will_write(path)
        prov = provenance(_invocation())
        meta = {"made_by": prov.code, "code_commit": prov.commit, "command": prov.command,
                "config": cfg.document()}  # the document before the run: a file that cannot hold it fails now
        # atomic: a temporary file renamed over the target (errbudget._io.atomic_write)
        if path.suffix.lower() in STREAM_FORMATS:  # each chunk written as it comes
            try:
                s = simulate_to_file(path, cfg.array, cfg.motion, cfg.errors, **cfg.run, progress=not no_progress,
                                     metadata=meta, overwrite=force)
            except ValueError as exc:  # the motion and the errors are the configuration's (as RunConfig.simulate)
                msg = str(exc)
                for name, sec in (("motion:", "motion"), ("errors:", "sensors")):
                    if msg.startswith(name):
                        raise ValueError(f"config [{sec}]: {msg[len(name):].lstrip()}") from None
                raise
        else:
            result = cfg.simulate(progress=not no_progress)
            result.save(path, metadata=meta, overwrite=force)
            s = result.summary()
    d = cfg.describe()
    lines = [
        f"config:      {cfg.source if cfg.source is not None else '(none: the paper defaults)'}",
        f"array:       {d['array']}",
        f"motion:      {d['motion']}",
        f"sensors:     {d['sensors']}",
        f"run:         {d['run']}",
        f"samples:     {s['samples']}",
        f"mean |omega_hat - omega|:  {_g(s['mean_error_norm'])} rad/s",
        f"rms error (x, y, z):       {_vec(s['rms_error'])} rad/s",
        f"mean error (x, y, z):      {_vec(s['mean_error'])} rad/s",
        f"sign flips:                {s['sign_flips']} ({100 * s['sign_flip_fraction']:.3g} %)",
        f"written:     {path}",
    ]
    click.echo("\n".join(lines))


@main.command("budget", short_help="The linearised error budget of a configuration.")
@click.argument("config", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--duration", type=float, default=None,
              help="Time since the biases were zero, s (default: the config's [run] duration).")
@click.option("--average", type=int, default=1, show_default=True, help="Samples the white noise is averaged over.")
@click.option("--markdown", is_flag=True, help="Markdown instead of plain text.")
def budget_cmd(config, duration, average, markdown):
    """The linearised error budget of omega_hat for CONFIG (TOML; default: the paper's run).

    Evaluated at the motion's omega and alpha at t = 0, for the config's array, sensor
    errors and estimator; one row per error source, largest first.
    """
    from .config import load_config

    with _input_errors():
        cfg = load_config(config)  # first: a bad config is told before the heavy imports
        from .analysis.linear_budget import budget
        from .report.tables import budget_markdown, budget_text

        w, a = cfg.motion.sample([0.0])
        from ._validate import as_positive

        T = cfg.run["duration"] if duration is None else as_positive(duration, "option --duration", "s")
        b = budget(cfg.array, w[0], cfg.errors, alpha=a[0], estimator=cfg.run["estimator"], average=average,
                   duration=T, dt=cfg.run["dt"])
    defaults = cfg.defaults_for(("dt", "estimator") + (("duration",) if duration is None else ()))
    click.echo(budget_markdown(b) if markdown else budget_text(b))
    if defaults:
        click.echo(("- " if markdown else "") + _defaults_line(defaults))


def _defaults_line(defaults):
    """The one line that shows the values a result took from defaults (:attr:`errbudget.config.RunConfig.defaults`)."""
    return "defaults (not in the config): " + "; ".join(defaults)


def _parse_rates(text):
    """``--rates``: comma-separated rates (``0.1,1,10``) or a log range ``lo:hi:n`` (rad/s; units allowed per item)."""
    from .units import to_si

    label = "option --rates"
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ValueError(f"{label}: expected lo:hi:n (a log-spaced range) or a comma-separated list, got {text!r}")
        lo, hi = (float(to_si(p.strip(), "angular_rate", label, strictly_positive=True)) for p in parts[:2])
        try:
            n = int(parts[2])
        except ValueError:
            raise ValueError(f"{label}: the count n of lo:hi:n must be an integer, got {parts[2]!r}") from None
        if not (hi > lo and 2 <= n <= 1000):
            raise ValueError(f"{label}: expected lo < hi and 2 <= n <= 1000, got {text!r}")
        return np.geomspace(lo, hi, n)
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise ValueError(f"{label}: expected at least one rate (rad/s)")
    return np.array([float(to_si(t, "angular_rate", label, strictly_positive=True)) for t in items])


#: the most rates ``datasheet --plot`` draws (one panel each)
MAX_PLOT_RATES = 12


@main.command("datasheet", short_help="The emulated gyroscope's datasheet (analytic Allan budget).")
@click.argument("config", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--rates", default=None, help="|omega| values, rad/s: '0.1,1,10' or a log range '0.1:10:5' (default: "
              "the config's motion at t = 0).")
@click.option("--over", type=click.Choice(["given", "worst", "mean"]), default="given", show_default=True,
              help="Direction of omega: the config's, the worst, or the mean over directions.")
@click.option("--which", type=click.Choice(["axis", "total"]), default="axis", show_default=True,
              help="Per-axis figures, or the paper's total deviation.")
@click.option("--tau-max", type=float, default=None,
              help="Longest averaging time searched, s [default: 1e6 s, or 1e6 dt if longer].")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the Allan deviation figure (analytic, per source and total; one panel per rate, at "
              f"most {MAX_PLOT_RATES}) to this PNG.")
@_FORCE
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the datasheets as JSON (SI figures, each rate's validity).")
def datasheet_cmd(config, rates, over, which, tau_max, plot, force, json_out):
    """The emulated gyroscope's datasheet for CONFIG (TOML; default: the paper's array and sensors).

    From the analytic Allan budget (first order, constant rotation): angle random walk,
    bias instability, rate random walk, rate ramp, the minimum of the Allan deviation (or
    its floor, or its lowest value, where it has no minimum within the taus searched), the
    dominant term over tau, per source, the constant bias and periodic terms of static errors,
    beside the accelerometer's figures; each rate's block says first whether first order
    holds there (valid, doubtful, invalid).
    """
    import warnings

    from ._io import check_writable
    from .config import load_config

    with _input_errors():
        if plot is not None:
            check_writable(plot, force, "option --plot")
        if json_out is not None:
            check_writable(json_out, force, "option --json")
        _will_write(plot, json_out)
        cfg = load_config(config)  # before the heavy imports: a bad config is told at once
        from .analysis.allan_budget import FirstOrderWarning, allan_budget
        from .report.datasheet import allan_figure, datasheet_text
        from .report.provenance import provenance, save_png

        w0 = cfg.motion.sample([0.0])[0][0]
        kw = dict(estimator=cfg.run["estimator"], dt=cfg.run["dt"])
        if rates is not None:
            rates = _parse_rates(rates)
            if plot is not None and len(rates) > MAX_PLOT_RATES:
                raise ValueError(f"option --plot: draws at most {MAX_PLOT_RATES} rates (one panel each), got "
                                 f"{len(rates)} from --rates")
        with warnings.catch_warnings():  # the first-order check is each rate's validity line, in its own block
            warnings.simplefilter("ignore", FirstOrderWarning)
            if rates is None:
                b = allan_budget(cfg.array, cfg.errors, w0, **kw)
            else:
                b = allan_budget(cfg.array, cfg.errors, rates=rates, direction=w0 if np.any(w0) else None, **kw)
        sheets = [b.datasheet(i, over, which, tau_max) for i in range(len(b.rates))]
        text = datasheet_text(b, sheets, cfg.errors)
        if plot is not None:  # one panel per rate
            fig = allan_figure(b, None, over, "total" if which == "total" else "axis", tau_max)
            save_png(fig, plot, provenance(_invocation()), overwrite=force)
    if json_out is not None:
        import json

        from ._io import write_text
        from .report.datasheet import datasheet_dict

        data = {"provenance": provenance(_invocation()).lines(),
                **datasheet_dict(b, sheets, cfg.errors, cfg.defaults_for(("dt", "estimator")))}
        write_text(json_out, json.dumps(data, indent=1, allow_nan=False) + "\n", overwrite=force, name="option --json")
    click.echo(text, nl=False)
    if cfg.defaults_for(("dt", "estimator")):
        click.echo(_defaults_line(cfg.defaults_for(("dt", "estimator"))))
    written = [p for p in (plot, json_out) if p is not None]
    if written:
        _wrote(written)


@main.command("report", short_help="The error-budget report: a self-contained web page, Markdown and JSON.")
@click.argument("config", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), default="errbudget-report",
              show_default=True, help="Directory: index.html, report.md, report.json and the figures (PNG).")
@click.option("--mc", is_flag=True, help="Also simulate the configured run: its Allan deviation and interval on the "
              "gyroscope's plot.")
@click.option("--no-optimise", is_flag=True, help="Leave out the optimal array (cvxpy, about 1-3 s).")
@click.option("--no-progress", is_flag=True, help="No progress bar over the estimators' runs (shown on a terminal).")
@_FORCE
def report_cmd(config, out, mc, no_optimise, no_progress, force):
    """The error-budget report of CONFIG (TOML; default: the paper's run), written into --out.

    Inputs (the array drawn, the sensors as given and in SI), the budget at the
    configured rate, the emulated gyroscope (analytic Allan deviation, datasheet, grade
    bands), the error against |omega| with the usable window (linearised against Monte
    Carlo; the accelerometers' range from [sensors] range), tolerances, geometry
    (efficiency against the Cramer-Rao bound, the optimal array) and every warning.
    With [report] estimators (or a filter estimator): the estimators compared on
    simulated runs against |omega|, and with 'hybrid' its Allan deviation beside the
    gyroscope's and the array's. An existing non-empty --out is refused (before the
    work) unless --force, and --force replaces only a previous report (its marker
    file .errbudget-report lists what it wrote; anything else there is refused);
    the directory is written whole or not at all.
    """
    from .config import load_config
    from .report.assessment import check_report_dir

    with _input_errors():
        check_report_dir(out, force, "option --out")
        _will_write(out)
        cfg = load_config(config)
        paths = cfg.report(out, mc=mc, force=force, command=_invocation(), optimise=not no_optimise,
                           progress=not no_progress and sys.stderr.isatty())
    a_index = Path(out) / "index.html"
    click.echo(f"report: {a_index} ({a_index.stat().st_size / 1024:.0f} KiB)")
    _wrote(paths)


_TLS_OPTIONS = (("tls_ca_file", "--tls-ca-file"), ("tls_cert", "--tls-cert"), ("tls_key", "--tls-key"))


def _tls(f):
    """The --tls-ca-file, --tls-cert, --tls-key options of a command with --scheduler (those of ``dask worker``)."""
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


def _security_from_options(scheduler, tls_ca_file, tls_cert, tls_key):
    """The ``security=`` of :func:`errbudget.sweeps.sweep` from the options: None (Dask's configuration) when no
    --tls-ca-file, --tls-cert or --tls-key option is given, else mutual TLS with the given files, encryption
    required."""
    given = {opt: v for (key, opt), v in zip(_TLS_OPTIONS, (tls_ca_file, tls_cert, tls_key)) if v is not None}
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


def _cluster_errors(given_tls):
    """A context: the library's ``scheduler:`` / ``security:`` / ``out:`` errors as the options'."""
    prefixes = {"scheduler:": "option --scheduler:", "out:": "option --out:"}
    if given_tls:
        prefixes.update({"security: tls_ca_file": "option --tls-ca-file:",
                         "security: tls_client_cert": "option --tls-cert (or --tls-key):"})
    else:
        prefixes.update({"security: tls_ca_file": "Dask's configuration distributed.comm.tls.ca-file:",
                         "security: tls_client_cert": "Dask's configuration distributed.comm.tls.client.cert:"})

    @contextlib.contextmanager
    def ctx():
        try:
            yield
        except ValueError as exc:
            msg = str(exc)
            for name, option in prefixes.items():
                if msg.startswith(name):
                    raise ValueError(f"{option}{msg[len(name):].removeprefix(':')}") from None
            raise
    return ctx()


@main.command("sweep", short_help="A parameter sweep on Dask, written as NetCDF or Zarr.")
@click.argument("sweep_file", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--out", "out", type=click.Path(path_type=Path), required=True,
              help="Result: .nc (NetCDF) or .zarr; an unfinished sweep of the same file resumes.")
@click.option("--scheduler", default=None, help="Address of a running Dask scheduler (tls://host:port with "
              "--tls-ca-file/--tls-cert/--tls-key, or tcp://host:port: unauthenticated, with a warning); "
              "default: a local cluster of one process per core, TLS with credentials made for it.")
@_tls
@click.option("--workers", type=int, default=None, help="Worker processes of the local cluster (default: one per core).")
@click.option("--overwrite", is_flag=True, help="Replace a result (or unfinished points) of another sweep.")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def sweep_cmd(sweep_file, out, scheduler, tls_ca_file, tls_cert, tls_key, workers, overwrite, no_progress):
    """Run the sweep of SWEEP_FILE (TOML: a base config, [sweep], [task], [[axis]]; see errbudget.sweeps).

    Each point is stored as it finishes; run the same command again after an
    interruption and only the missing points are computed. A point that fails is
    recorded with its message (variable 'error') and the sweep goes on; the last
    line says how many failed. When every point fails the result is still written
    (with the messages), and the command prints one line (Error: and the
    first message) and exits with code 1 (2 is for input refused before anything
    runs).

    The local cluster accepts only connections that present the credential made for
    it (mutual TLS), so other users of the machine cannot run code on it. A real
    cluster: --scheduler tls://host:port with --tls-ca-file, --tls-cert and
    --tls-key (or the distributed.comm.tls keys of Dask's configuration); a tcp:// scheduler
    runs with a warning: anyone who can reach its port can run code on its workers.
    """
    from .sweeps import load_sweep, sweep

    with _input_errors():
        if workers is not None and workers < 1:
            raise ValueError(f"option --workers: expected an integer >= 1, got {workers}")
        security = _security_from_options(scheduler, tls_ca_file, tls_cert, tls_key)
        spec = load_sweep(sweep_file)
        _will_write(out)
        with _cluster_errors(security is not None):  # the library names its parameters; here they are options
            ds = sweep(spec, out, scheduler=scheduler, n_workers=workers, overwrite=overwrite,
                       progress=not no_progress, security=security)
    messages = ds["error"].values.ravel()
    failed, n = int((messages != "").sum()), messages.size
    if failed == n:
        first = next(m for m in messages if m)
        e = click.ClickException(f"sweep {spec.task}: all {n} points failed (written: {out}); the first: {first}")
        e.exit_code = 1
        raise e
    click.echo(f"sweep {spec.task}: {n} points, {failed} with an error; dimensions "
               + ", ".join(f"{k} {v}" for k, v in ds.sizes.items()))
    if failed:
        click.echo(f"written: {out} ({failed} of {n} points failed: their messages are in variable 'error')")
    else:
        _wrote([out])


@main.command("design", short_help="Optimal sensor positions (cvxpy), written as a config.")
@click.option("--n", "n_sensors", type=int, required=True,
              help="Number of sensors: triads (>= 4), or single-axis elements (>= 9) with --kind single.")
@click.option("--radius", type=float, default=None, help="Region: a sphere of this radius, m.")
@click.option("--box", type=(float, float, float), default=None, help="Region: a box of these half-sides, m.")
@click.option("--objective", type=click.Choice(["A", "D", "E"]), default="A", show_default=True,
              help="Criterion on the omega information.")
@click.option("--omega", "omega_dirs", type=click.Choice(["average", "worst"]), default="average", show_default=True,
              help="Over 12 spread omega directions: their average, or the worst.")
@click.option("--candidates", type=int, default=1000, show_default=True, help="Candidate positions.")
@click.option("--kind", type=click.Choice(["triads", "single"]), default="triads", show_default=True,
              help="Three-axis sensors, or single-axis elements with free directions.")
@click.option("--criterion", type=click.Choice(["fisher", "budget"]), default="fisher", show_default=True,
              help="On the omega Fisher information, or on the linearised noise budget (objective A).")
@click.option("--sigma", type=float, default=None,
              help="White noise per element, m/s^2, at which the bound on omega (rad/s) is printed [default: the "
                   "paper's 7.6e-5/sqrt(3) = 4.388e-05 m/s^2].")
@click.option("--w", "w", type=float, default=1.0, show_default=True,
              help="|omega|, rad/s, at which the bound on omega is printed.")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed of the candidates and roundings.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default="design.toml", show_default=True,
              help="Config file to write: [array] of the design (read by simulate and budget).")
@_FORCE
def design_cmd(n_sensors, radius, box, objective, omega_dirs, candidates, kind, criterion, sigma, w, seed, out,
               force):
    """Choose the positions (and directions) of N sensors: convex relaxation, rounding, local refinement.

    The criteria are printed as computed (unit noise, the region's size, |omega| = 1),
    then in physical units: the Cramer-Rao bound on the rms error of omega_hat in rad/s
    at --sigma and --w (over the same omega directions), the standard layouts in the
    same sphere (tetrahedron, octahedron, cube, the paper's; gain = their bound over
    the design's) and the solver's status of the relaxation; the config's comment
    lines repeat them. An existing --out file is refused (before the optimisation)
    unless --force.
    """
    from ._io import check_writable, write_text
    from ._validate import as_positive
    from .analysis.design import ALREADY_OPTIMAL, PAPER_SIGMA, bounding_sphere, compare_layouts, layouts_text, optimize

    with _input_errors():
        check_writable(out, force, "option --out")
        _will_write(out)
        if (radius is None) == (box is None):
            raise ValueError("option --radius / --box: give exactly one region")
        sigma = PAPER_SIGMA if sigma is None else as_positive(sigma, "option --sigma", "m/s^2")
        w = as_positive(w, "option --w", "rad/s")
        region = ("sphere", radius) if radius is not None else ("box", box)
        d = optimize(n_sensors, region, objective, omega_dirs, n_candidates=candidates, seed=seed, kind=kind,
                     criterion=criterion)
        arr = d.array
        try:
            table = compare_layouts(d, radius, sigma, w, omega_dirs)
        except ValueError as exc:  # sigma or w beyond the range where the bound is a float
            raise ValueError(f"option --sigma / --w: {exc}") from None
        rms = table[0].rms_bound_rad_s
        over = f"{'the worst' if omega_dirs == 'worst' else 'the average'} of 12 omega directions"
        R = radius if radius is not None else bounding_sphere(arr.sensor_positions)[1]  # compare_layouts' sphere
        phys = [f"rms bound on omega: {rms:.4e} rad/s (Cramer-Rao, per sample; {over}, at sigma = {sigma:.4g} "
                f"m/s^2 per element and |omega| = {w:g} rad/s)"]
        if criterion == "fisher" and objective == "A":
            phys.append("  = sqrt(refined) x sigma / |omega|: the criteria above are at sigma = 1 m/s^2 and "
                        "|omega| = 1 rad/s, for the region's size; the bound scales as sigma / (|omega| size)")
        elif criterion == "budget":
            phys.append(f"  the rotated-frame estimator's white-noise rms, sqrt(refined) x sigma / |omega| = "
                        f"{np.sqrt(d.refined) * sigma / w:.4e} rad/s; both scale as sigma / (|omega| size)")
        else:
            phys.append(f"  (objective {objective} is a criterion on the omega information, not this bound; the "
                        "bound scales as sigma / (|omega| size))")
        where = f"the sphere of radius {R:g} m" + ("" if radius is not None else " that bounds the design")
        phys.append(f"layouts in {where}, at the same sigma and |omega| (gain = a layout's rms bound / the design's; "
                    "more sensors lower the bound, about as 1/sqrt(N)):")
        phys += layouts_text(table)
        same = [r for r in table[1:] if (r.n_sensors, r.n_elements) == (arr.n_sensors, arr.n_elements)
                and r.gain <= ALREADY_OPTIMAL]
        for r in same:
            phys.append(f"the {r.name} (as many sensors) is already optimal (gain {r.gain:.2f}x): the design does "
                        "not improve on it")
        phys.append(f"solver: {d.solver}, relaxation status {d.status}, " +
                    (f"certified: its optimum is within {d.gap:.2g} (relative) of 'relaxed'" if d.verified else
                     f"not certified (gap {d.gap:.2g}): 'relaxed' is a lower bound only to that accuracy"))
        rows = lambda m: "[" + ", ".join("[" + ", ".join(f"{v:.12g}" for v in r) + "]" for r in m) + "]"  # noqa: E731
        text = [f"# errbudget design: {arr.name}",
                f"# objective {objective} ({omega_dirs} over omega directions): relaxed {d.relaxed:.6g}, "
                f"rounded {d.rounded:.6g}, refined {d.refined:.6g}"] + ["# " + line for line in phys] + [
                "[array]", 'layout = "elements"', f"positions = {rows(arr.positions)}",
                f"directions = {rows(arr.directions)}", f"sensor = [{', '.join(map(str, arr.sensor))}]"]
        if arr.mode == "nonlinear":
            text += ["nonlinear = true", "", "[run]", 'estimator = "ml"']
        text.append("")
        write_text(out, "\n".join(text), overwrite=force, name="option --out")
    click.echo(f"{arr.name}: objective {objective} relaxed {d.relaxed:.6g}, rounded {d.rounded:.6g}, "
               f"refined {d.refined:.6g}")
    for p in arr.sensor_positions:
        click.echo("  " + " ".join(f"{v:+.4f}" for v in p))
    for line in phys:
        click.echo(line)
    _wrote([out])


_OUT = click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default="reports/paper",
                    show_default=True, help="Directory for the CSV, PNG and Markdown files.")
_SEED = click.option("--seed", type=int, default=0, show_default=True, help="Random seed.")
_QUIET = click.option("--no-progress", is_flag=True, help="No progress bars on stderr.")
_PAPER_ALL = "errbudget.paper.command"  # ctx.meta key: the command line of ``paper all``, for its files


def _wrote(paths):
    click.echo("written: " + ", ".join(str(p) for p in paths))


def _command_line(name, **options):
    """The command line the files of ``paper <name>`` record (their provenance).

    Every option that changes what is written, defaults included; not ``--out`` or
    ``--no-progress``. Under ``paper all`` the files record that command instead.
    """
    ctx = click.get_current_context(silent=True)
    if ctx is not None and ctx.meta.get(_PAPER_ALL):
        return ctx.meta[_PAPER_ALL]
    parts = ["errbudget", "paper", name]
    for key, value in options.items():
        if value is True:
            parts.append(f"--{key}")
        elif value is not False and value is not None:
            parts += [f"--{key}", repr(value) if isinstance(value, float) else str(value)]
    return " ".join(parts)


_PAPER_BATCH = "errbudget.paper.batch"  # ctx.meta key: the PlanBatch of ``paper all``, when on a cluster


def _paper_plan(name, **kw):
    """The plan of ``paper <name>`` for its options (:mod:`errbudget.experiments.plan`)."""
    from .experiments import paper, resolution, scaling

    if name == "fig3a":
        return paper.fig3a_plan(duration=kw["duration"], dt=kw["dt"], seed=kw["seed"], axis=kw["axis"])
    if name == "fig3b":
        return paper.fig3b_plan(duration=kw["duration"], dt=kw["dt"], seed=kw["seed"])
    if name == "directions":
        return paper.directions_plan(n_sets=kw["n_sets"], w=kw["w"], seed=kw["seed"])
    if name == "scaling":
        return scaling.scaling_plan(duration=kw["duration"], dt=kw["dt"], seed=kw["seed"])
    return resolution.fig4_study_plan(quick=kw["quick"])


def _paper_key(name, **kw):
    return (name, tuple(sorted(kw.items())))


def _paper_result(name, progress, **kw):
    """The record of ``paper <name>``: from the batch of ``paper all`` when it runs on a cluster, else its
    plan run here."""
    ctx = click.get_current_context(silent=True)
    batch = ctx.meta.get(_PAPER_BATCH) if ctx is not None else None
    key = _paper_key(name, **kw)
    if batch is not None and key in batch.plans:
        return batch.result(key)
    return _paper_plan(name, **kw).run(progress)


@main.group("paper", short_help="The seed paper's experiments (Fig. 3a, 3b and 4, directions, scaling, all).")
def paper_group():
    """The seed paper's experiments, at full scale unless told otherwise.

    Shettell & Dumke, Sec. "Long-term stability": the paper's layout (l = 1 m) and
    sensors (noise 7.6e-5/sqrt(3) m/s^2, drift 5.9e-7 m/s^2/day, worst case). Every
    file records the errbudget version, the code's git commit and this command line.
    """


@paper_group.command("fig3a", short_help="Fig. 3a: the total Allan deviation at three rates, and its table.")
@click.option("--duration", type=float, default=2e6, show_default="2e6", help="T of each run, s.")
@click.option("--dt", type=float, default=0.25, show_default=True, help="Sample interval, s.")
@click.option("--axis", type=click.Choice(["worst", "along"]), default="worst", show_default=True,
              help="Axis u of the drift pattern: the worst one, or along omega.")
@_SEED
@_OUT
@_QUIET
@_FORCE
def fig3a_cmd(duration, dt, axis, seed, out_dir, no_progress, force):
    """Fig. 3a: total Allan deviation for w = 0.05, 0.5, 5 rad/s and the datasheet table."""
    from .report.paper import fig3a_files, write_fig3a

    with _input_errors():
        name = _fig3a_name(axis)
        _check_outputs(out_dir, fig3a_files(name), force)
        res = _paper_result("fig3a", not no_progress, duration=duration, dt=dt, seed=seed, axis=axis)
        paths = write_fig3a(res, out_dir, name, overwrite=force,
                            command=_command_line("fig3a", duration=duration, dt=dt, axis=axis, seed=seed))
    click.echo(_fig3a_text(res))
    _wrote(paths)
    return res


def _fig3a_name(axis):
    """Stem of the Fig. 3a files for a drift axis."""
    return "fig3a" if axis == "worst" else f"fig3a_{axis}"


def _fig3a_text(res):
    head = f"{'w_rad_s':>8}  {'arw':>10}  {'tau_min_s':>9}  {'drift_allan':>11}  {'drift_fit':>11}  {'ratio':>6}"
    body = []
    for r in res.rows():
        ratio = "" if r["drift_ratio_to_next_w"] is None else f"{r['drift_ratio_to_next_w']:.3f}"
        body.append(f"{r['w_rad_s']:>8g}  {_g(r['arw_rad_s_sqrtHz']):>10}  {r['tau_min_s']:>9.3g}  "
                    f"{_g(r['drift_allan_rad_s_day']):>11}  {_g(r['drift_fit_rad_s_day']):>11}  {ratio:>6}")
    return "\n".join(["Fig. 3a (drifts in rad/s/day; arw in rad/s/sqrt(Hz))", head] + body)


@paper_group.command("fig3b", short_help="Fig. 3b: the omega_x error against time, constant and random motion.")
@click.option("--duration", type=float, default=2e6, show_default="2e6", help="T of the run, s.")
@click.option("--dt", type=float, default=0.25, show_default=True, help="Sample interval, s.")
@_SEED
@_OUT
@_QUIET
@_FORCE
def fig3b_cmd(duration, dt, seed, out_dir, no_progress, force):
    """Fig. 3b: omega_x error against time, no white noise, constant vs random motion."""
    from .report.paper import fig3b_files, write_fig3b

    with _input_errors():
        _check_outputs(out_dir, fig3b_files(), force)
        res = _paper_result("fig3b", not no_progress, duration=duration, dt=dt, seed=seed)
        paths = write_fig3b(res, out_dir, overwrite=force,
                            command=_command_line("fig3b", duration=duration, dt=dt, seed=seed))
    _wrote(paths)
    return res


@paper_group.command("directions", short_help="Random drift directions against the worst case (sqrt(2)).")
@click.option("--n-sets", type=int, default=1000, show_default=True, help="Random direction sets.")
@click.option("--w", type=float, default=5.0, show_default=True, help="|omega|, rad/s.")
@_SEED
@_OUT
@_QUIET
@_FORCE
def directions_cmd(n_sets, w, seed, out_dir, no_progress, force):
    """Random drift directions against the worst case (the paper's sqrt(2))."""
    from .experiments import paper
    from .report.paper import directions_files, write_directions

    with _input_errors():
        _check_outputs(out_dir, directions_files(), force)
        res = _paper_result("directions", not no_progress, n_sets=n_sets, w=w, seed=seed)
        paths = write_directions(res, out_dir, overwrite=force,
                                 command=_command_line("directions", **{"n-sets": n_sets}, w=w, seed=seed))
    f = res.factors()
    click.echo(f"worst/mean random {f['worst_over_mean_random']:.3f}; pattern rms/random rms "
               f"{f['pattern_rms_over_random_rms']:.3f} (sqrt(2) = {paper.PAPER_RANDOM_DIRECTIONS_FACTOR:.3f}); "
               f"n = {f['n']}")
    _wrote(paths)
    return res


@paper_group.command("scaling", short_help="The scaling law of the mean error with l and |omega|.")
@click.option("--duration", type=float, default=2e4, show_default="2e4", help="Length of each run, s.")
@click.option("--dt", type=float, default=0.25, show_default=True, help="Sample interval, s.")
@_SEED
@_OUT
@_FORCE
def scaling_cmd(duration, dt, seed, out_dir, force):
    """The scaling law: mean error x l x w / 7.6e-5 for w = 0.05, 0.5, 5 rad/s (noise only)."""
    from ._validate import as_positive
    from .report.scaling import scaling_files, scaling_table, write_scaling

    with _input_errors():
        as_positive(duration, "option --duration", "s"), as_positive(dt, "option --dt", "s")
        _check_outputs(out_dir, scaling_files(), force)
        rows = _paper_result("scaling", False, duration=duration, dt=dt, seed=seed)
        paths = write_scaling(rows, out_dir, overwrite=force,
                              command=_command_line("scaling", duration=duration, dt=dt, seed=seed))
    click.echo("\n".join(scaling_table(rows)))
    _wrote(paths)
    return rows


@paper_group.command("fig4", short_help="Fig. 4: the error against l, delta_r and theta, MC and linearised.")
@click.option("--quick", is_flag=True, help="Reduced scale (5 runs of 500 s, coarse grids): a check, not the paper.")
@_OUT
@_QUIET
@_FORCE
def fig4_cmd(quick, out_dir, no_progress, force):
    """Fig. 4: error against l, delta_r and theta (and theta with gravity), MC and linearised."""
    from .report.resolution import fig4_files, fig4_markdown, write_fig4

    with _input_errors():
        _check_outputs(out_dir, fig4_files(), force)
        study = _paper_result("fig4", not no_progress, quick=quick)
        paths = write_fig4(study, out_dir, overwrite=force, command=_command_line("fig4", quick=quick))
    click.echo(fig4_markdown(study))
    _wrote(paths)
    return study


@paper_group.command("all", short_help="Every part (Fig. 3a, 3b, 4, directions, scaling) and index.html.")
@click.option("--quick", is_flag=True, help="Reduced scale (T = 2e5 s, 200 direction sets): a check, not the paper.")
@_SEED
@_OUT
@_QUIET
@_FORCE
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Worker processes of the local Dask cluster [default: one per core].")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on the Dask cluster of this scheduler (tls://host:port with "
              "--tls-ca-file/--tls-cert/--tls-key, or tcp://host:port: unauthenticated, with a warning) "
              "instead of a local one (TLS with credentials made for it).")
@_tls
@click.option("--serial", is_flag=True, help="Run every part in this process, one call after another (no cluster).")
@click.pass_context
def all_cmd(ctx, quick, seed, out_dir, no_progress, force, workers, scheduler, tls_ca_file, tls_cert, tls_key,
            serial):
    """Everything: Fig. 3a (drift axis worst, and along omega), Fig. 3b, directions, scaling, Fig. 4.

    The parts' independent calls (runs, Monte-Carlo points, linearised curves) are
    submitted at once to a Dask cluster, the engine of errbudget sweep (a local
    one of one process per core, or --scheduler's); --serial runs them here. The
    numbers are the same either way. Then, from the results of those parts,
    index.html (the reproduction table, one row per number the paper states beside
    ours, and every figure, self-contained), reproduction.csv and reproduction.md.
    Existing files are refused (every file of every part checked before the first
    run) unless --force, which is passed to each part. The cluster's security is that
    of errbudget sweep (its --scheduler and --tls-ca-file/--tls-cert/--tls-key options).
    """
    from .report.paper import directions_files, fig3a_files, fig3b_files, index_files, write_index
    from .report.resolution import fig4_files
    from .report.scaling import scaling_files
    from .experiments.engine import PlanBatch

    with _input_errors():
        if serial and (workers is not None or scheduler is not None
                       or any(v is not None for v in (tls_ca_file, tls_cert, tls_key))):
            raise ValueError("option --serial: runs in this process; leave out --workers, --scheduler and "
                             "--tls-ca-file/--tls-cert/--tls-key")
        security = _security_from_options(scheduler, tls_ca_file, tls_cert, tls_key)
        _check_outputs(out_dir, [*fig3a_files(_fig3a_name("worst")), *fig3a_files(_fig3a_name("along")),
                                 *fig3b_files(), *directions_files(), *scaling_files(), *fig4_files(),
                                 *index_files()], force)
    ctx.meta[_PAPER_ALL] = _command_line("all", quick=quick, seed=seed)
    T = 2e5 if quick else 2e6
    parts = [("fig3a", fig3a_cmd, dict(duration=T, dt=0.25, axis="worst", seed=seed)),  # the longest first
             ("fig3a_along", fig3a_cmd, dict(duration=T, dt=0.25, axis="along", seed=seed)),
             ("fig3b", fig3b_cmd, dict(duration=T, dt=0.25, seed=seed)),
             ("directions", directions_cmd, dict(n_sets=200 if quick else 1000, w=5.0, seed=seed)),
             ("scaling", scaling_cmd, dict(duration=2e4, dt=0.25, seed=seed)),
             ("fig4", fig4_cmd, dict(quick=quick))]
    results = {}
    with contextlib.ExitStack() as stack:
        if not serial:
            with _input_errors(), _cluster_errors(security is not None):
                plans = {_paper_key(cmd.name, **kw): _paper_plan(cmd.name, **kw) for _, cmd, kw in parts}
                batch = stack.enter_context(PlanBatch(plans, scheduler=scheduler, n_workers=workers,
                                                      progress=not no_progress, desc="paper all",
                                                      security=security))
            ctx.meta[_PAPER_BATCH] = batch
        for key, cmd, kw in parts:
            quiet = {} if cmd is scaling_cmd else {"no_progress": no_progress or not serial}
            results[key] = ctx.invoke(cmd, **kw, out_dir=out_dir, force=force, **quiet)
        ctx.meta.pop(_PAPER_BATCH, None)
    missing = [k for k, v in results.items() if v is None]
    if missing:  # a part that returns no result (replaced, as in a test): no page from part of the run
        warnings.warn(f"index.html, reproduction.csv and reproduction.md not written: no result from "
                      f"{', '.join(missing)}")
        return None
    with _input_errors():
        paths = write_index(out_dir, command=ctx.meta[_PAPER_ALL], overwrite=force, **results)
    _wrote(paths)
    return results


if __name__ == "__main__":  # pragma: no cover
    main()
