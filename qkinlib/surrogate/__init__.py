"""The QML surrogate of forward kinematics (Section III.B.2).

:func:`build_model` gives the circuit, :func:`train` fits it to analytic FK and
:func:`load_pretrained` reads the parameters shipped in ``params/`` (written by
``benchmarks/surrogate_accuracy.py --write-params``; the model is continuous, so they
serve every resolution of a case). The rest compares it with the analytic model, exports
it to Qiskit and learns a start state for amplitude amplification on its cost.
"""

from .analysis import accuracy, fourier_analysis, oracle_confusion, predict_grid, surrogate_cost
from .model import (
    SurrogateModel,
    SurrogateParams,
    build_model,
    learn_state_preparation,
    to_qiskit,
)
from .train import load_pretrained, train

__all__ = [
    "SurrogateModel",
    "SurrogateParams",
    "build_model",
    "train",
    "load_pretrained",
    "predict_grid",
    "surrogate_cost",
    "accuracy",
    "oracle_confusion",
    "fourier_analysis",
    "to_qiskit",
    "learn_state_preparation",
]
