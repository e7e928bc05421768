"""Exact marked-set count of a spatial pose case by splitting the chain in two tables.

Split after joint ``s``: ``T(q) = T_a T_b``; with ``u_a = 2 R_a^T (p_a - p_t)``,
``A_a = R_t^T R_a``: ``||R_a p_b + p_a - p_t||^2 = ||p_a - p_t||^2 + ||p_b||^2 + u_a . p_b`` and
``tr(R_t^T R_a R_b) = sum_ij (A_a)_ij (R_b)_ji``, so the position errors of a block of (head,
tail) pairs are one matrix product, the survivors' traces row-wise dot products; tables sorted
by radius keep each block to the tail rows within reach. Pairs within ``delta`` (``1e-9`` of the
squared reach) of ``epsilon`` are decided by ``case.cost.at(k) <= epsilon``, bit for bit what a
sweep evaluates: the count equals a brute-force sweep to the last state, ties included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..budget import require_memory
from ..cost import OrientationTerm, PositionTerm
from ..search.oracle import _CACHE_ENTRIES, BlockMarkedSet, IndexBlock
from ..sweep import imap_blocks
from .chain import _geodesic

_PAIRS_PER_BLOCK = 1 << 16  # pair entries per product block (512 KiB of float64: in cache)
_REL_MARGIN = 1e-9  # margin relative to the squared scale of the arm (m^2) and the weights
_TABLE_BYTES_PER_ROW = 8 * 64  # sorted tables plus the temporaries that build them
_SAFE_ANGLE = 3.0  # rad: beyond it the geodesic of the bilinear trace is not trusted
_UNSAFE_MARGIN = 1e-5  # rad^2: margin on d_R^2 beyond _SAFE_ANGLE


def _split_joint(qubits) -> int:
    """Joints in the head: the split that balances the two tables' qubits."""
    q = np.asarray(qubits)
    before = np.cumsum(q)[:-1]
    return int(np.argmin(np.abs(before - (q.sum() - before)))) + 1


def _pose_weights(case):
    """``(position term, orientation weight)``, or ``None`` unless those two are all."""
    active = [t for t in case.cost.terms if t.weight != 0.0]
    pos = [t for t in active if isinstance(t, PositionTerm)]
    rot = [t for t in active if isinstance(t, OrientationTerm)]
    only = len(pos) == 1 and len(rot) <= 1 and len(pos) + len(rot) == len(active)
    if not only or pos[0].weight <= 0.0 or pos[0].targets.shape != (1, 3):
        return None
    return pos[0], rot[0].weight if rot else 0.0


@dataclass
class _SplitTables:
    """Head and tail tables of a case, sorted by radius; built lazily, never pickled."""

    case: object
    split: int
    target: np.ndarray  # the position term's target (m), shape (3,)
    head_bits: int = 0
    arrays: dict = field(default_factory=dict)

    def __getstate__(self):
        return {**self.__dict__, "arrays": {}}

    def build(self) -> dict:
        """The sorted tables (computed on first use in each process)."""
        if self.arrays:
            return self.arrays
        case, s, t = self.case, self.split, self.target
        grid, Rt = case.grid, case.target_pose[:3, :3]
        head, tail = case.chain._split(s)
        self.head_bits = sum(a.qubits for a in grid.axes[:s])
        ka = np.arange(1 << self.head_bits, dtype=np.int64)
        kb = np.arange(grid.size >> self.head_bits, dtype=np.int64)
        Fa, _ = head._frames(grid.decode(ka)[:, :s])
        Fb, _ = tail._frames(grid.decode(kb << self.head_bits)[:, s:])
        Ra, pa, Rb, pb = Fa[:, :3], Fa[:, 3] - t[:, None], Fb[:, :3], Fb[:, 3]
        ca = np.sum(pa**2, axis=0)
        ua = 2.0 * np.einsum("ijn,in->jn", Ra, pa)
        A = np.einsum("ki,kjn->ijn", Rt, Ra).reshape(9, -1)
        B = np.transpose(Rb, (1, 0, 2)).reshape(9, -1)  # (R_b)_ji at position (i, j)
        ra, rb = np.sqrt(ca), np.sqrt(np.sum(pb**2, axis=0))
        oa, ob = np.argsort(ra, kind="stable"), np.argsort(rb, kind="stable")
        X = np.column_stack([ua.T, ca, np.ones_like(ca)])[oa]
        Y = np.ascontiguousarray(np.column_stack([pb.T, np.ones_like(rb), rb**2])[ob].T)
        A, B = np.ascontiguousarray(A.T[oa]), np.ascontiguousarray(B[:, ob])
        arrays = dict(ka=ka[oa], kb=kb[ob], ra=ra[oa], rb=rb[ob], X=X, Y=Y, A=A, B=B)
        self.arrays = {**arrays, "scale": float(ra.max() + rb.max()) ** 2 + 1.0}
        return self.arrays


