"""Grover search end to end (Algorithm 1) on four simulators that agree to rounding.

``"exact"`` (two-dimensional subspace), ``"statevector"``, ``"circuit"`` (Aer), ``"qulacs"``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import budget
from ..budget import require_memory
from ..validation import boolean, choice, generator, instance, integer
from .counting import MAX_SHOTS, _mark, _price
from .iterations import MAX_ITERATIONS, iterations_for_probability, optimal_iterations
from .oracle import (
    ORACLES,
    SHOT_CHUNK,
    MarkedSet,
    StatePreparation,
    _check_mask,
    _check_preparation,
    _draw_counts,
    _inverse_cdf,
    _multinomial,
    _oracle_form,
    _phase_oracle,
    check_epsilon,
    resolve,
)

METHODS = ("exact", "statevector", "circuit", "qulacs")
_LISTABLE = 1 << 22  # outcome sets up to this size are drawn by one multinomial
_OUTCOME_BYTES = 1536  # a counts entry and its verified Solution


@dataclass(frozen=True)
class Solution:
    """One measured configuration, decoded (``values``, grid units) and verified.

    ``verified_cost``: the case's analytic cost (m^2; else ``cost``); ``error``: its root
    (m, else ``None``); ``feasible``: within epsilon and the hard constraints; ``hits``: shots.
    """

    index: int
    bitstring: str
    values: dict[str, float]
    cost: float
    verified_cost: float
    error: float | None
    feasible: bool
    hits: int


@dataclass(frozen=True)
class GroverResult:
    """Outcome of :func:`grover`.

    ``status``: ``"ok"``, ``"no_marked_states"``, ``"all_marked"`` or ``"not_verified"``;
    ``solutions``: best first; ``probabilities``: the exact law (up to 20 qubits). Times in s.
    """

    method: str
    num_qubits: int
    epsilon: float
    marked_count: int
    good_probability: float
    iterations: int
    uniform_iterations: int
    success_probability: float
    shots: int
    counts: dict[str, int] = field(repr=False)
    good_shots: int
    verified_shots: int
    solutions: tuple[Solution, ...] = field(repr=False)
    oracle_queries: int
    wall_time: float
    marking_time: float
    marking_method: str
    status: str
    message: str
    state_preparation: str = "uniform"
    probabilities: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def best(self) -> Solution | None:
        """The best measured configuration (feasible, lowest verified cost), or ``None``."""
        return self.solutions[0] if self.solutions else None

    @property
    def verified(self) -> tuple[Solution, ...]:
        """The measured configurations that passed verification, best first."""
        return tuple(s for s in self.solutions if s.feasible)

    @property
    def num_states(self) -> int:
        """``M = 2**N``."""
        return 1 << self.num_qubits

    @property
    def marked_fraction(self) -> float:
        """``m / M``."""
        return self.marked_count / self.num_states

    @property
    def found(self) -> bool:
        """Whether a measured configuration passed verification."""
        return self.best is not None and self.best.feasible

    @property
    def verification_error(self) -> float | None:
        """``e_actual`` (m) of the best configuration, if a case verified it."""
        return None if self.best is None else self.best.error

    @property
    def classical_random_queries(self) -> float:
        """Expected evaluations of uniform random sampling until a solution: ``M / m``."""
        return self.num_states / self.marked_count if self.marked_count else math.inf

    @property
    def iterations_saved(self) -> int:
        """Uniform-start ``K`` minus the iterations used (positive when ``A`` helped)."""
        return self.uniform_iterations - self.iterations

    def summary(self) -> str:
        """A few lines for notebooks and logs."""
        return (
            f"{self.method}: N={self.num_qubits}, m={self.marked_count} of M={self.num_states} "
            f"(a={self.good_probability:.3g}), K={self.iterations}, "
            f"P_K={self.success_probability:.6f}, "
            f"{self.oracle_queries} oracle queries ({self.shots} shots), {self.wall_time:.3g} s\n"
            f"{self.status}: {self.message}"
        )


def _counts_dict(grid, k: np.ndarray, c: np.ndarray) -> dict[str, int]:
    return {grid.bitstring(int(k[i])): int(c[i]) for i in np.lexsort((k, -c))}


def _from_probabilities(p: np.ndarray, shots: int, rng) -> tuple[np.ndarray, np.ndarray]:
    if shots <= SHOT_CHUNK:  # one index per shot: the stream every seeded result used
        k, c = np.unique(_inverse_cdf(p, rng, shots), return_counts=True)
        return k, c.astype(np.int64)
    return _multinomial(np.arange(p.size, dtype=np.int64), p, shots, rng)


def indices_from_counts(grid, counts: dict[str, int]) -> tuple[np.ndarray, np.ndarray]:
    """``{bitstring: count}`` -> (flat indices, counts), both int64."""
    k = np.array([grid.from_bitstring(b) for b in counts], dtype=np.int64)
    return k, np.array(list(counts.values()), dtype=np.int64)


def verify_counts(space, epsilon: float, counts: dict[str, int]) -> list[Solution]:
    """Decode and verify every measured configuration; best (feasible, lowest cost) first."""
    grid = space.grid
    k, hits = indices_from_counts(grid, counts)
    values = grid.decode(k)
    cost = np.asarray(space.cost_at(k), dtype=float)
    if space.case is not None:
        check = space.case.verify(values)
        verified, error = check.cost, check.error
        feasible = (verified <= epsilon) & check.constraints_hold
    else:
        verified, error, feasible = cost, None, cost <= epsilon
    order = np.lexsort((k, verified, ~np.asarray(feasible, dtype=bool)))
    return [
        Solution(
            int(k[i]),
            grid.bitstring(int(k[i])),
            dict(zip(grid.names, map(float, values[i]))),
            float(cost[i]),
            float(verified[i]),
            None if error is None else float(error[i]),
            bool(feasible[i]),
            int(hits[i]),
        )
        for i in order
    ]


def final_state(mask: np.ndarray, iterations: int, prep: StatePreparation | None = None):
    """``Q^K A|0>`` as a full vector from the two-dimensional model (small grids)."""
    s = (prep or StatePreparation.uniform(mask.size.bit_length() - 1)).amplitudes()
    a = min(float(np.sum(np.abs(s[mask]) ** 2)), 1.0)
    angle = (2 * iterations + 1) * math.asin(math.sqrt(a))
    good = math.sin(angle) / math.sqrt(a) if a > 0 else 0.0
    bad = math.cos(angle) / math.sqrt(1.0 - a) if a < 1 else 0.0
    return np.where(mask, good * s, bad * s)


def outcome_probabilities(mask, iterations: int, prep: StatePreparation | None = None):
    """Measurement distribution after ``K`` iterations, shape ``(2**N,)`` (small grids)."""
    return np.abs(final_state(mask, iterations, prep)) ** 2


def _run_exact(marked: MarkedSet, a: float, k: int, prep, shots: int, rng, oracle):
    """``P_K``, counts drawn from the two-dimensional model, the law (up to 20 qubits)."""
    m, M = marked.count, marked.num_states
    p = 0.0 if m == 0 else 1.0 if m == M else math.sin((2 * k + 1) * math.asin(math.sqrt(a))) ** 2
    n_good = int(rng.binomial(shots, p))

    def good(size):  # marked states weighted by A
        if prep.uniform_start or size == 0:
            return marked.sample(rng, size)
        idx = marked.indices()
        return idx[_inverse_cdf(prep.probabilities(idx), rng, size)]

    def bad(size):  # unmarked states by rejection from A
        out = marked.sample_unmarked(rng, size) if prep.uniform_start else np.empty(0, np.int64)
        for _ in range(10_000):
            if out.size >= size:
                return out
            x = prep.sample(rng, min(max(4 * (size - out.size), 64), 1 << 22))
            out = np.concatenate([out, x[~marked.contains(x)][: size - out.size]])
        raise ValueError("could not sample unmarked states from the state preparation")

    def counts(listable: bool, listed, draw, n: int):  # one multinomial, or batches of shots
        if n == 0:
            return np.empty(0, np.int64), np.empty(0, np.int64)
        if listable:
            idx = np.asarray(listed(), dtype=np.int64)
            return _multinomial(idx, prep.probabilities(idx), n, rng)
        return _draw_counts(draw, n)

    if shots <= SHOT_CHUNK:  # one index per shot
        require_memory(16 * shots, f"the {shots} measured indices")
        out = np.concatenate([good(n_good), bad(shots - n_good)])
        rng.shuffle(out)  # no effect on the counts; keeps a shared generator's stream as it was
        keys, c = np.unique(out, return_counts=True)
    else:
        parts = [  # memory of the listed outcomes or of one batch, whatever the shots
            counts(m <= _LISTABLE, marked.indices, good, n_good),
            counts(M <= _LISTABLE, lambda: np.flatnonzero(~marked.mask()), bad, shots - n_good),
        ]
        keys, c = np.concatenate([q[0] for q in parts]), np.concatenate([q[1] for q in parts])
    small = marked.space.num_qubits <= 20
    probabilities = outcome_probabilities(marked.mask(), k, prep) if small else None
    return p, _counts_dict(marked.space.grid, keys, c), probabilities


def statevector_state(mask, iterations: int, prep: StatePreparation | None = None):
    """``Q^K A|0>`` by the vectorised state-vector simulation, shape ``(2**N,)``."""
    mask = _check_mask(mask)
    iterations = integer(iterations, "iterations", low=0, high=MAX_ITERATIONS)
    n = mask.size.bit_length() - 1
    prep = _check_preparation(prep, n)
    _require_statevector(n, prep)
    return _statevector(mask, iterations, prep)


def _require_statevector(n: int, prep=None) -> None:
    require_memory(peak_bytes("statevector", n, 0, prep), f"a {n}-qubit state-vector simulation")


def _flip_sum(psi, mask, marked, weights=None):
    """Flip the marked amplitudes; return ``sum_marked w_x^* psi_x`` from before."""
    if marked is not None:
        vals = psi[marked]
        total = vals.sum() if weights is None else np.vdot(weights[marked], vals)
        psi[marked] = -vals
    else:
        total = np.sum(psi, where=mask) if weights is None else np.vdot(weights[mask], psi[mask])
        np.negative(psi, out=psi, where=mask)
    return total


def _statevector(mask: np.ndarray, iterations: int, prep: StatePreparation) -> np.ndarray:
    marked = np.flatnonzero(mask) if mask.mean() < 1 / 16 else None  # by index when few
    size = mask.size
    if prep.uniform_start:
        psi = np.full(size, size**-0.5)
        total = psi.sum()
        for i in range(iterations):
            total -= 2.0 * _flip_sum(psi, mask, marked)
            np.subtract(2.0 * total / size, psi, out=psi)  # D keeps the sum
            if (i + 1) % 64 == 0:
                total = psi.sum()  # against drifting rounding
        return psi
    s = prep.amplitudes()
    psi, buffer = s.copy(), np.empty_like(s)
    overlap = np.vdot(s, psi)
    for i in range(iterations):
        overlap -= 2.0 * _flip_sum(psi, mask, marked, s)
        np.multiply(s, 2.0 * overlap if np.iscomplexobj(s) else 2.0 * overlap.real, out=buffer)
        np.subtract(buffer, psi, out=psi)
        if (i + 1) % 64 == 0:
            overlap = np.vdot(s, psi)
    return psi


def _qulacs_gates(circ) -> list:
    """Qulacs gates of a Qiskit circuit of ``u`` and ``cx`` gates."""
    from qulacs import gate

    out = []
    for inst in circ.data:
        qubits = [circ.find_bit(q).index for q in inst.qubits]
        if inst.operation.name == "u":
            out.append(gate.U3(qubits[0], *(float(p) for p in inst.operation.params)))
        elif inst.operation.name == "cx":
            out.append(gate.CNOT(qubits[0], qubits[1]))
        elif inst.operation.name != "barrier":
            raise ValueError(f"method='qulacs' cannot translate {inst.operation.name!r}")
    return out


def _mcz(n: int, values=None):
    """``Z`` on qubit ``n-1`` controlled by qubits ``0..n-2`` at ``values`` (default 1)."""
    from qulacs import gate

    if n == 1:
        return gate.Z(0)
    z = gate.to_matrix_gate(gate.Z(n - 1))
    for q in range(n - 1):
        z.add_control_qubit(q, 1 if values is None else values[q])
    return z


def _oracle_gates(mask: np.ndarray, oracle: str) -> list:
    from qulacs import gate

    n = mask.size.bit_length() - 1
    marked = np.flatnonzero(mask)
    if _oracle_form(oracle, marked.size) == "diagonal":
        return [gate.DiagonalMatrix(list(range(n)), np.where(mask, -1.0, 1.0).astype(complex))]
    gates = []
    for k in marked:
        bits = [(int(k) >> q) & 1 for q in range(n)]
        flip = [] if bits[-1] else [gate.X(n - 1)]  # Z acts on |1> of the last qubit
        gates += flip + [_mcz(n, bits)] + flip
    return gates


def _qulacs_run(mask, iterations: int, prep: StatePreparation, oracle: str):
    """The final ``QuantumState`` and the phase (``(-1)^K`` and ``A``'s) making it ``Q^K A|0>``."""
    from qiskit import transpile
    from qulacs import QuantumCircuit, QuantumState, gate

    n = mask.size.bit_length() - 1
    if prep.uniform_start:
        a_gates, a_dagger, phase = [gate.H(i) for i in range(n)], [gate.H(i) for i in range(n)], 0
    else:
        a_qc = transpile(prep.circuit(), basis_gates=["u", "cx"], optimization_level=0)
        a_gates, a_dagger = _qulacs_gates(a_qc), _qulacs_gates(a_qc.inverse())
        phase = a_qc.global_phase
    q, state = QuantumCircuit(n), QuantumState(n)
    flips = [gate.X(i) for i in range(n)]
    for g in _oracle_gates(mask, oracle) + a_dagger + flips + [_mcz(n)] + flips + a_gates:
        q.add_gate(g)
    for g in a_gates:
        g.update_quantum_state(state)
    for _ in range(iterations):
        q.update_quantum_state(state)
    return state, (-1.0) ** iterations * np.exp(1j * float(phase))


def _require_circuit(n: int, iterations: int, m: int, oracle: str) -> None:
    size = 1 << n
    if _oracle_form(oracle, m) == "diagonal":
        seconds = 1e-3 + size * budget.CIRCUIT_DIAGONAL_SECONDS_PER_AMPLITUDE
        nbytes = 12_000 + 160 * size
    else:
        amp = budget.CIRCUIT_SECONDS_PER_AMPLITUDE
        seconds = 1e-3 + max(m, 4) * (n * budget.CIRCUIT_SECONDS_PER_GATE_QUBIT + size * amp)
        nbytes = 12_000 + (m + 2) * n * 512
    what = f"iterations={iterations} Grover operators on the circuit simulator ({n} qubits)"
    require_memory(iterations * nbytes + 64 * size, what)
    _price(iterations * seconds, what)


def grover_circuit(marked, iterations: int, state_preparation=None, measure=True, *, oracle="auto"):
    """The Qiskit circuit ``Q^K A|0>`` (``K`` copies of ``grover_operator``, measurements).

    ``marked``: a boolean mask ``(2**N,)`` or a MarkedSet; ``oracle``: as :func:`phase_oracle`.

    Examples
    --------
    >>> qc = grover_circuit(np.arange(8) == 5, 2)
    >>> qc.num_qubits, qc.count_ops()["measure"]
    (3, 3)
    """
    iterations = integer(iterations, "iterations", low=0, high=MAX_ITERATIONS)
    measure, oracle = boolean(measure, "measure"), choice(oracle, "oracle", ORACLES)
    mask = marked.mask() if isinstance(marked, MarkedSet) else _check_mask(marked, "marked")
    n = mask.size.bit_length() - 1
    prep = _check_preparation(state_preparation, n)
    _require_circuit(n, iterations, int(mask.sum()), oracle)
    return _grover_circuit(mask, iterations, prep, measure, oracle)


def _grover_circuit(mask, iterations, prep, measure, oracle):
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import grover_operator

    a_circuit = None if prep.uniform_start else prep.circuit()
    qc = QuantumCircuit(mask.size.bit_length() - 1, name="grover")
    qc.h(qc.qubits) if a_circuit is None else qc.compose(a_circuit, inplace=True)
    if iterations:
        q = grover_operator(_phase_oracle(mask, oracle), state_preparation=a_circuit)
        for _ in range(iterations):
            qc.compose(q, inplace=True)
    if measure:
        qc.measure_all()
    return qc


def run_circuit(circuit, shots: int, seed: int | None, *, threads: int = 1):
    """Run a measured circuit on ``AerSimulator`` (statevector): counts and exact probabilities.

    Returns ``{bitstring: count}`` (Qiskit order; beyond 2**20 shots drawn from the
    probabilities) and the probabilities ``(2**N,)``, from one run.

    Examples
    --------
    >>> counts, p = run_circuit(grover_circuit(np.arange(8) == 5, 2), 200, seed=3)
    >>> max(counts, key=counts.get), sum(counts.values()), round(float(p[5]), 4)
    ('101', 200, 0.9453)
    """
    from qiskit import QuantumCircuit, transpile
    from qiskit_aer import AerSimulator

    instance(circuit, "circuit", QuantumCircuit, "qiskit QuantumCircuit")
    shots = integer(shots, "shots", low=1, high=MAX_SHOTS)
    seed = None if seed is None else integer(seed, "seed", low=0, high=2**63 - 1)
    threads = integer(threads, "threads", low=1, high=1024)
    qc = circuit.remove_final_measurements(inplace=False)
    qc.save_probabilities(label="probabilities")
    qc.measure_all()
    sim = AerSimulator(method="statevector", seed_simulator=seed, max_parallel_threads=threads)
    tqc = transpile(qc, sim, seed_transpiler=seed if seed is not None else 0)
    result = sim.run(tqc, shots=shots if shots <= SHOT_CHUNK else 1).result()
    p = np.asarray(result.data()["probabilities"], dtype=float)
    if shots > SHOT_CHUNK:  # Aer keeps one outcome per shot: draw the counts here
        k, c = _multinomial(np.arange(p.size), p, shots, np.random.default_rng(seed))
        return {format(int(i), f"0{circuit.num_qubits}b"): int(v) for i, v in zip(k, c)}, p
    return {k.replace(" ", ""): int(v) for k, v in result.get_counts().items()}, p


def peak_bytes(name: str, num_qubits: int, iterations: int, prep=None, *, form="diagonal") -> int:
    """Bytes one run of simulator ``name`` holds at its peak (an estimate from above)."""
    uniform = prep is None or prep.uniform_start
    sv = 9 + (8 if uniform else 3 * (8 if prep.is_real else 16))  # state(s), mask
    qulacs = 16 + (0 if form == "marked" else 32) + 16 + 8 + 1 + 8  # state, oracle, copy, p
    aer = 40 * (iterations + 3) + 24
    per_state = dict(qulacs=qulacs, lightning=80, aer=aer, statevector=sv, exact=17)
    return int((per_state[name] + 9) * (1 << num_qubits))  # + the probabilities and the mask


def grover(
    cost,
    epsilon,
    *,
    method="exact",
    iterations=None,
    shots=1024,
    seed=None,
    state_preparation=None,
    case=None,
    grid=None,
    oracle="auto",
) -> GroverResult:
    """Grover search (amplitude amplification from ``state_preparation``) for ``cost <= epsilon``.

    Parameters
    ----------
    cost : Case, Cost, MarkedSet or array of shape (2**N,)
        What to search: a case (its cost, grid and verification), a cost over a grid, a
        marked set, or a cost vector (with the ``case`` that verifies or the ``grid`` that
        decodes it).
    epsilon : float
        The threshold, in cost units (m^2 for the paper's cases: the tolerance squared).
    method : {"exact", "statevector", "circuit", "qulacs"}
        The simulator (``METHODS``); all four give the same distribution.
    iterations : int, optional
        ``K``; default ``floor(pi/4 sqrt(M/m))``, or ``floor(pi/(4 sqrt(a)))`` from ``A``.
    shots : int
        Measurements drawn from the final state.
    seed : int, optional
        Seed of the draw (and of the simulators that sample).
    state_preparation : StatePreparation, optional
        ``A``; default the uniform superposition ``H^N``.
    oracle : {"auto", "diagonal", "marked"}
        The form of ``S_f`` in circuits.

    Returns
    -------
    GroverResult
        Counts, the decoded and verified solutions, ``status`` and work done. Runs beyond the
        time or memory budget (:mod:`qkinlib.budget`) are refused before the marking.

    Examples
    --------
    >>> r = grover(np.arange(16.0), 0.5, method="qulacs", seed=1, shots=100)
    >>> r.marked_count, r.iterations, round(r.success_probability, 3), r.best.values
    (1, 3, 0.961, {'index': 0.0})
    """
    start = time.perf_counter()
    method = choice(method, "method", METHODS)
    shots = integer(shots, "shots", low=1, high=MAX_SHOTS)
    if iterations is not None:
        iterations = integer(iterations, "iterations", low=0, high=MAX_ITERATIONS)
    rng, eps = generator(seed), check_epsilon(epsilon)
    oracle = choice(oracle, "oracle", ORACLES)
    space, given = resolve(cost, case, grid, eps)
    n = space.num_qubits
    prep = _check_preparation(state_preparation, n)
    if method == "statevector":
        _require_statevector(n, prep)
    elif method == "circuit" and n > 20:
        raise ValueError(f"method='circuit' supports up to 20 qubits, got {n}; use 'statevector'")
    elif method == "qulacs":  # what Qulacs cannot hold, or A synthesised beyond 2**14 CNOTs
        width = n if prep.marginals is None else max(a.qubits for a in prep.grid.axes)
        if not prep.uniform_start and prep.qc is None and width > 14:
            raise ValueError(
                f"method='qulacs' cannot build the state preparation {prep.name!r}: its synthesis "
                f"needs about 2**{width} CNOTs (at most 2**14); use 'statevector', 'exact' or "
                "'circuit'"
            )
        form = "marked" if oracle == "marked" else "diagonal"
        require_memory(peak_bytes("qulacs", n, 0, form=form), f"a {n}-qubit Qulacs simulation")

    t = time.perf_counter()
    marked = given or _mark(space, eps)
    marking_time = time.perf_counter() - t
    a = prep.good_probability(marked)
    uniform_k = optimal_iterations(marked.num_states, marked.count)
    if iterations is None:
        iterations = uniform_k if prep.uniform_start else iterations_for_probability(a)
    size = 1 << n
    amp = budget.STATEVECTOR_SECONDS_PER_AMPLITUDE
    what = f"iterations={iterations} on the {method!r} simulator ({n} qubits)"
    if method == "circuit":
        _require_circuit(n, iterations, marked.count, oracle)
    elif method == "statevector":
        _price(iterations * (5e-6 + size * amp), what)
    elif method == "qulacs":  # about 2N + 2 passes over the state per iteration
        _price(iterations * (5e-5 + (2 * n + 2) * size * amp), what)
    distinct = min(shots, size)
    record = f"the record of shots={shots} (up to {distinct} distinct outcomes, each verified)"
    require_memory(distinct * _OUTCOME_BYTES, record)
    draw = shots * 2e-7 if shots > SHOT_CHUNK and size > _LISTABLE else 0.0
    _price(distinct * 2e-5 + draw, f"drawing and verifying shots={shots}")
    run = _SIMULATORS[method]
    p_k, counts, probabilities = run(marked, a, iterations, prep, shots, rng, oracle)

    solutions = verify_counts(space, eps, counts)
    if type(marked).contains is MarkedSet.contains:  # cost <= epsilon: read from the solutions
        good = sum(s.hits for s in solutions if s.cost <= eps)
    else:  # a set with its own membership
        idx = np.array([s.index for s in solutions], dtype=np.int64)
        good = int(np.sum(np.array([s.hits for s in solutions])[marked.contains(idx)]))
    verified = sum(s.hits for s in solutions if s.feasible)
    status, message = _status(space, marked, solutions, verified, shots)
    return GroverResult(
        method,
        n,
        eps,
        marked.count,
        float(a),
        int(iterations),
        int(uniform_k),
        float(p_k),
        shots,
        counts,
        int(good),
        int(verified),
        tuple(solutions),
        int(iterations) * shots,
        time.perf_counter() - start,
        marking_time,
        marked.method,
        status,
        message,
        prep.name,
        probabilities,
    )


def _run_statevector(marked, a, k, prep, shots, rng, oracle):
    mask = marked.mask()
    p = np.abs(_statevector(mask, k, prep)) ** 2
    counts = _counts_dict(marked.space.grid, *_from_probabilities(p, shots, rng))
    return float(np.sum(p[mask])), counts, p


def _run_circuit(marked, a, k, prep, shots, rng, oracle):
    mask = marked.mask()
    qc = _grover_circuit(mask, k, prep, True, oracle)
    raw, p = run_circuit(qc, shots, int(rng.integers(0, 2**31 - 1)))
    return float(np.sum(p[mask])), dict(sorted(raw.items(), key=lambda kv: (-kv[1], kv[0]))), p


def _run_qulacs(marked, a, k, prep, shots, rng, oracle):
    mask, grid = marked.mask(), marked.space.grid
    seed = int(rng.integers(0, 2**31 - 1))
    state, phase = _qulacs_run(mask, k, prep, oracle)
    p = np.abs(state.get_vector() * phase) ** 2
    if shots <= SHOT_CHUNK:  # Qulacs' own sampler, one index per shot
        drawn = np.unique(
            np.asarray(state.sampling(shots, seed), dtype=np.int64), return_counts=True
        )
    else:  # counts drawn from Qulacs' state, memory independent of shots
        drawn = _from_probabilities(p, shots, rng)
    return float(np.sum(p[mask])), _counts_dict(grid, *drawn), p


_SIMULATORS = {
    "exact": _run_exact,
    "statevector": _run_statevector,
    "circuit": _run_circuit,
    "qulacs": _run_qulacs,
}


def _status(space, marked: MarkedSet, solutions, verified: int, shots: int) -> tuple[str, str]:
    m, size, eps = marked.count, marked.num_states, marked.epsilon
    surrogate = space.vector is not None and space.case is not None
    redo = "retrain the surrogate or adjust epsilon" if surrogate else "adjust epsilon"
    if m == 0:
        return "no_marked_states", (
            f"no configuration has cost <= epsilon = {eps:.6g} (0 of {size} marked): the "
            f"target is beyond reach at this tolerance; {redo} (Algorithm 1)"
        )
    best = solutions[0]
    if not best.feasible:
        return "not_verified", (
            f"{m} of {size} configurations are marked, but none of the {len(solutions)} "
            f"measured ones passed verification: {redo} (Algorithm 1)"
        )
    err = "" if best.error is None else f", e_actual = {best.error:.3g} m"
    found = (
        f"{verified} of {shots} shots verified; best configuration {best.bitstring} "
        f"(cost {best.verified_cost:.3g}{err})"
    )
    if m == size:
        return "all_marked", (
            f"every one of the {size} configurations is marked (cost <= epsilon = {eps:.6g}): "
            f"epsilon is probably in the wrong unit (a tolerance in mm where m is meant? the "
            f"cases' epsilon is the tolerance in m, squared: 2.5e-05 for 5 mm); {found}"
        )
    return "ok", found
