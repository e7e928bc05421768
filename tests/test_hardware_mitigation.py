"""qkinlib.hardware.mitigation against known confusion matrices, SciPy's NNLS, Statevector,
the surrogate's numpy path and direct counts on the transpiled circuit."""

from __future__ import annotations

import math
from functools import reduce

import numpy as np
import pytest
from hardware_support import brisbane, ghz, grover
from qiskit import QuantumCircuit, transpile
from qiskit.providers.fake_provider import GenericBackendV2
from qiskit.quantum_info import SparsePauliOp, Statevector, random_statevector
from qiskit_aer import AerSimulator
from qiskit_aer.noise import NoiseModel, ReadoutError
from scipy.optimize import nnls
from surrogate_support import make_case, random_params

from qkinlib import hardware as hw
from qkinlib import surrogate as S
from qkinlib.hardware.backend import CircuitCounts, SampleRun
from qkinlib.hardware.mitigation import AssignmentCalibration, _from_run

# P(read | prepared) per qubit, rows = prepared 0/1, columns = read 0/1 (Aer's convention).
P = [0.95, 0.05, 0.10, 0.90, 0.98, 0.02, 0.07, 0.93, 0.90, 0.10, 0.04, 0.96]
READOUT = dict(enumerate(np.reshape(P, (3, 2, 2)).tolist()))
TRUE = reduce(np.kron, [np.array(READOUT[q]).T for q in (2, 1, 0)])  # A[read, prep], bit 0 right


def synthetic_device() -> hw.Device:
    noise = NoiseModel()
    for q, probs in READOUT.items():
        noise.add_readout_error(ReadoutError(probs), [q])
    simulator = AerSimulator(noise_model=noise)
    return hw.emulated_device(GenericBackendV2(3, seed=1), simulator=simulator)


def sampled_run(A: np.ndarray, method: str, rng, shots=20000) -> SampleRun:  # from A[read, prep]
    n = int(np.log2(A.shape[0]))
    circuits = []
    for j in range(2**n) if method == "full" else (0, 2**n - 1):
        draw = rng.multinomial(shots, A[:, j])
        counts = {format(i, f"0{n}b"): int(c) for i, c in enumerate(draw)}
        circuits.append(CircuitCounts(f"cal_{method}_{j}", tuple(range(n)), counts))
    return SampleRun("cal", "synthetic", False, None, "done", shots, 0, {}, "", {}, tuple(circuits))


def test_calibration_recovers_known_and_correlated_readout_and_matches_nnls():
    for method in ("full", "tensored"):
        cal = hw.calibrate(synthetic_device(), [0, 1, 2], seed=3, shots=20000, method=method)
        assert cal.method == method and cal.qubits == (0, 1, 2)
        np.testing.assert_allclose(cal.matrix().sum(axis=0), 1.0, atol=1e-12)
        np.testing.assert_allclose(cal.matrix(), TRUE, atol=0.011)  # 5 sigma at 20000 shots
        expected = [[READOUT[q][0][1], READOUT[q][1][0]] for q in (0, 1, 2)]
        np.testing.assert_allclose(cal.readout_errors(), expected, atol=0.011)
    # Qubits 0 and 1 flip together (P(read 11 | prepared 00) = 0.1), never one alone.
    correlated = np.eye(4) * 0.9
    correlated[0, 3] = correlated[3, 0] = correlated[1, 2] = correlated[2, 1] = 0.1
    rng = np.random.default_rng(5)
    full, tensored = (_from_run(sampled_run(correlated, m, rng)) for m in ("full", "tensored"))
    np.testing.assert_allclose(full.matrix(), correlated, atol=0.011)
    np.testing.assert_allclose(tensored.readout_errors(), 0.1, atol=0.011)  # marginals agree
    assert np.abs(tensored.matrix() - correlated).max() > 0.05  # the product model cannot
    cal = AssignmentCalibration("synthetic", (0, 1, 2), "full", (TRUE,), 1)
    p_true = np.array([0.5, 0, 0, 0, 0, 0.1, 0, 0.4])
    result = hw.mitigate(TRUE @ p_true, cal)
    np.testing.assert_allclose(result.mitigated, p_true, atol=1e-6)
    assert result.residual < 1e-6 and result.probability([7, 0, 7]) == pytest.approx(0.9, abs=1e-6)
    rng = np.random.default_rng(7)
    A = np.eye(8) + rng.uniform(0, 0.08, (8, 8))
    A /= A.sum(axis=0)
    q = rng.dirichlet(np.ones(8) * 0.3)  # generally not in A(simplex)
    result = hw.mitigate(q, AssignmentCalibration("synthetic", (0, 1, 2), "full", (A,), 1))
    x, _ = nnls(np.vstack([A, 1e4 * np.ones(8)]), np.concatenate([q, [1e4]]))  # sum(p) = 1
    np.testing.assert_allclose(result.mitigated, x / x.sum(), atol=1e-4)
    assert result.mitigated.min() >= 0 and result.mitigated.sum() == pytest.approx(1, abs=1e-12)
    assert np.linalg.solve(A, q).min() < 0  # unconstrained inversion leaves the simplex


