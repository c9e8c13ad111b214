"""Error against |omega| from 1e-4 to 10 rad/s: the paper's estimator, alpha integration alone, the fused filter.

Runs :func:`errbudget.experiments.low_rate.low_rate` (on the sweep engine's local cluster,
:func:`errbudget.sweeps.run_plans`) and prints, per motion, the mean error of each estimator
per rate with its standard error, the factor paper/fused at every rate, whether the fused
filter is never worse than the better of the others beyond 3 standard errors, and for the
constant rotation the fused filter's own std against its Monte Carlo and the Riccati steady
state (ratios per component), on both motions.

Usage: ``python benchmarks/low_rate.py [--runs 20] [--mc-runs 1000] [--quick]``.
"""
import argparse
import time
import warnings

import numpy as np

from _machine import machine_facts

from errbudget.experiments.low_rate import ESTIMATORS, MOTIONS, low_rate_plan
from errbudget.sweeps import run_plans


def _sci(v):
    return "[" + " ".join(f"{x:.3e}" for x in v) + "]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--mc-runs", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=2000.0)
    ap.add_argument("--quick", action="store_true", help="3 rates, 3 runs, 20 Monte-Carlo runs, 300 s")
    args = ap.parse_args()
    rates = None
    if args.quick:
        rates, args.runs, args.mc_runs, args.duration = np.geomspace(1e-3, 10.0, 3), 3, 20, 300.0
    print("low_rate: error against |omega|, paper's layout and white noise, dt = 0.25 s")
    for line in machine_facts():
        print("  " + line)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = run_plans({"low": low_rate_plan(rates, args.runs, args.mc_runs, args.duration)}, progress=False)["low"]
    print(f"  {args.runs} runs of {args.duration:g} s per point, {args.mc_runs} for the covariance check; "
          f"{time.perf_counter() - t0:.1f} s on the local cluster")
    for motion in MOTIONS:
        print(f"\n  motion: {motion}; mean |omega_hat - omega| over each run's second half (rad/s, +- standard error)")
        print(f"  {'|omega|':>9} " + " ".join(f"{e:>22}" for e in ESTIMATORS) + f" {'paper/fused':>12}"
              f" {'true/fused':>11} {'never worse':>12}")
        f_self, f_true = res.factors(motion, "rotated"), res.factors(motion, "rotated_true")
        ok = res.never_worse(motion)
        for i, w in enumerate(res.rates):
            cells = [f"{res.mean_error[(motion, e)][i]:.3e} +- {res.mean_error_se[(motion, e)][i]:.1e}"
                     for e in ESTIMATORS]
            print(f"  {w:>9.3g} " + " ".join(f"{c:>22}" for c in cells) + f" {f_self[i]:>12.2f} {f_true[i]:>11.2f}"
                  f" {str(bool(ok[i])):>12}")
        print(f"  never worse beyond 3 SE at every rate: {bool(ok.all())}")
    print("\n  the fused filter's own std against its Monte-Carlo error at the end of the run, per component: "
          "1/sqrt(mean(e^2/own^2)) over the runs")
    print("  (constant rotation: e against the nearer of +omega and -omega, whose readings are the same; 'flips' "
          "is the fraction nearer -omega)")
    se = 1.0 / np.sqrt(2 * args.mc_runs)
    for motion in MOTIONS:
        c = res.consistency[motion]
        print(f"\n  motion: {motion}")
        for i, w in enumerate(res.rates):
            line = (f"  {w:>9.3g}  own/MC {np.array2string(c[i], precision=3)} +- "
                    f"{np.array2string(res.consistency_se[motion][i], precision=3)}  own rms {_sci(res.own_rms[motion][i])}"
                    f"  MC rms {_sci(res.mc_rms[motion][i])}")
            if motion == "constant":
                line += (f"  flips {res.sign_flips[motion][i]:.3f}  Riccati/MC rms "
                         f"{np.array2string(res.riccati_std[i] / res.mc_rms[motion][i], precision=3)}")
            print(line)
        ok = np.abs(c - 1) <= 0.1
        print(f"  within 10 %: {int(ok.all(axis=1).sum())} of {len(res.rates)} rates (every component)")
    print(f"  (+- a bootstrap standard error over the runs; for Gaussian errors it would be {se:.3f})")


if __name__ == "__main__":
    main()
