"""Hostile strings in every user-controlled field of the report are inert (issue 24, S1).

Each payload is put, at once, into the configuration file's path, the ``[array] file``'s path, the array's
``name`` (a string value of the configuration shown in the title and the inputs), the ``--out`` directory (so
also into the command line of the provenance), and, through the Python API, into the recorded command and the
date. ``errbudget report`` (without the optimal array: the fields are the same, the run is faster) writes the
report; ``index.html`` is opened in headless Chromium (tests/_browser.py; skipped without it, failed instead under
``CI=true``) and the rendered DOM is queried: the title is the payload as text, no script, no element with an
``on*`` attribute, no image but the report's data: URIs, no request, and every text shown is the payload as
written. In ``report.md`` no payload is markup: the provenance comment holds no ``<`` or ``>`` (it cannot be
closed early), and the body has no unescaped ``<`` and no unescaped link or image (``](``, ``![``); the payload is
recovered from its escaped form. When a Markdown renderer (markdown-it-py) is importable, the rendered HTML is
checked for tags too (it is not a dependency of errbudget; the checks above always run).

Fields that are not free text (TOML keys, names from a fixed list, values read as units) are refused before
anything is written: :func:`test_a_payload_in_a_field_that_is_not_free_text_is_refused`.
"""
import html
import json
import re
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest
from click.testing import CliRunner

import errbudget as eb
from errbudget.cli import main
from errbudget.config import load_config
from errbudget.report.html import write_html
from errbudget.report.provenance import provenance

sys.path.insert(0, str(Path(__file__).parent))
from _browser import browser  # noqa: E402,F401  (the module-scoped fixture)

#: the payloads of the issue: an HTML comment closed by '--!>' and by '-->', a script element closed early, a
#: quote that would end an attribute, a single quote and '>' that would end one and open an element, a Markdown
#: link to javascript: and a Markdown image from another host
PAYLOADS = {
    "comment-bang": 'x--!><img src=x onerror=document.title="PWNED">',
    "comment": '--><script>document.title="PWNED"</script>',
    "script": '</script><script>document.title="PWNED"</script>',
    "attr-double": '" onmouseover="document.title=\'PWNED\'',
    "attr-single": "'><svg onload=document.title='PWNED'>",
    "md-link": "[click](javascript:alert(1))",
    "md-image": "![x](http://evil/x.png)",
}

#: the DOM after loading: what a payload that became markup would add
DOM_JS = r"""
var all = Array.from(document.querySelectorAll('*'));
all.forEach(function (e) { e.dispatchEvent(new MouseEvent('mouseover', {bubbles: true})); });
var on = all.filter(function (e) {
  return Array.from(e.attributes).some(function (a) { return a.name.toLowerCase().indexOf('on') === 0; }); });
var comments = [], it = document.createNodeIterator(document, NodeFilter.SHOW_COMMENT), c;
while ((c = it.nextNode())) comments.push(c.data);
return {title: document.title, scripts: document.scripts.length, svgs: document.querySelectorAll('svg').length,
        on: on.map(function (e) { return e.outerHTML.slice(0, 120); }),
        foreign_images: Array.from(document.images).map(function (i) { return i.getAttribute('src') || ''; })
          .filter(function (s) { return s.indexOf('data:image/png;base64,') !== 0; }),
        links: Array.from(document.querySelectorAll('a[href]')).map(function (a) { return a.getAttribute('href'); })
          .filter(function (h) { return h.charAt(0) !== '#'; }),
        comments: comments, head: document.head.children.length};
"""


def _squash(text):
    return " ".join(text.split())


def _as_path_text(text):
    """How a path holding ``text`` is shown: pathlib's form (``//`` collapsed)."""
    return str(Path(text))


