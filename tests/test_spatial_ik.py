"""Hybrid IK: refiners, Grover seeds, the solution's joints, and the comparison's bookkeeping."""

import math
import warnings

import numpy as np
import pytest

from qkinlib import search
from qkinlib.spatial import (
    Seeding,
    compare_ik,
    from_toolbox,
    grover_seeded,
    random_reachable_poses,
    toolbox_model,
)
from qkinlib.spatial.ik import (
    _METHODS,
    _CoarseLevels,
    _grover_seeded,
    _refine_scipy,
    _refine_toolbox,
    _refiner,
)

warnings.filterwarnings("ignore", category=DeprecationWarning)
TOL = (1e-4, 1e-3)  # m, rad: the default acceptance test


@pytest.fixture(scope="module")
def ur5():
    robot = toolbox_model("UR5")
    return robot, from_toolbox(robot)


@pytest.fixture(scope="module")
def comparison(ur5):
    robot, chain = ur5
    poses, _ = random_reachable_poses(chain, 4, seed=21)
    return compare_ik(robot, chain, poses, seed=5)


def test_refiners_converge_near_a_solution_and_count_their_work(ur5):
    robot, chain = ur5
    q = np.array([0.3, -1.1, 1.4, 0.2, 0.9, -0.5])
    target = chain.fkine(q)
    for r in (
        _refine_scipy(chain, target, q + 0.05, TOL),
        _refine_toolbox(robot, chain, target, q + 0.05, TOL),
    ):
        assert r.solved and not r.violation and r.evaluations >= 2 and r.jacobians >= 1
        assert np.linalg.norm(chain.fkine(r.q)[:3, 3] - target[:3, 3]) == r.position_error
        assert r.position_error <= TOL[0] and r.orientation_error <= TOL[1]


def test_scipy_refiner_never_leaves_the_joint_limits(ur5):
    _, chain = ur5
    rng = np.random.default_rng(3)
    poses, _ = random_reachable_poses(chain, 5, seed=4)
    for target in poses:
        assert chain.within_limits(_refine_scipy(chain, target, chain._random(rng, 1)[0], TOL).q)


def test_a_ur5_pose_reached_from_grover_seeds(ur5):
    robot, chain = ur5
    q_true = np.array([0.4, -1.3, 1.1, -0.6, 1.2, 0.7])
    target = chain.fkine(q_true)
    r = grover_seeded(chain, target, robot=robot, seed=3)
    assert r.solved and r.oracle_queries > 0 and r.q.shape == (6,)
    np.testing.assert_allclose(chain.fkine(r.q), target, atol=2e-4)
    assert chain.within_limits(r.q) and not r.q.flags.writeable
    scipy = grover_seeded(chain, target, refiner="scipy", seed=3)
    assert scipy.solved and scipy.method == "grover + scipy"
    np.testing.assert_allclose(chain.fkine(scipy.q), target, atol=2e-4)


def test_grover_seeds_are_marked_states_of_the_coarse_grid(ur5):
    robot, chain = ur5
    poses, _ = random_reachable_poses(chain, 1, seed=6)
    levels = _CoarseLevels(chain, poses[0], Seeding())
    case, marked, seconds = levels.get(0)
    assert marked.method == "split" and seconds >= 0
    assert marked.count == search.marked_set(case, case.epsilon, structured=False).count
    refine = _refiner("toolbox", robot, chain, TOL)
    r = _grover_seeded(chain, poses[0], refine, "toolbox", levels, 10, np.random.default_rng(1))
    assert r.oracle_queries > 0 and r.marked == marked.count
    assert r.coarse_tolerance == pytest.approx(Seeding().tolerance)


def test_comparison_is_consistent(comparison):
    assert [s.method for s in comparison.summaries] == list(_METHODS)
    for method, recs in comparison.records.items():
        assert len(recs) == len(comparison.targets)
        for r in recs:
            if r.solved:
                assert r.position_error <= TOL[0] and r.orientation_error <= TOL[1]
            assert 1 <= r.starts <= 10 and r.q.shape == (6,)
            assert (r.oracle_queries > 0) == method.startswith("grover")
        if method == "toolbox":
            assert all(math.isnan(r.violations) for r in recs)
    rows = comparison.rows()
    assert rows[0]["success"] == np.mean([r.solved for r in comparison.records[_METHODS[0]]])
    assert all(s.success_rate >= 0.5 for s in comparison.summaries)  # the UR5 is easy


@pytest.mark.parametrize(
    "call, error, match",
    [
        (
            lambda r, c: compare_ik(r, c, np.eye(4)[None], methods=("grover",)),
            ValueError,
            "methods",
        ),
        (lambda r, c: compare_ik(r, c, np.eye(4)), ValueError, "targets"),
        (lambda r, c: compare_ik(None, c, np.eye(4)[None]), TypeError, "robot"),
        (lambda r, c: compare_ik(r, c, np.eye(4)[None], seeding=4), TypeError, "seeding"),
        (lambda r, c: grover_seeded(c, np.eye(4), refiner="toolbox"), TypeError, "robot"),
        (lambda r, c: grover_seeded(c, np.eye(4), robot="UR5"), TypeError, "robot"),
        (lambda r, c: grover_seeded(c, np.eye(4), refiner="bfgs"), ValueError, "refiner"),
        (lambda r, c: grover_seeded(c, np.eye(4), robot=r, tolerance=0), ValueError, "tolerance"),
        (lambda r, c: grover_seeded(c, np.eye(4), robot=r, max_starts=0), ValueError, "max_starts"),
        (lambda r, c: grover_seeded(c, np.diag([1, 1, 2, 1]), robot=r), ValueError, "target"),
        (lambda r, c: grover_seeded(r, np.eye(4), robot=r), TypeError, "chain"),
        (lambda r, c: Seeding(escalation=()), ValueError, "escalation"),
        (lambda r, c: Seeding(qubits=0), ValueError, "qubits"),
    ],
)
def test_bad_ik_input_is_refused_by_name(ur5, call, error, match):
    with pytest.raises(error, match=match):
        call(*ur5)
