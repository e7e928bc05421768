"""The work budget: long calls estimate their time and memory, and are refused beyond it.

Time: 300 s, or ``$QKINLIB_TIME_BUDGET``, or :func:`limit`; memory: half of what the kernel,
``RLIMIT_AS`` and the cgroups leave.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import resource
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from pathlib import Path

from .report import best_of
from .validation import integer, real, text

__all__ = ["require_time", "limit", "unlimited", "require_memory"]

DEFAULT_TIME_BUDGET = 300.0  # s
TIME_BUDGET_ENV = "QKINLIB_TIME_BUDGET"
# Reference-machine timings (s), each on the slow side.
CIRCUIT_SECONDS_PER_GATE_QUBIT = 2.5e-4  # building + transpiling, per gate and qubit
CIRCUIT_SECONDS_PER_AMPLITUDE = 2.5e-7  # Aer, per marked-state gate and amplitude
CIRCUIT_DIAGONAL_SECONDS_PER_AMPLITUDE = 1e-5  # a DiagonalGate oracle, per amplitude
STATEVECTOR_SECONDS_PER_AMPLITUDE = 2e-9  # one numpy pass over the state, per amplitude
LOOP_SECONDS = 1e-4  # one round of a Python loop that samples and checks one state
BUDGET_FRACTION = 0.5  # of the available memory, for one request
SMALL_REQUEST_BYTES = 1 << 20  # granted without reading the limits (~0.2 ms a read)
_UNLIMITED = 1 << 62  # cgroup v1 writes "no limit" as a number near 2**63
_limit: ContextVar[float | None] = ContextVar("qkinlib_time_budget", default=None)


def time_budget() -> float:
    """Seconds a call may take: the innermost :func:`limit`, else the variable, else 300."""
    if _limit.get() is not None:
        return _limit.get()
    raw = os.environ.get(TIME_BUDGET_ENV, str(DEFAULT_TIME_BUDGET))
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not value > 0:
        raise ValueError(f"{TIME_BUDGET_ENV} must be a number of seconds > 0, got {raw!r}")
    return value


@contextlib.contextmanager
def limit(seconds: float) -> Iterator[None]:
    """Within the block, calls estimated up to ``seconds`` (s, > 0, may be inf) run.

    Examples
    --------
    >>> with limit(3600.0):
    ...     require_time(1800.0, "half an hour of sweeping")
    """
    if seconds != math.inf:
        seconds = real(seconds, "seconds", low=0.0, low_open=True, unit="s")
    token = _limit.set(seconds)
    try:
        yield
    finally:
        _limit.reset(token)


def unlimited() -> contextlib.AbstractContextManager:
    """Within the block, every estimated call runs (``limit(math.inf)``).

    Examples
    --------
    >>> with unlimited():
    ...     require_time(1e9, "a sweep over 2**40 points")
    """
    return limit(math.inf)


def duration(seconds: float) -> str:
    """A duration for a message: ``'42 s'``, ``'3.5 min'``, ``'2.1 h'``, ``'5 days'``."""
    if not math.isfinite(seconds):
        return "forever"
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def require_time(seconds: float, what: str, *, hint: str = "") -> None:
    """Refuse ``what`` when its estimated ``seconds`` (s) exceed the time budget (``hint``: else).

    Examples
    --------
    >>> require_time(12.0, "a short loop")
    """
    seconds, what = real(seconds, "seconds", low=0.0), text(what, "what")
    if seconds <= time_budget():
        return
    extra = f"; {hint}" if hint else ""
    raise ValueError(
        f"{what} would take about {duration(seconds)} (estimate), more than the time budget of "
        f"{duration(time_budget())}{extra}; to run it, wrap the call in "
        f"`with qkinlib.budget.limit(seconds):` or set {TIME_BUDGET_ENV} (s)"
    )


def measured_rate(work: Callable[[], object], items: int, repeats: int = 3) -> float:
    """Items per second of ``work()``, which processes ``items`` items (best of ``repeats``)."""
    return items / max(best_of(work, repeats), 1e-9)


def _field(path: Path, key: str | None) -> int | None:
    """The number after ``key`` in a ``key value`` file, or (``None``) the file's number."""
    try:
        if key is None:
            value = int(path.read_text().strip())  # ValueError: "max"
            return None if value >= _UNLIMITED else value
        for line in path.read_text().splitlines():
            parts = line.split()
            if len(parts) >= 2 and parts[0].rstrip(":") == key and parts[1].isdigit():
                return int(parts[1])
    except (OSError, ValueError):
        pass
    return None


@functools.cache
def _cgroup_directories(proc: Path) -> tuple[tuple[Path, str], ...]:
    """``(directory, (limit file, usage file))`` of each memory cgroup, innermost first."""
    try:
        groups = (proc / "self" / "cgroup").read_text().splitlines()
        mounts = (proc / "self" / "mountinfo").read_text().splitlines()
    except OSError:
        return ()
    found = []
    for line in mounts:
        fields = line.split()
        if "-" not in fields:
            continue
        sep = fields.index("-")
        root, point, fstype = fields[3], fields[4], fields[sep + 1]
        options = fields[sep + 3].split(",") if len(fields) > sep + 3 else []
        if fstype == "cgroup2":
            wanted = [g for g in groups if g.startswith("0::")]
            files = ("memory.max", "memory.current")
        elif fstype == "cgroup" and "memory" in options:
            wanted = [g for g in groups if "memory" in g.split(":")[1].split(",")]
            files = ("memory.limit_in_bytes", "memory.usage_in_bytes")
        else:
            continue
        for group in wanted:
            relative = group.split(":", 2)[2]
            inner = relative[len(root) :] if relative.startswith(root) else ""
            directory = Path(point) / inner.lstrip("/")
            while True:
                found.append((directory, files))
                if directory == Path(point) or directory.parent == directory:
                    break
                directory = directory.parent
    return tuple(found)


def available_bytes(proc: str | os.PathLike = "/proc") -> int:
    """Bytes this process can still allocate: least of meminfo, ``RLIMIT_AS`` and cgroups."""
    proc = Path(proc)
    kib = _field(proc / "meminfo", "MemAvailable")
    known = [] if kib is None else [kib * 1024]
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        mapped = _field(proc / "self" / "status", "VmSize") or 0
        known.append(max(0, soft - mapped * 1024))
    for directory, files in _cgroup_directories(proc):
        limit_, usage = (_field(directory / name, None) for name in files)
        if limit_ is not None and usage is not None:
            stat = directory / "memory.stat"
            cache = _field(stat, "inactive_file") or _field(stat, "total_inactive_file") or 0
            known.append(max(0, limit_ - max(0, usage - cache)))
    return min(known, default=os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def memory_budget_bytes() -> int:
    """Bytes one array may use: half of :func:`available_bytes`."""
    return int(available_bytes() * BUDGET_FRACTION)


def require_memory(nbytes: int, what: str) -> None:
    """Refuse, before allocating, a request of ``nbytes`` beyond ``memory_budget_bytes()``.

    Examples
    --------
    >>> require_memory(10**30, "a huge table")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    ValueError: a huge table needs 9.31e+20 GiB, ...
    """
    nbytes, what = integer(nbytes, "nbytes", low=0), text(what, "what")
    if nbytes < SMALL_REQUEST_BYTES:
        return
    budget = memory_budget_bytes()
    if nbytes > budget:
        raise ValueError(
            f"{what} needs {nbytes / 2**30:.3g} GiB, more than the {budget / 2**30:.3g} GiB "
            "this process can spare (available memory, address-space and cgroup limits); use "
            "a smaller grid (fewer qubits) or a method that does not hold the full state"
        )
