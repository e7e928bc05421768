"""The simulators agree with each other, Qiskit and Qulacs; grover verifies, reports, refuses."""

import numpy as np
import pytest
import qulacs
from qiskit import QuantumCircuit
from qiskit.circuit.library import grover_operator
from qiskit.quantum_info import Statevector
from qulacs import gate

from qkinlib import budget, cases, search
from qkinlib.search import StatePreparation, grover_circuit, run_circuit, simulate
from qkinlib.search.oracle import SHOT_CHUNK, ArrayMarkedSet, _multinomial, resolve
from qkinlib.search.simulate import _qulacs_run, final_state, statevector_state

COST = np.linspace(0.0, 1.0, 16)


def qulacs_state(mask, k, prep=None, *, oracle="diagonal"):
    prep = prep or StatePreparation.uniform(mask.size.bit_length() - 1)
    state, phase = _qulacs_run(mask, k, prep, oracle)
    return state.get_vector() * phase


def _random_mask(n, m, seed):
    mask = np.zeros(1 << n, dtype=bool)
    mask[np.random.default_rng(seed).choice(1 << n, m, replace=False)] = True
    return mask


def _qiskit_reference(mask, iterations, prep_circuit=None):
    n = mask.size.bit_length() - 1
    q = grover_operator(Statevector(mask.astype(complex)), state_preparation=prep_circuit)
    qc = QuantumCircuit(n)
    qc.compose(prep_circuit, inplace=True) if prep_circuit is not None else qc.h(range(n))
    for _ in range(iterations):
        qc.compose(q, inplace=True)
    return Statevector(qc).data


def _qulacs_reflection(mask, iterations, start):
    """A diagonal oracle and Qulacs' StateReflection about |s>."""
    n = mask.size.bit_length() - 1
    s = qulacs.QuantumState(n)
    s.load(start.astype(complex))
    psi = s.copy()
    oracle = gate.DiagonalMatrix(list(range(n)), np.where(mask, -1.0, 1.0).astype(complex))
    reflection = gate.StateReflection(s)
    for _ in range(iterations):
        oracle.update_quantum_state(psi)
        reflection.update_quantum_state(psi)
    return psi.get_vector()


@pytest.mark.parametrize("n,m,k", [(6, 1, 6), (7, 5, 3), (8, 40, 2), (5, 0, 2), (5, 32, 1)])
def test_final_states_agree_with_qiskit_and_qulacs_to_1e9(n, m, k):
    mask = _random_mask(n, m, seed=n + m)
    reference = _qiskit_reference(mask, k)  # amplitudes, global phase included
    uniform = np.full(1 << n, 2 ** (-n / 2))
    np.testing.assert_allclose(statevector_state(mask, k), reference, atol=1e-9)
    np.testing.assert_allclose(final_state(mask, k), reference, atol=1e-9)
    for form in ("diagonal", "marked"):
        circ = Statevector(grover_circuit(mask, k, measure=False, oracle=form)).data
        np.testing.assert_allclose(circ, reference, atol=1e-9)
        ours = qulacs_state(mask, k, oracle=form)
        np.testing.assert_allclose(ours, reference, atol=1e-9)
        np.testing.assert_allclose(ours, _qulacs_reflection(mask, k, uniform), atol=1e-9)


def test_non_uniform_preparations_agree_on_every_simulator_and_with_qiskit():
    rng = np.random.default_rng(4)
    v = rng.normal(size=32) + 1j * rng.normal(size=32)
    preps = [
        StatePreparation.from_amplitudes(v / np.linalg.norm(v)),
        StatePreparation.from_probabilities(rng.dirichlet(np.ones(32))),
        StatePreparation.product(cases.two_dof(1, target=(0.5, 0.5)).grid, [[0.3, 0.7]] * 4),
    ]
    for prep in preps:
        n = prep.num_qubits
        mask = _random_mask(n, 3 if n == 5 else 2, seed=2)
        for k in (0, 1, 3):
            ours = qulacs_state(mask, k, prep)
            np.testing.assert_allclose(ours, statevector_state(mask, k, prep), atol=1e-9)
            np.testing.assert_allclose(ours, final_state(mask, k, prep), atol=1e-9)
            np.testing.assert_allclose(ours, _qiskit_reference(mask, k, prep.circuit()), atol=1e-9)
            reflected = _qulacs_reflection(mask, k, prep.amplitudes())
            np.testing.assert_allclose(ours, reflected, atol=1e-9)


