"""TOML text of a configuration: its values as written, and whole documents (:func:`toml_document`).

The writer of the configuration's own value types (strings, booleans, integers, floats,
lists and inline tables of them) in the layout :func:`errbudget.config.load_config`
reads: optional leading ``#`` comment lines, then one ``[section]`` table after another,
separated by a blank line. Floats are written with :func:`repr` (the shortest text that
reads back to the same float) unless a format is given; the text reads back
(:mod:`tomllib`) to the same document, which tests/test_homes.py checks.
"""
from __future__ import annotations

import json
import math
import re
from ..errors import InputError, InputTypeError

__all__ = ["toml_document", "toml_value"]

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def toml_value(value, float_format=None):
    """A TOML value as written: ``"25 ug/sqrt(Hz)"``, ``5.9e-07``, ``{ size = "15 ug", tau_min = "1 s" }``.

    Parameters
    ----------
    value : str, bool, int, float, list, tuple or dict
        A dict is written as an inline table, a list or tuple as an array.
    float_format : str, optional
        A :func:`format` spec for the floats (``'.12g'``; it may write a float as an
        integer literal, ``1``, which the configuration's number keys read the same);
        default :func:`repr`, which reads back to the same float.

    Returns
    -------
    str
    """
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(v, float_format)}" for k, v in value.items()) + " }"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v, float_format) for v in value) + "]"
    if float_format is not None and isinstance(value, float) and math.isfinite(value):
        return format(value, float_format)
    return repr(value)


def _key(key):
    """A key as written: bare where TOML allows it, else quoted."""
    if not isinstance(key, str):
        raise InputTypeError("key", f"expected a str, got {type(key).__name__} {key!r:.60}")
    return key if _BARE_KEY.match(key) else json.dumps(key, ensure_ascii=False)


def toml_document(tables, comments=(), float_format=None):
    """The TOML text of a configuration document: comment lines, then its tables.

    Parameters
    ----------
    tables : dict
        Section name -> dict of key -> value (:func:`toml_value`'s types), written in
        order, ``[section]`` and one ``key = value`` line a key, a blank line between
        tables.
    comments : sequence of str
        Lines written first, each as ``# <line>`` (a line with a line break in it is
        refused).
    float_format : str, optional
        As for :func:`toml_value`.

    Returns
    -------
    str
        Ending in a newline.

    Raises
    ------
    TypeError
        ``tables`` or one of its tables not a dict, or a key not a str.
    ValueError
        A comment line holding a line break.
    """
    if not isinstance(tables, dict):
        raise InputTypeError("tables", f"expected a dict of tables, got {type(tables).__name__}")
    lines = []
    for c in comments:
        if "\n" in c or "\r" in c:
            raise InputError("comments", f"a line holds a line break: {c!r:.60}")
        lines.append("# " + c)
    for i, (name, table) in enumerate(tables.items()):
        if not isinstance(table, dict):
            raise InputTypeError("tables", f"[{name}] is a {type(table).__name__}, not a table")
        if i:
            lines.append("")
        lines.append(f"[{_key(name)}]")
        lines += [f"{_key(k)} = {toml_value(v, float_format)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"
