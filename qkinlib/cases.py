"""The paper's case studies (tolerance 5 mm, angles on ``[0, 2 pi)``), and any planar arm."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import cost as observables
from .cost import Cost, OrientationTerm, PositionTerm, Term
from .encoding import Axis, Grid
from .kinematics import _fk, _gravity_torques, _jacobian, _manipulability
from .problem import CONTACT_ROUNDING, Case, PlanarArm, Verification, arm_clearance  # noqa: F401
from .validation import array, integer, real

__all__ = ["one_dof", "two_dof", "dual_arm", "planar_chain", "planar_arm"]

TWO_PI = 2.0 * np.pi
LENGTH_BOUNDS = (0.1, 2.0)  # m
DEFAULT_TOLERANCE = 0.005  # m
ONE_DOF_TARGET = (float(np.cos(np.pi / 3)), float(np.sin(np.pi / 3)))  # m; unit circle at pi/3 rad


def _angle_axis(name: str, qubits: int) -> Axis:
    return Axis(name, 0.0, TWO_PI, qubits, periodic=True, unit="rad")


def _length_axis(name: str, qubits: int) -> Axis:
    return Axis(name, *LENGTH_BOUNDS, qubits, unit="m")


def _tolerance(tolerance: float) -> float:
    return real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")


def _target(target, name: str = "target") -> np.ndarray:
    # |t| <= 1e100 m: a squared position error of such a target still fits a float
    return array(target, name, shape=(2,), low=-1e100, high=1e100, unit="m")


def _qubits(qubits) -> int:
    return integer(qubits, "qubits", low=1, high=30)


def _position_term(arms: Sequence[PlanarArm], grid: Grid, targets: np.ndarray) -> Term:
    def position(values):
        p = np.stack([_fk(*arm._joint_values(grid, values), arm.base) for arm in arms], axis=-2)
        return np.sum(np.sum((p - targets) ** 2, axis=-1), axis=-1)

    return PositionTerm("position", 1.0, position, targets=targets)


def _planar_terms(arm: PlanarArm, grid: Grid, heading: float, masses, weights) -> tuple:
    """Orientation (tip heading against ``heading``, rad^2), manipulability and energy."""

    def orientation(values):
        q, _ = arm._joint_values(grid, values)
        d = np.angle(np.exp(1j * (np.sum(q, axis=-1) - heading)))  # planar d_R
        return d**2

    def dexterity(values):
        return 0.0 - _manipulability(_jacobian(*arm._joint_values(grid, values)))

    def energy(values):
        q, l = arm._joint_values(grid, values)
        return observables.energy_cost(_gravity_torques(q, l, np.broadcast_to(masses, q.shape)))

    w_o, w_m, w_e = weights
    terms = (Term("manipulability", w_m, dexterity), Term("energy", w_e, energy))
    return (OrientationTerm("orientation", w_o, orientation), *terms)


def one_dof(
    qubits: int = 9, *, target=ONE_DOF_TARGET, tolerance: float = DEFAULT_TOLERANCE
) -> Case:
    """1-DoF arm (Section IV.A): grid ``[l1, theta1]``, ``qubits`` each, ``p = l1 (cos, sin)``.

    The default target is on the unit circle at pi/3 rad, 4.1 mm from the grid at 9 qubits.

    Examples
    --------
    >>> case = one_dof(2)
    >>> case.grid, case.targets.round(3), case.tolerance
    (Grid(l1:2q, theta1:2q; 4 qubits), array([[0.5  , 0.866]]), 0.005)
    """
    qubits, t, tolerance = _qubits(qubits), _target(target), _tolerance(tolerance)
    grid = Grid([_length_axis("l1", qubits), _angle_axis("theta1", qubits)])
    arms = (PlanarArm(("theta1",), ("l1",)),)
    cost = Cost(grid, (_position_term(arms, grid, t[None, :]),))
    description = "1-DoF arm: link length and joint angle reaching a point on the unit circle"
    return Case("one_dof", grid, arms, t[None, :], tolerance, cost, description)


def two_dof(
    qubits: int = 9,
    *,
    target=(1.2, 0.8),
    tolerance: float = DEFAULT_TOLERANCE,
    masses: tuple[float, float] = (1.0, 1.0),
) -> Case:
    """Planar 2R arm (Section IV.B): grid ``[theta1, theta2, l1, l2]``; Table I terms at weight 0.

    Examples
    --------
    >>> [(t.name, t.weight) for t in two_dof(2).cost.terms]
    [('position', 1.0), ('orientation', 0.0), ('manipulability', 0.0), ('energy', 0.0)]
    """
    qubits, t, tolerance = _qubits(qubits), _target(target), _tolerance(tolerance)
    masses = array(masses, "masses", shape=(2,), low=0.0, unit="kg")
    names = ("theta1", "theta2", "l1", "l2")
    axes = [_angle_axis(n, qubits) for n in names[:2]]
    grid = Grid(axes + [_length_axis(n, qubits) for n in names[2:]])
    arm = PlanarArm(names[:2], names[2:])
    extra = _planar_terms(arm, grid, np.arctan2(t[1], t[0]), masses, (0.0, 0.0, 0.0))
    cost = Cost(grid, (_position_term((arm,), grid, t[None, :]), *extra))
    description = "planar 2R arm: link lengths and joint angles reaching a target"
    return Case("two_dof", grid, (arm,), t[None, :], tolerance, cost, description)


def dual_arm(
    qubits: int = 9,
    *,
    lengths: tuple[float, float] = (0.5, 0.4),
    base_separation: float = 1.2,
    object_centre=(0.0, 0.5),
    object_radius: float = 0.15,
    tolerance: float = DEFAULT_TOLERANCE,
    friction: float = 0.5,
) -> Case:
    """Dual-arm grasp (Section IV.C): two 2R arms touch a circle at antipodal points.

    Examples
    --------
    >>> case = dual_arm(2)
    >>> case.num_qubits, [arm.base for arm in case.arms]
    (8, [(-0.6, 0.0), (0.6, 0.0)])
    """
    qubits = _qubits(qubits)
    lengths = tuple(float(x) for x in array(lengths, "lengths", shape=(2,), low=0.0, low_open=True))
    c = _target(object_centre, "object_centre")
    object_radius = real(object_radius, "object_radius", low=0.0, low_open=True, unit="m")
    base_separation = real(base_separation, "base_separation", low=0.0, low_open=True, unit="m")
    if base_separation <= 2 * object_radius:
        raise ValueError(
            f"base_separation must exceed the object's diameter {2 * object_radius} m, "
            f"got {base_separation} m"
        )
    tolerance, friction = _tolerance(tolerance), real(friction, "friction", low=0.0)
    grid = Grid([_angle_axis(n, qubits) for n in ("theta11", "theta12", "theta21", "theta22")])
    h = base_separation / 2
    arms = tuple(PlanarArm(grid.names[i : i + 2], lengths, (x, 0.0)) for i, x in ((0, -h), (2, h)))
    targets = np.array([c - [object_radius, 0.0], c + [object_radius, 0.0]])
    for arm, contact in zip(arms, targets):
        if not abs(lengths[0] - lengths[1]) <= np.hypot(*(contact - arm.base)) <= sum(lengths):
            raise ValueError(f"contact {contact} is outside the reach of the arm at {arm.base}")

    def collision(values):
        return observables.collision_cost(arm_clearance(grid, *arms, values))

    cost = Cost(grid, (_position_term(arms, grid, targets), Term("collision", 0.0, collision)))
    description = "two 2R arms grasping a circle at antipodal contact points"
    grasp = ((float(c[0]), float(c[1])), float(object_radius))
    return Case("dual_arm", grid, arms, targets, tolerance, cost, description, grasp, friction)


def _fixed_arm(lengths, qubits, t, tolerance, base, name, description, extra=()) -> Case:
    grid = Grid([_angle_axis(f"theta{i + 1}", qubits) for i in range(len(lengths))])
    arm = PlanarArm(tuple(grid.names), tuple(float(x) for x in lengths), base)
    terms = (_position_term((arm,), grid, t[None, :]),) + tuple(f(arm, grid) for f in extra)
    return Case(name, grid, (arm,), t[None, :], tolerance, Cost(grid, terms), description)


def planar_arm(
    lengths: Sequence[float] = (0.5, 0.4, 0.3),
    qubits: int = 6,
    target=(0.6, 0.4),
    tolerance: float = 0.01,
    *,
    base=(0.0, 0.0),
    orientation: float = 0.0,
    heading: float | None = None,
    manipulability: float = 0.0,
    energy: float = 0.0,
    masses: float | Sequence[float] = 1.0,
    name: str = "planar_arm",
) -> Case:
    """A planar arm of fixed ``lengths`` (m) whose joint angles are searched, Table I weighted.

    Examples
    --------
    >>> case = planar_arm(lengths=(0.5, 0.4, 0.3), qubits=6, target=(0.6, 0.4), tolerance=0.01)
    >>> case.grid, case.reach, type(case.cost.terms[0]).__name__
    (Grid(theta1:6q, theta2:6q, theta3:6q; 18 qubits), 1.2, 'PositionTerm')
    """
    lengths = array(lengths, "lengths", ndim=1, min_size=1, low=0.0, low_open=True, unit="m")
    qubits, t, tolerance = _qubits(qubits), _target(target), _tolerance(tolerance)
    b = array(base, "base", shape=(2,), unit="m")
    w = [real(orientation, "orientation"), real(manipulability, "manipulability")]
    w.append(real(energy, "energy"))
    masses = np.broadcast_to(array(masses, "masses", low=0.0, unit="kg"), lengths.shape)
    if heading is None:
        heading = np.arctan2(t[1] - b[1], t[0] - b[0])
    heading = real(heading, "heading", unit="rad")
    if np.hypot(*(t - b)) > lengths.sum():
        raise ValueError(
            f"target is {np.hypot(*(t - b)):g} m from the base, beyond the arm's reach of "
            f"{lengths.sum():g} m"
        )

    def extra(i):
        return lambda arm, grid: _planar_terms(arm, grid, heading, masses, w)[i]

    description = f"planar {lengths.size}-link arm of lengths {lengths.tolist()} m"
    base = (float(b[0]), float(b[1]))
    chosen = [extra(i) for i in range(3) if w[i]]
    return _fixed_arm(lengths, qubits, t, tolerance, base, name, description, chosen)


def planar_chain(
    links: int, qubits: int = 4, *, target=None, tolerance: float | None = None
) -> Case:
    """A planar chain of ``links`` joints of ``1/links`` m, its target on the grid, for scaling.

    Examples
    --------
    >>> case = planar_chain(3)
    >>> case.name, case.num_qubits, bool(np.hypot(*case.targets[0]) <= 1.0)
    ('planar_chain_3', 12, True)
    """
    links, qubits = integer(links, "links", low=1, high=62), _qubits(qubits)
    step = TWO_PI / (1 << qubits)
    tolerance = 0.25 * step if tolerance is None else _tolerance(tolerance)
    if target is None:
        q = np.full((1, links), np.round((1.0 / links) / step) * step)
        target = _fk(q, np.full((1, links), 1.0 / links), (0.0, 0.0))[0]
    t, description = _target(target), f"planar {links}-link chain with fixed unit reach"
    name = f"planar_chain_{links}"
    return _fixed_arm([1.0 / links] * links, qubits, t, tolerance, (0.0, 0.0), name, description)
