"""The arithmetic oracle: a planar position cost computed by a circuit.

Angles of planar arms are sums of joint registers (formed in place by modular adders) and
lengths are linear in their bits, so the cost is a constant plus tables on single registers,
written rounded into a two's-complement value register (Gilliam, Woerner & Gonciulea 2021).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from itertools import groupby

import numpy as np
from qiskit import QuantumCircuit
from qiskit.circuit.library import DiagonalGate, ModularAdderGate, QFTGate, grover_operator
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import lsqr

from .. import budget
from ..budget import require_memory
from ..cases import Case
from ..cost import PositionTerm, position_error
from ..validation import boolean, finite_result, function, instance, integer, real


@dataclass(frozen=True)
class Piece:
    """A table (m^2) on the sum of ``register``'s axes, on when every ``(axis, bit)`` is 1."""

    register: tuple[str, ...]
    controls: tuple[tuple[str, int], ...]
    table: np.ndarray


@dataclass(frozen=True)
class Decomposition:
    """The cost as ``constant + sum(pieces)``; ``qubits`` per register."""

    pieces: tuple[Piece, ...]
    constant: float
    qubits: int

    def evaluate(self, case: Case, index) -> np.ndarray:
        """``constant + sum of pieces`` (m^2) at flat grid indices of ``case``."""
        instance(case, "case", Case, "qkinlib.cases.Case")
        return _sum(
            case, self.pieces, [p.table for p in self.pieces], index, np.array(self.constant)
        )


def _sum(case: Case, pieces, tables, index, start: np.ndarray) -> np.ndarray:
    levels = np.atleast_2d(case.grid.split(index))
    total = np.full(len(levels), start)
    for piece, table in zip(pieces, tables):
        on = _control_mask(case, levels, piece.controls)
        total += np.where(on, table[_register_value(case, levels, piece.register)], 0)
    return total


def _register_value(case: Case, levels: np.ndarray, register) -> np.ndarray:
    size = case.grid.axis(register[0]).levels
    return np.sum([levels[:, case.grid.column(a)] for a in register], axis=0) % size


def _control_mask(case: Case, levels: np.ndarray, controls) -> np.ndarray:
    on = np.ones(len(levels), dtype=bool)
    for name, bit in controls:
        on &= ((levels[:, case.grid.column(name)] >> bit) & 1).astype(bool)
    return on


def _position_term(case: Case) -> PositionTerm:
    term = case.cost.position_only
    if term is None:
        active = [t for t in case.cost.terms if t.weight != 0.0]
        raise ValueError(
            f"only the unit-weight position cost (a PositionTerm) can be compiled; case "
            f"{case.name!r} has {[(type(t).__name__, t.name, t.weight) for t in active]}"
        )
    return term


def decompose_case(case: Case) -> Decomposition:
    """Pieces of the position cost of ``case`` (planar arms, periodic angles from 0).

    Refuses a cost other than one unit-weight :class:`~qkinlib.cost.PositionTerm`, and angle
    axes not periodic on ``[0, 2 pi)`` with equal qubit counts.

    Examples
    --------
    >>> from qkinlib import cases
    >>> dec = decompose_case(cases.one_dof(2))
    >>> [(p.register, p.controls) for p in dec.pieces]
    [(('theta1',), ()), (('theta1',), (('l1', 0),)), (('theta1',), (('l1', 1),)), (('l1',), ())]
    >>> k = np.arange(16)
    >>> bool(np.allclose(dec.evaluate(cases.one_dof(2), k), cases.one_dof(2).cost.at(k)))
    True
    """
    instance(case, "case", Case, "qkinlib.cases.Case")
    return _decompose(case)


