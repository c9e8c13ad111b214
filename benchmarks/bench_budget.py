"""Speed of the linearised budget, as ratios in one run.

- Linearised budgets per second, vectorised, on one core: the compiled Jacobians of
  every error input (``CompiledArray.jacobians_many``, CasADi ``Function.map``) and
  the covariances of white noise, position error and misalignment
  (``errbudget.analysis.linear_budget.covariances_many``), for the paper's layout and
  for a 12-triad array. Goal: >= 1e5 configurations/s.
- The cost of getting the compiled functions, ``build s``: ``CompiledArray(array)``
  with a fresh temporary cache directory (removed afterwards; the user's cache is
  neither used nor touched), i.e. CasADi's code generation and the C compilation of
  whatever this process has not built yet. Every later process loads the shared
  objects from the disk cache instead, in milliseconds.
- Against a Monte Carlo that reaches 5 % accuracy on the same configuration: the
  standard deviation of each component from n members has a relative standard error
  1/sqrt(2 n), so n = 200 (``errbudget.ensemble``); the ratio of the times per
  configuration.

Usage: ``python benchmarks/bench_budget.py [--quick] [--repeat N]``.
"""
import os
import pathlib

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import errbudget as eb  # noqa: E402
from _machine import best, machine_facts  # noqa: E402
from errbudget.analysis.compiled import CompiledArray, cache_dir  # noqa: E402
from errbudget.analysis.linear_budget import covariances_many  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced size (smoke test): 1e4 configurations")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of the budget timing, best kept (default 3)")
    args = ap.parse_args()
    n = 10_000 if args.quick else 100_000
    print("bench_budget: linearised budgets per second, against Monte Carlo")
    for line in machine_facts():
        print("  " + line)
    rng = np.random.default_rng(0)
    arrays = {"paper layout (4 triads)": eb.Array.paper(1.0),
              "12 triads": eb.Array.triads(rng.uniform(-1, 1, size=(12, 3)))}
    errors = eb.SensorErrors(noise=4.4e-5, position_error=1e-5, misalignment=1e-5, gravity=[0, 0, -9.81])
    w = rng.normal(size=(n, 3))
    print(f"\n{'array':<26} {'build s':>8} {'budgets/s':>12} {'MC (n=200) s':>13} {'MC/linear':>10}  goal >= 1e5/s")
    user_cache = os.environ.get("ERRBUDGET_CACHE_DIR")
    tmp = tempfile.mkdtemp(prefix="errbudget-bench-cache-")
    try:
        for name, arr in arrays.items():
            os.environ["ERRBUDGET_CACHE_DIR"] = tmp  # cold: nothing cached for this geometry yet
            t = time.perf_counter()
            CompiledArray(arr)
            build = time.perf_counter() - t
            so = any(pathlib.Path(tmp).rglob("*.so"))  # C compiled; else CasADi's serialised form (interpreter)
            kind = "C compiled" if so else "CasADi interpreter"
            # the timed calls use the user's cache as errbudget always does (loaded, or built once)
            if user_cache is None:
                del os.environ["ERRBUDGET_CACHE_DIR"]
            else:
                os.environ["ERRBUDGET_CACHE_DIR"] = user_cache
            covariances_many(arr, w[:10], errors)
            tb = best(lambda: covariances_many(arr, w, errors), max(1, args.repeat))
            rate = n / tb
            eb.ensemble(arr, w[0], errors, 200)
            tm = best(lambda: eb.ensemble(arr, w[0], errors, 200, seed=1), 5)
            print(f"{name:<26} {build:>8.2f} {rate:>12.3g} {tm:>13.4f} {tm * rate:>10.3g}  "
                  f"{'yes' if rate >= 1e5 else 'NO'} ({kind})")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if user_cache is None:
            os.environ.pop("ERRBUDGET_CACHE_DIR", None)
        else:
            os.environ["ERRBUDGET_CACHE_DIR"] = user_cache
    print(f"  (build s: CompiledArray into a fresh temporary cache directory, what this process had not built yet;"
          f" the timed calls use the cache {cache_dir()})")
    if args.quick:
        print("  (--quick: reduced size, the figures are a smoke test, not the benchmark)")


if __name__ == "__main__":
    main()
