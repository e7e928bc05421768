"""The bad-input census as one table: every public callable, its good call, its bad values.

Each row of ``TARGETS`` is a public callable, a cheap good call and, per parameter, a kind
code; the kind gives the bad values (see :func:`bad`), a row's extras add its own. Every
``(callable, parameter, bad value)`` must raise a ``TypeError`` / ``ValueError`` naming the
parameter, in a child process capped in time and memory (``attack_support.run_limited``).
``CONSISTENCY`` holds arguments fine alone that contradict each other (or a cost term
returning NaN); ``RESOURCES`` work that must fit its budget or be refused at once.
``python tests/test_attack.py --census`` runs every case and prints the fraction of clear errors.
"""

from __future__ import annotations

import atexit
import importlib
import inspect
import math
import os
import pkgutil
import re
import shutil
import sys
import tempfile
import time
from collections import Counter
from dataclasses import replace
from unittest import mock

import numpy as np
import pytest
from attack_support import run_limited
from hardware_support import ghz
from matplotlib.figure import Figure
from qiskit import QuantumCircuit
from qiskit.quantum_info import SparsePauliOp

import qkinlib
from qkinlib import budget, cases, classical, coherent, cost, search, spatial, surrogate
from qkinlib import hardware as hw
from qkinlib.classical.box import box as classical_box
from qkinlib.coherent.costs import SolutionTime
from qkinlib.hardware.backend import CircuitCounts, SampleRun
from qkinlib.hardware.mitigation import AssignmentCalibration

NAN, INF = math.nan, math.inf
TIME_LAWS = (("q", lambda n: 10.0 * n), ("c", lambda n: 2.0**n / 100))
SECONDS, MEMORY = 15.0, 2 << 30  # per call; the calls here take milliseconds


def bad(code: str, good=None) -> list:
    """Bad values of a kind: ``<letter>[number][?!-]``, ``?`` optional (None is fine).

    ``n`` count (number: lowest allowed, ``!`` no googol), ``r`` finite real (number: low),
    ``b`` truth value, ``c`` option name, ``s`` seed, ``o`` library object, ``f`` callable,
    ``t`` text, ``p`` path, ``a`` float array like ``good`` (``!`` empty allowed, ``-``
    non-negative), ``i<size>`` grid indices, ``=`` only the row's extras.
    """
    kind, flags = code[0], set(code[1:]) & set("?!-")
    digits = code[1:].rstrip("?!-")
    low = float(digits) if digits and kind in "nr" else None
    none = [] if "?" in flags else [("None", None)]
    if kind == "n":
        g = good if isinstance(good, int) else 2
        out = [("float", g + 0.5), ("bool", True), ("str", str(g)), ("nan", NAN)]
        out += [] if "!" in flags else [("huge", 10**100)]
        return out + none + ([] if low is None else [("below", int(low) - 1)])
    if kind == "r":
        g = good if isinstance(good, float) else 0.5
        out = [("nan", NAN), ("inf", INF), ("-inf", -INF), ("str", str(g)), ("bool", True)]
        out += [("complex", 1j), ("list", [g])]
        return out + none + ([] if low is None else [("below", low - 1.0)])
    if kind == "a":
        g = np.array(good, dtype=float)
        with_nan, with_inf, neg = g.copy(), g.copy(), g.copy()
        with_nan.flat[0], with_inf.flat[-1] = NAN, INF
        neg.flat[0] = -abs(neg.flat[0]) - 1.0
        out = [("nan", with_nan), ("inf", with_inf), ("complex", g + 1j), ("str", "abc")]
        out += [("ragged", [[0.1], [0.1, 0.2]]), ("object", {"x": 1})]
        out += [] if "!" in flags else [("empty", np.empty((0,)))]
        return out + ([("negative", neg)] if "-" in flags else []) + none
    if kind == "i":
        out = [("float", [1.5, 2.7]), ("negative", [-1]), ("too large", [int(digits)])]
        out += [("str", "ab"), ("bool", [True, False]), ("ragged", [[0], [1, 2]])]
        return out + [("nan", [NAN])] + none
    simple = dict(
        b=[("int", 1), ("str", "yes")],
        c=[("unknown", "bogus"), ("int", 3), ("list", ["x"])],
        o=[("str", "x"), ("int", 3), ("list", [])],
        f=[("int", 3), ("str", "f")],
        t=[("int", 3), ("bytes", b"x")],
        p=[("int", 3), ("list", ["a"])],
    )
    if kind == "s":
        return [("negative", -1), ("float", 1.5), ("str", "7"), ("bool", True)]
    return [] if kind == "=" else simple[kind] + none


C1, C2, CD = cases.one_dof(3), cases.two_dof(2), cases.dual_arm(2)
C12 = cases.one_dof(2)
GRID = C2.grid
AXIS = GRID.axes[2]
COST16 = np.linspace(0.0, 1.0, 16)
MASK16 = COST16 <= 0.3
RNG = np.random.default_rng(0)
VALUES2 = GRID.decode(np.arange(4))
VD = CD.grid.decode(np.arange(3))
V1 = C1.grid.decode(np.arange(6))
MARKED = search.marked_set(COST16, 0.3)
PREP = search.StatePreparation.uniform(4)
MODEL = surrogate.build_model(C1)
_INIT = MODEL.init_params(np.random.default_rng(0))
PARAMS = surrogate.SurrogateParams(  # readout weights non-zero: Qiskit refuses empty observables
    _INIT.angles, tuple(np.ones_like(w) for w in _INIT.weights), _INIT.bias
)
LEARNED = surrogate.learn_state_preparation(COST16, C12.grid, temperature=0.1, steps=2)
DEVICE = hw.emulated_device("fake_manila")
GHZ = ghz(2)
COUNTS = CircuitCounts("ghz2", (0, 1), {"00": 40, "11": 60})
RUN = SampleRun(
    "ghz2", "fake_manila", False, None, "done", 100, 1, {}, "2026-01-01T00:00:00+00:00", {}, ()
)
CALIBRATION = AssignmentCalibration("fake_manila", (0, 1), "tensored", (np.eye(2), np.eye(2)), 100)
MITIGATED = hw.mitigate(COUNTS, CALIBRATION)
RUN_DIR = tempfile.mkdtemp(prefix="qkinlib-attack-")
atexit.register(shutil.rmtree, RUN_DIR, True)
TRAINED = surrogate.train(MODEL, C1, train_size=8, steps=2)
PARAMS_PATH = TRAINED.save(f"{RUN_DIR}/params.npz")
OBSERVABLE = SparsePauliOp.from_list([("ZI", 1.0), ("IZ", 0.5)])
REPORT = hw.resource_report(GHZ, DEVICE, seed=1, mode="unrouted")
COMPILED = coherent.compile_case(C12)
DECOMPOSITION = coherent.decompose_case(C12)
BOX = classical_box(C2)
RESULT = classical.closed_form(C2)
TERM = cost.Term("t", 1.0, lambda v: np.zeros(len(v)))
Q2, L2 = np.array([[0.1, 0.2], [0.3, 0.4]]), np.array([1.0, 0.5])
X4 = [0.1, 0.2, 0.5, 0.5]

