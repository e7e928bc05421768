"""The circuit ``U_QML(theta)`` that learns forward kinematics (Section III.B.2), and its kin.

Per arm: ``RY`` uploads of absolute link angles (two wires each) and encoded lengths,
``layers`` of ``RY`` and a ``CRY`` ring, ``Z``/``ZZ`` readout, an affine map to ``(x, y)`` m.
"""

from __future__ import annotations

import dataclasses
import time
from collections import namedtuple
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .. import budget
from ..budget import require_memory
from ..cases import Case, PlanarArm
from ..encoding import Grid
from ..search import StatePreparation
from ..validation import array, choice, instance, integer, real

LENGTH_ENCODINGS = ("arccos", "linear")
METHODS = ("numpy", "pennylane", "qiskit")


def encode_length(length, low: float, high: float, encoding: str = "arccos") -> np.ndarray:
    """Link length (m) -> upload angle (rad) in ``[0, pi]``, ``cos`` or itself affine in it."""
    length = array(length, "length", unit="m")
    low, high = real(low, "low", unit="m"), real(high, "high", unit="m")
    if not low < high:
        raise ValueError(f"low must be < high, got low={low}, high={high}")
    return _encode_length(length, low, high, choice(encoding, "encoding", LENGTH_ENCODINGS))


def _encode_length(length, low, high, encoding):
    u = (2.0 * length - low - high) / (high - low)
    return np.arccos(np.clip(u, -1.0, 1.0)) if encoding == "arccos" else 0.5 * np.pi * (u + 1.0)


def _decode_length(angle, low, high, encoding):
    u = np.cos(angle) if encoding == "arccos" else 2.0 * angle / np.pi - 1.0
    return 0.5 * (low + high) + 0.5 * (high - low) * u


@dataclass(frozen=True)
class ArmCircuit:
    """One arm's block: inputs uploaded per wire, ``CRY`` pairs, Z strings read, the arm."""

    uploads: tuple[tuple[int, ...], ...]
    entanglers: tuple[tuple[int, int], ...]
    observables: tuple[tuple[int, ...], ...]
    arm: PlanarArm

    @property
    def num_wires(self) -> int:
        """Wires of the block."""
        return len(self.uploads)

    @property
    def params_per_layer(self) -> int:
        """``RY`` angles on every wire, then one ``CRY`` angle per entangler."""
        return self.num_wires + len(self.entanglers)

    def gates(self, angles) -> list[tuple[tuple, float]]:
        """``((wire,), theta)`` for ``RY``, ``((control, target), theta)`` for ``CRY``, in order."""
        out = []
        for layer in angles.reshape(-1, self.params_per_layer):  # ndarray or autograd box
            out += [((w,), layer[w]) for w in range(self.num_wires)]
            out += [(pair, layer[self.num_wires + j]) for j, pair in enumerate(self.entanglers)]
        return out


@dataclass(frozen=True, eq=False)
class SurrogateParams:
    """Per arm: ``angles`` (rad); position ``weights[a] @ expectations + bias[a]`` (m)."""

    angles: tuple[np.ndarray, ...]
    weights: tuple[np.ndarray, ...]
    bias: tuple[np.ndarray, ...]

    def arrays(self) -> dict[str, np.ndarray]:
        """Flat name -> array mapping (for saving)."""
        out = {f"angles_{a}": t for a, t in enumerate(self.angles)}
        out |= {f"weights_{a}": w for a, w in enumerate(self.weights)}
        return out | {f"bias_{a}": b for a, b in enumerate(self.bias)}


_InputSpec = namedtuple("_InputSpec", "name kind low high")  # kind: "angle" or "length"


def _ry(t: float, derivative: bool = False) -> np.ndarray:
    c, s = np.cos(t / 2), np.sin(t / 2)
    return 0.5 * np.array([[-s, -c], [c, -s]]) if derivative else np.array([[c, -s], [s, c]])


def _apply(m, gate: tuple, n: int, u: np.ndarray, derivative: bool = False) -> np.ndarray:
    """Block ``m`` of ``RY`` (gate ``(w,)``) or ``CRY`` (``(c, w)``) times ``u`` ``(2**n, d)``."""
    t = u.reshape((2,) * n + (u.shape[-1],))  # wire 0 is the most significant bit
    if len(gate) == 1:
        return np.moveaxis(np.tensordot(m, t, axes=([1], [gate[0]])), 0, gate[0]).reshape(u.shape)
    c, w = gate
    out = np.zeros_like(t) if derivative else t.copy()  # derivative: the |0> control part is 0
    on = tuple(1 if i == c else slice(None) for i in range(n))
    w_sub = w - (w > c)  # the target's axis once the control axis is indexed away
    out[on] = np.moveaxis(np.tensordot(m, t[on], axes=([1], [w_sub])), 0, w_sub)
    return out.reshape(u.shape)


