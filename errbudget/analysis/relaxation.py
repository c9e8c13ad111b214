"""The convex relaxation of array design and its certificate.

:func:`~errbudget.analysis.design.optimize` relaxes the choice of N sensors among M
candidates to weights ``0 <= w_i <= 1``, ``sum w = N``, with the information
``F(w) = sum_i w_i F_i`` (a convex problem, solved by cvxpy). The solver's weights are
checked independently of the solver (:func:`certify_relaxation`): the criterion at the
weights made feasible is an upper bound on the relaxation's optimum, and its
linearisation (convexity) a lower bound. Why the solver's status is not what decides
the warning: :doc:`/theory/notes`.
"""
from __future__ import annotations

import numpy as np

from ..errors import RelaxationWarning

__all__ = ["RELAXATION_GAP", "RelaxationWarning", "certify_relaxation"]


#: the certified relative gap (to max(|criterion|, 1); the relaxation is solved at unit size and noise) up to which
#: the relaxation's solution is accepted, whatever the solver's status: CLARABEL's own reduced tolerance is of this
#: order (relative gap 5e-5); the gaps reached: docs/theory/notes.rst
RELAXATION_GAP = 1e-4


def _project_weights(w, N):
    """Weights made feasible: clipped to [0, 1], their sum brought to N (raised along the room below 1, or scaled)."""
    w = np.clip(np.asarray(w, float), 0.0, 1.0)
    total = float(w.sum())
    if total < N:
        room = 1.0 - w
        w = w + (N - total) * room / room.sum()
    elif total > N:
        w = w * (N / total)
    return np.clip(w, 0.0, 1.0)


def _direction_terms(R, E, x, objective, clusters=(1e-6,), Z=None):
    """One direction's criterion at weights x, and convex minorants (value, gradient (M,)) touching it there.

    A: ``trace C``; D: ``log det C``; E: ``-lambda_min(C^-1)``, with one minorant ``-trace(Z C^-1)`` per eigenvalue
    cluster of relative width in ``clusters`` (Z the cluster's projector over its size: a minorant of the largest
    eigenvalue's opposite, exact where the cluster is). ``C = E^T F(x)^-1 E``.
    """
    F = np.einsum("m,mki,mkj->ij", x, R, R)
    M = np.linalg.solve(0.5 * (F + F.T), E)  # (n, 3)
    C = E.T @ M
    lam, V = np.linalg.eigh(0.5 * (C + C.T))
    if not lam[0] > 0 or not np.all(np.isfinite(lam)):
        raise np.linalg.LinAlgError("singular information")

    def grad(K):
        return -np.sum(np.einsum("mki,ij->mkj", R, K) ** 2, axis=(1, 2))

    if objective == "A":
        return float(lam.sum()), [(float(lam.sum()), grad(M))], M
    if objective == "D":
        f = float(np.sum(np.log(lam)))
        return f, [(f, grad(M @ (V / np.sqrt(lam)) @ V.T))], M
    s_ev = 1.0 / lam  # eigenvalues of S = C^-1 (the Schur complement), descending
    out = []
    for c in clusters:
        near = s_ev <= s_ev.min() * (1 + c)
        out.append((-float(s_ev[near].mean()), grad(M @ (V[:, near] / lam[near]) / np.sqrt(near.sum()))))
    if Z is not None:  # -trace(Z S) with Z PSD of trace 1: a minorant of -lambda_min(S), its gradient via Z^(1/2)
        zl, zv = np.linalg.eigh(0.5 * (Z + Z.T))
        zl = np.clip(zl, 0.0, None)
        if zl.sum() > 0:
            root = zv * np.sqrt(zl / zl.sum())  # Z^(1/2) (its columns)
            Sm = (V / lam) @ V.T  # S = C^-1
            out.append((-float(np.sum(root * (Sm @ root))), grad(M @ Sm @ root)))
    return -float(s_ev.min()), out, M


def _polish_a(blocks, w, n_sensors, steps=1):
    """Newton steps on the A criterion averaged over directions, on the support of ``w`` (weights > 1e-3 of the
    largest; the others stay) with ``sum w = N`` kept: an interior-point solution is near the optimal face only to about the square
    root of its gap, and a first-order certificate is as loose as that; from the polished point it is tight."""
    w = _project_weights(w, n_sensors)
    sup = np.flatnonzero(w > 1e-3 * w.max())
    if len(sup) < 2:
        return w

    def fval(x):
        return float(np.mean([_direction_terms(R, E, x, "A")[0] for R, E in blocks]))

    f0 = fval(w)
    for _ in range(steps):
        g = np.zeros(len(sup))
        H = np.zeros((len(sup), len(sup)))
        for R, E in blocks:
            Rs = R[sup].reshape(-1, R.shape[2])  # (S k, n): the support's rows
            F = np.einsum("m,mki,mkj->ij", w, R, R)
            Finv = np.linalg.inv(0.5 * (F + F.T))
            Q = Rs @ (Finv @ E)  # R_i M, (S k, 3)
            P = Rs @ Finv @ Rs.T  # R_i F^-1 R_k^T, (S k, S k)
            k = R.shape[1]
            g -= np.sum(Q.reshape(len(sup), k, 3) ** 2, axis=(1, 2))
            H += 2.0 * (P * (Q @ Q.T)).reshape(len(sup), k, len(sup), k).sum(axis=(1, 3))
        g, H = g / len(blocks), H / len(blocks)
        # the Newton step within sum d = 0: the pseudo-inverse of H projected on that subspace (H is singular on
        # the degenerate optimal face: every weighting with the same information is optimal)
        Hp = H - H.mean(axis=0)[None, :]
        Hp = Hp - Hp.mean(axis=1)[:, None]
        lam, U = np.linalg.eigh(0.5 * (Hp + Hp.T))
        keep = lam > 1e-12 * max(float(lam[-1]), 1e-300)
        d = -U[:, keep] @ ((U[:, keep].T @ (g - g.mean())) / lam[keep])
        t = 1.0  # a projected step: weights that the step takes below 0 leave the support
        while t > 1e-6:
            x = w.copy()
            x[sup] = np.clip(x[sup] + t * d, 0.0, 1.0)
            x = _project_weights(x, n_sensors)
            try:
                f1 = fval(x)
            except np.linalg.LinAlgError:
                f1 = np.inf
            if f1 <= f0:
                w, f0 = x, f1
                break
            t /= 2
        else:
            break
    return w


