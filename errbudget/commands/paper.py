"""The ``paper`` commands: the seed paper's experiments (Fig. 3a, 3b and 4, directions, scaling, all)."""
from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import click

from ..runspec import RUN_DEFAULTS
from .common import FORCE as _FORCE
from .common import check_outputs as _check_outputs
from .common import cluster_errors as _cluster_errors
from .common import g as _g
from .common import input_errors as _input_errors
from .common import security_from_options as _security_from_options
from .common import tls as _tls
from .common import wrote as _wrote

__all__ = ["all_cmd", "directions_cmd", "fig3a_cmd", "fig3b_cmd", "fig4_cmd", "paper_group", "scaling_cmd"]


#: the paper's sample interval, s: the run's default (:data:`errbudget.runspec.RUN_DEFAULTS`)
_DT = RUN_DEFAULTS["dt"]
_OUT = click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default="reports/paper",
                    show_default=True, help="Directory for the CSV, PNG and Markdown files.")
_SEED = click.option("--seed", type=int, default=RUN_DEFAULTS["seed"], show_default=True, help="Random seed.")
_QUIET = click.option("--no-progress", is_flag=True, help="No progress bars on stderr.")
_PAPER_ALL = "errbudget.paper.command"  # ctx.meta key: the command line of ``paper all``, for its files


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
    from ..experiments import paper, resolution, scaling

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


@click.group("paper", short_help="The seed paper's experiments (Fig. 3a, 3b and 4, directions, scaling, all).")
def paper_group():
    """The seed paper's experiments, at full scale unless told otherwise.

    Shettell & Dumke, Sec. "Long-term stability": the paper's layout (l = 1 m) and
    sensors (noise 7.6e-5/sqrt(3) m/s^2, drift 5.9e-7 m/s^2/day, worst case). Every
    file records the errbudget version, the code's git commit and this command line.
    """


@paper_group.command("fig3a", short_help="Fig. 3a: the total Allan deviation at three rates, and its table.")
@click.option("--duration", type=float, default=2e6, show_default="2e6", help="T of each run, s.")
@click.option("--dt", type=float, default=_DT, show_default=True, help="Sample interval, s.")
@click.option("--axis", type=click.Choice(["worst", "along"]), default="worst", show_default=True,
              help="Axis u of the drift pattern: the worst one, or along omega.")
@_SEED
@_OUT
@_QUIET
@_FORCE
def fig3a_cmd(duration, dt, axis, seed, out_dir, no_progress, force):
    """Fig. 3a: total Allan deviation for w = 0.05, 0.5, 5 rad/s and the datasheet table."""
    from ..report.paper import fig3a_files, write_fig3a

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
@click.option("--dt", type=float, default=_DT, show_default=True, help="Sample interval, s.")
@_SEED
@_OUT
@_QUIET
@_FORCE
def fig3b_cmd(duration, dt, seed, out_dir, no_progress, force):
    """Fig. 3b: omega_x error against time, no white noise, constant vs random motion."""
    from ..report.paper import fig3b_files, write_fig3b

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
    from ..model.paper import PAPER_RANDOM_DIRECTIONS_FACTOR
    from ..report.paper import directions_files, write_directions

    with _input_errors():
        _check_outputs(out_dir, directions_files(), force)
        res = _paper_result("directions", not no_progress, n_sets=n_sets, w=w, seed=seed)
        paths = write_directions(res, out_dir, overwrite=force,
                                 command=_command_line("directions", **{"n-sets": n_sets}, w=w, seed=seed))
    f = res.factors()
    click.echo(f"worst/mean random {f['worst_over_mean_random']:.3f}; pattern rms/random rms "
               f"{f['pattern_rms_over_random_rms']:.3f} (sqrt(2) = {PAPER_RANDOM_DIRECTIONS_FACTOR:.3f}); "
               f"n = {f['n']}")
    _wrote(paths)
    return res


@paper_group.command("scaling", short_help="The scaling law of the mean error with l and |omega|.")
@click.option("--duration", type=float, default=2e4, show_default="2e4", help="Length of each run, s.")
@click.option("--dt", type=float, default=_DT, show_default=True, help="Sample interval, s.")
@_SEED
@_OUT
@_FORCE
def scaling_cmd(duration, dt, seed, out_dir, force):
    """The scaling law: mean error x l x w / 7.6e-5 for w = 0.05, 0.5, 5 rad/s (noise only)."""
    from .._validate import as_positive
    from ..report.scaling import scaling_files, scaling_table, write_scaling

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
    from ..report.resolution import fig4_files, fig4_markdown, write_fig4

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
    from ..report.paper import directions_files, fig3a_files, fig3b_files, index_files, write_index
    from ..report.resolution import fig4_files
    from ..report.scaling import scaling_files
    from ..experiments.engine import PlanBatch

    with _input_errors():
        if serial and (workers is not None or scheduler is not None
                       or any(v is not None for v in (tls_ca_file, tls_cert, tls_key))):
            raise ValueError("option --serial: runs in this process; leave out --workers, --scheduler and "
                             "--tls-ca-file/--tls-cert/--tls-key")
        security = _security_from_options(scheduler, tls_ca_file, tls_cert, tls_key)
        parts_files = [*fig3a_files(_fig3a_name("worst")), *fig3a_files(_fig3a_name("along")), *fig3b_files(),
                       *directions_files(), *scaling_files(), *fig4_files()]
        _check_outputs(out_dir, [*parts_files, *index_files()], force)
    ctx.meta[_PAPER_ALL] = _command_line("all", quick=quick, seed=seed)
    T = 2e5 if quick else 2e6
    parts = [("fig3a", fig3a_cmd, dict(duration=T, dt=_DT, axis="worst", seed=seed)),  # the longest first
             ("fig3a_along", fig3a_cmd, dict(duration=T, dt=_DT, axis="along", seed=seed)),
             ("fig3b", fig3b_cmd, dict(duration=T, dt=_DT, seed=seed)),
             ("directions", directions_cmd, dict(n_sets=200 if quick else 1000, w=5.0, seed=seed)),
             ("scaling", scaling_cmd, dict(duration=2e4, dt=_DT, seed=seed)),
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
    # the page shows the PNG files the parts have just written (not drawn a second time)
    pngs = {name: (Path(out_dir) / name).read_bytes() for name in parts_files if name.endswith(".png")}
    with _input_errors():
        paths = write_index(out_dir, command=ctx.meta[_PAPER_ALL], overwrite=force, pngs=pngs, **results)
    _wrote(paths)
    return results
