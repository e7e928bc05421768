"""Spatial chains against the Robotics Toolbox: poses, Jacobians, manipulability to 1e-14."""

import warnings

import numpy as np
import pytest

warnings.filterwarnings("ignore", category=DeprecationWarning)
rtb = pytest.importorskip("roboticstoolbox")

from qkinlib.spatial import SpatialChain, from_toolbox, toolbox_model  # noqa: E402

TOL = 1e-14  # a few ulps of the arm's reach
CONFIGS = 25


def _random_q(qlim, rng, n=CONFIGS):
    return qlim[0] + (qlim[1] - qlim[0]) * rng.random((n, qlim.shape[1]))


def _agree(chain, robot, q, ets=None):
    ref = ets if ets is not None else robot
    T, J, w = chain.fkine(q), chain.jacob0(q), chain.manipulability(q)
    for i, qi in enumerate(q):
        assert np.max(np.abs(T[i] - ref.fkine(qi).A)) < TOL
        assert np.max(np.abs(J[i] - ref.jacob0(qi))) < TOL
        if ets is None:
            assert abs(w[i] - robot.manipulability(qi)) < TOL


@pytest.mark.parametrize("name", ["Puma560", "UR5", "Panda", "Stanford", "IRB140", "LWR4"])
def test_dh_models_equal_the_toolbox(name):
    robot = toolbox_model(name)
    chain = from_toolbox(robot)
    assert chain.n == robot.n
    np.testing.assert_array_equal(chain.qlim, robot.qlim)
    _agree(chain, robot, _random_q(chain.qlim, np.random.default_rng(len(name))))


@pytest.mark.parametrize("name", ["Panda", "Puma560", "GenericSeven"])
def test_ets_models_equal_the_toolbox(name):
    robot = getattr(rtb.models.ETS, name)()
    chain = from_toolbox(robot)
    ets = robot.ets()
    _agree(chain, robot, _random_q(chain.qlim, np.random.default_rng(7)), ets=ets)


def test_random_dh_robots_with_offsets_flips_prismatic_base_and_tool():
    """Robots nobody ships: random DH rows, offsets, flipped and prismatic joints."""
    from spatialmath import SE3

    rng = np.random.default_rng(11)
    for modified in (False, True):
        for trial in range(3):
            links = []
            cls = (
                (rtb.RevoluteMDH, rtb.PrismaticMDH)
                if modified
                else (rtb.RevoluteDH, rtb.PrismaticDH)
            )
            for j in range(6):
                a, d, alpha, off = rng.uniform(-0.5, 0.5, 4)
                flip = bool(rng.random() < 0.3)
                if j == 2 + trial % 2:
                    links.append(cls[1](a=a, alpha=alpha, theta=off, offset=d, qlim=[0, 0.5]))
                else:
                    links.append(cls[0](a=a, d=d, alpha=alpha, offset=off, flip=flip))
            robot = rtb.DHRobot(
                links, base=SE3.Rx(0.3) * SE3(0.1, -0.2, 0.3), tool=SE3.Ry(-0.7) * SE3(0, 0, 0.1)
            )
            chain = from_toolbox(robot)
            _agree(chain, robot, _random_q(chain.qlim, rng, 10))


def test_from_dh_matches_the_textbook_two_link_and_grid_uses_limits():
    arm = SpatialChain.from_dh([[0, 0, 1.0, 0], [0, 0, 0.5, 0]], qlim=[[-1, -2], [1, 2]])
    q = np.array([[0.3, -0.4]])
    x = np.cos(0.3) + 0.5 * np.cos(-0.1)
    y = np.sin(0.3) + 0.5 * np.sin(-0.1)
    np.testing.assert_allclose(arm.fkine(q)[0, :3, 3], [x, y, 0.0], atol=1e-15)
    grid = arm.grid(3)
    assert [(a.low, a.high, a.periodic) for a in grid.axes] == [(-1, 1, False), (-2, 2, False)]
    full = SpatialChain.from_dh([[0, 0, 1.0, 0]], qlim=[[-np.pi], [np.pi]]).grid(3).axes[0]
    assert full.periodic and full.levels == 8  # a full turn: no duplicate level at +pi


def test_fk_of_a_point_does_not_depend_on_its_batch():
    """The exact counters need bitwise batch independence."""
    chain = from_toolbox(toolbox_model("Puma560"))
    rng = np.random.default_rng(0)
    q = _random_q(chain.qlim, rng, 1000)
    T = chain.fkine(q)
    perm = rng.permutation(1000)[:137]
    np.testing.assert_array_equal(chain.fkine(q[perm]), T[perm])


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: SpatialChain.from_dh(np.zeros((6, 3))), "dh must have shape"),
        (lambda: SpatialChain.from_dh(np.zeros(4)), "dh must have shape"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]], qlim=[[1.0], [1.0]]), "qlim must have low"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]], qlim=[[2.0], [1.0]]), "joint 1"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]], qlim=[[0, 0], [1, 1]]), "qlim must have"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]], base=np.diag([2, 1, 1, 1])), "base"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]], prismatic=[True]), "qlim must be given"),
        (lambda: SpatialChain.from_ets([("Rw", "q")]), "kind"),
        (lambda: SpatialChain.from_ets([("tx", 1.0)]), "at least one joint"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]]).fkine(np.zeros((3, 2))), "q must have"),
        (lambda: SpatialChain.from_dh([[0, 0, 1, 0]]).grid(0), "qubits"),
    ],
)
def test_bad_chains_are_refused_by_name(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_from_toolbox_refuses_other_objects():
    with pytest.raises(TypeError, match="robot must be"):
        from_toolbox("Puma560")


def test_manipulability_stays_exact_at_a_wrist_singularity():
    # |det J| of the square Jacobian, as the Toolbox computes it: sqrt(det(J J^T)) would
    # lose half the digits here (about 1e-9 instead of 0 for the Puma 560, q5 = 0).
    robot = toolbox_model("Puma560")
    q = np.array([0.3, 0.2, 0.0, 0.4, 0.0, 0.5])
    w = float(from_toolbox(robot).manipulability(q))
    assert abs(w - robot.manipulability(q)) < TOL and w < TOL
