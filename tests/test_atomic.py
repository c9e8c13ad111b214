"""No result is lost (issue 9, defect 1): every file is written atomically and no existing
output is replaced unless asked.

- ``errbudget simulate --out run.npz`` interrupted by SIGINT at random moments (seeded
  delays over the whole run, and moments while the temporary file is being written; those
  runs see a slow disk, ``os.fsync`` delayed by 0.5 s, so that the moment falls inside
  the write however loaded the machine is),
  first writes and overwrites of a previous good result with ``--force``: afterwards the
  target is absent (first write) or a complete result, the previous result is intact
  when the run did not finish, and no temporary or other stray file is left.
  ``pytest -s`` prints the counts.
- An error or an interrupt inside a writer leaves the old file and no temporary file.
- An existing output is refused before the computation (one ``Error:`` line, exit code
  2) unless ``--force``; ``paper all --force`` passes it to every part.
"""
import concurrent.futures
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from errbudget import cli
from errbudget._io import atomic_write
from errbudget.cli import main

sys.path.insert(0, str(Path(__file__).parent))
from _signals import restore_sigint  # noqa: E402

#: interrupted runs in the SIGINT test (first writes and overwrites, half each); benchmarks/signal_trials.py runs
#: 50 and more per signal
N_RUNS = 20
#: run length, s (dt 0.25 s: 4e4 samples, a 4.2 MB .npz)
DURATION = 10000.0
#: the seed of the random moments
DELAY_SEED = 20240917
#: runs at once (the machine is shared)
WORKERS = 2
#: a trial that has not ended this long after its SIGINT counts as hung
HANG_S = 90.0
KEYS = ("t", "omega", "alpha", "omega_hat", "alpha_hat", "meta_json")


#: the fsync delay of the slow-disk runs, s: the window in which a targeted signal lands while the temporary
#: file exists, whatever the machine's load (the code under test is unchanged; only the disk is slower)
SLOW_FSYNC_S = 0.5
_SLOW_DISK = ("import os, sys, time; _fsync = os.fsync; "
              f"os.fsync = lambda fd: (time.sleep({SLOW_FSYNC_S!r}), _fsync(fd))[1]; "
              "from errbudget.cli import main; main(prog_name='errbudget')")


def _simulate_args(seed, force, slow_disk=False):
    """``python -m errbudget simulate ...``; with ``slow_disk``, the same command with ``os.fsync`` slowed."""
    head = [sys.executable, "-c", _SLOW_DISK] if slow_disk else [sys.executable, "-m", "errbudget"]
    return head + ["simulate", "--duration", repr(DURATION), "--seed", str(seed), "--out", "run.npz",
                   "--no-progress"] + (["--force"] if force else [])


def _load_complete(path, ref):
    """True if ``path`` is a complete result equal to ``ref`` (every key, shape and value); False otherwise."""
    try:
        with np.load(path) as f:
            if sorted(f.files) != sorted(KEYS):
                return False
            for k in KEYS[:-1]:
                a = f[k]
                if a.shape != ref[k].shape or not np.array_equal(a, ref[k]):
                    return False
            return bool(str(f["meta_json"]))
    except Exception:  # noqa: BLE001 - anything unreadable is a partial file
        return False


