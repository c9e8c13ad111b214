"""SIGINT, SIGTERM and SIGHUP at seeded random moments to ``errbudget simulate --out run.nc`` (issue 24, N10/N13).

Each trial (``tests/_signals.py``: :func:`run_trial`) runs ``python -m errbudget simulate --duration D --seed 1
--out run.nc`` (NetCDF, streamed chunk by chunk) in a directory of its own, as a first write or over a previous
result (``--force``; seed 2, its SHA-256 recorded), and sends one signal: after a delay drawn over the whole run
(start-up, the stream, the rename, the exit), or aimed by a marker into the stream, the rename (``os.replace``
slowed, both sides of the commit point), the summary printed after the rename, click's own exit code, or the
moment the exit status is decided. Afterwards: no temporary or other file may be left, the previous result must
be intact or the new one complete (``eb.load``, every sample, equal to an uninterrupted run of the same seed), and
the exit status must say which (0: complete; 128 + N: not written; see ``errbudget.cli``).

Prints the plan, the table (trials per signal, partial files, lost previous results, exit-status mismatches, and
how the trials ended), each failed trial in full, and a ``--sweep`` check: ``errbudget sweep`` on a local cluster
sent SIGTERM mid-run (its worker processes gone, no output file, no temporary file, the same command resumes).
Exit status 0 whatever was found (``--strict``: 1 on any failure).

Usage: ``python benchmarks/signal_trials.py [--trials N] [--hup N] [--duration D] [--seed S] [--workers W]
[--modes free,stream,...] [--sweep] [--strict] [--json FILE]``; the defaults (60 SIGINT, 60 SIGTERM, 10 SIGHUP,
every aim) are the full size.
"""
import os
import pathlib
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import signal  # noqa: E402
import tempfile  # noqa: E402

import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

import _signals as S  # noqa: E402
from _machine import machine_facts  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=60, help="trials per signal for SIGINT and SIGTERM [60]")
    ap.add_argument("--hup", type=int, default=10, help="SIGHUP trials [10]")
    ap.add_argument("--duration", type=float, default=2e5,
                    help="the run's --duration, s [2e5: 8e5 samples, about 1.5 s and 84 MB here]")
    ap.add_argument("--seed", type=int, default=20250124, help="seed of the moments [20250124]")
    ap.add_argument("--workers", type=int, default=2, help="trials at once [2]")
    ap.add_argument("--modes", default=None, help="the aims in turn, comma-separated, of " + ",".join(S.MODES)
                    + " [free twice as often as each other]")
    ap.add_argument("--sweep", action="store_true", help="also the sweep's SIGTERM trial")
    ap.add_argument("--strict", action="store_true", help="exit 1 if any trial failed")
    ap.add_argument("--json", default=None, help="write every trial's record here")
    args = ap.parse_args(argv)

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    print("signal_trials: SIGINT/SIGTERM/SIGHUP at random moments to errbudget simulate --out run.nc")
    for line in machine_facts():
        print("  " + line)
    with tempfile.TemporaryDirectory(prefix="errbudget-signals-") as tmp:
        work = pathlib.Path(tmp)
        refs = S.make_references(work / "refs", args.duration, env)
        print(f"run: --duration {args.duration:g} s, {refs['samples']} samples, {refs['size_mb']:.1f} MB .nc; an "
              f"uninterrupted run takes {refs['seconds']:.2f} s; moments seed {args.seed}; slowed windows "
              f"{S.SLOW_S} s")
        rng = np.random.default_rng(args.seed)
        modes = None if args.modes is None else [m.strip() for m in args.modes.split(",")]
        if modes is not None and not set(modes) <= set(S.MODES):
            ap.error(f"--modes: expected some of {', '.join(S.MODES)}, got {args.modes!r}")
        plans = S.plan_trials(args.trials, rng, refs["seconds"], ("SIGINT", "SIGTERM"), modes,
                              t_stream=refs["stream_seconds"])
        plans += S.plan_trials(args.hup, rng, refs["seconds"], ("SIGHUP",), modes, t_stream=refs["stream_seconds"])
        modes = {m: sum(1 for p in plans if p["mode"] == m) for m in S.MODES}
        print("plan: " + ", ".join(f"{m} {n}" for m, n in modes.items()) + f"; {len(plans)} trials, "
              f"{sum(p['overwrite'] for p in plans)} of them overwrites (--force)")
        trials = work / "trials"
        trials.mkdir()
        t0 = time.perf_counter()
        records = S.run_trials(trials, plans, refs, args.duration, args.workers, env)
        print(f"trials done in {time.perf_counter() - t0:.0f} s")
        rows, text = S.table(records)
        print("\n" + text + "\n")
        total = {k: sum(r[k] for r in rows) for k in ("trials", "partial files", "lost previous",
                                                       "status mismatches", "wrong stderr line", "hung")}
        not_aimed = [r for r in records if not r["aimed"]]
        print(f"total: {total['trials']} trials, partial files {total['partial files']}, lost previous results "
              f"{total['lost previous']}, exit-status mismatches {total['status mismatches']}, wrong or noisy stderr "
              f"{total['wrong stderr line']}, hung {total['hung']}"
              f" (trials whose aim was not reached before the run ended: {len(not_aimed)})")
        by_mode = {}
        for r in records:
            by_mode.setdefault(r["mode"], {}).setdefault((r["state"], r["code"]), 0)
            by_mode[r["mode"]][(r["state"], r["code"])] += 1
        print("endings per mode (result state, exit status: count):")
        for m in S.MODES:
            if m in by_mode:
                print(f"  {m:<7} " + ", ".join(f"{s} {c}: {n}" for (s, c), n in sorted(by_mode[m].items(),
                                                                                    key=lambda x: str(x))))
        failed = [r for r in records if not r["ok"]]
        for r in failed:
            print("FAILED", json.dumps({k: r[k] for k in r if k != "stderr"}))
            print("  stderr:", r["stderr"][-600:].replace("\n", "\n    "))
        sweep = None
        if args.sweep:
            sweep = S.sweep_trial(work / "sweep", signal.SIGTERM, env=env)
            print(f"\nsweep, SIGTERM after >= 6 of 24 points: exit status {sweep['code']} ({sweep['last_line']!r}); "
                  f"worker processes {sweep['workers']}, alive 20 s after the client ended {len(sweep['left'])}; "
                  f"output written {sweep['out_exists']}; stray files {sweep['stray']}; points kept for the "
                  f"resumption {sweep['stored']}; the same command again: exit {sweep['resumed_code']}, every "
                  f"point there {sweep['resumed_complete']}, files after it {sweep['after_resume']}")
        if args.json:
            with open(args.json, "w") as fh:
                json.dump({"records": records, "rows": rows, "sweep": sweep}, fh, indent=1, default=str)
    bad = bool(failed) or (sweep is not None and not (sweep["code"] == 128 + signal.SIGTERM and not sweep["left"]
                                                      and not sweep["out_exists"] and not sweep["stray"]
                                                      and sweep["resumed_code"] == 0 and sweep["resumed_complete"]))
    return 1 if (args.strict and bad) else 0


if __name__ == "__main__":
    sys.exit(main())
