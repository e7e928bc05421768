"""The device and its runs: IBM Quantum behind a token gate, else a noisy emulation on Aer.

The token (``QISKIT_IBM_TOKEN`` or the saved account) goes straight to
``QiskitRuntimeService``; every message, error, log record and file passes :func:`_redact`.
"""

from __future__ import annotations

import functools
import json
import logging
import os
import re
import warnings
from dataclasses import asdict, dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import qiskit
import qiskit_aer
import qiskit_ibm_runtime
from qiskit import QuantumCircuit
from qiskit.providers import BackendV2
from qiskit.transpiler import generate_preset_pass_manager
from qiskit_aer import AerSimulator
from qiskit_aer.noise import NoiseModel
from qiskit_aer.primitives import SamplerV2 as AerSampler
from qiskit_ibm_runtime import QiskitRuntimeService, fake_provider
from qiskit_ibm_runtime import SamplerV2 as RuntimeSampler

from ..validation import boolean, instance, integer, text

TOKEN_ENV = "QISKIT_IBM_TOKEN"
INSTANCE_ENV = "QISKIT_IBM_INSTANCE"
CHANNEL_ENV = "QISKIT_IBM_CHANNEL"
CHANNELS = ("ibm_quantum_platform", "ibm_cloud")  # "ibm_cloud": the legacy alias
DATA_DIR_ENV = "QKINLIB_DATA_DIR"
DEFAULT_BACKEND = "ibm_brisbane"
HOW_TO_ENABLE = f"set {TOKEN_ENV} and {INSTANCE_ENV}, or save an account with "
HOW_TO_ENABLE += "QiskitRuntimeService.save_account()"
_LABEL = r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}"
_MALFORMED = re.compile(r"[\s\x00-\x1f\x7f]")
_LOGGERS = ("qiskit_ibm_runtime", "urllib3", "requests", "ibm_cloud_sdk_core", "qkinlib")
_NETWORK = {  # exception type (along the chain) -> what failed on the network
    "NameResolutionError": "name resolution failed",
    "gaierror": "name resolution failed",
    "ConnectionRefusedError": "connection refused",
    "NewConnectionError": "the connection failed",
    "ConnectTimeout": "connection timed out",
    "ReadTimeout": "the service timed out",
    "TimeoutError": "connection timed out",
    "ConnectTimeoutError": "connection timed out",
    "ReadTimeoutError": "the service timed out",
    "timeout": "connection timed out",
    "ConnectionError": "the connection failed",
    "MaxRetryError": "the connection failed",
}


def _saved_accounts() -> list[dict]:  # read directly: the library's reader creates the file
    try:
        from qiskit_ibm_runtime.accounts import management

        file = Path(os.path.expanduser(management._DEFAULT_ACCOUNT_CONFIG_JSON_FILE))
        data = json.loads(file.read_text(encoding="utf-8"))
    except (ImportError, AttributeError, OSError, ValueError):
        return []
    return [e for e in data.values() if isinstance(e, dict)] if isinstance(data, dict) else []


def _redact(message: str) -> str:
    """``message`` with every credential replaced by ``***``: the one redaction step.

    The token variable (from 8 characters), other ``QISKIT_IBM*`` values from 20 (channel
    names stay), saved tokens; each also stripped and split at whitespace.
    """
    found = [
        (v, 8 if k == TOKEN_ENV else 20) for k, v in os.environ.items() if k[:10] == "QISKIT_IBM"
    ]
    found += [(e["token"], 8) for e in _saved_accounts() if isinstance(e.get("token"), str)]
    secrets = set()
    for value, shortest in found:
        if value.strip() not in CHANNELS:
            secrets |= {f for f in (value, value.strip(), *value.split()) if len(f) >= shortest}
    for secret in sorted(secrets, key=len, reverse=True):
        message = message.replace(secret, "***")
    return message


def _chain(exc: BaseException):
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        yield exc
        exc = exc.__cause__ or exc.__context__


