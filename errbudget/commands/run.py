"""The commands of one configuration: ``simulate``, ``budget``, ``datasheet``, ``report``."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

import click
import numpy as np

from ..errors import InputError, relabel
from ..estimation.priors import PRIORS
from ..estimation.registry import METHODS
from .common import FORCE as _FORCE
from .common import g as _g
from .common import input_errors as _input_errors
from .common import invocation as _invocation
from .common import vec as _vec
from .common import will_write as _will_write
from .common import wrote as _wrote

__all__ = ["budget_cmd", "datasheet_cmd", "report_cmd", "simulate_cmd"]


class _SampleBar:
    """The bar of ``errbudget simulate`` over a run's samples, on stderr: the ``progress`` callback of
    :func:`errbudget.simulate` (called with each chunk's sample count), drawn from the first chunk on, so that an
    input the run refuses draws no bar.

    Parameters
    ----------
    duration, dt : float
        The run's, s (its ``round(duration / dt)`` samples are the bar's total).
    """

    def __init__(self, duration, dt):
        self._run, self._bar = (duration, dt), None

    def __call__(self, k):
        if self._bar is None:
            from tqdm import tqdm

            from ..analysis.simulation import sample_count

            self._bar = tqdm(total=sample_count(*self._run), unit="sample", unit_scale=True, desc="simulate")
        self._bar.update(k)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.close()


@click.command("simulate", short_help="One run from a TOML config, saved to .npz, .csv or .nc (NetCDF).")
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
    from .._io import check_writable
    from ..config import load_config

    with _input_errors():
        path = Path(out)
        overrides = {"duration": duration, "dt": dt, "seed": seed, "estimator": estimator, "prior": prior}
        cfg = load_config(config, overrides=overrides)  # first: a bad config is told before the heavy imports
        from ..analysis.simulation import STREAM_FORMATS, check_result_path, simulate_to_file
        from ..report.provenance import provenance

        check_result_path(path, "option --out")  # before the run, not after it
        check_writable(path, force, "option --out")
        _will_write(path)
        prov = provenance(_invocation())
        meta = {"made_by": prov.code, "code_commit": prov.commit, "command": prov.command,
                "config": cfg.document()}  # the document before the run: a file that cannot hold it fails now
        # atomic: a temporary file renamed over the target (errbudget._io.atomic_write)
        with _SampleBar(cfg.run["duration"], cfg.run["dt"]) as bar:
            progress = False if no_progress else bar
            if path.suffix.lower() in STREAM_FORMATS:  # each chunk written as it comes
                try:
                    s = simulate_to_file(path, cfg.array, cfg.motion, cfg.errors, **cfg.run, progress=progress,
                                         metadata=meta, overwrite=force)
                except ValueError as exc:  # the motion and the errors are the configuration's (as RunConfig.simulate)
                    from ..config import SIMULATE_LABELS

                    new = relabel(exc, SIMULATE_LABELS)
                    if new is None:
                        raise
                    raise new from None
            else:
                result = cfg.simulate(progress=progress)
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


@click.command("budget", short_help="The linearised error budget of a configuration.")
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
    from ..config import load_config

    with _input_errors():
        cfg = load_config(config)  # first: a bad config is told before the heavy imports
        from ..analysis.linear_budget import budget
        from ..report.tables import budget_markdown, budget_text

        w, a = cfg.motion.sample([0.0])
        from .._validate import as_positive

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
    from ..units import to_si

    label = "option --rates"
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(label, f"expected lo:hi:n (a log-spaced range) or a comma-separated list, got {text!r}")
        lo, hi = (float(to_si(p.strip(), "angular_rate", label, strictly_positive=True)) for p in parts[:2])
        try:
            n = int(parts[2])
        except ValueError:
            raise InputError(label, f"the count n of lo:hi:n must be an integer, got {parts[2]!r}") from None
        if not (hi > lo and 2 <= n <= 1000):
            raise InputError(label, f"expected lo < hi and 2 <= n <= 1000, got {text!r}")
        return np.geomspace(lo, hi, n)
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise InputError(label, "expected at least one rate (rad/s)")
    return np.array([float(to_si(t, "angular_rate", label, strictly_positive=True)) for t in items])


#: the most rates ``datasheet --plot`` draws (one panel each)
MAX_PLOT_RATES = 12


@click.command("datasheet", short_help="The emulated gyroscope's datasheet (analytic Allan budget).")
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

    from .._io import check_writable
    from ..config import load_config

    with _input_errors():
        if plot is not None:
            check_writable(plot, force, "option --plot")
        if json_out is not None:
            check_writable(json_out, force, "option --json")
        _will_write(plot, json_out)
        cfg = load_config(config)  # before the heavy imports: a bad config is told at once
        from ..analysis.allan_budget import FirstOrderWarning, allan_budget
        from ..report.datasheet import allan_figure, datasheet_text
        from ..report.provenance import provenance, save_png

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

        from .._io import write_text
        from ..report.datasheet import datasheet_dict

        data = {"provenance": provenance(_invocation()).lines(),
                **datasheet_dict(b, sheets, cfg.errors, cfg.defaults_for(("dt", "estimator")))}
        write_text(json_out, json.dumps(data, indent=1, allow_nan=False) + "\n", overwrite=force, name="option --json")
    click.echo(text, nl=False)
    if cfg.defaults_for(("dt", "estimator")):
        click.echo(_defaults_line(cfg.defaults_for(("dt", "estimator"))))
    written = [p for p in (plot, json_out) if p is not None]
    if written:
        _wrote(written)


@click.command("report", short_help="The error-budget report: a self-contained web page, Markdown and JSON.")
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
    from ..config import load_config
    from ..report.assessment import check_report_dir
    from ..workflows import report_config

    with _input_errors():
        check_report_dir(out, force, "option --out")
        _will_write(out)
        cfg = load_config(config)
        paths = report_config(cfg, out, mc=mc, force=force, command=_invocation(), optimise=not no_optimise,
                              progress=not no_progress and sys.stderr.isatty())
    a_index = Path(out) / "index.html"
    click.echo(f"report: {a_index} ({a_index.stat().st_size / 1024:.0f} KiB)")
    _wrote(paths)