UNKNOWN, P1, OTHER = [("unknown", "l9")], [("shape", [0.0])], [("another case", C2)]
SHAPE23, LEN3 = [("shape", np.zeros((2, 3)))], [("shape", [1.0, 0.5, 0.2])]
MMP = dict(model=MODEL, params=PARAMS)
X0 = bad("a?", [0.1, 0.2, 0.5, 0.5]) + [("shape", [0.1])]
CHAIN_TARGET = bad("a?", [0.5, 0.5]) + [("shape", [0.5])]
AXES = [("empty", []), ("str", "abc"), ("ints", [1, 2]), ("one Axis", AXIS), ("dup", [AXIS] * 2)]
LEVELS = [("float", [[0.5, 1, 2, 3]]), ("shape", [[0, 1]]), ("too large", [[4, 0, 0, 0]])]
LEVELS += [("negative", [[-1, 0, 0, 0]]), ("str", "ab")]
TERMS = [("empty", ()), ("str", "abc"), ("ints", (1, 2)), ("one Term", TERM)]
ANGLES = [("str", "theta1"), ("empty", ()), ("ints", (1, 2))]
LENGTHS = [("short", ("l1",)), ("negative", ("l1", -0.5)), ("nan", ("l1", NAN)), ("str", "l1")]
MARGINALS = [("short", [np.full(8, 1 / 8)]), ("nan", [np.full(8, NAN)] * 2), ("str", "ab")]
MARGINALS += [("wrong length", [np.full(4, 0.25)] * 2)]
BOUNDS = [("str", "l1"), ("unknown axis", {"l9": (0.1, 1.0)}), ("nan", {"l1": (NAN, 1.0)})]
BOUNDS += [("reversed", {"l1": (1.0, 0.5)}), ("not a pair", {"l1": "ab"})]
OBJECTIVE = bad("f?") + [("wrong shape", lambda v: np.zeros(3))]
NAN_OBJECTIVE = [("nan", lambda v: np.full(len(v), NAN))]
CF_LENGTHS = [("str", "l1"), ("unknown", {"l9": 1.0}), ("nan", {"l1": NAN})]
CF_LENGTHS += [("str value", {"l1": "1"}), ("outside", {"l1": 5.0})]
QUBITS = [("float", [0.7]), ("negative", [-1]), ("too large", [99]), ("duplicate", [0, 0])]
QUBITS += [("too many", range(11)), ("str", "01"), ("empty", [])]
MCOUNTS = [("nan", [NAN, 1.0, 0.0, 0.0]), ("negative", [-1.0, 1.0, 0.0, 0.0]), ("str", "abc")]
MCOUNTS += [("zero", [0.0] * 4), ("wrong length", [1.0, 0.0]), ("dict", {"00": 3})]
MCOUNTS += [("other qubits", CircuitCounts("c", (0, 2), {"00": 1}))]
OUTCOMES = [("bits", ["0x"]), ("too large", [7]), ("int", 3), ("float", [0.5])]
OBSERVABLES = [("wrong size", [SparsePauliOp("ZZZ")]), ("X term", [SparsePauliOp("XI")])]
OBSERVABLES += [("complex", [SparsePauliOp("ZZ", coeffs=[1j])])]
CIRCUITS = [("str", "qc"), ("int", 3), ("list of str", ["qc"]), ("empty", [])]
CIRCUITS += [("too wide", QuantumCircuit(6, 6)), ("unmeasured", QuantumCircuit(2))]
LABEL = [("bad label", "a b/c")]
WEIGHTED = replace(C2, cost=cost.Cost(GRID, (TERM,)))
NAMED = replace(C2, cost=cost.Cost(GRID, (cost.Term("position", 1.0, TERM.function),)))
POSITIONS = [("wrong shape", lambda v: np.zeros((len(v), 3)))]
POSITIONS += [("nan", lambda v: np.full((len(v), 1, 2), NAN))]
QISKIT = surrogate.to_qiskit(MODEL, PARAMS)
C12T = cases.one_dof(2, tolerance=1.0)
MP12 = dict(zip(("model", "params"), surrogate.load_pretrained(C12T)))
GATES = coherent.GateCounts(10, 5, 20, 3, 2, 30, 40)
TIMES = [SolutionTime(m, 0, n, t(n), "measured") for n in (8, 12) for m, t in TIME_LAWS]
AX, AX3 = Figure().subplots(), Figure().add_subplot(projection="3d")
ARM2 = spatial.SpatialChain.from_ets([("Rz", "q"), ("tx", 0.5), ("Ry", "q"), ("tx", 0.5)])
POSE = ARM2.fkine([0.3, 0.2])
UR5 = spatial.toolbox_model("UR5")
UR5_CHAIN = spatial.from_toolbox(UR5)
UR5_POSES = spatial.random_reachable_poses(UR5_CHAIN, 1, seed=0)[0]
MAP_VALUES = [v for v in bad("a", np.zeros((4, 4))) if v[0] != "nan"]  # NaN: a blank cell

