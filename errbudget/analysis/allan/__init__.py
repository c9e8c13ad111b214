"""Overlapping Allan deviation of rate series, whole or streamed, with confidence intervals.

Laid out as allantools is, one module per concern:

- :mod:`~errbudget.analysis.allan.deviation`: :func:`oadev` of a whole series (also in
  allantools' call form, ``oadev(data, rate=..., data_type=..., taus=...)``, returning
  allantools' ``(taus, dev, err, n)``) and the averaging factors
  (:func:`averaging_factors`, as allantools' ``tau_generator``);
- :mod:`~errbudget.analysis.allan.confidence`: the curve (:class:`AllanDeviation`), its
  equivalent degrees of freedom (:func:`edf_greenhall`, :func:`edf_simple`,
  :func:`edf_satterthwaite`) and chi-squared confidence intervals;
- :mod:`~errbudget.analysis.allan.streaming`: :class:`StreamingAllan`, the same figures
  from a run given chunk by chunk in bounded memory;
- :mod:`~errbudget.analysis.allan.core`: what the three share (the power-of-two scaling
  that keeps series near the float range exact, the compiled sums, the checks).

The paper's *total* Allan deviation (its Fig. 3a) is
``sigma = sqrt(sigma_x^2 + sigma_y^2 + sigma_z^2)`` (:attr:`AllanDeviation.total`).
Every name is importable from here, as before the split.
"""
from .confidence import EDF_METHOD, ONE_SIGMA, TOTAL_EDF, TOTAL_EDFS, AllanDeviation, edf_greenhall, edf_satterthwaite, \
    edf_simple
from .deviation import COVARIANCE_MAX_COMPONENTS, averaging_factors, oadev
from .streaming import StreamingAllan

__all__ = ["COVARIANCE_MAX_COMPONENTS", "EDF_METHOD", "ONE_SIGMA", "TOTAL_EDF", "TOTAL_EDFS", "AllanDeviation",
           "StreamingAllan", "averaging_factors", "edf_greenhall", "edf_satterthwaite", "edf_simple", "oadev"]
