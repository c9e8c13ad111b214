"""The paper's experiments as plans: the same numbers run here, on a local cluster and through ``paper all``.

Every experiment of ``errbudget paper all`` is a :class:`errbudget.experiments.plan.Plan` whose calls the sweep
engine runs on Dask (:func:`errbudget.sweeps.run_plans`); their records must be those of ``Plan.run`` in this
process, bit for bit, and the files of ``paper all`` those of ``paper all --serial``.
"""
from __future__ import annotations

import dataclasses
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from errbudget import sweeps
from errbudget.analysis.linear_budget import MeanNorm, mean_norm
from errbudget.cli import main
from errbudget.experiments import paper, resolution, scaling
from errbudget.experiments.plan import Call, Plan

sys.path.insert(0, str(Path(__file__).parent))  # tests/_cluster.py


def _assert_same(a, b, path="record"):
    """Deep equality, arrays bit for bit (NaN equal to NaN)."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), path
        for f in dataclasses.fields(a):
            _assert_same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, (np.ndarray, float, np.floating)):
        assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True), path
    elif hasattr(a, "__dict__") and not callable(a):
        _assert_same(vars(a), vars(b), path)
    else:
        assert a == b, path


def _small_plans():
    return {
        "fig3a": paper.fig3a_plan(duration=2e4, ws=(0.5, 5.0), seed=3),
        "fig3a_along": paper.fig3a_plan(duration=2e4, ws=(0.5, 5.0), seed=3, axis="along"),
        "fig3b": paper.fig3b_plan(duration=2e4, n_points=200, seed=3),
        "directions": paper.directions_plan(n_sets=50, seed=3),
        "scaling": scaling.scaling_plan(duration=200.0, seed=3),
        "fig4": resolution.fig4_study_plan(runs=2, duration=50.0, magnitudes=(1.0,),
                                           grids={"a": [0.5, 1.0], "b": [1e-6, 1e-4], "c": [1e-6, 1e-4],
                                                  "c_gravity": [1e-8, 1e-6]},
                                           threshold_grids={p: [1e-7, 1e-5, 1e-3] for p in ("b", "c", "c_gravity")},
                                           linearisation_magnitudes=[0.1, 1.0], n_linearisation=200),
    }


def _timing_free(records):
    """The records without their wall times (which are measured, not computed)."""
    for key in ("fig3a", "fig3a_along"):
        records[key].analytic.pop("wall_s")
        records[key].analytic.pop("mc_wall_s")
    return records


def test_plans_on_two_workers_equal_the_serial_run():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # short runs on purpose (ShortRunWarning)
        here = _timing_free({k: p.run() for k, p in _small_plans().items()})
        there = _timing_free(sweeps.run_plans(_small_plans(), n_workers=2, progress=False))
    assert here.keys() == there.keys()
    for k in here:
        _assert_same(here[k], there[k], k)
    st = there["fig4"]
    assert set(st.panels) == {"a", "b", "c", "c_gravity"} and st.panels["b"].mc.shape == (1, 2)
    assert np.all(np.isfinite(st.panels["c"].linear)) and np.all(st.panels["c"].mc > 0)


def _warns_and_returns(x):
    warnings.warn(f"careful: {x}", UserWarning)
    return 2 * x


def _raises(x):
    raise ValueError(f"x: bad {x}")


def test_batch_raises_the_workers_warnings_and_errors_here():
    plan = Plan("w", [Call(_warns_and_returns, {"x": 1}), Call(_warns_and_returns, {"x": 2})], sum)
    bad = Plan("bad", [Call(_raises, {"x": 7})], list)
    with sweeps.PlanBatch({"w": plan, "bad": bad}, n_workers=1, progress=False) as batch:
        with pytest.warns(UserWarning, match="careful: 2"):
            assert batch.result("w") == 6
        with pytest.raises(ValueError, match="^x: bad 7$"):
            batch.result("bad")


def test_mean_norm_sampler_is_mean_norm():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(40, 3, 3)) * 1e-5
    cov = A @ np.swapaxes(A, -1, -2)
    cov[::5, 2, :] = cov[::5, :, 2] = 0.0  # rank-deficient ones
    sampler = MeanNorm(cov, n=64, seed=11)
    for scale in (0.0, 1e-7, 1e-5, 1e-2, 1e3):  # means far below, near and far above the noise
        m = scale * rng.normal(size=(40, 3))
        assert np.array_equal(sampler(m), mean_norm(m, cov, n=64, seed=11))
    # and it estimates E|x|: against 2e5 direct draws, within 5 standard errors of both (relative standard error
    # of |x| about 0.4/sqrt(draws) for one Gaussian, as mean_norm states; the pairs are antithetic, no worse)
    n_big = 1 << 14
    ref = np.mean(np.linalg.norm(rng.normal(size=(200000, 3)) @ np.linalg.cholesky(cov[1]).T, axis=1))
    got = MeanNorm(cov[1], n=n_big, seed=2)(np.zeros(3))
    assert got == pytest.approx(ref, rel=5 * 0.4 * (1 / np.sqrt(n_big) + 1 / np.sqrt(2e5)))
    with pytest.raises(ValueError, match="^mean: expected a stack broadcasting to"):
        sampler(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="^cov: expected shape"):
        MeanNorm(np.eye(2))


@pytest.fixture(scope="module")
def bench_paper_quick(tmp_path_factory):
    """``benchmarks/bench_paper.py --quick --keep DIR``, run once: ``(process, DIR)``. ``DIR/serial`` and
    ``DIR/cluster`` are ``paper all --quick`` by the single-process route and by the default local cluster, each
    a fresh process, beside its standard output (``serial.out``, ``cluster.out``). The files are shared: read
    them, never change them."""
    from _bench import BENCH, run_script

    keep = tmp_path_factory.mktemp("bench-paper") / "keep"
    return run_script([str(BENCH / "bench_paper.py"), "--quick", "--keep", str(keep)]), keep


def _kept(bench_paper_quick):
    """The run's kept directory, once its run has passed."""
    p, keep = bench_paper_quick
    assert p.returncode == 0, p.stderr[-3000:]
    return keep


