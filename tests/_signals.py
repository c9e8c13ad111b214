"""Signals sent to real ``errbudget`` processes: the child's set-up and the trials of ``tests/test_signals.py`` and
``benchmarks/signal_trials.py``.

A suite started in the background by a non-interactive shell (``make test &``, ``nohup``, some CI runners) runs
with SIGINT (and under ``nohup`` SIGHUP) ignored, and a child inherits that: errbudget then leaves the signal
ignored and the child runs to its end, so a test of the signal would test nothing. Pass :func:`restore_sigint`
(SIGINT only, as before) or :func:`restore_signals` (SIGINT, SIGTERM, SIGHUP) as ``preexec_fn``.

A trial (:func:`run_trial`) starts ``python -m errbudget simulate --duration D --seed 1 --out run.nc`` (NetCDF,
streamed) in a directory of its own, as a first write or over a previous result (``--force``; its SHA-256
recorded), sends one signal at a seeded moment and checks afterwards:

- no temporary or other file is left in the directory beside ``run.nc``;
- ``run.nc`` is the previous result, intact (its hash), or the new one complete: it loads with ``eb.load``, has
  every sample and equals the uninterrupted reference run of the same seed; anything else is a partial file, and
  an overwrite that leaves no intact file has lost the previous result;
- the exit status says which (the table of ``errbudget.cli``): 0 exactly when the new result is complete,
  otherwise 128 + N; the one other ending allowed is a signal in Python's own start-up, before errbudget has set
  a handler: the default action (killed by the signal; for SIGINT a KeyboardInterrupt traceback in the import
  machinery) with no errbudget frame but module bodies being imported, and nothing written, counted apart
  ("killed in start-up", :func:`before_the_handler`);
- the last line on stderr says it in words, and no traceback comes with it: with the new result complete, none
  (the signal came too late) or "Interrupted (SIG...) after the output was complete: run.nc written." (or
  "... after the command had finished ..."); otherwise "Interrupted (SIG...): run.nc not written (any previous
  file left as it was)." or "... stopped before the end; no file written." (before the command declared its
  output).

Where the signal is aimed (``mode``):

``free``
    ``python -m errbudget`` as it is; the signal after a delay drawn uniformly over the whole run (start-up,
    the stream, the rename and the exit).
``stream``
    Once the temporary file has begun to grow, after a drawn delay of at most half the stream (the shorter
    reference run's); if the write has ended before the delay is over, the trial is run again with half the delay
    (:func:`run_trial`).
``rename``, ``after``, ``exit``, ``decide``, ``final``
    The same command with one function slowed by ``SLOW_S`` (``python -c``: a wrapper that patches the timing
    and nothing else, then runs the module ``errbudget`` as ``__main__``), which writes a marker file outside the
    trial's directory on entry; the signal goes at a drawn moment in the slowed window. ``rename``: ``os.replace``
    of ``run.nc`` sleeps before and after the real rename (inside the held region: the signal lands on either
    side of the commit point); ``after``: the summary's ``click.echo``, after the rename, in the command;
    ``exit``: the top context's closing (``Context.__exit__``), in click's own code after the command;
    ``decide``: the command line's ``_exit_status``, while the exit status is decided; ``final``: an ``atexit``
    function, in Python's finalization once the status is decided and said (the signal must change nothing and
    print nothing).
"""
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def restore_sigint():
    """In the child, before exec: SIGINT back to its default, so that Python installs its handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def restore_signals():
    """In the child, before exec: SIGINT, SIGTERM and SIGHUP back to their defaults (errbudget handles them)."""
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)


#: the sleep of a slowed function, s (the window a targeted signal is aimed into)
SLOW_S = 0.3
#: a trial that has not ended this long after its signal counts as hung
HANG_S = 120.0
#: every place a signal is aimed at (see the module docstring)
MODES = ("free", "stream", "rename", "after", "exit", "decide", "final")
SIGNALS = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM, "SIGHUP": signal.SIGHUP}

_HOOK = r"""
import os, sys, time, runpy
mode, marker, slow = sys.argv[1], sys.argv[2], float(sys.argv[3])
def mark():
    open(marker, "w").close()
if mode == "rename":
    _replace = os.replace
    def replace(src, dst, **kw):
        if os.fspath(dst).endswith("run.nc"):
            mark(); time.sleep(slow); _replace(src, dst, **kw); time.sleep(slow)
        else:
            _replace(src, dst, **kw)
    os.replace = replace
