"""What the oracles cost: gate counts, resource rows, fault-tolerant estimates, verdict.

Counts are in Clifford + T + Toffoli + ``rz`` without optimization, so a composition's counts
are its parts' sums (depths add: an upper bound); ``qdk``'s estimator prices them physically.
"""

from __future__ import annotations

import math
import warnings
from collections import Counter
from dataclasses import dataclass, replace
from functools import cache

import numpy as np
from qiskit import QuantumCircuit, transpile
from qiskit.circuit.library import DiagonalGate, ModularAdderGate, QFTGate
from qiskit.providers import BackendV2
from qiskit.synthesis import adder_ripple_c04

from .. import cases as case_factories
from .. import classical
from ..cases import Case
from ..search import marked_set, optimal_iterations
from ..search.iterations import MAX_ITERATIONS
from ..surrogate import load_pretrained
from ..surrogate.model import check_surrogate
from ..validation import choice, function, instance, integer, real, text
from .compile import CompiledCost, _compile, _decompose
from .readout import OracleCheck, _diagonals, _mcz, _readout_oracle

FT_BASIS = ("ccx", "cx", "cz", "swap", "h", "s", "sdg", "x", "y", "z", "t", "tdg", "rz")
BASIS = ("cx", "rz", "sx", "x")  # the logical basis of resources()
QUBIT_MODELS = tuple(
    f"qubit_{m}" for m in "gate_ns_e3 gate_ns_e4 gate_us_e3 gate_us_e4 maj_ns_e4 maj_ns_e6".split()
)
ARITHMETIC = "arithmetic"
_QDK_KEYS = "numQubits tCount rotationCount rotationDepth cczCount".split()


@dataclass(frozen=True)
class GateCounts:
    """Logical counts: ``ccx``, ``T``/``T^dagger``, other ``rz``, Cliffords; depths.

    ``rotation_depth``: the longest chain of rotations; ``a + b`` is sequential composition.

    Examples
    --------
    >>> c = GateCounts(3, 1, 1, 2, 2, 3, 0)
    >>> (c + c).toffoli, c.times(10**20).non_clifford
    (2, 400000000000000000000)
    """

    qubits: int
    toffoli: int
    t: int
    rotations: int
    rotation_depth: int
    depth: int
    clifford: int

    def __add__(self, other: GateCounts) -> GateCounts:
        """Sequential composition: counts and depths add, qubits are the larger."""
        pairs = zip(self._counts, other._counts)
        return GateCounts(max(self.qubits, other.qubits), *(a + b for a, b in pairs))

    @property
    def _counts(self) -> tuple[int, ...]:
        return self.toffoli, self.t, self.rotations, self.rotation_depth, self.depth, self.clifford

    def times(self, repeats: int) -> GateCounts:
        """``repeats >= 0`` sequential copies (Python ints: no overflow)."""
        k = integer(repeats, "repeats", low=0)
        return GateCounts(self.qubits, *(k * a for a in self._counts))

    @property
    def non_clifford(self) -> int:
        """Toffolis + T gates + rotations."""
        return self.toffoli + self.t + self.rotations


_CLIFFORD = GateCounts(0, 0, 0, 0, 0, 1, 1)  # one Clifford gate in one layer


def _layer(width: int) -> GateCounts:
    return GateCounts(width, 0, 0, 0, 0, 1 if width else 0, width)