def _case(tmp_path, payload):
    """A configuration, its array file and an --out directory, every path and the array's name holding ``payload``
    (its '/' are path separators, so the path's text holds the payload).

    Returns (config path, out path) as the strings given to the command line.
    """
    cfg = f"{tmp_path}/in/{payload}.toml"
    arr = f"{tmp_path}/in/{payload}.array.toml"
    Path(cfg).parent.mkdir(parents=True, exist_ok=True)
    Path(arr).parent.mkdir(parents=True, exist_ok=True)
    heads = [[0.05, 0.05, 0.05], [0.05, -0.05, -0.05], [-0.05, 0.05, -0.05], [-0.05, -0.05, 0.05]]
    pos = [h for h in heads for _ in range(3)]
    dirs = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] * 4
    # json.dumps writes a TOML basic string for these characters (the same escapes: \" and \\)
    Path(arr).write_text(f"name = {json.dumps(payload)}\npositions = {pos}\ndirections = {dirs}\n"
                         f"sensor = {[k for k in range(4) for _ in range(3)]}\n")
    Path(cfg).write_text(f'[array]\nlayout = "file"\nfile = {json.dumps(arr)}\n')
    return cfg, f"{tmp_path}/out/{payload}"


def _check_page(browser, index, payload, shown):  # noqa: F811
    """The page in Chromium: ``payload`` is text everywhere, nothing it holds became markup; ``shown`` are texts
    (paths, the command) that the page must show as written."""
    page = browser.inspect(index)
    dom = browser.execute(DOM_JS)
    assert dom["title"] != "PWNED" and dom["title"] == _squash("Error budget: " + payload)  # the text, not run
    assert dom["scripts"] == 0 and dom["svgs"] == 0 and dom["on"] == []
    assert dom["foreign_images"] == [] and dom["links"] == []
    assert page.requests == [] and page.console_errors == []
    assert len(page.images) == 4  # the report's four figures, nothing else
    text = _squash(page.text)
    for s in shown:
        assert _squash(s) in text, s
    # the provenance comment is one comment, whole: version, commit and command readable in it
    assert len(dom["comments"]) == 1, dom["comments"]
    comment = dom["comments"][0]
    assert comment.startswith(f" made by errbudget {eb.__version__}") and "; command: " in comment
    return dom


# ---------------------------------------------------------------------------------------------- Markdown
_ESCAPABLE = r"[!-/:-@\[-`{-~]"  # ASCII punctuation: what a backslash escapes in CommonMark


def _unescaped(text, char):
    """Positions of ``char`` in ``text`` not escaped by a backslash (an escaped backslash escapes nothing)."""
    out, i = [], 0
    while i < len(text):
        if text[i] == "\\" and i + 1 < len(text) and re.match(_ESCAPABLE, text[i + 1]):
            i += 2
            continue
        if text.startswith(char, i):
            out.append(i)
        i += 1
    return out


def _unescape(text):
    return re.sub(r"\\(" + _ESCAPABLE + ")", r"\1", text)


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def _check_markdown(md, payload):
    """No markup from ``payload`` in report.md; its title line holds the payload, escaped."""
    first, body = md.split("\n", 1)
    assert re.fullmatch(r"<!-- made by errbudget [^<>]* -->", first), first
    for bad in ("<", "](", "!["):
        assert _unescaped(body, bad) == [], (bad, [body[max(0, i - 30):i + 40] for i in _unescaped(body, bad)])
    title = body.split("\n", 1)[0]
    assert title.startswith("# ") and _unescape(title[2:]) == "Error budget: " + payload
    try:
        from markdown_it import MarkdownIt
    except ImportError:  # not a dependency: the checks above stand alone
        return
    rendered = MarkdownIt("commonmark").enable("table").render(body)
    tags = _Tags()
    tags.feed(rendered)
    assert not [t for t, _ in tags.tags if t in ("a", "img", "script", "svg", "b", "style", "iframe")], tags.tags
    assert not [a for _, a in tags.tags if any(k.startswith("on") for k in a)]


