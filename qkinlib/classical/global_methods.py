"""Global answers: the exhaustive grid sweep, closed-form IK and a convex (SOCP) relaxation.

The relaxation replaces ``||v_kj|| = l_kj`` by ``||v_kj|| <= hi_kj`` for free link
vectors ``v_kj`` and can be refined by the penalty convex-concave procedure (Lipp and
Boyd 2016) on the linearized ``||v_kj|| >= lo_kj``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from .. import budget
from ..cases import Case
from ..encoding import Grid
from ..kinematics import two_link_ik
from ..report import timed
from ..sweep import check_executor, imap_blocks
from ..validation import choice, finite_result, instance, integer, real
from .box import ClassicalResult, _check_common, _finish, _length_bounds, box

_SECONDS_PER_POINT = 1e-6  # one grid point of a sweep (s), on the slow side, for the budget
ELBOWS = ("down", "up")  # the rows of two_link_ik's solutions, in its order
SOLVER = "CLARABEL"
_TINY = 1e-9  # m: a relaxed link shorter than this has no direction of its own
ZIGZAG = 0.5  # rad: turn of alternate links before the first refinement round


@dataclass(frozen=True)
class ExhaustiveEstimate:
    """A full sweep: ``evaluations`` (= M) and ``seconds`` at the measured ``rate`` (points/s)."""

    evaluations: int
    rate: float
    seconds: float


def exhaustive_estimate(
    case: Case, *, sample: int = 1 << 18, objective: Callable | None = None
) -> ExhaustiveEstimate:
    """Time the cost on ``sample`` grid points spread over the grid, extrapolate to all M.

    Examples
    --------
    >>> from qkinlib import cases
    >>> est = exhaustive_estimate(cases.one_dof(4), sample=64)
    >>> est.evaluations, est.seconds > 0
    (256, True)
    """
    case, _, objective = _check_common(case, None, objective)
    sample = integer(sample, "sample", low=1, high=1 << 24)
    m = case.grid.size
    index = np.linspace(0, m - 1, min(sample, m)).astype(np.int64)
    raw, seconds = timed(lambda: objective(case.grid.decode(index)))
    if finite_result(raw, "the objective").shape != index.shape:
        raise ValueError(f"objective must return shape ({index.size},), got {np.shape(raw)}")
    rate = index.size / max(seconds, 1e-9)
    return ExhaustiveEstimate(m, rate, m / rate)


@dataclass(frozen=True)
class _Block:
    """One block of the sweep: ``(lowest cost, its index, marked count)``, first minimum."""

    grid: Grid
    objective: Callable
    threshold: float

    def __call__(self, start: int, stop: int) -> tuple[float, int, int]:
        index = np.arange(start, stop, dtype=np.int64)
        c = finite_result(self.objective(self.grid.decode(index)), "the objective")
        if c.shape != index.shape:
            raise ValueError(f"objective must return shape ({index.size},), got {c.shape}")
        i = int(np.argmin(c))
        return float(c[i]), start + i, int(np.count_nonzero(c <= self.threshold))


def exhaustive(
    case: Case,
    *,
    chunk_size: int = 1 << 20,
    tolerance: float | None = None,
    objective: Callable | None = None,
    executor: Executor | None = None,
) -> ClassicalResult:
    """Evaluate the case's cost at every grid point; ``values`` is the grid minimum.

    ``grid_index`` is its flat index (first on ties), ``marked`` the points with cost
    ``<= tolerance**2`` (m^2), ``evaluations`` is M. Blocks of ``chunk_size`` points run
    on ``executor`` (``None``: here); a sweep over the time budget is refused.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = exhaustive(cases.one_dof(4))
    >>> r.evaluations, r.marked
    (256, 0)
    """
    case, tol, objective = _check_common(case, tolerance, objective)
    chunk_size = integer(chunk_size, "chunk_size", low=1, high=1 << 26)
    pool = check_executor(executor)
    grid = case.grid
    budget.require_time(
        grid.size * _SECONDS_PER_POINT, f"exhaustive search over M = 2**{grid.num_qubits} points"
    )
    best_cost, best_index, marked = math.inf, 0, 0
    t0 = time.perf_counter()
    block, desc = _Block(grid, objective, tol**2), f"exhaustive {case.name}"
    for cost, index, count in imap_blocks(
        block, grid.size, block_size=chunk_size, executor=pool, desc=desc
    ):
        if cost < best_cost:  # strict: the first minimum over the grid
            best_cost, best_index = cost, index
        marked += count
    extra = {"grid_index": int(best_index), "marked": marked}
    return _finish(
        "exhaustive", case, box(case), grid.decode(best_index), tol, grid.size, t0, **extra
    )


def closed_form(
    case: Case,
    *,
    lengths: Mapping[str, float] | None = None,
    elbow: str = "down",
    tolerance: float | None = None,
    bounds: Mapping | None = None,
) -> ClassicalResult:
    """Analytic IK of every arm of ``case`` (1R directly, 2R by the law of cosines).

    ``lengths`` fixes variable link lengths (``{axis name: m}``); otherwise a 1R link gets
    ``|t - base|`` and 2R links ``r / sqrt(2)`` (a right-angle elbow), within their bounds.
    ``elbow`` picks the 2R branch; angle ``bounds`` are not applied; no cost is evaluated.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = closed_form(cases.one_dof(2))
    >>> r.values.round(4), r.success, r.evaluations
    (array([1.    , 1.0472]), True, 0)
    """
    case, tol, _ = _check_common(case, tolerance)
    elbow = choice(elbow, "elbow", ELBOWS)
    lengths = dict(instance({} if lengths is None else lengths, "lengths", Mapping, "mapping"))
    variable = sorted({x for arm in case.arms for x in arm.lengths if isinstance(x, str)})
    for name in lengths:
        choice(name, "lengths", variable)
    if any(len(arm.angles) > 2 for arm in case.arms):
        raise ValueError(
            f"closed form applies to arms of 1 or 2 joints; {case.name!r} has more "
            "(use bfgs, nelder_mead, pso or convex_relaxation)"
        )
    space = box(case, bounds)
    t0 = time.perf_counter()
    values = space.low.copy()
    for arm, target in zip(case.arms, case.targets):
        d = np.asarray(target, dtype=float) - arm.base
        lo, hi = _length_bounds(case, space, arm)
        r = float(np.hypot(*d)) / (np.sqrt(2.0) if len(arm.angles) == 2 else 1.0)
        l = np.clip(r, lo, hi)
        for j, x in enumerate(arm.lengths):
            if x in lengths:
                l[j] = real(lengths[x], f"lengths[{x!r}]", low=lo[j], high=hi[j], unit="m")
        if len(arm.angles) == 1:
            q = [np.arctan2(d[1], d[0])]
        else:
            ik = two_link_ik(d, l[0], l[1])
            if not ik.reachable:  # the closest point lies on the workspace boundary
                ik = two_link_ik(ik.closest_point, l[0], l[1], tol=1e-9)
            q = ik.solutions[min(ELBOWS.index(elbow), len(ik.solutions) - 1)]
        for name, angle in zip(arm.angles, q):
            values[case.grid.column(name)] = angle
        for x, length in zip(arm.lengths, l):
            if isinstance(x, str):
                values[case.grid.column(x)] = length
    return _finish("closed-form", case, space, values, tol, 0, t0)


def _directions(vectors: np.ndarray, d: np.ndarray, zigzag: float = 0.0) -> np.ndarray:
    """Unit link directions ``(joints, 2)``; a near-zero link keeps the previous one's.

    ``zigzag`` (rad) turns links alternately left and right, off the all-parallel
    stationary point the relaxation tends to return.
    """
    previous = d / np.linalg.norm(d) if np.linalg.norm(d) > _TINY else np.array([1.0, 0.0])
    out = np.empty_like(vectors)
    for j, vec in enumerate(vectors):
        n = np.linalg.norm(vec)
        previous = vec / n if n > _TINY else previous
        c, s = np.cos(zigzag * (-1) ** j), np.sin(zigzag * (-1) ** j)
        out[j] = [c * previous[0] - s * previous[1], s * previous[0] + c * previous[1]]
    return out


def _solve(problem: cp.Problem, case: Case) -> None:
    problem.solve(solver=SOLVER)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise RuntimeError(
            f"the convex relaxation of {case.name!r} did not solve: cvxpy status {problem.status!r}"
        )


def convex_relaxation(
    case: Case, *, refine: int = 0, tolerance: float | None = None, bounds: Mapping | None = None
) -> ClassicalResult:
    """Solve the SOCP relaxation, refine it ``refine`` rounds, project to joints, verify.

    Each link keeps the direction of ``v_kj`` with an admissible length; ``relaxation_gap``
    (m) is the largest shortfall ``lo_kj - ||v_kj||`` (0: the projection is exact). Tight
    at full reach; inside the workspace about 20 rounds make it a solver. Length
    ``bounds`` narrow the norm constraints; no cost is evaluated.

    Examples
    --------
    >>> from qkinlib import cases
    >>> r = convex_relaxation(cases.two_dof(3))
    >>> r.success, r.relaxation_gap, r.evaluations
    (True, 0.0, 0)
    """
    case, tol, _ = _check_common(case, tolerance)
    refine = integer(refine, "refine", low=0, high=1000)
    space = box(case, bounds)
    t0 = time.perf_counter()
    arms, residuals, constraints = [], [], []  # arms: (vectors, offset d, lo, hi, u, slacks)
    for arm, target in zip(case.arms, case.targets):
        lo, hi = _length_bounds(case, space, arm)
        n = len(arm.angles)
        v, u, s = cp.Variable((n, 2)), cp.Parameter((n, 2)), cp.Variable(n, nonneg=True)
        d = np.asarray(target, dtype=float) - np.asarray(arm.base, dtype=float)
        constraints.append(cp.norm(v, 2, axis=1) <= hi)
        residuals.append(cp.norm(cp.sum(v, axis=0) - d, 2))
        arms.append((v, d, lo, hi, u, s))
    _solve(cp.Problem(cp.Minimize(cp.sum(cp.hstack(residuals))), constraints), case)
    rounds = 0
    shortfall = max(float(np.max(lo - np.linalg.norm(v.value, axis=1))) for v, _, lo, *_ in arms)
    if refine and shortfall > _TINY:  # an exact relaxation needs no refinement
        linearized = [cp.sum(cp.multiply(u, v), axis=1) >= lo - s for v, _, lo, _, u, s in arms]
        slack = cp.sum(cp.hstack([s for *_, s in arms]))
        penalty = cp.Problem(
            cp.Minimize(cp.sum(cp.hstack(residuals)) + slack), constraints + linearized
        )
        bound = np.inf
        for rounds in range(1, refine + 1):
            zigzag = ZIGZAG if rounds == 1 else 0.0
            for v, d, *_, u, _s in arms:
                u.value = _directions(np.asarray(v.value, dtype=float), d, zigzag=zigzag)
            _solve(penalty, case)
            if penalty.value > bound - 1e-12 or penalty.value < 1e-12:  # stationary, or exact
                break
            bound = penalty.value
    values, gap = space.low.copy(), 0.0
    for arm, (v, d, lo, hi, _u, _s) in zip(case.arms, arms):
        vectors = np.asarray(v.value, dtype=float)
        norms = np.linalg.norm(vectors, axis=1)
        gap = max(gap, float(np.max(np.maximum(lo - norms, 0.0))))
        u = _directions(vectors, d)
        phi = np.unwrap(np.arctan2(u[:, 1], u[:, 0]))
        for name, angle in zip(arm.angles, np.diff(phi, prepend=0.0)):
            values[case.grid.column(name)] = angle
        for x, n, a, b in zip(arm.lengths, norms, lo, hi):
            if isinstance(x, str):
                values[case.grid.column(x)] = np.clip(n, a, b)
    return _finish("convex-relaxation", case, space, values, tol, 0, t0, relaxation_gap=gap)
