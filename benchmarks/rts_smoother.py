"""The RTS smoother of the fused filter against the filter and a 400-s moving average of W, at 0.01 rad/s.

On the paper's layout and white noise (``errbudget.experiments.low_rate``'s setting:
``Array.paper(1.0)``, 7.6e-5/sqrt(3) m/s^2 per element, dt = 0.25 s), for a constant
rotation along (1,1,1)/sqrt(3) and the paper's trajectory at that fixed |omega|
(``low_rate.MOTIONS``), ``runs`` runs (run r: seed ``seed + r``, the readings of
``fused_memory.py``'s runs with the same seed): each run simulated once with the
``'fused'`` filter and its least-squares W kept, and on that W

- the fixed-interval smoother (``errbudget.estimation.smoother.rts_smooth``, the run's
  first true direction for the sign, as the filter's prior ``'self'`` starts);
- W averaged over 400 s and inverted by the paper's estimator with the true direction
  (prior ``'true'``, ``errbudget.experiments.averaging.averaged_estimate``): trailing
  (causal, as ``fused_memory.py``) and centred (non-causal, as the smoother).

The figure of merit is ``fused_memory.py``'s: the mean of ``|omega_hat - omega|`` over
each run's second half, averaged over the runs, +- its standard error over the runs; the
ratios are of those means, with the standard error of the paired ratio (delta method).
Also the whole run's mean, and the smoother's own rms std against its rms error.

Usage: ``python benchmarks/rts_smoother.py [--runs 20] [--duration 2000] [--rate 0.01] [--quick]``.
"""
import argparse
import time
import warnings

import numpy as np

from _machine import machine_facts

from errbudget.analysis.simulation import simulate
from errbudget.estimation.smoother import BYTES_PER_SAMPLE, rts_smooth
from errbudget.experiments.averaging import averaged_estimate, window_samples
from errbudget.experiments.low_rate import DT, MOTIONS
from errbudget.model.paper import PAPER_SIGMA as SIGMA
from errbudget.model.geometry import Array
from errbudget.model.motion import ConstantRotation, paper_trajectory
from errbudget.model.sources import SensorErrors

WINDOW = 400.0  #: s
MOTION_TEXT = {"constant": "constant", "paper": "trajectory"}
COLUMNS = ("rts", "fused", "avg400 trailing", "avg400 centred")


def _motion(kind, rate):
    return ConstantRotation.paper(rate) if kind == "constant" else paper_trajectory(rate)


def one_motion(kind, rate, runs, duration, seed):
    """Per run: the second-half and whole-run mean error of each column (runs, 4, 2), and the smoother's own rms
    std and rms error over the second half (runs, 2)."""
    arr, errors = Array.paper(1.0), SensorErrors(noise=SIGMA)
    N = window_samples(WINDOW, DT)
    out, own = np.empty((runs, len(COLUMNS), 2)), np.empty((runs, 2))
    for r in range(runs):
        res = simulate(arr, _motion(kind, rate), errors, duration, DT, estimator="fused", keep_W=True, seed=seed + r)
        omega = np.ascontiguousarray(res.omega)
        s = rts_smooth(res.W_hat, arr, SIGMA, DT, direction=omega[0])
        assert np.array_equal(s.filtered, res.omega_hat)  # the forward pass is the filter
        h = len(omega) // 2
        ests = (s.omega_hat, res.omega_hat, averaged_estimate(res.W_hat, N, omega),
                averaged_estimate(res.W_hat, N, omega, centred=True))
        for j, w in enumerate(ests):
            e = np.linalg.norm(w - omega, axis=1)
            out[r, j] = e[h:].mean(), e.mean()
        e = s.omega_hat[h:] - omega[h:]
        own[r] = np.sqrt(np.mean(np.sum(s.omega_std[h:] ** 2, axis=1))), np.sqrt(np.mean(np.sum(e * e, axis=1)))
    return out, own


def _ms(x):
    return x.mean(), x.std(ddof=1) / np.sqrt(len(x)) if len(x) > 1 else float("nan")


def _ratio(a, b):
    """Ratio of the means of paired per-run values and its standard error (delta method)."""
    n = len(a)
    ma, mb = a.mean(), b.mean()
    q = ma / mb
    if n < 2:
        return q, float("nan")
    c = np.cov(a, b, ddof=1)
    var = q * q * (c[0, 0] / ma**2 + c[1, 1] / mb**2 - 2 * c[0, 1] / (ma * mb)) / n
    return q, float(np.sqrt(max(var, 0.0)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--duration", type=float, default=2000.0)
    ap.add_argument("--rate", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="3 runs of 800 s")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.duration = 3, 800.0
    print("rts_smoother: the RTS smoother of the fused filter against the filter and a 400-s moving average of W, "
          f"paper's layout and white noise, dt = {DT:g} s, |omega| = {args.rate:g} rad/s")
    for line in machine_facts():
        print("  " + line)
    print(f"  {args.runs} runs of {args.duration:g} s per motion (seeds {args.seed}..{args.seed + args.runs - 1}); "
          f"the smoother's working memory {BYTES_PER_SAMPLE} B a sample "
          f"({BYTES_PER_SAMPLE * args.duration / DT / 1e6:.3g} MB a run)")
    print("  mean |omega_hat - omega| over each run's second half (whole run in brackets), rad/s, +- standard error "
          "over the runs")
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = {k: one_motion(k, args.rate, args.runs, args.duration, args.seed) for k in MOTIONS}
    print(f"  ({time.perf_counter() - t0:.1f} s)")
    print(f"\n  {'motion':>10} " + " ".join(f"{c:>38}" for c in COLUMNS))
    for k in MOTIONS:
        out = results[k][0]
        cells = []
        for j in range(len(COLUMNS)):
            m, s = _ms(out[:, j, 0])
            cells.append(f"{m:.3e} +- {s:.1e} ({out[:, j, 1].mean():.3e})")
        print(f"  {MOTION_TEXT[k]:>10} " + " ".join(f"{c:>38}" for c in cells))
    print("\n  ratios of the second-half means (< 1: the smoother is better), +- standard error (paired runs)")
    print(f"  {'motion':>10} " + " ".join(f"{'rts / ' + c:>26}" for c in COLUMNS[1:]))
    for k in MOTIONS:
        out = results[k][0]
        cells = [f"{q:.3f} +- {s:.3f}" for q, s in (_ratio(out[:, 0, 0], out[:, j, 0]) for j in (1, 2, 3))]
        print(f"  {MOTION_TEXT[k]:>10} " + " ".join(f"{c:>26}" for c in cells))
    print("\n  the smoother's own rms std against its rms error over the second half (mean over the runs)")
    for k in MOTIONS:
        own = results[k][1]
        print(f"    {MOTION_TEXT[k]:>10}: own {own[:, 0].mean():.3e} rad/s, error {own[:, 1].mean():.3e} rad/s, "
              f"own/error {own[:, 0].mean() / own[:, 1].mean():.3f}")


if __name__ == "__main__":
    main()
