"""Readout mitigation, Z-type observables and resource counts of circuits on a device.

Readout: ``A[i, j] = P(read i | prepared j)`` (bit ``b`` = classical bit ``b``), inverted by
least squares on the probability simplex.
"""

from __future__ import annotations

import io
import json
import math
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field, fields, replace
from functools import reduce

import cvxpy as cp
import numpy as np
from qiskit import QuantumCircuit, qpy
from qiskit.quantum_info import SparsePauliOp
from qiskit.transpiler import generate_preset_pass_manager

from ..budget import require_memory
from ..validation import array, boolean, choice, indices, instance, integer
from .backend import (
    CircuitCounts,
    Device,
    SampleRun,
    _check_run,
    _measured_qubits,
    _redacting,
    _sample,
    _transpile,
)

MAX_MITIGATION_BITS = 10  # dense A: ~0.1 s at 8 bits, ~15 s at 10
MAX_FULL_AUTO_BITS = 4
AUTO_LEVEL3_MAX_QUBITS = 16
_NOT_GATES = {"barrier", "delay"}


@dataclass(frozen=True)
class AssignmentCalibration:
    """A readout model of physical ``qubits`` (classical bit order); columns sum to 1.

    ``"full"``: one ``(2**n, 2**n)`` matrix from all basis states (correlated errors);
    ``"tensored"``: ``(2, 2)`` per bit (entry ``b``), from the all-0 and all-1 states.
    """

    backend: str
    qubits: tuple[int, ...]
    method: str
    matrices: tuple[np.ndarray, ...]
    shots: int

    def matrix(self) -> np.ndarray:
        """The full assignment matrix ``(2**n, 2**n)``, ``A[read, prepared]``."""
        if self.method == "full":
            return self.matrices[0]
        require_memory(8 * 4 ** len(self.qubits), "the assignment matrix")
        return reduce(np.kron, reversed(self.matrices))  # bit 0: the rightmost factor

    def readout_errors(self) -> np.ndarray:
        """Per-bit ``(P(1|0), P(0|1))``, shape ``(n, 2)``, averaged over the other bits."""
        if self.method == "tensored":
            return np.array([[m[1, 0], m[0, 1]] for m in self.matrices])
        A, n = self.matrices[0], len(self.qubits)
        one = [((np.arange(2**n) >> b) & 1).astype(bool) for b in range(n)]
        flips = [[A[np.ix_(o, ~o)].sum(0).mean(), A[np.ix_(~o, o)].sum(0).mean()] for o in one]
        return np.array(flips)


def _states(method: str, n: int):
    return range(2**n) if method == "full" else (0, 2**n - 1)


def _calibration_circuits(num_qubits: int, qubits: tuple, method: str) -> list[QuantumCircuit]:
    """Circuit ``j`` prepares basis state ``j`` (X on ``qubits[b]`` for bit ``b``), reads it."""
    circuits = []
    for j in _states(method, len(qubits)):
        qc = QuantumCircuit(num_qubits, len(qubits), name=f"cal_{method}_{j}")
        for b, q in enumerate(qubits):
            if (j >> b) & 1:
                qc.x(q)
        qc.barrier(qubits)
        qc.measure(list(qubits), range(len(qubits)))
        circuits.append(qc)
    return circuits


def _from_run(run: SampleRun) -> AssignmentCalibration:
    """The assignment matrices of a finished run of :func:`_calibration_circuits`."""
    names = [c.name for c in run.circuits]
    method = names[0].split("_")[1] if names and names[0].startswith("cal_") else ""
    qubits = run.circuits[0].measured_qubits if names else ()
    expected = [f"cal_{method}_{j}" for j in _states(method, len(qubits))]
    if run.status != "done" or method not in ("full", "tensored") or names != expected:
        raise ValueError("calibration must be a finished run of calibration circuits, in order")
    if any(c.measured_qubits != qubits for c in run.circuits):
        raise ValueError("calibration circuits must all read the same physical qubits")
    probs = [c.probabilities() for c in run.circuits]
    mats = [np.column_stack(probs)] if method == "full" else []
    for b in range(len(qubits) if method == "tensored" else 0):
        one = ((np.arange(2 ** len(qubits)) >> b) & 1).astype(bool)
        p10, p01 = probs[0][one].sum(), probs[1][~one].sum()  # read 1 | prep 0, read 0 | prep 1
        mats.append(np.array([[1 - p10, p01], [p10, 1 - p01]]))
    return AssignmentCalibration(run.backend, qubits, method, tuple(mats), run.shots)


