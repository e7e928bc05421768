"""Counting marked states: exactly (closed forms and sweeps) and by quantum counting.

One :class:`~qkinlib.cost.PositionTerm` is counted in closed form: one arm by *arcs* in its
first joint angle over the band ``| |w| - |d| | <= sqrt(eps)`` (``w`` the tip at angle 0,
``d`` the target), two arms by *pairs*; each counts exactly what the sweep counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import budget
from ..budget import memory_budget_bytes
from ..cases import Case
from ..cost import position_error
from ..encoding import Axis
from ..sweep import check_executor, imap_blocks
from ..validation import boolean, generator, integer, real
from .oracle import (
    _CACHE_ENTRIES,
    SHOT_CHUNK,
    ArrayMarkedSet,
    BlockMarkedSet,
    IndexBlock,
    MarkedSet,
    SearchSpace,
    _check_mask,
    _check_preparation,
    _multinomial,
    _phase_oracle,
    check_epsilon,
    resolve,
)

SLICES_PER_BLOCK = 1 << 18
MAX_SHOTS = 10**15
_DEGENERATE = 1e-4  # slices with 2 |w| |d| below this (m^2) are evaluated point by point
_C_MARGIN = 1e-7  # margin on cos(half-width) beyond [-1, 1] before a slice is empty / full
_COST_SLACK, _POSITION_SLACK, _LEVEL_SLACK = 1e-12, 1e-9, 1e-6  # m^2, m, of a level
_BYTES_PER_PREFIX = 120
_SAMPLE = 4096  # slices or points timed to price a count
_PAIR_SECONDS = 1e-6  # per configuration of one arm (s)


def _insert_zero_bits(x: np.ndarray, offset: int, width: int) -> np.ndarray:
    return (x & ((1 << offset) - 1)) | ((x >> offset) << (offset + width))


@dataclass(frozen=True)
class Band:
    """The slices that can hold marked states, per prefix ``p`` (all axes but angle and length).

    ``[lo[p, i], hi[p, i]]``: two level ranges of the last length ``axis``; ``u``, ``e``: the
    tip without that length and its direction (m); ``edges`` cut the prefixes into blocks.
    """

    k_pre: np.ndarray
    u: np.ndarray
    e: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    axis: Axis
    offset: int
    edges: np.ndarray

    @property
    def num_blocks(self) -> int:
        """Blocks of consecutive prefixes."""
        return self.edges.size - 1

    @property
    def num_candidates(self) -> int:
        """Slices in the band."""
        return int(np.maximum(self.hi - self.lo + 1, 0).sum())

    def candidates(self, block: int) -> tuple[np.ndarray, np.ndarray]:
        """Slice bases ``k0`` (int64) and tips ``w`` (``(n, 2)``, m) of one block."""
        part = slice(int(self.edges[block]), int(self.edges[block + 1]))
        lo, hi = self.lo[part], self.hi[part]
        lengths = np.maximum(hi - lo + 1, 0).ravel()
        keep = lengths > 0
        which = np.repeat(np.repeat(np.arange(lo.shape[0]), 2), lengths)
        run = lengths[keep]
        start = np.repeat(lo.ravel()[keep] - np.cumsum(run) + run, run)  # less each run's offset
        level = np.arange(which.size, dtype=np.int64) + start
        u, e = self.u[part][which], self.e[part][which]
        w = u + self.axis.value(level)[:, None] * e
        return self.k_pre[part][which] | (level << self.offset), w


@dataclass(frozen=True)
class ArcCounter:
    """The arc count of a one-arm case at one threshold."""

    case: Case
    epsilon: float
    column: int  # grid column of the first joint angle
    offset: int  # its first qubit
    qubits: int
    low: float
    step: float
    base: np.ndarray
    dist: float  # |d| (m)
    direction: float  # arg d (rad)

    @staticmethod
    def build(case: Case, epsilon: float) -> ArcCounter | None:
        """The counter of ``case`` (one PositionTerm, one arm, periodic first joint), or None."""
        term = case.cost.position_only
        if term is None or len(case.arms) != 1:
            return None
        arm = case.arms[0]
        axis = case.grid.axis(arm.angles[0])
        if not (axis.periodic and abs(axis.high - axis.low - 2 * math.pi) <= 1e-12):
            return None
        col = case.grid.column(axis.name)
        base = np.asarray(arm.base, dtype=float)
        d = np.asarray(term.targets[0], dtype=float) - base
        return ArcCounter(
            case,
            float(epsilon),
            col,
            case.grid.offsets[col],
            axis.qubits,
            axis.low,
            axis.resolution,
            base,
            float(np.hypot(*d)),
            float(np.arctan2(d[1], d[0])),
        )

    @property
    def num_slices(self) -> int:
        """Slices of the grid: ``M / levels``."""
        return self.case.grid.size >> self.qubits

    def slice_base(self, slices: np.ndarray) -> np.ndarray:
        """Flat index of each slice number with the first joint angle at level 0."""
        return _insert_zero_bits(slices, self.offset, self.qubits)

    def flat(self, k0: np.ndarray, level: np.ndarray) -> np.ndarray:
        """Flat index of first-joint ``level`` (mod ``levels``) in slice ``k0``."""
        return k0 | (np.mod(level, 1 << self.qubits).astype(np.int64) << self.offset)

    def all_slices(self, block: int) -> np.ndarray:
        """Slice bases of block ``block`` when every slice is counted."""
        start = block * SLICES_PER_BLOCK
        stop = min(start + SLICES_PER_BLOCK, self.num_slices)
        return self.slice_base(np.arange(start, stop, dtype=np.int64))

    def band(self, slices_per_block: int = SLICES_PER_BLOCK) -> Band | None:
        """The band in blocks (``|w(l)|^2`` is a parabola in the last length ``l``), or ``None``."""
        grid, arm = self.case.grid, self.case.arms[0]
        name = arm.lengths[-1]
        if not isinstance(name, str) or name in arm.angles or arm.lengths.count(name) != 1:
            return None
        col = grid.column(name)
        axis, offset = grid.axes[col], grid.offsets[col]
        count = grid.size >> (self.qubits + axis.qubits)
        if count * _BYTES_PER_PREFIX > memory_budget_bytes():
            return None
        k_pre = np.arange(count, dtype=np.int64)
        for off, width in sorted([(self.offset, self.qubits), (offset, axis.qubits)]):
            k_pre = _insert_zero_bits(k_pre, off, width)
        values = grid.decode(k_pre)
        values[:, self.column] = 0.0
        values[:, col] = 0.0
        u = arm.end_effector(grid, values) - self.base
        values[:, col] = 1.0
        e = arm.end_effector(grid, values) - self.base - u
        a, b, uu = np.sum(e * e, axis=1), np.sum(u * e, axis=1), np.sum(u * u, axis=1)
        reach = math.sqrt(self.epsilon + _COST_SLACK) + _POSITION_SLACK
        r_hi, r_lo = self.dist + reach, max(self.dist - reach, 0.0)
        outer, inner = b * b - a * (uu - r_hi**2), b * b - a * (uu - r_lo**2)
        s_out, s_in = np.sqrt(np.maximum(outer, 0.0)), np.sqrt(np.maximum(inner, 0.0))
        hole = (inner > 0.0) & (r_lo > 0.0)

        def level(x, up):  # outwards, by _LEVEL_SLACK beyond the rounding of level values
            k = (x - axis.low) / axis.resolution
            k = np.floor(k + _LEVEL_SLACK) if up else np.ceil(k - _LEVEL_SLACK)
            return np.clip(k, -1, axis.levels).astype(np.int64)

        lo1, hi2 = level((-b - s_out) / a, False), level((-b + s_out) / a, True)
        hi1 = np.where(hole, level((-b - s_in) / a, True), hi2)
        lo2 = np.where(hole, level((-b + s_in) / a, False), hi2 + 1)
        merge = hole & (lo2 <= hi1 + 1)  # the two ranges touch: one run
        hi1, lo2 = np.where(merge, hi2, hi1), np.where(merge, hi2 + 1, lo2)
        lo = np.clip(np.stack([lo1, lo2], axis=1), 0, None)
        hi = np.clip(np.stack([hi1, hi2], axis=1), None, axis.levels - 1)
        hi[outer < 0.0] = -1  # no length reaches the band
        cum = np.cumsum(np.maximum(hi - lo + 1, 0).sum(axis=1))
        total = int(cum[-1]) if cum.size else 0
        cuts = np.searchsorted(cum, np.arange(1, -(-total // slices_per_block)) * slices_per_block)
        edges = np.concatenate([[0], cuts, [count]]).astype(np.int64)
        return Band(k_pre, u, e, lo, hi, axis, offset, edges)

    def count(self, k0: np.ndarray, w: np.ndarray | None = None) -> ArcBlock:
        """Marked states of the slices with bases ``k0`` (tips ``w`` ``(n, 2)`` m, else from FK)."""
        n = 1 << self.qubits
        if w is None:
            values = self.case.grid.decode(k0)
            values[:, self.column] = 0.0
            w = self.case.arms[0].end_effector(self.case.grid, values) - self.base
        r2 = w[:, 0] ** 2 + w[:, 1] ** 2
        two_rd = 2.0 * np.sqrt(r2) * self.dist
        degenerate = two_rd < _DEGENERATE
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(degenerate, 0.0, (r2 + self.dist**2 - self.epsilon) / two_rd)
        full = (c < -1.0 - _C_MARGIN) & ~degenerate
        arc = (c <= 1.0 + _C_MARGIN) & ~full & ~degenerate
        ia = np.flatnonzero(arc)
        half = np.arccos(np.clip(c[ia], -1.0, 1.0))
        centre = self.direction - np.arctan2(w[ia, 1], w[ia, 0]) - self.low
        lo = np.ceil((centre - half) / self.step).astype(np.int64)
        hi = np.floor((centre + half) / self.step).astype(np.int64)
        dense = np.zeros(k0.size, dtype=bool)
        dense[ia[hi - lo + 3 > n]] = True  # nearly the whole circle: aliasing mod n
        dense |= degenerate | ((c >= -1.0 - _C_MARGIN) & (c <= -1.0 + _C_MARGIN) & ~degenerate)
        keep = ~dense[ia]
        ia, lo, hi = ia[keep], lo[keep], hi[keep]
        interior_start, interior = np.zeros((2, k0.size), dtype=np.int64)
        interior_start[ia] = lo + 1
        interior[ia] = np.maximum(hi - lo - 1, 0)
        interior[full] = n
        # grid points within one step of the arc ends, and dense slices in full, are evaluated
        cand = np.stack([lo - 1, lo, hi, hi + 1], axis=1)
        one = np.ones_like(lo, bool)
        rows, cols = np.nonzero(np.stack([one, one, hi > lo, hi >= lo], 1))
        hit = np.zeros(cand.shape, dtype=bool)
        hit[rows, cols] = (
            self.case.cost.at(self.flat(k0[ia[rows]], cand[rows, cols])) <= self.epsilon
        )
        slices = [np.repeat(ia, 4)[hit.ravel()]]
        levels = [np.mod(cand.ravel()[hit.ravel()], n)]
        idense = np.flatnonzero(dense)
        if idense.size:
            every = np.arange(n, dtype=np.int64)
            flat = self.flat(k0[idense][:, None], every[None, :])
            rs, ls = np.nonzero(self.case.cost.at(flat.ravel()).reshape(flat.shape) <= self.epsilon)
            slices.append(idense[rs])
            levels.append(every[ls])
        es, el = np.concatenate(slices), np.concatenate(levels)
        order = np.argsort(es, kind="stable")
        es, el = es[order], el[order]
        explicit = np.bincount(es, minlength=k0.size)
        counts = interior + explicit
        nz = np.flatnonzero(counts)
        offsets = np.concatenate([[0], np.cumsum(explicit[nz])])
        return ArcBlock(self, k0[nz], interior_start[nz], interior[nz], offsets, el, counts[nz])


@dataclass(frozen=True)
class ArcBlock:
    """Marked states of a block of slices: per slice an interior run and explicit levels."""

    ctx: ArcCounter
    k0: np.ndarray
    interior_start: np.ndarray
    interior: np.ndarray
    explicit_offsets: np.ndarray
    explicit_levels: np.ndarray
    slice_counts: np.ndarray

    @property
    def count(self) -> int:
        """Marked states in the block."""
        return int(self.slice_counts.sum())

    @property
    def stored(self) -> int:
        """Entries held in memory."""
        return 5 * self.k0.size + self.explicit_levels.size

    def select(self, ranks: np.ndarray) -> np.ndarray:
        """The marked states of the given ranks (slice by slice, run first), int64."""
        cum = np.cumsum(self.slice_counts)
        s = np.searchsorted(cum, ranks, side="right")
        r = ranks - (cum[s] - self.slice_counts[s])
        inside = r < self.interior[s]
        level = np.where(inside, self.interior_start[s] + r, 0)
        out = ~inside
        at = self.explicit_offsets[s[out]] + r[out] - self.interior[s[out]]
        level[out] = self.explicit_levels[at]
        return self.ctx.flat(self.k0[s], level)


def _block_set(space, epsilon, built, load, method: str) -> BlockMarkedSet:
    """Count the ``(count, block or None)`` of each block, keeping small blocks; ``load(b)``."""
    counts, cache, stored = [], {}, 0
    for b, (count, block) in enumerate(built):
        counts.append(count)
        if count and block is not None and stored + block.stored <= _CACHE_ENTRIES:
            cache[b], stored = block, stored + block.stored
    return BlockMarkedSet(space, epsilon, counts, load, method, cache)


def _price(seconds: float, what: str) -> None:
    budget.require_time(seconds, what, hint="use fewer qubits per parameter")


def _arc_count(space: SearchSpace, ctx: ArcCounter) -> BlockMarkedSet:
    band = ctx.band()
    if band is None:
        blocks, slices = range(-(-ctx.num_slices // SLICES_PER_BLOCK)), ctx.num_slices
    else:
        blocks, slices = range(band.num_blocks), band.num_candidates

    def sample(b):  # slice bases and, in the band, their tips
        return (ctx.all_slices(b), None) if band is None else band.candidates(b)

    def load(b):
        return ctx.count(*sample(b))

    if slices > 16 * _SAMPLE:  # priced by the slices it visits, timed on three blocks
        parts = [sample(b) for b in sorted({0, len(blocks) // 2, len(blocks) - 1})]
        pick = [np.linspace(0, k.size - 1, _SAMPLE // 3).astype(np.int64) for k, _ in parts]
        k0 = np.concatenate([k[i] for (k, _), i in zip(parts, pick)])
        w = None if band is None else np.concatenate([w[i] for (_, w), i in zip(parts, pick)])
        rate = budget.measured_rate(lambda: ctx.count(k0, w), k0.size)
        _price(2 * slices / rate, f"counting {slices} slices of the {space.num_qubits}-qubit space")
    return _block_set(space, ctx.epsilon, ((c.count, c) for c in map(load, blocks)), load, "arc")


def _arm_axes(arm) -> set[str]:
    return set(arm.angles) | {x for x in arm.lengths if isinstance(x, str)}


@dataclass(frozen=True)
class _PairBlock:
    k_a: np.ndarray  # configs of arm A with at least one partner
    counts: np.ndarray  # partners of each
    k_b_sorted: np.ndarray  # configs of arm B by ascending error

    @property
    def count(self) -> int:
        return int(self.counts.sum())

    @property
    def stored(self) -> int:
        return 2 * self.k_a.size + self.k_b_sorted.size

    def select(self, ranks):
        cum = np.cumsum(self.counts)
        i = np.searchsorted(cum, ranks, side="right")
        return self.k_a[i] | self.k_b_sorted[ranks - (cum[i] - self.counts[i])]


def _arm_errors(case: Case, i: int, target) -> tuple[np.ndarray, np.ndarray]:
    """Flat index (other arm's bits zero) and position error of every config of arm ``i``."""
    grid, arm = case.grid, case.arms[i]
    cols = sorted(grid.column(a) for a in _arm_axes(arm))
    sizes = [grid.axes[c].levels for c in cols]
    total = int(np.prod(sizes))
    levels = np.zeros((total, len(grid.axes)), dtype=np.int64)
    flat_sub = np.arange(total, dtype=np.int64)
    for c, size in zip(cols, sizes):
        levels[:, c] = flat_sub % size
        flat_sub //= size
    k = grid.join(levels)
    return k, position_error(arm.end_effector(grid, grid.decode(k)), target)


def _pair_count(space: SearchSpace, epsilon: float, targets) -> BlockMarkedSet:
    case = space.case
    _price(2 * math.isqrt(space.num_states) * _PAIR_SECONDS, "counting the pairs")
    k_a, e_a = _arm_errors(case, 0, targets[0])
    k_b, e_b = _arm_errors(case, 1, targets[1])
    order = np.argsort(e_b, kind="stable")
    e_bs, k_bs = e_b[order], k_b[order]
    keep = np.flatnonzero(e_a <= epsilon)  # e_b >= 0, and fl(x + y) >= x for y >= 0
    ea, n = e_a[keep], e_bs.size
    idx = np.searchsorted(e_bs, epsilon - ea, side="right")
    while True:  # move the boundary until exactly the e_b with fl(e_a + e_b) <= eps count
        up = (idx < n) & (ea + e_bs[np.minimum(idx, n - 1)] <= epsilon)
        down = (idx > 0) & (ea + e_bs[np.maximum(idx - 1, 0)] > epsilon)
        if not (up.any() or down.any()):
            break
        idx[up] = np.searchsorted(e_bs, e_bs[idx[up]], side="right")
        idx[down] = np.searchsorted(e_bs, e_bs[idx[down] - 1], side="left")
    nz = idx > 0
    block = _PairBlock(k_a[keep][nz], idx[nz].astype(np.int64), k_bs)
    return _block_set(space, epsilon, [(block.count, block)], lambda _b: block, "pairs")


def _closed_form(space: SearchSpace, epsilon: float) -> BlockMarkedSet | None:
    case = space.case
    term = case.cost.position_only
    if term is None:
        return None
    if len(case.arms) == 1:
        ctx = ArcCounter.build(case, epsilon)
        return None if ctx is None else _arc_count(space, ctx)
    if len(case.arms) == 2:
        a, b = (_arm_axes(arm) for arm in case.arms)
        if not a & b and (a | b) == set(case.grid.names):
            return _pair_count(space, epsilon, term.targets)
    return None


@dataclass(frozen=True)
class _SweepBlock:
    """One block of the sweep: count and, when at most ``keep``, the marked indices."""

    space: SearchSpace
    epsilon: float
    keep: int

    def marked(self, start: int, stop: int) -> np.ndarray:
        costs = self.space.cost_at(np.arange(start, stop, dtype=np.int64))
        return np.flatnonzero(costs <= self.epsilon).astype(np.int64) + start

    def __call__(self, start: int, stop: int):
        k = self.marked(start, stop)
        return int(k.size), (IndexBlock(k) if k.size <= self.keep else None)


def _price_sweep(space: SearchSpace) -> None:
    """Refuse evaluating the cost at every point beyond the time budget (timed on a sample)."""
    size, n = space.num_states, space.num_qubits
    if size > 1 << 22:
        index = np.linspace(0, size - 1, _SAMPLE).astype(np.int64)
        rate = budget.measured_rate(lambda: space.cost_at(index), _SAMPLE)
        _price(2 * size / rate, f"evaluating the cost on the {n}-qubit space (2**{n} points)")


def _sweep(space: SearchSpace, epsilon: float, chunk: int, executor) -> BlockMarkedSet:
    size = space.num_states
    _price_sweep(space)
    num_blocks = -(-size // chunk)
    task = _SweepBlock(space, epsilon, max(_CACHE_ENTRIES // num_blocks, 1 << 16))
    built = imap_blocks(task, size, block_size=chunk, executor=executor)

    def load(b: int) -> IndexBlock:
        return IndexBlock(task.marked(b * chunk, min((b + 1) * chunk, size)))

    return _block_set(space, epsilon, built, load, "sweep")


def marked_set(
    cost, epsilon, *, case=None, grid=None, chunk_size=1 << 22, structured=True, executor=None
) -> MarkedSet:
    """Apply the threshold oracle ``cost <= epsilon`` (cost units) to a whole grid.

    ``cost``: as for :func:`grover`. A case's position term (or its ``structured_count(space,
    epsilon, *, executor)``) counts in closed form unless ``structured=False``, other costs in
    chunks of ``chunk_size`` on ``executor``; counts beyond the time budget are refused.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.two_dof(3, tolerance=0.05)
    >>> marked_set(case, case.epsilon), int((case.cost.diagonal() <= case.epsilon).sum())
    (BlockMarkedSet(m=4 of M=4096, epsilon=0.0025, method='arc'), 4)
    """
    eps = check_epsilon(epsilon)
    structured = boolean(structured, "structured")
    chunk_size = integer(chunk_size, "chunk_size", low=1)
    pool = check_executor(executor)
    space, given = resolve(cost, case, grid, eps)
    return given or _mark(space, eps, structured, chunk_size, pool)


def _mark(space, eps, structured=True, chunk_size=1 << 22, executor=None) -> MarkedSet:
    if space.vector is not None:
        return ArrayMarkedSet(space, eps, space.vector <= eps)
    if structured and space.case is not None and space.cost is space.case.cost:
        counter = getattr(space.case, "structured_count", None)
        found = counter(space, eps, executor=executor) if counter else _closed_form(space, eps)
        if found is not None:
            return found
    return _sweep(space, eps, chunk_size, executor)


def _fejer(d: np.ndarray, P: int) -> np.ndarray:
    s = np.sin(np.pi * d)
    small = np.abs(s) < 1e-12
    return np.where(small, 1.0, (np.sin(np.pi * P * d) / (P * np.where(small, 1.0, s))) ** 2)


def phase_rows(omega: np.ndarray, P: int) -> np.ndarray:
    """Rows ``(n, P)`` of ``Pr(y) = (F(omega - y/P) + F(-omega - y/P)) / 2``, Fejer kernel ``F``."""
    y = np.arange(P)[None, :] / P
    omega = np.asarray(omega, dtype=float)[:, None]
    p = 0.5 * (_fejer(omega - y, P) + _fejer(-omega - y, P))
    return p / p.sum(axis=1, keepdims=True)


def _t(t) -> int:
    return integer(t, "evaluation_qubits", low=1, high=16)


def qpe_distribution(good_probability: float, evaluation_qubits: int) -> np.ndarray:
    """Exact distribution of the measured ``y``, shape ``(2**t,)``.

    Examples
    --------
    >>> qpe_distribution(0.5, 3).round(3).tolist()  # theta = pi/4: y = 2 or 6 of 8, exactly
    [0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5, 0.0]
    """
    a = real(good_probability, "good_probability", low=0.0, high=1.0)
    return phase_rows(np.array([math.asin(math.sqrt(a)) / math.pi]), 1 << _t(evaluation_qubits))[0]


def amplitude_error_bound(good_probability: float, evaluation_qubits: int) -> float:
    """BHMT Theorem 12: ``|a_est - a| <= 2 pi sqrt(a(1-a)) / P + pi^2 / P^2`` w.p. ``>= 8/pi^2``.

    Examples
    --------
    >>> round(amplitude_error_bound(1 / 16, 4), 4), round(amplitude_error_bound(1 / 16, 8), 4)
    (0.1336, 0.0061)
    """
    a = real(good_probability, "good_probability", low=0.0, high=1.0)
    P = 1 << _t(evaluation_qubits)
    return 2 * math.pi * math.sqrt(a * (1 - a)) / P + (math.pi / P) ** 2


def amplitude_estimation_circuit(mask, evaluation_qubits: int, state_preparation=None):
    """Phase estimation of ``Q`` after ``A``: ``t`` qubits ``eval`` (0 most significant), ``N``."""
    from qiskit import QuantumCircuit, QuantumRegister
    from qiskit.circuit.library import grover_operator, phase_estimation

    mask = _check_mask(mask)
    n, t = mask.size.bit_length() - 1, _t(evaluation_qubits)
    prep = _check_preparation(state_preparation, n)
    a_circuit = None if prep.uniform_start else prep.circuit()
    q = grover_operator(_phase_oracle(mask, "marked"), state_preparation=a_circuit)
    st = QuantumRegister(n, "q")
    qc = QuantumCircuit(QuantumRegister(t, "eval"), st, name="amplitude_estimation")
    qc.h(st) if a_circuit is None else qc.compose(a_circuit, st, inplace=True)
    return qc.compose(phase_estimation(t, q), qc.qubits)


@dataclass(frozen=True)
class AmplitudeEstimate:
    """Quantum counting: ``a_est = sin^2(pi y / 2**t)``, ``distribution`` of ``y`` ``(2**t,)``."""

    good_probability: float
    estimate: float
    num_qubits: int
    marked_count: int
    count_estimate: float
    outcome: int
    evaluation_qubits: int
    shots: int
    error_bound: float
    oracle_queries: int
    counts: dict[int, int]
    distribution: np.ndarray = field(repr=False, compare=False)

    @property
    def within_bound(self) -> bool:
        """Whether ``|a_est - a| <= error_bound``."""
        return abs(self.estimate - self.good_probability) <= self.error_bound

    @property
    def count_error_bound(self) -> float:
        """The bound on ``|m_est - m|``: ``M`` times ``error_bound``."""
        return self.error_bound * (1 << self.num_qubits)


def estimate_count(
    cost,
    epsilon=None,
    *,
    evaluation_qubits: int = 8,
    shots: int = 1,
    seed=None,
    state_preparation=None,
    case=None,
    grid=None,
) -> AmplitudeEstimate:
    """Estimate ``a`` (and ``m = M a``) by amplitude estimation, from the most frequent outcome.

    Arguments as for :func:`qkinlib.search.grover` (no ``epsilon`` for a MarkedSet);
    ``evaluation_qubits``: ``t`` in ``[1, 16]``; ``y`` is drawn from its exact law.

    Examples
    --------
    >>> e = estimate_count(np.arange(16.0), 3.5, evaluation_qubits=6, seed=0)  # 4 marked
    >>> e.marked_count, round(e.count_estimate, 1), e.oracle_queries, e.within_bound
    (4, 4.2, 63, True)
    """
    t = _t(evaluation_qubits)
    shots, rng = integer(shots, "shots", low=1, high=MAX_SHOTS), generator(seed)
    if epsilon is None and not isinstance(cost, MarkedSet):
        raise ValueError("epsilon is required unless cost is a MarkedSet")
    eps = cost.epsilon if epsilon is None else check_epsilon(epsilon)
    space, given = resolve(cost, case, grid, eps)
    prep = _check_preparation(state_preparation, space.num_qubits)
    marked = given or _mark(space, eps)
    a = prep.good_probability(marked)
    p = qpe_distribution(a, t)
    if shots <= SHOT_CHUNK:
        ys = np.minimum(np.searchsorted(np.cumsum(p), rng.random(shots), side="right"), p.size - 1)
        ks, cs = np.unique(ys, return_counts=True)
    else:
        ks, cs = _multinomial(np.arange(p.size), p, shots, rng)
    counts = {int(k): int(c) for k, c in zip(ks, cs)}
    y = min(counts, key=lambda k: (-counts[k], k))
    estimate = math.sin(math.pi * y / (1 << t)) ** 2
    return AmplitudeEstimate(
        float(a),
        float(estimate),
        space.num_qubits,
        marked.count,
        marked.num_states * estimate,
        int(y),
        t,
        shots,
        amplitude_error_bound(a, t),
        shots * ((1 << t) - 1),
        counts,
        p,
    )
