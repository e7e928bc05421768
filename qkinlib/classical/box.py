"""The continuous box behind a case's grid, and the result every method returns on it.

Angles wrap, lengths are clipped; ``bounds`` may narrow an axis (a narrowed angle no
longer wraps). One evaluation is the cost of one configuration (a call on ``n`` rows
counts ``n``), comparable with Grover oracle queries; the final ``case.verify`` is free.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..cases import Case
from ..validation import array, choice, finite_result, frozen, function, instance, real


@dataclass(frozen=True)
class Box:
    """Per axis in grid order: ``low``, ``high`` (``(d,)``) and ``periodic`` (bool ``(d,)``)."""

    names: tuple[str, ...]
    low: np.ndarray
    high: np.ndarray
    periodic: np.ndarray

    @property
    def dim(self) -> int:
        """Number of axes d."""
        return len(self.names)

    @property
    def span(self) -> np.ndarray:
        """Axis widths ``high - low``, ``(d,)``."""
        return self.high - self.low

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` points uniform in the box, ``(n, d)``."""
        return self.low + self.span * rng.random((n, self.dim))

    def wrap(self, z) -> np.ndarray:
        """Periodic axes into ``[low, high)``, bounded axes clipped."""
        z = np.asarray(z, dtype=float)
        return np.where(
            self.periodic,
            self.low + np.mod(z - self.low, self.span),
            np.clip(z, self.low, self.high),
        )

    def difference(self, a, b) -> np.ndarray:
        """``a - b``, the short way round on periodic axes."""
        d = a - b
        return np.where(self.periodic, np.mod(d + self.span / 2, self.span) - self.span / 2, d)

    def scipy_bounds(self) -> list:
        """Bounds for ``scipy.optimize.minimize``: none on periodic axes."""
        return [
            (None, None) if p else (lo, hi) for lo, hi, p in zip(self.low, self.high, self.periodic)
        ]

    def check_point(self, x, name: str = "x0") -> np.ndarray:
        """A start point ``(d,)`` inside the box (angles may be any finite value), wrapped."""
        z = array(x, name, shape=(self.dim,))
        out = ~self.periodic & ((z < self.low) | (z > self.high))
        if np.any(out):
            i = int(np.flatnonzero(out)[0])
            raise ValueError(
                f"{name}[{i}] ({self.names[i]}) must be in [{self.low[i]}, {self.high[i]}], "
                f"got {z[i]}"
            )
        return self.wrap(z)


def box(case: Case, bounds: Mapping[str, tuple[float, float]] | None = None) -> Box:
    """The case's grid box, narrowed by ``bounds = {axis name: (low, high)}``.

    >>> from qkinlib import cases
    >>> box(cases.two_dof(3), {"l1": (0.5, 1.0)}).low.round(2)
    array([0. , 0. , 0.5, 0.1])
    """
    axes = case.grid.axes
    low = np.array([a.low for a in axes], dtype=float)
    high = np.array([a.high for a in axes], dtype=float)
    periodic = np.array([a.periodic for a in axes], dtype=bool)
    for name, interval in instance({} if bounds is None else bounds, "bounds", Mapping).items():
        i = case.grid.column(choice(name, "bounds", case.grid.names))
        if isinstance(interval, (str, bytes)) or not isinstance(interval, Sequence):
            raise TypeError(f"bounds[{name!r}] must be a pair (low, high), got {interval!r}")
        if len(interval) != 2:
            raise ValueError(f"bounds[{name!r}] must be a pair (low, high), got {interval!r}")
        a = axes[i]
        lo = real(interval[0], f"bounds[{name!r}] low", low=a.low, high=a.high, unit=a.unit)
        hi = real(interval[1], f"bounds[{name!r}] high", low=lo, high=a.high, unit=a.unit)
        if hi <= lo:
            raise ValueError(f"bounds[{name!r}] must have low < high, got ({lo}, {hi})")
        periodic[i] &= (lo, hi) == (a.low, a.high)
        low[i], high[i] = lo, hi
    return Box(case.grid.names, frozen(low), frozen(high), frozen(periodic, bool))


def _length_bounds(case: Case, space: Box, arm) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper link lengths (m, ``(joints,)``) of ``arm`` within ``space``."""
    cols = [case.grid.column(x) if isinstance(x, str) else None for x in arm.lengths]
    lo = [space.low[c] if c is not None else x for c, x in zip(cols, arm.lengths)]
    hi = [space.high[c] if c is not None else x for c, x in zip(cols, arm.lengths)]
    return np.array(lo, dtype=float), np.array(hi, dtype=float)


def _reach_gap(case: Case, space: Box) -> float:
    """Least position error (m) any configuration of ``space`` can have.

    A planar chain with lengths in ``[lo_j, hi_j]`` reaches the annulus
    ``max(0, max_j(lo_j - sum_{i != j} hi_i)) <= r <= sum_j hi_j`` around its base.
    """
    d2 = 0.0
    for arm, target in zip(case.arms, case.targets):
        lo, hi = _length_bounds(case, space, arm)
        r = float(np.hypot(*(np.asarray(target) - arm.base)))
        r_min = max(0.0, float(np.max(lo - (hi.sum() - hi))))
        d2 += (r - min(max(r, r_min), hi.sum())) ** 2
    return math.sqrt(d2)


@dataclass(frozen=True)
class History:
    """Per iteration (``k`` over all starts) of an iterative method.

    Best ``cost`` so far (m^2, ``(k,)``), its ``values`` (``(k, d)``), the cumulative
    ``evaluations`` and the ``start`` each belongs to.
    """

    cost: np.ndarray
    values: np.ndarray
    evaluations: np.ndarray
    start: np.ndarray

    def __len__(self) -> int:
        return len(self.cost)

    def axis(self, case: Case, name: str) -> np.ndarray:
        """Best-so-far values of axis ``name`` per iteration, e.g. a length's convergence."""
        return self.values[:, instance(case, "case", Case).grid.column(name)]


