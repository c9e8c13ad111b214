"""SIGINT, SIGTERM and SIGHUP (issue 24: N10, N13 and item 4): no partial file, the previous result kept, and an
exit status that says whether the new output is complete (the table in ``errbudget.cli``).

- In process: :class:`errbudget._io.Interrupted`, the sticky handlers over Python's defaults only, the hold around
  a rename (a signal there is delivered after it, and the rename recorded), the command line's statuses when an
  interrupt lands mid-stream, after the rename or in click's code.
- Real processes (``tests/_signals.py``): a reduced run of ``benchmarks/signal_trials.py``, seven trials per
  signal, one at each place a signal is aimed (the whole run, the stream, the held rename, after the rename,
  click's exit, while the status is decided, Python's finalization), first writes and overwrites; zero partial
  files, lost previous results and exit-status mismatches. ``pytest -s`` prints the table.
- ``errbudget sweep`` sent SIGTERM mid-run: exit 143, its worker processes gone, no output and no temporary file,
  and the same command resumes to the whole result.
"""
import os
import pickle
import signal
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from errbudget import _io
from errbudget.cli import main

sys.path.insert(0, str(Path(__file__).parent))
import _signals as S  # noqa: E402

#: trials per signal (one per mode) and the run's length, s (4e5 samples: about 1.3 s, 42 MB)
PER_SIGNAL = 7
DURATION = 1e5
#: the seed of the moments
SEED = 20250125


@pytest.fixture
def sticky():
    """The command line's handlers in this process for the test, and the caller's back after it.

    The handled signals are first put back to Python's defaults: a suite started with SIGINT ignored (a background
    job of a shell without job control, ``make test &`` in a script) would otherwise keep it ignored, as errbudget
    leaves an ignored signal ignored, and the tests below would see no interrupt."""
    before = {s: signal.getsignal(s) for s in _io.HANDLED_SIGNALS}
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for s in _io.HANDLED_SIGNALS:
        if s != signal.SIGINT:
            signal.signal(s, signal.SIG_DFL)
    _io.sticky_signals()
    try:
        yield
    finally:
        _io.restore_signals(before)


def test_interrupted_is_a_keyboard_interrupt_with_its_signal():
    e = _io.Interrupted(signal.SIGTERM)
    assert isinstance(e, KeyboardInterrupt) and e.signum == signal.SIGTERM and str(e) == "SIGTERM"
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is _io.Interrupted and back.signum == signal.SIGTERM
    assert set(_io.HANDLED_SIGNALS) == {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}


def test_sticky_signals_replace_only_pythons_defaults_and_are_restored():
    old = {s: signal.getsignal(s) for s in _io.HANDLED_SIGNALS}
    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)  # nohup's: stays ignored
        saved = _io.sticky_signals()
        assert set(saved) == {signal.SIGINT, signal.SIGTERM}
        assert signal.getsignal(signal.SIGINT) is _io._sticky_handler
        assert signal.getsignal(signal.SIGTERM) is _io._sticky_handler
        assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
        _io.restore_signals(saved)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def test_a_signal_in_a_hold_is_delivered_after_it(sticky):
    with pytest.raises(_io.Interrupted) as info:
        with _io._signals_held():
            os.kill(os.getpid(), signal.SIGTERM)  # recorded, not raised: the block goes on
            for _ in range(1000):  # the handler runs between bytecodes
                pass
            reached = True
    assert reached and info.value.signum == signal.SIGTERM and _io.received() == signal.SIGTERM
    with pytest.raises(_io.Interrupted):  # and a swallowed one is raised again at the next chunk
        _io.check_interrupt()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signal_while_the_file_is_written_leaves_the_previous_file(tmp_path, sticky, sig):
    target = tmp_path / "run.bin"
    target.write_bytes(b"previous")
    with pytest.raises(_io.Interrupted) as info:
        with _io.atomic_write(target, overwrite=True) as fh:
            fh.write(b"new, half")
            os.kill(os.getpid(), sig)
            for _ in range(1000):
                pass
    assert info.value.signum == sig
    assert os.listdir(tmp_path) == ["run.bin"] and target.read_bytes() == b"previous"
    assert _io.committed() == []


