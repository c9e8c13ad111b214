"""A sphinx-gallery image scraper for the matplotlib Figures that errbudget returns.

errbudget's figure functions (``report.assessment.estimators_figure``, ``report.datasheet.allan_figure``,
...) build :class:`matplotlib.figure.Figure` objects without pyplot, so that the library leaves the
user's backend alone; sphinx-gallery's own scraper sees only pyplot's figures. This one saves every
Figure that a code block left in the example's variables, that no earlier block showed and that
pyplot does not manage.
Named in ``sphinx_gallery_conf["image_scrapers"]`` as ``"figure_scraper"``, before ``"matplotlib"``.
"""
from matplotlib.figure import Figure


def _figures(value):
    if isinstance(value, Figure):
        yield value
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _figures(v)


def scraper(block, block_vars, gallery_conf, **kwargs):
    """Save the new Figures of a block; return their reST."""
    from sphinx_gallery.scrapers import figure_rst

    shown = gallery_conf.setdefault("_errbudget_shown_figures", set())
    paths = []
    for value in list(block_vars["example_globals"].values()):
        for fig in _figures(value):
            if id(fig) in shown:
                continue
            shown.add(id(fig))
            if getattr(fig.canvas, "manager", None) is not None:
                continue  # a pyplot figure: sphinx-gallery's own scraper (after this one) saves it
            path = next(block_vars["image_path_iterator"])
            fig.savefig(path, dpi=100)
            paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])


def _get_sg_image_scraper():
    return scraper
