"""A private book, built as ``make book`` builds the real one, reads offline and shows images.

One build (about 20 s) of a two-page book from the repository's own ``_config.yml``,
bibliography and extensions: a Markdown page with equations (the ``ket``/``bra``/
``braket`` macros) and citations, and a small notebook that glues two figures, one as the
bare matplotlib figure and one through :func:`qkinlib.plotting.figure_image`. The build
runs with ``MPLBACKEND=Agg``, as pytest and many CI machines set it.

Checked on the HTML it writes:

* no page loads a remote script, stylesheet, font or image: every ``src``/``href`` of a
  ``script``, ``link`` and ``img`` is local, and so is every ``url()`` and ``@import`` in
  the stylesheets they load (followed transitively);
* MathJax is served from the book's ``_static`` with the macros configured;
* both glued figures are images, never the text ``<Figure size ... with 1 Axes>``;
* the bibliography labels are author-year, as the text cites ("Boyer et al., 1998"),
  with names decoded from LaTeX.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
REMOTE = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:)?//", re.IGNORECASE)  # http://, https://, //cdn
CSS_URL = re.compile(r"""url\(\s*['"]?([^'")]+)['"]?\s*\)|@import\s+['"]([^'"]+)['"]""")

PAGE = r"""# Offline page

Inline math $\ket{\psi} = \alpha\ket{0} + \beta\ket{1}$ and a display equation

$$
P_K = \braket{\psi_K}{\Pi\,\psi_K} = \sin^2((2K+1)\theta), \qquad \bra{s} D \ket{s} = 1 .
$$

Grover search {cite:p}`grover1996fast` and its tight bounds {cite:p}`boyer1998tight`.

```{bibliography}
```
"""

TOC = """format: jb-book
root: book/index
chapters:
  - file: book/figures
"""

CELLS = [
    "import matplotlib.pyplot as plt\nfrom myst_nb import glue\n\n"
    "from qkinlib.plotting import apply_style, figure_image\n\napply_style()",
    "fig, ax = plt.subplots(figsize=(4, 3))\nax.plot([0, 1, 2], [0, 1, 4])\n"
    'ax.set_xlabel("x [m]")\nglue("fig_plain", fig, display=False)\nplt.close(fig)',
    "fig, ax = plt.subplots(figsize=(4, 3))\nax.plot([0, 1, 2], [4, 1, 0])\n"
    'ax.set_xlabel("x [m]")\nglue("fig_svg", figure_image(fig), display=False)',
]
MARKDOWN = r"""# Figures

With $\ket{k}$ one configuration:

```{glue:figure} fig_plain
:name: fig-plain

A figure glued as the matplotlib object.
```

