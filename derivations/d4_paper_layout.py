"""
d4: closed forms for the paper's layout
=======================================

Closed forms for the paper's layout: the noise constant c, position error, misalignment.

Paper layout (heads at 0 and l e_k), omega = w (1,1,1)/sqrt(3), alpha = 0, rotated-frame
estimator with prior omega, so Q = I and d omega_i = dM_ii sqrt(3)/(2 w).

Noise. Column k of W is (a_k - a_0)/l, so the diagonal of dW has independent entries of
variance 2 sigma^2/l^2, dM_ii = dW_ii - tr(dW)/2, and

    cov(d omega) = 3 sigma^2 / (2 w^2 l^2) (I - J/4),  eigenvalues (1/4, 1, 1) x 3 sigma^2 / (2 w^2 l^2)

(J the all-ones matrix; the eigenvalue 1/4 along (1,1,1), i.e. along omega).
With sigma = res/sqrt(3) the error is res/(sqrt(2) w l) times a Gaussian of variances
(1/4, 1, 1), whose mean norm has the closed form sqrt(2/pi) (a + b^2 acos(a/b)/sqrt(b^2 - a^2))
for variances (a^2, b^2, b^2):

    mean ||omega_hat - omega|| = c res / (l |omega|),   c = (9 + 4 sqrt(3) pi)/(18 sqrt(pi)) = 0.96431.

Position error dr (random unit directions): rms ||d omega|| = sqrt(14)/4 |omega| dr / l.
Misalignment theta (random axes), specific force g along z::

    rms ||d omega|| = theta sqrt(12 g^2 + 4 g l w^2 + 2 l^2 w^4) / (4 l w),

i.e. sqrt(2)/4 |omega| theta without gravity (independent of l) and ~ sqrt(3)/2 g theta/(l w)
when gravity dominates.

The two rms forms are derived here from the readings, independently of the shortcut
the library uses (its column formula for dW and d omega_i = dM_ii sqrt(3)/(2 w)): each
triad's three readings with the head displaced by dr u_k, or with its sensing directions
rotated by theta about n_k (exact Rodrigues rotation), the least-squares fit of
``derivations/d2_least_squares.py`` with the nominal positions, the rotated-frame estimator
``rotated_estimator_expr`` itself, differentiated at zero error, and
E ||G u||^2 = tr(G G^T)/3 for independent random unit vectors u.

Every closed form above is asserted (``main`` raises AssertionError otherwise): the
covariance and its eigenvalues, c from the mean-norm formula and its five digits, and
the two rms forms from this route and from the library, by ``sp.simplify(a - b) == 0``,
with the two limits of the misalignment form.

Result: ``errbudget.analysis.symbolic.paper_constant_c``, ``paper_noise_covariance``,
``paper_position_rms``, ``paper_misalignment_rms``.
"""
import numpy as np
import sympy as sp

from errbudget.analysis.symbolic import (M_expr, W_expr, paper_constant_c, paper_misalignment_rms,
                                         paper_noise_covariance, paper_position_rms, rotated_estimator_expr, skew,
                                         vec3)

# the closed forms this script states (docstring) and asserts
sigma, w, l = sp.symbols("sigma w l", positive=True)
dr = sp.Symbol("dr", positive=True)
theta, g = sp.symbols("theta g", nonnegative=True)
COV = 3 * sigma**2 / (2 * w**2 * l**2) * (sp.eye(3) - sp.ones(3, 3) / 4)
C = (9 + 4 * sp.sqrt(3) * sp.pi) / (18 * sp.sqrt(sp.pi))
POSITION = sp.sqrt(14) / 4 * w * dr / l
MISALIGNMENT = theta * sp.sqrt(12 * g**2 + 4 * g * l * w**2 + 2 * l**2 * w**4) / (4 * l * w)
MISALIGNMENT_NO_GRAVITY = sp.sqrt(2) / 4 * w * theta
MISALIGNMENT_GRAVITY_LIMIT = sp.sqrt(3) / 2  # rms l w / (g theta) as g -> oo


def _same(a, b):
    """a == b exactly: sp.simplify(a - b) is 0 (elementwise for matrices)."""
    d = sp.simplify(a - b)
    return d == sp.zeros(*d.shape) if isinstance(d, sp.MatrixBase) else d == 0


def _rms_from_readings(kind):
    """rms ||d omega|| to first order, from the triads' readings (see the module docstring)."""
    eps = sp.Symbol("eps", real=True)
    e = sp.Matrix([1, 1, 1]) / sp.sqrt(3)
    om = w * e
    W = W_expr(om, sp.zeros(3, 1))
    s = sp.Matrix([0, 0, g])  # specific force at the origin (alpha = 0: the same at every head)
    heads = [sp.zeros(3, 1)] + [l * sp.eye(3)[:, k] for k in range(3)]
    Rb = sp.Matrix.vstack(sp.Matrix.hstack(*heads), sp.ones(1, 4))  # nominal positions
    U = [vec3(f"u{k}") for k in range(4)]  # random unit vectors: displacement directions or axes
    cols = []
    for k, r in enumerate(heads):
        if kind == "position":
            cols.append(s + W * (r + eps * dr * U[k]))
        else:
            K = skew(U[k])  # rotation by eps theta about the unit axis U[k] (Rodrigues)
            Rk = sp.eye(3) + sp.sin(eps * theta) * K + (1 - sp.cos(eps * theta)) * K * K
            cols.append(sp.Matrix([(Rk * sp.eye(3)[:, i]).dot(s + W * r) for i in range(3)]))
    Y = sp.Matrix.hstack(*cols)
    W_hat = (Y * Rb.T * (Rb * Rb.T).inv())[:, :3]
    est = rotated_estimator_expr(M_expr(W_hat), om)  # prior omega
    assert _same(est.subs(eps, 0), om)
    d_omega = est.diff(eps).subs(eps, 0)
    G = d_omega.jacobian([c for u in U for c in u])
    return sp.sqrt(sp.simplify((G * G.T).trace() / 3))


