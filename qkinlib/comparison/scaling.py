"""Scaling with the number of links N, the target's position relative to the reach fixed.

Chains of ``N`` links of ``1/N`` m (reach 1 m), ``qubits_per_joint`` per angle, one
tolerance; for each reach fraction ``f < 1`` the target is the point ``f`` m from the
base in direction ``direction`` rad, the same for every ``N`` (``f = 1`` is the
singular stretched chain). Per point: the oracle's ``m``, Grover's ``K`` and queries,
and the median cost evaluations of BFGS, Nelder-Mead and PSO over seeded runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import cases, classical, search
from ..validation import integer, real
from .work import DEFAULT_PROBABILITY, queries_per_solve

_METHODS = {"BFGS": classical.bfgs, "Nelder-Mead": classical.nelder_mead, "PSO": classical.pso}


@dataclass(frozen=True)
class ChainPoint:
    """One chain and reach fraction: grid, oracle and classical work.

    ``evaluations`` and ``success`` map a classical method to its median cost
    evaluations and its success fraction over the seeds.
    """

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
        return [{"N": p.links, "reach fraction": p.fraction, "qubits": p.num_qubits,
                 "m": p.marked, "m/M": p.marked_fraction, "K": p.iterations,
                 "queries / solve": p.queries,
                 **{f"{k} evals": v for k, v in p.evaluations.items()}}
                for p in self.points]  # fmt: skip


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
    """Count, query and evaluation scaling of planar chains (see the module docstring).

    ``links`` are chain lengths N (each >= 2), ``fractions`` target distances as
    fractions of the reach (each in (0, 1)); ``tolerance`` (m) defaults to the chain's
    (a quarter angular step at 1 m); ``classical_runs`` seeds (from ``seed``) per
    classical method; ``probability`` the stated success probability of a Grover solve.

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
