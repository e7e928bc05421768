"""The public API as data for the attack tests: every function, its parameters, bad values.

Each :class:`Target` is one public callable with a set of *good* arguments (a cheap
call that works) and, per parameter, the bad values it must refuse with a clear
``TypeError`` / ``ValueError`` naming that parameter. Bad values come from the
parameter's kind (an integer count, a finite real, a truth value, an option name, an
array of a given shape, grid indices, an object of a library type, a callable, a
path); ``tests/test_attack.py`` draws further ones with hypothesis, and
``tests/attack_census.py`` runs every listed one and prints the fractions.

``CONSISTENCY`` lists calls whose arguments are each fine but contradict each other,
or whose computed values are not (a cost term returning NaN); they must be refused
the same way, naming the parameter given in the entry.
"""

from __future__ import annotations

import atexit
import math
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from unittest import mock

import numpy as np
from qiskit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp

from qkinlib import cases, classical, coherent, cost, encoding, kinematics, search, surrogate
from qkinlib import hardware as hw
from qkinlib.classical.box import box as classical_box
from qkinlib.comparison.methods import with_targets
from qkinlib.hardware.backend import CircuitCounts, SampleRun
from qkinlib.hardware.mitigation import AssignmentCalibration
from qkinlib.surrogate.model import encode_length

NAN, INF = math.nan, math.inf


# ---------------------------------------------------------------- bad values by kind


def ints(good: int = 2, *, low: int | None = None, optional: bool = False, huge: bool = True):
    """An integer count: floats, truth values, strings, NaN and (unless bounded) a googol."""
    bad = [("float", good + 0.5), ("bool", True), ("str", str(good)), ("nan", NAN)]
    if huge:
        bad.append(("huge", 10**100))
    if not optional:
        bad.append(("None", None))
    if low is not None:
        bad.append(("below", low - 1))
    return bad


def reals(good: float = 0.5, *, low: float | None = None, optional: bool = False):
    """A finite real number: NaN, infinities, strings, truth values, complex, a list."""
    bad = [
        ("nan", NAN),
        ("inf", INF),
        ("-inf", -INF),
        ("str", str(good)),
        ("bool", True),
        ("complex", 1j),
        ("list", [good]),
    ]
    if not optional:
        bad.append(("None", None))
    if low is not None:
        bad.append(("below", low - 1.0))
    return bad


def bools(*, optional: bool = False):
    bad = [("int", 1), ("str", "yes")]
    return bad if optional else bad + [("None", None)]


def choices(*, optional: bool = False):
    bad = [("unknown", "bogus"), ("int", 3), ("list", ["x"])]
    return bad if optional else bad + [("None", None)]


def seeds():
    return [("negative", -1), ("float", 1.5), ("str", "7"), ("bool", True)]


def objects(*, optional: bool = False):
    bad = [("str", "x"), ("int", 3), ("list", [])]
    return bad if optional else bad + [("None", None)]


def funcs(*, optional: bool = False):
    bad = [("int", 3), ("str", "f")]
    return bad if optional else bad + [("None", None)]


def texts(*, optional: bool = False, extra=()):
    bad = [("int", 3), ("bytes", b"x")] + list(extra)
    return bad if optional else bad + [("None", None)]


def paths(*, optional: bool = False):
    bad = [("int", 3), ("list", ["a"])]
    return bad if optional else bad + [("None", None)]


def arrays(
    good, *, wrong_shape=None, negative: bool = False, optional: bool = False, empty: bool = True
):
    """An array like ``good``: one NaN, one infinity, complex, strings, empty, ragged.

    ``empty=False`` where an empty array is a valid (empty) batch.
    """
    g = np.array(good, dtype=float)
    with_nan, with_inf = g.copy(), g.copy()
    with_nan.flat[0], with_inf.flat[-1] = NAN, INF
    bad = [
        ("nan", with_nan),
        ("inf", with_inf),
        ("complex", g + 1j),
        ("str", "abc"),
        ("ragged", [[0.1], [0.1, 0.2]]),
        ("object", {"x": 1}),
    ]
    if empty:
        bad.append(("empty", np.empty((0,))))
    if wrong_shape is not None:
        bad.append(("shape", wrong_shape))
    if negative:
        neg = g.copy()
        neg.flat[0] = -abs(neg.flat[0]) - 1.0
        bad.append(("negative", neg))
    if not optional:
        bad.append(("None", None))
    return bad


def index_arrays(size: int, *, optional: bool = False):
    """Grid indices: floats (no truncation), negative, out of range, strings, booleans."""
    bad = [
        ("float", [1.5, 2.7]),
        ("negative", [-1]),
        ("too large", [size]),
        ("str", "ab"),
        ("bool", [True, False]),
        ("ragged", [[0], [1, 2]]),
        ("nan", [NAN]),
    ]
    return bad if optional else bad + [("None", None)]


# ---------------------------------------------------------------- the objects good calls use


def _ghz(n: int = 2) -> QuantumCircuit:
    qc = QuantumCircuit(n, name=f"ghz{n}")
    qc.h(0)
    for i in range(n - 1):
        qc.cx(i, i + 1)
    qc.measure_all()
    return qc


C1 = cases.one_dof(3)
C2 = cases.two_dof(2)
CD = cases.dual_arm(2)
GRID = C2.grid
AXIS = GRID.axes[2]
COST16 = np.linspace(0.0, 1.0, 16)
MASK16 = COST16 <= 0.3
RNG = np.random.default_rng(0)
VALUES2 = GRID.decode(np.arange(4))
MARKED = search.marked_set(COST16, 0.3)
PREP = search.StatePreparation.uniform(4)
MODEL = surrogate.build_model(C1)
_INIT = MODEL.init_params(np.random.default_rng(0))
PARAMS = surrogate.SurrogateParams(  # readout weights non-zero: Qiskit refuses empty observables
    _INIT.angles, tuple(np.ones_like(w) for w in _INIT.weights), _INIT.bias
)
LEARNED = surrogate.learn_state_preparation(COST16, cases.one_dof(2).grid, temperature=0.1, steps=2)
DEVICE = hw.emulated_device("fake_manila")
GHZ = _ghz(2)
COUNTS = CircuitCounts("ghz2", (0, 1), {"00": 40, "11": 60})
RUN = SampleRun(
    "ghz2",
    "fake_manila",
    False,
    None,
    "done",
    100,
    1,
    {},
    "2026-01-01T00:00:00+00:00",
    {},
    (COUNTS,),
)
CALIBRATION = AssignmentCalibration("fake_manila", (0, 1), "tensored", (np.eye(2), np.eye(2)), 100)
MITIGATED = hw.mitigate(COUNTS, CALIBRATION)
RUN_DIR = tempfile.mkdtemp(prefix="qkinlib-attack-")
atexit.register(shutil.rmtree, RUN_DIR, True)
TRAINED = surrogate.train(MODEL, C1, train_size=8, steps=2)
PARAMS_PATH = TRAINED.save(f"{RUN_DIR}/params.npz")
OBSERVABLE = SparsePauliOp.from_list([("ZI", 1.0), ("IZ", 0.5)])
REPORT = hw.resource_report(GHZ, DEVICE, seed=1, mode="unrouted")
COMPILED = coherent.compile_case(cases.one_dof(2))
DECOMPOSITION = coherent.decompose_case(cases.one_dof(2))
BOX = classical_box(C2)
RESULT = classical.closed_form(C2)
TERM = cost.Term("t", 1.0, lambda v: np.zeros(len(v)))
ARM = cases.PlanarArm(("theta1", "theta2"), ("l1", "l2"))