def _sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _trial(i, work, plan, ref, prev, prev_sha, t_full):
    """One interrupted run; returns a dict of what happened."""
    overwrite, targeted, delay = plan
    d = work / f"run{i:03d}"
    d.mkdir()
    target = d / "run.npz"
    if overwrite:
        shutil.copyfile(prev, target)
    st0 = os.stat(target) if overwrite else None

    def target_changed():
        """The target was created, replaced or is being rewritten in place."""
        try:
            st = os.stat(target)
        except FileNotFoundError:
            return False
        return st0 is None or (st.st_ino, st.st_size, st.st_mtime_ns) != (st0.st_ino, st0.st_size, st0.st_mtime_ns)

    proc = subprocess.Popen(_simulate_args(1, overwrite, slow_disk=targeted), cwd=d, stdout=subprocess.PIPE,
                            preexec_fn=restore_sigint,
                            stderr=subprocess.PIPE)
    t0 = time.perf_counter()
    deadline = t0 + (3 * t_full + 30 if targeted else delay)
    saw_part = False
    while proc.poll() is None and time.perf_counter() < deadline:
        if targeted and (any(n.endswith(".part") for n in os.listdir(d)) or target_changed()):
            saw_part = True  # the write has begun (a temporary file, or the target itself)
            time.sleep(delay)
            break
        time.sleep(0.0005 if targeted else 0.002)
    # where the run was when the signal went
    names = os.listdir(d)
    replaced = target_changed()
    if proc.poll() is not None:
        phase = "finished"
    elif any(n.endswith(".part") for n in names):
        phase = "during"
    elif replaced:
        phase = "after"
    else:
        phase = "before"
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=HANG_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        return {"i": i, "hung": True, "phase": phase, "overwrite": overwrite, "stray": [], "partial": False,
                "lost": False, "code": None, "err": err.decode(errors="replace")[-500:]}
    names = sorted(os.listdir(d))
    stray = [n for n in names if n != "run.npz"]
    out = {"i": i, "hung": False, "phase": phase, "overwrite": overwrite, "targeted": targeted, "saw_part": saw_part,
           "code": proc.returncode, "stray": stray, "partial": False, "lost": False, "new": False,
           "err": err.decode(errors="replace")[-500:]}
    if not target.exists():
        out["lost"] = overwrite  # a first write may leave nothing; an overwrite must leave something
    elif overwrite and _sha(target) == prev_sha:
        pass  # the previous result, intact
    elif _load_complete(target, ref):
        out["new"] = True
    else:
        out["partial"] = True
        out["lost"] = overwrite
    shutil.rmtree(d)
    return out


def test_sigint_never_leaves_a_partial_or_lost_result(tmp_path):
    """SIGINT at random moments to ``python -m errbudget simulate --out run.npz`` (a real process), first writes and
    overwrites with --force: zero partial files, zero lost previous results, zero stray files."""
    # the reference result (seed 1) and a previous good result (seed 2), uninterrupted
    ref_dir, prev_dir = tmp_path / "ref", tmp_path / "prev"
    times = []
    for d, seed in ((ref_dir, 1), (prev_dir, 2)):
        d.mkdir()
        t0 = time.perf_counter()
        res = subprocess.run(_simulate_args(seed, False), cwd=d, capture_output=True, text=True, timeout=600)
        times.append(time.perf_counter() - t0)
        assert res.returncode == 0, res.stderr
    with np.load(ref_dir / "run.npz") as f:
        ref = {k: f[k] for k in f.files}
        assert sorted(f.files) == sorted(KEYS) and ref["omega"].shape == (int(DURATION / 0.25), 3)
    prev = prev_dir / "run.npz"
    prev_sha = _sha(prev)
    size_mb = prev.stat().st_size / 1e6
    t_full = max(times)

    rng = np.random.default_rng(DELAY_SEED)
    plans = []
    for i in range(N_RUNS):
        overwrite = bool(i % 2)
        targeted = rng.random() < 0.3  # a moment while the temporary file is written
        delay = float(rng.uniform(0.0, 0.08)) if targeted else float(rng.uniform(0.0, t_full))
        plans.append((overwrite, targeted, delay))
    work = tmp_path / "work"
    work.mkdir()
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        results = list(pool.map(lambda a: _trial(a[0], work, a[1], ref, prev, prev_sha, t_full), enumerate(plans)))

    count = lambda pred: sum(1 for r in results if pred(r))  # noqa: E731
    counts = {
        "runs": len(results),
        "first writes": count(lambda r: not r["overwrite"]),
        "overwrites (--force)": count(lambda r: r["overwrite"]),
        "interrupted before the write": count(lambda r: r["phase"] == "before"),
        "interrupted during the write": count(lambda r: r["phase"] == "during"),
        "interrupted after the write": count(lambda r: r["phase"] == "after"),
        "finished before the signal": count(lambda r: r["phase"] == "finished"),
        "new result complete": count(lambda r: r.get("new")),
        "previous result kept (overwrite not finished)": count(lambda r: r["overwrite"] and not r.get("new")
                                                               and not r["lost"]),
        "partial files": count(lambda r: r["partial"]),
        "lost previous results": count(lambda r: r["lost"]),
        "runs leaving stray files": count(lambda r: r["stray"]),
        "hung": count(lambda r: r["hung"]),
    }
    print(f"\nSIGINT test: {N_RUNS} runs of {DURATION:g} s ({size_mb:.1f} MB .npz, an uninterrupted run "
          f"{t_full:.2f} s), delay seed {DELAY_SEED}:")
    for k, v in counts.items():
        print(f"  {k:<48} {v}")
    # the exit status says what happened to the output (issue 24, N13): 0 exactly when the new result is complete;
    # else 130 (128 + SIGINT), or Python's own (1, or killed by SIGINT) in its start-up, before errbudget's handlers
    def wrong(r):
        if r.get("new"):
            return r["code"] != 0
        return r["code"] not in (1, -signal.SIGINT, 130) or (r["code"] != 130 and "Interrupted (" in r["err"])

    bad = [r for r in results if r["partial"] or r["lost"] or r["stray"] or r["hung"] or wrong(r)]
    if bad:  # the whole record, stderr included (an assertion's message would be cut short)
        pytest.fail("\n".join(repr({k: r.get(k) for k in ("i", "phase", "overwrite", "code", "stray", "err")})
                               for r in bad[:3]))
    assert counts["runs"] == N_RUNS
    # the moments did reach the write and both sides of it
    assert counts["interrupted during the write"] >= 3, counts
    assert counts["interrupted before the write"] >= 3, counts


