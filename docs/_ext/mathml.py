"""Math as MathML, converted when the pages are built (latex2mathml): no MathJax, nothing fetched when a page is read.

Browsers render MathML natively (Chromium since 109, Firefox, Safari). Registered as the HTML math
renderer ``'mathml'`` (``html_math_renderer = "mathml"`` in ``conf.py``).
"""
from docutils import nodes
from latex2mathml.converter import convert


def _visit_inline(self, node):
    self.body.append(convert(node.astext()))
    raise nodes.SkipNode


def _visit_block(self, node):
    for part in (p for p in node.astext().split("\n\n") if p.strip()):
        self.body.append(f'<div class="math">{convert(part, display="block")}</div>\n')
    raise nodes.SkipNode


def setup(app):
    app.add_html_math_renderer("mathml", (_visit_inline, None), (_visit_block, None))
    return {"parallel_read_safe": True, "parallel_write_safe": True}