def test_a_signal_in_the_rename_is_delivered_after_it_and_the_rename_recorded(tmp_path, sticky, monkeypatch):
    target = tmp_path / "run.bin"
    target.write_bytes(b"previous")
    real = os.replace

    def replace(src, dst):
        os.kill(os.getpid(), signal.SIGTERM)  # lands in the held region, before the rename
        for _ in range(1000):
            pass
        real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(_io.Interrupted):
        _io.write_bytes(target, b"new", overwrite=True)
    assert os.listdir(tmp_path) == ["run.bin"] and target.read_bytes() == b"new"
    assert _io.committed() == [str(target.resolve())]


def test_a_signal_inside_an_h5netcdf_write_lands_after_the_chunk_and_leaves_no_file(tmp_path, sticky, monkeypatch):
    """Every h5netcdf call of the NetCDF writer runs with the signals held: a SIGINT that arrives inside h5py's
    write of one variable is raised once the whole chunk is written (never between h5py's own steps), and the
    writer's clean-up leaves no file."""
    import h5netcdf

    from errbudget.analysis import runfiles

    real = h5netcdf.Variable.__setitem__
    written = []

    def setitem(self, key, value):
        if self.name.lstrip("/") == "omega":
            os.kill(os.getpid(), signal.SIGINT)  # would be raised at the next bytecode, were it not held
            for _ in range(1000):
                pass
        real(self, key, value)
        written.append(self.name.lstrip("/"))

    monkeypatch.setattr(h5netcdf.Variable, "__setitem__", setitem)
    m, z = 8, np.zeros((8, 3))
    with pytest.raises(_io.Interrupted) as info:
        with runfiles.netcdf_writer(tmp_path / "run.nc", m, 0.5, False, False) as w:
            w.write_samples(0, np.arange(m) * 0.5, z, z, z, z)
    assert info.value.signum == signal.SIGINT
    assert written[-5:] == ["t", "omega", "alpha", "omega_hat", "alpha_hat"]
    assert os.listdir(tmp_path) == []


#: stderr of a trial's child that SIGINT reached while errbudget/__main__.py imported errbudget._io (its
#: module body importing tempfile), before the handler was set: Python's own ending (seen under load, 0.07 s in)
BEFORE_THE_HANDLER = """Traceback (most recent call last):
  File "<frozen runpy>", line 198, in _run_module_as_main
  File "<frozen runpy>", line 88, in _run_code
  File "/work/main/errbudget/__main__.py", line 4, in <module>
    from . import _io
  File "/work/main/errbudget/_io.py", line 35, in <module>
    import tempfile
  File "/root/.pyenv/versions/3.11.7/lib/python3.11/tempfile.py", line 48, in <module>
    import weakref as _weakref
  File "<frozen importlib._bootstrap>", line 1176, in _find_and_load
KeyboardInterrupt
"""


def test_the_start_up_ending_is_told_from_errbudget_having_the_say():
    """Python's default ending (before the handler) is 'killed in start-up' only when no running errbudget function
    and none of errbudget's own words are in it."""
    assert S.before_the_handler("") and S.before_the_handler(BEFORE_THE_HANDLER)
    in_cli = BEFORE_THE_HANDLER.replace("from . import _io\n  File \"/work/main/errbudget/_io.py\", line 35",
                                        "from .cli import main\n  File \"/work/main/errbudget/cli.py\", line 9")
    assert in_cli != BEFORE_THE_HANDLER and not S.before_the_handler(in_cli)  # the handler was set by then
    running = BEFORE_THE_HANDLER.replace("line 35, in <module>", "line 300, in atomic_path")
    assert running != BEFORE_THE_HANDLER and not S.before_the_handler(running)
    handler = ('Traceback (most recent call last):\n  File "<frozen importlib._bootstrap>", line 1165, in '
               '_find_and_load\n  File "/work/main/errbudget/_io.py", line 100, in _sticky_handler\n    raise '
               'Interrupted(signum)\nerrbudget._io.Interrupted: SIGINT\n')
    assert not S.before_the_handler(handler)
    assert not S.before_the_handler("Interrupted (SIGINT): stopped before the end; no file written.\n")
    assert not S.before_the_handler(BEFORE_THE_HANDLER.replace("KeyboardInterrupt", "ValueError: x"))


def _simulate(tmp_path, *extra):
    return CliRunner().invoke(main, ["simulate", "--duration", "100", "--no-progress", "--out",
                                     str(tmp_path / "run.nc"), *extra])


