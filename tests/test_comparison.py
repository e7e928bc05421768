"""The comparison package: same targets for every method, work counted one way."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from qkinlib import cases, classical, hardware, search
from qkinlib import comparison as cmp
from qkinlib.classical.box import box
from qkinlib.comparison import device, methods, separable, work
from qkinlib.cost import PositionTerm


@pytest.mark.parametrize("p", [1e-4, 0.01, 0.3, 0.5, 0.9, 0.999])
@pytest.mark.parametrize("target", [0.5, 0.9, 0.99])
def test_shots_are_the_fewest_that_reach_the_stated_probability(p, target):
    s = work._shots_for(p, target)
    assert 1 - (1 - p) ** s >= target - 1e-12
    if s > 1:
        assert 1 - (1 - p) ** (s - 1) < target


def test_queries_per_solve_is_k_times_shots_and_zero_without_marks():
    K, s, q = cmp.queries_per_solve(1024, 3, 0.99)
    assert K == search.optimal_iterations(1024, 3) and q == K * s
    assert cmp.queries_per_solve(1024, 0) == (0, 0, 0)
    # the Grover solve counts like brute force and fails when nothing is marked
    for target, expect_marks in (((0.9, 0.4), True), ((3.5, 3.5), False)):
        c = cases.two_dof(3, target=target, tolerance=0.05)
        m, _, known, bbht = methods._grover_solve(c, 0.99, np.random.default_rng(0))
        assert m == int(np.sum(c.cost.diagonal() <= c.epsilon))
        assert (m > 0) == expect_marks == bbht.success
        if not expect_marks:
            assert not known.success and known.work == 0 and bbht.work == 64 * 64 + 64
        else:
            assert known.work == cmp.queries_per_solve(c.grid.size, m)[2] and known.success
            assert known.error <= c.tolerance
    case = cases.one_dof(4, target=(0.05, 0.0), tolerance=1e-4)  # BBHT counts its budget
    m, _, _, bbht = methods._grover_solve(case, 0.99, np.random.default_rng(0))
    assert m == 0 and bbht.work == 64 * math.ceil(math.sqrt(256)) + 64


def test_every_method_sees_the_same_targets_and_exhaustive_matches_the_oracle():
    case = cases.two_dof(3)
    c = cmp.compare(case, n_targets=6, seed=4)
    again = methods.random_reachable_targets(case, 6, 4)
    np.testing.assert_array_equal(c.targets, again)
    for i in range(6):  # the oracle's m for each target is the brute-force count
        t = methods.with_targets(case, c.targets[i])
        assert c.marked[i] == int(np.sum(t.cost.diagonal() <= t.epsilon))
    ex, known = c.summary("exhaustive grid search"), c.summary("Grover (m known)")
    np.testing.assert_array_equal(ex.success, c.marked > 0)
    assert np.all(ex.work == case.grid.size)
    assert np.all(known.success <= (c.marked > 0))  # Grover can only solve marked targets
    assert np.all(c.summary("closed form").work == 0) and c.summary("closed form").success.all()
    assert [m.method for m in c.methods] == list(methods.METHODS[:-1])  # one arm: no per-arm
    assert [m.key for m in c.methods][:3] == ["closed", "convex", "bfgs"]
    case = cases.two_dof()  # targets are reachable, the copy costs position alone
    targets = methods.random_reachable_targets(case, 8, seed=4)
    moved = methods.with_targets(case, targets[0])
    assert isinstance(moved.cost.terms[0], PositionTerm) and len(moved.cost.terms) == 1
    np.testing.assert_array_equal(moved.cost.terms[0].targets, targets[0])
    z = box(case).sample(np.random.default_rng(1), 3)
    np.testing.assert_allclose(moved.cost(z), moved.position_cost(z))
    for t in targets:  # reachable: the closed form solves each
        assert classical.closed_form(methods.with_targets(case, t)).error < 1e-9


def test_large_grids_use_the_count_and_the_measured_rate_for_the_sweep():
    case = cases.dual_arm(5)  # 2**20 points: above SWEEP_MAX_STATES
    c = cmp.compare(case, n_targets=3, seed=1, methods=("exhaustive grid search",))
    s = c.summary("exhaustive grid search")
    assert c.sweep_rate > 0
    np.testing.assert_allclose(s.wall_times, case.grid.size / c.sweep_rate)


def test_separable_split_pairs_are_joint_solutions_and_counts_match_brute_force():
    case = cases.dual_arm(5, tolerance=0.08)  # 2**20 states, 16 marked
    s = cmp.separable_search(case, seed=3)
    diag = case.cost.diagonal()
    marked = np.flatnonzero(diag <= case.epsilon)
    assert s.joint_marked == marked.size > 0
    assert s.feasible_marked == int(case.verify(case.grid.decode(marked)).feasible.sum())
    e = [separable._arm_errors(case, i) for i in (0, 1)]
    a, b = s.split
    assert a.threshold + b.threshold == pytest.approx(case.epsilon)
    assert [a.marked, b.marked] == [int(np.sum(x <= t.threshold)) for x, t in zip(e, s.split)]
    # every split pair meets the pair condition, so it is one of the joint solutions
    pairs = (e[0][:, None] + e[1][None, :]) <= case.epsilon * (1 + 1e-12)
    both = np.outer(e[0] <= a.threshold, e[1] <= b.threshold)
    assert np.all(pairs[both]) and 0 < both.sum() == s.split_pairs <= s.joint_marked
    assert s.error <= case.tolerance
    case = cases.dual_arm(6)  # the chosen split is the cheapest threshold
    grids = [separable._arm_grid(case, i) for i in (0, 1)]
    e = [separable._arm_errors(case, i) for i in (0, 1)]
    a, b = separable._best_split(grids, e, case.epsilon, 0.99)
    best = math.inf
    for t in np.sort(e[0])[np.sort(e[0]) <= case.epsilon]:  # brute force over thresholds
        ma, mb = int(np.sum(e[0] <= t)), int(np.sum(e[1] <= case.epsilon - t))
        if mb:
            q = cmp.queries_per_solve(grids[0].size, ma, 0.99**0.5)[2]
            best = min(best, q + cmp.queries_per_solve(grids[1].size, mb, 0.99**0.5)[2])
    assert a.queries + b.queries == best


def test_per_arm_search_succeeds_exactly_when_the_joint_search_can():
    c = cmp.compare(cases.dual_arm(6), n_targets=8, seed=5, methods=methods.QUANTUM)
    per_arm, joint = c.summary("Grover per arm (m known)"), c.summary("Grover (m known)")
    np.testing.assert_array_equal(per_arm.success, c.marked > 0)
    assert np.all(per_arm.work[per_arm.success] < joint.work[per_arm.success])
    assert np.all(per_arm.errors[per_arm.success] <= c.tolerance)


def test_contact_aware_arm_oracles_return_grasps_that_pass_the_check():
    s = cmp.separable_search(cases.dual_arm(6), contact=True, descents=True, seed=2)
    assert s.feasible and s.split_pairs <= s.feasible_marked
    assert s.split_queries < s.feasible_queries / 10
    # the two per-arm descents find the joint grid minimum of the contact-aware cost
    e = [separable._arm_errors(cases.dual_arm(6), i, contact=True) for i in (0, 1)]
    assert [d.result.best.cost for d in s.descents] == pytest.approx([e[0].min(), e[1].min()])


def test_scaling_targets_sit_at_the_stated_fraction_and_counts_are_exact():
    s = cmp.chain_scaling((2, 3), (0.4, 0.8), qubits_per_joint=3, classical_runs=2)
    for p in s.points:
        target = p.fraction * np.array([np.cos(0.5), np.sin(0.5)])
        chain = cases.planar_chain(p.links, 3, target=target, tolerance=s.tolerance)
        assert np.hypot(*chain.targets[0]) == pytest.approx(p.fraction)
        assert p.marked == int(np.sum(chain.cost.diagonal() <= chain.epsilon))
    assert len(s.at(0.4)) == 2


def test_tolerance_sweep_marks_more_as_the_tolerance_grows():
    s = cmp.search_spread(cases.dual_arm(9), tolerances=(2e-3, 4e-3, 5e-3), shots=16, seed=0)
    m = np.array([x.marked for x in s.stats])
    assert np.all(np.diff(m) >= 0) and all(x.feasible <= x.marked for x in s.stats)
    for st in s.stats:
        assert not st.verified_shots or st.best_error <= st.tolerance
    # random grasp instances move the object
    spread = cmp.search_spread(cases.dual_arm(4), instances=5, instance_seed=3, shots=8, seed=0)
    centres = np.array([c.grasp_object[0] for c in spread.instances])
    assert len(np.unique(centres[:, 0])) == 5
    assert spread.num_qubits == 16 and len(spread.rows()) == 5
    assert set(spread.summary("marked")) == {"median", "p10", "p90", "min", "max"}


def test_wilson_interval_matches_scipy():
    for k, n in ((0, 10), (37, 100), (3999, 4000)):
        lo, hi = device._wilson_interval(k, n)
        ci = stats.binomtest(k, n).proportion_ci(method="wilson")
        assert (lo, hi) == pytest.approx((ci.low, ci.high), abs=1e-12)
    # the emulated spread reuses a known run, its interval brackets the raw rate
    manila = hardware.emulated_device("ibm_manila")
    (first,) = cmp.emulated_spread([manila], [3], shots=100)
    runs = cmp.emulated_spread([manila], [3, 4], shots=100, known=[first])
    assert runs[0] is first and runs[1].seed == 4
    assert runs[1].raw_interval[0] <= runs[1].raw <= runs[1].raw_interval[1]


@pytest.mark.parametrize(
    "call, error, name",
    [
        (lambda: cmp.queries_per_solve(16, 17), ValueError, "num_marked"),
        (lambda: cmp.queries_per_solve(16, 1, 1.0), ValueError, "probability"),
        (lambda: cmp.compare("one_dof"), TypeError, "case"),
        (lambda: cmp.compare(cases.one_dof(3), n_targets=2.5), TypeError, "n_targets"),
        (lambda: cmp.compare(cases.one_dof(3), methods=("annealing",)), ValueError, "methods"),
        (lambda: cmp.separable_search(cases.one_dof(3)), ValueError, "case"),
        (lambda: cmp.separable_search(cases.two_dof(3), contact=True), ValueError, "case"),
        (lambda: cmp.chain_scaling((1,)), ValueError, "links"),
        (lambda: cmp.chain_scaling((2,), (1.0,)), ValueError, "fractions"),
        (lambda: cmp.search_spread(cases.one_dof(3), instances=0), ValueError, "instances"),
        (lambda: cmp.search_spread(cases.one_dof(3), tolerances=(0.0,)), ValueError, "tol"),
        (lambda: cmp.emulated_spread([], [1]), ValueError, "devices"),
        (lambda: cmp.emulated_spread(["manila"]), TypeError, "devices"),
        (lambda: cmp.minimal_iteration(1, None), ValueError, "num_qubits"),
    ],
)
def test_bad_inputs_are_refused_with_the_parameter_named(call, error, name):
    with pytest.raises(error, match=name):
        call()


def test_minimal_iteration_is_cached_for_an_emulation_never_for_hardware(tmp_path, monkeypatch):
    monkeypatch.setenv("QKINLIB_CACHE_DIR", str(tmp_path))
    manila = hardware.emulated_device("fake_manila")
    fresh = device.minimal_iteration(4, manila, seed=3, cache=False)
    assert not list(tmp_path.iterdir())
    first = device.minimal_iteration(4, manila, seed=3)
    entries = list(tmp_path.iterdir())
    assert len(entries) == 1
    again = device.minimal_iteration(4, manila, seed=3)
    assert first == fresh == again  # every count, depth and success estimate
    assert again.circuit.num_qubits == fresh.circuit.num_qubits
    assert again.circuit.count_ops() == fresh.circuit.count_ops()
    assert device.minimal_iteration(4, manila, seed=4) is not None
    assert len(list(tmp_path.iterdir())) == 2  # another seed, another entry
    real = replace(manila, is_hardware=True)  # a backend whose calibration moves
    device.minimal_iteration(4, real, seed=5)
    assert len(list(tmp_path.iterdir())) == 2