def certify_relaxation(blocks, weights, n_sensors, objective="A", worst=False, mu=None, polish=None, Z=None):
    """Bounds on the optimum of the design relaxation, from a solver's weights (a check of the solver).

    Each direction j has the information ``F_j(w) = sum_i w_i R_ij^T R_ij`` and the criterion
    of ``C_j = E_j^T F_j(w)^-1 E_j`` (A: ``trace C``; D: ``log det C``, that is
    ``-log det S`` of the Schur complement ``S = C^-1``; E: ``-lambda_min(S)``), averaged
    over the directions or their largest. The upper bound is the criterion at the weights
    made feasible (clipped to [0, 1], summing to N). The lower bound is convexity: at any
    w, ``f(w*) >= h(w) + g . (w* - w)`` for a convex minorant h of f with gradient g
    (``g_i = -||R_ij K_j||^2``), and ``min g . w*`` over the feasible set puts weight 1 on
    the N smallest ``g_i`` (a Frank-Wolfe bound). For E, h is ``-trace(Z S)`` with Z on the
    eigenspace of the smallest eigenvalues of S (clusters of relative width 1e-8 to 1e-2,
    the best bound kept); for the worst direction, the directions weighted by ``mu`` (the
    multipliers of the solver's epigraph constraints; any weights on the simplex give a
    valid bound), or by the largest one's. The A criterion averaged over directions (the
    default, and the 'budget' criterion) is first polished by Newton steps on the
    weights' support (:func:`_polish_a`): from an interior-point solution the first-order
    gap is about the square root of the solver's. The bounds need nothing of the solver
    but its weights, so a wrong solution is found.

    Parameters
    ----------
    blocks : list of (ndarray (M, k, n), ndarray (n, 3))
        Per direction: each candidate's rows ``R_ij`` and the selector ``E_j``.
    weights : array_like, shape (M,)
    n_sensors : int
        N.
    objective : {'A', 'D', 'E'}
    worst : bool
    mu : array_like, shape (J,), optional
        With ``worst``: weights of the directions (default: the largest criterion's).
    polish : bool, optional
        Polish the weights first (default: for objective A averaged over directions).
    Z : list of ndarray (3, 3), optional
        Objective E: per direction, a PSD matrix for the minorant ``-trace(Z S)`` (normalised to trace 1; the
        multipliers of the solver's ``S_j >= t_j I``), tried besides the eigenvalue clusters.

    Returns
    -------
    upper, lower : float
        ``inf, -inf`` where the information at the weights is singular.
    """
    N = int(n_sensors)
    w = np.asarray(weights, float)
    if polish is None:
        polish = objective == "A" and not worst
    clusters = (1e-8, 1e-6, 1e-4, 1e-3, 1e-2) if objective == "E" else (0.0,)
    try:
        if polish:
            w = _polish_a(blocks, w, N)  # from the square root of the solver's gap to about the gap
        wf = _project_weights(w, N)
        f_at = np.array([_direction_terms(R, E, wf, objective)[0] for R, E in blocks])
        if objective == "E" and Z is not None and len(Z) == len(blocks) and all(z is not None for z in Z):
            at_w = [_direction_terms(R, E, w, objective, clusters, z) for (R, E), z in zip(blocks, Z)]
            clusters = clusters + ("Z",)
        else:
            at_w = [_direction_terms(R, E, w, objective, clusters) for R, E in blocks]
    except np.linalg.LinAlgError:
        return np.inf, -np.inf
    f_w = np.array([t[0] for t in at_w])
    if worst:
        m = np.zeros(len(f_w)) if mu is None else np.clip(np.asarray(mu, float), 0.0, None)
        choices = [m / m.sum()] if m.sum() > 0 else []
        choices.append((f_w == f_w.max()) / float(np.sum(f_w == f_w.max())))
        upper = float(f_at.max())
    else:
        choices = [np.full(len(f_w), 1.0 / len(f_w))]
        upper = float(f_at.mean())
    lower = -np.inf
    for m in choices:
        for c in range(len(clusters)):
            h = float(sum(mj * t[1][c][0] for mj, t in zip(m, at_w)))
            g = sum(mj * t[1][c][1] for mj, t in zip(m, at_w))
            lower = max(lower, h + float(np.sort(g)[:N].sum()) - float(g @ w))
    return upper, lower