def test_aer_reports_the_same_distribution_and_matching_counts_in_one_run(monkeypatch):
    from qiskit_aer import AerSimulator

    aer_shots, run = [], AerSimulator.run
    monkeypatch.setattr(
        AerSimulator,
        "run",
        lambda self, qc, **kw: aer_shots.append(kw["shots"]) or run(self, qc, **kw),
    )
    mask = _random_mask(7, 3, seed=1)
    k = search.optimal_iterations(128, 3)
    counts, probs = run_circuit(grover_circuit(mask, k), shots=4000, seed=17)
    expected = simulate.outcome_probabilities(mask, k)
    np.testing.assert_allclose(probs, expected, atol=1e-9)
    for b, p in enumerate(expected):
        c = counts.get(format(b, "07b"), 0)
        assert abs(c - 4000 * p) <= 5 * np.sqrt(4000 * p * (1 - p)) + 1
    small = mask[:16] | np.eye(16, dtype=bool)[3]
    counts, p = run_circuit(grover_circuit(small, 1), SHOT_CHUNK + 1, seed=5)
    keys, c = _multinomial(np.arange(16), p, SHOT_CHUNK + 1, np.random.default_rng(5))
    assert counts == {format(int(i), "04b"): int(v) for i, v in zip(keys, c)}
    assert aer_shots == [4000, 1]  # beyond one batch Aer runs once, counts from its p


@pytest.mark.parametrize(
    "case,eps",
    [(cases.two_dof(3), 0.01), (cases.dual_arm(3), 0.3), (cases.one_dof(7), None)],
    ids=["two_dof", "dual_arm", "one_dof-14q"],
)
def test_grover_methods_agree_on_a_case(case, eps):
    eps = float(np.sort(case.cost.diagonal())[5]) if eps is None else eps
    runs = {m: search.grover(case, eps, method=m, seed=3, shots=2000) for m in search.METHODS}
    ref = runs["exact"]
    assert ref.marked_count == int(np.sum(case.cost.diagonal() <= eps)) > 0
    p = ref.success_probability
    for r in runs.values():
        assert (r.marked_count, r.iterations) == (ref.marked_count, ref.iterations)
        assert r.success_probability == pytest.approx(p, abs=1e-9)
        np.testing.assert_allclose(r.probabilities, ref.probabilities, atol=1e-9)
        assert sum(r.counts.values()) == 2000 and r.oracle_queries == r.iterations * 2000
        assert abs(r.good_shots - 2000 * p) <= 5 * np.sqrt(2000 * p * (1 - p)) + 1
        assert r.status == "ok" and r.best.feasible