def _count(circuit: QuantumCircuit) -> GateCounts:
    """Transpile to ``FT_BASIS`` and count; refuses an ancilla-free multi-controlled X."""
    for inst in circuit.data:
        if inst.operation.name.startswith("mcx") and inst.operation.num_qubits > 3:
            raise ValueError("build multi-controlled X gates with one clean ancilla to count them")
    tc = transpile(circuit, basis_gates=list(FT_BASIS), optimization_level=0)
    totals = dict.fromkeys(("toffoli", "t", "rotations", "clifford"), 0)
    depth, rdepth = [0] * tc.num_qubits, [0] * tc.num_qubits
    for inst in tc.data:
        if inst.operation.name == "barrier":
            continue
        name, kind = inst.operation.name, "clifford"
        if name in ("t", "tdg", "ccx"):
            kind = "toffoli" if name == "ccx" else "t"
        elif name == "rz":  # pi/2 multiples: Clifford; odd pi/4 multiples: T
            a = float(inst.operation.params[0]) / (math.pi / 4)
            kind = "rotations" if abs(a - round(a)) >= 1e-9 else ("clifford", "t")[round(a) % 2]
        totals[kind] += 1
        qs = [tc.find_bit(q).index for q in inst.qubits]
        d = max(depth[q] for q in qs) + 1
        r = max(rdepth[q] for q in qs) + (kind == "rotations")
        for q in qs:
            depth[q], rdepth[q] = d, r
    clifford = totals.pop("clifford")
    return GateCounts(tc.num_qubits, *totals.values(), max(rdepth), max(depth), clifford)


@cache
def _zero_reflection(q: int, k: int) -> GateCounts:
    """``A S_0 A^dagger``, ``A = H`` on ``k`` key qubits, ``S_0`` on all ``q`` (+ ancilla)."""
    qc = QuantumCircuit(q + 1)
    qc.h(range(k))
    qc.compose(_one_mark(q), inplace=True)
    qc.h(range(k))
    return _count(qc)


def _generic_diagonal(w: int) -> QuantumCircuit:
    qc = QuantumCircuit(w)
    phases = np.exp(1j * np.random.default_rng(w).uniform(0, 2 * np.pi, 2**w))
    qc.append(DiagonalGate(list(phases)), range(w))
    return qc


@cache
def _diagonal(w: int) -> GateCounts:
    """A diagonal of generic phases on ``w`` qubits; beyond 10 by the counted recurrence."""
    if w <= 10:
        return _count(_generic_diagonal(w))
    p, n = _diagonal(w - 1), 2**w
    return GateCounts(w, 0, 0, n - 1, 2 * p.rotation_depth + w - 3, 2 * p.depth + 2 * w - 6, n - 2)


@cache
def _iqft(width: int) -> GateCounts:
    qc = QuantumCircuit(width)
    qc.append(QFTGate(width).inverse(), range(width))
    return _count(qc)


def _table_counts(n: int, m: int) -> GateCounts:
    """Unary-iteration lookup (Babbush et al. 2018): ``2 (2**n - 2)`` Toffolis, ``n-1`` ancillas."""
    toffoli, clifford = 2 * (2**n - 2), 3 * (2**n - 2) + 2 + m
    return GateCounts(2 * n - 1, toffoli, 0, 0, 0, toffoli + clifford, clifford)


def _majority(r: int) -> QuantumCircuit:
    """``-1`` when at least ``(r+1)/2`` of the first ``r`` (odd) qubits are 1 (counter, ancilla)."""
    c = max(1, math.ceil(math.log2((r + 1) / 2)) + 1)
    counter, ancilla = list(range(r, r + c)), r + c
    init, adds = QuantumCircuit(r + c + 1), QuantumCircuit(r + c + 1)
    start = 2 ** (c - 1) - (r + 1) // 2
    init.x([counter[i] for i in range(c) if start >> i & 1])
    for j in range(r):
        for i in reversed(range(c)):  # counter += s_j, most significant bit first
            adds.h(counter[i])
            _mcz(adds, [j, *counter[:i], counter[i]], ancilla)
            adds.h(counter[i])
    qc = init.compose(adds)
    qc.z(counter[-1])
    return qc.compose(adds.inverse()).compose(init)


def _one_mark(n: int) -> QuantumCircuit:
    """``Z`` on ``|0...0>`` of ``n`` key qubits, one clean ancilla: the minimal oracle."""
    qc = QuantumCircuit(n + 1, name="one_mark")
    qc.x(range(n))
    _mcz(qc, range(n), n)
    qc.x(range(n))
    return qc


