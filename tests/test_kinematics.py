import warnings

import numpy as np
import pytest

from qkinlib import kinematics as K


def test_fk_jacobian_manipulability_and_gravity_torques_by_hand():
    np.testing.assert_allclose(K.planar_fk([0.0, 0.0], [1.0, 2.0]), [3.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(K.planar_fk([np.pi / 2, -np.pi / 2], [1, 1]), [1, 1], atol=1e-15)
    np.testing.assert_allclose(K.planar_fk([np.pi, 0, np.pi / 2], [1, 1, 1]), [-2, -1], atol=1e-15)
    np.testing.assert_allclose(
        K.planar_fk([0.3], [2.0], base=(1.0, -1.0)), [1 + 2 * np.cos(0.3), -1 + 2 * np.sin(0.3)]
    )
    rng = np.random.default_rng(0)  # vectorized FK against a loop
    q, l = rng.uniform(-np.pi, np.pi, (50, 4)), rng.uniform(0.1, 2.0, (50, 4))
    p, phi = K.planar_fk(q, l), np.cumsum(q, axis=1)
    loop = [[np.sum(li * np.cos(f)), np.sum(li * np.sin(f))] for li, f in zip(l, phi)]
    np.testing.assert_allclose(p, loop, atol=1e-12)
    joints = K.planar_joint_positions(q, l)
    assert joints.shape == (50, 5, 2)
    np.testing.assert_allclose(joints[:, -1], p, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(np.diff(joints, axis=1), axis=-1), l, atol=1e-12)
    q, l, h = np.random.default_rng(1).uniform(-np.pi, np.pi, 3), np.array([0.7, 0.5, 0.3]), 1e-6
    fd = [(K.planar_fk(q + h * e, l) - K.planar_fk(q - h * e, l)) / (2 * h) for e in np.eye(3)]
    np.testing.assert_allclose(K.planar_jacobian(q, l), np.stack(fd, -1), atol=1e-8)
    q = np.array([[0.4, 0.0], [0.1, np.pi / 2], [2.0, -1.0]])
    w = K.manipulability(K.planar_jacobian(q, [0.8, 0.5]))
    np.testing.assert_allclose(w, 0.8 * 0.5 * np.abs(np.sin(q[:, 1])), atol=1e-12)
    # gravity: horizontal 2R arm, unit masses at link midpoints: tau1 = g(l1/2 + l1 + l2/2)
    tau = K.gravity_torques([0.0, 0.0], [1.0, 2.0], [1.0, 1.0], g=10.0)
    np.testing.assert_allclose(tau, [10 * (0.5 + 2.0), 10 * 1.0])
    up = K.gravity_torques([np.pi / 2, 0.0], [1.0, 1.0], [1.0, 1.0])
    np.testing.assert_allclose(up, [0, 0], atol=1e-12)


def test_fk_jacobian_and_joints_match_the_robotics_toolbox():
    rtb = pytest.importorskip("roboticstoolbox")
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    rng = np.random.default_rng(0)
    for _ in range(20):
        lengths, q = rng.uniform(0.1, 2.0, 3), rng.uniform(-np.pi, np.pi, 3)
        robot = rtb.DHRobot([rtb.RevoluteDH(a=x) for x in lengths])
        np.testing.assert_allclose(K.planar_fk(q, lengths), robot.fkine(q).t[:2], atol=1e-12)
        J = robot.jacob0(q)[:2]
        np.testing.assert_allclose(K.planar_jacobian(q, lengths), J, atol=1e-12)
        w = np.sqrt(np.linalg.det(J @ J.T))
        assert K.manipulability(K.planar_jacobian(q, lengths)) == pytest.approx(w, abs=1e-12)
        frames = np.array([T.t[:2] for T in robot.fkine_all(q)])
        np.testing.assert_allclose(K.planar_joint_positions(q, lengths), frames, atol=1e-12)


def test_two_link_ik_segment_distance_force_closure_and_geodesic():
    rng = np.random.default_rng(2)
    for _ in range(50):
        l1, l2 = rng.uniform(0.2, 1.5, 2)
        r, a = rng.uniform(abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3), rng.uniform(-np.pi, np.pi)
        target = r * np.array([np.cos(a), np.sin(a)])
        ik = K.two_link_ik(target, l1, l2)
        assert ik.reachable and ik.solutions.shape == (2, 2)
        np.testing.assert_allclose(K.planar_fk(ik.solutions, [l1, l2]), [target] * 2, atol=1e-9)
        assert not np.allclose(ik.solutions[0], ik.solutions[1])
    ik = K.two_link_ik([3.0, 0.0], 1.0, 1.0)
    assert not ik.reachable and ik.solutions.shape == (0, 2)
    np.testing.assert_allclose(ik.closest_point, [2.0, 0.0])
    assert ik.distance_to_workspace == pytest.approx(1.0)
    inner = K.two_link_ik([0.0, 0.1], 1.0, 0.5)
    assert not inner.reachable and inner.distance_to_workspace == pytest.approx(0.4)
    with pytest.raises(ValueError, match="l1 must be > 0"):
        K.two_link_ik([1.0, 0.0], -1.0, 1.0)
    with pytest.raises(ValueError, match="finite"):
        K.two_link_ik([np.inf, 0.0], 1.0, 1.0)
    assert K.segment_distance([0, 0], [1, 0], [0, 1], [1, 1]) == pytest.approx(1.0)
    assert K.segment_distance([0, 0], [1, 1], [0, 1], [1, 0]) == 0.0  # crossing
    assert K.segment_distance([0, 0], [1, 0], [2, 0], [3, 0]) == pytest.approx(1.0)  # collinear
    p = [[0.0, 1.0], [3.0, 0.0]]
    np.testing.assert_allclose(K.point_segment_distance(p, [-1, 0], [1, 0]), [1.0, 2.0])
    c = np.array([0.0, 0.0])
    assert K.antipodal_force_closure([-1, 0], [1, 0], c, 0.0)
    assert not K.antipodal_force_closure([-1, 0], [0, 1], c, 0.5)  # 45 deg > atan(0.5)
    assert K.antipodal_force_closure([-1, 0], [0, 1], c, 1.01)
    with pytest.raises(ValueError, match="friction"):
        K.antipodal_force_closure([-1, 0], [1, 0], c, -1.0)
    np.testing.assert_allclose(K.rot_z(0.3) @ K.rot_z(0.3).T, np.eye(3), atol=1e-15)
    assert K.so3_geodesic(np.eye(3), np.eye(3)) == pytest.approx(0.0, abs=1e-7)
    assert K.so3_geodesic(K.rot_z(0.0), K.rot_z(0.9)) == pytest.approx(0.9)
    assert K.so3_geodesic(K.rot_z(0.0), K.rot_z(np.pi)) == pytest.approx(np.pi)
    Rx = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)  # 90 deg about x
    assert K.so3_geodesic(np.eye(3), Rx) == pytest.approx(np.pi / 2)
    # rounding that pushes the trace past 3 is clipped, not NaN
    assert np.isfinite(K.so3_geodesic(np.eye(3) * (1 + 1e-12), np.eye(3)))
