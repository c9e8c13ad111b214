"""Wall time of ``errbudget paper all`` (what ``make paper`` runs), on the sweep engine against the single-process
route, in one run; and whether their files are the same.

Each route is a fresh process (``errbudget paper all --force --no-progress --out DIR``):

- ``--serial``: every part in this process, one call after another (the baseline);
- the default: the parts' calls on a local Dask cluster of one worker process per core;
- with ``--before TREE`` also the ``paper all`` of another checkout (``PYTHONPATH=TREE``, e.g. a
  ``git worktree`` of the commit before a change), for a before/after figure.

The files are then compared line by line, the provenance lines (which name the code's
commit) left out: the numbers must be the same (goal: identical; wall time goal for the
default route: <= 60 s on 2 cores).

With ``--keep DIR`` the routes' directories stay (``DIR/serial``, ``DIR/cluster``, ``DIR/before``), each
beside its command's standard output (``DIR/serial.out``, ...): ``tests/test_paper_engine.py`` reads the
``--quick`` run's files instead of running ``paper all --quick`` twice more.

Usage: ``python benchmarks/bench_paper.py [--before TREE] [--quick] [--keep DIR]``.
"""
import argparse
import contextlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import machine_facts

ROOT = Path(__file__).resolve().parents[1]


def _run(out, extra=(), pythonpath=None, quick=False):
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    cmd = [sys.executable, "-m", "errbudget", "paper", "all", "--force", "--no-progress", "--out", str(out), *extra]
    if quick:
        cmd.append("--quick")
    t = time.perf_counter()  # run from the tree it imports (python -m puts the working directory first on sys.path)
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT if pythonpath is None else pythonpath)
    wall = time.perf_counter() - t
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
    out.with_name(out.name + ".out").write_text(res.stdout)
    return wall


def _body(path):
    """A file's lines without its provenance (the lines naming the code commit)."""
    return [line for line in path.read_text().splitlines() if "code commit" not in line]


def _compare(a, b):
    names = sorted(p.name for p in a.iterdir() if p.suffix in (".csv", ".md", ".txt", ".html"))
    other = sorted(p.name for p in b.iterdir() if p.suffix in (".csv", ".md", ".txt", ".html"))
    if names != other:
        return [f"files differ: {sorted(set(names) ^ set(other))}"]
    return [n for n in names if _body(a / n) != _body(b / n)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", type=Path, default=None, help="a checkout whose paper all is timed too")
    ap.add_argument("--quick", action="store_true", help="paper all --quick (a check of the benchmark)")
    ap.add_argument("--keep", type=Path, default=None,
                    help="a new or empty directory that keeps the routes' files and standard outputs")
    args = ap.parse_args()
    if args.keep is not None and args.keep.exists() and (not args.keep.is_dir() or any(args.keep.iterdir())):
        ap.error(f"--keep: {args.keep} exists and is not an empty directory")
    print("bench_paper: errbudget paper all, the sweep engine against the single-process route")
    for line in machine_facts():
        print("  " + line)
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() if args.keep is None else contextlib.nullcontext(args.keep) as tmp:
        tmp = Path(tmp)
        walls = {"serial": _run(tmp / "serial", ["--serial"], quick=args.quick),
                 "cluster": _run(tmp / "cluster", quick=args.quick)}
        if args.before is not None:
            before = args.before.resolve()
            walls["before"] = _run(tmp / "before", pythonpath=before, quick=args.quick)
            made = (tmp / "before" / "scaling.txt").read_text().splitlines()[0]
            print(f"  before's files: {made.lstrip('# ')}")
        print(f"  --serial (one process): {walls['serial']:.1f} s")
        print(f"  default (local cluster, {len(os.sched_getaffinity(0))} workers): {walls['cluster']:.1f} s "
              f"(goal <= 60 s): {walls['serial'] / walls['cluster']:.2f}x the serial route")
        diff = _compare(tmp / "serial", tmp / "cluster")
        print(f"  files of the two routes identical (provenance aside): {not diff}" + (f" {diff}" if diff else ""))
        if "before" in walls:
            print(f"  before ({args.before}): {walls['before']:.1f} s: {walls['before'] / walls['cluster']:.2f}x "
                  "the default route")
            diff = _compare(tmp / "before", tmp / "cluster")
            print(f"  files identical to before's (provenance aside): {not diff}" + (f" {diff}" if diff else ""))


if __name__ == "__main__":
    main()