@dataclass(frozen=True)
class ClassicalResult:
    """One run of a classical method on a case.

    ``values`` (``(d,)``, grid axis order) is the answer, ``cost`` and ``error`` (m) its
    ``case.verify``; ``success`` is ``error <= tolerance``, ``feasible`` also the hard
    constraints; ``wall_time`` in s; ``workspace_distance`` (m) the least error reachable.
    ``gradient_evaluations``, ``starts``, ``grid_index``, ``marked`` (exhaustive) and
    ``relaxation_gap`` (convex, m) are ``None`` where they do not apply.
    """

    method: str
    case: str
    axes: tuple[str, ...]
    values: np.ndarray
    cost: float
    error: float
    success: bool
    feasible: bool
    tolerance: float
    evaluations: int
    gradient_evaluations: int | None
    wall_time: float
    workspace_distance: float
    history: History | None = field(default=None, repr=False)
    starts: int | None = None
    grid_index: int | None = None
    marked: int | None = None
    relaxation_gap: float | None = None

    def value(self, name: str) -> float:
        """The solution's value on axis ``name`` (e.g. ``"l1"`` in m)."""
        return float(self.values[self.axes.index(choice(name, "name", self.axes))])


def _check_common(case, tolerance, objective=None):
    """Entry checks: ``(case, tolerance in m, objective)`` (default ``case.cost``)."""
    instance(case, "case", Case, "qkinlib.cases.Case")
    if tolerance is None:
        tol = float(case.tolerance)
    else:
        tol = real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")
    if objective is None:
        return case, tol, case.cost
    return case, tol, function(objective, "objective", "a callable values (n, d) -> costs (n,)")


class _Reached(Exception):
    """Raised inside an optimizer's objective once a configuration is within tolerance."""


class _Tracker:
    """The objective wrapped into the box: counts, keeps the best, records history.

    Raises :class:`_Reached` once a cost is ``<= threshold`` (m^2, if not ``None``).
    """

    def __init__(self, objective: Callable, space: Box, threshold: float | None):
        self.objective, self.space, self.threshold = objective, space, threshold
        self.evaluations = self.gradient_evaluations = self.start = 0
        self.best_cost, self.best_values = math.inf, None
        self._history: list = []

    def __call__(self, values) -> np.ndarray:
        z = self.space.wrap(np.atleast_2d(values))
        c = finite_result(self.objective(z), "the objective")
        if c.shape != (len(z),):
            raise ValueError(
                f"objective must return shape ({len(z)},) for {z.shape}, got {c.shape}"
            )
        self.evaluations += len(z)
        i = int(np.argmin(c))
        if c[i] < self.best_cost:
            self.best_cost, self.best_values = float(c[i]), z[i].copy()
        if self.threshold is not None and self.best_cost <= self.threshold:
            raise _Reached
        return c

    def snapshot(self, *_) -> None:
        """Record the best so far as the end of one iteration (an optimizer's callback)."""
        done = self._history[-1][2] if self._history else 0
        if self.best_values is not None and self.evaluations > done:
            self._history.append((self.best_cost, self.best_values, self.evaluations, self.start))

    def finish(self, method: str, case: Case, tol: float, t0: float, **extra) -> ClassicalResult:
        """The result at the best values, with the history."""
        values, n, history = self.best_values, self.evaluations, self.history()
        return _finish(method, case, self.space, values, tol, n, t0, history=history, **extra)

    def history(self) -> History:
        rows = self._history or [(0.0, np.zeros(self.space.dim), 0, 0)]
        cost, values, evals, start = (frozen(c, None)[: len(self._history)] for c in zip(*rows))
        return History(cost, values, evals, start)


def _finish(method, case, space, values, tol, evaluations, t0, **extra) -> ClassicalResult:
    """Verify ``values`` analytically and assemble the result (``t0``: the start time)."""
    wall = time.perf_counter() - t0
    z = space.wrap(np.asarray(values, dtype=float).reshape(space.dim))
    check = case.verify(z[None, :])
    error = float(check.error[0])
    ok, grads = error <= tol, extra.pop("gradient_evaluations", None)
    answer = (method, case.name, case.grid.names, frozen(z), float(check.cost[0]), error, ok)
    work = (tol, int(evaluations), grads, float(wall), _reach_gap(case, space))
    return ClassicalResult(*answer, bool(ok and check.constraints_hold[0]), *work, **extra)
