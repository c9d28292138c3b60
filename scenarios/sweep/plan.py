"""Planning a sweep before any case runs: what each pending case will cost, the limits, and the batches.

Every pending case's scenario is costed (`fe_frame.solver.run_estimate.estimate_run`: steps,
recorded channels, memory, CPU time) and the sweep as a whole too (cases × steps × channels, the
disk its kept arrays take, the CPU hours). A sweep beyond a limit of `SweepLimits` is refused
before any work, with the numbers and the option that raises the limit; one estimated to take
longer than `SweepLimits.announce_s` is announced with its estimate.

The cases are then cut into batches, the tasks of the engine: cases of one structure (the axes that
change it — bays, storeys, the crack — vary slowest, so a worker's cached model serves a batch and
the next), in grid order, each batch about `TARGET_TASK_S` of estimated work, at most
`MAX_BATCH_CASES` cases, and small enough that every worker gets several. A batch goes to the back
end together (`scenarios.sweep.case.run_task`) and to the store as one file.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from itertools import product

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.model_cache import mesh_of
from fe_frame.solver.run_estimate import RunEstimate, duration_text, estimate_run, size_text
from fe_frame.structure.frames import Structure
from scenarios.files.sweep_file import Case, SweepFile
from scenarios.files.sweep_params import STRUCTURE_AXES

#: Estimated work of one batch [s]: long enough that handing it over costs nothing beside it, short
#: enough that an interruption loses little and the workers' loads even out.
TARGET_TASK_S = 2.0
#: Most cases in one batch (and one batch file).
MAX_BATCH_CASES = 256
#: Batches per worker at least, when there are enough cases (so that no worker idles at the end).
TASKS_PER_WORKER = 4
#: A case gets this many times its estimated CPU time, and at least `MIN_CASE_LIMIT_S`, before the
#: engine gives up on it as frozen (the estimate is good to a factor of about three).
LIMIT_FACTOR = 20.0
MIN_CASE_LIMIT_S = 120.0


@dataclass(frozen=True)
class SweepLimits:
    """What a sweep may ask for before it is refused (`plan`).

    Attributes
    ----------
    memory_gib : float
        Memory one case may hold [GiB] (``vsi sweep --max-memory``).
    disk_gib : float
        Disk the kept arrays of all cases may take [GiB] (``--max-disk``).
    cpu_hours : float
        Estimated CPU time of all pending cases [h] (``--max-cpu-hours``).
    announce_s : float
        Announce the estimate of a sweep estimated to take longer than this [s] of CPU time.
    case_time_limit_s : float or None
        Time after which a case that has not finished is recorded as failed (its worker stopped);
        None: from its estimate (`LIMIT_FACTOR`, `MIN_CASE_LIMIT_S`); 0: never (``--case-time-limit``).
    """

    memory_gib: float = 8.0
    disk_gib: float = 20.0
    cpu_hours: float = 48.0
    announce_s: float = 60.0
    case_time_limit_s: float | None = None

    def __post_init__(self) -> None:
        for key in ("memory_gib", "disk_gib", "cpu_hours", "announce_s"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"SweepLimits.{key} must be a number > 0, got {v!r}")
        v = self.case_time_limit_s
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0):
            raise ValueError(f"SweepLimits.case_time_limit_s must be a number >= 0 or None, got {v!r}")

    def time_limit(self, cost_s: float, n_cases: int = 1) -> float:
        """Seconds a batch of ``n_cases`` estimated at ``cost_s`` [s] in all may run (`math.inf`: no limit)."""
        if self.case_time_limit_s is not None:
            return math.inf if self.case_time_limit_s == 0 else float(self.case_time_limit_s) * n_cases
        return max(MIN_CASE_LIMIT_S, LIMIT_FACTOR * cost_s)


@dataclass(frozen=True)
class Task:
    """One batch of cases for a worker.

    Attributes
    ----------
    cases : tuple of Case
    cost_s : float
        Estimated CPU time of its cases [s].
    limit_s : float
        Time it may run before it is given up as frozen [s] (`SweepLimits.time_limit`).
    """

    cases: tuple[Case, ...]
    cost_s: float
    limit_s: float


@dataclass(frozen=True)
class Plan:
    """The pending work of a sweep: its batches and what the whole costs."""

    tasks: tuple[Task, ...]
    n_cases: int
    cpu_s: float
    peak_memory_bytes: int
    disk_bytes: int
    n_samples: int

    def text(self) -> str:
        """One line: cases, steps × channels, memory per case, disk, CPU time."""
        return (f"estimate: {self.n_cases} case(s), {self.n_samples:.3g} samples (steps × channels), "
                f"up to {size_text(self.peak_memory_bytes)} per case, {size_text(self.disk_bytes)} of kept arrays, "
                f"about {duration_text(self.cpu_s)} of CPU time")


def case_order(sweep: SweepFile) -> list[tuple[int, ...]]:
    """Grid indices of every case, the structure's axes slowest (each run of equal structure is contiguous)."""
    axes = sweep.axes
    outer = [i for i, a in enumerate(axes) if a.name in STRUCTURE_AXES]
    inner = [i for i in range(len(axes)) if i not in outer]
    order = []
    for o in product(*(range(sweep.shape[i]) for i in outer)):
        for n in product(*(range(sweep.shape[i]) for i in inner)):
            index = [0] * len(axes)
            for i, v in zip(outer, o):
                index[i] = v
            for i, v in zip(inner, n):
                index[i] = v
            order.append(tuple(index))
    return order


