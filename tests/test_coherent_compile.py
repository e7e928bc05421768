"""The arithmetic oracle against the tabulated cost it replaces; the compiled surrogate."""

import numpy as np
import pytest
from qiskit import transpile
from qiskit_aer import AerSimulator

from qkinlib import cases, surrogate
from qkinlib.coherent import compile_case, compile_model, decompose_case
from qkinlib.coherent.compile import _fit
from qkinlib.cost import Cost, PositionTerm, Term
from qkinlib.search import optimal_iterations


def _statevector(circuit) -> np.ndarray:
    sim = AerSimulator(method="statevector")
    qc = transpile(circuit, sim, optimization_level=0)
    qc.save_statevector()
    return np.asarray(sim.run(qc).result().get_statevector())


def _model(case):
    model, params = surrogate.load_pretrained(case)
    return model, params, (lambda values: model.positions(params, case.grid, values))


def _best_key(compiled, iterations, seed, shots):
    sim = AerSimulator(seed_simulator=seed)
    qc = transpile(compiled.circuit(iterations), sim, seed_transpiler=seed)
    counts = sim.run(qc, shots=shots).result().get_counts()
    best = max(counts, key=counts.get)
    assert best[0] == "1"  # classical bit N is the sign bit, written first
    return int(best[1:], 2)


@pytest.mark.parametrize(
    "case",
    [cases.one_dof(3), cases.two_dof(2), cases.dual_arm(3), cases.planar_chain(3, 2)],
    ids=lambda c: c.name,
)
def test_pieces_sum_to_the_cost_on_every_grid_point(case):
    k = np.arange(case.grid.size)
    np.testing.assert_allclose(
        decompose_case(case).evaluate(case, k), case.cost.diagonal(), atol=1e-12
    )


@pytest.mark.parametrize(
    "case",
    [cases.one_dof(2, tolerance=0.6), cases.dual_arm(2, tolerance=0.3)],
    ids=lambda c: c.name,
)
def test_state_preparation_writes_the_encoded_value_for_every_key(case):
    """The compiled circuit maps |x>|0> to |x>|v(x)> with v from the rounded table."""
    compiled = compile_case(case)
    amplitudes = _statevector(compiled.state_preparation()).reshape(
        2**compiled.value_qubits, case.grid.size
    )
    k = np.arange(case.grid.size)
    expected = np.zeros_like(amplitudes)
    expected[compiled.value(k) % 2**compiled.value_qubits, k] = 1 / np.sqrt(case.grid.size)
    np.testing.assert_allclose(amplitudes, expected, atol=1e-9)  # keys restored, no stray phases


@pytest.mark.parametrize(
    "case",
    [
        cases.one_dof(4, tolerance=0.05),
        cases.two_dof(3, tolerance=0.1),
        cases.dual_arm(3, tolerance=0.08),
    ],
    ids=lambda c: c.name,
)
def test_encoded_cost_is_within_the_fuzz_and_the_oracle_is_exact_outside_it(case):
    compiled = compile_case(case)
    k = np.arange(case.grid.size)
    true = case.cost.diagonal()
    assert np.max(np.abs(compiled.encoded_cost(k) - true)) <= compiled.fuzz
    np.testing.assert_array_equal(compiled.marked(k), compiled.encoded_cost(k) <= compiled.epsilon)
    outside = np.abs(true - compiled.epsilon) > compiled.fuzz
    assert outside.sum() > 0.9 * case.grid.size
    np.testing.assert_array_equal(compiled.marked(k)[outside], (true <= case.epsilon)[outside])


def test_amplitude_amplification_with_the_compiled_oracle_finds_verified_solutions():
    case = cases.dual_arm(2, tolerance=0.3)
    compiled = compile_case(case)
    marked = compiled.marked(np.arange(case.grid.size))
    theta = np.arcsin(np.sqrt(marked.mean()))
    for iterations in (1, 3):
        state = _statevector(compiled.circuit(iterations, measure=False))
        probs = (np.abs(state.reshape(2**compiled.value_qubits, -1)) ** 2).sum(axis=0)
        want = np.sin((2 * iterations + 1) * theta) ** 2
        assert probs[marked].sum() == pytest.approx(want, abs=1e-9)
    key = _best_key(compiled, 3, 7, 200)
    assert marked[key] and case.verify(case.grid.decode(key)).within_tolerance[0]


