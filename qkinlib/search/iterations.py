"""Grover iteration counts and success probabilities, ``theta = arcsin(sqrt(a))``."""

from __future__ import annotations

import math

from ..validation import integer, real

MAX_ITERATIONS = 10**12  # beyond it (2K + 1) theta loses the precision of the angle


def _counts(num_states, num_marked) -> tuple[int, int]:
    M = integer(num_states, "num_states", low=1, high=1 << 62)
    return M, integer(num_marked, "num_marked", low=0, high=M)


def success_probability(good_probability: float, iterations: int) -> float:
    """``P_K = sin^2((2K + 1) theta)``: probability of a good outcome after ``K`` iterations.

    Examples
    --------
    >>> round(success_probability(1 / 16, 3), 4)  # 1 of 16 marked, the paper's K = 3
    0.9613
    """
    a = real(good_probability, "good_probability", low=0.0, high=1.0)
    k = integer(iterations, "iterations", low=0, high=MAX_ITERATIONS)
    return math.sin((2 * k + 1) * math.asin(math.sqrt(a))) ** 2


def iterations_for_probability(good_probability: float) -> int:
    """The paper's rule for any start: ``floor(pi / (4 sqrt(a)))``, 0 for ``a`` 0 or 1."""
    a = real(good_probability, "good_probability", low=0.0, high=1.0)
    return 0 if a in (0.0, 1.0) else int(math.floor(math.pi / 4.0 / math.sqrt(a)))


def optimal_iterations(num_states: int, num_marked: int) -> int:
    """Algorithm 1's ``K = floor(pi / 4 * sqrt(M / m))`` (0 when nothing or everything is marked).

    Examples
    --------
    >>> optimal_iterations(16, 1), optimal_iterations(2**36, 1), optimal_iterations(16, 16)
    (3, 205887, 0)
    """
    M, m = _counts(num_states, num_marked)
    return 0 if m in (0, M) else int(math.floor(math.pi / 4.0 * math.sqrt(M / m)))


def best_iterations(good_probability: float) -> int:
    """The integer ``K >= 0`` maximising ``sin^2((2K + 1) theta)`` (the smaller on a tie).

    Examples
    --------
    >>> best_iterations(1 / 16), best_iterations(9 / 16)  # m > M/2: better not to iterate
    (3, 0)
    """
    a = real(good_probability, "good_probability", low=0.0, high=1.0)
    if a in (0.0, 1.0):
        return 0
    theta = math.asin(math.sqrt(a))
    k_star = math.pi / (4.0 * theta) - 0.5
    candidates = sorted({max(0, math.floor(k_star)), max(0, math.ceil(k_star))})
    return max(candidates, key=lambda k: math.sin((2 * k + 1) * theta) ** 2)
