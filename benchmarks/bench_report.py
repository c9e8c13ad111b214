"""Wall time of the error-budget report (``errbudget report``), with its parts, as ratios in one run.

For the paper's configuration and the README's worked example (examples/datasheet_cube.toml),
each as a fresh process (``python -m errbudget report ... --out <tmp>``, the way a user
runs it, imports included), without and with ``--mc``: the wall time (goal < 10 s
without ``--mc``) and the size of ``index.html``. The baseline, in the same run, is a
process that only imports errbudget and runs one ensemble of 4000 members at one rate
(``python -c ...``): the ratio report / baseline tells a slow machine from a slow report.

The parts (in this process, after a warm-up): the assessment's studies (window,
tolerances, geometry with the optimal array), the simulated run, and the figures.

Usage: ``python benchmarks/bench_report.py [--repeat N]``.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

from _machine import machine_facts

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = {"paper (no config)": [], "worked example (datasheet_cube.toml)": [str(ROOT / "examples" /
                                                                               "datasheet_cube.toml")]}
BASELINE = ("import errbudget as eb, numpy as np; "
            "eb.ensemble(eb.Array.paper(1.0), np.ones(3) / 3**0.5, eb.SensorErrors.paper(), 4000)")


def _run(args):
    t = time.perf_counter()
    subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   cwd=ROOT)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=2, help="repeats of each timing, best kept (default 2)")
    args = ap.parse_args()
    print("bench_report: wall time of errbudget report, against a baseline process")
    for line in machine_facts():
        print("  " + line)
    base = min(_run(["-c", BASELINE]) for _ in range(args.repeat))
    print(f"  baseline (import + one 4000-member ensemble): {base:.2f} s")
    print(f"  {'configuration':<40} {'--mc':>5} {'wall s':>8} {'/ baseline':>11} {'index.html':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, cfg in CONFIGS.items():
            for mc in (False, True):
                times = []
                for k in range(args.repeat):
                    out = Path(tmp) / f"r{len(times)}{mc}{k}{abs(hash(name))}"
                    times.append(_run(["-m", "errbudget", "report", *cfg, "--out", str(out)]
                                      + (["--mc"] if mc else [])))
                size = (out / "index.html").stat().st_size
                t = min(times)
                print(f"  {name:<40} {'yes' if mc else 'no':>5} {t:8.2f} {t / base:11.2f} {size / 1024:8.0f} KiB")
    # the parts, in this process (compiled functions and imports warm)
    import errbudget.experiments.assessment as am
    from errbudget.config import load_config
    from errbudget.workflows import assess_config
    from errbudget.report import assessment as ra

    warnings.simplefilter("ignore")
    parts = {}
    for fname in ("_window", "_tolerance", "_geometry"):
        f = getattr(am, fname)

        def timed(*a, _f=f, _n=fname, **k):
            t = time.perf_counter()
            r = _f(*a, **k)
            parts[_n] = parts.get(_n, 0.0) + time.perf_counter() - t
            return r

        setattr(am, fname, timed)
    for name, cfg in CONFIGS.items():
        c = load_config(cfg[0] if cfg else None)
        assess_config(c)  # warm-up
        parts.clear()
        t = time.perf_counter()
        A = assess_config(c)
        total = time.perf_counter() - t
        t = time.perf_counter()
        figs = ra._figures(A)
        for fig in figs.values():
            ra._png(fig, _Prov())
        t_fig = time.perf_counter() - t
        rest = total - sum(parts.values())
        print(f"  parts, {name}: assess {total:.2f} s = window {parts['_window']:.2f} + tolerances "
              f"{parts['_tolerance']:.2f} + geometry {parts['_geometry']:.2f} + budget, Allan budget and run "
              f"{rest:.2f}; figures and PNG {t_fig:.2f} s")


class _Prov:
    """A provenance stand-in for the PNG metadata (the benchmark writes no file)."""

    def png_metadata(self, title):
        return {"Title": title}


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
