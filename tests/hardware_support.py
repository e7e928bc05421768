"""Shared by tests/test_hardware_*.py: FakeBrisbane once, small circuits, an isolated account."""

from __future__ import annotations

import io
import logging
import math
import socket
from contextlib import contextmanager
from functools import lru_cache
from unittest import mock

from qiskit import QuantumCircuit
from qiskit.circuit.library import ZGate, grover_operator
from qiskit_ibm_runtime.accounts import management
from qiskit_ibm_runtime.fake_provider import FakeManilaV2

from qkinlib import hardware as hw
from qkinlib.hardware import backend

SECRET = "FAKEtoken-qkin-0123456789abcdefDoNotLeak"
IBM_VARIABLES = (backend.TOKEN_ENV, backend.INSTANCE_ENV, backend.CHANNEL_ENV, "QISKIT_IBM_URL")
LOGGERS = ("", "qiskit_ibm_runtime", "ibm-cloud-sdk-core", "urllib3", "requests", "qkinlib")


@lru_cache(maxsize=1)
def brisbane() -> hw.Device:  # its noise model takes ~2 s to build: once per run
    return hw.emulated_device("ibm_brisbane")


def ghz(n: int) -> QuantumCircuit:
    qc = QuantumCircuit(n, name=f"ghz{n}")
    qc.h(0)
    for i in range(n - 1):
        qc.cx(i, i + 1)
    qc.measure_all()
    return qc


def grover(n: int, marked: int) -> tuple[QuantumCircuit, float]:  # and its textbook success
    oracle = QuantumCircuit(n)
    zeros = [q for q in range(n) if not (marked >> q) & 1]
    oracle.x(zeros) if zeros else None
    oracle.append(ZGate().control(n - 1), list(range(n)))
    oracle.x(zeros) if zeros else None
    theta = math.asin(2 ** (-n / 2))
    k = math.floor(math.pi / (4 * theta))
    qc = QuantumCircuit(n, name=f"grover{n}_{marked}")
    qc.h(range(n))
    for _ in range(k):
        qc.compose(grover_operator(oracle), inplace=True)
    qc.measure_all()
    return qc, math.sin((2 * k + 1) * theta) ** 2


class FakeService:
    """QiskitRuntimeService with one backend, FakeManilaV2 (the sampler's local testing mode)."""

    calls: list = []

    def __init__(self, **kwargs):
        type(self).calls.append(kwargs)
        self._backend = FakeManilaV2()

    def backends(self, min_num_qubits=None, **filters):
        return [self._backend] if (min_num_qubits or 0) <= 5 else []

    def backend(self, *args, **kwargs):
        return self._backend

    least_busy = backend


def raising(exc) -> mock.Mock:
    return mock.Mock(side_effect=exc)


def isolate(monkeypatch, tmp_path, env, service=FakeService) -> list:
    """Only ``env`` set, no saved account, ``service`` faked, sockets refused (returned)."""
    for name in IBM_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    saved = tmp_path / "home" / ".qiskit" / "qiskit-ibm.json"
    monkeypatch.setattr(management, "_DEFAULT_ACCOUNT_CONFIG_JSON_FILE", str(saved))
    monkeypatch.setenv(backend.DATA_DIR_ENV, str(tmp_path / "data"))
    if service is not None:
        monkeypatch.setattr(backend, "QiskitRuntimeService", service)
    FakeService.calls = []
    attempts = []

    def refuse(*args, **kwargs):  # name resolution fails first, as offline
        attempts.append(args)
        raise socket.gaierror(socket.EAI_NONAME, "network disabled in tests")

    for owner, name in [(socket.socket, "connect"), (socket.socket, "connect_ex")]:
        monkeypatch.setattr(owner, name, refuse)
    monkeypatch.setattr(socket, "getaddrinfo", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    return attempts


def assert_no_secret(texts):
    for text in texts:
        assert SECRET not in text and SECRET[6:-6] not in text, text[:300]


@contextmanager
def log_capture():
    """Every record of the relevant loggers at DEBUG, into the ``StringIO`` it yields."""
    handler = logging.StreamHandler(stream := io.StringIO())
    saved = [(logging.getLogger(n), logging.getLogger(n).level) for n in LOGGERS]
    for logger, _ in saved:
        logger.setLevel(logging.DEBUG)
        logger.addHandler(handler)
    try:
        yield stream
    finally:
        for logger, level in saved:
            logger.removeHandler(handler)
            logger.setLevel(level)
