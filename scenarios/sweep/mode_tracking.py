"""Modes named by what they are across a sweep: ``f<k>_hz`` is one physical mode along every axis.

Each case reports the frequencies of its own modes in ascending order; where a crack deepens or a
section changes, two modes can cross, and "the second frequency" then jumps from one physical mode to
another. `track_modes` renames the table's columns by following mode shapes (`fe_frame.fem.mode_tracking`):
mode k is mode k of the sweep's first case, and every other case's modes are matched to those of the
case before it along an axis (its last axis index that is not 0, decreased by one: along the last axis
first, then stepping the earlier ones), by the M-weighted MAC with a one-to-one assignment. ``f<k>_hz``
becomes the frequency of the mode followed from mode k, ``fft.mode`` the followed number of the mode
the free vibration matches, and ``modes.order`` says, per case, at which place of its frequency order
each followed mode stands ("1 2 4 3 5 6": the third and fourth have crossed).

Cases whose structures differ in their DOFs (a ``bays`` or ``storeys`` axis) have no shapes to compare:
their modes keep the frequency order from that case on, and ``modes.order`` is left empty for them.
Modes are followed among twice as many as the table names (`TRACKED_SHARE`), so that a mode from
above can enter the named ones.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fe_frame.fem.mode_tracking import follow
from fe_frame.fem.model_cache import structure_model
from scenarios.files.sweep_file import SweepFile

#: Modes followed per case, as a multiple of the frequencies the table names.
TRACKED_SHARE = 2


def _parent(index: tuple[int, ...]) -> tuple[int, ...] | None:
    """The case a case's modes are followed from: its last non-zero axis index decreased by one."""
    for axis in range(len(index) - 1, -1, -1):
        if index[axis]:
            return index[:axis] + (index[axis] - 1,) + index[axis + 1:]
    return None


def followed_orders(sweep: SweepFile, n_modes: int) -> tuple[list[np.ndarray | None], list[np.ndarray]]:
    """Per case (grid order), the 0-based frequency rank of each followed mode 0 … m−1 (m ≥ ``n_modes``),
    or None where the modes could not be followed (the structure's DOFs changed); and each case's
    frequencies [Hz] in its own order."""
    n_track = TRACKED_SHARE * int(n_modes)
    cases = list(sweep.cases())
    position = {c.index: i for i, c in enumerate(cases)}
    structures = [sweep.case_scenario(c.params).structure for c in cases]
    models: dict[Any, Any] = {}
    orders: list[np.ndarray | None] = [None] * len(cases)
    for i, case in enumerate(cases):
        structure = structures[i]
        if structure not in models:
            model = structure_model(structure)
            m = min(max(n_track, model.modes.n_modes), model.system.dofs.n_free)
            modes = model.lowest_modes(m)
            models[structure] = (modes.shapes[:, :n_track], model.system.M, modes.frequencies_hz)
        parent = _parent(case.index)
        if parent is None:
            orders[i] = np.arange(models[structure][0].shape[1])
            continue
        j = position[parent]
        before = structures[j]
        if orders[j] is None:
            continue
        if before == structure:
            orders[i] = orders[j]
            continue
        prev_shapes = models[before][0]
        shapes, M, _ = models[structure]
        if prev_shapes.shape[0] != shapes.shape[0] or shapes.shape[1] < orders[j].size:
            continue  # other DOFs: no shapes to compare
        step = follow(prev_shapes, shapes, M)  # previous rank -> current rank
        orders[i] = step[orders[j]]
    return orders, [models[s][2] for s in structures]


def track_modes(sweep: SweepFile, cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``cols`` (the table's columns, grid order) with ``f<k>_hz``, ``fft.mode`` and ``modes.order`` by mode
    followed (module notes). Columns absent from the table are left out; nothing else changes."""
    n = sweep.options.n_frequencies
    names = [f"f{k + 1}_hz" for k in range(n)]
    if not any(name in cols for name in names) or not any(_moves(sweep)):
        return cols
    orders, frequencies = followed_orders(sweep, n)
    out = dict(cols)
    freq = np.full((n, len(orders)), np.nan)
    labels = np.full(len(orders), "", dtype=object)
    mode = np.asarray(cols.get("fft.mode", np.full(len(orders), np.nan)), dtype=float).copy()
    for i, order in enumerate(orders):
        if order is None:
            continue
        f = frequencies[i]
        for k in range(n):
            freq[k, i] = f[order[k]] if order[k] < f.size else np.nan
        labels[i] = " ".join(str(int(r) + 1) for r in order[:n])
        if np.isfinite(mode[i]):
            hit = np.flatnonzero(order == int(mode[i]) - 1)
            mode[i] = float(hit[0] + 1) if hit.size else np.nan
    for k, name in enumerate(names):
        if name in cols:
            untracked = np.array([o is None for o in orders])
            out[name] = np.where(untracked, cols[name], freq[k])
    if "fft.mode" in cols:
        out["fft.mode"] = mode
    out["modes.order"] = labels
    return out


def _moves(sweep: SweepFile):  # noqa: ANN202
    """Whether any axis changes the structure (so that modes may cross at all)."""
    from scenarios.files.sweep_params import STRUCTURE_AXES

    return (a.name in STRUCTURE_AXES and len(a.values) > 1 for a in sweep.axes)
