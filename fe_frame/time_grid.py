"""The time grid of a run: how many steps of dt reach t_end, and the sample times.

One rule for every integrator and back end, so that histories of the same scenario line up
sample for sample: n = round(t_end/dt) when n·dt lands on t_end (to 1e-9 relative), else
the first n with n·dt ≥ t_end (the run ends at n·dt, just past t_end).
"""

from __future__ import annotations

import numpy as np


def step_count(t_end: float, dt: float) -> int:
    """Number of steps of ``dt`` [s] from 0 to ``t_end`` [s] (module rule)."""
    n = int(round(t_end / dt))
    if abs(n * dt - t_end) > 1e-9 * max(1.0, t_end):
        n = int(np.ceil(t_end / dt - 1e-9))
    return n


def step_times(n_steps: int, dt: float, every: int = 1) -> np.ndarray:
    """The times k·dt [s] of every ``every``-th step k = 0 … ``n_steps``, shape (n_steps // every + 1,)."""
    return np.arange(0, int(n_steps) + 1, int(every)) * dt


def sample_times(t_end: float, dt: float) -> np.ndarray:
    """The sample times n·dt [s], n = 0 … `step_count`, shape (n_steps + 1,)."""
    return step_times(step_count(t_end, dt), dt)
