"""Speed and memory of the long-term stability work (issue 3), as ratios in one run.

1. ``errbudget.allan.oadev`` against ``allantools.oadev`` (data_type='freq', octave
   taus) on the same 8e6 samples: goal >= 5x faster.
2. The whole Fig. 3a experiment (``errbudget.paper.fig3a``: 3 runs x 8e6 samples with
   noise, worst-case drift, estimator, streamed Allan deviation and line fit, plus
   writing its files) against the time numpy takes only to draw its normal variates
   (3 x 8e6 x 12, in the simulator's chunks): goal <= 1.5, wall time on this machine.
3. Peak memory of Fig. 3a and of one T = 2e7 s run (8e7 samples, streamed), each in
   a fresh child process: goal < 2 GB each.

Usage: ``python benchmarks/bench_stability.py [--quick]`` (``--quick``: 10x smaller,
a smoke test only). Timings are the best of ``--repeat`` runs.
"""
import argparse
import tempfile

import numpy as np

import errbudget as eb
from _machine import best, child_peak, machine_facts
from errbudget.simulate import DEFAULT_CHUNK




def draw_normals(n_samples, n_elements):
    rng = np.random.default_rng(0)
    for a in range(0, n_samples, DEFAULT_CHUNK):
        rng.standard_normal((min(DEFAULT_CHUNK, n_samples - a), n_elements))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    scale = 0.1 if args.quick else 1.0
    import allantools

    print("bench_stability: Allan deviation, Fig. 3a, long runs")
    for line in machine_facts("; the simulator draws noise in a background thread"):
        print("  " + line)

    n = int(8e6 * scale)
    y = 1e-5 * np.random.default_rng(1).standard_normal(n)
    eb.allan.oadev(y[:10000], 0.25)  # compile
    t_ours = best(lambda: eb.allan.oadev(y, 0.25, "octave"), args.repeat)
    t_at = best(lambda: allantools.oadev(y, rate=4.0, data_type="freq", taus="octave"), args.repeat)
    a = eb.allan.oadev(y, 0.25)
    ref = allantools.oadev(y, rate=4.0, data_type="freq", taus="octave")[1]
    print(f"\n1. overlapping ADEV, {n:.3g} samples, octave taus ({len(a.tau)} points)")
    print(f"   errbudget {t_ours:.3f} s, allantools {t_at:.3f} s: speed-up {t_at / t_ours:.2f} x (goal >= 5); "
          f"max relative difference {np.max(np.abs(a.dev[:, 0] / ref - 1)):.1e}")

    T = 2e6 * scale
    eb.paper.fig3a(duration=2e3, dt=0.25)  # compile
    with tempfile.TemporaryDirectory() as d:
        t_fig = best(lambda: eb.paper.fig3a(duration=T, dt=0.25).write(d), max(1, args.repeat - 1))
    ns = int(round(T / 0.25))
    t_rng = best(lambda: [draw_normals(ns, 12) for _ in range(3)], max(1, args.repeat - 1))
    print(f"\n2. Fig. 3a, 3 runs x {ns:.3g} samples (T = {T:g} s, dt = 0.25 s), files written")
    print(f"   wall {t_fig:.2f} s; numpy draws 3 x {ns:.3g} x 12 normals in {t_rng:.2f} s: "
          f"ratio {t_fig / t_rng:.3f} (goal <= 1.5)")

    print("\n3. peak memory, fresh child processes (VmHWM)")
    code_fig = (f"import errbudget as eb, tempfile, json\nr = eb.paper.fig3a(duration={T!r}, dt=0.25)\n"
                "r.write(tempfile.mkdtemp())\nprint(json.dumps({'drift_w5': r.rows()[-1]['drift_fit_rad_s_day']}))")
    T_long = 2e7 * scale
    code_long = ("import errbudget as eb, json, time\nt = time.perf_counter()\n"
                 f"r = eb.stability.stability_run(eb.Array.paper(1.0), eb.ConstantRotation.paper(5.0), "
                 f"eb.SensorErrors.paper(), {T_long!r}, 0.25, prior='self')\n"
                 "print(json.dumps({'wall': time.perf_counter() - t, 'points': len(r.adev.tau), "
                 "'drift': r.sheet.drift_fit_per_day}))")
    code_import = "import errbudget, json\nprint(json.dumps({}))"
    _, m_imp = child_peak(code_import)
    _, m_fig = child_peak(code_fig)
    info, m_long = child_peak(code_long)
    print(f"   import errbudget only        {m_imp / 1e6:8.0f} MB")
    print(f"   Fig. 3a (T = {T:g} s)       {m_fig / 1e6:8.0f} MB   (goal < 2000 MB)")
    print(f"   one run, T = {T_long:g} s ({T_long / 0.25:.3g} samples) {m_long / 1e6:8.0f} MB   (goal < 2000 MB); "
          f"wall {info['wall']:.1f} s, {info['points']} Allan points, drift {info['drift']:.4e} rad/s/day")


if __name__ == "__main__":
    main()
