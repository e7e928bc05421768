"""Exact counts (arcs, band, pairs, sweep) against brute force; quantum counting against QPE."""

import dataclasses
import math

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from qkinlib import budget, cases, search
from qkinlib.cost import Cost, PositionTerm, Term
from qkinlib.kinematics import two_link_ik
from qkinlib.search import marked_set
from qkinlib.search.counting import ArcCounter, amplitude_estimation_circuit, qpe_distribution

SMALL_CASES = [cases.two_dof(3), cases.two_dof(4), cases.two_dof(4, target=(0.3, -0.2))]
SMALL_CASES += [cases.dual_arm(3), cases.dual_arm(4), cases.one_dof(6), cases.one_dof(9)]
SMALL_CASES += [cases.planar_chain(3, 4)]


def _bases(band):
    return np.concatenate([band.candidates(b)[0] for b in range(band.num_blocks)])


def arc_slice_counts(case, eps, slices):
    ctx = ArcCounter.build(case, eps)
    k0 = ctx.slice_base(np.asarray(slices, dtype=np.int64))
    block = ctx.count(k0)
    counts = dict(zip(block.k0.tolist(), block.slice_counts.tolist()))
    return np.array([counts.get(k, 0) for k in k0.tolist()], dtype=np.int64)


@pytest.mark.parametrize("case", SMALL_CASES, ids=lambda c: f"{c.name}-{c.num_qubits}q")
def test_closed_form_marked_states_equal_brute_force(case):
    diagonal = case.cost.diagonal()
    rng = np.random.default_rng(7)
    ties = np.sort(diagonal)[[0, 1, 5, 50]]  # thresholds on grid costs
    for eps in [0.005**2, 1e-3, 0.05, 1.0, *rng.choice(diagonal, 12), *ties]:
        found = marked_set(case, eps)
        assert found.method in ("arc", "pairs")
        np.testing.assert_array_equal(found.indices(), np.flatnonzero(diagonal <= eps))


def test_count_equals_a_full_sweep_at_six_qubits_per_parameter():
    case = cases.two_dof(6)  # 2**24 configurations, 2**18 slices
    diagonal = np.concatenate([c for _, c in case.cost.chunks(1 << 22)])
    ties = np.sort(diagonal)[[0, 3, 1000, 100_000]]
    for eps in (case.epsilon, 1e-3, 0.05, *ties, *np.random.default_rng(3).choice(diagonal, 2)):
        found = marked_set(case, eps)
        assert found.method == "arc"
        np.testing.assert_array_equal(found.indices(), np.flatnonzero(diagonal <= eps))


def test_sweep_vector_and_term_structure_agree_with_brute_force():
    case = cases.two_dof(3)
    diagonal = case.cost.diagonal()
    for eps in (1e-3, 0.3):
        truth = np.flatnonzero(diagonal <= eps)
        swept = marked_set(case, eps, structured=False, chunk_size=300)  # 14 uneven blocks
        assert swept.method == "sweep"
        np.testing.assert_array_equal(swept.indices(), truth)
        np.testing.assert_array_equal(marked_set(diagonal, eps).indices(), truth)
    case = cases.two_dof(3)
    term = case.cost.terms[0]
    # A plain Term named "position" with its own function: swept, never counted as arcs.
    user = Term("position", 1.0, lambda v: (v[..., 0] - 1.0) ** 2 + v[..., 2] * 0.01)
    plain = dataclasses.replace(case, cost=Cost(case.grid, (user,)))
    truth = np.flatnonzero(plain.cost.diagonal() <= 0.05)
    found = marked_set(plain, 0.05)
    assert found.method == "sweep" and truth.size > 0
    np.testing.assert_array_equal(found.indices(), truth)
    # A PositionTerm whose targets differ from case.targets: counted with the term's.
    moved = PositionTerm("reach", 1.0, term.function, targets=term.targets)
    other = dataclasses.replace(
        case, targets=np.array([[0.1, -0.3]]), cost=Cost(case.grid, (moved,))
    )
    found = marked_set(other, 0.01)
    assert found.method == "arc"
    np.testing.assert_array_equal(found.indices(), np.flatnonzero(case.cost.diagonal() <= 0.01))


def test_arc_counts_on_random_and_near_solution_slices_of_the_36_qubit_grid():
    case = cases.two_dof(9)
    rng = np.random.default_rng(11)
    t2, l1, l2 = (case.grid.axis(n) for n in ("theta2", "l1", "l2"))
    slices = list(rng.integers(0, 1 << 27, 150))
    while len(slices) < 400:  # slices through exact IK solutions and next to them
        k1, k2 = rng.integers(0, 512, 2)
        ik = two_link_ik(case.targets[0], l1.value(k1), l2.value(k2))
        for sol in ik.solutions if ik.reachable else ():
            for dk in (-1, 0, 1):
                slices.append((int(t2.index(sol[1])) + dk) % 512 | int(k1) << 9 | int(k2) << 18)
    slices = np.array(slices, dtype=np.int64)
    flat = np.arange(512, dtype=np.int64)[None, :] | (slices[:, None] << 9)
    for eps in (case.epsilon, 1e-3, 0.05):
        brute = np.sum(case.cost.at(flat.ravel()).reshape(flat.shape) <= eps, axis=1)
        np.testing.assert_array_equal(arc_slice_counts(case, eps, slices), brute)
        assert eps != case.epsilon or brute.sum() > 50


TARGETS = [(1.2, 0.8), (0.3, -0.2), (0.001, 0.0), (3.9, 0.3), (0.0, 4.5)]  # near the base, far