def test_the_cli_status_of_an_interrupt_mid_stream(tmp_path, monkeypatch):
    """N10's ending in process: SIGTERM (as its Interrupted) in the stream gives 143 and its line, no file."""
    from errbudget.analysis import simulation as sim

    def write(self, ch):
        raise _io.Interrupted(signal.SIGTERM)

    monkeypatch.setattr(sim._NetCDFWriter, "write", write)
    res = _simulate(tmp_path)
    assert res.exit_code == 143, res.output
    assert res.output.strip().splitlines()[-1] == (f"Interrupted (SIGTERM): {tmp_path / 'run.nc'} not written "
                                                    "(any previous file left as it was).")
    assert os.listdir(tmp_path) == []


def test_the_cli_status_of_an_interrupt_after_the_rename_is_complete(tmp_path, monkeypatch):
    """N13 in process: the interrupt lands after run.nc replaced its target (here in the summary's echo): the
    output is complete, exit status 0 with the line that says so (it was click's 'Aborted!', exit 1)."""
    import click

    real = click.echo

    def echo(message=None, *a, **kw):
        if isinstance(message, str) and "written:" in message:
            raise _io.Interrupted(signal.SIGINT)
        return real(message, *a, **kw)

    monkeypatch.setattr(click, "echo", echo)
    res = _simulate(tmp_path)
    assert res.exit_code == 0, res.output
    assert res.output.strip().splitlines()[-1] == (f"Interrupted (SIGINT) after the output was complete: "
                                                    f"{tmp_path / 'run.nc'} written.")
    import errbudget as eb

    ds = eb.load(tmp_path / "run.nc")
    assert ds.sizes["time"] == 400
    ds.close()
    # and over a previous result, interrupted before its rename: 130, the previous file as it was
    before = (tmp_path / "run.nc").read_bytes()
    monkeypatch.setattr(click, "echo", real)

    def fsync(fd):  # the last step before the rename
        raise _io.Interrupted(signal.SIGHUP)

    monkeypatch.setattr(os, "fsync", fsync)
    res = _simulate(tmp_path, "--force", "--seed", "3")
    monkeypatch.undo()
    assert res.exit_code == 129, res.output
    assert (tmp_path / "run.nc").read_bytes() == before and os.listdir(tmp_path) == ["run.nc"]


def test_a_command_of_several_files_names_those_written_and_not(tmp_path, monkeypatch):
    """``datasheet --plot --json``: an interrupt between its two files: 130, the line names both."""
    def write_text(path, *a, **kw):  # the JSON, written after the plot
        raise _io.Interrupted(signal.SIGINT)

    monkeypatch.setattr(_io, "write_text", write_text)
    res = CliRunner().invoke(main, ["datasheet", "--plot", str(tmp_path / "a.png"), "--json",
                                    str(tmp_path / "a.json")])
    monkeypatch.undo()
    assert res.exit_code == 130, res.output
    assert res.output.strip().splitlines()[-1] == (f"Interrupted (SIGINT): {tmp_path / 'a.json'} not written (any "
                                                    f"previous file left as it was); written before the interrupt: "
                                                    f"{tmp_path / 'a.png'}.")
    assert sorted(os.listdir(tmp_path)) == ["a.png"]


