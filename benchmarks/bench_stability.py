"""Speed and memory of the long-term stability work, as ratios in one run.

1. ``errbudget.analysis.allan.oadev`` against ``allantools.oadev`` (data_type='freq',
   octave taus) on the same 8e6 samples: goal >= 5x faster.
2. The whole Fig. 3a experiment (``errbudget.experiments.paper.fig3a``: 3 runs x 8e6
   samples with noise, worst-case drift, estimator, streamed Allan deviation and line
   fit, plus writing its files with ``errbudget.report.paper.write_fig3a``) against
   the time numpy takes only to draw its normal variates (3 x 8e6 x 12, in the
   simulator's chunks): goal <= 1.5, wall time on this machine. The computation alone
   is printed too.
3. Peak memory of Fig. 3a and of one T = 2e7 s run (8e7 samples, streamed), each in
   a fresh child process: goal < 2 GB each.

Usage: ``python benchmarks/bench_stability.py [--quick] [--repeat N]`` (``--quick``:
8e5 samples for 1, T = 2e4 s for Fig. 3a and 5e4 s for the long run; a smoke test
only). Timings are the best of ``--repeat`` runs (``--repeat - 1`` for Fig. 3a).
"""
import argparse
import functools
import tempfile
import time

import numpy as np

import errbudget as eb
from _machine import best, child_peak, machine_facts
from errbudget.analysis.allan import oadev
from errbudget.analysis.simulation import DEFAULT_CHUNK
from errbudget.experiments.paper import fig3a

try:  # the report layer writes the files (the experiments return data)
    from errbudget.report.paper import write_fig3a
except ImportError:  # pragma: no cover - a tree without the writer: time the computation only
    write_fig3a = None
else:
    import inspect

    if "overwrite" in inspect.signature(write_fig3a).parameters:  # an existing file is refused unless asked
        write_fig3a = functools.partial(write_fig3a, overwrite=True)


def draw_normals(n_samples, n_elements):
    rng = np.random.default_rng(0)
    for a in range(0, n_samples, DEFAULT_CHUNK):
        rng.standard_normal((min(DEFAULT_CHUNK, n_samples - a), n_elements))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: 8e5 samples for the Allan deviation, T = 2e4 s for Fig. 3a, 5e4 s for the "
                         "long run")
    ap.add_argument("--repeat", type=int, default=None, help="repeats per timing, best kept (default 3, --quick 1)")
    args = ap.parse_args()
    if args.repeat is None:
        args.repeat = 1 if args.quick else 3
    scale = 0.1 if args.quick else 1.0  # the Allan deviation
    import allantools

    print("bench_stability: Allan deviation, Fig. 3a, long runs")
    for line in machine_facts("; the simulator draws noise in a background thread"):
        print("  " + line)

    n = int(8e6 * scale)
    y = 1e-5 * np.random.default_rng(1).standard_normal(n)
    oadev(y[:10000], 0.25)  # compile
    t_ours = best(lambda: oadev(y, 0.25, "octave"), args.repeat)
    t_at = best(lambda: allantools.oadev(y, rate=4.0, data_type="freq", taus="octave"), args.repeat)
    a = oadev(y, 0.25)
    ref = allantools.oadev(y, rate=4.0, data_type="freq", taus="octave")[1]
    print(f"\n1. overlapping ADEV, {n:.3g} samples, octave taus ({len(a.tau)} points)")
    print(f"   errbudget {t_ours:.3f} s, allantools {t_at:.3f} s: speed-up {t_at / t_ours:.2f} x (goal >= 5); "
          f"max relative difference {np.max(np.abs(a.dev[:, 0] / ref - 1)):.1e}")

    T = 2e4 if args.quick else 2e6
    with tempfile.TemporaryDirectory() as d:
        r = fig3a(duration=2e3, dt=0.25)  # compile (or load numba's cache)
        if write_fig3a is not None:
            write_fig3a(r, d)  # import matplotlib etc. once
        t_fig = t_comp = np.inf
        for _ in range(max(1, args.repeat - 1)):  # best of: computation, and computation + files
            t0 = time.perf_counter()
            r = fig3a(duration=T, dt=0.25)
            t1 = time.perf_counter()
            if write_fig3a is not None:
                write_fig3a(r, d)
            t2 = time.perf_counter()
            t_comp, t_fig = min(t_comp, t1 - t0), min(t_fig, t2 - t0)
            del r
    ns = int(round(T / 0.25))
    t_rng = best(lambda: [draw_normals(ns, 12) for _ in range(3)], max(1, args.repeat - 1))
    what = "files written" if write_fig3a is not None else "computation only (no errbudget.report.paper.write_fig3a)"
    print(f"\n2. Fig. 3a, 3 runs x {ns:.3g} samples (T = {T:g} s, dt = 0.25 s), {what}")
    print(f"   wall {t_fig:.2f} s; numpy draws 3 x {ns:.3g} x 12 normals in {t_rng:.2f} s: "
          f"ratio {t_fig / t_rng:.3f} (goal <= 1.5)")
    print(f"   computation alone (errbudget.experiments.paper.fig3a) {t_comp:.2f} s: ratio {t_comp / t_rng:.3f}")

    print("\n3. peak memory, fresh child processes (VmHWM)")
    code_fig = ("import json, tempfile\nfrom errbudget.experiments.paper import fig3a\n"
                f"r = fig3a(duration={T!r}, dt=0.25)\n"
                + ("from errbudget.report.paper import write_fig3a\nwith tempfile.TemporaryDirectory() as _d:\n"
                   "    write_fig3a(r, _d)\n"
                   if write_fig3a is not None else "")
                + "print(json.dumps({'drift_w5': r.runs[-1].sheet.drift_fit_per_day}))")
    T_long = 5e4 if args.quick else 2e7
    code_long = ("import errbudget as eb, json, time\nfrom errbudget.analysis.stability import stability_run\n"
                 "t = time.perf_counter()\n"
                 f"r = stability_run(eb.Array.paper(1.0), eb.ConstantRotation.paper(5.0), "
                 f"eb.SensorErrors.paper(), {T_long!r}, 0.25, prior='self')\n"
                 "print(json.dumps({'wall': time.perf_counter() - t, 'points': len(r.adev.tau), "
                 "'drift': r.sheet.drift_fit_per_day}))")
    # ``import errbudget`` alone loads nothing (lazy); the reference imports what the runs use
    code_import = "import json\nimport errbudget.analysis.stability, errbudget.experiments.paper\nprint(json.dumps({}))"
    _, m_imp = child_peak(code_import)
    _, m_fig = child_peak(code_fig)
    info, m_long = child_peak(code_long)
    print(f"   imports only (reference)     {m_imp / 1e6:8.0f} MB")
    print(f"   Fig. 3a (T = {T:g} s)       {m_fig / 1e6:8.0f} MB   (goal < 2000 MB)")
    print(f"   one run, T = {T_long:g} s ({T_long / 0.25:.3g} samples) {m_long / 1e6:8.0f} MB   (goal < 2000 MB); "
          f"wall {info['wall']:.1f} s, {info['points']} Allan points, drift {info['drift']:.4e} rad/s/day")
    if args.quick:
        print("   (--quick: reduced sizes, the figures are a smoke test, not the benchmark)")


if __name__ == "__main__":
    main()
