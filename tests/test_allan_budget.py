"""The analytic Allan budget (errbudget.analysis.allan_budget) against the simulator, and its datasheet.

Monte-Carlo checks: one seeded run per case; the analytic deviation must lie inside the
run's own chi-squared interval (level CI) at every tau with edf >= 10, the edf from
Greenhall's algorithm for the noise type of the point's dominant term and, for the
total, the edf of the sum of the three correlated components
(:func:`errbudget.analysis.allan_budget.compare_with_run`). The points of a curve are
correlated (they share samples), so the count outside is compared with a binomial
bound: with p = 1 - CI = 1 % and n points, P(X > k) < 1e-4 for the k used.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binom

import errbudget as eb
from errbudget.analysis.allan import oadev
from errbudget.analysis.allan_budget import allan_budget, compare_with_run, trajectory_allan
from errbudget.model.sources import GaussMarkov

CI = 0.99
DT = 0.25
N_SAMPLES = 1 << 15
#: every process alone (sizes chosen so that first order holds at the rates used) and all together
CASES = {
    "white": dict(noise_density="25 ug/sqrt(Hz)"),
    "flicker": dict(bias_instability="15 ug"),
    "random_walk": dict(random_walk="0.3 ug/sqrt(s)"),
    "ramp": dict(bias=eb.BiasDrift("1 mg/day"), noise_density="1 ug/sqrt(Hz)"),
    "gauss_markov": dict(gauss_markov=GaussMarkov("10 ug", tc="100 s")),
    "quantisation": dict(quantisation="10 um/s"),
    "head walk": dict(bias=eb.BiasDrift(0.0, walk="0.3 ug/sqrt(s)")),
    "all": dict(noise_density="25 ug/sqrt(Hz)", bias_instability="15 ug", random_walk="0.03 ug/sqrt(s)",
                bias=eb.BiasDrift("10 ug/day"), gauss_markov=GaussMarkov("10 ug", tc="100 s"),
                quantisation="10 um/s"),
}
#: on the paper's layout (4 heads) also the head patterns: worst and shared by every head, and given directions
PAPER_CASES = {**CASES, "head patterns": dict(
    bias_instability=eb.BiasInstability("15 ug", pattern="worst", common=True),
    random_walk=eb.RandomWalk("0.3 ug/sqrt(s)", pattern=[[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]))}


def _bound(n, p=1 - CI, tail=1e-4):
    """The smallest k with P(Binomial(n, p) > k) < tail."""
    return int(binom.ppf(1 - tail, n, p))


def _check(array, omega, errors, seed):
    r = eb.simulate(array, eb.ConstantRotation(omega), errors, duration=N_SAMPLES * DT, dt=DT, prior="true",
                    seed=seed)
    ad = oadev(r.omega_hat - r.omega, DT)
    return compare_with_run(allan_budget(array, errors, omega, dt=DT, n_directions=1), ad, ci=CI)


def test_every_process_alone_and_together_on_the_paper_layout():
    w = np.array([0.5, 0.5, 0.5])
    arr = eb.Array.paper(1.0)
    used = outside = 0
    worst = {}
    for i, (name, kw) in enumerate(PAPER_CASES.items()):
        c = _check(arr, w, eb.SensorErrors(**kw), seed=100 + i)
        assert c.n_used >= 10, name
        used += c.n_used
        outside += c.n_outside
        worst[name] = c.worst_ratio()
    print(f"\npaper layout, |omega| = {np.linalg.norm(w):.3g} rad/s: {outside} of {used} points outside the "
          f"{CI:.0%} intervals (expected {(1 - CI) * used:.2f}); worst ratio analytic/MC per case: "
          + ", ".join(f"{k} {v:.3f}" for k, v in worst.items()))
    assert outside <= _bound(used)


@pytest.mark.parametrize("which", ["cube", "triads"])
def test_all_processes_on_other_arrays_and_rates(which):
    rng = np.random.default_rng(7)
    if which == "cube":
        arr, w = eb.Array.cube(0.025 * np.sqrt(3)), np.array([0.2, -1.0, 0.4]) * 10.0  # a 5 cm cube, ~11 rad/s
    else:
        arr, w = eb.Array.random_triads(rng, n_min=6, n_max=6, size=0.5), np.array([0.5, 0.2, -0.3])
    errors = eb.SensorErrors(**CASES["all"])
    c = _check(arr, w, errors, seed=11)
    print(f"\n{arr.name} at |omega| = {np.linalg.norm(w):.3g} rad/s: {c.n_outside} of {c.n_used} outside; worst "
          f"ratio {c.worst_ratio():.3f}")
    assert c.n_used >= 10 and c.n_outside <= _bound(c.n_used)


def test_the_check_can_fail():
    """A budget off by 10 % in its white term is caught by the same comparison."""
    w = np.array([0.5, 0.5, 0.5])
    arr = eb.Array.paper(1.0)
    e = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)")
    r = eb.simulate(arr, eb.ConstantRotation(w), e, duration=N_SAMPLES * DT, dt=DT, prior="true", seed=3)
    wrong = allan_budget(arr, eb.SensorErrors(noise_density="27.5 ug/sqrt(Hz)"), w, dt=DT, n_directions=1)
    from errbudget.analysis.allan_budget import AllanMismatchWarning

    with pytest.warns(AllanMismatchWarning, match="outside the analytic budget"):
        c = compare_with_run(wrong, oadev(r.omega_hat - r.omega, DT), ci=CI)
    assert c.n_outside > _bound(c.n_used)


def test_gyro_figures_follow_the_gains():
    """ARW, B, K, R of the datasheet are the square roots of the summed gains, per axis."""
    arr = eb.Array.paper(1.0)
    e = eb.SensorErrors(**CASES["all"])
    b = allan_budget(arr, e, [0.3, 0.1, -0.2])
    ds = b.datasheet(which="axis")
    g = {t.key: t.gains[0].mean() for t in b.terms}
    assert ds.angle_random_walk == pytest.approx(np.sqrt(g["noise"]), rel=1e-12)
    assert ds.bias_instability == pytest.approx(np.sqrt(g["bias_instability"]), rel=1e-12)
    assert ds.rate_random_walk == pytest.approx(np.sqrt(g["random_walk"]), rel=1e-12)
    assert ds.rate_ramp == pytest.approx(np.sqrt(g["bias:ramp"]), rel=1e-12)
    assert ds.quantisation == pytest.approx(np.sqrt(g["quantisation"] / 12), rel=1e-12)
    # the minimum is the minimum of the curve searched
    taus = b.taus()
    assert ds.sigma_min == pytest.approx(b.adev(taus, which="axis")[0].min(), rel=1e-12)
    # 1/|omega|: the white and flicker figures halve when the rate doubles
    b2 = allan_budget(arr, e, 2 * np.array([0.3, 0.1, -0.2]))
    assert b2.datasheet(which="axis").angle_random_walk == pytest.approx(ds.angle_random_walk / 2, rel=1e-9)


def test_worst_and_mean_over_directions():
    arr = eb.Array.random_triads(np.random.default_rng(2), n_min=6, n_max=6)
    e = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)")
    b = allan_budget(arr, e, rates=[1.0, 10.0], n_directions=300)
    tau = np.array([1.0, 10.0])
    given, worst, mean = (b.adev(tau, over=o, which=0) for o in ("given", "worst", "mean"))
    assert np.all(worst > mean) and np.all(worst >= given * (1 - 1e-12))
    assert worst[1] == pytest.approx(worst[0] / 10, rel=1e-9)  # the noise scales as 1/|omega|
    ds = b.datasheet(over="worst")
    assert ds.sigma_min >= b.datasheet(over="mean").sigma_min


def test_trajectory_route_against_the_monte_carlo():
    """Paper trajectory, white noise and drift: the exact parts against the simulated run (the same seed), and
    the linearised series against the simulated error sample by sample."""
    arr = eb.Array.paper(1.0)
    mot = eb.paper_trajectory(1.0, 2000.0)
    e = eb.SensorErrors(noise_density="25 ug/sqrt(Hz)", bias=eb.BiasDrift("1 mg/day"))
    tr = trajectory_allan(arr, mot, e, 2000.0, DT, seed=3)
    r = eb.simulate(arr, mot, e, duration=2000.0, dt=DT, prior="true", seed=3)
    mc = oadev(r.omega_hat - r.omega, DT)
    err = r.omega_hat - r.omega
    # first order: the residual is second order in the noise (~1e-2 of it here)
    assert np.max(np.abs(tr.error - err)) < 0.03 * np.std(err)
    ratio = mc.total / np.sqrt(tr.expected())
    edf = mc.edf(0)
    lo, hi = mc.interval(CI)
    ok = edf >= 10
    inside = (np.sqrt(tr.expected()) >= lo) & (np.sqrt(tr.expected()) <= hi)
    print("\ntrajectory route, MC / expected per tau: " + " ".join(f"{x:.3f}" for x in ratio))
    assert (ok & ~inside).sum() <= _bound(int(ok.sum()))
    assert set(tr.exact) == {"white", "deterministic"}


def test_first_order_doubtful_is_flagged():
    """At 0.06 rad/s on a 1 m array the flicker's full variance errs by ~26 % of |omega|: warned, and stated."""
    from errbudget.analysis.allan_budget import FirstOrderWarning

    arr = eb.Array.random_triads(np.random.default_rng(7), n_min=6, n_max=6, size=0.5)
    with pytest.warns(FirstOrderWarning, match="first order is doubtful"):
        b = allan_budget(arr, eb.SensorErrors(bias_instability="15 ug"), [0.05, 0.02, -0.03])
    assert any("doubtful" in a for a in b.assumptions)


