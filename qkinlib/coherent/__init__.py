"""Coherent oracles: the kinematic cost computed by a circuit instead of a table.

``compile``: the arithmetic oracle (also fitted to a learned model); ``readout``: the QML
oracle, checked on Aer; ``costs``: gate counts, fault-tolerant estimates, the verdict.
"""

from .compile import compile_case, compile_model, decompose_case
from .costs import (
    GateCounts,
    crossover,
    fault_tolerant_estimate,
    format_duration,
    oracle_costs,
    precision_plan,
    resources,
    solution_times,
    summarize,
    tolerable_failure,
)
from .readout import (
    amplified_success,
    check_readout_oracle,
    readout_oracle,
    register_surrogate,
    small_instance,
)

__all__ = [
    "decompose_case",
    "compile_case",
    "compile_model",
    "register_surrogate",
    "readout_oracle",
    "check_readout_oracle",
    "amplified_success",
    "small_instance",
    "GateCounts",
    "resources",
    "precision_plan",
    "tolerable_failure",
    "oracle_costs",
    "fault_tolerant_estimate",
    "format_duration",
    "solution_times",
    "crossover",
    "summarize",
]