@dataclass(frozen=True)
class Resources:
    """Qubits, two-qubit gates and depths of ``A`` and of one Grover iteration ``Q``."""

    qubits: int
    a_two_qubit: int
    a_depth: int
    q_two_qubit: int
    q_depth: int
    how: str

    def total_two_qubit(self, iterations: int) -> int:
        """Two-qubit gates of ``A Q**iterations``."""
        return self.a_two_qubit + iterations * self.q_two_qubit


def _parts(compiled: CompiledCost) -> Counter:
    """How many diagonals (by width), modular adders and ``QFT^-1`` the arithmetic ``A`` has."""
    n, b = compiled.decomposition.qubits, compiled.value_qubits
    parts = Counter({("iqft", b): 1})
    for piece in compiled.decomposition.pieces:
        parts[("diagonal", n + len(piece.controls) + 1)] += b
    registers = {p.register for p in compiled.decomposition.pieces}
    parts[("adder", n)] += sum(2 * (len(r) - 1) for r in registers)
    return parts


@cache
def _basis_counts(kind: str, w: int) -> tuple[int, int]:
    qc = _generic_diagonal(w) if kind == "diagonal" else QuantumCircuit(w + w * (kind == "adder"))
    if kind == "adder":
        qc.append(ModularAdderGate(w), range(2 * w))
    elif kind == "iqft":
        qc.append(QFTGate(w).inverse(), range(w))
    elif kind == "reflection":
        qc.x(range(w))
        qc.h(w - 1)
        qc.mcx(list(range(w - 1)), w - 1)
        qc.h(w - 1)
        qc.x(range(w))
    t = transpile(qc, basis_gates=list(BASIS), optimization_level=1, seed_transpiler=0)
    return int(t.num_nonlocal_gates()), int(t.depth())


def resources(compiled: CompiledCost, backend=None, *, whole=False, seed=0) -> Resources:
    """Two-qubit gates and depths of the arithmetic oracle's ``A`` and ``Q`` (basis ``BASIS``).

    By default each part (diagonals, adders, ``QFT^-1``, reflection) is transpiled once and
    the counts added (depths: an upper bound), reaching the paper's scale; ``whole=True`` or
    a ``backend`` (``BackendV2``) transpiles the whole circuits.

    Examples
    --------
    >>> from qkinlib.coherent import compile_case, small_instance
    >>> compiled = compile_case(small_instance(), fuzz_fraction=2.0)
    >>> parts, whole = resources(compiled), resources(compiled, whole=True)
    >>> parts.qubits, parts.q_two_qubit > parts.a_two_qubit, whole.how
    (13, True, 'whole circuit, all-to-all')
    """
    instance(compiled, "compiled", CompiledCost, "qkinlib.coherent.CompiledCost")
    if backend is not None:
        instance(backend, "backend", BackendV2, "qiskit BackendV2")
    seed = integer(seed, "seed", low=0)
    if backend is None and not whole:
        parts = _parts(compiled).items()
        a2 = sum(k * _basis_counts(kind, w)[0] for (kind, w), k in parts)
        ad = sum(k * _basis_counts(kind, w)[1] for (kind, w), k in parts) + 1  # + H
        r2, rd = _basis_counts("reflection", q := compiled.num_qubits)
        how = "composition of synthesized parts"
        return Resources(q, a2, ad, 2 * a2 + r2, 2 * ad + rd + 1, how)
    kwargs = dict(optimization_level=1, seed_transpiler=seed)
    if backend is None:
        kwargs["basis_gates"], how = list(BASIS), "whole circuit, all-to-all"
    else:
        kwargs["backend"], how = backend, f"whole circuit on {getattr(backend, 'name', backend)}"
    tA = transpile(compiled.state_preparation(), **kwargs)
    tQ = transpile(compiled.grover_operator(), **kwargs)
    counts = (tA.num_nonlocal_gates(), tA.depth(), tQ.num_nonlocal_gates(), tQ.depth())
    return Resources(compiled.num_qubits, *map(int, counts), how)


