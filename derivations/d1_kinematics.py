"""(a) W from rigid-body kinematics, in the paper's sign convention and in ours.

A rigid body: R(t) takes body to world coordinates, with dR/dt = R [omega]x (omega in
the body frame); a body point at r (fixed in the body) is at p(t) = p0(t) + R(t) r.

    d^2 p / dt^2 = p0'' + R'' r,    R'' = d/dt (R [omega]x) = R [omega]x^2 + R [alpha]x

so the specific force seen in the body frame (R^T of the world acceleration, gravity
aside) at r1 and r2 differs by

    a1 - a2 = R^T R'' (r1 - r2) = ([alpha]x + [omega]x^2) (r1 - r2) = W (r1 - r2).

The paper writes W = dOmega/dt + Omega^2 with Omega = -[omega]x: its symmetric part is
ours, its antisymmetric part has the opposite sign, so its relation holds for omega
read as the rotation of the world seen from the body (omega -> -omega).

Result: ``errbudget.analysis.symbolic.W_expr`` (ours) and ``W_paper_expr`` (the paper's), with
W_paper(omega, alpha) = W(-omega, -alpha).
"""
import sympy as sp

from errbudget.analysis.symbolic import W_expr, W_paper_expr, skew, vec3


def main(verbose=True):
    t = sp.Symbol("t", real=True)
    wf = sp.Matrix([sp.Function(f"w{i}", real=True)(t) for i in range(3)])  # omega(t), body frame
    R = sp.Matrix(3, 3, lambda i, j: sp.Function(f"R{i}{j}", real=True)(t))
    S = skew(wf)
    # the kinematic equation dR/dt = R [omega]x, used to eliminate the derivatives of R
    dR = R * S
    ddR = dR * S + R * S.diff(t)  # d/dt (R S) with dR/dt = R S substituted
    r1, r2 = vec3("r1"), vec3("r2")
    # world acceleration difference of two body points, expressed in the body frame;
    # R^T R = I for a rotation, so R^T R'' = S S + S'
    lhs = (S * S + S.diff(t)) * (r1 - r2)
    assert sp.simplify(R.T * ddR - (R.T * R) * (S * S + S.diff(t))) == sp.zeros(3, 3)
    a = wf.diff(t)  # alpha = d omega/dt (body frame; d(R w)/dt = R w' since R [w]x w = 0)
    rhs = W_expr(wf, a) * (r1 - r2)
    ours = sp.simplify(lhs - rhs)
    w, al = vec3("w"), vec3("a")
    paper = sp.simplify(W_paper_expr(w, al) - W_expr(-w, -al))
    sym_same = sp.simplify((W_paper_expr(w, al) + W_paper_expr(w, al).T) - (W_expr(w, al) + W_expr(w, al).T))
    if verbose:
        print("a1 - a2 - W (r1 - r2) =", list(ours))
        print("W_paper(w, a) - W(-w, -a) =", list(paper))
        print("symmetric parts differ by", list(sym_same))
    return {"ours": ours, "paper": paper, "symmetric": sym_same}


if __name__ == "__main__":
    main()