def test_solutions_in_qiskit_bit_order_nothing_or_everything_marked_and_the_hints():
    case = cases.two_dof(3)
    r = search.grover(case, 0.01, method="circuit", seed=0, shots=500)
    marked = set(np.flatnonzero(case.cost.diagonal() <= 0.01))
    good = sum(c for b, c in r.counts.items() if case.grid.from_bitstring(b) in marked)
    assert good == r.good_shots > 450
    assert len(r.solutions) == len(r.counts) and r.best is r.solutions[0]
    assert sum(s.hits for s in r.verified) == r.verified_shots
    for s in r.solutions:
        assert r.counts[s.bitstring] == s.hits and case.grid.from_bitstring(s.bitstring) == s.index
        np.testing.assert_allclose(case.grid.decode(s.index), list(s.values.values()))
        e = np.sqrt(case.position_cost(case.grid.decode(s.index)[None])[0])
        assert s.error == pytest.approx(e) and s.feasible == (s.index in marked)
    case = cases.two_dof(3)
    for method in search.METHODS:
        r = search.grover(case, 0.5 * case.cost.diagonal().min(), method=method, seed=1, shots=64)
        assert r.status == "no_marked_states" and not r.found and "beyond reach" in r.message
        assert (r.marked_count, r.iterations, r.success_probability) == (0, 0, 0.0)
        assert "retrain" not in r.message and sum(r.counts.values()) == 64
        r = search.grover(COST, 2.0, method=method, seed=0, shots=32)
        assert r.status == "all_marked" and "wrong unit" in r.message and r.good_shots == 32
        assert r.iterations == 0 and r.success_probability == pytest.approx(1.0, abs=1e-12)
    true_cost = case.cost.diagonal()
    wrong = true_cost[::-1].copy()  # a badly trained "surrogate": the check rejects its marks
    r = search.grover(wrong, np.sort(wrong)[3], case=case, seed=2)
    assert r.marked_count == 4 and r.best.verified_cost == pytest.approx(true_cost[r.best.index])
    assert r.status == "not_verified" and "retrain the surrogate" in r.message
    space, _ = resolve(np.arange(16.0))  # a marked set with its own membership: the costliest
    r = search.grover(ArrayMarkedSet(space, 0.5, np.arange(16) == 15), 0.5, seed=0, shots=200)
    assert r.good_shots == r.counts.get("1111", 0) > 150


def _product_preparation(case, peak, sharpness):
    marginals = []
    for i, axis in enumerate(case.grid.axes):
        d = np.abs(np.arange(axis.levels) - peak[i])
        w = np.exp(-np.minimum(d, axis.levels - d) / sharpness)
        marginals.append(w / w.sum())
    return StatePreparation.product(case.grid, marginals, name="biased"), marginals


def test_amplitude_amplification_with_biased_starts_up_to_36_qubits():
    case = cases.two_dof(3)
    prep, _ = _product_preparation(case, case.grid.split(int(np.argmin(case.cost.diagonal()))), 3)
    mask = case.cost.diagonal() <= 0.01
    a = float(np.sum(prep.amplitudes()[mask] ** 2))
    runs = {
        m: search.grover(case, 0.01, method=m, seed=4, state_preparation=prep)
        for m in search.METHODS
    }
    for r in runs.values():
        assert r.good_probability == pytest.approx(a, rel=1e-12) and r.iterations_saved > 0
        assert r.success_probability == pytest.approx(
            search.success_probability(a, r.iterations), abs=1e-9
        )
        np.testing.assert_allclose(r.probabilities, runs["exact"].probabilities, atol=1e-9)
    case = cases.dual_arm(9)
    marked = search.marked_set(case, case.epsilon)  # counted by pairs, sampled from the marked
    assert marked.method == "pairs" and marked.indices().size == marked.count > 0
    draws = marked.sample(np.random.default_rng(0), 200)
    np.testing.assert_array_equal(case.cost.at(draws) <= case.epsilon, True)
    levels = case.grid.split(marked.indices())
    feasible = case.verify(case.grid.decode(marked.indices())).feasible
    prep, marginals = _product_preparation(case, levels[np.argmax(feasible)], 20.0)
    r = search.grover(marked, case.epsilon, state_preparation=prep, seed=0, shots=256)
    a = sum(np.prod([marginals[i][levels[j, i]] for i in range(4)]) for j in range(len(levels)))
    assert r.good_probability == pytest.approx(a, rel=1e-12)
    assert r.iterations < r.uniform_iterations / 10 and r.good_shots == 256 and r.status == "ok"
    ok = dict(zip(marked.indices().tolist(), feasible))
    assert r.verified_shots == sum(s.hits for s in r.solutions if ok[s.index]) > 0


def test_qulacs_samples_come_from_qulacs_and_follow_its_seed():
    state = _qulacs_run(_random_mask(6, 4, seed=3), 3, StatePreparation.uniform(6), "diagonal")[0]
    a, b, c = (np.asarray(state.sampling(500, s)) for s in (11, 11, 12))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c) and np.all((a >= 0) & (a < 64))


