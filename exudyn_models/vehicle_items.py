"""The Exudyn items vehicles are made of — rigid bodies, point bodies, wheels, vertical spring-dampers — and
what a vehicle builder returns (`VehicleParts`: its wheel markers, their positions and loads, its outputs).

Built-in vehicles (`exudyn_models.layout_vehicle`) and user plug-ins (`exudyn_models.vehicle_plugin`)
are built from these, in the plane x–y of a frame that moves with the train: x forward (the
train runs in +x), y up, a point s [m] behind the vehicle's front end at x = x_front − s
(`VehicleSite`), with the items DESIGN measured fastest for a vehicle in Exudyn 1.13:

* a car body or bogie: `NodeRigidBody2D` + `ObjectRigidBody2D` (x, y, pitch θ counter-clockwise,
  so a point at s on a body centred at s_c moves y + (s_c − s)·θ, as in `fe_frame.vehicles.models`);
* a body without pitch (a sprung mass): `NodePoint2D` + `ObjectMassPoint2D` (x, y; free Jacobian);
* a wheel: `Node1D` + `ObjectMass1D`, its one coordinate the vertical displacement, so that the
  wheel–rail contact can take the wheels' coordinates as they are;
* a suspension: `ObjectConnectorCartesianSpringDamper` with stiffness and damping (0, k, 0)
  between `MarkerBodyPosition` markers at the attachment points: a vertical force
  k·Δy + c·Δẏ at the true lever arms, with an analytic Jacobian.

Gravity is a `LoadCoordinate` −m·g on each body's vertical coordinate (the mass a layout gives,
not the small mass a massless wheel gets for the solver), so a vehicle rests on its wheels under
its weight and the wheel–rail force includes the static load.

The longitudinal coordinate x of every body moves with the train: in a run no force acts along
x (the suspensions act vertically, gravity downwards), so x keeps its reference value in the
train's frame and the body follows the train's prescribed motion exactly. Each body carries a
*hold* (``VehicleBody.hold``): a spring of `HOLD_STIFFNESS` from the ground to its x, active in
the static solves (an x without stiffness would make them singular) and inactive in a run,
where a constraint per body would cost unknowns for nothing (measured: 7 % of a step at five
coaches). A longitudinal force on a body (braking, traction) is a `LoadCoordinate` on
``VehicleBody.x_marker``; a coupler between cars a spring-damper between two bodies' ``x_marker``
(`ObjectConnectorCoordinateSpringDamper`); what ties the train to its prescribed motion under
such forces is a hold kept active in the run, with the draw gear's stiffness and damping
(``mbs.SetObjectParameter(body.hold, "activeConnector", True)``, and its "stiffness",
"damping"): the back end switches every hold on for its static solves and back to the state
it found for the run. None of it needs the vehicle rebuilt.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from fe_frame.ranges import number, physical

#: Stiffness [N/m] of a body's longitudinal hold in the static solves (any positive value: no
#: static force acts along x).
HOLD_STIFFNESS = 1e8

#: Rotates an `ObjectMass1D`'s coordinate axis (its local x) onto the vertical y.
VERTICAL = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class VehicleSite:
    """Where a vehicle is built in its system.

    Attributes
    ----------
    name : str
        Prefix of its items' names, e.g. "car3".
    x_front : float
        Reference x [m] of the vehicle's front end in the train's frame (the train's front at 0).
    gravity : float
        g [m/s²] of the gravity loads.
    ground : int
        A `MarkerNodeCoordinate` on a ground node, for the holds of the bodies' x.
    holds : list of int
        The holds built so far (`add_rigid_body`, `add_point_body` append theirs; a plug-in with
        other bodies appends the springs or constraints that hold them in static solves).
    """

    name: str
    x_front: float
    gravity: float
    ground: int
    holds: list = field(default_factory=list, compare=False)

    def x(self, s: float) -> float:
        """Reference x [m] of the point s [m] behind the vehicle's front end."""
        return self.x_front - float(s)


@dataclass(frozen=True)
class VehicleBody:
    """A body of a vehicle in its system (a car body, a bogie, a sprung mass).

    Attributes
    ----------
    name : str
        Its name within the vehicle, e.g. "bogie1".
    node, object : int
        Its node (`NodeRigidBody2D`, or `NodePoint2D` without pitch) and body object.
    s : float
        Its centre, behind the vehicle's front end [m].
    pitch : bool
        Whether it has a pitch coordinate (node coordinate 2).
    x_marker, y_marker : int
        `MarkerNodeCoordinate` markers on its x and y (coordinates 0 and 1).
    hold : int
        The spring holding its x to the train's frame in static solves (module notes; -1: none, a
        joint ties its x to a held body).
    """

    name: str
    node: int
    object: int
    s: float
    pitch: bool
    x_marker: int
    y_marker: int
    hold: int
    _points: dict = field(default_factory=dict, compare=False, repr=False)

    def point(self, mbs: exu.MainSystem, s: float) -> int:
        """A `MarkerBodyPosition` on the body at s [m] behind the vehicle's front (made once per point)."""
        key = round(float(s), 12)
        if key not in self._points:
            if not self.pitch and abs(s - self.s) > 1e-12:
                raise ValueError(f"body {self.name!r} has no pitch: attach at its centre s = {self.s} m, got s = {s} m")
            self._points[key] = int(mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=self.object,
                                                                          localPosition=[self.s - s, 0.0, 0.0])))
        return self._points[key]


