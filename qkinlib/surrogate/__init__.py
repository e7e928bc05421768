"""The QML surrogate of forward kinematics (Section III.B.2).

A parameterized circuit ``U_QML(theta)`` (:func:`build_model`) predicts each arm's end
effector from Pauli-Z expectations; :func:`train` fits it to analytic FK;
:func:`load_pretrained` reads the parameters shipped in ``qkinlib/surrogate/params/``
(written by ``benchmarks/surrogate_accuracy.py --write-params``; the model is continuous,
so they serve every resolution of a case). The analysis compares it with the analytic
model over whole grids; :func:`to_qiskit` exports it; :func:`learn_state_preparation`
trains a depth-1 start state for amplitude amplification on its cost.

Typical use::

    from qkinlib import cases, surrogate
    case = cases.two_dof(5)
    model = surrogate.build_model(case)
    result = surrogate.train(model, case, seed=0)
    cost = surrogate.surrogate_cost(case, model, result.params)   # H_cost diagonal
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
