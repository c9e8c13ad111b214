"""Estimates before work (issue 24: N2, N7, N9, item 3): damaged result files refused naming the file, the files a
sweep reads checked as the configuration's are, and memory, disk and samples estimated and refused above their
limits (``ERRBUDGET_MEMORY_LIMIT``, ``ERRBUDGET_DISK_LIMIT``, ``ERRBUDGET_WORK_LIMIT``) before anything is allocated,
written or run. Nothing large is allocated here: the limits are set small instead."""
import io
import math
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import errbudget as eb
from errbudget import sweeps
from errbudget.analysis.linear_budget import covariances_many
from errbudget.analysis.simulation import simulate_to_file
from errbudget.config import config_from_dict
from errbudget.model import noise
from errbudget.results import load, load_config_of, metadata_of
from errbudget.workflows import assess_config

ROOT = Path(__file__).resolve().parents[1]
DAMAGED = r"^path: .* is not a readable errbudget result"
READERS = (load, metadata_of, load_config_of)


def _cli(args, cwd, timeout=120, env=None):
    """``python -m errbudget args`` in a subprocess (killed after ``timeout`` s: a hang fails the test)."""
    e = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.run([sys.executable, "-m", "errbudget", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=e)


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """The bytes of a small result in each format."""
    d = tmp_path_factory.mktemp("good")
    cfg = config_from_dict({"run": {"duration": 20.0, "seed": 3}})
    out = {}
    for ext in ("npz", "nc", "csv"):
        p = d / f"run.{ext}"
        simulate_to_file(p, cfg.array, cfg.motion, cfg.errors, **cfg.run, metadata={"config": cfg.document()})
        out[ext] = p.read_bytes()
    return out


def _npz(**arrays):
    b = io.BytesIO()
    np.savez(b, **arrays)
    return b.getvalue()


def _result_arrays(n=4):
    return {"t": np.arange(n, dtype=float), **{k: np.zeros((n, 3)) for k in ("omega", "alpha", "omega_hat",
                                                                              "alpha_hat")}}


# ------------------------------------------------------------------------------------------ N2: damaged files
@pytest.mark.parametrize("ext", ["npz", "nc", "csv"])
@pytest.mark.parametrize("fraction", [0.0, 0.002, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99])
def test_truncated_result_is_refused_naming_the_file(tmp_path, good, ext, fraction):
    raw = good[ext]
    p = tmp_path / f"cut.{ext}"
    p.write_bytes(raw[:int(len(raw) * fraction)])
    if ext == "csv":  # text: a table cut at the end of a row reads as its rows up to the cut; else refused
        try:
            rows = load(p)
        except ValueError as exc:
            assert re.match(DAMAGED, str(exc)), exc
        else:
            assert rows.shape[1] == 13 and 0 < len(rows) < 80
        return
    for fn in READERS:
        with pytest.raises(ValueError, match=DAMAGED):
            fn(p)


@pytest.mark.parametrize("name, raw", [
    ("random.npz", np.random.default_rng(1).bytes(5000)),
    ("random.nc", np.random.default_rng(2).bytes(5000)),
    ("empty.npz", b""),
    ("empty.nc", b""),
    ("text.npz", b"not a zip file at all\n"),
])
def test_random_or_empty_bytes_are_refused(tmp_path, name, raw):
    p = tmp_path / name
    p.write_bytes(raw)
    for fn in READERS:
        with pytest.raises(ValueError, match=DAMAGED):
            fn(p)


def test_a_zip_that_is_no_npz_is_refused(tmp_path):
    b = io.BytesIO()
    with zipfile.ZipFile(b, "w") as z:
        z.writestr("hello.txt", "hi")
    p = tmp_path / "notnpz.npz"
    p.write_bytes(b.getvalue())
    for fn in READERS:
        with pytest.raises(ValueError, match=DAMAGED):
            fn(p)


def test_an_npz_missing_the_result_arrays_is_refused(tmp_path):
    p = tmp_path / "missing.npz"
    p.write_bytes(_npz(x=np.zeros(3)))
    for fn in READERS:
        with pytest.raises(ValueError, match=DAMAGED + r": it has no t, omega, alpha, omega_hat, alpha_hat"):
            fn(p)
    wrong = _result_arrays()
    wrong["omega_hat"] = np.zeros((4, 2))
    p.write_bytes(_npz(**wrong))
    with pytest.raises(ValueError, match=DAMAGED + r": omega_hat has shape \(4, 2\)"):
        load(p)
    p.write_bytes(_npz(**_result_arrays()))  # the arrays without settings: loads, no settings
    assert load(p)["omega_hat"].shape == (4, 3) and metadata_of(p) == {}


def test_a_flipped_block_in_an_npz_is_refused(tmp_path, good):
    raw = bytearray(good["npz"])
    raw[len(raw) // 2:len(raw) // 2 + 64] = b"\xff" * 64  # a CRC that no longer matches
    p = tmp_path / "flip.npz"
    p.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match=DAMAGED):
        load(p)


def test_not_a_regular_file_is_refused(tmp_path):
    (tmp_path / "x.npz").mkdir()
    (tmp_path / "x.nc").mkdir()
    for name in ("x.npz", "x.nc"):
        for fn in READERS:
            with pytest.raises(ValueError, match=r"^path: .* is not a regular file"):
                fn(tmp_path / name)
    store = tmp_path / "bad.zarr"
    store.mkdir()
    (store / "zarr.json").write_text("{ not json")
    for fn in READERS:
        with pytest.raises(ValueError, match=DAMAGED):
            fn(store)


# ------------------------------------------------------------------------------------- N9: the load's estimate
def _lying_npz(shape):
    """An npz whose omega_hat.npy header claims ``shape`` of float64 but holds 1.9 MB of zeros (deflated)."""
    b = io.BytesIO()
    np.lib.format.write_array_header_1_0(b, {"descr": "<f8", "fortran_order": False, "shape": shape})
    member = b.getvalue() + bytes(1_900_000)
    z = io.BytesIO()
    with zipfile.ZipFile(z, "w", zipfile.ZIP_DEFLATED) as zf:
        for k, v in _result_arrays().items():
            if k != "omega_hat":
                with zf.open(f"{k}.npy", "w") as fh:
                    np.lib.format.write_array(fh, v)
        zf.writestr("omega_hat.npy", member)
    return z.getvalue()


def test_an_npz_header_claiming_7_tib_is_refused_before_reading(tmp_path):
    p = tmp_path / "liar.npz"
    p.write_bytes(_lying_npz((333_333_333_333, 3)))  # 7.28 TiB
    for fn in (load, metadata_of):
        with pytest.raises(ValueError, match=DAMAGED + r".*omega_hat\.npy.*declares shape \(333333333333, 3\) of "
                                                       r"float64 \(7\.28 TiB\) but the member holds 1900000 bytes"):
            fn(p)


def test_an_npz_larger_than_the_memory_limit_is_refused(tmp_path, monkeypatch):
    p = tmp_path / "big.npz"
    b = io.BytesIO()
    np.savez_compressed(b, **_result_arrays(100_000))  # 1e5 x 13 floats: 9.92 MiB in memory, 124 kB on disk
    p.write_bytes(b.getvalue())
    assert load(p)["omega"].shape == (100_000, 3)
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "4M")
    for fn in (load, metadata_of):
        with pytest.raises(ValueError, match=r"^path: the arrays of .*big\.npz.* needs 9\.92 MiB \(limit 4 MiB; "
                                             r"ERRBUDGET_MEMORY_LIMIT sets it\)"):
            fn(p)


