"""The full-pose case: terms by type, search / classical / surrogate, pickling, bad input."""

import warnings

import cloudpickle
import numpy as np
import pytest

from qkinlib import classical, search
from qkinlib.cost import OrientationTerm, PositionTerm
from qkinlib.spatial import spatial_case
from qkinlib.surrogate import analysis

warnings.filterwarnings("ignore", category=DeprecationWarning)


def test_terms_declare_position_and_orientation_by_type(small_case):
    position, orientation, _ = small_case.cost.terms
    assert isinstance(position, PositionTerm) and isinstance(orientation, OrientationTerm)
    np.testing.assert_array_equal(position.targets, small_case.target_pose[None, :3, 3])
    assert orientation.weight == small_case.alpha_R


def test_grover_finds_and_verifies_a_pose(small_case):
    r = search.grover(small_case, small_case.epsilon, shots=64, seed=1)
    assert r.marking_method == "split" and r.found
    check = small_case.verify(np.array(list(r.best.values.values()))[None])
    assert check.within_tolerance[0]
    assert check.position_error[0] <= small_case.tolerance
    T = small_case.chain.fkine(np.array(list(r.best.values.values())))
    assert np.linalg.norm(T[:3, 3] - small_case.target_pose[:3, 3]) == pytest.approx(
        check.position_error[0], abs=1e-12
    )


def test_classical_methods_take_the_case(small_case):
    ex = classical.exhaustive(small_case)
    assert ex.marked == search.marked_set(small_case, small_case.epsilon).count
    assert ex.cost == pytest.approx(float(small_case.cost.diagonal().min()), abs=0)
    nm = classical.nelder_mead(small_case, n_starts=3, seed=0, x0=ex.values)
    assert nm.cost <= ex.cost


class _PoseStandIn:
    """The surrogate interface over exact features plus a fixed offset (m)."""

    def __init__(self, case, offset):
        self.case, self.offset = case, offset

    def check_grid(self, grid):
        assert grid == self.case.grid

    def check_params(self, params):
        pass

    def encode(self, grid, values):
        return values

    def positions_from_encoded(self, params, phi):
        f = self.case.end_effectors(phi).copy()
        f[..., 0] += self.offset
        return f


def test_surrogate_oracle_confusion_takes_the_case(small_case):
    exact = analysis.oracle_confusion(small_case, _PoseStandIn(small_case, 0.0), None)
    m = search.marked_set(small_case, small_case.epsilon).count
    assert (exact.both, exact.surrogate_only, exact.analytic_only) == (m, 0, 0)
    biased = analysis.oracle_confusion(small_case, _PoseStandIn(small_case, 0.2), None)
    assert biased.analytic_marked == m and biased.surrogate_only + biased.analytic_only > 0


def test_case_survives_cloudpickle(small_case):
    copy = cloudpickle.loads(cloudpickle.dumps(small_case))
    k = np.arange(0, small_case.grid.size, 997)
    np.testing.assert_array_equal(copy.cost.at(k), small_case.cost.at(k))


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"target": np.diag([1.0, 1.0, 1.1, 1.0])}, ValueError, "rotation of target"),
        ({"target": np.eye(3)}, ValueError, "target must have shape"),
        ({"alpha_R": -1.0}, ValueError, "alpha_R"),
        ({"tolerance": 0.0}, ValueError, "tolerance"),
        ({"orientation_tolerance": -1.0}, ValueError, "orientation_tolerance"),
        ({"qubits": [2, 2]}, ValueError, "qubits"),
        ({"manipulability_weight": np.nan}, ValueError, "manipulability_weight"),
        ({"qubits": 0}, ValueError, "qubits"),
        ({"chain": "Puma560"}, TypeError, "chain must be"),
    ],
)
def test_bad_case_input_is_refused_by_name(puma, kwargs, error, match):
    args = {"target": np.eye(4), "qubits": 2, **kwargs}
    with pytest.raises(error, match=match):
        spatial_case(args.pop("chain", puma), args.pop("target"), args.pop("qubits"), **args)
