"""
Designing a geometry and checking it by Monte Carlo
===================================================

Six triads in a sphere of radius 0.1 m, white noise 1e-4 m/s^2 per component and sample: which
placement measures omega best? :func:`errbudget.analysis.design.optimize` solves a convex
relaxation (cvxpy) of the Cramer-Rao bound over candidate positions, then rounds and refines.
The design is then checked against the bound by a Monte Carlo of the paper's estimator.
"""
import numpy as np

import errbudget as eb
from errbudget.analysis import design

d = design.optimize(6, ("sphere", 0.1), "A", sigma=1e-4, n_candidates=300, roundings=30, seed=0)
print(d.array)
print("positions (m):")
print(np.round(d.array.sensor_positions, 4))

# %%
# The optimum against the standard layouts of the same sphere, by the bound averaged over
# spread directions of omega at 1 rad/s:
for row in design.compare_layouts(d, sigma=1e-4, w=1.0):
    print(f"{row.name:<24} {row.n_sensors:>2} heads  bound {row.rms_bound_rad_s:.3e} rad/s  gain {row.gain:.3f}")

# %%
# Monte Carlo check
# -----------------
# 4000 members at omega = (1,1,1)/sqrt(3) rad/s: the paper's estimator on the design against
# its Cramer-Rao bound and its linearised budget.
omega = np.ones(3) / np.sqrt(3)
errors = eb.SensorErrors(noise=1e-4)
ens = eb.ensemble(d.array, omega, errors, 4000, seed=1)
crb = eb.crb(d.array, omega, np.full(d.array.n_elements, 1e-4))
lin = eb.budget(d.array, omega, errors).total_rms
mc = float(np.sqrt(np.mean(np.sum(ens.error**2, axis=1))))
print(f"Cramer-Rao bound {crb.rms_omega:.4e}, linearised {lin:.4e}, Monte Carlo {mc:.4e} rad/s "
      f"(standard error {mc / np.sqrt(2 * 4000):.1e})")
print(f"efficiency tr(CRB)/tr(cov): {crb.rms_omega**2 / mc**2:.3f}")
