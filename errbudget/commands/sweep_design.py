"""The commands ``sweep`` (a parameter sweep on Dask) and ``design`` (optimal sensor positions)."""
from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from .common import FORCE as _FORCE
from .common import cluster_errors as _cluster_errors
from .common import input_errors as _input_errors
from .common import security_from_options as _security_from_options
from .common import tls as _tls
from .common import will_write as _will_write
from .common import wrote as _wrote

__all__ = ["design_cmd", "sweep_cmd"]


@click.command("sweep", short_help="A parameter sweep on Dask, written as NetCDF or Zarr.")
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
    from ..sweeps import load_sweep, sweep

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


@click.command("design", short_help="Optimal sensor positions (cvxpy), written as a config.")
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
    from .._io import check_writable, write_text
    from .._validate import as_positive
    from ..analysis.design import ALREADY_OPTIMAL, bounding_sphere, compare_layouts, layouts_text, optimize
    from ..model.paper import PAPER_SIGMA
    from ..config.toml import toml_document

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
        tables = {"array": {"layout": "elements", "positions": arr.positions.tolist(),
                            "directions": arr.directions.tolist(), "sensor": [int(s) for s in arr.sensor]}}
        if arr.mode == "nonlinear":
            tables["array"]["nonlinear"] = True
            tables["run"] = {"estimator": "ml"}
        comments = [f"errbudget design: {arr.name}",
                    f"objective {objective} ({omega_dirs} over omega directions): relaxed {d.relaxed:.6g}, "
                    f"rounded {d.rounded:.6g}, refined {d.refined:.6g}"] + phys
        text = toml_document(tables, comments, float_format=".12g")  # the config's writer; 12 digits as before
        write_text(out, text, overwrite=force, name="option --out")
    click.echo(f"{arr.name}: objective {objective} relaxed {d.relaxed:.6g}, rounded {d.rounded:.6g}, "
               f"refined {d.refined:.6g}")
    for p in arr.sensor_positions:
        click.echo("  " + " ".join(f"{v:+.4f}" for v in p))
    for line in phys:
        click.echo(line)
    _wrote([out])
