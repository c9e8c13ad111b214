"""
d1: W from rigid-body kinematics, the paper's sign and ours
===========================================================

W from rigid-body kinematics, in the paper's sign convention and in ours.

A rigid body: R(t) takes body to world coordinates; a body point fixed at r is at
p(t) = p0(t) + R(t) r in the world. Here R(t) is *parametrised*, not postulated: a
rotation vector phi(t) (three undefined functions of t) and Rodrigues' formula

    R = I + sin(th)/th K + (1 - cos th)/th^2 K^2,    K = [phi]x,  th = |phi|,

and SymPy differentiates it. The script then checks, at random rational points of
(phi, phi', phi'') (derivatives taken symbolically first, numbers substituted after,
evaluated to 50 digits; full simplification of Rodrigues' second derivative is slow),

1. R^T R = I, and R^T R' is antisymmetric: it defines the body-frame angular velocity
   omega = vee(R^T R') (R' = R [omega]x), and alpha = d omega/dt (differentiated by SymPy);
2. R^T R'' = [alpha]x + [omega]x^2 = W_expr(omega, alpha)               (our convention);
3. R^T R'' = W_paper_expr(-omega, -alpha): the paper's W = dOmega/dt + Omega^2 with
   Omega = -[omega_p]x holds for omega_p = -omega, i.e. Omega = R^T R' (the rotation of
   the world seen from the body). With omega_p = +omega it is wrong: W_paper(omega, alpha)
   = R^T R'' - 2 [alpha]x (same symmetric part, opposite antisymmetric part), and the
   script measures that residual too (it must be large: it shows the check discriminates);
4. in the world frame R'' R^T = W_expr(R omega, R alpha) (the same form, not the paper's
   sign: the paper's sign is not a change of frame);
5. the accelerometer relation, by differentiating p(t) = p0(t) + R(t) r twice: the
   body-frame acceleration difference of two body points (gravity and p0'' cancel)

       a1 - a2 = R^T (p1'' - p2'') = W (r1 - r2),     W = W_expr(omega, alpha),

   for symbolic r1, r2 (checked coefficient by coefficient).

Result: ``errbudget.analysis.symbolic.W_expr`` (ours) and ``W_paper_expr`` (the paper's),
with W_paper(omega, alpha) = W(-omega, -alpha) (exact, symbolic).
"""
import random

import sympy as sp

from errbudget.analysis.symbolic import W_expr, W_paper_expr, skew, vec3

DIGITS = 50


def vee(S):
    """The vector of an antisymmetric matrix, [v]x -> v (the antisymmetric part is used)."""
    return sp.Matrix([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2


def rodrigues(phi):
    """R = exp([phi]x) by Rodrigues' formula, for a symbolic rotation vector phi."""
    K = skew(phi)
    th = sp.sqrt(phi.dot(phi))
    return sp.eye(3) + sp.sin(th) / th * K + (1 - sp.cos(th)) / th**2 * K * K


def _points(n, seed):
    """n random rational points (phi, phi', phi''), nine numbers each, |phi| > 0."""
    rng = random.Random(seed)
    pts = []
    while len(pts) < n:
        p = [sp.Rational(rng.randint(-30, 30), rng.randint(7, 19)) for _ in range(9)]
        if any(p[:3]):
            pts.append(p)
    return pts


def _maxabs(M):
    return max(abs(sp.N(v, DIGITS)) for v in M)


def main(verbose=True, n_points=4, seed=1):
    t = sp.Symbol("t", real=True)
    phi = sp.Matrix([sp.Function(f"phi_{c}", real=True)(t) for c in "xyz"])
    R = rodrigues(phi)
    dR = R.diff(t)
    ddR = dR.diff(t)
    omega = vee(R.T * dR)  # body-frame angular velocity (antisymmetry of R^T R' checked below)
    alpha = omega.diff(t)  # d omega/dt, by SymPy
    # p(t) = p0(t) + R(t) r for two body points; p'' by SymPy
    p0 = sp.Matrix([sp.Function(f"p0_{c}", real=True)(t) for c in "xyz"])
    r1, r2 = vec3("r1"), vec3("r2")
    acc = [(p0 + R * r).diff(t, 2) for r in (r1, r2)]
    da = R.T * (acc[0] - acc[1])  # a1 - a2 in the body frame (uniform gravity cancels)
    rs = list(r1) + list(r2)

    res = {k: sp.Integer(0) for k in ("orthogonal", "antisymmetric", "ours", "paper_minus", "world",
                                      "accelerometers", "paper_same_sign")}
    for pt in _points(n_points, seed):
        num = {}
        for i, f in enumerate(phi):
            num[f.diff(t, 2)] = pt[6 + i]
            num[f.diff(t)] = pt[3 + i]
            num[f] = pt[i]
        # xreplace matches whole nodes, so phi'' and phi' are replaced before phi
        Rn, dRn, ddRn = (sp.N(M.xreplace(num), DIGITS + 10) for M in (R, dR, ddR))
        wn, an = (sp.N(v.xreplace(num), DIGITS + 10) for v in (omega, alpha))
        lhs = Rn.T * ddRn
        W = W_expr(wn, an)
        upd = {
            "orthogonal": Rn.T * Rn - sp.eye(3),
            "antisymmetric": Rn.T * dRn + (Rn.T * dRn).T,
            "ours": lhs - W,
            "paper_minus": lhs - W_paper_expr(-wn, -an),
            "world": ddRn * Rn.T - W_expr(Rn * wn, Rn * an),
            "paper_same_sign": lhs - W_paper_expr(wn, an),
        }
        # a1 - a2 - W (r1 - r2) is linear in (r1, r2) with no constant part: check both
        d = sp.N(da.xreplace(num), DIGITS + 10) - W * (r1 - r2)
        upd["accelerometers"] = sp.Matrix.vstack(d.subs({s: 0 for s in rs}), d.jacobian(rs).reshape(18, 1))
        for k, v in upd.items():
            res[k] = max(res[k], _maxabs(v))

    w, al = vec3("w"), vec3("a")
    paper = sp.simplify(W_paper_expr(w, al) - W_expr(-w, -al))
    sym_same = sp.simplify((W_paper_expr(w, al) + W_paper_expr(w, al).T) - (W_expr(w, al) + W_expr(w, al).T))
    out = {**{k: float(v) for k, v in res.items()}, "paper": paper, "symmetric": sym_same, "n_points": n_points}
    if verbose:
        print(f"max residuals over {n_points} random points (phi, phi', phi''), {DIGITS} digits:")
        print("  R^T R - I                              :", out["orthogonal"])
        print("  R^T R' + (R^T R')^T                    :", out["antisymmetric"])
        print("  R^T R'' - W(omega, alpha)              :", out["ours"])
        print("  R^T R'' - W_paper(-omega, -alpha)      :", out["paper_minus"])
        print("  R'' R^T - W(R omega, R alpha)          :", out["world"])
        print("  R^T (p1'' - p2'') - W (r1 - r2)        :", out["accelerometers"])
        print("  R^T R'' - W_paper(omega, alpha) [wrong]:", out["paper_same_sign"])
        print("W_paper(w, a) - W(-w, -a) =", list(paper))
        print("symmetric parts differ by", list(sym_same))
    return out


if __name__ == "__main__":
    main()
