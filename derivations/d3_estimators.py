"""
d3: the estimators from W and their first-order sensitivity
===========================================================

The estimators from W and their first-order sensitivity to W.

With ``M = W_S - tr(W_S)/2 I = omega omega^T`` (``W_S = omega omega^T - |omega|^2 I``):

- rotated frame (the paper, after Cardou & Angeles 2008): Q u/|u| = e = (1,1,1)/sqrt(3),
  omega = Q^T sqrt(diag(Q M Q^T)); with u = omega every rotated component is
  |omega|/sqrt(3) and a perturbation dM moves it by q_i^T dM q_i / (2 |omega|/sqrt(3)):

      d omega = sqrt(3)/(2 |omega|) sum_i (q_i^T dM q_i) q_i      (q_i: rows of Q)

- null space: the top eigenvector h of M (eigenvalue lambda_max), scaled to
  sqrt((lambda_max + tr M)/2) (``'nullspace'``) or to sqrt(tr M) (``'nullspace_trace'``)::

      d omega = (I - h h^T) dM h / |omega| + h (h^T dM h + tr dM) / (4 |omega|)    ('nullspace')
      d omega = (I - h h^T) dM h / |omega| + h tr(dM) / (2 |omega|)                ('nullspace_trace')

  with h = omega/|omega| and d lambda_max = h^T dM h.

Result: ``errbudget.analysis.symbolic.rotated_estimator_expr`` and ``nullspace_first_order``;
this script checks that both return omega exactly at M = omega omega^T, that the
Jacobian of the rotated-frame expression equals the sensitivity above, and that both
null-space forms equal the derivative of the exact perturbed eigenvector and eigenvalue.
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
    # exact route for a numeric dM: the eigen-decomposition of the perturbed matrix, differentiated
    num = {s: v for s, v in zip(dW, [1, 2, -1, 0, 3, 1, -2, 1, 1])}
    Mn = (M0 + eps * dM).subs(num)
    lam = sp.Symbol("lam")
    # eigenvector of the largest eigenvalue to first order via the characteristic equation
    v = vec3("v")
    eqs = list((Mn - (n**2 + eps * lam) * sp.eye(3)) * (w / n + eps * v))
    sol = sp.solve([sp.expand(e).coeff(eps, 1) for e in eqs] + [(w / n).dot(v)], list(v) + [lam], dict=True)[0]
    dv = sp.Matrix([sol[c] for c in v])
    tr = dM.subs(num).trace()
    # the estimate is its magnitude times the unit eigenvector: d = |w| dv + h d|w|, with
    # d|w| = (d lambda_max + tr dM)/(4 |w|) for sqrt((lambda_max + tr M)/2) and tr(dM)/(2 |w|) for sqrt(tr M)
    for name, magnitude, d_mag in (("nullspace", "eigen", (sol[lam] + tr) / (4 * n)),
                                   ("nullspace_trace", "trace", tr / (2 * n))):
        exact_first = dv * n + (w / n) * d_mag
        out[f"{name}_sensitivity"] = _zero(nullspace_first_order(w, dM, magnitude).subs(num) - exact_first)
    out["nullspace_eigenvalue"] = _zero(sp.Matrix([sol[lam] - ((w / n).T * dM.subs(num) * (w / n))[0, 0]]))
    if verbose:
        for k, v in out.items():
            print(f"{k}: {'verified' if v else 'FAILED'}")
    return out


if __name__ == "__main__":
    main()
