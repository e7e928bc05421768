"""U_QML on the configuration register and the amplitude-estimation readout oracle."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.quantum_info import Operator, Statevector

from qkinlib import cases, search, surrogate
from qkinlib.coherent import (
    amplified_success,
    check_readout_oracle,
    readout_oracle,
    register_surrogate,
    small_instance,
)
from qkinlib.coherent.readout import _arm_block


@pytest.fixture(scope="module")
def trained():
    return surrogate.load_pretrained(small_instance())


@pytest.mark.parametrize(
    "case", [cases.one_dof(2), cases.two_dof(2), cases.dual_arm(2)], ids=lambda c: c.name
)
def test_register_circuit_reproduces_predict_grid_on_every_k(case):
    model, params = surrogate.load_pretrained(case)
    got = register_surrogate(case, model, params).positions()
    assert got.shape == (case.grid.size, len(case.arms), 2)
    assert np.max(np.abs(got - surrogate.predict_grid(case, model, params))) < 1e-9


def test_linear_length_encoding_and_random_parameters_also_agree():
    case = cases.two_dof(2)
    model = surrogate.build_model(case, length_encoding="linear", layers=2)
    rng = np.random.default_rng(3)
    params = model.init_params(rng, 1.0)
    params = dataclasses.replace(
        params, weights=tuple(rng.normal(size=w.shape) for w in params.weights)
    )
    got = register_surrogate(case, model, params).positions()
    assert np.max(np.abs(got - surrogate.predict_grid(case, model, params))) < 1e-9


def test_single_basis_states_give_the_pennylane_positions():
    """An independent path: one |k> at a time, readout from the exported observables."""
    case = cases.one_dof(3)
    model, params = surrogate.load_pretrained(case)
    block = _arm_block(case, model, params, 0)
    obs = surrogate.to_qiskit(model, params).observables
    n, ks = case.grid.num_qubits, [0, 5, 37, 63]
    reference = model.positions(params, case.grid, case.grid.decode(ks), method="pennylane")
    for i, k in enumerate(ks):
        prep = QuantumCircuit(block.num_qubits)
        for q in range(n):
            if k >> q & 1:
                prep.x(q)
        state = Statevector(prep.compose(block))
        work = state.probabilities(list(range(n, block.num_qubits)))
        assert state.probabilities(list(range(n)))[k] == pytest.approx(1.0)  # only a control
        for c in (0, 1):
            diag = np.real(obs[c].to_matrix(sparse=True).diagonal())
            assert work @ diag == pytest.approx(reference[i, 0, c], abs=1e-9)


def test_flag_probability_and_grover_eigenphase_follow_the_readout(trained):
    case = small_instance()
    spec = readout_oracle(case, *trained, 2)
    pos = surrogate.predict_grid(case, *trained)
    prep, cq = spec.preparation(1), Operator(spec.controlled_grover(1)).data
    n, w = spec.key_qubits, spec.wires(1)
    for k in (0, 6, 10, 15):
        start = np.zeros(2**prep.num_qubits, complex)
        start[k] = 1.0
        psi = Statevector(start).evolve(prep).data
        local = [k + (s << n) for s in range(2 ** (w + 1))]
        a = spec.readouts[1].probability(pos[k, 0, 1])
        flag = sum(abs(psi[k + (s << n)]) ** 2 for s in range(2 ** (w + 1)) if s >> w & 1)
        assert flag == pytest.approx(a, abs=1e-9)
        on = [i + (1 << (n + w + 1)) for i in local]  # the control qubit set
        block, v = cq[np.ix_(on, on)], psi[local]
        assert np.vdot(v, block @ v).real == pytest.approx(1 - 2 * a, abs=1e-9)  # cos 2 theta
        assert np.allclose(block.conj().T @ block, np.eye(len(on)), atol=1e-10)


def test_tables_are_capped_squares_and_the_sign_marks_the_rounded_cost(trained):
    spec = readout_oracle(small_instance(), *trained, 4)
    y = np.stack(np.meshgrid(np.arange(16), np.arange(16), indexing="ij"), -1).reshape(-1, 2)
    err = [(ro.estimate(y[:, r], 4) - ro.target) ** 2 for r, ro in enumerate(spec.readouts)]
    rounded = sum(np.minimum(np.rint(e / spec.delta), 99) for e in err)
    assert all(t.min() >= 0 and t.max() <= spec.threshold + 1 for t in spec.tables)
    v = spec.value(y)
    assert np.array_equal(v < 0, rounded <= spec.threshold)
    assert np.all(np.abs(sum(err) - rounded * spec.delta)[v < 0] <= spec.fuzz + 1e-12)
    assert v.min() >= -(2 ** (spec.value_qubits - 1)) and v.max() < 2 ** (spec.value_qubits - 1)


def test_value_stage_writes_v_for_basis_phase_outcomes(trained):
    spec = readout_oracle(small_instance(), *trained, 2)
    stage = spec.value_stage()
    for y0, y1 in [(0, 0), (1, 2), (3, 3), (2, 1)]:
        prep = QuantumCircuit(stage.num_qubits)
        for q, bit in enumerate([y0 & 1, y0 >> 1 & 1, y1 & 1, y1 >> 1 & 1]):
            if bit:
                prep.x(q)
        probs = Statevector(prep.compose(stage)).probabilities(range(4, 4 + spec.value_qubits))
        assert int(np.argmax(probs)) == spec.value([[y0, y1]])[0] % 2**spec.value_qubits
        assert probs.max() == pytest.approx(1.0, abs=1e-10)


def test_full_aer_run_blockwise_run_and_formula_agree_with_garbage():
    """The readout oracle on Aer against the exact phase-estimation formula."""
    case = cases.one_dof(2, tolerance=1.0)  # at t = 2 every readout is fuzzy: garbage ~ 0.3
    model, params = surrogate.load_pretrained(case)
    full = check_readout_oracle(case, model, params, 2, method="full", grover=True)
    block = check_readout_oracle(case, model, params, 2)
    assert full.mean_garbage > 0.1
    assert np.max(np.abs(full.phase - block.phase)) < 1e-9
    assert np.max(np.abs(full.garbage - block.garbage)) < 1e-9
    assert full.model_deviation < 1e-9 and block.model_deviation < 1e-9
    assert np.allclose(full.garbage, 1 - np.abs(full.phase) ** 2, atol=1e-9)
    assert full.simulated_success == pytest.approx(full.success, abs=1e-9)
    assert full.success < full.ideal_success  # the approximate oracle costs success


def test_precision_improves_the_oracle(trained):
    case = small_instance()
    pos = surrogate.predict_grid(case, *trained)
    ideal = np.where(case.cost_from_positions(pos) <= case.epsilon, -1.0, 1.0)
    K = search.optimal_iterations(case.grid.size, int(np.sum(ideal < 0)))
    errors, garbage, success = [], [], []
    for t in (3, 5, 8, 10):
        alpha = readout_oracle(case, *trained, t).predicted_phase(pos)
        errors.append(np.max(np.abs(alpha - ideal)))
        garbage.append(np.mean(1 - alpha**2))
        success.append(amplified_success((1 - alpha) / 2, ideal < 0, K))
    assert errors[-1] < 0.05 < errors[0] and garbage[-1] < 0.01 < garbage[0]
    assert success[-1] > 0.9 > success[0]
    checked = check_readout_oracle(case, *trained, 3)  # the simulated oracle at t = 3
    assert checked.max_phase_error == pytest.approx(errors[0], abs=1e-9)


def test_amplified_success_reduces_to_grover_for_an_exact_oracle():
    marked = np.zeros(64)
    marked[[3, 40]] = 1.0
    for K in range(5):
        expected = search.success_probability(2 / 64, K)
        assert amplified_success(marked, marked > 0, K) == pytest.approx(expected, abs=1e-12)


ONE, TWO, BIG, HUGE = cases.one_dof(2), cases.two_dof(2), cases.two_dof(3), cases.two_dof(6)


@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda m1, m2: readout_oracle(small_instance(), *m1, 0), ValueError, "precision"),
        (lambda m1, m2: readout_oracle(small_instance(), *m1, 2.0), TypeError, "precision"),
        (
            lambda m1, m2: check_readout_oracle(small_instance(), *m1, 6, method="full"),
            ValueError,
            "precision=6.*full",
        ),
        (
            lambda m1, m2: check_readout_oracle(BIG, *surrogate.load_pretrained(BIG), 8),
            ValueError,
            "precision=8.*blockwise",
        ),
        (
            lambda m1, m2: check_readout_oracle(small_instance(), *m1, 2, grover=True),
            ValueError,
            "grover",
        ),
        (lambda m1, m2: readout_oracle(ONE, m1[0], m2[1], 2), ValueError, "params"),
        (lambda m1, m2: register_surrogate(ONE, m1[0], m2[1]), ValueError, "params"),
        (lambda m1, m2: register_surrogate(TWO, *m1), ValueError, "model"),
        (lambda m1, m2: register_surrogate("one_dof", *m1), TypeError, "case"),
        (
            lambda m1, m2: register_surrogate(HUGE, *surrogate.load_pretrained(HUGE)).positions(),
            ValueError,
            "surrogate.*30 qubits",
        ),
    ],
)
def test_bad_input_is_refused_before_building(call, error, match):
    with pytest.raises(error, match=match):
        call(surrogate.load_pretrained(ONE), surrogate.load_pretrained(TWO))