def _z_signs(n: int, observables, msb_first: bool = True) -> np.ndarray:
    shift = n - 1 - np.arange(n) if msb_first else np.arange(n)
    z = 1 - 2 * ((np.arange(1 << n)[:, None] >> shift[None, :]) & 1)
    return np.stack([np.prod(z[:, list(o)], axis=1) for o in observables], axis=1).astype(float)


def _zstrings(n: int) -> tuple[tuple[int, ...], ...]:
    return tuple((w,) for w in range(n)) + tuple(combinations(range(n), 2))


def _readout(e: np.ndarray, y: np.ndarray, ridge: float = 1e-10):
    """Least-squares affine readout of ``y (n, 2)`` from ``e (n, K)``: weights, bias, residual."""
    a = np.concatenate([e, np.ones((e.shape[0], 1))], axis=1)
    gram = a.T @ a
    coef = np.linalg.solve(gram + ridge * np.trace(gram) / len(gram) * np.eye(len(gram)), a.T @ y)
    return coef[:-1].T, coef[-1], a @ coef - y


class _Readout:  # what both circuits share: parameter shapes and checks, the readout
    def init_params(self, rng: np.random.Generator, scale: float = 0.1) -> SurrogateParams:
        """Circuit angles ``~ N(0, scale)`` rad (near the identity); readout zero."""
        instance(rng, "rng", np.random.Generator, "numpy.random.Generator")
        return self._init(rng, real(scale, "scale", low=0.0, unit="rad"))

    def _init(self, rng, scale) -> SurrogateParams:
        shapes = self.param_shapes()
        parts = [[rng.normal(0.0, scale, v) for k, v in shapes.items() if k[0] == "a"]]
        parts += [[np.zeros(v) for k, v in shapes.items() if k[0] == c] for c in "wb"]
        return SurrogateParams(*(tuple(p) for p in parts))

    def _unflatten(self, x) -> tuple[np.ndarray, ...]:
        shapes = [v for k, v in self.param_shapes().items() if k[0] == "a"]
        parts = np.split(x, np.cumsum([np.prod(v) for v in shapes])[:-1])
        return tuple(t.reshape(v) for t, v in zip(parts, shapes))

    def check_params(self, params) -> None:
        """``ValueError`` unless ``params`` has this model's shapes and finite entries."""
        instance(params, "params", SurrogateParams, "qkinlib.surrogate.SurrogateParams")
        got, want = {k: np.shape(v) for k, v in params.arrays().items()}, self.param_shapes()
        if got != want:
            raise ValueError(f"params do not fit {self!r}: expected shapes {want}, got {got}")
        if not all(np.all(np.isfinite(v)) for v in params.arrays().values()):
            raise ValueError("params must be finite")

    def positions_from_encoded(self, params, phi) -> np.ndarray:
        """End effectors ``(n, arms, 2)`` m at encoded inputs ``phi`` (numpy path, unchecked)."""
        e = self._features(params.angles, phi)
        return np.stack([x @ w.T + b for x, w, b in zip(e, params.weights, params.bias)], 1)


