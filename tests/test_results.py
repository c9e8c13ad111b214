"""Result files (issue 12): ``errbudget simulate --out run.nc`` streams NetCDF4 chunk by chunk, and
``eb.load`` / ``errbudget.results.load_config_of`` read any result file back with the configuration
that made it, so that a run rebuilt from its file repeats it bit for bit."""
import json
import os
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import errbudget as eb
import errbudget.analysis.simulation as sim
from errbudget.analysis.simulation import NC_VARIABLES, simulate_to_file
from errbudget.cli import main
from errbudget.config import config_from_dict, load_config
from errbudget.results import load, load_config_of, metadata_of

#: a configuration that exercises the document: quantities with units, a random motion, every kind of key
CONFIG = """
[array]
layout = "file"
file = "heads.toml"

[motion]
kind = "random"
w = "30 deg/s"
timescale = 20.0
seed = 3

[sensors]
noise_density = "25 ug/sqrt(Hz)"
drift_per_day = 2.0e-6
drift_direction = "random"
misalignment = "10 urad"
bias_instability = { size = "15 ug", tau_min = "1 s", tau_max = "1e5 s" }

[run]
duration = "40 s"
dt = "250 ms"
prior = "gyro"
gyro_noise = 1e-3
seed = 4
chunk = 37
"""


def _heads_toml(seed=11):
    """An ``[array] file``: the paper's positions, sensing directions off unit length (written as a user might),
    so that inlining ``Array.directions`` (normalised once) would not give the same floats when normalised again."""
    rng = np.random.default_rng(seed)
    pos = eb.Array.paper(0.5).positions
    dirs = np.eye(3)[np.arange(12) % 3] * 2.0 + 0.3 * rng.normal(size=(12, 3))
    rows = lambda a: "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in r) + "]" for r in a) + "]"  # noqa: E731
    return (f'name = "skewed heads"\npositions = {rows(pos)}\ndirections = {rows(dirs)}\n'
            f"sensor = {(np.arange(12) // 3).tolist()}\n")


@pytest.fixture
def config_file(tmp_path):
    (tmp_path / "heads.toml").write_text(_heads_toml())
    path = tmp_path / "run.toml"
    path.write_text(CONFIG)
    return path


def run(args):
    return CliRunner().invoke(main, args, catch_exceptions=False)


def _arrays_of(path):
    """The run's arrays from a result file of any format, as a dict of (n, 3) arrays and t (n,)."""
    data = load(path)
    if isinstance(data, xr.Dataset):
        with data:
            return {k: data[k].values for k in ("t", "omega", "alpha", "omega_hat", "alpha_hat")}
    if isinstance(data, dict):
        return {k: data[k] for k in ("t", "omega", "alpha", "omega_hat", "alpha_hat")}
    return {"t": data[:, 0], "omega": data[:, 1:4], "alpha": data[:, 4:7], "omega_hat": data[:, 7:10],
            "alpha_hat": data[:, 10:13]}


