"""
d2: the least-squares map from the readings to W and s
======================================================

The least-squares map from an array's readings to W and s.

Element e at r_e with sensing direction d_e reads y_e = d_e . (s + W r_e) = G_e x with
x = [vec W (row-major); s] and G_e = [d_e (x) r_e, d_e]. For triads (d along the body
axes) stacking the three elements of each head gives Y = [W | s] R_b with
R_b = [r_1 ... r_N; 1 ... 1] (4 x N), so the least-squares solution is

    [W | s] = Y R_b^T (R_b R_b^T)^-1     (rank 4 needed: four non-coplanar heads),

and on the paper's layout (heads at 0 and l e_k) column k of W is (a_k - a_0)/l.

Result: ``errbudget.geometry.design_rows`` (G) and ``Array.fit_W``; this script shows
the triad formula returns W and s exactly for symbolic readings, and the paper's
columns.
"""
import sympy as sp

from errbudget.analysis.symbolic import W_expr, vec3


def main(verbose=True):
    w, a, s = vec3("w"), vec3("a"), vec3("s")
    W = W_expr(w, a)
    l = sp.Symbol("l", positive=True)
    heads = [sp.zeros(3, 1), l * sp.eye(3)[:, 0], l * sp.eye(3)[:, 1], l * sp.eye(3)[:, 2]]
    Y = sp.Matrix.hstack(*[s + W * r for r in heads])  # readings of the four triads (3 x 4)
    Rb = sp.Matrix.vstack(sp.Matrix.hstack(*heads), sp.ones(1, 4))
    T = sp.simplify(Y * Rb.T * (Rb * Rb.T).inv())
    exact = sp.simplify(T - sp.Matrix.hstack(W, s))
    cols = sp.simplify(sp.Matrix.hstack(*[(Y[:, k] - Y[:, 0]) / l for k in (1, 2, 3)]) - W)
    # a general (symbolic) fifth head does not change the result: least squares is exact
    r5 = vec3("p")
    heads5 = heads + [r5]
    Y5 = sp.Matrix.hstack(*[s + W * r for r in heads5])
    Rb5 = sp.Matrix.vstack(sp.Matrix.hstack(*heads5), sp.ones(1, 5))
    exact5 = sp.simplify(Y5 * Rb5.T * (Rb5 * Rb5.T).inv() - sp.Matrix.hstack(W, s))
    if verbose:
        print("Y Rb^T (Rb Rb^T)^-1 - [W | s] =", list(exact))
        print("(a_k - a_0)/l - W e_k =", list(cols))
        print("with a fifth head anywhere:", list(exact5))
    return {"exact": exact, "columns": cols, "exact5": exact5}


if __name__ == "__main__":
    main()
