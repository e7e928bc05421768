"""Grover-seeded hybrid inverse kinematics, its peers, and their comparison.

Every method has at most ``max_starts`` local solves per target and one acceptance test (pose
errors within ``tolerance`` m and ``orientation_tolerance`` rad, joints within limits). Starts:
coarse-grid marked states found by BBHT (tolerances widened by ``Seeding.escalation`` when its
budget runs out), uniform random ones, or ``ikine_LM``'s own restarts (``violations`` ``nan``).
Refiners: bounded scipy ``least_squares`` on ``[p - p_t; log(R R_t^T)]`` or one ``ikine_LM``
search. ``simulation_time``: the classical count that simulating Grover needs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..budget import require_memory
from ..kinematics import so3_geodesic
from ..search import bbht, marked_set
from ..validation import array, choice, frozen, generator, instance, integer, real
from .case import spatial_case
from .chain import SpatialChain, _check_pose

_METHODS = ("grover + toolbox", "random + toolbox", "toolbox", "grover + scipy", "random + scipy")
_INSIDE = 1e-9  # rad or m: scipy starts are moved this far inside the limits


@dataclass(frozen=True)
class Seeding:
    """How Grover seeds: grid, coarse tolerances (m, rad), escalation, BBHT budget.

    ``qubits`` per joint; ``escalation`` scales both tolerances level by level; BBHT
    gets ``budget_factor * sqrt(M)`` iterations per start.
    """

    qubits: int = 4
    tolerance: float = 0.12
    orientation_tolerance: float = 0.5
    escalation: tuple[float, ...] = (1.0, 1.5, 2.25)
    budget_factor: float = 4.5

    def __post_init__(self) -> None:
        integer(self.qubits, "qubits", low=1, high=10)
        real(self.tolerance, "tolerance", low=0.0, low_open=True, unit="m")
        real(self.orientation_tolerance, "orientation_tolerance", low=0.0, low_open=True)
        real(self.budget_factor, "budget_factor", low=0.0, low_open=True)
        array(self.escalation, "escalation", ndim=1, min_size=1, low=0.0, low_open=True)


@dataclass(frozen=True)
class SolveRecord:
    """One method on one target: ``q (n,)`` (rad or m), the best local solve, and its bill.

    ``solved`` within tolerance and limits; ``violations``: starts that reached the pose outside
    the limits; ``evaluations``, ``jacobians``: of the local solves; ``oracle_queries``: Grover
    iterations; ``checks``: measured candidates checked; errors in m and rad, times in s;
    ``marked``, ``coarse_tolerance`` (m), ``escalations``: Grover's last coarse level.
    """

    method: str
    solved: bool
    q: np.ndarray
    violations: float
    evaluations: int
    jacobians: int
    oracle_queries: int
    starts: int
    position_error: float
    orientation_error: float
    wall_time: float
    simulation_time: float = 0.0
    checks: int = 0
    marked: int | None = None
    coarse_tolerance: float | None = None
    escalations: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q", frozen(self.q))


@dataclass(frozen=True)
class _Refinement:
    q: np.ndarray
    position_error: float
    orientation_error: float
    solved: bool
    violation: bool  # reached the pose outside the joint limits
    evaluations: int
    jacobians: int


def _refinement(chain, Tt, q, tol, evaluations: int, jacobians: int) -> _Refinement:
    T = chain.fkine(q)
    e_p = float(np.linalg.norm(T[:3, 3] - Tt[:3, 3]))
    e_r = float(so3_geodesic(Tt[:3, :3], T[:3, :3]))
    reached, ok = e_p <= tol[0] and e_r <= tol[1], bool(chain.within_limits(q))
    return _Refinement(q, e_p, e_r, reached and ok, reached and not ok, evaluations, jacobians)


_LSQ = dict(method="trf", x_scale="jac", ftol=1e-12, xtol=1e-12, gtol=1e-12)


def _refine_scipy(chain: SpatialChain, Tt, q0, tol, max_evaluations: int = 100) -> _Refinement:
    lo, hi = chain.qlim
    count = {"f": 0, "j": 0}

    def residual(q):
        count["f"] += 1
        T = chain.fkine(q)
        rot = Rotation.from_matrix(T[:3, :3] @ Tt[:3, :3].T).as_rotvec()
        return np.concatenate([T[:3, 3] - Tt[:3, 3], rot])

    def jacobian(q):
        count["j"] += 1
        return chain.jacob0(q)

    q0 = np.clip(q0, lo + _INSIDE, hi - _INSIDE)
    fit = least_squares(
        residual, q0, jac=jacobian, bounds=(lo, hi), max_nfev=max_evaluations, **_LSQ
    )
    return _refinement(chain, Tt, fit.x, tol, count["f"], count["j"])


def _refine_toolbox(robot, chain, Tt, q0, tol, ilimit: int = 30) -> _Refinement:
    """One ``ikine_LM`` search, limits not enforced; two poses and one Jacobian per iteration."""
    sol = robot.ikine_LM(Tt, q0=q0, ilimit=ilimit, slimit=1, tol=1e-10, joint_limits=False)
    q, searches, iterations = np.asarray(sol.q, dtype=float), int(sol.searches), int(sol.iterations)
    return _refinement(chain, Tt, q, tol, searches + 2 * iterations, iterations)


def _refiner(name: str, robot, chain: SpatialChain, tol):
    if name == "scipy":
        return lambda Tt, q0: _refine_scipy(chain, Tt, q0, tol)
    return lambda Tt, q0: _refine_toolbox(robot, chain, Tt, q0, tol)


def _check(chain, robot, refiners, seeding, max_starts, tolerance, orientation_tolerance):
    """The arguments both public functions share, checked: ``(tol, seeding, max_starts)``."""
    instance(chain, "chain", SpatialChain)
    if "toolbox" in refiners and not callable(getattr(robot, "ikine_LM", None)):
        what = type(robot).__name__
        raise TypeError(f"robot must be a Robotics Toolbox model (for ikine_LM), got {what}")
    seeding = Seeding() if seeding is None else instance(seeding, "seeding", Seeding)
    position = real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")
    rotation = real(orientation_tolerance, "orientation_tolerance", low=0.0, low_open=True)
    return (position, rotation), seeding, integer(max_starts, "max_starts", low=1)


class _Bill:
    """Running totals of one solve; the best refinement is solved first, then closest."""

    def __init__(self, n: int):
        self.evaluations = self.jacobians = self.queries = self.starts = self.checks = 0
        self.violations, self.wall = 0, 0.0
        self.best = _Refinement(np.full(n, np.nan), math.inf, math.inf, False, False, 0, 0)

    def add(self, r: _Refinement) -> bool:
        self.evaluations += r.evaluations
        self.jacobians += r.jacobians
        self.starts += 1
        self.violations += int(r.violation)
        b = self.best
        if self.starts == 1 or (r.solved, -r.position_error) > (b.solved, -b.position_error):
            self.best = r
        return r.solved

    def record(self, method: str, **extra) -> SolveRecord:
        b = self.best
        fields = (bool(b.solved), b.q, float(self.violations), self.evaluations, self.jacobians)
        fields += (self.queries, self.starts, b.position_error, b.orientation_error, self.wall)
        return SolveRecord(method, *fields, checks=self.checks, **extra)


def _random_seeded(chain, Tt, refine, refiner: str, max_starts: int, rng) -> SolveRecord:
    bill = _Bill(chain.n)
    t0 = time.perf_counter()
    for _ in range(max_starts):
        if bill.add(refine(Tt, chain._random(rng, 1)[0])):
            break
    bill.wall = time.perf_counter() - t0
    return bill.record(f"random + {refiner}")


def _toolbox_restarts(robot, chain, Tt, max_starts: int, tol, rng) -> SolveRecord:
    t0 = time.perf_counter()
    seed = int(rng.integers(0, 2**31 - 1))
    sol = robot.ikine_LM(Tt, ilimit=30, slimit=max_starts, tol=1e-10, seed=seed)
    bill, searches, iterations = _Bill(chain.n), int(sol.searches), int(sol.iterations)
    bill.wall = time.perf_counter() - t0
    q = np.asarray(sol.q, dtype=float)
    bill.add(_refinement(chain, Tt, q, tol, searches + 2 * iterations, iterations))
    bill.starts, bill.violations = searches, math.nan
    return bill.record("toolbox ikine_LM restarts")


class _CoarseLevels:
    """One target's coarse ``(case, marked_set, seconds)`` per escalation level, made once."""

    def __init__(self, chain: SpatialChain, Tt, seeding: Seeding, executor=None):
        self.chain, self.target, self.seeding, self.executor = chain, Tt, seeding, executor
        self._made: dict[int, tuple] = {}

    def get(self, level: int):
        if level not in self._made:
            t0 = time.perf_counter()
            factor, s = self.seeding.escalation[level], self.seeding
            tols = dict(tolerance=s.tolerance * factor)
            tols["orientation_tolerance"] = s.orientation_tolerance * factor
            case = spatial_case(self.chain, self.target, s.qubits, **tols)
            marked = marked_set(case, case.epsilon, executor=self.executor)
            self._made[level] = (case, marked, time.perf_counter() - t0)
        return self._made[level]


