import numpy as np
import pytest

from qkinlib import cases, cost
from qkinlib import kinematics as K
from qkinlib.encoding import Axis, Grid


def test_observables_weighted_sums_and_the_diagonal_by_a_loop_and_chunks():
    np.testing.assert_allclose(cost.position_error([[1.0, 2.0], [0.0, 0.0]], [1, 0]), [4.0, 1.0])
    rotations = K.rot_z(np.array([0.0, 0.5]))
    np.testing.assert_allclose(cost.orientation_error(rotations, K.rot_z(0.2)), [0.04, 0.09])
    J = K.planar_jacobian(np.array([[0.1, 0.7]]), [1.0, 1.0])
    assert cost.manipulability_cost(K.manipulability(J))[0] == pytest.approx(-abs(np.sin(0.7)))
    np.testing.assert_allclose(cost.energy_cost([[3.0, 4.0]]), [25.0])
    np.testing.assert_allclose(cost.collision_cost([0.5, 0.0], floor=0.1), [4.0, 100.0])
    case = cases.two_dof(2)
    values = case.grid.decode(np.arange(case.grid.size))
    parts, w = case.cost.terms_at(values), (1.0, 0.5, 0.1, 0.01)
    assert list(parts) == ["position", "orientation", "manipulability", "energy"]
    terms = tuple(cost.Term(t.name, x, t.function) for t, x in zip(case.cost.terms, w))
    expected = sum(x * part for x, part in zip(w, parts.values()))
    np.testing.assert_allclose(cost.Cost(case.grid, terms)(values), expected)
    dexterity = -values[:, 2] * values[:, 3] * np.abs(np.sin(values[:, 1]))
    np.testing.assert_allclose(parts["manipulability"], dexterity, atol=1e-12)
    diag = case.cost.diagonal()
    for k in range(0, case.grid.size, 17):
        t1, t2, l1, l2 = case.grid.decode(k)
        x, y = (l1 * f(t1) + l2 * f(t1 + t2) for f in (np.cos, np.sin))
        assert diag[k] == pytest.approx((x - 1.2) ** 2 + (y - 0.8) ** 2, abs=1e-12)
    blocks = list(case.cost.chunks(100))
    np.testing.assert_array_equal(np.concatenate([c for _, c in blocks]), diag)
    assert [s for s, _ in blocks] == list(range(0, case.grid.size, 100))
    with pytest.raises(ValueError, match="cost diagonal.*GiB"):
        cases.two_dof(9).cost.diagonal()  # beyond memory
    paper_scale = [f().num_qubits for f in (cases.one_dof, cases.two_dof, cases.dual_arm)]
    assert paper_scale == [18, 36, 36]


