"""Two car bodies articulated on a shared (Jacobs) bogie: a topology the layouts cannot express.

Articulated trains (TGV, Eurostar trailers) carry the adjoining ends of two car bodies on one
bogie between them. Here: car a rests on its leading bogie and, at its rear end, on the shared
bogie's secondary suspension; car b's front end is pinned to car a's rear end (an
`ObjectJointRevolute2D`: same point, free relative pitch) and its rear end rests on its own
trailing bogie. Three bogies, six wheelsets, 2 + 3 rigid bodies, every spring-damper an Exudyn
Cartesian spring-damper at its attachment point (`exudyn_models.vehicle_items`).

Statics (each car body is supported at two points, so the set is statically determinate):
car b puts the share W_b·e_b of its weight on the joint (e_b the lever ratio of its centre of
gravity, ½ when it lies midway), which car a's rear end carries to the shared bogie; so the
leading, shared and trailing secondary springs carry W_a·(1 − e_a), W_a·e_a + W_b·e_b and
W_b·(1 − e_b), and each wheel half its bogie's load plus half the bogie and its wheelset
(`static_wheel_loads`). The DOFs are named "a.body.y", "b.body.theta", "bogie2.y", … so that the
post-processing finds both car bodies.

In a scenario file::

    [train]
    vehicle = "exudyn_models.examples.jacobs_pair:jacobs_pair"
    count = 4
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii

from exudyn_models.vehicle_items import VehicleSite, add_rigid_body, add_suspension, add_wheel
from exudyn_models.vehicle_plugin import VehicleOutput, VehicleParts
from fe_frame.ranges import physical
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.plugin import vehicle_plugin


@dataclass(frozen=True)
class JacobsPair:
    """The parameters of the set [SI units]: masses [kg], inertias [kg·m²], stiffnesses [N/m], dampers [N·s/m],
    lengths [m]. ``span`` is each car's bogie-centre distance (outer bogie to the articulation), ``overhang``
    the body beyond the outer bogies, ``cg_a``/``cg_b`` each body's centre of gravity behind its front
    support as a share of the span; suspensions are per wheelset (primary) and per bogie (secondary)."""

    m_a: float = 30.0e3
    m_b: float = 26.0e3
    J_a: float = 1.2e6
    J_b: float = 1.0e6
    cg_a: float = 0.5
    cg_b: float = 0.45
    mb: float = 2.8e3
    Jb: float = 3.0e3
    mw: float = 1.9e3
    kp: float = 2.4e6
    cp: float = 2.0e4
    ks: float = 1.2e6
    cs: float = 4.0e4
    span: float = 18.7
    Lb: float = 1.5
    overhang: float = 2.7

    def __post_init__(self) -> None:
        for name, quantity in (("m_a", "mass"), ("m_b", "mass"), ("J_a", "inertia"), ("J_b", "inertia"),
                               ("mb", "mass"), ("Jb", "inertia"), ("mw", "mass"), ("kp", "stiffness"),
                               ("ks", "stiffness"), ("span", "vehicle_length"), ("Lb", "vehicle_length"),
                               ("overhang", "vehicle_length")):
            physical(f"JacobsPair.{name}", getattr(self, name), quantity, lo_open=True)
        for name in ("cp", "cs"):
            physical(f"JacobsPair.{name}", getattr(self, name), "damper")
        for name in ("cg_a", "cg_b"):
            if not 0.0 < getattr(self, name) < 1.0:
                raise ValueError(f"JacobsPair.{name} must lie in (0, 1), got {getattr(self, name)!r}")
        if self.Lb > min(self.overhang, self.span / 2):
            raise ValueError(f"JacobsPair.Lb = {self.Lb} m: the wheelsets would stick out of the set or overlap")

    @property
    def length(self) -> float:
        return 2 * (self.overhang + self.span)

    @property
    def bogie_s(self) -> tuple[float, float, float]:
        """Bogie centres behind the front end [m]: leading, shared (under the articulation), trailing."""
        return self.overhang, self.overhang + self.span, self.overhang + 2 * self.span

    @property
    def wheel_s(self) -> tuple[float, ...]:
        return tuple(sb + e for sb in self.bogie_s for e in (-self.Lb, self.Lb))

    def static_wheel_loads(self, g: float = GRAVITY) -> tuple[float, ...]:
        """Each wheel's load on a level track [N], by the statics of the module notes."""
        joint = self.m_b * g * (1.0 - self.cg_b)  # car b's front support is the joint
        springs = (self.m_a * g * (1.0 - self.cg_a), self.m_a * g * self.cg_a + joint, self.m_b * g * self.cg_b)
        return tuple(F / 2 + (self.mb / 2 + self.mw) * g for F in springs for _ in (1, 2))


#: The set the plug-in builds by default.
PAIR = JacobsPair()


@vehicle_plugin(length=PAIR.length, wheel_s=PAIR.wheel_s, static_loads=PAIR.static_wheel_loads(), label="jacobs_pair")
def jacobs_pair(mbs: exu.MainSystem, site: VehicleSite) -> VehicleParts:
    """Add the articulated set `PAIR` to ``mbs`` at ``site``."""
    p = PAIR
    s1, s2, s3 = p.bogie_s
    a = add_rigid_body(mbs, site, "a.body", mass=p.m_a, inertia=p.J_a, s=s1 + p.cg_a * p.span)
    # Car b's x follows car a's through the joint: one hold for the pair.
    b = add_rigid_body(mbs, site, "b.body", mass=p.m_b, inertia=p.J_b, s=s2 + p.cg_b * p.span, held=False)
    mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[a.point(mbs, s2), b.point(mbs, s2)],
                                            name=f"{site.name}.articulation"))
    bogies, wheels = [], []
    for j, (sb, body) in enumerate(zip((s1, s2, s3), (a, a, b)), start=1):
        bogie = add_rigid_body(mbs, site, f"bogie{j}", mass=p.mb, inertia=p.Jb, s=sb)
        add_suspension(mbs, site, f"secondary{j}", body, bogie, k=p.ks, c=p.cs, s=sb)
        for i, sw in enumerate((sb - p.Lb, sb + p.Lb), start=2 * j - 1):
            wheel = add_wheel(mbs, site, f"wheel{i}", mass=p.mw, s=sw)
            add_suspension(mbs, site, f"primary{i}", bogie, wheel, k=p.kp, c=p.cp, s=sw)
            wheels.append(wheel)
        bogies.append(bogie)
    bodies = (a, b, *bogies)
    outputs = [VehicleOutput(f"{x.name}.y", x.node, 1) for x in bodies]
    outputs += [VehicleOutput(f"{x.name}.theta", x.node, 2) for x in bodies]
    return VehicleParts(wheel_markers=tuple(w.marker for w in wheels), wheel_s=tuple(w.s for w in wheels),
                        static_loads=p.static_wheel_loads(site.gravity), outputs=tuple(outputs),
                        wheel_names=tuple(w.name for w in wheels), bodies=bodies)