def _grover_seeded(chain, Tt, refine, refiner: str, levels, max_starts: int, rng) -> SolveRecord:
    bill, simulation = _Bill(chain.n), 0.0
    for level in range(len(levels.seeding.escalation)):
        case, marked, seconds = levels.get(level)
        simulation += seconds
        budget = int(math.ceil(levels.seeding.budget_factor * math.sqrt(marked.num_states)))
        while bill.starts < max_starts:
            t0 = time.perf_counter()
            found = bbht(marked, case.epsilon, seed=rng, max_queries=budget)
            simulation += time.perf_counter() - t0
            bill.queries += found.oracle_queries
            bill.checks += found.classical_checks  # each measured candidate is checked
            if not found.found:
                break  # too little marked at this level: widen the tolerances
            t0 = time.perf_counter()
            solved = bill.add(refine(Tt, case.grid.decode(found.index)))
            bill.wall += time.perf_counter() - t0
            if solved:
                break
        if bill.starts >= max_starts or bill.best.solved:
            break
    grover = dict(marked=marked.count, coarse_tolerance=case.tolerance, escalations=level)
    return bill.record(f"grover + {refiner}", simulation_time=simulation, **grover)


def grover_seeded(
    chain: SpatialChain,
    target,
    *,
    robot=None,
    refiner: str = "toolbox",
    seeding: Seeding | None = None,
    max_starts: int = 10,
    tolerance: float = 1e-4,
    orientation_tolerance: float = 1e-3,
    seed=None,
    executor=None,
) -> SolveRecord:
    """Solve the pose ``target`` (4x4, m): Grover (BBHT) seeds on the coarse grid, refined.

    ``robot``: the Toolbox model (needed by ``refiner="toolbox"``, not ``"scipy"``);
    ``seeding``: the coarse grid (default :class:`Seeding`); ``tolerance`` (m),
    ``orientation_tolerance`` (rad): the acceptance test; ``executor`` counts the marked sets.

    Examples
    --------
    >>> from qkinlib.spatial import from_toolbox, toolbox_model
    >>> ur5 = toolbox_model("UR5")
    >>> chain = from_toolbox(ur5)
    >>> target = chain.fkine([0.1, -1.0, 1.2, 0.3, 0.8, 0.0])
    >>> r = grover_seeded(chain, target, robot=ur5, seed=1)
    >>> r.solved, r.oracle_queries > 0, bool(np.abs(chain.fkine(r.q) - target).max() < 1e-4)
    (True, True, True)
    """
    Tt = _check_pose(target, "target")
    choice(refiner, "refiner", ("scipy", "toolbox"))
    tol, seeding, max_starts = _check(
        chain, robot, (refiner,), seeding, max_starts, tolerance, orientation_tolerance
    )
    levels = _CoarseLevels(chain, Tt, seeding, executor)
    refine = _refiner(refiner, robot, chain, tol)
    return _grover_seeded(chain, Tt, refine, refiner, levels, max_starts, generator(seed))


