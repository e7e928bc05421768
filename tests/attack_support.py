"""Run one call in a forked child capped in time and address space, and say what happened.

A regression that hangs, allocates without bound or crashes then fails one case, not the
suite: the child (a ``fork``, so qkinlib and the call's objects are already built) gets
``RLIMIT_AS`` above what it maps and ``RLIMIT_CPU``, and is killed at a wall-clock deadline.
A *clear* error is a ``TypeError`` / ``ValueError`` whose message names the parameter.
"""

from __future__ import annotations

import math
import os
import pickle
import resource
import select
import signal
import time
from dataclasses import dataclass

DEFAULT_SECONDS = 20.0
DEFAULT_MEMORY = 3 << 30  # bytes of address space a call may add to what the process maps


@dataclass(frozen=True)
class Outcome:
    """What happened to one call: ``kind`` is raised, returned, timeout or crashed."""

    kind: str
    error: str = ""
    message: str = ""
    clear_type: bool = False
    seconds: float = 0.0

    def clear(self, param: str) -> bool:
        """A TypeError / ValueError whose message names ``param``."""
        return self.kind == "raised" and self.clear_type and param in self.message

    def category(self, param: str) -> str:
        """clear, unnamed (right type, parameter not named), wrong-type, accepted, or the kind."""
        if self.kind == "raised":
            return (
                "wrong-type" if not self.clear_type else "clear" if self.clear(param) else "unnamed"
            )
        return "accepted" if self.kind == "returned" else self.kind

    def describe(self) -> str:
        """One line for a failure message."""
        if self.kind == "raised":
            return f"{self.error}: {self.message[:300]}"
        return f"{self.kind} ({self.message[:200]}) after {self.seconds:.2g} s"


def _child(call, seconds: float, memory: int, write_fd: int) -> None:
    # Qiskit's Rust thread pool does not survive fork: run it serially.
    os.environ["QISKIT_IN_PARALLEL"] = "TRUE"
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    with open("/proc/self/status") as f:
        mapped = next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))
    resource.setrlimit(resource.RLIMIT_AS, (mapped + memory, mapped + memory))
    cpu = math.ceil(seconds) + 1
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
    start = time.perf_counter()
    try:
        value = call()
        result = ("returned", type(value).__name__, repr(value)[:500], False)
    except BaseException as exc:  # noqa: BLE001 - every failure is reported to the parent
        result = (
            "raised",
            type(exc).__name__,
            str(exc)[:4000],
            isinstance(exc, TypeError | ValueError),
        )
    view = memoryview(pickle.dumps(Outcome(*result, time.perf_counter() - start)))
    while view:
        view = view[os.write(write_fd, view) :]
    os._exit(0)


def run_limited(call, *, seconds: float = DEFAULT_SECONDS, memory: int = DEFAULT_MEMORY) -> Outcome:
    """``call()`` in a forked child limited to ``seconds`` (CPU and wall) and ``memory`` bytes."""
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child
        os.close(read_fd)
        try:
            _child(call, seconds, memory, write_fd)
        finally:
            os._exit(1)
    os.close(write_fd)
    start = time.perf_counter()
    chunks, deadline = [], start + seconds + 5.0
    try:
        while (left := deadline - time.perf_counter()) > 0:
            if select.select([read_fd], [], [], left)[0]:
                if not (chunk := os.read(read_fd, 1 << 16)):
                    break
                chunks.append(chunk)
        else:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return Outcome("timeout", message="wall-clock limit", seconds=seconds)
    finally:
        os.close(read_fd)
    _, status = os.waitpid(pid, 0)
    elapsed = time.perf_counter() - start
    if chunks:
        return pickle.loads(b"".join(chunks))
    if os.WIFSIGNALED(status):
        sig = signal.Signals(os.WTERMSIG(status)).name
        kind = "timeout" if sig == "SIGXCPU" else "crashed"
        return Outcome(kind, message=f"killed by {sig}", seconds=elapsed)
    return Outcome("crashed", message=f"exit status {status}", seconds=elapsed)