```{glue:figure} fig_svg
:name: fig-svg

A figure glued through `figure_image`.
```
"""


class _Resources(HTMLParser):
    """Collects the ``src``/``href`` of scripts, links and images, and inline scripts."""

    def __init__(self):
        super().__init__()
        self.refs: list[tuple[str, str]] = []
        self.inline_scripts: list[str] = []
        self._in_script = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "script":
            self._in_script = "src" not in a
            if a.get("src"):
                self.refs.append((tag, a["src"]))
        elif tag == "link" and a.get("href"):
            rel = a.get("rel", "")
            if any(r in rel for r in ("stylesheet", "preload", "icon", "modulepreload")):
                self.refs.append((tag, a["href"]))
        elif tag in ("img", "source", "iframe") and a.get("src"):
            self.refs.append((tag, a["src"]))

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = False

    def handle_data(self, data):
        if self._in_script:
            self.inline_scripts.append(data)


def _write_book(src: Path) -> None:
    (src / "book").mkdir(parents=True)
    shutil.copy(ROOT / "_config.yml", src / "_config.yml")
    shutil.copy(ROOT / "book" / "references.bib", src / "book" / "references.bib")
    shutil.copytree(ROOT / "book" / "_ext", src / "book" / "_ext")
    shutil.copytree(ROOT / "book" / "_static", src / "book" / "_static")
    (src / "book" / "index.md").write_text(PAGE)
    (src / "toc.yml").write_text(TOC)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(MARKDOWN)]
    nb.cells += [nbformat.v4.new_code_cell(c) for c in CELLS]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(nb, src / "book" / "figures.ipynb")


def _local(html_file: Path, ref: str) -> Path:
    return (html_file.parent / ref.split("#")[0].split("?")[0]).resolve()


def _remote_in_css(css: Path, seen: set[Path]) -> list[str]:
    if css in seen or not css.is_file():
        return []
    seen.add(css)
    found = []
    for m in CSS_URL.finditer(css.read_text(errors="replace")):
        ref = m.group(1) or m.group(2)
        if ref.startswith("data:"):
            continue
        if REMOTE.match(ref):
            found.append(f"{css.name}: {ref}")
        elif ref.endswith(".css"):
            found += _remote_in_css((css.parent / ref.split("?")[0]).resolve(), seen)
    return found


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    src = tmp_path_factory.mktemp("offline_book")
    _write_book(src)
    env = dict(os.environ, MPLBACKEND="Agg", HOME=str(src / "home"))
    log = src / "build.log"
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    with open(log, "w") as out:
        done = subprocess.run(
            [str(jupyter_book), "build", str(src), "--toc", str(src / "toc.yml")]
            + ["--config", str(src / "_config.yml"), "-W", "-n", "--keep-going"],
            stdout=out,
            stderr=subprocess.STDOUT,
            env=env,
            timeout=300,
        )
    assert done.returncode == 0, log.read_text()[-4000:]
    return src / "_build" / "html"


def test_no_page_loads_anything_from_the_network(built):
    pages = sorted(p for p in built.rglob("*.html") if "_static" not in p.parts)
    assert {p.name for p in pages} >= {"index.html", "figures.html"}
    remote, missing, stylesheets = [], [], set()
    for page in pages:
        parser = _Resources()
        parser.feed(page.read_text())
        for tag, ref in parser.refs:
            if REMOTE.match(ref):
                remote.append(f"{page.name}: <{tag}> {ref}")
            elif not ref.startswith("data:"):
                if not _local(page, ref).is_file():
                    missing.append(f"{page.name}: <{tag}> {ref}")
                if tag == "link" and ref.split("?")[0].endswith(".css"):
                    stylesheets.add(_local(page, ref))
        for script in parser.inline_scripts:  # e.g. a loader that injects a CDN script
            remote += [
                f"{page.name}: inline script {u}" for u in re.findall(r"https?://\S+", script)
            ]
    seen: set[Path] = set()
    for css in sorted(stylesheets):
        remote += _remote_in_css(css, seen)
    assert stylesheets, "the pages load no stylesheet at all: the parser missed them"
    assert not remote, "remote resources:\n" + "\n".join(remote)
    assert not missing, "local resources missing from the build:\n" + "\n".join(missing)


def test_mathjax_is_served_from_static_with_the_macros(built):
    html = (built / "book" / "index.html").read_text()
    scripts = re.findall(r'<script[^>]+src="([^"]*mathjax[^"]*)"', html)
    assert scripts and all("_static/mathjax/" in s for s in scripts), scripts
    assert (built / "_static" / "mathjax" / "tex-chtml.js").stat().st_size > 100_000
    fonts = list((built / "_static" / "mathjax" / "output" / "chtml" / "fonts").rglob("*.woff"))
    assert len(fonts) > 10
    assert r"\\left\\lvert #1 \\right\\rangle" in html  # \ket, as _config.yml defines it
    assert "braket" in html and r"\ket{\psi}" in html


def test_glued_figures_are_images_under_mplbackend_agg(built):
    html = (built / "book" / "figures.html").read_text()
    assert "<Figure size" not in html and "&lt;Figure size" not in html
    images = re.findall(r'<img[^>]+src="([^"]+)"', html)
    images = [src for src in images if "_static/" not in src]  # the theme's (Binder logo)
    assert len(images) == 2, images
    kinds = sorted(Path(src).suffix for src in images)
    assert kinds == [".png", ".svg"], kinds
    for src in images:
        assert _local(built / "book" / "figures.html", src).stat().st_size > 1000


def test_bibliography_labels_are_author_year(built):
    html = (built / "book" / "index.html").read_text()
    assert "Boyer et al., 1998" in html and "Grover, 1996" in html
    assert "BBH" not in html and "Hoyer" not in html
    assert "Høyer" in html


def test_every_inline_script_once(built):
    # Sphinx 7 repeats scripts registered after the builder started (sphinx-thebe's
    # `const THEBE_JS_URL = ...`): twice is a SyntaxError in the browser on every page.
    for page in sorted(p for p in built.rglob("*.html") if "_static" not in p.parts):
        parser = _Resources()
        parser.feed(page.read_text())
        scripts = [s.strip() for s in parser.inline_scripts if s.strip()]
        repeated = sorted({s[:60] for s in scripts if scripts.count(s) > 1})
        assert not repeated, f"{page.name}: inline scripts repeated: {repeated}"


def test_launch_buttons_are_links_only(built):
    html = (built / "book" / "figures.html").read_text()
    assert "https://mybinder.org/v2/gh/" in html  # a notebook page links to Binder
    assert "thebe-launch" not in html and "thebelab" not in html.lower()