# ---------------------------------------------------------------- targets


@dataclass(frozen=True)
class Target:
    """A public callable, the arguments of one cheap good call, and bad values per parameter."""

    name: str
    func: Callable
    good: dict
    bad: dict = field(default_factory=dict)
    live: bool = True  # False: no good call exists offline (it needs IBM Quantum)

    def call(self, **override):
        """``func`` with the good arguments, some replaced."""
        return self.func(**{**self.good, **override})

    def cases(self):
        """Every ``(parameter, label, value)`` of this target."""
        return [(p, label, v) for p, values in self.bad.items() for label, v in values]


def T(label, func, good, /, live=True, **bad):
    return Target(label, func, good, bad, live)


ENCODING = [
    T(
        "encoding.Axis",
        encoding.Axis,
        dict(name="x", low=0.0, high=1.0, qubits=3, periodic=False, unit="m"),
        name=texts(extra=[("empty", "")]),
        low=reals(0.0),
        high=reals(1.0) + [("below low", -1.0)],
        qubits=ints(3, low=1),
        periodic=bools(),
        unit=texts(),
    ),
    T(
        "encoding.Grid",
        encoding.Grid,
        dict(axes=list(GRID.axes)),
        axes=[
            ("empty", []),
            ("str", "abc"),
            ("ints", [1, 2]),
            ("one Axis", AXIS),
            ("duplicate", [AXIS, AXIS]),
            ("None", None),
        ],
    ),
    T("Grid.split", lambda index: GRID.split(index), dict(index=[0, 5]), index=index_arrays(256)),
    T("Grid.decode", lambda index: GRID.decode(index), dict(index=[0, 5]), index=index_arrays(256)),
    T(
        "Grid.encode",
        lambda values, rounding="floor": GRID.encode(values, rounding=rounding),
        dict(values=VALUES2, rounding="floor"),
        values=arrays(VALUES2, wrong_shape=np.zeros((2, 3))),
        rounding=choices(),
    ),
    T(
        "Grid.join",
        lambda levels: GRID.join(levels),
        dict(levels=[[0, 1, 2, 3]]),
        levels=[
            ("float", [[0.5, 1, 2, 3]]),
            ("shape", [[0, 1]]),
            ("too large", [[4, 0, 0, 0]]),
            ("negative", [[-1, 0, 0, 0]]),
            ("str", "ab"),
            ("None", None),
        ],
    ),
    T(
        "Grid.bitstring",
        lambda index: GRID.bitstring(index),
        dict(index=3),
        index=ints(3, low=0) + [("too large", 256)],
    ),
    T(
        "Grid.from_bitstring",
        lambda bits: GRID.from_bitstring(bits),
        dict(bits="00000011"),
        bits=texts(extra=[("digits", "00000012"), ("short", "01")]),
    ),
    T(
        "Grid.chunks",
        lambda chunk_size: next(iter(GRID.chunks(chunk_size))),
        dict(chunk_size=16),
        chunk_size=ints(16, low=1, huge=False),
    ),
    T(
        "Grid.axis",
        lambda name: GRID.axis(name),
        dict(name="l1"),
        name=texts(extra=[("unknown", "l9")]),
    ),
    T(
        "Grid.qubit_indices",
        lambda name: GRID.qubit_indices(name),
        dict(name="l1"),
        name=texts(extra=[("unknown", "l9")]),
    ),
    T(
        "Axis.value",
        lambda index: AXIS.value(index),
        dict(index=[0, 3]),
        index=index_arrays(4),
    ),
    T(
        "Axis.index",
        lambda value, rounding="floor": AXIS.index(value, rounding=rounding),
        dict(value=[0.5, 1.0], rounding="floor"),
        value=arrays([0.5, 1.0], empty=False) + [("outside", [5.0])],
        rounding=choices(),
    ),
]

Q2 = np.array([[0.1, 0.2], [0.3, 0.4]])
L2 = np.array([1.0, 0.5])

KINEMATICS = [
    T(
        "kinematics.planar_fk",
        kinematics.planar_fk,
        dict(q=Q2, lengths=L2, base=(0.0, 0.0)),
        q=arrays(Q2),
        lengths=arrays(L2, wrong_shape=[1.0, 0.5, 0.2], negative=True),
        base=arrays([0.0, 0.0], wrong_shape=[0.0, 0.0, 0.0]),
    ),
    T(
        "kinematics.planar_joint_positions",
        kinematics.planar_joint_positions,
        dict(q=Q2, lengths=L2, base=(0.0, 0.0)),
        q=arrays(Q2),
        lengths=arrays(L2, wrong_shape=[1.0, 0.5, 0.2], negative=True),
        base=arrays([0.0, 0.0], wrong_shape=[0.0]),
    ),
    T(
        "kinematics.planar_jacobian",
        kinematics.planar_jacobian,
        dict(q=Q2, lengths=L2),
        q=arrays(Q2),
        lengths=arrays(L2, wrong_shape=[1.0, 0.5, 0.2], negative=True),
    ),
    T(
        "kinematics.manipulability",
        kinematics.manipulability,
        dict(jacobian=np.ones((3, 2, 2))),
        jacobian=arrays(np.ones((3, 2, 2)), wrong_shape=np.ones(3)),
    ),
    T(
        "kinematics.gravity_torques",
        kinematics.gravity_torques,
        dict(q=Q2, lengths=L2, masses=(1.0, 1.0), g=9.81),
        q=arrays(Q2),
        lengths=arrays(L2, negative=True),
        masses=arrays([1.0, 1.0], wrong_shape=[1.0, 1.0, 1.0], negative=True),
        g=reals(9.81),
    ),
    T(
        "kinematics.rot_z",
        kinematics.rot_z,
        dict(phi=[0.1, 0.2]),
        phi=arrays([0.1, 0.2], empty=False),
    ),
    T(
        "kinematics.so3_geodesic",
        kinematics.so3_geodesic,
        dict(R1=np.eye(3), R2=np.eye(3)),
        R1=arrays(np.eye(3), wrong_shape=np.eye(2)),
        R2=arrays(np.eye(3), wrong_shape=np.eye(4)),
    ),
    T(
        "kinematics.two_link_ik",
        kinematics.two_link_ik,
        dict(target=(1.0, 0.5), l1=1.0, l2=0.8, tol=1e-12),
        target=arrays([1.0, 0.5], wrong_shape=[1.0, 0.5, 0.0]),
        l1=reals(1.0, low=0.0),
        l2=reals(0.8, low=0.0),
        tol=reals(1e-12, low=0.0),
    ),
    T(
        "kinematics.point_segment_distance",
        kinematics.point_segment_distance,
        dict(p=[0.0, 1.0], a=[0.0, 0.0], b=[1.0, 0.0]),
        p=arrays([0.0, 1.0], wrong_shape=[0.0, 1.0, 2.0]),
        a=arrays([0.0, 0.0]),
        b=arrays([1.0, 0.0]),
    ),
    T(
        "kinematics.segment_distance",
        kinematics.segment_distance,
        dict(a0=[0.0, 0.0], a1=[1.0, 0.0], b0=[0.0, 1.0], b1=[1.0, 1.0]),
        a0=arrays([0.0, 0.0], wrong_shape=[0.0]),
        a1=arrays([1.0, 0.0]),
        b0=arrays([0.0, 1.0]),
        b1=arrays([1.0, 1.0]),
    ),
    T(
        "kinematics.antipodal_force_closure",
        kinematics.antipodal_force_closure,
        dict(p1=[-1.0, 0.0], p2=[1.0, 0.0], centre=[0.0, 0.0], friction=0.5),
        p1=arrays([-1.0, 0.0], wrong_shape=[0.0]),
        p2=arrays([1.0, 0.0]),
        centre=arrays([0.0, 0.0]),
        friction=reals(0.5, low=0.0),
    ),
]

