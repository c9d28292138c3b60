"""The sweep engine: plan tasks, run them in parallel (local processes or Dask), store each case.

`run_sweep` runs every case of a `SweepFile` (format: `scenarios.files.sweep_file`) and writes
into the output folder:

* ``cases/<case_id>.json`` (+ ``.npz`` for kept arrays), one per case, written as soon as
  the case finishes (atomically: a file is complete or absent). A rerun skips the cases
  whose file exists, so an interrupted sweep resumes where it stopped; a failing case is
  stored with status "error" and its message (``retry_failed`` runs it again).
* ``sweep.toml`` (the sweep file as given), ``manifest.json`` (software version, git
  commit, axes, counts, times), and the table (`scenarios.sweep.table`).

Cases run in a pool of processes (`fe_frame.parallel.process_pool`, one BLAS thread each, 2 by
default), serially in this process for ``workers=1``, or on a Dask cluster given a
scheduler address (dask.distributed's concurrent.futures interface, so the loop is one).
At most a few tasks per worker are in flight: memory stays flat however many cases.
Moving-force trains run on the moving-load fast path (`scenarios.sweep.case.case_backend`);
swept over spacing or car count they are grouped, one task per group, so that a worker
builds the structure's modal model once for all of them.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

from fe_frame.io_safety import claim, make_folder, write_text
from fe_frame.parallel import process_pool
from fe_frame.vehicles.models import MovingForce
from scenarios.files.sweep_file import Case, SweepFile
from scenarios.files.sweep_params import STRUCTURE_AXES, TRAIN_ONLY
from scenarios.sweep import case as sweep_case
from scenarios.sweep.case import spectrum_f_max
from scenarios.sweep.store import (
    DAMAGED,
    ERROR,
    read_case,
    software_version,
    stored_status,
    sweep_lock,
    write_case,
)

#: Tasks kept in flight per worker: enough to hide the hand-over latency, few enough that
#: pending work (and its memory) stays bounded.
IN_FLIGHT_PER_WORKER = 4

#: What a sweep writes into its folder (`fe_frame.io_safety.claim`): a folder without the tool's marker
#: holding one of them is someone else's (the lock is refused as a link by `scenarios.sweep.store.sweep_lock`).
SWEEP_FILES = ("sweep.csv", "sweep.nc", "speeds.csv", "mean_dmf.csv", "sweep.toml", "manifest.json", "cases",
               "cases/index.csv")

#: With no result for this long [s] the engine asks the executor whether any worker is left.
WATCHDOG_POLL_S = 5.0
#: A Dask cluster without a worker for this long [s] ends the sweep (stored cases kept).
NO_WORKER_TIMEOUT_S = 60.0

@dataclass(frozen=True)
class SweepSummary:
    """What a `run_sweep` call did.

    Attributes
    ----------
    out : Path
        Output folder.
    n_cases : int
        Cases in the sweep.
    n_run : int
        Cases run by this call (the others were already stored).
    n_ok, n_failed : int
        Stored cases with status "ok" / "error" after this call.
    wall_time_s : float
    table : dict
        Paths of the written table files (see `scenarios.sweep.table.write_table`).
    damaged : tuple of str
        Case files found damaged (do not read back whole) and recomputed by this call: "<id>: why".
    """

    out: Path
    n_cases: int
    n_run: int
    n_ok: int
    n_failed: int
    wall_time_s: float
    table: dict
    damaged: tuple[str, ...] = ()


# --- planning ----------------------------------------------------------------------------


def uses_superposition(sweep: SweepFile) -> bool:
    """Whether moving-force cases that differ only in their train are grouped into one task.

    "auto": the train is made of moving forces and spacing or cars is an axis; "on":
    always (moving forces required); "off": never.
    """
    mode = sweep.options.superposition
    if mode == "off":
        return False
    forces = all(isinstance(v, MovingForce) for v in sweep.scenario.train.vehicles)
    if mode == "on":
        return forces
    return forces and any(a.name in TRAIN_ONLY and len(a.values) > 1 for a in sweep.axes)


def plan_tasks(sweep: SweepFile, pending: Callable[[Case], bool]) -> Iterator[tuple[tuple[Case, ...], bool]]:
    """Tasks (cases, superposed) covering every case for which ``pending(case)`` is true, lazily.

    Without superposition each case is a task. With it, the cases that share every
    parameter but spacing and cars form one task. Tasks are issued with the axes that
    change the structure (geometry, crack) varying slowest, so that a worker's cached
    structure model serves many cases in a row; the table is in grid order regardless.
    """
    axes = sweep.axes
    grouped = uses_superposition(sweep)
    inner = [i for i, a in enumerate(axes) if grouped and a.name in TRAIN_ONLY]
    rest = [i for i in range(len(axes)) if i not in inner]
    outer = sorted(rest, key=lambda i: axes[i].name not in STRUCTURE_AXES)  # stable: file order otherwise
    shape = sweep.shape
    for o in product(*(range(shape[i]) for i in outer)):
        group = []
        for n in product(*(range(shape[i]) for i in inner)):
            index = [0] * len(axes)
            for i, v in zip(outer, o):
                index[i] = v
            for i, v in zip(inner, n):
                index[i] = v
            case = sweep.case(tuple(index))
            if pending(case):
                group.append(case)
        if not group:
            continue
        if grouped:
            yield tuple(group), True
        else:
            yield (group[0],), False


# --- execution ---------------------------------------------------------------------------


class _Serial:
    """The executor interface, running each task at submission in this process."""

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args))
        except Exception as exc:
            fut.set_exception(exc)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        pass


def _executor(workers: int, scheduler: str | None) -> tuple[Any, int, Callable[[], None], Callable[[], int] | None]:
    """(executor, worker count, close, live-worker count or None) for local processes, this process, or Dask.

    Only Dask needs the live count: a process pool fails its futures when a worker dies
    (BrokenProcessPool), while a Dask future waits for a worker that may never come.
    """
    if scheduler is not None:
        try:
            from dask.distributed import Client
        except ImportError as exc:  # pragma: no cover - dask is a declared dependency
            raise ValueError(f"--scheduler {scheduler!r} needs dask.distributed: {exc}") from None
        client = Client(scheduler, timeout=30)
        n = max(1, sum(client.nthreads().values()))
        return client.get_executor(pure=False), n, client.close, lambda: len(client.nthreads())
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    if workers == 1:
        return _Serial(), 1, lambda: None, None
    pool = process_pool(workers)
    return pool, workers, lambda: pool.shutdown(wait=True, cancel_futures=True), None


def run_sweep(
    sweep: SweepFile,
    out: str | Path,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool = True,
    retry_failed: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    no_worker_timeout_s: float = NO_WORKER_TIMEOUT_S,
) -> SweepSummary:
    """Run every case of ``sweep`` not yet stored in ``out``; write the table.

    Parameters
    ----------
    sweep : SweepFile
    out : str or Path
        Sweep folder (created); cases already stored there are not run again.
    workers : int
        Local worker processes (1: serially in this process). Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask scheduler (e.g. "tcp://10.0.0.5:8786"); tasks run on its workers.
    progress : bool
        Show a progress bar with the rate and ETA (tqdm, on stderr).
    retry_failed : bool
        Run again the cases stored with status "error".
    on_record : callable, optional
        Called with every record as it is stored (benchmarks measure memory with it).
    no_worker_timeout_s : float
        With a Dask scheduler: stop when it has had no worker for this long [s].

    Returns
    -------
    SweepSummary

    Raises
    ------
    KeyboardInterrupt
        Re-raised after the cases already finished are stored; rerun to resume.
    BlockingIOError
        If another process runs a sweep in ``out`` (`scenarios.sweep.store.sweep_lock`).
    RuntimeError
        If a worker process died, or a Dask cluster has had no worker for ``no_worker_timeout_s``;
        the cases finished until then are stored.
    ValueError
        If ``out`` holds files the tool did not write (no marker, `fe_frame.io_safety.claim`) or links.
    """
    out = claim(out, SWEEP_FILES)  # a folder holding someone else's table, or links, is refused
    make_folder(out / "cases")
    with sweep_lock(out):
        return _run_locked(sweep, out, workers, scheduler, progress, retry_failed, on_record, no_worker_timeout_s)


def _run_locked(sweep: SweepFile, out: Path, workers: int, scheduler: str | None, progress: bool,
                retry_failed: bool, on_record: Callable[[dict[str, Any]], None] | None,
                no_worker_timeout_s: float) -> SweepSummary:
    from tqdm import tqdm

    from scenarios.sweep.table import write_table

    t0 = time.perf_counter()
    write_text(out / "sweep.toml", sweep.text)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")

    # Read every stored case once: a file that does not read back whole is recomputed, not skipped.
    bins = sweep.options.spectrum_bins
    status = {c.case_id: stored_status(out, c.case_id, params=c.params, spectrum_bins=bins) for c in sweep.cases()}
    damaged = tuple(f"{c.case_id}: {rec['error']}" for c in sweep.cases() if status[c.case_id] == DAMAGED
                    for rec in [read_case(out, c.case_id, params=c.params, spectrum_bins=bins)] if rec is not None)

    def pending(case: Case) -> bool:
        s = status[case.case_id]
        return s is None or s == DAMAGED or (retry_failed and s == ERROR)

    n_total = sweep.n_cases
    n_pending = sum(1 for c in sweep.cases() if pending(c))
    f_max = spectrum_f_max(sweep)
    executor, n_workers, close, alive = _executor(workers, scheduler)
    no_worker_since: float | None = None
    bar = tqdm(total=n_total, initial=n_total - n_pending, unit="case", desc=sweep.scenario.name,
               disable=not progress, dynamic_ncols=True, smoothing=0.1)
    n_run = 0
    tasks = plan_tasks(sweep, pending)
    in_flight: dict[cf.Future, tuple[Case, ...]] = {}
    limit = IN_FLIGHT_PER_WORKER * n_workers
    interrupt: BaseException | None = None

    def store(records: list[dict[str, Any]]) -> None:
        nonlocal n_run
        for rec in records:
            write_case(out, rec)
            if on_record is not None:
                on_record(rec)
        n_run += len(records)
        bar.update(len(records))

    try:
        exhausted = False
        while True:
            while not exhausted and len(in_flight) < limit:
                try:
                    cases, superposed = next(tasks)
                except StopIteration:
                    exhausted = True
                    break
                fut = executor.submit(sweep_case.run_task, sweep, cases, superposed, f_max)
                in_flight[fut] = cases
            if not in_flight:
                break
            done, _ = cf.wait(list(in_flight), timeout=WATCHDOG_POLL_S, return_when=cf.FIRST_COMPLETED)
            if not done and alive is not None:
                if alive() > 0:
                    no_worker_since = None
                else:
                    no_worker_since = no_worker_since or time.perf_counter()
                    if time.perf_counter() - no_worker_since >= no_worker_timeout_s:
                        interrupt = RuntimeError(
                            f"the Dask scheduler {scheduler} has had no worker for {no_worker_timeout_s:g} s; "
                            f"{n_run} case(s) of this run are stored in {out / 'cases'}; start workers and rerun "
                            "to resume")
                        break
            for fut in done:
                cases = in_flight.pop(fut)
                try:
                    records = fut.result()
                except cf.CancelledError:
                    continue
                except cf.process.BrokenProcessPool as exc:
                    interrupt = RuntimeError(f"a worker process died ({exc}); stored cases are kept, rerun to resume")
                    continue
                except Exception as exc:  # the task itself failed (e.g. could not be sent): record its cases
                    msg = f"{type(exc).__name__}: {exc}"
                    records = [{"case_id": c.case_id, "index": list(c.index), "params": c.params,
                                "status": ERROR, "error": msg, "wall_time_s": 0.0, "row": {}, "arrays": {}}
                               for c in cases]
                except BaseException as exc:  # KeyboardInterrupt / SystemExit inside a case: stop
                    interrupt = exc
                    continue
                store(records)
            if interrupt is not None:
                break
    except BaseException as exc:  # Ctrl-C in this process: keep what has finished
        interrupt = exc
    finally:
        if interrupt is not None:
            for fut in list(in_flight):
                fut.cancel()
            for fut in [f for f in in_flight if f.done() and not f.cancelled()]:
                try:
                    store(fut.result())
                except BaseException:  # noqa: B036 - already stopping; a second failure adds nothing
                    pass
        bar.close()
        close()
    _write_manifest(out, sweep, started, time.perf_counter() - t0, n_run, interrupted=interrupt is not None)
    if interrupt is not None:
        raise interrupt
    table = write_table(sweep, out)
    n_ok = table["n_ok"]
    n_failed = table["n_failed"]
    return SweepSummary(out, n_total, n_run, n_ok, n_failed, time.perf_counter() - t0, table, damaged)


def _write_manifest(out: Path, sweep: SweepFile, started: str, wall: float, n_run: int, *, interrupted: bool) -> None:
    manifest = {
        "software": software_version(),
        "scenario": sweep.scenario.name,
        "axes": {a.name: list(a.values) for a in sweep.axes},
        "constants": sweep.constants,
        "options": {k: (list(v) if isinstance(v, tuple) else v) for k, v in sweep.options.__dict__.items()},
        "n_cases": sweep.n_cases,
        "superposition": uses_superposition(sweep),
        "last_run": {"started": started, "wall_time_s": wall, "cases_run": n_run, "interrupted": interrupted},
    }
    write_text(out / "manifest.json", json.dumps(manifest, indent=2))
