"""The device numbers the book quotes, each computed by one function with one seed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from qiskit import QuantumCircuit
from qiskit.circuit.library import ZGate, grover_operator

from .. import cases, hardware, search
from ..cache import cached
from ..hardware.backend import versions
from ..validation import boolean, instance, integer

HARDWARE_SEED, HARDWARE_SHOTS = 7, 4000  # the transpiler seed and shots of the hardware runs
_Z95 = 1.959963984540054


def _wilson_interval(k: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of ``k`` successes in ``n`` trials (95 % by default)."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def minimal_iteration(num_qubits: int, device, *, seed: int = HARDWARE_SEED, cache: bool = True):
    """Resources of one minimal Grover iteration on ``device`` (level-3 transpile).

    The oracle is a multi-controlled Z, the cheapest: a lower bound on any iteration's
    depth. On an emulated device the report is kept in :mod:`qkinlib.cache` (keyed by
    device, seed and library versions) unless ``cache=False``. ``device`` is a
    :class:`qkinlib.hardware.Device`; returns a :class:`qkinlib.hardware.ResourceReport`.

    Examples
    --------
    >>> from qkinlib import hardware
    >>> minimal_iteration(3, hardware.emulated_device("ibm_manila")).logical_qubits
    3
    """
    n = integer(num_qubits, "num_qubits", low=2, high=127)
    instance(device, "device", hardware.Device)
    seed = integer(seed, "seed", low=0)
    if device.is_hardware or not boolean(cache, "cache"):
        return _minimal_iteration(n, device, seed)
    params = {"num_qubits": n, "device": device.name, "seed": seed} | versions()
    compute = lambda: _minimal_iteration(n, device, seed).to_arrays()  # noqa: E731
    return hardware.ResourceReport.from_arrays(cached("minimal_iteration", params, compute))


def _minimal_iteration(n: int, device, seed: int):
    oracle = QuantumCircuit(n, name="S_f")
    oracle.append(ZGate().control(n - 1, annotated=False), range(n))  # the cheapest oracle
    iteration = grover_operator(oracle)
    iteration.name = "one Grover iteration"
    return hardware.resource_report(iteration, device, seed=seed, mode="level3")


@dataclass(frozen=True)
class EmulatedInstance:
    """The small instance on one device: gates and the probability of a marked outcome.

    ``raw_interval`` is the Wilson 95 % interval of ``raw`` over ``shots``.
    """

    device: str
    seed: int
    shots: int
    num_qubits: int
    iterations: int
    two_qubit_gates: int
    depth: int
    estimated_success: float
    ideal: float
    raw: float
    mitigated: float
    raw_interval: tuple[float, float]


def _emulated_instance(device, seed: int, shots: int) -> EmulatedInstance:
    diagonal = cases.one_dof(2).cost.diagonal()
    mask = diagonal <= diagonal.min()  # the lowest-cost grid point
    K = search.optimal_iterations(mask.size, int(mask.sum()))
    circuit = search.grover_circuit(mask, K)
    report = hardware.resource_report(circuit, device, seed=seed, mode="level3")
    run = hardware.run_circuits(report.circuit, device, label="report", seed=seed, shots=shots)
    counts = run.circuits[0]
    calibration = hardware.calibrate(device, counts.measured_qubits, seed=seed, shots=shots)
    mitigated = hardware.mitigate(counts, calibration)
    marked = np.flatnonzero(mask)
    raw = float(mitigated.probability(marked, mitigated=False))
    good = int(round(raw * shots))
    ideal = float(search.success_probability(marked.size / mask.size, K))
    gates = (int(report.two_qubit_gates), int(report.depth), float(report.estimated_success))
    p = (ideal, raw, float(mitigated.probability(marked)), _wilson_interval(good, shots))
    return EmulatedInstance(device.name, int(seed), shots, int(np.log2(mask.size)), K, *gates, *p)


def emulated_spread(
    devices, seeds=(HARDWARE_SEED,), *, shots: int = HARDWARE_SHOTS, known=()
) -> list[EmulatedInstance]:
    """The 4-qubit 1-DoF Grover instance on every device for every transpiler seed.

    The oracle marks the lowest-cost point; the circuit is transpiled, sampled with the
    device's noise and readout-mitigated. ``known`` holds runs already made; a
    (device, seed, shots) found there is reused.

    Examples
    --------
    >>> from qkinlib import hardware
    >>> runs = emulated_spread([hardware.emulated_device("ibm_manila")], [1, 2], shots=100)
    >>> [(r.seed, r.num_qubits, r.iterations) for r in runs]
    [(1, 4, 3), (2, 4, 3)]
    """
    devices = list(instance(devices, "devices", (list, tuple), "list or tuple of Device"))
    seeds = [integer(s, "seeds", low=0) for s in seeds]
    if not devices or not seeds:
        raise ValueError("devices and seeds must each hold at least one entry")
    for d in devices:
        instance(d, "devices", hardware.Device)
    shots = integer(shots, "shots", low=1, high=1 << 20)
    done = {(r.device, r.seed, r.shots): r for r in known}
    return [
        done.get((d.name, s, shots)) or _emulated_instance(d, s, shots)
        for d in devices
        for s in seeds
    ]
