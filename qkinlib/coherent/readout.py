"""The QML oracle: the surrogate driven by the key register, its cost read out coherently.

``U_QML = sum_k |k><k| (x) U_k``; each readout (arm, coordinate) is a phase estimation of
``Q_r = -A_r S_0 A_r^dagger S_flag`` (Brassard et al. 2002), capped tables of the squared errors
fill a value register whose sign bit is the oracle ``O = V^dagger Z V``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from qiskit import QuantumCircuit, transpile
from qiskit.circuit.library import QFTGate, UCRYGate, grover_operator
from qiskit.quantum_info import Statevector
from qiskit.synthesis import synth_mcx_1_clean_kg24

from .. import cases as case_factories
from ..budget import require_memory
from ..cases import Case
from ..search import optimal_iterations, success_probability
from ..search.counting import phase_rows
from ..search.oracle import _check_mask
from ..surrogate import SurrogateModel, SurrogateParams, predict_grid, to_qiskit
from ..surrogate.model import append_trained_layers, check_surrogate, encode_length
from ..validation import array, boolean, choice, integer
from .compile import _bits, _offset_and_iqft, _phase_diagonal

MAX_PRECISION = 24  # precision qubits of a specification
MAX_CIRCUIT_PRECISION = 8  # built as circuits: 2**t - 1 controlled operators per readout
MAX_SIMULATED_QUBITS = 26  # one state vector of 1 GiB
MAX_BLOCK_QUBITS = 22


def _mcz(qc: QuantumCircuit, qubits, ancilla: int | None = None):
    """``Z`` on ``|1...1>`` of ``qubits``; with a clean ``ancilla``, Khattar & Gidney 2024."""
    qubits = list(qubits)
    if len(qubits) <= 2:
        return qc.z(qubits[0]) if len(qubits) == 1 else qc.cz(*qubits)
    qc.h(qubits[-1])
    if ancilla is None or len(qubits) == 3:
        qc.mcx(qubits[:-1], qubits[-1])
    else:
        qc.compose(synth_mcx_1_clean_kg24(len(qubits) - 1), qubits + [ancilla], inplace=True)
    qc.h(qubits[-1])


def _arm_block(case: Case, model: SurrogateModel, params: SurrogateParams, arm: int):
    """``U_QML`` of one arm on the key register, then the arm's wires."""
    n, wiring = case.grid.num_qubits, model.arms[arm]
    qc = QuantumCircuit(n + wiring.num_wires, name=f"U_QML_{case.name}_{arm}")
    for w, ups in enumerate(wiring.uploads):
        for i in ups:
            spec = model.inputs[i]
            values = case.grid.axis(spec.name).values
            key = list(case.grid.qubit_indices(spec.name))
            if spec.kind != "angle":
                values = encode_length(values, spec.low, spec.high, model.length_encoding)
            if spec.kind == "angle" or model.length_encoding == "linear":  # affine in k
                start, step = float(values[0]), float(values[1] - values[0])
                if start != 0.0:
                    qc.ry(start, n + w)
                for j, q in enumerate(key):
                    qc.cry(step * 2**j, q, n + w)
            else:
                qc.append(UCRYGate([float(a) for a in values]), [n + w, *key])
    append_trained_layers(qc, wiring, params.angles[arm], n)
    return qc


