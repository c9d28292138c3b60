"""The initial state of an Exudyn run: structure and train in static equilibrium at t = 0, solved by Exudyn.

A vehicle wheel that stands on the deck at t = 0 starts the run on the deck's static deflection
under the wheel loads, with the vehicles settled on it; starting from an unloaded structure
would apply the wheel loads suddenly and ring the deck (a contact force of 0.938 W at t = 0
on a frame). `static_start` asks Exudyn for that state: a static solve
(`MainSystem.SolveStatic`) of the assembled system itself — structure bodies, the train under
gravity (or its static loads), the wheel–rail constraints with the rows of t = 0, the moving
forces on the deck then — and makes it the initial state, the wheels moving with the rail
under them, ẏ = v·(G'·q₀ + r'). With no vehicle wheel on the deck at t = 0 the run starts
undeformed at rest, the train at its level-track equilibrium (the nodes' initial values), as
the reference back end does (`fe_frame.solver.coupled.CoupledSystem.initial_state`): a run of
moving forces stays the sum of its single forces' runs.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies
from exudyn_models.settings import static_settings
from exudyn_models.train_body import TrainBody
from exudyn_models.vehicle_items import holds_on
from fe_frame.errors import SimulationError
from fe_frame.scenario import Scenario
from fe_frame.vehicles.wheel_kinematics import WheelKinematics


def structure_indices(mbs: exu.MainSystem, structure: StructureBodies) -> np.ndarray:
    """Global ODE2 index of every reduced coordinate q, shape (r,) (after `Assemble`)."""
    iq = np.empty(structure.n, dtype=int)
    for node, coords in zip(structure.nodes, structure.node_coords):
        iq[coords] = mbs.GetNodeODE2Index(node) + np.arange(coords.size)
    return iq


def static_start(mbs: exu.MainSystem, structure: StructureBodies, train: TrainBody, rows: DeckRows,
                 scenario: Scenario, n_unknowns: int) -> bool:
    """Make the static equilibrium at t = 0 the initial state if a vehicle wheel is on the deck then.

    Call after `Assemble` / `AssembleInitializeSystemCoordinates`, with the contact's rows of
    t = 0 written and the PreStep function idle. Returns whether the state was solved.

    Raises
    ------
    SimulationError
        If Exudyn's static solve fails, naming the scenario.
    """
    wheels = np.flatnonzero(train.contact)
    if not wheels.size:
        return False
    at_start = WheelKinematics(rows.deck, scenario.motion, train.wheel_s[wheels]).block(np.zeros(1), derivatives=1)
    if not np.any(at_start.on):
        return False
    settings = static_settings(n_unknowns)
    data = mbs.systemData
    # At rest: Exudyn's static solve keeps the initial velocities (the wheels' rail rates), whose damper forces
    # would enter its equilibrium.
    n = len(data.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
    data.SetODE2Coordinates_t([0.0] * n, configuration=exu.ConfigurationType.Initial)
    try:
        with holds_on(mbs, train.holds):
            ok = mbs.SolveStatic(settings)
    except (exu.ExudynError, RuntimeError, ValueError) as exc:
        raise SimulationError(f"scenario {scenario.name!r}: Exudyn's static solve of the start failed: {exc}") from exc
    if not ok:
        raise SimulationError(f"scenario {scenario.name!r}: Exudyn's static solve of the start did not converge")
    X = np.asarray(data.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
    q0 = X[structure_indices(mbs, structure)]
    # The wheels ride the deflected deck: ẏ = v·(G'·q₀ + r') at t = 0 (zero rows off the deck).
    x0 = at_start.x[0]
    slope = np.zeros(x0.size)
    if scenario.irregularity is not None:
        slope += np.asarray(scenario.irregularity(x0, 1), dtype=float)
    local, coords = rows.of(at_start.points)
    slope[at_start.wheel] += np.sum(local[1] * np.where(coords >= 0, q0[np.maximum(coords, 0)], 0.0), axis=1)
    Xd = np.zeros_like(X)
    Xd[train.wheel_indices(mbs.GetNodeODE2Index)] = float(scenario.motion.velocity(0.0)) * slope
    data.SetODE2Coordinates(X.tolist(), configuration=exu.ConfigurationType.Initial)
    data.SetODE2Coordinates_t(Xd.tolist(), configuration=exu.ConfigurationType.Initial)
    return True
