"""The QML surrogate of forward kinematics (Section III.B.2); pretrained ``params/`` shipped."""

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