COST = [
    T(
        "cost.position_error",
        cost.position_error,
        dict(positions=[[1.0, 0.0]], target=[0.0, 0.0]),
        positions=arrays([[1.0, 0.0]], wrong_shape=[[1.0, 0.0, 0.0]]),
        target=arrays([0.0, 0.0]),
    ),
    T(
        "cost.orientation_error",
        cost.orientation_error,
        dict(rotations=np.eye(3)[None], target_rotation=np.eye(3)),
        rotations=arrays(np.eye(3)[None], wrong_shape=np.eye(2)),
        target_rotation=arrays(np.eye(3)),
    ),
    T(
        "cost.manipulability_cost",
        cost.manipulability_cost,
        dict(manipulability=[0.5, 0.2]),
        manipulability=arrays([0.5, 0.2], negative=True, empty=False),
    ),
    T(
        "cost.energy_cost",
        cost.energy_cost,
        dict(torques=[[1.0, 2.0]]),
        torques=arrays([[1.0, 2.0]], empty=False),
    ),
    T(
        "cost.collision_cost",
        cost.collision_cost,
        dict(min_distance=[0.1, 0.2], floor=1e-6),
        min_distance=arrays([0.1, 0.2], empty=False),
        floor=reals(1e-6, low=0.0),
    ),
    T(
        "cost.Term",
        cost.Term,
        dict(name="t", weight=1.0, function=lambda v: np.zeros(len(v))),
        name=texts(extra=[("empty", "")]),
        weight=reals(1.0),
        function=funcs(),
    ),
    T(
        "cost.Cost",
        cost.Cost,
        dict(grid=GRID, terms=(TERM,)),
        grid=objects(),
        terms=[("empty", ()), ("str", "abc"), ("ints", (1, 2)), ("one Term", TERM), ("None", None)],
    ),
    T("Cost.at", lambda index: C2.cost.at(index), dict(index=[0, 3]), index=index_arrays(256)),
    T(
        "Cost.__call__",
        lambda values: C2.cost(values),
        dict(values=VALUES2),
        values=arrays(VALUES2, wrong_shape=np.zeros((2, 3))),
    ),
    T(
        "Cost.chunks",
        lambda chunk_size=16: next(iter(C2.cost.chunks(chunk_size))),
        dict(chunk_size=16),
        chunk_size=ints(16, low=1, huge=False),
    ),
]

CASES = [
    T(
        "cases.one_dof",
        cases.one_dof,
        dict(qubits=3, target=(0.5, 0.5), tolerance=0.005),
        qubits=ints(3, low=1),
        target=arrays([0.5, 0.5], wrong_shape=[0.5, 0.5, 0.5]),
        tolerance=reals(0.005, low=0.0),
    ),
    T(
        "cases.two_dof",
        cases.two_dof,
        dict(qubits=2, target=(1.2, 0.8), tolerance=0.005, masses=(1.0, 1.0)),
        qubits=ints(2, low=1),
        target=arrays([1.2, 0.8], wrong_shape=[1.2]),
        tolerance=reals(0.005, low=0.0),
        masses=arrays([1.0, 1.0], wrong_shape=[1.0, 1.0, 1.0], negative=True),
    ),
    T(
        "cases.dual_arm",
        cases.dual_arm,
        dict(
            qubits=2,
            lengths=(0.5, 0.4),
            base_separation=1.2,
            object_centre=(0.0, 0.5),
            object_radius=0.15,
            tolerance=0.005,
            friction=0.5,
        ),
        qubits=ints(2, low=1),
        lengths=arrays([0.5, 0.4], wrong_shape=[0.5, 0.4, 0.3], negative=True),
        base_separation=reals(1.2, low=0.0),
        object_centre=arrays([0.0, 0.5], wrong_shape=[0.0]),
        object_radius=reals(0.15, low=0.0),
        tolerance=reals(0.005, low=0.0),
        friction=reals(0.5, low=0.0),
    ),
    T(
        "cases.planar_chain",
        cases.planar_chain,
        dict(links=3, qubits=2, target=None, tolerance=None),
        links=ints(3, low=1),
        qubits=ints(2, low=1),
        target=arrays([0.5, 0.5], wrong_shape=[0.5], optional=True),
        tolerance=reals(0.01, low=0.0, optional=True),
    ),
    T(
        "cases.planar_arm",
        cases.planar_arm,
        dict(lengths=(0.5, 0.4), qubits=2, target=(0.6, 0.4), tolerance=0.01, base=(0.0, 0.0)),
        lengths=arrays([0.5, 0.4], wrong_shape=[[0.5, 0.4]], negative=True),
        qubits=ints(2, low=1),
        target=arrays([0.6, 0.4], wrong_shape=[0.6]),
        tolerance=reals(0.01, low=0.0),
        base=arrays([0.0, 0.0], wrong_shape=[0.0]),
    ),
    T(
        "cases.PlanarArm",
        cases.PlanarArm,
        dict(angles=("theta1", "theta2"), lengths=("l1", 0.5), base=(0.0, 0.0)),
        angles=[("str", "theta1"), ("empty", ()), ("ints", (1, 2)), ("None", None)],
        lengths=[
            ("short", ("l1",)),
            ("negative", ("l1", -0.5)),
            ("nan", ("l1", NAN)),
            ("str", "l1"),
            ("None", None),
        ],
        base=arrays([0.0, 0.0], wrong_shape=[0.0]),
    ),
    T(
        "Case.verify",
        lambda values: C2.verify(values),
        dict(values=VALUES2),
        values=arrays(VALUES2, wrong_shape=np.zeros((2, 3))),
    ),
    T(
        "Case.position_cost",
        lambda values: C2.position_cost(values),
        dict(values=VALUES2),
        values=arrays(VALUES2, wrong_shape=np.zeros((2, 5))),
    ),
    T(
        "Case.end_effectors",
        lambda values: CD.end_effectors(values),
        dict(values=CD.grid.decode(np.arange(3))),
        values=arrays(CD.grid.decode(np.arange(3)), wrong_shape=np.zeros((3, 2))),
    ),
    T(
        "Case.cost_from_positions",
        lambda positions: CD.cost_from_positions(positions),
        dict(positions=np.zeros((3, 2, 2))),
        positions=arrays(np.zeros((3, 2, 2)), wrong_shape=np.zeros((3, 1, 2))),
    ),
    T(
        "Case.object_clearance",
        lambda values: CD.object_clearance(values),
        dict(values=CD.grid.decode(np.arange(3))),
        values=arrays(CD.grid.decode(np.arange(3)), wrong_shape=np.zeros((3, 2))),
    ),
]

