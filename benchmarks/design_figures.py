"""Figures of the geometry design (bound, estimators, known optima, solve times), printed as tables.

1. The bound checked two ways: the analytic Fisher information against central
   differences of the readings model; the Monte-Carlo variance of each estimator over
   the bound (efficiency) at high signal-to-noise, 20000 samples.
2. Known optima within a sphere of radius 1 m (objective averaged over 12 omega
   directions): the optimiser against the regular tetrahedron, octahedron and cube,
   and the paper's corner layout at equal size (all its sensors within the sphere
   around their centroid: l = 4/sqrt(11) m).
3. Monte Carlo of the designs: mean ||omega_hat - omega|| on the paper's trajectory
   (|omega| = 1 rad/s, T = 2e3 s, paper white noise, 5 seeds), rotated-frame and
   maximum-likelihood estimators.
4. Solve time for N = 24 with 1000 candidates (goal < 30 s).

Usage: ``python benchmarks/design_figures.py [--quick] [--candidates N]`` (``--quick``:
100 candidates, 5000 samples for the efficiencies, objective A only in 2, 2 seeds
of T = 500 s for the Monte Carlo, N = 8 and objective A only for the solve times; a
smoke test, the figures are not the benchmark's).
"""
import argparse
import time
import warnings

import numpy as np

import errbudget as eb
from errbudget.analysis.design import _directions, crb, design_objective, fisher_information, optimize
from errbudget.estimation.ml import estimate_ml

SIG = 7.6e-5 / np.sqrt(3)


