"""Classical baselines, every answer checked through kinematics.planar_fk.

Answers are not checked through the method's own cost.
"""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import approx_fprime

from qkinlib import cases
from qkinlib import classical as C
from qkinlib.classical import local
from qkinlib.classical.box import _Tracker, box
from qkinlib.comparison.methods import with_targets
from qkinlib.cost import Cost, PositionTerm, Term
from qkinlib.kinematics import planar_fk

PAPER_CASES = {"one_dof": cases.one_dof, "two_dof": cases.two_dof, "dual_arm": cases.dual_arm}
SEARCHES = {
    "bfgs": lambda case: C.bfgs(case, seed=1),
    "nelder-mead": lambda case: C.nelder_mead(case, seed=1),
    "pso": lambda case: C.pso(case, seed=1),
    "closed-form": lambda case: C.closed_form(case),
    "convex-relaxation": lambda case: C.convex_relaxation(case, refine=20),
}


def independent_error(case, values):
    """Position error (m) of one configuration, its tips straight from planar_fk."""

    def v(names):
        return np.array([values[case.grid.column(x)] if isinstance(x, str) else x for x in names])

    tips = [planar_fk(v(arm.angles), v(arm.lengths), base=arm.base) for arm in case.arms]
    return float(np.sqrt(np.sum((np.array(tips) - case.targets) ** 2)))


class Counter:
    """Wraps the position cost and counts the configurations it is asked about."""

    def __init__(self, case):
        self.case, self.rows, self.calls = case, 0, 0

    def __call__(self, values):
        self.rows += len(values)
        self.calls += 1
        return self.case.position_cost(values)


@pytest.mark.parametrize("case_name", PAPER_CASES)
@pytest.mark.parametrize("method", SEARCHES)
def test_each_method_reaches_the_target(method, case_name):
    case = PAPER_CASES[case_name]()
    r = SEARCHES[method](case)
    err = independent_error(case, r.values)
    assert err <= case.tolerance
    assert r.success and r.workspace_distance == 0.0
    assert r.error == pytest.approx(err, abs=1e-12)
    assert r.values.shape == (len(case.grid.axes),) and r.axes == case.grid.names
    for a, v in zip(case.grid.axes, r.values):  # inside the grid's box, angles wrapped
        assert a.low <= v <= a.high and (not a.periodic or v < a.high)
    assert r.wall_time >= 0.0 and r.feasible == bool(case.verify(r.values[None]).feasible[0])


@pytest.mark.parametrize(
    "case",
    [cases.one_dof(), cases.two_dof(target=(0.3, -1.1)), cases.dual_arm(), cases.planar_chain(4)],
    ids=lambda c: c.name,
)
def test_analytic_gradient_matches_finite_differences(case):
    points = box(case).sample(np.random.default_rng(3), 5)
    grad = local._analytic_gradient(case, local._position_terms(case), points)
    for z, g in zip(points, grad):
        fd = approx_fprime(z, lambda x: case.position_cost(x[None])[0], 1e-7)
        np.testing.assert_allclose(g, fd, atol=2e-5)


def test_central_gradient_is_one_sided_at_a_length_bound():
    case = cases.two_dof()
    space = box(case)
    tracker = _Tracker(case.position_cost, space, None)
    for z in ([0.4, 1.0, 2.0, 0.1], [5.0, 0.2, 0.1, 2.0]):  # lengths on their bounds
        z = np.array(z)
        g = local._central_gradient(tracker, space, z)
        exact = local._analytic_gradient(case, local._position_terms(case), z[None])[0]
        np.testing.assert_allclose(g, exact, atol=1e-5)
    assert tracker.evaluations == 2 * 2 * 4


