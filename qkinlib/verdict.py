"""Verdicts as code: how a number we measure is judged against the paper's.

Rules (default from the claim's ``kind`` in :mod:`qkinlib.paper`): ``"match"`` within a
relative 5 % (the paper rounds), ``"exact"`` (counts), ``"upper bound"`` (a range: its
high end), ``"wall time"`` (not comparable) and ``"formula"`` (true by construction).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from . import paper
from .report import format_value, markdown_table
from .validation import choice, real, text

__all__ = ["ReproductionTable"]

_OUTCOMES = ("reproduced", "not reproduced", "not comparable", "property of the formula")
_RELATIVE_TOLERANCE = 0.05


@dataclass(frozen=True)
class Verdict:
    """Outcome of one rule: ``outcome`` (one of ``OUTCOMES``), ``rule`` and ``detail``."""

    outcome: str
    rule: str
    detail: str

    @property
    def counted(self) -> bool:
        """True for "reproduced" and "not reproduced" (a measurement)."""
        return self.outcome in _OUTCOMES[:2]


def _judged(ok: bool, rule: str, detail: str) -> Verdict:
    return Verdict(_OUTCOMES[0] if ok else _OUTCOMES[1], rule, detail)


def _match(ours, paper_value, *, rel: float = _RELATIVE_TOLERANCE) -> Verdict:
    o, p, rel = real(ours, "ours"), real(paper_value, "paper_value"), real(rel, "rel", low=0.0)
    if p == 0.0:
        raise ValueError("paper_value must be non-zero for a relative match")
    detail = f"ours / paper = {format_value(o / p, 4)} (tolerance {100 * rel:g} %)"
    return _judged(abs(o / p - 1.0) <= rel, "match", detail)


def _exact(ours, paper_value) -> Verdict:
    ok = real(ours, "ours") == real(paper_value, "paper_value")
    return _judged(ok, "exact", "equal" if ok else "differ")


def _upper_bound(ours, bound) -> Verdict:
    o = real(ours, "ours")
    b = real(bound[1] if isinstance(bound, tuple) else bound, "bound")
    detail = "at or below the bound" if o <= b else f"ours / bound = {format_value(o / b, 3)}"
    return _judged(o <= b, "upper bound", detail)


def _wall_time(ours, paper_value) -> Verdict:
    """Never matched; the detail states the ratio (``ours=None``: a value quoted elsewhere)."""
    p = real(paper_value, "paper_value")
    detail = "different hardware and software"
    if ours is not None:
        ratio = real(ours, "ours") / p if p else math.inf
        detail = f"ours / paper = {format_value(ratio, 2)}; {detail}"
    return Verdict(_OUTCOMES[2], "wall time", detail)


def _formula(statement) -> Verdict:
    text(statement, "statement")
    return Verdict(_OUTCOMES[3], "formula", "holds by construction")


_RULES = {"match": _match, "exact": _exact, "upper bound": _upper_bound, "wall time": _wall_time}
_BY_KIND = {
    "value": "match",
    "count": "exact",
    "upper bound": "upper bound",
    "wall time": "wall time",
    "time ratio": "wall time",
}


def _rule_for(key: str) -> str:
    """The rule name for claim ``key``, from its kind (``ValueError`` for a setting)."""
    kind = paper.claim(key).kind
    if kind not in _BY_KIND:
        raise ValueError(f"claim {key!r} is a {kind}, which the paper chose; it is not checked")
    return _BY_KIND[kind]


@dataclass(frozen=True)
class Row:
    """One claim beside our value: the table's texts and the :class:`Verdict`."""

    claim: str
    paper: str
    ours: str
    how: str
    chapter: str
    verdict: Verdict

    def cells(self) -> dict:
        """The row as table cells (the chapter as a short ``{doc}`` link, "ch. 8")."""
        number = self.chapter.split("_", 1)[0].lstrip("0") or self.chapter
        return {
            "claim": self.claim,
            "paper": self.paper,
            "ours": self.ours,
            "how we obtained it": self.how,
            "derived in": f"{{doc}}`ch. {number} <{self.chapter}>`",
            "verdict": f"**{self.verdict.outcome}** ({self.verdict.detail})",
        }


class ReproductionTable:
    """The rows of the reproduction report, in the order added.

    ``OUTCOMES`` (the first two count as measurements); ``RELATIVE_TOLERANCE`` is the
    default ``rel`` of the ``"match"`` rule.

    Examples
    --------
    >>> table = ReproductionTable()
    >>> row = table.add("bins", 512, chapter="03_framework", how="Axis(qubits=9).levels")
    >>> row.verdict.outcome, table.tally()["reproduced"]
    ('reproduced', 1)
    >>> table.add("depth", 65282, chapter="08_hardware", how="transpiled").verdict.outcome
    'not reproduced'
    """

    OUTCOMES = _OUTCOMES
    RELATIVE_TOLERANCE = _RELATIVE_TOLERANCE
    RULES = (*_RULES, "formula")

    def __init__(self) -> None:
        self.rows: list[Row] = []

    def add(
        self,
        key: str | None,
        ours,
        *,
        chapter: str,
        how: str,
        rule: str | None = None,
        shown: str | None = None,
        claim: str | None = None,
        paper_text: str | None = None,
        **rule_options,
    ) -> Row:
        """Judge ``ours`` against claim ``key`` and append the row.

        ``rule`` (one of ``RULES``) defaults to the claim kind's; ``shown`` is our value's
        text (default ``ours`` formatted; may be a ``{glue:text}`` paste); ``claim`` and
        ``paper_text`` default to the claim's. ``key=None`` with ``rule="formula"``: ``ours``
        is the statement that holds (``claim``, ``paper_text`` required). ``rule_options``
        (e.g. ``rel``) go to the rule.
        """
        text(chapter, "chapter", what="a document name")
        if rule is not None:
            choice(rule, "rule", self.RULES)
        if key is None:
            if rule != "formula" or claim is None or paper_text is None:
                raise ValueError("key=None needs rule='formula', claim and paper_text")
            verdict, shown = _formula(str(ours)), str(shown or ours)
        else:
            c = paper.claim(key)
            verdict = _RULES[rule or _rule_for(key)](ours, c.value, **rule_options)
            claim, paper_text = claim or c.text, paper_text or f"{c.formatted()} ({c.where})"
            shown = shown if shown is not None else f"{format_value(ours)} {c.unit}".strip()
        row = Row(claim, paper_text, shown, how, chapter, verdict)
        self.rows.append(row)
        return row

    def tally(self) -> Counter:
        """How many rows have each outcome (every one of ``OUTCOMES`` present)."""
        counts = Counter(dict.fromkeys(_OUTCOMES, 0))
        counts.update(r.verdict.outcome for r in self.rows)
        return counts

    def markdown(self):
        """The table as Markdown (rendered as MyST: the ``{doc}`` links resolve)."""
        return markdown_table([r.cells() for r in self.rows])
