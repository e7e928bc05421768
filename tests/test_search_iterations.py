"""Iteration counts and success probabilities against brute force and simulation."""

import math

import numpy as np
import pytest

from qkinlib import search
from qkinlib.search.iterations import iterations_for_probability
from qkinlib.search.simulate import statevector_state


def test_paper_k_is_floor_of_pi_over_4_sqrt_ratio_zero_at_the_ends_one_above_bbht():
    for M in (2, 16, 1024, 2**36):
        for m in {1, M // 7 + 1, M // 2, M - 1}:
            assert search.optimal_iterations(M, m) == math.floor(math.pi / 4 * math.sqrt(M / m))
    assert search.optimal_iterations(1024, 1024) == search.optimal_iterations(1024, 0) == 0
    assert iterations_for_probability(1 / 1024) == search.optimal_iterations(1024, 1)
    # BBHT's floor rule fails with probability at most m/M; the paper's K is at most one more
    for N in range(1, 11):
        M = 1 << N
        for m in range(1, M + 1):
            a = m / M
            k_bbht = math.floor(math.pi / (4 * math.asin(math.sqrt(a))))
            assert search.success_probability(a, k_bbht) >= 1 - a - 1e-12
            assert search.optimal_iterations(M, m) - k_bbht in (0, 1)


def test_best_iterations_is_the_brute_force_argmax_and_p_k_the_simulated():
    for a in (1e-6, 1 / 4096, 0.01, 0.1, 0.2, 0.3, 0.5, 0.9):
        theta = math.asin(math.sqrt(a))
        ks = np.arange(int(math.pi / (2 * theta)) + 3)
        p = np.sin((2 * ks + 1) * theta) ** 2
        k = search.best_iterations(a)
        assert k in ks and p[k] >= p.max() - 1e-12
    # P_K against the state-vector simulation, every K
    mask = np.zeros(256, dtype=bool)
    mask[np.random.default_rng(3).choice(256, 5, replace=False)] = True
    for k in range(20):
        p = np.sum(statevector_state(mask, k)[mask] ** 2)
        assert p == pytest.approx(search.success_probability(5 / 256, k), abs=1e-12)


@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda: search.optimal_iterations(0, 0), ValueError, "num_states"),
        (lambda: search.optimal_iterations(8, 9), ValueError, "num_marked"),
        (lambda: search.optimal_iterations(2.5, 1), TypeError, "num_states"),
        (lambda: search.optimal_iterations(8, 1.5), TypeError, "num_marked"),
        (lambda: search.success_probability(1.5, 1), ValueError, "good_probability"),
        (lambda: search.success_probability(0.5, -1), ValueError, "iterations"),
    ],
)
def test_bad_counts_and_probabilities_are_refused(call, error, match):
    with pytest.raises(error, match=match):
        call()