def _diagonals(model: SurrogateModel, params: SurrogateParams) -> tuple[np.ndarray, ...]:
    """Each arm's readout ``(x, y)`` per basis state of its wires, ``(2, 2**w)`` m (exported)."""
    observables = to_qiskit(model, params).observables
    out = []
    for a, arm in enumerate(model.arms):
        local = np.arange(1 << arm.num_wires) << model.wire_offsets[a]
        rows = [observables[2 * a + c].to_matrix(sparse=True).diagonal()[local] for c in (0, 1)]
        out.append(np.real(np.stack(rows)))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class RegisterSurrogate:
    """``U_QML`` (``circuit``, key qubits first) and each arm's readout ``diagonals`` (m)."""

    case: Case
    model: SurrogateModel
    params: SurrogateParams
    circuit: QuantumCircuit
    diagonals: tuple[np.ndarray, ...]

    def positions(self) -> np.ndarray:
        """Readouts of ``U_QML |k>`` for every ``k``, ``(2**N, arms, 2)`` m, one state vector."""
        q, n, model = self.circuit.num_qubits, self.case.grid.num_qubits, self.model
        if q > MAX_SIMULATED_QUBITS:
            raise ValueError(
                f"surrogate: the register circuit of {self.case.grid!r} has {q} qubits; at "
                f"most {MAX_SIMULATED_QUBITS} are simulated (use fewer qubits per parameter)"
            )
        require_memory(16 * 2**q, f"the state vector of {q} qubits")
        probs = (
            Statevector(_uniform_keys(self.circuit, n)).probabilities().reshape(-1, 1 << n) * 2**n
        )
        out = np.empty((1 << n, len(model.arms), 2))
        work = np.arange(probs.shape[0])
        for a, arm in enumerate(model.arms):
            local = (work >> model.wire_offsets[a]) & ((1 << arm.num_wires) - 1)
            out[:, a, :] = probs.T @ self.diagonals[a][:, local].T
        return out


def register_surrogate(case: Case, model, params) -> RegisterSurrogate:
    """``U_QML`` of every arm of ``case`` on its configuration register.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof(2)
    >>> model, params = surrogate.load_pretrained(case)
    >>> reg = register_surrogate(case, model, params)
    >>> reg.circuit.num_qubits  # 4 key qubits + 3 wires
    7
    >>> bool(np.allclose(reg.positions(), surrogate.predict_grid(case, model, params)))
    True
    """
    check_surrogate(model, params, case)
    n = case.grid.num_qubits
    qc = QuantumCircuit(n + model.num_wires, name=f"U_QML_{case.name}")
    for a, arm in enumerate(model.arms):
        wires = [n + model.wire_offsets[a] + w for w in range(arm.num_wires)]
        qc.compose(_arm_block(case, model, params, a), list(range(n)) + wires, inplace=True)
    return RegisterSurrogate(case, model, params, qc, _diagonals(model, params))


@dataclass(frozen=True, eq=False)
class Readout:
    """Coordinate (0 = x, 1 = y) of an arm; ``low``, ``scale``, ``target`` m, angles rad."""

    arm: int
    coordinate: int
    low: float
    scale: float
    target: float
    flag_angles: np.ndarray

    def probability(self, position) -> np.ndarray:
        """``a = (p - low) / scale``, the flag's probability for readout values ``p`` (m)."""
        return np.clip((np.asarray(position, dtype=float) - self.low) / self.scale, 0.0, 1.0)

    def estimate(self, y, t: int) -> np.ndarray:
        """``p_hat(y) = low + scale sin**2(pi y / 2**t)`` (m) for phase outcomes ``y``."""
        return self.low + self.scale * np.sin(np.pi * np.asarray(y) / 2**t) ** 2


