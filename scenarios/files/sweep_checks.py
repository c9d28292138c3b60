"""Every case of a sweep checked before the first one runs.

A bad value in the middle of an axis (a speed of 500 m/s, a crack depth of 0.95, ζ = −0.1, dt = 0,
0 bays, 100 000 cars, a crack point off the structure, 1e7 s of free vibration), a history
channel a case does not have, or a back end that cannot run a case is refused when the sweep
file is read, naming the axis, the value and the field, instead of every case running and
failing. Per case, without solving anything:

* its `Scenario` is built: the constructors' range checks (`fe_frame.ranges`), the train's size,
  the run's step count;
* its structure is meshed (cracks placed on existing members and points), once per distinct
  structure (`fe_frame.fem.model_cache.mesh_of`: the run reuses the mesh);
* no axle crosses more than one deck element per step (`fe_frame.scenario.check_element_crossing`);
* its back end runs it: the modal fast path only moving forces, the reference only wheels held
  on the rail (contact model "constraint") and no swept reduction (it runs the full FE model),
  component modes only Rayleigh damping;
* the history channels of ``[sweep.options] histories`` are channels of its result.

Each axis value is checked first with the other axes at their first values, so that the
message names that axis; then every combination of the axes.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.damping import Modal
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.model_cache import mesh_of
from fe_frame.scenario import Scenario, check_element_crossing
from fe_frame.solver.moving_load_run import not_applicable_reason
from fe_frame.structure.frames import Structure
from fe_frame.vehicles.train import train_matrices

QUANTITIES = ("displacement", "velocity", "acceleration")


def history_channels(scenario: Scenario) -> set[str]:
    """The names of `fe_frame.results.Result.columns` a run of ``scenario`` has, on any back end."""
    tm = train_matrices(scenario.train)
    names = {"t"}
    for q in QUANTITIES:
        names.update(f"{p.name}.{q}" for p in scenario.outputs)
        names.update(f"{z}.{q}" for z in tm.z_names)
    for w in tm.wheel_names:
        names.update((f"{w}.x", f"{w}.contact_force"))
    names.update(f"{f.name}.force" for f in scenario.member_forces)
    return names


@lru_cache(maxsize=64)
def _min_deck_element(structure: Structure) -> float:
    mesh = mesh_of(structure)
    return float(np.min(np.diff(DeckPath.from_mesh(mesh, DofMap.from_mesh(mesh)).x_start)))


def check_case(sweep: Any, params: dict[str, Any]) -> Scenario:
    """The scenario of the case with ``params`` of ``sweep`` (a `scenarios.files.sweep_file.SweepFile`), or
    ValueError saying why it cannot run (module docstring)."""
    scenario = sweep.case_scenario(params)
    mesh_of(scenario.structure)
    check_element_crossing(scenario, _min_deck_element(scenario.structure))
    backend = sweep.case_backend(scenario, params)
    if backend == "modal":
        reason = not_applicable_reason(scenario)
        if reason is not None:
            raise ValueError(reason)
    elif backend == "reference" and scenario.contact.model != "constraint":
        raise ValueError(f"contact model {scenario.contact.model!r} is not run by the reference back end, which "
                         "holds every wheel on the rail; run the sweep on the exudyn back end")
    _check_reduction(scenario, backend, {**sweep.constants, **params})
    missing = [h for h in sweep.options.histories if h not in history_channels(scenario)]
    if missing:
        channels = sorted(history_channels(scenario))
        raise ValueError(f"sweep.options.histories names {missing}, not channels of this case; channels: "
                         f"{channels[:12]}{' ...' if len(channels) > 12 else ''}")
    return scenario


def _check_reduction(scenario: Scenario, backend: str, params: dict[str, Any]) -> None:
    """A reduction the case's back end cannot take: the reference runs the full FE model, component modes
    need Rayleigh damping (or none)."""
    red = scenario.reduction
    swept = [k for k in ("reduction", "cutoff_hz") if k in params]
    if red is None:
        return
    if backend == "reference" and swept:
        raise ValueError(f"sweep parameter {swept[0]} chooses the reduced structure of a reduced back end (exudyn, "
                         "modal); the reference back end runs the full FE model: set backend = \"exudyn\"")
    if red.method == "cms" and isinstance(scenario.damping, Modal):
        raise ValueError("reduction method 'cms' needs Rayleigh damping or none (C = αM + βK assembles by "
                         "substructure); the scenario's damping is modal")


def validate_cases(sweep: Any) -> None:
    """Check every case of ``sweep`` (a `SweepFile`, `check_case`); the first that cannot run is refused by name.

    Raises
    ------
    ValueError
        "sweep.<axis>[<i>] = <value>: <why>" for a bad axis value, "sweep case with <axis> = <value>,
        ...: <why>" for a bad combination, "sweep constants: <why>" for a sweep without axes.
    """
    first = {a.name: a.values[0] for a in sweep.axes}
    try:
        check_case(sweep, first)
    except ValueError as exc:
        what = ", ".join(f"{k} = {v!r}" for k, v in first.items())
        raise ValueError(f"sweep case with {what}: {exc}" if what else f"sweep constants: {exc}") from None
    for a in sweep.axes:
        for i, v in enumerate(a.values[1:], start=1):
            try:
                check_case(sweep, {**first, a.name: v})
            except ValueError as exc:
                raise ValueError(f"sweep.{a.name}[{i}] = {v!r}: {exc}") from None
    if sum(len(a.values) > 1 for a in sweep.axes) > 1:
        for case in sweep.cases():
            try:
                check_case(sweep, case.params)
            except ValueError as exc:
                what = ", ".join(f"{k} = {v!r}" for k, v in case.params.items())
                raise ValueError(f"sweep case with {what}: {exc}") from None
