"""A train in its Exudyn system (`TrainBody`), built one of two ways (`fe_frame.scenario.TRAIN_MODELS`).

* ``"multibody"`` (the default, `exudyn_models.multibody_train`): every vehicle built from its
  own description in Exudyn items — rigid bodies, wheel masses and spring-dampers from a
  layout, or whatever a plug-in builds — standing under gravity on its wheels.
* ``"one-matrix"`` (`exudyn_models.one_matrix_train`): the whole train as one `ObjectGenericODE2`
  whose M, C, K are the reference back end's stacked matrices
  (`fe_frame.vehicles.train.train_matrices`), in coordinates from static equilibrium without
  gravity, the static wheel loads a constant load on the wheels. Linear built-in vehicles only;
  it gives the multibody train's results (within 1e-6 of the peaks, tested; measured ≤ 2.4e-7 on the
  deck and contact channels) at less cost per step, for long sweeps.

Either way the contact components (`exudyn_models.contact_models`) see the same `TrainBody`:
the contact wheels' nodes and a marker on all their coordinates, their masses, positions and
static loads; the back end records the vehicle DOFs from ``z_coordinates`` and reports them
from their level-track equilibrium ``z_level`` (fe_frame.solver.coupled convention). A
moving-force axle has no body: it is a deck load (`exudyn_models.deck_loads`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exudyn_models.vehicle_items import VehicleBody
from fe_frame.scenario import TRAIN_MODELS

__all__ = ["TRAIN_MODELS", "TrainBody", "set_wheel_states", "velocity_parameter"]



@dataclass(frozen=True)
class TrainBody:
    """A train in its Exudyn system, in the DOF and wheel order of `fe_frame.vehicles.train.train_matrices`.

    Attributes
    ----------
    model : str
        How it was built, one of `TRAIN_MODELS`.
    z_names : tuple of str
        Free vehicle DOFs, e.g. "car2.body.theta".
    z_coordinates : tuple of (int, int)
        The (node, coordinate) of each DOF of ``z_names``.
    z_level : ndarray, shape (n_z,)
        The DOFs' coordinates at the level-track equilibrium (what the records are measured from).
    wheel_names : tuple of str
        Every wheel or moving-force axle ("carN.wheelM").
    contact : ndarray of bool, shape (n_w,)
        Wheels that are bodies held on the rail (False: a moving-force axle).
    wheel_mass : ndarray, shape (n_c,)
        Mass of each contact wheel coordinate in the Exudyn model [kg].
    wheel_s : ndarray, shape (n_w,)
        Wheel positions behind the train's front [m].
    static_loads : ndarray, shape (n_w,)
        Static downward wheel loads W [N] on a level rigid track.
    wheel_nodes : tuple of int
        The nodes of the contact wheels' coordinates: one for all, or one per wheel.
    wheel_marker : int
        A marker on all contact wheels' coordinates in wheel order (-1: none, or one node per wheel
        was asked for and no such marker made).
    wheel_stiffness, wheel_damping : ndarray, shape (n_c,)
        Each contact wheel's own suspension stiffness [N/m] and damping [N·s/m] at the level-track
        equilibrium (the diagonal of the train's K and C there), for starting free wheels.
    bodies : tuple of VehicleBody
        The vehicles' bodies with a longitudinal coordinate (multibody; empty for one matrix).
    holds : tuple of int
        The connectors holding coordinates that only static solves need held (the bodies' x:
        `exudyn_models.vehicle_items`).
    """

    model: str
    z_names: tuple[str, ...]
    z_coordinates: tuple[tuple[int, int], ...]
    z_level: np.ndarray
    wheel_names: tuple[str, ...]
    contact: np.ndarray
    wheel_mass: np.ndarray
    wheel_s: np.ndarray
    static_loads: np.ndarray
    wheel_nodes: tuple[int, ...]
    wheel_marker: int
    wheel_stiffness: np.ndarray
    wheel_damping: np.ndarray
    bodies: tuple[VehicleBody, ...] = ()
    holds: tuple[int, ...] = ()

    @property
    def n_z(self) -> int:
        return len(self.z_names)

    @property
    def n_w(self) -> int:
        return int(self.contact.size)

    @property
    def n_c(self) -> int:
        return int(np.count_nonzero(self.contact))

    def wheel_indices(self, node_index) -> np.ndarray:  # noqa: ANN001 (Exudyn's GetNodeODE2Index)
        """Global ODE2 indices of the contact wheels' coordinates, shape (n_c,), from ``node_index(node)``."""
        if len(self.wheel_nodes) == 1 and self.n_c > 1:
            return node_index(self.wheel_nodes[0]) + np.arange(self.n_c)
        return np.array([node_index(n) for n in self.wheel_nodes], dtype=int)


def velocity_parameter(mbs, node: int) -> str:  # noqa: ANN001
    """A node's initial-velocity parameter: "initialCoordinates_t" (generic nodes) or "initialVelocities"."""
    return "initialCoordinates_t" if "initialCoordinates_t" in mbs.GetNode(node) else "initialVelocities"


def set_wheel_states(mbs, train: TrainBody, y: np.ndarray, v: np.ndarray) -> None:  # noqa: ANN001
    """Set the contact wheels' initial coordinates y [m] and velocities v [m/s] (each (n_c,)) on their nodes."""
    y, v = np.asarray(y, dtype=float), np.asarray(v, dtype=float)
    groups = [np.arange(y.size)] if len(train.wheel_nodes) == 1 else [[i] for i in range(y.size)]
    for node, i in zip(train.wheel_nodes, groups):
        mbs.SetNodeParameter(node, "initialCoordinates", y[i].tolist())
        mbs.SetNodeParameter(node, velocity_parameter(mbs, node), v[i].tolist())
