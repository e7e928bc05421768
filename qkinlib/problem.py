"""A kinematic problem on a grid (:class:`Case`) and the analytic check of its solutions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cost import Cost
from .encoding import Grid
from .kinematics import _fk, _force_closure, _joints, _nearest_on_segment, _segment_distance
from .validation import array, describe, frozen, instance, real

__all__ = ["PlanarArm", "Case"]

#: m; closer than this counts as touching, deeper than this as entering (rounding only).
CONTACT_ROUNDING = 1e-9


@dataclass(frozen=True)
class PlanarArm:
    """A planar arm: grid axes of its joint ``angles``, ``lengths`` (axes or m), ``base`` (m).

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.dual_arm(3)
    >>> case.arms[0].end_effector(case.grid, [[0.0, 0.0, 0.0, 0.0]]).round(2)
    array([[0.3, 0. ]])
    """

    angles: tuple[str, ...]
    lengths: tuple[str | float, ...]
    base: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("angles", "lengths"):
            if not isinstance(getattr(self, name), (tuple, list)):
                raise TypeError(f"{name} must be a tuple, got {type(getattr(self, name)).__name__}")
        if not all(isinstance(a, str) and a for a in self.angles):
            raise TypeError(f"angles must be grid axis names (strings), got {self.angles!r}")
        if len(self.angles) != len(self.lengths) or not self.angles:
            raise ValueError(
                f"lengths must give one length per joint angle (at least one joint), got "
                f"{len(self.lengths)} for {len(self.angles)} angles"
            )
        lengths = tuple(
            x if isinstance(x, str) and x else real(x, f"lengths[{i}]", low=0.0, unit="m")
            for i, x in enumerate(self.lengths)
        )
        base = tuple(float(x) for x in array(self.base, "base", shape=(2,), unit="m"))
        for name, value in (("angles", tuple(self.angles)), ("lengths", lengths), ("base", base)):
            object.__setattr__(self, name, value)

    def reach(self, grid: Grid) -> float:
        """The farthest the tip gets from the base (m): every length at its maximum."""
        return float(sum(grid.axis(x).high if isinstance(x, str) else x for x in self.lengths))

    def joint_values(self, grid: Grid, values) -> tuple[np.ndarray, np.ndarray]:
        """``(q, l)``: joint angles (rad) and lengths (m), each of shape ``(n, joints)``."""
        instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
        return self._joint_values(grid, grid._configurations(values))

    def _joint_values(self, grid: Grid, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n, col = z.shape[:-1], grid.column
        q = np.stack([z[..., col(a)] for a in self.angles], axis=-1)
        l = [z[..., col(x)] if isinstance(x, str) else np.full(n, float(x)) for x in self.lengths]
        return q, np.stack(l, axis=-1)

    def end_effector(self, grid: Grid, values) -> np.ndarray:
        """End-effector positions, shape ``(n, 2)`` in m."""
        return _fk(*self.joint_values(grid, values), self.base)

    def joints(self, grid: Grid, values) -> np.ndarray:
        """Base, joint and tip positions, shape ``(n, joints + 1, 2)`` in m."""
        return _joints(*self.joint_values(grid, values), self.base)


@dataclass(frozen=True)
class Verification:
    """Analytic check of configurations (arrays ``(n,)``, m^2 and m; negative inside)."""

    cost: np.ndarray
    error: np.ndarray
    within_tolerance: np.ndarray
    clearance: np.ndarray | None = None
    force_closure: np.ndarray | None = None
    object_clearance: np.ndarray | None = None
    allowed_penetration: float = CONTACT_ROUNDING

    @property
    def enters_object(self) -> np.ndarray | None:
        """Where a link point lies inside the object beyond rounding (``None``: unchecked)."""
        c = self.object_clearance
        return None if c is None else c < -self.allowed_penetration

    @property
    def constraints_hold(self) -> np.ndarray:
        """The hard constraints, where checked."""
        ok = np.ones(self.cost.shape, dtype=bool)
        if self.clearance is not None:
            ok &= self.clearance > CONTACT_ROUNDING
        if self.force_closure is not None:
            ok &= self.force_closure
        if self.object_clearance is not None:
            ok &= ~self.enters_object
        return ok

    @property
    def feasible(self) -> np.ndarray:
        """Within tolerance and every hard constraint (:attr:`constraints_hold`)."""
        return self.within_tolerance & self.constraints_hold


@dataclass(frozen=True)
class ObjectContact:
    """Per configuration, the link point nearest the object's centre (``depth`` m, inside)."""

    depth: np.ndarray
    arm: np.ndarray
    link: np.ndarray
    from_tip: np.ndarray
    point: np.ndarray