def _redacting(func):
    """Re-raise an exception whose chain holds a credential redacted, without its chain."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except Exception as exc:
            if all(_redact(str(e)) == str(e) for e in _chain(exc)):
                raise
            try:
                replacement = type(exc)(_redact(str(exc)))
            except Exception:  # an exception class with another constructor
                replacement = RuntimeError(_redact(str(exc)))
            raise replacement from None

    return wrapper


def _refuse_secret(value: str, name: str) -> str:
    if _redact(value) != value:
        raise ValueError(f"{name} contains an IBM Quantum credential (value not shown)")
    return value


def _log_filter(record: logging.LogRecord) -> bool:
    """Logging filter: the record's message, redacted (records that do not format pass)."""
    try:
        message = record.getMessage()
    except Exception:
        return True
    if _redact(message) != message:
        record.msg, record.args = _redact(message), None
    return True


def _one_line(exc: BaseException) -> str:
    line = _redact(" ".join(str(exc).split()) or "no details")
    return f"{type(exc).__name__}: {line if len(line) <= 240 else line[:237] + '...'}"


def _failure(exc: BaseException) -> str:
    """Why the service could not be built: network (read off the chain), token, or service."""
    chain = list(_chain(exc))
    kinds = [{c.__name__ for c in type(e).__mro__} for e in chain]
    for marker, kind in _NETWORK.items():
        if any(marker in k for k in kinds):
            host = re.search(r"host='([^']+)'", " ".join(str(e) for e in chain))
            kind = f"{kind} for {host.group(1)}" if host else kind
            why = f"the token was not checked; {type(exc).__name__} <- {_one_line(chain[-1])}"
            return f"could not connect: {kind}, a network failure ({why})"
    if re.search(r"401|403|[Uu]nauthori[sz]ed|[Ff]orbidden|token", str(exc)):
        return f"could not connect: the service rejected the token ({_one_line(exc)})"
    return f"could not connect ({_one_line(exc)})"


def _service():
    """``(QiskitRuntimeService, how)`` or ``(None, why not)``; never raises, sends nothing bad."""
    if os.environ.get(TOKEN_ENV):
        source = "environment"
    elif any(
        isinstance(e.get("token"), str) and e["token"] and e.get("channel", CHANNELS[0]) in CHANNELS
        for e in _saved_accounts()
    ):
        source = "saved account"
    else:
        return None, f"no account configured; to use it, {HOW_TO_ENABLE}"
    channel = os.environ.get(CHANNEL_ENV) or None
    instance_name = os.environ.get(INSTANCE_ENV) or None
    if channel is not None and channel not in CHANNELS:
        return None, f"{CHANNEL_ENV} is not one of {', '.join(CHANNELS)} (its value is not shown)"
    if instance_name is not None and _MALFORMED.search(instance_name):
        return None, f"{INSTANCE_ENV} is malformed (whitespace or control characters)"
    kwargs = {"channel": channel} if channel else {}
    kwargs |= {"instance": instance_name} if instance_name else {}
    if source == "environment":
        token = os.environ[TOKEN_ENV]
        if not token.strip() or _MALFORMED.search(token):
            return None, f"{TOKEN_ENV} is malformed (it contains whitespace or control characters)"
        kwargs = {"token": token} | kwargs
        kwargs.setdefault("channel", CHANNELS[0])
    known = [n for n in logging.Logger.manager.loggerDict if n.startswith(_LOGGERS)]
    for logger in map(logging.getLogger, {*_LOGGERS, *known}):
        if _log_filter not in logger.filters:
            logger.addFilter(_log_filter)
    try:
        return QiskitRuntimeService(**kwargs), f"connected with the {source} credentials"
    except Exception as exc:  # the library raises many types; all mean "not usable"
        return None, _failure(exc)


@dataclass(frozen=True)
class Device:
    """A backend to run on; ``simulator``: an emulation's noisy Aer, ``None`` on hardware.

    Examples
    --------
    >>> device = emulated_device("ibm_manila")
    >>> device.skipped("the hardware run").split(";")[0]
    'Skipped the hardware run: needs IBM Quantum hardware, not the fake_manila emulation'
    """

    name: str
    is_hardware: bool
    num_qubits: int
    reason: str
    backend: BackendV2 = field(repr=False, compare=False)
    simulator: AerSimulator | None = field(default=None, repr=False, compare=False)

    @_redacting
    def skipped(self, what: str) -> str:
        """The line a hardware-only step prints when it runs on an emulation instead."""
        what = f"{text(what, 'what')}: needs IBM Quantum hardware, not the {self.name} emulation"
        return _redact(f"Skipped {what}; to run it, {HOW_TO_ENABLE}.")


