"""The oracle: marked-state sampling, phase-oracle forms, state preparations, bad input."""

import numpy as np
import pytest
from qiskit.quantum_info import Operator, Statevector

from qkinlib import cases, search
from qkinlib.search import StatePreparation, marked_set

COST = np.linspace(0.0, 1.0, 16)
TWO, ONE = cases.two_dof(2), cases.one_dof(4)


def test_block_sampling_is_uniform_over_marked_and_unmarked_states():
    case = cases.two_dof(4)
    found = marked_set(case, 0.02)
    truth = np.flatnonzero(case.cost.diagonal() <= 0.02)
    rng = np.random.default_rng(5)
    draws = found.sample(rng, 60 * truth.size)
    assert np.all(found.contains(draws))
    freq = np.bincount(np.searchsorted(truth, draws), minlength=truth.size)
    expected = draws.size / truth.size
    chi2 = np.sum((freq - expected) ** 2 / expected)
    assert chi2 < truth.size + 6 * np.sqrt(2 * truth.size)  # chi-square, m - 1 dof, 6 sigma
    others = found.sample_unmarked(rng, 5000)
    assert not np.any(found.contains(others)) and np.unique(others).size > 4000


def test_phase_oracle_forms_are_one_operator_and_preparations_agree_with_their_circuit():
    mask = np.zeros(16, dtype=bool)
    mask[[1, 7, 12]] = True
    d = Operator(search.phase_oracle(mask, "diagonal")).data
    np.testing.assert_allclose(d, Operator(search.phase_oracle(mask, "marked")).data, atol=1e-12)
    np.testing.assert_allclose(np.diag(d), np.where(mask, -1, 1), atol=1e-12)
    # a state preparation's probabilities and samples agree with its circuit
    rng = np.random.default_rng(1)
    prep = StatePreparation.product(cases.one_dof(2).grid, [rng.dirichlet(np.ones(4))] * 2)
    p = prep.probabilities(np.arange(16))
    np.testing.assert_allclose(p, Statevector(prep.circuit()).probabilities(), atol=1e-12)
    np.testing.assert_allclose(p, prep.amplitudes() ** 2, atol=1e-15)
    draws = prep.sample(np.random.default_rng(0), 20000)
    np.testing.assert_allclose(np.bincount(draws, minlength=16) / 20000, p, atol=0.015)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: StatePreparation.from_amplitudes(np.ones(8)), "unit norm"),
        (lambda: StatePreparation.from_amplitudes(np.ones(3) / np.sqrt(3)), "length 2"),
        (lambda: StatePreparation.from_probabilities(np.ones(8)), "sum to 1"),
        (lambda: StatePreparation.product(TWO.grid, [np.ones(4) / 4]), "per axis"),
        (lambda: StatePreparation.product(TWO.grid, [np.ones(8) / 8] * 4), "4 entr"),
        (lambda: search.phase_oracle(COST <= 0.5, "qrom"), "form"),
        (lambda: search.phase_oracle(np.ones(3, dtype=bool)), r"got shape \(3,\)"),
        (lambda: marked_set(marked_set(COST, 0.5), 0.4), "differs from the MarkedSet"),
        (lambda: marked_set(TWO, 0.1, grid=ONE.grid), "grid .* differs from the grid"),
        (lambda: marked_set(COST, 0.1, case=TWO, grid=ONE.grid), "grid .* contradicts case"),
    ],
)
def test_bad_input_names_what_is_wrong(call, match):
    with pytest.raises(ValueError, match=match):
        call()
    counted = marked_set(COST, 0.5)
    assert marked_set(counted, 0.5) is counted
    for bad in (COST, [[True], [True, False]]):  # not booleans, ragged
        with pytest.raises(TypeError, match="must be a boolean vector of length 2\\*\\*N"):
            search.phase_oracle(bad)
