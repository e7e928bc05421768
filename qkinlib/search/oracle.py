"""The threshold oracle ``cost <= epsilon``: its space, marked states, circuit and start ``A``."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..budget import require_memory
from ..cases import Case
from ..cost import Cost
from ..encoding import Axis, Grid
from ..validation import array, choice, indices, instance, integer, real, text

_CACHE_ENTRIES = 1 << 23  # marked states (int64) of blocks kept after counting, at most
SHOT_CHUNK = 1 << 20  # shots drawn one index each, per batch
ORACLES = ("auto", "diagonal", "marked")
MARKED_LIMIT = 256  # "auto" builds one multi-controlled Z per marked state up to this many


@dataclass(frozen=True, eq=False)
class SearchSpace:
    """A ``grid`` with its cost ``vector`` ``(2**N,)`` or ``cost``; ``case`` verifies, if set."""

    grid: Grid
    vector: np.ndarray | None = None
    cost: Cost | None = None
    case: Case | None = None

    @property
    def num_states(self) -> int:
        """``M = 2**N``."""
        return self.grid.size

    @property
    def num_qubits(self) -> int:
        """``N``."""
        return self.grid.num_qubits

    def cost_at(self, k: np.ndarray) -> np.ndarray:
        """Cost of flat indices ``k`` (int64, any shape), as the oracle sees it."""
        return self.vector[k] if self.vector is not None else self.cost.at(k)


def resolve(cost, case=None, grid=None, epsilon=None) -> tuple[SearchSpace, MarkedSet | None]:
    """The space of ``cost`` (vector, Case, Cost or MarkedSet) and ``cost`` if a MarkedSet."""
    if case is not None:
        instance(case, "case", Case, "qkinlib.cases.Case")
    if grid is not None:
        instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
        if case is not None and grid != case.grid:
            raise ValueError(
                f"grid {grid!r} contradicts case {case.name!r} (grid {case.grid!r}); "
                "pass only the case, which carries its grid"
            )
    if isinstance(cost, MarkedSet):
        if case is not None and case is not cost.space.case:
            raise ValueError("case contradicts the MarkedSet given as cost (leave case out)")
        if grid is not None and grid != cost.space.grid:
            raise ValueError(f"grid {grid!r} differs from the MarkedSet's grid {cost.space.grid!r}")
        if epsilon is not None and cost.epsilon != epsilon:
            raise ValueError(f"epsilon={epsilon!r} differs from the MarkedSet's {cost.epsilon!r}")
        return cost.space, cost
    if not isinstance(cost, (Case, Cost)):
        if isinstance(cost, (str, bytes)) or not isinstance(cost, (Sequence, np.ndarray)):
            raise TypeError(
                "cost must be a 1-D array of length 2**N, a Case or a Cost, "
                f"got {type(cost).__name__}"
            )
        v = array(cost, "cost", ndim=1)
        if v.size < 2 or v.size & (v.size - 1):
            raise ValueError(
                f"cost must be a 1-D array whose length is a power of two 2**N with N >= 1, "
                f"got shape {v.shape}"
            )
        grid = case.grid if case is not None else grid
        if grid is None:
            grid = Grid([Axis("index", 0.0, float(v.size - 1), v.size.bit_length() - 1)])
        if grid.size != v.size:
            whose = f"case {case.name!r}" if case is not None else f"the grid {grid!r}"
            raise ValueError(f"cost has length {v.size} but {whose} has {grid.size} states")
        return SearchSpace(grid, vector=v, case=case), None
    if grid is not None and grid != cost.grid:
        raise ValueError(f"grid {grid!r} differs from the grid {cost.grid!r} of the cost")
    if isinstance(cost, Case):
        if case is not None and case is not cost:
            raise ValueError("case must not be given separately when cost is itself a Case")
        return SearchSpace(cost.grid, cost=cost.cost, case=cost), None
    if case is not None and case.grid != cost.grid:
        raise ValueError(f"case grid {case.grid!r} differs from the cost grid {cost.grid!r}")
    return SearchSpace(cost.grid, cost=cost, case=case), None


def check_epsilon(epsilon) -> float:
    """A finite threshold in cost units."""
    return real(epsilon, "epsilon", unit="(cost units)")


def _check_draw(rng, size) -> int:
    instance(rng, "rng", np.random.Generator, "numpy.random.Generator")
    size = integer(size, "size", low=0)
    require_memory(16 * size, f"size={size} sampled states")
    return size


class MarkedSet:
    """The states with ``cost <= epsilon`` of a :class:`SearchSpace`: ``m`` is ``count``.

    Examples
    --------
    >>> from qkinlib.search import marked_set
    >>> m = marked_set(np.array([0.3, 0.1, 0.2, 0.4]), 0.2)
    >>> m.count, m.num_states, m.fraction, m.indices().tolist(), m.contains([0, 1]).tolist()
    (2, 4, 0.5, [1, 2], [False, True])
    """

    method = "abstract"

    def __init__(self, space: SearchSpace, epsilon: float, count: int):
        self.space, self.epsilon, self.count = space, float(epsilon), int(count)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(m={self.count} of M={self.num_states}, "
            f"epsilon={self.epsilon:g}, method={self.method!r})"
        )

    @property
    def num_states(self) -> int:
        """``M = 2**N``."""
        return self.space.num_states

    @property
    def fraction(self) -> float:
        """``m / M``."""
        return self.count / self.num_states

    def contains(self, k) -> np.ndarray:
        """Whether flat indices ``k`` (any shape) are marked."""
        return self.space.cost_at(indices(k, "k", size=self.num_states)) <= self.epsilon

    def sample(self, rng: np.random.Generator, size: int) -> np.ndarray:
        """``size`` marked states drawn uniformly (with replacement), int64."""
        size = _check_draw(rng, size)
        if size and self.count == 0:
            raise ValueError("cannot sample marked states: nothing is marked")
        return self._select(rng.integers(0, self.count, size=size))

    def sample_unmarked(self, rng: np.random.Generator, size: int) -> np.ndarray:
        """``size`` unmarked states drawn uniformly (rejection from the uniform), int64."""
        size = _check_draw(rng, size)
        if size and self.count == self.num_states:
            raise ValueError("cannot sample unmarked states: everything is marked")
        out = np.empty(0, dtype=np.int64)
        while out.size < size:
            need = size - out.size
            expected = int(need / max(1.0 - self.fraction, 1e-9) * 1.2) + 16
            draw = min(max(2 * need, expected), 1 << 22)
            k = rng.integers(0, self.num_states, size=draw, dtype=np.int64)
            out = np.concatenate([out, k[~self.contains(k)][:need]])
        return out

    def indices(self) -> np.ndarray:
        """All marked states, ascending int64 (refused beyond memory)."""
        require_memory(self.count * 8, f"the {self.count} marked indices")
        return np.sort(self._select(np.arange(self.count, dtype=np.int64)))

    def mask(self) -> np.ndarray:
        """Boolean vector ``(2**N,)``, ``True`` where marked (refused beyond memory)."""
        require_memory(self.num_states, f"the marked mask of {self.space.grid!r}")
        m = np.zeros(self.num_states, dtype=bool)
        m[self.indices()] = True
        return m

    def _select(self, ranks: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class ArrayMarkedSet(MarkedSet):
    """Marked states given by a boolean ``mask`` of shape ``(2**N,)`` over ``space``."""

    method = "mask"

    def __init__(self, space: SearchSpace, epsilon: float, mask: np.ndarray):
        self._mask = np.asarray(mask, dtype=bool)
        self._marked = np.flatnonzero(self._mask)
        super().__init__(space, epsilon, self._marked.size)

    def contains(self, k) -> np.ndarray:
        """Whether flat indices ``k`` are marked, read from the mask."""
        return self._mask[indices(k, "k", size=self._mask.size)]

    def indices(self) -> np.ndarray:
        """All marked states, ascending int64 (a copy)."""
        return self._marked.copy()

    def mask(self) -> np.ndarray:
        """The mask (a copy)."""
        return self._mask.copy()

    def _select(self, ranks):
        return self._marked[ranks]


class IndexBlock:
    """A block whose ``marked`` states are listed (int64); ``stored``: entries held."""

    def __init__(self, marked: np.ndarray):
        self.marked, self.count, self.stored = marked, int(marked.size), int(marked.size)

    def select(self, ranks):
        """The marked states of the given ranks, int64."""
        return self.marked[ranks]


class BlockMarkedSet(MarkedSet):
    """Marked states by block: ``counts[b]`` per block, ``load(b)`` rebuilds one (an IndexBlock).

    Examples
    --------
    >>> space, _ = resolve(np.arange(8.0))  # cost = index; two blocks of four
    >>> load = lambda b: IndexBlock(np.arange(4 * b, 4 * b + 4)[: 4 - 2 * b])
    >>> m = BlockMarkedSet(space, 5.0, [4, 2], load, "sweep")
    >>> m, m.indices().tolist()
    (BlockMarkedSet(m=6 of M=8, epsilon=5, method='sweep'), [0, 1, 2, 3, 4, 5])
    """

    def __init__(self, space, epsilon, counts, load: Callable, method: str, cache=None):
        self._counts = np.asarray(counts, dtype=np.int64)
        self._offsets = np.concatenate([[0], np.cumsum(self._counts)])
        self._load, self._cache, self.method = load, dict(cache or {}), method
        super().__init__(space, epsilon, int(self._offsets[-1]))

    def block(self, b: int):
        """Block ``b``: from the cache if kept, else rebuilt."""
        return self._cache[b] if b in self._cache else self._load(b)

    def _select(self, ranks):
        ranks = np.asarray(ranks, dtype=np.int64)
        out = np.empty(ranks.shape, dtype=np.int64)
        which = np.searchsorted(self._offsets, ranks, side="right") - 1
        for b in np.unique(which):
            sel = which == b
            out[sel] = self.block(int(b)).select(ranks[sel] - self._offsets[b])
        return out


def _multinomial(support, weights, shots: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Distinct outcomes and counts of ``shots`` draws from ``support`` (memory of the support)."""
    w = np.asarray(weights, dtype=float)
    c = rng.multinomial(int(shots), w / w.sum()) if shots else np.zeros(w.size, dtype=np.int64)
    nz = np.flatnonzero(c)
    return np.asarray(support, dtype=np.int64)[nz], c[nz].astype(np.int64)


