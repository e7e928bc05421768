"""A private two-page book (a page with the ``ket`` macros and citations, a notebook gluing
a bare figure and one via ``figure_image``) built as ``make book`` builds the real one, under
``MPLBACKEND=Agg`` (about 20 s): nothing remote, local MathJax, images, author-year labels."""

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

Inline $\ket{\psi} = \alpha\ket{0} + \beta\ket{1}$ and displayed
$$P_K = \braket{\psi_K}{\Pi\,\psi_K} = \sin^2((2K+1)\theta), \qquad \bra{s} D \ket{s} = 1 .$$

Grover search {cite:p}`grover1996fast` and its tight bounds {cite:p}`boyer1998tight`.

```{bibliography}
```
"""
FIGURE = 'fig, ax = plt.subplots(figsize=(4, 3))\nax.plot([0, 1, 2], {})\nax.set_xlabel("x [m]")\n'
CELLS = [
    "import matplotlib.pyplot as plt\nfrom myst_nb import glue\n"
    "from qkinlib.plotting import apply_style, figure_image\napply_style()",
    FIGURE.format([0, 1, 4]) + 'glue("fig_plain", fig, display=False)\nplt.close(fig)',
    FIGURE.format([4, 1, 0]) + 'glue("fig_svg", figure_image(fig), display=False)',
]
TOC = "format: jb-book\nroot: book/index\nchapters:\n  - file: book/figures\n"
MARKDOWN = "# Figures\n\nWith $\\ket{k}$ one configuration:\n" + "".join(
    f"\n```{{glue:figure}} {key}\n:name: {key.replace('_', '-')}\n\nA figure glued {how}.\n```\n"
    for key, how in (("fig_plain", "as the matplotlib object"), ("fig_svg", "via figure_image"))
)


class _Resources(HTMLParser):  # (tag, src/href) of scripts, links and images; inline scripts
    def __init__(self, html: str):
        super().__init__()
        self.refs, self.inline_scripts, self._in_script = [], [], False
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self._in_script = tag == "script" and "src" not in a
        rels = ("stylesheet", "preload", "icon", "modulepreload")
        if tag == "link" and a.get("href") and any(r in a.get("rel", "") for r in rels):
            self.refs.append((tag, a["href"]))
        elif tag in ("script", "img", "source", "iframe") and a.get("src"):
            self.refs.append((tag, a["src"]))

    def handle_endtag(self, tag):
        self._in_script = self._in_script and tag != "script"

    def handle_data(self, data):
        self.inline_scripts += [data] * self._in_script


def _local(html_file: Path, ref: str) -> Path:
    return (html_file.parent / ref.split("#")[0].split("?")[0]).resolve()


def _remote_in_css(css: Path, seen: set[Path]) -> list[str]:
    if css in seen or not css.is_file():
        return []
    seen.add(css)
    found = []
    for m in CSS_URL.finditer(css.read_text(errors="replace")):
        ref = m.group(1) or m.group(2)
        if REMOTE.match(ref):
            found.append(f"{css.name}: {ref}")
        elif ref.endswith(".css") and not ref.startswith("data:"):
            found += _remote_in_css((css.parent / ref.split("?")[0]).resolve(), seen)
    return found


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    src = tmp_path_factory.mktemp("offline_book")
    for name in ("book/_ext", "book/_static", "_config.yml", "book/references.bib"):
        (shutil.copytree if (ROOT / name).is_dir() else shutil.copy)(ROOT / name, src / name)
    (src / "book" / "index.md").write_text(PAGE)
    (src / "toc.yml").write_text(TOC)
    v4 = nbformat.v4
    nb = v4.new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    nb.cells = [v4.new_markdown_cell(MARKDOWN), *map(v4.new_code_cell, CELLS)]
    nbformat.write(nb, src / "book" / "figures.ipynb")
    env = dict(os.environ, MPLBACKEND="Agg", HOME=str(src / "home"))
    cmd = [str(Path(sys.executable).parent / "jupyter-book"), "build", str(src), "-W", "-n"]
    cmd += ["--toc", str(src / "toc.yml"), "--config", str(src / "_config.yml"), "--keep-going"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]
    return src / "_build" / "html"


def test_no_page_loads_anything_from_the_network_and_scripts_run_once(built):
    pages = sorted(p for p in built.rglob("*.html") if "_static" not in p.parts)
    assert {p.name for p in pages} >= {"index.html", "figures.html"}
    remote, missing, stylesheets = [], [], set()
    for page in pages:
        parser = _Resources(page.read_text())
        for tag, ref in parser.refs:
            if REMOTE.match(ref):
                remote.append(f"{page.name}: <{tag}> {ref}")
            elif not ref.startswith("data:"):
                if not _local(page, ref).is_file():
                    missing.append(f"{page.name}: <{tag}> {ref}")
                if tag == "link" and ref.split("?")[0].endswith(".css"):
                    stylesheets.add(_local(page, ref))
        for script in parser.inline_scripts:  # e.g. a loader that injects a CDN script
            remote += [f"{page.name}: inline {u}" for u in re.findall(r"https?://\S+", script)]
        # Sphinx 7 repeats scripts registered after the builder started (sphinx-thebe's
        # `const THEBE_JS_URL = ...`): twice is a SyntaxError in the browser on every page.
        scripts = [s.strip() for s in parser.inline_scripts if s.strip()]
        repeated = sorted({s[:60] for s in scripts if scripts.count(s) > 1})
        assert not repeated, f"{page.name}: inline scripts repeated: {repeated}"
    seen: set[Path] = set()
    for css in sorted(stylesheets):
        remote += _remote_in_css(css, seen)
    assert stylesheets, "the pages load no stylesheet at all: the parser missed them"
    assert not remote, "remote resources:\n" + "\n".join(remote)
    assert not missing, "local resources missing from the build:\n" + "\n".join(missing)


def test_mathjax_citations_figures_and_launch_buttons(built):
    html = (built / "book" / "index.html").read_text()
    scripts = re.findall(r'<script[^>]+src="([^"]*mathjax[^"]*)"', html)
    assert scripts and all("_static/mathjax/" in s for s in scripts), scripts
    mathjax = built / "_static" / "mathjax"
    assert (mathjax / "tex-chtml.js").stat().st_size > 100_000
    assert len(list((mathjax / "output" / "chtml" / "fonts").rglob("*.woff"))) > 10
    assert r"\\left\\lvert #1 \\right\\rangle" in html  # \ket, as _config.yml defines it
    assert "braket" in html and r"\ket{\psi}" in html
    assert "Boyer et al., 1998" in html and "Grover, 1996" in html
    assert "BBH" not in html and "Hoyer" not in html and "Høyer" in html  # decoded LaTeX
    html = (built / "book" / "figures.html").read_text()
    assert "<Figure size" not in html and "&lt;Figure size" not in html
    images = re.findall(r'<img[^>]+src="([^"]+)"', html)
    images = [src for src in images if "_static/" not in src]  # the theme's (Binder logo)
    assert sorted(Path(src).suffix for src in images) == [".png", ".svg"], images
    for src in images:
        assert _local(built / "book" / "figures.html", src).stat().st_size > 1000
    assert "https://mybinder.org/v2/gh/" in html  # a notebook page links to Binder
    assert "thebe-launch" not in html and "thebelab" not in html.lower()
