"""The benchmark figures before and after a change, measured in the same run.

For each figure below, the base's own benchmark script (run from a git worktree of
the base commit, with ``PYTHONPATH`` pointing at that worktree so that it imports the
base's errbudget) and the current one (this repository's working tree) are run as
subprocesses, alternately, ``--repeat`` times each; their printed output is parsed
and the table ``figure, base, current, current/base`` printed (the median over the
repeats; every value in the details below the table). The machine is shared and
noisy: only figures measured in the same run are compared, and the order alternates
(base first in odd rounds, current first in even ones) so that a trend in the load
does not favour either side.

===========================================  ====================  ==============
figure                                       script                better
===========================================  ====================  ==============
estimator samples/s, rotated, self prior     bench_estimator.py    higher
simulate() wall time / numpy normal draws    bench_simulate.py     lower
Allan deviation speed-up over allantools     bench_stability.py    higher
budgets/s, paper layout (4 triads)           bench_budget.py       higher
budgets/s, 12 triads                         bench_budget.py       higher
fused filter samples/s                       bench_fused.py        higher
sweep overhead per 1-s point, ms             bench_sweep.py        lower
simulate() peak memory, MB                   bench_simulate.py     lower
Fig. 3a wall / numpy normal draws            bench_stability.py    lower
Fig. 3a peak memory, MB                      bench_stability.py    lower
import errbudget, ms                         bench_startup.py      lower
errbudget --help, ms                         bench_startup.py      lower
first cached budget(), ms                    bench_startup.py      lower
===========================================  ====================  ==============

The base defaults to 7eb9380, the commit before the restructuring into layers. A
worktree of the base is looked up in ``git worktree list``; if there is none, one is
created in a temporary directory (``git worktree add --detach``) and removed at the
end. numba caches its compiled functions next to the source files, so the base's
cache and the current one never collide; CasADi's disk cache is per errbudget
version and code hash.

Usage::

    .venv/bin/python benchmarks/compare.py                 # full size, 3 rounds (tens of minutes)
    .venv/bin/python benchmarks/compare.py --quick         # smoke test (scripts' --quick), 1 round
    .venv/bin/python benchmarks/compare.py --dry-run       # print the plan, run nothing

Exit status: 0, unless a script fails (non-zero exit or timeout): then 1. Figures are
reported, never judged: a figure a script did not print is shown as ``n/a``.
"""
from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_BASE = "7eb9380"

_NUM = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"

#: (key, label, script, regular expression with one group, higher is better)
FIGURES = [
    ("estimator", "estimator samples/s (rotated, self prior)", "bench_estimator.py",
     r"errbudget rotated/self\s*:\s*" + _NUM + r"\s*samples/s", True),
    ("simulate", "simulate() wall / numpy normal draws", "bench_simulate.py",
     r"wall time / numpy normal draws, constant omega\s+" + _NUM, False),
    ("allan", "Allan deviation speed-up over allantools", "bench_stability.py",
     r"allantools\s+" + _NUM + r"\s*s:\s*speed-up\s+" + _NUM + r"\s*x", True),
    ("budget_paper", "budgets/s, paper layout (4 triads)", "bench_budget.py",
     r"(?m)^paper layout \(4 triads\)\s+" + _NUM + r"\s+" + _NUM, True),
    ("budget_12", "budgets/s, 12 triads", "bench_budget.py",
     r"(?m)^12 triads\s+" + _NUM + r"\s+" + _NUM, True),
    ("fused", "fused filter samples/s", "bench_fused.py",
     r"errbudget fused \(least squares \+ filter\):\s*" + _NUM + r"\s*samples/s", True),
    ("sweep_overhead", "sweep overhead per 1-s point, ms", "bench_sweep.py",
     r"engine on 1 worker.*?,\s*" + _NUM + r"\s*ms per point", False),
    ("simulate_mb", "simulate() peak memory, MB", "bench_simulate.py",
     r"peak memory of the child, constant omega\s+" + _NUM + r"\s*MB", False),
    ("fig3a", "Fig. 3a wall / numpy normal draws", "bench_stability.py",
     r"(?s)2\. Fig\. 3a.*?ratio\s+" + _NUM, False),
    ("fig3a_mb", "Fig. 3a peak memory, MB", "bench_stability.py",
     r"Fig\. 3a \(T =[^)]*\)\s+" + _NUM + r"\s*MB", False),
    ("import_ms", "import errbudget, ms", "bench_startup.py", r"import errbudget:\s*" + _NUM + r"\s*ms", False),
    ("help_ms", "errbudget --help, ms", "bench_startup.py",
     r"errbudget --help \(whole process\):\s*" + _NUM + r"\s*ms", False),
    ("budget_ms", "first cached budget(), ms", "bench_startup.py",
     r"first cached budget\(\) \(imports included\):\s*" + _NUM + r"\s*ms", False),
]
SCRIPTS = list(dict.fromkeys(f[2] for f in FIGURES))  # in order, once each


