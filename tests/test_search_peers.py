"""search.peers: every peer simulates the same search (distributions agree); bookkeeping."""

import math

import numpy as np
import pytest

from qkinlib import budget
from qkinlib.search import peers


def test_every_simulator_returns_the_exact_distribution_and_peers_extrapolate():
    rows = peers.time_simulators(9, iterations=4, seed=3)
    assert [r.simulator for r in rows] == list(peers.SIMULATORS)
    for r in rows:
        assert r.deviation < 1e-9, r.simulator
        assert (r.num_qubits, r.marked, r.iterations, r.iterations_run) == (9, 1, 4, 4)
        assert r.seconds > 0 and r.setup > 0 and r.floor > 0
    assert math.isnan(rows[-1].per_iteration)  # exact: no time per iteration
    rows = peers.time_simulators(8, simulators=("qulacs", "statevector"), peer_iterations=2)
    q, sv = rows
    assert (q.iterations, q.iterations_run) == (12, 2) and sv.iterations_run == 12  # m = 1
    assert q.deviation < 1e-9 and sv.deviation < 1e-9  # each against its own K
    if math.isnan(q.per_iteration):  # two iterations below the timing noise: unmeasured
        assert math.isnan(q.search_seconds)
    else:
        assert q.search_seconds == pytest.approx(q.setup + 12 * q.per_iteration)
    assert sv.search_seconds == sv.seconds
    table = peers.table_rows(rows)
    assert table[0]["K run"] == 2 and table[1]["vs state vector"] == 1.0
    assert set(table[0]) == set(table[1])


def test_the_marked_fraction_bad_input_and_runs_beyond_memory(monkeypatch):
    mask = peers.random_mask(16, seed=1)
    assert mask.sum() == 16 and mask.size == 1 << 16
    assert not np.array_equal(mask, peers.random_mask(16, seed=2))
    with pytest.raises(ValueError, match="simulators"):
        peers.time_simulators(8, simulators=("qiskit",))
    with pytest.raises(ValueError, match="num_qubits"):
        peers.time_simulators(40)
    # runs beyond memory are refused before they start
    monkeypatch.setattr(budget, "available_bytes", lambda *a: 4 << 20)  # 2 MiB budget
    with pytest.raises(ValueError, match="timing Qiskit Aer on 16 qubits needs"):
        peers.time_simulators(16, simulators=("aer",), iterations=1)
    assert peers.peak_bytes("aer", 20, 50) > 20 * peers.peak_bytes("statevector", 20, 50)
    assert peers.peak_bytes("statevector", 20, 50) == 26 * 2**20
