"""One sweep function, any executor, the same counts; progress bars off unless turned on."""

import importlib
import inspect
import json
import pkgutil
import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import qkinlib
from qkinlib import cases, classical, search, sweep
from qkinlib.spatial import from_toolbox, random_reachable_poses, spatial_case, toolbox_model
from qkinlib.sweep import InProcessExecutor, check_executor, local_dask_cluster, map_blocks

warnings.filterwarnings("ignore", category=DeprecationWarning)


def _span(start, stop):
    return (start, stop, int(np.sum(np.arange(start, stop) ** 2 % 7)))


def _fail(start, stop):
    if start >= 6:
        raise RuntimeError(f"block at {start} failed")
    return start


def test_blocks_in_order_errors_to_the_caller_progress_off_by_default(capsys, monkeypatch):
    expected = [_span(a, min(a + 64, 1000)) for a in range(0, 1000, 64)]
    assert map_blocks(_span, 1000, block_size=64) == expected
    with ThreadPoolExecutor(2) as pool:
        assert map_blocks(_span, 1000, block_size=64, executor=pool, max_pending=3) == expected
    with ProcessPoolExecutor(2) as pool:
        assert map_blocks(_span, 1000, block_size=64, executor=pool) == expected
        lam = map_blocks(lambda a, b: b - a, 10, block_size=4, executor=pool)  # closures travel
    assert lam == [4, 4, 2]
    assert map_blocks(_span, 0, block_size=5) == []
    with ProcessPoolExecutor(1) as pool:
        for executor in (None, pool):
            with pytest.raises(RuntimeError, match="block at 6"):
                map_blocks(_fail, 10, block_size=2, executor=executor)
    monkeypatch.delenv(sweep.PROGRESS_ENV, raising=False)
    capsys.readouterr()
    map_blocks(_span, 100, block_size=10)
    assert "block" not in capsys.readouterr().err
    with sweep.progress():
        map_blocks(_span, 100, block_size=10)
    assert "10/10" in capsys.readouterr().err
    monkeypatch.setenv(sweep.PROGRESS_ENV, "1")
    map_blocks(_span, 100, block_size=10, desc="count")
    assert "count" in capsys.readouterr().err
    with sweep.progress(False):
        map_blocks(_span, 100, block_size=10)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("bad", ["processes", 2, ProcessPoolExecutor, object()])
def test_an_executor_that_is_not_an_executor_is_refused(bad):
    with pytest.raises(TypeError, match="executor must be a concurrent.futures.Executor"):
        check_executor(bad)
    with pytest.raises(TypeError, match="executor"):
        search.marked_set(cases.two_dof(2), 0.1, structured=False, executor=bad)
    with pytest.raises(TypeError, match="executor"):
        classical.exhaustive(cases.one_dof(3), executor=bad)
    assert isinstance(check_executor(None), InProcessExecutor)


@pytest.mark.parametrize("kind", ["processes", "dask"])
def test_sweeps_elsewhere_equal_the_single_process_bit_for_bit(kind):
    chain = from_toolbox(toolbox_model("UR5"))
    poses, _ = random_reachable_poses(chain, 1, seed=8)
    pose_case = spatial_case(chain, poses[0], 3, tolerance=0.2, orientation_tolerance=0.5)
    planar = cases.two_dof(3)
    eps = float(np.sort(pose_case.cost.diagonal())[50])
    indices = search.marked_set(pose_case, eps, structured=False, chunk_size=1 << 14).indices()
    best = classical.exhaustive(pose_case, chunk_size=1 << 14)
    planar_ref = search.marked_set(planar, 0.05, structured=False, chunk_size=500).indices()
    if kind == "dask":
        pytest.importorskip("distributed")
    with ProcessPoolExecutor(2) if kind == "processes" else local_dask_cluster(2) as where:
        pool = where if kind == "processes" else where.get_executor()
        ms = search.marked_set(pose_case, eps, structured=False, chunk_size=1 << 14, executor=pool)
        split = search.marked_set(pose_case, eps, executor=pool)
        ex = classical.exhaustive(pose_case, chunk_size=1 << 14, executor=pool)
        two = search.marked_set(planar, 0.05, structured=False, chunk_size=500, executor=pool)
        if kind == "dask":  # processes of one thread each
            assert len(where.scheduler_info()["workers"]) == 2
    assert kind == "processes" or where.status == "closed"
    for got, want in ((ms, indices), (split, indices), (two, planar_ref)):
        np.testing.assert_array_equal(got.indices(), want)
    assert (ex.grid_index, ex.marked, ex.cost) == (best.grid_index, best.marked, best.cost)


CORE = "encoding kinematics cost problem cases budget sweep cache plotting report paper".split()


def _functions(module):
    for obj in vars(module).values():
        if inspect.isfunction(obj):
            yield obj
        elif inspect.isclass(obj):
            yield from (m for m in vars(obj).values() if inspect.isfunction(m))


def test_no_function_takes_force_or_progress_and_no_chapter_turns_one_on():
    for name in CORE:
        for fn in _functions(importlib.import_module(f"qkinlib.{name}")):
            keywords = {"force", "progress"} & set(inspect.signature(fn).parameters)
            assert fn.__name__ in ("map_blocks", "imap_blocks", "require_time") or not keywords
    for info in pkgutil.walk_packages(qkinlib.__path__, "qkinlib."):
        for fn in _functions(importlib.import_module(info.name)):
            default = inspect.signature(fn).parameters.get("progress")
            assert default is None or default.default in (False, None, default.empty), fn
    for path in sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            source = "".join(cell["source"]).replace(" ", "")
            assert "progress=True" not in source and "QKINLIB_PROGRESS" not in source, path.name
            assert "sweep.progress(" not in source, path.name
