"""The one work budget: time lifted by a context manager or a variable; memory sees every limit."""

from __future__ import annotations

import pytest
from attack_support import run_limited

from qkinlib import budget, cases

GiB = 1 << 30


def _proc(tmp_path, cgroup: str, mountinfo: str, meminfo_gib: float = 16.0):
    proc = tmp_path / "proc"
    _files(proc, meminfo=f"MemTotal: 1 kB\nMemAvailable: {int(meminfo_gib * 2**20)} kB\n")
    _files(proc / "self", status="VmSize:\t1024 kB\n", cgroup=cgroup, mountinfo=mountinfo)
    return proc


def _files(directory, **files):
    directory.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (directory / name.replace("_", ".", 1)).write_text(text)


def test_cgroup_v2_and_v1_limits_minus_usage_up_the_hierarchy(tmp_path):
    root = tmp_path / "cg2"
    mount = f"30 23 0:27 / {root} rw,nosuid - cgroup2 cgroup2 rw\n"
    proc = _proc(tmp_path, "0::/user.slice/job\n", mount)
    _files(root / "user.slice", memory_max="max", memory_current="100")
    stat, half = f"anon 1\ninactive_file {GiB // 4}\n", str(GiB // 2)
    _files(root / "user.slice/job", memory_max=str(GiB), memory_current=half, memory_stat=stat)
    # limit 1 GiB, usage 0.5 GiB of which 0.25 GiB reclaimable cache: 0.75 GiB left.
    assert budget.available_bytes(proc) == GiB - GiB // 4
    _files(root / "user.slice", memory_max=str(GiB // 2), memory_current=str(GiB // 4))
    assert budget.available_bytes(proc) == GiB // 4  # the parent's limit is tighter
    (proc / "self" / "mountinfo").write_text("")  # mounts do not change in a process
    _files(root / "user.slice", memory_max=str(GiB // 8), memory_current="0")  # read anew
    assert budget.available_bytes(proc) == GiB // 8
    mount_point = tmp_path / "memory"
    mount = f"36 32 0:33 /docker/abc {mount_point} rw,relatime - cgroup cgroup rw,memory\n"
    proc = _proc(tmp_path / "v1", "5:cpu:/docker/abc\n4:memory:/docker/abc\n", mount)
    stat, limit, usage = f"total_inactive_file {GiB // 2}\n", str(2 * GiB), str(3 * GiB // 2)
    _files(mount_point, memory_limit_in_bytes=limit, memory_usage_in_bytes=usage, memory_stat=stat)
    assert budget.available_bytes(proc) == GiB
    _files(mount_point, memory_limit_in_bytes=str(2**63 - 4096))  # "no limit"
    assert budget.available_bytes(proc) == 16 * GiB  # back to MemAvailable
    # without cgroup files the available memory counts
    assert budget.available_bytes(_proc(tmp_path / "no", "0::/\n", "", meminfo_gib=3.0)) == 3 * GiB
    assert budget.memory_budget_bytes() > 0


def test_memory_and_time_requests_refused_beyond_the_budget_and_lifted_on_request(monkeypatch):
    big = cases.planar_chain(2, 13).grid  # all_values: 3 GiB with its temporaries
    outcome = run_limited(lambda: budget.available_bytes(), memory=GiB)
    assert outcome.kind == "returned" and int(outcome.message) <= GiB
    outcome = run_limited(big.all_values, memory=GiB)
    assert outcome.kind == "raised" and outcome.error == "ValueError", outcome.describe()
    assert "all values of Grid" in outcome.message and "address-space" in outcome.message
    with pytest.raises(ValueError, match=r"the table needs [0-9.e+]+ GiB"):
        budget.require_memory(1 << 62, "the table")  # names what and the bytes
    reads = []
    monkeypatch.setattr(budget, "available_bytes", lambda *a: reads.append(1) or 4 << 20)
    budget.require_memory(budget.SMALL_REQUEST_BYTES - 1, "a few sampled states")
    assert reads == []  # granted without reading /proc or the cgroup files
    budget.require_memory(budget.SMALL_REQUEST_BYTES, "a 1 MiB table")
    assert reads == [1]
    with pytest.raises(ValueError, match="a 3 MiB table needs"):
        budget.require_memory(3 << 20, "a 3 MiB table")  # above the 2 MiB budget
    with pytest.raises(ValueError, match=r"about 1.5 h \(estimate\).*budget.limit.*QKINLIB_TIME"):
        budget.require_time(5400.0, "a sweep with iterations=10**6")
    with budget.limit(6000.0):
        budget.require_time(5400.0, "a sweep")
        with budget.limit(1.0), pytest.raises(ValueError, match="budget of 1 s"):
            budget.require_time(5400.0, "a sweep")  # the innermost limit counts
    with budget.unlimited():
        budget.require_time(1e12, "a sweep")
    monkeypatch.setenv(budget.TIME_BUDGET_ENV, "7200")
    budget.require_time(5400.0, "a sweep")
    for bad in ("soon", "0", "-1"):
        monkeypatch.setenv(budget.TIME_BUDGET_ENV, bad)
        with pytest.raises(ValueError, match=budget.TIME_BUDGET_ENV):
            budget.time_budget()
    with pytest.raises(ValueError, match="seconds must be > 0"):
        budget.limit(0.0).__enter__()
