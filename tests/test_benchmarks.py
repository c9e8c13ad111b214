"""The benchmark scripts run (``--quick``) and print their figures.

Every ``benchmarks/*.py`` with a ``--quick`` mode runs once as a subprocess of the
repository's Python; the tests assert the exit status and that the lines carrying the
figures are there (the figures ``benchmarks/compare.py`` reads are parsed with its
own patterns). Timings are never asserted: the machine is shared and noisy.

The scripts run two at a time (they are independent processes), so the file takes
about half their summed run time. ``compare.py`` itself needs a worktree of the base
commit; only its ``--help`` and ``--dry-run`` are run here.
"""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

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


def _load_compare():
    spec = importlib.util.spec_from_file_location("_bench_compare", BENCH / "compare.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def _run(args, timeout=TIMEOUT):
    try:
        return subprocess.run([sys.executable, *args], cwd=ROOT, env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        return exc


def _has_quick(path):
    return path.name != "compare.py" and "--quick" in path.read_text()


QUICK_SCRIPTS = sorted(p.name for p in BENCH.glob("*.py") if not p.name.startswith("_") and _has_quick(p))


def test_every_quick_script_is_checked():
    assert set(QUICK_SCRIPTS) == set(EXPECTED), "a benchmark script was added or removed: update EXPECTED"


@pytest.fixture(scope="module")
def outputs():
    """Every --quick script's CompletedProcess (or TimeoutExpired), two at a time."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        futs = {name: pool.submit(_run, [str(BENCH / name), "--quick"]) for name in QUICK_SCRIPTS}
        return {name: f.result() for name, f in futs.items()}


@pytest.mark.parametrize("name", QUICK_SCRIPTS)
def test_quick_script(outputs, name):
    p = outputs[name]
    assert not isinstance(p, subprocess.TimeoutExpired), f"{name} --quick took more than {TIMEOUT} s"
    assert p.returncode == 0, f"{name} --quick exited with {p.returncode}:\n{p.stderr[-3000:]}"
    missing = [s for s in EXPECTED[name] if s not in p.stdout]
    assert not missing, f"{name}: lines not printed: {missing}\n{p.stdout[-3000:]}"
    assert "Traceback" not in p.stderr
    if name == "bench_estimator.py":
        assert "WARNING" not in p.stdout  # baseline and errbudget agree (a correctness check, not a timing)
    compare = _load_compare()
    for key, label, script, _, _ in compare.FIGURES:
        if script == name:
            v = compare.parse(p.stdout, key)
            assert v is not None and v > 0, f"compare.py cannot read {label!r} from {name}"


def test_compare_parses_both_formats():
    """compare.py reads the base's format (7eb9380's scripts, as printed there) and the current one."""
    compare = _load_compare()
    base = {
        "estimator": "  errbudget rotated/self        : 1.726e+07 samples/s\n",
        "simulate": "wall time / numpy normal draws, constant omega           1.303      <= 1.5   yes\n",
        "allan": "   errbudget 0.010 s, allantools 0.073 s: speed-up 7.40 x (goal >= 5); max relative ...\n",
        "budget_paper": "paper layout (4 triads)        2.45     3.31e+05        0.0299    9.9e+03  yes (jit=True)\n",
        "budget_12": "12 triads                      1.77     1.26e+05        0.0316   3.98e+03  yes (jit=True)\n",
    }
    want = {"estimator": 1.726e7, "simulate": 1.303, "allan": 7.40, "budget_paper": 3.31e5, "budget_12": 1.26e5}
    for key, text in base.items():
        assert compare.parse(text, key) == pytest.approx(want[key])
        assert compare.parse("nothing here\n", key) is None


def test_compare_help():
    p = _run([str(BENCH / "compare.py"), "--help"], timeout=60)
    assert p.returncode == 0
    for opt in ("--base", "--repeat", "--quick", "--dry-run"):
        assert opt in p.stdout


def test_compare_dry_run():
    """The plan for the default base: no worktree is created, nothing is run."""
    compare = _load_compare()
    ok = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{compare.DEFAULT_BASE}^{{commit}}"], cwd=ROOT,
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if ok.returncode != 0:
        pytest.skip(f"base commit {compare.DEFAULT_BASE} not in this clone")
    before = subprocess.run(["git", "worktree", "list"], cwd=ROOT, stdout=subprocess.PIPE, text=True).stdout
    p = _run([str(BENCH / "compare.py"), "--dry-run", "--quick", "--repeat", "2"], timeout=60)
    assert p.returncode == 0, p.stderr
    after = subprocess.run(["git", "worktree", "list"], cwd=ROOT, stdout=subprocess.PIPE, text=True).stdout
    assert before == after
    for script in ("bench_estimator.py", "bench_simulate.py", "bench_stability.py", "bench_budget.py"):
        assert p.stdout.count(f"benchmarks/{script} --quick") == 4  # 2 rounds x (base, current)
