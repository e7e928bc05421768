"""The dual arm searched one arm at a time: two searches joined by a pair condition.

Arm A is searched for ``e_A <= t`` and arm B for ``e_B <= epsilon - t``, so any two
answers meet ``e_A + e_B <= epsilon`` and the split succeeds exactly when the joint
search does; ``t`` minimizes ``K_A s_A + K_B s_B``, each search at ``sqrt(p*)``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import search
from ..cases import Case
from ..encoding import Grid
from ..kinematics import point_segment_distance
from ..problem import CONTACT_ROUNDING
from ..validation import boolean, generator, instance, real
from .work import DEFAULT_PROBABILITY, _Solve, queries_per_solve

_EXCLUDED = 1e6  # m^2: the cost of an arm configuration whose links enter the object


@dataclass(frozen=True)
class ArmSearch:
    """One arm's search on its own ``num_qubits`` (``threshold`` in m^2)."""

    arm: int
    num_qubits: int
    threshold: float
    marked: int
    iterations: int
    shots: int
    queries: int


@dataclass(frozen=True)
class ArmDescent:
    """Durr-Hoyer minimum finding on one arm's register: the result and that register's grid."""

    arm: int
    grid: Grid
    result: search.DescentResult


@dataclass(frozen=True)
class SeparableSearch:
    """Joint and separable searches of one grasp (queries per solve at ``probability``).

    ``joint_*``: the joint cost-oracle search, ``feasible_*`` one marking only the grasps
    passing the full check; ``split``: the arm searches at ``t`` and ``epsilon - t``;
    ``values`` (rad, ``(4,)``), ``error`` (m) and ``feasible``: the simulated split answer.
    """

    case: str
    contact: bool
    probability: float
    joint_qubits: int
    joint_marked: int
    joint_iterations: int
    joint_queries: int
    feasible_marked: int
    feasible_queries: int
    split: tuple[ArmSearch, ArmSearch]
    split_pairs: int
    values: np.ndarray
    error: float
    feasible: bool
    descents: tuple[ArmDescent, ...] = ()

    @property
    def split_queries(self) -> int:
        """``K_A s_A + K_B s_B`` of the split-tolerance search."""
        return sum(a.queries for a in self.split)

    def rows(self) -> list[dict]:
        """Table rows: joint (cost oracle), joint (feasible grasps only), per arm."""
        joint, arm = f"joint, {self.joint_qubits} qubits", self.split[0].num_qubits
        oracle = "contact-aware" if self.contact else "cost oracle"
        rows = (
            (f"{joint}, cost oracle", self.joint_marked, self.joint_queries),
            (f"{joint}, feasible grasps only", self.feasible_marked, self.feasible_queries),
            (f"per arm, 2 x {arm} qubits, {oracle}", self.split_pairs, self.split_queries),
        )
        return [{"search": search, "m": m, "queries per solve": q} for search, m, q in rows]


def _arm_grid(case: Case, i: int) -> Grid:
    return Grid([case.grid.axis(a) for a in case.arms[i].angles])


def _arm_errors(case: Case, i: int, contact: bool = False) -> np.ndarray:
    """``e_i`` (m^2) of every configuration of arm ``i`` on its own grid, ``(2^n,)``."""
    arm, grid = case.arms[i], _arm_grid(case, i)
    z, own = np.zeros((grid.size, len(case.grid.axes))), grid.all_values()
    for j, name in enumerate(arm.angles):
        z[:, case.grid.column(name)] = own[:, j]
    e = np.sum((arm.end_effector(case.grid, z) - case.targets[i]) ** 2, axis=-1)
    if contact:
        centre, radius = case.grasp_object
        j = arm.joints(case.grid, z)
        d = np.minimum.reduce(
            [
                point_segment_distance(np.asarray(centre), j[:, k], j[:, k + 1])
                for k in range(j.shape[1] - 1)
            ]
        )
        e = np.where(d - radius < -CONTACT_ROUNDING, _EXCLUDED, e)
    return e


def _arm_search(i, grid, errors, threshold, probability) -> ArmSearch:
    m = int(np.count_nonzero(errors <= threshold))
    K, shots, queries = queries_per_solve(grid.size, m, probability)
    return ArmSearch(i, grid.num_qubits, float(threshold), m, K, shots, queries)


