"""The whole train as one Exudyn body, from the matrices the reference back end assembles.

`fe_frame.vehicles.train.train_matrices` stacks every vehicle's M, C, K on the free body
DOFs z (all cars) and the wheel coordinates; here they become one `ObjectGenericODE2`
over two `NodeGenericODE2`: the bodies' z (n_z coordinates) and the contact wheels' y
(n_c coordinates, one node so that the wheel–rail constraint can take them as one
marker). Its ``jacobianUserFunction`` returns zero (there is no user force), so Exudyn
adds K and D analytically: without it Exudyn differentiates every object numerically
(DESIGN: 45 small vehicle objects cost ~300 µs per step at five coaches, one object with
a zero Jacobian ~10 µs).

The static wheel loads W are a constant ``forceVector`` of −W on the wheel coordinates:
the constraint carries them to the deck, and −λ of the constraint is the whole upward rail
force. Vehicle coordinates are measured from static equilibrium on a level track (no
gravity, unloaded springs; fe_frame.solver.coupled convention). A moving-force axle has no
body: it appears only as a deck load (`exudyn_models.contact`).

A massless wheel (m_w = 0) gets `MASSLESS_WHEEL_FRACTION` of its car's sprung mass: a
massless coordinate held only by its constraint makes the Newton matrix singular for the
dense solver (DESIGN); the inertia force added is < 1e-6 of W for wheel accelerations up to g.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.modal_body import matrix_container, zero_jacobian
from fe_frame.vehicles.train import Train, train_matrices

#: Mass given to a massless wheel, as a fraction of its car's sprung (non-wheel) mass.
MASSLESS_WHEEL_FRACTION = 1e-6


@dataclass(frozen=True)
class TrainBody:
    """A train in its Exudyn system, in the DOF and wheel order of `train_matrices`.

    Attributes
    ----------
    z_names : tuple of str
        Free vehicle DOFs, e.g. "car2.body.theta".
    wheel_names : tuple of str
        Every wheel or moving-force axle ("carN.axleM").
    contact : ndarray of bool, shape (n_w,)
        Wheels that are bodies held on the rail (False: a moving-force axle).
    wheel_mass : ndarray, shape (n_c,)
        Mass of each contact wheel coordinate in the Exudyn model [kg].
    wheel_s : ndarray, shape (n_w,)
        Wheel positions behind the train's front [m].
    static_loads : ndarray, shape (n_w,)
        Static downward wheel loads W [N].
    body_node : int
        The node of z (-1 if there is none).
    wheel_nodes : tuple of int
        The node of the contact wheels' y: one for all, or one per wheel (``separate_wheels``).
    object : int
        The train's `ObjectGenericODE2` (-1 without contact wheels).
    """

    z_names: tuple[str, ...]
    wheel_names: tuple[str, ...]
    contact: np.ndarray
    wheel_mass: np.ndarray
    wheel_s: np.ndarray
    static_loads: np.ndarray
    body_node: int
    wheel_nodes: tuple[int, ...]
    object: int

    @property
    def wheel_node(self) -> int:
        """The one node of all contact wheels (only without ``separate_wheels``)."""
        if len(self.wheel_nodes) != 1:
            raise RuntimeError(f"the train has {len(self.wheel_nodes)} wheel nodes, not one")
        return self.wheel_nodes[0]

    @property
    def n_z(self) -> int:
        return len(self.z_names)

    @property
    def n_w(self) -> int:
        return int(self.contact.size)

    @property
    def n_c(self) -> int:
        return int(np.count_nonzero(self.contact))


def _node(mbs: exu.MainSystem, n: int, name: str) -> int:
    zeros = [0.0] * n
    return int(mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=zeros, initialCoordinates=zeros,
                                               initialCoordinates_t=zeros, numberOfODE2Coordinates=n, name=name)))


def add_train_body(mbs: exu.MainSystem, train: Train, *, separate_wheels: bool = False) -> TrainBody:
    """Add ``train`` to ``mbs`` as one body at rest in static equilibrium.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    train : Train
    separate_wheels : bool
        One node per contact wheel (for constraints on one wheel each) instead of one for all.

    Returns
    -------
    TrainBody
    """
    tm = train_matrices(train)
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
    body_node = obj = -1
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
        nodes += list(wheel_nodes)
        force = np.zeros(n_z + n_c)
        force[n_z:] = -tm.static_loads[wheels]  # carried to the deck by the constraint
        item = eii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=matrix_container(M),
                                     stiffnessMatrix=matrix_container(K), forceVector=force,
                                     jacobianUserFunction=zero_jacobian(n_z + n_c), name="train")
        if np.any(C):
            item.dampingMatrix = matrix_container(C)
        obj = int(mbs.AddObject(item))
    return TrainBody(
        z_names=tm.z_names, wheel_names=tm.wheel_names, contact=contact, wheel_mass=m_w,
        wheel_s=np.asarray(tm.wheel_s, dtype=float), static_loads=np.asarray(tm.static_loads, dtype=float),
        body_node=body_node, wheel_nodes=wheel_nodes, object=obj,
    )
