"""Allan deviation of a classical gyroscope alone, of the array alone (the fused filter) and of the hybrid.

The gyroscope is ``Gyroscope.tactical()`` (Honeywell HG1700: ARW 0.125 deg/sqrt(h), bias
instability 1 deg/h, errbudget.model.gyro); the array is the paper's (l = 1 m) with the
paper's sensors (white noise and the worst-case bias drift); constant rotation along
(1,1,1)/sqrt(3) at each ``--w`` rad/s, dt = 0.25 s, one run of ``--duration`` s
(:func:`errbudget.experiments.estimators.hybrid_allan`, the function the report uses: the
hybrid and the fused filter on the same readings, the gyroscope alone drawn with the same
figures).

Printed per octave tau: the per-axis ADEVs of the error (the square root of the mean of the
three components' Allan variances), the hybrid over the lower of the other two, and the
relative standard error of an ADEV at that tau (``1/sqrt(T/tau)``, about); then whether the
hybrid stays within 10 % of the lower at every tau and is below both where the curves cross.

``--turn-on-bias 0`` tells the hybrid the gyroscope's constant bias (zero here) from the
start, instead of the default prior ``10 B``: at low rates most of the hybrid's excess over
the gyroscope alone at long tau is its estimate of that bias still converging.

Usage: ``python benchmarks/hybrid_allan.py [--w 1.0 0.01] [--duration 40000] [--quick] [--turn-on-bias S]``.
"""
import argparse
import time

import numpy as np

from _machine import machine_facts

import errbudget as eb
from errbudget.experiments.estimators import hybrid_allan
from errbudget.model.gyro import Gyroscope

DT = 0.25


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--w", type=float, nargs="+", default=[1.0, 0.01])
    ap.add_argument("--duration", type=float, default=40000.0)
    ap.add_argument("--quick", action="store_true", help="2000 s at 1 rad/s; the speed on 4e4 samples")
    ap.add_argument("--turn-on-bias", type=float, default=None,
                    help="the hybrid's initial std of the gyro's constant bias, rad/s (0: known; default from its "
                         "figures)")
    args = ap.parse_args()
    if args.quick:
        args.w, args.duration = [1.0], 2000.0
    print("hybrid_allan: gyroscope alone, array alone (fused), hybrid; per-axis ADEV of the error of omega (rad/s)")
    for line in machine_facts():
        print("  " + line)
    g = Gyroscope.tactical()
    print(f"  {g.describe()} (Honeywell HG1700); array: the paper's, its sensors with drift; T = {args.duration:g} s; "
          f"turn-on bias prior: {'from the figures' if args.turn_on_bias is None else f'{args.turn_on_bias:g} rad/s'}")
    arr, err = eb.Array.paper(1.0), eb.SensorErrors.paper()
    for w in args.w:
        t0 = time.perf_counter()
        h = hybrid_allan(arr, eb.ConstantRotation.paper(w), err, g, args.duration, DT, seed=1,
                         turn_on_bias=args.turn_on_bias)
        took = time.perf_counter() - t0
        n = h.settings["samples"]
        print(f"\n  |omega| = {w:g} rad/s ({n} samples; the three runs took {took:.1f} s)")
        print(f"  {'tau (s)':>9} {'gyro':>10} {'array':>10} {'hybrid':>10} {'hyb/lower':>10} {'rel. SE':>8}")
        for i, tau in enumerate(h.tau):
            print(f"  {tau:>9.4g} {h.gyro[i]:>10.3e} {h.array[i]:>10.3e} {h.hybrid[i]:>10.3e} "
                  f"{h.ratio[i]:>10.3f} {1 / np.sqrt(n * DT / tau):>8.3f}")
        k = int(np.argmax(h.ratio))
        cross = [(float(h.tau[i]), float(h.tau[i + 1])) for i in h.crossings] or "nowhere"
        print(f"  hybrid within 10 % of the lower at every tau: {bool(np.all(h.ratio <= 1.10))} (worst "
              f"{h.ratio[k]:.3f} at tau = {h.tau[k]:g} s); curves cross between taus {cross}")
        if h.crossings.size:
            print(f"  hybrid below both where they cross: {h.below_both_at_crossings()}")
    t0 = time.perf_counter()
    n = int(4e4 if args.quick else 4e5)
    eb.simulate(arr, eb.ConstantRotation.paper(1.0), err, n * DT, DT, estimator="hybrid", prior=g, seed=2)
    took = time.perf_counter() - t0
    print(f"\n  the hybrid's speed: {n} samples in {took:.2f} s, {n / took:.3g} samples/s (one core)")


if __name__ == "__main__":
    main()