def parse(text, key):
    """The figure ``key`` from a script's output (float), or None if it is not there."""
    _, _, _, pattern, _ = next(f for f in FIGURES if f[0] == key)
    m = re.search(pattern, text)
    if m is None:
        return None
    return float(m.group(m.lastindex))  # the last group: the speed-up / the budgets/s column


def git(*args, cwd=ROOT):
    return subprocess.run(["git", *args], cwd=cwd, check=True, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True).stdout.strip()


def find_worktree(commit):
    """An existing worktree (not this one) whose HEAD is ``commit``, or None."""
    entries, cur = [], {}
    for line in git("worktree", "list", "--porcelain").splitlines() + [""]:
        if not line:
            if cur:
                entries.append(cur)
            cur = {}
            continue
        k, _, v = line.partition(" ")
        cur[k] = v
    for e in entries:
        path = Path(e.get("worktree", ""))
        if e.get("HEAD") == commit and path.resolve() != ROOT and (path / "benchmarks").is_dir():
            return path
    return None


class BaseWorktree:
    """The base's worktree: an existing one, or a temporary one removed on exit."""

    def __init__(self, ref, dry_run=False):
        self.commit = git("rev-parse", "--verify", f"{ref}^{{commit}}")
        self.path = find_worktree(self.commit)
        self.created = False
        self.dry_run = dry_run

    def __enter__(self):
        if self.path is None:
            if self.dry_run:
                self.path = Path(tempfile.gettempdir()) / "errbudget-base-XXXXXX" / "base"  # would be created
                return self
            self.path = Path(tempfile.mkdtemp(prefix="errbudget-base-")) / "base"
            try:
                git("worktree", "add", "--detach", str(self.path), self.commit)
            except subprocess.CalledProcessError:
                self.path.parent.rmdir()
                raise
            self.created = True
        return self

    def __exit__(self, *exc):
        if self.created:
            try:
                git("worktree", "remove", "--force", str(self.path))
            except subprocess.CalledProcessError as err:
                print(f"warning: could not remove the worktree {self.path}: {err.stderr.strip()}", file=sys.stderr)
            git("worktree", "prune")
            try:
                self.path.parent.rmdir()
            except OSError:
                pass
        return False