def test_a_compression_bomb_is_refused(tmp_path):
    arrays = _result_arrays()
    z = io.BytesIO()
    with zipfile.ZipFile(z, "w", zipfile.ZIP_BZIP2) as zf:  # bzip2: 8 MB of zeros in about 50 bytes
        for k, v in arrays.items():
            with zf.open(f"{k}.npy", "w") as fh:
                np.lib.format.write_array(fh, v)
        with zf.open("junk.npy", "w") as fh:
            np.lib.format.write_array(fh, np.zeros(1_000_000))
    p = tmp_path / "bomb.npz"
    p.write_bytes(z.getvalue())
    assert p.stat().st_size < 10_000
    with pytest.raises(ValueError, match=DAMAGED + r": member 'junk\.npy' would decompress \d+ bytes to 7\.63 MiB "
                                                   r"\(more than 1100:1.*zip bomb"):
        load(p)


# ------------------------------------------------------------------------------------ N7: the files a sweep reads
SWEEP_BASE = """
[sweep]
task = "budget"
base = "{base}"
[[axis]]
key = "array.l"
values = [1.0]
"""


@pytest.mark.parametrize("base, match", [("/dev/zero", r"expected a regular file, got a device"),
                                         ("big.toml", r"\d+ bytes, larger than the limit of 67108864 bytes")])