def test_exhaustive_minimum_is_argmin_of_the_cost_diagonal():
    for case in (cases.two_dof(3), cases.dual_arm(3), cases.one_dof(5)):
        diag = case.cost.diagonal()
        r = C.exhaustive(case, chunk_size=333)  # chunks that do not divide M
        assert r.grid_index == int(np.argmin(diag))
        np.testing.assert_array_equal(r.values, case.grid.decode(np.argmin(diag)))
        assert r.marked == int(np.count_nonzero(diag <= case.epsilon))
        assert r.evaluations == case.grid.size
        assert r.success == (diag.min() <= case.epsilon)
    r = C.exhaustive(case := cases.two_dof(3), tolerance=0.2)  # its own tolerance
    assert r.marked == int(np.count_nonzero(case.cost.diagonal() <= 0.2**2)) > 0 and r.success
    # ties broken like argmin, a cost equal to epsilon marked
    diag = case.cost.diagonal()

    def plateau(values):  # many exact ties, all exactly at the threshold
        return np.where(case.position_cost(values) <= 0.1, case.epsilon, 1.0)

    r = C.exhaustive(case, objective=plateau, chunk_size=100)
    assert r.grid_index == int(np.argmax(diag <= 0.1))  # the first tied point
    assert r.marked == int(np.count_nonzero(diag <= 0.1)) > 1


def test_exhaustive_refuses_grids_beyond_the_time_budget(monkeypatch):
    with pytest.raises(ValueError, match=r"2\*\*36"):
        C.exhaustive(cases.two_dof(9))
    case = cases.two_dof(3)
    monkeypatch.setenv("QKINLIB_TIME_BUDGET", "1e-5")
    with pytest.raises(ValueError, match="exhaustive"):
        C.exhaustive(case)
    monkeypatch.delenv("QKINLIB_TIME_BUDGET")
    assert C.exhaustive(case).evaluations == case.grid.size
    est = C.exhaustive_estimate(case, sample=512)
    assert est.evaluations == case.grid.size
    assert est.seconds == pytest.approx(est.evaluations / est.rate)


def test_evaluation_counts_match_an_external_counter(monkeypatch):
    case = cases.two_dof()
    gradient_calls = []
    real_gradient = local._analytic_gradient

    def counted_gradient(c, terms, values):
        gradient_calls.append(len(values))
        return real_gradient(c, terms, values)

    monkeypatch.setattr(local, "_analytic_gradient", counted_gradient)

    def own_cost(f):  # the case with the counter as its position term: analytic gradient
        term = PositionTerm("position", 1.0, f, targets=case.targets)
        return dataclasses.replace(case, cost=Cost(case.grid, (term,)))

    runs = {
        "bfgs analytic": lambda f: C.bfgs(own_cost(f), n_starts=3, stop="never"),
        "bfgs central": lambda f: C.bfgs(case, objective=f, n_starts=2, stop="never"),
        "nelder-mead": lambda f: C.nelder_mead(case, objective=f, n_starts=3, stop="never"),
        "pso": lambda f: C.pso(case, objective=f, swarm_size=7, max_iterations=11, stop="never"),
        "pso early stop": lambda f: C.pso(case, objective=f, seed=5),
        "exhaustive": lambda f: C.exhaustive(cases.one_dof(4), objective=Counter(cases.one_dof(4))),
    }
    for name, run in runs.items():
        gradient_calls.clear()
        counter = Counter(case)
        r = run(counter)
        expected = counter.rows if name != "exhaustive" else cases.one_dof(4).grid.size
        assert r.evaluations == expected, name
        if name == "bfgs analytic":
            assert r.gradient_evaluations == len(gradient_calls) > 0
            assert counter.rows == counter.calls  # the analytic gradient costs no cost evaluations
        if name == "bfgs central":
            assert not gradient_calls and counter.rows > counter.calls  # 2d-point batches
        if name == "pso":
            assert r.evaluations == 7 * (11 + 1) and len(r.history) == 12
        if r.history is not None:
            assert r.history.evaluations[-1] == r.evaluations
            assert np.all(np.diff(r.history.cost) <= 0)
            assert np.all(np.diff(r.history.evaluations) > 0)
            assert r.history.cost[-1] == pytest.approx(r.error**2, rel=1e-6, abs=1e-20)


def test_bounds_are_respected():
    case = cases.two_dof()
    narrow = {"l1": (0.5, 0.6), "l2": (1.0, 1.2)}
    for m in (C.bfgs, C.nelder_mead, C.pso, C.closed_form, C.convex_relaxation):
        r = m(case, bounds=narrow, **({"refine": 20} if m is C.convex_relaxation else {}))
        for name, (lo, hi) in narrow.items():
            assert lo <= r.value(name) <= hi, r.method
        assert r.success, r.method