# ---------------------------------------------------------------------------------------------- the tests
@pytest.mark.parametrize("payload", list(PAYLOADS.values()), ids=list(PAYLOADS))
def test_a_payload_in_every_free_text_field_is_inert(payload, tmp_path, browser):  # noqa: F811
    cfg, out = _case(tmp_path, payload)
    r = CliRunner().invoke(main, ["report", cfg, "--out", out, "--no-optimise"])
    assert r.exit_code == 0, r.output
    d = Path(out)
    view = json.loads((d / "report.json").read_text())
    assert view["inputs"]["array"]["name"] == payload and view["title"] == "Error budget: " + payload
    assert view["inputs"]["config"] == _as_path_text(cfg)
    dom = _check_page(browser, d / "index.html", payload,
                      [f"Configuration: {_as_path_text(cfg)}.", f"{payload}: 4 heads, 12 sensing elements",
                       view["provenance"]["command"]])
    # the provenance is whole in the comment: HTML-escaped, it reads back as the command
    assert html.unescape(dom["comments"][0]).endswith(f"; command: {view['provenance']['command']} ")
    _check_markdown((d / "report.md").read_text(), payload)


def test_payloads_in_the_command_and_date_of_the_python_api_are_inert(tmp_path, browser):  # noqa: F811
    """``eb.report(config, command=..., date=...)``: both are shown (provenance comment, page, report.md)."""
    payload = " ".join(PAYLOADS.values())
    cfg, _ = _case(tmp_path, PAYLOADS["md-link"])
    out = tmp_path / "api"
    eb.report(load_config(cfg), out, command=payload, date=payload, optimise=False)
    dom = _check_page(browser, out / "index.html", PAYLOADS["md-link"], [f"on {payload}: {payload}."])
    assert html.unescape(dom["comments"][0]).endswith(f"; command: {_squash(payload)} ")
    md = (out / "report.md").read_text()
    _check_markdown(md, PAYLOADS["md-link"])
    line = next(ln for ln in md.splitlines() if ln.startswith("Made by errbudget"))
    assert _unescape(line) == f"Made by errbudget {eb.__version__} on {payload}: {payload}."


def test_the_provenance_comment_of_every_page_and_markdown_file_cannot_be_closed(tmp_path, browser):  # noqa: F811
    """write_html and write_markdown (every page and Markdown file of ``errbudget paper`` too) put the command in
    their first-line comment: in Chromium it stays one comment, whatever the command holds."""
    from errbudget.report.provenance import write_markdown

    prov = provenance("errbudget paper all --out " + " ".join(PAYLOADS.values()))
    page = write_html(tmp_path / "p.html", "<!doctype html>\n<html><head><title>fixed</title></head>"
                      "<body><p>body</p></body></html>\n", prov)
    rep = browser.inspect(page)
    dom = browser.execute(DOM_JS)
    assert rep.title == "fixed" and dom["scripts"] == 0 and dom["svgs"] == 0 and dom["on"] == []
    assert dom["foreign_images"] == [] and rep.requests == [] and rep.console_errors == []
    assert len(dom["comments"]) == 1 and rep.text.strip() == "body"
    assert "--out" in dom["comments"][0]  # the command stays readable: '--' is allowed inside an HTML5 comment
    md = write_markdown(tmp_path / "p.md", "text\n", prov).read_text()
    assert re.fullmatch(r"<!-- made by errbudget [^<>]* -->", md.split("\n", 1)[0])


@pytest.mark.parametrize("section, key, value", [
    ("sensors", PAYLOADS["comment-bang"], '"15 ug"'),  # a TOML key
    ("sensors", "noise_density", json.dumps(PAYLOADS["comment-bang"])),  # a value read as a quantity
    ("run", "estimator", json.dumps(PAYLOADS["md-link"])),  # names from a fixed list
    ("run", "prior", json.dumps(PAYLOADS["script"])),
    ("motion", "kind", json.dumps(PAYLOADS["attr-single"])),
    ("report", "estimators", json.dumps(PAYLOADS["md-image"])),
], ids=["key", "unit-value", "estimator", "prior", "motion-kind", "report-estimators"])
def test_a_payload_in_a_field_that_is_not_free_text_is_refused(tmp_path, section, key, value):
    cfg = tmp_path / "c.toml"
    cfg.write_text(f"[{section}]\n{json.dumps(key)} = {value}\n")
    r = CliRunner().invoke(main, ["report", str(cfg), "--out", str(tmp_path / "out"), "--no-optimise"])
    assert r.exit_code == 2 and r.output.startswith("Error: config ["), r.output
    assert not (tmp_path / "out").exists()
