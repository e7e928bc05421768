"""Map ``function(start, stop)`` over the blocks of ``[0, size)`` on any executor, in order."""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from contextvars import ContextVar
from typing import Any

import cloudpickle
from tqdm import tqdm

from .validation import boolean, instance, integer
from .validation import function as _callable

__all__ = ["map_blocks", "imap_blocks", "progress", "local_dask_cluster"]

PROGRESS_ENV = "QKINLIB_PROGRESS"
DEFAULT_PENDING = 32  # blocks in flight: bounds the memory held by results
MAX_SIZE = (1 << 63) - 1  # an int64 index: the grids' largest
# Dask's nanny sets MALLOC_TRIM_THRESHOLD_=65536 (sweeps 3-7x slower); keep glibc's default.
DASK_WORKER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}
_WORKER_CACHE_SIZE = 4
_worker_cache: dict[str, Callable] = {}
_progress: ContextVar[bool | None] = ContextVar("qkinlib_progress", default=None)


@contextlib.contextmanager
def progress(on: bool = True) -> Iterator[None]:
    """Within the block, sweeps of more than one block show a progress bar (or, off, none).

    Examples
    --------
    >>> with progress(False):
    ...     map_blocks(lambda a, b: b - a, 4, block_size=2)
    [2, 2]
    """
    token = _progress.set(boolean(on, "on"))
    try:
        yield
    finally:
        _progress.reset(token)


class InProcessExecutor(Executor):
    """The default executor: runs each submitted call at once, in this process."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # delivered through the future, like any executor
            future.set_exception(exc)
        return future


def check_executor(executor) -> Executor:
    """``executor``, or an :class:`InProcessExecutor` for ``None``."""
    if executor is None:
        return InProcessExecutor()
    what = "concurrent.futures.Executor (e.g. ProcessPoolExecutor, or "
    what += "distributed.Client(...).get_executor() for a Dask cluster) or None"
    return instance(executor, "executor", Executor, what)


def _run_serialized(digest: str, payload: bytes, start: int, stop: int) -> Any:
    fn = _worker_cache.get(digest)
    if fn is None:
        fn = _worker_cache[digest] = cloudpickle.loads(payload)
        while len(_worker_cache) > _WORKER_CACHE_SIZE:
            _worker_cache.pop(next(iter(_worker_cache)))
    return fn(start, stop)


def map_blocks(
    function: Callable[[int, int], Any],
    size: int,
    *,
    block_size: int,
    executor: Executor | None = None,
    desc: str = "sweep",
    max_pending: int = DEFAULT_PENDING,
) -> list:
    """``[function(start, stop) for each block]`` of ``[0, size)`` (deterministic), on ``executor``.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     map_blocks(lambda a, b: b - a, 7, block_size=3, executor=pool)
    [3, 3, 1]
    """
    options = dict(block_size=block_size, executor=executor, desc=desc, max_pending=max_pending)
    return list(imap_blocks(function, size, **options))


def imap_blocks(
    function: Callable[[int, int], Any],
    size: int,
    *,
    block_size: int,
    executor: Executor | None = None,
    desc: str = "sweep",
    max_pending: int = DEFAULT_PENDING,
) -> Iterator:
    """:func:`map_blocks` as an iterator; the arguments are checked at the call.

    Examples
    --------
    >>> list(imap_blocks(lambda a, b: (a, b), 5, block_size=2))
    [(0, 2), (2, 4), (4, 5)]
    """
    _callable(function, "function", "callable (start, stop) -> result")
    size = integer(size, "size", low=0, high=MAX_SIZE)
    blocks = range(0, size, integer(block_size, "block_size", low=1))  # lazy: the starts
    pool, max_pending = check_executor(executor), integer(max_pending, "max_pending", low=1)
    if isinstance(pool, (InProcessExecutor, ThreadPoolExecutor)):
        submit = lambda start, stop: pool.submit(function, start, stop)  # noqa: E731
    else:
        payload = cloudpickle.dumps(function)
        digest = hashlib.sha256(payload).hexdigest()
        submit = lambda start, stop: pool.submit(  # noqa: E731
            _run_serialized, digest, payload, start, stop
        )
    on = _progress.get()
    on = os.environ.get(PROGRESS_ENV, "0") not in ("", "0") if on is None else on
    shown = on and len(blocks) > 1
    bar = tqdm(total=len(blocks), desc=desc, unit="block", disable=not shown)
    return _collect(blocks, submit, max_pending, bar)


def _collect(blocks, submit, max_pending: int, bar) -> Iterator:
    pending: deque[Future] = deque()
    try:
        for i, start in enumerate(blocks):
            pending.append(submit(start, min(start + blocks.step, blocks.stop)))
            while pending and (len(pending) >= max_pending or i == len(blocks) - 1):
                yield pending.popleft().result()
                bar.update()
    finally:
        for future in pending:
            future.cancel()
        bar.close()


@contextlib.contextmanager
def local_dask_cluster(workers: int = 2, *, threads_per_worker: int = 1):
    """A local Dask cluster of worker processes; yields its ``Client`` (shut down on exit).

    Examples
    --------
    >>> with local_dask_cluster(1) as client:
    ...     map_blocks(lambda a, b: b - a, 5, block_size=2, executor=client.get_executor())
    [2, 2, 1]
    """
    import dask
    from distributed import Client, LocalCluster

    workers = integer(workers, "workers", low=1)
    threads_per_worker = integer(threads_per_worker, "threads_per_worker", low=1)
    options = dict(processes=True, dashboard_address=None, silence_logs=logging.ERROR)
    options |= dict(n_workers=workers, threads_per_worker=threads_per_worker)
    with (
        dask.config.set(DASK_WORKER_CONFIG),
        LocalCluster(**options) as cluster,
        Client(cluster) as client,
    ):
        yield client