def test_pso_is_reproducible_wraps_angles_and_clips_lengths():
    case = cases.dual_arm()
    a, b = (C.pso(case, seed=11, max_iterations=20, stop="never") for _ in range(2))
    c = C.pso(case, seed=12, max_iterations=20, stop="never")
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.history.cost, b.history.cost)
    assert not np.allclose(a.values, c.values)
    assert not np.array_equal(a.history.cost, c.history.cost)
    case = cases.two_dof()  # angles wrapped, lengths clipped
    r = C.pso(case, max_iterations=30, stop="never", velocity_clamp=1.0)
    space = box(case)
    assert np.all(r.history.values >= space.low) and np.all(r.history.values <= space.high)
    assert np.all(r.history.values[:, :2] < 2 * np.pi)


def test_closed_form_reproduces_the_target_both_elbows():
    for case in (cases.one_dof(), cases.two_dof(), cases.dual_arm(), cases.planar_chain(2)):
        down, up = C.closed_form(case, elbow="down"), C.closed_form(case, elbow="up")
        for r in (down, up):
            assert independent_error(case, r.values) < 1e-12 and r.evaluations == 0
        if len(case.arms[0].angles) == 2:
            assert not np.allclose(down.values, up.values)  # two distinct branches
    case = cases.two_dof()
    chosen = np.hypot(*case.targets[0]) / np.sqrt(2)
    r = C.closed_form(case)
    assert r.value("l1") == pytest.approx(chosen) and r.value("l2") == pytest.approx(chosen)
    r = C.closed_form(case, lengths={"l1": 1.3, "l2": 0.7})
    assert (r.value("l1"), r.value("l2")) == (1.3, 0.7)
    assert independent_error(case, r.values) < 1e-12


def test_convex_relaxation_is_exact_at_full_reach_and_bounded_inside():
    for angle in (0.3, 2.0, -2.5):
        direction = np.array([np.cos(angle), np.sin(angle)])
        for case in (cases.planar_chain(3, target=direction), cases.two_dof(target=4 * direction)):
            r = C.convex_relaxation(case)
            assert r.relaxation_gap < 1e-6
            assert independent_error(case, r.values) < 1e-6
    # inside the workspace the error is bounded by the gap, and refinement closes it
    for target in ((0.3, 0.4), (0.05, 0.0), (-0.2, 0.6)):
        case = cases.planar_chain(3, target=target)
        r = C.convex_relaxation(case)
        assert r.relaxation_gap > 0.01  # not exact here: links come out short ...
        assert independent_error(case, r.values) <= 3 * r.relaxation_gap + 1e-6  # ... bounded
        refined = C.convex_relaxation(case, refine=20)
        assert refined.relaxation_gap < 1e-6 and independent_error(case, refined.values) < 1e-6


def test_unreachable_targets_give_the_closest_point_in_the_reach_annulus():
    case = cases.one_dof(4, target=(3.0, 0.0))  # reach is l1 <= 2 m
    results = [C.nelder_mead(case, n_starts=3), C.pso(case, max_iterations=50)]
    results += [m(case) for m in (C.bfgs, C.closed_form, C.convex_relaxation, C.exhaustive)]
    for r in results:
        assert not r.success, r.method
        assert r.workspace_distance == pytest.approx(1.0)
        assert independent_error(case, r.values) >= 1.0 - 1e-9
    for r in results[:5]:  # the continuous methods find the closest point itself
        assert r.error == pytest.approx(1.0, abs=1e-3), r.method
    # inside the inner hole of a 2R arm with links 0.5 and 0.4 m (reach 0.1 .. 0.9 m)
    base = cases.dual_arm()
    case = with_targets(base, [[-0.6 + 0.02, 0.0], base.targets[1]])
    for r in (C.closed_form(case), C.bfgs(case), C.convex_relaxation(case, refine=20)):
        assert not r.success and r.workspace_distance == pytest.approx(0.08)
        assert r.error >= 0.08 - 1e-9
        if r.method != "convex-relaxation":  # a relaxed workspace is a disc, without the hole
            assert r.error == pytest.approx(0.08, abs=1e-3), r.method
    case = cases.dual_arm()  # the reach annulus contains sampled tips, and is tight
    tips_ = case.end_effectors(box(case).sample(np.random.default_rng(0), 20000))
    r = np.linalg.norm(tips_ - np.array([arm.base for arm in case.arms]), axis=-1)
    assert r.min() >= 0.1 - 1e-12 and r.max() <= 0.9 + 1e-12
    assert r.min() < 0.11 and r.max() > 0.89


