"""HTML rendering of reports: Jinja2 templates shipped in the package, figures embedded.

Every page is one self-contained file: no script, no stylesheet or font fetched, no
external URL; figures are embedded as ``data:`` URIs (:func:`png_data_uri`) or inline
SVG (:func:`svg_inline`). Pages extend ``base.html`` (``errbudget/report/templates``),
which has

- the blocks ``title`` (the ``<title>``), ``style`` (extra CSS, empty by default) and
  ``content`` (the page's body; ``base.html`` renders no heading, so a page's content
  starts with its own ``<h1>``);
- a footer with the provenance lines of the context variable ``prov``
  (:class:`errbudget.report.provenance.Provenance`, ``prov.lines()``);
- CSS classes ``num`` (right-aligned numbers in tables), ``warning`` (a warning box),
  ``note`` (small print), and ``figure``/``figcaption`` styles; a print layout.

:func:`write_html` writes a page atomically with the provenance as an HTML comment on
its first line (the same comment as a Markdown file's first line), and no date: the
same code and inputs give the same bytes.

Filters of :func:`environment`:

``sig(x, digits=4)``
    A number with ``digits`` significant digits: fixed notation when its rounded
    decimal exponent lies in [-3, 3] (``0.001234``, ``10.03``, ``1.000``, ``9999``),
    else exponent form ``7.215e-05``; trailing zeros are kept so that the precision
    shown is always ``digits``. Python integers (not bool) with fewer than 5 digits are
    shown as they are (``25``). None and NaN give ``–`` (en dash), +-inf ``∞``/``−∞``.
``pct(x, digits=3)``
    A fraction as a percentage with ``digits`` significant digits, ``0.05 -> '5 %'``;
    None and NaN give ``–``.
``md(text)``
    A string from the user (a path, a name, the command line) as inert Markdown text
    (:func:`markdown_text`), for the Markdown templates (``report.md``). The HTML
    templates need no filter: Jinja2's autoescape escapes every value in text and in
    attributes (templates whose name ends in ``.html``).
"""
from __future__ import annotations

import base64
import io
import math
import re
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError, InputTypeError
from .._io import atomic_write
from .provenance import Provenance

__all__ = ["PAGE_DPI", "environment", "markdown_text", "pct", "png_bytes", "png_data_uri", "png_pixels", "png_uri",
           "render", "sig", "svg_inline", "write_html"]

DASH = "\u2013"


def _number(x, name):
    """``x`` as a float (None stays None); a TypeError naming ``name`` for anything else."""
    if x is None:
        return None
    if isinstance(x, (bool, np.bool_, str, bytes)):
        raise InputTypeError(name, f"expected a number or None, got {type(x).__name__} {x!r:.40}")
    if isinstance(x, np.ndarray) and x.shape == ():
        x = x.item()
    try:
        return float(x)
    except (TypeError, ValueError):
        raise InputTypeError(name, f"expected a number or None, got {type(x).__name__} {x!r:.40}") from None


def sig(x, digits=4):
    """A number as text with ``digits`` significant digits (the ``sig`` filter).

    Parameters
    ----------
    x : float, int or None
    digits : int
        Significant digits (>= 1).

    Returns
    -------
    str
        Fixed notation when the rounded decimal exponent is in [-3, 3], else
        ``d.ddde±XX``; ``–`` for None or NaN; ``∞``/``−∞``; small Python integers as
        they are.

    Examples
    --------
    >>> sig(7.2154e-05), sig(10.0312), sig(1.0), sig(0.00123456), sig(12346.0), sig(None), sig(25)
    ('7.215e-05', '10.03', '1.000', '0.001235', '1.235e+04', '–', '25')
    """
    if isinstance(digits, bool) or not isinstance(digits, (int, np.integer)) or digits < 1:
        raise InputError("digits", f"expected an integer >= 1, got {digits!r}")
    digits = int(digits)
    if isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)) and abs(int(x)) < 10**4:
        return str(int(x))
    v = _number(x, "x")
    if v is None or math.isnan(v):
        return DASH
    if math.isinf(v):
        return "\u221e" if v > 0 else "\u2212\u221e"
    if v == 0:
        return "0" if digits == 1 else "0." + "0" * (digits - 1)
    e_form = f"{v:.{digits - 1}e}"
    exp = int(e_form.split("e")[1])
    if -3 <= exp <= 3:
        return f"{v:.{max(0, digits - 1 - exp)}f}"
    return e_form