_COLUMNS = (
    "arm|method|targets|success|limit violations / solve|FK evaluations / solve|Jacobians / solve"
    "|candidate checks / solve|oracle queries / solve|starts / solve|wall time / solve (ms)"
    "|simulation / solve (s)"
).split("|")


_MEANS = ("solved", "violations", "evaluations", "jacobians", "oracle_queries", "starts")
_MEANS += ("wall_time", "simulation_time", "checks")


@dataclass(frozen=True)
class MethodSummary:
    """Success rate and mean :class:`SolveRecord`; ``escalated``: share of widened seeds."""

    arm: str
    method: str
    targets: int
    success_rate: float
    violations: float
    evaluations: float
    jacobians: float
    oracle_queries: float
    starts: float
    wall_time: float
    simulation_time: float
    checks: float = 0.0
    escalated: float = 0.0

    def row(self) -> dict:
        """The summary as one row of a results table (times in ms and s)."""
        values = (self.arm, self.method, self.targets, self.success_rate, self.violations)
        values += (self.evaluations, self.jacobians, self.checks, self.oracle_queries, self.starts)
        return dict(zip(_COLUMNS, values + (1e3 * self.wall_time, self.simulation_time)))


@dataclass(frozen=True)
class Comparison:
    """Per-method records (one per target, in target order) and their summaries."""

    arm: str
    targets: np.ndarray
    records: dict[str, tuple[SolveRecord, ...]]
    summaries: tuple[MethodSummary, ...]

    def rows(self) -> list[dict]:
        """Summary rows for ``qkinlib.report.markdown_table``."""
        return [s.row() for s in self.summaries]


