"""The docstrings' plain-text formulas (``|omega|``) read as themselves in reST: their ``|`` escaped.

errbudget's docstrings write formulas as plain text, where ``|omega|`` would be a reST
substitution reference. This extension escapes ``|`` in every docstring (the
``autodoc-process-docstring`` event), outside inline literals, literal blocks and tables.
"""


def plain_pipes(text):
    """``|`` of the plain-text formulas of the docstrings (``|omega|``) escaped for reST, outside inline literals,
    literal blocks and tables (lines that start with ``|`` or ``+``)."""
    import re

    out, literal, indent = [], False, 0
    for line in text:
        stripped = line.lstrip()
        ind = len(line) - len(stripped)
        if literal and stripped and ind <= indent:
            literal = False
        if literal or stripped.startswith(("|", "+")) or "|" not in line:
            out.append(line)
        else:
            parts = re.split(r"(``.*?``)", line)
            out.append("".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts))
        if stripped.endswith("::") and not literal:
            literal, indent = True, ind
    return out


def _escape_docstring(app, what, name, obj, options, lines):
    lines[:] = plain_pipes(lines)


def setup(app):
    app.connect("autodoc-process-docstring", _escape_docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
