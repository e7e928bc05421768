"""Searches that do not know ``m``: BBHT exponential search and Durr-Hoyer threshold descent.

BBHT (1998): ``j`` uniform below ``ceil(b)`` iterations, then ``b = min(6/5 b, sqrt(M))``.
Durr-Hoyer (1996): BBHT for ``cost < cost(y)``, moving ``y`` to what it finds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import partial

import numpy as np

from .. import budget
from ..budget import memory_budget_bytes
from ..validation import choice, generator, integer, real
from .counting import _mark, _price_sweep
from .iterations import _counts
from .oracle import MarkedSet, SearchSpace, _check_preparation, _inverse_cdf, check_epsilon, resolve
from .simulate import Solution, _require_statevector, _statevector, verify_counts

DEFAULT_LAMBDA = 6.0 / 5.0


@dataclass(frozen=True)
class BBHTResult:
    """Outcome of :func:`bbht`: ``rounds`` lists each round's ``j``; ``query_bound``: BBHT's."""

    found: bool
    index: int | None
    bitstring: str | None
    cost: float | None
    marked_count: int
    num_qubits: int
    oracle_queries: int
    classical_checks: int
    rounds: tuple[int, ...]
    expected_queries: float
    query_bound: float | None
    method: str
    wall_time: float


@dataclass(frozen=True)
class DescentRound:
    """One round of threshold descent: BBHT for ``cost < threshold`` (``marked_count`` below it)."""

    threshold: float
    marked_count: int
    improved: bool
    best_index: int
    best_cost: float
    oracle_queries: int
    classical_checks: int


@dataclass(frozen=True)
class DescentResult:
    """Outcome of :func:`threshold_descent`: ``best`` (verified), the rounds, the true minimum."""

    best: Solution
    history: tuple[DescentRound, ...]
    oracle_queries: int
    classical_checks: int
    query_budget: int
    num_qubits: int
    method: str
    wall_time: float
    global_minimum: float | None = None

    @property
    def cumulative_queries(self) -> np.ndarray:
        """Oracle queries up to and including each round, ``(rounds,)``."""
        return np.cumsum([r.oracle_queries for r in self.history])

    @property
    def reached_minimum(self) -> bool | None:
        """Whether the best cost equals ``global_minimum`` (``None`` if unknown)."""
        return None if self.global_minimum is None else bool(self.best.cost == self.global_minimum)

    @property
    def queries_to_last_improvement(self) -> int:
        """Oracle queries up to the round that last lowered the incumbent (0 if none did)."""
        improved = [i for i, r in enumerate(self.history) if r.improved]
        return int(self.cumulative_queries[improved[-1]]) if improved else 0


def _lam(lam) -> float:
    return real(lam, "lam", low=1.0, high=4.0 / 3.0, low_open=True, high_open=True)


def round_success_probability(theta: float, bound: int) -> float:
    """Probability that a round with ``j`` uniform in ``{0..bound-1}`` succeeds (BBHT Lemma 1)."""
    s2 = math.sin(2 * theta)
    if abs(s2) < 1e-15:  # a = 0 or 1: every j gives sin^2(theta)
        return math.sin(theta) ** 2
    return 0.5 - math.sin(4 * bound * theta) / (4 * bound * s2)


def bbht_expected_queries(num_states: int, num_marked: int, lam: float = DEFAULT_LAMBDA) -> float:
    """Exact expected total Grover iterations of BBHT (no budget); ``inf`` if ``m = 0``.

    Examples
    --------
    >>> round(bbht_expected_queries(2**20, 1))  # vs pi/4 * 2**10 = 804 knowing m = 1
    1454
    """
    M, m = _counts(num_states, num_marked)
    lam = _lam(lam)
    if m == 0:
        return math.inf
    theta, cap = math.asin(math.sqrt(m / M)), math.sqrt(M)
    expected, survive, bound = 0.0, 1.0, 1.0
    while survive > 1e-300:
        J = math.ceil(bound)
        p = round_success_probability(theta, J)
        expected += survive * (J - 1) / 2
        if bound >= cap:  # every later round is identical: a geometric tail
            return expected + survive * (1 - p) / p * (J - 1) / 2
        survive *= 1 - p
        bound = min(lam * bound, cap)
    return expected


def bbht_query_bound(num_states: int, num_marked: int, lam: float = DEFAULT_LAMBDA) -> float | None:
    """BBHT's bound ``(lam/(2(lam-1)) + lam/(2(1-3lam/4))) / sin(2 theta)``; ``None`` off range.

    Examples
    --------
    >>> round(bbht_query_bound(2**20, 1)), bbht_query_bound(16, 16)
    (4608, None)
    """
    M, m = _counts(num_states, num_marked)
    lam = _lam(lam)
    if m == 0 or 4 * m > 3 * M:
        return None
    m0 = 1.0 / math.sin(2 * math.asin(math.sqrt(m / M)))
    return (lam / (2 * (lam - 1)) + lam / (2 * (1 - 0.75 * lam))) * m0


def default_budget(num_states: int) -> int:
    """Default query budget of :func:`bbht`: ``64 sqrt(M) + 64`` Grover iterations."""
    return int(64 * math.ceil(math.sqrt(num_states)) + 64)


def durr_hoyer_budget(num_states: int) -> int:
    """Durr-Hoyer's query budget ``ceil(22.5 sqrt(M) + 1.4 log2(M)^2)``.

    Examples
    --------
    >>> durr_hoyer_budget(2**4), durr_hoyer_budget(2**36)
    (113, 5900055)
    """
    M = integer(num_states, "num_states", low=1, high=1 << 62)
    return int(math.ceil(22.5 * math.sqrt(M) + 1.4 * math.log2(M) ** 2))


def _sampler(marked: MarkedSet, rng, method: str):
    """``measure(j)``: one measurement after ``j`` iterations."""
    if method == "exact":
        theta = math.asin(math.sqrt(marked.fraction))

        def exact(j: int) -> int:
            if marked.count and rng.random() < math.sin((2 * j + 1) * theta) ** 2:
                return int(marked.sample(rng, 1)[0])
            return int(marked.sample_unmarked(rng, 1)[0])

        return exact
    mask, cache = marked.mask(), {}
    prep = _check_preparation(None, marked.space.num_qubits)
    keep = max(1, memory_budget_bytes() // (4 * 8 * mask.size))  # distributions kept at once

    def statevector(j: int) -> int:
        if j not in cache:
            if len(cache) >= keep:
                cache.pop(next(iter(cache)))
            cache[j] = _statevector(mask, j, prep) ** 2
        return int(_inverse_cdf(cache[j], rng, 1)[0])

    return statevector


def _run_bbht(marked: MarkedSet, measure, rng, queries: int, lam: float):
    """The BBHT loop: the marked index found (or ``None``) and each round's ``j``."""
    cap = math.sqrt(marked.num_states)
    bound, used, rounds = 1.0, 0, []
    while True:
        j = int(rng.integers(0, math.ceil(bound)))
        last = used + j >= queries  # a round beyond the budget uses what is left, and is last
        j = min(j, queries - used)
        used += j
        rounds.append(j)
        x = measure(j)
        if marked.contains(np.array([x]))[0]:
            return x, rounds
        if last:
            return None, rounds
        bound = min(lam * bound, cap)


