"""Analysis: the simulation loop, ensembles, sensitivities, SymPy and CasADi, budgets, Allan
deviations and stability figures, the Cramer-Rao bound and geometry design.

Imports only from :mod:`errbudget.model` and :mod:`errbudget.estimation`.
"""

__all__ = []  # the modules of the layer are its public names
