"""Unknown numbers of solutions: BBHT against its exact expectation, Durr-Hoyer descent."""

import math

import numpy as np
import pytest

from qkinlib import budget, cases, search
from qkinlib.search.adaptive import round_success_probability

COST = np.linspace(0.0, 1.0, 16)


def _vector(n, m, seed):  # exactly m states at cost <= 0.5
    rng = np.random.default_rng(seed)
    cost = 1.0 + rng.random(1 << n)
    cost[rng.choice(1 << n, m, replace=False)] = 0.25
    return cost


def test_round_success_probability_is_the_average_over_j_and_expectations_within_bound():
    for theta in (0.01, 0.1, 0.5, 1.2):
        for bound in (1, 2, 7, 40):
            j = np.arange(bound)
            expected = np.mean(np.sin((2 * j + 1) * theta) ** 2)
            assert round_success_probability(theta, bound) == pytest.approx(expected, abs=1e-12)
    # the exact expectation respects BBHT's bound for every m
    M = 4096
    for m in list(range(1, 40)) + list(range(40, 3 * M // 4 + 1, 37)):
        assert 0 <= search.bbht_expected_queries(M, m) < search.bbht_query_bound(M, m)
    assert search.bbht_query_bound(M, 3 * M // 4 + 1) is None
    assert search.bbht_expected_queries(M, M) == 0.0


@pytest.mark.parametrize("m", [1, 6, 50])
def test_simulated_bbht_query_counts_match_the_exact_expectation(m):
    cost = _vector(11, m, seed=m)
    marked = search.marked_set(cost, 0.5)
    runs = [search.bbht(marked, 0.5, seed=s) for s in range(1500)]
    assert all(r.found and cost[r.index] <= 0.5 for r in runs)
    queries = np.array([r.oracle_queries for r in runs])
    expected = search.bbht_expected_queries(2048, m)
    assert abs(queries.mean() - expected) <= 4 * queries.std() / math.sqrt(queries.size)
    assert queries.mean() < search.bbht_query_bound(2048, m)
    assert all(
        r.classical_checks == len(r.rounds) and r.oracle_queries == sum(r.rounds) for r in runs
    )


def test_bbht_on_the_state_vector_and_with_nothing_marked():
    cost = _vector(7, 2, seed=0)
    r = search.bbht(cost, 0.5, method="statevector", seed=1)
    assert r.found and cost[r.index] <= 0.5
    none = search.bbht(cost, 0.1, seed=1, max_queries=200)
    assert not none.found and none.oracle_queries == 200 and none.expected_queries == math.inf


@pytest.mark.parametrize("method", ["exact", "statevector"])
def test_threshold_descent_history_is_monotone_and_finds_the_minimum(method):
    cost = np.random.default_rng(0).random(256)
    reached = 0
    for seed in range(20):
        r = search.threshold_descent(cost, method=method, seed=seed)
        thresholds = np.array([h.threshold for h in r.history])
        assert np.all(np.diff(thresholds) < 0)
        assert np.all(np.diff([h.best_cost for h in r.history]) <= 0)
        assert all(h.best_cost < h.threshold for h in r.history if h.improved)
        below = [np.sum(cost < t) for t in thresholds]
        assert [h.marked_count for h in r.history] == below
        assert r.oracle_queries <= r.query_budget == search.durr_hoyer_budget(256)
        reached += r.reached_minimum
    assert reached >= 10  # Durr-Hoyer: probability >= 1/2 within the budget
    for s in range(5):
        r = search.threshold_descent(cost, method=method, seed=s, max_queries=20 * 256)
        assert r.best.cost == cost.min()


def test_threshold_descent_on_a_case_verifies_the_result():
    case = cases.two_dof(3)
    r = search.threshold_descent(case, seed=3, max_queries=5000)
    diagonal = case.cost.diagonal()
    assert r.best.cost == diagonal.min() == r.global_minimum
    assert r.best.error == pytest.approx(math.sqrt(diagonal.min()))
    assert r.history[-1].marked_count == 0 and not r.history[-1].improved


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: search.bbht(COST, 0.5, lam=1.5), "lam"),
        (lambda: search.bbht(COST, 0.5, max_queries=-1), "max_queries"),
        (lambda: search.threshold_descent(COST, method="circuit"), "method"),
        (lambda: search.bbht(cases.two_dof(9), 1e-4, method="statevector"), "36-qubit state-vec"),
        (lambda: search.bbht(COST + 1, 0.5, max_queries=10**12), "max_queries=1000000000000"),
        (lambda: search.threshold_descent(COST, max_queries=10**12), "rounds of measurement"),
    ],
)
def test_bad_or_oversized_arguments_are_refused_before_counting(call, match):
    assert budget.time_budget() <= 3600
    with pytest.raises(ValueError, match=match):
        call()
