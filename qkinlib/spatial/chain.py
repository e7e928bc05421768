"""Spatial serial chains: SE(3) forward kinematics, Jacobian, manipulability, Toolbox models.

``T(q) = C_0 E_1(s_1 q_1 + o_1) C_1 ... E_n(s_n q_n + o_n) C_n``: constants ``C_j`` (m), one
elementary joint transform ``E_j`` (``"Rx"``, ``"Ry"``, ``"Rz"``, rad; ``"tx"``, ``"ty"``,
``"tz"``, m) with sign ``s_j = +-1`` and offset ``o_j``. Frames are batched ``(3, 4, m)``, every
operation element-wise in a fixed order: a pose does not depend on its batch, to the last bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..encoding import Axis, Grid
from ..validation import array, boolean, frozen, integer

_ROTATIONS, _TRANSLATIONS = ("Rx", "Ry", "Rz"), ("tx", "ty", "tz")
_KINDS = _ROTATIONS + _TRANSLATIONS
_PLANE = ((1, 2), (2, 0), (0, 1))  # the columns a rotation about x, y, z turns into each other
_ORTHO_TOL = 1e-6  # |R^T R - I|, |det R - 1| allowed in a given pose (9-digit rounding)


def _axis(kind: str) -> int:
    return "xyz".index(kind[1])


def _elementary(kind: str, value: float) -> np.ndarray:
    T = np.eye(4)
    if kind in _TRANSLATIONS:
        T[_axis(kind), 3] = value
        return T
    c, s = np.cos(value), np.sin(value)
    i, j = _PLANE[_axis(kind)]
    T[i, i], T[i, j], T[j, i], T[j, j] = c, -s, s, c
    return T


def _check_pose(value, name: str) -> np.ndarray:
    """A 4x4 homogeneous transform (or spatialmath ``SE3``) in SE(3), else ``ValueError``."""
    if hasattr(value, "A") and not isinstance(value, np.ndarray):
        value = value.A
    T = array(value, name, shape=(4, 4), unit="m")
    R = T[:3, :3]
    err, det = float(np.max(np.abs(R.T @ R - np.eye(3)))), float(np.linalg.det(R))
    if not np.array_equal(T[3], [0.0, 0.0, 0.0, 1.0]) or max(err, abs(det - 1)) > _ORTHO_TOL:
        raise ValueError(
            f"{name} must be in SE(3): last row [0, 0, 0, 1] (got {T[3].tolist()}), and the "
            f"rotation of {name} with R^T R = I to {_ORTHO_TOL:g} and det R = +1 (got "
            f"max |R^T R - I| = {err:.3g}, det {det:.6g})"
        )
    return T


def _times_constant(F: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``F @ C`` for frames ``(3, 4, m)``, zero entries of ``C`` skipped."""
    out = np.empty_like(F)
    for j in range(4):
        acc = F[:, 3, :].copy() if j == 3 else None
        for k in range(3):
            c = float(C[k, j])
            if c != 0.0:
                acc = F[:, k, :] * c if acc is None else acc + F[:, k, :] * c
        out[:, j, :] = 0.0 if acc is None else acc
    return out


