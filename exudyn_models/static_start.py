"""The initial state of an Exudyn run: the structure and the train in static equilibrium at t = 0.

The reference back end starts a vehicle wheel that stands on the deck at t = 0 from the static
deflection under the wheel loads, with the vehicles settled on it
(`fe_frame.solver.coupled.CoupledSystem.initial_state`); starting from an unloaded structure
would apply the wheel loads suddenly and ring the deck (a contact force of 0.938 W at t = 0 on a frame).
Exudyn starts from the same state, so that both back ends integrate the same problem.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from exudyn_models.modal_body import StructureBodies
from exudyn_models.train_body import TrainBody
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.scenario import Scenario
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.structure_operator import ReducedStructure
from fe_frame.vehicles.train import train_matrices


def static_start(mbs: exu.MainSystem, structure: StructureBodies, train: TrainBody, reduced: ReducedModel,
                 scenario: Scenario) -> None:
    """Set the initial coordinates of ``structure`` and ``train`` in ``mbs`` to the static state at t = 0
    (zeros when no vehicle wheel is on the deck then); the wheels also get the rail's vertical
    velocity V·(G'u₀ + r') under them. Call before `Assemble` / `AssembleInitializeSystemCoordinates`."""
    system = CoupledSystem(ReducedStructure(reduced), train_matrices(scenario.train), scenario.motion,
                           scenario.irregularity)
    r = reduced.n
    X0 = system.initial_state(0.0)  # (r + n_z,): structure q, then the vehicle bodies z
    for node, coords in zip(structure.nodes, structure.node_coords):
        mbs.SetNodeParameter(int(node), "initialCoordinates", X0[coords].tolist())
    if train.body_node >= 0:
        mbs.SetNodeParameter(int(train.body_node), "initialCoordinates", X0[r:r + train.n_z].tolist())
    if not train.wheel_nodes:
        return
    # The wheels ride on the deflected deck: y = G u0 + r, ẏ = V (G' u0 + r').
    y0, v0, _ = system.wheel_motion(system.kinematics(0.0), X0[:r], np.zeros(r))
    wheels = np.flatnonzero(train.contact)
    groups = [wheels] if len(train.wheel_nodes) == 1 else [wheels[[j]] for j in range(wheels.size)]
    for node, w in zip(train.wheel_nodes, groups):
        mbs.SetNodeParameter(int(node), "initialCoordinates", [float(v) for v in y0[w]])
        mbs.SetNodeParameter(int(node), "initialCoordinates_t", [float(v) for v in v0[w]])