SEARCH = [
    T(
        "search.grover",
        search.grover,
        dict(
            cost=COST16,
            epsilon=0.3,
            method="exact",
            iterations=None,
            shots=64,
            seed=1,
            state_preparation=None,
            case=None,
            grid=None,
            oracle="auto",
        ),
        cost=arrays(COST16, wrong_shape=np.zeros(15)) + [("int", 3), ("complex", COST16 * 1j)],
        epsilon=reals(0.3),
        method=choices(),
        iterations=ints(1, low=0, optional=True),
        shots=ints(64, low=1),
        seed=seeds(),
        state_preparation=objects(optional=True)
        + [("wrong size", search.StatePreparation.uniform(5))],
        case=objects(optional=True) + [("wrong size", C1)],
        grid=objects(optional=True) + [("wrong size", C1.grid)],
        oracle=choices(),
    ),
    T(
        "search.marked_set",
        search.marked_set,
        dict(cost=C2, epsilon=C2.epsilon, chunk_size=64, structured=True),
        cost=objects() + [("nan vector", [0.1, NAN]), ("short", np.zeros(3))],
        epsilon=reals(0.01),
        chunk_size=ints(64, low=1, huge=False),
        structured=bools(),
        case=objects(optional=True) + [("another case", C1)],
        grid=objects(optional=True) + [("another grid", C1.grid)],
    ),
    T(
        "search.optimal_iterations",
        search.optimal_iterations,
        dict(num_states=16, num_marked=2),
        num_states=ints(16, low=1),
        num_marked=ints(2, low=0, huge=False) + [("above", 17)],
    ),
    T(
        "search.best_iterations",
        search.best_iterations,
        dict(good_probability=0.1),
        good_probability=reals(0.1, low=0.0) + [("above", 1.5)],
    ),
    T(
        "search.iterations.iterations_for_probability",
        search.iterations.iterations_for_probability,
        dict(good_probability=0.1),
        good_probability=reals(0.1, low=0.0) + [("above", 1.5)],
    ),
    T(
        "search.success_probability",
        search.success_probability,
        dict(good_probability=0.1, iterations=2),
        good_probability=reals(0.1, low=0.0),
        iterations=ints(2, low=0),
    ),
    T(
        "StatePreparation.uniform",
        search.StatePreparation.uniform,
        dict(num_qubits=3),
        num_qubits=ints(3, low=1),
    ),
    T(
        "StatePreparation.from_amplitudes",
        search.StatePreparation.from_amplitudes,
        dict(amplitudes=np.full(4, 0.5), name="a"),
        amplitudes=arrays(np.full(4, 0.5), wrong_shape=np.full(3, 3**-0.5))
        + [("unnormalised", np.ones(4))],
        name=texts(),
    ),
    T(
        "StatePreparation.from_probabilities",
        search.StatePreparation.from_probabilities,
        dict(probabilities=np.full(4, 0.25), name="p"),
        probabilities=arrays(np.full(4, 0.25), wrong_shape=np.full(3, 1 / 3), negative=True),
        name=texts(),
    ),
    T(
        "StatePreparation.product",
        search.StatePreparation.product,
        dict(grid=C1.grid, marginals=[np.full(8, 1 / 8)] * 2, name="product"),
        grid=objects(),
        marginals=[
            ("short", [np.full(8, 1 / 8)]),
            ("nan", [np.full(8, NAN)] * 2),
            ("wrong length", [np.full(4, 0.25)] * 2),
            ("str", "ab"),
            ("None", None),
        ],
        name=texts(),
    ),
    T(
        "StatePreparation.probabilities",
        lambda indices: PREP.probabilities(indices),
        dict(indices=[0, 3]),
        indices=index_arrays(16),
    ),
    T(
        "StatePreparation.sample",
        lambda rng, size: PREP.sample(rng, size),
        dict(rng=RNG, size=4),
        rng=seeds() + [("str", "rng")],
        size=ints(4, low=0),
    ),
    T(
        "MarkedSet.sample",
        lambda rng, size: MARKED.sample(rng, size),
        dict(rng=RNG, size=4),
        rng=[("str", "rng"), ("float", 1.5)],
        size=ints(4, low=0),
    ),
    T(
        "MarkedSet.contains",
        lambda indices: MARKED.contains(indices),
        dict(indices=[0, 3]),
        indices=index_arrays(16),
    ),
    T(
        "search.grover_circuit",
        search.grover_circuit,
        dict(marked=MASK16, iterations=1, state_preparation=None, measure=True, oracle="auto"),
        marked=objects() + [("costs", COST16), ("short mask", np.ones(3, bool))],
        iterations=ints(1, low=0),
        state_preparation=objects(optional=True),
        measure=bools(),
        oracle=choices(),
    ),
    T(
        "search.phase_oracle",
        search.phase_oracle,
        dict(mask=MASK16, form="auto"),
        mask=objects() + [("costs", COST16)],
        form=choices(),
    ),
    T(
        "search.run_circuit",
        search.run_circuit,
        dict(circuit=GHZ, shots=10, seed=1, threads=1),
        circuit=objects(),
        shots=ints(10, low=1),
        seed=seeds(),
        threads=ints(1, low=1),
    ),
    T(
        "search.bbht",
        search.bbht,
        dict(cost=COST16, epsilon=0.3, method="exact", seed=1, max_queries=None, lam=1.2),
        cost=arrays(COST16, wrong_shape=np.zeros(15)),
        epsilon=reals(0.3),
        method=choices(),
        seed=seeds(),
        max_queries=ints(10, low=0, optional=True),
        lam=reals(1.2) + [("outside", 2.0)],
        case=objects(optional=True),
        grid=objects(optional=True),
    ),
    T(
        "search.bbht_expected_queries",
        search.bbht_expected_queries,
        dict(num_states=16, num_marked=2, lam=1.2),
        num_states=ints(16, low=1),
        num_marked=ints(2, low=0, huge=False),
        lam=reals(1.2),
    ),
    T(
        "search.bbht_query_bound",
        search.bbht_query_bound,
        dict(num_states=16, num_marked=2, lam=1.2),
        num_states=ints(16, low=1),
        num_marked=ints(2, low=0, huge=False),
        lam=reals(1.2),
    ),
    T(
        "search.estimate_count",
        search.estimate_count,
        dict(cost=COST16, epsilon=0.3, evaluation_qubits=4, shots=1, seed=1),
        cost=arrays(COST16, wrong_shape=np.zeros(15)),
        epsilon=reals(0.3, optional=True),
        evaluation_qubits=ints(4, low=1),
        shots=ints(1, low=1),
        seed=seeds(),
        state_preparation=objects(optional=True),
        case=objects(optional=True),
        grid=objects(optional=True),
    ),
    T(
        "search.qpe_distribution",
        search.qpe_distribution,
        dict(good_probability=0.2, evaluation_qubits=4),
        good_probability=reals(0.2, low=0.0),
        evaluation_qubits=ints(4, low=1),
    ),
    T(
        "search.amplitude_error_bound",
        search.amplitude_error_bound,
        dict(good_probability=0.2, evaluation_qubits=4),
        good_probability=reals(0.2, low=0.0) + [("above", 1.5)],
        evaluation_qubits=ints(4, low=1),
    ),
    T(
        "search.counting.amplitude_estimation_circuit",
        search.counting.amplitude_estimation_circuit,
        dict(mask=MASK16, evaluation_qubits=2, state_preparation=None),
        mask=objects() + [("costs", COST16)],
        evaluation_qubits=ints(2, low=1),
        state_preparation=objects(optional=True),
    ),
    T(
        "search.threshold_descent",
        search.threshold_descent,
        dict(cost=COST16, method="exact", seed=1, max_queries=None, lam=1.2),
        cost=arrays(COST16, wrong_shape=np.zeros(15)),
        method=choices(),
        seed=seeds(),
        max_queries=ints(10, low=0, optional=True),
        lam=reals(1.2) + [("outside", 0.5)],
        case=objects(optional=True),
        grid=objects(optional=True),
    ),
    T(
        "search.durr_hoyer_budget",
        search.durr_hoyer_budget,
        dict(num_states=16),
        num_states=ints(16, low=1),
    ),
]

