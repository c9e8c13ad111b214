"""Is the fused filter's own covariance off at low rates because it is an EKF, or because of the problem?

The fused filter (:mod:`errbudget.estimation.fusion`) reports the covariance of a Gaussian
posterior linearised at its estimate. Where its error is comparable with |omega| (on the
paper's layout, a constant rotation near 1e-3 rad/s) that covariance is 0.79 to 0.83 times
its Monte-Carlo error (``benchmarks/low_rate.py``). This script measures what the exact
posterior of the same model does on the same runs: a particle filter (sequential
importance resampling), which makes no linearisation in omega.

The model is the module's, particle by particle. The state is ``xi = omega + dt/2 a``.
Each particle is weighted by the likelihood of the sample's six entries of W_S,
``N(z; h(xi), R_e(xi))``, with ``R_e`` taken at the particle's own ``xi``
(:func:`errbudget.estimation.fusion.correlated_noise`). Its omega is ``xi + J r/2``, with
the particle's own ``Q'/4`` added to the spread. It then moves by the trapezoid of
alpha_hat, plus the step's noise conditioned on its residual: mean ``J r`` and covariance
``Q' = Q - J M^T``. The only approximation is first order in the step's alpha noise
(``dt/2 |a|``, 4e-5 rad/s per sample, against |omega| = 1e-3 rad/s).

The filter starts from the fused filter's own initial state (:func:`errbudget.estimation.fusion.initial_state`),
drawn as a Gaussian. It runs ``--first-particles`` for the first ``--first-samples``
samples, while that prior is being cut down, and ``--particles`` after. It uses systematic
resampling whenever the effective sample size falls below half. There is no roughening
and no tuned noise.

The sign of a constant rotation is not observable (W is even in omega, and alpha = 0). So
the particles are folded onto the hemisphere of the principal axis of their second
moment. The posterior mean and covariance are those of the folded cloud, and the error is
taken against the nearer of +omega and -omega, as in ``benchmarks/low_rate.py``.

Printed per filter, at the end of each run:

- ``c = 1/sqrt(mean_runs(e_i^2/var_i))`` per component, and pooled over the three, each
  with a bootstrap standard error (1 for a calibrated covariance, below 1 for an
  overconfident one);
- the mean error over each run's second half;
- the particle filter's speed.

The EKF's figures are the package's fused estimator on the very same readings. Runs are
independent; run r has simulation seed ``seed + r`` and particle seed
``SeedSequence([seed, r])``, so the figures do not depend on ``--workers``.

Usage: ``python benchmarks/low_rate_posterior.py [--rate 1e-3] [--runs 200] [--particles 3000]
[--workers 2] [--quick]``. The default takes about 9 s per run and worker (about 15 min on 2 cores).
"""
import argparse
import os
import time
import warnings
from multiprocessing import get_context

import numpy as np
from numba import njit
from tqdm import tqdm

from _machine import machine_facts

from errbudget.analysis.simulation import simulate
from errbudget.estimation.fusion import (alpha_of, cholesky_in_place, correlated_noise, forward_substitute, fused_noise,
                                        initial_state, ws_jacobian, ws_residual)
from errbudget.model.paper import PAPER_SIGMA as SIGMA
from errbudget.model.geometry import Array
from errbudget.model.motion import ConstantRotation
from errbudget.model.sources import SensorErrors

DT = 0.25
BOOTSTRAP = 2000


