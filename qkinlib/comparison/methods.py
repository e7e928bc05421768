"""Every method on one shared set of reachable targets, work per solve counted one way.

Grover counts oracle queries (BBHT with ``m`` unknown: its expected total, its whole
budget when ``m = 0``), classical methods cost evaluations; counting ``m`` is timed apart.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import classical, search
from ..cases import Case
from ..classical.box import box
from ..cost import Cost, PositionTerm
from ..report import timed
from ..search.adaptive import default_budget
from ..validation import array, frozen, instance, integer, real
from .separable import _split_solve
from .work import DEFAULT_PROBABILITY, _Solve, queries_per_solve

DEFAULT_TARGETS, DEFAULT_SEED = 50, 2026  # the shared target set
SWEEP_MAX_STATES = 1 << 16  # larger grids: the oracle's count and a measured sweep rate
#: Each classical method: its function and options (``seed`` for the seeded ones).
_CLASSICAL = {
    "closed form": (classical.closed_form, False, {}),
    "convex relaxation": (classical.convex_relaxation, False, {"refine": 20}),
    "BFGS": (classical.bfgs, True, {}),
    "Nelder-Mead": (classical.nelder_mead, True, {}),
    "PSO": (classical.pso, True, {}),
    "exhaustive grid search": (classical.exhaustive, False, {}),
}
QUANTUM = ("Grover (m known)", "Grover, BBHT (m unknown)", "Grover per arm (m known)")
METHODS = tuple(_CLASSICAL) + QUANTUM
#: A short identifier per method (glue keys, file names).
KEYS = dict(
    zip(METHODS, "closed convex bfgs nelder_mead pso exhaustive grover bbht per_arm".split())
)


def random_reachable_targets(case: Case, n: int, seed: int | None = 0) -> np.ndarray:
    """``n`` target sets ``(n, arms, 2)`` (m), each the tips of a random configuration."""
    return case.end_effectors(box(case).sample(np.random.default_rng(seed), n))


def with_targets(case: Case, targets) -> Case:
    """A copy of ``case`` with ``targets`` (m, ``(arms, 2)``) and its position term alone."""
    t = frozen(array(targets, "targets", shape=case.targets.shape, unit="m"))
    arms, grid = case.arms, case.grid

    def position(values):
        p = np.stack([arm.end_effector(grid, values) for arm in arms], axis=-2)
        return np.sum(np.sum((p - t) ** 2, axis=-1), axis=-1)

    term = PositionTerm("position", 1.0, position, targets=t)
    return dataclasses.replace(case, targets=t, cost=Cost(grid, (term,)), grasp_object=None)


def _grover_solve(case: Case, probability: float, rng):
    """``(m, count time in s, m-known solve, BBHT solve)``: count ``m``, simulate the shots."""
    marked, count_time = timed(search.marked_set, case, case.epsilon)
    M, m = marked.num_states, marked.count
    _, shots, queries = queries_per_solve(M, m, probability)
    bbht = _Solve(QUANTUM[1], m > 0, float(default_budget(M)), math.nan, math.nan)
    if m == 0:
        return 0, count_time, _Solve(QUANTUM[0], False, 0, 0.0, math.nan), bbht
    r = search.grover(marked, case.epsilon, method="exact", shots=shots, seed=rng)
    error = r.verification_error if r.found and r.verification_error is not None else math.nan
    known = _Solve(QUANTUM[0], bool(r.found), queries, r.wall_time - r.marking_time, error)
    return m, count_time, known, bbht._replace(work=float(search.bbht_expected_queries(M, m)))


def _classical(method: str, case: Case, seed: int, marked: int, rate: float) -> _Solve:
    if method == "exhaustive grid search" and case.grid.size > SWEEP_MAX_STATES:
        size = float(case.grid.size)  # the oracle's count, the time at the measured rate
        return _Solve(method, marked > 0, size, size / rate, math.nan)
    function, seeded, options = _CLASSICAL[method]
    r = function(case, **options, **({"seed": seed} if seeded else {}))
    return _Solve(method, bool(r.success), float(r.evaluations), float(r.wall_time), r.error)


def _quantile(values: np.ndarray, q: float) -> float:
    finite = values[np.isfinite(values)]
    return float(np.quantile(finite, q)) if finite.size else math.nan


@dataclass(frozen=True)
class MethodSummary:
    """One method over the targets: ``work``, ``wall_times`` (s), ``errors`` (m), each ``(n,)``."""

    method: str
    unit: str
    success: np.ndarray
    work: np.ndarray
    wall_times: np.ndarray
    errors: np.ndarray

    @property
    def key(self) -> str:
        """Short identifier of the method (for glue keys)."""
        return KEYS[self.method]

    @property
    def success_rate(self) -> float:
        """Fraction of targets solved within tolerance."""
        return float(self.success.mean())

    def work_quantile(self, q: float) -> float:
        """Quantile ``q`` of the work over the solved targets (NaN if none)."""
        return _quantile(self.work[self.success], q)

    def time_quantile(self, q: float) -> float:
        """Quantile ``q`` of the wall time (s) over the solved targets."""
        return _quantile(self.wall_times[self.success], q)

    median_work = property(lambda self: self.work_quantile(0.5), doc="Median work per solve.")
    p90_work = property(lambda self: self.work_quantile(0.9), doc="90th percentile of the work.")
    median_time = property(lambda self: self.time_quantile(0.5), doc="Median wall time (s).")
    p90_time = property(lambda self: self.time_quantile(0.9), doc="90th pct. wall time (s).")
    failure_work = property(
        lambda self: _quantile(self.work[~self.success], 0.5),
        doc="Median work on the targets not solved (NaN if none).",
    )
    median_error = property(
        lambda self: _quantile(self.errors[self.success], 0.5),
        doc="Median verified error (m) of the solved targets.",
    )


@dataclass(frozen=True)
class Comparison:
    """All methods on one case's shared ``targets`` (m, ``(n, arms, 2)``).

    ``marked`` is ``m`` per target, ``count_times`` the time to count each (s),
    ``sweep_rate`` the measured exhaustive rate (points/s; NaN when every sweep ran).
    """

    case: str
    num_qubits: int
    tolerance: float
    probability: float
    targets: np.ndarray
    marked: np.ndarray
    count_times: np.ndarray
    sweep_rate: float
    methods: tuple[MethodSummary, ...]

    def summary(self, method: str) -> MethodSummary:
        """The :class:`MethodSummary` of ``method``."""
        for s in self.methods:
            if s.method == method:
                return s
        raise ValueError(f"method must be one of {[s.method for s in self.methods]}")

    @property
    def unmarked_targets(self) -> int:
        """Targets with no grid point within tolerance (``m = 0``)."""
        return int(np.sum(self.marked == 0))

    def rows(self) -> list[dict]:
        """One table row per method (times in ms)."""
        return [
            {
                "method": s.method,
                "counts": s.unit,
                "success": s.success_rate,
                "median work": s.median_work,
                "90th pct. work": s.p90_work,
                "median time [ms]": 1e3 * s.median_time,
                "90th pct. time [ms]": 1e3 * s.p90_time,
                "work on a failure": s.failure_work,
            }
            for s in self.methods
        ]


def compare(
    case: Case,
    *,
    n_targets: int = DEFAULT_TARGETS,
    seed: int = DEFAULT_SEED,
    probability: float = DEFAULT_PROBABILITY,
    methods: tuple[str, ...] | None = None,
) -> Comparison:
    """Run ``methods`` on ``n_targets`` shared random reachable targets of ``case``.

    The case's grid sets ``M``, its tolerance is every method's; ``seed`` seeds targets
    and methods; ``probability`` is the stated success probability of a Grover solve;
    ``methods`` are names from ``METHODS`` (default: all that apply).

    Examples
    --------
    >>> from qkinlib import cases
    >>> c = compare(cases.one_dof(9), n_targets=4, methods=("closed form", "Grover (m known)"))
    >>> [s.success_rate for s in c.methods], c.summary("closed form").median_work, c.marked
    ([1.0, 1.0], 0.0, array([4, 2, 2, 2]))
    """
    instance(case, "case", Case)
    n_targets = integer(n_targets, "n_targets", low=1, high=10_000)
    seed = integer(seed, "seed", low=0)
    probability = real(probability, "probability", low=0.0, high=1.0, low_open=True, high_open=True)
    default = METHODS if len(case.arms) == 2 else METHODS[:-1]
    if methods is not None:
        instance(methods, "methods", (list, tuple), "list or tuple of names from METHODS")
    methods = default if methods is None else tuple(methods)
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"methods must be drawn from {METHODS}, got {unknown}")
    targets = frozen(random_reachable_targets(case, n_targets, seed))
    seeds = np.random.SeedSequence(seed).generate_state(n_targets)
    big = case.grid.size > SWEEP_MAX_STATES
    rate = classical.exhaustive_estimate(case).rate if big else math.nan
    solves = {m: [] for m in methods}
    marked, count_times = [], []
    for i in range(n_targets):
        c, s = with_targets(case, targets[i]), int(seeds[i])
        m_i, count_time, *grover = _grover_solve(c, probability, np.random.default_rng(s))
        marked.append(m_i)
        count_times.append(count_time)
        for m in methods:
            if m == QUANTUM[2]:
                solves[m].append(_split_solve(c, probability, np.random.default_rng(s)))
            else:
                quantum = m in QUANTUM
                solves[m].append(
                    grover[QUANTUM.index(m)] if quantum else _classical(m, c, s, m_i, rate)
                )
    summaries = []
    for m in methods:
        _, ok, work, wall, error = zip(*solves[m])  # the columns of the _Solve records
        unit = "oracle queries" if m in QUANTUM else "cost evaluations"
        summaries.append(
            MethodSummary(m, unit, frozen(ok, bool), *map(frozen, (work, wall, error)))
        )
    setting = (case.name, case.num_qubits, case.tolerance, probability, targets)
    marked, times = frozen(marked, np.int64), frozen(count_times)
    return Comparison(*setting, marked, times, float(rate), tuple(summaries))
