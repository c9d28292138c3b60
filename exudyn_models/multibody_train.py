"""The multibody train: every vehicle built in Exudyn from its own description, standing under gravity.

`add_multibody_train` builds each vehicle of a train with its builder (`exudyn_models.vehicle_plugin`:
the built-in vehicles from their layouts, `exudyn_models.layout_vehicle`; a plug-in with its own
callable) at its place in the train's frame (car i's front end at x = −offset_i); a moving force
has no body and stays a deck load. The wheels' `Node1D` coordinates are what the wheel–rail
contact holds: one marker on all of them (through a carrier object without mass, one connector
for all wheels: DESIGN) or one node each.

The vehicles stand under their weight with springs unloaded at the reference geometry, so
their coordinates are absolute. Their *level-track equilibrium* — every wheel on a level rigid
rail — is Exudyn's own: `level_state` builds the same vehicles into a system of their own with
each wheel held at y = 0 and solves it statically (`MainSystem.SolveStatic`). It gives the
static wheel loads (the holds' reactions; a builder whose stated loads differ is refused), the
coordinates every run starts the train from (the nodes' initial values) and reports the
vehicle DOFs from (fe_frame.solver.coupled convention), and the wheels' own suspension
stiffness and damping there (`exudyn.solver.ComputeLinearizedSystem`) for free wheels' starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.modal_body import matrix_container, zero_jacobian
from exudyn_models.settings import static_settings
from exudyn_models.train_body import TrainBody
from exudyn_models.vehicle_items import VehicleBody, VehicleSite, add_ground, holds_on
from exudyn_models.vehicle_plugin import LOAD_TOLERANCE, build_vehicle, builder_of, vehicle_label
from fe_frame.errors import SimulationError
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.plugin import PluginVehicle
from fe_frame.vehicles.train import Train


@dataclass(frozen=True)
class _Built:
    """The train's items in one system, in build order."""

    nodes: tuple[int, ...]  # every node the vehicles added, in order
    z_names: tuple[str, ...]
    z_coordinates: tuple[tuple[int, int], ...]
    wheel_names: tuple[str, ...]
    contact: np.ndarray
    wheel_s: np.ndarray
    stated_loads: np.ndarray  # (n_w,): the builders' static loads, moving forces' loads
    wheel_markers: tuple[int, ...]  # (n_c,)
    wheel_nodes: tuple[int, ...]  # (n_c,)
    wheel_mass: np.ndarray  # (n_c,)
    wheel_vehicle: tuple[int, ...]  # (n_c,) vehicle index of each contact wheel
    bodies: tuple[VehicleBody, ...]
    holds: tuple[int, ...]  # the bodies' longitudinal holds (active in static solves only)
    ground: int


def _wheel_masses(mbs: exu.MainSystem, first_object: int, nodes: list[int]) -> list[float]:
    """The mass of the body object on each wheel node (objects from ``first_object`` on)."""
    mass = {}
    for i in range(first_object, mbs.systemData.NumberOfObjects()):
        item = mbs.GetObject(i)
        if "nodeNumber" in item and "mass" in item:
            mass[int(item["nodeNumber"])] = float(item["mass"])
    return [mass.get(n, 0.0) for n in nodes]


