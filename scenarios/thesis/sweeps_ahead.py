"""A study's next sweeps set up and run while the main process reads back the previous one.

Run one after another, each sweep of a study ends with its workers idle while the main process
writes its table, reads it back and sets up the next sweep (parses its file, scans its folder,
plans its batches): with ≈30 short sweeps per study, a fifth to a quarter of the workers' time. Inside
`sweeps_ahead`, `start_study_sweep` hands a sweep to one of the `SWEEPS_AHEAD` threads of this process
and returns a future of its `scenarios.thesis.sweeps.StudySweep`: a study starts the sweeps it knows
before it reads the first, and their batches reach the command's pool
(`scenarios.sweep.executors.shared_workers`) while the main process still works on the previous
one. Outside the block a sweep runs at once, as `scenarios.thesis.sweeps.run_study_sweep` does.

Each sweep is the same `scenarios.sweep.engine.run_sweep` call into its own folder, its cases the
same batches (the plan depends on the cases and the pool's worker count only): the results are
those of the sweeps run one by one, and an interrupted study resumes from what its sweeps stored.
A sweep's failure (``RuntimeError`` naming its failed cases) is raised where its result is asked
for. When the block ends on an exception (SIGTERM and SIGHUP raise `scenarios.sweep.engine.SweepInterrupted`
as in a sweep), the sweeps not yet started are dropped and the running ones stopped: what their
batches finished is stored (after a Ctrl-C, which the workers see too, within `STOP_WAIT_S`), the
pool is ended with its running batches, then the exception is raised on. The pool's workers are
started before the threads: a process forked beside a running thread could inherit a lock it holds.
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from scenarios.sweep.engine import interrupt_on_signals
from scenarios.sweep.executors import shared_pool
from scenarios.thesis.sweeps import StudySettings, StudySweep, run_study_sweep

#: Sweeps running at once: two may be in their serial ends (table written, read back) at the same time,
#: a third keeps the workers busy meanwhile (more only queue more batches).
SWEEPS_AHEAD = 3
#: How long [s] the sweeps running at a Ctrl-C may take to store what their batches finished.
STOP_WAIT_S = 2.0
#: The threads of the block running now and the sweeps handed to them.
_ACTIVE: dict[str, Any] = {}


@contextmanager
def sweeps_ahead() -> Iterator[None]:
    """While the block runs, `start_study_sweep` runs sweeps on `SWEEPS_AHEAD` threads (module notes)."""
    if "threads" in _ACTIVE:
        yield
        return
    pool = shared_pool()
    if pool is not None:
        pool.start()  # forked now, before the threads: a worker forked later could copy a lock a thread holds
    # What every sweep imports, imported once here: threads importing one module wait on each other.
    import xarray  # noqa: F401

    import scenarios.sweep.table  # noqa: F401
    threads = _ACTIVE["threads"] = cf.ThreadPoolExecutor(SWEEPS_AHEAD, thread_name_prefix="study-sweep")
    running: list[cf.Future] = []
    _ACTIVE["running"] = running
    try:
        with interrupt_on_signals():  # SIGTERM, SIGHUP: as Ctrl-C, in this (the main) thread
            yield
    except BaseException as exc:
        threads.shutdown(wait=False, cancel_futures=True)  # the sweeps not started are dropped
        # Ctrl-C reaches the workers too: give their batches a moment to hand back what they finished.
        _, late = cf.wait(running, timeout=STOP_WAIT_S if type(exc) is KeyboardInterrupt else 0.0)
        if late and pool is not None:
            pool.close(now=True)  # its running batches end (no new worker forked beside the threads)
        raise
    finally:
        _ACTIVE.clear()
        threads.shutdown(wait=True)


def start_study_sweep(name: str, data: Mapping[str, Any], settings: StudySettings) -> cf.Future[StudySweep]:
    """Start `scenarios.thesis.sweeps.run_study_sweep` ``(name, data, settings)``; its future.

    In a `sweeps_ahead` block the sweep runs on one of its threads (``data`` is read there: the
    caller must not change it afterwards); outside, it runs now and the future is done.
    """
    threads = _ACTIVE.get("threads")
    if threads is not None:
        fut = threads.submit(run_study_sweep, name, data, settings)
        _ACTIVE["running"].append(fut)
        return fut
    fut: cf.Future[StudySweep] = cf.Future()
    try:
        fut.set_result(run_study_sweep(name, data, settings))
    except Exception as exc:
        fut.set_exception(exc)
    return fut
