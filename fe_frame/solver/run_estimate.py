"""What a run will cost before it runs: its steps, the channels it records, its memory and its CPU time.

Every input inside its range can still ask for more than a machine has: 2000 axles over 2·10⁶ steps
hold 4·10⁹ wheel positions (32 GB), a 30 000-DOF frame at dt = 0.1 ms integrates for hours. The
commands estimate a run (or every case of a sweep) from the scenario alone, refuse what exceeds a
limit with the numbers and the option that raises it, and print the estimate of long runs.

Memory counts what a run holds at once: its histories (time, displacement, velocity and
acceleration of every output point and vehicle DOF, the position and contact force of every wheel:
`Result`), the back end's own per-step arrays (the modal loads and states of the modal recursion,
Exudyn's sensors and precomputed contact rows, the reference's per-step loads) and the structure's
matrices and modes. CPU time is a per-step cost fitted, within a factor of about three, to runs
measured on this project's 2-core machine (`benchmarks/bench_sweep_engine.py`): it is there to tell
seconds from hours, and it sets the time limit after which a sweep gives up on a frozen case.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.scenario import Scenario
from fe_frame.time_grid import step_count
from fe_frame.vehicles.train import train_matrices

#: Bytes per float.
FLOAT = 8
#: Per-step CPU cost [s] of each back end: a constant, per reduced coordinate (modes), per
#: structural DOF (the reference's sparse solve), per vehicle DOF or wheel, per output channel.
STEP_COST = {
    "modal": {"step": 0.3e-6, "mode": 0.06e-6, "wheel": 0.05e-6, "channel": 0.02e-6},
    "exudyn": {"step": 40e-6, "mode": 0.6e-6, "wheel": 4e-6, "channel": 0.05e-6},
    "reference": {"step": 30e-6, "dof": 0.6e-6, "wheel": 4e-6, "channel": 0.05e-6},
}
#: Fixed cost of a run [s]: the scenario, the model lookup, the result (per back end).
RUN_COST = {"modal": 1e-3, "exudyn": 0.05, "reference": 0.02}


@dataclass(frozen=True)
class RunEstimate:
    """The estimated cost of one run.

    Attributes
    ----------
    n_steps : int
        Time steps.
    channels : int
        History channels recorded per step (3 per output point and vehicle DOF, 2 per wheel, time).
    memory_bytes : int
        Peak memory the run holds [bytes].
    cpu_s : float
        CPU time [s], within a factor of about three.
    """

    n_steps: int
    channels: int
    memory_bytes: int
    cpu_s: float


def estimate_run(scenario: Scenario, backend: str, *, n_structure_dofs: int, n_modes: int | None = None
                 ) -> RunEstimate:
    """The cost of running ``scenario`` on ``backend`` (module notes).

    Parameters
    ----------
    scenario : Scenario
    backend : str
        "modal", "exudyn", "reference" (any other name is costed as "exudyn").
    n_structure_dofs : int
        Free DOFs of the structure's FE model (its mesh: `fe_frame.fem.model_cache.mesh_of`).
    n_modes : int, optional
        Reduced coordinates kept (default: ``scenario.n_modes``, else 40, what the automatic rule keeps
        on the thesis's viaducts).
    """
    tm = train_matrices(scenario.train)
    n_steps = step_count(scenario.duration(scenario.deck_length()), scenario.dt)
    n_t = n_steps + 1
    r = int(n_modes if n_modes is not None else (scenario.n_modes or 40))
    n_p, n_z, n_w = len(scenario.outputs), tm.n_z, tm.n_w
    channels = 1 + 3 * (n_p + n_z) + 2 * n_w
    kind = backend if backend in STEP_COST else "exudyn"
    c = STEP_COST[kind]
    per_step = (c["step"] + c.get("mode", 0.0) * r + c.get("dof", 0.0) * n_structure_dofs
                + c["wheel"] * (n_w + n_z) + c["channel"] * channels)
    # The back ends' own per-step arrays, in floats per step: the modal recursion's loads and states and
    # its sparse loads of the axles on the deck (4 weights and indices each); Exudyn's sensors and contact
    # rows (every wheel's row on the reduced coordinates, precomputed for every step); the reference's loads.
    L = scenario.deck_length()
    gaps = np.diff(np.sort(tm.wheel_s))
    on_deck = min(n_w, int(L / max(float(gaps[gaps > 1e-9].min()) if np.any(gaps > 1e-9) else L, 1e-3)) + 1)
    own = {"modal": 5 * r + 6 * on_deck, "exudyn": 3 * r + n_w * (r + 4), "reference": 4 * n_w + 2 * n_p}[kind]
    held = channels - (n_w if kind == "modal" else 0)  # a moving force's constant contact force is one value
    model = n_structure_dofs * (60 + r)  # sparse K, M (~30 entries per row each) and the modes
    memory = FLOAT * ((held + own) * n_t + model)
    return RunEstimate(n_steps, channels, int(memory), RUN_COST[kind] + per_step * n_steps)


def size_text(n_bytes: float) -> str:
    """``n_bytes`` in the binary unit that reads best: "512 B", "3.2 MiB", "24.8 GiB"."""
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("kiB", 2**10)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{int(n_bytes)} B"


def duration_text(seconds: float) -> str:
    """``seconds`` as "0.4 s", "12 min", "3.5 h" or "2.1 days"."""
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.3g} h"
    return f"{seconds / 86400:.3g} days"