def _draw_counts(draw, shots: int) -> tuple[np.ndarray, np.ndarray]:
    """Counts of ``shots`` draws of ``draw(size)``, :data:`SHOT_CHUNK` at a time."""
    keys, total = np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
    while shots:
        size = min(shots, SHOT_CHUNK)
        k, c = np.unique(np.asarray(draw(size), dtype=np.int64), return_counts=True)
        keys, inverse = np.unique(np.concatenate([keys, k]), return_inverse=True)
        total = np.bincount(inverse, np.concatenate([total, c]), keys.size).astype(np.int64)
        shots -= size
    return keys, total


def _inverse_cdf(p: np.ndarray, rng, size: int) -> np.ndarray:
    """``size`` indices drawn from the (unnormalised) weights ``p``, int64."""
    cdf = np.cumsum(p)
    pick = np.searchsorted(cdf, rng.random(size) * cdf[-1], side="right")
    return np.minimum(pick, cdf.size - 1).astype(np.int64)


def _oracle_form(oracle: str, marked_count: int) -> str:
    if oracle == "auto":
        return "marked" if marked_count <= MARKED_LIMIT else "diagonal"
    return oracle


def _check_mask(mask, name: str = "mask") -> np.ndarray:
    try:
        a = np.asarray(mask)
    except ValueError:  # a ragged list
        a = np.asarray(None)
    if a.dtype != bool:
        raise TypeError(
            f"{name} must be a boolean vector of length 2**N, "
            f"got {type(mask).__name__} of dtype {a.dtype}"
        )
    if a.ndim != 1 or a.size < 2 or a.size & (a.size - 1):
        raise ValueError(f"{name} must be a boolean vector of length 2**N, got shape {a.shape}")
    return a


