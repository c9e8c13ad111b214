"""Throughput of the rotated-frame estimator with the self-contained prior, on one core.

What is measured
----------------
``errbudget.estimate(W, 'self', estimator='rotated', dt=0.25, prior0=omega)`` on
n = 8e6 samples of W for the paper's layout (``Array.paper(1.0)``, four triads) at
the constant ``omega = 5 (1, 1, 1)/sqrt(3)`` rad/s. W is the least-squares fit
(``Array.fit_W``) of the noiseless readings plus the paper's white noise
(``sigma = 7.6e-5/sqrt(3)`` m/s^2 per element), so W is noisy the way the simulator
makes it. The timed call is the public one, validation and output allocation
included; the compiled kernel alone is timed too, for information.

Baseline: a straightforward per-sample implementation in plain Python + numpy,
written below (``baseline_rotated_self``), following the paper's recipe sample by
sample: ``M = W_S - tr(W_S)/2 I``, ``alpha = vee(W)``, the self-contained prior
``u = omega_prev + dt/2 (alpha_prev + alpha)``, the Rodrigues rotation Q taking
``u/|u|`` to ``e = (1, 1, 1)/sqrt(3)`` (the same construction as errbudget, including
the half turn used when ``u . e < 0``), ``omega' = sqrt(diag(Q M Q^T))`` and
``omega = Q^T omega'``. It is timed on a subset (2e4 samples) and expressed per
sample; its output is compared with errbudget's on that subset (max |difference|,
expected ~1e-12 since the same Q is used).

Also printed, for information: the rates of the 'naive' and 'nullspace' estimators
(self prior) and of the rotated estimator with a given prior (the true omega as an
(n, 3) array, i.e. ``prior='true'`` of the simulator).

Every timing is the best (minimum) of several repeats. Everything runs on ONE core:
NUMBA_NUM_THREADS, OMP/OPENBLAS/MKL threads are set to 1 before numpy is imported
(the kernel is single-threaded anyway).

Goal (the project's goals)
-------------------------------
estimator >= 1.5e7 samples/s on one core (the public ``estimate`` call). The
speed-up over the baseline is the machine-independent figure of merit: on a noisy
shared machine the absolute rate moves with the load, the ratio much less.

Usage::

    .venv/bin/python benchmarks/bench_estimator.py            # full size, n = 8e6
    .venv/bin/python benchmarks/bench_estimator.py --quick    # smoke test, n = 2e5

The script always exits 0 (timings are reported, never asserted).
"""
from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import errbudget as eb  # noqa: E402
from _machine import machine_facts  # noqa: E402
from errbudget.estimation.priors import KIND_SELF  # noqa: E402
from errbudget.estimation.protocol import ESTIMATORS, W_METHODS  # noqa: E402
from errbudget.estimation.w_estimators import N_STATE, NO_FRAME, _estimate_stack  # noqa: E402  (kernel, for information only)
from errbudget.model.paper import PAPER_SIGMA  # noqa: E402

GOAL_RATE = 1.5e7  # samples/s, one core
DT = 0.25  # s
OMEGA = 5.0 * np.ones(3) / np.sqrt(3.0)  # rad/s


# --------------------------------------------------------------------------- setup
def make_W(n, sigma, seed, chunk=1 << 20):
    """n noisy least-squares W of the paper's layout at OMEGA, shape (n, 3, 3).

    Readings = noiseless readings of ``W_matrix(OMEGA)`` + sigma z per element,
    mapped back by ``Array.paper(1.0).fit_W``; built in chunks to bound memory.
    """
    arr = eb.Array.paper(1.0)
    y0 = arr.readings(eb.W_matrix(OMEGA))
    rng = np.random.default_rng(seed)
    W = np.empty((n, 3, 3))
    for s in range(0, n, chunk):
        m = min(chunk, n - s)
        W[s:s + m] = arr.fit_W(y0 + sigma * rng.standard_normal((m, arr.n_elements)))[0]
    return W


