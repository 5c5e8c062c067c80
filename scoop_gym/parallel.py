"""Run one picklable function over many tasks: in this process, a local process pool, or Ray.

:func:`run_tasks` yields ``(index, result)`` as results come back, whatever the backend, so
a caller that stores results by index (or appends them to a resumable log) gets the same
results from every backend. Tasks go out in chunks of ``chunk`` items to amortize the
per-task overhead; a chunk's results come back together, once, when the whole chunk is done.

A worker process that dies (killed, out of memory, a crash in PyBullet) costs a retry, not
the run, on both backends: up to ``retries`` times, the chunks that had not come back are
run again. With Ray (the ``ray`` extra) each chunk is a Ray task that needs one CPU and Ray
retries it; the local pool, which breaks as a whole when one of its processes dies, is
replaced by a fresh one that gets every chunk not yet returned. An exception raised by ``fn``
is not retried: it is passed on. A retried chunk is run again from its first item, and only
the attempt that finishes returns results, so a dead worker loses no result and repeats none.
"""

from __future__ import annotations

import multiprocessing
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

BACKENDS = ("process", "ray")
RAY_HINT = "backend 'ray' needs Ray: pip install 'scoop_gym[ray]'"


def check_backend(backend: str) -> None:
    """Raise ``ValueError`` for a backend name not in :data:`BACKENDS`."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; valid: {', '.join(BACKENDS)}")


def _run_chunk(fn: Callable[[Any], Any], items: Sequence[Any]) -> list[Any]:
    return [fn(item) for item in items]


def _chunks(tasks: Sequence[Any], chunk: int) -> list[tuple[int, list[Any]]]:
    """``(first index, items)`` of consecutive chunks of at most ``chunk`` tasks."""
    return [(start, list(tasks[start:start + chunk])) for start in range(0, len(tasks), chunk)]


def run_tasks(fn: Callable[[Any], Any], tasks: Sequence[Any], workers: int = 1, backend: str = "process",
              address: str | None = None, chunk: int = 1, retries: int = 3) -> Iterator[tuple[int, Any]]:
    """Yield ``(i, fn(tasks[i]))`` for every task, in the order the results come back.

    Args:
        fn: a picklable function of one task (a module-level function, or a picklable callable).
        tasks: picklable arguments of ``fn``.
        workers: processes of the local pool, or CPUs of a local Ray instance. With the process
            backend, 1 (or a single task) runs the tasks here, in order.
        backend: ``"process"`` or ``"ray"``.
        address: with ``backend="ray"``, the cluster to join (``"auto"``: the running one,
            ``"ray://host:10001"``); None starts a local Ray instance with ``workers`` CPUs and
            shuts it down afterwards. A Ray already initialized in this process is used as it is.
        chunk: tasks per pool or Ray task.
        retries: how many times the chunks of a worker that died are run again (then
            ``BrokenProcessPool``, or Ray's ``WorkerCrashedError``, is raised).

    Raises:
        ValueError: an unknown backend, ``workers`` or ``chunk`` below 1, or Ray not installed.

    Stopping early (``close()``, or an exception in the caller's loop) cancels the tasks not
    yet started.
    """
    check_backend(backend)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if chunk < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk}")
    if not tasks:
        return
    if backend == "ray":
        yield from _ray_tasks(fn, tasks, workers, address, chunk, retries)
    elif workers == 1 or len(tasks) == 1:
        for i, task in enumerate(tasks):
            yield i, fn(task)
    else:
        yield from _pool_tasks(fn, tasks, workers, chunk, retries)


def _pool_context():
    """The pool's start method: fork, unless Ray runs in this process.

    A child forked from a process with Ray's gRPC threads crashes (SIGSEGV) when it frees their state, so with
    Ray initialized the workers come from a fresh forkserver instead.
    """
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        return multiprocessing.get_context("forkserver")
    return None


def _pool_tasks(fn, tasks, workers: int, chunk: int, retries: int) -> Iterator[tuple[int, Any]]:
    remaining = dict(_chunks(tasks, chunk))  # first index -> items, until the chunk's results are out
    for attempt in range(retries + 1):
        try:
            yield from _pool_pass(fn, remaining, workers)
            return
        except BrokenProcessPool:
            if attempt == retries:
                raise
            warnings.warn(f"a pool worker died; running the {len(remaining)} chunk(s) it left in a new pool "
                          f"(retry {attempt + 1} of {retries})", RuntimeWarning, stacklevel=2)


def _pool_pass(fn, remaining: dict[int, list[Any]], workers: int) -> Iterator[tuple[int, Any]]:
    """One process pool over the chunks in ``remaining``; each chunk leaves it once its results are yielded."""
    with ProcessPoolExecutor(max_workers=workers, mp_context=_pool_context()) as pool:
        pending = {pool.submit(_run_chunk, fn, items): start for start, items in remaining.items()}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    start = pending.pop(future)
                    results = future.result()  # BrokenProcessPool when a worker died
                    del remaining[start]
                    for offset, result in enumerate(results):
                        yield start + offset, result
        finally:
            for future in pending:
                future.cancel()


def _ray_tasks(fn, tasks, workers: int, address: str | None, chunk: int, retries: int) -> Iterator[tuple[int, Any]]:
    try:
        import ray
    except ImportError:
        raise ValueError(RAY_HINT) from None
    started = not ray.is_initialized()
    if started:
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=retries)(_run_chunk)
        fn_ref = ray.put(fn)  # sent once, not with every chunk
        pending = {remote.remote(fn_ref, items): start for start, items in _chunks(tasks, chunk)}
        try:
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                start = pending.pop(done[0])
                for offset, result in enumerate(ray.get(done[0])):
                    yield start + offset, result
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
    finally:
        if started:
            ray.shutdown()