class SurrogateModel(_Readout):
    """The circuit family for one case (:func:`build_model`), arm by arm (``arms``).

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.two_dof(2)
    >>> model = build_model(case)
    >>> model.input_names, model.num_wires, model.param_shapes()["angles_0"]
    (('theta1', 'theta2', 'l1', 'l2'), 6, (1, 12))
    >>> params, values = model.init_params(np.random.default_rng(0)), case.grid.decode([0, 1])
    >>> p = model.positions(params, case.grid, values)
    >>> p.shape, np.allclose(p, model.positions(params, case.grid, values, method="pennylane"))
    ((2, 1, 2), True)
    """

    def __init__(self, case_name: str, inputs, arms, layers: int, length_encoding: str):
        self.case_name, self.layers, self.length_encoding = case_name, layers, length_encoding
        self.inputs: tuple[_InputSpec, ...] = tuple(inputs)
        self.arms: tuple[ArmCircuit, ...] = tuple(arms)
        self.wire_offsets = tuple(int(x) for x in np.cumsum([0] + [a.num_wires for a in arms])[:-1])
        self._signs = [_z_signs(a.num_wires, a.observables) for a in self.arms]

    def __repr__(self) -> str:
        shape = f"{self.num_wires} wires, {self.layers} layer(s), lengths {self.length_encoding}"
        return f"SurrogateModel({self.case_name}: inputs {list(self.input_names)}, {shape})"

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the grid axes the model reads, in input order."""
        return tuple(s.name for s in self.inputs)

    @property
    def num_wires(self) -> int:
        """Wires of the circuit, all arms."""
        return sum(a.num_wires for a in self.arms)

    def param_shapes(self) -> dict[str, tuple[int, ...]]:
        """Array shapes of :class:`SurrogateParams`, keyed as in its ``arrays()``."""
        shapes = {f"angles_{a}": (self.layers, m.params_per_layer) for a, m in enumerate(self.arms)}
        shapes |= {f"weights_{a}": (2, len(m.observables)) for a, m in enumerate(self.arms)}
        return shapes | {f"bias_{a}": (2,) for a in range(len(self.arms))}

    def spec(self) -> dict:
        """A JSON-able description of the model's shape (stored with its parameters)."""
        inputs = [[s.name, s.kind, s.low, s.high] for s in self.inputs]
        spec = {"case": self.case_name, "inputs": inputs, "layers": self.layers}
        spec |= {"length_encoding": self.length_encoding}
        spec |= {"wires_per_arm": [a.num_wires for a in self.arms]}
        return spec | {"shapes": {k: list(v) for k, v in self.param_shapes().items()}}

    def check_grid(self, grid) -> None:
        """``ValueError`` unless ``grid`` has every input axis with the model's bounds."""
        instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
        missing = [s.name for s in self.inputs if s.name not in grid.names]
        if missing:
            raise ValueError(f"grid {grid!r} lacks the axes {missing} that {self!r} needs")
        for s, ax in ((s, grid.axis(s.name)) for s in self.inputs):
            if (ax.low, ax.high) != (s.low, s.high):
                span = f"[{ax.low}, {ax.high}] but the model was built for [{s.low}, {s.high}]"
                raise ValueError(f"axis {s.name!r} spans {span}")

    def encode(self, grid: Grid, values) -> np.ndarray:
        """Grid configurations ``(n, num_axes)`` -> upload angles ``(n, len(inputs))`` rad."""
        self.check_grid(grid)
        z = array(values, "values")
        if z.ndim != 2 or z.shape[1] != len(grid.axes):
            raise ValueError(f"values must have shape (n, {len(grid.axes)}) for grid {grid!r}")
        return self._encode(grid, z)

    def _encode(self, grid, z):
        return self._lengths([z[:, grid.column(s.name)] for s in self.inputs], _encode_length)

    def decode_inputs(self, phi) -> np.ndarray:
        """Upload angles ``(n, len(inputs))`` -> parameter values (rad / m), input order."""
        return self._lengths(np.asarray(phi, dtype=float).T, _decode_length)

    def _lengths(self, cols, f):
        enc = self.length_encoding
        cols = [
            c if s.kind == "angle" else f(c, s.low, s.high, enc) for c, s in zip(cols, self.inputs)
        ]
        return np.stack(cols, axis=1)

    def arm_forward(self, arm_index: int, angles, phi):
        """Expectations ``(n, K)`` of an arm at upload angles ``phi``, and a cache for backward."""
        phi = np.asarray(phi, dtype=float)
        psi0 = np.ones((phi.shape[0], 1))
        for ups in self.arms[arm_index].uploads:
            a = phi[:, list(ups)].sum(axis=1)  # successive RY on one wire add their angles
            q = np.stack([np.cos(a / 2), np.sin(a / 2)], axis=1)
            psi0 = (psi0[:, :, None] * q[:, None, :]).reshape(phi.shape[0], -1)
        n, prefix = self.arms[arm_index].num_wires, [np.eye(psi0.shape[1])]
        for gate, theta in self.arms[arm_index].gates(angles):
            prefix.append(_apply(_ry(theta), gate, n, prefix[-1]))
        psi = psi0 @ prefix[-1].T
        return (psi * psi) @ self._signs[arm_index], (arm_index, angles, psi0, psi, prefix)

    def arm_backward(self, cache, d_expectations) -> np.ndarray:
        """Adjoint gradient ``(layers, params_per_layer)`` given ``dL/de`` ``(n, K)``."""
        arm_index, angles, psi0, psi, prefix = cache
        n = self.arms[arm_index].num_wires
        back = (2.0 * psi * (np.asarray(d_expectations) @ self._signs[arm_index].T)).T @ psi0
        gates = self.arms[arm_index].gates(angles)
        grad = np.empty(len(gates))
        for j in range(len(gates) - 1, -1, -1):
            gate, theta = gates[j]
            grad[j] = np.sum(back * _apply(_ry(theta, True), gate, n, prefix[j], True))
            back = _apply(_ry(theta).T, gate, n, back)
        return grad.reshape(self.layers, -1)

    def _loss_grad(self, x, phi, y):
        total, grads, arms = 0.0, [], len(self.arms)
        for a, theta in enumerate(self._unflatten(x)):
            e, cache = self.arm_forward(a, theta, phi)
            w, _, r = _readout(e, y[:, a])
            total += np.mean(np.sum(r * r, axis=1)) / arms
            grads.append(self.arm_backward(cache, 2.0 * r @ w / (len(phi) * arms)).ravel())
        return total, np.concatenate(grads)

    def _features(self, angles, phi) -> list[np.ndarray]:
        return [self.arm_forward(a, angles[a], phi)[0] for a in range(len(self.arms))]

    def positions(self, params, grid: Grid, values, method: str = "numpy") -> np.ndarray:
        """Predicted end effectors ``(n, arms, 2)`` m of configurations ``values (n, num_axes)``.

        ``method``: ``"numpy"``, ``"pennylane"`` (``default.qubit``) or ``"qiskit"``
        (:func:`to_qiskit` on ``StatevectorEstimator``).
        """
        phi = self.encode(grid, values)
        self.check_params(params)
        if choice(method, "method", METHODS) == "qiskit":
            return _estimate(_export(self, params), phi).reshape(-1, len(self.arms), 2)
        if method == "numpy":
            return self.positions_from_encoded(params, phi)
        raw = _pennylane_qnode(self, params)(phi)
        flat = np.stack([np.broadcast_to(np.asarray(r, float), (len(phi),)) for r in raw], 1)
        bounds = np.cumsum([0] + [len(arm.observables) for arm in self.arms])
        e = [flat[:, a:b] for a, b in zip(bounds[:-1], bounds[1:])]
        return np.stack([x @ w.T + b for x, w, b in zip(e, params.weights, params.bias)], 1)