@njit(cache=True)
def particle_filter(X, Q, R, C, dt, m0, P0, n_first, k_first, n_particles, seed, out_mean, out_cov):  # pragma: no cover
    """Run the particle filter over the least-squares rows ``X`` (n, >= 9), writing each sample's folded posterior
    mean (n, 3) and covariance (n, 3, 3) of omega, rad/s and (rad/s)^2. Returns the number of resamplings, or -1 if
    every particle's R_e failed to be positive definite."""
    np.random.seed(seed)
    n = X.shape[0]
    hdt = 0.5 * dt
    NP = n_first
    xi = np.empty((NP, 3))
    d = np.zeros((NP, 3))  # J r of the particle's last update: the mean of its next step's noise
    LQ = np.zeros((NP, 3, 3))  # Cholesky factor of its Q'
    om = np.empty((NP, 3))
    qp4 = np.empty((NP, 3, 3))
    logw = np.zeros(NP)
    L0 = np.linalg.cholesky(P0)
    for p in range(NP):
        z = np.random.standard_normal(3)
        for i in range(3):
            xi[p, i] = m0[i] + L0[i, 0] * z[0] + L0[i, 1] * z[1] + L0[i, 2] * z[2]
    H = np.empty((6, 3))
    L = np.zeros((6, 6))  # R_e, then its Cholesky factor
    M = np.empty((3, 6))
    Y = np.empty((6, 4))
    Qp = np.empty((3, 3))
    LQp = np.zeros((3, 3))
    axis = np.ones(3) / np.sqrt(3.0)
    pa = np.zeros(3)
    n_res = 0
    for k in range(n):
        x = X[k]
        a0, a1, a2 = alpha_of(x)
        if k > 0:
            u = (hdt * (pa[0] + a0), hdt * (pa[1] + a1), hdt * (pa[2] + a2))
            for p in range(NP):
                z = np.random.standard_normal(3)
                for i in range(3):
                    xi[p, i] += u[i] + d[p, i] + LQ[p, i, 0] * z[0] + LQ[p, i, 1] * z[1] + LQ[p, i, 2] * z[2]
        pa[0], pa[1], pa[2] = a0, a1, a2
        for p in range(NP):
            r = ws_residual(x, xi[p, 0], xi[p, 1], xi[p, 2])
            Ht = ws_jacobian(xi[p, 0], xi[p, 1], xi[p, 2])
            for m in range(6):
                for i in range(3):
                    H[m, i] = Ht[m][i]
            correlated_noise(H, Q, R, C, dt, L, M)
            if not cholesky_in_place(L, 6):
                logw[p] = -np.inf
                continue
            for m in range(6):
                Y[m, 0] = r[m]
                for i in range(3):
                    Y[m, 1 + i] = M[i, m]
            forward_substitute(L, Y, 6, 4)  # Y = L^-1 [r, M^T]
            ll = 0.0
            for m in range(6):
                ll += 0.5 * Y[m, 0] * Y[m, 0] + np.log(L[m, m])
            logw[p] -= ll
            for i in range(3):
                acc = 0.0
                for m in range(6):
                    acc += Y[m, 1 + i] * Y[m, 0]
                d[p, i] = acc  # J r
                for j in range(3):
                    acc = 0.0
                    for m in range(6):
                        acc += Y[m, 1 + i] * Y[m, 1 + j]
                    Qp[i, j] = Q[i, j] - acc
            for i in range(3):
                om[p, i] = xi[p, i] + 0.5 * d[p, i]
                for j in range(3):
                    qp4[p, i, j] = 0.25 * Qp[i, j]
            for i in range(3):
                for j in range(3):
                    LQp[i, j] = Qp[i, j]
            ok = cholesky_in_place(LQp, 3)  # Q' is Q less a positive part: a rounding-level failure is left noiseless
            for i in range(3):
                for j in range(3):
                    LQ[p, i, j] = LQp[i, j] if ok and j <= i else 0.0
        mx = -np.inf
        for p in range(NP):
            mx = max(mx, logw[p])
        if mx == -np.inf:
            return -1
        w = np.exp(logw - mx)
        w /= w.sum()
        S = np.zeros((3, 3))  # second moment: its principal axis folds the sign
        for p in range(NP):
            for i in range(3):
                for j in range(3):
                    S[i, j] += w[p] * om[p, i] * om[p, j]
        v = axis.copy()
        for _ in range(50):
            v2 = S @ v
            nv = np.sqrt(v2 @ v2)
            if nv == 0.0:
                break
            v = v2 / nv
        if v @ axis < 0:
            v = -v
        axis = v
        mean = np.zeros(3)
        sg = np.empty(NP)
        for p in range(NP):
            sg[p] = 1.0 if om[p, 0] * v[0] + om[p, 1] * v[1] + om[p, 2] * v[2] >= 0 else -1.0
            for i in range(3):
                mean[i] += w[p] * sg[p] * om[p, i]
        cov = np.zeros((3, 3))
        for p in range(NP):
            for i in range(3):
                for j in range(3):
                    cov[i, j] += w[p] * ((sg[p] * om[p, i] - mean[i]) * (sg[p] * om[p, j] - mean[j]) + qp4[p, i, j])
        out_mean[k] = mean
        out_cov[k] = cov
        new_np = n_particles if k == k_first - 1 else NP
        if 1.0 / (w @ w) < 0.5 * NP or new_np != NP:  # systematic resampling
            n_res += 1
            idx = np.empty(new_np, np.int64)
            u0 = np.random.random() / new_np
            c = w[0]
            j = 0
            for i in range(new_np):
                t = u0 + i / new_np
                while t > c and j < NP - 1:
                    j += 1
                    c += w[j]
                idx[i] = j
            xi, d, LQ = xi[idx].copy(), d[idx].copy(), LQ[idx].copy()
            if new_np != NP:
                om, qp4 = np.empty((new_np, 3)), np.empty((new_np, 3, 3))
            NP = new_np
            logw = np.zeros(NP)
    return n_res