elif mode == "after":
    import click
    _echo = click.echo
    def echo(message=None, *a, **kw):
        if isinstance(message, str) and "written:" in message:
            mark(); time.sleep(slow)
        return _echo(message, *a, **kw)
    click.echo = echo
elif mode == "exit":
    import click
    name = "_close_with_exception_info" if hasattr(click.Context, "_close_with_exception_info") else "close"
    _close = getattr(click.Context, name)
    def close(self, *a, **kw):
        if self.parent is None:
            mark(); time.sleep(slow)
        return _close(self, *a, **kw)
    setattr(click.Context, name, close)
elif mode == "decide":
    import errbudget.cli as cli
    _status = cli._exit_status
    def status(*a, **kw):
        mark(); time.sleep(slow)
        return _status(*a, **kw)
    cli._exit_status = status
elif mode == "final":
    import atexit
    def last():
        mark(); time.sleep(slow)
    atexit.register(last)  # runs in Python's finalization, after the command line's last line
sys.argv = ["errbudget"] + sys.argv[4:]
runpy.run_module("errbudget", run_name="__main__", alter_sys=True)
"""


def simulate_args(duration, seed, force=False):
    """The options of ``errbudget simulate`` of a trial (streamed NetCDF, ``run.nc``)."""
    return ["simulate", "--duration", repr(float(duration)), "--seed", str(seed), "--out", "run.nc",
            "--no-progress"] + (["--force"] if force else [])


def command(args, mode="free", marker=None):
    """``python -m errbudget ARGS``, or for a targeted ``mode`` the same through the slowing wrapper."""
    if mode in ("free", "stream"):
        return [sys.executable, "-m", "errbudget", *args]
    return [sys.executable, "-c", _HOOK, mode, str(marker), repr(SLOW_S), *args]


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_reference(path):
    """``omega_hat`` of a complete run file (the comparison of :func:`run_trial`)."""
    import errbudget as eb

    ds = eb.load(path)
    try:
        return np.asarray(ds["omega_hat"].values)
    finally:
        ds.close()


def make_references(work, duration, env=None):
    """Two uninterrupted runs in ``work``: the reference (seed 1) and the previous result (seed 2).

    Returns
    -------
    dict
        ``ref`` (omega_hat of seed 1), ``prev`` (the path of seed 2's file), ``prev_sha``, ``seconds`` (the
        longer run's wall time), ``stream_seconds`` (the shorter run's stream: from its temporary file's first
        bytes to its exit, as a ``stream`` trial sees it), ``samples``, ``size_mb``.
    """
    out = {}
    times, streams = [], []
    for name, seed in (("ref", 1), ("prev", 2)):
        d = Path(work) / name
        d.mkdir(parents=True)
        t0 = time.perf_counter()
        proc = subprocess.Popen(command(simulate_args(duration, seed)), cwd=d, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, env=env)
        t_stream = _stream_began(proc, d, t0 + 600)
        _, stderr = proc.communicate(timeout=600)
        t1 = time.perf_counter()
        times.append(t1 - t0)
        streams.append(t1 - (t_stream if t_stream is not None else t0))
        if proc.returncode != 0:
            raise RuntimeError(f"reference run failed ({proc.returncode}): {stderr[-2000:]}")
        out[name] = d / "run.nc"
    out["ref"] = load_reference(out["ref"])
    out["prev_sha"] = sha256(out["prev"])
    out["seconds"] = max(times)
    out["stream_seconds"] = min(streams)
    out["samples"] = len(out["ref"])
    out["size_mb"] = out["prev"].stat().st_size / 1e6
    return out


def _stream_began(proc, d, deadline):
    """The moment (``time.perf_counter``) the run in ``d`` began to write its temporary file, or None if it ended
    (or the deadline passed) before."""
    while proc.poll() is None and time.perf_counter() < deadline:
        try:
            parts = [p for p in os.listdir(d) if p.endswith(".part")]
            if parts and os.path.getsize(Path(d) / parts[0]) > 0:
                return time.perf_counter()
        except FileNotFoundError:
            pass
        time.sleep(0.0005)
    return None


def plan_trials(n_per_signal, rng, t_full, signals=("SIGINT", "SIGTERM"), modes=None, t_stream=None):
    """The trials' plans: for each signal ``n_per_signal`` of them, first writes and overwrites alternating, the
    modes in turn (``modes``: the cycle; default :data:`MODES` with ``free`` twice as often) and each one's delay
    drawn from ``rng``: over ``1.1 t_full`` for ``free`` (s, an uninterrupted run's wall time), over half the
    stream for ``stream`` (``t_stream``, s, :func:`make_references`' ``stream_seconds``; default ``t_full - 1``).

    Returns
    -------
    list of dict
        ``signal`` (name), ``overwrite``, ``mode``, ``delay`` (s: after the start for ``free``, after the stream
        began for ``stream``, after the marker for the targeted modes).
    """
    cycle = list(modes) if modes is not None else ["free", "free", "stream", "rename", "after", "exit", "decide",
                                                   "final"]
    plans = []
    for name in signals:
        for i in range(n_per_signal):
            mode = cycle[i % len(cycle)]
            if mode == "free":
                delay = float(rng.uniform(0.0, 1.1 * t_full))
            elif mode == "stream":
                span = t_full - 1.0 if t_stream is None else t_stream
                delay = float(rng.uniform(0.0, 0.5 * max(span, 0.1)))
            elif mode == "rename":
                delay = float(rng.uniform(0.0, 2 * SLOW_S))
            else:
                delay = float(rng.uniform(0.0, SLOW_S))
            plans.append({"signal": name, "overwrite": bool(i % 2), "mode": mode, "delay": delay})
    return plans


def _changed(target, st0):
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return False
    return st0 is None or (st.st_ino, st.st_size, st.st_mtime_ns) != (st0.st_ino, st0.st_size, st0.st_mtime_ns)


def _is_complete(target, ref):
    """The file loads with eb.load, has every sample and equals the reference run."""
    try:
        got = load_reference(target)
    except Exception:  # noqa: BLE001 - anything unreadable is a partial file
        return False
    return got.shape == ref.shape and bool(np.array_equal(got, ref))


def run_trial(i, work, plan, refs, duration, env=None, reaims=3):
    """One trial (see the module docstring); returns the record of what happened, ``ok`` False on any failure.

    A ``stream`` trial whose signal missed the write (the run faster this time than the references its delay was
    drawn from: the write had ended when the delay was over) is run again with half the delay, at most ``reaims``
    times. Every attempt is checked as a trial of its own, and the record is the last one's: its ``ok`` holds only
    if every attempt's did, ``reaimed`` counts the attempts before it and ``missed`` gives their phases.
    """
    missed, delay = [], plan["delay"]
    while True:
        rec = _attempt(i, work, {**plan, "delay": delay}, refs, duration, env)
        if plan["mode"] != "stream" or rec["phase"] == "during the write" or len(missed) == reaims:
            break
        missed.append(rec)
        delay /= 2
    rec["reaimed"], rec["missed"] = len(missed), [m["phase"] for m in missed]
    rec["ok"] = rec["ok"] and all(m["ok"] for m in missed)
    return rec


def _attempt(i, work, plan, refs, duration, env):
    """One attempt of :func:`run_trial`: the child started, the signal sent as ``plan`` says, the outcome checked."""
    sig = SIGNALS[plan["signal"]]
    mode, overwrite = plan["mode"], plan["overwrite"]
    d = Path(work) / f"t{i:03d}"
    d.mkdir()
    hooks = Path(work) / f"t{i:03d}.hooks"  # the marker lives outside the trial's directory
    hooks.mkdir()
    marker = hooks / "marker"
    target = d / "run.nc"
    if overwrite:
        shutil.copyfile(refs["prev"], target)
    st0 = os.stat(target) if overwrite else None
    # Python's fault handler in the child: a crash (SIGSEGV in the NetCDF write, seen once in 1,004 trials of 5e4 s,
    # under make test's load) then leaves its Python stack on stderr, which the record keeps
    env = {**(os.environ if env is None else env), "PYTHONFAULTHANDLER": "1"}
    proc = subprocess.Popen(command(simulate_args(duration, 1, overwrite), mode, marker), cwd=d, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=restore_signals)
    t0 = time.perf_counter()
    aimed = True
    if mode == "free":
        time.sleep(plan["delay"])
    else:
        deadline = t0 + 3 * refs["seconds"] + 30 + 4 * SLOW_S
        if mode == "stream":
            aimed = _stream_began(proc, d, deadline) is not None
        else:
            while proc.poll() is None and time.perf_counter() < deadline:
                if marker.exists():
                    break
                time.sleep(0.0005)
            else:
                aimed = False
        time.sleep(plan["delay"])
    # where the run was when the signal went
    names = os.listdir(d)
    if proc.poll() is not None:
        phase = "finished"
    elif any(n.endswith(".part") for n in names):
        phase = "during the write"
    elif _changed(target, st0):
        phase = "after the rename"
    else:
        phase = "before the write"
    if proc.poll() is None:
        proc.send_signal(sig)
    t_sig = time.perf_counter() - t0
    try:
        _, err = proc.communicate(timeout=HANG_S)
        hung = False
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        hung = True
    err = err.decode(errors="replace")
    code = proc.returncode
    stray = sorted(n for n in os.listdir(d) if n != "run.nc")
    if not target.exists():
        state = "absent"
    elif overwrite and sha256(target) == refs["prev_sha"]:
        state = "previous"
    elif _is_complete(target, refs["ref"]):
        state = "new"
    else:
        state = "partial"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    last = lines[-1] if lines else ""
    name = plan["signal"]
    startup = code in (-sig, 1) and before_the_handler(err)
    if state == "new":
        status_ok = code == 0
        line_ok = not lines or last in (f"Interrupted ({name}) after the output was complete: run.nc written.",
                                        f"Interrupted ({name}) after the command had finished: run.nc written.")
    elif state in ("absent", "previous"):
        status_ok = code == 128 + sig or startup
        line_ok = startup or last in (f"Interrupted ({name}): run.nc not written (any previous file left as it was).",
                                      f"Interrupted ({name}): stopped before the end; no file written.")
    else:
        status_ok = line_ok = False
    line_ok = line_ok and (startup or "Traceback" not in err)  # a traceback is noise where errbudget has the say
    lost = overwrite and state in ("absent", "partial")
    rec = {"i": i, **plan, "aimed": aimed, "phase": phase, "t_signal": round(t_sig, 3), "code": code,
           "state": state, "stray": stray, "partial": state == "partial" or bool(stray), "lost": lost,
           "startup": startup and state != "new", "status_ok": status_ok, "line_ok": line_ok, "hung": hung,
           "last_line": last,
           "stderr": err if len(err) <= 3000 else err[:1500] + "\n...\n" + err[-1500:]}
    rec["ok"] = not (rec["partial"] or lost or hung) and status_ok and line_ok
    shutil.rmtree(d)
    shutil.rmtree(hooks)
    return rec


_ERRBUDGET_FRAME = re.compile(r'File "[^"]*errbudget/([\w/]+)\.py", line \d+, in (\S+)')


def before_the_handler(err):
    """Whether a child's stderr ``err`` shows Python's own ending for a signal, before errbudget set its handler.

    Nothing, or a plain ``KeyboardInterrupt`` traceback (the default SIGINT handler) whose only errbudget frames
    are module bodies being imported (``in <module>``: ``errbudget/__main__.py`` imports ``errbudget._io``, and
    the handler is set once that import is done). Any frame of a running errbudget function (the command line,
    ``_io``'s handler), the handler's ``Interrupted`` or its line means errbudget had the say.
    """
    if "Interrupted" in err:
        return False
    frames = _ERRBUDGET_FRAME.findall(err)
    if any(func != "<module>" or module == "cli" for module, func in frames):
        return False
    lines = [ln for ln in err.splitlines() if ln.strip()]
    return not lines or lines[-1] == "KeyboardInterrupt"


def run_trials(work, plans, refs, duration, workers=2, env=None):
    """Every plan's trial, ``workers`` at a time (threads driving child processes); the records in plan order."""
    import concurrent.futures

    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        futs = [pool.submit(run_trial, i, work, p, refs, duration, env) for i, p in enumerate(plans)]
        return [f.result() for f in futs]


def table(records):
    """The summary: per signal, the trials, partial files, lost previous results, exit-status mismatches, how the
    trials ended and how many were re-aimed. Returns (rows, text)."""
    rows = []
    for name in SIGNALS:
        rs = [r for r in records if r["signal"] == name]
        if not rs:
            continue
        c = lambda pred: sum(1 for r in rs if pred(r))  # noqa: E731
        rows.append({"signal": name, "trials": len(rs), "overwrites": c(lambda r: r["overwrite"]),
                     "partial files": c(lambda r: r["partial"]), "lost previous": c(lambda r: r["lost"]),
                     "status mismatches": c(lambda r: not r["status_ok"]),
                     "wrong stderr line": c(lambda r: not r["line_ok"]), "hung": c(lambda r: r["hung"]),
                     "new complete (0)": c(lambda r: r["state"] == "new"),
                     "not written (128+N)": c(lambda r: r["state"] != "new" and r["code"] == 128 + SIGNALS[name]),
                     "killed in start-up": c(lambda r: r["startup"]),
                     "previous kept": c(lambda r: r["state"] == "previous"),
                     "before write": c(lambda r: r["phase"] == "before the write"),
                     "during write": c(lambda r: r["phase"] == "during the write"),
                     "after rename": c(lambda r: r["phase"] == "after the rename"),
                     "finished first": c(lambda r: r["phase"] == "finished"),
                     "re-aimed": c(lambda r: r["reaimed"] > 0)})
    keys = list(rows[0]) if rows else []
    width = [max(len(k), 7) for k in keys]
    text = ["  ".join(k.rjust(w) for k, w in zip(keys, width))]
    for row in rows:
        text.append("  ".join(str(row[k]).rjust(w) for k, w in zip(keys, width)))
    return rows, "\n".join(text)


# --------------------------------------------------------------------------------------- a sweep's client
SWEEP = """
[sweep]
task = "ensemble"
seed = 7
[task]
members = 3000
[[axis]]
key = "array.l"
values = [0.5, 1.0, 2.0, 3.0, 4.0, 6.0]
[[axis]]
key = "motion.w"
values = [0.5, 1.0, 1.5, 2.0]
"""


def _descendants(pid):
    """The pids of every process below ``pid`` (Linux /proc)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            tasks = os.listdir(f"/proc/{p}/task")
        except OSError:
            continue
        for t in tasks:
            try:
                with open(f"/proc/{p}/task/{t}/children") as fh:
                    kids = [int(x) for x in fh.read().split()]
            except OSError:
                kids = []
            out += kids
            todo += kids
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(") ")[-1][:1] not in ("Z", "X")
    except OSError:
        return False


def sweep_trial(work, sig=signal.SIGTERM, after_points=6, env=None, grace_s=20.0):
    """``errbudget sweep`` (a local cluster of 2 workers) sent ``sig`` once ``after_points`` points are stored.

    Returns
    -------
    dict
        ``code``, ``last_line``, ``workers`` (processes under the client when the signal went), ``left`` (those
        still alive ``grace_s`` after the client ended), ``out_exists``, ``stray`` (files beside the output and its
        ``.parts`` directory), ``stored`` (points kept for the resumption), ``resumed_code`` (the same command
        again), ``resumed_complete`` (every point of the result without an error).
    """
    import xarray as xr

    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    spec = work / "s.toml"
    spec.write_text(SWEEP)
    out = work / "r.nc"
    cmd = [sys.executable, "-m", "errbudget", "sweep", str(spec), "--out", str(out), "--workers", "2",
           "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=restore_signals)
    parts = Path(str(out) + ".parts")
    t0 = time.time()
    while proc.poll() is None and time.time() - t0 < 180 and len(list(parts.glob("p*.json"))) < after_points:
        time.sleep(0.05)
    kids = _descendants(proc.pid)
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=HANG_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    err = err.decode(errors="replace")
    t1 = time.time()
    while time.time() - t1 < grace_s and any(_alive(k) for k in kids):
        time.sleep(0.1)
    left = [k for k in kids if _alive(k)]
    stored = len(list(parts.glob("p*.json")))
    stray = sorted(n for n in os.listdir(work) if n not in ("s.toml", "r.nc.parts"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    rec = {"code": proc.returncode, "last_line": lines[-1] if lines else "", "workers": len(kids), "left": left,
           "out_exists": out.exists(), "stray": stray, "stored": stored, "stderr": err[-1500:]}
    again = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)
    rec["resumed_code"] = again.returncode
    try:
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            rec["resumed_complete"] = bool(np.all(ds["error"].values == "")) and ds["error"].size == 24
    except Exception:  # noqa: BLE001
        rec["resumed_complete"] = False
    rec["after_resume"] = sorted(os.listdir(work))
    return rec
