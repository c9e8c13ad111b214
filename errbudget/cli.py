"""The ``errbudget`` command.

``errbudget simulate [CONFIG.toml]``
    One run from a TOML configuration (:mod:`errbudget.config`; no file = the
    paper's run), written to an ``.npz`` file, with a summary on stdout.
``errbudget paper``
    The paper's layout and sensors at constant ``omega = w (1,1,1)/sqrt(3)`` for
    w = 0.05, 0.5, 5 rad/s: a table of the mean error, the scaling-law constant and
    a crude drift indicator, and one ``.npz`` per w plus ``summary.txt``.
``errbudget --version``

Errors in the input (ValueError, TypeError, OSError from the library or the
configuration) are shown as one line ``Error: ...`` with exit code 2.
"""
from __future__ import annotations

import contextlib
from pathlib import Path

import click
import numpy as np

from . import __version__
from ._validate import as_positive
from .config import PRIORS, describe_errors, load_config
from .estimators import METHODS
from .geometry import Array
from .motion import ConstantRotation
from .sensors import PAPER_RESOLUTION, SensorErrors
from .simulate import simulate as _simulate

__all__ = ["main", "InputError", "PAPER_W", "paper_rows"]

#: |omega| of the ``paper`` command's runs, rad/s
PAPER_W = (0.05, 0.5, 5.0)


class InputError(click.ClickException):
    """A bad input reported as ``Error: <message>`` on one line, exit code 2."""

    exit_code = 2

    def __init__(self, message):
        super().__init__(" ".join(str(message).split()))


@contextlib.contextmanager
def _input_errors():
    """Turn the library's ValueError/TypeError (and file errors) into :class:`InputError`."""
    try:
        yield
    except (ValueError, TypeError) as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        raise InputError(f"{where}{exc.strerror or exc}") from None


def _g(x):
    """4 significant digits, exponent form: ``7.215e-05``."""
    return f"{x:.3e}"


def _vec(v):
    return "[" + ", ".join(_g(x) for x in v) + "]"


def _npz_path(out):
    """The file ``numpy.savez`` writes for ``out`` (it appends ``.npz`` when missing)."""
    out = Path(out)
    return out if out.suffix == ".npz" else out.with_name(out.name + ".npz")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="errbudget")
def main():
    """Error budgets for accelerometer arrays used as gyroscopes (after Shettell & Dumke)."""


@main.command("simulate", short_help="One run from a TOML config, saved to .npz.")
@click.argument("config", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--out", "out", type=click.Path(dir_okay=False, path_type=Path), default="errbudget-run.npz",
              show_default=True, help="Result file (.npz).")
@click.option("--duration", type=float, default=None, help="Run length T, s (overrides [run] duration).")
@click.option("--dt", type=float, default=None, help="Sample interval, s (overrides [run] dt).")
@click.option("--seed", type=int, default=None, help="Random seed (overrides [run] seed).")
@click.option("--estimator", type=click.Choice(sorted(METHODS)), default=None,
              help="Estimator (overrides [run] estimator).")
@click.option("--prior", type=click.Choice(PRIORS), default=None,
              help="A-priori direction (overrides [run] prior; 'gyro' uses [run] gyro_noise, rad/s).")
@click.option("--no-progress", is_flag=True, help="No progress bar on stderr.")
def simulate_cmd(config, out, duration, dt, seed, estimator, prior, no_progress):
    """Simulate one run from CONFIG (TOML; default: the paper's run) and save it.

    The summary gives the error omega_hat - omega in rad/s: the mean of its norm, its
    rms and mean per component, and the number of samples with omega_hat . omega < 0
    (sign flips).
    """
    with _input_errors():
        overrides = {"duration": duration, "dt": dt, "seed": seed, "estimator": estimator, "prior": prior}
        cfg = load_config(config, overrides=overrides)
        result = cfg.simulate(progress=not no_progress)
        path = _npz_path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        result.save(path)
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
        f"sign flips:                {s['sign_flips']}",
        f"written:     {path}",
    ]
    click.echo("\n".join(lines))