def test_sweep_base_device_or_oversize_is_refused(tmp_path, base, match):
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:  # sparse: no disk used
        fh.truncate((64 << 20) + 1)
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP_BASE.format(base=base))
    with pytest.raises(ValueError, match=r"^sweep \[sweep\] base: .*" + match):
        sweeps.load_sweep(spec)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_sweep_fifo_base_or_file_is_refused_without_hanging(tmp_path):
    os.mkfifo(tmp_path / "fifo.toml")
    (tmp_path / "s.toml").write_text(SWEEP_BASE.format(base="fifo.toml"))
    r = _cli(["sweep", "s.toml", "--out", "o.nc"], tmp_path, timeout=60)  # a blocking open would time out here
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [
        "Error: sweep [sweep] base: fifo.toml: expected a regular file, got a FIFO"]
    with pytest.raises(ValueError, match=r"^sweep '.*fifo\.toml': expected a regular file, got a FIFO"):
        sweeps.load_sweep(tmp_path / "fifo.toml")


def test_sweep_axis_over_a_file_key_is_refused(tmp_path):
    doc = {"sweep": {"task": "budget"}, "array": {"layout": "file", "file": "x.toml"},
           "axis": [{"key": "array.file", "values": ["/dev/zero"]}]}
    with pytest.raises(ValueError, match=r"^sweep point 0 \(array\.file = '/dev/zero'\): config \[array\] file: "
                                         r"'/dev/zero': expected a regular file, got a device"):
        sweeps.sweep_from_dict(doc)


# ----------------------------------------------------------------------------------------- N9: up-front refusals
def test_noise_sample_beyond_memory_is_refused():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=r"^n: a realisation of 1e\+15 samples x 3 channels .* needs .* PiB "
                                         r"\(limit .*; ERRBUDGET_MEMORY_LIMIT sets it\); stream\(\) draws it"):
        noise.White().sample(np.ones(3), 0.1, 10**15, rng)
    assert noise.White().sample(np.ones(3), 0.1, 10, rng).shape == (10, 3)


def test_covariances_many_beyond_memory_is_refused(monkeypatch):
    P = eb.Array.paper(1.0)
    w = np.tile([0.0, 0.0, 1.0], (1000, 1))
    assert covariances_many(P, w[:2], eb.SensorErrors.paper())["noise"].shape == (2, 3, 3)
    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "1M")  # 1000 configurations of 12 elements: 4.9 MiB
    with pytest.raises(ValueError, match=r"^omega: the budgets of 1000 configurations of 12 elements needs 4\.88 MiB "
                                         r"\(limit 1 MiB; ERRBUDGET_MEMORY_LIMIT sets it\); pass omega in batches"):
        covariances_many(P, w, eb.SensorErrors.paper())


def _sampled(n, task="budget", **task_opts):
    return {"sweep": {"task": task, "sampling": "sobol", "points": n}, "task": task_opts,
            "axis": [{"key": "array.l", "lo": 0.5, "hi": 2.0}, {"key": "motion.w", "lo": 0.1, "hi": 2.0,
                                                                  "scale": "log"}]}


def test_sweep_points_beyond_the_maximum_are_refused():
    assert sweeps.MAX_POINTS == 10_000
    with pytest.raises(ValueError, match=r"^sweep \[sweep\] points: expected an integer 1\.\.10000 for sampling "
                                         r"'sobol', got 10001"):
        sweeps.sweep_from_dict(_sampled(10_001))