def phase_oracle(mask, form: str = "auto"):
    """``S_f``: a ``QuantumCircuit`` flipping the sign of the marked states (``mask`` ``(2**N,)``).

    ``form``: ``"diagonal"`` (one ``DiagonalGate``), ``"marked"`` (one multi-controlled
    phase per marked state) or ``"auto"`` (``"marked"`` up to 256).

    Examples
    --------
    >>> mask = np.arange(8) == 5
    >>> dict(phase_oracle(mask).count_ops()), dict(phase_oracle(mask, "diagonal").count_ops())
    ({'x': 2, 'mcphase': 1}, {'diagonal': 1})
    """
    form = choice(form, "form", ORACLES)
    return _phase_oracle(_check_mask(mask), form)


def _phase_oracle(mask: np.ndarray, form: str):
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import DiagonalGate, MCPhaseGate, ZGate

    n = mask.size.bit_length() - 1
    marked = np.flatnonzero(mask)
    qc = QuantumCircuit(n, name="S_f")
    if _oracle_form(form, marked.size) == "diagonal":
        qc.append(DiagonalGate(np.where(mask, -1.0, 1.0)), qc.qubits)
        return qc
    z = ZGate() if n == 1 else MCPhaseGate(np.pi, n - 1)
    for k in marked:
        zeros = [q for q in range(n) if not (int(k) >> q) & 1]
        if zeros:
            qc.x(zeros)
        qc.append(z, qc.qubits)
        if zeros:
            qc.x(zeros)
    return qc


