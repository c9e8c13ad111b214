"""The real-browser harness (``tests/_browser.py``) on small synthetic pages.

Each page has one known defect (or none), and the test checks the harness reports it: a
self-contained page with an inline SVG and a PNG data URI (nothing reported), a missing image,
an uncaught exception, an external stylesheet, a blank page. The tests that need Chromium are
skipped without it, and fail instead when ``CI=true`` (see ``require_browser``); the tests of the
skip path itself, and of the blank-screenshot check, need no browser.
"""
from __future__ import annotations

import base64
import io
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import _browser as B  # noqa: E402
from _browser import browser  # noqa: E402,F401  (the module-scoped fixture)

KNOWN = "Allan deviation of the emulated gyroscope"


def _png(width, height, colour=None):
    """A real PNG made by matplotlib: ``height`` x ``width`` pixels, a gradient or one ``colour``."""
    import matplotlib.image as mpimg

    if colour is None:
        y, x = np.mgrid[0:height, 0:width]
        rgb = np.stack([x / max(width - 1, 1), y / max(height - 1, 1), 0.5 * np.ones_like(x, float)], axis=-1)
    else:
        rgb = np.broadcast_to(np.asarray(colour, float), (height, width, 3)).copy()
    buf = io.BytesIO()
    mpimg.imsave(buf, rgb, format="png")
    return buf.getvalue()


def _page(tmp_path, body, name="page.html", head=""):
    p = tmp_path / name
    p.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>{name}</title>{head}</head>"
                 f"<body>{body}</body></html>", encoding="utf-8")
    return p


def _good_body():
    uri = "data:image/png;base64," + base64.b64encode(_png(7, 5)).decode("ascii")
    return (f"<h1>{KNOWN}</h1>"
            "<svg xmlns='http://www.w3.org/2000/svg' width='120' height='60'>"
            "<polyline points='0,50 40,10 80,30 120,5' stroke='navy' fill='none' stroke-width='3'/></svg>"
            f"<p><img src='{uri}' width='70' height='50' alt='gradient'></p>")


# ----------------------------------------------------------------------------- pages in a browser
def test_a_self_contained_page_reports_nothing_wrong(browser, tmp_path):
    rep = browser.inspect(_page(tmp_path, _good_body(), "good.html"), screenshot=tmp_path / "good.png")
    assert rep.console_errors == []
    assert rep.requests == []
    assert rep.title == "good.html"
    assert KNOWN in rep.text
    assert rep.svgs == 1
    # the data URI's PNG is 7 x 5 pixels: decoded, with its natural size
    assert len(rep.images) == 1
    src, w, h, complete = rep.images[0]
    assert src.startswith("data:image/png;base64,") and len(src) == 80
    assert (w, h, complete) == (7, 5, True)
    assert not rep.blank
    assert rep.screenshot_png.startswith(b"\x89PNG") and (tmp_path / "good.png").read_bytes() == rep.screenshot_png


def test_a_missing_image_is_seen(browser, tmp_path):
    rep = browser.inspect(_page(tmp_path, f"<p>{KNOWN}</p><img src='missing.png'>", "broken.html"))
    assert rep.images == [("missing.png", 0, 0, True)]
    missing = (tmp_path / "missing.png").resolve().as_uri()
    assert missing in rep.requests
    assert any("missing.png" in e for e in rep.console_errors), rep.console_errors


def test_an_uncaught_exception_is_a_console_error(browser, tmp_path):
    rep = browser.inspect(_page(tmp_path, "<p>x</p><script>throw new Error(\"boom\")</script>", "boom.html"))
    assert any("boom" in e for e in rep.console_errors), rep.console_errors
    assert rep.requests == []


def test_an_error_after_load_and_console_error_are_seen(browser, tmp_path):
    body = ("<p>x</p><script>console.error('said-so');"
            "Promise.reject(new Error('rejected-late'));</script>")
    rep = browser.inspect(_page(tmp_path, body, "late.html"))
    assert any("said-so" in e for e in rep.console_errors), rep.console_errors
    assert sum("rejected-late" in e for e in rep.console_errors) == 1, rep.console_errors  # once, not twice


