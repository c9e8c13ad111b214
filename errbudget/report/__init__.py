"""Every table and figure, rendered from results, and the provenance of every generated file.

Imports only from the layers below (model, estimation, analysis, experiments).
"""

__all__ = []  # the modules of the layer are its public names
