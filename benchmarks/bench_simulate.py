"""Wall time and peak memory of a full-size ``errbudget.simulate()`` run.

What is measured
----------------
The run: ``errbudget.simulate(Array.paper(1.0), ConstantRotation.paper(5.0),
SensorErrors.paper(), duration=2e6, dt=0.25, estimator='rotated', prior='self')``,
i.e. 8e6 samples of the paper's layout (four triads, 12 elements) with the paper's
sensors (white noise 7.6e-5/sqrt(3) m/s^2 per element and the worst-case bias drift
5.9e-7 m/s^2/day) at the constant ``omega = 5 (1, 1, 1)/sqrt(3)`` rad/s.

1. Wall-time ratio: simulate's wall time divided by the time numpy takes to draw the
   same number of standard normals (8e6 samples x 12 elements = 9.6e7) with
   ``numpy.random.default_rng(seed).standard_normal((m, 12))`` in chunks of
   ``m = errbudget.analysis.simulation.DEFAULT_CHUNK`` samples, as simulate draws
   them. Numba is warmed up first (a short simulate call); the two timings are
   interleaved and the best (minimum) of several repeats of each is kept, so both see
   the same machine.
2. Peak memory: the same run in a fresh child process (``sys.executable`` on this
   script with a hidden ``--child`` flag). Reported, with nothing subtracted: the
   ``VmHWM`` line of the child's ``/proc/self/status`` read at its end, and the
   child's ``ru_maxrss`` (``resource.getrusage(RUSAGE_CHILDREN)`` in a tiny launcher
   process, see ``_LAUNCHER`` for why not directly); the goal is judged on the larger
   of the two. For reference, the same for a child that only imports the modules the
   run uses (``import errbudget`` alone is lazy and loads none of them).
3. For information (no goal): the same ratio and peak memory for a random motion,
   ``errbudget.paper_trajectory(1.0, duration=2e6)`` (the paper's Fig. 2 trajectory,
   spline-interpolated), at the same size.

Goals (the project's goals)
--------------------------------
simulate at 8e6 samples: peak memory < 1 GB (10^9 bytes) and wall time <= 1.5 x the
time of numpy's normal draws.

Usage::

    .venv/bin/python benchmarks/bench_simulate.py            # full size, T = 2e6 s
    .venv/bin/python benchmarks/bench_simulate.py --quick    # smoke test, T = 2e4 s

The script always exits 0 (timings are reported, never asserted).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

import errbudget as eb
from _machine import machine_facts, usable_cores  # noqa: E402
from errbudget.analysis.simulation import DEFAULT_CHUNK

GOAL_RATIO = 1.5  # simulate wall time / numpy normal draws
GOAL_MEMORY = 1e9  # bytes
DT = 0.25  # s
MB = 1e6


# --------------------------------------------------------------------------- setup
def make_motion(kind, duration):
    if kind == "constant":
        return eb.ConstantRotation.paper(5.0)
    if kind == "random":
        return eb.paper_trajectory(1.0, duration=duration)
    raise ValueError(f"motion kind: {kind!r}")


def run_simulate(motion, duration, seed=0):
    """The benchmarked call; returns the SimulationResult."""
    return eb.simulate(eb.Array.paper(1.0), motion, eb.SensorErrors.paper(),
                       duration=duration, dt=DT, estimator="rotated", prior="self", seed=seed)


def draw_normals(n, n_elements, seed):
    """numpy's share of the work: n x E standard normals in simulate's chunks."""
    rng = np.random.default_rng(seed)
    for s in range(0, n, DEFAULT_CHUNK):
        z = rng.standard_normal((min(DEFAULT_CHUNK, n - s), n_elements))
    return z


CPU = {}  # label -> best CPU seconds of this (main) thread, for the line on a loaded machine


def timed(fn, label=None):
    t0, c0 = time.perf_counter(), time.thread_time()
    out = fn()
    dt, cpu = time.perf_counter() - t0, time.thread_time() - c0
    del out
    if label is not None:
        CPU[label] = min(CPU.get(label, np.inf), cpu)
    return dt


# ---------------------------------------------------------------- child processes
def vm_hwm():
    """Peak RSS of this process from /proc/self/status, bytes (None if unavailable)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def import_run_modules():
    """Import the modules a simulate run uses (``import errbudget`` alone loads nothing: it is lazy)."""
    import errbudget.analysis.simulation  # noqa: F401
    import errbudget.estimation.w_estimators  # noqa: F401
    import errbudget.model.motion  # noqa: F401
    import errbudget.model.readings  # noqa: F401
    import errbudget.model.sources  # noqa: F401


