r"""The built book in a real browser, offline: ``make check-book`` (after ``make book``).

Every page of ``_build/html`` is opened in headless Chromium (the system's, driven by
Playwright for Python: no browser is downloaded) from a local HTTP server on
127.0.0.1; every request to any other address is blocked and reported. After the page
has loaded and MathJax has typeset it, the page fails on:

* ``console``: a console error or an uncaught exception (``pageerror``);
* ``request``: a request to a non-local address (blocked), or a local resource that
  answers 404;
* ``tex``: raw TeX left in the text (``\(``, ``\)``, ``\[``, ``\]``, ``$$``,
  ``\begin{``, ``\end{``) outside code, or a MathJax error box (``mjx-merror``);
* ``scroll``: the page scrolls sideways, or a block in the page's main column does
  (``scrollWidth > clientWidth + 1`` with ``overflow-x`` auto or scroll), unless it is
  an intended scroll container (code, the theme's table scroller);
* ``link``: a local link to a missing page or to an anchor (``#id``) that the target page
  does not have, or a cross-reference to an object the book documents (``qkinlib.*``)
  that renders unlinked (Sphinx could not resolve it);
* ``figure``: an SVG figure whose smallest text is under 9 px as displayed (the smallest
  font size in the SVG, in its own units, times the displayed width over the width of
  its ``viewBox``; Matplotlib's text-as-paths glyph scale counts as a font size). PNG
  figures carry no font size: they are counted and skipped, with a note.

Prints a line per page (and each finding), then a summary; exits 1 on any finding.
Without a Chromium (``$CHROMIUM``, else ``/usr/bin/chromium`` or ``chromium`` on the
PATH) it says so and exits 0: the check is skipped, not passed.

Findings listed in a ``--known FILE`` (lines ``PAGE<TAB>MESSAGE``, ``#`` comments; ``make
check-book`` passes ``.ci/check_book_known.txt``) are printed as known and do not fail
the check; a known line that is no longer found is reported, to be deleted.

Usage: ``python tools/check_book.py [_build/html] [--viewport 1280x900] [--page GLOB]
[--known FILE]``.
"""

from __future__ import annotations

import argparse
import fnmatch
import functools
import http.server
import os
import re
import shutil
import sys
import threading
from collections import Counter
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urljoin, urlparse

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
MIN_FIGURE_PX = 9.0
# Blocks that are meant to scroll sideways when their content is wider than the column.
INTENDED_SCROLL = "pre, div.highlight, .pst-scrollable-table-container, .table-wrapper"
RAW_TEX = r"\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|\\end\{"  # a JavaScript RegExp
SVG_NUMBER = r"(-?\d+(?:\.\d+)?(?:e-?\d+)?)"
SVG_TEXT_SCALE = re.compile(r"scale\(\s*" + SVG_NUMBER + r"(?:[\s,]+" + SVG_NUMBER + r")?\s*\)")
SVG_FONT_SIZE = re.compile(r"font(?:-size)?:\s*(?:[a-z-]+\s+)*" + SVG_NUMBER + r"(px|pt)?", re.I)
TEXT_AS_PATH_EM = 100.0  # matplotlib's TextToPath.FONT_SCALE: glyphs drawn at 100 units/em

