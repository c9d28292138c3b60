"""Where the sweep engine's batches run: this process, a pool of local processes, or a Dask cluster.

All three offer the `concurrent.futures` interface (``submit`` → future), so the engine's loop is
one. What differs is what can go wrong and what can be done about it:

* `SerialExecutor` runs each batch at submission, BLAS on one thread meanwhile (as in a worker).
* `LocalPool` (`fe_frame.parallel.process_pool`): workers end with the engine's process and never
  hold the sweep folder's lock; each batch reports its start and its worker's PID (a queue), so a
  batch over its time limit is found, its worker killed and the pool restarted (`restart`), while a
  worker that dies on its own breaks the pool (the engine stops with a message).
* `DaskExecutor` (dask.distributed's ``Client.get_executor``): a batch is timed from its
  submission, a late one cancelled; the live-worker count tells a cluster without workers, and a
  lost scheduler is named (`scheduler_lost`).
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import queue
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from fe_frame.parallel import process_pool, report_queue, stop_pool

#: The queue a local worker reports the start of each batch to (set by `_init_worker`).
_STARTS: dict[str, Any] = {}
#: The pool of the command running now (`shared_workers`), used by every sweep it runs.
_SHARED: dict[str, LocalPool] = {}


class SerialExecutor:
    """The executor interface, running each batch at submission in this process (BLAS on one thread)."""

    n_workers = 1

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        from threadpoolctl import threadpool_limits

        fut: cf.Future = cf.Future()
        try:
            with threadpool_limits(limits=1, user_api="blas"):  # multi-threaded BLAS on 2 cores: 80× slower
                fut.set_result(fn(*args))
        except Exception as exc:
            fut.set_exception(exc)
        return fut

    def started(self) -> dict[int, tuple[int, float]]:
        return {}

    def close(self, *, now: bool = False) -> None:
        pass


def _init_worker(starts: Any) -> None:
    _STARTS["queue"] = starts


def reported(key: int, fn: Callable, *args: Any) -> Any:
    """Run ``fn(*args)`` in a local worker after telling the engine that batch ``key`` starts here."""
    q = _STARTS.get("queue")
    if q is not None:
        q.put((key, os.getpid(), time.time()))
    return fn(*args)


class LocalPool:
    """A `fe_frame.parallel.process_pool` of ``workers`` processes that can be restarted without its frozen worker."""

    def __init__(self, workers: int) -> None:
        self.n_workers = workers
        self._starts = report_queue()
        self._pool = process_pool(workers, initializer=_init_worker, initargs=(self._starts,))
        self._running: dict[int, tuple[int, float]] = {}
        self._seq = 0
        self.keys: dict[cf.Future, int] = {}

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        self._seq += 1
        fut = self._pool.submit(reported, self._seq, fn, *args)
        self.keys[fut] = self._seq
        return fut

    def started(self) -> dict[int, tuple[int, float]]:
        """Batch key → (worker PID, start time [s since the epoch]) of every batch started so far."""
        while not self._starts.empty():
            key, pid, t0 = self._starts.get()
            self._running[key] = (pid, t0)
        return self._running

    def kill(self, pid: int) -> None:
        """Kill worker ``pid`` (a frozen one); the pool breaks and must be `restart`-ed."""
        import signal

        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def restart(self) -> None:
        """A fresh pool in place of a broken one (its futures have all failed)."""
        stop_pool(self._pool)
        self._pool = process_pool(self.n_workers, initializer=_init_worker, initargs=(self._starts,))
        self._running.clear()
        self.keys.clear()

    def close(self, *, now: bool = False) -> None:
        """Shut the pool down (``now``: kill the workers, running batches and all)."""
        if now:
            stop_pool(self._pool)
        else:
            self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """dask.distributed's executor for the cluster at ``scheduler``, with its live-worker count."""

    def __init__(self, scheduler: str) -> None:
        try:
            from dask.distributed import Client
        except ImportError as exc:  # pragma: no cover - dask is a declared dependency
            raise ValueError(f"--scheduler {scheduler!r} needs dask.distributed: {exc}") from None
        self.scheduler = scheduler
        self._client = Client(scheduler, timeout=30)
        self.n_workers = max(1, sum(self._client.nthreads().values()))
        self._executor = self._client.get_executor(pure=False)

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        return self._executor.submit(fn, *args)

    def started(self) -> dict[int, tuple[int, float]]:
        return {}

    def alive(self) -> int:
        """Workers the scheduler knows now."""
        return len(self._client.nthreads())

    def cancel(self, fut: cf.Future) -> None:
        fut.cancel()

    def close(self, *, now: bool = False) -> None:
        try:
            self._client.close(timeout=10 if now else 30)
        except (OSError, TimeoutError, RuntimeError, queue.Empty):
            pass  # a lost scheduler: nothing left to close


def scheduler_lost(exc: BaseException) -> bool:
    """Whether ``exc`` (raised by a Dask future or client) means the connection to the scheduler is gone."""
    try:
        from distributed.comm.core import CommClosedError
    except ImportError:  # pragma: no cover - dask is a declared dependency
        return False
    lost = (CommClosedError, ConnectionError, TimeoutError, EOFError)
    return isinstance(exc, lost) or "ConnectionPool" in str(exc) or isinstance(exc.__cause__, lost)


@contextmanager
def shared_workers(workers: int) -> Iterator[None]:
    """While the block runs, every sweep with ``workers`` local workers uses one pool, started once.

    A command that runs many sweeps (``vsi report thesis``: dozens) starts its workers once, and
    they keep their cached structure models from one sweep to the next.
    """
    if workers < 2 or "pool" in _SHARED:
        yield
        return
    pool = _SHARED["pool"] = LocalPool(workers)
    try:
        yield
    finally:
        del _SHARED["pool"]
        pool.close()


def shared_pool() -> LocalPool | None:
    """The pool of `shared_workers` running now (None outside it or with fewer than two workers)."""
    return _SHARED.get("pool")


def make_executor(workers: int, scheduler: str | None) -> tuple[SerialExecutor | LocalPool | DaskExecutor, bool]:
    """(executor, whether the sweep owns it): this process for ``workers`` = 1, the command's pool
    (`shared_workers`) or a `LocalPool` of ``workers`` processes, or the Dask cluster at ``scheduler``."""
    if scheduler is not None:
        return DaskExecutor(scheduler), True
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if workers == 1:
        return SerialExecutor(), True
    shared = _SHARED.get("pool")
    if shared is not None and shared.n_workers == workers:
        return shared, False
    return LocalPool(workers), True