@dataclass(frozen=True)
class PrecisionPlan:
    """``t = precision_bits + extra_bits``, ``repetitions`` of the QML readout; ``R``, ``eta`` m."""

    readout_scale: float
    error_per_coordinate: float
    precision_bits: int
    extra_bits: int
    repetitions: int
    failure_per_query: float

    @property
    def precision(self) -> int:
        """``t``, the phase qubits per readout."""
        return self.precision_bits + self.extra_bits

    def row(self) -> dict:
        """The plan as a table row."""
        values = (self.readout_scale, 1e3 * self.error_per_coordinate, self.precision_bits)
        values += (self.precision, self.repetitions, self.failure_per_query)
        return dict(zip(("R (m)", "η (mm)", "n", "t", "r", "failure / query"), values))


def tolerable_failure(iterations: int) -> float:
    """Failure per query ``d = (0.1 / (4 K))**2``: ``K`` iterations lose at most 0.1 success.

    Examples
    --------
    >>> tolerable_failure(100)
    6.25e-08
    """
    return (0.1 / (4 * integer(iterations, "iterations", low=1, high=MAX_ITERATIONS))) ** 2


def _nc_failure(extra_bits: int) -> float:
    """Phase estimation misses by more than ``2**-n`` (Nielsen & Chuang, Eq. (5.35))."""
    return 1.0 / (2 * (2**extra_bits - 2))


def precision_plan(case: Case, model, params, *, failure_per_query=None) -> PrecisionPlan:
    """``t`` (and repetitions) for the readout oracle to resolve ``case.tolerance``.

    ``eta = tolerance / (2 sqrt(2))`` per coordinate, ``n = ceil(log2(pi R / eta))`` bits.
    Without ``failure_per_query``: one estimate, the fewest extra bits failing ``<= 1/4``;
    with it, the cheapest odd majority of ``r`` (Hoeffding: ``exp(-2 r (1/2 - q)**2)``).

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof()
    >>> plan = precision_plan(case, *surrogate.load_pretrained(case))
    >>> plan.precision_bits, plan.precision, plan.repetitions
    (15, 18, 1)
    """
    check_surrogate(model, params, case)
    q = failure_per_query
    q = None if q is None else real(q, "failure_per_query", low=0.0, high=0.5, low_open=True)
    return _plan(case, model, params, q)


def _plan(case, model, params, target: float | None) -> PrecisionPlan:
    scale = max(float((d.max(axis=1) - d.min(axis=1)).max()) for d in _diagonals(model, params))
    eta = 0.5 * case.tolerance / math.sqrt(2)
    n = max(1, math.ceil(math.log2(math.pi * max(scale, 1e-12) / eta)))
    readouts = 2 * len(model.arms)
    if target is None:
        p = next(p for p in range(2, 40) if readouts * _nc_failure(p) <= 0.25)
        return PrecisionPlan(scale, eta, n, p, 1, min(1.0, readouts * _nc_failure(p)))
    options = []
    for p in range(2, 16):
        q = readouts * _nc_failure(p)
        if q < 0.5:
            r = max(1, math.ceil(math.log(1 / target) / (2 * (0.5 - q) ** 2)))
            r += 1 - r % 2  # odd
            options.append((r * 2**p, p, r, q))
    _, p, r, q = min(options)
    return PrecisionPlan(scale, eta, n, p, r, math.exp(-2 * r * (0.5 - q) ** 2))


def _qml_counts(case, model, params, precision: int, repetitions: int = 1) -> GateCounts:
    """A readout-oracle call, ``2 V + Z`` or ``2 r V + majority(r)``; ``V``: QPEs and tables."""
    spec = _readout_oracle(case, model, params, precision)
    t, V = spec.precision, GateCounts(0, 0, 0, 0, 0, 0, 0)
    for i in range(len(spec.readouts)):
        step = _count(spec.controlled_grover(i, sign=False, ancilla=True))
        V = V + _count(spec.preparation(i)) + _layer(t) + step.times(2**t - 1) + _CLIFFORD
        V = V + _iqft(t)
    b = spec.value_qubits
    if t + 1 <= 10:
        V = V + _count(spec.value_stage())
    else:  # generic diagonals: an upper bound
        V = V + _layer(b) + _diagonal(t + 1).times(len(spec.readouts) * b) + _layer(b) + _iqft(b)
    if repetitions == 1:
        return replace(V.times(2) + _CLIFFORD, qubits=spec.num_qubits + 1)
    vote = _count(_majority(repetitions))
    ancillas = spec.num_qubits - spec.key_qubits
    qubits = spec.key_qubits + repetitions * ancillas + (vote.qubits - repetitions)
    return replace(V.times(2 * repetitions) + vote, qubits=qubits)


