"""The large property-based fuzz run over every public entry point, and CLI runs.

Draws ``--examples`` inputs (default 21,000, as ``make fuzz``: about 3 % are skipped, an
argument that does not build, so that at least 2e4 are run) spread over the entry points of
``tests/fuzz_strategies.py`` by their weights, runs each in a child process (a
per-call time limit, ``RLIMIT_AS``, ``ERRBUDGET_MEMORY_LIMIT=256M``; a watchdog
restarts the child past a call that hangs in compiled code), and prints:

- the table: inputs per entry point and counts per outcome class;
- for each failure class and root cause (exception type, errbudget location,
  message shape), the count and the shortest reproducer;
- ``--cli`` runs of ``python -m errbudget ...`` with fuzzed options and configs
  (default 60; ``report`` with hostile file names, ``--out`` and array names,
  ``datasheet``, ``sweep`` with damaged base and axis files): each must exit 0, or 2
  with exactly one ``Error:`` line, no traceback, no partial or temporary file left,
  no nan in a table, no hostile string active in an HTML or Markdown file written.

The large run also opens a FIFO and ``/dev/zero`` as ``[array] file``, as a sweep's
``base`` or axis file (and ``/dev/urandom``), FIFOs named ``.npz``/``.nc`` as result
files, and a 2 MB ``.npz`` that inflates to 2 GiB (``tests/test_fuzz.py`` does not). Exit
status 0 whatever was found (``--strict``: 1 if any failure), so that
``tests/test_benchmarks.py`` can run ``--quick``.

Usage: ``python benchmarks/fuzz.py [--examples N] [--seed S] [--cli N] [--quick] [--strict]
[--json FILE] [--entries A,B]``.
"""
import os
import pathlib
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

import fuzz_strategies as F  # noqa: E402
from _machine import machine_facts  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--examples", type=int, default=21000, help="total inputs (default 21000)")
    ap.add_argument("--seed", type=int, default=0, help="hypothesis seed (default 0)")
    ap.add_argument("--cli", type=int, default=60, help="CLI runs (default 60)")
    ap.add_argument("--quick", action="store_true", help="smoke run of the script: every tenth entry point (2 "
                    "inputs each), 1 CLI run (tests/test_fuzz.py runs them all)")
    ap.add_argument("--strict", action="store_true", help="exit 1 if any failure was found")
    ap.add_argument("--json", type=pathlib.Path, default=None, help="write every record to this file")
    ap.add_argument("--entries", default=None, help="comma-separated entry points (default all)")
    ap.add_argument("--timeout", type=float, default=F.CALL_TIMEOUT, help="s per call (default 20)")
    opts = ap.parse_args()
    total, n_cli = (0, 1) if opts.quick else (opts.examples, opts.cli)  # 0: allocate's least, 2 per entry
    names = opts.entries.split(",") if opts.entries else list(F.ENTRIES)[::10] if opts.quick else list(F.ENTRIES)
    unknown = [n for n in names if n not in F.ENTRIES]
    if unknown:
        ap.error(f"unknown entry points: {unknown}; known: {', '.join(F.ENTRIES)}")
    if not opts.quick:
        os.environ["ERRBUDGET_FUZZ_FULL"] = "1"
    for line in machine_facts():
        print(line)
    counts = F.allocate(total, names)
    print(f"fuzz: {sum(counts.values())} inputs planned over {len(counts)} entry points, seed {opts.seed}, "
          f"{opts.timeout:g} s per call, ERRBUDGET_MEMORY_LIMIT={F.MEMORY_LIMIT_ENV}", flush=True)
    t0 = time.perf_counter()

    def progress(name, n):
        print(f"  {name:<30} {n:>6} inputs  ({time.perf_counter() - t0:7.1f} s)", flush=True)

    records = F.run_fuzz(counts, seed=opts.seed, derandomize=False, timeout=opts.timeout, progress=progress)
    t_lib = time.perf_counter() - t0
    table, tot, n_entries = F.format_table(records)
    print()
    print(table)
    n_inputs = sum(v for k, v in tot.items() if k not in ("skipped", "harness"))
    n_fail = sum(tot.get(c, 0) for c in F.FAIL_CLASSES)
    print(f"\ntotal inputs: {n_inputs} over {n_entries} entry points in {t_lib:.0f} s; "
          + ", ".join(f"{c}: {tot.get(c, 0)}" for c in F.OK_CLASSES + F.FAIL_CLASSES))
    print(f"failures: {n_fail}  (skipped, an argument that did not build: {tot.get('skipped', 0)}; "
          f"harness errors: {tot.get('harness', 0)})")
    blocks = F.format_failures(records)
    print(f"\nfailure root causes: {len(blocks)} (count, entry points, first reproducer; import numpy as np, "
          f"errbudget as eb, itertools, math, tempfile; TMP = tempfile.mkdtemp())")
    for b in blocks:
        print(b)
    harness = [r for r in records if r["cls"] == "harness"]
    for r in harness:
        print(f"[harness] {r['entry']}: {r['detail']}")

    cli = []
    if n_cli:
        t1 = time.perf_counter()
        cli = F.run_cli_fuzz(n_cli, seed=opts.seed)
        from collections import Counter

        c = Counter(r["cls"] for r in cli)
        exits = Counter(r.get("exit", "-") for r in cli)
        print(f"\nCLI runs: {len(cli)} in {time.perf_counter() - t1:.0f} s; outcomes: "
              + ", ".join(f"{k}: {v}" for k, v in sorted(c.items())) + "; exit codes: "
              + ", ".join(f"{k}: {v}" for k, v in sorted(exits.items(), key=str)))
        for r in cli:
            if r["cls"] != "ok":
                print(f"[cli {r['cls']}] exit {r.get('exit')}: {r.get('detail', '')} "
                      f"{r.get('stderr', '').strip()[-300:]!r}\n    {r['repro'][:1500]}")
    n_cli_fail = sum(r["cls"] != "ok" for r in cli)
    print(f"\nfuzz total: {n_inputs} inputs, {n_fail} failures; CLI: {len(cli)} runs, {n_cli_fail} failures")
    if opts.json:
        opts.json.write_text(json.dumps({"records": records, "cli": cli}, indent=None))
        print(f"records written: {opts.json}")
    return 1 if opts.strict and (n_fail or n_cli_fail) else 0


if __name__ == "__main__":
    sys.exit(main())
