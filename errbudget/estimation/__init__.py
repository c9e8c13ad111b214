"""From readings or W to omega: the estimator protocol and registry, the estimators, the priors.

Imports only from :mod:`errbudget.model`.
"""

__all__ = []  # the modules of the layer are its public names