def test_baselines_minimise_the_case_own_weighted_cost_by_default():
    base = cases.two_dof(3)
    heading = Term("heading", 1.0, lambda v: (v[:, 0] + v[:, 1] - 1.0) ** 2)  # rad^2
    case = dataclasses.replace(base, cost=Cost(base.grid, (*base.cost.terms, heading)))
    runs = {C.bfgs: dict(n_starts=3), C.pso: dict(max_iterations=300)}
    for method, options in runs.items():
        own = method(case, seed=0, stop="never", **options)
        position = method(case, seed=0, stop="never", objective=base.position_cost, **options)
        heading_error = [abs(r.values[0] + r.values[1] - 1.0) for r in (own, position)]
        assert heading_error[0] < 1e-3 < heading_error[1], method
        assert own.error < 1e-3  # a reachable target: both terms reach zero together
    assert local._position_terms(case) is None  # so bfgs used central differences
    with pytest.raises(ValueError, match="analytic"):
        C.bfgs(case, gradient="analytic")
    sweep = C.exhaustive(case)
    assert sweep.grid_index == int(np.argmin(case.cost.diagonal()))


def test_the_default_stop_rule_returns_the_first_point_inside_the_tolerance():
    case = cases.two_dof()
    for method in (C.bfgs, C.nelder_mead):  # "evaluation": just inside, not converged
        first, converged = method(case, seed=0), method(case, seed=0, stop="never")
        assert 0.01 * case.tolerance < first.error <= case.tolerance
        assert converged.error < 1e-9 and converged.evaluations > first.evaluations
    case = cases.dual_arm()
    never = C.nelder_mead(case, n_starts=4, stop="never", seed=2)
    assert never.starts == 4 and set(never.history.start) == {0, 1, 2, 3}
    first = C.nelder_mead(case, n_starts=4, stop="start", seed=2)
    assert first.starts == 1 and first.evaluations < never.evaluations
    early = C.nelder_mead(case, n_starts=4, seed=2)
    assert early.evaluations <= first.evaluations and early.error <= case.tolerance
    warm = C.bfgs(case, x0=C.closed_form(case).values, n_starts=5)
    assert warm.starts == 1 and warm.evaluations == 1


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda c: C.bfgs(c, tolerance=-1.0), "tolerance"),
        (lambda c: C.bfgs(c, n_starts=0), "n_starts"),
        (lambda c: C.bfgs(c, stop="soon"), "stop"),
        (lambda c: C.bfgs(c, gradient="exact"), "gradient"),
        (lambda c: C.bfgs(c, x0=[0.1, 0.2]), "x0"),
        (lambda c: C.bfgs(c, x0=[0.0, 0.0, 5.0, 1.0]), r"x0\[2\] \(l1\)"),
        (lambda c: C.bfgs(c, bounds={"l1": (1.0, 0.5)}), r"bounds\['l1'\]"),
        (lambda c: C.nelder_mead(c, bounds={"l1": (0.0, 0.5)}), r"bounds\['l1'\].*0.1"),
        (lambda c: C.pso(c, bounds={"l9": (0.2, 0.5)}), "bounds.*l1"),
        (lambda c: C.pso(c, bounds={"l1": 0.5}), "pair"),
        (lambda c: C.pso(c, inertia=1.2), "inertia"),
        (lambda c: C.pso(c, stop="start"), "stop"),
        (lambda c: C.closed_form(c, elbow="left"), "elbow"),
        (lambda c: C.closed_form(c, lengths={"l1": 3.0}), r"lengths\['l1'\]"),
        (lambda c: C.closed_form(c, lengths={"theta1": 1.0}), "lengths"),
        (lambda c: C.closed_form(cases.planar_chain(3)), "1 or 2 joints"),
        (lambda c: C.bfgs(c, objective=lambda v: np.zeros(3), n_starts=1), "objective must return"),
        (lambda c: C.exhaustive(c, objective=lambda v: np.full(len(v), np.nan)), "objective"),
    ],
)
def test_bad_input_names_the_parameter(call, match):
    # a wrong type is a TypeError, a wrong value a ValueError; both name the parameter
    with pytest.raises((TypeError, ValueError), match=match):
        call(cases.two_dof(3))