# Rows: ``callable | good keyword arguments | param:code[+label=expression|+NAME] ...``; an
# indented line continues the row above. The callable's text is the row's name.
TABLE = """
encoding.Axis | name="x", low=0.0, high=1.0, qubits=3, periodic=False, unit="m"
  | name:t+empty="" low:r high:r+below_low=-1.0 qubits:n1 periodic:b unit:t
encoding.Grid | axes=list(GRID.axes) | axes:=+AXES+None=None
GRID.split | index=[0, 5] | index:i256
GRID.decode | index=[0, 5] | index:i256
GRID.encode | values=VALUES2, rounding="floor" | values:a+SHAPE23 rounding:c
GRID.join | levels=[[0, 1, 2, 3]] | levels:=+LEVELS+None=None
GRID.bitstring | index=3 | index:n0+too_large=256
GRID.from_bitstring | bits="00000011" | bits:t+digits="00000012"+short="01"
GRID.chunks | chunk_size=16 | chunk_size:n1!
GRID.axis | name="l1" | name:t+UNKNOWN
GRID.qubit_indices | name="l1" | name:t+UNKNOWN
AXIS.value | index=[0, 3] | index:i4
AXIS.index | value=[0.5, 1.0], rounding="floor" | value:a!+outside=[5.0] rounding:c
kinematics.planar_fk | q=Q2, lengths=L2, base=(0.0, 0.0)
  | q:a lengths:a-+LEN3 base:a+shape=[0.0,0.0,0.0]
kinematics.planar_joint_positions | q=Q2, lengths=L2, base=(0.0, 0.0)
  | q:a lengths:a-+LEN3 base:a+P1
kinematics.planar_jacobian | q=Q2, lengths=L2 | q:a lengths:a-+LEN3
kinematics.manipulability | jacobian=np.ones((3, 2, 2)) | jacobian:a+shape=np.ones(3)
kinematics.gravity_torques | q=Q2, lengths=L2, masses=(1.0, 1.0), g=9.81
  | q:a lengths:a- masses:a-+LEN3 g:r
kinematics.rot_z | phi=[0.1, 0.2] | phi:a!
kinematics.so3_geodesic | R1=np.eye(3), R2=np.eye(3)
  | R1:a+shape=np.eye(2) R2:a+shape=np.eye(4)
kinematics.two_link_ik | target=(1.0, 0.5), l1=1.0, l2=0.8, tol=1e-12
  | target:a+shape=[1.0,0.5,0.0] l1:r0 l2:r0 tol:r0
kinematics.point_segment_distance | p=[0.0, 1.0], a=[0.0, 0.0], b=[1.0, 0.0]
  | p:a+shape=[0.0,1.0,2.0] a:a b:a
kinematics.segment_distance | a0=[0.0, 0.0], a1=[1.0, 0.0], b0=[0.0, 1.0], b1=[1.0, 1.0]
  | a0:a+P1 a1:a b0:a b1:a
kinematics.antipodal_force_closure | p1=[-1.0, 0.0], p2=[1.0, 0.0], centre=[0.0, 0.0],
    friction=0.5
  | p1:a+P1 p2:a centre:a friction:r0
cost.position_error | positions=[[1.0, 0.0]], target=[0.0, 0.0]
  | positions:a+shape=[[1.0,0.0,0.0]] target:a
cost.orientation_error | rotations=np.eye(3)[None], target_rotation=np.eye(3)
  | rotations:a+shape=np.eye(2) target_rotation:a
cost.manipulability_cost | manipulability=[0.5, 0.2] | manipulability:a!-
cost.energy_cost | torques=[[1.0, 2.0]] | torques:a!
cost.collision_cost | min_distance=[0.1, 0.2], floor=1e-6 | min_distance:a! floor:r0
cost.Term | name="t", weight=1.0, function=TERM.function | name:t+empty="" weight:r function:f
cost.PositionTerm | name="t", weight=1.0, function=TERM.function, targets=C2.targets
  | name:t weight:r function:f
cost.OrientationTerm | name="t", weight=1.0, function=TERM.function
  | name:t weight:r function:f
cost.Cost | grid=GRID, terms=(TERM,) | grid:o terms:=+TERMS+None=None
C2.cost.at | index=[0, 3] | index:i256
C2.cost | values=VALUES2 | values:a+SHAPE23
C2.cost.chunks | chunk_size=16 | chunk_size:n1!
cases.one_dof | qubits=3, target=(0.5, 0.5), tolerance=0.005
  | qubits:n1 target:a+shape=[0.5,0.5,0.5] tolerance:r0
cases.two_dof | qubits=2, target=(1.2, 0.8), tolerance=0.005, masses=(1.0, 1.0)
  | qubits:n1 target:a+shape=[1.2] tolerance:r0 masses:a-+shape=[1.0,1.0,1.0]
cases.dual_arm | qubits=2, lengths=(0.5, 0.4), base_separation=1.2, object_centre=(0.0, 0.5),
    object_radius=0.15, tolerance=0.005, friction=0.5
  | qubits:n1 lengths:a-+LEN3 base_separation:r0 object_centre:a+P1 object_radius:r0
    tolerance:r0 friction:r0
cases.planar_chain | links=3, qubits=2 | links:n1 qubits:n1 target:=+CHAIN_TARGET tolerance:r0?
cases.planar_arm | lengths=(0.5, 0.4), qubits=2, target=(0.6, 0.4), tolerance=0.01
  | lengths:a-+shape=[[0.5,0.4]] qubits:n1 target:a+shape=[0.6] tolerance:r0 base:a+P1
problem.PlanarArm | angles=("theta1", "theta2"), lengths=("l1", 0.5), base=(0.0, 0.0)
  | angles:=+ANGLES+None=None lengths:=+LENGTHS+None=None base:a+P1
problem.Case | name="c", grid=GRID, arms=C2.arms, targets=C2.targets, tolerance=0.005,
    cost=C2.cost | name:t grid:o arms:o targets:a tolerance:r0 cost:o
C2.verify | values=VALUES2 | values:a+SHAPE23
C2.position_cost | values=VALUES2 | values:a+shape=np.zeros((2,5))
CD.end_effectors | values=VD | values:a+shape=np.zeros((3,2))
CD.cost_from_positions | positions=np.zeros((3, 2, 2)) | positions:a+shape=np.zeros((3,1,2))
CD.object_clearance | values=VD | values:a+shape=np.zeros((3,2))
search.grover | cost=COST16, epsilon=0.3, method="exact", shots=64, seed=1
  | cost:a+shape=np.zeros(15)+int=3+complex=COST16*1j epsilon:r method:c iterations:n0?
    shots:n1 seed:s state_preparation:o?+wrong_size=search.StatePreparation.uniform(5)
    case:o?+wrong_size=C1 grid:o?+wrong_size=C1.grid oracle:c
search.marked_set | cost=C2, epsilon=C2.epsilon, chunk_size=64, structured=True
  | cost:o+nan_vector=[0.1,NAN]+short=np.zeros(3) epsilon:r chunk_size:n1! structured:b
    case:o?+another_case=C1 grid:o?+another_grid=C1.grid
search.optimal_iterations | num_states=16, num_marked=2 | num_states:n1 num_marked:n0!+above=17
search.best_iterations | good_probability=0.1 | good_probability:r0+above=1.5
search.iterations.iterations_for_probability | good_probability=0.1
  | good_probability:r0+above=1.5
search.success_probability | good_probability=0.1, iterations=2
  | good_probability:r0 iterations:n0
search.StatePreparation.uniform | num_qubits=3 | num_qubits:n1
search.StatePreparation.from_amplitudes | amplitudes=np.full(4, 0.5), name="a"
  | amplitudes:a+shape=np.full(3,3**-0.5)+unnormalised=np.ones(4) name:t
search.StatePreparation.from_probabilities | probabilities=np.full(4, 0.25), name="p"
  | probabilities:a-+shape=np.full(3,1/3) name:t
search.StatePreparation.product | grid=C1.grid, marginals=[np.full(8, 1 / 8)] * 2
  | grid:o marginals:=+MARGINALS+None=None name:t
search.StatePreparation | num_qubits=2 | num_qubits:n1 name:t
PREP.probabilities | x=[0, 3] | x:i16
PREP.sample | rng=RNG, size=4 | rng:s+str="rng" size:n0
MARKED.sample | rng=RNG, size=4 | rng:=+str="rng"+float=1.5 size:n0
MARKED.contains | k=[0, 3] | k:i16
search.grover_circuit | marked=MASK16, iterations=1
  | marked:o+costs=COST16+short_mask=np.ones(3,bool) iterations:n0 state_preparation:o?
    measure:b oracle:c
search.phase_oracle | mask=MASK16 | mask:o+costs=COST16 form:c
search.run_circuit | circuit=GHZ, shots=10, seed=1 | circuit:o shots:n1 seed:s threads:n1
search.bbht | cost=COST16, epsilon=0.3, seed=1 | cost:a+shape=np.zeros(15) epsilon:r method:c
    seed:s max_queries:n0? lam:r+outside=2.0 case:o? grid:o?
search.bbht_expected_queries | num_states=16, num_marked=2, lam=1.2
  | num_states:n1 num_marked:n0! lam:r
search.bbht_query_bound | num_states=16, num_marked=2, lam=1.2
  | num_states:n1 num_marked:n0! lam:r
search.estimate_count | cost=COST16, epsilon=0.3, evaluation_qubits=4, shots=1, seed=1
  | cost:a+shape=np.zeros(15) epsilon:r? evaluation_qubits:n1 shots:n1 seed:s
    state_preparation:o? case:o? grid:o?
search.qpe_distribution | good_probability=0.2, evaluation_qubits=4
  | good_probability:r0 evaluation_qubits:n1
search.amplitude_error_bound | good_probability=0.2, evaluation_qubits=4
  | good_probability:r0+above=1.5 evaluation_qubits:n1
search.counting.amplitude_estimation_circuit | mask=MASK16, evaluation_qubits=2
  | mask:o+costs=COST16 evaluation_qubits:n1 state_preparation:o?
search.threshold_descent | cost=COST16, seed=1 | cost:a+shape=np.zeros(15) method:c seed:s
    max_queries:n0? lam:r+outside=0.5 case:o? grid:o?
search.durr_hoyer_budget | num_states=16 | num_states:n1
classical.bfgs | case=C2, n_starts=2, seed=0, stop="evaluation", max_iterations=20
  | case:o n_starts:n1 seed:s x0:=+X0 stop:c gradient:c? max_iterations:n1 tolerance:r0?
    bounds:=+BOUNDS objective:=+OBJECTIVE
classical.nelder_mead | case=C2, n_starts=2, seed=0, stop="evaluation", max_iterations=20
  | case:o n_starts:n1 seed:s x0:=+X0 stop:c simplex_scale:r0 max_iterations:n1
    tolerance:r0? bounds:=+BOUNDS objective:=+OBJECTIVE
classical.pso | case=C2, swarm_size=4, max_iterations=3, seed=0
  | case:o swarm_size:n2 max_iterations:n1 inertia:r0 cognitive:r0 social:r0
    velocity_clamp:r0 seed:s stop:c tolerance:r0? bounds:=+BOUNDS objective:=+OBJECTIVE
classical.exhaustive | case=C2, chunk_size=64 | case:o chunk_size:n1 tolerance:r0?
    objective:=+OBJECTIVE+NAN_OBJECTIVE
classical.exhaustive_estimate | case=C2, sample=64 | case:o sample:n1 objective:=+OBJECTIVE
classical.closed_form | case=C2, elbow="down" | case:o lengths:=+CF_LENGTHS elbow:c
    tolerance:r0? bounds:=+BOUNDS
classical.convex_relaxation | case=C2, refine=0 | case:o refine:n0 tolerance:r0? bounds:=+BOUNDS
comparison.methods.with_targets | case=C2, targets=[[1.0, 0.5]]
  | targets:a+shape=[[1.0,0.5],[0.0,1.0]]
BOX.check_point | x=X4 | x:a+shape=[0.1]+outside=[0.1,0.2,5.0,0.5]
RESULT.value | name="l1" | name:t+UNKNOWN
surrogate.build_model | case=C1, layers=1 | case:o layers:n1 length_encoding:c
surrogate.model.encode_length | length=[0.5], low=0.1, high=2.0, encoding="arccos"
  | length:a! low:r high:r+below_low=0.0 encoding:c
MODEL.positions | params=PARAMS, grid=C1.grid, values=V1[:2], method="numpy"
  | params:o grid:o+another_case=GRID values:a+SHAPE23 method:c
surrogate.train | model=MODEL, case=C1, train_size=8, test_size=4, steps=2, batch_size=4
  | model:o case:o+OTHER train_size:n2 test_size:n0+beyond_the_grid=63 indices:i64? steps:n1
    batch_size:n1 learning_rate:r0 seed:s init_scale:r0
TRAINED.save | path=f"{RUN_DIR}/saved.npz" | path:p?+suffix=f"{RUN_DIR}/params.txt"
surrogate.load_pretrained | case=C1, layers=1, path=PARAMS_PATH
  | case:o layers:n1 length_encoding:c path:p?+missing="/nonexistent/params.npz"
surrogate.predict_grid | case=C1, **MMP, chunk_size=16
  | case:o+OTHER model:o params:o chunk_size:n1
surrogate.surrogate_cost | case=C1, **MMP, chunk_size=16
  | case:o+OTHER model:o params:o chunk_size:n1
surrogate.accuracy | case=C1, **MMP, indices=[0, 1, 2]
  | case:o+OTHER model:o params:o indices:i64+empty=[]
surrogate.oracle_confusion | case=C1, **MMP, chunk_size=16
  | case:o+OTHER model:o params:o epsilon:r0? chunk_size:n1
surrogate.to_qiskit | **MMP | model:o params:o
QISKIT.bound | grid=C1.grid, value=V1[0] | grid:o+another_case=GRID value:a+LEN3
surrogate.fourier_analysis | case=C1, **MMP, train_indices=[0, 1], test_indices=[2, 3]
  | case:o+OTHER model:o params:o train_indices:i64+empty=[] test_indices:i64+empty=[]
surrogate.learn_state_preparation | cost=COST16, grid=C12.grid, temperature=0.1, steps=2
  | cost:a+shape=np.zeros(8) grid:o+wrong_size=GRID temperature:r0 steps:n1
    learning_rate:r0 seed:s
MODEL.encode | grid=C1.grid, values=V1 | grid:o+another_case=GRID values:a+shape=np.zeros((6,3))
MODEL.init_params | rng=RNG, scale=0.1 | rng:=+str="rng"+float=1.5 scale:r0
LEARNED.good_probability | marked=MASK16
  | marked:=+short_mask=np.ones(3,bool)+indices=[0,3]+None=None
hw.choose_device | name="fake_manila", min_qubits=1, verbose=False
  | name:t?+unknown="ibm_nowhere" min_qubits:n1+above_the_device=6 verbose:b
hw.emulated_device | backend="fake_manila" | backend:=+int=3+unknown="ibm_nowhere"+None=None
    simulator:o?
DEVICE.skipped | what="x" | what:t
hw.calibrate | device=DEVICE, qubits=(0, 1), seed=1, shots=100, method="tensored", save=False
  | device:o qubits:=+QUBITS+None=None seed:s shots:n1 method:c label:t+LABEL save:b?
hw.mitigate | counts=COUNTS, calibration=CALIBRATION
  | counts:=+MCOUNTS+None=None calibration:o+not_a_calibration=RUN
MITIGATED.probability | outcomes=[0, 3], mitigated=True | outcomes:=+OUTCOMES+None=None
    mitigated:b
MITIGATED.distance | ideal=[0.5, 0.0, 0.0, 0.5], mitigated=True | ideal:a-+shape=[1.0]
    mitigated:b
hw.diagonal_moments | distribution=[0.25] * 4, observables=[OBSERVABLE]
  | distribution:a-+shape=[0.5]*3 observables:o+OBSERVABLES
hw.resource_report | circuit=GHZ, device=DEVICE, seed=1, mode="unrouted"
  | circuit:o device:o seed:s mode:c
REPORT.repeated | times=3 | times:n1
hw.load_runs | done=False | label:t? hardware:b? done:b
hw.run_circuits | circuits=GHZ, device=DEVICE, label="ghz", seed=1, shots=20, save=False
  | circuits:=+CIRCUITS+None=None device:o label:t+LABEL+empty="" seed:s shots:n1 save:b?
coherent.compile_case | case=C12, fuzz_fraction=0.5
  | case:o+weighted=WEIGHTED+named_position=NAMED epsilon:r0?+tiny=1e-300 fuzz_fraction:r0
COMPILED.circuit | iterations=1, measure=True | iterations:n0 measure:b
coherent.decompose_case | case=C2 | case:o
DECOMPOSITION.evaluate | case=C12, index=[0, 3] | case:o index:i16
coherent.resources | compiled=COMPILED, whole=True | compiled:o backend:=+str="x"+int=3 seed:s
coherent.compile_model | case=C12, positions=C12.end_effectors
  | case:o positions:f+POSITIONS epsilon:r0? samples:n1? seed:s fuzz_fraction:r0
COMPILED.value | index=[0, 3] | index:i16
coherent.small_instance | tolerance=0.3 | tolerance:r0
coherent.tolerable_failure | iterations=10 | iterations:n1
coherent.amplified_success | marked_probability=[1.0, 0, 0, 0], ideal_marked=[True] + [False] * 3,
    iterations=1
  | marked_probability:a-+above=[2.0,0,0,0]+scalar=0.5 iterations:n0
    ideal_marked:o+floats=[0.5]*4+short=[True,False]+odd=[True]*3
coherent.format_duration | seconds=3.0 | seconds:r?
comparison.queries_per_solve | num_states=16, num_marked=2 | num_states:n1 num_marked:n0!
    probability:r0
budget.require_time | seconds=1.0, what="x" | seconds:r0 what:t
budget.require_memory | nbytes=8, what="x" | nbytes:n0! what:t
budget.limit | seconds=1.0 | seconds:=+nan=NAN+str="1"+bool=True+below=-1.0+None=None
paper.value | key="bins" | key:t+unknown="nope"
paper.claim | key="bins" | key:t+unknown="nope"
report.markdown_table | rows=[{"a": 1}] | rows:o digits:n0!
plotting.torus_view | theta1=0.1, theta2=0.2 | theta1:r theta2:r
sweep.map_blocks | function=max, size=4, block_size=2 | function:f size:n0 block_size:n1!
sweep.imap_blocks | function=max, size=4, block_size=2 | function:f size:n0 block_size:n1!
sweep.progress | on=True | on:b
sweep.local_dask_cluster | workers=1 | workers:n1! threads_per_worker:n1!
cache.cached | kind="k", params={"n": 1}, compute=lambda: {"a": 1}, directory=RUN_DIR
  | kind:t params:o compute:f directory:p?
report.timed | fn=lambda: 1 | fn:f
coherent.register_surrogate | case=C12T, **MP12 | case:o model:o params:o
coherent.readout_oracle | case=C12T, **MP12, precision=2 | case:o model:o params:o precision:n1
coherent.check_readout_oracle | case=C12T, **MP12, precision=2
  | case:o model:o params:o precision:n1 method:c grover:b
coherent.precision_plan | case=C12T, **MP12 | case:o model:o params:o failure_per_query:r0?
coherent.oracle_costs | case=C12T, **MP12 | case:o model:o? params:o?
coherent.fault_tolerant_estimate | counts=GATES | counts:o qubit_model:c error_budget:r0
coherent.solution_times | qubits=(4,), marked={4: 1}
  | qubits:=+float=(4.5,)+str="4"+huge=(10**100,) qubit_model:c
coherent.crossover | times=TIMES, quantum="q", classical_method="c"
  | times:o quantum:t+unknown="z" classical_method:t+unknown="z"
coherent.summarize | register_error=0.0, checks=(), rows=() | register_error:r0
    checks:=+str="x"+int=3+None=None+strs=["x"] rows:=+str="x"+int=3+None=None+strs=["x"]
comparison.compare | case=C2, n_targets=2, seed=1
  | case:o n_targets:n1 seed:s probability:r0 methods:c?
comparison.separable_search | case=CD | case:o probability:r0 contact:b descents:b seed:s
comparison.chain_scaling | links=(2,), fractions=(0.3,), qubits_per_joint=2, classical_runs=1
  | links:=+float=(2.5,)+str="2" fractions:=+nan=(NAN,)+str="a" qubits_per_joint:n1 direction:r
    tolerance:r0? classical_runs:n1 probability:r0 seed:s
comparison.search_spread | case=C2, instances=1, shots=16, seed=1
  | case:o instances:n1? instance_seed:s shots:n1 seed:s
comparison.minimal_iteration | num_qubits=2, device=DEVICE, cache=False
  | num_qubits:n1 device:o seed:s cache:b
comparison.emulated_spread | devices=[DEVICE], seeds=(1,), shots=50
  | devices:o seeds:=+float=(1.5,)+str="1" shots:n1
plotting.figure_image | fig=AX.figure, close=False | fig:o format:c close:b
plotting.plot_convergence | ax=AX, cost=[1.0, 0.5] | ax:o cost:a label:t? epsilon:r0? log:b
plotting.plot_trajectories | ax=AX, series={"a": np.array([1.0, 0.5])}, ylabel="y"
  | ax:o series:o ylabel:t
plotting.slice_indices | grid=GRID, fixed={"l1": 1.0, "l2": 0.8}
  | grid:o fixed:o+unknown={"l9":1.0} axes:=+str="theta1"+unknown=("a","b")
plotting.plot_torus_map | ax=AX, values=np.zeros((4, 4)), label="c"
  | ax:o values:=+MAP_VALUES+shape=np.zeros(3) label:t
plotting.plot_torus_surface | ax=AX3, values=np.zeros((4, 4)), view=(30.0, 30.0)
  | ax:o values:a view:a+P1 step:n1
plotting.plot_torus_points | ax=AX3, theta1=[0.1], theta2=[0.2], view=(30.0, 30.0)
  | ax:o theta1:a! theta2:a! view:a+P1 lift:r
plotting.plot_grasp | ax=AX, case=CD, values=[np.pi / 2, 0.0, np.pi / 2, 0.0]
  | ax:o case:o values:a+P1 cones:b label_prefix:t
spatial.SpatialChain | constants=ARM2.constants, kinds=ARM2.kinds, signs=ARM2.signs,
    offsets=ARM2.offsets, qlim=None | constants:a kinds:=+str="Rz"+bogus=("Xx","Ry") signs:a
    offsets:a name:t
spatial.from_toolbox | robot=UR5 | robot:o qlim:=+str="x"
spatial.toolbox_model | name="UR5" | name:t+unknown="Nope"
spatial.spatial_case | chain=ARM2, target=POSE, qubits=2
  | chain:o target:a+shape=np.eye(3) qubits:n1 tolerance:r0 orientation_tolerance:r0
    alpha_R:r0? manipulability_weight:r name:t?
spatial.random_reachable_poses | chain=ARM2, count=2, seed=0 | chain:o count:n1 seed:s
spatial.Seeding | qubits=3 | qubits:n1 tolerance:r0 orientation_tolerance:r0
    escalation:=+empty=()+nan=(NAN,) budget_factor:r0
spatial.grover_seeded | chain=ARM2, target=POSE, refiner="scipy", seed=1, max_starts=1,
    seeding=spatial.Seeding(qubits=3) | chain:o target:a+shape=np.eye(3) refiner:c seeding:o?
    max_starts:n1! tolerance:r0 orientation_tolerance:r0 seed:s
spatial.compare_ik | robot=UR5, chain=UR5_CHAIN, targets=UR5_POSES, methods=("toolbox",), seed=1,
    max_starts=1 | robot:o chain:o targets:a methods:=+str="toolbox"+unknown=("bogus",)
    max_starts:n1 tolerance:r0 seed:s
"""