SMALL = dict(n_starts=2, seed=0, x0=None, stop="evaluation", tolerance=None, bounds=None)
BOUNDS = [
    ("str", "l1"),
    ("unknown axis", {"l9": (0.1, 1.0)}),
    ("nan", {"l1": (NAN, 1.0)}),
    ("reversed", {"l1": (1.0, 0.5)}),
    ("not a pair", {"l1": "ab"}),
]
OBJECTIVE_BAD = funcs(optional=True) + [("wrong shape", lambda v: np.zeros(3))]

CLASSICAL = [
    T(
        "classical.bfgs",
        classical.bfgs,
        dict(case=C2, **SMALL, gradient=None, max_iterations=20),
        case=objects(),
        n_starts=ints(2, low=1),
        seed=seeds(),
        x0=arrays([0.1, 0.2, 0.5, 0.5], wrong_shape=[0.1], optional=True),
        stop=choices(),
        gradient=choices(optional=True),
        max_iterations=ints(20, low=1),
        tolerance=reals(0.005, low=0.0, optional=True),
        bounds=BOUNDS,
        objective=OBJECTIVE_BAD,
    ),
    T(
        "classical.nelder_mead",
        classical.nelder_mead,
        dict(case=C2, **SMALL, simplex_scale=0.05, max_iterations=20),
        case=objects(),
        n_starts=ints(2, low=1),
        seed=seeds(),
        x0=arrays([0.1, 0.2, 0.5, 0.5], wrong_shape=[0.1, 0.2], optional=True),
        stop=choices(),
        simplex_scale=reals(0.05, low=0.0),
        max_iterations=ints(20, low=1),
        tolerance=reals(0.005, low=0.0, optional=True),
        bounds=BOUNDS,
        objective=OBJECTIVE_BAD,
    ),
    T(
        "classical.pso",
        classical.pso,
        dict(case=C2, swarm_size=4, max_iterations=3, seed=0),
        case=objects(),
        swarm_size=ints(4, low=2),
        max_iterations=ints(3, low=1),
        inertia=reals(0.7, low=0.0),
        cognitive=reals(1.5, low=0.0),
        social=reals(1.5, low=0.0),
        velocity_clamp=reals(0.2, low=0.0),
        seed=seeds(),
        stop=choices(),
        tolerance=reals(0.005, low=0.0, optional=True),
        bounds=BOUNDS,
        objective=OBJECTIVE_BAD,
    ),
    T(
        "classical.exhaustive",
        classical.exhaustive,
        dict(case=C2, chunk_size=64),
        case=objects(),
        chunk_size=ints(64, low=1),
        tolerance=reals(0.005, low=0.0, optional=True),
        objective=OBJECTIVE_BAD + [("nan", lambda v: np.full(len(v), NAN))],
    ),
    T(
        "classical.exhaustive_estimate",
        classical.exhaustive_estimate,
        dict(case=C2, sample=64),
        case=objects(),
        sample=ints(64, low=1),
        objective=OBJECTIVE_BAD,
    ),
    T(
        "classical.closed_form",
        classical.closed_form,
        dict(case=C2, lengths=None, elbow="down", tolerance=None, bounds=None),
        case=objects(),
        lengths=[
            ("str", "l1"),
            ("unknown", {"l9": 1.0}),
            ("nan", {"l1": NAN}),
            ("str value", {"l1": "1"}),
            ("outside", {"l1": 5.0}),
        ],
        elbow=choices(),
        tolerance=reals(0.005, low=0.0, optional=True),
        bounds=BOUNDS,
    ),
    T(
        "classical.convex_relaxation",
        classical.convex_relaxation,
        dict(case=C2, refine=0),
        case=objects(),
        refine=ints(0, low=0),
        tolerance=reals(0.005, low=0.0, optional=True),
        bounds=BOUNDS,
    ),
    T(
        "comparison.with_targets",
        with_targets,
        dict(case=C2, targets=[[1.0, 0.5]]),
        targets=arrays([[1.0, 0.5]], wrong_shape=[[1.0, 0.5], [0.0, 1.0]]),
    ),
    T(
        "Box.check_point",
        lambda x: BOX.check_point(x),
        dict(x=[0.1, 0.2, 0.5, 0.5]),
        x=arrays([0.1, 0.2, 0.5, 0.5], wrong_shape=[0.1]) + [("outside", [0.1, 0.2, 5.0, 0.5])],
    ),
    T(
        "ClassicalResult.value",
        lambda name: RESULT.value(name),
        dict(name="l1"),
        name=texts(extra=[("unknown", "l9")]),
    ),
]


TRAIN = dict(steps=2, batch_size=4, learning_rate=0.05, seed=0, init_scale=0.1)
V1 = C1.grid.decode(np.arange(6))