@pytest.mark.parametrize(
    "factory",
    [cases.one_dof, cases.two_dof, cases.dual_arm, lambda q: cases.planar_chain(3, q)]
    + [lambda q: cases.planar_arm((0.5, 0.4, 0.3), q, base=(0.1, -0.2))],
)
def test_case_cost_is_the_analytic_position_error(factory):
    case = factory(3)
    k = np.arange(0, case.grid.size, max(1, case.grid.size // 300))
    values = case.grid.decode(k)
    expected = np.zeros(len(k))
    for arm, target in zip(case.arms, case.targets):
        q, l = arm.joint_values(case.grid, values)
        expected += np.sum((K.planar_fk(q, l, base=arm.base) - target) ** 2, axis=-1)
    np.testing.assert_allclose(case.cost.at(k), expected, atol=1e-12)
    v = case.verify(values)
    np.testing.assert_allclose(v.error, np.sqrt(expected), atol=1e-12)
    np.testing.assert_array_equal(v.within_tolerance, expected <= case.tolerance**2)


def test_dual_arm_verification_checks_collision_and_force_closure():
    case = cases.dual_arm(5)
    (x, y), radius = case.grasp_object
    np.testing.assert_allclose(case.targets, [[x - radius, y], [x + radius, y]])
    centre = (x, y)
    # exact IK for each arm to its ideal contact: four elbow combinations, all with zero cost
    elbows = [
        K.two_link_ik(contact - np.array(arm.base), *arm.lengths).solutions
        for arm, contact in zip(case.arms, case.targets)
    ]
    combos = np.array([[*a, *b] for a in elbows[0] for b in elbows[1]])
    v = case.verify(combos)
    np.testing.assert_allclose(v.cost, 0.0, atol=1e-20)
    assert v.force_closure.all() and (v.clearance > 0).all()
    # an elbow whose last link comes in from inside the contact's tangent cuts through the object
    assert (v.object_clearance < -1e-4).any() and (v.object_clearance >= -1e-12).any()
    np.testing.assert_array_equal(v.feasible, v.object_clearance >= -cases.CONTACT_ROUNDING)
    assert v.feasible.sum() == 1  # one elbow pair reaches both contacts from outside
    q = combos[np.argmax(v.object_clearance)]
    # left arm reaching past the object's centre: its tip is half a radius deep inside
    deep = np.array(centre) + [radius * 0.5, 0.0] - np.array(case.arms[0].base)
    left = K.two_link_ik(deep, *case.arms[0].lengths).solutions[0]
    through = np.concatenate([left, q[2:]])[None, :]
    assert case.object_clearance(through)[0] <= -radius / 2
    assert not case.verify(through).feasible[0]
    # both arms stretched towards each other along the x axis: links overlap
    crash = np.array([[0.0, 0.0, np.pi, 0.0]])
    assert case.arm_clearance(crash)[0] == pytest.approx(0.0, abs=1e-12)
    assert not case.verify(crash).feasible[0]


def test_typed_terms_table_i_weights_and_default_targets():
    two = cases.two_dof(2)
    assert isinstance(two.cost.terms[0], cost.PositionTerm)
    assert isinstance(two.cost.terms[1], cost.OrientationTerm)
    np.testing.assert_array_equal(two.cost.terms[0].targets, two.targets)
    plain = cases.planar_arm((0.5, 0.4), 3, (0.6, 0.4), 0.01)
    assert [t.name for t in plain.cost.terms] == ["position"] and plain.reach == pytest.approx(0.9)
    arm = cases.planar_arm((0.5, 0.4), 3, (0.6, 0.4), 0.01, orientation=0.5, energy=0.1, masses=2.0)
    assert [type(t).__name__ for t in arm.cost.terms] == ["PositionTerm", "OrientationTerm", "Term"]
    z = arm.grid.decode(np.arange(arm.grid.size))
    heading = np.angle(np.exp(1j * (z.sum(axis=1) - np.arctan2(0.4, 0.6))))
    q, l = arm.arms[0].joint_values(arm.grid, z)
    energy = np.sum(K.gravity_torques(q, l, [2.0, 2.0]) ** 2, axis=1)
    np.testing.assert_allclose(arm.cost(z), plain.cost(z) + 0.5 * heading**2 + 0.1 * energy)
    case = cases.one_dof()  # at nine qubits
    diag = case.cost.diagonal()
    best = case.grid.decode(int(np.argmin(diag)))
    assert best[0] == pytest.approx(1.0, abs=case.grid.axis("l1").resolution)
    assert (diag <= case.epsilon).sum() >= 1
    case = cases.planar_chain(4, 3)  # its default target is on the grid
    assert case.num_qubits == 12
    assert case.cost.diagonal().min() == pytest.approx(0.0, abs=1e-20)
    arm = cases.planar_arm([0.25] * 4, 3, case.targets[0], case.tolerance)
    np.testing.assert_array_equal(arm.cost.diagonal(), case.cost.diagonal())  # the same cost


G1 = Grid([Axis("a", 0, 1, 1)])


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: cases.two_dof(3, target=(np.nan, 0.0)), "target must be finite"),
        (lambda: cases.two_dof(3, tolerance=0.0), "tolerance must be > 0"),
        (lambda: cases.one_dof(0), r"qubits must be an integer in \[1, 30\]"),
        (lambda: cases.dual_arm(3, object_radius=-1.0), "object_radius"),
        (lambda: cases.dual_arm(3, object_centre=(0.0, 5.0)), "outside the reach"),
        (lambda: cases.planar_chain(0), r"links must be an integer in \[1, 62\]"),
        (lambda: cases.dual_arm(2, friction=-1.0), "friction must be >= 0"),
        (lambda: cases.dual_arm(2, lengths=(-0.5, 0.4)), "lengths must have entries > 0"),
        (lambda: cases.two_dof(2, masses=(np.nan, -1.0)), "masses must be finite"),
        (lambda: cases.two_dof(2, masses=(1.0, -1.0)), "masses must have entries >= 0"),
        (lambda: cases.two_dof(2).cost(np.zeros((3, 2))), r"shape \(\.\.\., 4\)"),
        (lambda: cost.Cost(G1, ()), "at least one Term"),
        (lambda: cost.Cost(G1, (cost.Term("x", np.inf, lambda v: v[:, 0]),)), "weight"),
        # unit slips: a tolerance (m) beyond the arm's reach, a target out of reach
        (lambda: cases.one_dof(3, tolerance=5.0), "tolerance must be below the arm's reach of 2 m"),
        (lambda: cases.dual_arm(2, tolerance=1.0), "reach of 0.9 m, got 1 m"),
        (lambda: cases.planar_arm(tolerance=2.0), r"tolerance .* \(it is a distance in m"),
        (lambda: cases.planar_arm(target=(2.0, 0.0)), "2 m from the base, beyond the arm's reach"),
        (lambda: cases.planar_arm(lengths=()), "lengths must have at least 1"),
    ],
)
def test_bad_case_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
