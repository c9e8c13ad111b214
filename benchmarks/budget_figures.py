"""Accuracy figures of the linearised budget, printed as tables.

Linearised against Monte Carlo over 24 configurations: random arrays of 4 to 12
triads (well off any plane), random omega with |omega| in [0.5, 3] rad/s (so that
|omega|^2 l is far above the noise of W), random sizes of every source (white noise
1e-5 to 1e-4 m/s^2, position error and misalignment 1e-5 to 1e-4, a random-direction
bias drift 1e-10 to 1e-9 m/s^2/s over 1e4 s, a specific force of a few m/s^2). The
Monte Carlo is ``errbudget.ensemble`` with every error redrawn per member; the
comparison is the standard deviation of each component of omega_hat. With n members
the Monte-Carlo std has a relative standard error of about sqrt((kurtosis - 1)/(4 n)),
printed from the samples.

Usage: ``python benchmarks/budget_figures.py [--quick] [--n 4000]``.
"""
import argparse

import numpy as np

import errbudget as eb
from scipy.stats import kurtosis


def random_array(rng):
    return eb.Array.random_triads(rng, flatness=0.25)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--configs", type=int, default=24)
    args = ap.parse_args()
    n, K = (1000, 6) if args.quick else (args.n, args.configs)
    rng = np.random.default_rng(2026)
    print(f"linearised std / Monte-Carlo std, {K} configurations, {n} members each (estimator 'rotated')")
    print(f"{'#':>3} {'triads':>6} {'|omega|':>8} {'noise':>9} {'dr':>9} {'theta':>9}  ratio x, y, z      MC rel. s.e.")
    worst = (0.0, None)
    for k in range(K):
        arr = random_array(rng)
        w = rng.normal(size=3)
        w *= rng.uniform(0.5, 3) / np.linalg.norm(w)
        err = eb.SensorErrors(noise=10 ** rng.uniform(-5, -4), position_error=10 ** rng.uniform(-5, -4),
                              misalignment=10 ** rng.uniform(-5, -4),
                              bias=eb.BiasDrift(10 ** rng.uniform(-10, -9), direction="random"),
                              specific_force=rng.normal(size=3) * 3)
        b = eb.budget(arr, w, err, duration=1e4)
        e = eb.ensemble(arr, w, err, n, duration=1e4, seed=k)
        mc = e.error.std(axis=0, ddof=1)
        lin = np.sqrt(np.diag(b.random_covariance))
        ratio = lin / mc
        se = np.sqrt((kurtosis(e.error, axis=0, fisher=False) - 1) / (4 * n))
        dev = float(np.abs(ratio - 1).max())
        if dev > worst[0]:
            worst = (dev, k)
        print(f"{k:>3} {arr.n_sensors:>6} {np.linalg.norm(w):>8.3f} {err.noise:>9.2e} {err.position_error:>9.2e} "
              f"{err.misalignment:>9.2e}  {ratio[0]:.4f} {ratio[1]:.4f} {ratio[2]:.4f}   {se.max():.4f}")
    print(f"worst |linear/MC - 1| = {worst[0]:.4f} (configuration {worst[1]}); goal <= 0.05")


if __name__ == "__main__":
    main()