def main(verbose=True):
    # noise: the four triads' white noise, 12 independent components
    eta = [sp.Matrix(sp.symbols(f"n{k}_0:3", real=True)) for k in range(4)]
    dW = sp.Matrix.hstack(*[(eta[k + 1] - eta[0]) / l for k in range(3)])
    dM = M_expr(dW)
    dw = sp.Matrix([dM[i, i] * sp.sqrt(3) / (2 * w) for i in range(3)])
    G = dw.jacobian(sp.Matrix([c for v in eta for c in v]))
    cov = sp.simplify(sigma**2 * G * G.T)
    ref, (s2, w2, l2) = paper_noise_covariance()
    ref = ref.subs({s2: sigma, w2: w, l2: l})
    out = {"covariance": sp.simplify(cov - ref), "covariance_stated": sp.simplify(cov - COV)}
    ev = sp.simplify(cov * 2 * w**2 * l**2 / (3 * sigma**2)).eigenvals()
    out["covariance_eigenvalues"] = ev
    assert ev == {sp.Rational(1, 4): 1, sp.Integer(1): 2}, ev
    assert out["covariance"] == sp.zeros(3, 3) and out["covariance_stated"] == sp.zeros(3, 3)

    # c: the mean norm of N(0, diag(1/4, 1, 1)) over sqrt(2); closed form (a, b) = (1/2, 1) ...
    a, b = sp.Rational(1, 2), sp.Integer(1)
    c_formula = sp.sqrt(2 / sp.pi) * (a + b**2 * sp.acos(a / b) / sp.sqrt(b**2 - a**2)) / sp.sqrt(2)
    c = paper_constant_c()
    out["c"] = c
    out["c_formula_vs_stated"] = _same(c_formula, C)
    out["c_library_vs_stated"] = _same(c, C)
    assert out["c_formula_vs_stated"] and out["c_library_vs_stated"]
    assert round(float(C), 5) == 0.96431
    # ... and an independent route: E sqrt(z1^2/4 + rho^2), z1 standard normal and rho = |(z2, z3)|
    # (density rho exp(-rho^2/2)), by numerical quadrature over z1 and rho
    from scipy.integrate import dblquad

    value = dblquad(lambda rho, z: np.sqrt(z**2 / 4 + rho**2) * np.exp(-z**2 / 2) / np.sqrt(2 * np.pi)
                    * rho * np.exp(-rho**2 / 2), -np.inf, np.inf, 0, np.inf, epsabs=1e-13, epsrel=1e-13)[0]
    out["c_numeric_vs_closed"] = abs(value / float(sp.sqrt(2)) - float(C))

    # position and misalignment: from the readings, and the library's closed forms
    pos, (sdr, sw, sl) = paper_position_rms()
    out["position_rms"] = pos.subs({sdr: dr, sw: w, sl: l})
    out["position_rms_readings"] = _rms_from_readings("position")
    mis, (sth, sw, sl, sg) = paper_misalignment_rms()
    out["misalignment_rms"] = mis.subs({sth: theta, sw: w, sl: l, sg: g})
    out["misalignment_rms_readings"] = _rms_from_readings("misalignment")
    out["position_library_vs_stated"] = _same(out["position_rms"], POSITION)
    out["position_readings_vs_stated"] = _same(out["position_rms_readings"], POSITION)
    out["misalignment_library_vs_stated"] = _same(out["misalignment_rms"], MISALIGNMENT)
    out["misalignment_readings_vs_stated"] = _same(out["misalignment_rms_readings"], MISALIGNMENT)
    out["misalignment_no_gravity"] = _same(MISALIGNMENT.subs(g, 0), MISALIGNMENT_NO_GRAVITY)
    out["misalignment_gravity_limit"] = _same(sp.limit(MISALIGNMENT * l * w / (g * theta), g, sp.oo),
                                              MISALIGNMENT_GRAVITY_LIMIT)
    for k in ("position_library_vs_stated", "position_readings_vs_stated", "misalignment_library_vs_stated",
              "misalignment_readings_vs_stated", "misalignment_no_gravity", "misalignment_gravity_limit"):
        assert out[k], k
    if verbose:
        print("cov - 3 sigma^2/(2 w^2 l^2) (I - J/4) =", list(out["covariance_stated"]),
              "; eigenvalues / (3 sigma^2/(2 w^2 l^2)):", ev)
        print("c =", c, "=", float(c), "; numeric integral differs by", out["c_numeric_vs_closed"])
        print("rms position term:", out["position_rms"], "; from the readings:", out["position_rms_readings"])
        print("rms misalignment term:", out["misalignment_rms"], "; from the readings:",
              out["misalignment_rms_readings"])
        print("  without gravity:", MISALIGNMENT.subs(g, 0), "; g -> oo: rms l w/(g theta) ->",
              MISALIGNMENT_GRAVITY_LIMIT)
    return out


if __name__ == "__main__":
    main()