def _apply_joint(F: np.ndarray, kind: str, value: np.ndarray) -> np.ndarray:
    """``F @ E(value)`` for frames ``(3, 4, m)`` and joint values ``(m,)``."""
    out = F.copy()
    if kind in _TRANSLATIONS:
        out[:, 3, :] = F[:, 3, :] + F[:, _axis(kind), :] * value
        return out
    c, s = np.cos(value), np.sin(value)
    i, j = _PLANE[_axis(kind)]
    out[:, i, :] = F[:, i, :] * c + F[:, j, :] * s
    out[:, j, :] = F[:, j, :] * c - F[:, i, :] * s
    return out


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.stack(
        [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    )


def _trace_against(R: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``tr(R_t^T R)`` for rotations ``(3, 3, m)`` and one ``R_t (3, 3)``, element-wise."""
    total = np.zeros(R.shape[2])
    for i in range(3):
        for j in range(3):
            if target[i, j] != 0.0:
                total = total + R[i, j] * float(target[i, j])
    return total


def _geodesic(trace: np.ndarray) -> np.ndarray:
    """The SO(3) geodesic ``arccos((tr - 1) / 2)`` (rad) of a trace, rounding clipped."""
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


@dataclass(frozen=True, eq=False)
class SpatialChain:
    """A spatial serial chain in the canonical form of the module docstring.

    ``constants (n + 1, 4, 4)`` (m); joint ``kinds``, ``signs`` and ``offsets`` ``(n,)``;
    ``qlim (2, n)`` (rad or m, ``low < high``; ``None``: ``[-pi, pi]``, revolute only).

    Examples
    --------
    >>> arm = SpatialChain.from_ets([("Rz", "q"), ("tx", 1.0), ("Rz", "q"), ("tx", 1.0)])
    >>> arm.fkine([0.0, np.pi / 2])[:3, 3].round(12), arm.jacob0([0.0, 0.0]).shape
    (array([1., 1., 0.]), (6, 2))
    """

    constants: np.ndarray
    kinds: tuple[str, ...]
    signs: np.ndarray
    offsets: np.ndarray
    qlim: np.ndarray | None
    name: str = "chain"

    def __post_init__(self) -> None:
        n = len(self.kinds)
        if n < 1 or any(k not in _KINDS for k in self.kinds):
            raise ValueError(f"kinds must be 1 or more of {_KINDS}, got {self.kinds!r}")
        for field, shape in (("constants", (n + 1, 4, 4)), ("signs", (n,)), ("offsets", (n,))):
            object.__setattr__(self, field, frozen(array(getattr(self, field), field, shape=shape)))
        if not np.all(np.abs(self.signs) == 1.0):
            raise ValueError(f"signs must be +1 or -1, got {self.signs.tolist()}")
        if self.qlim is None:
            if any(k in _TRANSLATIONS for k in self.kinds):
                raise ValueError("qlim must be given (shape (2, n), m) for prismatic joints")
            q = np.array([[-np.pi] * n, [np.pi] * n])
        else:
            q = array(self.qlim, "qlim", shape=(2, n))
            bad = np.flatnonzero(~(q[0] < q[1]))
            if bad.size:
                j = int(bad[0])
                raise ValueError(f"qlim must have low < high; joint {j + 1} has {q[:, j].tolist()}")
        object.__setattr__(self, "qlim", frozen(q))

    def __repr__(self) -> str:
        joints = " ".join(("-" if s < 0 else "") + k for k, s in zip(self.kinds, self.signs))
        return f"SpatialChain({self.name!r}, {self.n} joints: {joints})"

    @classmethod
    def from_ets(cls, transforms, *, qlim=None, name: str = "ets") -> SpatialChain:
        """A chain from elementary transforms, base to tool.

        ``transforms`` holds ``(kind, value)`` (``kind`` in ``"Rx"`` ... ``"tz"``, ``value``
        a constant in rad or m, ``"q"`` a joint, ``"-q"`` a flipped joint),
        ``(kind, "q", offset)`` or 4x4 matrices (constants); ``qlim (2, n)`` as the class.
        """
        constants, kinds, signs, offsets = [np.eye(4)], [], [], []
        for i, item in enumerate(transforms):
            if not isinstance(item, (tuple, list)):
                constants[-1] = constants[-1] @ _check_pose(item, f"transforms[{i}]")
                continue
            if len(item) not in (2, 3) or item[0] not in _KINDS:
                raise ValueError(
                    f"transforms[{i}] must be (kind, value) or (kind, 'q', offset) with kind "
                    f"one of {_KINDS}, or a 4x4 matrix; got {item!r}"
                )
            if isinstance(item[1], str):
                if item[1] not in ("q", "-q"):
                    raise ValueError(f"transforms[{i}]: a joint is 'q' or '-q', got {item[1]!r}")
                kinds.append(item[0])
                signs.append(-1.0 if item[1] == "-q" else 1.0)
                offsets.append(float(item[2]) if len(item) == 3 else 0.0)
                constants.append(np.eye(4))
            else:
                constants[-1] = constants[-1] @ _elementary(item[0], float(item[1]))
        if not kinds:
            raise ValueError("transforms must contain at least one joint ('q')")
        return cls(np.array(constants), tuple(kinds), signs, offsets, qlim, name)

    @classmethod
    def from_dh(
        cls,
        dh,
        *,
        modified=False,
        prismatic=None,
        flip=None,
        qlim=None,
        base=None,
        tool=None,
        name: str = "dh",
    ) -> SpatialChain:
        """A chain from a DH table ``(n, 4)`` of rows ``[theta, d, a, alpha]`` (rad, m, m, rad).

        ``theta`` (revolute) or ``d`` (prismatic) is the joint's offset, as in the Toolbox;
        ``modified`` selects modified DH; ``prismatic``, ``flip``: ``n`` booleans;
        ``base``, ``tool``: 4x4 transforms (m) before the first and after the last link.

        Examples
        --------
        >>> SpatialChain.from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]]).fkine([0.0, 0.0])[:3, 3]
        array([2., 0., 0.])
        """
        table = array(dh, "dh", shape=(None, 4), min_size=4, unit="rad, m")
        n, modified = table.shape[0], boolean(modified, "modified")
        flags = []
        for value, label in ((prismatic, "prismatic"), (flip, "flip")):
            v = np.zeros(n, dtype=bool) if value is None else np.asarray(value)
            if v.shape != (n,) or v.dtype != bool:
                raise ValueError(f"{label} must be {n} booleans (one per DH row), got {value!r}")
            flags.append(v)
        items: list = [] if base is None else [_check_pose(base, "base")]
        for (theta, d, a, alpha), slide, flipped in zip(table.tolist(), *flags):
            q = "-q" if flipped else "q"
            joint = [("Rz", theta), ("tz", q, d)] if slide else [("Rz", q, theta), ("tz", d)]
            link = [("tx", a), ("Rx", alpha)]
            items += link[::-1] + joint if modified else joint + link
        items += [] if tool is None else [_check_pose(tool, "tool")]
        return cls.from_ets(items, qlim=qlim, name=name)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.kinds)

    def grid(self, qubits) -> Grid:
        """The joint grid over ``qlim``, ``qubits`` (int or ``n`` ints) per joint.

        A revolute joint spanning a full turn is periodic on ``[low, low + 2 pi)``; every
        other axis includes both limits.

        Examples
        --------
        >>> SpatialChain.from_dh([[0, 0, 1.0, 0]], qlim=[[-1.0], [1.0]]).grid(2).axes[0].values
        array([-1.        , -0.33333333,  0.33333333,  1.        ])
        """
        per = [qubits] * self.n if np.ndim(qubits) == 0 else list(qubits)
        if len(per) != self.n:
            raise ValueError(f"qubits must be one integer or {self.n} integers, got {qubits!r}")
        axes = []
        for j, (kind, b) in enumerate(zip(self.kinds, per)):
            b, (lo, hi) = integer(b, "qubits", low=1, high=30), map(float, self.qlim[:, j])
            turn = kind in _ROTATIONS and hi - lo >= 2 * np.pi - 1e-12
            high, unit = (lo + 2 * np.pi if turn else hi), ("rad" if kind in _ROTATIONS else "m")
            axes.append(Axis(f"q{j + 1}", lo, high, b, periodic=turn, unit=unit))
        return Grid(axes)

    def within_limits(self, q) -> np.ndarray:
        """Whether configurations ``q (..., n)`` (rad or m) respect ``qlim``, bool ``(...)``."""
        q = self._check_q(q)
        return np.all((q >= self.qlim[0]) & (q <= self.qlim[1]), axis=-1)

    def _check_q(self, q) -> np.ndarray:
        q = array(q, "q", unit="rad or m")
        if q.ndim == 0 or q.shape[-1] != self.n:
            raise ValueError(f"q must have shape (..., {self.n}), got shape {q.shape}")
        return q

    def _random(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` configurations uniform in ``qlim``: one ``rng.random((count, n))``."""
        return self.qlim[0] + (self.qlim[1] - self.qlim[0]) * rng.random((count, self.n))

    def _frames(self, q: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """End-effector frames ``(3, 4, m)`` of ``q (m, n)`` and the frame before each joint."""
        F = np.repeat(self.constants[0][:3, :, None], q.shape[0], axis=2)
        before = []
        for j, kind in enumerate(self.kinds):
            before.append(F)
            F = _apply_joint(F, kind, q[:, j] * self.signs[j] + self.offsets[j])
            F = _times_constant(F, self.constants[j + 1])
        return F, before

    def fkine(self, q) -> np.ndarray:
        """End-effector poses ``(..., 4, 4)`` (m) of ``q (..., n)``."""
        q = self._check_q(q)
        F, _ = self._frames(q.reshape(-1, self.n))
        T = np.zeros((F.shape[2], 4, 4))
        T[:, :3, :], T[:, 3, 3] = np.moveaxis(F, 2, 0), 1.0
        return T.reshape(q.shape[:-1] + (4, 4))

    def jacob0(self, q) -> np.ndarray:
        """Geometric Jacobian in the base frame, ``(..., 6, n)``: rows ``[v (m/rad); w]``."""
        q = self._check_q(q)
        F, before = self._frames(q.reshape(-1, self.n))
        J = np.zeros((6, self.n, F.shape[2]))
        for j, (kind, B) in enumerate(zip(self.kinds, before)):
            z = B[:, _axis(kind), :] * self.signs[j]
            if kind in _ROTATIONS:
                J[:3, j], J[3:, j] = _cross(z, F[:, 3, :] - B[:, 3, :]), z
            else:
                J[:3, j] = z
        return np.moveaxis(J, 2, 0).reshape(q.shape[:-1] + (6, self.n))

    def manipulability(self, q) -> np.ndarray:
        """Yoshikawa's ``|det J|`` (6 joints), else ``sqrt(det(J J^T))`` (0 below 6), ``(...)``."""
        J = self.jacob0(q)
        if self.n == 6:
            return np.abs(np.linalg.det(J))
        return np.sqrt(np.abs(np.linalg.det(J @ np.swapaxes(J, -1, -2))))

    def _split(self, s: int) -> tuple[SpatialChain, SpatialChain]:
        """Head (joints ``1..s``) and tail (``s+1..n``): ``T(q) = T_head T_tail``."""

        def part(j: slice, constants: np.ndarray, label: str) -> SpatialChain:
            args = (self.kinds[j], self.signs[j], self.offsets[j], self.qlim[:, j])
            return SpatialChain(constants, *args, f"{self.name}[{label}]")

        tail = np.concatenate([np.eye(4)[None], self.constants[s + 1 :]])
        return part(slice(s), self.constants[: s + 1], f":{s}"), part(slice(s, None), tail, f"{s}:")


def toolbox_model(name: str):
    """A DH model of the Robotics Toolbox by class name (``"Puma560"``, ``"UR5"``, ...).

    Examples
    --------
    >>> toolbox_model("UR5").n
    6
    """
    import roboticstoolbox as rtb

    cls = getattr(rtb.models.DH, str(name), None)
    if cls is None:
        known = sorted(n for n in dir(rtb.models.DH) if not n.startswith("_"))
        raise ValueError(f"name must be a DH model of the Robotics Toolbox, one of {known}")
    return cls()


def from_toolbox(robot, *, qlim=None) -> SpatialChain:
    """Convert a Robotics Toolbox ``DHRobot``, ``ERobot``/``Robot`` (``robot.ets()``) or ``ETS``.

    ``qlim (2, n)`` (rad or m) replaces the model's limits (needed where it has none). The
    chain has the Toolbox's joint order, limits, base and tool.

    Examples
    --------
    >>> puma = toolbox_model("Puma560")
    >>> q = np.array([0.1, 0.2, -0.3, 0.4, 0.5, -0.6])
    >>> bool(np.allclose(from_toolbox(puma).fkine(q), puma.fkine(q).A, atol=1e-12))
    True
    """
    from roboticstoolbox import DHRobot
    from roboticstoolbox.ets import ETS

    if isinstance(robot, DHRobot):
        source, name = robot, str(robot.name)
    elif isinstance(robot, ETS):
        source, name = robot, "ets"
    elif callable(getattr(robot, "ets", None)):
        source, name = robot.ets(), str(robot.name)
    else:
        raise TypeError(
            "robot must be a roboticstoolbox DHRobot, a Robot with ets(), or an ETS, "
            f"got {type(robot).__name__}"
        )
    if qlim is None:
        try:
            qlim = np.asarray(source.qlim, dtype=float)
        except ValueError as exc:  # the Toolbox refuses undefined prismatic limits
            raise ValueError(
                f"the model has joints without limits ({exc}); pass qlim=(2, n) to from_toolbox"
            ) from None
    if not isinstance(robot, DHRobot):
        joint = lambda et: (et.kind, "-q" if et.isflip else "q", float(et.offset))  # noqa: E731
        items = [joint(et) if et.isjoint else np.asarray(et.A(), dtype=float) for et in source]
        return SpatialChain.from_ets(items, qlim=qlim, name=name)
    rows, slides = [], np.array([not link.isrevolute for link in robot.links])
    for link, slide in zip(robot.links, slides):
        theta, d = (link.theta, link.offset) if slide else (link.offset, link.d)
        rows.append([float(theta), float(d), float(link.a), float(link.alpha)])
    flip = np.array([bool(k.isflip) for k in robot.links])
    frames = dict(qlim=qlim, base=robot.base.A, tool=robot.tool.A, name=name)
    return SpatialChain.from_dh(
        rows, modified=bool(robot.mdh), prismatic=slides, flip=flip, **frames
    )
