"""Start-up costs a user feels: ``import errbudget``, ``errbudget --help``, the first budget.

Each figure is the best of ``--repeat`` fresh interpreters (the cost is paid once per
process, so it can only be measured in a new one):

1. ``import errbudget``: the package's import (its submodules load lazily).
2. ``python -m errbudget --help``: the CLI's help, the whole process.
3. the first ``errbudget.budget()`` of a process, with the CasADi disk cache warm
   (one call is made first, in a throwaway process, to fill the cache): the imports
   it needs, loading the compiled Jacobians and one linearised budget of the paper's
   layout at 1 rad/s.

The machine is shared and noisy: read these against the same figures of a base
commit measured in the same run (``compare.py`` does that).

Usage: ``python benchmarks/bench_startup.py [--quick] [--repeat N]``.
"""
import argparse
import json
import subprocess
import sys
import time

from _machine import machine_facts

IMPORT = "import time; t = time.perf_counter(); import errbudget; print(time.perf_counter() - t)"
BUDGET = ("import time; t = time.perf_counter(); import errbudget as eb\n"
          "b = eb.budget(eb.Array.paper(1.0), [0.0, 0.0, 1.0], eb.SensorErrors.paper())\n"
          "print(time.perf_counter() - t)")


def _inner(code):
    """Seconds printed by ``code`` run in a fresh interpreter."""
    p = subprocess.run([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, check=True)
    return float(p.stdout.strip().splitlines()[-1])


def _whole(args):
    """Wall seconds of a fresh ``python`` with ``args``, start to exit."""
    t = time.perf_counter()
    subprocess.run([sys.executable, *args], stdout=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 repeats (a smoke test)")
    ap.add_argument("--repeat", type=int, default=7, help="fresh processes per figure (default 7)")
    args = ap.parse_args()
    repeat = 2 if args.quick else max(1, args.repeat)
    print("bench_startup: fresh-process start-up costs")
    for line in machine_facts():
        print("  " + line)
    _inner(BUDGET)  # fill the CasADi disk cache (and numba's) before timing
    t_import = min(_inner(IMPORT) for _ in range(repeat))
    t_help = min(_whole(["-m", "errbudget", "--help"]) for _ in range(repeat))
    t_budget = min(_inner(BUDGET) for _ in range(repeat))
    print(f"\nbest of {repeat} fresh processes")
    print(f"import errbudget: {1e3 * t_import:.1f} ms")
    print(f"errbudget --help (whole process): {1e3 * t_help:.1f} ms")
    print(f"first cached budget() (imports included): {1e3 * t_budget:.1f} ms")
    print(json.dumps({"import_ms": 1e3 * t_import, "help_ms": 1e3 * t_help, "budget_ms": 1e3 * t_budget}))
    if args.quick:
        print("(--quick: 2 repeats, a smoke test, not the benchmark)")


if __name__ == "__main__":
    main()