def _fake_backend(name: str) -> BackendV2:
    """``"ibm_brisbane"`` or ``"fake_brisbane"`` -> ``FakeBrisbane()`` (or ``Fake...V2``)."""
    short = name.lower().removeprefix("ibm_").removeprefix("fake_").capitalize()
    known = {n: c for n, c in vars(fake_provider).items() if n.startswith("Fake")}
    known = {n: c for n, c in known.items() if isinstance(c, type) and issubclass(c, BackendV2)}
    for candidate in (f"Fake{short}", f"Fake{short}V2"):
        if candidate in known:
            return known[candidate]()
    skip = ("FakeProvider", "FakeFractional")
    devices = {n[4:].removesuffix("V2").lower() for n in known if not n.startswith(skip)}
    where = "qiskit_ibm_runtime.fake_provider; known devices"
    raise ValueError(f"name={name!r} has no fake backend in {where}: {', '.join(sorted(devices))}")


def _emulation(backend: BackendV2, simulator: AerSimulator | None = None, reason=None) -> Device:
    sim = simulator if simulator is not None else AerSimulator.from_backend(backend)  # ~2 s
    reason = _redact(reason or f"noise model of {backend.name} on Aer")
    return Device(backend.name, False, backend.num_qubits, reason, backend, sim)


@_redacting
def emulated_device(
    backend: BackendV2 | str = DEFAULT_BACKEND, *, simulator: AerSimulator | None = None
) -> Device:
    """A :class:`Device` simulating ``backend`` (or a fake-provider name) with its noise.

    ``simulator`` replaces ``AerSimulator.from_backend(backend)``.

    Examples
    --------
    >>> device = emulated_device("fake_manila")
    >>> device.name, device.is_hardware, device.num_qubits, device.reason
    ('fake_manila', False, 5, 'noise model of fake_manila on Aer')
    """
    if isinstance(backend, str):
        backend = _fake_backend(backend)
    instance(backend, "backend", BackendV2, "qiskit BackendV2 or a device name")
    if simulator is not None:
        instance(simulator, "simulator", AerSimulator, "qiskit_aer AerSimulator")
    return _emulation(backend, simulator)


@_redacting
def choose_device(name: str | None = None, *, min_qubits: int = 1, verbose: bool = True) -> Device:
    """IBM Quantum backend ``name`` when an account is usable, else its emulation.

    Default ``ibm_brisbane`` (if the account lacks it: the least busy with ``min_qubits``);
    ``verbose`` prints which and why. A ``name`` unknown to the account is a ``ValueError``.

    Examples
    --------
    >>> from unittest import mock
    >>> with mock.patch.dict(os.environ, {TOKEN_ENV: "pasted with spaces"}):
    ...     device = choose_device("ibm_manila", min_qubits=2)  # refused before any network use
    ... # doctest: +ELLIPSIS
    IBM Quantum hardware not used: QISKIT_IBM_TOKEN is malformed ... on the emulation instead.
    Device: fake_manila (emulation: noise model of fake_manila on Aer)
    >>> device.is_hardware, device.num_qubits
    (False, 5)
    """
    name = None if name is None else text(name, "name")
    min_qubits = integer(min_qubits, "min_qubits", low=1, high=1 << 20)
    verbose = boolean(verbose, "verbose")
    wanted, device = name or DEFAULT_BACKEND, None
    service, how = _service()
    if service is None:
        message = f"IBM Quantum hardware not used: {how}. Running on the emulation instead."
    else:
        message = f"IBM Quantum: {how}."
        try:
            available = service.backends(min_num_qubits=min_qubits, operational=True)
            names = sorted(b.name for b in available)
            if wanted in names:
                backend, how = service.backend(wanted), f"{wanted} on the account"
            elif name is None:
                options = {"operational": True, "simulator": False}
                backend = service.least_busy(min_num_qubits=min_qubits, **options)
                how = f"{wanted} not on the account; least busy with >= {min_qubits} qubits"
            else:
                backend = None
        except Exception as exc:  # the service unreachable or refusing mid-session
            why = f"could not get a backend ({_one_line(exc)}); using the emulation"
            device = _emulation(_fake_backend(wanted), reason=why)
        else:
            if backend is None:
                raise ValueError(
                    f"name={name!r} is not an operational backend with >= {min_qubits} "
                    f"qubits on this account; available: {', '.join(names) or 'none'}"
                )
            device = Device(backend.name, True, backend.num_qubits, how, backend)
    device = device or _emulation(_fake_backend(wanted))
    if device.num_qubits < min_qubits:
        has = f"the {device.num_qubits} qubits of {device.name}"
        raise ValueError(f"min_qubits={min_qubits} exceeds {has}")
    if verbose:
        kind = "hardware" if device.is_hardware else "emulation"
        print(_redact(f"{message}\nDevice: {device.name} ({kind}: {device.reason})"))
    return device