@dataclass(frozen=True)
class Case:
    """A kinematic problem on a grid: the tip of ``arms[i]`` must reach ``targets[i]`` (m).

    Solutions: position cost ``sum_i ||p_i - targets[i]||^2 <= epsilon = tolerance**2``.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.one_dof(4)
    >>> case.num_qubits, round(case.epsilon, 9), case.reach
    (8, 2.5e-05, 2.0)
    """

    name: str
    grid: Grid
    arms: tuple[PlanarArm, ...]
    targets: np.ndarray
    tolerance: float
    cost: Cost
    description: str = ""
    grasp_object: tuple[tuple[float, float], float] | None = None  # (centre m, radius m)
    friction: float = 0.5

    def __post_init__(self) -> None:
        instance(self.grid, "grid", Grid, "qkinlib.encoding.Grid")
        if not isinstance(self.arms, tuple) or not all(isinstance(a, PlanarArm) for a in self.arms):
            raise TypeError(f"arms must be a tuple of PlanarArm, got {describe(self.arms)}")
        instance(self.cost, "cost", Cost, "qkinlib.cost.Cost")
        if self.cost.grid != self.grid:
            raise ValueError(f"cost is defined on {self.cost.grid!r}, not on {self.grid!r}")
        targets = array(self.targets, "targets", shape=self._targets_shape(), unit="m")
        object.__setattr__(self, "targets", frozen(targets))
        tolerance = real(self.tolerance, "tolerance", low=0.0, low_open=True, unit="m")
        if tolerance > self.reach:
            raise ValueError(
                f"tolerance must be below the arm's reach of {self.reach:g} m, got {tolerance:g} m "
                "(it is a distance in m: 0.005 for 5 mm); every configuration would be a solution"
            )
        object.__setattr__(self, "tolerance", tolerance)
        object.__setattr__(self, "friction", real(self.friction, "friction", low=0.0))

    def _targets_shape(self) -> tuple[int, int]:
        return (len(self.arms), 2)  # one planar point per arm

    @property
    def reach(self) -> float:
        """The longest reach of the arms from their bases (m); ``inf`` without arms."""
        return max((arm.reach(self.grid) for arm in self.arms), default=float("inf"))

    @property
    def epsilon(self) -> float:
        """Oracle threshold in cost units (m^2): ``tolerance**2``."""
        return self.tolerance**2

    @property
    def num_qubits(self) -> int:
        """Total qubits N of the case's grid."""
        return self.grid.num_qubits

    def end_effectors(self, values) -> np.ndarray:
        """Analytic end-effector positions of every arm, shape ``(n, arms, 2)`` in m."""
        z = self.grid._configurations(values)
        return np.stack([_fk(*arm._joint_values(self.grid, z), arm.base) for arm in self.arms], -2)

    def cost_from_positions(self, positions) -> np.ndarray:
        """Position cost (m^2) from tip positions ``(n, arms, 2)`` (analytic or predicted)."""
        p = array(positions, "positions", unit="m")
        if p.shape[-2:] != (len(self.arms), 2):
            raise ValueError(f"positions must have shape (n, {len(self.arms)}, 2), got {p.shape}")
        return self._position_cost(p)

    def _position_cost(self, p: np.ndarray) -> np.ndarray:
        return np.sum(np.sum((p - self.targets) ** 2, axis=-1), axis=-1)

    def position_cost(self, values) -> np.ndarray:
        """Analytic position cost (m^2) of configurations ``(n, num_axes)``."""
        return self._position_cost(self.end_effectors(values))

    def arm_clearance(self, values) -> np.ndarray:
        """Closest approach (m) between links of different arms; 0 when they touch."""
        if len(self.arms) < 2:
            raise ValueError(f"case {self.name!r} has a single arm; clearance needs two")
        return arm_clearance(self.grid, self.arms[0], self.arms[1], values)

    def object_contact(self, values) -> ObjectContact:
        """The link point of each configuration nearest the object's centre."""
        if self.grasp_object is None:
            raise ValueError(f"case {self.name!r} has no grasped object")
        z = np.atleast_2d(self.grid._configurations(values))
        centre, radius = np.asarray(self.grasp_object[0], dtype=float), self.grasp_object[1]
        found = []  # (distance to centre, arm, link, point, tip) per link
        for i, arm in enumerate(self.arms):
            j = _joints(*arm._joint_values(self.grid, z), arm.base)
            for k in range(j.shape[-2] - 1):
                point = _nearest_on_segment(centre, j[:, k, :], j[:, k + 1, :])
                found.append((np.linalg.norm(centre - point, axis=-1), i, k, point, j[:, -1, :]))
        d = np.stack([f[0] for f in found])
        best, cols = np.argmin(d, axis=0), np.arange(d.shape[1])
        point, tip = (np.stack([f[i] for f in found])[best, cols] for i in (3, 4))
        arm, link = (np.array([found[b][i] for b in best]) for i in (1, 2))
        depth, from_tip = radius - d[best, cols], np.linalg.norm(point - tip, axis=-1)
        return ObjectContact(depth, arm, link, from_tip, point)

    def object_clearance(self, values) -> np.ndarray:
        """Closest approach (m) of any link point to the object's surface; negative inside it."""
        z = self.grid._configurations(values)
        return -self.object_contact(z.reshape(-1, z.shape[-1])).depth.reshape(z.shape[:-1])

    def verify(self, values) -> Verification:
        """Check decoded configurations ``(n, num_axes)`` against analytic kinematics."""
        z = np.atleast_2d(self.grid._configurations(values))
        p = self.end_effectors(z)
        c = self._position_cost(p)
        extra = {}
        if self.grasp_object is not None:
            centre = np.asarray(self.grasp_object[0], dtype=float)
            extra["clearance"] = self.arm_clearance(z)
            extra["force_closure"] = _force_closure(p[:, 0], p[:, 1], centre, self.friction)
            extra["object_clearance"] = self.object_clearance(z)
        return Verification(c, np.sqrt(c), c <= self.epsilon, **extra)


def arm_clearance(grid: Grid, arm_a: PlanarArm, arm_b: PlanarArm, values) -> np.ndarray:
    """Closest approach (m) between any link of ``arm_a`` and any link of ``arm_b``."""
    a, b = arm_a.joints(grid, values), arm_b.joints(grid, values)
    sa = [(a[..., i, :], a[..., i + 1, :]) for i in range(a.shape[-2] - 1)]
    sb = [(b[..., j, :], b[..., j + 1, :]) for j in range(b.shape[-2] - 1)]
    return np.minimum.reduce([_segment_distance(*p, *q) for p in sa for q in sb])