def test_fitting_recovers_a_compilable_cost_and_reports_the_rest_as_residual():
    case = cases.two_dof(3)
    fit = _fit(case, case.cost.at, None, 0)
    assert fit.residual < 1e-9
    k = np.arange(case.grid.size)
    np.testing.assert_allclose(fit.decomposition.evaluate(case, k), case.cost.diagonal(), atol=1e-9)
    t1, t2 = case.grid.column("theta1"), case.grid.column("theta2")

    def skewed(index):  # theta1 - theta2 is not a contiguous joint sum
        v = case.grid.decode(index)
        return case.cost.at(index) + 0.01 * np.cos(v[:, t1] - v[:, t2])

    assert 1e-3 < _fit(case, skewed, None, 0).residual <= 0.02


@pytest.mark.parametrize(
    "case",
    [
        cases.dual_arm(2, tolerance=0.3),
        cases.two_dof(3, tolerance=0.1),
        cases.dual_arm(4, tolerance=0.02),
    ],
    ids=lambda c: f"{c.name}-{c.grid.num_qubits}",
)
def test_compiled_surrogate_matches_the_tabulated_surrogate_oracle_outside_the_band(case):
    model, params, positions = _model(case)
    compiled, _ = compile_model(case, positions)
    k = np.arange(case.grid.size)
    tabulated = surrogate.surrogate_cost(case, model, params)
    assert np.max(np.abs(compiled.encoded_cost(k) - tabulated)) <= compiled.fuzz
    outside = np.abs(tabulated - compiled.epsilon) > compiled.fuzz
    assert outside.mean() > 0.9
    np.testing.assert_array_equal(
        compiled.marked(k)[outside], (tabulated <= compiled.epsilon)[outside]
    )


def test_sampled_fit_generalizes_to_held_out_configurations():
    case = cases.two_dof(4)
    model, params, positions = _model(case)
    compiled, fit = compile_model(case, positions, samples=8000, seed=3)
    assert fit.fit_points == 8000 and fit.held_out_residual is not None
    assert fit.held_out_residual <= 1.5 * fit.residual + 1e-12  # no overfitting
    k = np.arange(case.grid.size)  # every one of 65536 points, not only the samples
    tabulated = surrogate.surrogate_cost(case, model, params)
    assert np.max(np.abs(compiled.encoded_cost(k) - tabulated)) <= compiled.fuzz


def test_amplification_with_the_learned_oracle_finds_an_analytically_verified_grasp():
    case = cases.dual_arm(2, tolerance=0.3)
    compiled, _ = compile_model(case, _model(case)[2])
    K = optimal_iterations(case.grid.size, int(compiled.marked(np.arange(case.grid.size)).sum()))
    key = _best_key(compiled, K, 5, 100)
    assert case.verify(case.grid.decode(key)).within_tolerance[0]


def test_only_a_unit_weight_position_term_is_compiled():
    case = cases.two_dof(2)
    term = case.cost.terms[0]
    plain = Term("position", 1.0, term.function)  # the name alone is not the structure
    doubled = PositionTerm("position", 2.0, term.function, targets=term.targets)
    moved = PositionTerm("anything", 1.0, term.function, targets=term.targets + 0.1)
    for terms in ((plain,), (doubled,), (term, Term("extra", 1.0, term.function))):
        bad = type(case)(**{**case.__dict__, "cost": Cost(case.grid, terms)})
        with pytest.raises(ValueError, match="only the unit-weight position cost"):
            compile_case(bad)
    shifted = type(case)(**{**case.__dict__, "cost": Cost(case.grid, (moved,))})
    dec = decompose_case(shifted)  # the targets are read from the term
    assert dec.constant != decompose_case(case).constant


@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda: compile_case(cases.one_dof(2), epsilon=0.0), ValueError, "epsilon"),
        (
            lambda: compile_case(cases.one_dof(2)).circuit(-1),
            ValueError,
            "iterations must be an integer >= 0",
        ),
        (
            lambda: compile_model(cases.dual_arm(2), cases.dual_arm(2).end_effectors, samples=3),
            ValueError,
            "samples must be an integer",
        ),
        (
            lambda: compile_model(cases.dual_arm(2), lambda v: np.full((len(v), 2, 2), np.nan)),
            ValueError,
            "positions",
        ),
        (
            lambda: compile_model(cases.dual_arm(2), lambda v: np.zeros((len(v), 3))),
            ValueError,
            "positions",
        ),
    ],
)
def test_bad_input_names_the_parameter(call, error, match):
    with pytest.raises(error, match=match):
        call()