@_redacting
def calibrate(
    device: Device,
    qubits: Iterable[int],
    *,
    seed: int,
    shots: int = 8000,
    method: str = "auto",
    label: str = "calibration",
    save: bool | None = None,
) -> AssignmentCalibration:
    """Measure the assignment matrix of physical ``qubits`` on ``device``.

    ``qubits``: distinct, in classical-bit order (at most 10), e.g.
    ``run.circuits[0].measured_qubits``; ``method``: ``"full"``, ``"tensored"`` or ``"auto"``
    (full up to 4 bits); the rest as for :func:`~qkinlib.hardware.run_circuits` (a saved
    calibration record can stand in for the calibration).

    Examples
    --------
    >>> from qkinlib.hardware import emulated_device
    >>> cal = calibrate(emulated_device("fake_manila"), [3, 4], seed=7, shots=2000)
    >>> cal.method, cal.qubits, cal.matrix().shape, bool((cal.readout_errors() < 0.1).all())
    ('full', (3, 4), (4, 4), True)
    """
    instance(device, "device", Device, "qkinlib.hardware.Device")
    if isinstance(qubits, (str, bytes)) or not isinstance(qubits, Iterable):
        raise TypeError(f"qubits must be a sequence of qubit indices, got {type(qubits).__name__}")
    qubits = tuple(integer(q, f"qubits[{i}]") for i, q in enumerate(qubits))
    n = device.num_qubits
    if not qubits or len(set(qubits)) != len(qubits) or not all(0 <= q < n for q in qubits):
        raise ValueError(f"qubits must be distinct physical qubits in [0, {n}), got {qubits!r}")
    if len(qubits) > MAX_MITIGATION_BITS:
        raise ValueError(f"qubits: at most {MAX_MITIGATION_BITS} bits can be mitigated")
    if choice(method, "method", ("auto", "full", "tensored")) == "auto":
        method = "full" if len(qubits) <= MAX_FULL_AUTO_BITS else "tensored"
    seed, shots, save = _check_run(label, seed, shots, save)
    # Level 0 keeps the trivial layout: virtual qubit k is physical qubit k.
    isa = _transpile(_calibration_circuits(n, qubits, method), device, seed, level=0)
    run = _sample(isa, device, label, seed, shots, save, hardware_options=False)
    return _from_run(run)


@dataclass(frozen=True)
class MitigatedDistribution:
    """Measured (``raw``) and mitigated distributions ``(2**n,)``; ``residual = ||A p - q||``."""

    qubits: tuple[int, ...]
    method: str
    raw: np.ndarray
    mitigated: np.ndarray
    residual: float

    def probability(self, outcomes, *, mitigated: bool = True) -> float:
        """Total probability of the outcome indices ``outcomes`` (``int(bitstring, 2)``)."""
        p = self.mitigated if boolean(mitigated, "mitigated") else self.raw
        k = indices(outcomes, "outcomes", size=p.size, ndim=1)
        return float(sum(p[i] for i in sorted(set(k.tolist()))))

    def distance(self, ideal, *, mitigated: bool = True) -> float:
        """Total variation distance ``0.5 sum |p - ideal|`` to a distribution ``(2**n,)``."""
        p = self.mitigated if boolean(mitigated, "mitigated") else self.raw
        return float(0.5 * np.abs(p - array(ideal, "ideal", shape=p.shape, low=0.0)).sum())


