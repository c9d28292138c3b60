"""The one-matrix train: the whole train as one Exudyn body with the reference back end's matrices.

`fe_frame.vehicles.train.train_matrices` stacks every vehicle's M, C, K on the free body DOFs z
(all cars) and the wheel coordinates; here they become one `ObjectGenericODE2` over two
`NodeGenericODE2`: the bodies' z (n_z coordinates) and the contact wheels' y (n_c coordinates,
one node so that the wheel–rail constraint can take them as one marker, or one node per wheel).
Its ``jacobianUserFunction`` returns zero (there is no user force), so Exudyn adds K and D
analytically: without it Exudyn differentiates every object numerically (DESIGN: 45 small
vehicle objects cost ~300 µs per step at five coaches, one object with a zero Jacobian ~10 µs).

Coordinates are measured from static equilibrium on a level track (no gravity, unloaded
springs; fe_frame.solver.coupled convention); the static wheel loads W are a constant
``forceVector`` of −W on the wheel coordinates, which the constraint carries to the deck, so
−λ of the constraint is the whole upward rail force. A massless wheel gets the same small
solver mass as in the multibody train (`exudyn_models.layout_vehicle.MASSLESS_WHEEL_FRACTION`).

It shares its matrices with the reference back end and models only the linear built-in
vehicles; it is the cheaper option of `exudyn_models.train_body.TRAIN_MODELS` for long sweeps.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.layout_vehicle import MASSLESS_WHEEL_FRACTION
from exudyn_models.modal_body import matrix_container, zero_jacobian
from exudyn_models.train_body import TrainBody
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.vehicles.train import Train, train_matrices


def _node(mbs: exu.MainSystem, n: int, name: str) -> int:
    zeros = [0.0] * n
    return int(mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=zeros, initialCoordinates=zeros,
                                               initialCoordinates_t=zeros, numberOfODE2Coordinates=n, name=name)))


def add_one_matrix_train(mbs: exu.MainSystem, train: Train, *, separate_wheels: bool = False) -> TrainBody:
    """Add ``train`` to ``mbs`` as one body at rest in static equilibrium.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    train : Train
    separate_wheels : bool
        One node per contact wheel (for constraints on one wheel each) instead of one for all.

    Raises
    ------
    UnsupportedScenarioError
        For a train with a plug-in vehicle (it has no matrices).
    """
    tm = train_matrices(train)
    if tm.plugins:
        raise UnsupportedScenarioError(
            f"the one-matrix train is built from the layouts' matrices; vehicle {tm.plugins[0]!r} is a plug-in "
            "without them: use train_model='multibody'")
    # Moving-force axles have no body; every other wheel is held on the rail.
    contact = np.concatenate([np.full(tm.wheel_car[tm.wheel_car == i].size, not v.layout().axle_loads)
                              for i, v in enumerate(train.vehicles)])
    wheels = np.flatnonzero(contact)
    n_z, n_c = tm.n_z, wheels.size
    m_w = tm.m_w[wheels].astype(float)
    for j in np.flatnonzero(m_w <= 0.0):
        car = tm.wheel_car[wheels[j]]
        sprung = float(np.sum(np.diag(tm.Mzz)[(tm.z_car == car) & tm.z_is_translation]))
        m_w[j] = MASSLESS_WHEEL_FRACTION * sprung
    body_node, marker = -1, -1
    wheel_nodes: tuple[int, ...] = ()
    if n_c:
        Kwz, Cwz = tm.Kwz[wheels], tm.Cwz[wheels]
        M = np.block([[tm.Mzz, np.zeros((n_z, n_c))], [np.zeros((n_c, n_z)), np.diag(m_w)]])
        K = np.block([[tm.Kzz, Kwz.T], [Kwz, np.diag(tm.k_w[wheels])]])
        C = np.block([[tm.Czz, Cwz.T], [Cwz, np.diag(tm.c_w[wheels])]])
        nodes = []
        if n_z:
            body_node = _node(mbs, n_z, "train.z")
            nodes.append(body_node)
        if separate_wheels:
            wheel_nodes = tuple(_node(mbs, 1, f"train.{tm.wheel_names[w]}") for w in wheels)
        else:
            wheel_nodes = (_node(mbs, n_c, "train.wheels"),)
            marker = int(mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=wheel_nodes[0])))
        nodes += list(wheel_nodes)
        force = np.zeros(n_z + n_c)
        force[n_z:] = -tm.static_loads[wheels]  # carried to the deck by the constraint
        item = eii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=matrix_container(M),
                                     stiffnessMatrix=matrix_container(K), forceVector=force,
                                     jacobianUserFunction=zero_jacobian(n_z + n_c), name="train")
        if np.any(C):
            item.dampingMatrix = matrix_container(C)
        mbs.AddObject(item)
    return TrainBody(
        model="one-matrix", z_names=tm.z_names, z_coordinates=tuple((body_node, j) for j in range(n_z)),
        z_level=np.zeros(n_z), wheel_names=tm.wheel_names, contact=contact, wheel_mass=m_w,
        wheel_s=np.asarray(tm.wheel_s, dtype=float), static_loads=np.asarray(tm.static_loads, dtype=float),
        wheel_nodes=wheel_nodes, wheel_marker=marker, wheel_stiffness=np.asarray(tm.k_w[wheels], dtype=float),
        wheel_damping=np.asarray(tm.c_w[wheels], dtype=float),
    )
