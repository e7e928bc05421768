"""What the chapters show: rounded Markdown tables, and wall times measured one way."""

from __future__ import annotations

import math
import numbers
import statistics
import time
from collections.abc import Callable, Mapping, Sequence

from .validation import choice, describe, function, integer, real

__all__ = ["markdown_table", "timed"]


def format_value(value, digits: int = 3) -> str:
    """A table cell: ``value`` to ``digits`` significant digits, NaN ``"n/a"``, bools yes/no."""
    digits = integer(digits, "digits", low=1, high=15)
    if isinstance(value, bool):
        text = "yes" if value else "no"
    elif isinstance(value, numbers.Integral):
        text = f"{int(value):,}"
    elif isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            text = "n/a"
        elif math.isinf(v) or v == 0.0:
            text = str(v) if math.isinf(v) else "0"
        elif 1e-3 <= abs(v) < 1e6:
            text = f"{v:,.{max(digits - 1 - int(math.floor(math.log10(abs(v)))), 0)}f}"
        else:
            text = f"{v:.{digits - 1}e}"
    else:
        text = str(value)
    return text.replace("|", "/")


def markdown_table(
    rows: Sequence[Mapping],
    columns: Sequence[str] | None = None,
    *,
    digits: int = 3,
    scientific_from: float | None = None,
):
    """A Markdown table of ``rows``; integers from ``scientific_from`` up in scientific form.

    Examples
    --------
    >>> rows = [{"case": "1-DoF", "qubits": 4}, {"case": "2R", "qubits": 3925861049}]
    >>> print(markdown_table(rows, digits=2, scientific_from=1e6).data)
    | case | qubits |
    |---|---:|
    | 1-DoF | 4 |
    | 2R | 3.9e+09 |
    """
    from IPython.display import Markdown

    if not isinstance(rows, Sequence) or not all(isinstance(r, Mapping) for r in rows):
        raise TypeError(f"rows must be a sequence of mappings (dicts), got {describe(rows)}")
    if not rows:
        raise ValueError("rows must hold at least one row")
    cols = list(columns) if columns is not None else list(rows[0])
    for i, r in enumerate(rows):
        missing = [c for c in cols if c not in r]
        if missing:
            raise ValueError(f"rows[{i}] has no column(s) {missing}")
    big = real(scientific_from, "scientific_from", low=1.0) if scientific_from is not None else None

    def numeric(value) -> bool:
        return isinstance(value, numbers.Real) and not isinstance(value, bool)

    def cell(value) -> str:
        if big is not None and numeric(value) and isinstance(value, numbers.Integral):
            value = float(value) if abs(value) >= big else value
        return format_value(value, digits)

    aligned = ["---:" if all(numeric(r[c]) for r in rows) else "---" for c in cols]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join(aligned) + "|"]
    lines += ["| " + " | ".join(cell(r[c]) for c in cols) + " |" for r in rows]
    return Markdown("\n".join(lines))


def timed(fn: Callable, *args, **kwargs):
    """``(fn(*args, **kwargs), seconds)``: one call and its wall time (s).

    Examples
    --------
    >>> result, seconds = timed(sum, [1, 2, 3])
    >>> result, seconds >= 0
    (6, True)
    """
    function(fn, "fn")
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def best_of(fn: Callable[[], object], repeat: int = 3, *, statistic: str = "min") -> float:
    """Wall time (s) of ``fn()`` over ``repeat`` calls: the minimum, or the median.

    Examples
    --------
    >>> best_of(lambda: sum(range(100)), repeat=3) >= 0
    True
    """
    repeat = integer(repeat, "repeat", low=1)
    choice(statistic, "statistic", ("min", "median"))
    times = [timed(fn)[1] for _ in range(repeat)]
    return min(times) if statistic == "min" else statistics.median(times)