def pct(x, digits=3):
    """A fraction as a percentage (the ``pct`` filter): ``0.05 -> '5 %'``.

    Parameters
    ----------
    x : float or None
        The fraction (1 = 100 %).
    digits : int
        Significant digits (>= 1).

    Returns
    -------
    str

    Examples
    --------
    >>> pct(0.05), pct(0.12345), pct(None)
    ('5 %', '12.3 %', '–')
    """
    if isinstance(digits, bool) or not isinstance(digits, (int, np.integer)) or digits < 1:
        raise InputError("digits", f"expected an integer >= 1, got {digits!r}")
    v = _number(x, "x")
    if v is None or math.isnan(v):
        return DASH
    return f"{100 * v:.{int(digits)}g} %"


#: what :func:`markdown_text` backslash-escapes anywhere: the characters that open inline markup in CommonMark and
#: GitHub Flavoured Markdown (code spans, emphasis, links and images, raw HTML and autolinks, entities, table cells,
#: strikethrough, math) and those of GFM's autolinks and mentions (``http:``, ``x@y``, ``@user``)
_MD_ANYWHERE = frozenset("\\`*_[]<>&|~$:@")
#: a block marker where the text starts a line: a heading, list item, setext underline, or an ordered list item
_MD_LINE_START = re.compile(r"^(\s*)(?:([#+=-])|(\d{1,9})([.)])(?=\s|$))")
#: GFM's www autolinks
_MD_WWW = re.compile(r"(?i)(?<![\w.])(www)\.")
_MD_HIDDEN = ("Cc", "Cf", "Zl", "Zp")


def markdown_text(text):
    r"""A string as Markdown text that renders as itself and holds no markup (the ``md`` filter).

    For the strings of the Markdown report that come from the user or the configuration
    (paths, names, the command line). A backslash (CommonMark allows one before any ASCII
    punctuation, and the character then stands for itself) is put before

    - each of ``\ ` * _ [ ] < > & | ~ $ : @``, anywhere: no code span, emphasis, link or
      image, raw HTML, ``<...>`` autolink, entity, table cell, strikethrough, math,
      ``http:``/``mailto:`` or e-mail autolink, nor mention can start;
    - the ``.`` of ``www.`` (GFM's ``www`` autolinks);
    - a ``#``, ``+``, ``-`` or ``=`` that starts the text, and the ``.`` or ``)`` of a
      ``1.``/``1)`` that starts it (no heading, list item or setext line where the text
      starts a line);

    and a line break or any other control or format character (Unicode categories Cc,
    Cf, Zl, Zp) is written visibly as ``\uXXXX`` (it could end a paragraph, a table row
    or a list item). Every other character is kept: numbers, ``.``, ``-``, ``'`` and
    ``"`` read as written. Not for code spans, where a backslash is literal.

    Parameters
    ----------
    text : str
        Converted with ``str`` first.

    Returns
    -------
    str

    Examples
    --------
    >>> print(markdown_text("[click](javascript:alert(1)) <b>x</b> a_b 1.5e-07"))
    \[click\](javascript\:alert(1)) \<b\>x\</b\> a\_b 1.5e-07
    >>> print(markdown_text("# www.example.org"))
    \# www\.example.org
    """
    import unicodedata

    out = []
    for c in str(text):
        if c in _MD_ANYWHERE:
            out.append("\\" + c)
        elif unicodedata.category(c) in _MD_HIDDEN:
            out.append(f"\\\\u{ord(c):04x}")  # an escaped backslash: shown as \u000a
        else:
            out.append(c)
    s = _MD_WWW.sub(r"\1\\.", "".join(out))

    def start(m):
        return m.group(1) + ("\\" + m.group(2) if m.group(2) else m.group(3) + "\\" + m.group(4))

    return _MD_LINE_START.sub(start, s, count=1)


