"""The sweep engine: plan batches, run them in parallel (local processes or Dask), store each batch.

`run_sweep` runs every case of a `SweepFile` (format: `scenarios.files.sweep_file`) and writes
into the output folder:

* ``cases/<batch_id>.jsonl`` (+ ``.npz`` for kept arrays): the records of one batch of cases,
  written as soon as the batch finishes (atomically: a file is complete or absent;
  `scenarios.sweep.store`). A rerun skips the stored cases, so an interrupted sweep resumes where
  it stopped; a failing case is stored with status "error" and its message (``retry_failed`` runs
  it again); a damaged file's cases are recomputed and reported.
* ``sweep.toml`` (the sweep file as given), ``manifest.json`` (software version, git commit,
  axes, counts, times), and the table (`scenarios.sweep.table`), filled as each batch is stored
  (`scenarios.sweep.table_columns`): it is written without reading the batch files back.

Before any case runs, the pending cases are costed and cut into batches (`scenarios.sweep.plan`):
a sweep beyond its limits (memory per case, disk, CPU hours) is refused with the numbers. A batch
holds cases of one structure and goes to the back end together (`scenarios.sweep.case.run_task`:
moving forces integrated in one recursion call, an Exudyn system re-run at every speed). Batches run
in a pool of processes (2 by default; one pool per command with `executors.shared_workers`),
serially in this process for ``workers=1``, or on a Dask cluster given a scheduler address
(`scenarios.sweep.executors`). At most a few batches per worker are in flight: memory stays flat
however many cases. A batch still running past its time limit (a frozen worker) is recorded as
failed, its worker killed, and the sweep goes on. SIGTERM and SIGHUP stop it as Ctrl-C does:
finished batches are stored, running ones killed, and `SweepInterrupted` is raised.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fe_frame.io_safety import claim, make_folder, write_text
from fe_frame.vehicles.models import MovingForce
from scenarios.files.sweep_file import Case, SweepFile
from scenarios.files.sweep_params import TRAIN_ONLY
from scenarios.sweep.case import spectrum_f_max
from scenarios.sweep.executors import make_executor
from scenarios.sweep.loop import NO_WORKER_TIMEOUT_S, BatchLoop
from scenarios.sweep.plan import SweepLimits, plan
from scenarios.sweep.store import DAMAGED, ERROR, scan, set_aside, software_version, sweep_lock

#: What a sweep writes into its folder (`fe_frame.io_safety.claim`): a folder without the tool's marker
#: holding one of them is someone else's (the lock is refused as a link by `scenarios.sweep.lock.sweep_lock`).
SWEEP_FILES = ("sweep.csv", "sweep.nc", "speeds.csv", "mean_dmf.csv", "sweep.toml", "manifest.json", "cases",
               "cases/index.csv")


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by SIGTERM or SIGHUP (as Ctrl-C stops it): the finished cases are stored."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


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
        Damage found in the store and recomputed by this call: "<case id>: why", or "<file>: why"
        for a file whose cases cannot be told.
    estimate : str
        The plan's estimate of the cases this call ran (`scenarios.sweep.plan.Plan.text`).
    """

    out: Path
    n_cases: int
    n_run: int
    n_ok: int
    n_failed: int
    wall_time_s: float
    table: dict
    damaged: tuple[str, ...] = ()
    estimate: str = ""


def uses_superposition(sweep: SweepFile) -> bool:
    """Whether the sweep's moving-force cases differ in their train ("auto": spacing or cars is an axis; "on":
    always, moving forces required; "off": never) — recorded in the manifest."""
    mode = sweep.options.superposition
    if mode == "off":
        return False
    forces = all(isinstance(v, MovingForce) for v in sweep.scenario.train.vehicles)
    if mode == "on":
        return forces
    return forces and any(a.name in TRAIN_ONLY and len(a.values) > 1 for a in sweep.axes)