def _build(mbs: exu.MainSystem, train: Train, g: float) -> _Built:
    ground = add_ground(mbs)
    first_node = mbs.systemData.NumberOfNodes()
    z_names, z_coords, wheel_names, contact, s, loads = [], [], [], [], [], []
    markers, nodes, masses, owner, bodies, holds = [], [], [], [], [], []
    builders: dict[int, tuple] = {}
    for i, (v, offset) in enumerate(zip(train.vehicles, train.offsets)):
        car = f"car{i + 1}"
        if not isinstance(v, PluginVehicle) and v.layout().axle_loads:  # moving forces: deck loads, no body
            for j, (sa, P) in enumerate(v.layout().axle_loads):
                wheel_names.append(f"{car}.axle{j + 1}")
                contact.append(False)
                s.append(offset + sa)
                loads.append(P)
            continue
        site = VehicleSite(car, -float(offset), g, ground)
        key = id(v)  # identical vehicles of a train share one import and layout
        if key not in builders:
            builders[key] = builder_of(v)
        first_object = mbs.systemData.NumberOfObjects()
        parts = build_vehicle(mbs, site, v, builders[key])
        wheel_nodes = [int(mbs.GetMarker(int(m))["nodeNumber"]) for m in parts.wheel_markers]
        z_names += [f"{car}.{out.name}" for out in parts.outputs]
        z_coords += [(int(out.node), int(out.coordinate)) for out in parts.outputs]
        wheel_names += [f"{car}.{n}" for n in parts.wheel_names]
        contact += [True] * len(wheel_nodes)
        s += [offset + w for w in parts.wheel_s]
        loads += list(parts.static_loads)
        markers += [int(m) for m in parts.wheel_markers]
        nodes += wheel_nodes
        masses += _wheel_masses(mbs, first_object, wheel_nodes)
        owner += [i] * len(wheel_nodes)
        bodies += list(parts.bodies)
        holds += site.holds
    return _Built(tuple(range(first_node, mbs.systemData.NumberOfNodes())), tuple(z_names), tuple(z_coords),
                  tuple(wheel_names), np.array(contact, dtype=bool), np.array(s, dtype=float),
                  np.array(loads, dtype=float), tuple(markers), tuple(nodes), np.array(masses, dtype=float),
                  tuple(owner), tuple(bodies), tuple(holds), ground)


@dataclass(frozen=True)
class LevelState:
    """The train at rest on a level rigid track, as Exudyn's static solve finds it.

    Attributes
    ----------
    coordinates : tuple of ndarray
        Coordinates of each node the vehicles add, in build order.
    static_loads : ndarray, shape (n_c,)
        Downward load of each contact wheel on the rail [N].
    M, K, D : ndarray, shape (n_z + n_c, n_z + n_c)
        Mass, stiffness and damping of the vehicles linearised there (`exudyn.solver.ComputeLinearizedSystem`)
        on their DOFs (the order of `exudyn_models.train_body.TrainBody.z_names`) and then the contact
        wheels' coordinates: what `fe_frame.vehicles.train.train_matrices` assembles for the built-in
        vehicles, found here from the Exudyn items alone. ``wheel_stiffness`` and ``wheel_damping``
        are the wheels' diagonal entries.
    """

    coordinates: tuple[np.ndarray, ...]
    static_loads: np.ndarray
    M: np.ndarray
    K: np.ndarray
    D: np.ndarray

    @property
    def wheel_stiffness(self) -> np.ndarray:
        n_c = self.static_loads.size
        return np.diag(self.K)[self.K.shape[0] - n_c:].copy()

    @property
    def wheel_damping(self) -> np.ndarray:
        n_c = self.static_loads.size
        return np.diag(self.D)[self.D.shape[0] - n_c:].copy()


