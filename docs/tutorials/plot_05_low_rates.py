"""
Low rotation rates: the fused and hybrid estimators
===================================================

The paper's estimator reads |omega| from the centripetal term ``|omega|^2 l``, so its error
grows as ``1/|omega|`` and it fails below about 0.03 rad/s on the paper's array. The array also measures
the angular acceleration; the ``'fused'`` extended Kalman filter combines both, and
``'hybrid'`` fuses the array with a classical gyroscope (here a tactical-grade Honeywell HG1700:
ARW 0.125 deg/sqrt(h), bias instability 1 deg/h). Shorter runs than the benchmarks
(``benchmarks/low_rate.py``, ``benchmarks/hybrid_allan.py``), so the numbers are noisier.
"""
import warnings

import numpy as np

import errbudget as eb
from errbudget.experiments.estimators import compare_estimators, hybrid_allan
from errbudget.report.assessment import estimators_figure, hybrid_figure

array, errors = eb.Array.paper(1.0), eb.SensorErrors.paper()
gyro = eb.Gyroscope.tactical()
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the paper's estimator is far outside its linear regime at low rates
    c = compare_estimators(array, eb.ConstantRotation.paper(0.01), errors,
                           ["rotated", "integrate", "fused", "hybrid"], rates=[1e-3, 1e-2, 0.1, 1.0],
                           runs=4, duration=1000.0, prior="self", gyroscope=gyro, seed=0)
print(f"{'|omega| (rad/s)':>16}" + "".join(f"{n:>12}" for n in c.estimators))
for k, w in enumerate(c.rates):
    print(f"{w:>16.3g}" + "".join(f"{c.mean_error[n][k]:>12.3e}" for n in c.estimators))
print("paper's estimator over the fused filter:", np.round(c.factor("fused", "rotated"), 1))
fig = estimators_figure(c)

# %%
# The hybrid's Allan deviation
# ----------------------------
# At 1 rad/s the array is better than the tactical gyroscope at every tau, and the hybrid
# follows the lower of the two.
h = hybrid_allan(array, eb.ConstantRotation.paper(1.0), errors, gyro, 4000.0, 0.25, seed=1)
print("hybrid / lower of the two, per octave tau:", np.round(h.ratio, 3))
fig2 = hybrid_figure(h)
