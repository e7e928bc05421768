"""The dual-arm contact rule: fingertips may touch the object, no link point may enter it."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from qkinlib import cases, search
from qkinlib import kinematics as K
from qkinlib.plotting import friction_cone_edges, plot_grasp


@pytest.fixture(scope="module")
def case():
    return cases.dual_arm(9)


def _elbows(case, i, point):
    # both elbow solutions of arm i reaching point (m), the one from outside first
    arm = case.arms[i]
    options = K.two_link_ik(np.asarray(point) - np.array(arm.base), *arm.lengths).solutions

    def clearance(q):
        z = np.zeros((1, 4))
        z[0, 2 * i : 2 * i + 2] = q
        return case.object_clearance(z)[0]

    return sorted(options, key=clearance, reverse=True)


def test_a_fingertip_or_link_inside_the_object_is_infeasible_a_touch_from_outside_is_not(case):
    (centre, _), contact = case.grasp_object, case.targets[0]
    q_right = _elbows(case, 1, case.targets[1])[0]
    inward = (np.asarray(centre) - contact) / np.linalg.norm(np.asarray(centre) - contact)
    depth = 0.4 * case.tolerance  # well within the 5 mm position tolerance
    for sign, feasible in ((+1, False), (-1, True)):  # +: inside the circle, -: outside
        z = np.concatenate([_elbows(case, 0, contact + sign * depth * inward)[0], q_right])[None]
        v, c = case.verify(z), case.object_contact(z)
        assert v.within_tolerance[0] and v.feasible[0] == feasible
        if not feasible:
            assert c.depth[0] == pytest.approx(depth, rel=1e-6)
            assert c.arm[0] == 0 and c.link[0] == 1 and c.from_tip[0] == pytest.approx(0, abs=1e-12)
    (q_out, q_in), q_right = _elbows(case, 0, case.targets[0]), _elbows(case, 1, case.targets[1])[0]
    z = np.concatenate([q_in, q_right])[None, :]
    v, c = case.verify(z), case.object_contact(z)
    assert v.error[0] < 1e-9 and v.force_closure[0]
    assert not v.feasible[0] and v.enters_object[0]
    assert c.depth[0] > 1e-4 and c.from_tip[0] > 1e-3  # the deepest point is on the link
    assert c.depth[0] == pytest.approx(-v.object_clearance[0], abs=1e-12)
    v = case.verify(np.concatenate([q_out, q_right])[None, :])
    assert v.feasible[0] and abs(v.object_clearance[0]) <= cases.CONTACT_ROUNDING


def test_marked_grasps_feasible_only_when_no_link_enters_and_the_drawing_circles_it(case):
    marked = search.marked_set(case, case.epsilon)
    z = case.grid.decode(marked.indices())
    v, contact = case.verify(z), case.object_contact(z)
    np.testing.assert_allclose(contact.depth, -v.object_clearance, atol=1e-12)
    np.testing.assert_array_equal(v.feasible, contact.depth <= cases.CONTACT_ROUNDING)
    assert 0 < v.feasible.sum() < marked.count  # some marked grasps enter the object
    (q_out, q_in), q_right = _elbows(case, 0, case.targets[0]), _elbows(case, 1, case.targets[1])[0]
    for q, enters in ((q_out, False), (q_in, True)):
        fig, ax = plt.subplots()
        contact = plot_grasp(ax, case, np.concatenate([q, q_right]))
        labels = ax.get_legend_handles_labels()[1]
        assert ("enters" in labels) == enters == (contact.depth[0] > cases.CONTACT_ROUNDING)
        assert ax.get_xlabel() == "x [m]" and ax.get_aspect() == 1.0
        plt.close(fig)
    d = np.diff(friction_cone_edges(case.targets[0], case.grasp_object[0], case.friction), axis=1)
    d = d[:, 0]
    angle = np.degrees(np.arccos(d[0] @ d[1] / np.linalg.norm(d[0]) / np.linalg.norm(d[1])))
    assert angle == pytest.approx(2 * np.degrees(np.arctan(case.friction)))