def _checked(method, lam, max_queries, space, default) -> tuple[str, float, int]:
    method, lam = choice(method, "method", ("exact", "statevector")), _lam(lam)
    M, n = space.num_states, space.num_qubits
    if method == "statevector":
        _require_statevector(n)
    queries = integer(default(M) if max_queries is None else max_queries, "max_queries", low=0)
    cap = math.sqrt(M)  # rounds: growth to sqrt(M), then queries / mean j
    rounds = math.ceil(math.log(max(cap, 1.0)) / math.log(lam)) + 1
    rounds += queries / max((math.ceil(cap) - 1) / 2, 0.5)
    sv = method == "statevector"
    per_round = budget.LOOP_SECONDS + sv * M * budget.STATEVECTOR_SECONDS_PER_AMPLITUDE
    budget.require_time(
        rounds * per_round,
        f"max_queries={queries} ({rounds:.3g} rounds of measurement and check)",
        hint="lower max_queries (the default is the algorithm's own budget)",
    )
    return method, lam, queries


def bbht(
    cost,
    epsilon,
    *,
    method="exact",
    seed=None,
    max_queries=None,
    lam=DEFAULT_LAMBDA,
    case=None,
    grid=None,
) -> BBHTResult:
    """Find one state with ``cost <= epsilon`` without knowing how many there are.

    Arguments as for :func:`qkinlib.search.grover`; ``method``: ``"exact"`` or ``"statevector"``;
    ``max_queries``: of Grover iterations (default ``64 sqrt(M) + 64``); ``lam`` in ``(1, 4/3)``.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.one_dof(3, target=(2.0, 0.0))  # 1 of 64 configurations reaches it
    >>> r = bbht(case, case.epsilon, seed=0)
    >>> r.found, r.bitstring, r.cost, r.oracle_queries == sum(r.rounds)
    (True, '000111', 0.0, True)
    """
    start = time.perf_counter()
    rng, eps = generator(seed), check_epsilon(epsilon)
    space, given = resolve(cost, case, grid, eps)
    method, lam, queries = _checked(method, lam, max_queries, space, default_budget)
    marked = given or _mark(space, eps)
    x, rounds = _run_bbht(marked, _sampler(marked, rng, method), rng, queries, lam)
    M, m = space.num_states, marked.count
    return BBHTResult(
        x is not None,
        x,
        None if x is None else space.grid.bitstring(x),
        None if x is None else float(space.cost_at(np.array([x]))[0]),
        m,
        space.num_qubits,
        int(sum(rounds)),
        len(rounds),
        tuple(rounds),
        bbht_expected_queries(M, m, lam),
        bbht_query_bound(M, m, lam),
        method,
        time.perf_counter() - start,
    )


