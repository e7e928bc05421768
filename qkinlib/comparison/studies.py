"""Studies of the search's numbers: N-link scaling, and sensitivity to target and tolerance.

Per point the oracle's ``m``, Grover's ``K``, ``P_K`` and queries, and the classical
methods' median cost evaluations.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import cases, classical, search
from ..cases import Case
from ..validation import generator, instance, integer, real
from .methods import random_reachable_targets, with_targets
from .work import DEFAULT_PROBABILITY, queries_per_solve

_METHODS = {"BFGS": classical.bfgs, "Nelder-Mead": classical.nelder_mead, "PSO": classical.pso}


@dataclass(frozen=True)
class ChainPoint:
    """One chain and fraction; per classical method median ``evaluations`` and ``success``."""

    links: int
    fraction: float
    num_qubits: int
    marked: int
    iterations: int
    queries: int
    evaluations: dict
    success: dict

    @property
    def num_states(self) -> int:
        """``M = 2**N`` of the chain's grid."""
        return 1 << self.num_qubits

    @property
    def marked_fraction(self) -> float:
        """``m / M``."""
        return self.marked / self.num_states


@dataclass(frozen=True)
class Scaling:
    """The study: its fixed settings and one :class:`ChainPoint` per (N, fraction)."""

    qubits_per_joint: int
    tolerance: float
    direction: float
    fractions: tuple[float, ...]
    points: tuple[ChainPoint, ...]

    def at(self, fraction: float) -> list[ChainPoint]:
        """The points of one reach fraction, in order of N."""
        return [p for p in self.points if p.fraction == fraction]

    def rows(self) -> list[dict]:
        """One table row per point."""
        return [
            {
                "N": p.links,
                "reach fraction": p.fraction,
                "qubits": p.num_qubits,
                "m": p.marked,
                "m/M": p.marked_fraction,
                "K": p.iterations,
                "queries / solve": p.queries,
                **{f"{k} evals": v for k, v in p.evaluations.items()},
            }
            for p in self.points
        ]


def chain_scaling(
    links=(2, 3, 4, 5, 6),
    fractions=(0.3, 0.6, 0.9),
    *,
    qubits_per_joint: int = 4,
    direction: float = 0.5,
    tolerance: float | None = None,
    classical_runs: int = 5,
    probability: float = DEFAULT_PROBABILITY,
    seed: int = 0,
) -> Scaling:
    """Count, query and evaluation scaling of chains of N links of ``1/N`` m (reach 1 m).

    ``links`` are the N (each >= 2); each of ``fractions`` (in (0, 1)) puts the target
    that many m from the base in direction ``direction`` (rad), the same for every N;
    ``tolerance`` (m) defaults to the chain's; ``classical_runs`` seeds (from ``seed``)
    per classical method; ``probability`` the stated success probability of a solve.
    Returns a :class:`Scaling`.

    Examples
    --------
    >>> s = chain_scaling((2, 3), (0.5,), qubits_per_joint=3, classical_runs=2)
    >>> [(p.links, p.num_qubits, p.marked > 0) for p in s.points]
    [(2, 6, True), (3, 9, True)]
    """
    links = tuple(integer(n, "links", low=2, high=12) for n in links)
    fractions = tuple(
        real(f, "fractions", low=0.0, high=1.0, low_open=True, high_open=True) for f in fractions
    )
    qubits_per_joint = integer(qubits_per_joint, "qubits_per_joint", low=1, high=8)
    direction = real(direction, "direction", unit="rad")
    classical_runs = integer(classical_runs, "classical_runs", low=1, high=1000)
    if tolerance is None:
        tolerance = cases.planar_chain(2, qubits_per_joint).tolerance
    tolerance = real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")
    seed = integer(seed, "seed", low=0)
    seeds = [int(s) for s in np.random.SeedSequence(seed).generate_state(classical_runs)]
    points = []
    for f in fractions:
        target = f * np.array([np.cos(direction), np.sin(direction)])
        for n in links:
            case = cases.planar_chain(n, qubits_per_joint, target=target, tolerance=tolerance)
            points.append(_point(case, n, f, seeds, probability))
    return Scaling(qubits_per_joint, tolerance, direction, fractions, tuple(points))


def _point(case, n: int, fraction: float, seeds, probability) -> ChainPoint:
    marked = search.marked_set(case, case.epsilon)
    M, m = marked.num_states, marked.count
    K, _, queries = queries_per_solve(M, m, probability)
    evaluations, success = {}, {}
    for name, method in _METHODS.items():
        runs = [method(case, seed=s) for s in seeds]
        evaluations[name] = float(np.median([r.evaluations for r in runs]))
        success[name] = float(np.mean([r.success for r in runs]))
    return ChainPoint(n, fraction, case.num_qubits, m, K, queries, evaluations, success)


_OBJECT_BOX = ((-0.15, 0.15), (0.35, 0.65))  # m: where random grasped objects are centred


@dataclass(frozen=True)
class SearchStats:
    """One instance: ``m``, ``feasible``, ``K``, ``P_K`` and verified shots' errors (m or NaN)."""

    label: str
    tolerance: float
    marked: int
    feasible: int
    iterations: int
    shot_success: float
    best_error: float
    median_error: float
    verified_shots: int


