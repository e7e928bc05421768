"""The same Grover search on peer simulators, timed against a memory-bandwidth floor.

Each runs ``K`` iterations on one random marked set (``2**N / 4096`` states), checked exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..budget import require_memory
from ..report import best_of
from ..validation import choice, integer
from .iterations import optimal_iterations
from .oracle import StatePreparation, _phase_oracle
from .simulate import _qulacs_run, _statevector, outcome_probabilities, peak_bytes

SIMULATORS = ("qulacs", "lightning", "aer", "statevector", "exact")
LABELS = {
    "qulacs": "Qulacs (gate level)",
    "lightning": "PennyLane lightning.qubit",
    "aer": "Qiskit Aer",
    "statevector": "qkinlib statevector",
    "exact": "qkinlib exact",
}
FRACTION = 4096  # m = M / 4096 marked states: K = floor(pi/4 * 64) = 50
_WARM: set[str] = set()  # simulators already run once


@dataclass(frozen=True)
class SimulatorTiming:
    """Wall times (s) of one simulator on one size.

    ``seconds``: ``iterations_run`` iterations, ``setup``: none; ``per_iteration``: the
    difference per iteration (NaN if unmeasurable); ``deviation``: from the exact law.
    """

    simulator: str
    num_qubits: int
    marked: int
    iterations: int
    iterations_run: int
    seconds: float
    setup: float
    per_iteration: float
    floor: float
    deviation: float

    @property
    def floor_ratio(self) -> float:
        """Time per iteration over the floor's (1 = one in-place pass over a real state)."""
        return self.per_iteration / self.floor

    @property
    def search_seconds(self) -> float:
        """The search with all ``K`` iterations: measured, or set-up + ``K`` x per iteration."""
        if self.iterations_run == self.iterations or self.simulator == "exact":
            return self.seconds
        return self.setup + self.iterations * self.per_iteration


def random_mask(num_qubits: int, seed: int = 0) -> np.ndarray:
    """``2**N / 4096`` (at least one) marked states drawn at random, shape ``(2**N,)``."""
    n = integer(num_qubits, "num_qubits", low=1, high=30)
    size = 1 << n
    mask = np.zeros(size, dtype=bool)
    mask[np.random.default_rng(seed).choice(size, max(size // FRACTION, 1), replace=False)] = True
    return mask


def _uniform(mask):
    return StatePreparation.uniform(mask.size.bit_length() - 1)


def _qulacs(mask, k, threads):
    state, phase = _qulacs_run(mask, k, _uniform(mask), "diagonal")
    return np.abs(state.get_vector() * phase) ** 2


def _lightning(mask, k, threads):
    import pennylane as qml
    import scipy.sparse as sp

    n = mask.size.bit_length() - 1
    wires = list(range(n))
    x = np.arange(1 << n, dtype=np.int64)  # PennyLane's wire 0 is the most significant bit
    order = sum(((x >> b) & 1) << (n - 1 - b) for b in range(n))
    diagonal = sp.diags(np.where(mask[order], -1.0, 1.0).astype(complex)).tocsr()

    @qml.qnode(qml.device("lightning.qubit", wires=n))
    def circuit():
        for w in wires:
            qml.Hadamard(w)
        for _ in range(k):
            qml.QubitUnitary(diagonal, wires=wires)
            qml.GroverOperator(wires=wires)
        return qml.probs(wires=wires)

    return np.asarray(circuit())[order]


def _aer(mask, k, threads):
    from qiskit import QuantumCircuit, transpile
    from qiskit.circuit.library import grover_operator
    from qiskit_aer import AerSimulator

    n = mask.size.bit_length() - 1
    sim = AerSimulator(method="statevector", max_parallel_threads=threads)
    q = transpile(grover_operator(_phase_oracle(mask, "diagonal")), sim, optimization_level=0)
    qc = QuantumCircuit(n)
    qc.h(range(n))
    for _ in range(k):  # Q transpiled once, not K times
        qc.compose(q, inplace=True)
    qc.save_probabilities(label="p")
    result = sim.run(qc, shots=1).result()
    return np.asarray(result.data()["p"], dtype=float)


_RUNNERS: dict[str, Callable] = {
    "qulacs": _qulacs,
    "lightning": _lightning,
    "aer": _aer,
    "statevector": lambda mask, k, threads: _statevector(mask, k, _uniform(mask)) ** 2,
    "exact": lambda mask, k, threads: outcome_probabilities(mask, k),
}


def time_simulators(
    num_qubits,
    *,
    simulators=SIMULATORS,
    iterations=None,
    peer_iterations=None,
    repeat=1,
    threads=1,
    seed=0,
) -> list[SimulatorTiming]:
    """Time ``simulators`` on one random marked set of ``num_qubits`` qubits.

    ``num_qubits``: 2 to 26; ``iterations``: ``K`` (default the paper's); ``peer_iterations``:
    what Qulacs, Lightning and Aer run (extrapolated to ``K``); best of ``repeat``.
    """
    n = integer(num_qubits, "num_qubits", low=2, high=26)
    names = [choice(s, "simulators", SIMULATORS) for s in simulators]
    repeat = integer(repeat, "repeat", low=1)
    threads = integer(threads, "threads", low=1)
    mask = random_mask(n, seed)
    k = optimal_iterations(mask.size, int(mask.sum())) if iterations is None else iterations
    k = integer(k, "iterations", low=1)
    k_peer = k if peer_iterations is None else integer(peer_iterations, "peer_iterations", low=1)
    state = np.full(mask.size, mask.size**-0.5)  # the floor: one in-place pass
    floor = best_of(lambda: np.negative(state, out=state), repeat=max(5, repeat))
    rows = []
    for name in names:
        k_run = k_peer if name in ("qulacs", "lightning", "aer") else k
        require_memory(peak_bytes(name, n, k_run), f"timing {LABELS[name]} on {n} qubits")
        seconds, setup, out = _time(_RUNNERS[name], name, mask, k_run, threads, repeat)
        per = (seconds - setup) / k_run
        if name == "exact" or per <= 0.0:  # no K dependence, or below the run-to-run noise
            per = float("nan")
        deviation = float(np.max(np.abs(out["p"] - outcome_probabilities(mask, k_run))))
        args = (seconds, setup, per, floor, deviation)
        rows.append(SimulatorTiming(name, n, int(mask.sum()), k, k_run, *args))
    return rows


def _time(run, name, mask, k, threads, repeat):
    """Best times with ``k`` and with no iterations, and the distribution."""
    if name not in _WARM:  # imports and first-call costs stay out of the times
        run(random_mask(4), 1, threads)
        _WARM.add(name)
    out = {}
    seconds = best_of(lambda: out.update(p=run(mask, k, threads)), repeat=repeat)
    return seconds, best_of(lambda: run(mask, 0, threads), repeat=repeat), out


def table_rows(timings) -> list[dict]:
    """One row per timing for ``qkinlib.report.markdown_table``."""
    timings = list(timings)
    sv = {t.num_qubits: t.search_seconds for t in timings if t.simulator == "statevector"}
    return [
        {
            "N": t.num_qubits,
            "simulator": LABELS[t.simulator],
            "K run": t.iterations_run,
            "per iteration [ms]": 1e3 * t.per_iteration,
            "/ floor": t.floor_ratio,
            f"search, K = {t.iterations} [s]": t.search_seconds,
            "vs state vector": t.search_seconds / sv.get(t.num_qubits, float("nan")),
            "max deviation": t.deviation,
        }
        for t in timings
    ]