def test_mitigation_on_fakebrisbane_and_a_saved_calibration_record(monkeypatch, tmp_path):
    run = hw.run_circuits(ghz(3), brisbane(), label="ghz3", seed=21, shots=8000)
    ideal = np.zeros(8)
    ideal[[0, 7]] = 0.5
    for method in ("full", "tensored"):
        cal = hw.calibrate(brisbane(), run.circuits[0].measured_qubits, seed=22, method=method)
        result = hw.mitigate(run.circuits[0], cal)
        assert result.distance(ideal) < result.distance(ideal, mitigated=False)
        assert result.probability([0, 7]) > result.probability([0, 7], mitigated=False)
    monkeypatch.setenv("QKINLIB_DATA_DIR", str(tmp_path))
    cal = hw.calibrate(synthetic_device(), [2, 0], seed=9, shots=2000, label="cal-a", save=True)
    (record,) = hw.load_runs(label="cal-a")
    counts = CircuitCounts("c", (2, 0), {"00": 40, "01": 60})
    np.testing.assert_array_equal(_from_run(record).matrix(), cal.matrix())
    assert hw.mitigate(counts, record).qubits == (2, 0)
    np.testing.assert_allclose(cal.readout_errors()[0], [0.10, 0.04], atol=0.03)  # bit 0: qubit 2


CAL = AssignmentCalibration("synthetic", (0, 1, 2), "full", (TRUE,), 1)
UNFINISHED = SampleRun("x", "b", 0, None, "done", 1, 0, {}, "", {}, ())
BAD_MITIGATION = [
    (lambda: hw.mitigate(CircuitCounts("c", (0, 1, 5), {"000": 3}), CAL), "calibrate the qubits"),
    (lambda: hw.mitigate(np.ones(4), CAL), "shape"),
    (lambda: hw.mitigate(np.ones(8), UNFINISHED), "calibration must be a finished run"),
    (lambda: hw.calibrate(brisbane(), [0, 0], seed=1), "distinct physical qubits"),
    (lambda: hw.calibrate(brisbane(), range(11), seed=1), "at most 10"),
    (lambda: hw.calibrate(brisbane(), [0, 1], seed=1, method="inverse"), "method"),
    (lambda: hw.calibrate(brisbane(), [0.7], seed=1), r"qubits\[0\] must be an integer"),
    (lambda: hw.diagonal_moments(np.ones(4), [SparsePauliOp("XZ")]), "only I and Z"),
    (lambda: hw.diagonal_moments(np.ones(8), [SparsePauliOp("ZZ")]), "act on 3 qubits"),
    (lambda: hw.diagonal_moments(np.ones(3), [SparsePauliOp("ZZ")]), r"length 2\*\*n"),
    (lambda: hw.diagonal_moments([1, -1, 0.5, 0.5], [SparsePauliOp("ZZ")]), "entries >= 0"),
    (lambda: hw.diagonal_moments(np.ones(4), [SparsePauliOp("ZZ", coeffs=[1j])]), "real"),
    (lambda: hw.diagonal_moments(np.ones(4), ["ZZ"]), "SparsePauliOp"),
    (lambda: hw.resource_report(ghz(2), brisbane(), seed=1, mode="fast"), "mode must be one of"),
    (lambda: hw.resource_report("ghz", brisbane(), seed=1), "circuit must be a qiskit"),
    (lambda: hw.resource_report(ghz(130), brisbane(), seed=1, mode="level1"), "mode='unrouted'"),
]


@pytest.mark.parametrize("call, match", BAD_MITIGATION)
def test_bad_inputs_are_clear_errors(call, match):
    with pytest.raises((TypeError, ValueError), match=match):
        call()