@dataclass(frozen=True)
class Spread:
    """:class:`SearchStats` of several ``instances`` (cases) and their spread."""

    case: str
    num_qubits: int
    stats: tuple[SearchStats, ...]
    instances: tuple[Case, ...]

    def values(self, field: str) -> np.ndarray:
        """One field of every instance, ``(n,)``."""
        return np.array([getattr(s, field) for s in self.stats], dtype=float)

    def summary(self, field: str) -> dict:
        """Median, 10th and 90th percentile, minimum and maximum of ``field`` (NaN-aware)."""
        v = self.values(field)
        v = v[np.isfinite(v)]
        if not v.size:
            return dict.fromkeys(("median", "p10", "p90", "min", "max"), math.nan)
        p10, med, p90 = (float(x) for x in np.percentile(v, [10, 50, 90]))
        return {"median": med, "p10": p10, "p90": p90, "min": float(v.min()), "max": float(v.max())}

    def rows(self) -> list[dict]:
        """One table row per instance (errors in mm)."""
        return [
            {
                "instance": s.label,
                "tolerance [mm]": 1e3 * s.tolerance,
                "m": s.marked,
                "feasible": s.feasible,
                "K": s.iterations,
                "P_K": s.shot_success,
                "best error [mm]": 1e3 * s.best_error,
                "median error [mm]": 1e3 * s.median_error,
            }
            for s in self.stats
        ]


def _instances(case: Case, n: int, seed: int) -> list[Case]:
    """Random targets, or for a grasp random object positions (both arms still reach)."""
    if case.grasp_object is None:
        return [with_targets(case, t) for t in random_reachable_targets(case, n, seed)]
    rng = np.random.default_rng(seed)
    (x0, x1), (y0, y1) = _OBJECT_BOX
    centres = np.column_stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)])
    a, b = case.arms
    keep = {
        "lengths": a.lengths,
        "base_separation": b.base[0] - a.base[0],
        "object_radius": case.grasp_object[1],
        "tolerance": case.tolerance,
        "friction": case.friction,
    }
    q = case.grid.axes[0].qubits
    return [cases.dual_arm(q, object_centre=tuple(c), **keep) for c in centres]


def _label(case: Case) -> str:
    if case.grasp_object is not None:
        x, y = case.grasp_object[0]
        return f"object at ({x:.3f}, {y:.3f}) m"
    x, y = case.targets[0]
    return f"target ({x:.3f}, {y:.3f}) m"


def _stats(case: Case, shots: int, rng) -> SearchStats:
    marked = search.marked_set(case, case.epsilon)
    if marked.count == 0:
        return SearchStats(_label(case), case.tolerance, 0, 0, 0, 0.0, math.nan, math.nan, 0)
    feasible = marked.count
    if case.grasp_object is not None:  # few marked grasps: check every one
        feasible = int(case.verify(case.grid.decode(marked.indices())).feasible.sum())
    r = search.grover(marked, case.epsilon, method="exact", shots=shots, seed=rng)
    keys, hits = search.simulate.indices_from_counts(case.grid, r.counts)
    check = case.verify(case.grid.decode(keys))
    errors = np.repeat(check.error[check.feasible], hits[check.feasible])
    best = float(errors.min()) if errors.size else math.nan
    median = float(np.median(errors)) if errors.size else math.nan
    counts = (marked.count, feasible, r.iterations, r.success_probability)
    return SearchStats(_label(case), case.tolerance, *counts, best, median, int(errors.size))


def search_spread(
    case: Case,
    *,
    instances: int | None = None,
    tolerances=None,
    instance_seed: int = 0,
    shots: int = 256,
    seed=None,
) -> Spread:
    """Grover search (exact simulator, ``shots`` each) on variants of ``case``.

    ``instances=n``: ``n`` random instances from ``instance_seed`` (reachable targets or,
    for a grasp, object positions); ``tolerances``: the case at each tolerance (m);
    neither: the case itself. ``seed`` seeds the simulated measurements.

    Examples
    --------
    >>> from qkinlib import cases
    >>> s = search_spread(cases.one_dof(9), tolerances=(1e-3, 5e-3), shots=8, seed=0)
    >>> [x.marked for x in s.stats]
    [0, 1]
    """
    instance(case, "case", Case)
    shots = integer(shots, "shots", low=1, high=1 << 20)
    rng = generator(seed)
    if instances is not None and tolerances is not None:
        raise ValueError("pass instances or tolerances, not both")
    if instances is not None:
        n = integer(instances, "instances", low=1, high=10_000)
        variants = _instances(case, n, integer(instance_seed, "instance_seed", low=0))
    elif tolerances is not None:
        ts = [real(t, "tolerances", low=0.0, low_open=True, unit="m") for t in tolerances]
        variants = [dataclasses.replace(case, tolerance=t) for t in ts]
    else:
        variants = [case]
    stats = tuple(_stats(c, shots, rng) for c in variants)
    return Spread(case.name, case.num_qubits, stats, tuple(variants))
