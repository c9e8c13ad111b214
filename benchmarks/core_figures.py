"""Accuracy figures of the core, printed as a table.

The tests assert these properties; this script prints the measured numbers:

1. worst relative error of each estimator with prior 'true' on noiseless readings,
   over random arrays (4-12 triads, and the nine single-axis layout) and random omega
   with |omega| in [1e-2, 10] rad/s;
2. mean |error of omega_y| when omega_y = 0, under the paper's noise, per estimator;
3. the paper's scaling-law constant mean ||omega_hat - omega|| l |omega| / 7.6e-5 on
   its layout, for w in {0.05, 0.5, 5} rad/s and l in {0.5, 1, 2} m, prior 'self';
4. mean error with the self-contained prior over that with the true prior, on the
   paper's trajectory (|omega| = 1 rad/s, l = 1 m, T = 2e3 s, dt = 0.25 s), and the
   number of sign flips.

Usage: ``python benchmarks/core_figures.py [--quick]``.
"""
import sys

import numpy as np

import errbudget as eb
from errbudget.estimation.protocol import W_METHODS

QUICK = "--quick" in sys.argv
RES = 7.6e-5


def random_array(rng):
    return eb.Array.random_triads(rng)


def main():
    rng = np.random.default_rng(2024)
    n_cfg = 20 if QUICK else 200
    print(f"1. noiseless recovery, prior 'true', {n_cfg} configurations (every 5th nine single-axis)")
    worst = {m: 0.0 for m in W_METHODS}
    for k in range(n_cfg):
        arr = random_array(rng) if k % 5 else eb.Array.nine_single_axis(rng.uniform(0.2, 2.0))
        mag = 10 ** rng.uniform(-2, 1)
        v = rng.normal(size=3)
        w = mag * v / np.linalg.norm(v)
        for m in worst:
            r = eb.simulate(arr, eb.ConstantRotation(w), None, duration=2.5, dt=0.25, estimator=m)
            worst[m] = max(worst[m], np.abs(r.omega_hat - w).max() / mag)
    for m, v in worst.items():
        print(f"   {m:10s} worst relative error {v:.3g}")

    print("2. omega = (0.8, 0, -0.6) rad/s, paper layout l = 1 m, paper noise: mean |omega_y error| (rad/s)")
    for m in W_METHODS:
        r = eb.simulate(eb.Array.paper(1.0), eb.ConstantRotation([0.8, 0.0, -0.6]), eb.SensorErrors.paper(bias=False),
                        duration=1000.0 if QUICK else 1e4, estimator=m, seed=1)
        print(f"   {m:10s} {np.abs(r.omega_hat[:, 1]).mean():.4g}")

    print("3. scaling law: mean ||omega_hat - omega|| l |omega| / 7.6e-5 (prior 'self')")
    T = 1e4 if QUICK else 1e5
    vals = []
    print("   w (rad/s)   l (m)   constant   (std. error)")
    for w in (0.05, 0.5, 5.0):
        for l in (0.5, 1.0, 2.0):
            r = eb.simulate(eb.Array.paper(l), eb.ConstantRotation.paper(w), eb.SensorErrors.paper(bias=False),
                            duration=T, prior="self", seed=11)
            en = np.linalg.norm(r.error, axis=1) * l * w / RES
            vals.append(en.mean())
            print(f"   {w:9.2f}   {l:5.1f}   {en.mean():.4f}     ({en.std() / np.sqrt(len(en)):.4f})")
    vals = np.array(vals)
    print(f"   spread max/min - 1 = {vals.max() / vals.min() - 1:.4f}; median constant {np.median(vals):.4f}")

    print("4. self-contained prior on the paper trajectory (|omega| = 1, l = 1 m, T = 2e3 s, dt = 0.25 s)")
    m = eb.paper_trajectory(1.0)
    ratios = []
    flips = 0
    for seed in range(3 if QUICK else 25):
        a = eb.simulate(eb.Array.paper(1.0), m, eb.SensorErrors.paper(bias=False), prior="true", seed=seed)
        b = eb.simulate(eb.Array.paper(1.0), m, eb.SensorErrors.paper(bias=False), prior="self", seed=seed)
        ratios.append(np.linalg.norm(b.error, axis=1).mean() / np.linalg.norm(a.error, axis=1).mean())
        flips += b.summary()["sign_flips"]
    ratios = np.array(ratios)
    print(f"   mean error self/true over {len(ratios)} seeds: {ratios.mean():.7f} "
          f"(min {ratios.min():.7f}, max {ratios.max():.7f}); sign flips: {flips}")


if __name__ == "__main__":
    main()
