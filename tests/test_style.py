"""The mechanical part of CONTRIBUTING.md: chapter cells, tags, labels."""

import json
import re
import statistics
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
MAX_CELL_LINES, MAX_MEDIAN_LINES = 30, 12
RAW_LABEL = re.compile(r"\b(?:fig|tab|eq|alg|sec|case):\s?[A-Za-z_]")
TEXT_LABEL = re.compile(r"\b[Ee]q(?:uation)?s?\.?\s*\(\s*[A-Za-z_][A-Za-z_ ]*\)|\bFig\.\s*row")
FIGURE_CODE = re.compile(r"plt\.(subplots|figure|show)\(|\bfig\s*,\s*ax")


def _glue_only(lines: list[str]) -> bool:
    """Every statement is a glue(...) call (continuation lines included)."""
    stmts = [l for l in lines if not l.startswith((" ", "\t", ")", "#"))]
    return bool(stmts) and all(s.startswith("glue(") for s in stmts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_chapter_cells(path):
    lengths = []
    for i, cell in enumerate(json.loads(path.read_text())["cells"]):
        where, text = f"{path.name} cell {i}", "".join(cell["source"])
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{where}: commit notebooks without outputs"
            assert cell.get("execution_count") is None, f"{where}: execution count left in"
            lines = [l for l in text.splitlines() if l.strip()]
            lengths.append(len(lines))
            assert len(lines) <= MAX_CELL_LINES, (
                f"{where}: {len(lines)} lines (max {MAX_CELL_LINES})"
            )
            tags = set(cell.get("metadata", {}).get("tags", []))
            if _glue_only(lines):
                assert tags & {"remove-input", "remove-cell"}, f"{where}: glue-only"
            if any(FIGURE_CODE.search(l) for l in lines):
                hidden = tags & {"remove-input", "remove-cell", "hide-input", "hide-cell"}
                assert hidden, f"{where}: figure code must be hide-input"
            text = " ".join(re.findall(r"[\"']([^\"']*)[\"']", text))  # captions, titles
        raw = RAW_LABEL.findall(text) + TEXT_LABEL.findall(text)
        assert not raw, f"{where}: LaTeX labels {raw}; use Fig. 5a, Eq. (7), Table I"
    assert statistics.median(lengths or [0]) <= MAX_MEDIAN_LINES, f"{path.name}: median too long"