@dataclass(frozen=True, eq=False)
class ReadoutOracle:
    """The readout oracle's numbers and circuits (``ancilla=True``: the counted form).

    ``tables[r]`` (int64, ``(2**precision,)``): readout ``r``'s cost in units of ``delta``
    (m^2), capped at ``threshold + 1``; ``v = sum_r T_r - threshold - 1``.
    """

    case: Case
    model: SurrogateModel
    params: SurrogateParams
    precision: int
    readouts: tuple[Readout, ...]
    delta: float
    threshold: int
    tables: tuple[np.ndarray, ...]
    value_qubits: int

    @property
    def key_qubits(self) -> int:
        """Qubits of the configuration register, N."""
        return self.case.grid.num_qubits

    def wires(self, r: int) -> int:
        """Model wires of readout ``r``'s arm."""
        return self.model.arms[self.readouts[r].arm].num_wires

    def register(self, r: int) -> list[int]:
        """Qubits of readout ``r`` (the arm's wires, flag, phase register) after the key."""
        sizes = [self.wires(i) + 1 + self.precision for i in range(len(self.readouts))]
        start = self.key_qubits + sum(sizes[:r])
        return list(range(start, start + (sizes + [self.value_qubits])[r]))

    @property
    def value_register(self) -> list[int]:
        """Qubits of the value register, least significant first; the last is the sign."""
        return self.register(len(self.readouts))

    @property
    def num_qubits(self) -> int:
        """All qubits: key, readout registers and value register."""
        return self.value_register[-1] + 1

    @property
    def fuzz(self) -> float:
        """Largest change of the cost by rounding the tables (m^2)."""
        return len(self.readouts) * self.delta / 2

    def value(self, outcomes) -> np.ndarray:
        """``v`` for phase outcomes ``(n, len(readouts))`` (int64)."""
        y = np.asarray(outcomes, dtype=np.int64).reshape(-1, len(self.readouts))
        return sum(self.tables[r][y[:, r]] for r in range(len(self.readouts))) - self.threshold - 1

    def marked_probability(self, positions=None, distributions=None) -> np.ndarray:
        """``Pr(v < 0)`` per configuration, from end effectors ``(n, arms, 2)`` or distributions."""
        if distributions is None:
            p, t = np.asarray(positions, dtype=float), 1 << self.precision
            a = [ro.probability(p[:, ro.arm, ro.coordinate]) for ro in self.readouts]
            distributions = [phase_rows(np.arcsin(np.sqrt(x)) / np.pi, t) for x in a]
        cap = self.threshold + 1
        n = np.shape(distributions[0])[0]
        total = np.zeros((n, cap + 1))
        total[:, 0] = 1.0
        for r, dist in enumerate(distributions):
            per = np.zeros((n, cap + 1))
            np.add.at(per.T, self.tables[r], np.asarray(dist, dtype=float).T)
            total = np.stack([np.convolve(total[i], per[i])[: cap + 1] for i in range(n)])
        return np.clip(total[:, :cap].sum(axis=1), 0.0, 1.0)

    def predicted_phase(self, positions) -> np.ndarray:
        """``alpha_k = 1 - 2 Pr_k(v < 0)`` per configuration, end effectors ``(n, arms, 2)``."""
        return 1.0 - 2.0 * self.marked_probability(positions)

    # ------------------------------------------------------------ circuits
    def preparation(self, r: int) -> QuantumCircuit:
        """``A_r = R_flag(W) U_QML(k)`` on key, the arm's wires and the flag."""
        ro, n, w = self.readouts[r], self.key_qubits, self.wires(r)
        qc = QuantumCircuit(n + w + 1, name=f"A_{r}")
        block = _arm_block(self.case, self.model, self.params, ro.arm)
        qc.compose(block, range(n + w), inplace=True)
        qc.append(UCRYGate([float(a) for a in ro.flag_angles]), [n + w, *range(n, n + w)])
        return qc

    def controlled_grover(self, r: int, *, sign: bool = True, ancilla: bool = False):
        """Controlled ``Q_r`` on key, wires, flag, control (+ ancilla); ``sign=False``: no sign."""
        prep = self.preparation(r)
        flag = prep.num_qubits - 1
        work, control = list(range(self.key_qubits, flag)), flag + 1
        qc = QuantumCircuit(control + 1 + int(ancilla), name=f"cQ_{r}")
        qc.cz(control, flag)
        qc.compose(prep.inverse(), range(flag + 1), inplace=True)
        if sign:
            qc.z(control)
        qc.x(work + [flag])
        _mcz(qc, [*work, flag, control], control + 1 if ancilla else None)
        qc.x(work + [flag])
        qc.compose(prep, range(flag + 1), inplace=True)
        return qc

    def estimation(self, r: int, *, ancilla: bool = False) -> QuantumCircuit:
        """Phase estimation of ``Q_r`` on key, wires, flag and ``t`` phase qubits (+ ancilla)."""
        t = self.precision
        if t > MAX_CIRCUIT_PRECISION:
            raise ValueError(
                f"precision must be <= {MAX_CIRCUIT_PRECISION} to build the circuit "
                f"({2**t - 1} controlled Grover operators per readout), got {t}"
            )
        m = self.key_qubits + self.wires(r) + 1
        phase = list(range(m, m + t))
        qc = QuantumCircuit(m + t + int(ancilla), name=f"QPE_{r}")
        qc.compose(self.preparation(r), range(m), inplace=True)
        qc.h(phase)
        extra = [m + t] if ancilla else []
        first = self.controlled_grover(r, ancilla=ancilla)
        even = self.controlled_grover(r, sign=False, ancilla=ancilla) if t > 1 else None
        for j in range(t):
            for _ in range(2**j):  # Q**(2**j), j >= 1, is an even power: no sign
                qc.compose(first if j == 0 else even, [*range(m), phase[j], *extra], inplace=True)
        qc.append(QFTGate(t).inverse(), phase)
        return qc

    def value_stage(self) -> QuantumCircuit:
        """Tables of the phase registers (``t`` qubits each) into the value register."""
        t, b, R = self.precision, self.value_qubits, len(self.readouts)
        value = list(range(R * t, R * t + b))
        qc = QuantumCircuit(R * t + b, name="tables")
        qc.h(value)
        for r, table in enumerate(self.tables):
            for j in range(b):
                qc.append(_phase_diagonal(table, 0, j, b), [*range(r * t, (r + 1) * t), value[j]])
        _offset_and_iqft(qc, value, -(self.threshold + 1))
        return qc

    def circuit(self, *, ancilla: bool = False) -> QuantumCircuit:
        """The oracle ``O = V^dagger Z_sign V`` on ``num_qubits`` qubits (+ ancilla)."""
        n = self.key_qubits
        extra = [self.num_qubits] if ancilla else []
        V = QuantumCircuit(self.num_qubits + int(ancilla), name="V")
        phases = []
        for r in range(len(self.readouts)):
            reg = self.register(r)
            V.compose(self.estimation(r, ancilla=ancilla), [*range(n), *reg, *extra], inplace=True)
            phases += reg[-self.precision :]
        V.compose(self.value_stage(), phases + self.value_register, inplace=True)
        qc = V.copy("O_QML")
        qc.z(self.value_register[-1])
        return qc.compose(V.inverse())


