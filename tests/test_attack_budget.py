"""Work that grows with an argument: it fits its budget, or it is refused before it starts.

Each case of ``attack_spec.RESOURCES`` runs in a child limited to 3 GiB of extra
address space and 40 s; a refusal must be a clear error naming the argument, come
within seconds, and carry the estimate (bytes or seconds) and how to lift the budget.
The shot counts are drawn as counts, so 10**9 shots fit in that child.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from attack_spec import COST16, RESOURCES
from attack_support import run_limited

from qkinlib import budget, cases, search

LIMIT_SECONDS = 40.0
LIMIT_MEMORY = 3 << 30
ESTIMATE = re.compile(r"GiB|\(estimate\)")


@pytest.mark.parametrize("case", RESOURCES, ids=lambda r: r.name)
def test_growing_work_fits_or_is_refused_at_once(case):
    outcome = run_limited(case.call, seconds=LIMIT_SECONDS, memory=LIMIT_MEMORY)
    if case.expect == "ok":
        assert outcome.kind == "returned", f"{case.name}: {outcome.describe()}"
        return
    assert outcome.clear(case.param), f"{case.name}: {outcome.describe()}"
    assert ESTIMATE.search(outcome.message), f"{case.name}: no estimate in {outcome.message!r}"
    assert outcome.seconds < 10.0, f"{case.name}: refused only after {outcome.seconds:.3g} s"


def test_a_billion_shots_are_counts_that_follow_the_distribution():
    for method in ("exact", "statevector"):
        result = search.grover(COST16, 0.3, shots=10**9, seed=3, method=method)
        freq = np.zeros(16)
        for bits, n in result.counts.items():
            freq[int(bits, 2)] = n
        assert freq.sum() == 10**9
        # 10**9 shots: frequencies within 1e-3 of the exact outcome distribution.
        np.testing.assert_allclose(freq / 10**9, result.probabilities, atol=1e-3)
        assert result.good_shots / 10**9 == pytest.approx(result.success_probability, abs=1e-3)


def test_many_shots_on_a_grid_too_large_to_list_are_drawn_in_batches():
    case = cases.two_dof(6)  # 2**24 states: more than one multinomial lists
    solution = case.grid.split(search.marked_set(case, case.epsilon).indices()[0])
    near = [np.eye(64)[[k, (k + 1) % 64]].mean(axis=0) for k in solution]
    prep = search.StatePreparation.product(case.grid, near)  # 16 states, one a solution
    shots = (1 << 20) + 4096  # just beyond one batch of single draws
    result = search.grover(case, case.epsilon, shots=shots, seed=4, state_preparation=prep)
    assert 0.0 < result.good_probability < 1.0
    assert sum(result.counts.values()) == shots and len(result.counts) <= 16
    assert result.good_shots / shots == pytest.approx(result.success_probability, abs=3e-3)


def test_a_refusal_says_how_to_lift_it_and_the_context_manager_does(monkeypatch):
    monkeypatch.setenv(budget.TIME_BUDGET_ENV, "0.001")
    with pytest.raises(ValueError, match=r"iterations=200 .*budget\.limit\(seconds\)"):
        search.grover(COST16, 0.3, method="statevector", iterations=200, shots=4)
    with budget.unlimited():
        result = search.grover(COST16, 0.3, method="statevector", iterations=200, shots=4)
    assert result.iterations == 200


def test_a_state_vector_beyond_memory_is_refused_before_the_marking():
    case = cases.two_dof(9)
    outcome = run_limited(
        lambda: search.bbht(case, case.epsilon, method="statevector"), seconds=20.0
    )
    assert outcome.clear("state-vector") and outcome.seconds < 2.0, outcome.describe()