def _measured_qubits(circuit: QuantumCircuit) -> tuple[int, ...]:
    """Qubit read into each classical bit, bit 0 first (physical, once transpiled)."""
    if len(circuit.cregs) != 1:
        raise ValueError(f"circuit {circuit.name!r} must have exactly one classical register")
    qubit_of: dict[int, int] = {}
    for i in circuit.data:
        if i.operation.name == "measure":
            c = circuit.find_bit(i.clbits[0]).index
            if c in qubit_of:
                raise ValueError(f"circuit {circuit.name!r} measures classical bit {c} twice")
            qubit_of[c] = circuit.find_bit(i.qubits[0]).index
    if sorted(qubit_of) != list(range(circuit.num_clbits)):
        raise ValueError(f"circuit {circuit.name!r} must measure every bit of its register once")
    return tuple(qubit_of[c] for c in range(circuit.num_clbits))


def _transpile(circuits: list, device: Device, seed: int, level: int = 3) -> list[QuantumCircuit]:
    """The device's preset pass manager, seeded: ISA circuits with ``.layout`` set."""
    widest = max(c.num_qubits for c in circuits)
    if widest > device.num_qubits:
        has = f"the {device.num_qubits} of {device.name}"
        raise ValueError(f"a circuit has {widest} qubits, more than {has}")
    pm = generate_preset_pass_manager(level, backend=device.backend, seed_transpiler=seed)
    return [c if c.layout is not None else pm.run(c) for c in circuits]


_NOT_COMPACTABLE = {"delay", "if_else", "for_loop", "while_loop", "switch_case", "box"}


def _compact_simulation(device: Device, circuits: list) -> tuple[list, AerSimulator]:
    """The circuits on the qubits they touch, with their (local) noise: the same counts.

    Saves ~1 s converting a 127-qubit model; delays and control flow keep the full one.
    """
    sim = device.simulator
    noise = sim.options.noise_model
    gates = getattr(noise, "_local_quantum_errors", None)
    readout = getattr(noise, "_local_readout_errors", None)
    unsafe = any(i.operation.name in _NOT_COMPACTABLE for c in circuits for i in c.data)
    if unsafe or gates is None or readout is None or noise._default_quantum_errors:
        return circuits, sim
    if noise._default_readout_error is not None:  # all-qubit errors: nothing to trim
        return circuits, sim
    active = sorted({c.find_bit(q).index for c in circuits for i in c.data for q in i.qubits})
    position = {q: k for k, q in enumerate(active)}
    compact = []
    for c in circuits:
        new = QuantumCircuit(len(active), name=c.name, metadata=c.metadata)
        for creg in c.cregs:
            new.add_register(creg)
        for i in c.data:
            qubits = [new.qubits[position[c.find_bit(q).index]] for q in i.qubits]
            new.append(i.operation, qubits, [new.clbits[c.find_bit(b).index] for b in i.clbits])
        compact.append(new)
    trimmed = NoiseModel(basis_gates=noise.basis_gates)
    for name, by_qubits in gates.items():
        for qubits, error in by_qubits.items():
            if all(q in position for q in qubits):
                trimmed.add_quantum_error(error, name, [position[q] for q in qubits])
    for qubits, error in readout.items():
        if all(q in position for q in qubits):
            trimmed.add_readout_error(error, [position[q] for q in qubits])
    return compact, AerSimulator(noise_model=trimmed, method=sim.options.method)


@dataclass(frozen=True)
class CircuitCounts:
    """Counts ``{bitstring: shots}`` of one circuit (bit ``n-1`` first, Qiskit order).

    ``measured_qubits``: the physical qubit read into each classical bit, bit 0 first.
    """

    name: str
    measured_qubits: tuple[int, ...]
    counts: dict[str, int]

    def probabilities(self) -> np.ndarray:
        """Empirical distribution ``(2**n,)``, index ``int(bitstring, 2)``."""
        p = np.zeros(2 ** len(self.measured_qubits))
        for key, n in self.counts.items():
            p[int(key, 2)] += n
        if not p.sum() > 0:
            raise ValueError(f"circuit {self.name!r} has no counts yet (the job is not done)")
        return p / p.sum()