# Public names without a row: types the library builds and returns, constants, submodules,
# callables without parameters.
EXEMPT = set(
    """classical.ClassicalResult search.METHODS search.peers search.MarkedSet search.BlockMarkedSet
    search.GroverResult search.Solution search.BBHTResult search.DescentResult coherent.GateCounts
    hardware.Device hardware.ResourceReport surrogate.SurrogateModel surrogate.SurrogateParams
    plotting.Trajectory spatial.SpatialCase spatial.SolveRecord budget.unlimited
    plotting.apply_style verdict.ReproductionTable""".split()
)


MODULES = {
    m.name: importlib.import_module(f"qkinlib.{m.name}")
    for m in pkgutil.iter_modules(qkinlib.__path__)
}


def _parse(text: str) -> dict:
    rows, names = {}, {**MODULES, **globals()}
    for line in re.sub(r"\n\s+", " ", text).strip().splitlines():
        func, good, spec = (part.strip() for part in line.split(" | "))
        params = {}
        for item in spec.split():
            param, code = item.split(":", 1)
            code, *extras = code.split("+")
            values = bad(code, eval(f"dict({good})", names).get(param))
            for extra in extras:
                label, _, expr = extra.partition("=")
                values += eval(label, names) if not expr else [(label, eval(expr, names))]
            params[param] = values
        rows[func] = (eval(func, names), good, params)
    return rows