def readout_oracle(case: Case, model, params, precision: int) -> ReadoutOracle:
    """The coherent readout oracle of ``(model, params)`` on ``case``, ``t = precision``.

    ``precision`` in ``[1, MAX_PRECISION]`` (circuits up to ``MAX_CIRCUIT_PRECISION``);
    ``delta = epsilon / (2 readouts)``, a rounding band of a quarter ``epsilon``.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof(2, tolerance=0.3)
    >>> spec = readout_oracle(case, *surrogate.load_pretrained(case), 3)
    >>> len(spec.readouts), spec.value_qubits, spec.num_qubits
    (2, 4, 22)
    >>> spec.preparation(0).num_qubits, spec.circuit().num_qubits  # 4 key, 3 wires, flag
    (8, 22)
    """
    check_surrogate(model, params, case)
    t = integer(precision, "precision", low=1, high=MAX_PRECISION)
    return _readout_oracle(case, model, params, t)


def _readout_oracle(case, model, params, t: int) -> ReadoutOracle:
    readouts = []
    for a, diag in enumerate(_diagonals(model, params)):
        for c in (0, 1):
            low = float(diag[c].min())
            scale = max(float(diag[c].max()) - low, 1e-12)
            g = np.clip((diag[c] - low) / scale, 0.0, 1.0)
            target = float(case.targets[a][c])
            readouts.append(Readout(a, c, low, scale, target, 2 * np.arcsin(np.sqrt(g))))
    delta = 2 * 0.25 * case.epsilon / len(readouts)
    threshold = int(math.floor(case.epsilon / delta + 1e-9))
    exact = [(ro.estimate(np.arange(2**t), t) - ro.target) ** 2 / delta for ro in readouts]
    tables = tuple(np.minimum(np.rint(e), threshold + 1).astype(np.int64) for e in exact)
    bits = _bits(-(threshold + 1), (len(readouts) - 1) * (threshold + 1))
    return ReadoutOracle(case, model, params, t, tuple(readouts), delta, threshold, tables, bits)


