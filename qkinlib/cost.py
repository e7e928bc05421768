r"""The diagonal cost Hamiltonian ``H = sum_k c_k |k><k|``: weighted Table I :class:`Term`\ s."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from .budget import require_memory
from .encoding import Grid
from .kinematics import so3_geodesic
from .validation import array, finite_result, function, instance, real, text

__all__ = [
    "position_error",
    "manipulability_cost",
    "Term",
    "PositionTerm",
    "OrientationTerm",
    "Cost",
]


def position_error(positions, target) -> np.ndarray:
    """``||p_k - p_target||^2`` (m^2) for positions ``(..., d)`` and targets broadcast to them.

    Examples
    --------
    >>> position_error([[1.0, 0.0], [0.0, 1.0]], [1.0, 0.0])
    array([0., 2.])
    """
    p = array(positions, "positions", unit="m")
    t = array(target, "target", unit="m")
    if t.ndim < 1 or p.shape[-1:] != t.shape[-1:]:
        raise ValueError(f"positions {p.shape} and target {t.shape} must end in one dimension d")
    try:
        np.broadcast_shapes(p.shape, t.shape)
    except ValueError:
        raise ValueError(f"target {t.shape} does not broadcast to positions {p.shape}") from None
    return np.sum((p - t) ** 2, axis=-1)


def orientation_error(rotations, target_rotation) -> np.ndarray:
    """``d_R(R_k, R_target)^2`` (rad^2) for rotations ``(..., 3, 3)``."""
    checked = []
    for value, name in ((rotations, "rotations"), (target_rotation, "target_rotation")):
        checked.append(array(value, name))
        if checked[-1].shape[-2:] != (3, 3):
            raise ValueError(f"{name} must have shape (..., 3, 3), got shape {checked[-1].shape}")
    return so3_geodesic(*checked) ** 2


def manipulability_cost(manipulability) -> np.ndarray:
    """``-sqrt(det(J J^T))``: lower cost for more dexterous configurations.

    Examples
    --------
    >>> manipulability_cost([0.0, 1.0])  # a singular configuration costs 0, not -0
    array([ 0., -1.])
    """
    return 0.0 - array(manipulability, "manipulability", low=0.0)


def energy_cost(torques) -> np.ndarray:
    """``||tau_k||^2`` ((N m)^2) for torques ``(..., n)``."""
    t = array(torques, "torques", unit="N m")
    if t.ndim < 1:
        raise ValueError(f"torques must have shape (..., n), got a scalar {t}")
    return np.sum(t**2, axis=-1)


def collision_cost(min_distance, *, floor: float = 1e-6) -> np.ndarray:
    """``d_min^-2`` (m^-2); distances below ``floor`` (m, contact) count as ``floor``."""
    floor = real(floor, "floor", low=0.0, low_open=True, unit="m")
    d = np.maximum(array(min_distance, "min_distance", unit="m"), floor)
    return d**-2


@dataclass(frozen=True)
class Term:
    """One weighted observable: ``function(values) -> (n,)`` for values ``(n, num_axes)``."""

    name: str
    weight: float
    function: Callable[[np.ndarray], np.ndarray]

    def __post_init__(self) -> None:
        text(self.name, "name")
        object.__setattr__(self, "weight", real(self.weight, f"weight of term {self.name!r}"))
        function(self.function, "function", "a callable values (n, num_axes) -> (n,)")

    def evaluate(self, values: np.ndarray) -> np.ndarray:
        """The unweighted term at ``values (..., num_axes)``, shape ``(...)``; refuses NaN."""
        out = finite_result(self.function(values), f"cost term {self.name!r}")
        if out.shape != values.shape[:-1]:
            raise ValueError(
                f"cost term {self.name!r} must return shape {values.shape[:-1]}, got {out.shape}"
            )
        return out


@dataclass(frozen=True)
class PositionTerm(Term):
    """A squared end-effector distance (m^2) to ``targets`` (m, ``(n_arms, d)``).

    Examples
    --------
    >>> t = PositionTerm("position", 1.0, lambda v: v[..., 0] ** 2, targets=np.zeros((1, 2)))
    >>> t.targets.shape
    (1, 2)
    """

    targets: np.ndarray | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "targets", array(self.targets, "targets", unit="m"))


@dataclass(frozen=True)
class OrientationTerm(Term):
    """A squared SO(3) geodesic distance to a target rotation (rad^2), declared by its type.

    Examples
    --------
    >>> OrientationTerm("orientation", 0.5, lambda v: v[..., 0] * 0.0).weight
    0.5
    """


@dataclass(frozen=True)
class Cost:
    """Weighted sum of terms over a grid: the diagonal of ``H_cost``; :meth:`at` flat indices.

    Examples
    --------
    >>> from qkinlib.encoding import Axis, Grid
    >>> grid = Grid([Axis("x", 0.0, 1.0, 2)])
    >>> Cost(grid, (Term("square", 1.0, lambda v: v[..., 0] ** 2),)).diagonal().round(3)
    array([0.   , 0.111, 0.444, 1.   ])
    """

    grid: Grid
    terms: tuple[Term, ...]

    def __post_init__(self) -> None:
        instance(self.grid, "grid", Grid, "qkinlib.encoding.Grid")
        if isinstance(self.terms, Term) or not isinstance(self.terms, (tuple, list)):
            raise TypeError(f"terms must be a tuple of Term, got {type(self.terms).__name__}")
        if not self.terms:
            raise ValueError("terms must hold at least one Term, got none")
        for i, t in enumerate(self.terms):
            instance(t, f"terms[{i}]", Term, "qkinlib.cost.Term")
        object.__setattr__(self, "terms", tuple(self.terms))

    def __call__(self, values) -> np.ndarray:
        """Weighted cost of configurations ``values (..., num_axes)``, shape ``(...)``."""
        z = self.grid._configurations(values)
        total = np.zeros(z.shape[:-1])
        for t in self.terms:
            if t.weight != 0.0:
                total = total + t.weight * t.evaluate(z)
        return finite_result(total, "the weighted sum of the cost terms")

    @property
    def position_only(self) -> PositionTerm | None:
        """The cost's one active term if it is a unit-weight :class:`PositionTerm`, else ``None``.

        The structure closed-form counts and compiled oracles rely on, read from the type.
        """
        active = [t for t in self.terms if t.weight != 0.0]
        if len(active) == 1 and isinstance(active[0], PositionTerm) and active[0].weight == 1.0:
            return active[0]
        return None

    def terms_at(self, values) -> dict[str, np.ndarray]:
        """Each term's unweighted value at ``values``, keyed by term name."""
        z = self.grid._configurations(values)
        return {t.name: t.evaluate(z) for t in self.terms}

    def at(self, index) -> np.ndarray:
        """Cost of flat grid indices (any shape)."""
        return self(self.grid.decode(index))

    def chunks(self, chunk_size: int = 1 << 22) -> Iterator[tuple[int, np.ndarray]]:
        """Yield ``(start, costs)`` blocks covering the grid in index order."""
        blocks = self.grid.chunks(chunk_size)
        return ((b.start, self.at(np.arange(b.start, b.stop, dtype=np.int64))) for b in blocks)

    def diagonal(self) -> np.ndarray:
        """The full cost vector, shape ``(2**N,)``."""
        nbytes = self.grid.size * 8 * (len(self.grid.axes) + 2)
        require_memory(nbytes, f"the cost diagonal of {self.grid!r}")
        return self.at(np.arange(self.grid.size, dtype=np.int64))