def _decompose(case: Case) -> Decomposition:
    targets = _position_term(case).targets
    axes = [case.grid.axis(a) for arm in case.arms for a in arm.angles]
    if not all(ax.periodic and ax.low == 0.0 and np.isclose(ax.high, 2 * np.pi) for ax in axes):
        raise ValueError("every joint-angle axis must be periodic on [0, 2*pi) to compile the cost")
    qubits = {ax.qubits for ax in axes}
    if len(qubits) != 1:
        raise ValueError(
            f"joint-angle axes must all have the same number of qubits, got {sorted(qubits)}"
        )
    n = qubits.pop()
    angle = 2 * np.pi * np.arange(2**n) / 2**n
    tables: dict[tuple, np.ndarray] = defaultdict(lambda: np.zeros(2**n))
    squares: dict[str, np.ndarray] = {}
    constant = 0.0
    for arm, target in zip(case.arms, targets):
        d = np.asarray(target, float) - np.asarray(arm.base, float)
        constant += float(d @ d)
        L = []  # L_i = sum_c weight_c prod(bits in c) as [(c, weight)], and L_i^2
        for length in arm.lengths:
            if isinstance(length, str):
                ax = case.grid.axis(length)
                bits = [(((length, b),), ax.resolution * 2**b) for b in range(ax.qubits)]
                L.append([((), ax.low), *bits])
                squares[length] = squares.get(length, 0.0) + ax.values**2
            else:
                L.append([((), float(length))])
                constant += float(length) ** 2
        for j in range(len(arm.angles)):
            for i in range(j):  # 2 L_i L_j cos(a_{i+1} + ... + a_j); x_b * x_b = x_b
                for c1, w1 in L[i]:
                    for c2, w2 in L[j]:
                        key = (tuple(arm.angles[i + 1 : j + 1]), tuple(sorted(set(c1) | set(c2))))
                        tables[key] += 2 * w1 * w2 * np.cos(angle)
            for controls, w in L[j]:  # -2 L_j (d . e^{i phi_j})
                key = (tuple(arm.angles[: j + 1]), controls)
                tables[key] += -2 * w * (d[0] * np.cos(angle) + d[1] * np.sin(angle))
    pieces = [Piece(reg, ctl, t) for (reg, ctl), t in tables.items()]
    pieces += [Piece((name,), (), t) for name, t in squares.items()]
    return Decomposition(tuple(pieces), constant, n)


@dataclass(frozen=True)
class CompiledCost:
    """The cost in units of ``delta`` (``tables``, int64) and the circuits writing it.

    ``offset`` makes ``v < 0`` mark ``C~ <= epsilon``. Qubits: the grid's ``N`` (Grid bit
    order), then ``value_qubits`` (least significant first; the last is the sign bit).
    """

    case: Case
    decomposition: Decomposition
    epsilon: float
    delta: float
    tables: tuple[np.ndarray, ...]
    constant: int
    offset: int
    value_qubits: int
    residual: float = 0.0

    @property
    def fuzz(self) -> float:
        """Bound on ``|C~ - C|`` (m^2): half a ``delta`` per table and constant, + residual."""
        return (len(self.tables) + 1) * self.delta / 2 + self.residual

    @property
    def key_qubits(self) -> int:
        """Qubits of the key (grid) register, the case's N."""
        return self.case.grid.num_qubits

    @property
    def num_qubits(self) -> int:
        """Key and value qubits."""
        return self.key_qubits + self.value_qubits

    def value(self, index) -> np.ndarray:
        """The integer ``v(x)`` written for flat grid indices ``x`` (before wrapping)."""
        return _sum(self.case, self.decomposition.pieces, self.tables, index, np.int64(self.offset))

    def encoded_cost(self, index) -> np.ndarray:
        """``C~(x) = delta (v(x) - offset + constant)`` (m^2)."""
        return self.delta * (self.value(index) - self.offset + self.constant)

    def marked(self, index) -> np.ndarray:
        """Configurations the compiled oracle marks: ``v(x) < 0``."""
        return self.value(index) < 0

    def state_preparation(self) -> QuantumCircuit:
        """``A``: the uniform superposition of keys with ``|v(x)>`` in the value register."""
        N, b = self.key_qubits, self.value_qubits
        n, grid = self.decomposition.qubits, self.case.grid
        value = list(range(N, N + b))
        qc = QuantumCircuit(N + b, name="A")
        qc.h(range(N + b))
        pieces = self.decomposition.pieces
        order = sorted(range(len(pieces)), key=lambda i: pieces[i].register)
        for register, group in groupby(order, key=lambda i: pieces[i].register):
            adders = QuantumCircuit(self.num_qubits)  # last register += the others (mod 2**n)
            target = list(grid.qubit_indices(register[-1]))
            for name in register[:-1]:
                adders.append(ModularAdderGate(n), [*grid.qubit_indices(name), *target])
            qc.compose(adders, inplace=True)
            for i in group:
                ctl = [grid.qubit_indices(a)[bit] for a, bit in pieces[i].controls]
                for j in range(b):
                    diag = _phase_diagonal(self.tables[i], len(ctl), j, b)
                    qc.append(diag, target + ctl + [value[j]])
            qc.compose(adders.inverse(), inplace=True)
        _offset_and_iqft(qc, value, self.offset)
        return qc

    def grover_operator(self) -> QuantumCircuit:
        """``Q = A S_0 A^dagger O`` (Qiskit's ``grover_operator``), ``O = Z`` on the sign."""
        oracle = QuantumCircuit(self.num_qubits, name="O")
        oracle.z(self.num_qubits - 1)
        return grover_operator(oracle, state_preparation=self.state_preparation())

    def circuit(self, iterations: int, *, measure: bool = True) -> QuantumCircuit:
        """``A Q**iterations``, measuring the key, then the sign; within :mod:`qkinlib.budget`."""
        iterations = integer(iterations, "iterations", low=0)
        measure = boolean(measure, "measure")
        blocks = 2 * len(self.tables) * self.value_qubits + 4  # instructions of one Q
        what = f"a circuit of iterations={iterations} copies of Q"
        require_memory(iterations * blocks * 4096, what)
        budget.require_time(iterations * blocks * 1e-4, what)
        N = self.key_qubits
        qc = QuantumCircuit(self.num_qubits, N + 1 if measure else 0)
        qc.compose(self.state_preparation(), inplace=True)
        Q = self.grover_operator() if iterations else None
        for _ in range(iterations):
            qc.compose(Q, inplace=True)
        if measure:
            qc.measure(list(range(N)) + [self.num_qubits - 1], range(N + 1))
        return qc