def test_sampled_point_values_are_those_of_the_formula():
    spec = sweeps.sweep_from_dict({**_sampled(16), "sweep": {"task": "budget", "sampling": "lhs", "points": 16,
                                                             "seed": 5}})
    u = sweeps._unit_samples("lhs", 2, 16, 5)
    want = [(float(0.5 + x * (2.0 - 0.5)), float(math.exp(math.log(0.1) + y * (math.log(2.0) - math.log(0.1)))))
            for x, y in u]
    assert spec.point_values() == want  # bit for bit


def test_sweep_beyond_the_work_limit_is_refused(monkeypatch):
    doc = _sampled(2, task="simulate")
    doc["run"] = {"duration": 1000.0, "dt": 0.25}
    assert len(sweeps.sweep_from_dict(doc).point_values()) == 2
    monkeypatch.setenv("ERRBUDGET_WORK_LIMIT", "1000")
    with pytest.raises(ValueError, match=r"^sweep: 2 points of task 'simulate' \(up to 4e\+03 samples a point\) "
                                         r"needs 8e\+03 samples, about .* \(limit 1e\+03; ERRBUDGET_WORK_LIMIT sets it\)"):
        sweeps.sweep_from_dict(doc)
    ens = _sampled(3, task="ensemble", members=500)
    with pytest.raises(ValueError, match=r"^sweep: 3 points of task 'ensemble' \(up to 500 samples a point\) needs "
                                         r"1\.5e\+03 samples"):
        sweeps.sweep_from_dict(ens)


def test_sweep_beyond_the_disk_limit_is_refused_before_any_cluster(tmp_path, monkeypatch):
    spec = sweeps.sweep_from_dict(_sampled(4))
    monkeypatch.setenv("ERRBUDGET_DISK_LIMIT", "1K")
    with pytest.raises(ValueError, match=r"^out: the result of 4 points and their parts needs 16\.8 KiB in .* "
                                         r"\(limit 1 KiB, the free space less a margin; ERRBUDGET_DISK_LIMIT sets it\)"):
        sweeps.sweep(spec, tmp_path / "o.nc", client=object(), progress=False)  # refused before the client is used
    assert os.listdir(tmp_path) == []


def test_report_runs_beyond_the_work_limit_are_refused(monkeypatch):
    # the configuration parses (config is a parser); the workflow refuses before any work
    cfg = config_from_dict({"run": {"estimator": "fused"}, "report": {"runs": 10**9}})
    import errbudget.experiments.assessment as am

    monkeypatch.setattr(am, "assess", lambda *a, **k: pytest.fail("the work began"))
    with pytest.raises(ValueError, match=r"^config \[report\] runs: the comparison of 4 estimators, 1e\+09 runs at "
                                         r"each of 12 rates, of 8000 samples each needs 3\.84e\+14 samples, about "
                                         r"1\.84 years .* \(limit 1e\+11; ERRBUDGET_WORK_LIMIT sets it\)"):
        assess_config(cfg)
    cfg = config_from_dict({"run": {"estimator": "fused"}, "report": {"runs": 8}})  # the default: accepted
    assert cfg.report_options["compare_runs"] == 8


def test_report_mc_run_beyond_the_work_limit_is_refused(monkeypatch):
    cfg = config_from_dict({"run": {"duration": 1000.0}})
    monkeypatch.setenv("ERRBUDGET_WORK_LIMIT", "1000")
    with pytest.raises(ValueError, match=r"^config \[run\] duration: the report's simulated run of 4000 samples "
                                         r"needs 4e\+03 samples"):
        assess_config(cfg, mc=True)


