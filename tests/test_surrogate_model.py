"""The circuits: numpy path vs PennyLane and Qiskit, the Fig. 3 ansatz, the learned A, bad input."""

import numpy as np
import pennylane as qml
import pytest
from pennylane import numpy as pnp
from qiskit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp, Statevector
from surrogate_support import exact_fk_params, make_case, random_params, trained

from qkinlib import cases
from qkinlib import surrogate as S
from qkinlib.encoding import Axis, Grid
from qkinlib.search import StatePreparation, grover
from qkinlib.surrogate.model import (
    LENGTH_ENCODINGS,
    _decode_length,
    _pennylane_qnode,
    _product_distribution,
    encode_length,
)

CASES = [("one_dof", 3), ("two_dof", 3), ("dual_arm", 3)]


@pytest.mark.parametrize("name,qubits", CASES)
@pytest.mark.parametrize("layers,encoding", [(1, "arccos"), (2, "linear")])
def test_numpy_path_and_qiskit_export_equal_pennylane(name, qubits, layers, encoding):
    case = make_case(name, qubits)
    model = S.build_model(case, layers=layers, length_encoding=encoding)
    params = random_params(model, seed=layers)
    values = case.grid.decode(np.random.default_rng(1).integers(0, case.grid.size, 9))
    reference = model.positions(params, case.grid, values, method="pennylane")
    fast = model.positions(params, case.grid, values)
    assert fast.shape == (9, len(case.arms), 2)
    np.testing.assert_allclose(fast, reference, atol=1e-10, rtol=0)
    exported = model.positions(params, case.grid, values, method="qiskit")
    np.testing.assert_allclose(exported, reference, atol=1e-8, rtol=0)


def test_bound_circuit_for_one_configuration():
    case = make_case("two_dof", 3)
    model = S.build_model(case)
    params = random_params(model, seed=9)
    value = case.grid.decode(np.array([1234]))[0]
    exported = S.to_qiskit(model, params)
    qc = exported.bound(case.grid, value)
    assert qc.num_qubits == model.num_wires and not qc.parameters
    got = [Statevector(qc).expectation_value(o).real for o in exported.observables]
    reference = model.positions(params, case.grid, value[None], method="pennylane")
    np.testing.assert_allclose(got, reference.ravel(), atol=1e-8, rtol=0)


def test_adjoint_gradient_equals_pennylane_autograd():
    case = cases.two_dof(2)
    model = S.build_model(case, layers=2)
    params = random_params(model, seed=3)
    phi = model.encode(case.grid, case.grid.decode(np.arange(0, case.grid.size, 23)))
    weights = np.random.default_rng(4).normal(size=(phi.shape[0], len(model.arms[0].observables)))

    def loss(angles):
        qnode = _pennylane_qnode(model, S.SurrogateParams((angles,), params.weights, params.bias))
        return pnp.sum(pnp.stack(qnode(phi), axis=1) * weights)

    reference = qml.grad(loss)(pnp.array(params.angles[0], requires_grad=True))
    ours = model.arm_backward(model.arm_forward(0, params.angles[0], phi)[1], weights)
    np.testing.assert_allclose(ours, reference, atol=1e-10, rtol=0)


@pytest.mark.parametrize("name,qubits", CASES + [("planar_chain", 3)])
def test_analytic_fk_lies_in_the_model_family(name, qubits):
    case = cases.planar_chain(3, qubits) if name == "planar_chain" else make_case(name, qubits)
    model = S.build_model(case)
    got = model.positions(exact_fk_params(model), case.grid, v := case.grid.all_values())
    np.testing.assert_allclose(got, case.end_effectors(v), atol=1e-12, rtol=0)


