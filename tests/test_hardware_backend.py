"""qkinlib.hardware.backend: the token gate (service faked at the name backend.py calls,
sockets refused; every output searched for the token), devices, runs and their records."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import traceback
import warnings
from dataclasses import fields, replace
from pathlib import Path

import hardware_support as hs
import pytest
import requests
from hardware_support import SECRET, assert_no_secret, brisbane, ghz, grover
from qiskit import ClassicalRegister, QuantumCircuit, QuantumRegister
from qiskit.quantum_info import Statevector
from qiskit_aer.primitives import SamplerV2
from qiskit_ibm_runtime import QiskitRuntimeService
from qiskit_ibm_runtime.accounts import management
from qiskit_ibm_runtime.accounts.exceptions import InvalidAccountError as IAE
from qiskit_ibm_runtime.exceptions import IBMNotAuthorizedError

from qkinlib import hardware as hw
from qkinlib.hardware import backend as B

TOKEN, INSTANCE, CHANNEL = B.TOKEN_ENV, B.INSTANCE_ENV, B.CHANNEL_ENV
CRN = "crn:v1:bluemix:public:quantum-computing:us-east:a/0123abcd:4567-89ef::"


REFUSED = IAE("Please check that you are using a valid API token.")
REFUSED.__cause__ = ConnectionRefusedError(111, "Connection refused")  # as the library wraps it
HOST = "HTTPSConnectionPool(host='iam.cloud.ibm.com', port=443): "
NONE = hs.raising(AssertionError)  # the service is never built
EVERY = {TOKEN: SECRET, INSTANCE: CRN, CHANNEL: "ibm_cloud"}
CONNECTED = {  # scenario -> the service's keyword arguments (the others run the emulation)
    "token": {"token": SECRET, "channel": "ibm_quantum_platform"},
    "token, instance, channel": {"token": SECRET, "instance": CRN, "channel": "ibm_cloud"},
}
GATE = {  # env, service -> words in the connection line
    "nothing configured": ({}, NONE, [TOKEN, "emulation"]),
    "token": ({TOKEN: SECRET}, hs.FakeService, ["connected with the environment"]),
    "token, instance, channel": (EVERY, hs.FakeService, ["connected"]),
    "trailing newline": ({TOKEN: SECRET + "\n"}, NONE, ["malformed", TOKEN]),
    "split": ({TOKEN: f" {SECRET[:10]} {SECRET[10:]}"}, NONE, ["malformed"]),
    "blank": ({TOKEN: "  "}, NONE, ["malformed"]),
    "bad channel": ({TOKEN: SECRET, CHANNEL: "ibm_quantum"}, NONE, [CHANNEL, *B.CHANNELS]),
}
FAILS = {  # the token set, the service raising -> words in the connection line
    "rejected": (IAE("Please check the API token."), ["rejected the token", "InvalidAccountError"]),
    "401": (IBMNotAuthorizedError("401 Client Error: Unauthorized"), ["rejected the token"]),
    "quotes the token": (IAE(f"bad token '{SECRET}'"), ["rejected the token"]),
    "timeout": (
        requests.exceptions.ConnectTimeout(HOST + "timed out"),
        ["connection timed out for iam.cloud.ibm.com", "network"],
    ),
    "unreachable": (
        requests.exceptions.ConnectionError(HOST + "no"),
        ["the connection failed for iam.cloud.ibm.com"],
    ),
    "refused under the library": (REFUSED, ["connection refused", "not checked"]),
}
GATE |= {k: ({TOKEN: SECRET}, hs.raising(e), w) for k, (e, w) in FAILS.items()}


@pytest.mark.parametrize("key", GATE)
def test_the_token_gate(key, monkeypatch, tmp_path, capfd):
    (env, service, words), kwargs = GATE[key], CONNECTED.get(key)
    hardware = kwargs is not None
    attempts = hs.isolate(monkeypatch, tmp_path, env, service)
    with hs.log_capture() as logs:
        device = hw.choose_device("fake_manila", min_qubits=2)  # the fake account's backend
    out, err = capfd.readouterr()
    lines = out.strip().splitlines()
    assert len(lines) == 2 and all(w in lines[0] for w in words), lines
    assert device.is_hardware == hardware and device.name == "fake_manila"
    assert ("hardware" if hardware else "emulation") in lines[1] and "Traceback" not in out + err
    assert hs.FakeService.calls == ([kwargs] if kwargs else [])
    assert attempts == [] and not (tmp_path / "home").exists()  # the probe wrote nothing
    assert_no_secret([out, err, logs.getvalue(), repr(device)])


def test_a_saved_account_is_used_and_only_a_usable_one(monkeypatch, tmp_path):
    attempts = hs.isolate(monkeypatch, tmp_path, {})
    saved = Path(management._DEFAULT_ACCOUNT_CONFIG_JSON_FILE)
    accounts = {"a": {"channel": "local", "token": "x"}, "b": {"channel": "ibm_cloud", "token": ""}}
    saved.parent.mkdir(parents=True)
    for unusable in (json.dumps(accounts), "{not json"):
        saved.write_text(unusable)
        assert not hw.choose_device("fake_manila", verbose=False).is_hardware
    saved.unlink()
    QiskitRuntimeService.save_account(token=SECRET, instance=CRN, filename=str(saved))
    assert SECRET in saved.read_text()  # the file really holds the secret
    device = hw.choose_device("fake_manila", verbose=False)
    assert device.is_hardware and hs.FakeService.calls == [{}]  # the library reads its own file
    assert B._redact(f"token={SECRET}") == "token=***" and attempts == []


def test_the_real_library_offline_says_it_was_the_network(monkeypatch, tmp_path, capfd):
    attempts = hs.isolate(monkeypatch, tmp_path, {TOKEN: SECRET, INSTANCE: CRN}, service=None)
    with hs.log_capture() as logs:
        device = hw.choose_device("ibm_manila")
    out, err = capfd.readouterr()
    assert not device.is_hardware and attempts  # it did try, and was refused
    assert "name resolution failed for iam.cloud.ibm.com" in out and "not checked" in out
    assert "iam.cloud.ibm.com" in logs.getvalue()  # the DEBUG capture saw the library's traffic
    assert_no_secret([out, err, logs.getvalue(), repr(device)])


SCENARIOS = {
    "token": {TOKEN: SECRET},
    "swapped with the channel": {TOKEN: "ibm_quantum_platform", CHANNEL: SECRET},
    "swapped with the instance": {TOKEN: CRN, INSTANCE: SECRET},
    "also in the URL": {TOKEN: SECRET, "QISKIT_IBM_URL": SECRET},
    "channel only": {CHANNEL: SECRET},
    "trailing newline": {TOKEN: SECRET + "\n"},
    "split by a space": {TOKEN: f"{SECRET[:20]} {SECRET[20:]}"},
    "in the instance, with a tab": {TOKEN: SECRET, INSTANCE: f"\t{SECRET}"},
}


@pytest.mark.parametrize("env", SCENARIOS.values(), ids=SCENARIOS.keys())
def test_no_path_emits_the_token(env, monkeypatch, tmp_path, capfd):
    attempts = hs.isolate(monkeypatch, tmp_path, env)
    with hs.log_capture() as logs, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        device = hw.choose_device("fake_manila", min_qubits=2)
        run = hw.run_circuits(ghz(2), device, label="ghz2", seed=5, shots=200, save=True)
        qubits = run.circuits[0].measured_qubits
        cal = hw.calibrate(device, qubits, seed=6, shots=200, save=True)
        objects = [device, run, cal, hw.mitigate(run.circuits[0], cal), hw.load_runs()]
        objects += [hw.resource_report(ghz(2), device, seed=1, mode="unrouted")]
        errors = []
        monkeypatch.setenv(B.DATA_DIR_ENV, str(tmp_path / SECRET))
        for call in [
            lambda: hw.run_circuits(ghz(2), device, label=SECRET, seed=1),
            lambda: hw.run_circuits(ghz(2), device, label="x", seed=1, save=True),
            lambda: hw.calibrate(device, qubits, seed=1, label=SECRET),
            lambda: hw.choose_device(SECRET, verbose=False),
            lambda: hw.emulated_device(SECRET),
        ]:
            with pytest.raises(Exception) as failure:
                call()
            errors.append("".join(traceback.format_exception(failure.value)))
    out, err = capfd.readouterr()
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert any(p.suffix == ".json" for p in files) and attempts == []
    texts = [out, err, logs.getvalue(), *(str(w.message) for w in caught), *errors]
    texts += [repr(o) for o in objects] + [f"{p}: {p.read_text(errors='replace')}" for p in files]
    assert_no_secret(texts)


def test_records_and_the_hardware_branch_with_its_options(monkeypatch, tmp_path):
    monkeypatch.setenv(B.DATA_DIR_ENV, str(tmp_path))
    hw.run_circuits(ghz(2), brisbane(), label="bell", seed=1, shots=100)
    assert not (tmp_path / "hardware").exists()  # emulation runs are not saved by default
    run = hw.run_circuits(ghz(2), brisbane(), label="bell", seed=1, shots=500, save=True)
    (path,) = (tmp_path / "hardware").glob("*.json")
    assert path.name.startswith("bell__emulation__") and hw.load_runs() == [run]
    assert set(json.loads(path.read_text())) == {f.name for f in fields(run)} - {"path"}
    pending = B._save(replace(run, path=None, is_hardware=True, job_id="j", status="submitted"))
    assert hw.load_runs(hardware=True) == [pending] and hw.load_runs(hardware=True, done=True) == []
    (tmp_path / "hardware" / "other.json").write_text("[]")  # not a record: skipped
    assert hw.load_runs(label="bell", hardware=False) == [run] and hw.load_runs(label="x") == []
    hs.isolate(monkeypatch, tmp_path, {TOKEN: SECRET})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        device = hw.choose_device(min_qubits=3, verbose=False)  # ibm_brisbane not on it
        run = hw.run_circuits(ghz(3), device, label="ghz3", seed=5, shots=2000)
    assert device.is_hardware and "least busy with >= 3 qubits" in device.reason
    assert run.is_hardware and run.job_id and run.status == "done"
    assert run.options == {"dynamical_decoupling": "XpXm", "twirling_gates": True}
    ignored = [str(w.message) for w in caught if "no effect in local testing" in str(w.message)]
    assert any("dynamical_decoupling" in m and "twirling" in m for m in ignored)
    assert hw.load_runs(label="ghz3") == [run]  # hardware runs are saved by default
    assert sum(run.circuits[0].counts.values()) == 2000


class Unreachable(hs.FakeService):
    def backends(self, **kwargs):
        raise requests.exceptions.ConnectionError("Max retries exceeded")


OFFLINE = "from qkinlib import hardware as hw; hw.choose_device('ibm_manila')"
UNSHARE = shutil.which("unshare") and shutil.which("ip")
UNSHARE = UNSHARE and subprocess.run(["unshare", "-n", "true"], capture_output=True).returncode == 0


@pytest.mark.skipif(not UNSHARE, reason="needs unshare -n (a network namespace)")
@pytest.mark.parametrize("key", ["token", "swapped with the channel"])
def test_truly_offline_the_outage_is_reported_and_nothing_leaks(key, tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("QISKIT")} | SCENARIOS[key]
    env["HOME"] = str(tmp_path)  # no saved account
    command = f'ip link set lo up && {sys.executable} -c "{OFFLINE}"'
    done = subprocess.run(
        ["unshare", "-n", "sh", "-c", command], capture_output=True, text=True, env=env, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert_no_secret([done.stdout, done.stderr])
    if key == "token":
        assert "name resolution failed" in done.stdout and "valid API token" not in done.stdout
    else:  # the token sits in the channel variable: refused before any network use
        assert f"{CHANNEL} is not one of" in done.stdout


def test_devices_by_name_and_a_failing_or_missing_service_backend(monkeypatch, tmp_path):
    hs.isolate(monkeypatch, tmp_path, {TOKEN: SECRET}, Unreachable)
    device = hw.choose_device("ibm_manila", verbose=False)
    assert not device.is_hardware and "ConnectionError" in device.reason
    hs.isolate(monkeypatch, tmp_path, {TOKEN: SECRET})
    with pytest.raises(ValueError, match="ibm_torino.*available: fake_manila"):
        hw.choose_device("ibm_torino", verbose=False)
    assert brisbane().name == "fake_brisbane" and brisbane().num_qubits == 127
    with pytest.raises(ValueError, match="name='ibm_nowhere'.*known devices:.*brisbane"):
        hw.emulated_device("ibm_nowhere")
    hs.isolate(monkeypatch, tmp_path, {})
    device = hw.choose_device(min_qubits=3, verbose=False)  # no account: FakeBrisbane
    assert device.name == "fake_brisbane" and device.simulator is not None
    assert "Skipped x: needs IBM Quantum hardware" in device.skipped("x")
    with pytest.raises(ValueError, match="min_qubits"):
        hw.choose_device(min_qubits=0)
    with pytest.raises(ValueError, match="min_qubits=6 exceeds the 5 qubits"):
        hw.choose_device("ibm_manila", min_qubits=6)


def test_grover_seeded_runs_the_measured_layout_and_the_compact_simulation():
    qc, textbook = grover(3, 0b101)
    ideal = Statevector(qc.remove_final_measurements(inplace=False)).probabilities()
    assert ideal[0b101] == pytest.approx(textbook, abs=1e-9)
    counts = hw.run_circuits(qc, brisbane(), label="g", seed=11, shots=3000).circuits[0]
    assert sum(counts.counts.values()) == 3000
    assert max(counts.counts, key=counts.counts.get) == "101"
    assert 1 / 8 < counts.probabilities()[0b101] < ideal[0b101]  # noise costs, marked dominates
    a, b, c = [hw.run_circuits(ghz(3), brisbane(), label="g", seed=s) for s in (3, 3, 4)]
    assert a.circuits == b.circuits and a.circuits != c.circuits
    assert sorted(sorted(a.circuits[0].counts, key=a.circuits[0].counts.get)[-2:]) == ["000", "111"]
    report = hw.resource_report(ghz(4), brisbane(), seed=2)
    assert report.measured_qubits == tuple(report.circuit.layout.final_index_layout())
    device = brisbane()
    isa = B._transpile([grover(3, 0b110)[0], ghz(4)], device, seed=5)
    compact, simulator = B._compact_simulation(device, isa)
    touched = {c.find_bit(q).index for c in isa for i in c.data for q in i.qubits}
    assert all(c.num_qubits == len(touched) < 127 for c in compact)
    full = SamplerV2.from_backend(device.simulator, seed=9).run(isa, shots=2000).result()
    small = SamplerV2.from_backend(simulator, seed=9).run(compact, shots=2000).result()
    for a, b in zip(full, small):
        assert a.data.meas.get_counts() == b.data.meas.get_counts()
    delayed = isa[1].copy()
    delayed.delay(100, 0)  # per-device relaxation noise: no trimming
    assert B._compact_simulation(device, [delayed]) == ([delayed], device.simulator)


TWO_REGISTERS = QuantumCircuit(QuantumRegister(2), ClassicalRegister(1), ClassicalRegister(1))
TWO_REGISTERS.measure([0, 1], [0, 1])
PARTIAL = QuantumCircuit(2, 2)
PARTIAL.measure(0, 0)
BAD = [
    (dict(label="../escape"), ValueError, "label"),
    (dict(shots=0), ValueError, "shots"),
    (dict(seed=-1), ValueError, "seed"),
    (dict(seed=1.5), TypeError, "seed must be an integer"),
    (dict(circuits=[]), ValueError, "circuits must hold at least one"),
    (dict(circuits=["qc"]), TypeError, r"circuits\[0\] must be a qiskit QuantumCircuit"),
    (dict(circuits=QuantumCircuit(128)), ValueError, "more than the 127"),
    (dict(circuits=TWO_REGISTERS), ValueError, "exactly one classical register"),
    (dict(circuits=PARTIAL), ValueError, "measure every bit"),
    (dict(save=1), TypeError, "save"),
]


@pytest.mark.parametrize("change, error, match", BAD)
def test_bad_run_arguments_are_clear_errors(change, error, match):
    arguments = dict(circuits=ghz(2), device=brisbane(), label="x", seed=1) | change
    with pytest.raises(error, match=match):
        hw.run_circuits(**arguments)
