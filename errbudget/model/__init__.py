"""What the sensors read: kinematics, arrays, motions, the error sources and the reading model.

The lowest layer: it imports nothing of errbudget but ``errbudget._validate``.
"""

__all__ = []  # the modules of the layer are its public names