def test_streamed_run_beyond_the_disk_limit_is_refused_before_the_run(tmp_path, monkeypatch):
    P, m = eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0)
    monkeypatch.setenv("ERRBUDGET_DISK_LIMIT", "1M")  # 4e4 samples x 104 B: 4.2 MB, plus 4.5 MiB of overhead
    with pytest.raises(ValueError, match=r"^duration: a NetCDF run of 4e\+04 samples \(104 B a sample\) needs 8\.47 "
                                         r"MiB in .* \(limit 1 MiB, the free space less a margin; ERRBUDGET_DISK_LIMIT"):
        simulate_to_file(tmp_path / "run.nc", P, m, duration=1e4, dt=0.25)
    assert os.listdir(tmp_path) == []
    monkeypatch.setenv("ERRBUDGET_DISK_LIMIT", "20M")
    assert simulate_to_file(tmp_path / "run.nc", P, m, duration=1e4, dt=0.25)["samples"] == 40_000


def test_streamed_run_beyond_the_work_limit_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("ERRBUDGET_WORK_LIMIT", "1e3")
    with pytest.raises(ValueError, match=r"^duration: a streamed run needs 4e\+03 samples, about .* \(limit 1e\+03; "
                                         r"ERRBUDGET_WORK_LIMIT sets it\)"):
        simulate_to_file(tmp_path / "run.nc", eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), duration=1e3)


def test_cli_simulate_of_1e12_s_to_nc_is_refused_up_front(tmp_path):
    r = _cli(["simulate", "--duration", "1e12", "--out", "x.nc", "--no-progress"], tmp_path, timeout=120)
    assert r.returncode == 2, r.stderr[-500:]
    assert r.stderr.strip().startswith("Error: duration: a streamed run needs 4e+12 samples, about 7.01 days")
    assert os.listdir(tmp_path) == []
    r = _cli(["simulate", "--duration", "1e12", "--out", "x.nc", "--no-progress"], tmp_path, timeout=120,
             env={"ERRBUDGET_WORK_LIMIT": "1e13"})  # past the work limit, the disk's
    assert r.returncode == 2 and "needs 379 TiB in" in r.stderr and "ERRBUDGET_DISK_LIMIT sets it" in r.stderr


def test_ensemble_beyond_memory_is_refused(monkeypatch):  # a guard (refused before issue 24 too)
    from errbudget.analysis.ensemble import ensemble

    monkeypatch.setenv("ERRBUDGET_MEMORY_LIMIT", "1M")
    with pytest.raises(ValueError, match=r"^n: an ensemble of .* needs .* \(limit 1 MiB; ERRBUDGET_MEMORY_LIMIT"):
        ensemble(eb.Array.paper(1.0), [0.0, 0.0, 1.0], eb.SensorErrors.paper(), 100_000, seed=1)


# -------------------------------------------------------------------------------------------- the limits' home
def test_limits_read_from_the_environment(tmp_path, monkeypatch):
    from errbudget._validate import check_disk, check_work, disk_limit, work_limit

    monkeypatch.delenv("ERRBUDGET_WORK_LIMIT", raising=False)
    monkeypatch.delenv("ERRBUDGET_DISK_LIMIT", raising=False)
    assert work_limit() == 1e11
    limit, where = disk_limit(tmp_path / "no" / "such" / "dir" / "f.nc")  # the nearest existing parent measured
    assert where == str(tmp_path) and 0 < limit
    monkeypatch.setenv("ERRBUDGET_WORK_LIMIT", "2G")
    assert work_limit() == 2e9
    monkeypatch.setenv("ERRBUDGET_DISK_LIMIT", "3K")
    assert disk_limit(tmp_path / "f.nc") == (3072, str(tmp_path))
    check_disk(3072, tmp_path / "f.nc", "out", "a file")
    with pytest.raises(ValueError, match=r"^out: a file needs 3 KiB"):
        check_disk(3073, tmp_path / "f.nc", "out", "a file")
    check_work(2e9, "n", "a plan")
    with pytest.raises(ValueError, match=r"^n: a plan needs nan samples"):
        check_work(float("nan"), "n", "a plan")
    for var in ("ERRBUDGET_WORK_LIMIT", "ERRBUDGET_DISK_LIMIT"):
        for bad in ("abc", "-1", "0", "inf"):
            monkeypatch.setenv(var, bad)
            with pytest.raises(ValueError, match=rf"^{var}: expected a positive number"):
                work_limit() if var == "ERRBUDGET_WORK_LIMIT" else disk_limit(tmp_path / "f.nc")
        monkeypatch.delenv(var)
