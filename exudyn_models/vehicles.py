"""Trains as Exudyn bodies and spring-dampers, built from the fe_frame vehicle layouts.

Every vehicle of a `fe_frame.vehicles.train.Train` is read from its `VehicleLayout` (the same
object the reference back end turns into matrices), so each number exists once:

* a body with pitch inertia (car body, bogie) is a `NodeGenericODE2` with the two
  coordinates (y [m], θ [rad]) and an `ObjectGenericODE2` with mass matrix diag(m, J);
* a body without pitch (a sprung mass) and every wheelset is a `Node1D` with an
  `ObjectMass1D` of its own mass. A massless wheel (``mw = 0``) gets a tiny mass
  (`MASSLESS_WHEEL_FRACTION` of its vehicle's sprung mass): DESIGN measured a singular
  Jacobian for a massless wheel coordinate. Here, where the wheel is always held by its
  constraint, exactly zero mass also ran (sparse LU); the tiny mass keeps the Newton
  matrix regular whatever the solver and changes the contact force by < 1e-6 of W;
* a suspension (`SpringDamper`) is a linear spring-damper on the coordinates of the two
  bodies it joins: an `ObjectGenericODE2` with stiffness k·e·eᵀ and damping c·e·eᵀ, where
  e·q is the elongation (upper point) − (lower point) and carries the lever arms: a point
  at s on a body centred at s_c moves y + (s_c − s)·θ (fe_frame.vehicles.models convention).
  Exudyn's `CoordinateSpringDamper` joins two single coordinates and cannot carry a lever
  arm; planar rigid bodies with position markers would add an x coordinate per body and
  make the suspension geometry nonlinear (sin θ), which the linear reference does not have;
* a moving force has no body: its axle load acts on the deck only (see `contact`).

Vehicle coordinates are measured from static equilibrium on a level track: no gravity
acts in the Exudyn model, the springs carry no pre-load, and the static wheel loads are
applied to the deck separately (fe_frame.solver.coupled convention).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.modal_body import matrix_container
from fe_frame.vehicles.models import VehicleLayout
from fe_frame.vehicles.train import Train, train_matrices

#: Mass given to a massless wheel, as a fraction of its vehicle's non-wheel mass. Its
#: inertia force m·ÿ enters the contact force; at 1e-6 it is below 1e-6 of the static load
#: for wheel accelerations up to g.
MASSLESS_WHEEL_FRACTION = 1e-6


@dataclass(frozen=True)
class TrainBodies:
    """Exudyn item numbers of a train, in the DOF order of `fe_frame.vehicles.train.train_matrices`.

    Attributes
    ----------
    z_names : tuple of str
        Free vehicle DOFs, e.g. "car2.body.theta" (as `TrainMatrices.z_names`).
    z_node, z_coordinate : ndarray of int, shape (n_z,)
        Exudyn node and its coordinate index holding each free DOF.
    wheel_names : tuple of str
        As `TrainMatrices.wheel_names` (moving forces appear as "carN.axleM").
    wheel_node : ndarray of int, shape (n_w,)
        `Node1D` of each wheel; -1 for a moving-force axle (no body).
    wheel_mass : ndarray, shape (n_w,)
        Mass of each wheel node in the Exudyn model [kg] (0 for moving-force axles).
    wheel_s : ndarray, shape (n_w,)
        Wheel positions behind the train's front [m].
    static_loads : ndarray, shape (n_w,)
        Static downward wheel loads W [N] on a level rigid track.
    body_nodes : tuple of int
        Every node with free vehicle DOFs (for sensors).
    """

    z_names: tuple[str, ...]
    z_node: np.ndarray
    z_coordinate: np.ndarray
    wheel_names: tuple[str, ...]
    wheel_node: np.ndarray
    wheel_mass: np.ndarray
    wheel_s: np.ndarray
    static_loads: np.ndarray
    body_nodes: tuple[int, ...]

    @property
    def n_z(self) -> int:
        return int(self.z_node.size)

    @property
    def n_w(self) -> int:
        return int(self.wheel_node.size)

    @property
    def contact(self) -> np.ndarray:
        """Boolean mask (n_w,): wheels that are bodies held on the rail (not moving forces)."""
        return self.wheel_node >= 0


def _add_point_mass(mbs: exu.MainSystem, mass: float, name: str) -> int:
    node = mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialVelocities=[0.0],
                                  name=name))
    mbs.AddObject(eii.ObjectMass1D(nodeNumber=node, mass=float(mass), name=f"{name}.mass"))
    return int(node)


def _add_pitching_body(mbs: exu.MainSystem, mass: float, inertia: float, name: str) -> int:
    node = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0, 0.0], initialCoordinates=[0.0, 0.0],
                                           initialCoordinates_t=[0.0, 0.0], numberOfODE2Coordinates=2, name=name))
    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=matrix_container(np.diag([mass, inertia])),
                                        name=f"{name}.mass"))
    return int(node)


def _add_suspension(mbs: exu.MainSystem, k: float, c: float, nodes: list[int], e: np.ndarray, name: str) -> int:
    """Spring-damper with elongation e·q over the coordinates of ``nodes`` (concatenated)."""
    n = e.size
    K = k * np.outer(e, e)
    item = eii.ObjectGenericODE2(nodeNumbers=nodes, massMatrix=matrix_container(np.zeros((n, n))),
                                 stiffnessMatrix=matrix_container(K), name=name)
    if c:
        item.dampingMatrix = matrix_container(c * np.outer(e, e))
    return mbs.AddObject(item)


def _add_vehicle(mbs: exu.MainSystem, layout: VehicleLayout, prefix: str):  # noqa: ANN202
    """Bodies and suspensions of one vehicle; returns its DOF and wheel records."""
    free = [b for b in layout.bodies if not b.is_wheel]
    wheels = [b for b in layout.bodies if b.is_wheel]
    sprung = sum(b.mass for b in free)
    where: dict[str, tuple[int, bool, float]] = {}  # body -> (node, has pitch, s_c)
    y_dofs, th_dofs, nodes = [], [], []
    for b in free:
        name = f"{prefix}.{b.name}"
        if b.inertia is None:
            node = _add_point_mass(mbs, b.mass, name)
        else:
            node = _add_pitching_body(mbs, b.mass, b.inertia, name)
            th_dofs.append((f"{name}.theta", node, 1))
        where[b.name] = (node, b.inertia is not None, b.s)
        y_dofs.append((f"{name}.y", node, 0))
        nodes.append(node)
    wheel_rec = []
    for b in wheels:
        m = b.mass if b.mass > 0 else MASSLESS_WHEEL_FRACTION * sprung
        node = _add_point_mass(mbs, m, f"{prefix}.{b.name}")
        where[b.name] = (node, False, b.s)
        wheel_rec.append((f"{prefix}.{b.name}", node, m))
    for sd in layout.springs:
        parts, e = [], []
        for body, sign in ((sd.upper, 1.0), (sd.lower, -1.0)):
            node, pitch, sc = where[body]
            parts.append(node)
            e += [sign, sign * (sc - sd.s)] if pitch else [sign]
        _add_suspension(mbs, sd.k, sd.c, parts, np.array(e), f"{prefix}.{sd.name}")
    return y_dofs + th_dofs, wheel_rec, nodes


def add_train(mbs: exu.MainSystem, train: Train) -> TrainBodies:
    """Add every vehicle of ``train`` to ``mbs``, at rest in static equilibrium.

    Returns
    -------
    TrainBodies
        Item numbers in the DOF and wheel order of `train_matrices(train)`.

    Raises
    ------
    RuntimeError
        If the DOF or wheel order built here differs from `train_matrices` (the two must
        describe the same train).
    """
    tm = train_matrices(train)
    z, wheels, body_nodes = [], [], []
    for i, vehicle in enumerate(train.vehicles):
        layout = vehicle.layout()
        prefix = f"car{i + 1}"
        if layout.axle_loads:
            wheels += [(f"{prefix}.axle{j + 1}", -1, 0.0) for j in range(len(layout.axle_loads))]
            continue
        dofs, w, nodes = _add_vehicle(mbs, layout, prefix)
        z += dofs
        wheels += w
        body_nodes += nodes
    z_names = tuple(d[0] for d in z)
    wheel_names = tuple(w[0] for w in wheels)
    if z_names != tm.z_names or wheel_names != tm.wheel_names:
        raise RuntimeError(
            f"Exudyn train DOFs {z_names[:4]}… / wheels {wheel_names[:4]}… differ from train_matrices "
            f"{tm.z_names[:4]}… / {tm.wheel_names[:4]}…"
        )
    return TrainBodies(
        z_names=z_names,
        z_node=np.array([d[1] for d in z], dtype=int), z_coordinate=np.array([d[2] for d in z], dtype=int),
        wheel_names=wheel_names, wheel_node=np.array([w[1] for w in wheels], dtype=int),
        wheel_mass=np.array([w[2] for w in wheels], dtype=float),
        wheel_s=np.asarray(tm.wheel_s, dtype=float), static_loads=np.asarray(tm.static_loads, dtype=float),
        body_nodes=tuple(body_nodes),
    )