def _best_split(grids, errors, epsilon: float, probability: float):
    """The two :class:`ArmSearch` at the ``t`` (one of arm A's errors) with fewest queries."""
    e_a, e_b = (np.sort(e) for e in errors)
    per_arm = math.sqrt(probability)
    best, best_q = None, math.inf
    candidates = e_a[: int(np.searchsorted(e_a, epsilon, side="right"))]
    m_b = np.searchsorted(e_b, epsilon - candidates, side="right")
    for k in np.flatnonzero(m_b > 0):
        qa = queries_per_solve(grids[0].size, int(k) + 1, per_arm)[2]
        qb = queries_per_solve(grids[1].size, int(m_b[k]), per_arm)[2]
        if qa + qb < best_q:
            best, best_q = k, qa + qb
    if best is None:
        return tuple(ArmSearch(i, grids[i].num_qubits, math.nan, 0, 0, 0, 0) for i in (0, 1))
    t = float(candidates[best])
    return (
        _arm_search(0, grids[0], errors[0], t, per_arm),
        _arm_search(1, grids[1], errors[1], float(epsilon - t), per_arm),
    )


def _simulate(case, grids, errors, split, rng):
    """Run the two split searches on the exact model and check the joined pair."""
    nothing = np.full(len(case.grid.axes), np.nan), math.nan, False
    if any(a.marked == 0 for a in split):
        return nothing
    z = np.zeros(len(case.grid.axes))
    for i, a in enumerate(split):
        r = search.grover(
            errors[i], a.threshold, grid=grids[i], method="exact", shots=a.shots, seed=rng
        )
        if not r.found:
            return nothing
        for name in case.arms[i].angles:
            z[case.grid.column(name)] = r.best.values[name]
    check = case.verify(z[None, :])
    return z, float(check.error[0]), bool(check.feasible[0])


def _split_solve(case: Case, probability: float, rng) -> _Solve:
    """The per-arm search alone, as one record of the comparison."""
    t0 = time.perf_counter()
    grids = [_arm_grid(case, i) for i in (0, 1)]
    errors = [_arm_errors(case, i) for i in (0, 1)]
    split = _best_split(grids, errors, case.epsilon, probability)
    _, error, _ = _simulate(case, grids, errors, split, rng)
    ok = bool(np.isfinite(error) and error <= case.tolerance)
    queries = sum(a.queries for a in split)
    return _Solve("Grover per arm (m known)", ok, queries, time.perf_counter() - t0, error)


def separable_search(
    case: Case,
    *,
    probability: float = DEFAULT_PROBABILITY,
    contact: bool = False,
    descents: bool = False,
    seed=None,
) -> SeparableSearch:
    """Joint search beside two per-arm searches of a two-arm ``case``.

    ``case`` has two arms on disjoint axes; ``probability`` is the stated success
    probability; ``contact`` makes each arm's oracle exclude links entering the object;
    ``descents`` also runs threshold descent on each arm's register (the two minima are
    the joint grid minimum); ``seed`` seeds the simulated searches.

    Examples
    --------
    >>> from qkinlib import cases
    >>> s = separable_search(cases.dual_arm(9), seed=1)
    >>> s.joint_marked, s.joint_queries, [a.marked for a in s.split], s.split_queries
    (11, 62077, [3, 3], 464)
    """
    instance(case, "case", Case)
    probability = real(probability, "probability", low=0.0, high=1.0, low_open=True, high_open=True)
    contact, descents = boolean(contact, "contact"), boolean(descents, "descents")
    if len(case.arms) != 2 or (contact and case.grasp_object is None):
        raise ValueError(f"case must be a two-arm grasp, got {case.name!r}")
    rng = generator(seed)
    joint = search.marked_set(case, case.epsilon)
    feasible = int(case.verify(case.grid.decode(joint.indices())).feasible.sum())
    joint_kq = queries_per_solve(joint.num_states, joint.count, probability)[::2]  # K, queries
    feasible_q = queries_per_solve(joint.num_states, feasible, probability)[2]
    grids = [_arm_grid(case, i) for i in (0, 1)]
    errors = [_arm_errors(case, i, contact) for i in (0, 1)]
    split = _best_split(grids, errors, case.epsilon, probability)
    simulated = _simulate(case, grids, errors, split, rng)  # values, error, feasible
    found = []
    for i in (0, 1) if descents else ():
        found.append(
            ArmDescent(i, grids[i], search.threshold_descent(errors[i], grid=grids[i], seed=rng))
        )
    joint_numbers = (case.num_qubits, joint.count, *joint_kq, feasible, feasible_q)
    pairs = split[0].marked * split[1].marked
    return SeparableSearch(
        case.name, contact, probability, *joint_numbers, split, pairs, *simulated, found
    )
