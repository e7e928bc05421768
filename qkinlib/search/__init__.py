"""Grover search over the cost Hamiltonian (Algorithm 1): :func:`grover`, :func:`marked_set`.

:func:`bbht`, :func:`threshold_descent`, :func:`estimate_count` do not need ``m``.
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