SURROGATE = [
    T(
        "surrogate.build_model",
        surrogate.build_model,
        dict(case=C1, layers=1, length_encoding="arccos"),
        case=objects(),
        layers=ints(1, low=1),
        length_encoding=choices(),
    ),
    T(
        "surrogate.model.encode_length",
        encode_length,
        dict(length=[0.5], low=0.1, high=2.0, encoding="arccos"),
        length=arrays([0.5], empty=False),
        low=reals(0.1),
        high=reals(2.0) + [("below low", 0.0)],
        encoding=choices(),
    ),
    T(
        "SurrogateModel.positions",
        lambda params, grid, values, method: MODEL.positions(params, grid, values, method),
        dict(params=PARAMS, grid=C1.grid, values=V1[:2], method="pennylane"),
        params=objects(),
        grid=objects() + [("another case", GRID)],
        values=arrays(V1[:2], wrong_shape=np.zeros((2, 3))),
        method=choices(),
    ),
    T(
        "surrogate.train",
        surrogate.train,
        dict(model=MODEL, case=C1, train_size=8, test_size=4, indices=None, **TRAIN),
        model=objects(),
        case=objects() + [("another case", C2)],
        train_size=ints(8, low=2),
        test_size=ints(4, low=0) + [("beyond the grid", 63)],
        indices=index_arrays(64, optional=True),
        steps=ints(2, low=1),
        batch_size=ints(4, low=1),
        learning_rate=reals(0.05, low=0.0),
        seed=seeds(),
        init_scale=reals(0.1, low=0.0),
    ),
    T(
        "TrainingResult.save",
        lambda path: TRAINED.save(path),
        dict(path=f"{RUN_DIR}/saved.npz"),
        path=paths(optional=True) + [("suffix", f"{RUN_DIR}/params.txt")],  # None: shipped file
    ),
    T(
        "surrogate.load_pretrained",
        surrogate.load_pretrained,
        dict(case=C1, layers=1, length_encoding="arccos", path=PARAMS_PATH),
        case=objects(),
        layers=ints(1, low=1),
        length_encoding=choices(),
        path=paths() + [("missing", "/nonexistent/params.npz")],
    ),
    T(
        "surrogate.predict_grid",
        surrogate.predict_grid,
        dict(case=C1, model=MODEL, params=PARAMS, chunk_size=16),
        case=objects() + [("another case", C2)],
        model=objects(),
        params=objects(),
        chunk_size=ints(16, low=1),
    ),
    T(
        "surrogate.surrogate_cost",
        surrogate.surrogate_cost,
        dict(case=C1, model=MODEL, params=PARAMS, chunk_size=16),
        case=objects() + [("another case", C2)],
        model=objects(),
        params=objects(),
        chunk_size=ints(16, low=1),
    ),
    T(
        "surrogate.accuracy",
        surrogate.accuracy,
        dict(case=C1, model=MODEL, params=PARAMS, indices=[0, 1, 2]),
        case=objects() + [("another case", C2)],
        model=objects(),
        params=objects(),
        indices=index_arrays(64) + [("empty", [])],
    ),
    T(
        "surrogate.oracle_confusion",
        surrogate.oracle_confusion,
        dict(case=C1, model=MODEL, params=PARAMS, epsilon=None, chunk_size=16),
        case=objects() + [("another case", C2)],
        model=objects(),
        params=objects(),
        epsilon=reals(0.01, low=0.0, optional=True),
        chunk_size=ints(16, low=1),
    ),
    T(
        "surrogate.to_qiskit",
        surrogate.to_qiskit,
        dict(model=MODEL, params=PARAMS),
        model=objects(),
        params=objects(),
    ),
    T(
        "QiskitSurrogate.bound",
        lambda grid, value: surrogate.to_qiskit(MODEL, PARAMS).bound(grid, value),
        dict(grid=C1.grid, value=V1[0]),
        grid=objects() + [("another case", GRID)],
        value=arrays(V1[0], wrong_shape=[0.5, 0.5, 0.5]),
    ),
    T(
        "surrogate.fourier_analysis",
        surrogate.fourier_analysis,
        dict(case=C1, model=MODEL, params=PARAMS, train_indices=[0, 1], test_indices=[2, 3]),
        case=objects() + [("another case", C2)],
        model=objects(),
        params=objects(),
        train_indices=index_arrays(64) + [("empty", [])],
        test_indices=index_arrays(64) + [("empty", [])],
    ),
    T(
        "surrogate.learn_state_preparation",
        surrogate.learn_state_preparation,
        dict(cost=COST16, grid=cases.one_dof(2).grid, temperature=0.1, steps=2),
        cost=arrays(COST16, wrong_shape=np.zeros(8)),
        grid=objects() + [("wrong size", GRID)],
        temperature=reals(0.1, low=0.0),
        steps=ints(2, low=1),
        learning_rate=reals(0.1, low=0.0),
        seed=seeds(),
    ),
    T(
        "SurrogateModel.encode",
        lambda grid, values: MODEL.encode(grid, values),
        dict(grid=C1.grid, values=V1),
        grid=objects() + [("another case", GRID)],
        values=arrays(V1, wrong_shape=np.zeros((6, 3))),
    ),
    T(
        "SurrogateModel.init_params",
        lambda rng, scale: MODEL.init_params(rng, scale),
        dict(rng=RNG, scale=0.1),
        rng=[("str", "rng"), ("float", 1.5)],
        scale=reals(0.1, low=0.0),
    ),
    T(
        "LearnedStatePreparation.good_probability",
        lambda marked: LEARNED.good_probability(marked),
        dict(marked=MASK16),
        marked=[("short mask", np.ones(3, bool)), ("indices", [0, 3]), ("None", None)],
    ),
]