def amplified_success(marked_probability, ideal_marked, iterations: int) -> float:
    """Success of ``K`` iterations with a reflection oracle ``O = 1 - 2 Pi``.

    With ``p_k = <k,0| Pi |k,0>``, ``a = mean(p_k) = sin**2 theta``: the sum over the ideal
    marked set of ``s p_k / (M a) + (1 - s) (1 - p_k) / (M (1 - a))``, ``s = sin**2((2K+1) theta)``.

    Examples
    --------
    >>> p = np.array([1.0, 0, 0, 0])  # an exact oracle marking one of four
    >>> round(amplified_success(p, p > 0.5, 1), 12)
    1.0
    """
    K = integer(iterations, "iterations", low=0)
    tol = 1e-9  # simulated phases round a little beyond [0, 1]
    p = array(marked_probability, "marked_probability", ndim=1, low=-tol, high=1.0 + tol)
    p = np.clip(p, 0.0, 1.0)
    good = _check_mask(ideal_marked, "ideal_marked")
    if good.shape != p.shape:
        raise ValueError(f"ideal_marked must have the shape {p.shape} of marked_probability")
    M, a = p.size, float(p.mean())
    if a <= 0.0 or a >= 1.0:
        return float(good.mean())
    s = success_probability(a, K)  # sin**2((2K+1) theta)
    return float((s * p / (M * a) + (1 - s) * (1 - p) / (M * (1 - a)))[good].sum())


@dataclass(frozen=True, eq=False)
class OracleCheck:
    """The readout oracle's action on every ``k`` (``(2**N,)`` arrays) against the ideal.

    ``phase`` is ``alpha_k``, ``predicted`` the formula's; ``success`` Grover's after
    ``iterations`` with this oracle; ``simulated_success`` the full Aer run (or ``None``).
    """

    precision: int
    method: str
    qubits: int
    ideal: np.ndarray
    phase: np.ndarray
    predicted: np.ndarray
    garbage: np.ndarray
    iterations: int
    success: float
    ideal_success: float
    simulated_success: float | None
    wall_time: float

    @property
    def max_phase_error(self) -> float:
        """Largest ``|alpha_k - s_k|`` (0 ideal, 2 at worst)."""
        return float(np.max(np.abs(self.phase - self.ideal)))

    @property
    def mean_garbage(self) -> float:
        """Garbage weight averaged over configurations."""
        return float(self.garbage.mean())

    @property
    def model_deviation(self) -> float:
        """Largest ``|alpha_k(simulated) - alpha_k(formula)|``."""
        return float(np.max(np.abs(self.phase - self.predicted)))


def _statevector(circuit: QuantumCircuit) -> np.ndarray:
    from qiskit_aer import AerSimulator

    sim = AerSimulator(method="statevector")
    tc = transpile(circuit, sim, optimization_level=0)
    tc.save_statevector()
    return np.asarray(sim.run(tc).result().get_statevector())


def _uniform_keys(circuit: QuantumCircuit, n: int) -> QuantumCircuit:
    qc = QuantumCircuit(circuit.num_qubits)
    qc.h(range(n))
    return qc.compose(circuit)