TARGETS = _parse(TABLE)
CASES = [
    (n, p, label, v) for n, (_, _, ps) in TARGETS.items() for p, vs in ps.items() for label, v in vs
]


def call(name: str, **override):
    """The row's callable on its good arguments, some replaced; a generator yields once."""
    func, good, _ = TARGETS[name]
    value = func(**{**eval(f"dict({good})", {**MODULES, **globals()}), **override})
    if hasattr(value, "__enter__"):
        with value:
            return None
    return next(value) if inspect.isgenerator(value) else value


def _nan_term_cost():
    term = cost.Term("energy", 1.0, lambda v: np.full(len(v), NAN))
    return cost.Cost(C1.grid, (cases.one_dof(3).cost.terms[0], term))


def _save_into(directory):
    with mock.patch.dict(os.environ, {"QKINLIB_DATA_DIR": directory}):
        return hw.run_circuits(GHZ, DEVICE, label="ghz", seed=1, shots=10, save=True)


def _surrogate_of(qubits):
    case = cases.two_dof(qubits)
    model = surrogate.build_model(case)
    return case, model, model.init_params(np.random.default_rng(0))


# ``parameter | call``: arguments each fine that contradict each other, or a computed NaN.
CONSISTENCY = """
high | encoding.Axis("x", -1e308, 1e308, 3)
masses | cases.two_dof(2, masses=(NAN, -1.0))
friction | cases.dual_arm(2, friction=-1.0)
lengths | cases.dual_arm(2, lengths=(-0.5, 0.4))
cost | search.grover(COST16 * (1 + 1j), 0.3)
energy | search.grover(_nan_term_cost(), 0.01, shots=8)
energy | search.marked_set(_nan_term_cost(), 0.01)
indices | surrogate.train(MODEL, C1, indices=[1.5, 2.7], steps=2)
case | surrogate.train(MODEL, C2, train_size=8, steps=2)
objective | classical.exhaustive(C2, objective=lambda v: np.full(len(v), NAN))
objective | classical.bfgs(C2, n_starts=1, objective=lambda v: np.full(len(v), NAN))
qubits | hw.calibrate(DEVICE, [0.7], seed=1, shots=10, save=False)
method | hw.mitigate(COUNTS, replace(CALIBRATION, method="bogus"))
grid | search.grover(C2.cost.at(np.arange(256)), 0.01, case=C2, grid=C1.grid)
grid | search.marked_set(C2, C2.epsilon, grid=C1.grid)
state_preparation | search.grover(COST16, 0.3, state_preparation=search.StatePreparation.uniform(3))
targets | comparison.methods.with_targets(C2, [[NAN, 0.0]])
cost | search.grover(np.zeros(64), 0.1, case=C2)
epsilon | surrogate.oracle_confusion(C1, MODEL, PARAMS, epsilon=-1.0)
QKINLIB_DATA_DIR | _save_into("/proc/qkinlib-no")
"""