# ----------------------------------------------------------------- in process: errors inside the writers
class Boom(Exception):
    pass


def test_exception_inside_atomic_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "r.bin"
    path.write_bytes(b"old")
    for exc in (Boom, KeyboardInterrupt):
        with pytest.raises(exc):
            with atomic_write(path, "wb", overwrite=True) as fh:
                fh.write(b"partial new contents")
                fh.flush()
                raise exc()
        assert path.read_bytes() == b"old" and os.listdir(tmp_path) == ["r.bin"]
    with pytest.raises(Boom):  # a first write: nothing at all
        with atomic_write(tmp_path / "new.bin", "w") as fh:
            fh.write("x")
            raise Boom()
    assert os.listdir(tmp_path) == ["r.bin"]


def _prov():
    from errbudget.report.provenance import provenance

    return provenance("test")


def _fig():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [1, 0])
    return fig


WRITERS = {
    "write_csv": lambda m, p, **kw: m.write_csv(p, [np.arange(5.0), np.ones(5)], ["a", "b"], _prov(), **kw),
    "write_text": lambda m, p, **kw: m.write_text(p, "1 2\n3 4\n", _prov(), **kw),
    "write_markdown": lambda m, p, **kw: m.write_markdown(p, "# title\n", _prov(), **kw),
    "save_png": lambda m, p, **kw: m.save_png(_fig(), p, _prov(), **kw),
}