def _phase_diagonal(table: np.ndarray, controls: int, j: int, bits: int) -> DiagonalGate:
    phases = np.zeros((2, 2**controls, len(table)))  # [v_j, controls, register], MSB first
    period = 2 ** (bits - j)  # modulo 1 without int64 overflow
    phases[1, -1, :] = 2 * np.pi * np.mod(table, period) / period
    return DiagonalGate(list(np.exp(1j * phases.ravel())))


def _offset_and_iqft(qc: QuantumCircuit, value: list[int], offset: int) -> None:
    b = len(value)
    for j in range(b):
        qc.p(2 * np.pi * ((offset * 2**j) % 2**b) / 2**b, value[j])
    qc.append(QFTGate(b).inverse(), value)


def compile_case(
    case: Case, epsilon: float | None = None, *, fuzz_fraction: float = 0.5
) -> CompiledCost:
    """Round the cost of ``case`` in units of ``delta`` and size the value register.

    ``delta`` makes the rounding band ``fuzz_fraction * epsilon`` wide on each side of
    the threshold; ``epsilon`` (m^2) defaults to the case's.

    Examples
    --------
    >>> from qiskit.quantum_info import Statevector
    >>> from qkinlib.coherent import small_instance
    >>> compiled = compile_case(small_instance(), fuzz_fraction=2.0)
    >>> compiled.epsilon, compiled.value_qubits, round(compiled.fuzz, 4)
    (0.09, 9, 0.18)
    >>> A = compiled.state_preparation()
    >>> Statevector(A).probabilities([A.num_qubits - 1]).round(4)  # sign bit: 1 in 16
    array([0.9375, 0.0625])
    """
    instance(case, "case", Case, "qkinlib.cases.Case")
    eps = case.epsilon if epsilon is None else real(epsilon, "epsilon", low=0.0, low_open=True)
    fuzz_fraction = real(fuzz_fraction, "fuzz_fraction", low=0.0, high=10.0, low_open=True)
    return _compile(case, _decompose(case), eps, fuzz_fraction, 0.0)


def _compile(case, dec: Decomposition, eps: float, fuzz_fraction: float, residual: float):
    delta = 2 * fuzz_fraction * eps / (len(dec.pieces) + 1)
    largest = max([abs(dec.constant)] + [float(np.max(np.abs(p.table))) for p in dec.pieces])
    if largest / delta >= 2.0**52:
        raise ValueError(f"epsilon={eps:g} is too small: the value register would exceed 53 qubits")
    tables = tuple(np.rint(p.table / delta).astype(np.int64) for p in dec.pieces)
    constant = int(np.rint(dec.constant / delta))
    offset = constant - int(np.floor(eps / delta)) - 1
    low = offset + sum(int(min(t.min(), 0)) for t in tables)  # a controlled piece may be off
    bits = _bits(low, offset + sum(int(max(t.max(), 0)) for t in tables))
    return CompiledCost(case, dec, eps, float(delta), tables, constant, offset, bits, residual)