def test_bad_input_is_named():
    arr = eb.Array.paper(1.0)
    with pytest.raises(ValueError, match="noise_density: expected a quantity of dimension"):
        eb.SensorErrors(noise_density="25 ug")
    with pytest.raises(ValueError, match="noise_density: unknown unit"):
        eb.SensorErrors(noise_density="25 furlongz/sqrt(Hz)")
    with pytest.raises(ValueError, match="noise_density"):
        eb.SensorErrors(noise_density=-1e-5)
    with pytest.raises(ValueError, match="tc"):
        GaussMarkov("10 ug", tc=0.0)
    with pytest.raises(ValueError, match="tc"):
        eb.SensorErrors(gauss_markov=GaussMarkov("10 ug", tc="-3 s"))
    with pytest.raises(ValueError, match="noise_density: give either"):
        eb.SensorErrors(noise=1e-5, noise_density=1e-5)
    with pytest.raises(ValueError, match="omega: give either"):
        allan_budget(arr, eb.SensorErrors.paper())
    with pytest.raises(ValueError, match="omega"):
        allan_budget(arr, eb.SensorErrors.paper(), [0, 0, 0])
    b = allan_budget(arr, eb.SensorErrors.paper(), [1, 0, 0])
    with pytest.raises(ValueError, match="source"):
        b.adev([1.0], source="nope")
    with pytest.raises(ValueError, match="over"):
        b.adev([1.0], over="best")


def test_every_process_streams_in_the_seeded_chunked_loop():
    """The simulator's numbers with every process on (head patterns too) do not depend on the chunk size, and
    the same seed gives the same numbers."""
    arr = eb.Array.paper(1.0)
    kw = dict(CASES["all"], bias_instability=eb.BiasInstability("15 ug", pattern="random"),
              random_walk=eb.RandomWalk("0.03 ug/sqrt(s)", pattern="worst", common=True))
    e = eb.SensorErrors(**kw)
    runs = [eb.simulate(arr, eb.ConstantRotation([0.3, 0.2, 0.9]), e, duration=500.0, dt=DT, seed=8, chunk=c)
            for c in (7, 333, 4096)]
    for r in runs[1:]:
        assert np.array_equal(r.omega_hat, runs[0].omega_hat)
    assert not np.array_equal(runs[0].omega_hat, eb.simulate(arr, eb.ConstantRotation([0.3, 0.2, 0.9]), e,
                                                              duration=500.0, dt=DT, seed=9).omega_hat)
