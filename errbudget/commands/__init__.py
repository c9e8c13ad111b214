"""The commands of the ``errbudget`` command line (:mod:`errbudget.cli`), one module per group."""
__all__ = []