def _probability_vector(p, what: str) -> np.ndarray:
    p = array(p, what, ndim=1, low=0.0, min_size=1)
    if not abs(p.sum() - 1.0) <= 1e-9 * max(1, p.size) ** 0.5:
        raise ValueError(f"{what} must sum to 1, got {p.sum()!r}")
    return p / p.sum()


@dataclass(frozen=True, eq=False)
class StatePreparation:
    """A state preparation ``A|0> = sum_x alpha_x |x>`` on ``num_qubits`` qubits (Qiskit order).

    Examples
    --------
    >>> from qkinlib import cases
    >>> grid = cases.one_dof(1).grid  # two axes of one qubit
    >>> prep = StatePreparation.product(grid, [[0.25, 0.75], [0.5, 0.5]])
    >>> prep.probabilities(np.arange(4)).tolist()
    [0.125, 0.375, 0.125, 0.375]
    """

    num_qubits: int
    vector: np.ndarray | None = None
    grid: Grid | None = None
    marginals: tuple[np.ndarray, ...] | None = None
    qc: object | None = None  # a Qiskit circuit implementing A, if given
    name: str = "custom"
    uniform_start: bool = field(default=False)

    def __post_init__(self) -> None:
        integer(self.num_qubits, "num_qubits", low=1, high=62)
        text(self.name, "name")

    @classmethod
    def uniform(cls, num_qubits: int) -> StatePreparation:
        """``H^{(x)N}|0>``: every state with probability ``2**-N``."""
        n = integer(num_qubits, "num_qubits", low=1, high=62)
        return cls(n, name="uniform", uniform_start=True)

    @classmethod
    def from_amplitudes(cls, amplitudes, *, name: str = "amplitudes") -> StatePreparation:
        """From a unit vector of ``2**N`` amplitudes (real or complex; index = flat grid index)."""
        text(name, "name")
        try:
            v = np.asarray(amplitudes)
        except ValueError:
            raise ValueError("amplitudes must be a rectangular 1-D array") from None
        if v.dtype == bool or not np.issubdtype(v.dtype, np.number):
            raise TypeError(f"amplitudes must be numbers (real or complex), got dtype {v.dtype}")
        v = v.astype(complex if np.iscomplexobj(v) else float)
        if v.ndim != 1 or v.size < 2 or v.size & (v.size - 1):
            raise ValueError(
                f"amplitudes must be a 1-D array of length 2**N, N >= 1, got shape {v.shape}"
            )
        if not np.all(np.isfinite(v)):
            raise ValueError("amplitudes must be finite")
        norm = float(np.vdot(v, v).real)
        if abs(norm - 1.0) > 1e-9:
            raise ValueError(f"amplitudes must have unit norm, got sum |alpha|^2 = {norm!r}")
        return cls(v.size.bit_length() - 1, vector=v / np.sqrt(norm), name=name)

    @classmethod
    def from_probabilities(cls, probabilities, *, name: str = "probabilities") -> StatePreparation:
        """Amplitudes ``sqrt(p)`` of a distribution over ``2**N`` states."""
        text(name, "name")
        p = _probability_vector(probabilities, "probabilities")
        if p.size < 2 or p.size & (p.size - 1):
            raise ValueError(f"probabilities must have length 2**N, N >= 1, got shape {p.shape}")
        return cls.from_amplitudes(np.sqrt(p), name=name)

    @classmethod
    def product(cls, grid: Grid, marginals: Sequence, *, name: str = "product") -> StatePreparation:
        """Independent axes: ``p(x) = prod_i marginals[i][k_i]`` (``k_i``: level of axis ``i``)."""
        instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
        text(name, "name")
        if isinstance(marginals, (str, bytes)) or not isinstance(marginals, Sequence):
            raise TypeError(
                f"marginals must be a sequence of arrays (one per axis), got "
                f"{type(marginals).__name__}"
            )
        if len(marginals) != len(grid.axes):
            raise ValueError(
                f"marginals needs one distribution per axis ({len(grid.axes)}), "
                f"got {len(marginals)}"
            )
        ps = []
        for i, (axis, p) in enumerate(zip(grid.axes, marginals)):
            what = f"marginals[{i}] (axis {axis.name!r})"
            p = _probability_vector(p, what)
            if p.size != axis.levels:
                raise ValueError(f"{what} must have {axis.levels} entries, got {p.size}")
            ps.append(p)
        return cls(grid.num_qubits, grid=grid, marginals=tuple(ps), name=name)

    @property
    def is_real(self) -> bool:
        """Whether all amplitudes are real."""
        return self.vector is None or not np.iscomplexobj(self.vector)

    def probabilities(self, x) -> np.ndarray:
        """``|<x|A|0>|^2`` at flat indices ``x`` (int, any shape)."""
        k = indices(x, "x", size=1 << self.num_qubits)
        if self.uniform_start:
            return np.full(k.shape, 2.0**-self.num_qubits)
        if self.vector is not None:
            return np.abs(self.vector[k]) ** 2
        levels = self.grid.split(k)
        p = np.ones(k.shape)
        for i, marginal in enumerate(self.marginals):
            p = p * marginal[levels[..., i]]
        return p

    def sample(self, rng: np.random.Generator, size: int) -> np.ndarray:
        """``size`` indices drawn from ``|<x|A|0>|^2`` (int64)."""
        size = _check_draw(rng, size)
        if self.uniform_start:
            return rng.integers(0, 1 << self.num_qubits, size=size, dtype=np.int64)
        if self.vector is not None:
            return _inverse_cdf(np.abs(self.vector) ** 2, rng, size)
        levels = np.stack([_inverse_cdf(p, rng, size) for p in self.marginals], axis=-1)
        return self.grid.join(levels)

    def amplitudes(self) -> np.ndarray:
        """The full vector ``A|0>``, shape ``(2**N,)`` (refused beyond memory)."""
        n = self.num_qubits
        if self.vector is not None:
            return self.vector.copy()
        require_memory(8 << n, f"the amplitudes of a {n}-qubit state preparation")
        if self.uniform_start:
            return np.full(1 << n, 2.0 ** (-n / 2))
        v = np.ones(1)
        for p in self.marginals:  # axis 0 is least significant: the last Kronecker factor
            v = np.kron(np.sqrt(p), v)
        return v

    def circuit(self):
        """``A`` as a Qiskit circuit: ``qc`` if given, else synthesised once into ``u``/``cx``."""
        return self.qc if self.qc is not None else self._synthesised

    @cached_property
    def _synthesised(self):
        from qiskit import QuantumCircuit, transpile
        from qiskit.circuit.library import StatePreparation as QiskitStatePreparation

        qc = QuantumCircuit(self.num_qubits, name=f"A_{self.name}")
        if self.uniform_start:
            qc.h(range(self.num_qubits))
            return qc
        if self.vector is not None:
            qc.append(QiskitStatePreparation(self.vector), qc.qubits)
        else:
            for axis, p in zip(self.grid.axes, self.marginals):
                qubits = list(self.grid.qubit_indices(axis.name))
                qc.append(QiskitStatePreparation(np.sqrt(p)), qubits)
        out = transpile(qc, basis_gates=["u", "cx"], optimization_level=1, seed_transpiler=0)
        out.name = qc.name
        return out

    def good_probability(self, marked: MarkedSet) -> float:
        """``a = sum_{x marked} |<x|A|0>|^2``."""
        if self.uniform_start or marked.count == 0:
            return marked.count / marked.num_states
        return float(min(1.0, np.sum(self.probabilities(marked.indices()))))


def _check_preparation(prep, num_qubits: int) -> StatePreparation:
    if prep is None:
        return StatePreparation.uniform(num_qubits)
    instance(prep, "state_preparation", StatePreparation, "qkinlib.search.StatePreparation")
    if prep.num_qubits != num_qubits:
        raise ValueError(
            f"state_preparation acts on {prep.num_qubits} qubits "
            f"but the search space has {num_qubits}"
        )
    return prep
