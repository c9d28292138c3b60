"""Worker processes: the one pool helper of the tool, with each worker's BLAS pinned to one thread.

Every parallel piece of work (the moving-load fast path's `sweep_peaks`, the EN 1991-2 check,
the sweep engine's local executor, the reduction study) runs in a `process_pool`. The processes
are the parallelism: with OpenBLAS's default of one thread per core in each worker, the
workers' small dense solves wait on each other (measured: a 117-DOF frame's eigenproblem took 30
times its 2 ms on 2 cores, a 101×101 reduced step's solve 8.7 ms instead of 0.27 ms).

Each worker starts in `_start_worker`, the one place where a worker is set up before the
caller's initializer runs: it ends with its parent (`die_with_parent`: the kernel's parent-death
signal on Linux, and a thread that watches the parent's PID everywhere, so that a ``kill -9`` of
the parent leaves no worker behind), closes the descriptors registered by `close_in_workers` (a
sweep folder's lock: a forked worker holding it would lock the folder after its parent is gone),
pins BLAS (`limit_blas_threads`) and keeps the memory it frees for its next arrays
(`retain_freed_memory`). The start method is the caller's choice: "fork" (Linux's
default: the workers inherit the parent's modules and caches, and its open files), "spawn" or
"forkserver" (fresh interpreters that inherit no open file or lock of the parent). `stop_pool`
ends a pool at once, its running tasks included (an interrupted sweep does not wait for them).
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

#: Environment variables BLAS libraries read when they are loaded (OpenBLAS, OpenMP builds, MKL).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: How often a worker's watchdog thread looks whether its parent still lives [s].
PARENT_POLL_S = 1.0
#: ``prctl`` option asking the kernel to signal a process when its parent dies (linux/prctl.h).
PR_SET_PDEATHSIG = 1

#: Descriptors a forked worker closes first (`close_in_workers`).
_CLOSE_IN_WORKERS: set[int] = set()


def close_in_workers(fd: int, *, close: bool = True) -> None:
    """Have every worker started from now on close descriptor ``fd`` (``close=False``: no longer).

    A forked worker inherits the parent's open files; a lock among them (`fcntl.flock` belongs to
    the open file, shared by every copy of its descriptor) would stay held by the worker after
    the parent is gone. Workers started by "spawn" or "forkserver" inherit nothing anyway.
    """
    (_CLOSE_IN_WORKERS.add if close else _CLOSE_IN_WORKERS.discard)(int(fd))


def die_with_parent(parent: int) -> None:
    """End this process when process ``parent`` ends (called first in every worker).

    On Linux the kernel sends SIGKILL on the parent's death (``prctl(PR_SET_PDEATHSIG)``); on
    every system a daemon thread checks the parent PID every `PARENT_POLL_S` and exits when this
    process has been re-parented. A parent already gone ends the process at once.
    """
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass  # no prctl: the watchdog alone
    if os.getppid() != parent:  # died before the request took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="watch-parent", daemon=True).start()


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent:
            os._exit(1)  # no cleanup: the parent that would collect the work is gone


#: ``mallopt`` parameters of glibc (malloc.h) and the values `retain_freed_memory` sets: blocks up to
#: 32 MB (glibc's largest mmap threshold) come from the heap, and freed heap memory is kept.
M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3
RETAINED_MALLOC = ((M_MMAP_THRESHOLD, 32 << 20), (M_TRIM_THRESHOLD, 1 << 30), (M_TOP_PAD, 64 << 20))


def retain_freed_memory() -> bool:
    """Have this process keep the memory numpy frees for its next arrays (glibc's malloc; elsewhere a no-op).

    By default glibc maps every block above its mmap threshold afresh and returns it on free, so a
    process that allocates the same few-MB temporaries run after run (a passage's loads, its FFTs)
    pays a page fault per 4 kB each time: the EN filter of a 21-point HSLM passage took 8.3 ms instead
    of 3.6 ms. Kept, the heap grows to the largest set of temporaries held at once and stays there.

    Returns
    -------
    bool
        Whether every setting was taken.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None)
        return all(libc.mallopt(option, value) == 1 for option, value in RETAINED_MALLOC)
    except (OSError, AttributeError):
        return False  # not glibc


def limit_blas_threads(n: int = 1) -> list[str]:
    """Pin this process's BLAS libraries to ``n`` threads, those loaded now and those loaded later.

    Loaded libraries are set through `threadpoolctl`; the `BLAS_THREAD_VARIABLES` not already
    set are set to ``n`` so that a library loaded afterwards, and every child process, starts
    with ``n``.

    Parameters
    ----------
    n : int
        Threads per library, ≥ 1.

    Returns
    -------
    list of str
        Paths of the BLAS libraries set now.
    """
    from threadpoolctl import threadpool_info, threadpool_limits

    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    for k in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(k, str(n))
    threadpool_limits(limits=n, user_api="blas")
    return [lib["filepath"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def process_pool(
    workers: int,
    *,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple = (),
    start_method: str | None = None,
) -> ProcessPoolExecutor:
    """A `concurrent.futures.ProcessPoolExecutor` of ``workers`` processes, each started by `_start_worker`.

    Parameters
    ----------
    workers : int
        Worker processes, ≥ 1.
    initializer, initargs
        Run in each worker after its BLAS is pinned (e.g. to hold a model every task uses).
    start_method : {"fork", "spawn", "forkserver"}, optional
        `multiprocessing` start method; None: the platform's default.

    A worker that dies makes the pool's futures fail with ``BrokenProcessPool`` (the callers
    stop with a message and keep what finished).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    context = multiprocessing.get_context(start_method) if start_method is not None else None
    return ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_start_worker,
                               initargs=(os.getpid(), initializer, tuple(initargs)))


def report_queue(start_method: str | None = None) -> Any:
    """A queue the workers of a `process_pool` of ``start_method`` can put small messages on for the parent
    (`multiprocessing.SimpleQueue`; give it to the workers through the pool's initializer)."""
    return multiprocessing.get_context(start_method).SimpleQueue()


def worker_pids(pool: ProcessPoolExecutor) -> list[int]:
    """PIDs of ``pool``'s live worker processes (started on the first submission)."""
    procs = getattr(pool, "_processes", None) or {}  # the executor's own table of its processes
    return [p.pid for p in list(procs.values()) if p.pid is not None and p.is_alive()]


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """End ``pool`` now: pending tasks cancelled, running ones killed with their workers (SIGKILL).

    What a running task had computed is lost; callers store what finished before calling it.
    """
    for pid in worker_pids(pool):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass  # already gone
    pool.shutdown(wait=True, cancel_futures=True)


def _start_worker(parent: int, initializer: Callable[..., Any] | None, initargs: tuple) -> None:
    """What every worker of `process_pool` does first: end with ``parent``, close the descriptors of
    `close_in_workers`, pin BLAS to one thread, keep freed memory, then the caller's initializer."""
    die_with_parent(parent)
    for fd in tuple(_CLOSE_IN_WORKERS):
        try:
            os.close(fd)
        except OSError:
            pass  # not inherited (spawn) or already closed
    _CLOSE_IN_WORKERS.clear()
    limit_blas_threads(1)
    retain_freed_memory()
    if initializer is not None:
        initializer(*initargs)