def versions() -> dict:
    """Versions of qiskit, qiskit-aer and qiskit-ibm-runtime, for a record or a cache key.

    Examples
    --------
    >>> sorted(versions())
    ['qiskit', 'qiskit-aer', 'qiskit-ibm-runtime']
    """
    modules = (qiskit, qiskit_aer, qiskit_ibm_runtime)
    return {m.__name__.replace("_", "-"): m.__version__ for m in modules}


@dataclass(frozen=True)
class SampleRun:
    """One sampler job's record (no account, instance or token); ``created``: UTC ISO 8601."""

    label: str
    backend: str
    is_hardware: bool
    job_id: str | None
    status: str
    shots: int
    seed: int
    options: dict
    created: str
    versions: dict
    circuits: tuple[CircuitCounts, ...]
    path: str | None = field(default=None, compare=False)


def _records() -> Path:
    root = os.environ.get(DATA_DIR_ENV)
    return (Path(root) if root else Path(__file__).parents[2] / "data") / "hardware"


def _save(run: SampleRun) -> SampleRun:
    """Write ``run`` as redacted JSON: to ``run.path``, else a new file in the data directory."""
    path = run.path
    if path is None:
        directory = Path(_refuse_secret(str(_records()), DATA_DIR_ENV))
        kind = "hardware" if run.is_hardware else "emulation"
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%fZ")
        path = str(directory / f"{run.label}__{kind}__{stamp}.json")
    record = asdict(run)
    record.pop("path")
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(_redact(json.dumps(record, indent=1, sort_keys=True)) + "\n")
    except OSError as exc:
        raise ValueError(f"{DATA_DIR_ENV}: cannot write {path!r} ({exc.strerror or exc})") from None
    return replace(run, path=path)


@_redacting
def load_runs(
    *, label: str | None = None, hardware: bool | None = None, done: bool = False
) -> list[SampleRun]:
    """The saved records, oldest first, filtered (``done``: no ``"submitted"`` jobs).

    In ``$QKINLIB_DATA_DIR/hardware``, else ``<repository>/data/hardware``.

    Examples
    --------
    >>> import tempfile
    >>> from unittest import mock
    >>> bell = QuantumCircuit(2, 2, name="bell")
    >>> _ = bell.measure([0, 1], [0, 1])
    >>> with tempfile.TemporaryDirectory() as d, mock.patch.dict(os.environ, {DATA_DIR_ENV: d}):
    ...     _ = run_circuits(bell, emulated_device("fake_manila"), label="bell", seed=7, save=True)
    ...     print([r.label for r in load_runs()], load_runs(hardware=True))
    ['bell'] []
    """
    label = None if label is None else text(label, "label")
    hardware = None if hardware is None else boolean(hardware, "hardware")
    done = boolean(done, "done")
    runs = []
    for path in sorted(_records().glob("*.json")):
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
            circuits = [
                CircuitCounts(c["name"], tuple(c["measured_qubits"]), c["counts"])
                for c in record.pop("circuits")
            ]
            run = SampleRun(**record, circuits=tuple(circuits), path=str(path))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue  # not a record of ours
        if label in (None, run.label) and hardware in (None, run.is_hardware):
            runs += [run] if run.status == "done" or not done else []
    return sorted(runs, key=lambda r: (r.created, r.path))