def value(arr, objective):
    return design_objective(arr.positions, arr.directions, _directions("average"), objective)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="reduced sizes (smoke test)")
    ap.add_argument("--candidates", type=int, default=None, help="candidate positions (default 1000, --quick 100)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    nc = args.candidates or (100 if args.quick else 1000)
    seeds, T_mc, N_solve = (2, 500.0, 8) if args.quick else (5, 2000.0, 24)
    rng = np.random.default_rng(0)

    print("1. the bound")
    worst = 0.0
    for arr in (eb.Array.paper(1.0), eb.Array.nine_single_axis(1.0), eb.Array.cube(0.5)):
        th = rng.normal(size=9)
        h = lambda t: arr.readings(eb.W_matrix(t[:3], t[3:6]), t[6:])  # noqa: E731
        A = np.stack([(h(th + 1e-6 * e) - h(th - 1e-6 * e)) / 2e-6 for e in np.eye(9)], axis=1)
        F = fisher_information(arr, th[:3], SIG)
        worst = max(worst, np.abs(F - A.T @ A / SIG**2).max() / np.abs(F).max())
        del A
    print(f"   analytic vs finite-difference Fisher information: max |diff| / max |F| = {worst:.2e}")
    w = np.array([0.5, 0.5, 0.5])
    n = 5000 if args.quick else 20000
    print(f"   efficiency (bound / MC variance per component), omega = {w}, {n} samples:")
    for name, arr in (("paper layout", eb.Array.paper(1.0)), ("cube R = 0.5 m", eb.Array.cube(0.5))):
        b = crb(arr, w, SIG)
        for est in ("rotated", "nullspace", "naive"):
            e = eb.ensemble(arr, w, eb.SensorErrors(noise=SIG), n, estimator=est, seed=1)
            print(f"     {name:<16} {est:<10} {np.array2string(b.efficiency(e.omega_hat, w), precision=3)}")
        y = arr.readings(eb.W_matrix(w)) + SIG * rng.standard_normal((n, arr.n_elements))
        print(f"     {name:<16} {'ml':<10} {np.array2string(b.efficiency(estimate_ml(y, arr, SIG, w)[0], w), precision=3)}")
    single = eb.Array(rng.normal(size=(10, 3)), rng.normal(size=(10, 3)), nonlinear=True)
    y = single.readings(eb.W_matrix(w)) + SIG * rng.standard_normal((n, 10))
    print(f"     {'10 single-axis':<16} {'ml':<10} "
          f"{np.array2string(crb(single, w, SIG).efficiency(estimate_ml(y, single, SIG, w)[0], w), precision=3)}")

    print("2. known optima in a sphere of radius 1 m (objective averaged over 12 omega directions; smaller is better)")
    paper_fit = eb.Array.triads(np.vstack([np.zeros(3), np.eye(3)]) * 4 / np.sqrt(11) - np.ones(3) / np.sqrt(11))
    designs = {}
    print(f"   {'N':>2} {'obj':>3} {'relaxed':>10} {'optimised':>10} {'polyhedron':>11} {'ratio':>7} {'paper layout (N=4)':>19}")
    for N, poly in ((4, eb.Array.tetrahedron(1.0)), (6, eb.Array.octahedron(1.0)), (8, eb.Array.cube(1.0))):
        for obj in ("A",) if args.quick else ("A", "D", "E"):
            d = optimize(N, ("sphere", 1.0), obj, n_candidates=nc)
            if obj == "A":
                designs[N] = d.array
            ref = value(poly, obj)
            ratio = d.refined / ref if obj == "A" else np.exp(-(d.refined - ref)) if obj == "D" else d.refined / ref
            extra = f"{value(paper_fit, obj):19.4f}" if N == 4 else ""
            print(f"   {N:>2} {obj:>3} {d.relaxed:>10.4f} {d.refined:>10.4f} {ref:>11.4f} {ratio:>7.4f} {extra}")
    print("   (ratio: A optimised/polyhedron; D det(polyhedron)/det(optimised) ... 1 = equal; E lambda_min ratio)")

    print(f"3. Monte Carlo on the paper's trajectory, |omega| = 1 rad/s, T = {T_mc:g} s, paper noise, {seeds} seeds")
    rows = [("paper layout, fit in R = 1", paper_fit), ("tetrahedron R = 1", eb.Array.tetrahedron(1.0)),
            ("optimised 4 (A)", designs[4]), ("octahedron R = 1", eb.Array.octahedron(1.0)),
            ("optimised 6 (A)", designs[6]), ("cube R = 1", eb.Array.cube(1.0)), ("optimised 8 (A)", designs[8])]
    m = eb.paper_trajectory(1.0)
    print(f"   {'array':<28} {'rotated (rad/s)':>16} {'ml (rad/s)':>12} {'bound rms (rad/s)':>18}")
    for name, arr in rows:
        res = {}
        for est in ("rotated", "ml"):
            res[est] = np.mean([np.linalg.norm(eb.simulate(arr, m, eb.SensorErrors(noise=SIG), T_mc, 0.25,
                                                           estimator=est, prior="self", seed=s).error, axis=1).mean()
                                for s in range(seeds)])
        ts = np.linspace(0, T_mc, 200)
        bound = np.mean([crb(arr, w_, SIG).rms_omega for w_ in m.sample(ts)[0]])
        print(f"   {name:<28} {res['rotated']:>16.4e} {res['ml']:>12.4e} {bound:>18.4e}")

    note = "" if N_solve == 24 else " (--quick; the goal is for N = 24)"
    print(f"4. solve time, N = {N_solve}, {nc} candidates, sphere R = 1 m{note}")
    for obj in ("A",) if args.quick else ("A", "D", "E"):
        t = time.perf_counter()
        d = optimize(N_solve, ("sphere", 1.0), obj, n_candidates=nc)
        print(f"   {obj}: {time.perf_counter() - t:.1f} s (relaxed {d.relaxed:.4f}, optimised {d.refined:.4f})")
    t = time.perf_counter()
    d = optimize(N_solve, ("sphere", 1.0), "A", n_candidates=nc, criterion="budget")
    print(f"   A on the linearised budget: {time.perf_counter() - t:.1f} s")
    t = time.perf_counter()
    d = optimize(max(N_solve, 9), ("sphere", 1.0), "A", n_candidates=nc, kind="single")
    print(f"   A, {max(N_solve, 9)} single-axis elements with free directions ({d.settings['n_candidates']} candidates): "
          f"{time.perf_counter() - t:.1f} s")


if __name__ == "__main__":
    main()
