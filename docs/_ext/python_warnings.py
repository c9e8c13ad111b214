"""The Python warnings of the docstring parser (numpydoc) as Sphinx warnings, so that ``-W`` makes them errors.

numpydoc reports a docstring it cannot read whole (an unknown section such as ``Class
attributes``, a section twice) with :func:`warnings.warn`, not through Sphinx's logger:
``sphinx -W`` printed it and built the page without that section, exit code 0. This
extension routes the warnings whose origin is one of :data:`MODULES` to Sphinx's logger
(``python-warning`` type), where ``-W`` makes them errors and ``--keep-going`` lists them
all; every other Python warning (a tutorial's own, which sphinx-gallery shows) is left
as it was.
"""
import warnings
from pathlib import Path

#: the packages whose Python warnings are the build's own (their files' directory names)
MODULES = ("numpydoc",)


def _ours(filename):
    return any(m in Path(str(filename)).parts for m in MODULES)


def setup(app):
    from sphinx.util import logging

    logger = logging.getLogger(__name__)
    shown = warnings.showwarning

    def showwarning(message, category, filename, lineno, file=None, line=None):
        if _ours(filename):
            logger.warning("%s: %s", category.__name__, message, type="python-warning")
        else:
            shown(message, category, filename, lineno, file, line)

    for m in MODULES:  # every occurrence, not once per place
        warnings.filterwarnings("always", module=rf"{m}(\.|$)")
    warnings.showwarning = showwarning
    return {"parallel_read_safe": True, "parallel_write_safe": True}