# ``ok|refuse parameter | call``: work growing with the parameter fits the child's limits
# (ok) or is refused at once, naming it, with the estimate.
RESOURCES = """
ok shots | search.grover(COST16, 0.3, shots=10**9, seed=1).shots
ok shots | search.grover(COST16, 0.3, shots=10**9, seed=1, method="statevector").shots
ok shots | search.grover(cases.one_dof(9), 2.5e-5, shots=10**9, seed=1).shots
ok shots | search.estimate_count(COST16, 0.3, shots=10**9, seed=1).shots
ok shots | search.run_circuit(GHZ, 10**12, 1)[0]["00"] > 0
refuse shots | search.grover(cases.two_dof(9), 2.5e-5, shots=10**15, seed=1)
refuse train_size | surrogate.train(*_surrogate_of(9)[1::-1], train_size=10**9, steps=2)
refuse iterations | search.grover(COST16, 0.3, method="circuit", iterations=10**5, shots=8)
refuse iterations | search.grover(COST16, 0.3, method="statevector", iterations=10**10)
refuse max_queries | search.bbht(COST16 + 1.0, 0.5, max_queries=10**12, seed=1)
refuse max_queries | search.threshold_descent(COST16, max_queries=10**12, seed=1)
refuse method | search.bbht(cases.two_dof(9), 2.5e-5, method="statevector")
refuse budget.limit | search.grover(cases.two_dof(12), 2.5e-5)
refuse budget.limit | search.marked_set(replace(cases.two_dof(10), cost=cost.Cost(
    cases.two_dof(10).grid, (TERM,))), 0.1)
refuse budget.limit | surrogate.oracle_confusion(*_surrogate_of(9))
refuse steps | surrogate.train(MODEL, C1, train_size=8, steps=10**12)
refuse steps | surrogate.learn_state_preparation(COST16, C12.grid, temperature=0.1, steps=10**12)
refuse max_iterations | classical.pso(C2, max_iterations=10**12, stop="never")
refuse all values | cases.planar_chain(2, 14).grid.all_values()
refuse cost diagonal | cases.planar_chain(2, 14).cost.diagonal()
refuse iterations | COMPILED.circuit(10**9)
refuse iterations | search.grover_circuit(MASK16, 10**9)
"""