def compare_ik(
    robot,
    chain: SpatialChain,
    targets,
    *,
    methods=_METHODS,
    seeding: Seeding | None = None,
    max_starts: int = 10,
    tolerance: float = 1e-4,
    orientation_tolerance: float = 1e-3,
    seed=None,
    executor=None,
) -> Comparison:
    """Run ``methods`` on every target pose (``(k, 4, 4)``, m) and summarize them.

    ``robot`` is the Toolbox model, ``chain`` the same robot (``from_toolbox(robot)``);
    ``methods`` any of ``"grover + toolbox"``, ``"random + toolbox"``, ``"toolbox"``,
    ``"grover + scipy"``, ``"random + scipy"`` (default all, in this order); ``seeding``,
    ``max_starts``, the tolerances and ``executor`` as in :func:`grover_seeded`, the same for
    every method; ``seed`` spawns one stream per (target, method).

    Examples
    --------
    >>> from qkinlib.spatial import from_toolbox, random_reachable_poses, toolbox_model
    >>> ur5 = toolbox_model("UR5")
    >>> chain = from_toolbox(ur5)
    >>> poses, _ = random_reachable_poses(chain, 2, seed=0)
    >>> c = compare_ik(ur5, chain, poses, methods=("random + toolbox", "toolbox"), seed=1)
    >>> [s.targets for s in c.summaries]
    [2, 2]
    """
    poses = array(targets, "targets", shape=(None, 4, 4), unit="m")
    poses = np.array([_check_pose(p, f"targets[{i}]") for i, p in enumerate(poses)])
    methods = tuple(choice(m, "methods", _METHODS) for m in methods)
    refiners = {m.split(" + ")[-1] for m in methods}
    tol, seeding, max_starts = _check(
        chain, robot, refiners, seeding, max_starts, tolerance, orientation_tolerance
    )
    if "toolbox" in methods:  # ikine_LM holds its max_starts start configurations
        require_memory(8 * chain.n * max_starts, f"max_starts={max_starts} toolbox starts")
    streams = iter(generator(seed).spawn(len(poses) * len(methods)))
    records: dict[str, list[SolveRecord]] = {m: [] for m in methods}
    for Tt in poses:
        levels = _CoarseLevels(chain, Tt, seeding, executor)
        for method, rng in zip(methods, streams):
            kind, refiner = (method.split(" + ") + ["toolbox"])[:2]
            refine = _refiner(refiner, robot, chain, tol)
            if kind == "toolbox":
                rec = _toolbox_restarts(robot, chain, Tt, max_starts, tol, rng)
            elif kind == "random":
                rec = _random_seeded(chain, Tt, refine, refiner, max_starts, rng)
            else:
                rec = _grover_seeded(chain, Tt, refine, refiner, levels, max_starts, rng)
            records[method].append(rec)
    summaries = []
    for m in methods:
        recs = records[m]
        means = [float(np.mean([getattr(r, f) for r in recs])) for f in _MEANS]
        escalated = float(np.mean([r.escalations > 0 for r in recs]))
        summaries.append(MethodSummary(chain.name, m, len(recs), *means, escalated))
    frozen_records = {m: tuple(r) for m, r in records.items()}
    return Comparison(chain.name, poses, frozen_records, tuple(summaries))
