"""Resource rows recomputed from the circuits' own counts; estimates; the verdict."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.quantum_info import Operator

from qkinlib import cases, surrogate
from qkinlib.coherent import (
    GateCounts,
    compile_case,
    crossover,
    fault_tolerant_estimate,
    oracle_costs,
    precision_plan,
    readout_oracle,
    resources,
    summarize,
    tolerable_failure,
)
from qkinlib.coherent.costs import (
    SolutionTime,
    _arithmetic_counts,
    _count,
    _diagonal,
    _diagonals,
    _majority,
    _qml_counts,
    _table_counts,
)
from qkinlib.coherent.readout import _mcz


def _table_oracle(marked) -> QuantumCircuit:
    """The priced table lookup built: unary iteration, address 0..n-1, then n-1 ancillas."""
    n = int(np.log2(len(marked)))
    qc = QuantumCircuit(2 * n - 1)

    def visit(level, control, prefix):  # address bits from the most significant
        if level == n:
            if marked[prefix]:
                qc.z(control)
            return
        b, a = n - 1 - level, n + level - 1
        if control is None:  # the root: the address bit itself is the control
            qc.x(b), visit(1, b, prefix), qc.x(b), visit(1, b, prefix | 1 << b)
            return
        qc.x(b), qc.ccx(control, b, a), qc.x(b), visit(level + 1, a, prefix)
        qc.cx(control, a), visit(level + 1, a, prefix | 1 << b), qc.ccx(control, b, a)

    visit(0, None, 0)
    return qc


def _same_counts(formula: GateCounts, whole: GateCounts) -> None:
    for field in ("toffoli", "t", "rotations", "clifford"):
        assert getattr(formula, field) == getattr(whole, field), field
    assert formula.depth >= whole.depth and formula.rotation_depth >= whole.rotation_depth
    assert formula.qubits == whole.qubits


@pytest.mark.parametrize("t", [1, 3])
def test_qml_formula_equals_the_count_of_the_whole_oracle(t):
    case = cases.one_dof(2, tolerance=0.3)
    model, params = surrogate.load_pretrained(case)
    whole = _count(readout_oracle(case, model, params, t).circuit(ancilla=True))
    _same_counts(_qml_counts(case, model, params, t), whole)


def test_counting_refuses_ancilla_free_multi_controlled_gates():
    qc = QuantumCircuit(5)
    qc.mcx([0, 1, 2, 3], 4)
    with pytest.raises(ValueError, match="multi-controlled"):
        _count(qc)
    ok = QuantumCircuit(6)
    _mcz(ok, range(5), 5)
    assert _count(ok).rotations == 0 and _count(ok).t > 0


def test_wide_diagonals_follow_the_recurrence_of_the_counted_ones():
    for w in range(5, 11):
        prev, got = _diagonal(w - 1), _diagonal(w)
        assert got.rotations == 2**w - 1 and got.clifford == 2**w - 2
        assert got.depth == 2 * prev.depth + 2 * (w - 3)
        assert got.rotation_depth == 2 * prev.rotation_depth + w - 3
    assert _diagonal(12).rotations == 2**12 - 1


@pytest.mark.parametrize("n", [2, 3, 5])
def test_table_lookup_formula_against_its_circuit(n):
    marks = np.random.default_rng(n).random(2**n) < 0.3
    oracle = _table_oracle(marks)
    _same_counts(_table_counts(n, int(marks.sum())), _count(oracle))
    diag = np.diag(Operator(oracle).data)[: 2**n].real  # ancillas in |0>
    np.testing.assert_allclose(diag, np.where(marks, -1, 1))
    if n == 5:  # the majority vote on five sign bits
        diag = np.diag(Operator(_majority(5)).data).real[:32]
        assert np.allclose(diag, [-1 if bin(s).count("1") >= 3 else 1 for s in range(32)])


def test_arithmetic_formula_bounds_the_compiled_circuit():
    """Generic diagonals (every phase non-zero) bound the compiled tables' diagonals."""
    compiled = compile_case(cases.one_dof(3, tolerance=0.3))  # no adders: single registers
    prep = _count(compiled.state_preparation())
    formula = _arithmetic_counts(compiled)
    whole = 2 * (prep.t + prep.rotations + prep.clifford - compiled.key_qubits) + 1  # no key H
    assert whole <= formula.t + formula.rotations + formula.clifford <= 1.5 * whole
    assert 2 * (prep.t + prep.rotations) <= formula.t + formula.rotations
    assert formula.toffoli == prep.toffoli == 0


def test_composed_resource_estimate_bounds_the_whole_circuit():
    compiled = compile_case(cases.two_dof(2, tolerance=0.5))
    estimate, whole = resources(compiled), resources(compiled, whole=True)
    assert estimate.qubits == whole.qubits == 8 + compiled.value_qubits
    for e, w in (
        (estimate.a_two_qubit, whole.a_two_qubit),
        (estimate.q_two_qubit, whole.q_two_qubit),
    ):
        assert w <= e <= 1.2 * w
    assert estimate.a_depth >= whole.a_depth