def test_an_exception_the_page_hides_from_the_console_is_still_seen(browser, tmp_path):
    """``onerror`` returning true keeps the error out of the browser log: the harness's hook still has it."""
    body = "<script>window.onerror = function () { return true; }; throw new RangeError('hidden-one')</script>"
    rep = browser.inspect(_page(tmp_path, body, "hidden.html"))
    assert rep.console_errors == ["Uncaught RangeError: hidden-one (%s:1)" % (tmp_path / "hidden.html").as_uri()]


def test_an_external_stylesheet_is_a_request(browser, tmp_path):
    page = _page(tmp_path, f"<p>{KNOWN}</p>", "external.html",
                 head="<link rel='stylesheet' href='http://127.0.0.1:9/x.css'>")
    rep = browser.inspect(page)
    assert rep.requests == ["http://127.0.0.1:9/x.css"]
    assert KNOWN in rep.text


def test_an_empty_white_page_is_blank(browser, tmp_path):
    rep = browser.inspect(_page(tmp_path, "", "empty.html"))
    assert rep.blank
    assert rep.text.strip() == "" and rep.images == [] and rep.svgs == 0 and rep.console_errors == []
    # one visible character is enough to make it not blank
    assert not browser.inspect(_page(tmp_path, "<p>.</p>", "dot.html")).blank


def test_the_screenshot_covers_the_whole_page(browser, tmp_path):
    from PIL import Image

    body = "".join(f"<div style='height:100px;background:rgb({5 * i},0,0)'>{i}</div>" for i in range(30))
    rep = browser.inspect(_page(tmp_path, body, "tall.html", head="<style>body{margin:0}</style>"))
    with Image.open(io.BytesIO(rep.screenshot_png)) as im:
        assert im.size == (browser.width, 3000)
        # the last band (i = 29) is at the bottom of the screenshot
        assert im.convert("RGB").getpixel((browser.width - 1, 2990)) == (145, 0, 0)
    # full=False: the first screen only, of the same (grown) window: its bottom row is band 8, not a scroll bar
    rep = browser.inspect(_page(tmp_path, body, "tall.html", head="<style>body{margin:0}</style>"), full=False)
    with Image.open(io.BytesIO(rep.screenshot_png)) as im:
        assert im.size == (browser.width, browser.height) == (browser.width, 900)
        assert im.convert("RGB").getpixel((browser.width - 1, 890)) == (40, 0, 0)
    assert not rep.blank and browser.inspect(_page(tmp_path, "", "empty.html"), full=False).blank


def test_one_browser_keeps_pages_apart(browser, tmp_path):
    """The logs are drained between pages: the second page does not inherit the first one's errors."""
    first = browser.inspect(_page(tmp_path, "<img src='gone.png'><script>throw new Error('first')</script>",
                                  "first.html"))
    second = browser.inspect(_page(tmp_path, _good_body(), "second.html"))
    assert first.console_errors and first.requests
    assert second.console_errors == [] and second.requests == []


def test_inspect_page_starts_and_quits_its_own_browser(tmp_path, monkeypatch):
    B.require_browser()
    made, mkdtemp = [], B.tempfile.mkdtemp
    monkeypatch.setattr(B.tempfile, "mkdtemp", lambda *a, **k: made.append(mkdtemp(*a, **k)) or made[-1])
    rep = B.inspect_page(_page(tmp_path, _good_body(), "alone.html"), width=640, height=480)
    assert rep.console_errors == [] and rep.requests == [] and KNOWN in rep.text and not rep.blank
    from PIL import Image

    with Image.open(io.BytesIO(rep.screenshot_png)) as im:
        assert im.size[0] == 640
    # it made one temporary profile, and removed it
    assert len(made) == 1 and os.path.basename(made[0]).startswith("errbudget-chromium-")
    assert not os.path.exists(made[0])


def test_inspect_refuses_a_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="^path: "):
        B.Browser().inspect(tmp_path / "nope.html")