def _nearer(est, omega):
    """``est - omega`` or ``est + omega``, whichever is shorter, per sample (n, 3)."""
    e1, e2 = est - omega, est + omega
    return np.where((np.linalg.norm(e1, axis=1) <= np.linalg.norm(e2, axis=1))[:, None], e1, e2)


def one_run(args):
    """One run: the package's fused filter and the particle filter on the same readings. Returns a dict of the
    final errors and variances (3,), the mean errors over the second half, the particle filter's time and
    resamplings."""
    rate, seed, r, duration, n_particles, n_first, k_first = args
    arr = Array.paper(1.0)
    Q, R, C = fused_noise(arr, SIGMA, DT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate(arr, ConstantRotation.paper(rate), SensorErrors(noise=SIGMA), duration, DT, estimator="fused",
                       seed=seed + r, keep_W=True)
    X = np.ascontiguousarray(res.W_hat.reshape(-1, 9))
    omega = res.omega
    st = initial_state(X[0], omega[0] / np.linalg.norm(omega[0]), R)  # the fused filter's start, as simulate's
    n = X.shape[0]
    mean, cov = np.zeros((n, 3)), np.zeros((n, 3, 3))
    pf_seed = int(np.random.SeedSequence([seed, r]).generate_state(1)[0])
    t0 = time.perf_counter()
    n_res = particle_filter(X, Q, R, C, DT, st[0:3].copy(), st[3:12].reshape(3, 3).copy(), n_first, k_first,
                            n_particles, pf_seed, mean, cov)
    t_pf = time.perf_counter() - t0
    if n_res < 0:
        raise RuntimeError(f"run {r}: every particle's R_e failed to be positive definite")
    e_pf, e_ekf = _nearer(mean, omega), _nearer(res.omega_hat, omega)
    h = n // 2
    return {"e_pf": e_pf[-1], "var_pf": np.diag(cov[-1]).copy(), "e_ekf": e_ekf[-1], "var_ekf": res.omega_std[-1] ** 2,
            "mae_pf": float(np.linalg.norm(e_pf[h:], axis=1).mean()),
            "mae_ekf": float(np.linalg.norm(e_ekf[h:], axis=1).mean()), "t_pf": t_pf, "n": n, "n_res": n_res}


def calibration(E, V, seed=0):
    """``c = 1/sqrt(mean(E^2/V))`` per column and pooled, with their bootstrap standard errors over the rows.

    Parameters
    ----------
    E, V : ndarray, shape (runs, 3)
        Errors (rad/s) and the filter's own variances ((rad/s)^2).

    Returns
    -------
    c, se : ndarray, shape (4,)
        The three components, then the pooled figure.
    """
    z2 = E**2 / V
    z2 = np.column_stack([z2, z2.mean(axis=1)])
    idx = np.random.default_rng(seed).integers(0, len(z2), size=(BOOTSTRAP, len(z2)))
    return 1.0 / np.sqrt(z2.mean(axis=0)), (1.0 / np.sqrt(z2[idx].mean(axis=1))).std(axis=0, ddof=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rate", type=float, default=1e-3, help="|omega| of the constant rotation, rad/s")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--duration", type=float, default=2000.0, help="s")
    ap.add_argument("--particles", type=int, default=3000)
    ap.add_argument("--first-particles", type=int, default=30000)
    ap.add_argument("--first-samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=10000)
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--quick", action="store_true", help="2 runs of 100 s, 200 particles (2000 for 50 samples)")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.duration, args.particles, args.first_particles, args.first_samples = 2, 100.0, 200, 2000, 50
    for name in ("runs", "particles", "first_particles", "first_samples", "workers"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1")
    for name in ("rate", "duration"):
        if not getattr(args, name) > 0:
            ap.error(f"--{name} must be > 0")
    print("low_rate_posterior: the fused filter (EKF) and a particle filter of the same model, on the same runs")
    for line in machine_facts():
        print("  " + line)
    print(f"  constant rotation |omega| = {args.rate:g} rad/s along (1,1,1)/sqrt(3), paper's layout and white noise, "
          f"dt = {DT} s; {args.runs} runs of {args.duration:g} s, seeds {args.seed} to {args.seed + args.runs - 1}")
    print(f"  particles: {args.first_particles} for the first {args.first_samples} samples, then {args.particles}")
    jobs = [(args.rate, args.seed, r, args.duration, args.particles, args.first_particles, args.first_samples)
            for r in range(args.runs)]
    t0 = time.perf_counter()
    bar = dict(total=len(jobs), desc="runs", unit="run", disable=args.quick)  # progress on stderr
    if args.workers == 1:
        out = [one_run(j) for j in tqdm(jobs, **bar)]
    else:
        pool = get_context("spawn").Pool(args.workers)
        try:
            out = list(tqdm(pool.imap(one_run, jobs, chunksize=1), **bar))  # in run order
        finally:
            pool.close()
            pool.join()
    wall = time.perf_counter() - t0
    print(f"  {wall:.1f} s with {args.workers} worker(s)")
    print("\n  at the end of each run, c = 1/sqrt(mean(e^2/own variance)) over the runs (1: calibrated; < 1: "
          "overconfident), e against the nearer of +omega and -omega; +- a bootstrap standard error")
    print(f"  {'filter':>15} {'c_x':>15} {'c_y':>15} {'c_z':>15} {'pooled':>15} {'mean |error| (rad/s)':>24}")
    rows = {}
    for key, label in (("pf", "particle filter"), ("ekf", "fused (EKF)")):
        E = np.array([o["e_" + key] for o in out])
        V = np.array([o["var_" + key] for o in out])
        c, se = calibration(E, V)
        mae = np.array([o["mae_" + key] for o in out])
        rows[key] = c
        print(f"  {label:>15} " + " ".join(f"{c[i]:>7.3f} +- {se[i]:.3f}" for i in range(4))
              + f" {mae.mean():>12.4e} +- {mae.std(ddof=1) / np.sqrt(len(mae)):.1e}")
    t_pf = np.median([o["t_pf"] for o in out])  # the median: each worker's first run includes the compilation
    n = out[0]["n"]
    print(f"\n  particle filter: {n / t_pf:.3g} samples/s per worker (median {t_pf:.1f} s a run of {n} samples), "
          f"{np.mean([o['n_res'] for o in out]):.1f} resamplings a run")
    for key, label in (("pf", "particle filter"), ("ekf", "fused (EKF)")):
        ok = np.abs(rows[key][:3] - 1) <= 0.1
        print(f"  {label}: within 10 % on {int(ok.sum())} of 3 components")


if __name__ == "__main__":
    main()
