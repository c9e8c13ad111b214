"""A real-browser harness for errbudget's generated HTML pages (headless Chromium + Selenium).

The browser is the Debian package ``chromium`` driven through the Debian ``chromium-driver``
(``/usr/bin/chromedriver``); Selenium is told the driver's path, so its Selenium Manager is never
run and nothing is downloaded (``SE_OFFLINE=true`` is also set while the driver starts).

- :func:`find_browser` locates the two executables, or raises :class:`BrowserMissing` with the reason.
  The environment variables ``ERRBUDGET_CHROMIUM`` and ``ERRBUDGET_CHROMEDRIVER``, when set, are
  used instead of the search (a path that does not exist makes the browser "missing": this is how
  the skip path is exercised, e.g. ``ERRBUDGET_CHROMIUM=/nonexistent``).
- :func:`require_browser` is for tests: it skips the test when the browser is missing, except when
  the environment variable ``CI`` is ``true`` (any case), where it fails the test instead.
- :func:`inspect_page` opens one page in a fresh browser and returns a :class:`PageReport`;
  :class:`Browser` is the same as a context manager that reuses one browser across pages, and the
  module-scoped fixture :func:`browser` is one such browser (behind :func:`require_browser`).

Example (in a test)::

    from _browser import Browser, require_browser

    def test_page(tmp_path):
        require_browser()
        with Browser() as b:
            rep = b.inspect(tmp_path / "index.html")
        assert not rep.console_errors and not rep.requests and not rep.blank
"""
from __future__ import annotations

import base64
import contextlib
import io
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

__all__ = ["BrowserMissing", "PageReport", "Browser", "find_browser", "require_browser", "inspect_page",
           "png_is_blank", "browser", "CHROMIUM_ARGS", "MAX_SCREENSHOT_HEIGHT", "LAYOUT_JS", "require_docs"]

#: Command-line switches of every Chromium started here.
CHROMIUM_ARGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
                 "--no-first-run", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--hide-scrollbars")
#: Upper bound of the full-page screenshot's height (px).
MAX_SCREENSHOT_HEIGHT = 20000
_INSTALL_HINT = "install the Debian packages chromium and chromium-driver"
_INTERNAL_SCHEMES = ("chrome:", "chrome-untrusted:", "chrome-extension:", "devtools:", "about:")

# Run in every new document before its own scripts: record uncaught errors and unhandled rejections
# (the browser log has them too; this is the second witness, and it carries the message alone).
_ERROR_HOOK = r"""
window.__errbudget_errors = [];
window.addEventListener('error', function (e) {
  if (e instanceof ErrorEvent) {
    var m = e.error && e.error.message !== undefined ? String(e.error.message) : String(e.message);
    window.__errbudget_errors.push(['Uncaught ' + (e.error && e.error.name ? e.error.name + ': ' : '') + m
      + ' (' + e.filename + ':' + e.lineno + ')', m]);
  }
}, true);
window.addEventListener('unhandledrejection', function (e) {
  var r = e.reason, m = r && r.message !== undefined ? String(r.message) : String(r);
  window.__errbudget_errors.push(['Unhandled rejection: ' + m, m]);
});
"""


# What a page's layout clips or lets overflow, measured in the rendered page (see Browser.layout).
LAYOUT_JS = r"""
var vw = document.documentElement.clientWidth, out = {clipped: [], beyond: [], headings: [], math: []};
function name(e) {
  var t = (e.textContent || '').trim().replace(/\s+/g, ' ').slice(0, 60);
  return e.tagName.toLowerCase() + (e.id ? '#' + e.id : '') + (e.className && e.className.baseVal === undefined
    ? '.' + String(e.className).trim().split(/\s+/).join('.') : '') + ' "' + t + '"';
}
function shown(e) { var r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0; }
var all = Array.from(document.body.querySelectorAll('*')).filter(shown);
var allowed = arguments[0] || [];
for (var e of all) {
  var cs = getComputedStyle(e);
  if (cs.overflowX !== 'visible' && e.scrollWidth > e.clientWidth + 1 && e.clientWidth > 1  // 1 px: screen-reader text
      && !allowed.some(function (sel) { return e.matches(sel); }))
    out.clipped.push([name(e), e.scrollWidth, e.clientWidth, cs.overflowX]);
  if (e.getBoundingClientRect().right > vw + 1) {
    var a = e.parentElement, inside = false;  // inside a container that scrolls it (reported above, if so)
    while (a && a !== document.body) { if (getComputedStyle(a).overflowX !== 'visible') { inside = true; break; }
                                       a = a.parentElement; }
    if (!inside) out.beyond.push([name(e), Math.round(e.getBoundingClientRect().right), vw]);
  }
}
for (var h of document.querySelectorAll('h1, h2, h3'))
  if (shown(h) && h.scrollWidth > h.clientWidth + 1) out.headings.push([name(h), h.scrollWidth, h.clientWidth]);
for (var m of document.querySelectorAll('div.math')) {
  var f = m.firstElementChild; if (!f || !shown(m)) continue;
  var b = f.getBoundingClientRect(), p = m.getBoundingClientRect();
  out.math.push([Math.round(b.left - p.left), Math.round(p.right - b.right), m.scrollWidth > m.clientWidth + 1]);
}
out.document = [document.documentElement.scrollWidth, vw];
return out;
"""