@dataclass(frozen=True)
class Wheel:
    """A wheel of a vehicle: a vertical mass on the rail.

    Attributes
    ----------
    name : str
        Its name within the vehicle, e.g. "wheel3".
    node, object : int
        Its `Node1D` and `ObjectMass1D`.
    s : float
        Its position behind the vehicle's front end [m].
    marker : int
        `MarkerNodeCoordinate` on its vertical coordinate: the wheel marker the contact holds on the rail.
    position : int
        `MarkerBodyPosition` at its centre, for suspensions.
    mass : float
        The mass of its `ObjectMass1D` [kg] (a massless wheel's small solver mass, `add_wheel`).
    """

    name: str
    node: int
    object: int
    s: float
    marker: int
    position: int
    mass: float

    def point(self, mbs: exu.MainSystem, s: float) -> int:
        """The wheel's `position` marker (a wheel has one attachment point, its centre)."""
        if abs(s - self.s) > 1e-12:
            raise ValueError(f"wheel {self.name!r} is at s = {self.s} m, a spring cannot attach at s = {s} m")
        return self.position


def _weight(mbs: exu.MainSystem, marker: int, mass: float, site: VehicleSite, name: str) -> None:
    if mass > 0.0:
        mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=-mass * site.gravity, name=f"{name}.weight"))


def _body(mbs: exu.MainSystem, site: VehicleSite, name: str, node: int, obj: int, s: float, pitch: bool,
          mass: float, held: bool) -> VehicleBody:
    x_marker = int(mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)))
    y_marker = int(mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=1)))
    hold = -1
    if held:
        hold = int(mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[site.ground, x_marker], stiffness=HOLD_STIFFNESS, activeConnector=False,
            name=f"{site.name}.{name}.x-hold")))
        site.holds.append(hold)
    _weight(mbs, y_marker, mass, site, f"{site.name}.{name}")
    return VehicleBody(name, node, obj, float(s), pitch, x_marker, y_marker, hold)


def add_rigid_body(mbs: exu.MainSystem, site: VehicleSite, name: str, *, mass: float, inertia: float,
                   s: float, held: bool = True) -> VehicleBody:
    """A body with bounce and pitch (mass [kg], pitch inertia [kg·m²] about its centre at s [m]), under its weight.

    ``held``: give it a longitudinal hold (module notes); False for a body whose x a joint ties to a
    held one (two holds on a jointed pair would fight the joint once the bodies pitch).
    """
    where = f"{site.name}.{name}"
    mass = physical(f"{where}.mass", mass, "mass", lo_open=True)
    inertia = physical(f"{where}.inertia", inertia, "inertia", lo_open=True)
    s = number(f"{where}.s", s, unit="m")
    node = int(mbs.AddNode(eii.NodeRigidBody2D(referenceCoordinates=[site.x(s), 0.0, 0.0], name=where)))
    obj = int(mbs.AddObject(eii.ObjectRigidBody2D(mass=mass, inertia=inertia, nodeNumber=node, name=where)))
    return _body(mbs, site, name, node, obj, s, True, mass, held)


def add_point_body(mbs: exu.MainSystem, site: VehicleSite, name: str, *, mass: float, s: float,
                   held: bool = True) -> VehicleBody:
    """A body without pitch (mass [kg] at s [m]; springs attach at its centre), under its weight (``held``:
    as for `add_rigid_body`)."""
    where = f"{site.name}.{name}"
    mass = physical(f"{where}.mass", mass, "mass", lo_open=True)
    s = number(f"{where}.s", s, unit="m")
    node = int(mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[site.x(s), 0.0], name=where)))
    obj = int(mbs.AddObject(eii.ObjectMassPoint2D(mass=mass, nodeNumber=node, name=where)))
    return _body(mbs, site, name, node, obj, s, False, mass, held)


