"""Sphinx configuration of errbudget's documentation (``make docs``: ``docs/_build/html``, warnings as errors).

Generated at build time, so that the pages cannot drift from the code:

- the API reference (autosummary over every module, numpydoc docstrings);
- one page per command of the CLI (sphinx-click, from :data:`errbudget.cli.main`);
- the page of every configuration key with its unit and default (:func:`errbudget.config.config_keys`);
- the tutorials (``docs/tutorials``) and the derivations (``derivations/``), executed by sphinx-gallery:
  their printed numbers and figures are what the code produces at this commit.

numpydoc's Python warnings (a docstring section it does not know) are Sphinx warnings here
(``docs/_ext/python_warnings.py``), so that ``-W`` makes them errors too.

Nothing is fetched: intersphinx reads the inventories stored in ``docs/_inventories`` (made by
``docs/_inventories/make_inventories.py`` from a table of the objects these pages link to).
"""
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE / "_ext"))

import errbudget  # noqa: E402

project = "errbudget"
author = "the errbudget developers"
copyright = "2026, the errbudget developers"
version = release = errbudget.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_click",
    "sphinx_gallery.gen_gallery",
    "mathml",
    "plain_pipes",
    "python_warnings",  # numpydoc's Python warnings (an unknown section) as Sphinx's: -W makes them errors
]
# a name a module re-exports (its __all__ lists it) is documented there as well as in its defining module:
# viewcode's back-links from the defining module's source to such a copy point at the wrong page, so none is made
viewcode_follow_imported_members = False
html_math_renderer = "mathml"  # MathML made at build time (docs/_ext/mathml.py): no MathJax from a CDN

templates_path = ["_templates"]
exclude_patterns = ["_build", "_inventories", "Thumbs.db", ".DS_Store", "sg_execution_times.rst"]  # its DataTables come from a CDN
root_doc = "index"
# the plain-text formulas of the derivations' and tutorials' text (``|omega|``) read as themselves
rst_prolog = "\n".join(f".. |{v}| replace:: \\|{v}\\|" for v in ("omega", "phi", "u", "w", "r", "v", "d")) + "\n"
html_theme = "pydata_sphinx_theme"
html_title = f"errbudget {version}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2, "secondary_sidebar_items": ["page-toc"]}
html_context = {"default_mode": "light"}
html_static_path = ["_static"]
html_css_files = ["errbudget.css"]  # code and titles wrap, display math centred (see the file)
html_show_sourcelink = False

autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()

# intersphinx: stored inventories, never fetched
_INV = HERE / "_inventories"
intersphinx_mapping = {
    "python": ("https://docs.python.org/3/", str(_INV / "python.inv")),
    "numpy": ("https://numpy.org/doc/stable/", str(_INV / "numpy.inv")),
    "scipy": ("https://docs.scipy.org/doc/scipy/", str(_INV / "scipy.inv")),
    "xarray": ("https://docs.xarray.dev/en/stable/", str(_INV / "xarray.inv")),
    "dask": ("https://distributed.dask.org/en/stable/", str(_INV / "dask.inv")),
}
intersphinx_timeout = 1

# the executed examples
os.environ.setdefault("MPLBACKEND", "Agg")
sphinx_gallery_conf = {
    "examples_dirs": ["tutorials", str(ROOT / "derivations")],
    "gallery_dirs": ["generated/tutorials", "generated/derivations"],
    "filename_pattern": r".*\.py$",
    "ignore_pattern": r"__init__\.py",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "show_memory": False,
    "min_reported_time": 0,
    "capture_repr": ("_repr_html_", "__repr__"),
    "matplotlib_animations": False,
    "image_scrapers": ("figure_scraper", "matplotlib"),
    "reset_modules": ("matplotlib",),
    "write_computation_times": False,  # its page loads DataTables from a CDN
}


def _generated_pages(app):
    """The pages made from the code: one per CLI command, and the configuration keys."""
    import _generate

    _generate.cli_pages(HERE / "generated" / "cli")
    _generate.config_page(HERE / "generated" / "config.rst")
    _generate.sources_table(HERE / "generated" / "sources_table.inc")


def setup(app):
    app.connect("builder-inited", _generated_pages)
