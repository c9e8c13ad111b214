"""Speed of the fused filter (errbudget.estimation.fusion) on one core, against a per-sample numpy filter.

- The estimator's run (``FusedEstimator().start(...).step(Y, ...)``: the least squares of
  the readings and the filter) on ``--n`` samples of the paper's array at omega =
  (1,1,1)/sqrt(3) rad/s with its white noise, in samples per second (goal >= 1e6 on one
  core); and the compiled filter alone on the same rows.
- The baseline: the same equations written straightforwardly, one sample at a time with
  numpy (``np.linalg.inv`` of R_e and of the 3x3 information, matrix products), on the first
  ``--baseline-n`` samples; its estimates are compared with the compiled filter's.

Usage: ``python benchmarks/bench_fused.py [--n 4000000] [--baseline-n 20000] [--repeat 3] [--quick]``.
"""
import argparse
import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

from _machine import machine_facts  # noqa: E402

import errbudget as eb  # noqa: E402
from errbudget.estimation.fusion import S_INDEX, fused_noise, initial_state, run_chunk  # noqa: E402
from errbudget.estimation.priors import run_prior  # noqa: E402
from errbudget.estimation.protocol import FusedEstimator  # noqa: E402

DT = 0.25
SIGMA = 7.6e-5 / np.sqrt(3)


def baseline(X, Q, R, C, state):
    """The filter one sample at a time in numpy (the straightforward implementation of the module's equations)."""
    xi = state[:3].copy()
    P = state[3:12].reshape(3, 3).copy()
    out = np.empty((len(X), 3))
    prev = None
    I3 = np.eye(3)
    for k, x in enumerate(X):
        W = x[:9].reshape(3, 3)
        a = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
        if prev is not None:  # the trapezoid of the previous and this sample's alpha
            xi = xi + DT / 2 * (prev + a)
        Ws = 0.5 * (W + W.T)
        z = np.array([Ws[i, j] for i, j in S_INDEX])
        h_full = np.outer(xi, xi) - (xi @ xi) * np.eye(3)
        h = np.array([h_full[i, j] for i, j in S_INDEX])
        H = np.array([[0, -2 * xi[1], -2 * xi[2]], [-2 * xi[0], 0, -2 * xi[2]], [-2 * xi[0], -2 * xi[1], 0],
                      [xi[1], xi[0], 0], [xi[2], 0, xi[0]], [0, xi[2], xi[1]]])
        M = 0.5 * Q @ H.T - DT * C
        Re = R - 0.5 * DT * (H @ C + C.T @ H.T) + 0.25 * H @ Q @ H.T
        Rinv = np.linalg.inv(Re)
        Pp = np.linalg.inv(np.linalg.inv(P) + H.T @ Rinv @ H)
        dxi = Pp @ H.T @ Rinv @ (z - h)
        e_hat = z - h - H @ dxi
        J = M @ Rinv
        out[k] = xi + dxi + 0.5 * J @ e_hat
        xi = xi + dxi + J @ e_hat
        P = (I3 - J @ H) @ Pp @ (I3 - J @ H).T + Q - J @ M.T
        prev = a
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=4_000_000)
    ap.add_argument("--baseline-n", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="2e5 samples, 2000 for the baseline, 1 repeat")
    args = ap.parse_args()
    if args.quick:
        args.n, args.baseline_n, args.repeat = 200_000, 2000, 1
    print("bench_fused: the fused filter (extended Kalman filter on omega) on one core")
    for line in machine_facts():
        print("  " + line)
    arr = eb.Array.paper(1.0)
    w = np.ones(3) / np.sqrt(3)
    y0 = arr.readings(eb.W_matrix(w))
    rng = np.random.default_rng(0)
    Y = y0 + SIGMA * rng.standard_normal((args.n, arr.n_elements))
    est = FusedEstimator()
    prior = run_prior("self", w)
    start = prior.directions(np.broadcast_to(w, (1, 3)))
    t = np.arange(args.n) * DT
    run = est.start(arr, prior, DT, sigma=np.full(arr.n_elements, SIGMA))
    run.step(Y[:1000], start, t[:1000])  # compiled functions loaded
    best = np.inf
    for _ in range(args.repeat):
        run = est.start(arr, prior, DT, sigma=np.full(arr.n_elements, SIGMA))
        t0 = time.perf_counter()
        w_hat, _, X = run.step(Y, start, t)
        best = min(best, time.perf_counter() - t0)
    rate = args.n / best
    Q, R, C = fused_noise(arr, SIGMA, DT)
    state0 = initial_state(X[0], w, R)
    out_w, out_a, out_std = np.empty((args.n, 3)), np.empty((args.n, 3)), np.empty((args.n, 3))
    best_k = np.inf
    for _ in range(args.repeat):
        s = state0.copy()
        t0 = time.perf_counter()
        run_chunk(X, Q, R, C, DT, s, out_w, out_a, out_std)
        best_k = min(best_k, time.perf_counter() - t0)
    m = args.baseline_n
    t0 = time.perf_counter()
    ref = baseline(X[:m], Q, R, C, state0)
    tb = time.perf_counter() - t0
    diff = float(np.abs(ref - w_hat[:m]).max())
    print(f"  errbudget fused (least squares + filter): {rate:.3e} samples/s (goal >= 1e6 on one core), "
          f"{args.n} samples, best of {args.repeat}")
    print(f"  compiled filter alone                   : {args.n / best_k:.3e} samples/s")
    print(f"  baseline (per-sample numpy)             : {m / tb:.3e} samples/s ({m} samples)")
    print(f"  speed-up (errbudget/baseline)           : {rate / (m / tb):.0f}x")
    print(f"  max |omega_hat difference| against the baseline: {diff:.3e} rad/s "
          f"(|omega| = 1 rad/s, its own std {out_std[m - 1].max():.3e})")


if __name__ == "__main__":
    main()