def test_bench_paper_quick(bench_paper_quick):
    """The benchmark's --quick check (tests/test_benchmarks.py leaves this script to this module)."""
    from _bench import check_quick

    check_quick("bench_paper.py", bench_paper_quick[0])


def test_paper_all_quick(bench_paper_quick):
    """Reduced scale (T = 2e5 s): every experiment writes its files (the default route's run of
    ``bench_paper_quick``)."""
    keep = _kept(bench_paper_quick)
    out = keep / "cluster"
    for name in ("fig3a.csv", "fig3a_table.csv", "fig3a.md", "fig3a.png", "fig3b.csv", "fig3b.png", "fig3b.md",
                 "directions.csv", "directions.md", "scaling.txt"):
        assert (out / name).stat().st_size > 0, name
    curves = np.loadtxt(out / "fig3a.csv", delimiter=",", skiprows=1)
    assert curves.shape[1] == 1 + 3 * 6 + 3  # tau, 6 columns per w, the analytic curve per w
    assert "Fig. 3a" in (keep / "cluster.out").read_text()


def test_paper_all_embeds_the_png_files_it_wrote(bench_paper_quick):
    """index.html shows each figure as the PNG file of the run, byte for byte (drawn once, not again for the
    page), at the page's size: the file's pixels at 110 of its 120 dots per inch."""
    import base64
    import re

    from errbudget.report.provenance import PNG_DPI

    out = _kept(bench_paper_quick) / "cluster"
    page = (out / "index.html").read_text()
    shown = re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"[^>]*width="(\d+)" height="(\d+)"', page)
    files = {p.read_bytes(): p.name for p in out.glob("*.png")}
    assert len(shown) == len(files) == 9
    for data, w, h in shown:
        png = base64.b64decode(data)
        assert png in files  # the file itself
        px = [int.from_bytes(png[k:k + 4], "big") for k in (16, 20)]
        assert [int(w), int(h)] == [round(v * 110 / PNG_DPI) for v in px], files[png]


def test_paper_all_on_a_cluster_writes_the_files_of_the_serial_route(tmp_path, bench_paper_quick):
    """``paper all --quick``: one process, the default local cluster (one worker per core; those two are
    ``bench_paper_quick``'s runs), and a scheduler with 2 workers started as separate processes on 127.0.0.1
    (tests/_cluster.py), through --scheduler (in this process): the same files, byte for byte."""
    from _cluster import Cluster, require_dask

    require_dask()
    keep = _kept(bench_paper_quick)
    runs = {"serial": keep / "serial", "local": keep / "cluster"}
    with Cluster(n_workers=2) as cl:
        runs["scheduler"] = tmp_path / "scheduler"
        res = CliRunner().invoke(main, ["paper", "all", "--quick", "--no-progress", "--out", str(runs["scheduler"]),
                                        "--scheduler", cl.address], catch_exceptions=False)
        assert res.exit_code == 0, res.output
    names = sorted(p.name for p in runs["serial"].iterdir())
    assert "index.html" in names and len(names) > 20
    for other in ("local", "scheduler"):
        assert sorted(p.name for p in runs[other].iterdir()) == names, other
        for name in names:  # provenance included: the same command line, commit and version; PNGs too
            assert (runs[other] / name).read_bytes() == (runs["serial"] / name).read_bytes(), (other, name)
    res = CliRunner().invoke(main, ["paper", "all", "--quick", "--serial", "--workers", "2", "--out",
                                    str(tmp_path / "x")])
    assert res.exit_code == 2 and "--serial" in res.output and not (tmp_path / "x").exists()