@pytest.mark.parametrize(
    "kw, error, match",
    [
        (dict(epsilon=np.nan), ValueError, "epsilon"),
        (dict(epsilon="small"), TypeError, "epsilon"),
        (dict(cost=np.zeros(15)), ValueError, "cost"),
        (dict(cost=[0.1, np.nan, 0.2, 0.3]), ValueError, "cost"),
        (dict(cost="abc"), TypeError, "cost"),
        (dict(cost=np.ones(4) * (1 + 1j)), TypeError, "cost"),
        (dict(iterations=-1), ValueError, "iterations"),
        (dict(iterations=1.5), TypeError, "iterations"),
        (dict(shots=0), ValueError, "shots"),
        (dict(method="annealing"), ValueError, "method"),
        (dict(seed=-1), ValueError, "seed"),
        (dict(oracle="qrom"), ValueError, "oracle"),
        (dict(state_preparation=StatePreparation.uniform(5)), ValueError, "acts on 5 qubits"),
        (dict(state_preparation=np.ones(16) / 4), TypeError, "state_preparation"),
        (dict(cost=search.marked_set(COST, 0.5), epsilon=0.4), ValueError, "epsilon"),
    ],
)
def test_bad_input_is_named(kw, error, match):
    kw = {"cost": COST, "epsilon": 0.5, **kw}
    with pytest.raises(error, match=match):
        search.grover(kw.pop("cost"), kw.pop("epsilon"), **kw)


def _never_mark(*args, **kwargs):
    raise AssertionError("the marked set was computed before the size check")


DENSE = StatePreparation.from_probabilities(np.full(1 << 15, 2.0**-15))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: search.grover(cases.two_dof(9), 1e-4, method="circuit"), "up to 20 qubits"),
        (lambda: search.grover(cases.two_dof(4), 0.02, method="qulacs"), "16-qubit Qulacs"),
        (lambda: search.grover(cases.one_dof(15), 1e-4, method="statevector"), "30-qubit state"),
        (
            lambda: search.grover(np.zeros(1 << 15), 0.5, method="qulacs", state_preparation=DENSE),
            "cannot build the state preparation",
        ),
    ],
)
def test_oversized_runs_are_refused_before_marking(monkeypatch, call, match):
    monkeypatch.setattr(simulate, "_mark", _never_mark)
    budget_bytes = 32 << 30 if "30-qubit" in match else 2 << 20  # peak of 30 qubits: 26 GiB
    monkeypatch.setattr(budget, "available_bytes", lambda *a: budget_bytes)
    with pytest.raises(ValueError, match=match):
        call()


def test_runs_growing_with_the_iterations_are_priced(monkeypatch):
    monkeypatch.setenv(budget.TIME_BUDGET_ENV, "10")
    with pytest.raises(ValueError, match="iterations=100000 Grover operators .* would take"):
        search.grover(COST[:4], 0.3, method="circuit", iterations=10**5)  # ~35 s, 1.2 GB
    with pytest.raises(ValueError, match="iterations=10000000000 on the 'statevector'"):
        search.grover(COST, 0.3, method="statevector", iterations=10**10)
    costs = []
    monkeypatch.setattr(budget, "require_time", lambda s, *a, **k: costs.append(s))
    monkeypatch.setattr(simulate, "require_memory", lambda b, *a, **k: costs.append(b))
    for m, form in ((256, "marked"), (257, "diagonal")):  # "auto" is priced as the form it builds
        mask = np.zeros(1 << 10, dtype=bool)
        mask[:m] = True
        assert ("diagonal" in search.phase_oracle(mask).count_ops()) == (form == "diagonal")
        assert (len(simulate._oracle_gates(mask, "auto")) == 1) == (form == "diagonal")
        costs.clear()
        for o in ("auto", form, "diagonal", "marked"):
            simulate._require_circuit(10, 1, m, o)
        auto, same, diagonal, marked = (costs[i : i + 2] for i in range(0, 8, 2))  # bytes, s
        assert auto == same != (diagonal if form == "marked" else marked)