# In the page: where the page or one of its main column's blocks scrolls sideways, raw TeX
# in text nodes outside code and math, MathJax errors, every <a href>, every <img>.
PAGE_PROBE = """
async ([intended, rawTex]) => {
  const tex = new RegExp(rawTex);
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    try { await MathJax.startup.promise; } catch (e) {}
  }
  if (document.fonts && document.fonts.ready) { await document.fonts.ready; }
  const describe = (el) => {
    let s = el.tagName.toLowerCase();
    if (el.id) s += '#' + el.id;
    const cls = (el.getAttribute('class') || '').trim().split(/\\s+/).filter(Boolean);
    if (cls.length) s += '.' + cls.slice(0, 3).join('.');
    const sec = el.closest('section[id]');
    return sec ? s + ' in section#' + sec.id : s;
  };
  const out = {scroll: [], text: [], merror: [], links: [], images: [], ids: []};
  const doc = document.scrollingElement || document.documentElement;
  if (doc.scrollWidth > doc.clientWidth + 1) {
    out.scroll.push({what: 'the page itself', extra: doc.scrollWidth - doc.clientWidth});
  }
  const main = document.querySelector('main') || document.querySelector('[role=main]')
    || document.body;
  for (const el of main.querySelectorAll('*')) {
    if (el.clientWidth === 0 || el.scrollWidth <= el.clientWidth + 1) continue;
    const ox = getComputedStyle(el).overflowX;
    if (ox !== 'auto' && ox !== 'scroll') continue;
    if (el.closest(intended)) continue;
    out.scroll.push({what: describe(el), extra: el.scrollWidth - el.clientWidth,
                     text: (el.innerText || '').slice(0, 80)});
  }
  const walker = document.createTreeWalker(main, NodeFilter.SHOW_TEXT);
  const skip = 'script, style, pre, code, textarea, mjx-container, .highlight, kbd, samp';
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const parent = n.parentElement;
    if (!parent || parent.closest(skip)) continue;
    if (n.nodeValue && tex.test(n.nodeValue)) {
      out.text.push({where: describe(parent), text: n.nodeValue.trim().slice(0, 100)});
    }
  }
  for (const el of document.querySelectorAll('mjx-merror')) {
    out.merror.push({where: describe(el), text: (el.getAttribute('data-mjx-error')
      || el.textContent || '').slice(0, 100)});
  }
  for (const a of document.querySelectorAll('a[href]')) {
    out.links.push({href: a.getAttribute('href'), url: a.href});
  }
  for (const img of main.querySelectorAll('img')) {
    const r = img.getBoundingClientRect();
    out.images.push({src: img.currentSrc || img.src, width: r.width,
                     natural: img.naturalWidth, complete: img.complete});
  }
  out.unlinked = [];
  for (const el of main.querySelectorAll('code.xref')) {
    if (!el.closest('a[href]')) out.unlinked.push(el.textContent.trim());
  }
  for (const el of document.querySelectorAll('[id], a[name]')) {
    out.ids.push(el.id || el.getAttribute('name'));
  }
  return out;
}
"""


def find_chromium() -> str | None:
    """``$CHROMIUM``, else ``/usr/bin/chromium``, else ``chromium`` on the PATH."""
    for candidate in (os.environ.get("CHROMIUM"), "/usr/bin/chromium"):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return shutil.which("chromium")


class _Anchors(HTMLParser):
    """Every ``id`` and ``<a name>`` of a page."""

    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for key, value in attrs:
            if value and (key == "id" or (key == "name" and tag == "a")):
                self.ids.add(value)


@functools.cache
def page_anchors(path: Path) -> frozenset[str]:
    """The anchors of a local HTML file, as written (no script runs)."""
    parser = _Anchors()
    parser.feed(path.read_text(errors="replace"))
    return frozenset(parser.ids)


@functools.cache
def documented_objects(html: Path) -> dict[str, str]:
    """``{name: qkinlib.module.name}`` of every object the book's API pages document.

    A cross-reference to one of these that renders as plain code (``code.xref`` with no
    link) is a broken reference: Sphinx could not resolve it, and the config's
    ``nitpick_ignore_regex`` keeps that from failing the build.
    """
    out: dict[str, str] = {}
    for page in sorted(html.rglob("*.html")):
        if "_static" in page.parts or "_sources" in page.parts:
            continue
        for anchor in page_anchors(page):
            if anchor.startswith("qkinlib."):
                out.setdefault(anchor, anchor)
                out.setdefault(anchor.rsplit(".", 1)[-1], anchor)
    return out


def svg_min_font(svg: str) -> tuple[float, float] | None:
    """``(smallest font size, viewBox width)`` of an SVG, in the SVG's own units.

    Text as ``<text>`` gives its ``font-size`` (or the ``font:`` shorthand); text drawn as
    glyph paths (Matplotlib's default) gives the glyphs' scale times 100 units per em.
    ``None`` when the SVG has no text or no width.
    """
    m = re.search(r'viewBox="\s*[-\d.e]+[\s,]+[-\d.e]+[\s,]+([\d.e]+)', svg)
    width = float(m.group(1)) if m else None
    if width is None:
        m = re.search(r'<svg[^>]*\swidth="([\d.]+)', svg)
        width = float(m.group(1)) if m else None
    sizes = []
    for m in re.finditer(r"<text\b[^>]*>", svg):
        found = SVG_FONT_SIZE.search(m.group(0)) or re.search(
            r'font-size="' + SVG_NUMBER, m.group(0)
        )
        if found:
            sizes.append(float(found.group(1)))
    # Matplotlib text as paths: "<!-- label -->" then the glyphs, each group or glyph
    # placed with translate(...) scale(s -s) at s = font size / 100.
    for block in re.split(r"<!--", svg)[1:]:
        body = block.split("-->", 1)[-1]
        body = body.split("<!--", 1)[0]
        if "<use" not in body:
            continue
        placed = re.findall(r'<(?:g|use)\b[^>]*\stransform="([^"]*)"', body)  # not glyph defs
        scales = [abs(float(s.group(1))) for t in placed for s in SVG_TEXT_SCALE.finditer(t)]
        scales = [s for s in scales if 0 < s < 1]
        if scales:
            sizes.append(min(scales) * TEXT_AS_PATH_EM)
    if not sizes or not width:
        return None
    return min(sizes), width


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class _Server(http.server.ThreadingHTTPServer):
    daemon_threads = True

    def handle_error(self, request, client_address):
        pass  # the browser closing a connection early (a page closed mid-load) is no error


