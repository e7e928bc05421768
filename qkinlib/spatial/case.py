"""A spatial arm reaching a full SE(3) pose, as a :class:`~qkinlib.problem.Case`.

Cost (m^2): ``||p(q) - p_t||^2 + alpha_R d_R(R(q), R_t)^2 [+ w_m (-manipulability)]``, ``d_R``
the SO(3) geodesic (rad); the oracle marks ``c <= tolerance**2``. The observable is
``(n, 1, 12)``: position (m), then the rotation row by row. Counted exactly by
:mod:`qkinlib.spatial.count`.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from ..budget import require_memory
from ..cases import Case, Verification
from ..cost import Cost, OrientationTerm, PositionTerm, Term, manipulability_cost
from ..validation import generator, integer, real
from .chain import SpatialChain, _check_pose, _geodesic, _trace_against, from_toolbox
from .count import _split_count

_BATCH = 1 << 15  # configurations per forward-kinematics pass (bounds temporary memory)


def _as_chain(chain) -> SpatialChain:
    try:
        return chain if isinstance(chain, SpatialChain) else from_toolbox(chain)
    except TypeError:
        what = type(chain).__name__
        raise TypeError(f"chain must be a SpatialChain or a Toolbox model, got {what}") from None


class _LastFeatures(threading.local):
    """Per-thread cache of the last batch's pose features, keyed by a copy of the values."""

    key = features = None

    def __reduce__(self):
        return _LastFeatures, ()


@dataclass(frozen=True)
class PoseVerification(Verification):
    """A :class:`~qkinlib.problem.Verification` plus the pose errors ``(n,)`` (m, rad)."""

    position_error: np.ndarray | None = None
    orientation_error: np.ndarray | None = None


@dataclass(frozen=True, kw_only=True)
class SpatialCase(Case):
    """A chain reaching ``target_pose`` (4x4, m) on a joint grid, made by :func:`spatial_case`.

    Besides the :class:`~qkinlib.problem.Case` fields: ``chain``, ``target_pose`` and
    ``alpha_R`` (m^2/rad^2).
    """

    chain: SpatialChain
    target_pose: np.ndarray
    alpha_R: float
    _features: _LastFeatures = field(default_factory=_LastFeatures, repr=False, compare=False)

    def _targets_shape(self) -> tuple[int, int]:
        return (1, 3)

    def _pose_features(self, values) -> np.ndarray:
        """Position (m) and row-major rotation of each configuration, ``(n, 12)``; cached."""
        z, cache = np.asarray(values, dtype=float), self._features
        if cache.key is None or cache.key.shape != z.shape or not np.array_equal(cache.key, z):
            q = z.reshape(-1, self.chain.n)
            out = np.empty((q.shape[0], 12))
            for start in range(0, q.shape[0], _BATCH):
                F, _ = self.chain._frames(q[start : start + _BATCH])
                out[start : start + _BATCH, :3] = F[:, 3, :].T
                out[start : start + _BATCH, 3:] = F[:, :3, :].reshape(9, -1).T
            cache.key, cache.features = z.copy(), out
        return cache.features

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
        return self._position_cost(np.asarray(positions, dtype=float))

    def _position_cost(self, p: np.ndarray) -> np.ndarray:
        return self._position(p[..., 0, :]) + self.alpha_R * self._orientation(p[..., 0, :])

    def verify(self, values) -> PoseVerification:
        """Check configurations ``(n, joints)`` with analytic forward kinematics."""
        z = np.atleast_2d(self.chain._check_q(values))
        f = self._pose_features(z)
        pos, rot = self._position(f), self._orientation(f)
        c = pos + self.alpha_R * rot
        parts = dict(position_error=np.sqrt(pos), orientation_error=np.sqrt(rot))
        return PoseVerification(c, np.sqrt(c), c <= self.epsilon, **parts)

    def structured_count(self, space, epsilon: float, *, executor=None):
        """The exact split-chain count of the marked set, or ``None``."""
        return _split_count(space, epsilon, executor=executor)


def spatial_case(
    chain,
    target,
    qubits=4,
    *,
    tolerance: float = 0.005,
    orientation_tolerance: float = float(np.deg2rad(2.0)),
    alpha_R: float | None = None,
    manipulability_weight: float = 0.0,
    name: str | None = None,
) -> SpatialCase:
    """A case: ``chain`` reaching the pose ``target`` on a grid of ``qubits`` per joint.

    ``chain``: a :class:`SpatialChain` or a Toolbox model; ``target``: ``(4, 4)`` (m) or a
    spatialmath ``SE3`` in SE(3); ``qubits``: int or one per joint; ``tolerance`` (m,
    ``epsilon = tolerance**2``), ``orientation_tolerance`` (rad), ``alpha_R`` (m^2/rad^2,
    default ``(tolerance / orientation_tolerance)**2``); ``manipulability_weight`` (m^2)
    of ``-manipulability``; ``name`` default ``"spatial_<robot>"``.

    Examples
    --------
    >>> arm = SpatialChain.from_ets([("Rz", "q"), ("tx", 0.5), ("Ry", "q"), ("tx", 0.5)])
    >>> case = spatial_case(arm, arm.fkine([0.3, 0.2]), 6)
    >>> check = case.verify([[0.3, 0.2], [0.3, 0.3]])
    >>> case.num_qubits, check.within_tolerance.tolist(), check.orientation_error.round(3).tolist()
    (12, [True, False], [0.0, 0.1])
    """
    chain = _as_chain(chain)
    pose = _check_pose(target, "target")
    tol = real(tolerance, "tolerance", low=0.0, low_open=True, unit="m")
    tol_r = real(orientation_tolerance, "orientation_tolerance", low=0.0, low_open=True, unit="rad")
    alpha = (tol / tol_r) ** 2
    if alpha_R is not None:
        alpha = real(alpha_R, "alpha_R", low=0.0, unit="m^2/rad^2")
    w_m = real(manipulability_weight, "manipulability_weight", unit="m^2")
    grid = chain.grid(qubits)
    case: SpatialCase | None = None  # the terms read the case, built below
    targets = pose[None, :3, 3].copy()
    terms = (
        PositionTerm(
            "position", 1.0, lambda v: case._position(case._pose_features(v)), targets=targets
        ),
        OrientationTerm("orientation", alpha, lambda v: case._orientation(case._pose_features(v))),
        Term("manipulability", w_m, lambda v: manipulability_cost(chain.manipulability(v))),
    )
    about = f"{chain.name} reaching a full SE(3) pose ({chain.n} joints)"
    fields = dict(chain=chain, target_pose=pose, alpha_R=alpha)
    case = SpatialCase(
        name or f"spatial_{chain.name}", grid, (), targets, tol, Cost(grid, terms), about, **fields
    )
    return case


def random_reachable_poses(chain, count: int, *, seed=None) -> tuple[np.ndarray, np.ndarray]:
    """``count`` reachable targets: ``(poses (count, 4, 4) m, q (count, n))``, q uniform in qlim.

    Examples
    --------
    >>> poses, q = random_reachable_poses(SpatialChain.from_ets([("Rz", "q")]), 3, seed=1)
    >>> poses.shape, q.shape
    ((3, 4, 4), (3, 1))
    """
    chain = _as_chain(chain)
    count = integer(count, "count", low=1)
    require_memory(8 * count * (13 * chain.n + 28), f"count={count} poses")  # q, frames, poses
    q = chain._random(generator(seed), count)
    return chain.fkine(q), q