def child_main(kind, duration):
    """Body of a fresh child: imports only, or one full simulate; prints one JSON line."""
    import_run_modules()
    t0 = time.perf_counter()
    n = 0
    if kind != "import":
        res = run_simulate(make_motion(kind, duration), duration)
        n = len(res.omega_hat)
        ok = bool(np.all(np.isfinite(res.omega_hat)))
    else:
        ok = True
    wall = time.perf_counter() - t0
    print(json.dumps({"kind": kind, "samples": n, "wall": wall, "finite": ok, "vmhwm": vm_hwm()}))
    return 0


# A tiny launcher between this (large) process and the measured child. The kernel
# charges a child's ru_maxrss with the RSS of the process it was forked/vforked from
# (the old address space is accounted at exec), so a child started directly from here
# would report at least this process's RSS. Started from the launcher (a bare
# interpreter, ~10 MB), the grandchild's ru_maxrss is its own peak, overstated by at
# most the launcher's RSS.
_LAUNCHER = """
import json, os, resource, subprocess, sys
p = subprocess.run(sys.argv[1:], stdout=subprocess.PIPE, text=True)
ru = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
print(json.dumps({"rc": p.returncode, "maxrss_kib": ru, "out": p.stdout}))
"""


def measure_child(kind, duration):
    """Run child_main in a fresh interpreter (via the launcher); its peak RSS two ways.

    ``maxrss``: the child's ``ru_maxrss`` (``RUSAGE_CHILDREN`` of the launcher), bytes;
    ``vmhwm``: ``VmHWM`` of the child's ``/proc/self/status`` at its end, bytes.
    """
    cmd = [sys.executable, os.path.abspath(__file__), "--child", kind, "--duration", repr(duration)]
    proc = subprocess.run([sys.executable, "-c", _LAUNCHER, *cmd], stdout=subprocess.PIPE, text=True)
    try:
        outer = json.loads(proc.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {"kind": kind, "error": f"launcher exited with {proc.returncode}"}
    if outer["rc"] != 0:
        return {"kind": kind, "error": f"child exited with {outer['rc']}"}
    info = json.loads(outer["out"].strip().splitlines()[-1])
    info["maxrss"] = outer["maxrss_kib"] * 1024  # Linux: KiB
    return info


# ---------------------------------------------------------------------------- main
def yes(ok):
    return "yes" if ok else "NO"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced size (smoke test): T = 2e4 s (8e4 samples)")
    ap.add_argument("--duration", type=float, default=None, help="T, s (default 2e6, --quick 2e4)")
    ap.add_argument("--repeat", type=int, default=None, help="repeats per timing, best kept (default 3, --quick 2)")
    ap.add_argument("--no-random", action="store_true", help="skip the random-motion run (information only)")
    ap.add_argument("--child", choices=["import", "constant", "random"], help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    duration = args.duration or (2e4 if args.quick else 2e6)
    if args.child:
        return child_main(args.child, duration)
    repeat = max(1, args.repeat or (2 if args.quick else 3))
    n = int(round(duration / DT))
    E = eb.Array.paper(1.0).n_elements
    kinds = ["constant"] + ([] if args.no_random else ["random"])

    print("bench_simulate: errbudget.simulate, paper layout and sensors, estimator 'rotated', prior 'self'")
    for line in machine_facts("; simulate draws the next chunk's noise in one background thread"):
        print("  " + line)
    print(f"  T = {duration:.3g} s, dt = {DT} s: n = {n:.3g} samples x {E} elements = {n * E:.3g} normals; "
          f"chunk = {DEFAULT_CHUNK} samples; best of {repeat}")
    print()

    # the motions are built once, outside the timings; warm up numba (compile or load
    # from its cache) with a short run of each
    motions = {kind: make_motion(kind, duration) for kind in kinds}
    for kind in kinds:
        run_simulate(motions[kind], duration=min(duration, 1000.0))
    draw_normals(DEFAULT_CHUNK, E, 0)

    # interleaved timings, best of `repeat`
    t_draw = np.inf
    t_sim = {k: np.inf for k in kinds}
    for r in range(repeat):
        t_draw = min(t_draw, timed(lambda: draw_normals(n, E, r), "draw"))
        for kind in kinds:
            t_sim[kind] = min(t_sim[kind], timed(lambda: run_simulate(motions[kind], duration, seed=r), kind))

    # peak memory, each in a fresh process
    mem = {"import": measure_child("import", duration)}
    for kind in kinds:
        mem[kind] = measure_child(kind, duration)

    def mb(info, key):
        v = info.get(key)
        return f"{v / MB:.0f}" if v else "?"

    print(f"{'timing':<52}  {'best s':>8}  {'ns/sample':>9}")
    print("-" * 73)
    print(f"{'numpy standard_normal, ' + f'{n * E:.3g} normals in chunks':<52}  {t_draw:>8.3f}  {1e9 * t_draw / n:>9.1f}")
    for kind in kinds:
        label = f"simulate, {'constant omega (paper Fig. 3a)' if kind == 'constant' else 'random motion (paper Fig. 2)'}"
        print(f"{label:<52}  {t_sim[kind]:>8.3f}  {1e9 * t_sim[kind] / n:>9.1f}")
    print()
    print(f"{'peak memory of a fresh child process':<52}  {'ru_maxrss MB':>12}  {'VmHWM MB':>9}  {'wall s':>7}")
    print("-" * 86)
    for key, label in (("import", "imports only (reference)"),
                       ("constant", "simulate, constant omega"), ("random", "simulate, random motion")):
        if key not in mem:
            continue
        info = mem[key]
        if "error" in info:
            print(f"{label:<52}  {info['error']}")
            continue
        wall = f"{info['wall']:.2f}" if key != "import" else "-"
        print(f"{label:<52}  {mb(info, 'maxrss'):>12}  {mb(info, 'vmhwm'):>9}  {wall:>7}")
    print("  (MB = 10^6 bytes; the child's whole peak RSS, nothing subtracted; wall = the child's simulate call"
          " after its imports, numba cache load included)")
    print()

    def peak_of(info):  # the larger of the two measures, bytes (None if the child failed)
        vals = [v for v in (info.get("maxrss"), info.get("vmhwm")) if v]
        return max(vals) if vals else None

    ratio = t_sim["constant"] / t_draw
    peak = peak_of(mem["constant"])
    rows = [
        ("wall time / numpy normal draws, constant omega", f"{ratio:.3f}", f"<= {GOAL_RATIO}", yes(ratio <= GOAL_RATIO)),
        ("peak memory of the child, constant omega",
         f"{peak / MB:.0f} MB" if peak else "?", f"< {GOAL_MEMORY / MB:.0f} MB", yes(bool(peak) and peak < GOAL_MEMORY)),
    ]
    if "random" in kinds:
        rr = t_sim["random"] / t_draw
        pr = peak_of(mem["random"])
        rows.append(("wall time / numpy normal draws, random motion", f"{rr:.3f}", "(info)", "-"))
        rows.append(("peak memory of the child, random motion", f"{pr / MB:.0f} MB" if pr else "?", "(info)", "-"))
    print(f"{'goal':<50}  {'measured':>10}  {'target':>10}  {'met':>4}")
    print("-" * 80)
    for what, val, target, met in rows:
        print(f"{what:<50}  {val:>10}  {target:>10}  {met:>4}")
    if any(not mem[k].get("finite", True) for k in kinds if "error" not in mem[k]):
        print("  WARNING: a child run produced non-finite omega_hat")
    print("  for information, on a loaded machine: simulate's main-thread CPU time / the draws' CPU time, "
          + ", ".join(f"{k} {CPU[k] / CPU['draw']:.3f}" for k in kinds)
          + " (the compiled loops, the error processes' values and bookkeeping; their random draws run in a"
            " background thread)")
    if usable_cores() < 2:
        print("  note: fewer than 2 usable cores; simulate cannot overlap its noise draws with the compiled"
              " loops, so the ratio is that of a serial run")
    if args.quick:
        print("  (--quick: reduced size, the figures are a smoke test, not the benchmark)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
