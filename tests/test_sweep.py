"""Sweeps on Dask (errbudget.sweep, ``errbudget sweep``): reproducible, resumable, labelled, and their bad input."""
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from errbudget.cli import main
from errbudget.sweeps import load_sweep, point_seed, sweep, sweep_from_dict

sys.path.insert(0, str(Path(__file__).parent))
from _signals import restore_sigint  # noqa: E402

SMALL = """
[sweep]
task = "ensemble"
seed = 7
[task]
members = {members}
[[axis]]
key = "array.l"
values = [0.5, 1.0, 2.0]
[[axis]]
key = "motion.w"
values = [0.5, 1.0]
"""


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _numbers(ds):
    return {v: ds[v].values for v in ds.data_vars if v != "error"}


def _same(a, b):
    na, nb = _numbers(a), _numbers(b)
    return na.keys() == nb.keys() and all(np.array_equal(na[k], nb[k], equal_nan=True) for k in na)


@pytest.fixture(scope="module")
def local_runs(tmp_path_factory):
    """The small sweep on 1 and on 2 local worker processes."""
    d = tmp_path_factory.mktemp("sweep")
    spec = _write(d, SMALL.format(members=400))
    return {n: sweep(spec, d / f"w{n}.nc", n_workers=n, progress=False) for n in (1, 2)}, spec, d


def test_one_and_two_workers_give_the_same_bits(local_runs):
    runs, _, _ = local_runs
    assert _same(runs[1], runs[2])
    assert runs[1]["rms_error_norm"].shape == (3, 2) and runs[1]["rms_error"].dims == ("array_l", "motion_w",
                                                                                      "component")
    assert np.all(runs[1]["error"].values == "")
    # the numbers are the point's own: the ensemble at point 4 (l = 2, w = 0.5) with its SeedSequence
    import errbudget as eb

    spec = load_sweep(local_runs[1])
    cfg = spec.config(4)
    w = cfg.motion.sample([0.0])[0][0]
    e = eb.ensemble(cfg.array, w, cfg.errors, 400, duration=cfg.run["duration"], seed=point_seed(7, 4)).error
    assert runs[1]["rms_error_norm"].values[2, 0] == float(np.sqrt(np.mean(np.linalg.norm(e, axis=1) ** 2)))


def test_the_files_carry_units_long_names_and_the_sweep(local_runs, tmp_path):
    runs, spec, d = local_runs
    ds = xr.open_dataset(d / "w1.nc", engine="h5netcdf")
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs, name
        if name not in ("error", "component"):
            assert "units" in var.attrs, name
    assert ds["array_l"].attrs["units"] == "m" and ds["motion_w"].attrs["units"] == "rad/s"
    assert ds.attrs["seed"] == 7 and ds.attrs["errbudget_version"] and "sweep_digest" in ds.attrs
    assert sweep_from_dict(__import__("json").loads(ds.attrs["sweep"])).digest == load_sweep(spec).digest
    ds.close()
    z = sweep(spec, tmp_path / "w.zarr", n_workers=1, progress=False)
    zz = xr.open_zarr(tmp_path / "w.zarr")
    assert _same(z, runs[1]) and all("long_name" in v.attrs for v in zz.variables.values())


#: the sweep the interruption tests stop and resume: 24 points
_RESUMED = SMALL.format(members=3000).replace("[0.5, 1.0, 2.0]", "[0.5, 1.0, 2.0, 3.0, 4.0, 6.0]").replace(
    "[0.5, 1.0]", "[0.5, 1.0, 1.5, 2.0]")


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """:data:`_RESUMED` run whole, on 2 local workers (shared by both interruptions)."""
    d = tmp_path_factory.mktemp("whole")
    return sweep(_write(d, _RESUMED), d / "whole.nc", n_workers=2, progress=False)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "killed client"])
