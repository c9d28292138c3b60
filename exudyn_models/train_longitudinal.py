"""The train's longitudinal dynamics in Exudyn (`fe_frame.vehicles.longitudinal.TrainDynamics`): its bodies'
inertia carried through traction rods, primary guidance and couplers to the wheels and the deck.

Every body of the multibody train has a longitudinal coordinate ξ, its displacement in the train's
frame, which moves with the prescribed motion (`exudyn_models.vehicle_items`). `TrainLongitudinal`
adds, from each vehicle's layout:

* the d'Alembert force −m·a(t) of that frame on every body's ξ: a `LoadCoordinate` whose value the
  PreStep of each step sets to its end time's (a load user function would be called at every
  residual evaluation, the PreStep once per step); zero in the static start, so the links are
  unloaded at t = 0 and the brakes act from then on;
* a traction rod between a car body and each of its bogies (a layout spring-damper between two
  bodies): `ObjectConnectorCoordinateSpringDamper` on their ξ markers;
* the primary guidance of a body carrying wheels (a bogie, or a body without bogies): its hold,
  kept active in the run with n_axles·k_primary and n_axles·c_primary;
* a coupler between the car bodies (each layout's first body) of adjacent vehicles.

The force in a body's hold, k·ξ + c·ξ̇, is the longitudinal wheel–rail force of its axles, shared
equally between them; each wheelset (no longitudinal coordinate) adds its own −m_w·a(t). These
forces load the deck at the axles' prescribed positions through the deck's horizontal rows at rail
level (`exudyn_models.deck_rows.DeckRows.horizontal_values`, as prescribed forces do), written with
them into the structure bodies' force vectors by `exudyn_models.deck_loads.MovingLoads`. Two
approximations, both measured (the slow test of tests/exudyn_models/test_train_dynamics.py):

* the hold's deflection is ξ against the train's frame, not against the rail under the wheels: the
  deck's own horizontal displacement there (the pier-top sway, 15 mm for two coaches braking at 1 m/s²
  on the 3-bay viaduct) does not act back on the vehicles, so the train's mass does not follow the deck's
  sway, as in `TrainInertia`. What that leaves out, estimated by adding the train's mass rigidly to that
  deck: +1.7 % on the peak sway (first sway mode 0.426 → 0.411 Hz). Taken against the rail, the
  deflection would jump at the deck's ends (rigid ground before, the swaying deck after): a track's
  longitudinal resistance (track–bridge interaction), which is not modelled, belongs there;
* the deck force of a step is the hold force at the step's start (the state the PreStep sees),
  carried to its end by one Taylor term, F + dt·Ḟ with Ḟ = k·ξ̇ + c·ξ̈ (predicted coordinates
  ξ + dt·ξ̇, ξ̇ + dt·ξ̈). Halving dt = 2 ms moves the peak sway of that case by 2.9e-4 with it and 4.5e-4
  without it, against 1.4e-4 for the prescribed `TrainInertia`.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies
from exudyn_models.train_body import TrainBody
from exudyn_models.vehicle_items import VehicleBody
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.scenario import Scenario
from fe_frame.vehicles.longitudinal import TrainDynamics
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.plugin import PluginVehicle
from fe_frame.vehicles.train import Train
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, block_length


def train_dynamics(mbs: exu.MainSystem, structure: StructureBodies, rows: DeckRows, element_body: np.ndarray,
                   body: TrainBody, scenario: Scenario) -> TrainLongitudinal | None:
    """The `TrainLongitudinal` of ``scenario``'s train in ``mbs`` if its ``longitudinal`` is a `TrainDynamics`, else
    None (a prescribed force history, or none)."""
    if not isinstance(scenario.longitudinal, TrainDynamics):
        return None
    return TrainLongitudinal(mbs, structure, rows, element_body, body, scenario.train, scenario.longitudinal,
                             f"scenario {scenario.name!r}")


def _car_bodies(train: Train, body: TrainBody, where: str) -> list[list[VehicleBody]]:
    """The train's bodies grouped by vehicle (each in its layout's order), checked against the layouts."""
    if body.model != "multibody":
        raise UnsupportedScenarioError(f"{where}: TrainDynamics needs the vehicles' bodies, built by the multibody "
                                       f"train; train_model = {body.model!r} has none (give train_model = 'multibody')")
    cars, start = [], 0
    for i, v in enumerate(train.vehicles):
        if isinstance(v, PluginVehicle):
            raise UnsupportedScenarioError(
                f"{where}: TrainDynamics builds the longitudinal links from the built-in vehicles' layouts; vehicle "
                f"{i + 1} ({v.label!r}) is an Exudyn plug-in without one")
        names = [b.name for b in v.layout().bodies if not b.is_wheel]
        cars.append(list(body.bodies[start:start + len(names)]))
        if [b.name for b in cars[-1]] != names:
            raise RuntimeError(f"car{i + 1}: the train's bodies {[b.name for b in cars[-1]]} are not its layout's "
                               f"{names}")
        start += len(names)
    return cars


class TrainLongitudinal:
    """The longitudinal items of a multibody train and the deck forces they transmit (module notes).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    structure : StructureBodies
    rows : DeckRows
    element_body : ndarray of int, shape (n_deck_elements,)
        The structure body of each deck element.
    body : TrainBody
        The multibody train in ``mbs``.
    train : Train
        Its description (the layouts' masses and links).
    force : TrainDynamics
    where : str
        How messages name the scenario.
    predictor : bool
        Carry the hold forces from the step's start to its end by one Taylor term (module notes); False: the
        start's forces (for measuring what the term does).

    Raises
    ------
    UnsupportedScenarioError
        For a one-matrix train or a plug-in vehicle (no layout to take the links from).
    """

    def __init__(self, mbs: exu.MainSystem, structure: StructureBodies, rows: DeckRows, element_body: np.ndarray,
                 body: TrainBody, train: Train, force: TrainDynamics, where: str, predictor: bool = True) -> None:
        self.mbs, self.structure, self.rows, self.force = mbs, structure, rows, force
        self.predictor = bool(predictor)
        self.element_body = np.asarray(element_body, dtype=int)
        cars = _car_bodies(train, body, where)
        wheel_index = {name: j for j, name in enumerate(body.wheel_names)}
        self.loads, self.masses, self.nodes = [], [], []  # d'Alembert loads, body masses [kg], body nodes
        wheels, owner, wheel_mass = [], [], []
        primary_nodes, primary_k, primary_c = [], [], []
        f = force
        for i, (v, bodies) in enumerate(zip(train.vehicles, cars)):
            car, layout = f"car{i + 1}", v.layout()
            by_name = {b.name: b for b in bodies}
            mass = {b.name: b.mass for b in layout.bodies}
            for b in bodies:
                self.loads.append(int(mbs.AddLoad(eii.LoadCoordinate(markerNumber=b.x_marker, load=0.0,
                                                                     name=f"{car}.{b.name}.inertia"))))
                self.masses.append(mass[b.name])
                self.nodes.append(b.node)
            carried: dict[str, set[str]] = {b.name: set() for b in bodies}
            linked = set()
            for sd in layout.springs:
                upper, lower = by_name.get(sd.upper), by_name.get(sd.lower)
                if upper is not None and lower is not None:  # car body to bogie: a traction rod
                    linked |= {upper.name, lower.name}
                    mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
                        markerNumbers=[upper.x_marker, lower.x_marker], stiffness=f.k_secondary,
                        damping=f.c_secondary, name=f"{car}.{sd.name}.traction-rod"))
                elif upper is not None:
                    carried[upper.name].add(sd.lower)
            loose = [b.name for b in bodies if not carried[b.name] and b.name not in linked]
            if loose:
                raise UnsupportedScenarioError(f"{where}: TrainDynamics: body {loose[0]!r} of {car} carries no wheel "
                                               "and no bogie, so nothing ties it to the track longitudinally")
            for b in bodies:
                if carried[b.name]:  # its hold becomes the primary guidance of its axles
                    n = len(carried[b.name])
                    mbs.SetObjectParameter(b.hold, "stiffness", n * f.k_primary)
                    mbs.SetObjectParameter(b.hold, "damping", n * f.c_primary)
                    mbs.SetObjectParameter(b.hold, "activeConnector", True)
                    primary_nodes.append(b.node)
                    primary_k.append(f.k_primary)
                    primary_c.append(f.c_primary)
                    for w in sorted(carried[b.name]):
                        wheels.append(wheel_index[f"{car}.{w}"])
                        owner.append(len(primary_nodes) - 1)
                        wheel_mass.append(mass[w])
            if i:
                mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
                    markerNumbers=[cars[i - 1][0].x_marker, bodies[0].x_marker], stiffness=f.k_coupler,
                    damping=f.c_coupler, name=f"car{i}-{car}.coupler"))
        self.masses = np.array(self.masses)
        self.wheels = np.array(wheels, dtype=int)  # (n_a,): the wheels, in the train's wheel order of indices
        self.owner = np.array(owner, dtype=int)  # (n_a,): the primary body of each
        self.wheel_mass = np.array(wheel_mass)
        self.primary_nodes = primary_nodes
        self.k = np.array(primary_k)
        self.c = np.array(primary_c)
        self.wheel_s = np.asarray(body.wheel_s, dtype=float)[self.wheels]
        self._index: np.ndarray | None = None
        self.dt, self.n_steps = 1.0, 0

    def configure(self, motion: TrainMotion, dt: float, n_steps: int) -> None:
        """Set a run's motion and time grid; the links start unloaded (zero d'Alembert loads at t = 0)."""
        self.dt, self.n_steps = float(dt), int(n_steps)
        self.acceleration = np.asarray(motion.acceleration(np.arange(self.n_steps + 1) * self.dt), dtype=float)
        self.acceleration[0] = 0.0  # the brakes act from t = 0 on: the static start sees none of it
        self.kinematics = WheelKinematics(self.rows.deck, motion, self.wheel_s)
        self._block_size = block_length(self.n_steps + 1, self.wheels.size * (self.rows.n_loc + 3))
        self._block = -1
        for load in self.loads:
            self.mbs.SetLoadParameter(load, "load", 0.0)
        self._set = 0.0  # the acceleration the loads hold

    def _predicted(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coordinates and velocities at ``index`` (global ODE2), at the step's start or carried to its end."""
        data = self.mbs.systemData
        x = np.asarray(data.GetODE2Coordinates())[index]
        v = np.asarray(data.GetODE2Coordinates_t())[index]
        if not self.predictor:
            return x, v
        return x + self.dt * v, v + self.dt * np.asarray(data.GetODE2Coordinates_tt())[index]

    def step(self, mbs: exu.MainSystem, k: int) -> np.ndarray:
        """Set the bodies' loads of step k (PreStep of step k) and return the generalised forces of the wheels'
        longitudinal forces at t_k on each structure body's coordinates, shape (n_bodies, n_loc)."""
        block, j = divmod(k, self._block_size)
        if block != self._block:
            self._fill(block)
        out = np.zeros((self.structure.n_bodies, self.rows.n_loc))
        a, b = self._step_ends[j], self._step_ends[j + 1]
        self.forces = (self.wheels[:0], np.zeros(0))
        if k and b > a:
            if self._index is None:  # after Assemble
                self._index = np.array([mbs.GetNodeODE2Index(n) for n in self.primary_nodes], dtype=int)
            wheel = self._wheel[a:b]
            owner = self.owner[wheel]
            x, v = self._predicted(self._index)
            x, v = x[owner], v[owner]
            fx = self.k[owner] * x + self.c[owner] * v - self.wheel_mass[wheel] * self.acceleration[k]
            np.add.at(out, self._body[a:b], fx[:, None] * self._values[a:b])
            self.forces = (self.wheels[wheel], fx)
        if self.acceleration[k] != self._set:  # constant a: set once
            for load, f in zip(self.loads, (-self.masses * self.acceleration[k]).tolist()):
                mbs.SetLoadParameter(load, "load", f)
            self._set = self.acceleration[k]
        return out

    def _fill(self, block: int) -> None:
        b = self._block_size
        k = np.arange(block * b, min((block + 1) * b, self.n_steps + 1))
        step, wheel, points = self.kinematics.deck_points(k * self.dt, derivatives=1)
        self._block, self._step_ends = block, np.searchsorted(step, np.arange(k.size + 1))
        self._wheel, self._body = wheel, self.element_body[points.element]
        self._values = self.rows.horizontal_values(points, self.force.height)  # (p, n_loc)
