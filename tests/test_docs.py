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


def _errbudget_objects():
    """Every class, function, method and property errbudget defines (the docstrings numpydoc renders)."""
    import inspect
    import pkgutil

    import errbudget

    seen = set()
    for info in pkgutil.walk_packages(errbudget.__path__, "errbudget."):
        mod = importlib.import_module(info.name)  # its own docstring is prose: numpydoc does not parse it
        for name, obj in vars(mod).items():
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and getattr(obj, "__module__", None) == info.name \
                    and id(obj) not in seen:
                seen.add(id(obj))
                yield f"{info.name}.{name}", obj
                if inspect.isclass(obj):
                    for mname, m in vars(obj).items():
                        if inspect.isfunction(m) or isinstance(m, property):
                            yield f"{info.name}.{name}.{mname}", m


def test_every_docstring_reads_whole_in_numpydoc():
    """Issue 23.6: Source's docstring had a 'Class attributes' section, which numpydoc does not know (a
    UserWarning, the section dropped from the page). Every docstring of the package parses without a warning."""
    import inspect
    import warnings

    from numpydoc.docscrape import NumpyDocString

    bad, n = [], 0
    for name, obj in _errbudget_objects():
        doc = inspect.getdoc(obj.fget if isinstance(obj, property) else obj)
        if not doc:
            continue
        n += 1
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            NumpyDocString(doc)
        bad += [f"{name}: {w.message}" for w in caught]
    assert n > 500 and not bad, bad


def test_a_numpydoc_warning_fails_the_docs_build(tmp_path):
    """Issue 23.6: ``sphinx -W`` left numpydoc's Python warnings as warnings (exit 0); with docs/_ext/python_warnings
    (in docs/conf.py) they are Sphinx warnings, so -W fails the build and names the docstring. The same mini
    project without the extension builds, as the docs did."""
    import subprocess
    import sys

    assert '"python_warnings"' in (DOCS / "conf.py").read_text()
    src = tmp_path / "src"
    src.mkdir()
    (src / "badmod.py").write_text('class Bad:\n    """A class.\n\n    Class attributes\n    ----------------\n'
                                   '    x : int\n        A number.\n    """\n')
    (src / "index.rst").write_text("Bad\n===\n\n.. autoclass:: badmod.Bad\n")
    results = {}
    for ext in (True, False):
        extensions = ["sphinx.ext.autodoc", "numpydoc"] + (["python_warnings"] if ext else [])
        (src / "conf.py").write_text(f"import sys\nsys.path[:0] = [{str(src)!r}, {str(DOCS / '_ext')!r}]\n"
                                     f"extensions = {extensions!r}\n")
        r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(src),
                            str(tmp_path / f"out{ext}")], capture_output=True, text=True, timeout=120)
        results[ext] = r
    assert results[False].returncode == 0, results[False].stderr
    assert "Unknown section Class Attributes" in results[False].stderr  # a Python warning, not an error
    assert results[True].returncode != 0
    assert "UserWarning: Unknown section Class Attributes in the docstring of Bad" in results[True].stderr
