"""Grover search over the cost Hamiltonian (Section III.B stages 3-5, Algorithm 1).

* :func:`grover` -- threshold oracle ``cost <= epsilon``, ``K`` iterations, shots,
  decoding and verification, on one of :data:`METHODS`; :func:`optimal_iterations`
  is the paper's ``K``.
* :func:`marked_set` -- the oracle's marked states (closed-form counts for the cases).
* :func:`grover_circuit`, :func:`run_circuit`, :func:`phase_oracle` -- Qiskit and Aer.
* :func:`bbht`, :func:`threshold_descent`, :func:`estimate_count` -- unknown ``m``:
  exponential search, Durr-Hoyer minimum finding, quantum counting.
* :class:`StatePreparation` -- the start ``A|0>`` of amplitude amplification.
* :mod:`~qkinlib.search.peers` -- the same search timed on peer simulators.
"""

from . import peers
from .adaptive import (
    BBHTResult,
    DescentResult,
    bbht,
    bbht_expected_queries,
    bbht_query_bound,
    durr_hoyer_budget,
    threshold_descent,
)
from .counting import amplitude_error_bound, estimate_count, marked_set, qpe_distribution
from .iterations import best_iterations, optimal_iterations, success_probability
from .oracle import BlockMarkedSet, MarkedSet, StatePreparation, phase_oracle
from .simulate import METHODS, GroverResult, Solution, grover, grover_circuit, run_circuit

__all__ = [
    "grover",
    "METHODS",
    "optimal_iterations",
    "best_iterations",
    "success_probability",
    "marked_set",
    "MarkedSet",
    "BlockMarkedSet",
    "StatePreparation",
    "grover_circuit",
    "run_circuit",
    "phase_oracle",
    "bbht",
    "bbht_expected_queries",
    "bbht_query_bound",
    "threshold_descent",
    "durr_hoyer_budget",
    "estimate_count",
    "qpe_distribution",
    "amplitude_error_bound",
    "peers",
    "GroverResult",
    "Solution",
    "BBHTResult",
    "DescentResult",
]