_X = np.array([[0, 1], [1, 0]], dtype=complex)
_Y = np.array([[0, -1j], [1j, 0]])


@dataclass(frozen=True)
class PaperAnsatz(_Readout):
    """The paper's Fig. 3 circuit ``|psi_k'> = U(theta)|k>`` on the ``num_qubits`` grid qubits.

    ``layers`` times ``RX``, ``RY`` on every qubit and a ``CNOT`` ring; adjoint gradients.
    """

    case_name: str
    num_qubits: int
    layers: int
    arms: int

    @property
    def observables(self) -> tuple[tuple[int, ...], ...]:
        """The Z strings read out: every ``Z_q``, then every ``Z_p Z_q``."""
        return _zstrings(self.num_qubits)

    @property
    def num_angles(self) -> int:
        """Trainable rotation angles, ``2 N layers``."""
        return 2 * self.num_qubits * self.layers

    def check_grid(self, grid) -> None:
        """``ValueError`` unless ``grid`` has the ansatz's number of qubits."""
        instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
        if grid.num_qubits != self.num_qubits:
            raise ValueError(f"grid {grid!r} has {grid.num_qubits} qubits, not {self.num_qubits}")

    def param_shapes(self) -> dict[str, tuple[int, ...]]:
        """One angle vector, then a readout per arm (keys as in ``SurrogateParams.arrays()``)."""
        shapes = {"angles_0": (self.num_angles,)}
        shapes |= {f"weights_{a}": (2, len(self.observables)) for a in range(self.arms)}
        return shapes | {f"bias_{a}": (2,) for a in range(self.arms)}

    def encode(self, grid: Grid, values) -> np.ndarray:
        """Configurations ``(n, num_axes)`` -> their flat grid indices ``k`` ``(n,)``."""
        return grid.encode(values, rounding="nearest")

    def _gates(self):
        n = self.num_qubits
        for layer in range(self.layers):
            for j, pauli in enumerate((_X, _Y)):
                for q in range(n):
                    yield ("rot", q, pauli, (2 * layer + j) * n + q)
            for q in range(n if n > 2 else n - 1):
                yield ("cx", (q, (q + 1) % n), None, None)

    def _apply(self, psi: np.ndarray, gate, theta, inverse=False) -> np.ndarray:
        kind, q, pauli, i = gate
        if kind == "cx":
            rows = np.arange(1 << self.num_qubits)
            return psi[np.where(rows >> q[0] & 1, rows ^ (1 << q[1]), rows)]
        t = -theta[i] if inverse else theta[i]
        m = np.cos(t / 2) * np.eye(2) - 1j * np.sin(t / 2) * pauli
        v = psi.reshape(1 << (self.num_qubits - 1 - q), 2, -1)
        out = np.empty_like(v)
        out[:, 0] = m[0, 0] * v[:, 0] + m[0, 1] * v[:, 1]
        out[:, 1] = m[1, 0] * v[:, 0] + m[1, 1] * v[:, 1]
        return out.reshape(psi.shape)

    def forward_backward(self, theta, index, d_of_e=None):
        """Expectations ``(n, K)`` of ``U|k>``; ``dL/dtheta`` for ``dL/de = d_of_e(e)``."""
        theta = np.asarray(theta, dtype=float)
        gates, states = list(self._gates()), []
        psi = np.zeros((1 << self.num_qubits, len(index)), dtype=complex)
        psi[np.asarray(index), np.arange(len(index))] = 1.0
        for gate in gates:
            psi = self._apply(psi, gate, theta)
            states.append(psi)
        signs = _z_signs(self.num_qubits, self.observables, msb_first=False)
        e = (np.abs(psi) ** 2).T @ signs
        if d_of_e is None:
            return e, None
        lam = psi * (signs @ np.asarray(d_of_e(e)).T) * 2.0
        grad = np.zeros(self.num_angles)
        for gate, after in zip(reversed(gates), reversed(states)):
            kind, q, pauli, i = gate
            if kind == "rot":
                p_psi = self._apply(after, ("rot", q, pauli, 0), np.array([np.pi]))  # -i P psi
                grad[i] = np.sum(np.real(np.conj(lam) * p_psi)) / 2.0
            lam = self._apply(lam, gate, theta, inverse=True)
        return e, grad

    def _loss_grad(self, x, k, y):
        losses = []

        def d_of_e(e):
            d_e = np.zeros_like(e)
            for a in range(self.arms):
                w, _, r = _readout(e, y[:, a])
                losses.append(np.mean(np.sum(r * r, axis=1)) / self.arms)
                d_e += 2.0 * r @ w / (len(k) * self.arms)
            return d_e

        grad = self.forward_backward(x, k, d_of_e)[1]
        return sum(losses), grad

    def _features(self, angles, k) -> list[np.ndarray]:
        return [self.forward_backward(angles[0], np.asarray(k, np.int64))[0]] * self.arms