def run_script(tree, script, quick, timeout, log_dir=None, tag=""):
    """Run ``tree/benchmarks/script`` with ``PYTHONPATH=tree``; (returncode, stdout, stderr, seconds)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree)
    cmd = [sys.executable, str(tree / "benchmarks" / script)] + (["--quick"] if quick else [])
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, cwd=tree, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=timeout)
        rc, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as exc:
        rc, out, err = "timeout", exc.stdout or "", exc.stderr or ""
        out = out.decode() if isinstance(out, bytes) else out
        err = err.decode() if isinstance(err, bytes) else err
    wall = time.perf_counter() - t0
    if log_dir is not None:
        Path(log_dir, f"{tag}{Path(script).stem}.out").write_text(out + ("\n--- stderr\n" + err if err else ""))
    return rc, out, err, wall


def fmt(v):
    return "n/a" if v is None else f"{v:.4g}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="figures: " + "; ".join(f"{f[1]} ({f[2]})" for f in FIGURES))
    ap.add_argument("--base", default=DEFAULT_BASE, help=f"the base commit or ref (default {DEFAULT_BASE})")
    ap.add_argument("--repeat", type=int, default=None,
                    help="runs of each script on each side, alternating (default 3, --quick 1)")
    ap.add_argument("--quick", action="store_true", help="pass --quick to the scripts (a smoke test, not a comparison)")
    ap.add_argument("--only", action="append", choices=SCRIPTS, metavar="SCRIPT",
                    help=f"run only this script (repeatable; one of {', '.join(SCRIPTS)})")
    ap.add_argument("--timeout", type=float, default=None, help="per script run, s (default 3600, --quick 600)")
    ap.add_argument("--log-dir", default=None, help="keep every run's output in this directory")
    ap.add_argument("--dry-run", action="store_true", help="print the plan (worktree, commands) and run nothing")
    args = ap.parse_args(argv)
    repeat = max(1, args.repeat or (1 if args.quick else 3))
    timeout = args.timeout or (600.0 if args.quick else 3600.0)
    scripts = [s for s in SCRIPTS if not args.only or s in args.only]
    figures = [f for f in FIGURES if f[2] in scripts]
    if args.log_dir:
        Path(args.log_dir).mkdir(parents=True, exist_ok=True)

    head = git("rev-parse", "--short", "HEAD")
    dirty = bool(git("status", "--porcelain", "--", "errbudget", "benchmarks"))
    with BaseWorktree(args.base, dry_run=args.dry_run) as base:
        trees = {"base": base.path, "current": ROOT}
        print(f"compare: base {args.base} = {base.commit[:10]} at {base.path}"
              f"{' (temporary worktree)' if base.created else ''}")
        print(f"         current {head}{' + uncommitted changes' if dirty else ''} at {ROOT}")
        load = " ".join(f"{x:.2f}" for x in os.getloadavg())
        print(f"         python {sys.executable}; {repeat} round(s); {'--quick' if args.quick else 'full size'}; "
              f"load average {load}")
        for tree in trees.values():
            missing = [s for s in scripts if not (tree / "benchmarks" / s).is_file()]
            if missing and not args.dry_run:
                print(f"error: {tree} has no benchmarks/{', '.join(missing)}", file=sys.stderr)
                return 1
        if args.dry_run:
            for r in range(repeat):
                order = ("base", "current") if r % 2 == 0 else ("current", "base")
                for script in scripts:
                    for side in order:
                        print(f"  round {r + 1}: PYTHONPATH={trees[side]} {sys.executable} "
                              f"{trees[side] / 'benchmarks' / script}{' --quick' if args.quick else ''}")
            return 0

        values = {(f[0], side): [] for f in figures for side in trees}
        failed = []
        t_start = time.perf_counter()
        for r in range(repeat):
            order = ("base", "current") if r % 2 == 0 else ("current", "base")
            for script in scripts:
                for side in order:
                    tag = f"r{r + 1}-{side}-"
                    print(f"  round {r + 1}/{repeat}: {side:<7} {script:<20} ...", end="", flush=True)
                    rc, out, err, wall = run_script(trees[side], script, args.quick, timeout, args.log_dir, tag)
                    got = []
                    for f in figures:
                        if f[2] == script:
                            v = parse(out, f[0]) if rc == 0 else None
                            values[(f[0], side)].append(v)
                            got.append(fmt(v))
                    print(f" {wall:6.1f} s  {'FAILED (' + str(rc) + ')' if rc != 0 else ', '.join(got)}", flush=True)
                    if rc != 0:
                        failed.append(f"{side} {script} (round {r + 1}: {rc})")
                        print("    its stderr ends:\n" + "\n".join("    " + ln for ln in err.splitlines()[-12:]),
                              flush=True)

    def median(vs):
        vs = [v for v in vs if v is not None]
        return statistics.median(vs) if vs else None

    print()
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"median over {repeat} round(s), each value itself the script's best of its own repeats; "
          f"{(time.perf_counter() - t_start) / 60:.1f} min; load average now {load}")
    width = max(len(f[1]) for f in figures) + 2
    print(f"{'figure':<{width}} {'better':>6}  {'base':>10}  {'current':>10}  {'current/base':>12}")
    print("-" * (width + 46))
    for key, label, _, _, higher in figures:
        b, c = median(values[(key, "base")]), median(values[(key, "current")])
        ratio = f"{c / b:.3f}" if b and c is not None else "n/a"
        print(f"{label:<{width}} {'higher' if higher else 'lower':>6}  {fmt(b):>10}  {fmt(c):>10}  {ratio:>12}")
    print()
    print("every round (base | current):")
    for key, label, _, _, _ in figures:
        b = " ".join(fmt(v) for v in values[(key, "base")])
        c = " ".join(fmt(v) for v in values[(key, "current")])
        print(f"  {label:<{width}} {b} | {c}")
    if args.quick:
        print("(--quick: reduced sizes; fixed costs dominate and the two sides' --quick sizes may differ: a smoke "
              "test, not a comparison)")
    if any(v is None for vs in values.values() for v in vs) and not failed:
        print("warning: some figures were not found in a script's output (n/a)")
    if failed:
        print("FAILED: " + "; ".join(failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