@lru_cache(maxsize=1)
def environment():
    """The Jinja2 environment of the package's templates (one, cached).

    Returns
    -------
    jinja2.Environment
        ``PackageLoader('errbudget', 'report/templates')``, HTML autoescaping,
        ``StrictUndefined`` (an undefined variable is an error, not an empty string),
        ``trim_blocks`` and ``lstrip_blocks``; the filters ``sig``, ``pct`` and ``md``
        (:func:`markdown_text`).
    """
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("errbudget", "report/templates"),
                             autoescape=jinja2.select_autoescape(["html"]), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters["sig"] = sig
    env.filters["pct"] = pct
    env.filters["md"] = markdown_text
    return env


def render(template, **context):
    """Render one of the package's templates.

    Parameters
    ----------
    template : str
        Its name (``'paper.html'``).
    **context
        The template's variables (pages extending ``base.html`` need ``prov``).

    Returns
    -------
    str
    """
    if not isinstance(template, str):
        raise InputTypeError("template", f"expected a template name (str), got {type(template).__name__}")
    return environment().get_template(template).render(**context)


def _figure(fig):
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise InputTypeError("fig", f"expected a matplotlib Figure, got {type(fig).__name__}")
    return fig


#: dots per inch of the figures on a page (a PNG drawn at another dpi is shown at this size: :func:`png_pixels`)
PAGE_DPI = 110


def png_bytes(fig, dpi=PAGE_DPI):
    """A figure as PNG bytes, without metadata (the same figure gives the same bytes).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int
        Dots per inch (the figure's size is in inches).

    Returns
    -------
    bytes
    """
    fig = _figure(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def png_data_uri(fig, dpi=PAGE_DPI):
    """A figure as a ``data:image/png;base64,...`` URI, for ``<img src=...>``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int

    Returns
    -------
    str
    """
    return png_uri(png_bytes(fig, dpi))


def png_uri(data):
    """A PNG's bytes as a ``data:image/png;base64,...`` URI, for ``<img src=...>``.

    Parameters
    ----------
    data : bytes
        A PNG file's content.

    Returns
    -------
    str
    """
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def png_pixels(data):
    """A PNG's width and height in pixels, from its header (the IHDR chunk).

    Parameters
    ----------
    data : bytes
        A PNG file's content.

    Returns
    -------
    tuple of int
        ``(width, height)``.
    """
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


_SVG_DROP = (re.compile(r"<metadata>.*?</metadata>\s*", re.S), re.compile(r'\s+xmlns(:xlink)?="[^"]*"'))


def svg_inline(fig):
    """A figure as an ``<svg ...>...</svg>`` element to embed in an HTML page.

    The XML declaration, the DOCTYPE, the ``<metadata>`` block and the ``xmlns``
    attributes are removed (an HTML parser puts ``<svg>`` in the SVG namespace and reads
    ``xlink:href`` itself), so the element names no URL; the ids are made with a fixed
    ``svg.hashsalt`` (the same figure gives the same text). Not a standalone SVG file.

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    str
    """
    import matplotlib

    fig = _figure(fig)
    buf = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": "errbudget"}):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None, "Type": None})
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    for pattern in _SVG_DROP:
        text = pattern.sub("", text)
    return text.strip()


def write_html(path, text, prov, overwrite=False):
    """Write an HTML page with the provenance as an HTML comment on its first line (atomically).

    Parameters
    ----------
    path : path-like
    text : str
        The page (``<!doctype html>...``, e.g. from :func:`render`).
    prov : errbudget.report.provenance.Provenance
    overwrite : bool
        Replace an existing file (else it is refused with a ValueError).

    Returns
    -------
    Path
    """
    if not isinstance(prov, Provenance):
        raise InputTypeError("prov", f"expected a Provenance, got {type(prov).__name__}")
    if not isinstance(text, str):
        raise InputTypeError("text", f"expected str, got {type(text).__name__}")
    path = Path(path)
    with atomic_write(path, "w", overwrite, "path") as fh:
        fh.write(prov.markdown_comment())
        fh.write(text)
    return path
