"""Verdict rules of the reproduction report, and the paper's claims they read."""

from __future__ import annotations

import pytest

from qkinlib import paper, verdict
from qkinlib.verdict import ReproductionTable


def test_rules_match_relatively_bound_one_sided_and_never_count_times_or_formulas():
    assert verdict._match(0.7 * 1.049, 0.7).outcome == "reproduced"
    assert verdict._match(0.7 * 0.951, 0.7).outcome == "reproduced"
    assert verdict._match(0.7 * 1.06, 0.7).outcome == "not reproduced"
    assert verdict._match(0.7 * 1.06, 0.7, rel=0.1).outcome == "reproduced"
    assert verdict._upper_bound(1, 100).outcome == "reproduced"  # far below: never held against
    assert verdict._upper_bound(65_282, 100).outcome == "not reproduced"
    assert verdict._upper_bound(0.05, (0.1, 0.5)).outcome == "reproduced"  # a range: high end
    assert verdict._upper_bound(0.51, (0.1, 0.5)).outcome == "not reproduced"
    v = verdict._wall_time(2100.0, 2100.0)  # never matched, even when equal
    assert v.outcome == "not comparable" and not v.counted and "1" in v.detail
    v = verdict._formula("K = floor(pi/4 sqrt(M/m)) maximises P_K up to one iteration")
    assert v.outcome == "property of the formula" and not v.counted


def test_the_rule_follows_the_kind_of_the_claim():
    assert verdict._rule_for("bins") == "exact"
    assert verdict._rule_for("angle_resolution_deg") == "match"
    assert verdict._rule_for("depth") == verdict._rule_for("accuracy_mm") == "upper bound"
    for key in ("two_dof_time_s", "nelder_mead_s", "two_dof_speedup", "dual_arm_speedup"):
        assert verdict._rule_for(key) == "wall time"
    with pytest.raises(ValueError, match="not checked"):
        verdict._rule_for("tolerance_mm")
    for key, c in paper.CLAIMS.items():
        assert c.key == key and c.kind in paper.KINDS
        assert c.where.startswith(("Sec.", "Fig.", "Table", "abstract"))
    with pytest.raises(ValueError, match="kind"):
        paper.Claim("x", 1.0, "", "Sec. I", "x", "guess")


def test_table_rows_judge_link_and_tally():
    table = ReproductionTable()
    table.add("bins", 512, chapter="03_framework", how="levels")
    table.add("depth", 65_282, chapter="08_hardware", how="transpiled")
    table.add("nelder_mead_s", 0.004, chapter="07_comparative_performance", how="median")
    formula = dict(rule="formula", claim="iteration count", paper_text="K = floor(pi/4 sqrt(M/m))")
    table.add(None, "P_K >= 1 - m/M", chapter="02_quantum_essentials", how="formula", **formula)
    tally = table.tally()
    assert [tally[o] for o in ReproductionTable.OUTCOMES] == [1, 1, 1, 1]
    text = table.markdown().data
    assert "{doc}`ch. 8 <08_hardware>`" in text and "**not reproduced**" in text
    assert "100 (Sec. V-A)" in text
    row = table.add("bfgs_s", None, shown="{glue:text}`x.ipynb::k`", chapter="07", how="median")
    assert row.verdict.outcome == "not comparable" and row.ours.startswith("{glue:text}")


def test_bad_inputs_name_the_parameter():
    with pytest.raises(TypeError, match="ours"):
        verdict._match("0.7", 0.7)
    with pytest.raises(ValueError, match="ours"):
        verdict._match(float("nan"), 0.7)
    with pytest.raises(ValueError, match="paper_value"):
        verdict._match(1.0, 0.0)
    with pytest.raises(ValueError, match="key must be one of"):
        ReproductionTable().add("nonsense", 1, chapter="x", how="y")
    with pytest.raises(ValueError, match="formula"):
        ReproductionTable().add(None, 1, chapter="x", how="y")
    with pytest.raises(ValueError, match="rule"):
        ReproductionTable().add("bins", 512, chapter="x", how="y", rule="close enough")
    row = ReproductionTable().add("bins", 510, chapter="x", how="y", rule="match", rel=0.01)
    assert row.verdict.outcome == "reproduced"
    with pytest.raises(TypeError, match="ours"):
        verdict._match(None, 1.0)
