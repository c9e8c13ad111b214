"""The benchmark scripts' ``--quick`` runs as tests check them (tests/test_benchmarks.py; the runs of
``bench_paper.py`` are tests/test_paper_engine.py's, which reads their files)."""
from __future__ import annotations

import functools
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
TIMEOUT = 300  # s per script

#: script -> substrings its --quick output must contain (besides compare.py's figures)
EXPECTED = {
    "allan_budget_check.py": ["made by errbudget", "command:", "worst a/MC", "summary per process",
                              "all cases", "total where first order holds:", "points outside the 99 % intervals"],
    "bench_allan_budget.py": ["made by errbudget", "1. Fig. 3a analytic", "cold (fresh interpreter)",
                              "warm, median of", "(goal < 0.1 s)", "2. Fig. 3a Monte Carlo",
                              "ratio analytic (warm) / MC (extrapolated, full size):", "3. allan_budget and datasheet",
                              "allan_budget, 200 directions (default)", "datasheet(over='worst')"],
    "fuzz.py": ["total inputs:", "failure root causes:", "CLI runs:", "fuzz total:"],
    "bench_estimator.py": ["errbudget.estimate  rotated, prior 'self'", "compiled kernel only",
                           "baseline (per-sample Python + numpy", "speed-up (errbudget/baseline) :",
                           "max |omega_hat difference|", "goal >= 1.5e+07 samples/s on one core"],
    "bench_simulate.py": ["numpy standard_normal", "simulate, constant omega (paper Fig. 3a)",
                          "simulate, random motion (paper Fig. 2)", "imports only (reference)",
                          "peak memory of the child, constant omega", "wall time / numpy normal draws, random motion"],
    "bench_stability.py": ["1. overlapping ADEV", "max relative difference", "2. Fig. 3a", "ratio", "(goal <= 1.5)",
                           "computation alone", "3. peak memory", "imports only (reference)", "Fig. 3a (T =",
                           "one run, T ="],
    "estimator_efficiency.py": ["estimator_efficiency: tr(CRB) / tr(cov)", "1. linearised and Monte Carlo",
                                "(linearised / MC)", "random arrays", "nullspace / nullspace_trace: median"],
    "bench_atom.py": ["python 3", "paper trajectory: instantaneous", "constant rotation: instantaneous",
                      "window / instantaneous", "(goal <= 3)"],
    "bench_fused.py": ["bench_fused: the fused filter", "errbudget fused (least squares + filter):",
                       "compiled filter alone", "baseline (per-sample numpy)", "speed-up (errbudget/baseline)",
                       "max |omega_hat difference| against the baseline"],
    "low_rate.py": ["low_rate: error against |omega|", "motion: constant", "motion: paper", "paper/fused",
                    "never worse beyond 3 SE at every rate:", "own/MC", "Riccati/MC rms", "within 10 %:"],
    "fused_memory.py": ["fused_memory: the fused filter against averaged W at equal memory", "equal-memory table",
                        "filter's window: its time constant", "best avg at constant (window)",
                        "each over the fused filter's mean error", "variance-equivalent window T_var", "an unknown rate: on the trajectory",
                        "a centred (non-causal) average", "the scan: averaged W (trailing) against the window"],
    "rts_smoother.py": ["rts_smoother: the RTS smoother of the fused filter", "the smoother's working memory",
                        "avg400 trailing", "avg400 centred", "ratios of the second-half means", "rts / fused",
                        "rts / avg400 trailing", "own/error"],
    "low_rate_posterior.py": ["low_rate_posterior: the fused filter (EKF) and a particle filter", "pooled",
                              "particle filter ", "fused (EKF) ", "samples/s per worker",
                              "particle filter: within 10 % on", "fused (EKF): within 10 % on"],
    "hybrid_allan.py": ["hybrid_allan: gyroscope alone", "Honeywell HG1700", "hyb/lower",
                        "hybrid within 10 % of the lower at every tau:"],
    "bench_paper.py": ["bench_paper: errbudget paper all", "--serial (one process):", "default (local cluster,",
                       "the serial route", "files of the two routes identical (provenance aside):"],
    "bench_budget.py": ["budgets/s", "MC/linear", "paper layout (4 triads)", "12 triads"],
    "bench_startup.py": ["bench_startup: fresh-process start-up costs", "import errbudget:",
                         "errbudget --help (whole process):", "first cached budget() (imports included):"],
    "static_allan.py": ["cube 10 cm, dt 0.005 s", "own draw: out/used", "design: out", "no gravity: out",
                        "sample err"],
    "budget_figures.py": ["linearised std / Monte-Carlo std", "worst |linear/MC - 1| ="],
    "cross_axis_check.py": ["cross_axis_check: linearised row / Monte-Carlo std", "worst |linear/MC - 1| =",
                            "pooled mean (linear/MC - 1) =", "within 5 % on every ratio:"],
    "head_delay_check.py": ["paper layout, paper trajectory", "traj/sim", "budget/sim",
                            "worst |ratio - 1|: trajectory route", "(criterion 5 %): pass"],
    "core_figures.py": ["1. noiseless recovery", "worst relative error", "2. omega = (0.8, 0, -0.6)",
                        "3. scaling law", "spread max/min - 1 =", "4. self-contained prior",
                        "mean error self/true over"],
    "design_figures.py": ["analytic vs finite-difference Fisher information", "efficiency", "2. known optima",
                          "3. Monte Carlo on the paper's trajectory", "4. solve time", "A on the linearised budget:",
                          "single-axis elements with free directions"],
}


@functools.lru_cache(maxsize=None)
def load_compare():
    """``benchmarks/compare.py`` as a module (loaded once per process)."""
    spec = importlib.util.spec_from_file_location("_bench_compare", BENCH / "compare.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def run_script(args, timeout=TIMEOUT):
    try:
        return subprocess.run([sys.executable, *args], cwd=ROOT, env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        return exc


def has_quick(path):
    return path.name != "compare.py" and "--quick" in path.read_text()


def check_quick(name, p):
    """Assert that the ``--quick`` run ``p`` of the benchmark ``name`` passed and printed its figures.

    Parameters
    ----------
    name : str
        The script's file name (a key of :data:`EXPECTED`).
    p : subprocess.CompletedProcess or subprocess.TimeoutExpired
        Its run (:func:`run_script`).
    """
    assert not isinstance(p, subprocess.TimeoutExpired), f"{name} --quick took more than {TIMEOUT} s"
    assert p.returncode == 0, f"{name} --quick exited with {p.returncode}:\n{p.stderr[-3000:]}"
    missing = [s for s in EXPECTED[name] if s not in p.stdout]
    assert not missing, f"{name}: lines not printed: {missing}\n{p.stdout[-3000:]}"
    assert "Traceback" not in p.stderr
    if name == "bench_estimator.py":
        assert "WARNING" not in p.stdout  # baseline and errbudget agree (a correctness check, not a timing)
    compare = load_compare()
    for key, label, script, _, _ in compare.FIGURES:
        if script == name:
            v = compare.parse(p.stdout, key)
            assert v is not None and v > 0, f"compare.py cannot read {label!r} from {name}"
