"""The documentation's generators and checks (docs/): the pages made from the code, the link check.

``make docs`` (run by ``.ci/run``) builds the whole site with warnings as errors, executing every
tutorial and derivation; these tests cover the pieces that decide what the pages say.
"""
import importlib.util
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _module(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_configuration_page_lists_every_key_with_its_unit_and_default(tmp_path):
    from errbudget.config import CONFIG_KEYS, config_keys

    gen = _module("_generate", DOCS / "_generate.py")
    page = tmp_path / "config.rst"
    gen.config_page(page)
    text = page.read_text()
    rows = config_keys()
    assert len(rows) == sum(len(v) for v in CONFIG_KEYS.values()) > 40
    for sec in CONFIG_KEYS:
        assert f"[{sec}]" in text
    for r in rows:
        assert f"``{r['key']}``" in text, r["key"]
    # the run's defaults are the ones the configuration applies
    from errbudget.config import config_from_dict

    run = config_from_dict({}).run
    for r in rows:
        if r["section"] == "run" and r["key"] in run:
            assert run[r["key"]] == r["default"], r["key"]
            assert gen._cell(r["default"]) in text


def test_every_cli_command_has_its_page(tmp_path):
    from errbudget.cli import main

    gen = _module("_generate", DOCS / "_generate.py")
    gen.cli_pages(tmp_path)
    assert sorted(p.stem for p in tmp_path.glob("*.rst") if p.stem != "index") == sorted(main.commands)
    assert ":prog: errbudget report" in (tmp_path / "report.rst").read_text()


def test_plain_text_pipes_are_escaped_outside_literals():
    pipes = _module("plain_pipes", DOCS / "_ext" / "plain_pipes.py")
    lines = ["its error grows as 1/|omega|, ``|omega|^2`` kept", "example::", "", "    |omega| literal",
             "back to |w|", "| a | b |"]
    out = pipes.plain_pipes(lines)
    assert out[0] == "its error grows as 1/\\|omega\\|, ``|omega|^2`` kept"
    assert out[3] == "    |omega| literal" and out[4] == "back to \\|w\\|" and out[5] == "| a | b |"


def test_the_link_check_finds_a_broken_link_and_lists_external_ones(tmp_path):
    check = _module("check_links", DOCS / "check_links.py")
    (tmp_path / "a.html").write_text('<a href="b.html#here">b</a> <a href="https://example.org/x">x</a>'
                                     '<img src="_static/i.png?v=1">')
    (tmp_path / "_static").mkdir()
    (tmp_path / "_static" / "i.png").write_bytes(b"")
    (tmp_path / "b.html").write_text('<h1 id="here">B</h1><a href="a.html">a</a> <a href="c.html">c</a>')
    pages, internal, broken, external = check.check(tmp_path)
    assert pages == 2 and internal == 4
    assert [str(link) for _, link in broken] == ["c.html"]
    assert external == ["https://example.org/x"]
    (tmp_path / "b.html").write_text('<h1 id="there">B</h1>')
    assert [link for _, link in check.check(tmp_path)[2]] == ["b.html#here"]