# ----------------------------------------------------------------------------- no browser needed
def test_png_is_blank_with_pillow_and_with_matplotlib(monkeypatch):
    flat = _png(30, 20, colour=(1.0, 1.0, 1.0))
    grey = _png(30, 20, colour=(0.5, 0.5, 0.5))
    gradient = _png(30, 20)
    assert B.png_is_blank(flat) and B.png_is_blank(grey) and not B.png_is_blank(gradient)
    # without Pillow in the harness's own import (matplotlib itself still uses it), imread decodes
    import builtins

    real_import, used = builtins.__import__, []

    def no_pil_for_the_harness(name, globals=None, *args, **kwargs):
        if name.startswith("PIL") and (globals or {}).get("__name__") == B.__name__:
            used.append(name)
            raise ImportError("no Pillow (test)")
        return real_import(name, globals, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pil_for_the_harness)
    assert B.png_is_blank(flat) and not B.png_is_blank(gradient)
    assert used == ["PIL", "PIL"]


def test_one_odd_pixel_is_not_blank():
    import matplotlib.image as mpimg

    rgb = np.ones((20, 30, 3))
    rgb[13, 17] = (0.99, 1.0, 1.0)
    buf = io.BytesIO()
    mpimg.imsave(buf, rgb, format="png")
    assert not B.png_is_blank(buf.getvalue())


def test_find_browser_honours_the_override(monkeypatch):
    monkeypatch.setenv("ERRBUDGET_CHROMIUM", "/nonexistent/chromium")
    with pytest.raises(B.BrowserMissing, match=r"no Chromium \(tried \$ERRBUDGET_CHROMIUM=/nonexistent/chromium\)"):
        B.find_browser()
    monkeypatch.delenv("ERRBUDGET_CHROMIUM")
    monkeypatch.setenv("ERRBUDGET_CHROMEDRIVER", "/nonexistent/chromedriver")
    with pytest.raises(B.BrowserMissing, match="no chromedriver"):
        B.find_browser()


