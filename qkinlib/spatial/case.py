"""A spatial arm reaching a full SE(3) pose, as a :class:`~qkinlib.cases.Case`, with obstacles.

The cost of ``q`` is Eq. (1) with the Table I observables (m^2),
``||p(q) - p_t||^2 + alpha_R d_R(R(q), R_t)^2 [+ w_m (-manipulability)] [+ w_c d_min^-2]``,
``d_R`` the SO(3) geodesic (rad), on a grid of the joint limits; the oracle marks
``c <= tolerance**2``. The default ``alpha_R = (tolerance / orientation_tolerance)**2``
makes the pose part ``(e_p / tolerance)^2 + (e_R / orientation_tolerance)^2 <= 1``.
The case's observable (``end_effectors``) is ``(n, 1, 12)``: position (m), then the rotation
row by row; ``verify`` returns :class:`PoseVerification`; its marked set is counted exactly
by splitting the chain (``qkinlib.spatial.count``). Obstacles are spheres and capsules;
links are capsules of ``link_radius`` around consecutive joint origins, and the closest
points of two segments follow Ericson, *Real-Time Collision Detection* (2005), 5.1.9.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from ..cases import Case, Verification
from ..cost import Cost, OrientationTerm, PositionTerm, Term, collision_cost, manipulability_cost
from ..validation import array, generator, integer, real
from .chain import SpatialChain, _check_pose, _geodesic, _trace_against, from_toolbox
from .count import split_count

_BATCH = 1 << 15  # configurations per forward-kinematics pass (bounds temporary memory)
_DEGENERATE = 1e-18  # m^2: a segment shorter than 1e-9 m is a point


@dataclass(frozen=True)
class Sphere:
    """A sphere of ``radius`` (m) at ``centre`` (m, ``(3,)``).

    Examples
    --------
    >>> Sphere((0.5, 0.0, 0.3), 0.1).radius
    0.1
    """

    centre: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        c = array(self.centre, "centre", shape=(3,), unit="m")
        object.__setattr__(self, "centre", tuple(float(x) for x in c))
        object.__setattr__(self, "radius", real(self.radius, "radius", low=0.0, unit="m"))

    def _segment(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.centre), np.asarray(self.centre)


@dataclass(frozen=True)
class Capsule:
    """Points within ``radius`` (m) of the segment from ``a`` to ``b`` (m, ``(3,)`` each).

    Examples
    --------
    >>> Capsule((0, 0, 0), (0, 0, 1), 0.05).b
    (0.0, 0.0, 1.0)
    """

    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        for end in ("a", "b"):
            v = array(getattr(self, end), end, shape=(3,), unit="m")
            object.__setattr__(self, end, tuple(float(x) for x in v))
        object.__setattr__(self, "radius", real(self.radius, "radius", low=0.0, unit="m"))

    def _segment(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.a), np.asarray(self.b)


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.sum(u * v, axis=-1)


def _segment_distance(p1, q1, p2, q2) -> np.ndarray:
    """Distance (m) between segments ``[p1, q1]`` and ``[p2, q2]``, each ``(..., 3)``."""
    p1, q1, p2, q2 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (p1, q1, p2, q2)))
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f, c, b = _dot(d1, d1), _dot(d2, d2), _dot(d2, r), _dot(d1, r), _dot(d1, d2)
    point1, point2 = a <= _DEGENERATE, e <= _DEGENERATE
    safe_a, safe_e = np.where(point1, 1.0, a), np.where(point2, 1.0, e)
    denom = a * e - b * b
    s = np.where(denom > 0, np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0), 0, 1), 0.0)
    t = (b * s + f) / safe_e
    s = np.where(
        t < 0, np.clip(-c / safe_a, 0, 1), np.where(t > 1, np.clip((b - c) / safe_a, 0, 1), s)
    )
    t = np.clip(t, 0, 1)
    s = np.where(point1, 0.0, np.where(point2, np.clip(-c / safe_a, 0, 1), s))
    t = np.where(point2, 0.0, np.where(point1, np.clip(f / safe_e, 0, 1), t))
    gap = (p1 + d1 * s[..., None]) - (p2 + d2 * t[..., None])
    return np.sqrt(_dot(gap, gap))


class _LastFeatures:
    """One-entry, per-thread cache of the pose features of the last batch of values.

    The position and orientation terms read the same forward kinematics, one after the
    other on the same values; the key is a copy of the values, so a changed array is
    never reused.
    """

    def __init__(self):
        self._local = threading.local()

    def __getstate__(self):
        return {}

    def __setstate__(self, state):
        self._local = threading.local()

    def get(self, values: np.ndarray, compute):
        key = getattr(self._local, "key", None)
        if key is None or key.shape != values.shape or not np.array_equal(key, values):
            self._local.key, self._local.features = values.copy(), compute(values)
        return self._local.features


@dataclass(frozen=True)
class PoseVerification(Verification):
    """:class:`~qkinlib.cases.Verification` of a pose, plus its parts (arrays ``(n,)``).

    ``position_error`` (m) and ``orientation_error`` (rad, SO(3) geodesic); ``clearance``
    (m) is set when the case has obstacles.
    """

    position_error: np.ndarray | None = None
    orientation_error: np.ndarray | None = None


@dataclass(frozen=True, kw_only=True)
class SpatialCase(Case):
    """A spatial chain reaching ``target_pose`` (4x4, m) on a joint grid; see the module.

    Made by :func:`spatial_case`. Besides the :class:`~qkinlib.cases.Case` fields:
    ``chain``, ``target_pose`` (4, 4), ``alpha_R`` (m^2/rad^2), ``obstacles`` and
    ``link_radius`` (m).

    Examples
    --------
    >>> arm = SpatialChain.from_ets([("Rz", "q"), ("tx", 0.5), ("Ry", "q"), ("tx", 0.5)])
    >>> case = spatial_case(arm, arm.fkine([0.3, 0.2]), 5)
    >>> check = case.verify([[0.3, 0.2], [0.3, 0.3]])
    >>> check.within_tolerance.tolist(), check.orientation_error.round(3).tolist()
    ([True, False], [0.0, 0.1])
    """

    chain: SpatialChain
    target_pose: np.ndarray
    alpha_R: float
    obstacles: tuple[Sphere | Capsule, ...] = ()
    link_radius: float = 0.0
    _features: _LastFeatures = field(default_factory=_LastFeatures, repr=False, compare=False)

    def _targets_shape(self) -> tuple[int, int]:
        return (1, 3)

    def _pose_features(self, values) -> np.ndarray:
        """Position (m) and row-major rotation of each configuration, ``(n, 12)``."""
        return self._features.get(np.asarray(values, dtype=float), self._compute_features)

    def _compute_features(self, z: np.ndarray) -> np.ndarray:
        q = z.reshape(-1, self.chain.n)
        out = np.empty((q.shape[0], 12))
        for start in range(0, q.shape[0], _BATCH):
            F, _ = self.chain._frames(q[start : start + _BATCH])
            out[start : start + _BATCH, :3] = F[:, 3, :].T
            out[start : start + _BATCH, 3:] = F[:, :3, :].reshape(9, -1).T
        return out

    def _position(self, f: np.ndarray) -> np.ndarray:
        t = self.target_pose[:3, 3]
        return (f[..., 0] - t[0]) ** 2 + (f[..., 1] - t[1]) ** 2 + (f[..., 2] - t[2]) ** 2

    def _orientation(self, f: np.ndarray) -> np.ndarray:
        R = np.moveaxis(f[..., 3:].reshape(f.shape[:-1] + (3, 3)), (-2, -1), (0, 1))
        trace = _trace_against(R.reshape(3, 3, -1), self.target_pose[:3, :3])
        return (_geodesic(trace) ** 2).reshape(f.shape[:-1])

    def end_effectors(self, values) -> np.ndarray:
        """The pose observable ``(n, 1, 12)``: position (m), then the rotation row by row."""
        return self._pose_features(values)[:, None, :]

    def cost_from_positions(self, positions) -> np.ndarray:
        """Pose cost ``||p - p_t||^2 + alpha_R d_R^2`` (m^2) from features ``(n, 1, 12)``."""
        f = np.asarray(positions, dtype=float)[..., 0, :]
        return self._position(f) + self.alpha_R * self._orientation(f)

    def poses(self, values) -> np.ndarray:
        """End-effector poses ``(n, 4, 4)`` (m) of configurations ``(n, joints)``."""
        return self.chain.fkine(values)

    def _clearance(self, values) -> np.ndarray:
        """Smallest link-to-obstacle surface distance (m) of configurations ``(n, joints)``."""
        pts = self.chain._link_points(np.asarray(values, dtype=float))
        best = np.full(pts.shape[:-2], np.inf)
        for obstacle in self.obstacles:
            a, b = obstacle._segment()
            d = _segment_distance(pts[..., :-1, :], pts[..., 1:, :], a, b).min(axis=-1)
            best = np.minimum(best, d - obstacle.radius - self.link_radius)
        return best

    def verify(self, values) -> PoseVerification:
        """Check configurations ``(n, joints)`` with analytic forward kinematics."""
        z = np.atleast_2d(self.chain._check_q(values))
        f = self._pose_features(z)
        pos, rot = self._position(f), self._orientation(f)
        c = pos + self.alpha_R * rot
        return PoseVerification(
            c, np.sqrt(c), c <= self.epsilon,
            clearance=self._clearance(z) if self.obstacles else None,
            position_error=np.sqrt(pos), orientation_error=np.sqrt(rot),
        )  # fmt: skip

    def structured_count(self, space, epsilon: float, *, executor=None, progress=None):
        """The exact split-chain count of the marked set, or ``None`` (``progress`` ignored)."""
        return split_count(space, epsilon, executor=executor)


def spatial_case(
    chain, target, qubits=4, *, tolerance: float = 0.005,
    orientation_tolerance: float = float(np.deg2rad(2.0)), alpha_R: float | None = None,
    manipulability_weight: float = 0.0, obstacles=(), collision_weight: float = 0.0,
    link_radius: float = 0.05, name: str | None = None,
) -> SpatialCase:  # fmt: skip
    """A case: ``chain`` reaching the pose ``target`` on a grid of ``qubits`` per joint.

    Parameters
    ----------
    chain : SpatialChain or Robotics Toolbox model
        The arm (a Toolbox model goes through :func:`from_toolbox`).
    target : array_like, shape (4, 4), or spatialmath ``SE3``
        Target pose (m); its rotation orthonormal with determinant +1.
    qubits : int or sequence of int
        Qubits per joint; the grid spans the joint limits.
    tolerance, orientation_tolerance : float
        Position (m, ``epsilon = tolerance**2``) and orientation (rad) tolerances.
    alpha_R : float, optional
        Orientation weight (m^2/rad^2, >= 0); default ``(tolerance / orientation_tolerance)**2``.
    manipulability_weight : float
        Weight (m^2) of ``-manipulability``, default 0.
    obstacles : sequence of Sphere or Capsule
        With any, clearance is verified and a term ``d_min^-2`` of weight
        ``collision_weight`` (m^4) is attached; links are capsules of ``link_radius`` (m).
    name : str, optional
        Default ``"spatial_<robot>"``.

    Examples
    --------
    >>> arm = SpatialChain.from_ets([("Rz", "q"), ("tx", 0.5), ("Ry", "q"), ("tx", 0.5)])
    >>> case = spatial_case(arm, arm.fkine([0.3, 0.2]), 6)
    >>> case.num_qubits, case.grid.names
    (12, ('q1', 'q2'))
    """
    chain = chain if isinstance(chain, SpatialChain) else from_toolbox(chain)
    pose = _check_pose(target, "target")
    tol = real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")
    tol_r = real(orientation_tolerance, "orientation_tolerance", low=0.0, low_open=True, unit="rad")
    alpha = (
        (tol / tol_r) ** 2
        if alpha_R is None
        else real(alpha_R, "alpha_R", low=0.0, unit="m^2/rad^2")
    )
    w_m = real(manipulability_weight, "manipulability_weight", unit="m^2")
    w_c = real(collision_weight, "collision_weight", low=0.0, unit="m^4")
    radius = real(link_radius, "link_radius", low=0.0, unit="m")
    obstacles = tuple(obstacles)
    for i, ob in enumerate(obstacles):
        if not isinstance(ob, (Sphere, Capsule)):
            raise TypeError(f"obstacles[{i}] must be a Sphere or Capsule, got {type(ob).__name__}")
    grid = chain.grid(qubits)
    case: SpatialCase | None = None  # the terms read the case, built below
    targets = pose[None, :3, 3].copy()

    def features(values):
        return case._pose_features(values)

    terms = [
        PositionTerm("position", 1.0, lambda v: case._position(features(v)), targets=targets),
        OrientationTerm("orientation", alpha, lambda v: case._orientation(features(v))),
        Term("manipulability", w_m, lambda v: manipulability_cost(chain.manipulability(v))),
    ]
    if obstacles:
        terms.append(Term("collision", w_c, lambda v: collision_cost(case._clearance(v))))
    case = SpatialCase(
        name or f"spatial_{chain.name}", grid, (), targets, tol, Cost(grid, tuple(terms)),
        f"{chain.name} reaching a full SE(3) pose ({chain.n} joints)", chain=chain,
        target_pose=pose, alpha_R=alpha, obstacles=obstacles, link_radius=radius,
    )  # fmt: skip
    return case


def random_reachable_poses(chain, count: int, *, seed=None) -> tuple[np.ndarray, np.ndarray]:
    """``count`` reachable targets: ``(poses (count, 4, 4) m, q (count, n))``, q uniform in qlim.

    Examples
    --------
    >>> poses, q = random_reachable_poses(SpatialChain.from_ets([("Rz", "q")]), 3, seed=1)
    >>> poses.shape, q.shape
    ((3, 4, 4), (3, 1))
    """
    chain = chain if isinstance(chain, SpatialChain) else from_toolbox(chain)
    q = chain._random(generator(seed), integer(count, "count", low=1))
    return chain.fkine(q), q