def level_state(train: Train, g: float = GRAVITY) -> LevelState:
    """The level-track equilibrium of ``train``'s vehicles, solved by Exudyn (module notes).

    Raises
    ------
    ValueError
        If a builder's stated static loads differ from the solved ones by more than
        `exudyn_models.vehicle_plugin.LOAD_TOLERANCE` (naming the vehicle and both).
    SimulationError
        If the vehicles' Exudyn assembly or static solve fails (a coordinate held by nothing),
        naming the vehicles.
    """
    import exudyn.solver as exs

    mbs = exu.SystemContainer().AddSystem()
    built = _build(mbs, train, g)
    holds = [int(mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[built.ground, m]))) for m in built.wheel_markers]
    labels = sorted({vehicle_label(train.vehicles[i]) for i in built.wheel_vehicle})
    try:  # the system holds the vehicles only: a model error is theirs
        mbs.Assemble()
    except exu.ExudynError as exc:
        raise SimulationError(f"vehicles {', '.join(map(repr, labels))}: their Exudyn assembly failed: {exc}") from exc
    settings = static_settings()
    try:
        with holds_on(mbs, built.holds):
            ok = mbs.SolveStatic(settings)
    except (exu.ExudynError, RuntimeError, ValueError) as exc:
        ok, why = False, str(exc)
    else:
        why = "SolveStatic returned False"
    if not ok:
        raise SimulationError(f"vehicles {', '.join(map(repr, labels))}: Exudyn found no static equilibrium on a level "
                              f"track ({why}); is every coordinate held by a spring, a joint or a constraint?")
    X = np.asarray(mbs.systemData.GetODE2Coordinates())
    coords = []
    for n in built.nodes:
        size = len(mbs.GetNode(n).get("referenceCoordinates", []))
        start = mbs.GetNodeODE2Index(n) if size else 0
        coords.append(X[start:start + size].copy())
    # The hold's force on the wheel coordinate is its reaction: the rail's upward force on the wheel.
    W = np.array([float(np.ravel(mbs.GetObjectOutput(h, exu.OutputVariableType.Force))[0]) for h in holds])
    _check_loads(train, built, W)
    M, K, D = exs.ComputeLinearizedSystem(mbs, settings)
    idx = np.array([mbs.GetNodeODE2Index(n) + j for n, j in built.z_coordinates]
                   + [mbs.GetNodeODE2Index(n) for n in built.wheel_nodes], dtype=int)
    block = np.ix_(idx, idx)
    return LevelState(tuple(coords), W, np.asarray(M)[block], np.asarray(K)[block], np.asarray(D)[block])


def _check_loads(train: Train, built: _Built, W: np.ndarray) -> None:
    stated = built.stated_loads[built.contact]
    names = np.array(built.wheel_names)[built.contact]
    for j, (a, b) in enumerate(zip(stated, W)):
        if not math.isclose(a, b, rel_tol=LOAD_TOLERANCE):
            v = built.wheel_vehicle[j]
            raise ValueError(f"vehicle {vehicle_label(train.vehicles[v])!r} (car{v + 1}): wheel {names[j]} states a "
                             f"static load of {float(a)!r} N, Exudyn's static solve on a level track gives "
                             f"{float(b)!r} N")


def add_multibody_train(mbs: exu.MainSystem, train: Train, *, separate_wheels: bool = False,
                        g: float = GRAVITY, level: LevelState | None = None) -> TrainBody:
    """Add ``train``'s vehicles to ``mbs`` at rest at their level-track equilibrium.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    train : Train
    separate_wheels : bool
        Give no marker on all wheels (the contact takes each wheel's node on its own).
    g : float
        Gravity [m/s²].
    level : LevelState, optional
        The train's level-track equilibrium (`level_state`, solved here if None).
    """
    level = level_state(train, g) if level is None else level
    built = _build(mbs, train, g)
    if len(built.nodes) != len(level.coordinates):
        raise SimulationError(f"the train's builders added {len(built.nodes)} nodes here and "
                              f"{len(level.coordinates)} to the level-track system: a builder must add the same items "
                              "every time")
    for node, x in zip(built.nodes, level.coordinates):
        if x.size:
            mbs.SetNodeParameter(node, "initialCoordinates", x.tolist())
    start = dict(zip(built.nodes, level.coordinates))
    marker = -1
    n_c = len(built.wheel_nodes)
    if n_c and not separate_wheels:
        # A carrier without mass bundles the wheel nodes for one marker, coordinates in wheel order.
        carrier = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=list(built.wheel_nodes), massMatrix=matrix_container(np.zeros((n_c, n_c))),
            jacobianUserFunction=zero_jacobian(n_c), name="wheel-carrier"))
        marker = int(mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=carrier)))
    static = built.stated_loads.copy()
    static[built.contact] = level.static_loads
    return TrainBody(
        model="multibody", z_names=built.z_names, z_coordinates=built.z_coordinates,
        z_level=np.array([start[n][j] for n, j in built.z_coordinates], dtype=float),
        wheel_names=built.wheel_names, contact=built.contact, wheel_mass=built.wheel_mass, wheel_s=built.wheel_s,
        static_loads=static, wheel_nodes=built.wheel_nodes, wheel_marker=marker,
        wheel_stiffness=level.wheel_stiffness, wheel_damping=level.wheel_damping, bodies=built.bodies,
        holds=built.holds,
    )
