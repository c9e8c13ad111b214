"""(c) The estimators from W and their first-order sensitivity to W.

With M = W_S - tr(W_S)/2 I = omega omega^T (W_S = omega omega^T - |omega|^2 I):

- rotated frame (the paper, after Cardou & Angeles 2008): Q u/|u| = e = (1,1,1)/sqrt(3),
  omega = Q^T sqrt(diag(Q M Q^T)); with u = omega every rotated component is
  |omega|/sqrt(3) and a perturbation dM moves it by q_i^T dM q_i / (2 |omega|/sqrt(3)):

      d omega = sqrt(3)/(2 |omega|) sum_i (q_i^T dM q_i) q_i      (q_i: rows of Q)

- null space: the top eigenvector of M, scaled to sqrt(tr M):

      d omega = (I - h h^T) dM h / |omega| + h tr(dM) / (2 |omega|),  h = omega/|omega|.

Result: ``errbudget.analysis.symbolic.rotated_estimator_expr`` and ``nullspace_first_order``;
this script checks that both return omega exactly at M = omega omega^T and that the
Jacobian of the rotated-frame expression equals the sensitivity above.
"""
import sympy as sp

from errbudget.analysis.symbolic import M_expr, W_expr, nullspace_first_order, rotated_estimator_expr, rotation_to_e, vec3


def _zero(expr, digits=50):
    """Exactly zero after simplification, or below 1e-40 at 50 digits for every random dW
    (the nested radicals of Q defeat simplify, not the identity)."""
    if sp.count_ops(expr) < 400:  # small enough for simplify to decide exactly
        expr = sp.simplify(expr)
        if expr == sp.zeros(*expr.shape):
            return True
    rng = [sp.Rational(k, 7) for k in (3, -5, 2, 11, -1, 4, 6, -9, 1)]
    syms = sorted(expr.free_symbols, key=str)
    val = expr.subs(dict(zip(syms, rng[: len(syms)])))
    return max(abs(complex(sp.N(v, digits))) for v in val) < 1e-40


def main(verbose=True, omega=(sp.Rational(3, 10), sp.Rational(-1, 5), sp.Rational(1, 2))):
    w = sp.Matrix(omega)
    n = sp.sqrt(w.dot(w))
    W0 = W_expr(w, sp.zeros(3, 1))
    M0 = M_expr(W0)
    out = {"M_is_outer": _zero(M0 - w * w.T)}
    dW = sp.Matrix(3, 3, sp.symbols("dW0:9", real=True))
    eps = sp.Symbol("eps", real=True)
    for flip in (False, True):
        est = rotated_estimator_expr(M_expr(W0 + eps * dW), w, flip=flip)
        out[f"rotated_exact_flip{flip}"] = _zero(est.subs(eps, 0) - w)
        d_est = est.diff(eps).subs(eps, 0)
        Q = rotation_to_e(w, flip)
        dM = M_expr(dW)
        formula = sp.sqrt(3) / (2 * n) * sum(((Q[i, :] * dM * Q[i, :].T)[0, 0] * Q[i, :].T for i in range(3)),
                                             sp.zeros(3, 1))
        out[f"rotated_sensitivity_flip{flip}"] = _zero(d_est - formula)
    # null space: first-order eigenvector perturbation against the exact top eigenvector of M0 + eps dM
    dM = M_expr(dW)
    lin = nullspace_first_order(w, dM)
    # exact route for a numeric dM: the eigen-decomposition of the perturbed matrix, differentiated
    num = {s: v for s, v in zip(dW, [1, 2, -1, 0, 3, 1, -2, 1, 1])}
    Mn = (M0 + eps * dM).subs(num)
    lam = sp.Symbol("lam")
    # eigenvector of the largest eigenvalue to first order via the characteristic equation
    v = vec3("v")
    eqs = list((Mn - (n**2 + eps * lam) * sp.eye(3)) * (w / n + eps * v))
    sol = sp.solve([sp.expand(e).coeff(eps, 1) for e in eqs] + [(w / n).dot(v)], list(v) + [lam], dict=True)[0]
    dv = sp.Matrix([sol[c] for c in v])
    # the estimate is sqrt(tr M) times the unit eigenvector: d = |w| dv + h tr(dM) / (2 |w|)
    exact_first = dv * n + (w / n) * dM.subs(num).trace() / (2 * n)
    out["nullspace_sensitivity"] = _zero(lin.subs(num) - exact_first)
    if verbose:
        for k, v in out.items():
            print(f"{k}: {'verified' if v else 'FAILED'}")
    return out


if __name__ == "__main__":
    main()
