"""Work per solve: ``K`` queries per shot times the shots for a stated probability ``p*``.

``shots = ceil(ln(1 - p*) / ln(1 - P_K))``, so at least one shot measures a solution.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .. import search
from ..validation import integer, real

DEFAULT_PROBABILITY = 0.99  # stated success probability of one Grover solve


def _shots_for(p: float, probability: float) -> int:
    """Shots so that one of them succeeds with ``probability``; 0 when ``p = 0``."""
    if p == 0.0:
        return 0
    return 1 if p >= probability else int(math.ceil(math.log1p(-probability) / math.log1p(-p)))


def queries_per_solve(
    num_states: int, num_marked: int, probability: float = DEFAULT_PROBABILITY
) -> tuple[int, int, int]:
    """``(K, shots, K * shots)`` for ``m`` marked of ``M`` at success probability ``p*``.

    ``m = 0`` gives ``(0, 0, 0)``: a search that knows ``m`` has nothing to run.

    Examples
    --------
    >>> queries_per_solve(2**36, 11)
    (62077, 1, 62077)
    """
    M = integer(num_states, "num_states", low=1)
    m = integer(num_marked, "num_marked", low=0, high=M)
    p = real(probability, "probability", low=0.0, high=1.0, low_open=True, high_open=True)
    if m == 0:
        return 0, 0, 0
    K = search.optimal_iterations(M, m)
    shots = _shots_for(search.success_probability(m / M, K), p)
    return K, shots, K * shots


class _Solve(NamedTuple):
    """One method on one target: ``work`` (evaluations or queries), s, verified error (m)."""

    method: str
    success: bool
    work: float
    wall_time: float
    error: float
