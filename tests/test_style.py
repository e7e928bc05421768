"""The mechanical part of CONTRIBUTING.md: chapter cells, tags, labels."""

from __future__ import annotations

import json
import re
import statistics
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

MAX_CELL_LINES = 30
MAX_MEDIAN_LINES = 12


RAW_LABEL = re.compile(r"\b(?:fig|tab|eq|alg|sec|case):\s?[A-Za-z_]")
TEXT_LABEL = re.compile(r"\b[Ee]q(?:uation)?s?\.?\s*\(\s*[A-Za-z_][A-Za-z_ ]*\)|\bFig\.\s*row")
FIGURE_CODE = re.compile(r"plt\.(subplots|figure|show)\(|\bfig\s*,\s*ax")


def _cells(path: Path):
    return json.loads(path.read_text())["cells"]


def _code_lines(cell) -> list[str]:
    return [l for l in "".join(cell["source"]).splitlines() if l.strip()]


def _tags(cell) -> set[str]:
    return set(cell.get("metadata", {}).get("tags", []))


def _glue_only(lines: list[str]) -> bool:
    """Every statement is a glue(...) call (continuation lines included)."""
    stmts = [l for l in lines if not l.startswith((" ", "\t", ")")) and not l.startswith("#")]
    return bool(stmts) and all(s.startswith("glue(") for s in stmts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebooks_have_no_outputs(path):
    for cell in _cells(path):
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{path.name}: commit notebooks without outputs"
            assert cell.get("execution_count") is None, f"{path.name}: execution count left in"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_chapters_are_prose_with_short_cells(path):
    code = [c for c in _cells(path) if c["cell_type"] == "code"]
    lengths = [len(_code_lines(c)) for c in code]
    longest = max(lengths, default=0)
    assert longest <= MAX_CELL_LINES, (
        f"{path.name}: a cell of {longest} lines (max {MAX_CELL_LINES})"
    )
    assert statistics.median(lengths) <= MAX_MEDIAN_LINES, f"{path.name}: median cell too long"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_glue_and_figure_cells_are_tagged(path):
    for i, cell in enumerate(_cells(path)):
        if cell["cell_type"] != "code":
            continue
        lines, tags = _code_lines(cell), _tags(cell)
        hidden = tags & {"remove-input", "remove-cell", "hide-input", "hide-cell"}
        if _glue_only(lines):
            assert tags & {"remove-input", "remove-cell"}, f"{path.name} cell {i}: glue-only"
        if any(FIGURE_CODE.search(l) for l in lines):
            assert hidden, f"{path.name} cell {i}: figure code must be hide-input"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_paper_is_cited_by_printed_numbers(path):
    for i, cell in enumerate(_cells(path)):
        text = "".join(cell["source"])
        if cell["cell_type"] == "code":  # captions and titles in code count too
            text = " ".join(re.findall(r"[\"']([^\"']*)[\"']", text))
        raw = RAW_LABEL.findall(text) + TEXT_LABEL.findall(text)
        assert not raw, f"{path.name} cell {i}: LaTeX labels {raw}; use Fig. 5a, Eq. (7), Table I"
