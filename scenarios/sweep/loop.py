"""The engine's loop over the batches of one sweep: submit, collect, store, watch (`scenarios.sweep.engine`).

At most `IN_FLIGHT_PER_WORKER` batches per worker are in flight. A finished batch's records are
stored at once (`scenarios.sweep.store.write_batch`). When no batch has finished for
`WATCHDOG_POLL_S`, the loop looks at the running batches' time limits (a local worker past it is
killed, its batch recorded as failed, the others rerun on a fresh pool; a Dask batch is cancelled)
and at the Dask cluster (no worker for ``no_worker_timeout_s``, or no scheduler: stop with a message
naming it and the stored cases).
"""

from __future__ import annotations

import concurrent.futures as cf
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from scenarios.files.sweep_file import SweepFile
from scenarios.sweep import case as sweep_case
from scenarios.sweep.executors import DaskExecutor, LocalPool, scheduler_lost
from scenarios.sweep.plan import Task
from scenarios.sweep.store import ERROR, write_batch

#: Batches kept in flight per worker: enough to hide the hand-over latency, few enough that
#: pending work (and its memory) stays bounded.
IN_FLIGHT_PER_WORKER = 2
#: With no result for this long [s] the loop looks at the time limits and the Dask workers.
WATCHDOG_POLL_S = 5.0
#: A Dask cluster without a worker for this long [s] ends the sweep (stored cases kept).
NO_WORKER_TIMEOUT_S = 60.0


