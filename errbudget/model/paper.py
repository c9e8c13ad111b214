"""The seed paper's numbers, in one place.

Shettell & Dumke, "Emulating an Atomic Gyroscope with Multiple Accelerometers": the paper's
sensors (the inputs of its runs) and the figures it states (the targets the reproduction in
:mod:`errbudget.experiments.paper`, :mod:`errbudget.experiments.resolution` and
:mod:`errbudget.experiments.scaling` is compared with). Nothing here is computed from a run;
each number is the paper's, with where it says it.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ATOMIC_GYRO_DRIFTS_PER_DAY", "ATOMIC_GYRO_LIMIT_PER_DAY", "ATOMIC_GYRO_RECORDS", "PAPER_DRIFT_PER_DAY",
           "PAPER_FIG3A", "PAPER_FIG3_CAPTION_DRIFT", "PAPER_FIG4", "PAPER_RANDOM_DIRECTIONS_FACTOR", "PAPER_RATES",
           "PAPER_RESOLUTION", "PAPER_SIGMA", "PAPER_SINGLE_SHOT", "PAPER_SOURCE_ONLY_DRIFTS"]

# ------------------------------------------------------------------- the sensors
#: single-shot norm resolution of the paper's sensors, m/s^2
PAPER_RESOLUTION = 7.6e-5
#: the paper's white noise per element and sample, m/s^2: the resolution over sqrt(3), the same sigma on each
#: component of a three-axis sensor (its Sec. "Long-term stability";
#: :func:`errbudget.model.sources.noise_from_resolution`)
PAPER_SIGMA = PAPER_RESOLUTION / np.sqrt(3.0)
#: the paper's bias drift rate, m/s^2/day
PAPER_DRIFT_PER_DAY = 5.9e-7
#: the drift rate in the caption of the paper's Fig. 3, m/s^2/day (its text and our runs: 5.9e-7)
PAPER_FIG3_CAPTION_DRIFT = 6e-7

# ------------------------------------------------------------------- its runs and figures
#: the rates |omega| of the paper's Fig. 3a and of its scaling rows, rad/s
PAPER_RATES = (0.05, 0.5, 5.0)
#: what the paper states about its Fig. 3a: the bias limits the accuracy after about
#: ``tau_bias_limit_s`` whatever w; at ``w = drift_w_rad_s``, ``l = drift_l_m`` the drift is about
#: ``drift_per_day`` (rad/s/day); ``drift_ratio_per_decade_of_w`` times w gives that many times less drift
PAPER_FIG3A = {"tau_bias_limit_s": 3e4, "drift_per_day": 1.2e-7, "drift_w_rad_s": 5.0, "drift_l_m": 1.0,
               "drift_ratio_per_decade_of_w": 10.0}
#: the paper's improvement of random drift directions on its worst case, "on average"
PAPER_RANDOM_DIRECTIONS_FACTOR = float(np.sqrt(2.0))
#: drifts of omega_hat (rad/s/day) the paper's LaTeX source states only in a paragraph commented out
#: before the published one (which keeps 1.2e-7 at w = 5 rad/s, l = 1 m alone): (w rad/s, l m, drift)
PAPER_SOURCE_ONLY_DRIFTS = ((5.0, 2.0, 4.3e-8), (1.0, 2.0, 2.9e-7), (1.0, 1.0, 4.3e-7))
#: single-shot resolutions the paper quotes (Sec. "Resolution analysis", its Fig. 4a): the AAA's
#: ~1e-5 rad/s "even for very large arrays with l = 2.0 m", the atomic gyroscopes' 1e-9 to 1e-8 rad/s
PAPER_SINGLE_SHOT = {"aaa_rad_s": 1e-5, "aaa_l_m": 2.0, "atomic_rad_s": (1e-9, 1e-8)}
#: what the paper states about its Fig. 4b and 4c: at ``l = l_m`` the thresholds of delta_r (m)
#: and theta (rad) lie in ``threshold_range``
PAPER_FIG4 = {"l_m": 1.0, "threshold_range": (1e-5, 1e-4)}

# ------------------------------------------------------------------- atomic gyroscopes (its introduction)
#: bias drifts of atomic gyroscopes, rad/s/day (paper, introduction: 1e-5 to 1e-9)
ATOMIC_GYRO_DRIFTS_PER_DAY = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
#: hypothesised stability limit of atomic gyroscopes, rad/s/day (paper, introduction)
ATOMIC_GYRO_LIMIT_PER_DAY = 7e-8
#: the gyroscopes that surpassed that limit (paper, introduction, its Refs. dutta2016continuous and
#: savoie2018interleaved), with the figures those references report (not stated in the paper)
ATOMIC_GYRO_RECORDS = (("Dutta et al. 2016", "1 nrad/s after 1e4 s"), ("Savoie et al. 2018", "3e-10 rad/s"))