def paper_rows(duration=2e4, dt=0.25, seed=0, l=1.0, ws=PAPER_W, out_dir=None):
    """Run the ``paper`` command's simulations and return its table rows.

    Parameters
    ----------
    duration : float
        T of each run, s.
    dt : float
        Sample interval, s.
    seed : int
        Random seed (the same for every w).
    l : float
        Separation of the paper's layout, m.
    ws : sequence of float
        ``|omega|`` of each run, rad/s; ``omega = w (1,1,1)/sqrt(3)``.
    out_dir : path-like, optional
        If given, each run is saved there as ``w<w>.npz``.

    Returns
    -------
    list of dict
        Per w: ``w`` (rad/s), ``mean_error`` (mean ``|omega_hat - omega|``, rad/s),
        ``scaling`` (``mean_error * l * w / 7.6e-5``, with 7.6e-5 m/s^2 the
        resolution: the paper's scaling-law constant, dimensionless), ``drift`` (mean
        error norm over the last 10 % of the run minus over the first 10 %, rad/s)
        and ``drift_sigma`` (its standard error from the scatter of the error norm,
        rad/s: a drift smaller than a few ``drift_sigma`` is not resolved).
    """
    array = Array.paper(l)
    errors = SensorErrors.paper()
    rows = []
    for w in ws:
        r = _simulate(array, ConstantRotation.paper(w), errors, duration=duration, dt=dt, prior="self", seed=seed)
        en = np.linalg.norm(r.error, axis=1)
        k = max(1, len(en) // 10)
        first, last = en[:k], en[-k:]
        rows.append({
            "w": float(w),
            "mean_error": float(en.mean()),
            "scaling": float(en.mean() * l * w / PAPER_RESOLUTION),
            "drift": float(last.mean() - first.mean()),
            "drift_sigma": float(np.sqrt((first.var() + last.var()) / k)),
            "samples": len(en),
        })
        if out_dir is not None:
            r.save(Path(out_dir) / f"w{w:g}.npz")
    return rows


def _paper_table(rows):
    head = f"{'w_rad_s':>8}  {'mean_err_rad_s':>14}  {'err*l*w/7.6e-5':>14}  {'drift_rad_s':>11}  {'drift_sigma':>11}"
    body = [f"{r['w']:>8g}  {_g(r['mean_error']):>14}  {r['scaling']:>14.4f}  {_g(r['drift']):>11}  "
            f"{_g(r['drift_sigma']):>11}" for r in rows]
    return head, body


@main.command("paper", short_help="The paper's run at w = 0.05, 0.5, 5 rad/s: error table.")
@click.option("--duration", type=float, default=2e4, show_default=True, help="Length of each run, s.")
@click.option("--dt", type=float, default=0.25, show_default=True, help="Sample interval, s.")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed (the same for every w).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default="reports/paper-run",
              show_default=True, help="Directory for w<w>.npz and summary.txt.")
def paper_cmd(duration, dt, seed, out_dir):
    """The paper's layout (l = 1 m) and sensors at omega = w (1,1,1)/sqrt(3), w = 0.05, 0.5, 5 rad/s.

    Sensors: resolution 7.6e-5 m/s^2 (noise 7.6e-5/sqrt(3) per element), drift
    5.9e-7 m/s^2/day in the worst-case directions; estimator 'rotated', prior 'self'.
    Prints, per w: the mean |omega_hat - omega| (rad/s); that times l w / 7.6e-5
    (the paper's scaling-law constant); the mean error norm over the last 10 % of
    the run minus over the first 10 % (a crude drift indicator, rad/s) and its
    standard error from the noise alone.
    """
    with _input_errors():
        as_positive(duration, "option --duration", "s"), as_positive(dt, "option --dt", "s")
        out_dir.mkdir(parents=True, exist_ok=True)
        rows = paper_rows(duration=duration, dt=dt, seed=seed, out_dir=out_dir)
    head, body = _paper_table(rows)
    n = rows[0]["samples"]
    notes = [
        f"# errbudget {__version__} paper: {Array.paper(1.0)!r}, omega = w (1,1,1)/sqrt(3)",
        f"# sensors: {describe_errors(SensorErrors.paper())}",
        f"# run: duration {duration:g} s, dt {dt:g} s ({n} samples), estimator rotated, prior self, seed {seed}",
        "# err*l*w/7.6e-5: mean error norm x l x w / resolution (paper's scaling-law constant)",
        "# drift: mean error norm over the last 10 % minus the first 10 %; drift_sigma: its 1-sigma noise",
        "# " + head.lstrip(),
    ]
    text = "\n".join(notes + body) + "\n"
    (out_dir / "summary.txt").write_text(text)
    click.echo("\n".join([head] + body))
    click.echo(f"written: {out_dir}/summary.txt and {', '.join(f'w{w:g}.npz' for w in PAPER_W)}")


if __name__ == "__main__":  # pragma: no cover
    main()