def add_wheel(mbs: exu.MainSystem, site: VehicleSite, name: str, *, mass: float, s: float,
              solver_mass: float = 0.0) -> Wheel:
    """A wheel of ``mass`` [kg] at s [m], under its weight, its vertical coordinate measured from the rail's level.

    A massless wheel (``mass`` 0) is given ``solver_mass`` [kg] > 0 for the solver only: a
    coordinate without mass held only by its constraint makes the Newton matrix singular
    (DESIGN); its weight stays that of ``mass``.
    """
    where = f"{site.name}.{name}"
    mass = physical(f"{where}.mass", mass, "mass")
    s = number(f"{where}.s", s, unit="m")
    m = mass if mass > 0.0 else number(f"{where}.solver_mass", solver_mass, lo=0.0, lo_open=True, unit="kg")
    node = int(mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                      initialVelocities=[0.0], name=where)))
    obj = int(mbs.AddObject(eii.ObjectMass1D(mass=m, nodeNumber=node, referencePosition=[site.x(s), 0.0, 0.0],
                                             referenceRotation=VERTICAL, name=where)))
    marker = int(mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)))
    position = int(mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=obj, localPosition=[0.0, 0.0, 0.0])))
    _weight(mbs, marker, mass, site, where)
    return Wheel(name, node, obj, s, marker, position, m)


def add_suspension(mbs: exu.MainSystem, site: VehicleSite, name: str, upper: VehicleBody | Wheel,
                   lower: VehicleBody | Wheel, *, k: float, c: float, s: float) -> int:
    """A vertical spring k [N/m] and damper c [N·s/m] at s [m] from ``upper`` to ``lower``, unloaded at the
    reference geometry (every body at y = 0); returns the connector."""
    where = f"{site.name}.{name}"
    k = physical(f"{where}.k", k, "stiffness")
    c = physical(f"{where}.c", c, "damper")
    return int(mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[upper.point(mbs, s), lower.point(mbs, s)], stiffness=[0.0, k, 0.0], damping=[0.0, c, 0.0],
        name=where)))


def add_ground(mbs: exu.MainSystem) -> int:
    """A `MarkerNodeCoordinate` on a new ground node: the reference of the bodies' x holds."""
    node = int(mbs.AddNode(eii.NodePointGround(name="ground")))
    return int(mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)))


@contextmanager
def holds_on(mbs: exu.MainSystem, holds: Sequence[int]) -> Iterator[None]:
    """Switch the longitudinal ``holds`` on for a static solve, and back to their former states after it."""
    before = [bool(mbs.GetObjectParameter(h, "activeConnector")) for h in holds]
    for h in holds:
        mbs.SetObjectParameter(h, "activeConnector", True)
    try:
        yield
    finally:
        for h, active in zip(holds, before):
            mbs.SetObjectParameter(h, "activeConnector", active)


@dataclass(frozen=True)
class VehicleOutput:
    """A coordinate of a vehicle recorded as one of its DOFs: ``name`` (e.g. "body.y"), the node and its coordinate."""

    name: str
    node: int
    coordinate: int


@dataclass(frozen=True)
class VehicleParts:
    """What a vehicle builder returns.

    Attributes
    ----------
    wheel_markers : tuple of int
        The `MarkerNodeCoordinate` of each wheel's vertical coordinate, front to rear or in any order.
    wheel_s : tuple of float
        Each wheel's position behind the vehicle's front end [m].
    static_loads : tuple of float
        Each wheel's downward static load on a level rigid track [N].
    outputs : tuple of VehicleOutput
        The coordinates recorded as the vehicle's DOFs (from their level-track equilibrium).
    wheel_names : tuple of str
        Names of the wheels (default "wheel1", "wheel2", …).
    bodies : tuple of VehicleBody
        The bodies with a held longitudinal coordinate (for longitudinal forces and couplers).
    """

    wheel_markers: tuple[int, ...]
    wheel_s: tuple[float, ...]
    static_loads: tuple[float, ...]
    outputs: tuple[VehicleOutput, ...] = ()
    wheel_names: tuple[str, ...] = ()
    bodies: tuple[VehicleBody, ...] = ()

    def __post_init__(self) -> None:
        for name in ("wheel_markers", "wheel_s", "static_loads", "outputs", "wheel_names", "bodies"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if not self.wheel_names:
            object.__setattr__(self, "wheel_names", tuple(f"wheel{i + 1}" for i in range(len(self.wheel_markers))))
