"""What a single run of the command line will cost, said before it starts: refused beyond the memory limit,
announced when long (``vsi run``).

The estimate is `fe_frame.solver.run_estimate.estimate_run` (steps, channels, memory, CPU time); the
sweep engine applies the same to every case of a sweep (`scenarios.sweep.plan`).
"""

from __future__ import annotations

import argparse
import sys

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.model_cache import mesh_of
from fe_frame.scenario import Scenario
from fe_frame.solver.run_estimate import duration_text, estimate_run, size_text

#: Memory a run may hold unless ``--max-memory`` says otherwise [GiB].
MAX_MEMORY_GIB = 8.0
#: A run estimated to take longer than this [s] of CPU time is announced with its estimate.
ANNOUNCE_S = 60.0


def add_limit_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``--max-memory`` option of a command that runs passages."""
    parser.add_argument("--max-memory", type=float, default=MAX_MEMORY_GIB, metavar="GIB",
                        help=f"refuse a run that would hold more memory [GiB] (default {MAX_MEMORY_GIB:g})")


def check_run(scenario: Scenario, backend: str, *, max_memory_gib: float = MAX_MEMORY_GIB) -> None:
    """Refuse ``scenario`` on ``backend`` if it would hold more than ``max_memory_gib``; announce it on stderr
    if it would take longer than `ANNOUNCE_S`.

    Raises
    ------
    ValueError
        With the steps, channels and memory, and the option that raises the limit.
    """
    n_dofs = DofMap.from_mesh(mesh_of(scenario.structure)).n_free
    est = estimate_run(scenario, backend, n_structure_dofs=n_dofs)
    what = (f"{est.n_steps} steps × {est.channels} channels on {n_dofs} structural DOFs: about "
            f"{size_text(est.memory_bytes)} of memory and {duration_text(est.cpu_s)} of CPU time")
    if est.memory_bytes > max_memory_gib * 2**30:
        raise ValueError(f"scenario {scenario.name!r} on {backend}: {what}, more memory than the {max_memory_gib:g} "
                         "GiB allowed (--max-memory); shorten the run, coarsen dt or thin the train, or raise "
                         "--max-memory if the machine has it")
    if est.cpu_s > ANNOUNCE_S:
        print(f"{scenario.name} on {backend}: {what}", file=sys.stderr, flush=True)