def test_find_browser_searches_path_then_usr_bin(monkeypatch, tmp_path):
    """A fake ``chromium`` on PATH is found first; with an empty PATH the search falls back on /usr/bin."""
    fake = tmp_path / "chromium"
    fake.write_text("#!/bin/sh\nexit 0\n")
    fake.chmod(0o755)
    (tmp_path / "chromedriver").write_text("not executable")
    monkeypatch.delenv("ERRBUDGET_CHROMIUM", raising=False)
    monkeypatch.delenv("ERRBUDGET_CHROMEDRIVER", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setattr(B, "_executable", lambda p: p is not None and os.path.isfile(p) and os.access(p, os.X_OK)
                        and not p.startswith("/usr/"))
    with pytest.raises(B.BrowserMissing) as err:
        B.find_browser()
    msg = str(err.value)
    assert "no Chromium" not in msg  # the fake one on PATH was taken
    assert "no chromedriver (tried chromedriver on PATH, /usr/bin/chromedriver, /usr/lib/chromium/chromedriver)" in msg


# ----------------------------------------------------------------------------------------------- layout
def test_the_layout_measure_finds_clipped_code_an_overflowing_title_and_offset_math(browser, tmp_path):
    """Browser.layout on pages with one defect each: a code block cut at its right edge (overflow hidden) or
    reachable only by its scrollbar (overflow auto), a title wider than its box, an element past the window's edge,
    a formula flush right; and the same page made right (wrapping, centring) reports nothing."""
    long = "x = 1  # " + "a long line of output " * 12
    bad = (f"<pre id='cut' style='width:300px;overflow:hidden;white-space:pre'>{long}</pre>"
           f"<pre id='scrolls' style='width:300px;overflow:auto;white-space:pre'>{long}</pre>"
           "<h1 style='width:300px'>errbudget.experiments.assessment.and_then_some</h1>"
           "<div style='width:2000px'>wide</div>"
           "<div class='math' style='width:400px;display:flex;flex-direction:row-reverse'><span>E = m c^2</span></div>")
    browser.inspect(_page(tmp_path, bad, "bad.html"))
    lay = browser.layout()
    clipped = " ".join(c[0] for c in lay["clipped"])
    assert "pre#cut" in clipped and "pre#scrolls" in clipped
    assert any(h[0].startswith("h1") for h in lay["headings"])
    assert any('"wide"' in b[0] for b in lay["beyond"]) and lay["document"][0] > lay["document"][1]
    (left, right, scrolls), = lay["math"]
    assert left > 100 and right == 0 and not scrolls
    assert [c[0] for c in browser.layout(allowed=["pre#cut", "pre#scrolls"])["clipped"]] == []
    good = (f"<pre style='width:300px;overflow:auto;white-space:pre-wrap;overflow-wrap:anywhere'>{long}</pre>"
            "<h1 style='width:300px;overflow-wrap:anywhere'>errbudget.experiments.assessment.and_then_some</h1>"
            "<div class='math' style='width:400px;display:flex'><span style='margin:0 auto'>E = m c^2</span></div>")
    browser.inspect(_page(tmp_path, good, "good.html"))
    lay = browser.layout()
    assert lay["clipped"] == [] and lay["headings"] == [] and lay["beyond"] == []
    (left, right, _), = lay["math"]
    assert abs(left - right) <= 1


#: pages of the built documentation checked for clipping: every tutorial, a module page with a long title and
#: display math, the API page and the configuration keys' page
DOCS_PAGES = ("generated/api/errbudget.experiments.assessment.html", "generated/api/errbudget.analysis.allan_budget.html",
              "api.html", "generated/config.html", "genindex.html")


@pytest.mark.parametrize("width", [1200, 800])
def test_the_docs_pages_clip_nothing(width, tmp_path):
    """The built site (make docs; .ci/run builds it before the tests): at 1200 and 800 px no code block or output is
    cut or scrolls sideways, no title overflows, no element runs past the window, and every display formula that
    fits is centred (docs/_static/errbudget.css). Screenshots of the first tutorial (the whole page) and of a
    module page (its first screen) are written to the test's temporary directory."""
    root = B.require_docs()
    B.require_browser()
    pages = sorted((root / "generated" / "tutorials").glob("plot_*.html"))
    assert len(pages) >= 6
    pages += [root / p for p in DOCS_PAGES]
    n_math = 0
    with B.Browser(width=width) as b:
        for page in pages:
            shot = tmp_path / f"{page.stem}-{width}.png" if page in (pages[0], root / DOCS_PAGES[1]) else None
            # the blank check needs the first screen only; the tutorial's screenshot is the whole page
            rep = b.inspect(page, screenshot=shot, full=page == pages[0])
            assert rep.console_errors == [] and not rep.blank, page
            # a data table or a display formula wider than the text scrolls (MathML does not break lines); code,
            # output, titles, signatures, links and the sidebars wrap
            lay = b.layout(allowed=[".pst-scrollable-table-container", "div.math"])
            where = page.relative_to(root)
            assert lay["clipped"] == [], (where, lay["clipped"][:5])
            assert lay["beyond"] == [] and lay["document"][0] <= lay["document"][1], (where, lay["beyond"][:5])
            assert lay["headings"] == [], (where, lay["headings"])
            for left, right, scrolls in lay["math"]:
                assert scrolls or abs(left - right) <= 2, (where, left, right)
                n_math += 1
            if shot is not None:
                assert shot.stat().st_size > 10_000
    assert n_math >= 2  # the module page's formulas were measured


@pytest.mark.parametrize("ci, expect", [("", pytest.skip.Exception), ("true", pytest.fail.Exception)])
def test_require_docs_skips_or_fails_under_ci_when_not_built(monkeypatch, tmp_path, ci, expect):
    monkeypatch.setenv("CI", ci)
    with pytest.raises(expect, match="not built; run make docs"):
        B.require_docs(tmp_path)
    (tmp_path / "index.html").write_text("<p>old</p>")
    with pytest.raises(pytest.fail.Exception, match="another docs/_static/errbudget.css"):
        B.require_docs(tmp_path)  # built, but not from this checkout's CSS


@pytest.mark.parametrize("ci", ["", "false", "1"])
def test_require_browser_skips_when_missing(monkeypatch, ci):
    monkeypatch.setenv("ERRBUDGET_CHROMIUM", "/nonexistent")
    monkeypatch.setenv("CI", ci)
    with pytest.raises(pytest.skip.Exception, match="install the Debian packages chromium and chromium-driver"):
        B.require_browser()


@pytest.mark.parametrize("ci", ["true", "TRUE", "True"])
def test_require_browser_fails_under_ci(monkeypatch, ci):
    monkeypatch.setenv("ERRBUDGET_CHROMIUM", "/nonexistent")
    monkeypatch.setenv("CI", ci)
    with pytest.raises(pytest.fail.Exception, match="CI=true.*/nonexistent.*install the Debian packages"):
        B.require_browser()
