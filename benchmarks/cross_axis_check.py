"""The cross-axis sensitivity's linearised budget row against Monte Carlo (``errbudget.ensemble``).

Over K configurations (default 24): random arrays (random triads, 4 to 12, and random single-axis arrays of
15 to 24 elements with random directions, each its own head, positions in [-1, 1]^3 m), random omega with
|omega| in [0.5, 3] rad/s, a random cross-axis rms in [1e-4, 1e-2] (log-uniform, 0.01 % to 1 %) and a specific
force of a random direction and size in [0, 1] m/s^2; the cross-axis sensitivity is the only error, so its
row is the whole budget. Per configuration: the linearised standard deviation of each component of omega_hat
(``budget(...).rows[0]``) over the Monte Carlo's (n members, every coefficient redrawn per member, the readings
exact), and the Monte Carlo's own relative standard error of a standard deviation, sqrt((kurtosis - 1) /
(4 n)) from the samples (1/sqrt(2n) for a Gaussian).

The criterion: every ratio within 5 % of 1 (with n = 4000, 5 % is ~4.5 standard errors: over 3K ratios the
largest deviation from sampling alone is ~3 SE, so a pass is no luck); the largest deviation is printed in
percent and in standard errors, and the pooled mean of (ratio - 1) over all ratios with its standard error.

Usage: ``python benchmarks/cross_axis_check.py [--quick] [--n 4000] [--configs 24]`` (``--quick``: 6
configurations of 1000 members, a smoke test).
"""
import argparse
import warnings

import numpy as np
from scipy.stats import kurtosis

import errbudget as eb


def random_config(rng):
    """One configuration: (array, omega, SensorErrors)."""
    if rng.uniform() < 0.75:
        arr = eb.Array.random_triads(rng, flatness=0.25)
    else:
        while True:
            E = int(rng.integers(15, 25))
            d = rng.normal(size=(E, 3))
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("error")
                    arr = eb.Array(rng.uniform(-1, 1, (E, 3)), d / np.linalg.norm(d, axis=1, keepdims=True),
                                   name=f"random {E} single-axis")
            except (ValueError, Warning):
                continue
            if arr.mode == "full":
                break
    w = rng.normal(size=3)
    w *= rng.uniform(0.5, 3) / np.linalg.norm(w)
    s = rng.normal(size=3)
    s *= rng.uniform(0, 1) / np.linalg.norm(s)
    return arr, w, eb.SensorErrors(cross_axis=10 ** rng.uniform(-4, -2), specific_force=s)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--configs", type=int, default=24)
    args = ap.parse_args()
    n, K = (1000, 6) if args.quick else (args.n, args.configs)
    rng = np.random.default_rng(2025)
    print(f"cross_axis_check: linearised row / Monte-Carlo std, {K} configurations, {n} members each "
          "(estimator 'rotated')")
    print(f"{'#':>3} {'array':>22} {'|omega|':>8} {'|s|':>6} {'cross':>9} {'rms/|w|':>8}  ratio x, y, z        "
          "MC rel. s.e.")
    devs, zs = [], []
    worst = (0.0, None, 0.0)
    for k in range(K):
        arr, w, err = random_config(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            b = eb.budget(arr, w, err)
            e = eb.ensemble(arr, w, err, n, seed=k)
        row = b.rows[0]
        mc = e.error.std(axis=0, ddof=1)
        ratio = row.rms / mc
        se = np.sqrt((kurtosis(e.error, axis=0, fisher=False) - 1) / (4 * n))
        devs += list(ratio - 1)
        zs += list((ratio - 1) / se)
        dev = float(np.abs(ratio - 1).max())
        if dev > worst[0]:
            worst = (dev, k, float(np.abs((ratio - 1) / se).max()))
        print(f"{k:>3} {arr.name:>22} {np.linalg.norm(w):>8.3f} {np.linalg.norm(err.specific_force):>6.3f} "
              f"{err.cross_axis:>9.2e} {row.rms_norm / np.linalg.norm(w):>8.1e}  {ratio[0]:.4f} {ratio[1]:.4f} "
              f"{ratio[2]:.4f}   {se.max():.4f}")
    devs, zs = np.array(devs), np.array(zs)
    print(f"worst |linear/MC - 1| = {100 * worst[0]:.2f} % (configuration {worst[1]}, {worst[2]:.2f} s.e.); "
          f"largest |z| over all {devs.size} ratios = {np.abs(zs).max():.2f}")
    se_mean = devs.std(ddof=1) / np.sqrt(devs.size)
    print(f"pooled mean (linear/MC - 1) = {100 * devs.mean():+.3f} % +- {100 * se_mean:.3f} % (s.e. of the mean; the "
          "components of one configuration are correlated)")
    print(f"within 5 % on every ratio: {bool(worst[0] <= 0.05)} (goal)")


if __name__ == "__main__":
    main()
