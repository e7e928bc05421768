"""IBM Quantum hardware behind a token gate, or a noisy emulation of the same device on Aer."""

from .backend import Device, choose_device, emulated_device, load_runs, run_circuits
from .mitigation import ResourceReport, calibrate, diagonal_moments, mitigate, resource_report

__all__ = [
    "Device",
    "choose_device",
    "emulated_device",
    "run_circuits",
    "load_runs",
    "calibrate",
    "mitigate",
    "diagonal_moments",
    "resource_report",
    "ResourceReport",
]