class BrowserMissing(RuntimeError):
    """Chromium, chromedriver or Selenium is not available; the message says which and where it looked."""


@dataclass
class PageReport:
    """What a real browser saw of one page.

    Attributes
    ----------
    url : str
        The ``file://`` URL that was opened.
    title : str
        ``document.title``.
    text : str
        ``document.body.innerText``.
    console_errors : list of str
        Browser log entries of level SEVERE (failed loads, uncaught exceptions, ``console.error``),
        plus any uncaught JavaScript error or unhandled rejection not already among them.
    images : list of tuple
        One ``(src[:80], naturalWidth, naturalHeight, complete)`` per ``<img>`` in document order
        (widths in CSS px), read after every image finished loading or failing (or the wait timed out).
    svgs : int
        Number of ``<svg>`` elements in the document (inline SVG).
    requests : list of str
        Every URL the page tried to load other than itself and ``data:`` URLs, sorted, without
        repeats: the names of ``performance.getEntriesByType('resource')`` together with the
        requests chromedriver's performance log saw (which also lists failed loads).
        A self-contained page has none.
    screenshot_png : bytes
        PNG of the whole page: the window is ``width`` wide and as tall as
        ``document.body.scrollHeight`` (at most :data:`MAX_SCREENSHOT_HEIGHT` px).
    blank : bool
        The screenshot is a single colour (see :func:`png_is_blank`).
    seconds : float
        Wall time of the inspection (s), browser start-up excluded when a :class:`Browser` is reused.
    """

    url: str
    title: str
    text: str
    console_errors: list = field(default_factory=list)
    images: list = field(default_factory=list)
    svgs: int = 0
    requests: list = field(default_factory=list)
    screenshot_png: bytes = b""
    blank: bool = True
    seconds: float = 0.0


def _executable(path):
    return path is not None and os.path.isfile(path) and os.access(path, os.X_OK)


def _locate(env, names, defaults):
    """First executable among ``$env`` (exclusively, when set), ``shutil.which(names)`` and ``defaults``."""
    override = os.environ.get(env)
    if override:
        return (override if _executable(override) else None), [f"${env}={override}"]
    tried = []
    for n in names:
        tried.append(f"{n} on PATH")
        p = shutil.which(n)
        if _executable(p):
            return p, tried
    for p in defaults:
        tried.append(p)
        if _executable(p):
            return p, tried
    return None, tried