def _sample(isa, device, label, seed, shots, save, hardware_options=True):
    """Sample transpiled circuits; a hardware job's id is saved before waiting for it."""
    save = device.is_hardware if save is None else save
    options = {"dynamical_decoupling": None, "twirling_gates": False}
    if device.is_hardware and hardware_options:
        options = {"dynamical_decoupling": "XpXm", "twirling_gates": True}
    head = (label, device.name, device.is_hardware, None, "submitted", shots, seed, options)
    created = datetime.now(UTC).isoformat(timespec="seconds")
    empty = tuple(CircuitCounts(c.name, _measured_qubits(c), {}) for c in isa)
    record = SampleRun(*head, created, versions(), empty)
    if device.is_hardware:
        with warnings.catch_warnings():  # deprecated (0.50) but still the server-side primitive
            warnings.filterwarnings(
                "ignore", "The SamplerV2 class is deprecated", DeprecationWarning
            )
            sampler = RuntimeSampler(mode=device.backend)
        sampler.options.default_shots = shots
        if options["twirling_gates"]:
            sampler.options.dynamical_decoupling.enable = True
            sampler.options.dynamical_decoupling.sequence_type = "XpXm"
            sampler.options.twirling.enable_gates = True
        try:
            job = sampler.run(isa)
        except Exception as exc:  # refused, offline, quota...: one line
            raise RuntimeError(f"submitting to {device.name} failed ({_one_line(exc)})") from None
        record = replace(record, job_id=job.job_id())
        record = _save(record) if save else record  # on disk before waiting for the job
        try:
            result = job.result()
        except Exception as exc:
            raise RuntimeError(f"job {record.job_id} failed ({_one_line(exc)})") from None
    else:
        circuits, simulator = _compact_simulation(device, isa)
        sampler = AerSampler.from_backend(simulator, seed=seed, default_shots=shots)
        result = sampler.run(circuits).result()
    done = []
    for qc, counts, r in zip(isa, record.circuits, result):
        bits = getattr(r.data, qc.cregs[0].name).get_counts()
        done.append(replace(counts, counts={k: int(v) for k, v in sorted(bits.items())}))
    record = replace(record, status="done", circuits=tuple(done))
    return _save(record) if save else record


def _check_run(label, seed, shots, save):
    _refuse_secret(text(label, "label", pattern=_LABEL, what=f"a match of {_LABEL}"), "label")
    seed = integer(seed, "seed", low=0, high=2**63 - 1)
    shots = integer(shots, "shots", low=1, high=10**6)
    return seed, shots, None if save is None else boolean(save, "save")


@_redacting
def run_circuits(
    circuits: QuantumCircuit | list[QuantumCircuit],
    device: Device,
    *,
    label: str,
    seed: int,
    shots: int = 4000,
    save: bool | None = None,
) -> SampleRun:
    """Sample circuits on ``device``, with a record of the run.

    Hardware: the IBM Runtime sampler, ``XpXm`` dynamical decoupling and gate twirling;
    emulation: Aer's seeded sampler. ``circuits``: one classical register each, transpiled
    (level 3, ``seed``) unless they have a ``layout``; ``label``: ``_.-`` and alphanumerics,
    at most 64; ``shots`` per circuit; ``save``: write ``<label>__<kind>__<time>.json``
    (see :func:`load_runs`), by default hardware runs only.

    Examples
    --------
    >>> bell = QuantumCircuit(2, 2, name="bell")
    >>> _ = bell.h(0), bell.cx(0, 1), bell.measure([0, 1], [0, 1])
    >>> run = run_circuits(bell, emulated_device("fake_manila"), label="bell", seed=7, shots=1000)
    >>> run.status, run.is_hardware, run.path, run.job_id
    ('done', False, None, None)
    >>> counts = run.circuits[0].counts
    >>> counts.get("00", 0) + counts.get("11", 0) > 900
    True
    """
    circuits = [circuits] if isinstance(circuits, QuantumCircuit) else circuits
    instance(circuits, "circuits", (list, tuple), "QuantumCircuit or a list of them")
    if not circuits:
        raise ValueError("circuits must hold at least one QuantumCircuit, got none")
    instance(device, "device", Device, "qkinlib.hardware.Device")
    for i, c in enumerate(circuits):
        instance(c, f"circuits[{i}]", QuantumCircuit, "qiskit QuantumCircuit")
        if c.num_qubits > device.num_qubits:
            has = f"the {device.num_qubits} of {device.name}"
            raise ValueError(f"circuits[{i}] has {c.num_qubits} qubits, more than {has}")
        try:
            _measured_qubits(c)
        except ValueError as exc:
            raise ValueError(f"circuits[{i}]: {exc}") from None
    seed, shots, save = _check_run(label, seed, shots, save)
    isa = _transpile(list(circuits), device, seed)
    for c in isa:
        if c.num_qubits != device.num_qubits:
            raise ValueError(
                f"circuit {c.name!r} was transpiled for a {c.num_qubits}-qubit device, "
                f"not {device.name} ({device.num_qubits} qubits); pass the logical circuit"
            )
    return _sample(isa, device, label, seed, shots, save)
