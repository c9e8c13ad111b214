"""The README's examples run and print what the README says.

Every ```pycon block is run as a doctest (the blocks share one namespace, in order);
every ```console block is a list of ``$ errbudget ...`` commands, each followed by the
output it must print (run through click's test runner in a temporary directory that
holds a copy of ``examples/``; ``...`` matches anything, as in doctest).
"""
import doctest
import re
import shlex
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from errbudget.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def blocks(kind):
    """The contents of the fenced blocks of a kind (``pycon``, ``console``), in order."""
    return re.findall(rf"```{kind}\n(.*?)```", README, flags=re.S)


def test_readme_has_examples():
    assert len(blocks("pycon")) >= 5 and len(blocks("console")) >= 2


def test_python_tour():
    parser, runner = doctest.DocTestParser(), doctest.DocTestRunner(optionflags=FLAGS)
    globs = {}
    for i, text in enumerate(blocks("pycon")):
        test = parser.get_doctest(text, globs, f"README.md pycon block {i}", "README.md", 0)
        runner.run(test, clear_globs=False)
        globs = test.globs
    result = runner.summarize(verbose=False)
    assert result.attempted > 10 and result.failed == 0, f"{result.failed} README examples failed (see above)"


def _commands(text):
    out, cmd, expected = [], None, []
    for line in text.splitlines():
        if line.startswith("$ "):
            if cmd is not None:
                out.append((cmd, "\n".join(expected)))
            cmd, expected = line[2:], []
        else:
            expected.append(line)
    if cmd is not None:
        out.append((cmd, "\n".join(expected)))
    return out


@pytest.mark.parametrize("cmd, expected", [c for b in blocks("console") for c in _commands(b)],
                         ids=lambda v: v[:40] if isinstance(v, str) else None)
def test_console_examples(cmd, expected, tmp_path, monkeypatch):
    args = shlex.split(cmd)
    assert args[0] == "errbudget"
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(main, args[1:])
    checker = doctest.OutputChecker()
    assert checker.check_output(expected.strip() + "\n", res.output.strip() + "\n", FLAGS), (
        f"$ {cmd}\n--- expected\n{expected}\n--- got (exit {res.exit_code})\n{res.output}")
    if "low_rate_hybrid" in cmd:  # the rows the README quotes from this report are the report's
        md = (tmp_path / args[args.index("--out") + 1] / "report.md").read_text()
        rows = _quoted_rows("Its `report.md` then has")
        assert len(rows) == 3 and all(r in md for r in rows), [r for r in rows if r not in md]


def _quoted_rows(lead):
    """The table rows (``| number ...``) of the README that follow the paragraph starting with ``lead``."""
    text = README[README.index(lead):]
    rows = []
    for line in text.splitlines()[1:]:
        if rows and not line.startswith("|"):
            break
        if re.match(r"\| [0-9]", line):
            rows.append(line)
    return rows


def test_the_dependencies_the_readme_lists_are_pyprojects():
    """'make paper installs only the runtime dependencies (...)', 'make test adds ...', 'make docs adds ...': the
    README's lists are pyproject.toml's (the runtime list lacked dask, xarray, h5netcdf, h5py and zarr)."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

    def names(specs):
        return [re.split(r"[<>=!~ ]", s, maxsplit=1)[0] for s in specs]

    text = " ".join(README.split())
    runtime = re.search(r"installs only the runtime dependencies \(([^)]*)\)", text).group(1)
    test = re.search(r"`make test` adds (.*?) \(the property-based fuzz suite; .*?\) and (\w+);", text)
    docs = re.search(r"`make docs` adds (.*?) and (\S+) \(", text)
    assert [n.strip() for n in runtime.split(",")] == names(project["dependencies"])
    assert [n.strip() for n in test.group(1).split(",")] + [test.group(2)] == names(project["optional-dependencies"]["test"])
    assert [n.strip() for n in docs.group(1).split(",")] + [docs.group(2)] == names(project["optional-dependencies"]["docs"])