def serve(directory: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    """A local HTTP server of ``directory`` on 127.0.0.1 (a free port)."""
    handler = functools.partial(_Quiet, directory=str(directory))
    server = _Server(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


def local_file(html: Path, base: str, url: str) -> Path | None:
    """The file of ``html`` a local URL names (``dir/`` is ``dir/index.html``), else None."""
    if not url.startswith(base):
        return None
    path = unquote(urlparse(url).path).lstrip("/")
    target = html / path
    if path == "" or path.endswith("/") or target.is_dir():
        target = target / "index.html"
    return target


def check_page(page, html: Path, base: str, rel: str, notes: Counter) -> list[tuple[str, str]]:
    """Open one page; the findings as ``(kind, message)``."""
    findings: list[tuple[str, str]] = []
    console, blocked, missing = [], [], []
    page.on(
        "console",
        lambda msg: console.append(msg.text) if msg.type == "error" else None,
    )
    page.on("pageerror", lambda err: console.append(f"uncaught: {err}"))
    page.on(
        "response",
        lambda r: (
            missing.append(f"{r.status} {r.url}")
            if r.status >= 400 and r.url.startswith(base)
            else None
        ),
    )
    page.blocked = blocked  # the context's router appends here
    source = (html / rel).read_text(errors="replace")
    refresh = re.search(r'http-equiv="refresh"[^>]*content="\d+;\s*url=([^"]+)"', source, re.I)
    if refresh:  # a redirect page (the book's index.html): its target must exist
        target = local_file(html, base, urljoin(urljoin(base, rel), refresh.group(1)))
        if target is None or not target.is_file():
            findings.append(("link", f"redirect to {refresh.group(1)}: no such page"))
        notes["redirect pages checked for their target only"] += 1
        return findings
    url = urljoin(base, rel)
    page.goto(url, wait_until="load", timeout=60_000)
    probe = page.evaluate(PAGE_PROBE, [INTENDED_SCROLL, RAW_TEX])
    page.wait_for_load_state("networkidle", timeout=30_000)
    findings += [("console", text) for text in console]
    findings += [("request", f"blocked non-local request {u}") for u in blocked]
    findings += [("request", f"local resource missing: {m}") for m in missing]
    for hit in probe["text"]:
        findings.append(("tex", f'raw TeX in {hit["where"]}: "{hit["text"]}"'))
    for hit in probe["merror"]:
        findings.append(("tex", f"MathJax error in {hit['where']}: {hit['text']!r}"))
    for hit in probe["scroll"]:
        text = f" ({hit['text']!r})" if hit.get("text") else ""
        findings.append(("scroll", f"{hit['what']} scrolls sideways by {hit['extra']} px{text}"))
    own_ids = set(probe["ids"])
    seen = set()
    for link in probe["links"]:
        href, target_url = link["href"], link["url"]
        if href in seen or not target_url.startswith(base):
            continue
        seen.add(href)
        target = local_file(html, base, target_url.split("#")[0])
        if target is None or not target.is_file():
            findings.append(("link", f"{href}: no such page"))
            continue
        fragment = unquote(urlparse(target_url).fragment)
        if not fragment:
            continue
        same = target.resolve() == (html / rel).resolve()
        anchors = own_ids if same else page_anchors(target.resolve())
        if fragment not in anchors:
            findings.append(("link", f"{href}: no anchor #{fragment} in {target.name}"))
    documented = documented_objects(html)
    for name in sorted(set(probe["unlinked"])):
        full = documented.get(name) or documented.get(name.rsplit(".", 1)[-1])
        if full and (name == full or full.endswith("." + name)):
            findings.append(("link", f"{name}: not linked, though the book documents {full}"))
    for img in probe["images"]:
        src = img["src"]
        path = local_file(html, base, src.split("#")[0].split("?")[0])
        if path is None or not path.is_file():
            continue  # a missing image is reported as a missing local resource
        if path.suffix.lower() == ".svg":
            found = svg_min_font(path.read_text(errors="replace"))
            if found is None or not img["width"]:
                continue
            size, width = found
            shown = size * img["width"] / width
            if shown < MIN_FIGURE_PX:
                findings.append(
                    (
                        "figure",
                        f"{path.name}: smallest text {shown:.1f} px as displayed "
                        f"({size:g} units at {img['width']:.0f} px for a {width:g}-unit width)",
                    )
                )
        elif path.suffix.lower() in (".png", ".jpg", ".jpeg", ".gif", ".webp"):
            notes["raster figures not measured (no font size in the file)"] += 1
    return findings


def main(argv: list[str]) -> int:
    """Check every page; the report on stdout; 1 on any finding, 0 when skipped."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("html", nargs="?", default=str(ROOT / "_build" / "html"))
    ap.add_argument("--viewport", default="1280x900", help="WIDTHxHEIGHT in CSS px")
    ap.add_argument("--page", action="append", help="only pages matching this glob")
    ap.add_argument("--known", help="findings not to fail on: lines PAGE<TAB>MESSAGE")
    args = ap.parse_args(argv)
    html = Path(args.html).resolve()
    known: set[tuple[str, str]] = set()
    if args.known and Path(args.known).is_file():
        for line in Path(args.known).read_text().splitlines():
            if line.strip() and not line.startswith("#") and "\t" in line:
                page_name, message = line.split("\t", 1)
                known.add((page_name.strip(), message.strip()))
    known_seen: set[tuple[str, str]] = set()
    chromium = find_chromium()
    if chromium is None:
        print(
            "check-book: SKIPPED: no Chromium found (set CHROMIUM=/path/to/chromium or "
            "install one, e.g. apt-get install chromium); the book was not checked"
        )
        return 0
    if not (html / "index.html").is_file():
        print(f"check-book: no built book at {html} (run `make book` first)", file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright

    pages = sorted(
        p.relative_to(html).as_posix()
        for p in html.rglob("*.html")
        if not ({"_static", "_sources", "_images"} & set(p.relative_to(html).parts))
    )
    if args.page:
        pages = [p for p in pages if any(fnmatch.fnmatch(p, g) for g in args.page)]
    width, height = (int(v) for v in args.viewport.lower().split("x"))
    server, base = serve(html)
    totals: Counter = Counter()
    notes: Counter = Counter()
    failed_pages = 0
    print(f"check-book: {len(pages)} pages of {html} in {chromium} at {width}x{height}")
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=chromium, headless=True, args=CHROMIUM_ARGS
            )
            context = browser.new_context(viewport={"width": width, "height": height})
            current = {"page": None}

            def route(route):
                request_url = route.request.url
                if request_url.startswith(base) or request_url.startswith(("data:", "blob:")):
                    route.continue_()
                    return
                page = current["page"]
                if page is not None:
                    page.blocked.append(request_url)
                route.abort()

            context.route("**/*", route)
            for rel in pages:
                page = context.new_page()
                page.blocked = []
                current["page"] = page
                try:
                    findings = check_page(page, html, base, rel, notes)
                except Exception as exc:  # a page that does not load is a finding
                    findings = [("console", f"the page did not load: {exc}")]
                finally:
                    page.close()
                expected = [(k, m) for k, m in findings if (rel, m) in known]
                known_seen.update((rel, m) for _, m in expected)
                for kind, message in expected:
                    print(f"known {rel}: [{kind}] {message}")
                findings = [(k, m) for k, m in findings if (rel, m) not in known]
                kinds = Counter(kind for kind, _ in findings)
                totals.update(kinds)
                if findings:
                    failed_pages += 1
                    summary = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))
                    print(f"FAIL {rel}: {summary}")
                    for kind, message in findings:
                        print(f"     [{kind}] {message}")
                else:
                    print(f"ok   {rel}")
            browser.close()
    finally:
        server.shutdown()
    print("check-book summary:")
    print(f"  pages checked: {len(pages)}, with findings: {failed_pages}")
    for kind in ("console", "request", "tex", "scroll", "link", "figure"):
        print(f"  {kind:8s} {totals.get(kind, 0)}")
    for note, n in sorted(notes.items()):
        print(f"  note: {n} {note}")
    if known:
        print(f"  known (listed in {args.known}, not failing): {len(known_seen)}")
    checked = {rel for rel in pages}
    for page_name, message in sorted(known - known_seen):
        if page_name in checked:
            print(f"  known finding no longer found, delete it from {args.known}: {message}")
    return 1 if failed_pages else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
