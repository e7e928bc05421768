"""Tables for the chapters: big integers can be shown compactly, nothing else changes."""

import pytest

from qkinlib.report import markdown_table


def test_scientific_from_shortens_only_big_integers_and_is_checked():
    rows = [{"name": "a", "gates": 3_925_861_049, "qubits": 67, "ok": True, "t": 0.25}]
    full = markdown_table(rows, digits=2).data.splitlines()[-1]
    compact = markdown_table(rows, digits=2, scientific_from=1e6).data.splitlines()[-1]
    assert full == "| a | 3,925,861,049 | 67 | yes | 0.25 |"
    assert compact == "| a | 3.9e+09 | 67 | yes | 0.25 |"
    header = markdown_table(rows, scientific_from=1e6).data.splitlines()[1]
    assert header == "|---|---:|---:|---|---:|"  # numeric columns stay right-aligned
    for bad in (0.5, -1.0, float("inf"), "1e6"):
        with pytest.raises((TypeError, ValueError), match="scientific_from"):
            markdown_table([{"n": 1}], scientific_from=bad)
