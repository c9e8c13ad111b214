"""
The estimators' efficiency against the Cramer-Rao bound
=======================================================

With white noise alone, no unbiased estimator of omega from one sample's readings does better
than the Cramer-Rao bound of the array (:func:`errbudget.crb`, after Skog, Nilsson, Händel and
Nehorai 2016). The efficiency of an estimator is ``tr(CRB)/tr(cov)``, with ``cov`` its
linearised covariance (:func:`errbudget.budget`); 1 is efficient. Computed here for the paper's
layout and a cube at |omega| = 1 rad/s along two directions; then the optimal free rotation of the
paper's estimator's frame (:func:`errbudget.analysis.frames.optimal_frame`), which changes how
the error is shared between directions: the worst direction's efficiency
``lambda_max(CRB)/lambda_max(cov)``.
"""
import numpy as np

import errbudget as eb
from errbudget.analysis.frames import optimal_frame

SIGMA = 7.6e-5 / np.sqrt(3)  # m/s^2: the paper's white noise per element and sample
arrays = {"paper (l = 1 m)": eb.Array.paper(1.0), "cube (R = 1 m)": eb.Array.cube(1.0)}
directions = {"(1,1,1)": (1.0, 1.0, 1.0), "(1,0.2,-0.5)": (1.0, 0.2, -0.5)}
estimators = ("rotated", "nullspace", "nullspace_trace", "naive")

print(f"{'array':<18}{'omega along':<15}" + "".join(f"{e:>17}" for e in estimators))
for aname, arr in arrays.items():
    sig = np.full(arr.n_elements, SIGMA)
    for dname, d in directions.items():
        omega = np.asarray(d) / np.linalg.norm(d)
        bound = np.trace(eb.crb(arr, omega, sig).covariance[:3, :3])
        effs = []
        for est in estimators:
            cov = eb.budget(arr, omega, eb.SensorErrors(noise=SIGMA), estimator=est).random_covariance
            effs.append(bound / np.trace(cov))
        print(f"{aname:<18}{dname:<15}" + "".join(f"{x:>17.4f}" for x in effs))

# %%
# The free rotation of the rotated frame
# --------------------------------------
# The paper's estimator is defined up to a rotation about its prior axis. For triads of equal
# noise the trace of its covariance is the same at every angle; the shares between directions
# are not.
for aname, arr in arrays.items():
    sig = np.full(arr.n_elements, SIGMA)
    for dname, d in directions.items():
        omega = np.asarray(d) / np.linalg.norm(d)
        bound = np.linalg.eigvalsh(eb.crb(arr, omega, sig).covariance[:3, :3])[-1]
        ch = optimal_frame(arr, omega, SIGMA, criterion="max")
        before = bound / np.linalg.eigvalsh(ch.cov_paper)[-1]
        after = bound / np.linalg.eigvalsh(ch.cov)[-1]
        print(f"{aname:<18}{dname:<15} worst-direction efficiency: paper's frame {before:.3f}, "
              f"optimal frame {after:.3f} (angle {np.degrees(ch.angle):+.1f} deg)")
