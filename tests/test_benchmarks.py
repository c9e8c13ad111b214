"""The benchmark scripts run (``--quick``) and print their figures.

Every ``benchmarks/*.py`` with a ``--quick`` mode runs once as a subprocess of the
repository's Python; the tests assert the exit status and that the lines carrying the
figures are there (the figures ``benchmarks/compare.py`` reads are parsed with its
own patterns). Timings are never asserted: the machine is shared and noisy.

The scripts run two at a time (they are independent processes), so the file takes
about half their summed run time. ``bench_paper.py`` (two ``paper all --quick`` runs)
is run and checked by tests/test_paper_engine.py, which also reads its routes' files. ``compare.py`` itself needs a worktree of the base
commit; only its ``--help`` and ``--dry-run`` are run here.
"""
from __future__ import annotations

import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest

from _bench import BENCH, EXPECTED, ROOT, check_quick, has_quick, load_compare, run_script

#: scripts whose --quick run is another module's (the module checks it with check_quick): script -> module
RUN_ELSEWHERE = {"bench_paper.py": "tests/test_paper_engine.py"}  # its paper all --quick files are that module's

QUICK_SCRIPTS = sorted(p.name for p in BENCH.glob("*.py") if not p.name.startswith("_") and has_quick(p))
RUN_HERE = [name for name in QUICK_SCRIPTS if name not in RUN_ELSEWHERE]


def test_every_quick_script_is_checked():
    assert set(QUICK_SCRIPTS) == set(EXPECTED), "a benchmark script was added or removed: update EXPECTED"


@pytest.fixture(scope="module")
def outputs():
    """Every --quick script's CompletedProcess (or TimeoutExpired), two at a time."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        futs = {name: pool.submit(run_script, [str(BENCH / name), "--quick"]) for name in RUN_HERE}
        return {name: f.result() for name, f in futs.items()}


@pytest.mark.parametrize("name", RUN_HERE)
def test_quick_script(outputs, name):
    check_quick(name, outputs[name])


def test_the_scripts_run_elsewhere_are_checked_there():
    """A script of RUN_ELSEWHERE is a --quick script whose module runs it and checks it with check_quick."""
    for name, module in RUN_ELSEWHERE.items():
        assert name in QUICK_SCRIPTS
        text = (ROOT / module).read_text()
        assert f'check_quick("{name}"' in text, (name, module)


def test_compare_parses_both_formats():
    """compare.py reads the base's format (7eb9380's scripts, as printed there) and the current one."""
    compare = load_compare()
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
    p = run_script([str(BENCH / "compare.py"), "--help"], timeout=60)
    assert p.returncode == 0
    for opt in ("--base", "--repeat", "--quick", "--dry-run"):
        assert opt in p.stdout


def test_compare_dry_run():
    """The plan for the default base: no worktree is created, nothing is run."""
    compare = load_compare()
    ok = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{compare.DEFAULT_BASE}^{{commit}}"], cwd=ROOT,
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if ok.returncode != 0:
        pytest.skip(f"base commit {compare.DEFAULT_BASE} not in this clone")
    before = subprocess.run(["git", "worktree", "list"], cwd=ROOT, stdout=subprocess.PIPE, text=True).stdout
    p = run_script([str(BENCH / "compare.py"), "--dry-run", "--quick", "--repeat", "2"], timeout=60)
    assert p.returncode == 0, p.stderr
    after = subprocess.run(["git", "worktree", "list"], cwd=ROOT, stdout=subprocess.PIPE, text=True).stdout
    assert before == after
    for script in ("bench_estimator.py", "bench_simulate.py", "bench_stability.py", "bench_budget.py"):
        assert p.stdout.count(f"benchmarks/{script} --quick") == 4  # 2 rounds x (base, current)