def _bits(low: int, high: int) -> int:
    return max(2, 1 + max(high, -low - 1, 0).bit_length())  # two's complement, >= 2 bits


@dataclass(frozen=True)
class Fit:
    """Fitted tables; largest misfits (m^2) on the fit and held-out points (``None``: none)."""

    decomposition: Decomposition
    fit_points: int
    residual: float
    held_out_residual: float | None


def _design(case: Case, structure: Decomposition, index: np.ndarray) -> csr_matrix:
    levels = case.grid.split(index)
    size, count = 2**structure.qubits, len(structure.pieces)
    rows, cols = [np.arange(len(index))], [np.full(len(index), count * size)]
    for p, piece in enumerate(structure.pieces):
        on = np.flatnonzero(_control_mask(case, levels, piece.controls))
        rows.append(on)
        cols.append(p * size + _register_value(case, levels[on], piece.register))
    r, c = np.concatenate(rows[1:] + rows[:1]), np.concatenate(cols[1:] + cols[:1])
    return csr_matrix((np.ones(len(r)), (r, c)), shape=(len(index), count * size + 1))


def _fit(case: Case, cost: Callable, samples: int | None, seed: int) -> Fit:
    structure = _decompose(case)
    unknowns, size = len(structure.pieces) * 2**structure.qubits + 1, case.grid.size
    if samples is None:
        require_memory(size * (len(structure.pieces) + 2) * 24, "a fit on every grid point")
        fit_index, held = np.arange(size, dtype=np.int64), None
    else:
        if not unknowns <= samples <= size // 2:
            raise ValueError(
                f"samples must be an integer in [{unknowns}, {size // 2}] "
                f"(unknowns to half the grid), got {samples}"
            )
        require_memory(samples * (len(structure.pieces) + 2) * 48, f"a fit on samples={samples}")
        chosen = np.random.default_rng(seed).choice(size, 2 * samples, replace=False)
        fit_index, held = chosen[:samples].astype(np.int64), chosen[samples:].astype(np.int64)
    target = cost(fit_index)
    A = _design(case, structure, fit_index)
    x = lsqr(A, target, atol=1e-14, btol=1e-14, iter_lim=20 * unknowns)[0]
    tables = x[:-1].reshape(len(structure.pieces), -1)
    pieces = tuple(Piece(p.register, p.controls, t) for p, t in zip(structure.pieces, tables))
    held_residual = None
    if held is not None:
        held_residual = float(np.max(np.abs(_design(case, structure, held) @ x - cost(held))))
    fitted = Decomposition(pieces, float(x[-1]), structure.qubits)
    return Fit(fitted, len(fit_index), float(np.max(np.abs(A @ x - target))), held_residual)


def compile_model(
    case: Case, positions: Callable, epsilon=None, *, samples=None, seed=0, fuzz_fraction=0.5
) -> tuple[CompiledCost, Fit]:
    """Compile a model of forward kinematics into the arithmetic oracle.

    ``positions(values (n, num_axes)) -> (n, arms, 2)`` (m), e.g. ``lambda v:
    model.positions(params, case.grid, v)``; its position cost is fitted on every grid point
    (``samples=None``) or on ``samples`` random ones, as many held out; the fuzz band adds the
    largest misfit.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.one_dof(2)
    >>> compiled, fit = compile_model(case, case.end_effectors)
    >>> compiled.value_qubits, bool(compiled.residual < 1e-9), fit.fit_points
    (22, True, 16)
    """
    instance(case, "case", Case, "qkinlib.cases.Case")
    function(positions, "positions", "a callable values (n, num_axes) -> (n, arms, 2)")
    eps = case.epsilon if epsilon is None else real(epsilon, "epsilon", low=0.0, low_open=True)
    fuzz_fraction = real(fuzz_fraction, "fuzz_fraction", low=0.0, high=10.0, low_open=True)
    seed = integer(seed, "seed", low=0)
    if samples is not None:
        samples = integer(samples, "samples")
    targets = _position_term(case).targets
    shape = (len(case.arms), 2)

    def cost(index):
        p = finite_result(positions(case.grid.decode(index)), "positions")
        if p.shape != (len(index), *shape):
            raise ValueError(f"positions must return shape (n, {shape[0]}, 2), got {p.shape}")
        return np.sum(position_error(p, targets), axis=-1)

    fit = _fit(case, cost, samples, seed)
    misfit = max(fit.residual, fit.held_out_residual or 0.0)
    return _compile(case, fit.decomposition, eps, fuzz_fraction, misfit), fit
