"""Worker processes: the one pool helper of the tool, with each worker's BLAS pinned to one thread.

Every parallel piece of work (the moving-load fast path's `sweep_peaks`, the EN 1991-2 check,
the sweep engine's local executor, the reduction study) runs in a `process_pool`. The processes
are the parallelism: with OpenBLAS's default of one thread per core in each worker, the
workers' small dense solves wait on each other (measured: a 117-DOF frame's eigenproblem took 30
times its 2 ms on 2 cores, a 101×101 reduced step's solve 8.7 ms instead of 0.27 ms).

Each worker starts in `_start_worker`, the one place where a worker is set up before the
caller's initializer runs: BLAS is pinned there (`limit_blas_threads`); whatever else a worker
must do at start (end with its parent, close inherited descriptors) belongs there too. The start
method is the caller's choice: "fork" (Linux's default: the workers inherit the parent's
modules and caches, and its open files), "spawn" or "forkserver" (fresh interpreters that
inherit no open file or lock of the parent).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

#: Environment variables BLAS libraries read when they are loaded (OpenBLAS, OpenMP builds, MKL).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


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
                               initargs=(initializer, tuple(initargs)))


def _start_worker(initializer: Callable[..., Any] | None, initargs: tuple) -> None:
    """What every worker of `process_pool` does first: pin BLAS to one thread, then the caller's initializer."""
    limit_blas_threads(1)
    if initializer is not None:
        initializer(*initargs)