def test_moments_equal_statevector_ones_and_the_surrogate_readout():
    rng = np.random.default_rng(3)
    state = random_statevector(16, seed=11)
    labels = [["".join(rng.choice(["I", "Z"], 4)) for _ in range(4)] for _ in range(5)]
    ops = [SparsePauliOp(strings, rng.normal(size=4)) for strings in labels]
    means, variances = hw.diagonal_moments(state.probabilities(), ops)
    for op, mean, var in zip(ops, means, variances):
        expected = state.expectation_value(op).real
        assert mean == pytest.approx(expected, abs=1e-12)
        assert var == pytest.approx(state.expectation_value(op @ op).real - expected**2, abs=1e-12)
    np.testing.assert_allclose(hw.diagonal_moments(7 * state.probabilities(), ops)[0], means)
    flipped = [0, 1, 0, 0, 0, 0, 0, 0]  # only qubit 0 is 1: "001"
    z = [SparsePauliOp(s) for s in ("IIZ", "ZII", "IZZ")]
    assert hw.diagonal_moments(flipped, z)[0].tolist() == [-1.0, 1.0, -1.0]
    case = make_case("dual_arm", 3)  # two arms: readout on both wire blocks
    model, grid = S.build_model(case), case.grid
    params = random_params(model, seed=4)
    observables = S.to_qiskit(model, params).observables
    values = grid.decode(np.array([5, 1000, 3333]))
    reference = model.positions(params, grid, values).reshape(len(values), -1)
    for value, expected in zip(values, reference):
        p = Statevector(S.to_qiskit(model, params).bound(grid, value)).probabilities()
        np.testing.assert_allclose(hw.diagonal_moments(p, observables)[0], expected, atol=1e-10)
    qc = S.to_qiskit(model, params).bound(grid, values[1])
    exact, variance = hw.diagonal_moments(Statevector(qc).probabilities(), observables)
    qc.measure_all()
    sim = AerSimulator(seed_simulator=9)
    counts = sim.run(transpile(qc, sim, seed_transpiler=9), shots=20000).result().get_counts()
    p = CircuitCounts(qc.name, tuple(range(qc.num_qubits)), counts).probabilities()
    sigma = np.sqrt(variance / 20000)  # the shot noise of each mean
    assert np.all(sigma > 0)
    assert np.all(abs(hw.diagonal_moments(p, observables)[0] - exact) < 5 * sigma)


def layered_depth(circuit: QuantumCircuit, counts) -> int:  # longest path; counts(i): adds 1?
    level, deepest = {}, 0
    for instr in circuit.data:
        wires = list(instr.qubits) + list(instr.clbits)
        end = max((level.get(w, 0) for w in wires), default=0) + bool(counts(instr))
        level |= dict.fromkeys(wires, end)
        deepest = max(deepest, end)
    return deepest


@pytest.mark.parametrize("mode", ["level3", "level1"])
def test_report_equals_direct_counts_on_the_transpiled_circuit(mode):
    qc, _ = grover(3, 0b011)
    report = hw.resource_report(qc, brisbane(), seed=4, mode=mode)
    t, props = report.circuit, brisbane().backend.properties()
    assert f"optimization_level={mode[-1]}" in report.method and report.logical_qubits == 3
    gates = [i for i in t.data if i.operation.name != "barrier"]
    assert report.qubits == len({t.find_bit(q).index for i in gates for q in i.qubits}) >= 3
    assert report.two_qubit_gates == sum(len(i.qubits) == 2 for i in gates)
    assert report.two_qubit_gates == report.operations["ecr"]
    assert report.depth == layered_depth(t, lambda i: i.operation.name != "barrier")
    assert report.two_qubit_depth == layered_depth(t, lambda i: len(i.qubits) == 2 and i in gates)
    p = 1.0  # prod(1 - e) from the BackendProperties (the calibration file, not the Target)
    for i in gates:
        qubits = [t.find_bit(q).index for q in i.qubits]
        name = i.operation.name
        measured = name == "measure"
        p *= 1 - (props.readout_error(qubits[0]) if measured else props.gate_error(name, qubits))
    assert report.estimated_success == pytest.approx(p, rel=1e-9)
    assert report.log10_success == pytest.approx(math.log10(p), rel=1e-9)
    again = hw.resource_report(qc, brisbane(), seed=4, mode=mode)
    assert again == report and hw.ResourceReport.from_arrays(report.to_arrays()) == report


def test_wide_circuits_unrouted_and_repeated_blocks():
    auto = hw.resource_report(ghz(36), brisbane(), seed=1)  # 36 qubits > 16: level 1
    unrouted = hw.resource_report(ghz(36), brisbane(), seed=1, mode="unrouted")
    assert "optimization_level=1" in auto.method and unrouted.error_source == "median"
    assert unrouted.qubits == 36 and unrouted.two_qubit_gates == 35 <= auto.two_qubit_gates
    target = brisbane().backend.target
    errors = {n: [p.error for p in target[n].values() if p and p.error is not None] for n in target}
    med = {n: np.median(errors[n]) for n in ("ecr", "sx", "x", "measure")}
    expected = np.prod([1 - med.get(i.operation.name, 0.0) for i in unrouted.circuit.data])
    assert unrouted.estimated_success == pytest.approx(expected, rel=1e-9)
    assert hw.resource_report(ghz(130), brisbane(), seed=1, mode="unrouted").qubits == 130
    block = ghz(3).remove_final_measurements(inplace=False)
    one = hw.resource_report(block, brisbane(), seed=3, mode="unrouted")
    three = one.repeated(3)
    direct = hw.resource_report(block.repeat(3).decompose(), brisbane(), seed=3, mode="unrouted")
    assert three.two_qubit_gates == direct.two_qubit_gates == 3 * one.two_qubit_gates
    # Transpiled together, single-qubit gates merge: the extrapolation is slightly pessimistic.
    assert direct.log10_success * 1.1 <= three.log10_success <= direct.log10_success
    assert direct.depth <= three.depth and "x3 extrapolated" in three.method
    with pytest.raises(ValueError, match="times"):
        one.repeated(0)