@dataclass
class _SplitBlocks:
    """Marked states of blocks of head rows: ``(start, stop)`` of blocks -> list of results."""

    tables: _SplitTables
    epsilon: float
    weights: tuple[float, float]
    rows: int
    keep: int

    def block(self, b: int) -> np.ndarray:
        """Ascending flat indices of the marked states in block ``b`` of head rows."""
        T = self.tables.build()
        w_p, w_o = self.weights
        delta = _REL_MARGIN * T["scale"] * (w_p + w_o + 1.0)
        pos_max = (self.epsilon + delta) / w_p
        lo, hi = b * self.rows, min((b + 1) * self.rows, T["ra"].size)
        reach = math.sqrt(max(pos_max, 0.0)) + 1e-7
        j0 = np.searchsorted(T["rb"], T["ra"][lo] - reach, side="left")
        j1 = np.searchsorted(T["rb"], T["ra"][hi - 1] + reach, side="right")
        if j1 <= j0:
            return np.empty(0, dtype=np.int64)
        pos = T["X"][lo:hi] @ T["Y"][:, j0:j1]
        hit = pos <= pos_max
        if not np.count_nonzero(hit):
            return np.empty(0, dtype=np.int64)
        li, lj = np.nonzero(hit)
        approx = w_p * pos[li, lj]
        ii, jj = li + lo, lj + j0
        safe = np.ones(ii.size, dtype=bool)
        if w_o > 0.0:
            if 9 * ii.size > pos.size:  # dense survivors: one more product beats gathering
                trace = (T["A"][lo:hi] @ T["B"][:, j0:j1])[li, lj]
            else:
                trace = np.sum(T["A"][ii] * T["B"][:, jj].T, axis=1)
            angle = _geodesic(trace)
            approx = approx + w_o * angle**2
            safe = angle < _SAFE_ANGLE  # d(d_R^2)/d(trace) is bounded below it
        near = np.abs(approx - self.epsilon) <= delta
        sure = (approx <= self.epsilon) & safe & ~near
        # Near rotation error pi the geodesic of a rounded trace can be off by ~1e-7 rad^2.
        margin = np.where(safe, delta, delta + _UNSAFE_MARGIN * w_o)
        check = (approx <= self.epsilon + margin) & ~sure
        k = T["ka"][ii] | (T["kb"][jj] << self.tables.head_bits)
        kc = k[check]
        decided = kc[self.tables.case.cost.at(kc) <= self.epsilon] if kc.size else kc
        return np.sort(np.concatenate([k[sure], decided]))

    def __call__(self, start: int, stop: int) -> list[tuple[int, np.ndarray | None]]:
        found = [self.block(b) for b in range(start, stop)]
        return [(int(k.size), k if k.size <= self.keep else None) for k in found]


def _split_count(space, epsilon: float, *, executor=None):
    """The marked set of ``space.case`` (a SpatialCase), ``BlockMarkedSet`` ``method="split"``.

    ``None`` when the active terms are not one ``PositionTerm`` and at most one
    ``OrientationTerm``, or the chain has one joint; ``executor`` as in
    :func:`qkinlib.sweep.map_blocks`; ``ValueError`` when the tables exceed the memory.
    """
    case = space.case
    found = _pose_weights(case)
    if found is None or case.chain.n < 2:
        return None
    position, w_o = found
    s = _split_joint([a.qubits for a in case.grid.axes])
    bits = sum(a.qubits for a in case.grid.axes[:s])
    rows = (1 << bits) + (case.grid.size >> bits)
    require_memory(rows * _TABLE_BYTES_PER_ROW, f"the split-chain tables of {case.grid!r}")
    tables = _SplitTables(case, s, np.asarray(position.targets[0], dtype=float))
    T = tables.build()
    rows = max(1, _PAIRS_PER_BLOCK // T["rb"].size)
    num_blocks = -(-T["ra"].size // rows)
    keep = max(_CACHE_ENTRIES // num_blocks, 1 << 16)
    task = _SplitBlocks(tables, float(epsilon), (position.weight, w_o), rows, keep)
    counts = np.zeros(num_blocks, dtype=np.int64)
    cache: dict[int, IndexBlock] = {}
    stored, b = 0, 0
    per_task = max(1, num_blocks // 64)
    for chunk in imap_blocks(task, num_blocks, block_size=per_task, executor=executor):
        for count, marked in chunk:
            counts[b] = count
            if count and marked is not None and stored + count <= _CACHE_ENTRIES:
                cache[b], stored = IndexBlock(marked), stored + count
            b += 1
    return BlockMarkedSet(
        space, float(epsilon), counts, lambda i: IndexBlock(task.block(i)), "split", cache
    )
