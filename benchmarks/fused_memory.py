"""The fused filter against averaging W at equal memory: constant rotation and the paper's trajectory.

Runs :func:`errbudget.experiments.low_rate.equal_memory` (on the sweep engine's local
cluster, :func:`errbudget.sweeps.run_plans`) on the paper's layout and white noise. On the
same runs (run r: seed r) it measures the fused filter (no prior), the paper's per-sample
estimator given the true direction (prior 'true'), and the least-squares W averaged over
a trailing (causal) window and then inverted by the paper's estimator (prior 'true'):
over 100 s, over the filter's effective window (its steady-state time constant
tau = dt/(1 - rho), ``errbudget.experiments.averaging.filter_memory``), and over every
window of a scan. The best window of each motion and rate is chosen on as many other runs
(seeds 20000 + r) and measured on these. The window chosen on the constant rotation is
also applied on the trajectory: the cost of tuning an average where the motion is unknown.

The figure of merit is the mean of ``|omega_hat - omega|`` over each run's second half,
averaged over the runs, +- its standard error over the runs (as ``low_rate.py``).

Usage: ``python benchmarks/fused_memory.py [--runs 20] [--duration 2000] [--rates 0.01 0.1] [--quick]``.
"""
import argparse
import time
import warnings

import numpy as np

from _machine import machine_facts

from errbudget.experiments.low_rate import FIXED_WINDOW, MOTIONS, equal_memory_plan
from errbudget.model.motion import paper_trajectory
from errbudget.sweeps import run_plans

MOTION_TEXT = {"constant": "constant", "paper": "trajectory"}


def _c(m, s):
    return f"{m:.3e} +- {s:.1e}"


def _cw(m, s, w):
    return f"{m:.3e} +- {s:.1e} ({w:g} s)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--duration", type=float, default=2000.0)
    ap.add_argument("--rates", type=float, nargs="+", default=[0.01, 0.1])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="3 runs of 400 s")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.duration = 3, 400.0
    print("fused_memory: the fused filter against averaged W at equal memory, paper's layout and white noise, "
          "dt = 0.25 s")
    for line in machine_facts():
        print("  " + line)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = run_plans({"mem": equal_memory_plan(args.rates, args.runs, args.duration, args.seed)},
                        progress=True)["mem"]
    print(f"  {args.runs} runs of {args.duration:g} s per point (seeds {args.seed}..{args.seed + args.runs - 1}); "
          f"best windows chosen on {args.runs} other runs (seeds {res.settings['tune_seed']}..); "
          f"{time.perf_counter() - t0:.1f} s on the local cluster")
    print("  mean |omega_hat - omega| over each run's second half, rad/s, +- standard error over the runs")
    print("  per-sample: the paper's estimator of each sample's W, prior 'true'; avg T: W averaged over the trailing "
          "T s, inverted by the same (prior 'true')")
    print("  filter's window: its time constant tau = dt/(1 - rho) in steady state at a constant rotation of that "
          "|omega| (T_var: the window whose averaged W, linearised, has the filter's steady-state variance)")
    for i, w in enumerate(res.rates):
        m = res.memory[i]
        print(f"    |omega| {w:g} rad/s: tau {m.time_constant:.4g} s, T_var {m.variance_window:.4g} s, Riccati rms "
              f"{m.steady_rms:.3e} rad/s")

    t = np.arange(int(round(args.duration / 0.25))) * 0.25
    u = paper_trajectory(1.0).sample(t)[0]
    u /= np.linalg.norm(u, axis=1)[:, None]
    turn = np.linalg.norm(np.diff(u, axis=0), axis=1).mean() / 0.25
    print(f"  the trajectory's omega turns: its direction at {turn:.3g} rad/s on average over the run (mean "
          "|d(omega/|omega|)/dt|, whatever |omega|)")

    cols = ("fused", "per-sample (true)", f"avg {FIXED_WINDOW:g} s", "avg filter's window (tau)",
            "best avg at constant (window)", "best avg on this motion (window)")
    print("\n  equal-memory table")
    print(f"  {'|omega|':>8} {'motion':>10} " + " ".join(f"{c:>34}" for c in cols))
    factors = []
    for i, w in enumerate(res.rates):
        for motion in MOTIONS:
            f, fs = res.estimator(motion, "fused")
            p, ps = res.estimator(motion, "per_sample")
            a, as_ = res.fixed(motion, "fixed")
            t, ts = res.fixed(motion, "tau")
            wc, c, cs = res.tuned(motion, tuned_on="constant")
            wo, o, os_ = res.tuned(motion)
            cells = [_c(f[i], fs[i]), _c(p[i], ps[i]), _c(a[i], as_[i]),
                     _cw(t[i], ts[i], float(f"{res.memory[i].time_constant:.3g}")), _cw(c[i], cs[i], wc[i]),
                     _cw(o[i], os_[i], wo[i])]
            print(f"  {w:>8g} {MOTION_TEXT[motion]:>10} " + " ".join(f"{x:>34}" for x in cells))
            factors.append((w, motion, p[i] / f[i], a[i] / f[i], t[i] / f[i], c[i] / f[i], o[i] / f[i]))
    print("\n  W averaged over the filter's variance-equivalent window T_var (trailing):")
    for i, w in enumerate(res.rates):
        for motion in MOTIONS:
            v, vs = res.fixed(motion, "variance")
            f = res.estimator(motion, "fused")[0]
            tv = float(f"{res.memory[i].variance_window:.3g}")
            print(f"    {w:g} rad/s {MOTION_TEXT[motion]}: {_cw(v[i], vs[i], tv)}, {v[i] / f[i]:.3g} x the fused filter")
    print("\n  each over the fused filter's mean error (> 1: the filter is better)")
    print(f"  {'|omega|':>8} {'motion':>10} " + " ".join(f"{c:>34}" for c in cols[1:]))
    for w, motion, *r in factors:
        print(f"  {w:>8g} {MOTION_TEXT[motion]:>10} " + " ".join(f"{x:>34.3g}" for x in r))

    if len(res.rates) > 1:
        print("\n  an unknown rate: on the trajectory, the window best at one rate used at another")
        k = len(res.rates)
        for i in range(k):
            for j in range(k):
                if i != j:
                    wj, m, s = res.tuned("paper", rate_of=[j] * k)
                    f = res.estimator("paper", "fused")[0]
                    print(f"    at {res.rates[i]:g} rad/s with the window best at {res.rates[j]:g} ({wj[i]:g} s): "
                          f"{_c(m[i], s[i])}, {m[i] / f[i]:.3g} x the fused filter")

    print("\n  a centred (non-causal) average, best window on each motion:")
    for i, w in enumerate(res.rates):
        for motion in MOTIONS:
            wo, o, os_ = res.tuned(motion, average="centred")
            f = res.estimator(motion, "fused")[0]
            print(f"    {w:g} rad/s {MOTION_TEXT[motion]}: {_cw(o[i], os_[i], wo[i])}, {o[i] / f[i]:.3g} x the fused "
                  "filter")

    print("\n  the scan: averaged W (trailing) against the window, on the evaluation runs")
    print(f"  {'|omega|':>8} {'motion':>10} " + " ".join(f"{w:>9g}" for w in res.windows) + "   (window, s)")
    for i, w in enumerate(res.rates):
        for motion in MOTIONS:
            mean, _ = res.scan(motion)
            print(f"  {w:>8g} {MOTION_TEXT[motion]:>10} " + " ".join(f"{x:>9.2e}" for x in mean[i]))


if __name__ == "__main__":
    main()
