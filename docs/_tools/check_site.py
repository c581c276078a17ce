"""Check the built site as a browser would load it: every local link, image, script and stylesheet of every page
resolves to a file, and every #anchor to an element of its page (run by ``make docs`` after the build)."""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "a" and "name" in attrs:
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            if attrs.get(key) and not (tag == "link" and attrs.get("rel") in ("preconnect", "dns-prefetch")):
                self.refs.append(attrs[key])


def check(site: Path) -> list[str]:
    # the theme's templates copied into _static and the page sources are not pages a reader opens
    pages = {p: _Page() for p in site.rglob("*.html") if not {"_static", "_sources"} & set(p.relative_to(site).parts)}
    for path, page in pages.items():
        page.feed(path.read_text(encoding="utf-8", errors="replace"))
    problems = []
    for path, page in pages.items():
        for ref in page.refs:
            parts = urlsplit(ref)
            if parts.scheme or parts.netloc or ref.startswith(("mailto:", "data:", "javascript:")):
                continue  # external: not this check's business
            target = path if not parts.path else (path.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                problems.append(f"{path.relative_to(site)}: missing {ref}")
            elif parts.fragment and target.suffix == ".html" and target in pages \
                    and unquote(parts.fragment) not in pages[target].ids:
                problems.append(f"{path.relative_to(site)}: no anchor {ref}")
    return problems


if __name__ == "__main__":
    site = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/_build/html")
    found = check(site)
    for line in found:
        print(line)
    pages = len([p for p in site.rglob("*.html") if "_static" not in p.parts])
    print(f"check_site: {pages} pages, {len(found)} broken local links, images or anchors")
    sys.exit(1 if found else 0)