def test_an_interrupted_sweep_resumes_and_gives_the_same_bits(tmp_path, sig, uninterrupted):
    """Ctrl-C (SIGINT) or SIGKILL of the client at about half, then the same command again: only the missing
    points run, and the result equals an uninterrupted run's bit for bit."""
    spec = _write(tmp_path, _RESUMED)
    out = tmp_path / "r.nc"
    cmd = [sys.executable, "-m", "errbudget", "sweep", str(spec), "--out", str(out), "--workers", "1",
           "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=restore_sigint)
    parts = Path(str(out) + ".parts")
    t0 = time.time()
    while time.time() - t0 < 120 and len(list(parts.glob("p*.json"))) < 12:
        time.sleep(0.05)
    proc.send_signal(sig)
    proc.communicate(timeout=60)
    done = len(list(parts.glob("p*.json")))
    assert not out.exists() and 12 <= done < 24, done
    time.sleep(1.0)  # a killed client's local workers see their parent gone and stop
    r = CliRunner().invoke(main, ["sweep", str(spec), "--out", str(out), "--workers", "2", "--no-progress"])
    assert r.exit_code == 0, r.output
    assert not parts.exists()
    with xr.open_dataset(out, engine="h5netcdf") as resumed:
        assert _same(resumed.load(), uninterrupted)


_NAIVE = """
[sweep]
task = "budget"
[run]
estimator = "naive"
[[axis]]
key = "motion.omega"
values = {values}
"""


def test_a_point_that_raises_is_recorded_and_the_sweep_goes_on(tmp_path):
    # the naive estimator's budget is refused where a component of omega is zero: that point's error, not the sweep's
    text = _NAIVE.format(values="[[0.6, 0.5, 0.4], [1.0, 0.0, 0.0], [0.3, 0.2, 0.9]]")
    ds = sweep(_write(tmp_path, text), tmp_path / "b.nc", n_workers=1, progress=False)
    err = ds["error"].values
    assert err[0] == "" and err[2] == "" and err[1].startswith("ValueError: omega")
    assert np.isfinite(ds["total_rms"].values[[0, 2]]).all() and np.isnan(ds["total_rms"].values[1])


def _cli_sweep(tmp_path, text, name="c"):
    out = tmp_path / f"{name}.nc"
    r = CliRunner().invoke(main, ["sweep", str(_write(tmp_path, text, f"{name}.toml")), "--out", str(out),
                                  "--workers", "1", "--no-progress"])
    return r, out


def test_the_datasheet_task_runs_on_the_default_config(tmp_path):
    """Issue 23.6: its default taus were not multiples of dt, so every point failed (and the command said
    'written', exit 0). Its figures and Allan deviation are the Allan budget's at each point; with dt swept,
    NaN exactly at the taus that are no multiple of the point's dt."""
    from errbudget.analysis.allan_budget import allan_budget

    text = '[sweep]\ntask = "datasheet"\n[[axis]]\nkey = "array.l"\nvalues = [0.5, 1.0]\n'
    r, out = _cli_sweep(tmp_path, text)
    assert r.exit_code == 0, r.output
    assert r.output.splitlines()[-1] == f"written: {out}"
    spec = load_sweep(tmp_path / "c.toml")
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.all(ds["error"].values == "")
        taus = ds["tau"].values
        dt = spec.config(0).run["dt"]
        assert taus[0] == dt and taus[-1] == pytest.approx(1e6 * dt) and np.all(np.diff(taus) > 0)
        assert np.allclose(taus / dt, np.rint(taus / dt), rtol=0, atol=1e-9)
        for i in range(2):
            cfg = spec.config(i)
            b = allan_budget(cfg.array, cfg.errors, cfg.motion.sample([0.0])[0][0], dt=dt)
            assert ds["angle_random_walk"].values[i] == b.datasheet(0).angle_random_walk
            assert ds["sigma_min"].values[i] == b.datasheet(0).sigma_min
            assert np.array_equal(ds["adev"].values[i], b.adev(taus, which="axis")[0])
    text = '[sweep]\ntask = "datasheet"\n[[axis]]\nkey = "run.dt"\nvalues = [0.25, 0.1]\n'
    r, out = _cli_sweep(tmp_path, text, "dt")
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.all(ds["error"].values == "") and np.all(np.isfinite(ds["adev"].values[0]))
        m = ds["tau"].values / 0.1
        multiple = np.abs(m - np.rint(m)) <= 1e-9 * m
        assert 0 < multiple.sum() < len(m)
        assert np.array_equal(np.isfinite(ds["adev"].values[1]), multiple)




def test_a_sweep_whose_every_point_fails_exits_1_on_one_line(tmp_path):
    """Issue 23.6: it printed 'written' and exited 0. The naive estimator is refused where a component of omega is
    zero: every point fails; one line, exit code 1, the file still written with the messages."""
    r, out = _cli_sweep(tmp_path, _NAIVE.format(values="[[1.0, 0.0, 0.0], [0.0, 0.5, 0.5]]"))
    assert r.exit_code == 1, r.output
    assert r.output.count("\n") == 1 and r.output.startswith("Error: sweep budget: all 2 points failed"), r.output
    assert "ValueError: omega" in r.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert np.all(np.char.startswith(ds["error"].values.astype(str), "ValueError: omega"))


def test_a_sweep_with_some_failed_points_says_how_many_on_its_last_line(tmp_path):
    r, out = _cli_sweep(tmp_path, _NAIVE.format(values="[[0.6, 0.5, 0.4], [1.0, 0.0, 0.0], [0.3, 0.2, 0.9]]"))
    assert r.exit_code == 0, r.output
    lines = r.output.splitlines()
    assert lines[0].startswith("sweep budget: 3 points, 1 with an error")
    assert lines[-1] == f"written: {out} (1 of 3 points failed: their messages are in variable 'error')"


def test_sampled_designs(tmp_path):
    text = """
[sweep]
task = "budget"
sampling = "sobol"
points = 8
seed = 1
[sensors]
drift_per_day = 0.0
[[axis]]
key = "sensors.resolution"
lo = 1e-5
hi = 1e-3
scale = "log"
[[axis]]
key = "motion.w"
lo = 0.5
hi = 2.0
"""
    spec = load_sweep(_write(tmp_path, text))
    vals = np.array(spec.point_values())
    assert vals.shape == (8, 2) and np.all((vals[:, 0] >= 1e-5) & (vals[:, 0] <= 1e-3))
    assert np.array_equal(vals, np.array(load_sweep(_write(tmp_path, text, "t.toml")).point_values()))
    ds = sweep(spec, tmp_path / "q.nc", n_workers=1, progress=False)
    assert ds["total_rms"].dims == ("point",) and ds["sensors_resolution"].attrs["units"] == "m/s^2"
    # without drift the linearised error is proportional to the resolution / |omega|
    k = ds["total_rms"].values * ds["motion_w"].values / ds["sensors_resolution"].values
    assert np.allclose(k, k[0], rtol=1e-9)


# --------------------------------------------------------------------------------------------- bad input
def _error(tmp_path, text, *extra):
    r = CliRunner().invoke(main, ["sweep", str(_write(tmp_path, text)), "--out", str(tmp_path / "o.nc"), *extra])
    assert r.exit_code == 2 and r.output.startswith("Error: ") and r.output.count("\n") == 1, r.output
    return r.output


def test_bad_axes_are_named(tmp_path):
    head = '[sweep]\ntask = "budget"\n'
    out = _error(tmp_path, head + '[[axis]]\nkey = "array.foo"\nvalues = [1]\n')
    assert "sweep axis 'array.foo'" in out and "unknown key" in out
    out = _error(tmp_path, head + '[[axis]]\nkey = "array.l"\nvalues = []\n')
    assert "sweep axis 'array.l' values: expected a non-empty list" in out
    out = _error(tmp_path, head + '[[axis]]\nkey = "array.l"\nvalues = [1.0, -2.0]\n')
    assert "sweep point 1 (array.l = -2)" in out and "config [array] l" in out
    out = _error(tmp_path, '[sweep]\ntask = "nothing"\n[[axis]]\nkey = "array.l"\nvalues = [1.0]\n')
    assert "task: expected one of" in out
    assert not (tmp_path / "o.nc").exists() and not (tmp_path / "o.nc.parts").exists()


def test_an_unreachable_scheduler_is_a_clear_error_within_a_timeout(tmp_path, monkeypatch):
    import socket

    from errbudget.experiments import engine

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    # it returns (the connection's timeout ends it: CONNECT_TIMEOUT, 10 s, set to 2 s here), with a clear error
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 2.0)
    out = _error(tmp_path, SMALL.format(members=100), "--scheduler", f"tcp://127.0.0.1:{port}")
    assert out.startswith("Error: option --scheduler: cannot reach") and "within 2 s" in out