def _arithmetic_counts(compiled: CompiledCost) -> GateCounts:
    """Compute ``v`` (H, diagonals, CDKM adders, offset, ``QFT^-1``), ``Z``, uncompute."""
    compute = _layer(compiled.value_qubits).times(2)
    for (kind, w), k in _parts(compiled).items():
        if kind == "adder" and k:
            compute = compute + _count(adder_ripple_c04(w, kind="fixed")).times(k)
        elif kind != "adder":
            compute = compute + (_diagonal(w) if kind == "diagonal" else _iqft(w)).times(k)
    return replace(compute.times(2) + _CLIFFORD, qubits=compiled.num_qubits + 1)


@dataclass(frozen=True)
class OracleCost:
    """Counts of one oracle ``call``, one ``iteration`` and the ``total`` of ``K`` (after H)."""

    oracle: str
    case: str
    key_qubits: int
    iterations: int
    call: GateCounts
    iteration: GateCounts
    total: GateCounts
    precision: int | None = None
    repetitions: int = 1
    failure_per_query: float = 0.0

    def row(self) -> dict:
        """One call's logical counts, and the whole search's non-Clifford gates."""
        c, keys = self.call, ("qubits", "Toffoli", "T", "rotations", "rotation depth", "depth")
        keys += ("non-Clifford / iteration", "K", "non-Clifford, all K")
        values = (c.qubits, c.toffoli, c.t, c.rotations, c.rotation_depth, c.depth)
        values += (self.iteration.non_clifford, self.iterations, self.total.non_clifford)
        return {"case": self.case, "oracle": self.oracle} | dict(zip(keys, values))


def oracle_costs(case: Case, model=None, params=None, *, marked=None) -> tuple[OracleCost, ...]:
    """Resource rows of the oracles for ``case``, each call, iteration and ``K`` iterations.

    In order: QML one estimate and majority (given a surrogate), arithmetic, table lookup,
    minimal. ``marked``: the number ``m`` of configurations with cost ``<= epsilon`` (counted
    when omitted); ``K`` is Algorithm 1's, at least 1.

    Examples
    --------
    >>> from qkinlib import cases
    >>> from qkinlib.coherent import fault_tolerant_estimate
    >>> rows = oracle_costs(cases.two_dof(3, target=(0.9, 0.4), tolerance=0.2))
    >>> [r.oracle for r in rows], rows[0].iterations
    (['arithmetic', 'table lookup', 'minimal'], 10)
    >>> fault_tolerant_estimate(rows[0].total).ok
    True
    """
    instance(case, "case", Case, "qkinlib.cases.Case")
    if model is not None or params is not None:
        check_surrogate(model, params, case)
    if marked is not None:
        marked = integer(marked, "marked", low=0)
    surrogate = None if model is None else (model, params)
    return _oracle_costs(case, surrogate, marked)