@_redacting
def mitigate(counts, calibration) -> MitigatedDistribution:
    """Readout-mitigated distribution: least squares on the probability simplex (cvxpy).

    ``counts``: a ``CircuitCounts`` of the calibrated qubits, or counts or probabilities
    ``(2**n,)`` indexed by ``int(bitstring, 2)``; ``calibration``: from :func:`calibrate`,
    or the saved record of a calibration run.

    Examples
    --------
    >>> from qkinlib.hardware.mitigation import AssignmentCalibration
    >>> misread = np.array([[0.95, 0.1], [0.05, 0.9]])  # bit 0: 1 read as 0 one time in ten
    >>> cal = AssignmentCalibration("fake", (3, 4), "tensored", (misread, np.eye(2)), 100)
    >>> result = mitigate([0, 0, 10, 90], cal)  # "10" read 10 times, "11" 90 times
    >>> result.raw.round(3).tolist(), result.mitigated.round(3).tolist()
    ([0.0, 0.0, 0.1, 0.9], [0.0, 0.0, 0.0, 1.0])
    """
    types = (AssignmentCalibration, SampleRun)
    instance(calibration, "calibration", types, "AssignmentCalibration or calibration SampleRun")
    if isinstance(calibration, SampleRun):
        calibration = _from_run(calibration)
    choice(calibration.method, "calibration.method", ("full", "tensored"))
    if isinstance(counts, CircuitCounts) and counts.measured_qubits != calibration.qubits:
        raise ValueError(
            f"counts read physical qubits {counts.measured_qubits}, the calibration "
            f"{calibration.qubits}; calibrate the qubits the circuit measures"
        )
    n = len(calibration.qubits)
    if isinstance(counts, CircuitCounts):
        q = counts.probabilities()
    else:
        q = array(counts, "counts", shape=(2**n,), low=0.0)
        if q.sum() <= 0:
            raise ValueError("counts must have a positive total")
        q = q / q.sum()
    A = calibration.matrix()
    p = cp.Variable(2**n, nonneg=True)
    # The norm (not its square) keeps Clarabel accurate to ~1e-10 when the residual is tiny.
    problem = cp.Problem(cp.Minimize(cp.norm2(A @ p - q)), [cp.sum(p) == 1])
    problem.solve(solver=cp.CLARABEL)
    if p.value is None or problem.status not in ("optimal", "optimal_inaccurate"):
        raise RuntimeError(f"readout mitigation did not converge (cvxpy status {problem.status})")
    x = np.clip(p.value, 0.0, None)  # the interior point can sit 1e-10 outside the simplex
    x /= x.sum()
    residual = float(np.linalg.norm(A @ x - q))
    return MitigatedDistribution(calibration.qubits, calibration.method, q, x, residual)