_NOT_GIVEN = object()  # check_surrogate's defaults: a None passed in is checked (and refused)


def check_surrogate(model, params=_NOT_GIVEN, case=_NOT_GIVEN) -> SurrogateModel:
    """``model`` if a :class:`SurrogateModel`, with ``params`` and ``case`` (if given) that fit."""
    instance(model, "model", SurrogateModel, "qkinlib.surrogate.SurrogateModel")
    if params is not _NOT_GIVEN:
        model.check_params(params)
    if case is not _NOT_GIVEN:
        _check_case(model, case)
    return model


def _check_case(model, case) -> None:
    instance(case, "case", Case, "qkinlib.cases.Case")
    try:
        model.check_grid(case.grid)
    except ValueError as exc:
        raise ValueError(f"case {case.name!r} does not fit the model: {exc}") from None
    planar = isinstance(model, SurrogateModel)
    want = tuple(a.arm for a in model.arms) if planar else getattr(model, "arms", None)
    if want is not None and want != (tuple(case.arms) if planar else len(case.arms)):
        built = f"the model built for {model.case_name!r}: its arms {case.arms} differ from {want}"
        raise ValueError(f"case {case.name!r} does not fit {built}")


def _arm_circuit(arm: PlanarArm, names: tuple[str, ...]) -> ArmCircuit:
    uploads = []
    for k in range(len(arm.angles)):
        uploads += [tuple(names.index(a) for a in arm.angles[: k + 1])] * 2
    uploads += [(names.index(x),) for x in arm.lengths if isinstance(x, str)]
    n = len(uploads)
    ring = tuple((w, (w + 1) % n) for w in range(n)) if n > 2 else ((0, 1),)
    return ArmCircuit(tuple(uploads), ring, _zstrings(n), arm)