@contextmanager
def interrupt_on_signals() -> Iterator[None]:
    """While the block runs, SIGTERM and SIGHUP raise `SweepInterrupted` in the main thread (as Ctrl-C does)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: Any) -> None:  # noqa: ARG001
        raise SweepInterrupted(signum)

    wanted = [s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)) if s is not None]
    saved = {s: signal.signal(s, stop) for s in wanted}
    try:
        yield
    finally:
        for s, handler in saved.items():
            signal.signal(s, handler)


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
    limits: SweepLimits | None = None,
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
        Address of a Dask scheduler (e.g. "tcp://10.0.0.5:8786"); batches run on its workers.
    progress : bool
        Show a progress bar of the cases with the rate and ETA (tqdm, on stderr), and the estimate
        of a long sweep.
    retry_failed : bool
        Run again the cases stored with status "error".
    on_record : callable, optional
        Called with every record as it is stored (benchmarks measure memory with it).
    no_worker_timeout_s : float
        With a Dask scheduler: stop when it has had no worker for this long [s].
    limits : SweepLimits, optional
        Memory, disk and CPU time the sweep may ask for, and the time limit of a case (default
        `SweepLimits()`).

    Returns
    -------
    SweepSummary

    Raises
    ------
    KeyboardInterrupt
        Re-raised (a `SweepInterrupted` for SIGTERM / SIGHUP) after the finished batches are stored;
        rerun to resume.
    BlockingIOError
        If another process runs a sweep in ``out`` (`scenarios.sweep.lock.sweep_lock`).
    RuntimeError
        If a worker process died, a Dask cluster has had no worker for ``no_worker_timeout_s`` or its
        scheduler is gone; the cases finished until then are stored.
    ValueError
        If ``out`` holds files the tool did not write (no marker, `fe_frame.io_safety.claim`) or links,
        or the sweep exceeds ``limits`` (`scenarios.sweep.plan.plan`).
    """
    out = claim(out, SWEEP_FILES)  # a folder holding someone else's table, or links, is refused
    make_folder(out / "cases")
    with sweep_lock(out), interrupt_on_signals():
        return _run_locked(sweep, out, workers, scheduler, progress, retry_failed, on_record, no_worker_timeout_s,
                           SweepLimits() if limits is None else limits)


def _run_locked(sweep: SweepFile, out: Path, workers: int, scheduler: str | None, progress: bool,
                retry_failed: bool, on_record: Callable[[dict[str, Any]], None] | None,
                no_worker_timeout_s: float, limits: SweepLimits) -> SweepSummary:
    from tqdm import tqdm

    from scenarios.sweep.table import write_table
    from scenarios.sweep.table_columns import TableColumns

    t0 = time.perf_counter()
    write_text(out / "sweep.toml", sweep.text)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    # Read the store once: a case that does not read back whole is recomputed, not skipped.
    stored, unattributed = scan(out, {c.case_id: c.params for c in sweep.cases()},
                                spectrum_bins=sweep.options.spectrum_bins)
    damaged = tuple(f"{cid}: {e.record['error']}" for cid, e in stored.items() if e.status == DAMAGED)
    damaged += tuple(f"{path.name}: {why}" for path, why in unattributed)
    # A batch file with nothing sound in it is set aside: its cases are recomputed and may take its name.
    sound = {e.batch for e in stored.values() if e.status != DAMAGED}
    for path in {e.batch for e in stored.values() if e.status == DAMAGED} | {p for p, _ in unattributed}:
        if path is not None and path not in sound:
            set_aside(path)

    def pending(case: Case) -> bool:
        s = stored.get(case.case_id)
        return s is None or s.status == DAMAGED or (retry_failed and s.status == ERROR)

    executor, owned = make_executor(workers, scheduler)
    try:
        work = plan(sweep, pending, executor.n_workers, limits)
        if progress and work.cpu_s > limits.announce_s:
            print(f"{sweep.scenario.name}: {work.text()}", file=sys.stderr, flush=True)
        f_max = spectrum_f_max(sweep) if work.tasks else None
    except BaseException:
        if owned:
            executor.close(now=True)
        raise
    n_total = sweep.n_cases
    bar = tqdm(total=n_total, initial=n_total - work.n_cases, unit="case", desc=sweep.scenario.name,
               disable=not progress, dynamic_ncols=True, smoothing=0.1)
    # The table's columns are filled as the batches are stored: the table is written without reading them back.
    columns = TableColumns(sweep)

    def keep(record: dict[str, Any]) -> None:
        columns.add(record, (record.get("arrays") or {}).get("spectrum"))
        if on_record is not None:
            on_record(record)

    run = BatchLoop(sweep, out, executor, f_max, keep, bar, no_worker_timeout_s, scheduler)
    interrupt: BaseException | None = None
    try:
        run.loop(iter(work.tasks))
    except BaseException as exc:  # Ctrl-C, a signal, a stop: keep what has finished
        interrupt = exc
    finally:
        if interrupt is not None:
            # Ctrl-C reaches the workers too: give their batches a moment to hand back what they finished.
            run.store_finished(wait_s=2.0 if type(interrupt) is KeyboardInterrupt else 0.0)
        bar.close()
        if owned or interrupt is not None:
            executor.close(now=interrupt is not None)
    _write_manifest(out, sweep, started, time.perf_counter() - t0, run.n_run, interrupted=interrupt is not None)
    if interrupt is not None:
        raise interrupt
    columns.add_stored(stored)  # the cases stored before this call and not run again
    table = write_table(sweep, out, columns)
    return SweepSummary(out, n_total, run.n_run, table["n_ok"], table["n_failed"], time.perf_counter() - t0, table,
                        damaged, work.text())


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
