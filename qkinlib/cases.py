"""The paper's case studies as data: grids, targets, tolerances, weights and costs.

One source of truth for notebooks, tests and benchmarks. Each factory takes the
qubits per parameter (the paper uses 9) and returns a :class:`Case`.

Choices the paper leaves open, made here once:

* **Tolerance.** The paper sets the admissible position error to 1-5 mm. Every case
  uses ``tolerance = 5 mm`` by default and marks ``cost <= epsilon`` with
  ``epsilon = tolerance**2`` (cost in m^2, the squared error of Eq. (7)).
* **Targets and geometry.** The paper gives none; the values below are stated in each
  factory's docstring and are reachable by construction.
* **Bounds.** Joint angles are periodic on ``[0, 2*pi)``; link lengths lie in
  ``[0.1, 2.0]`` m, the range the paper quotes for its 0.0037 m bins.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import cost as observables
from .cost import Cost, PositionTerm, Term
from .encoding import Axis, Grid
from .kinematics import gravity_torques, manipulability, planar_jacobian
from .problem import CONTACT_ROUNDING, Case, PlanarArm, Verification, arm_clearance  # noqa: F401
from .validation import array, integer, real

# PlanarArm, Case, Verification and CONTACT_ROUNDING are importable from here too; they
# are defined (and documented) in qkinlib.problem.
__all__ = [
    "one_dof",
    "two_dof",
    "dual_arm",
    "planar_chain",
]

TWO_PI = 2.0 * np.pi
LENGTH_BOUNDS = (0.1, 2.0)  # m
DEFAULT_TOLERANCE = 0.005  # m
ONE_DOF_TARGET = (np.cos(np.pi / 3), np.sin(np.pi / 3))  # m; on the unit circle at pi/3 rad


def _angle_axis(name: str, qubits: int) -> Axis:
    return Axis(name, 0.0, TWO_PI, qubits, periodic=True, unit="rad")


def _length_axis(name: str, qubits: int) -> Axis:
    return Axis(name, *LENGTH_BOUNDS, qubits, unit="m")


def _check_tolerance(tolerance: float) -> float:
    return real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")


def _check_target(target, name: str = "target") -> np.ndarray:
    # |t| <= 1e100 m: a squared position error of such a target still fits a float
    return array(target, name, shape=(2,), low=-1e100, high=1e100, unit="m")


def _check_qubits(qubits) -> int:
    return integer(qubits, "qubits", low=1, high=30)


def _position_term(case_arms: Sequence[PlanarArm], grid: Grid, targets: np.ndarray) -> Term:
    def position(values):
        p = np.stack([arm.end_effector(grid, values) for arm in case_arms], axis=-2)
        return np.sum(observables.position_error(p, targets), axis=-1)

    return PositionTerm("position", 1.0, position, targets=targets)


def one_dof(
    qubits: int = 9,
    *,
    target=ONE_DOF_TARGET,
    tolerance: float = DEFAULT_TOLERANCE,
) -> Case:
    """1-DoF arm (Section IV.A): ``l1`` and ``theta1`` with ``p = l1 (cos, sin)`` at the target.

    Grid ``[l1, theta1]``, ``qubits`` each; the default target lies on the unit
    circle at pi/3 rad (solution ``l1 = 1 m``). At 9 qubits its nearest grid point
    is 4.1 mm away; the worst case over the unit circle (the covering radius) is
    6.1 mm, so a 5 mm tolerance does not guarantee a solution for every target.

    Examples
    --------
    >>> case = one_dof(2)
    >>> case.grid
    Grid(l1:2q, theta1:2q; 4 qubits)
    >>> case.targets.round(3), case.tolerance
    (array([[0.5  , 0.866]]), 0.005)
    >>> one_dof().num_qubits  # the paper's 9 qubits per parameter
    18
    """
    qubits = _check_qubits(qubits)
    t = _check_target(target)
    tolerance = _check_tolerance(tolerance)
    grid = Grid([_length_axis("l1", qubits), _angle_axis("theta1", qubits)])
    arms = (PlanarArm(("theta1",), ("l1",)),)
    targets = t[None, :]
    cost = Cost(grid, (_position_term(arms, grid, targets),))
    return Case(
        "one_dof",
        grid,
        arms,
        targets,
        tolerance,
        cost,
        "1-DoF arm: link length and joint angle reaching a point on the unit circle",
    )


def two_dof(
    qubits: int = 9,
    *,
    target=(1.2, 0.8),
    tolerance: float = DEFAULT_TOLERANCE,
    masses: tuple[float, float] = (1.0, 1.0),
) -> Case:
    """Planar 2R arm (Section IV.B): link lengths and joint angles reaching a target.

    Grid ``[theta1, theta2, l1, l2]`` (the paper's ``z = [q, l]``), ``qubits`` each:
    ``4 * qubits`` qubits, 36 at the paper's 9. Default target ``(1.2, 0.8)`` m.
    Besides the position term (weight 1), the other planar Table I observables are
    attached with weight 0 so notebooks can weight them in: orientation of the tip
    against the target direction, manipulability, gravity-torque energy with point
    masses ``masses`` (kg) at the link midpoints.

    Examples
    --------
    >>> case = two_dof(2)
    >>> case.grid
    Grid(theta1:2q, theta2:2q, l1:2q, l2:2q; 8 qubits)
    >>> [(t.name, t.weight) for t in case.cost.terms]
    [('position', 1.0), ('orientation', 0.0), ('manipulability', 0.0), ('energy', 0.0)]
    """
    qubits = _check_qubits(qubits)
    t = _check_target(target)
    tolerance = _check_tolerance(tolerance)
    masses = array(masses, "masses", shape=(2,), low=0.0, unit="kg")
    grid = Grid(
        [
            _angle_axis("theta1", qubits),
            _angle_axis("theta2", qubits),
            _length_axis("l1", qubits),
            _length_axis("l2", qubits),
        ]
    )
    arm = PlanarArm(("theta1", "theta2"), ("l1", "l2"))
    targets = t[None, :]

    def orientation(values):
        q, _ = arm.joint_values(grid, values)
        heading = np.sum(q, axis=-1)
        d = np.angle(np.exp(1j * (heading - np.arctan2(t[1], t[0]))))  # planar d_R
        return d**2

    def dexterity(values):
        return observables.manipulability_cost(
            manipulability(planar_jacobian(*arm.joint_values(grid, values)))
        )

    def energy(values):
        q, l = arm.joint_values(grid, values)
        return observables.energy_cost(gravity_torques(q, l, masses))

    terms = (
        _position_term((arm,), grid, targets),
        Term("orientation", 0.0, orientation),
        Term("manipulability", 0.0, dexterity),
        Term("energy", 0.0, energy),
    )
    return Case(
        "two_dof",
        grid,
        (arm,),
        targets,
        tolerance,
        Cost(grid, terms),
        "planar 2R arm: link lengths and joint angles reaching a target",
    )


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

    Bases at ``(-base_separation/2, 0)`` and ``(+base_separation/2, 0)`` m, links of
    ``lengths`` m on both arms, a circle of ``object_radius`` m at ``object_centre``.
    The ideal contacts are the circle's leftmost and rightmost points. Grid
    ``[theta11, theta12, theta21, theta22]``, ``qubits`` each (36 at the paper's 9).
    A collision term ``d_min^-2`` between the arms is attached with weight 0.

    Examples
    --------
    >>> case = dual_arm(2)
    >>> case.num_qubits, [arm.base for arm in case.arms]
    (8, [(-0.6, 0.0), (0.6, 0.0)])
    >>> case.targets  # leftmost and rightmost points of the circle (m)
    array([[-0.15,  0.5 ],
           [ 0.15,  0.5 ]])
    """
    qubits = _check_qubits(qubits)
    lengths = tuple(float(x) for x in array(lengths, "lengths", shape=(2,), low=0.0, low_open=True))
    c = _check_target(object_centre, "object_centre")
    object_radius = real(object_radius, "object_radius", low=0.0, low_open=True, unit="m")
    base_separation = real(base_separation, "base_separation", low=0.0, low_open=True, unit="m")
    if base_separation <= 2 * object_radius:
        raise ValueError(
            f"base_separation must exceed the object's diameter {2 * object_radius} m, "
            f"got {base_separation} m"
        )
    tolerance = _check_tolerance(tolerance)
    friction = real(friction, "friction", low=0.0)
    grid = Grid([_angle_axis(n, qubits) for n in ("theta11", "theta12", "theta21", "theta22")])
    h = base_separation / 2
    arms = (
        PlanarArm(("theta11", "theta12"), tuple(lengths), (-h, 0.0)),
        PlanarArm(("theta21", "theta22"), tuple(lengths), (h, 0.0)),
    )
    targets = np.array([c - [object_radius, 0.0], c + [object_radius, 0.0]])
    for arm, contact in zip(arms, targets):
        reach = np.hypot(*(contact - arm.base))
        if not abs(lengths[0] - lengths[1]) <= reach <= sum(lengths):
            raise ValueError(
                f"contact point {contact} is outside the reach of the arm at {arm.base}"
            )

    def collision(values):
        return observables.collision_cost(arm_clearance(grid, *arms, values))

    terms = (_position_term(arms, grid, targets), Term("collision", 0.0, collision))
    return Case(
        "dual_arm",
        grid,
        arms,
        targets,
        tolerance,
        Cost(grid, terms),
        "two 2R arms grasping a circle at antipodal contact points",
        grasp_object=((float(c[0]), float(c[1])), float(object_radius)),
        friction=friction,
    )


def planar_chain(
    links: int,
    qubits: int = 4,
    *,
    target=None,
    tolerance: float | None = None,
) -> Case:
    """A planar chain of ``links`` revolute joints with fixed lengths ``1/links`` m.

    For scaling studies: only joint angles are searched (``links * qubits`` qubits).
    Default target: the tip of the configuration with every joint at 1 rad / links
    snapped to the grid, so at least one grid point is exact; default tolerance: the
    tip displacement of a quarter angular step at full reach (m).

    Examples
    --------
    >>> case = planar_chain(3)
    >>> case.name, case.num_qubits
    ('planar_chain_3', 12)
    >>> bool(np.hypot(*case.targets[0]) <= 1.0)  # inside the unit reach
    True
    """
    links = integer(links, "links", low=1, high=62)
    qubits = _check_qubits(qubits)
    if tolerance is not None:
        tolerance = _check_tolerance(tolerance)
    if target is not None:
        target = _check_target(target)
    grid = Grid([_angle_axis(f"theta{i + 1}", qubits) for i in range(links)])
    lengths = tuple([1.0 / links] * links)
    arm = PlanarArm(tuple(grid.names), lengths)
    if target is None:
        step = grid.axes[0].resolution
        q0 = np.full((1, links), np.round((1.0 / links) / step) * step)
        target = arm.end_effector(grid, q0)[0]
    if tolerance is None:
        tolerance = 0.25 * grid.axes[0].resolution
    t = _check_target(target)
    targets = t[None, :]
    cost = Cost(grid, (_position_term((arm,), grid, targets),))
    return Case(
        f"planar_chain_{links}",
        grid,
        (arm,),
        targets,
        tolerance,
        cost,
        f"planar {links}-link chain with fixed unit reach",
    )