def build_model(
    case: Case, *, layers: int = 1, length_encoding: str = "arccos", circuit: str = "kinematic"
):
    """The surrogate circuit family for ``case`` (each arm a :class:`~qkinlib.problem.PlanarArm`).

    ``length_encoding``: ``"arccos"`` (FK exactly in the spectrum) or ``"linear"``;
    ``circuit``: ``"kinematic"`` (:class:`SurrogateModel`, <= 8 layers, 10 wires per arm,
    24 in all) or ``"fig3"`` (:class:`PaperAnsatz`, <= 32 layers and 12 grid qubits).

    Examples
    --------
    >>> from qkinlib import cases
    >>> model = build_model(cases.two_dof(3), layers=2, length_encoding="linear")
    >>> model.num_wires, model.layers, model.length_encoding
    (6, 2, 'linear')
    >>> ansatz = build_model(cases.two_dof(2), circuit="fig3", layers=3)
    >>> ansatz.num_qubits, ansatz.num_angles, len(ansatz.observables)
    (8, 48, 36)
    """
    instance(case, "case", Case, "qkinlib.cases.Case")
    fig3 = choice(circuit, "circuit", ("kinematic", "fig3")) == "fig3"
    layers = integer(layers, "layers", low=1, high=32 if fig3 else 8)
    choice(length_encoding, "length_encoding", LENGTH_ENCODINGS)
    grid = case.grid
    n = grid.num_qubits
    if fig3 and n > 12:
        raise ValueError(f"case {case.name!r}: {n} grid qubits, the ansatz at most 12")
    if fig3:
        return PaperAnsatz(case.name, n, layers, len(case.arms))
    used_angles = {a for arm in case.arms for a in arm.angles}
    used_lengths = {x for arm in case.arms for x in arm.lengths if isinstance(x, str)}
    for name in used_angles | used_lengths:
        grid.axis(name)  # ValueError naming a missing axis
    specs = []
    for ax in grid.axes:
        if ax.name in used_angles and not ax.periodic:
            raise ValueError(f"joint angle axis {ax.name!r} must be periodic")
        if ax.name in used_angles | used_lengths:
            kind = "angle" if ax.name in used_angles else "length"
            specs.append(_InputSpec(ax.name, kind, ax.low, ax.high))
    arms = [_arm_circuit(arm, tuple(s.name for s in specs)) for arm in case.arms]
    if sum(a.num_wires for a in arms) > 24 or max(a.num_wires for a in arms) > 10:
        wires = [a.num_wires for a in arms]
        raise ValueError(f"case {case.name!r} needs {wires} wires; at most 10 per arm, 24 in all")
    return SurrogateModel(case.name, specs, arms, layers, length_encoding)


def _pennylane_qnode(model: SurrogateModel, params: SurrogateParams):
    import pennylane as qml

    @qml.qnode(qml.device("default.qubit", wires=model.num_wires))
    def circuit(phi):
        out = []
        for arm, off, angles in zip(model.arms, model.wire_offsets, params.angles):
            for w, ups in enumerate(arm.uploads):
                for i in ups:
                    qml.RY(phi[..., i], wires=off + w)
            for gate, theta in arm.gates(angles):
                (qml.RY if len(gate) == 1 else qml.CRY)(theta, wires=[off + w for w in gate])
        for arm, off in zip(model.arms, model.wire_offsets):
            for obs in arm.observables:
                op = qml.Z(off + obs[0])
                for w in obs[1:]:
                    op = op @ qml.Z(off + w)
                out.append(qml.expval(op))
        return out

    return circuit


@dataclass(frozen=True, eq=False)
class QiskitSurrogate:
    """The circuit (free ``inputs``) and readouts ``sum_k W[c, k] Z_k + b[c] I`` (m) per arm."""

    circuit: object
    inputs: tuple
    observables: tuple
    model: SurrogateModel
    params: SurrogateParams

    def bound(self, grid: Grid, value):
        """The circuit for one configuration ``value`` ``(num_axes,)``, every angle bound."""
        self.model.check_grid(grid)
        value = array(value, "value")
        if value.shape != (len(grid.axes),):
            raise ValueError(f"value must have shape ({len(grid.axes)},) for grid {grid!r}")
        phi = self.model._encode(grid, value[None])[0]
        return _circuit(self.model, self.params, [float(x) for x in phi])