class BatchLoop:
    """The loop of one sweep (module notes) over an executor of `scenarios.sweep.executors`."""

    def __init__(self, sweep: SweepFile, out: Path, executor: Any, f_max: float | None,
                 on_record: Callable[[dict[str, Any]], None] | None, bar: Any, no_worker_timeout_s: float,
                 scheduler: str | None) -> None:
        self.sweep, self.out, self.executor, self.f_max = sweep, out, executor, f_max
        self.on_record, self.bar = on_record, bar
        self.no_worker_timeout_s, self.scheduler = no_worker_timeout_s, scheduler
        self.in_flight: dict[cf.Future, tuple[Task, float]] = {}
        self.n_run = 0
        self._no_worker_since: float | None = None
        self._watched = time.perf_counter()

    def submit(self, task: Task) -> None:
        try:
            fut = self.executor.submit(sweep_case.run_task, self.sweep, task.cases, self.f_max)
        except KeyboardInterrupt as exc:  # Ctrl-C inside a batch run in this process: keep what it finished
            self.store(getattr(exc, "records", []))
            raise
        self.in_flight[fut] = (task, time.time())

    def store(self, records: list[dict[str, Any]]) -> None:
        if not records:
            return
        write_batch(self.out, records)
        for rec in records:
            if self.on_record is not None:
                self.on_record(rec)
        self.n_run += len(records)
        self.bar.update(len(records))

    def failed(self, task: Task, why: str) -> None:
        self.store([{"case_id": c.case_id, "index": list(c.index), "params": c.params, "status": ERROR,
                     "error": why, "wall_time_s": 0.0, "row": {}, "arrays": {}} for c in task.cases])

    def loop(self, tasks: Iterator[Task]) -> None:
        limit = IN_FLIGHT_PER_WORKER * self.executor.n_workers
        exhausted = False
        while True:
            while not exhausted and len(self.in_flight) < limit:
                task = next(tasks, None)
                if task is None:
                    exhausted = True
                    break
                self.submit(task)
            if not self.in_flight:
                return
            done, _ = cf.wait(list(self.in_flight), timeout=WATCHDOG_POLL_S, return_when=cf.FIRST_COMPLETED)
            for fut in done:
                task, _ = self.in_flight.pop(fut)
                self.collect(fut, task)
            if not done or time.perf_counter() - self._watched >= WATCHDOG_POLL_S:
                self._watched = time.perf_counter()  # also while others finish: a frozen batch is found in time
                self.watch()

    def collect(self, fut: cf.Future, task: Task) -> None:
        getattr(self.executor, "keys", {}).pop(fut, None)
        try:
            records = fut.result()
        except cf.CancelledError:
            return
        except KeyboardInterrupt as exc:  # Ctrl-C in a worker: what its batch finished is kept
            self.store(getattr(exc, "records", []))
            raise
        except cf.process.BrokenProcessPool as exc:
            raise RuntimeError(f"a worker process died ({exc}); {self._stored()}, rerun to resume") from None
        except Exception as exc:  # the batch itself failed (could not be sent, a lost scheduler): its cases
            if isinstance(self.executor, DaskExecutor) and scheduler_lost(exc):
                raise RuntimeError(f"the Dask scheduler {self.scheduler} is gone ({type(exc).__name__}: {exc}); "
                                   f"{self._stored()}; start it again and rerun to resume") from None
            self.failed(task, f"{type(exc).__name__}: {exc}")
            return
        self.store(records)

    def watch(self) -> None:
        """No batch finished for a while: give up on batches past their time limit, look for Dask workers."""
        now = time.time()
        if isinstance(self.executor, LocalPool):
            started = self.executor.started()
            late = [(fut, task, started[self.executor.keys[fut]]) for fut, (task, _) in self.in_flight.items()
                    if self.executor.keys.get(fut) in started
                    and now - started[self.executor.keys[fut]][1] > task.limit_s]
            if late:
                self._restart_without(late)
            return
        if isinstance(self.executor, DaskExecutor):
            for fut, (task, submitted) in list(self.in_flight.items()):
                # The clock runs from submission: a batch may first wait behind the others in flight.
                if now - submitted > task.limit_s * (1 + IN_FLIGHT_PER_WORKER):
                    self.executor.cancel(fut)
                    del self.in_flight[fut]
                    self.failed(task, f"no result within {task.limit_s * (1 + IN_FLIGHT_PER_WORKER):.0f} s of its "
                                      "submission (a frozen or lost Dask worker?); recorded as failed, "
                                      "--retry-failed runs it again")
            try:
                alive = self.executor.alive()
            except Exception as exc:  # noqa: BLE001 - the scheduler is gone
                raise RuntimeError(f"the Dask scheduler {self.scheduler} does not answer ({type(exc).__name__}: "
                                   f"{exc}); {self._stored()}; start it again and rerun to resume") from None
            if alive > 0:
                self._no_worker_since = None
                return
            self._no_worker_since = self._no_worker_since or time.perf_counter()
            if time.perf_counter() - self._no_worker_since >= self.no_worker_timeout_s:
                raise RuntimeError(f"the Dask scheduler {self.scheduler} has had no worker for "
                                   f"{self.no_worker_timeout_s:g} s; {self._stored()}; start workers and rerun "
                                   "to resume")

    def _restart_without(self, late: list) -> None:
        """Kill the workers of the ``late`` batches, record those as failed, rerun the others on a fresh pool."""
        for _, _, (pid, _) in late:
            self.executor.kill(pid)
        cf.wait(list(self.in_flight), timeout=30)  # every future of the broken pool ends
        late_futs = {fut for fut, _, _ in late}
        again = []
        for fut, (task, _) in list(self.in_flight.items()):
            if fut in late_futs:
                pid, t0 = next(p for f, _, p in late if f is fut)
                self.failed(task, f"no result after {time.time() - t0:.0f} s, beyond its time limit of "
                                  f"{task.limit_s:.0f} s (estimated {task.cost_s:.2g} s): its worker (PID {pid}) "
                                  "froze or stopped and was ended; recorded as failed, --retry-failed runs it again")
            elif fut.done() and not fut.cancelled() and fut.exception() is None:
                self.store(fut.result())
            else:
                again.append(task)
        self.in_flight.clear()
        self.executor.restart()
        for task in again:
            self.submit(task)

    def store_finished(self, wait_s: float = 0.0) -> None:
        """Store the batches that finished, and what interrupted batches finished (on an interruption).

        ``wait_s``: how long to wait for running batches to end (Ctrl-C interrupts the workers too).
        """
        if wait_s > 0 and self.in_flight:
            cf.wait(list(self.in_flight), timeout=wait_s)
        for fut in list(self.in_flight):
            if fut.done() and not fut.cancelled():
                try:
                    self.store(fut.result())
                except KeyboardInterrupt as exc:
                    self.store(getattr(exc, "records", []))
                except BaseException:  # noqa: B036 - already stopping; a second failure adds nothing
                    pass
            fut.cancel()
        self.in_flight.clear()

    def _stored(self) -> str:
        return f"{self.n_run} case(s) of this run are stored in {self.out / 'cases'}"