def _lines(text: str) -> list[tuple[str, str]]:
    return [
        tuple(s.strip() for s in line.split(" | "))
        for line in re.sub(r"\n\s+", " ", text).strip().splitlines()
    ]


def _run(expr: str):
    return run_limited(
        lambda: eval(expr, {**MODULES, **globals()}), seconds=SECONDS * 2, memory=3 << 30
    )


ESTIMATE = re.compile(r"GiB|\(estimate\)")


def judge(group: str, param: str, outcome) -> str:
    """``clear`` when the case passed, else what happened instead."""
    if group in ("ok", "good call"):
        return "clear" if outcome.kind == "returned" else outcome.category(param)
    verdict = outcome.category(param)
    if group == "refuse" and verdict == "clear":
        if not ESTIMATE.search(outcome.message):
            return "no estimate"
        return "clear" if outcome.seconds < 10.0 else "slow refusal"
    return verdict


def public_names() -> dict[str, object]:
    """``module.name`` of every name in an ``__all__`` of qkinlib's modules and packages."""
    return {
        f"{m}.{n}": getattr(mod, n)
        for m, mod in MODULES.items()
        for n in getattr(mod, "__all__", ())
    }


def test_every_public_callable_has_a_row():
    covered = {id(func) for func, _, _ in TARGETS.values()}
    missing = [n for n, o in public_names().items() if id(o) not in covered and n not in EXEMPT]
    assert not missing, f"public callables without a census row: {missing}"