def _inject_interrupt(monkeypatch, writer):
    """Make the writer stop with KeyboardInterrupt in the middle: after half of its bytes (CSV, PNG), or after all
    of them but before they are on disk (text, Markdown: at the fsync)."""
    import matplotlib.figure

    if writer == "write_csv":
        real = np.savetxt

        def savetxt(fh, data, **kw):
            real(fh, data[: len(data) // 2], **kw)
            raise KeyboardInterrupt

        monkeypatch.setattr(np, "savetxt", savetxt)
    elif writer == "save_png":
        real = matplotlib.figure.Figure.savefig

        def savefig(self, target, **kw):
            import io

            buf = io.BytesIO()
            real(self, buf, **kw)
            data = buf.getvalue()[:200]
            if hasattr(target, "write"):
                target.write(data)
            else:
                Path(target).write_bytes(data)
            raise KeyboardInterrupt

        monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    else:
        def fsync(fd):
            raise KeyboardInterrupt

        monkeypatch.setattr(os, "fsync", fsync)


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_report_writers_interrupted_keep_the_previous_file(tmp_path, monkeypatch, writer):
    """A writer interrupted in the middle used to leave its partial bytes (open(path, 'w') in place)."""
    from errbudget.report import provenance as pv

    path = tmp_path / ("out.png" if writer == "save_png" else "out.txt")
    WRITERS[writer](pv, path)
    old = path.read_bytes()
    with monkeypatch.context() as m:
        _inject_interrupt(m, writer)
        with pytest.raises(KeyboardInterrupt):
            WRITERS[writer](pv, path, overwrite=True)
    assert path.read_bytes() == old and os.listdir(tmp_path) == [path.name]
    WRITERS[writer](pv, path, overwrite=True)
    assert os.listdir(tmp_path) == [path.name]


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_report_writers_refuse_an_existing_file(tmp_path, writer):
    from errbudget.report import provenance as pv

    path = tmp_path / "out.x"
    path.write_bytes(b"keep")
    with pytest.raises(ValueError, match="exists"):
        WRITERS[writer](pv, path)
    assert path.read_bytes() == b"keep"


@pytest.fixture(scope="module")
def small_results():
    from errbudget.experiments import paper
    from errbudget.experiments.scaling import paper_rows

    return {"directions": paper.random_directions(n_sets=5, seed=1),
            "fig3b": paper.fig3b(duration=2e3, dt=0.25, n_points=50, seed=1),
            "scaling": paper_rows(duration=20.0, dt=0.25, seed=1)}


def test_report_refuses_before_writing_any_file(tmp_path, small_results):
    """One of a writer's files present: nothing is written (all are checked before the first)."""
    from errbudget.report import paper as rp
    from errbudget.report.scaling import write_scaling

    (tmp_path / "fig3b.md").write_text("mine")
    with pytest.raises(ValueError, match=r"^out_dir: .* already holds fig3b\.md"):
        rp.write_fig3b(small_results["fig3b"], tmp_path)
    assert os.listdir(tmp_path) == ["fig3b.md"] and (tmp_path / "fig3b.md").read_text() == "mine"
    first = rp.write_directions(small_results["directions"], tmp_path) + write_scaling(small_results["scaling"],
                                                                                      tmp_path)
    before = {p.name: p.read_bytes() for p in first}
    with pytest.raises(ValueError, match="already holds directions.csv, directions.md"):
        rp.write_directions(small_results["directions"], tmp_path)
    with pytest.raises(ValueError, match="already holds scaling.txt"):
        write_scaling(small_results["scaling"], tmp_path)
    again = rp.write_directions(small_results["directions"], tmp_path, overwrite=True) + \
        write_scaling(small_results["scaling"], tmp_path, overwrite=True)
    assert {p.name: p.read_bytes() for p in again} == before  # same result, same bytes
    paths = rp.write_fig3b(small_results["fig3b"], tmp_path, overwrite=True)
    assert {p.name for p in paths} == {"fig3b.csv", "fig3b.png", "fig3b.md"}
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".part")]


# ----------------------------------------------------------------- the command line
def _never(*args, **kwargs):
    raise AssertionError("the computation ran although its output was refused")


def _one_error_line(res, *parts):
    lines = res.output.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("Error: option --out: "), res.output
    for p in parts:
        assert p in lines[0], (p, lines[0])


def test_simulate_refuses_an_existing_out_before_the_run(tmp_path, monkeypatch):
    from errbudget import config

    out = tmp_path / "run.npz"
    out.write_bytes(b"previous")
    monkeypatch.setattr(config.RunConfig, "simulate", _never)
    res = CliRunner().invoke(main, ["simulate", "--duration", "5", "--out", str(out), "--no-progress"])
    _one_error_line(res, str(out), "exists", "--force")
    assert out.read_bytes() == b"previous" and os.listdir(tmp_path) == ["run.npz"]