def best_time(fn, repeat):
    """Minimum wall time of ``repeat`` calls of fn() (its result is dropped each time)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        del out
    return best


# ------------------------------------------------------------------------ baseline
_E = np.ones(3) / np.sqrt(3.0)
_HALF_TURN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # about (1,-1,0)/sqrt(2)
_I3 = np.eye(3)


def rotation_to_e(u):
    """Q with Q u/|u| = e = (1,1,1)/sqrt(3): Rodrigues ``c I + [v]x + v v^T/(1+c)``.

    ``v = h x e``, ``c = h . e`` for ``c >= 0``; otherwise the smallest rotation to
    ``-e`` followed by the half turn about (1,-1,0)/sqrt(2) (as errbudget does).
    """
    h = u / np.linalg.norm(u)
    c = h @ _E
    target = _E if c >= 0 else -_E
    c = abs(c)
    v = np.cross(h, target)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    Q = c * _I3 + vx + np.outer(v, v) / (1.0 + c)
    return Q if target is _E else _HALF_TURN @ Q


def baseline_rotated_self(W, dt, prior0):
    """The rotated-frame estimator with the self-contained prior, one sample at a time."""
    n = len(W)
    omega_hat = np.empty((n, 3))
    alpha_hat = np.empty((n, 3))
    w_prev = a_prev = None
    for i in range(n):
        Wi = W[i]
        WS = 0.5 * (Wi + Wi.T)
        M = WS - 0.5 * np.trace(WS) * _I3
        alpha = 0.5 * np.array([Wi[2, 1] - Wi[1, 2], Wi[0, 2] - Wi[2, 0], Wi[1, 0] - Wi[0, 1]])
        u = prior0 if i == 0 else w_prev + 0.5 * dt * (a_prev + alpha)
        Q = rotation_to_e(u)
        d = np.diag(Q @ M @ Q.T)
        w = Q.T @ np.sqrt(np.maximum(d, 0.0))
        omega_hat[i] = w
        alpha_hat[i] = alpha
        w_prev, a_prev = w, alpha
    return omega_hat, alpha_hat


# ---------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced size (smoke test): n = 2e5, baseline 2e3")
    ap.add_argument("--n", type=int, default=None, help="samples of W (default 8e6, --quick 2e5)")
    ap.add_argument("--baseline-n", type=int, default=None, help="samples for the baseline (default 2e4, --quick 2e3)")
    ap.add_argument("--repeat", type=int, default=None, help="repeats per timing, best kept (default 5, --quick 2)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    n = args.n or (200_000 if args.quick else 8_000_000)
    nb = min(n, args.baseline_n or (2_000 if args.quick else 20_000))
    repeat = max(1, args.repeat or (2 if args.quick else 5))
    sigma = PAPER_SIGMA

    print("bench_estimator: rotated-frame estimator, self-contained prior, one core")
    for line in machine_facts():
        print("  " + line)
    print(f"  n = {n:.3g} samples of W (paper layout, omega = 5 (1,1,1)/sqrt(3) rad/s, "
          f"white noise {sigma:.3g} m/s^2 per element); dt = {DT} s; best of {repeat}")
    print(f"  baseline: per-sample Python + numpy on the first {nb:.3g} samples")
    print()

    W = make_W(n, sigma, args.seed)
    prior_true = np.ascontiguousarray(np.broadcast_to(OMEGA, (n, 3)))

    def est(method, prior="self", W=W):
        if isinstance(prior, str):
            return eb.estimate(W, "self", estimator=method, dt=DT, prior0=OMEGA)
        return eb.estimate(W, prior, estimator=method)

    # warm up: compile (or load from numba's cache) every specialisation timed below
    for method in W_METHODS:
        est(method, W=W[:1000])
    est("rotated", prior_true[:1000], W=W[:1000])
    X = W.reshape(n, 9)
    state, out_w, out_a = np.zeros(N_STATE), np.empty((n, 3)), np.empty((n, 3))
    p0 = OMEGA.reshape(1, 3).copy()
    code = ESTIMATORS["rotated"].code  # the kernel's method argument
    _estimate_stack(X[:1000], code, False, KIND_SELF, p0, DT, state, out_w, out_a, NO_FRAME)

    def kernel_only():  # the compiled loop into preallocated outputs: no validation, no allocation
        state[:] = 0.0
        _estimate_stack(X, code, False, KIND_SELF, p0, DT, state, out_w, out_a, NO_FRAME)

    rows = []  # (label, seconds, samples)
    t_main = best_time(lambda: est("rotated"), repeat)
    rows.append(("errbudget.estimate  rotated, prior 'self'   [GOAL]", t_main, n))
    rows.append(("  compiled kernel only (preallocated outputs)", best_time(kernel_only, repeat), n))
    rows.append(("errbudget.estimate  naive,   prior 'self'", best_time(lambda: est("naive"), repeat), n))
    rows.append(("errbudget.estimate  nullspace, prior 'self'", best_time(lambda: est("nullspace"), repeat), n))
    rows.append(("errbudget.estimate  rotated, prior given (true omega, (n,3))",
                 best_time(lambda: est("rotated", prior_true), repeat), n))

    # baseline, and agreement with errbudget on the same subset
    Wb = W[:nb]
    t_base = best_time(lambda: baseline_rotated_self(Wb, DT, OMEGA), max(1, min(repeat, 3)))
    rows.append((f"baseline (per-sample Python + numpy, {nb:.3g} samples)", t_base, nb))
    wb, ab = baseline_rotated_self(Wb, DT, OMEGA)
    we, ae = est("rotated", W=Wb)
    diff_w = float(np.abs(wb - we).max())
    diff_a = float(np.abs(ab - ae).max())
    w_full, _ = est("rotated")
    err = float(np.abs(w_full - OMEGA).max())
    flips = int(np.sum(w_full @ OMEGA < 0))
    del w_full

    rate = n / t_main
    rate_base = nb / t_base
    width = max(len(r[0]) for r in rows)
    print(f"{'what':<{width}}  {'samples':>9}  {'best s':>9}  {'samples/s':>10}  {'ns/sample':>9}")
    print("-" * (width + 45))
    for label, sec, m in rows:
        print(f"{label:<{width}}  {m:>9.3g}  {sec:>9.4f}  {m / sec:>10.4g}  {1e9 * sec / m:>9.1f}")
    print()
    print("agreement, baseline vs errbudget on the baseline subset (same Q):")
    print(f"  max |omega_hat difference| = {diff_w:.3g} rad/s, max |alpha_hat difference| = {diff_a:.3g} rad/s^2")
    print(f"  sanity, full run: max |omega_hat - omega| = {err:.3g} rad/s, sign flips = {flips}")
    print()
    print("summary")
    print(f"  errbudget rotated/self        : {rate:.4g} samples/s")
    print(f"  baseline                      : {rate_base:.4g} samples/s")
    print(f"  speed-up (errbudget/baseline) : {rate / rate_base:.4g} x")
    print(f"  goal >= {GOAL_RATE:.3g} samples/s on one core: {'yes' if rate >= GOAL_RATE else 'NO'} "
          f"({rate / GOAL_RATE:.2f} of the goal)")
    if not np.isfinite(diff_w) or diff_w > 1e-9:
        print("  WARNING: baseline and errbudget disagree by more than 1e-9 rad/s")
    if args.quick:
        print("  (--quick: reduced size, the figures are a smoke test, not the benchmark)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
