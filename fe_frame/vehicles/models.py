"""Vehicle models as planar multibody descriptions shared by both back ends.

Every vehicle is a set of rigid bodies (bounce, and pitch where it has inertia) joined by
vertical spring–dampers; its wheels are bodies without pitch whose vertical motion
follows the rail (wheels stay in contact, thesis §1.2). The reference solver turns this
description into matrices (`VehicleMatrices`); the Exudyn back end builds bodies and
spring-dampers from the very same lists, so the numbers exist once.

Positions along a vehicle are ``s`` [m], measured backwards from its front end (s ≥ 0);
a vehicle of length ``length`` occupies s ∈ [0, length] and the next car of a train
starts at s = length. Pitch θ is counter-clockwise with the train moving in +x, so a
point at s on a body centred at s_c moves y + (s_c − s)·θ.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from fe_frame.ranges import number, physical

GRAVITY = 9.81  # m/s², as in the thesis (F = 60822 N = 6200 kg · 9.81 m/s²)

#: Vehicle field -> quantity of `fe_frame.ranges.RANGES`, for every vehicle class.
VEHICLE_FIELDS: dict[str, str] = {
    "Mv": "mass", "mv": "mass", "mb": "mass", "mw": "mass", "Jv": "inertia", "Jb": "inertia",
    "kv": "stiffness", "k": "stiffness", "kp": "stiffness", "ks": "stiffness",
    "cv": "damper", "c": "damper", "cp": "damper", "cs": "damper",
    "length": "vehicle_length", "Lb": "vehicle_length", "Ld": "vehicle_length",
    "d1": "vehicle_length", "d2": "vehicle_length", "load": "load",
}


def check_vehicle_fields(values: Mapping[str, Any], where: str, positive: tuple[str, ...] = ()) -> dict[str, Any]:
    """``values`` with every field of `VEHICLE_FIELDS` checked against its range (`fe_frame.ranges.physical`).

    ``where`` prefixes the field names in messages (``SprungMass`` or ``train.vehicle``); the
    fields in ``positive`` must be > 0 (their range's lower end excluded); a ``length`` of None
    (a lone vehicle) passes; fields outside the table pass unchanged (the vehicle class names them).
    """
    out = dict(values)
    for k, v in values.items():
        q = VEHICLE_FIELDS.get(k)
        if q is not None and not (k == "length" and v is None):
            out[k] = physical(f"{where}.{k}", v, q, lo_open=k in positive)
    return out


def _check(vehicle: Any) -> None:
    check_vehicle_fields({f.name: getattr(vehicle, f.name) for f in fields(vehicle)}, type(vehicle).__name__,
                         vehicle.POSITIVE)


@dataclass(frozen=True)
class Body:
    """A rigid body of a vehicle.

    ``mass`` [kg] ≥ 0 (0: a massless wheel); ``inertia`` [kg·m²] > 0, or None: the body has no
    pitch DOF (a wheelset, a sprung mass); ``s`` [m] its centre behind the vehicle's front.
    ``is_wheel`` marks wheelsets, whose vertical displacement the rail prescribes.
    """

    name: str
    mass: float
    s: float
    inertia: float | None = None
    is_wheel: bool = False

    def __post_init__(self) -> None:
        where = f"Body {self.name!r}"
        object.__setattr__(self, "mass", physical(f"{where}.mass", self.mass, "mass", lo_open=not self.is_wheel))
        object.__setattr__(self, "s", number(f"{where}.s", self.s, unit="m"))
        if self.inertia is not None:
            object.__setattr__(self, "inertia", physical(f"{where}.inertia", self.inertia, "inertia", lo_open=True))


@dataclass(frozen=True)
class SpringDamper:
    """A vertical spring k [N/m] and damper c [N·s/m] at position s between bodies ``upper`` and ``lower``."""

    name: str
    k: float
    c: float
    s: float
    upper: str
    lower: str

    def __post_init__(self) -> None:
        where = f"SpringDamper {self.name!r}"
        object.__setattr__(self, "k", physical(f"{where}.k", self.k, "stiffness"))
        object.__setattr__(self, "c", physical(f"{where}.c", self.c, "damper"))
        object.__setattr__(self, "s", number(f"{where}.s", self.s, unit="m"))


@dataclass(frozen=True)
class VehicleLayout:
    """The multibody description of one vehicle; loads-only vehicles have ``axle_loads``."""

    length: float
    bodies: tuple[Body, ...]
    springs: tuple[SpringDamper, ...]
    axle_loads: tuple[tuple[float, float], ...] = ()  # (s, P [N]) for moving forces

    def __post_init__(self) -> None:
        physical("VehicleLayout.length", self.length, "vehicle_length")
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"VehicleLayout.bodies: body names must be unique, got {names}")
        for sd in self.springs:
            for end in ("upper", "lower"):
                if getattr(sd, end) not in names:
                    raise ValueError(f"SpringDamper {sd.name!r}.{end} = {getattr(sd, end)!r} is not a body of the "
                                     f"layout ({', '.join(names)})")


@dataclass(frozen=True)
class MovingForce:
    """A single constant vertical (downward) force, the thesis's moving-load model (§2).

    ``load`` [N]; ``length`` [m] is the spacing to the next vehicle of a train (0: the next
    force acts at the same point). None (a lone force) is refused by trains of several.
    """

    load: float
    length: float | None = None
    POSITIVE = ("load",)  # a class attribute (no annotation): the fields that must be > 0

    def __post_init__(self) -> None:
        _check(self)

    def layout(self) -> VehicleLayout:
        return VehicleLayout(self.length or 0.0, (), (), ((0.0, self.load),))


@dataclass(frozen=True)
class SprungMass:
    """The moving oscillator of §3.1: body Mv on spring kv (and damper cv) over a wheel mw.

    Parameters
    ----------
    Mv : float  sprung mass [kg]
    kv : float  spring stiffness [N/m]
    mw : float  wheel (unsprung) mass [kg]; 0 allowed (a massless contact point)
    cv : float  damping [N·s/m]
    length : float or None  spacing to the next vehicle of a train [m]; None for a lone
        oscillator (trains of several refuse it rather than assume a spacing)
    """

    Mv: float
    kv: float
    mw: float = 0.0
    cv: float = 0.0
    length: float | None = None
    POSITIVE = ("Mv", "kv", "length")

    def __post_init__(self) -> None:
        _check(self)

    def layout(self) -> VehicleLayout:
        return VehicleLayout(
            self.length or 0.0,
            (Body("body", self.Mv, 0.0), Body("wheel", self.mw, 0.0, is_wheel=True)),
            (SpringDamper("suspension", self.kv, self.cv, 0.0, "body", "wheel"),),
        )


@dataclass(frozen=True)
class TwoAxleCar:
    """The 2-axle 4-DOF car of §3.2 (Yang et al. 1999): body bounce and pitch on two wheelsets.

    Parameters
    ----------
    mv, Jv : float  body mass [kg] and pitch inertia [kg·m²]
    mw : float  mass of one wheelset [kg]
    k, c : float  suspension stiffness [N/m] and damping [N·s/m] at each axle
    d1, d2 : float  distance from the body's centre of gravity to the rear / front axle [m]
    Ld : float  overhang from an axle to the nearest end of the body [m]
    """

    mv: float
    Jv: float
    mw: float
    k: float
    c: float
    d1: float
    d2: float
    Ld: float
    POSITIVE = ("mv", "Jv", "k", "d1", "d2")

    def __post_init__(self) -> None:
        _check(self)

    @property
    def length(self) -> float:
        return self.d1 + self.d2 + 2 * self.Ld

    def layout(self) -> VehicleLayout:
        s_front = self.Ld
        s_cg = s_front + self.d2
        s_rear = s_cg + self.d1
        bodies = (
            Body("body", self.mv, s_cg, inertia=self.Jv),
            Body("wheel1", self.mw, s_front, is_wheel=True),
            Body("wheel2", self.mw, s_rear, is_wheel=True),
        )
        springs = (
            SpringDamper("suspension1", self.k, self.c, s_front, "body", "wheel1"),
            SpringDamper("suspension2", self.k, self.c, s_rear, "body", "wheel2"),
        )
        return VehicleLayout(self.length, bodies, springs)


@dataclass(frozen=True)
class BogieCoach:
    """The 4-axle 2-bogie 10-DOF coach of §3.3 (Lou et al. 2005).

    Parameters
    ----------
    mv, Jv : float  car-body mass [kg] and pitch inertia [kg·m²]
    mb, Jb : float  bogie mass [kg] and pitch inertia [kg·m²]
    mw : float  wheelset mass [kg]
    kp, cp : float  primary suspension (bogie–wheelset), per wheelset [N/m], [N·s/m]
    ks, cs : float  secondary suspension (body–bogie), per bogie [N/m], [N·s/m]
    d1, d2 : float  car-body centre of gravity to rear / front bogie centre [m]
    Lb : float  half the bogie axle base [m]
    Ld : float  bogie centre to the nearest end of the car body [m]
    """

    mv: float
    Jv: float
    mb: float
    Jb: float
    mw: float
    kp: float
    cp: float
    ks: float
    cs: float
    d1: float
    d2: float
    Lb: float
    Ld: float
    POSITIVE = ("mv", "Jv", "mb", "Jb", "kp", "ks", "d1", "d2", "Lb")

    def __post_init__(self) -> None:
        _check(self)
        if self.Lb > self.Ld:
            raise ValueError(
                f"BogieCoach.Lb = {self.Lb} m exceeds Ld = {self.Ld} m: the front wheelset would stick out "
                "ahead of the car body, so consecutive coaches would overlap"
            )
        if self.Lb >= min(self.d1, self.d2):
            raise ValueError(
                f"BogieCoach.Lb = {self.Lb} m must be less than d1 = {self.d1} m and d2 = {self.d2} m "
                "(the two bogies would overlap)"
            )

    @property
    def length(self) -> float:
        return self.d1 + self.d2 + 2 * self.Ld

    def layout(self) -> VehicleLayout:
        s_b1 = self.Ld  # front bogie
        s_cg = s_b1 + self.d2
        s_b2 = s_cg + self.d1  # rear bogie
        bodies = [Body("body", self.mv, s_cg, inertia=self.Jv)]
        springs = []
        for j, sb in ((1, s_b1), (2, s_b2)):
            bodies.append(Body(f"bogie{j}", self.mb, sb, inertia=self.Jb))
            springs.append(SpringDamper(f"secondary{j}", self.ks, self.cs, sb, "body", f"bogie{j}"))
            for i, sw in ((2 * j - 1, sb - self.Lb), (2 * j, sb + self.Lb)):
                bodies.append(Body(f"wheel{i}", self.mw, sw, is_wheel=True))
                springs.append(SpringDamper(f"primary{i}", self.kp, self.cp, sw, f"bogie{j}", f"wheel{i}"))
        return VehicleLayout(self.length, tuple(bodies), tuple(springs))


Vehicle = MovingForce | SprungMass | TwoAxleCar | BogieCoach

#: The vehicle classes by the name a train or scenario file gives as ``type``.
VEHICLE_TYPES: dict[str, type] = {"BogieCoach": BogieCoach, "TwoAxleCar": TwoAxleCar, "SprungMass": SprungMass,
                                  "MovingForce": MovingForce}


@dataclass(frozen=True)
class VehicleMatrices:
    """Linear matrices of one vehicle, DOFs ordered (body DOFs..., wheel DOFs...).

    Attributes
    ----------
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness with the wheels as DOFs (n = n_body + n_wheels).
    n_body : int
        Number of free (non-wheel) DOFs: bounce, then pitch, of each body in layout order.
    dof_names : tuple of str
        e.g. "body.y", "body.theta", "wheel1.y".
    wheel_s : ndarray, shape (n_wheels,)
        Wheel positions s [m].
    static_wheel_loads : ndarray, shape (n_wheels,)
        Downward static contact force of each wheel on a rigid level track [N].
    gravity_body : ndarray, shape (n_body,)
        Gravity force on the body DOFs [N] (negative: downward; zero for pitch).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    n_body: int
    dof_names: tuple[str, ...]
    wheel_s: np.ndarray
    static_wheel_loads: np.ndarray
    gravity_body: np.ndarray


def vehicle_matrices(layout: VehicleLayout, g: float = GRAVITY) -> VehicleMatrices:
    """Assemble M, C, K of a layout and its static wheel loads.

    A moving-force layout becomes massless "wheels" without springs, loaded by its axle loads.
    """
    if layout.axle_loads:
        s = np.array([a[0] for a in layout.axle_loads])
        P = np.array([a[1] for a in layout.axle_loads])
        z = np.zeros((s.size, s.size))
        return VehicleMatrices(
            M=z, C=z.copy(), K=z.copy(), n_body=0, dof_names=tuple(f"axle{i + 1}.y" for i in range(s.size)),
            wheel_s=s, static_wheel_loads=P, gravity_body=np.zeros(0),
        )
    names: list[str] = []
    index: dict[str, tuple[int, int | None, float]] = {}  # body -> (y dof, theta dof, s_c)
    free = [b for b in layout.bodies if not b.is_wheel]
    wheels = [b for b in layout.bodies if b.is_wheel]
    masses: list[float] = []
    for b in free:
        index[b.name] = (len(names), None, b.s)
        names.append(f"{b.name}.y")
        masses.append(b.mass)
    for b in free:
        if b.inertia is not None:
            iy = index[b.name][0]
            index[b.name] = (iy, len(names), b.s)
            names.append(f"{b.name}.theta")
            masses.append(b.inertia)
    n_body = len(names)
    for b in wheels:
        index[b.name] = (len(names), None, b.s)
        names.append(f"{b.name}.y")
        masses.append(b.mass)
    n = len(names)
    M = np.diag(masses) if n else np.zeros((0, 0))
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for sd in layout.springs:
        # elongation rate vector: e·q = (upper point) − (lower point)
        e = np.zeros(n)
        for body, sign in ((sd.upper, 1.0), (sd.lower, -1.0)):
            iy, ith, sc = index[body]
            e[iy] += sign
            if ith is not None:
                e[ith] += sign * (sc - sd.s)
        K += sd.k * np.outer(e, e)
        C += sd.c * np.outer(e, e)
    grav = np.zeros(n)
    for b in layout.bodies:
        grav[index[b.name][0]] -= b.mass * g
    # Static equilibrium on a level rigid track: wheels held at 0, body DOFs free.
    nb = n_body
    if nb:
        zs = np.linalg.solve(K[:nb, :nb], grav[:nb])
    else:
        zs = np.zeros(0)
    # Contact force on the wheels (upward) balances springs and wheel weight.
    contact = K[nb:, :nb] @ zs - grav[nb:]
    return VehicleMatrices(
        M=M, C=C, K=K, n_body=nb, dof_names=tuple(names),
        wheel_s=np.array([b.s for b in wheels]), static_wheel_loads=contact, gravity_body=grav[:nb],
    )
