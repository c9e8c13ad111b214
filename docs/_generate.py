"""Pages of the documentation made from the code at build time (see ``conf.py``): they cannot drift from it."""
from pathlib import Path


def _write(path, text):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:  # unchanged pages keep their time stamp (no rebuild)
        path.write_text(text)


def cli_pages(out):
    """One page per command of ``errbudget`` (sphinx-click), and their index."""
    import errbudget.cli as cli
    from errbudget.cli import main

    names = sorted(main.commands)
    attr = {id(v): k for k, v in vars(cli).items()}  # the module attribute of each command object
    index = ["Command line", "============", "",
             "``errbudget`` is installed with the package (``pip install -e .``, or ``make paper``).",
             "Every command prints one ``Error:`` line and exits with code 2 on bad input;",
             "``--help`` shows the page below for each.", "", ".. toctree::", "   :maxdepth: 1", ""]
    index += [f"   {n}" for n in names]
    _write(Path(out) / "index.rst", "\n".join(index) + "\n")
    for n in names:
        title = f"errbudget {n}"
        page = [title, "=" * len(title), "", f".. click:: errbudget.cli:{attr[id(main.commands[n])]}",
                f"   :prog: errbudget {n}", "   :nested: full", ""]
        _write(Path(out) / f"{n}.rst", "\n".join(page))


def _cell(value):
    if value is None:
        return "–"
    if isinstance(value, str):
        return f'``"{value}"``'
    if isinstance(value, bool):
        return "``true``" if value else "``false``"
    return f"``{value!r}``"


def config_page(path):
    """Every configuration key with its unit and default (:func:`errbudget.config.config_keys`)."""
    from errbudget.config import config_keys

    rows = config_keys()
    lines = ["Configuration keys", "==================", "",
             "Every key of a configuration file (``errbudget simulate CONFIG.toml``, ``errbudget report``,",
             "``errbudget sweep``), generated from :data:`errbudget.config.CONFIG_KEYS` and the error sources'",
             "records (:data:`errbudget.model.sources.SOURCES`): the page is the code's. A plain number means",
             "the unit shown; a string with a unit of the same dimension is converted (``dt = \"10 ms\"``).",
             "A missing key takes its default (the paper's run); \"–\" means no default, or one set by another key.", ""]
    for sec in dict.fromkeys(r["section"] for r in rows):
        title = f"[{sec}]"
        lines += [title, "-" * len(title), "", ".. list-table::", "   :header-rows: 1", "   :widths: 18 14 16 52", "",
                  "   * - key", "     - unit", "     - default", "     - meaning"]
        for r in rows:
            if r["section"] != sec:
                continue
            doc = r["doc"].replace("*", "\\*").replace("|", "\\|")
            example = "" if _cell(r["default"]) == f"``{r['example']}``" else f" (e.g. ``{r['example']}``)"
            lines += [f"   * - ``{r['key']}``", f"     - {r['unit'] or '–'}", f"     - {_cell(r['default'])}",
                      f"     - {doc}{example}"]
        lines.append("")
    _write(path, "\n".join(lines))


def sources_table(path):
    """The error sources (:data:`errbudget.model.sources.SOURCES`): kind (process, static, condition) and keys."""
    from errbudget.model.sources import SOURCES

    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 16 12 72", "",
             "   * - source", "     - kind", "     - configuration keys"]
    for src in SOURCES:
        keys = "; ".join(f"``{k.key}`` ({k.unit + ', ' if k.unit else ''}{k.doc})" for k in src.config_keys)
        lines += [f"   * - ``{src.name}``", f"     - {src.kind}", f"     - {keys.replace('|', chr(92) + '|')}"]
    _write(path, "\n".join(lines) + "\n")