def test_an_output_of_another_sweep_is_refused_unless_overwrite(tmp_path):
    first = _write(tmp_path, SMALL.format(members=100), "a.toml")
    second = _write(tmp_path, SMALL.format(members=200), "b.toml")
    out = tmp_path / "o.nc"
    assert CliRunner().invoke(main, ["sweep", str(first), "--out", str(out), "--workers", "1",
                                     "--no-progress"]).exit_code == 0
    before = out.read_bytes()
    r = CliRunner().invoke(main, ["sweep", str(second), "--out", str(out), "--workers", "1", "--no-progress"])
    assert r.exit_code == 2 and r.output.startswith("Error: option --out:") and "another sweep" in r.output
    assert out.read_bytes() == before
    r = CliRunner().invoke(main, ["sweep", str(second), "--out", str(out), "--workers", "1", "--no-progress",
                                  "--overwrite"])
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert '"members": 200' in ds.attrs["sweep"]


def test_a_real_cluster_through_scheduler_survives_a_killed_worker(tmp_path):
    """A scheduler and two workers as separate processes on 127.0.0.1 (tests/_cluster.py); the sweep runs through
    --scheduler, one worker is killed (SIGKILL) when about a third of the points are in, the sweep completes on the
    other, and its numbers equal the local run's bit for bit."""
    import threading

    from _cluster import Cluster, require_dask

    require_dask()
    spec = _write(tmp_path, SMALL.format(members=3000).replace("[0.5, 1.0, 2.0]", "[0.5, 1.0, 2.0, 3.0, 4.0, 6.0]")
                  .replace("[0.5, 1.0]", "[0.5, 1.0, 1.5, 2.0]"))
    out = tmp_path / "c.nc"
    parts = Path(str(out) + ".parts")
    with Cluster(n_workers=2) as cl:
        killed = {}

        def kill_at_a_third():
            t0 = time.time()
            while time.time() - t0 < 120 and len(list(parts.glob("p*.json"))) < 8:
                time.sleep(0.02)
            killed["pid"] = cl.kill_worker(0)
            killed["done"] = len(list(parts.glob("p*.json")))

        th = threading.Thread(target=kill_at_a_third)
        th.start()
        r = CliRunner().invoke(main, ["sweep", str(spec), "--out", str(out), "--scheduler", cl.address,
                                      "--no-progress"])
        th.join()
        assert r.exit_code == 0, r.output
        assert killed["pid"] and 8 <= killed["done"] < 24, killed
        cl.wait_for_worker_count(1)  # the scheduler has dropped the killed worker
        assert len(cl.worker_info()) == 1
    local = sweep(spec, tmp_path / "local.nc", n_workers=2, progress=False)
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert _same(ds.load(), local) and np.all(ds["error"].values == "")