def test_length_encodings_invert():
    lengths = np.linspace(0.1, 2.0, 17)
    for enc in LENGTH_ENCODINGS:
        a = encode_length(lengths, 0.1, 2.0, enc)
        assert np.all((a >= 0) & (a <= np.pi))
        np.testing.assert_allclose(_decode_length(a, 0.1, 2.0, enc), lengths, atol=1e-12)
    cos = np.cos(encode_length(lengths, 0.1, 2.0))  # arccos: <Z> is affine in the length
    np.testing.assert_allclose(cos, (2 * lengths - 2.1) / 1.9, atol=1e-12)


_ONE = cases.one_dof(3)
_MODEL = S.build_model(_ONE)
_PARAMS = _MODEL.init_params(np.random.default_rng(0))
_NAN = _ONE.grid.decode(np.arange(3))
_NAN[1, 0] = np.nan
_AXES = cases.two_dof(3).grid.axes
_SHORT = Grid([a if a.name != "l2" else Axis("l2", 0.1, 1.0, 3) for a in _AXES])
_OTHER = S.build_model(_ONE, layers=2).init_params(np.random.default_rng(0))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: _MODEL.positions(_PARAMS, _ONE.grid, _NAN), "finite"),
        (lambda: _MODEL.positions(_PARAMS, _ONE.grid, np.zeros((3, 5))), "shape"),
        (lambda: S.build_model(cases.two_dof(3)).check_grid(_ONE.grid), "lacks the axes"),
        (lambda: _MODEL.positions(_PARAMS, _ONE.grid, _NAN[:1], method="x"), "method"),
        (lambda: S.build_model(cases.two_dof(3)).check_grid(_SHORT), "built for"),
        (lambda: S.build_model(_ONE, layers=0), "layers"),
        (lambda: S.build_model(_ONE, layers=9), "layers"),
        (lambda: S.build_model(_ONE, length_encoding="log"), "length_encoding"),
        (lambda: S.build_model(cases.two_dof(4), circuit="fig3"), "at most 12"),
        (lambda: S.to_qiskit(_MODEL, _OTHER), "params do not fit"),
    ],
)
def test_bad_model_inputs_are_refused(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def _qiskit_ansatz_expectations(ansatz, theta, k):
    n = ansatz.num_qubits
    qc = QuantumCircuit(n)
    for q in range(n):
        if k >> q & 1:
            qc.x(q)
    for layer in range(ansatz.layers):
        for q in range(n):
            qc.rx(theta[2 * layer * n + q], q)
        for q in range(n):
            qc.ry(theta[(2 * layer + 1) * n + q], q)
        for q in range(n):
            qc.cx(q, (q + 1) % n)
    sv = Statevector(qc)
    strings = [
        SparsePauliOp.from_sparse_list([("Z" * len(o), list(o), 1)], n) for o in ansatz.observables
    ]
    return [sv.expectation_value(s).real for s in strings]


def test_ansatz_matches_qiskit_and_its_gradient_finite_differences():
    ansatz = S.build_model(cases.two_dof(2), circuit="fig3", layers=2)
    theta = np.random.default_rng(0).normal(size=ansatz.num_angles)
    ks = np.array([0, 9, 130, 255])
    for row, k in zip(ansatz.forward_backward(theta, ks)[0], ks):
        assert np.allclose(row, _qiskit_ansatz_expectations(ansatz, theta, int(k)), atol=1e-12)
    ansatz = S.build_model(cases.one_dof(3), circuit="fig3", layers=2)
    rng = np.random.default_rng(1)
    theta, ks = rng.normal(size=ansatz.num_angles), np.arange(0, 64, 7)
    weights = rng.normal(size=(len(ks), len(ansatz.observables)))
    grad = ansatz.forward_backward(theta, ks, lambda e: weights)[1]
    for i in (0, 5, ansatz.num_angles - 1):
        step = np.zeros_like(theta)
        step[i] = 1e-6
        up, down = (ansatz.forward_backward(theta + d, ks)[0] for d in (step, -step))
        assert grad[i] == pytest.approx(np.sum(weights * (up - down)) / 2e-6, abs=1e-6)


def _surrogate_cost_setup(qubits=3):
    case, model, result, _ = trained("two_dof", 3, train_size=512, steps=1000)
    case = cases.two_dof(qubits)  # the model is continuous: its parameters serve any resolution
    cost = S.surrogate_cost(case, model, result.params)
    eps = float(np.quantile(case.position_cost(case.grid.all_values()), 0.005))
    # The temperature is chosen by the surrogate's own oracle, as without the analytic model.
    learn = S.learn_state_preparation
    found = [learn(cost, case.grid, temperature=t, steps=200) for t in (0.03, 0.1, 0.3, 1.0)]
    return case, cost, eps, max(found, key=lambda a: a.good_probability(cost <= eps))


def test_learned_a_beats_uniform_and_amplifies_through_qkinlib_search():
    case, cost, eps, a = _surrogate_cost_setup()
    mask = case.position_cost(case.grid.all_values()) <= eps
    assert 0 < mask.mean() < a.good_probability(mask)
    assert a.good_probability(mask) == pytest.approx(np.sum(a.probabilities()[mask]))
    assert a.history[-1] < a.history[0]
    case, cost, eps, a = _surrogate_cost_setup(qubits=2)  # 8 qubits: the gate-level circuit
    mask, prep = cost <= eps, a.to_search()
    kw = dict(case=case, seed=3, shots=64)
    kw |= dict(state_preparation=prep)
    runs = {m: grover(cost, eps, method=m, **kw) for m in ("statevector", "circuit")}
    uniform = grover(cost, eps, method="statevector", case=case, seed=3, shots=64)
    for r in runs.values():
        assert r.good_probability == pytest.approx(a.good_probability(mask))
    sv = runs["statevector"]
    assert runs["circuit"].success_probability == pytest.approx(sv.success_probability, abs=1e-9)
    assert a.good_probability(mask) > mask.mean() and sv.iterations <= uniform.iterations
    if sv.iterations:
        assert sv.success_probability > a.good_probability(mask)


def test_learned_a_minimizes_the_free_energy_and_exports_its_amplitudes():
    case, cost, _, _ = _surrogate_cost_setup()
    a = S.learn_state_preparation(cost, case.grid, temperature=0.3, steps=400)

    def free_energy(angles):  # from the full distribution, not the training's contraction
        p1 = np.sin(angles / 2) ** 2
        p = _product_distribution(p1)
        entropy = -np.sum(p1 * np.log(p1) + (1 - p1) * np.log(1 - p1))
        return np.sum(p * cost) / a.temperature - entropy

    f0 = free_energy(a.angles)
    for q in range(case.grid.num_qubits):
        for d in (-0.02, 0.02):
            assert free_energy(a.angles + d * (np.arange(len(a.angles)) == q)) >= f0 - 1e-9
    prep = a.to_search()  # Qiskit qubit q is bit q of the grid's flat index
    assert isinstance(prep, StatePreparation) and prep.num_qubits == case.grid.num_qubits
    np.testing.assert_allclose(Statevector(prep.qc).data, np.sqrt(a.probabilities()), atol=1e-12)
    np.testing.assert_allclose(prep.amplitudes(), np.sqrt(a.probabilities()), atol=1e-12)


@pytest.mark.parametrize(
    "cost, temperature, match",
    [
        (np.zeros(3), 1.0, "shape"),
        (np.full(16, np.nan), 1.0, "finite"),
        (np.zeros(16), 0.0, "temperature"),
    ],
)
def test_bad_state_preparation_inputs(cost, temperature, match):
    grid = cases.one_dof(2).grid
    with pytest.raises(ValueError, match=match):
        S.learn_state_preparation(cost, grid, temperature=temperature)
    a = S.learn_state_preparation(np.arange(grid.size, dtype=float), grid, temperature=1.0, steps=5)
    with pytest.raises(ValueError, match="mask"):
        a.good_probability(np.zeros(3, dtype=bool))