def _circuit(model: SurrogateModel, params: SurrogateParams, phi):
    from qiskit import QuantumCircuit

    qc = QuantumCircuit(model.num_wires, name=f"U_QML_{model.case_name}")
    for arm, off, angles in zip(model.arms, model.wire_offsets, params.angles):
        for w, ups in enumerate(arm.uploads):
            for i in ups:
                qc.ry(phi[i], off + w)
        append_trained_layers(qc, arm, angles, off)
    return qc


def append_trained_layers(qc, arm: ArmCircuit, angles, offset: int) -> None:
    """Append an arm's trained layers (``angles`` rad) to ``qc``, its wire 0 on ``offset``."""
    for gate, theta in arm.gates(angles):
        (qc.ry if len(gate) == 1 else qc.cry)(float(theta), *[offset + w for w in gate])


def to_qiskit(model: SurrogateModel, params: SurrogateParams) -> QiskitSurrogate:
    """The trained circuit (inputs free) and its readout observables in Qiskit.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(2)
    >>> exported = to_qiskit(*surrogate.load_pretrained(case))
    >>> exported.circuit.num_qubits, exported.circuit.num_parameters, len(exported.observables)
    (6, 4, 2)
    """
    check_surrogate(model, params)
    return _export(model, params)


def _export(model: SurrogateModel, params: SurrogateParams) -> QiskitSurrogate:
    from qiskit.circuit import ParameterVector
    from qiskit.quantum_info import SparsePauliOp

    phi, n, readouts = ParameterVector("phi", len(model.inputs)), model.num_wires, []
    for a, arm in enumerate(model.arms):
        off = model.wire_offsets[a]
        strings = [("Z" * len(o), [off + w for w in o]) for o in arm.observables]
        for c in range(2):
            terms = [(s, q, float(params.weights[a][c, k])) for k, (s, q) in enumerate(strings)]
            terms.append(("", [], float(params.bias[a][c])))
            readouts.append(SparsePauliOp.from_sparse_list(terms, n).simplify(atol=0.0))
    qc = _circuit(model, params, phi)
    return QiskitSurrogate(qc, tuple(phi), tuple(readouts), model, params)


def _estimate(exported: QiskitSurrogate, phi) -> np.ndarray:
    from qiskit.primitives import StatevectorEstimator

    order = [exported.inputs.index(p) for p in exported.circuit.parameters]
    pub = (exported.circuit, [[o] for o in exported.observables], np.asarray(phi)[:, order])
    return np.asarray(StatevectorEstimator().run([pub]).result()[0].data.evs, dtype=float).T


def _product_distribution(p1: np.ndarray) -> np.ndarray:  # from P(bit q = 1), qubit 0 LSB
    out = np.ones(1)
    for p in p1:
        out = np.kron(np.array([1.0 - p, p]), out)
    return out


def _conditional_means(cost: np.ndarray, p1: np.ndarray) -> tuple[float, np.ndarray]:
    """``E[cost]`` and ``E[cost | bit q = b]`` ``(N, 2)`` under the product distribution."""
    n = p1.size
    partial, t = [None] * n, cost
    for q in range(n - 1, -1, -1):  # t holds qubits q..0, qubit q most significant
        partial[q] = t.reshape(2, -1)
        t = (1.0 - p1[q]) * partial[q][0] + p1[q] * partial[q][1]
    out, lower = np.empty((n, 2)), np.ones(1)
    for q in range(n):
        out[q] = partial[q] @ lower
        lower = np.kron(np.array([1.0 - p1[q], p1[q]]), lower)
    return float(t[0]), out