def test_signals_at_random_moments_to_real_processes(tmp_path):
    """Reduced ``benchmarks/signal_trials.py``: SIGINT, SIGTERM and SIGHUP, one trial at each aim (7), first writes and
    overwrites: no partial or temporary file, no lost previous result, the exit status right in every trial."""
    refs = S.make_references(tmp_path / "refs", DURATION)
    rng = np.random.default_rng(SEED)
    plans = S.plan_trials(PER_SIGNAL, rng, refs["seconds"], ("SIGINT", "SIGTERM", "SIGHUP"),
                          modes=S.MODES, t_stream=refs["stream_seconds"])
    work = tmp_path / "trials"
    work.mkdir()
    records = S.run_trials(work, plans, refs, DURATION, workers=2)
    rows, text = S.table(records)
    print(f"\nsignal trials: {len(records)} runs of {DURATION:g} s ({refs['samples']} samples, an uninterrupted "
          f"run {refs['seconds']:.2f} s), seed {SEED}\n{text}")
    failed = [r for r in records if not r["ok"]]
    assert not failed, "\n".join(repr({k: r[k] for k in ("i", "signal", "mode", "overwrite", "phase", "code",
                                                         "state", "stray", "last_line", "stderr")})
                                 for r in failed[:3])
    assert len(records) == 3 * PER_SIGNAL and sum(r["overwrite"] for r in records) == 3 * (PER_SIGNAL // 2)
    for name, sig in S.SIGNALS.items():
        mine = [r for r in records if r["signal"] == name]
        # the aimed trials reached their place: after the rename, complete with its line (N13) ...
        after = [r for r in mine if r["mode"] in ("after", "exit", "decide")]
        assert all(r["aimed"] and r["state"] == "new" and r["code"] == 0 and r["last_line"] for r in after), after
        final = [r for r in mine if r["mode"] == "final"]  # once the status is said, a signal changes nothing
        assert all(r["aimed"] and r["state"] == "new" and r["code"] == 0 for r in final), final
        # ... and in the stream, not written: 128 + N and no .part (N10)
        stream = [r for r in mine if r["mode"] == "stream"]
        assert all(r["aimed"] and r["phase"] == "during the write" and r["code"] == 128 + sig for r in stream), stream


def test_a_stream_trial_that_missed_the_write_is_re_aimed_and_every_attempt_counts(monkeypatch):
    """A ``stream`` trial whose write ended before its delay (a run faster than the references: it failed CI once,
    'finished first') runs again at half the delay; a failed attempt fails the trial; other modes are not re-aimed."""
    seen = []

    def attempt(i, work, plan, refs, duration, env):
        seen.append(plan["delay"])
        phase = "finished" if plan["delay"] > 1 else "during the write"
        return {**plan, "phase": phase, "ok": plan["delay"] != 2.0}

    monkeypatch.setattr(S, "_attempt", attempt)
    rec = S.run_trial(0, None, {"signal": "SIGINT", "mode": "stream", "delay": 4.0}, None, 1.0)
    assert seen == [4.0, 2.0, 1.0] and rec["reaimed"] == 2 and rec["missed"] == ["finished", "finished"]
    assert rec["phase"] == "during the write" and rec["ok"] is False  # the attempt at 2.0 failed its checks
    seen.clear()
    rec = S.run_trial(0, None, {"signal": "SIGINT", "mode": "stream", "delay": 64.0}, None, 1.0, reaims=3)
    assert seen == [64.0, 32.0, 16.0, 8.0] and rec["phase"] == "finished" and rec["reaimed"] == 3  # then it stops
    seen.clear()
    rec = S.run_trial(0, None, {"signal": "SIGINT", "mode": "after", "delay": 4.0}, None, 1.0)
    assert seen == [4.0] and rec["reaimed"] == 0 and rec["ok"] is True


def test_sigterm_to_a_sweep_stops_its_workers_and_it_resumes(tmp_path):
    """``errbudget sweep`` on a local cluster sent SIGTERM mid-run (it killed the client on the spot, SIG_DFL):
    exit 143 with its line, the worker processes gone, no output and no temporary file beside the resumable
    points; the same command again computes the rest (exit 0, every point)."""
    rec = S.sweep_trial(tmp_path / "sw", signal.SIGTERM)
    assert rec["code"] == 128 + signal.SIGTERM, rec
    assert rec["last_line"] == f"Interrupted (SIGTERM): {tmp_path / 'sw' / 'r.nc'} not written (any previous file " \
                               "left as it was).", rec
    assert rec["workers"] >= 2 and rec["left"] == [], rec
    assert not rec["out_exists"] and rec["stray"] == [] and 6 <= rec["stored"] < 24, rec
    assert rec["resumed_code"] == 0 and rec["resumed_complete"] and rec["after_resume"] == ["r.nc", "s.toml"], rec


def test_a_signal_in_the_netcdf_files_close_does_not_leave_it_half_closed(tmp_path, sticky, monkeypatch):
    """A signal inside h5netcdf's close (its flush) stopped the close half-way; the File's ``__del__`` closed it
    again at exit and printed h5py's KeyError traceback after the command's last line (1 of 130 trials). The
    close is held: it completes, then the interrupt is raised."""
    import h5netcdf

    import errbudget as eb
    from errbudget.analysis.simulation import simulate_to_file

    files, real_init, real_flush = [], h5netcdf.File.__init__, h5netcdf.File.flush

    def init(self, *a, **kw):
        files.append(self)
        real_init(self, *a, **kw)

    def flush(self):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):
            pass
        real_flush(self)

    monkeypatch.setattr(h5netcdf.File, "__init__", init)
    monkeypatch.setattr(h5netcdf.File, "flush", flush)
    with pytest.raises(_io.Interrupted):
        simulate_to_file(tmp_path / "run.nc", eb.Array.paper(1.0), eb.ConstantRotation.paper(1.0), duration=100.0)
    assert len(files) == 1 and files[0]._closed and os.listdir(tmp_path) == []