def _oracle_costs(case, surrogate, marked) -> tuple[OracleCost, ...]:
    compiled, n = _compile(case, _decompose(case), case.epsilon, 0.5, 0.0), case.grid.num_qubits
    m = marked_set(case, case.epsilon).count if marked is None else marked
    K = max(1, optimal_iterations(case.grid.size, m))

    def row(name, call, num_qubits, *extra):
        iteration = call + _zero_reflection(num_qubits, n)
        total = _layer(n) + iteration.times(K)
        return OracleCost(name, case.name, n, K, call, iteration, total, *extra)

    rows = []
    if surrogate is not None:
        for target in (None, (0.1 / (4 * K)) ** 2):  # one estimate; tolerable_failure(K)
            plan = _plan(case, *surrogate, target)
            call = _qml_counts(case, *surrogate, plan.precision, plan.repetitions)
            name = "QML readout, " + ("one estimate" if plan.repetitions == 1 else "majority")
            extra = (plan.precision, plan.repetitions, plan.failure_per_query)
            rows.append(row(name, call, call.qubits - 1, *extra))
    rows.append(row(ARITHMETIC, _arithmetic_counts(compiled), compiled.num_qubits))
    rows.append(row("table lookup", _table_counts(n, m), n))
    rows.append(row("minimal", _count(_one_mark(n)), n))
    return tuple(rows)


@dataclass(frozen=True)
class FaultTolerantEstimate:
    """Physical resources of one computation (``None`` where refused); ``runtime`` in s."""

    status: str
    physical_qubits: int | None = None
    code_distance: int | None = None
    runtime: float | None = None
    logical_qubits: int | None = None
    t_factories: int | None = None

    @property
    def ok(self) -> bool:
        """Whether the estimator returned numbers."""
        return self.status == "success"

    def row(self) -> dict:
        """The estimate as a table row (run time in readable units)."""
        keys = ("logical qubits", "physical qubits", "code distance", "T factories", "run time")
        values = (self.logical_qubits, self.physical_qubits, self.code_distance, self.t_factories)
        return dict(zip(keys, (*values, format_duration(self.runtime))))