def check_readout_oracle(
    case: Case, model, params, precision: int, *, method: str = "blockwise", grover: bool = False
) -> OracleCheck:
    """Simulate the readout oracle on Aer and compare it with the ideal (tabulated) one.

    ``method="full"``: one state vector of ``O`` on ``2**(-N/2) sum_k |k>|0>`` (``grover=True``:
    also of ``A Q**K``). ``"blockwise"`` (larger ``t``): each phase estimation and the value
    stage alone (disjoint given ``k``), ``alpha_k = sum_y prod_r Pr_r(y_r | k) s(v(y))``.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof(2, tolerance=1.0)
    >>> check = check_readout_oracle(case, *surrogate.load_pretrained(case), 2)
    >>> check.model_deviation < 1e-9, check.qubits
    (True, 10)
    """
    method = choice(method, "method", ("blockwise", "full"))
    if boolean(grover, "grover") and method != "full":
        raise ValueError("grover=True needs method='full' (blockwise runs no Grover circuit)")
    spec = readout_oracle(case, model, params, precision)
    R, t, n = len(spec.readouts), spec.precision, spec.key_qubits
    if method == "full":
        qubits, limit = spec.num_qubits, MAX_SIMULATED_QUBITS
    else:
        w = max(spec.wires(r) for r in range(R))
        qubits, limit = max(n + w + 1 + t, R * t + spec.value_qubits), MAX_BLOCK_QUBITS
    if qubits > limit:
        raise ValueError(
            f"precision={t} on grid {case.grid!r} needs a {method} simulation of {qubits} "
            f"qubits, more than the {limit} allowed; lower precision or use a smaller grid"
            + ("" if method == "blockwise" else " (or method='blockwise')")
        )
    require_memory(16 * 2**qubits, f"the {method} simulation at precision={t}")
    start = time.perf_counter()
    positions = predict_grid(case, model, params)
    ideal = np.where(case.cost_from_positions(positions) <= case.epsilon, -1.0, 1.0)
    K = optimal_iterations(case.grid.size, int(np.sum(ideal < 0)))
    simulated = None
    if method == "full":
        oracle = spec.circuit()
        amp = _statevector(_uniform_keys(oracle, n)).reshape(-1, 1 << n) * 2 ** (n / 2)
        phase, garbage = amp[0], np.sum(np.abs(amp[1:]) ** 2, axis=0)
        if grover:
            qc = _uniform_keys(QuantumCircuit(oracle.num_qubits), n)  # also A, H on the key
            Q = grover_operator(oracle, state_preparation=qc.copy())  # O**2 = 1 keeps the plane
            for _ in range(K):
                qc.compose(Q, inplace=True)
            probs = np.sum(np.abs(_statevector(qc).reshape(-1, 1 << n)) ** 2, axis=0)
            simulated = float(probs[ideal < 0].sum())
    else:
        dists = []
        for r in range(R):
            probs = np.abs(_statevector(_uniform_keys(spec.estimation(r), n))) ** 2
            dists.append((probs.reshape(1 << t, -1, 1 << n).sum(axis=1) * 2**n).T)  # (k, y)
        amp = _statevector(_uniform_keys(spec.value_stage(), R * t))
        written = np.argmax(np.abs(amp.reshape(1 << spec.value_qubits, -1)), axis=0)
        y = (np.arange(1 << (R * t))[:, None] >> (t * np.arange(R))[None, :]) & ((1 << t) - 1)
        if not np.array_equal(written, spec.value(y) % 2**spec.value_qubits):
            raise RuntimeError("the value stage did not write v(y) for every phase outcome y")
        real_phase = 1.0 - 2.0 * spec.marked_probability(distributions=dists)
        phase, garbage = real_phase.astype(complex), 1.0 - real_phase**2
    p_marked = np.clip((1.0 - phase.real) / 2.0, 0.0, 1.0)
    success = [amplified_success(p, ideal < 0, K) for p in (p_marked, (ideal < 0).astype(float))]
    head = (t, method, qubits, ideal, phase, spec.predicted_phase(positions), garbage, K)
    return OracleCheck(*head, *success, simulated, time.perf_counter() - start)


def small_instance(tolerance: float = 0.3) -> Case:
    """The check instance: the 1-DoF arm at 2 qubits per parameter, target on the grid.

    Target ``l1 = 1.37 m``, ``theta1 = pi``: one configuration within 0.3 m, the rest >= 0.33 m.

    Examples
    --------
    >>> small_instance().grid.size
    16
    """
    grid = case_factories.one_dof(2).grid
    l1, theta1 = grid.decode(grid.join(np.array([2, 2])))
    target = (l1 * np.cos(theta1), l1 * np.sin(theta1))
    return case_factories.one_dof(2, target=target, tolerance=tolerance)