HARDWARE = [
    T(
        "hardware.choose_device",
        hw.choose_device,
        dict(name="fake_manila", min_qubits=1, verbose=False),
        name=texts(optional=True, extra=[("unknown", "ibm_nowhere")]),
        min_qubits=ints(1, low=1) + [("above the device", 6)],
        verbose=bools(),
    ),
    T(
        "hardware.emulated_device",
        hw.emulated_device,
        dict(backend="fake_manila", simulator=None),
        backend=[("int", 3), ("unknown", "ibm_nowhere"), ("None", None)],
        simulator=objects(optional=True),
    ),
    T("Device.skipped", lambda what: DEVICE.skipped(what), dict(what="x"), what=texts()),
    T(
        "hardware.calibrate",
        hw.calibrate,
        dict(device=DEVICE, qubits=(0, 1), seed=1, shots=100, method="tensored", save=False),
        device=objects(),
        qubits=[
            ("float", [0.7]),
            ("negative", [-1]),
            ("too large", [99]),
            ("duplicate", [0, 0]),
            ("too many", range(11)),
            ("str", "01"),
            ("empty", []),
            ("None", None),
        ],
        seed=seeds(),
        shots=ints(100, low=1),
        method=choices(),
        label=texts(extra=[("bad label", "a b/c")]),
        save=bools(optional=True),
    ),
    T(
        "hardware.mitigate",
        hw.mitigate,
        dict(counts=COUNTS, calibration=CALIBRATION),
        counts=[
            ("nan", [NAN, 1.0, 0.0, 0.0]),
            ("negative", [-1.0, 1.0, 0.0, 0.0]),
            ("zero", [0.0, 0.0, 0.0, 0.0]),
            ("wrong length", [1.0, 0.0]),
            ("other qubits", CircuitCounts("c", (0, 2), {"00": 1})),
            ("dict", {"00": 3}),
            ("str", "abc"),
            ("None", None),
        ],
        calibration=objects() + [("not a calibration", RUN)],
    ),
    T(
        "MitigatedDistribution.probability",
        lambda outcomes, mitigated=True: MITIGATED.probability(outcomes, mitigated=mitigated),
        dict(outcomes=[0, 3], mitigated=True),
        outcomes=[
            ("bits", ["0x"]),
            ("too large", [7]),
            ("int", 3),
            ("float", [0.5]),
            ("None", None),
        ],
        mitigated=bools(),
    ),
    T(
        "MitigatedDistribution.distance",
        lambda ideal, mitigated=True: MITIGATED.distance(ideal, mitigated=mitigated),
        dict(ideal=[0.5, 0.0, 0.0, 0.5], mitigated=True),
        ideal=arrays([0.5, 0.0, 0.0, 0.5], wrong_shape=[1.0], negative=True),
        mitigated=bools(),
    ),
    T(
        "hardware.diagonal_moments",
        hw.diagonal_moments,
        dict(distribution=[0.25] * 4, observables=[OBSERVABLE]),
        distribution=arrays([0.25] * 4, wrong_shape=[0.5] * 3, negative=True),
        observables=objects()
        + [
            ("wrong size", [SparsePauliOp("ZZZ")]),
            ("X term", [SparsePauliOp.from_list([("XI", 1.0)])]),
            ("complex", [SparsePauliOp("ZZ", coeffs=[1j])]),
        ],
    ),
    T(
        "hardware.resource_report",
        hw.resource_report,
        dict(circuit=GHZ, device=DEVICE, seed=1, mode="unrouted"),
        circuit=objects(),
        device=objects(),
        seed=seeds(),
        mode=choices(),
    ),
    T(
        "ResourceReport.repeated",
        lambda times: REPORT.repeated(times),
        dict(times=3),
        times=ints(3, low=1),
    ),
    T(
        "hardware.load_runs",
        hw.load_runs,
        dict(label=None, hardware=None, done=False),
        label=texts(optional=True),
        hardware=bools(optional=True),
        done=bools(),
    ),
    T(
        "hardware.run_circuits",
        hw.run_circuits,
        dict(circuits=GHZ, device=DEVICE, label="ghz", seed=1, shots=20, save=False),
        circuits=[
            ("str", "qc"),
            ("int", 3),
            ("list of str", ["qc"]),
            ("empty", []),
            ("too wide", QuantumCircuit(6, 6)),
            ("unmeasured", QuantumCircuit(2)),
            ("None", None),
        ],
        device=objects(),
        label=texts(extra=[("bad label", "a b/c"), ("empty", "")]),
        seed=seeds(),
        shots=ints(20, low=1),
        save=bools(optional=True),
    ),
]

COHERENT = [
    T(
        "coherent.compile_case",
        coherent.compile_case,
        dict(case=cases.one_dof(2), epsilon=None, fuzz_fraction=0.5),
        case=objects()
        + [
            ("weighted", replace(C2, cost=cost.Cost(GRID, (TERM,)))),
            (
                "named position",
                replace(C2, cost=cost.Cost(GRID, (cost.Term("position", 1.0, TERM.function),))),
            ),
        ],
        epsilon=reals(0.01, low=0.0, optional=True) + [("tiny", 1e-300)],
        fuzz_fraction=reals(0.5, low=0.0),
    ),
    T(
        "CompiledCost.circuit",
        COMPILED.circuit,
        dict(iterations=1, measure=True),
        iterations=ints(1, low=0),
        measure=bools(),
    ),
    T("coherent.decompose_case", coherent.decompose_case, dict(case=C2), case=objects()),
    T(
        "Decomposition.evaluate",
        DECOMPOSITION.evaluate,
        dict(case=cases.one_dof(2), index=[0, 3]),
        case=objects(),
        index=index_arrays(16),
    ),
    T(
        "coherent.resources",
        coherent.resources,
        dict(compiled=COMPILED, backend=None, whole=True, seed=0),
        compiled=objects(),
        backend=[("str", "x"), ("int", 3)],
        seed=seeds(),
    ),
    T(
        "coherent.compile_model",
        coherent.compile_model,
        dict(
            case=cases.one_dof(2),
            positions=lambda v: cases.one_dof(2).end_effectors(v),
            epsilon=None,
            samples=None,
            seed=0,
            fuzz_fraction=0.5,
        ),
        case=objects(),
        positions=funcs()
        + [
            ("wrong shape", lambda v: np.zeros((len(v), 3))),
            ("nan", lambda v: np.full((len(v), 1, 2), NAN)),
        ],
        epsilon=reals(0.01, low=0.0, optional=True),
        samples=ints(4, low=1, optional=True),
        seed=seeds(),
        fuzz_fraction=reals(0.5, low=0.0),
    ),
    T(
        "CompiledCost.value",
        lambda index: COMPILED.value(index),
        dict(index=[0, 3]),
        index=index_arrays(16),
    ),
]

TARGETS = (
    ENCODING + KINEMATICS + COST + CASES + SEARCH + CLASSICAL + SURROGATE + HARDWARE + COHERENT
)


# ---------------------------------------------------------------- consistency and computed values


def _nan_term_cost():
    term = cost.Term("energy", 1.0, lambda v: np.full(len(v), NAN))
    return cost.Cost(C1.grid, (cases.one_dof(3).cost.terms[0], term))


@dataclass(frozen=True)
class Consistency:
    """A call of valid-looking arguments that must be refused naming ``param``."""

    name: str
    param: str
    call: Callable


def _save_into(directory):
    with mock.patch.dict(os.environ, {"QKINLIB_DATA_DIR": directory}):
        return hw.run_circuits(GHZ, DEVICE, label="ghz", seed=1, shots=10, save=True)


