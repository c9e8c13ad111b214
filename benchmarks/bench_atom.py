"""Time per sample of a window-averaged atom-head array in ``simulate``, against the instantaneous array, same run.

What is measured
----------------
``errbudget.simulate(Array.paper(1.0), motion, errors, duration, dt=0.25, prior='true')`` for two sensor
models on the same motion and sample count:

- *instantaneous*: ``SensorErrors(noise=4.39e-5)``, the ideal accelerometers sampled at ``n dt``;
- *window*: the same noise plus ``atom_head = {T = 14 ms, atoms = 1e5, temperature = 1e-8 K, hybrid}``:
  each reading the sensitivity-weighted average over the 28 ms window (8 Gauss-Legendre nodes per sample),
  the projection noise with its contrast, the hybrid fringe.

Two motions: the paper's trajectory (``paper_trajectory(0.01)``, spline-interpolated, so the motion is
sampled 8 times per sample for the window), and a constant rotation (the readings' window equals the
sample: only the pipeline's overhead). The two models' runs are interleaved, each repeated, the minimum
kept; the figure is the ratio of the window's time per sample to the instantaneous one's (goal <= 3).

Usage::

    .venv/bin/python benchmarks/bench_atom.py            # 2e5 samples per run
    .venv/bin/python benchmarks/bench_atom.py --quick    # 2e4 samples

The script always exits 0 (timings are reported, never asserted).
"""
from __future__ import annotations

import argparse
import time
import warnings

import errbudget as eb
from _machine import machine_facts  # noqa: E402

GOAL = 3.0
DT = 0.25


def _run(arr, motion, errors, n):
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        eb.simulate(arr, motion, errors, duration=n * DT, dt=DT, prior="true", seed=1)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a smoke test (2e4 samples)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    n = 20_000 if a.quick else 200_000
    print("bench_atom: window-averaged atom heads against instantaneous accelerometers in simulate")
    for line in machine_facts():
        print("  " + line)
    arr = eb.Array.paper(1.0)
    inst = eb.SensorErrors(noise=4.39e-5)
    win = eb.SensorErrors(noise=4.39e-5, atom_head=dict(T=0.014, atoms=1e5, temperature=1e-8, hybrid=True))
    motions = {"paper trajectory": eb.paper_trajectory(0.01, duration=n * DT + 10.0),
               "constant rotation": eb.ConstantRotation([0.006, 0.005, 0.004])}
    for name, motion in motions.items():
        _run(arr, motion, inst, 1000), _run(arr, motion, win, 1000)  # compile, caches
        ti, tw = [], []
        for _ in range(a.repeat):
            ti.append(_run(arr, motion, inst, n))
            tw.append(_run(arr, motion, win, n))
        ri, rw = min(ti) / n * 1e6, min(tw) / n * 1e6
        print(f"{name}: instantaneous {ri:.3f} us/sample, window {rw:.3f} us/sample: "
              f"window / instantaneous {rw / ri:.2f} (goal <= {GOAL:g})")


if __name__ == "__main__":
    main()