@pytest.mark.parametrize("target", TARGETS, ids=str)
def test_band_holds_every_slice_with_a_marked_state(target):
    case = cases.two_dof(4, target=target)
    diagonal = case.cost.diagonal()
    slices = np.arange(ArcCounter.build(case, case.epsilon).num_slices, dtype=np.int64)
    for eps in (case.epsilon, 1e-3, 0.02, 0.3, float(np.sort(diagonal)[7])):
        ctx = ArcCounter.build(case, eps)
        cand = _bases(ctx.band())
        assert np.unique(cand).size == cand.size  # no slice counted twice
        counts = arc_slice_counts(case, eps, slices)
        assert set(ctx.slice_base(slices[counts > 0])) <= set(cand)
        np.testing.assert_array_equal(
            marked_set(case, eps).indices(), np.flatnonzero(diagonal <= eps)
        )


def test_band_at_paper_scale_drops_no_marked_slice_and_stays_in_bounded_blocks():
    case = cases.two_dof(9)
    prefixes = np.random.default_rng(8).integers(0, 1 << 18, 200)  # theta2 | l1 << 9
    slices = (prefixes[:, None] | (np.arange(512)[None, :] << 18)).ravel()
    for eps in (case.epsilon, 1e-3):
        ctx = ArcCounter.build(case, eps)
        cand = set(_bases(ctx.band()))
        counts = arc_slice_counts(case, eps, slices)
        outside = np.array([k not in cand for k in ctx.slice_base(slices)])
        assert counts[outside].sum() == 0 and outside.mean() > 0.9
    assert counts.sum() > 0
    b = ArcCounter.build(case, 0.05).band()  # about a tenth of all slices
    assert b.num_candidates > 10 * (1 << 18) and b.num_blocks >= b.num_candidates // (1 << 18)
    sizes = [b.candidates(i)[0].size for i in (0, b.num_blocks // 2, b.num_blocks - 1)]
    assert max(sizes) <= (1 << 18) + 2 * 512


def test_band_blocks_cover_the_band_once_and_chains_without_a_length_count_every_slice():
    case = cases.two_dof(5)
    ctx = ArcCounter.build(case, 0.05)
    whole, small = ctx.band(1 << 30), ctx.band(40)
    assert whole.num_blocks == 1 and small.num_blocks > 20
    sizes = [small.candidates(b)[0].size for b in range(small.num_blocks)]
    assert max(sizes) <= 40 + 2 * 32  # a block may end inside one prefix's two runs
    np.testing.assert_array_equal(_bases(small), _bases(whole))
    truth = np.flatnonzero(case.cost.diagonal() <= 0.05)
    blocks = [ctx.count(*small.candidates(b)) for b in range(small.num_blocks)]
    found = np.sort(np.concatenate([b.select(np.arange(b.count)) for b in blocks]))
    np.testing.assert_array_equal(found, truth)
    chain = cases.planar_chain(3, 4)
    eps = chain.epsilon
    assert ArcCounter.build(chain, eps).band() is None
    truth = np.flatnonzero(chain.cost.diagonal() <= eps)
    np.testing.assert_array_equal(marked_set(chain, eps).indices(), truth)


def test_the_banded_count_is_priced_by_the_slices_it_visits(monkeypatch):
    estimates = []
    monkeypatch.setattr(budget, "require_time", lambda s, *a, **k: estimates.append(s))
    case = cases.two_dof(9)
    seconds = budget.best_of(lambda: marked_set(case, case.epsilon), repeat=1)
    assert seconds / 5 < estimates[0] < 5 * seconds  # measured: within 3x on this machine
    with pytest.raises(ValueError, match=r"slices .* would take about"):
        monkeypatch.undo()
        monkeypatch.setenv(budget.TIME_BUDGET_ENV, "1e-3")
        marked_set(case, case.epsilon)


def test_qpe_distribution_matches_the_circuit_and_bhmt_bound_holds_w_p_8_over_pi_squared():
    mask = np.isin(np.arange(16), [2, 9, 14])
    for t in (3, 5):
        qc = amplitude_estimation_circuit(mask, t)
        probs = Statevector(qc).probabilities(list(range(t))[::-1])
        np.testing.assert_allclose(probs, qpe_distribution(3 / 16, t), atol=1e-9)
    # BHMT's bound holds with probability at least 8 / pi^2
    for a in (1 / 4096, 0.003, 0.05, 0.3, 0.5, 0.9):
        for t in (4, 6, 9):
            p = qpe_distribution(a, t)
            estimates = np.sin(np.pi * np.arange(1 << t) / (1 << t)) ** 2
            assert p[np.abs(estimates - a) <= search.amplitude_error_bound(a, t)].sum() >= 0.81


def test_estimate_count_within_its_error_bound_and_bad_arguments():
    case = cases.two_dof(4)
    m = int(np.sum(case.cost.diagonal() <= 0.01))
    runs = [search.estimate_count(case, 0.01, evaluation_qubits=9, seed=s) for s in range(300)]
    assert all(r.marked_count == m for r in runs) and runs[0].oracle_queries == 2**9 - 1
    assert np.mean([r.within_bound for r in runs]) >= 8 / math.pi**2 - 4 * math.sqrt(0.2 / 300)
    good = [r for r in runs if r.within_bound]
    assert all(abs(r.count_estimate - m) <= r.count_error_bound + 1e-9 for r in good)
    for kw, match in ((dict(evaluation_qubits=0, epsilon=0.5), "evaluation_qubits"), ({}, "eps")):
        with pytest.raises(ValueError, match=match):
            search.estimate_count(np.linspace(0, 1, 16), **kw)
