"""Check the links of the built documentation: every internal link and anchor resolves; list the external ones.

Usage: ``python docs/check_links.py docs/_build/html`` (``make docs`` runs it). Exits with 1 and
prints each broken internal link (the page, the target) when there is one; prints the number of
pages, of internal links checked and the external addresses (not fetched: the build is offline).
"""
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        for key in ("href", "src"):
            if a.get(key) and not (tag == "link" and a.get("rel") == "preload"):
                self.links.append(a[key])


def check(root):
    """``(pages, internal, broken, external)`` of the HTML tree at ``root``."""
    root = Path(root).resolve()
    pages = {p: _Page() for p in root.rglob("*.html") if "_static" not in p.relative_to(root).parts}
    for p, parser in pages.items():
        parser.feed(p.read_text(encoding="utf-8", errors="replace"))
    broken, external, internal = [], set(), 0
    for p, parser in pages.items():
        for link in parser.links:
            url = urlparse(link)
            if url.scheme in ("http", "https"):
                external.add(link)
                continue
            if url.scheme in ("mailto", "data", "javascript") or link.startswith("#") and len(link) == 1:
                continue
            internal += 1
            path, frag = unquote(url.path), url.fragment  # a query (?digest=...) is not part of the file
            target = (p.parent / path).resolve() if path else p
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append((p.relative_to(root), link))
            elif frag and target.suffix == ".html" and frag not in pages.get(target, _Page()).ids:
                broken.append((p.relative_to(root), link))
    return len(pages), internal, broken, sorted(external)


def main(argv):
    pages, internal, broken, external = check(argv[1] if len(argv) > 1 else "docs/_build/html")
    print(f"check_links: {pages} pages, {internal} internal links and anchors, {len(broken)} broken")
    for page, link in broken:
        print(f"  broken: {page}: {link}")
    print(f"external links ({len(external)}, not fetched):")
    for link in external:
        print(f"  {link}")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