SLOW = {"coherent.solution_times", "sweep.local_dask_cluster"}  # good calls of 7 s


def test_every_good_call_works():
    """The good arguments of every row really are good (else the attacks prove nothing)."""

    def failures():
        out = []
        for name in set(TARGETS) - SLOW:
            try:
                call(name)
            except Exception as exc:  # noqa: BLE001 - every failure is reported
                out.append(f"{name}: {type(exc).__name__}: {exc}"[:300])
        return out

    outcome = run_limited(failures, seconds=60.0, memory=MEMORY)
    assert outcome.kind == "returned" and outcome.message == "[]", outcome.describe()


# Every 47th case (``QKINLIB_ATTACK_STRIDE=1``: all); the census runs them all.
SAMPLE = CASES[:: int(os.environ.get("QKINLIB_ATTACK_STRIDE", "47"))]


@pytest.mark.parametrize("name, param, label, value", SAMPLE, ids=lambda x: str(x)[:30])
def test_bad_values_are_clear_errors(name, param, label, value):
    outcome = run_limited(lambda: call(name, **{param: value}), seconds=SECONDS, memory=MEMORY)
    assert outcome.clear(param), f"{name}({param}={label}): {outcome.describe()}"


@pytest.mark.parametrize("param, expr", _lines(CONSISTENCY), ids=lambda x: x[:40])
def test_contradictions_and_computed_nan_are_refused(param, expr):
    outcome = _run(expr)
    assert outcome.clear(param), f"{expr}: {outcome.describe()}"


@pytest.mark.parametrize("head, expr", _lines(RESOURCES), ids=lambda x: x[:40])
def test_growing_work_fits_or_is_refused_at_once(head, expr):
    group, param = head.split(" ", 1)
    outcome = _run(expr)
    assert judge(group, param, outcome) == "clear", f"{expr}: {outcome.describe()}"


def test_a_billion_shots_are_counts_that_follow_the_distribution():
    for method in ("exact", "statevector"):
        result = search.grover(COST16, 0.3, shots=10**9, seed=3, method=method)
        freq = np.zeros(16)
        for bits, n in result.counts.items():
            freq[int(bits, 2)] = n
        assert freq.sum() == 10**9
        np.testing.assert_allclose(freq / 10**9, result.probabilities, atol=1e-3)
        assert result.good_shots / 10**9 == pytest.approx(result.success_probability, abs=1e-3)


def test_many_shots_on_a_grid_too_large_to_list_are_drawn_in_batches():
    case = cases.two_dof(6)  # 2**24 states: more than one multinomial lists
    solution = case.grid.split(search.marked_set(case, case.epsilon).indices()[0])
    near = [np.eye(64)[[k, (k + 1) % 64]].mean(axis=0) for k in solution]
    prep = search.StatePreparation.product(case.grid, near)  # 16 states, one a solution
    shots = (1 << 20) + 4096  # just beyond one batch of single draws
    result = search.grover(case, case.epsilon, shots=shots, seed=4, state_preparation=prep)
    assert 0.0 < result.good_probability < 1.0
    assert sum(result.counts.values()) == shots and len(result.counts) <= 16
    assert result.good_shots / shots == pytest.approx(result.success_probability, abs=3e-3)


def test_a_refusal_says_how_to_lift_it_and_the_context_manager_does(monkeypatch):
    monkeypatch.setenv(budget.TIME_BUDGET_ENV, "0.001")
    with pytest.raises(ValueError, match=r"iterations=200 .*budget\.limit\(seconds\)"):
        search.grover(COST16, 0.3, method="statevector", iterations=200, shots=4)
    with budget.unlimited():
        result = search.grover(COST16, 0.3, method="statevector", iterations=200, shots=4)
    assert result.iterations == 200


def test_a_state_vector_beyond_memory_is_refused_before_the_marking():
    case = cases.two_dof(9)
    outcome = run_limited(lambda: search.bbht(case, case.epsilon, method="statevector"))
    assert outcome.clear("state-vector") and outcome.seconds < 2.0, outcome.describe()


def census(seconds: float) -> list[tuple[str, str, str, object]]:
    """Every case as ``(group, what, parameter, outcome)``."""
    rows = [
        ("good call", n, "", run_limited(lambda n=n: call(n), seconds=seconds)) for n in TARGETS
    ]
    for name, param, label, value in CASES:
        outcome = run_limited(lambda n=name, p=param, v=value: call(n, **{p: v}), seconds=seconds)
        rows.append(("bad input", f"{name}({param}={label})", param, outcome))
    rows += [("consistency", e, p, _run(e)) for p, e in _lines(CONSISTENCY)]
    return rows + [(h.split()[0], e, h.split(" ", 1)[1], _run(e)) for h, e in _lines(RESOURCES)]


if __name__ == "__main__" and "--census" in sys.argv:
    start = time.perf_counter()
    rows = census(SECONDS)
    verdicts = [
        (g if g in ("good call", "bad input", "consistency") else "resource", judge(g, p, o))
        for g, _, p, o in rows
    ]
    for group in ("good call", "bad input", "consistency", "resource", "all"):
        counts = Counter(
            v for g, v in verdicts if g == group or (group == "all" and g != "good call")
        )
        n = sum(counts.values())
        others = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()) if k != "clear")
        print(
            f"{group:12s} {counts['clear']:5d} / {n:5d} clear ({counts['clear'] / n:.1%}) {others}"
        )
    print(f"in {time.perf_counter() - start:.0f} s; not clear:")
    for (_, what, _, outcome), (_, verdict) in zip(rows, verdicts):
        if verdict != "clear":
            print(f"  [{verdict}] {what}: {outcome.describe()[:160]}")