def find_browser():
    """Paths of Chromium and chromedriver, or the reason they cannot be used.

    Looks at ``$ERRBUDGET_CHROMIUM`` (only, when set), then ``chromium`` and ``chromium-browser`` on
    ``PATH``, then ``/usr/bin/chromium``, ``/usr/bin/chromium-browser``; likewise
    ``$ERRBUDGET_CHROMEDRIVER``, ``chromedriver`` on ``PATH``, ``/usr/bin/chromedriver``,
    ``/usr/lib/chromium/chromedriver``. Selenium must be importable too.

    Returns
    -------
    chromium : str
        Path of the Chromium executable.
    chromedriver : str
        Path of the chromedriver executable.

    Raises
    ------
    BrowserMissing
        When either executable or the ``selenium`` package is missing; the message lists what was tried.
    """
    chromium, tried_c = _locate("ERRBUDGET_CHROMIUM", ("chromium", "chromium-browser"),
                                ("/usr/bin/chromium", "/usr/bin/chromium-browser"))
    driver, tried_d = _locate("ERRBUDGET_CHROMEDRIVER", ("chromedriver",),
                              ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"))
    missing = []
    if chromium is None:
        missing.append("no Chromium (tried " + ", ".join(tried_c) + ")")
    if driver is None:
        missing.append("no chromedriver (tried " + ", ".join(tried_d) + ")")
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the Python package selenium is not installed (pip install 'selenium>=4.15')")
    if missing:
        raise BrowserMissing("; ".join(missing))
    return chromium, driver


def _in_ci():
    return os.environ.get("CI", "").strip().lower() == "true"


def require_browser():
    """Paths of Chromium and chromedriver, or skip the calling test (fail it under CI).

    Returns
    -------
    chromium : str
        Path of the Chromium executable.
    chromedriver : str
        Path of the chromedriver executable.

    Notes
    -----
    When :func:`find_browser` raises, the test is skipped with ``"<why>: install the Debian packages
    chromium and chromium-driver"``; when the environment variable ``CI`` is ``true`` (any case)
    it fails instead, so that CI cannot pass with the browser tests silently skipped.
    """
    try:
        return find_browser()
    except BrowserMissing as err:
        msg = f"{err}: {_INSTALL_HINT}"
    # outside the except clause, so that the report is this one line, not a chained traceback
    if _in_ci():
        pytest.fail(f"CI=true and the browser is missing: {msg}", pytrace=False)
    pytest.skip(msg)


def require_docs(root=None):
    """The built documentation's directory, or skip the calling test (fail it under CI).

    Parameters
    ----------
    root : path-like, optional
        The built site; default ``$ERRBUDGET_DOCS_HTML`` when set, else ``docs/_build/html`` of the checkout
        (``make docs``; ``.ci/run`` builds it before ``make test``).

    Returns
    -------
    pathlib.Path

    Notes
    -----
    A site that is not built is a skip, ``"<where>: not built; run make docs"``, or a failure when the
    environment variable ``CI`` is ``true``. A site built from another ``docs/_static/errbudget.css`` than the
    checkout's (stale: the pages would be measured with old CSS) fails the test, with the command that rebuilds it.
    """
    checkout = Path(__file__).resolve().parents[1]
    if root is None:
        root = os.environ.get("ERRBUDGET_DOCS_HTML") or checkout / "docs" / "_build" / "html"
    root = Path(root)
    if not (root / "index.html").is_file():
        msg = f"{root}: the documentation is not built; run make docs"
        if _in_ci():
            pytest.fail(f"CI=true and {msg} (.ci/run builds it before make test)", pytrace=False)
        pytest.skip(msg)
    css = checkout / "docs" / "_static" / "errbudget.css"
    built = root / "_static" / "errbudget.css"
    if css.is_file() and (not built.is_file() or built.read_bytes() != css.read_bytes()):
        pytest.fail(f"{root} was built from another docs/_static/errbudget.css than this checkout's: run make docs",
                    pytrace=False)
    return root


def png_is_blank(png):
    """Whether a PNG image is a single colour.

    Parameters
    ----------
    png : bytes
        The PNG file's bytes.

    Returns
    -------
    bool
        True when every pixel has the same value in every channel (standard deviation 0 over the
        pixels, channel by channel), or when the image has no pixels.

    Notes
    -----
    Decoded with Pillow when it is importable, otherwise with ``matplotlib.image.imread``.
    """
    try:
        from PIL import Image

        with Image.open(io.BytesIO(png)) as im:
            pix = np.asarray(im.convert("RGBA"))
    except ImportError:
        import matplotlib.image as mpimg

        pix = np.asarray(mpimg.imread(io.BytesIO(png), format="png"))
    if pix.size == 0:
        return True
    flat = pix.reshape(-1, pix.shape[-1]) if pix.ndim == 3 else pix.reshape(-1, 1)
    # standard deviation 0 channel by channel <=> every pixel equals the first (exact, and without
    # a float copy of a 1200 x 20000 screenshot)
    return bool(np.all(flat == flat[0]))


class Browser:
    """One headless Chromium, reused across pages; a context manager.

    Parameters
    ----------
    width : int
        Window width (CSS px) of every inspection.
    height : int
        Window height (CSS px) while the page loads, before it is grown to the page's height.
    timeout : float
        Bound (s) on the page load and on the wait for images to complete.

    Raises
    ------
    BrowserMissing
        On entering, when :func:`find_browser` does.

    Examples
    --------
    ::

        with Browser() as b:
            reports = [b.inspect(p) for p in pages]
    """

    def __init__(self, width=1200, height=900, timeout=30.0):
        self.width, self.height, self.timeout = int(width), int(height), float(timeout)
        self._driver = None
        self._profile = None

    # ------------------------------------------------------------------ life cycle
    def start(self):
        """Start Chromium (done by ``with``); a no-op when it is running.

        Returns
        -------
        Browser
            ``self``.
        """
        if self._driver is not None:
            return self
        chromium, chromedriver = find_browser()
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        self._profile = tempfile.mkdtemp(prefix="errbudget-chromium-")
        opts = webdriver.ChromeOptions()
        opts.binary_location = chromium
        for a in CHROMIUM_ARGS:
            opts.add_argument(a)
        opts.add_argument(f"--user-data-dir={self._profile}")
        opts.add_argument(f"--window-size={self.width},{self.height}")
        opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
        saved = os.environ.get("SE_OFFLINE")
        os.environ["SE_OFFLINE"] = "true"
        try:
            self._driver = webdriver.Chrome(service=Service(executable_path=chromedriver), options=opts)
            self._driver.set_page_load_timeout(self.timeout)
            self._driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": _ERROR_HOOK})
        except BaseException:
            self.close()
            raise
        finally:
            if saved is None:
                os.environ.pop("SE_OFFLINE", None)
            else:
                os.environ["SE_OFFLINE"] = saved
        return self

    def close(self):
        """Quit the browser and remove its temporary profile (done on leaving ``with``).

        Returns
        -------
        None
        """
        driver, self._driver = self._driver, None
        try:
            if driver is not None:
                driver.quit()
        finally:
            if self._profile is not None:
                shutil.rmtree(self._profile, ignore_errors=True)
                self._profile = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()
        return False

    # ------------------------------------------------------------------ inspection
    def _drain_logs(self):
        for kind in ("browser", "performance"):
            with contextlib.suppress(Exception):
                self._driver.get_log(kind)

    def _wait_images(self):
        from selenium.common.exceptions import TimeoutException
        from selenium.webdriver.support.ui import WebDriverWait

        js = "return Array.from(document.images).every(function (i) { return i.complete; });"
        with contextlib.suppress(TimeoutException):
            WebDriverWait(self._driver, self.timeout, poll_frequency=0.05).until(lambda d: d.execute_script(js))

    def _network_requests(self):
        import json

        urls = []
        for entry in self._driver.get_log("performance"):
            try:
                msg = json.loads(entry["message"])["message"]
            except (KeyError, ValueError, TypeError):
                continue
            if msg.get("method") == "Network.requestWillBeSent":
                url = msg.get("params", {}).get("request", {}).get("url")
                # the browser's own pages (the first tab's chrome://new-tab-page...) are not the page's
                if url and not url.startswith(_INTERNAL_SCHEMES):
                    urls.append(url)
        return urls

    def layout(self, allowed=()):
        """What the current page's layout clips or lets overflow (after :meth:`inspect`), measured by the browser.

        Parameters
        ----------
        allowed : sequence of str
            CSS selectors of elements that may scroll horizontally (e.g. a wide table's scroll container).

        Returns
        -------
        dict
            ``clipped``: ``[description, scrollWidth, clientWidth, overflow-x]`` of every shown element whose
            content is wider than its box while its overflow is not visible (cut off, or reachable only by a
            scrollbar), the allowed ones aside; ``beyond``: ``[description, right, viewport width]`` of every
            element past the window's right edge outside any such container; ``headings``: h1-h3 whose text is
            wider than their box; ``math``: ``[left gap, right gap, scrolls]`` of each display formula
            (``div.math``) within its block; ``document``: ``[scrollWidth, clientWidth]`` of the page.
        """
        return _layout(self._driver, allowed)

    def element_png(self, selector, path=None):
        """A screenshot of the first element matching a CSS selector on the current page (after :meth:`inspect`).

        Parameters
        ----------
        selector : str
        path : str or os.PathLike or None
            When given, the PNG is also written there.

        Returns
        -------
        bytes
            The PNG.
        """
        from selenium.webdriver.common.by import By

        png = self._driver.find_element(By.CSS_SELECTOR, selector).screenshot_as_png
        if path is not None:
            Path(path).write_bytes(png)
        return png

    def execute(self, script, *args):
        """Run JavaScript on the current page and return its value (selenium's ``execute_script``).

        Parameters
        ----------
        script : str
        *args
            The script's ``arguments``.

        Returns
        -------
        object
        """
        return self._driver.execute_script(script, *args)

    def inspect(self, path, screenshot=None, full=True):
        """Open a page from its ``file://`` URL and report what the browser saw.

        Parameters
        ----------
        path : str or os.PathLike
            The HTML file.
        screenshot : str or os.PathLike or None
            When given, the screenshot is also written there (PNG).
        full : bool
            The screenshot covers the whole page (up to :data:`MAX_SCREENSHOT_HEIGHT`). False: the window
            is grown to the page just the same (the same layout), but only its first ``height`` CSS px are
            captured: enough for the blank check, and far cheaper on a long page (a 1200 x 20000 px capture
            takes about 2.5 s, a 1200 x 900 one 0.1 s).

        Returns
        -------
        PageReport
            The page's errors, images, inline SVGs, text, title, requests and screenshot.

        Raises
        ------
        FileNotFoundError
            When ``path`` is not a file.
        """
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"path: expected an HTML file, got {str(path)!r}")
        self.start()
        d = self._driver
        t0 = time.perf_counter()
        url = path.resolve().as_uri()
        self._drain_logs()
        d.set_window_size(self.width, self.height)
        d.get(url)
        self._wait_images()
        info = d.execute_script("""
            var imgs = Array.from(document.images).map(function (i) {
              return [(i.getAttribute('src') || i.currentSrc || '').slice(0, 80), i.naturalWidth, i.naturalHeight,
                      i.complete];
            });
            var body = document.body;
            return {title: document.title, text: body ? body.innerText : '', images: imgs,
                    svgs: document.getElementsByTagName('svg').length,
                    resources: performance.getEntriesByType('resource').map(function (e) { return e.name; }),
                    errors: window.__errbudget_errors || [],
                    height: Math.max(body ? body.scrollHeight : 0, document.documentElement.scrollHeight)};
        """)
        # grow the window to the page: the window's outer height exceeds the viewport by the frame, if any
        inner = d.execute_script("return window.innerHeight;")
        frame = max(0, self.height - int(inner))
        target = min(MAX_SCREENSHOT_HEIGHT, max(int(info["height"]), 1)) + frame
        if target != self.height:
            d.set_window_size(self.width, target)
        if full:
            png = d.get_screenshot_as_png()
        else:
            clip = {"x": 0, "y": 0, "width": self.width, "height": min(self.height, target), "scale": 1}
            png = base64.b64decode(d.execute_cdp_cmd("Page.captureScreenshot", {"format": "png", "clip": clip})["data"])

        errors = [e["message"] for e in d.get_log("browser") if e.get("level") == "SEVERE"]
        # the hook's errors the browser log has not reported already (e.g. a page's onerror returned true)
        for shown, message in info["errors"]:
            if not any("Uncaught" in c and message in c for c in errors):
                errors.append(shown)
        base = url.split("#", 1)[0]
        seen = set(info["resources"]) | set(self._network_requests())
        requests = sorted(u for u in seen if not u.startswith("data:") and u.split("#", 1)[0] != base)
        if screenshot is not None:
            Path(screenshot).write_bytes(png)
        return PageReport(url=url, title=info["title"], text=info["text"], console_errors=errors,
                          images=[tuple(i) for i in info["images"]], svgs=int(info["svgs"]), requests=requests,
                          screenshot_png=png, blank=png_is_blank(png), seconds=time.perf_counter() - t0)