def test_simulate_force_overwrites(tmp_path):
    out = tmp_path / "run.csv"
    out.write_text("previous")
    res = CliRunner().invoke(main, ["simulate", "--duration", "5", "--out", str(out), "--no-progress", "--force"])
    assert res.exit_code == 0, res.output
    assert np.loadtxt(out, delimiter=",").shape == (20, 13) and os.listdir(tmp_path) == ["run.csv"]
    assert "--force" not in out.read_text()  # the provenance records what changes the numbers


def test_design_refuses_an_existing_out_and_force_overwrites(tmp_path, monkeypatch):
    import errbudget as eb
    from errbudget.analysis import design
    from errbudget.config import load_config

    out = tmp_path / "design.toml"
    out.write_text("# mine\n")
    monkeypatch.setattr(design, "optimize", _never)
    res = CliRunner().invoke(main, ["design", "--n", "4", "--radius", "1", "--out", str(out)])
    _one_error_line(res, "exists", "--force")
    assert out.read_text() == "# mine\n"
    arr = eb.Array.tetrahedron(0.5)
    made = design.Design(arr, "A", 1.0, 1.0, 1.0, {"region": ("sphere", 1.0), "omega": "average", "sigma": 1.0,
                                                   "n_candidates": 1, "kind": "triads", "criterion": "fisher"},
                         status="optimal", solver="CLARABEL")
    monkeypatch.setattr(design, "optimize", lambda *a, **k: made)
    res = CliRunner().invoke(main, ["design", "--n", "4", "--radius", "1", "--out", str(out), "--force"])
    assert res.exit_code == 0, res.output
    assert load_config(out).array.n_sensors == 4 and os.listdir(tmp_path) == ["design.toml"]


PAPER_PARTS = {  # command -> (module, the function of the plan it runs, one file it writes)
    "fig3a": ("errbudget.experiments.paper", "fig3a_plan", "fig3a_table.csv"),
    "fig3b": ("errbudget.experiments.paper", "fig3b_plan", "fig3b.png"),
    "directions": ("errbudget.experiments.paper", "directions_plan", "directions.md"),
    "scaling": ("errbudget.experiments.scaling", "scaling_plan", "scaling.txt"),
    "fig4": ("errbudget.experiments.resolution", "fig4_study_plan", "linearisation.csv"),
}


def _block_experiments(monkeypatch):
    import importlib

    for mod, fn, _ in PAPER_PARTS.values():
        monkeypatch.setattr(importlib.import_module(mod), fn, _never)


@pytest.mark.parametrize("command", sorted(PAPER_PARTS))
def test_paper_refuses_existing_files_before_the_run(tmp_path, monkeypatch, command):
    _block_experiments(monkeypatch)
    name = PAPER_PARTS[command][2]
    (tmp_path / name).write_text("mine")
    res = CliRunner().invoke(main, ["paper", command, "--out", str(tmp_path)])
    _one_error_line(res, str(tmp_path), name, "--force")
    assert os.listdir(tmp_path) == [name]


@pytest.mark.parametrize("name", ["fig3a_along.png", "fig4.md"])
def test_paper_all_refuses_before_any_part_runs(tmp_path, monkeypatch, name):
    _block_experiments(monkeypatch)
    (tmp_path / name).write_text("mine")
    res = CliRunner().invoke(main, ["paper", "all", "--quick", "--out", str(tmp_path)])
    _one_error_line(res, name, "--force")
    assert os.listdir(tmp_path) == [name]


