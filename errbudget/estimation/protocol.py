"""One protocol for every estimator of omega: the interface and the registry under one name.

The interface is :mod:`errbudget.estimation.base` (:class:`Estimator`, :class:`EstimatorRun`, the declared
:class:`Capabilities`); the registry is :mod:`errbudget.estimation.registry` (:data:`ESTIMATORS`,
:data:`METHODS`, :func:`get_estimator`); each record lives beside its kernel
(:class:`WEstimator` in :mod:`.w_estimators`, :class:`MLEstimator` in :mod:`.ml`,
:class:`FusedEstimator` and :class:`IntegrateEstimator` in :mod:`.filters`,
:class:`HybridEstimator` in :mod:`.hybrid`). This module re-exports them, so that
``errbudget.estimation.protocol.<name>`` keeps working; nothing in the package imports
it, and it imports the records only when one of their names is read (the command line
reads :data:`METHODS` without loading numpy).
"""
from __future__ import annotations

from .base import CAPABILITIES, Capabilities, Estimator, EstimatorRun

__all__ = ["CAPABILITIES", "Capabilities", "ESTIMATORS", "Estimator", "EstimatorRun", "FusedEstimator",
           "HybridEstimator", "IntegrateEstimator", "MLEstimator", "METHODS", "MAX_ITERS", "TURN_ON_BIAS_MAX",
           "WEstimator", "W_METHODS", "get_estimator"]

#: where each re-exported name lives (read on first use)
_HOMES = {"ESTIMATORS": "registry", "METHODS": "registry", "W_METHODS": "registry", "get_estimator": "registry",
          "WEstimator": "w_estimators", "MLEstimator": "ml", "MAX_ITERS": "ml", "FusedEstimator": "filters",
          "IntegrateEstimator": "filters", "HybridEstimator": "hybrid", "TURN_ON_BIAS_MAX": "hybrid"}


def __getattr__(name):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    if home == "registry":
        from . import registry as module
    elif home == "w_estimators":
        from . import w_estimators as module
    elif home == "ml":
        from . import ml as module
    elif home == "filters":
        from . import filters as module
    else:
        from . import hybrid as module
    return getattr(module, name)


def __dir__():
    return sorted(set(globals()) | set(_HOMES))
