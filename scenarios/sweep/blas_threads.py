"""How many threads the BLAS libraries use: one per worker process, since the processes are the parallelism.

With OpenBLAS's default of one thread per core in each worker, the workers' small dense
solves wait on each other: a 117-DOF frame's eigenproblem took 30 times its 2 ms on 2
cores (thesis sweeps) and a 101×101 reduced step's solve 8.7 ms instead of 0.27 ms
(reduction study). `limit_blas_threads` pins them, for forked and spawned workers alike (the
thesis sweeps and the reduction study call it).
"""

from __future__ import annotations

import os

from threadpoolctl import threadpool_info, threadpool_limits

#: Environment variables BLAS libraries read when they are loaded (OpenBLAS, OpenMP builds, MKL).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def limit_blas_threads(n: int = 1) -> list[str]:
    """Pin this process's BLAS libraries to ``n`` threads, those loaded now and those loaded later.

    Loaded libraries are set through `threadpoolctl`; the `BLAS_THREAD_VARIABLES` not already
    set are set to ``n`` so that a library loaded afterwards, and every child process (forked
    or spawned), starts with ``n``. Call it in the parent before forking workers, or as the
    ``initializer`` of a spawned pool (this module imports no BLAS, so it runs before numpy
    loads in the child).

    Parameters
    ----------
    n : int
        Threads per library, ≥ 1.

    Returns
    -------
    list of str
        Paths of the BLAS libraries set now.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    for k in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(k, str(n))
    threadpool_limits(limits=n, user_api="blas")
    return [lib["filepath"] for lib in threadpool_info() if lib["user_api"] == "blas"]