@lru_cache(maxsize=64)
def _free_dofs(structure: Structure) -> int:
    # One count per structure: every case of a speed sweep shares it.
    return DofMap.from_mesh(mesh_of(structure)).n_free


def estimate_case(sweep: SweepFile, case: Case) -> RunEstimate:
    """The cost of ``case`` on the back end it runs on (`fe_frame.solver.run_estimate.estimate_run`)."""
    scenario = sweep.case_scenario(case.params)
    return estimate_run(scenario, sweep.case_backend(scenario, case.params),
                        n_structure_dofs=_free_dofs(scenario.structure))


def plan(sweep: SweepFile, pending: Callable[[Case], bool], n_workers: int,
         limits: SweepLimits = SweepLimits()) -> Plan:
    """The batches covering every case for which ``pending(case)`` is true, after the limits' checks.

    Raises
    ------
    ValueError
        If a case would hold more memory than ``limits.memory_gib``, the kept arrays would take more
        disk than ``limits.disk_gib`` or the cases more CPU time than ``limits.cpu_hours``; the
        message gives the numbers and the option that raises the limit.
    """
    cases, costs = [], []
    cpu = 0.0
    peak = disk = samples = 0
    kept = sweep.options.histories
    bins = sweep.options.spectrum_bins
    worst: tuple[int, Case | None] = (0, None)
    keys = []
    for index in case_order(sweep):
        case = sweep.case(index)
        if not pending(case):
            continue
        est = estimate_case(sweep, case)
        cases.append(case)
        costs.append(est.cpu_s)
        keys.append(tuple(case.params.get(a) for a in STRUCTURE_AXES))
        cpu += est.cpu_s
        samples += est.n_steps * est.channels
        disk += 8 * (bins + (len(kept) + 1) * (est.n_steps + 1) * bool(kept)) + 4096  # arrays + the record
        if est.memory_bytes > worst[0]:
            worst = (est.memory_bytes, case)
        peak = max(peak, est.memory_bytes)
    if peak > limits.memory_gib * 2**30:
        what = ", ".join(f"{k} = {v!r}" for k, v in worst[1].params.items()) or "every case"
        raise ValueError(f"a case of this sweep ({what}) would hold about {size_text(peak)} of memory, more than "
                         f"the {limits.memory_gib:g} GiB allowed (--max-memory); shorten the run, coarsen dt, or "
                         "raise --max-memory if the machine has it")
    if disk > limits.disk_gib * 2**30:
        raise ValueError(f"the {len(cases)} case(s) would keep about {size_text(disk)} of arrays "
                         f"(spectrum_bins = {bins}, histories = {list(kept)}), more than the {limits.disk_gib:g} GiB "
                         "allowed (--max-disk); keep fewer bins or histories, or raise --max-disk")
    if cpu > limits.cpu_hours * 3600:
        raise ValueError(f"the {len(cases)} case(s) would take about {duration_text(cpu)} of CPU time "
                         f"({samples:.3g} samples), more than the {limits.cpu_hours:g} h allowed (--max-cpu-hours); "
                         "sweep fewer or shorter cases, or raise --max-cpu-hours")
    return Plan(_batches(cases, costs, keys, n_workers, limits), len(cases), cpu, peak, disk, samples)


def _batches(cases: list[Case], costs: list[float], keys: list[tuple], n_workers: int,
             limits: SweepLimits) -> tuple[Task, ...]:
    share = max(1, math.ceil(len(cases) / (TASKS_PER_WORKER * max(1, n_workers)))) if n_workers > 1 else len(cases)
    most = max(1, min(MAX_BATCH_CASES, share))
    tasks: list[Task] = []
    start = 0
    while start < len(cases):
        end, cost = start, 0.0
        while (end < len(cases) and end - start < most and keys[end] == keys[start]
               and (end == start or cost + costs[end] <= TARGET_TASK_S)):
            cost += costs[end]
            end += 1
        tasks.append(Task(tuple(cases[start:end]), cost, limits.time_limit(cost, end - start)))
        start = end
    return tuple(tasks)
