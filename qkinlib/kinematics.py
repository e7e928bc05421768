"""Analytic kinematics of planar serial chains (vectorized), and dual-arm grasp geometry."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import array, real

__all__ = [
    "planar_fk",
    "planar_joint_positions",
    "planar_jacobian",
    "manipulability",
    "two_link_ik",
    "so3_geodesic",
]

GRAVITY = 9.81  # m/s^2


def _broadcast(value: np.ndarray, shape: tuple, name: str) -> np.ndarray:
    try:
        return np.broadcast_to(value, shape)
    except ValueError:
        raise ValueError(f"{name} of shape {value.shape} does not broadcast to q {shape}") from None


def _chain(q, lengths) -> tuple[np.ndarray, np.ndarray]:
    q = np.atleast_1d(array(q, "q", unit="rad"))
    if q.shape[-1] < 1:
        raise ValueError(f"q must hold at least one joint angle, got shape {q.shape}")
    return q, _broadcast(array(lengths, "lengths", low=0.0, unit="m"), q.shape, "lengths")


def _points(value, name: str, last: int = 2) -> np.ndarray:
    p = array(value, name, unit="m")
    if p.shape[-1:] != (last,):
        raise ValueError(f"{name} must have shape (..., {last}), got shape {p.shape}")
    return p


def _shapes(*named) -> None:
    try:
        np.broadcast_shapes(*(v.shape for v, _ in named))
    except ValueError:
        shapes = ", ".join(f"{n} {v.shape}" for v, n in named)
        raise ValueError(f"{shapes} do not broadcast") from None


def _joints(q, lengths, base) -> np.ndarray:
    phi = np.cumsum(q, axis=-1)
    steps = np.stack([lengths * np.cos(phi), lengths * np.sin(phi)], axis=-1)
    start = np.broadcast_to(np.asarray(base, dtype=float), steps[..., :1, :].shape)
    return np.concatenate([start, start + np.cumsum(steps, axis=-2)], axis=-2)


def _fk(q, lengths, base) -> np.ndarray:
    phi = np.cumsum(q, axis=-1)
    x = np.sum(lengths * np.cos(phi), axis=-1) + base[0]
    y = np.sum(lengths * np.sin(phi), axis=-1) + base[1]
    return np.stack([x, y], axis=-1)


def planar_joint_positions(q, lengths, base=(0.0, 0.0)) -> np.ndarray:
    """Base, joint and tip positions of a planar chain, ``(..., n + 1, 2)`` in m.

    Examples
    --------
    >>> planar_joint_positions([0.0, np.pi / 2], [1.0, 0.5]).round(3).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]]
    """
    return _joints(*_chain(q, lengths), array(base, "base", shape=(2,), unit="m"))


def planar_fk(q, lengths, base=(0.0, 0.0)) -> np.ndarray:
    """End-effector position of a planar chain, shape ``(..., 2)`` in m.

    Examples
    --------
    >>> planar_fk([0.0, 0.0], [1.0, 0.5]), planar_fk(np.zeros((5, 3)), 1.0).shape
    (array([1.5, 0. ]), (5, 2))
    """
    return _fk(*_chain(q, lengths), array(base, "base", shape=(2,), unit="m"))


def _jacobian(q, lengths) -> np.ndarray:
    phi = np.cumsum(q, axis=-1)
    # Column j sums the links from j to the tip: reverse cumulative sums.
    dx = -np.flip(np.cumsum(np.flip(lengths * np.sin(phi), -1), -1), -1)
    dy = np.flip(np.cumsum(np.flip(lengths * np.cos(phi), -1), -1), -1)
    return np.stack([dx, dy], axis=-2)


def planar_jacobian(q, lengths) -> np.ndarray:
    """Positional Jacobian d p / d q of a planar chain, shape ``(..., 2, n)`` in m/rad.

    Examples
    --------
    >>> planar_jacobian([0.0, np.pi / 2], [1.0, 1.0]).round(3)
    array([[-1., -1.],
           [ 1.,  0.]])
    """
    return _jacobian(*_chain(q, lengths))


def manipulability(jacobian) -> np.ndarray:
    """Yoshikawa's measure ``sqrt(det(J J^T))`` of Jacobians ``(..., r, n)``.

    Examples
    --------
    >>> float(manipulability(planar_jacobian([0.0, np.pi / 2], [1.0, 1.0])).round(6))
    1.0
    """
    J = array(jacobian, "jacobian", unit="m/rad")
    if J.ndim < 2:
        raise ValueError(f"jacobian must have shape (..., r, n), got shape {J.shape}")
    return _manipulability(J)


def _manipulability(J: np.ndarray) -> np.ndarray:
    return np.sqrt(np.clip(np.linalg.det(J @ np.swapaxes(J, -1, -2)), 0.0, None))  # rounding


def gravity_torques(q, lengths, masses, g: float = GRAVITY) -> np.ndarray:
    """Joint torques (N m) holding point ``masses`` (kg) at link midpoints against ``g`` (-y).

    Examples
    --------
    >>> gravity_torques([0.0, 0.0], [1.0, 1.0], [1.0, 1.0]).round(3)
    array([19.62 ,  4.905])
    """
    q, lengths = _chain(q, lengths)
    masses = _broadcast(array(masses, "masses", low=0.0, unit="kg"), q.shape, "masses")
    return _gravity_torques(q, lengths, masses, real(g, "g", unit="m/s^2"))


def _gravity_torques(q, lengths, masses, g: float = GRAVITY) -> np.ndarray:
    joints = _joints(q, lengths, (0.0, 0.0))  # (..., n+1, 2)
    centres_x = 0.5 * (joints[..., :-1, 0] + joints[..., 1:, 0])  # (..., n)
    # moment of link j's weight about joint i (j >= i): m_j g (x_cj - x_i)
    lever = centres_x[..., None, :] - joints[..., :-1, 0][..., :, None]  # (..., i, j)
    upper = np.triu(np.ones((q.shape[-1], q.shape[-1])))
    return g * np.sum(upper * lever * masses[..., None, :], axis=-1)


def rot_z(phi) -> np.ndarray:
    """Rotation about z by ``phi`` (rad): shape ``(..., 3, 3)``."""
    phi = array(phi, "phi", unit="rad")
    c, s = np.cos(phi), np.sin(phi)
    z, o = np.zeros_like(phi), np.ones_like(phi)
    rows = [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)]
    return np.stack(rows, -2)


def so3_geodesic(R1, R2) -> np.ndarray:
    """Distance on SO(3), ``arccos((tr(R1^T R2) - 1) / 2)`` in rad, for ``(..., 3, 3)``.

    Examples
    --------
    >>> round(float(so3_geodesic(np.eye(3), rot_z(0.5))), 4)
    0.5
    """
    R1, R2 = array(R1, "R1"), array(R2, "R2")
    for R, name in ((R1, "R1"), (R2, "R2")):
        if R.shape[-2:] != (3, 3):
            raise ValueError(f"{name} must have shape (..., 3, 3), got shape {R.shape}")
    _shapes((R1, "R1"), (R2, "R2"))
    trace = np.einsum("...ji,...ji->...", R1, R2)  # tr(R1^T R2)
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))  # clip: rounding leaves [-1, 1]


@dataclass(frozen=True)
class TwoLinkIK:
    """2R IK: ``solutions`` ``(k, 2)`` rad, else the ``closest_point`` (m) and its distance."""

    reachable: bool
    solutions: np.ndarray
    closest_point: np.ndarray
    distance_to_workspace: float


def two_link_ik(target, l1: float, l2: float, *, tol: float = 1e-12) -> TwoLinkIK:
    """Both elbow solutions of a 2R arm with links ``l1``, ``l2`` (m) reaching ``target`` (m).

    Examples
    --------
    >>> np.degrees(two_link_ik([1.0, 1.0], 1.0, 1.0).solutions).round(1).tolist()
    [[90.0, 270.0], [0.0, 90.0]]
    """
    t = array(target, "target", shape=(2,), unit="m")
    l1, l2 = (real(v, n, low=0.0, low_open=True, unit="m") for v, n in ((l1, "l1"), (l2, "l2")))
    tol = real(tol, "tol", low=0.0, unit="m")
    r = float(np.hypot(*t))
    r_min, r_max = abs(l1 - l2), l1 + l2
    if r > r_max + tol or r < r_min - tol:
        direction = t / r if r > 0 else np.array([1.0, 0.0])
        closest = direction * (r_max if r > r_max else r_min)
        return TwoLinkIK(False, np.empty((0, 2)), closest, float(abs(r - np.clip(r, r_min, r_max))))
    c2 = np.clip((r**2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    sols = []
    for s2 in sorted({float(np.sqrt(1 - c2**2)), -float(np.sqrt(1 - c2**2))}):
        th2 = np.arctan2(s2, c2)
        th1 = np.arctan2(t[1], t[0]) - np.arctan2(l2 * s2, l1 + l2 * c2)
        sols.append([np.mod(th1, 2 * np.pi), np.mod(th2, 2 * np.pi)])
    return TwoLinkIK(True, np.array(sols), t.copy(), 0.0)


def point_segment_distance(p, a, b) -> np.ndarray:
    """Distance (m) from points ``p`` to segments ``[a, b]``; all ``(..., 2)`` -> ``(...)``."""
    p, a, b = _points(p, "p"), _points(a, "a"), _points(b, "b")
    _shapes((p, "p"), (a, "a"), (b, "b"))
    return np.linalg.norm(p - _nearest_on_segment(p, a, b), axis=-1)


def _nearest_on_segment(p, a, b) -> np.ndarray:
    ab = b - a  # the guard below maps a zero-length segment to its point a
    s = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0.0, 1.0)
    return a + s[..., None] * ab


def segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Least distance (m) between 2-D segments ``[a0, a1]`` and ``[b0, b1]``; 0 if they cross."""
    a0, a1, b0, b1 = (_points(v, n) for v, n in ((a0, "a0"), (a1, "a1"), (b0, "b0"), (b1, "b1")))
    _shapes((a0, "a0"), (a1, "a1"), (b0, "b0"), (b1, "b1"))
    return _segment_distance(a0, a1, b0, b1)


