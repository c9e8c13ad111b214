"""The seed paper's experiments by name; results are data (``errbudget.report`` renders them).

Imports only from the layers below (model, estimation, analysis).
"""

__all__ = []  # the modules of the layer are its public names