@dataclass(frozen=True, eq=False)
class LearnedStatePreparation:
    """``A = prod_q RY(angles[q])``, qubit ``q`` bit ``q`` of the index; ``history``: ``F``."""

    grid: Grid
    angles: np.ndarray
    temperature: float
    history: np.ndarray
    wall_time: float

    def qubit_probabilities(self) -> np.ndarray:
        """``P(bit q = 1) = sin^2(angles[q] / 2)``, shape ``(N,)``."""
        return np.sin(self.angles / 2) ** 2

    def probabilities(self) -> np.ndarray:
        """``|<x|A|0>|^2`` for every flat index, shape ``(2**N,)``."""
        require_memory(8 * self.grid.size, f"the distribution of {self.grid.num_qubits} qubits")
        return _product_distribution(self.qubit_probabilities())

    def good_probability(self, marked) -> float:
        """``a = sum_{x marked} P(x)`` for a boolean mask ``marked`` ``(2**N,)``."""
        marked = np.asarray(marked)
        if marked.shape != (self.grid.size,) or marked.dtype != bool:
            raise ValueError(f"marked must be a boolean mask of shape ({self.grid.size},)")
        bits = (np.flatnonzero(marked)[:, None] >> np.arange(self.grid.num_qubits)) & 1
        p1 = self.qubit_probabilities()
        return float(np.sum(np.prod(np.where(bits == 1, p1, 1.0 - p1), axis=1)))

    def to_search(self) -> StatePreparation:
        """For ``qkinlib.search.grover(..., state_preparation=...)``: marginals, ``RY`` circuit."""
        from qiskit import QuantumCircuit

        qc = QuantumCircuit(self.grid.num_qubits, name="A_learned")
        for q, beta in enumerate(self.angles):
            qc.ry(float(beta), q)
        p1, grid = self.qubit_probabilities(), self.grid
        marginals = [_product_distribution(p1[list(grid.qubit_indices(a.name))]) for a in grid.axes]
        prep = StatePreparation.product(grid, marginals, name="learned_ry")
        return dataclasses.replace(prep, qc=qc)


def learn_state_preparation(
    cost, grid: Grid, *, temperature: float, steps: int = 300, learning_rate: float = 0.1, seed=0
) -> LearnedStatePreparation:
    """Train ``A = prod RY(beta_q)`` on ``cost`` ``(2**N,)`` (grid index order) by Adam.

    Minimizes ``F = E_A[cost] / T - H(A)`` from ``beta = pi/2 + N(0, 0.01)`` (``seed``);
    lower ``temperature`` (cost units) concentrates ``A`` on low cost.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof(2)
    >>> cost = surrogate.surrogate_cost(case, *surrogate.load_pretrained(case))
    >>> prep = learn_state_preparation(cost, case.grid, temperature=0.5, steps=100, seed=0)
    >>> prep.qubit_probabilities().round(2)  # P(bit q = 1)
    array([0.6 , 0.13, 0.71, 0.02])
    """
    instance(grid, "grid", Grid, "qkinlib.encoding.Grid")
    c = array(cost, "cost")
    if c.shape != (grid.size,):
        raise ValueError(f"cost must have shape ({grid.size},) (one per grid point), got {c.shape}")
    temperature = real(temperature, "temperature", low=0.0, low_open=True, unit="cost units")
    steps = integer(steps, "steps", low=1)
    learning_rate = real(learning_rate, "learning_rate", low=0.0, low_open=True)
    seed = integer(seed, "seed", low=0)
    n = grid.num_qubits
    seconds = steps * (1e-4 + 6 * grid.size * budget.STATEVECTOR_SECONDS_PER_AMPLITUDE)
    what = f"learning a state preparation with steps={steps} over 2**{n} states"
    budget.require_time(seconds, what)
    clip = 1e-12  # keeps log p finite at p -> 0 or 1
    shifted = (c - c.min()) / temperature  # a constant shift leaves the optimum unchanged
    beta = np.pi / 2 + np.random.default_rng(seed).normal(0.0, 0.01, n)
    m, v, history = np.zeros(n), np.zeros(n), np.empty(steps)
    t0 = time.perf_counter()
    for s in range(steps):
        p1 = np.clip(np.sin(beta / 2) ** 2, clip, 1 - clip)
        energy, conditional = _conditional_means(shifted, p1)
        history[s] = energy + np.sum(p1 * np.log(p1) + (1 - p1) * np.log(1 - p1))
        g = (conditional[:, 1] - conditional[:, 0] + np.log(p1 / (1 - p1))) * 0.5 * np.sin(beta)
        m, v = 0.9 * m + 0.1 * g, 0.999 * v + 0.001 * g * g
        rms = np.sqrt(v / (1 - 0.999 ** (s + 1))) + 1e-8
        beta = beta - learning_rate * (m / (1 - 0.9 ** (s + 1))) / rms
    beta = np.arccos(np.cos(beta))  # same P in [0, pi]: non-negative amplitudes, like sqrt(P)
    return LearnedStatePreparation(grid, beta, temperature, history, time.perf_counter() - t0)