def _segment_distance(a0, a1, b0, b1) -> np.ndarray:
    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    d1, d2 = cross(a1 - a0, b0 - a0), cross(a1 - a0, b1 - a0)
    d3, d4 = cross(b1 - b0, a0 - b0), cross(b1 - b0, a1 - b0)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    ends = ((a0, b0, b1), (a1, b0, b1), (b0, a0, a1), (b1, a0, a1))
    d = [np.linalg.norm(p - _nearest_on_segment(p, a, b), axis=-1) for p, a, b in ends]
    return np.where(crossing, 0.0, np.minimum.reduce(d))


def antipodal_force_closure(p1, p2, centre, friction: float) -> np.ndarray:
    """Whether contacts ``p1``, ``p2`` (m) on a circle are force closure (Nguyen 1988)."""
    friction = real(friction, "friction", low=0.0)
    p1, p2, c = _points(p1, "p1"), _points(p2, "p2"), _points(centre, "centre")
    return _force_closure(p1, p2, c, friction)


def _force_closure(p1, p2, c, friction: float) -> np.ndarray:
    half_angle = np.arctan(friction)

    def inside(u, v):  # the angle between u and v is within the cone
        norms = np.maximum(np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1), 1e-300)
        return np.arccos(np.clip(np.sum(u * v, -1) / norms, -1.0, 1.0)) <= half_angle + 1e-12

    return inside(p2 - p1, c - p1) & inside(p1 - p2, c - p2)