def test_paper_all_force_passes_force_to_every_part(tmp_path, monkeypatch):
    calls = []
    for cmd in (cli.fig3a_cmd, cli.fig3b_cmd, cli.directions_cmd, cli.scaling_cmd, cli.fig4_cmd):
        monkeypatch.setattr(cmd, "callback", lambda _n=cmd.name, **kw: calls.append((_n, kw["force"])))
    (tmp_path / "fig4.md").write_text("old")
    # --serial: the route does not change what is passed to the parts (and no cluster computes the plans unused)
    res = CliRunner().invoke(main, ["paper", "all", "--quick", "--force", "--serial", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert calls == [("fig3a", True), ("fig3a", True), ("fig3b", True), ("directions", True), ("scaling", True),
                     ("fig4", True)]
    calls.clear()
    (tmp_path / "fig4.md").unlink()
    assert CliRunner().invoke(main, ["paper", "all", "--quick", "--serial", "--out", str(tmp_path)]).exit_code == 0
    assert [f for _, f in calls] == [False] * 6


def test_paper_rerun_with_force_is_byte_identical(tmp_path):
    args = ["paper", "scaling", "--duration", "50", "--out", str(tmp_path)]
    assert CliRunner().invoke(main, args).exit_code == 0
    first = (tmp_path / "scaling.txt").read_bytes()
    res = CliRunner().invoke(main, args)
    _one_error_line(res, "scaling.txt")
    res = CliRunner().invoke(main, args + ["--force"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "scaling.txt").read_bytes() == first and os.listdir(tmp_path) == ["scaling.txt"]


def test_an_error_raised_while_ctrl_c_is_handled_is_still_the_interrupt(tmp_path, monkeypatch):
    """Ctrl-C inside a zip entry's close makes numpy's savez raise zipfile's ValueError ("Can't close the ZIP file
    while there is an open writing handle"): the command still ends as interrupted (exit status 130, 128 + SIGINT),
    not with a one-line input error (exit 2), and leaves no file (the rare CI failure of the SIGINT test, code 2
    'during')."""
    import zipfile

    orig = zipfile._ZipWriteFile.close
    calls = [0]

    def close(self):
        calls[0] += 1
        if calls[0] == 2:
            raise KeyboardInterrupt
        return orig(self)

    monkeypatch.setattr(zipfile._ZipWriteFile, "close", close)
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(main, ["simulate", "--duration", "10", "--out", "run.npz", "--no-progress"])
    assert calls[0] >= 2 and res.exit_code == 130, (res.exit_code, res.output)
    assert res.output.strip().splitlines()[-1] == "Interrupted (SIGINT): run.npz not written (any previous file left " \
                                                  "as it was).", res.output
    assert list(tmp_path.iterdir()) == []
    # the mechanism is zipfile's: without the interrupt's context the same ValueError is an input error
    from errbudget.cli import UsageInputError, _input_errors

    with pytest.raises(UsageInputError):
        with _input_errors():
            raise ValueError("Can't close the ZIP file")


def test_a_ctrl_c_swallowed_where_it_landed_still_stops_the_run(monkeypatch):
    """A Ctrl-C that lands in a weakref callback or a ``__del__`` is printed and dropped by Python ("Exception
    ignored in ..."): measured, 10 of 60 SIGINTs to ``simulate --out run.nc`` ran on to exit 0. The command line's
    sticky handler records it and the run stops at its next chunk."""
    import signal as _signal

    import errbudget as eb
    from errbudget import _io

    monkeypatch.setattr(_io, "_PENDING", [False])
    old = _signal.getsignal(_signal.SIGINT)
    try:
        _signal.signal(_signal.SIGINT, _signal.default_int_handler)
        _io.sticky_sigint()
        assert _signal.getsignal(_signal.SIGINT) is _io._sticky_handler
        with pytest.raises(KeyboardInterrupt):
            _io._sticky_handler(_signal.SIGINT, None)  # as if delivered, and swallowed by whoever ran then
        with pytest.raises(KeyboardInterrupt):  # the next chunk raises it again
            eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), duration=100.0, dt=0.25, chunk=64)
    finally:
        _signal.signal(_signal.SIGINT, old)
    _io._PENDING[0] = False
    assert eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), duration=100.0, dt=0.25,
                       chunk=64).omega_hat.shape == (400, 3)
    # a handler the caller chose stays
    _signal.signal(_signal.SIGINT, _signal.SIG_IGN)
    try:
        _io.sticky_sigint()
        assert _signal.getsignal(_signal.SIGINT) == _signal.SIG_IGN
    finally:
        _signal.signal(_signal.SIGINT, old)
