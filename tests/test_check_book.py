"""``make check-book`` (tools/check_book.py) on a small site written here; the browser part
needs a Chromium (``$CHROMIUM`` or ``/usr/bin/chromium``) and is skipped without one."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[1] / "tools" / "check_book.py"
spec = importlib.util.spec_from_file_location("check_book", TOOL)
spec.loader.exec_module(check := importlib.util.module_from_spec(spec))
PAGE = '<!DOCTYPE html><html><head><meta charset="utf-8"><title>{}</title></head>'
PAGE += '<body><main><section id="top">{}</section></main></body></html>'
BAD = (
    r"<p>Unrendered \(x^2\) here.</p>"
    '<a href="missing.html">gone</a> <a href="other.html#nowhere">no anchor</a>'
    '<div style="width: 200px; overflow-x: auto"><div style="width: 900px">wide</div></div>'
    '<pre style="width: 200px; overflow-x: auto">' + "x" * 300 + "</pre>"
    '<img src="small.svg" style="width: 200px"><script>console.error("boom")</script>'
    '<img src="https://example.org/remote.png">'
)


def _svg(scale: float) -> str:  # matplotlib's glyphs: a path scaled by 1/64, then by `scale`
    return (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        'width="400pt" height="100pt" viewBox="0 0 400 100">\n<!-- x [m] -->\n'
        f'<g transform="translate(10 90) scale({scale} -{scale})">\n'
        '<defs><path id="g" d="M 0 0 L 10 10" transform="scale(0.015625)"/></defs>\n'
        '<use xlink:href="#g"/>\n</g>\n</svg>\n'
    )


def test_svg_text_size_and_skip_without_chromium(tmp_path, monkeypatch, capsys):
    assert check.svg_min_font(_svg(0.1)) == (10.0, 400.0)
    text = '<svg viewBox="0 0 200 50"><text style="font: 7px \'DejaVu Sans\'">a</text></svg>'
    assert check.svg_min_font(text) == (7.0, 200.0)
    assert check.svg_min_font('<svg viewBox="0 0 10 10"><path d="M 0 0"/></svg>') is None
    monkeypatch.setattr(check, "find_chromium", lambda: None)
    assert check.main([str(tmp_path)]) == 0
    assert "SKIPPED: no Chromium found" in capsys.readouterr().out


def test_findings_on_a_small_site(tmp_path):
    if check.find_chromium() is None:
        pytest.skip("no Chromium")
    good = '<p>Fine text, <a href="other.html#there">a link</a>, <a href="#top">top</a>.</p>'
    pages = {"index": good + '<img src="big.svg" style="width: 400px">', "bad": BAD}
    pages["other"] = '<p id="there">x</p>'
    for name, body in pages.items():
        (tmp_path / f"{name}.html").write_text(PAGE.format(name, body))
    (tmp_path / "big.svg").write_text(_svg(0.1))  # 10 units at 400 px for 400 units: 10 px
    (tmp_path / "small.svg").write_text(_svg(0.1))  # 10 units at 200 px for 400 units: 5 px
    done = subprocess.run(
        [sys.executable, str(TOOL), str(tmp_path)], capture_output=True, text=True, timeout=240
    )
    out = done.stdout
    assert done.returncode == 1, out + done.stderr
    assert "ok   index.html" in out and "ok   other.html" in out
    bad = out.split("FAIL bad.html", 1)[1].split("check-book summary", 1)[0]
    assert "[console]" in bad and "boom" in bad
    assert "blocked non-local request https://example.org/remote.png" in bad
    assert "[tex] raw TeX" in bad and r"\(x^2\)" in bad
    assert "missing.html: no such page" in bad and "no anchor #nowhere in other.html" in bad
    assert bad.count("[scroll]") == 1 and "scrolls sideways by" in bad  # the <pre> may scroll
    assert "small.svg: smallest text 5.0 px" in bad and "big.svg" not in bad