CONSISTENCY = [
    Consistency(
        "Axis with an overflowing span", "high", lambda: encoding.Axis("x", -1e308, 1e308, 3)
    ),
    Consistency(
        "two_dof(masses=(nan, -1))", "masses", lambda: cases.two_dof(2, masses=(NAN, -1.0))
    ),
    Consistency("dual_arm(friction=-1)", "friction", lambda: cases.dual_arm(2, friction=-1.0)),
    Consistency(
        "dual_arm(lengths=(-0.5, 0.4))", "lengths", lambda: cases.dual_arm(2, lengths=(-0.5, 0.4))
    ),
    Consistency("grover on a complex cost", "cost", lambda: search.grover(COST16 * (1 + 1j), 0.3)),
    Consistency(
        "grover on a Cost whose term returns NaN",
        "energy",
        lambda: search.grover(_nan_term_cost(), 0.01, shots=8),
    ),
    Consistency(
        "marked_set of a Cost whose term returns NaN",
        "energy",
        lambda: search.marked_set(_nan_term_cost(), 0.01),
    ),
    Consistency(
        "train on fractional indices",
        "indices",
        lambda: surrogate.train(MODEL, C1, indices=[1.5, 2.7], steps=2),
    ),
    Consistency(
        "a model of one case trained on another",
        "case",
        lambda: surrogate.train(MODEL, C2, train_size=8, steps=2),
    ),
    Consistency(
        "exhaustive with a NaN objective",
        "objective",
        lambda: classical.exhaustive(C2, objective=lambda v: np.full(len(v), NAN)),
    ),
    Consistency(
        "bfgs with a NaN objective",
        "objective",
        lambda: classical.bfgs(C2, n_starts=1, objective=lambda v: np.full(len(v), NAN)),
    ),
    Consistency(
        "calibration on qubit 0.7",
        "qubits",
        lambda: hw.calibrate(DEVICE, [0.7], seed=1, shots=10, save=False),
    ),
    Consistency(
        "an unknown mitigation method",
        "method",
        lambda: hw.mitigate(COUNTS, replace(CALIBRATION, method="bogus")),
    ),
    Consistency(
        "grid passed with a case",
        "grid",
        lambda: search.grover(C2.cost.at(np.arange(256)), 0.01, case=C2, grid=C1.grid),
    ),
    Consistency(
        "grid passed with a Case cost",
        "grid",
        lambda: search.marked_set(C2, C2.epsilon, grid=C1.grid),
    ),
    Consistency(
        "state preparation on another grid",
        "state_preparation",
        lambda: search.grover(COST16, 0.3, state_preparation=search.StatePreparation.uniform(3)),
    ),
    Consistency(
        "convex relaxation of an unreachable NaN target",
        "targets",
        lambda: with_targets(C2, [[NAN, 0.0]]),
    ),
    Consistency(
        "a surrogate cost vector of another grid",
        "cost",
        lambda: search.grover(np.zeros(64), 0.1, case=C2),
    ),
    Consistency(
        "oracle_confusion with a negative epsilon",
        "epsilon",
        lambda: surrogate.oracle_confusion(C1, MODEL, PARAMS, epsilon=-1.0),
    ),
    Consistency(
        "a record saved into a directory that cannot be created",
        "QKINLIB_DATA_DIR",
        lambda: _save_into("/proc/qkinlib-no"),
    ),
]


# ---------------------------------------------------------------- work that grows with an argument


@dataclass(frozen=True)
class Resource:
    """A call whose time or memory grows with ``param``: it must run within the child's limits
    (``expect="ok"``) or be refused at once with a clear error naming ``param``."""

    name: str
    param: str
    call: Callable
    expect: str = "refuse"


def _two_dof_model(qubits):
    case = cases.two_dof(qubits)
    return surrogate.build_model(case), case


RESOURCES = [
    Resource(
        "grover(shots=10**9) samples counts",
        "shots",
        lambda: search.grover(COST16, 0.3, shots=10**9, seed=1).shots,
        "ok",
    ),
    Resource(
        "grover(shots=10**9) statevector",
        "shots",
        lambda: search.grover(COST16, 0.3, shots=10**9, seed=1, method="statevector").shots,
        "ok",
    ),
    Resource(
        "grover(shots=10**9) on a one_dof(9) case",
        "shots",
        lambda: search.grover(cases.one_dof(9), 2.5e-5, shots=10**9, seed=1).shots,
        "ok",
    ),
    Resource(
        "grover(shots=10**15) on a 36-qubit case",
        "shots",
        lambda: search.grover(cases.two_dof(9), 2.5e-5, shots=10**15, seed=1),
    ),
    Resource(
        "train(train_size=10**9)",
        "train_size",
        lambda: surrogate.train(*_two_dof_model(9), train_size=10**9, steps=2),
    ),
    Resource(
        "grover(method='circuit', iterations=10**5)",
        "iterations",
        lambda: search.grover(COST16, 0.3, method="circuit", iterations=10**5, shots=8),
    ),
    Resource(
        "grover(method='statevector', iterations=10**10)",
        "iterations",
        lambda: search.grover(COST16, 0.3, method="statevector", iterations=10**10),
    ),
    Resource(
        "bbht, nothing marked, max_queries=10**12",
        "max_queries",
        lambda: search.bbht(COST16 + 1.0, 0.5, max_queries=10**12, seed=1),
    ),
    Resource(
        "threshold_descent, max_queries=10**12",
        "max_queries",
        lambda: search.threshold_descent(COST16, max_queries=10**12, seed=1),
    ),
    Resource(
        "bbht statevector on 36 qubits before counting",
        "method",
        lambda: search.bbht(cases.two_dof(9), 2.5e-5, method="statevector"),
    ),
    Resource(
        "grover exact on two_dof(12): 48-qubit marking",
        "budget.limit",
        lambda: search.grover(cases.two_dof(12), 2.5e-5),
    ),
    Resource(
        "marked_set sweep of a weighted 40-qubit cost",
        "budget.limit",
        lambda: search.marked_set(
            replace(cases.two_dof(10), cost=cost.Cost(cases.two_dof(10).grid, (TERM,))), 0.1
        ),
    ),
    Resource(
        "oracle_confusion over 2**36 points",
        "budget.limit",
        lambda: surrogate.oracle_confusion(cases.two_dof(9), *_surrogate_of(9)),
    ),
    Resource(
        "train(steps=10**12)",
        "steps",
        lambda: surrogate.train(MODEL, C1, train_size=8, steps=10**12),
    ),
    Resource(
        "learn_state_preparation(steps=10**12)",
        "steps",
        lambda: surrogate.learn_state_preparation(
            COST16, cases.one_dof(2).grid, temperature=0.1, steps=10**12
        ),
    ),
    Resource(
        "pso(max_iterations=10**12)",
        "max_iterations",
        lambda: classical.pso(C2, max_iterations=10**12, stop="never"),
    ),
    Resource(
        "Grid.all_values beyond the address-space limit",
        "all values",
        lambda: cases.planar_chain(2, 14).grid.all_values(),
    ),
    Resource(
        "Cost.diagonal beyond the address-space limit",
        "cost diagonal",
        lambda: cases.planar_chain(2, 14).cost.diagonal(),
    ),
    Resource(
        "estimate_count(shots=10**9)",
        "shots",
        lambda: search.estimate_count(COST16, 0.3, shots=10**9, seed=1).shots,
        "ok",
    ),
    Resource(
        "amplification_circuit(iterations=10**9)",
        "iterations",
        lambda: COMPILED.circuit(10**9),
    ),
    Resource(
        "grover_circuit(iterations=10**9)",
        "iterations",
        lambda: search.grover_circuit(MASK16, 10**9),
    ),
    Resource(
        "run_circuit(shots=10**12)",
        "shots",
        lambda: search.run_circuit(GHZ, 10**12, 1)[0]["00"] > 0,
        "ok",
    ),
]


def _surrogate_of(qubits):
    case = cases.two_dof(qubits)
    model = surrogate.build_model(case)
    return model, model.init_params(np.random.default_rng(0))
