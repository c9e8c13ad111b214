"""Speed of the linearised budget (issue 4), as ratios in one run.

- Linearised budgets per second, vectorised, on one core: the compiled Jacobians of
  every error input (``CompiledArray.jacobians_many``, CasADi ``Function.map``) and
  the covariances of white noise, position error and misalignment
  (``errbudget.budget.covariances_many``), for the paper's layout and for a 12-triad
  array. Goal: >= 1e5 configurations/s.
- Against a Monte Carlo that reaches 5 % accuracy on the same configuration: the
  standard deviation of each component from n members has a relative standard error
  1/sqrt(2 n), so n = 200 (``errbudget.ensemble``); the ratio of the times per
  configuration.

Usage: ``python benchmarks/bench_budget.py [--quick]``.
"""
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import errbudget as eb  # noqa: E402
from _machine import best, machine_facts  # noqa: E402
from errbudget.budget import compiled_for, covariances_many  # noqa: E402




def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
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
    for name, arr in arrays.items():
        t = time.perf_counter()
        comp = compiled_for(arr)
        build = time.perf_counter() - t
        covariances_many(arr, w[:10], errors)
        tb = best(lambda: covariances_many(arr, w, errors), 3)
        rate = n / tb
        eb.ensemble(arr, w[0], errors, 200)
        tm = best(lambda: eb.ensemble(arr, w[0], errors, 200, seed=1), 5)
        print(f"{name:<26} {build:>8.2f} {rate:>12.3g} {tm:>13.4f} {tm * rate:>10.3g}  "
              f"{'yes' if rate >= 1e5 else 'NO'} (jit={comp.jit})")


if __name__ == "__main__":
    main()