@_redacting
def diagonal_moments(distribution, observables) -> tuple[np.ndarray, np.ndarray]:
    """Mean and single-shot variance ``(len(observables),)`` of Z-type observables.

    ``observables``: real ``I``/``Z`` ``SparsePauliOp`` s on ``n <= 20`` qubits;
    ``distribution`` ``(2**n,)``: probabilities or counts, bit ``b`` = qubit ``b``.

    Examples
    --------
    >>> ops = [SparsePauliOp("ZZ"), SparsePauliOp("IZ")]
    >>> mean, variance = diagonal_moments([0.5, 0, 0, 0.5], ops)  # a Bell pair
    >>> mean.tolist(), variance.tolist()
    ([1.0, 0.0], [0.0, 1.0])
    """
    ops = [observables] if isinstance(observables, SparsePauliOp) else observables
    instance(ops, "observables", (list, tuple), "SparsePauliOp or a sequence of them")
    if not ops:
        raise ValueError("observables must hold at least one SparsePauliOp, got none")
    for i, op in enumerate(ops):
        instance(op, f"observables[{i}]", SparsePauliOp, "SparsePauliOp")
    p = array(distribution, "distribution", ndim=1, low=0.0)
    if p.size < 2 or p.size & (p.size - 1) or p.size > 2**20 or p.sum() <= 0:
        what = "a vector of length 2**n (n <= 20) with a positive total"
        raise ValueError(f"distribution must be {what}, got shape {p.shape}")
    n = p.size.bit_length() - 1
    if any(op.num_qubits != n for op in ops):
        raise ValueError(f"observables must act on {n} qubits (the distribution has 2**{n})")
    bits = (np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1  # (2**n, n)
    p = p / p.sum()
    means, variances = [], []
    for op in ops:
        if op.paulis.x.any():
            raise ValueError(f"observables must hold only I and Z Pauli terms, got {op.paulis[0]}")
        coeffs = np.asarray(op.coeffs)
        if np.any(np.abs(coeffs.imag) > 1e-12 * max(1.0, np.abs(coeffs).max())):
            raise ValueError("observables must have real coefficients (Hermitian), got complex")
        coeffs = (coeffs * (-1j) ** op.paulis.phase).real
        values = (1 - 2 * ((bits @ op.paulis.z.T.astype(int)) & 1)) @ coeffs
        means.append(p @ values)
        variances.append(p @ (values - means[-1]) ** 2)
    return np.array(means), np.array(variances)


@dataclass(frozen=True)
class ResourceReport:
    """Resources of one circuit transpiled to a device; ``transpile_seconds``: wall time.

    Depths are critical paths without barriers; ``estimated_success = prod (1 - error)``.
    """

    name: str
    device: str
    method: str
    logical_qubits: int
    qubits: int
    two_qubit_gates: int
    depth: int
    two_qubit_depth: int
    operations: dict
    estimated_success: float
    log10_success: float
    error_source: str
    transpile_seconds: float = field(compare=False)
    circuit: QuantumCircuit = field(repr=False, compare=False)

    @property
    def measured_qubits(self) -> tuple[int, ...]:
        """Physical qubit read into each classical bit of the transpiled circuit."""
        return _measured_qubits(self.circuit)

    def repeated(self, times: int) -> ResourceReport:
        """``times`` copies in sequence: counts, depth (upper bound), ``log10_success``."""
        times = integer(times, "times", low=1, high=10**12)
        log10_p = self.log10_success * times
        scaled = {k: getattr(self, k) * times for k in ("two_qubit_gates", "depth")}
        scaled |= {"two_qubit_depth": self.two_qubit_depth * times, "log10_success": log10_p}
        scaled |= {"estimated_success": 10.0**log10_p, "name": f"{self.name} x{times}"}
        ops = {k: v * times for k, v in self.operations.items()}
        method = f"{self.method}; one copy counted, x{times} extrapolated"
        return replace(self, method=method, operations=ops, **scaled)

    def to_arrays(self) -> dict:
        """The report as numpy arrays (the circuit as QPY bytes), for :mod:`qkinlib.cache`."""
        buffer = io.BytesIO()
        qpy.dump(self.circuit, buffer)
        skip = ("operations", "circuit")
        out = {f.name: np.array(getattr(self, f.name)) for f in fields(self) if f.name not in skip}
        out["operations"] = np.array(json.dumps(self.operations, sort_keys=True))
        out["circuit"] = np.frombuffer(buffer.getvalue(), dtype=np.uint8)
        return out

    @classmethod
    def from_arrays(cls, arrays) -> ResourceReport:
        """Inverse of :meth:`to_arrays`."""
        values = {k: arrays[k].item() for k in arrays if k not in ("operations", "circuit")}
        (circuit,) = qpy.load(io.BytesIO(arrays["circuit"].tobytes()))
        return cls(**values, operations=json.loads(str(arrays["operations"])), circuit=circuit)


@_redacting
def resource_report(
    circuit: QuantumCircuit, device: Device, *, seed: int, mode: str = "auto"
) -> ResourceReport:
    """Transpile ``circuit`` for ``device`` and count its resources.

    Success ``prod (1 - e)`` over the instructions' errors (no idling, no crosstalk).
    ``mode``: ``"level3"``/``"level1"``, the device's pass manager and per-qubit errors;
    ``"unrouted"``, native gates, all-to-all, median errors (a lower bound); ``"auto"``:
    level 3 up to 16 qubits, else level 1.

    Examples
    --------
    >>> from qkinlib.hardware import emulated_device
    >>> bell = QuantumCircuit(2, 2, name="bell")
    >>> _ = bell.h(0), bell.cx(0, 1), bell.measure([0, 1], [0, 1])
    >>> report = resource_report(bell, emulated_device("fake_manila"), seed=7)
    >>> report.qubits, report.two_qubit_gates, 0.5 < report.estimated_success < 1.0
    (2, 1, True)
    >>> ResourceReport.from_arrays(report.to_arrays()) == report
    True
    """
    instance(circuit, "circuit", QuantumCircuit, "qiskit QuantumCircuit")
    instance(device, "device", Device, "qkinlib.hardware.Device")
    seed = integer(seed, "seed", low=0, high=2**63 - 1)
    mode = choice(mode, "mode", ("auto", "level3", "level1", "unrouted"))
    if mode == "auto":
        mode = "level3" if circuit.num_qubits <= AUTO_LEVEL3_MAX_QUBITS else "level1"
    if mode != "unrouted" and circuit.num_qubits > device.num_qubits:
        more = f"more than the {device.num_qubits} of {device.name}"
        use = "use mode='unrouted' for a connectivity-free estimate"
        raise ValueError(f"circuit has {circuit.num_qubits} qubits, {more}; {use}")
    target = device.backend.target
    start = time.perf_counter()
    medians = None
    if mode == "unrouted":
        control = ("if_else", "for_loop", "switch_case", "while_loop")
        native = [n for n in target.operation_names if n not in control]
        pm = generate_preset_pass_manager(1, basis_gates=native, seed_transpiler=seed)
        method = "unrouted: native gates, all-to-all connectivity (lower bound)"
        medians = {}
        for n in native:
            errors = [p.error for p in target[n].values() if p is not None and p.error is not None]
            medians |= {n: float(np.median(errors))} if errors else {}
    else:
        level = 3 if mode == "level3" else 1
        pm = generate_preset_pass_manager(level, backend=device.backend, seed_transpiler=seed)
        method = f"transpiled to the device, optimization_level={level}"
    transpiled = pm.run(circuit)
    seconds = time.perf_counter() - start
    log_p = 0.0
    gates = [i for i in transpiled.data if i.operation.name != "barrier"]
    active = set()
    for i in gates:
        name = i.operation.name
        if name in _NOT_GATES:
            continue
        active |= {transpiled.find_bit(q).index for q in i.qubits}
        if medians is not None:
            error = medians.get(name)
        else:
            qargs = tuple(transpiled.find_bit(q).index for q in i.qubits)
            props = target[name].get(qargs) if name in target.operation_names else None
            error = None if props is None else props.error
        if error:
            log_p += math.log1p(-min(error, 1.0 - 1e-300))
    two_qubit = sum(len(i.qubits) == 2 for i in gates)
    head = (circuit.name, device.name, method, circuit.num_qubits, len(active), two_qubit)
    depth = transpiled.depth(lambda i: i.operation.name != "barrier")
    depth2 = transpiled.depth(lambda i: len(i.qubits) == 2 and i.operation.name != "barrier")
    source = "median" if medians is not None else "per-qubit"
    success = (math.exp(log_p), log_p / math.log(10), source)
    ops = dict(Counter(i.operation.name for i in gates))
    return ResourceReport(*head, depth, depth2, ops, *success, seconds, transpiled)
