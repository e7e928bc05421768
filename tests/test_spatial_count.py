"""The split-chain count: identical to a brute-force sweep, ties included; terms by type."""

import dataclasses
import warnings

import numpy as np

from qkinlib import search
from qkinlib.cost import Cost, Term
from qkinlib.spatial import random_reachable_poses, spatial_case
from qkinlib.spatial.count import _split_joint

warnings.filterwarnings("ignore", category=DeprecationWarning)


def test_split_count_equals_brute_force_to_the_last_state(small_case):
    cost = small_case.cost.diagonal()  # the plain sweep, 2**18 points
    order = np.sort(cost)
    for eps in (small_case.epsilon, order[0], order[7], order[500], order[20000]):
        ms = search.marked_set(small_case, eps)
        assert ms.method == "split"
        np.testing.assert_array_equal(ms.indices(), np.flatnonzero(cost <= eps))
    # Ties at the threshold: eps equal to a cost value counts that state.
    assert search.marked_set(small_case, order[7]).count == 8


def test_split_count_without_orientation_and_with_uneven_qubits(puma):
    poses, _ = random_reachable_poses(puma, 1, seed=9)
    case = spatial_case(puma, poses[0], [3, 2, 3, 2, 3, 2], tolerance=0.3, alpha_R=0.0)
    cost = case.cost.diagonal()
    eps = float(np.sort(cost)[300])
    np.testing.assert_array_equal(
        search.marked_set(case, eps).indices(), np.flatnonzero(cost <= eps)
    )
    assert _split_joint([3, 2, 3, 2, 3, 2]) == 3


def test_other_active_terms_fall_back_to_the_sweep(puma):
    poses, _ = random_reachable_poses(puma, 1, seed=2)
    case = spatial_case(puma, poses[0], 2, tolerance=0.3, manipulability_weight=0.01)
    ms = search.marked_set(case, 0.05)
    assert ms.method == "sweep"
    assert ms.count == int(np.sum(case.cost.diagonal() <= 0.05))


def test_a_plain_term_named_position_is_not_taken_for_a_position_term(small_case):
    plain = Term("position", 1.0, small_case.cost.terms[0].function)
    case = dataclasses.replace(small_case, cost=Cost(small_case.grid, (plain,)))
    ms = search.marked_set(case, case.epsilon)
    assert ms.method == "sweep"
    assert ms.count == int(np.sum(case.cost.diagonal() <= case.epsilon))