def test_precision_plan_resolves_the_tolerance_and_bounds_the_failure():
    case = cases.one_dof()
    model, params = surrogate.load_pretrained(case)
    plan = precision_plan(case, model, params)
    scale = max(float((d.max(1) - d.min(1)).max()) for d in _diagonals(model, params))
    eta = 0.5 * case.tolerance / math.sqrt(2)
    assert plan.readout_scale == pytest.approx(scale)
    resolution = math.pi * scale * 2.0**-plan.precision_bits
    assert resolution <= eta < 2 * resolution
    assert plan.failure_per_query <= 0.25
    target = tolerable_failure(400)
    majority = precision_plan(case, model, params, failure_per_query=target)
    assert majority.failure_per_query <= target and majority.repetitions % 2 == 1
    with pytest.raises(ValueError, match="failure_per_query"):
        precision_plan(case, model, params, failure_per_query=0.7)


def test_paper_scale_rows_for_the_one_dof_arm():
    case = cases.one_dof()
    rows = {r.oracle: r for r in oracle_costs(case, *surrogate.load_pretrained(case), marked=1)}
    assert len(rows) == 5 and len({r.iterations for r in rows.values()}) == 1
    K = rows["minimal"].iterations
    assert K == math.floor(math.pi / 4 * math.sqrt(case.grid.size))
    for r in rows.values():
        assert r.total.non_clifford == K * r.iteration.non_clifford
    assert (
        rows["QML readout, one estimate"].total.non_clifford > rows["arithmetic"].total.non_clifford
    )
    assert rows["minimal"].total.non_clifford < rows["table lookup"].total.non_clifford
    assert rows["QML readout, majority"].failure_per_query <= tolerable_failure(K)
    verdict = summarize(0.0, (), tuple(rows.values()))
    row, estimate = verdict.row("one_dof", "minimal")
    assert row.oracle == "minimal" and estimate.ok
    tight = fault_tolerant_estimate(row.total, error_budget=0.001)
    assert tight.code_distance >= estimate.code_distance
    assert tight.physical_qubits * tight.runtime > estimate.physical_qubits * estimate.runtime
    assert verdict.ratio("one_dof", "QML readout, one estimate") > 1
    assert not verdict.native_is_cheapest
    with pytest.raises(ValueError, match="no row"):
        verdict.row("two_dof", "minimal")


def test_a_users_own_case_is_priced_with_a_freshly_trained_surrogate_or_none():
    case = cases.one_dof(3, tolerance=0.3)
    model = surrogate.build_model(case)
    rng = np.random.default_rng(0)
    params = model.init_params(rng)  # untrained: any params of the right shapes
    params = replace(params, weights=tuple(rng.normal(size=w.shape) for w in params.weights))
    rows = {r.oracle: r for r in oracle_costs(case, model, params, marked=0)}
    assert {r.iterations for r in rows.values()} == {1}  # nothing marked: one iteration
    bare = {r.oracle: r for r in oracle_costs(case, marked=1)}
    assert set(bare) == {"arithmetic", "table lookup", "minimal"}
    assert rows["table lookup"].call.clifford < bare["table lookup"].call.clifford  # no mark
    assert rows["minimal"].call == bare["minimal"].call
    assert fault_tolerant_estimate(bare["arithmetic"].total).ok
    with pytest.raises(ValueError, match="marked"):
        oracle_costs(case, model, params, marked=-1)


def test_fault_tolerant_estimate_runs_offline_and_scales_with_the_counts():
    small = GateCounts(40, 10**5, 10**5, 100, 50, 10**6, 10**6)
    large = GateCounts(40, 10**9, 10**9, 100, 50, 10**10, 10**10)
    a, b = fault_tolerant_estimate(small), fault_tolerant_estimate(large)
    assert a.ok and b.ok
    assert b.runtime > 1000 * a.runtime and b.code_distance > a.code_distance
    with pytest.raises(ValueError, match="qubit_model"):
        fault_tolerant_estimate(small, qubit_model="transmon")
    with pytest.raises(ValueError, match="error_budget"):
        fault_tolerant_estimate(small, error_budget=0.0)


def test_crossover_reports_each_outcome():
    def rows(q, c):
        out = [SolutionTime("q", 0, n, q(n), "estimated") for n in (8, 12, 16)]
        return out + [SolutionTime("c", 0, n, c(n), "measured") for n in (8, 12, 16)]

    crossing = crossover(rows(lambda n: 2.0**n, lambda n: 2.0 ** (1.5 * n) / 2**6), "q", "c")
    assert crossing.status == "crosses" and crossing.key_qubits == pytest.approx(12.0)
    assert crossover(rows(lambda n: 1.0, lambda n: 2.0), "q", "c").status == "quantum ahead"
    assert crossover(rows(lambda n: 2.0**n, lambda n: 1.0), "q", "c").status == "classical ahead"
    late = crossover(rows(lambda n: 2.0**n, lambda n: 2.0 ** (2 * n) / 2**20), "q", "c")
    assert late.status == "extrapolated" and late.key_qubits == pytest.approx(20.0)
    with pytest.raises(ValueError, match="two sizes"):
        crossover(rows(lambda n: 1.0, lambda n: 1.0)[:1], "q", "c")
