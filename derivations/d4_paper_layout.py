"""(d) Closed forms for the paper's layout: the noise constant c, position error, misalignment.

Paper layout (heads at 0 and l e_k), omega = w (1,1,1)/sqrt(3), alpha = 0, rotated-frame
estimator with prior omega, so Q = I and d omega_i = dM_ii sqrt(3)/(2 w).

Noise. Column k of W is (a_k - a_0)/l, so the diagonal of dW has independent entries of
variance 2 sigma^2/l^2, dM_ii = dW_ii - tr(dW)/2, and

    cov(d omega) = 3 sigma^2 / (2 w^2 l^2) (I - J/4),  eigenvalues (1/4, 1, 1) x sigma^2 ... .

With sigma = res/sqrt(3) the error is res/(sqrt(2) w l) times a Gaussian of variances
(1/4, 1, 1), whose mean norm has the closed form sqrt(2/pi) (a + b^2 acos(a/b)/sqrt(b^2 - a^2))
for variances (a^2, b^2, b^2):

    mean ||omega_hat - omega|| = c res / (l |omega|),   c = (9 + 4 sqrt(3) pi)/(18 sqrt(pi)) = 0.96431.

Position error dr (random unit directions): rms ||d omega|| = sqrt(14)/4 |omega| dr / l.
Misalignment theta (random axes), specific force g along z:
    rms ||d omega|| = theta sqrt(12 g^2 + 4 g l w^2 + 2 l^2 w^4) / (4 l w),
i.e. sqrt(2)/4 |omega| theta without gravity (independent of l) and ~ sqrt(3)/2 g theta/(l w)
when gravity dominates.

Result: ``errbudget.analysis.symbolic.paper_constant_c``, ``paper_noise_covariance``,
``paper_position_rms``, ``paper_misalignment_rms``.
"""
import numpy as np
import sympy as sp

from errbudget.analysis.symbolic import (M_expr, paper_constant_c, paper_misalignment_rms, paper_noise_covariance,
                                paper_position_rms)


def main(verbose=True):
    sigma, w, l = sp.symbols("sigma w l", positive=True)
    # noise: the four triads' white noise, 12 independent components
    eta = [sp.Matrix(sp.symbols(f"n{k}_0:3", real=True)) for k in range(4)]
    dW = sp.Matrix.hstack(*[(eta[k + 1] - eta[0]) / l for k in range(3)])
    dM = M_expr(dW)
    dw = sp.Matrix([dM[i, i] * sp.sqrt(3) / (2 * w) for i in range(3)])
    G = dw.jacobian(sp.Matrix([c for v in eta for c in v]))
    cov = sp.simplify(sigma**2 * G * G.T)
    ref, (s2, w2, l2) = paper_noise_covariance()
    out = {"covariance": sp.simplify(cov - ref.subs({s2: sigma, w2: w, l2: l}))}
    # the mean norm of N(0, diag(1/4, 1, 1)), by integration in spherical coordinates
    # E sqrt(z1^2/4 + z2^2 + z3^2), z standard normal, by numerical quadrature over z1 and
    # rho = |(z2, z3)| (density rho exp(-rho^2/2)): an independent route to the closed form
    from scipy.integrate import dblquad

    value = dblquad(lambda rho, z: np.sqrt(z**2 / 4 + rho**2) * np.exp(-z**2 / 2) / np.sqrt(2 * np.pi)
                    * rho * np.exp(-rho**2 / 2), -np.inf, np.inf, 0, np.inf, epsabs=1e-13, epsrel=1e-13)[0]
    c = paper_constant_c()
    out["c_numeric_vs_closed"] = abs(value / float(sp.sqrt(2)) - float(c))
    out["c"] = c
    out["position_rms"] = paper_position_rms()[0]
    out["misalignment_rms"] = paper_misalignment_rms()[0]
    if verbose:
        print("cov - 3 sigma^2/(2 w^2 l^2) (I - J/4) =", list(out["covariance"]))
        print("c =", c, "=", float(c), "; numeric integral differs by", out["c_numeric_vs_closed"])
        print("rms position term:", out["position_rms"])
        print("rms misalignment term:", out["misalignment_rms"])
    return out


if __name__ == "__main__":
    main()