def format_duration(seconds: float | None) -> str:
    """Seconds as ``"3.2 years"``, ``"5.1 days"``, ``"2.4 h"`` or ``"0.61 s"``.

    Examples
    --------
    >>> format_duration(2e8), format_duration(90.0), format_duration(None)
    ('6.34 years', '90 s', 'refused')
    """
    if seconds is None:
        return "refused"
    seconds = real(seconds, "seconds", low=0.0, unit="s")
    for unit, size in (("years", 3.156e7), ("days", 86400.0), ("h", 3600.0), ("s", 1.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"


def fault_tolerant_estimate(
    counts: GateCounts, *, qubit_model: str = "qubit_gate_ns_e3", error_budget: float = 0.01
) -> FaultTolerantEstimate:
    """Physical qubits, code distance and run time of ``counts`` (``qdk`` estimator, offline).

    Surface code (Floquet for Majorana ``QUBIT_MODELS``), failing with probability at most
    ``error_budget`` in ``(0, 0.5)``; default: 50 ns gates, error ``1e-3``. Refusals: ``status``.

    Examples
    --------
    >>> est = fault_tolerant_estimate(GateCounts(50, 10**6, 10**6, 1000, 500, 10**7, 10**7))
    >>> est.ok, est.code_distance, est.physical_qubits > 10**5
    (True, 19, True)
    """
    instance(counts, "counts", GateCounts, "qkinlib.coherent.GateCounts")
    qubit_model = choice(qubit_model, "qubit_model", QUBIT_MODELS)
    budget = real(error_budget, "error_budget", low=0.0, high=0.5, low_open=True, high_open=True)
    return _estimate(counts, qubit_model, budget)


def _estimate(counts: GateCounts, qubit_model: str, budget: float) -> FaultTolerantEstimate:
    c = counts  # a Toffoli is one CCZ
    values = (c.qubits, c.t, c.rotations, c.rotation_depth, c.toffoli)
    inputs = dict(zip(_QDK_KEYS, map(int, values)))
    with warnings.catch_warnings():  # it points to qdk.qre, which needs pandas
        warnings.simplefilter("ignore", DeprecationWarning)
        from qdk.estimator import EstimatorParams, LogicalCounts, QECScheme

        params = EstimatorParams()
        params.qubit_params.name = qubit_model
        maj = qubit_model.startswith("qubit_maj")
        params.qec_scheme.name = QECScheme.FLOQUET_CODE if maj else QECScheme.SURFACE_CODE
        params.error_budget = budget
        try:
            result = LogicalCounts(inputs).estimate(params)
        except Exception as err:  # the estimator's own refusal (e.g. distance > 50)
            return FaultTolerantEstimate(f"refused: {err}")
    if result["status"] != "success":
        return FaultTolerantEstimate(str(result["status"]))
    pc, br = result["physicalCounts"], result["physicalCounts"]["breakdown"]
    distance, runtime = int(result["logicalQubit"]["codeDistance"]), float(pc["runtime"]) * 1e-9
    logical, factories = int(br["algorithmicLogicalQubits"]), int(br["numTfactories"])
    fields = (int(pc["physicalQubits"]), distance, runtime, logical, factories)
    return FaultTolerantEstimate("success", *fields)


@dataclass(frozen=True)
class SolutionTime:
    """Seconds to a solution (``None``: refused); ``how``: measured, extrapolated, estimated."""

    method: str
    qubits_per_parameter: int
    key_qubits: int
    seconds: float | None
    how: str


def solution_times(
    qubits=(5, 6, 7),
    *,
    marked=None,
    qubit_model="qubit_gate_ns_e3",
    costs=None,
    surrogate=load_pretrained,
) -> tuple[SolutionTime, ...]:
    """Time to solution of the 2R arm (:func:`qkinlib.cases.two_dof`) per qubits/parameter.

    Classical baselines are timed; Grover rows are fault-tolerant run times of ``K``
    iterations with each oracle of :func:`oracle_costs`. By qubits per parameter: ``marked``
    (``m``, counted when absent), ``costs`` (``(OracleCost, FaultTolerantEstimate)`` pairs).
    ``surrogate(case) -> (model, params)`` or ``None``.

    Examples
    --------
    >>> rows = solution_times((4,), marked={4: 1})
    >>> sorted({r.method for r in rows})[:2]
    ['Grover: QML readout, majority', 'Grover: QML readout, one estimate']
    """
    sizes = [integer(n, "qubits", low=2, high=12) for n in qubits]
    qubit_model = choice(qubit_model, "qubit_model", QUBIT_MODELS)
    if surrogate is not None:
        function(surrogate, "surrogate", "a callable case -> (model, params)")
    out = []
    for n in sizes:
        case = case_factories.two_dof(n)
        pairs = (costs or {}).get(n)
        if pairs is None:
            fitted = None if surrogate is None else surrogate(case)
            if fitted is not None:
                check_surrogate(*fitted, case)
            rows = _oracle_costs(case, fitted, (marked or {}).get(n))
            pairs = [(r, _estimate(r.total, qubit_model, 0.01)) for r in rows]
        N = case.grid.num_qubits
        out += [SolutionTime(f"Grover: {r.oracle}", n, N, e.runtime, "estimated") for r, e in pairs]
        sweep = classical.exhaustive_estimate(case, sample=1 << 16)
        out.append(SolutionTime("exhaustive sweep", n, N, sweep.seconds, "extrapolated"))
        for name, method in (("closed-form IK", classical.closed_form), ("Nelder-Mead", None)):
            result = classical.nelder_mead(case, seed=0) if method is None else method(case)
            out.append(SolutionTime(name, n, N, result.wall_time, "measured"))
    return tuple(out)


@dataclass(frozen=True)
class Crossover:
    """``status``: crosses, extrapolated (``key_qubits``), quantum ahead or classical ahead."""

    status: str
    key_qubits: float | None = None

    def __str__(self) -> str:
        if self.status in ("crosses", "extrapolated"):
            return f"N ≈ {self.key_qubits:.0f}" + (" (extrapolated)" * (self.status != "crosses"))
        if self.status == "quantum ahead":
            return "no crossover: Grover is ahead at every size computed"
        return (
            "no crossover: the classical method is ahead at every size and the gap does not close"
        )


def crossover(times, quantum: str, classical_method: str = "exhaustive sweep") -> Crossover:
    """Where ``quantum`` overtakes ``classical_method`` among :func:`solution_times` rows.

    Examples
    --------
    >>> rows = [SolutionTime("q", 0, n, 10.0 * n, "estimated") for n in (8, 12)]
    >>> rows += [SolutionTime("c", 0, n, 2.0**n / 100, "measured") for n in (8, 12)]
    >>> str(crossover(rows, "q", "c"))
    'N ≈ 14 (extrapolated)'
    """
    for t in instance(times, "times", (list, tuple), "list or tuple of SolutionTime"):
        instance(t, "times", SolutionTime, "list or tuple of SolutionTime")
    quantum, classical_method = text(quantum, "quantum"), text(classical_method, "classical_method")
    q = {t.key_qubits: t.seconds for t in times if t.method == quantum and t.seconds}
    c = {t.key_qubits: t.seconds for t in times if t.method == classical_method and t.seconds}
    sizes = sorted(set(q) & set(c))
    if len(sizes) < 2:
        both = f"quantum={quantum!r} and classical_method={classical_method!r}"
        methods = sorted({t.method for t in times})
        raise ValueError(f"times need two sizes with both {both}; times has methods {methods}")
    gap = [math.log(c[s] / q[s]) for s in sizes]  # > 0: Grover is faster
    for (s0, g0), (s1, g1) in zip(zip(sizes, gap), zip(sizes[1:], gap[1:])):
        if (g0 < 0) != (g1 < 0):
            return Crossover("crosses", s0 + (s1 - s0) * g0 / (g0 - g1))
    if gap[-1] >= 0:
        return Crossover("quantum ahead")
    slope = (gap[-1] - gap[-2]) / (sizes[-1] - sizes[-2])
    if slope > 0:
        return Crossover("extrapolated", sizes[-1] - gap[-1] / slope)
    return Crossover("classical ahead")


@dataclass(frozen=True)
class QMLVerdict:
    """The verdict on the QML oracle: cost ``rows`` and their ``estimates`` (aligned), checks."""

    register_error: float
    checks: tuple[OracleCheck, ...]
    rows: tuple[OracleCost, ...]
    estimates: tuple[FaultTolerantEstimate, ...]

    def row(self, case: str, oracle: str) -> tuple[OracleCost, FaultTolerantEstimate]:
        """The cost row and its estimate for ``case`` and ``oracle`` (``ValueError`` if absent)."""
        for r, e in zip(self.rows, self.estimates):
            if r.case == case and r.oracle == oracle:
                return r, e
        raise ValueError(f"no row for case {case!r} and oracle {oracle!r}")

    def ratio(self, case: str, oracle: str, reference: str = ARITHMETIC) -> float:
        """Non-Clifford gates of all ``K`` iterations, ``oracle`` over ``reference``."""
        ref = self.row(case, reference)[0].total.non_clifford
        return self.row(case, oracle)[0].total.non_clifford / max(ref, 1)

    @property
    def native_is_cheapest(self) -> bool:
        """Whether a QML oracle is the cheapest non-minimal oracle of any case."""
        by_case = {}
        for r in self.rows:
            if r.oracle != "minimal":
                by_case.setdefault(r.case, []).append((r.total.non_clifford, r.oracle))
        return any(min(v)[1].startswith("QML") for v in by_case.values())


def summarize(register_error, checks, rows, estimates=None) -> QMLVerdict:
    """A :class:`QMLVerdict` from computed pieces; missing estimates use the defaults.

    Examples
    --------
    >>> summarize(0.0, (), ()).native_is_cheapest
    False
    """
    register_error = real(register_error, "register_error", low=0.0, unit="m")
    for name, value, kind in (("checks", checks, OracleCheck), ("rows", rows, OracleCost)):
        for x in instance(value, name, (list, tuple), f"list or tuple of {kind.__name__}"):
            instance(x, name, kind, f"list or tuple of {kind.__name__}")
    rows = tuple(rows)
    if estimates is None:
        estimates = [_estimate(r.total, QUBIT_MODELS[0], 0.01) for r in rows]
    return QMLVerdict(register_error, tuple(checks), rows, tuple(estimates))
