"""The histories an Exudyn run kept in its internal sensors, as arrays of the back end's coordinates.

The back end records every structure node and every train node by one `SensorNode` per quantity
(coordinates, their rates and accelerations); these functions turn the stored samples into the
reduced coordinates q (in the structure's coordinate order) and the vehicle DOFs z (in the train's
DOF order), for the samples ``keep`` (a slice of the stored ones).
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.modal_body import StructureBodies
from exudyn_models.settings import internal_sensor


def node_sensors(mbs: exu.MainSystem, nodes: list[int] | tuple[int, ...]) -> list[list[int]]:
    """One in-memory sensor per node of ``nodes`` and quantity: coordinates, their rates, their accelerations."""
    ovt = exu.OutputVariableType
    return [[internal_sensor(mbs, eii.SensorNode(nodeNumber=node, outputVariableType=v))
             for v in (ovt.Coordinates, ovt.Coordinates_t, ovt.Coordinates_tt)] for node in nodes]


def stored_times(mbs: exu.MainSystem, sensor: int) -> np.ndarray:
    """The times [s] of the samples ``sensor`` stored, shape (n_stored,)."""
    return np.asarray(mbs.GetSensorStoredData(sensor))[:, 0]


def structure_histories(mbs: exu.MainSystem, structure: StructureBodies, sensors: list[list[int]],
                        keep: slice) -> np.ndarray:
    """q, q̇, q̈ of every reduced coordinate, shape (3, r, n_keep), from each node's three ``sensors``."""
    data = [[np.asarray(mbs.GetSensorStoredData(s))[keep, 1:] for s in node] for node in sensors]
    q = np.zeros((3, structure.n, data[0][0].shape[0]))
    for coords, node in zip(structure.node_coords, data):
        for j in range(3):
            q[j, coords] = node[j].T
    return q


def dof_histories(mbs: exu.MainSystem, sensors: list[list[int]], pick: list[tuple[int, int]],
                  keep: slice) -> np.ndarray:
    """The vehicle DOFs' coordinates, rates and accelerations, shape (3, n_z, n_keep): DOF i is coordinate
    ``pick[i][1]`` of the node whose three sensors are ``sensors[pick[i][0]]``."""
    n_t = np.asarray(mbs.GetSensorStoredData(sensors[0][0]))[keep].shape[0] if sensors else 0
    z = np.zeros((3, len(pick), n_t))
    for j in range(3):
        data = [np.asarray(mbs.GetSensorStoredData(node[j]))[keep, 1:] for node in sensors]
        for i, (node, c) in enumerate(pick):
            z[j, i] = data[node][:, c]
    return z
