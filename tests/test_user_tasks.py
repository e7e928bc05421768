"""A new user's tasks, each in a few lines of the public API, checked by independent code.

The tasks of issue 19's user trial: a planar arm of one's own searched with Grover and its
joint vector checked with analytic kinematics; unit slips (a tolerance in mm read as m) and
unreachable targets reported as such; a UR5 pose reached by Grover-seeded IK; a
fault-tolerant price of one's own case without a pretrained file. Bad inputs are the
census of ``tests/test_attack.py``.
"""

import numpy as np
import pytest

from qkinlib import cases, coherent, kinematics, search
from qkinlib.spatial import from_toolbox, grover_seeded, toolbox_model


def test_my_three_link_arm_is_searched_and_its_joint_vector_reaches_the_target():
    case = cases.planar_arm(lengths=(0.5, 0.4, 0.3), qubits=5, target=(0.6, 0.4), tolerance=0.02)
    r = search.grover(case, case.epsilon, method="exact", shots=64, seed=3)
    assert r.status == "ok" and r.verified, r.message
    q = np.array([r.best.values[name] for name in case.arms[0].angles])
    tip = kinematics.planar_fk(q, (0.5, 0.4, 0.3))  # independent of the case's own cost
    assert np.linalg.norm(tip - np.array([0.6, 0.4])) <= 0.02
    assert r.best.error == pytest.approx(np.linalg.norm(tip - np.array([0.6, 0.4])), abs=1e-12)


def test_a_tolerance_in_the_wrong_unit_or_out_of_reach_is_named():
    with pytest.raises(ValueError, match=r"tolerance.*reach.*m"):
        cases.planar_arm(lengths=(0.5, 0.4), tolerance=10.0)  # 10 mm typed as 10 m
    case = cases.planar_arm(lengths=(0.5, 0.4), qubits=4, target=(0.6, 0.3), tolerance=0.05)
    everything = search.grover(case, 100.0, method="exact", shots=8, seed=1)
    assert everything.status == "all_marked" and "unit" in everything.message
    nothing = search.grover(case, 1e-12, method="exact", shots=8, seed=1)
    assert nothing.status == "no_marked_states" and "reach" in nothing.message
    assert "surrogate" not in nothing.message  # no surrogate is involved here


def test_a_ur5_pose_by_grover_seeded_ik_gives_a_joint_vector():
    ur5 = toolbox_model("UR5")
    chain = from_toolbox(ur5)
    target = chain.fkine([0.1, -1.0, 1.2, 0.3, 0.8, 0.0])
    r = grover_seeded(chain, target, robot=ur5, seed=1)
    assert r.solved
    assert np.abs(ur5.fkine(r.q).A - target).max() < 1e-4  # the Toolbox's own kinematics


def test_a_fault_tolerant_price_of_my_own_case_needs_no_pretrained_file():
    case = cases.planar_arm(lengths=(0.6, 0.5), qubits=3, target=(0.7, 0.5), tolerance=0.15)
    rows = coherent.oracle_costs(case)
    assert rows and all(r.iterations >= 1 for r in rows)
    estimate = coherent.fault_tolerant_estimate(rows[0].total)
    assert estimate.ok and estimate.physical_qubits > 0 and estimate.runtime > 0