class _BelowThreshold(MarkedSet):
    """States of a sorted cost vector with ``cost < threshold`` (a prefix of the order)."""

    method = "sorted"

    def __init__(self, space, order, sorted_cost, threshold: float):
        self._order, self._threshold = order, threshold
        count = int(np.searchsorted(sorted_cost, threshold, side="left"))
        super().__init__(space, float(np.nextafter(threshold, -np.inf)), count)

    def contains(self, indices):
        return self.space.cost_at(indices) < self._threshold

    def sample_unmarked(self, rng, size):
        return self._order[rng.integers(self.count, self.num_states, size=size)]

    def _select(self, ranks):
        return self._order[ranks]


def threshold_descent(
    cost, *, method="exact", seed=None, max_queries=None, lam=DEFAULT_LAMBDA, case=None, grid=None
) -> DescentResult:
    """Durr-Hoyer minimum finding over a cost vector, a case or a Cost.

    Arguments as for :func:`bbht` (``max_queries`` default :func:`durr_hoyer_budget`). Costs
    up to 26 qubits are evaluated once into a vector; larger cases are recounted per round.

    Examples
    --------
    >>> r = threshold_descent((np.arange(64) - 37.0) ** 2, seed=1)  # minimum at 37
    >>> r.best.index, r.best.cost, [h.threshold for h in r.history]
    (37, 0.0, [49.0, 16.0, 4.0, 0.0])
    """
    start = time.perf_counter()
    rng, (space, _) = generator(seed), resolve(cost, case, grid)
    method, lam, queries = _checked(method, lam, max_queries, space, durr_hoyer_budget)
    vector = space.vector
    if vector is None and space.num_qubits <= 26:
        _price_sweep(space)
        vector = space.cost.diagonal()
    if vector is not None:
        evaluated = SearchSpace(space.grid, vector=vector, case=space.case)
        order = np.argsort(vector, kind="stable")
        below = partial(_BelowThreshold, evaluated, order, vector[order])
    else:

        def below(threshold: float) -> MarkedSet:
            return _mark(space, float(np.nextafter(threshold, -np.inf)))

    y = int(rng.integers(0, space.num_states))
    best = float(space.cost_at(np.array([y]))[0])
    used, checks, history = 0, 1, []
    while used < queries:
        marked = below(best)
        x, rounds = _run_bbht(marked, _sampler(marked, rng, method), rng, queries - used, lam)
        used, checks = used + sum(rounds), checks + len(rounds)
        threshold = best
        if x is not None:
            y, best = int(x), float(space.cost_at(np.array([x]))[0])
        history.append(
            DescentRound(threshold, marked.count, x is not None, y, best, sum(rounds), len(rounds))
        )
        if x is None:
            break
    return DescentResult(
        verify_counts(space, math.inf, {space.grid.bitstring(y): 1})[0],
        tuple(history),
        int(used),
        int(checks),
        queries,
        space.num_qubits,
        method,
        time.perf_counter() - start,
        None if vector is None else float(vector.min()),
    )