# ------------------------------------------------------------------------------------------ the NetCDF file
def test_netcdf_opens_with_xarray_units_long_names_and_attributes(tmp_path):
    out = tmp_path / "run.nc"
    res = run(["simulate", "--duration", "50", "--seed", "2", "--no-progress", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert os.listdir(tmp_path) == ["run.nc"]  # no temporary file left
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert dict(ds.sizes) == {"time": 200, "component": 3}
        assert ds["component"].values.tolist() == ["x", "y", "z"]
        assert set(ds.data_vars) == {"omega", "alpha", "omega_hat", "alpha_hat"} and "t" in ds.coords
        for name, var in ds.variables.items():
            assert var.attrs.get("long_name"), name
            if name != "component":  # the axis labels are strings: CF gives them no units
                assert var.attrs["units"] == NC_VARIABLES[name][1], name
        assert ds["omega"].dims == ("time", "component") and ds["t"].dims == ("time",)
        assert ds["omega"].attrs["units"] == "rad s-1" and ds["alpha_hat"].attrs["units"] == "rad s-2"
        assert ds["t"].attrs["units"] == "s" and ds["t"].dtype == np.float64  # not decoded into a timedelta
        np.testing.assert_array_equal(ds["t"].values, np.arange(200) * 0.25)
        a = ds.attrs
        assert a["Conventions"].startswith("CF-") and a["source"] == f"errbudget {eb.__version__}"
        assert a["errbudget"] == eb.__version__ and a["made_by"].startswith(f"errbudget {eb.__version__}, ")
        assert a["command"].startswith("errbudget simulate") and a["history"] == a["command"]
        assert "code_commit" not in a or len(a["code_commit"]) == 40
        assert a["seed"] == 2 and a["samples"] == 200 and a["estimator"] == "rotated"
        doc = json.loads(a["config"])
        assert doc["run"] == {"duration": 50.0, "dt": 0.25, "estimator": "rotated", "prior": "self", "seed": 2,
                              "chunk": 32768}
        assert np.asarray(a["rms_error"]).shape == (3,) and json.loads(a["warnings"]) == []
        # the summary stored is the one printed
        assert f"{a['mean_error_norm']:.3e} rad/s" in res.output


def test_streamed_file_equals_the_in_memory_result(tmp_path):
    """Random motion, every kind of stream, keep_W, a chunk that does not divide the HDF5 blocks: the streamed
    arrays are bit for bit those of simulate(), and SimulationResult.save('.nc') writes the same file contents."""
    cfg = load_config(None)
    errors = eb.SensorErrors.paper(misalignment=1e-5, random_walk=1e-8, scale_factor=1e-4)
    motion = eb.RandomRotation(1.0, timescale=30.0, seed=5)
    kw = dict(duration=500.0, dt=0.25, seed=7, keep_W=True, chunk=333)
    r = eb.simulate(cfg.array, motion, errors, **kw)
    streamed = tmp_path / "streamed.nc"
    s = simulate_to_file(streamed, cfg.array, motion, errors, **kw, metadata={"note": "x"})
    saved = r.save(tmp_path / "saved.nc")
    ref = r.summary()
    assert s.keys() == ref.keys()
    for key, value in ref.items():
        if isinstance(value, (int, str)) or key == "warnings":
            assert s[key] == value, key
        else:  # sums over the chunks, in another order than numpy's over the whole run: 1e-12 relative
            np.testing.assert_allclose(s[key], value, rtol=1e-12, atol=0, err_msg=key)
    for path in (streamed, saved):
        with load(path) as ds:
            np.testing.assert_array_equal(ds["t"].values, r.t)
            for key in ("omega", "alpha", "omega_hat", "alpha_hat", "W_hat", "s_hat"):
                np.testing.assert_array_equal(ds[key].values, getattr(r, key), err_msg=f"{path.name} {key}")
            assert ds["W_hat"].dims == ("time", "row", "column") and ds["s_hat"].attrs["units"] == "m s-2"
            assert ds.attrs["seed"] == 7 and json.loads(ds.attrs["array"]) == cfg.array.to_dict()
    assert metadata_of(streamed)["note"] == "x"


def test_rebuilt_from_its_file_the_run_is_bit_identical(tmp_path, config_file):
    """simulate -> file (.nc, .npz, .csv) -> load_config_of -> simulate again: the same arrays, bit for bit;
    with quantities in units, a random motion, an [array] file (inlined: the document stands alone) and
    command-line overrides."""
    for ext in ("nc", "npz", "csv"):
        out = tmp_path / f"run.{ext}"
        res = run([ "simulate", str(config_file), "--seed", "9", "--duration", "30", "--no-progress",
                   "--out", str(out)])
        assert res.exit_code == 0, res.output
        cfg = load_config_of(out)
        assert cfg.run["seed"] == 9 and cfg.run["duration"] == 30.0 and cfg.run["chunk"] == 37
        assert cfg.prior_name == "gyro" and cfg.run["prior"].sigma == 1e-3
        doc = metadata_of(out)["config"]
        assert doc["array"]["layout"] == "elements" and "file" not in doc["array"]
        again = cfg.simulate()
        stored = _arrays_of(out)
        for key, value in stored.items():
            np.testing.assert_array_equal(value, np.asarray(getattr(again, key)), err_msg=f"{ext} {key}")
    # the same as the run of the file itself
    direct = load_config(config_file, overrides={"seed": 9, "duration": 30.0}).simulate()
    np.testing.assert_array_equal(direct.omega_hat, again.omega_hat)


def test_an_interrupted_write_leaves_no_file(tmp_path, monkeypatch):
    """Ctrl-C (KeyboardInterrupt) or an error inside the chunk loop: no result, no temporary file, and a previous
    result (overwrite) left as it was."""
    calls = []
    real_write = sim._NetCDFWriter.write

    def failing(self, ch, exc):
        calls.append(ch.start)
        if len(calls) == 2:  # after a first chunk is in the file
            raise exc
        return real_write(self, ch)

    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "run.nc"
    cfg = load_config(None, overrides={"duration": 100.0, "chunk": 100})
    for exc in (KeyboardInterrupt(), RuntimeError("disk on fire")):
        calls.clear()
        monkeypatch.setattr(sim._NetCDFWriter, "write", lambda self, ch, e=exc: failing(self, ch, e))
        with pytest.raises(type(exc)):
            simulate_to_file(out, cfg.array, cfg.motion, cfg.errors, **cfg.run)
        assert calls == [0, 100] and os.listdir(out_dir) == []
    # over a previous result
    monkeypatch.setattr(sim._NetCDFWriter, "write", real_write)
    simulate_to_file(out, cfg.array, cfg.motion, cfg.errors, **cfg.run)
    before = out.read_bytes()
    calls.clear()
    monkeypatch.setattr(sim._NetCDFWriter, "write", lambda self, ch: failing(self, ch, KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        simulate_to_file(out, cfg.array, cfg.motion, cfg.errors, **{**cfg.run, "seed": 1}, overwrite=True)
    assert out.read_bytes() == before and os.listdir(out_dir) == ["run.nc"]
    # the command line: the interrupt is exit status 130 (128 + SIGINT) with its line, and nothing is written
    calls.clear()
    (tmp_path / "chunks.toml").write_text("[run]\nchunk = 50\n")
    res = CliRunner().invoke(main, ["simulate", str(tmp_path / "chunks.toml"), "--duration", "50", "--no-progress",
                                    "--out", str(out_dir / "cli.nc")])
    assert res.exit_code == 130 and calls == [0, 50], res.output
    assert res.output.strip().splitlines()[-1] == (f"Interrupted (SIGINT): {out_dir / 'cli.nc'} not written (any "
                                                    "previous file left as it was).")
    assert os.listdir(out_dir) == ["run.nc"]


def test_streaming_memory_does_not_grow_with_the_run(tmp_path):
    """tracemalloc peak of simulate_to_file at 2e4 and 1e5 samples (chunk 1024): about the same, and far below the
    96 B a sample (omega, alpha and their estimates) that a run kept in memory holds (9.6 MB at 1e5)."""
    cfg = load_config(None, overrides={"chunk": 1024})
    simulate_to_file(tmp_path / "warm.nc", cfg.array, cfg.motion, cfg.errors, **{**cfg.run, "duration": 100.0})
    peaks = []
    for n in (20_000, 100_000):
        tracemalloc.start()
        try:
            simulate_to_file(tmp_path / f"r{n}.nc", cfg.array, cfg.motion, cfg.errors,
                             **{**cfg.run, "duration": n * 0.25})
            peaks.append(tracemalloc.get_traced_memory()[1])
        finally:
            tracemalloc.stop()
    print(f"\ntracemalloc peaks of simulate_to_file (chunk 1024): {peaks[0] / 1e6:.2f} MB at 2e4 samples, "
          f"{peaks[1] / 1e6:.2f} MB at 1e5")
    # keeping the run would add 96 B for each of the 8e4 more samples (7.7 MB); streaming adds < a tenth of that
    assert peaks[1] - peaks[0] < 0.1 * 96 * 80_000 and peaks[1] < 0.25 * 96 * 100_000, peaks


def test_streaming_warns_as_simulate(tmp_path):
    """The paper's layout at 0.01 rad/s with the self-contained prior loses the sign (test_hardening_sim): the
    streamed run warns once, as simulate does, and records the warning in the file."""
    arr, slow = eb.Array.paper(1.0), eb.ConstantRotation(0.01 * np.ones(3) / np.sqrt(3))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = simulate_to_file(tmp_path / "slow.nc", arr, slow, eb.SensorErrors.paper(), duration=500.0, seed=0)
    assert sorted(w.category.__name__ for w in caught) == ["LinearisationWarning", "SignFlipWarning"]
    assert any(str(w.message).startswith("sign flips: ") for w in caught)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = eb.simulate(arr, slow, eb.SensorErrors.paper(), duration=500.0, seed=0).summary()
    assert s["sign_flips"] == ref["sign_flips"] > 0 and s["warnings"] == ref["warnings"]
    assert metadata_of(tmp_path / "slow.nc")["warnings"] == ref["warnings"]


# ------------------------------------------------------------------------------------------ the other formats
def test_npz_and_csv_store_the_document_and_old_files_still_load(tmp_path):
    out = tmp_path / "run.npz"
    assert run(["simulate", "--duration", "20", "--no-progress", "--out", str(out)]).exit_code == 0
    data = load(out)
    assert isinstance(data, dict) and data["omega_hat"].shape == (80, 3)
    meta = json.loads(str(data["meta_json"]))
    assert meta["config"]["run"]["duration"] == 20.0 and meta["command"].startswith("errbudget simulate")
    csv = tmp_path / "run.csv"
    assert run(["simulate", "--duration", "20", "--no-progress", "--out", str(csv)]).exit_code == 0
    assert any(line.startswith("# config: {") for line in csv.read_text().splitlines())
    assert load(csv).shape == (80, 13) and metadata_of(csv)["config"] == meta["config"]
    # a file of before (settings as repr text, no document): it loads; its configuration cannot be rebuilt
    old = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), duration=10.0)
    for ext in ("npz", "csv", "nc"):
        path = old.save(tmp_path / f"old.{ext}")
        assert metadata_of(path)["prior"] == "'self'"
        with pytest.raises(ValueError, match=r"^path: .* stores no configuration document"):
            load_config_of(path)
    np.testing.assert_array_equal(load(tmp_path / "old.npz")["omega_hat"], old.omega_hat)


@pytest.mark.filterwarnings("ignore::zarr.errors.UnstableSpecificationWarning")  # the 'x', 'y', 'z' labels in v3
@pytest.mark.filterwarnings("ignore:Consolidated metadata is currently not part:UserWarning")  # writing v3
@pytest.mark.parametrize("zarr_format, consolidated", [(3, False), (3, True), (2, True)])
def test_zarr_store_loads_with_its_config(tmp_path, zarr_format, consolidated):
    cfg = config_from_dict({"array": {"layout": "cube", "radius": "5 cm"}, "run": {"duration": 10.0, "seed": 6}})
    nc = tmp_path / "run.nc"
    simulate_to_file(nc, cfg.array, cfg.motion, cfg.errors, **cfg.run, metadata={"config": cfg.document()})
    store = tmp_path / "run.zarr"
    with load(nc) as ds:
        ds.load().to_zarr(store, zarr_format=zarr_format, consolidated=consolidated)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # opened as it is stored: no guessing at consolidated metadata
        z = load(store)
    assert isinstance(z, xr.Dataset) and z["omega_hat"].attrs["units"] == "rad s-1"
    np.testing.assert_array_equal(z["omega_hat"].values, cfg.simulate().omega_hat)
    assert load_config_of(store).run == cfg.run


# ------------------------------------------------------------------------------------------ the document
def test_document_rebuilds_the_configuration_and_stands_alone(config_file):
    cfg = load_config(config_file, overrides={"dt": 0.5}).with_run(seed=12)
    doc = cfg.document()
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc  # plain data
    assert doc["sensors"] == cfg.given["sensors"] and doc["motion"]["w"] == "30 deg/s"  # as written
    assert doc["run"] == {"duration": 40.0, "dt": 0.5, "estimator": "rotated", "prior": "gyro", "seed": 12,
                          "chunk": 37, "gyro_noise": 1e-3}
    back = config_from_dict(doc)  # no source: the array file is not needed
    assert back.run["seed"] == 12 and back.run["prior"].sigma == cfg.run["prior"].sigma
    for key in ("positions", "directions", "sensor"):
        np.testing.assert_array_equal(getattr(back.array, key), getattr(cfg.array, key))
    # inlining the normalised directions would not do: normalised again, some differ in the last bits
    renorm = cfg.array.directions / np.linalg.norm(cfg.array.directions, axis=1)[:, None]
    assert not np.array_equal(renorm, cfg.array.directions)
    doc["run"]["seed"] = 99
    assert cfg.document()["run"]["seed"] == 12  # a new object each time
    # the array file edited since it was read: refused, not a document of another run
    (config_file.parent / "heads.toml").write_text(_heads_toml(seed=12))
    with pytest.raises(ValueError, match=r"^config \[array\] file: "):
        cfg.document()


def test_document_refuses_what_no_document_holds():
    cfg = load_config(None)
    odd = cfg.with_run()
    odd.run["seed"] = np.random.SeedSequence(1)
    with pytest.raises(ValueError, match=r"^config: \[run\] seed"):
        odd.document()
    hand = type(cfg)(eb.Array.cube(0.3), cfg.motion, cfg.errors, dict(cfg.run))  # objects, no document
    with pytest.raises(ValueError, match=r"^config \[array\]: the document gives another array"):
        hand.document()


def test_load_is_exported():
    assert eb.load is load


def test_load_refuses_bad_paths(tmp_path):
    for bad, match in ((tmp_path / "run.txt", r"^path: .* extension '\.txt'"),
                       (tmp_path / "missing.nc", r"^path: .* does not exist"),
                       (tmp_path, r"^path: .* extension")):
        with pytest.raises(ValueError, match=match):
            load(bad)
    (tmp_path / "junk.nc").write_bytes(b"not a netcdf file")
    with pytest.raises(ValueError, match=r"^path: .*junk\.nc.* cannot be read as \.nc"):
        load(tmp_path / "junk.nc")
    with pytest.raises(TypeError, match=r"^path: "):
        load(3)
    with pytest.raises(TypeError, match=r"^path: "):
        load_config_of(None)
    with pytest.raises(ValueError, match=r"^path: .* extension '\.txt'"):
        simulate_to_file(tmp_path / "run.txt", eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0))
    assert Path(tmp_path / "run.txt").exists() is False


def test_sigint_to_a_real_process_mid_stream_leaves_no_file(tmp_path):
    """``python -m errbudget simulate --out run.nc`` (a real process) sent SIGINT once its temporary file is being
    filled: exit status 130 (128 + SIGINT) and its line, no run.nc and no temporary file."""
    import signal
    import subprocess
    import sys
    import time

    sys.path.insert(0, str(Path(__file__).parent))
    from _signals import restore_sigint

    proc = subprocess.Popen([sys.executable, "-m", "errbudget", "simulate", "--duration", "2e6", "--no-progress",
                             "--out", "run.nc"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=restore_sigint)
    try:
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline:
            parts = [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
            if parts and parts[0].stat().st_size > 0:  # the run is streaming into it
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130 and err.strip().splitlines()[-1] == (b"Interrupted (SIGINT): run.nc not written "
                                                                        b"(any previous file left as it was)."), err
    assert list(tmp_path.iterdir()) == []
