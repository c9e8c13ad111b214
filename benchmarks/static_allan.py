"""The analytic Allan budget with static errors under gravity, against simulated runs (issue 23).

Eight MEMS triads on a 10 cm cube (60 ug/sqrt(Hz), 20 ug bias instability, 200 Hz), with a turn-on
bias, misalignment, scale factor and gravity, at a constant rotation: each run's total Allan
deviation (errbudget.stability_run, the simulator: gravity turned sample by sample, the estimator
nonlinear) against the analytic budget of that run's own static draw (allan_budget(..., seed=)),
counting the octave taus with edf >= 10 whose 99 % interval misses the budget. Also the design's
budget (the expectation over the static draw), which a single run scatters about, and the
gravity-free budget, which leaves the periodic terms out.

    .venv/bin/python benchmarks/static_allan.py            # 4 runs of 2000 s per rate
    .venv/bin/python benchmarks/static_allan.py --quick    # 1 run of 200 s per rate

Prints, per rate and run: the points outside (of those used), chance's allowance, the worst ratio
(budget over run) and the run's one-sample error over |omega| (first order needs it small).
"""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import errbudget as eb  # noqa: E402
from errbudget.analysis.allan_budget import compare_with_run, mismatch_allowed  # noqa: E402

CUBE = eb.Array.cube(0.05 * 3**0.5)
DT = 0.005


def errors(turn_on):
    return eb.SensorErrors(noise_density="60 ug/sqrt(Hz)", bias_instability="20 ug", turn_on_bias=turn_on,
                           misalignment="1 mrad", scale_factor=1e-4, gravity=[0.0, 0.0, -9.80665])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 run of 200 s per rate")
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--duration", type=float, default=2000.0, help="s")
    ap.add_argument("--rates", default="1,10", help="rad/s, comma-separated")
    ap.add_argument("--turn-on", default="0.1 mg", help="the turn-on bias (rms)")
    a = ap.parse_args(argv)
    runs, T = (1, 200.0) if a.quick else (a.runs, a.duration)
    if runs < 1 or not T > 0:
        ap.error("--runs must be >= 1 and --duration > 0")
    rates = [float(x) for x in a.rates.split(",")]
    errs = errors(a.turn_on)
    print(f"cube 10 cm, dt {DT:g} s, {errs!r}")
    print(f"{'rate':>6} {'seed':>4} {'own draw: out/used':>19} {'allowed':>7} {'worst':>7} {'design: out':>11} "
          f"{'no gravity: out':>15} {'sample err':>10}")
    for w in rates:
        m = eb.ConstantRotation.paper(w)
        for seed in range(runs):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", eb.ValidityWarning)
                st = eb.stability_run(CUBE, m, errs, T, DT, prior="true", seed=seed)
                own = eb.allan_budget(CUBE, errs, m.omega, dt=DT, seed=seed, n_directions=1, duration=T)
                design = eb.allan_budget(CUBE, errs, m.omega, dt=DT, n_directions=1, duration=T)
                free = eb.allan_budget(CUBE, errs.replace(gravity=None), m.omega, dt=DT, n_directions=1, duration=T)
                c = compare_with_run(own, st.adev)
                cd = compare_with_run(design, st.adev)
                cf = compare_with_run(free, st.adev)
            rel = own.sample_rms(T)[0] / w
            print(f"{w:>6g} {seed:>4d} {c.n_outside:>12d}/{c.n_used:<6d} {mismatch_allowed(c.n_used, 0.99):>7d} "
                  f"{c.worst_ratio():>7.4f} {cd.n_outside:>11d} {cf.n_outside:>15d} {100 * rel:>9.3g}%")


if __name__ == "__main__":
    main()