def _layout(driver, allowed=()):
    return driver.execute_script(LAYOUT_JS, list(allowed))


def inspect_page(path, screenshot=None, width=1200, height=900):
    """Open one page in a fresh headless Chromium and report what it saw (the browser is quit after).

    Parameters
    ----------
    path : str or os.PathLike
        The HTML file (opened from its ``file://`` URL).
    screenshot : str or os.PathLike or None
        When given, the full-page screenshot is also written there (PNG).
    width : int
        Window width (CSS px).
    height : int
        Window height (CSS px) while the page loads; the screenshot is as tall as the page.

    Returns
    -------
    PageReport
        See :class:`PageReport`; its ``seconds`` include the browser's start-up.

    Raises
    ------
    BrowserMissing
        When :func:`find_browser` does.
    FileNotFoundError
        When ``path`` is not a file.
    """
    t0 = time.perf_counter()
    with Browser(width=width, height=height) as b:
        rep = b.inspect(path, screenshot=screenshot)
    rep.seconds = time.perf_counter() - t0
    return rep


@pytest.fixture(scope="module")
def browser():
    """A :class:`Browser` shared by the tests of a module (skipped, or failed under CI, without Chromium).

    Import it into a test module (``from _browser import browser``) and take ``browser`` as an argument.

    Yields
    ------
    Browser
        Started; closed after the module's last test.
    """
    require_browser()
    with Browser() as b:
        yield b
