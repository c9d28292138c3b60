"""The built-in vehicles in Exudyn: bodies and spring-dampers from their layouts.

`build_layout` is the vehicle builder (`exudyn_models.vehicle_plugin`'s rules) of every vehicle of
`fe_frame.vehicles.models` with bodies: it reads the vehicle's `VehicleLayout` — bodies with
mass, pitch inertia and position s, vertical spring-dampers at positions s between two of them —
and adds each as its Exudyn item (`exudyn_models.vehicle_items`): a body with pitch as a rigid body,
one without as a point mass, a wheel as a vertical mass, a spring-damper as a Cartesian
spring-damper between markers at its s on both bodies. Nothing comes from the matrices the
reference back end assembles (`fe_frame.vehicles.models.vehicle_matrices`); the static wheel
loads it states are the layout's statics, which the back end checks against Exudyn's own solve.

The DOFs it records are named as the reference names them: every body's "name.y", then every
pitching body's "name.theta", in layout order.

A massless wheel (mass 0) gets `MASSLESS_WHEEL_FRACTION` of its vehicle's sprung mass for the
solver only (`exudyn_models.vehicle_items.add_wheel`); the inertia force added is < 1e-6 of its
load for wheel accelerations up to g.
"""

from __future__ import annotations

import exudyn as exu

from exudyn_models.vehicle_items import (
    VehicleBody,
    VehicleOutput,
    VehicleParts,
    VehicleSite,
    Wheel,
    add_point_body,
    add_rigid_body,
    add_suspension,
    add_wheel,
)
from fe_frame.vehicles.models import VehicleLayout, vehicle_matrices

#: Solver mass of a massless wheel, as a fraction of its vehicle's sprung (non-wheel) mass.
MASSLESS_WHEEL_FRACTION = 1e-6


def build_layout(mbs: exu.MainSystem, site: VehicleSite, layout: VehicleLayout) -> VehicleParts:
    """Add the vehicle of ``layout`` (bodies, wheels, spring-dampers, gravity) to ``mbs`` at ``site``.

    Raises
    ------
    ValueError
        For a moving-force layout (its axles are deck loads, not bodies).
    """
    if layout.axle_loads:
        raise ValueError("a moving-force layout has no bodies to build: its axles are deck loads")
    sprung = sum(b.mass for b in layout.bodies if not b.is_wheel)
    items: dict[str, VehicleBody | Wheel] = {}
    for b in layout.bodies:
        if b.is_wheel:
            items[b.name] = add_wheel(mbs, site, b.name, mass=b.mass, s=b.s,
                                      solver_mass=MASSLESS_WHEEL_FRACTION * sprung)
        elif b.inertia is None:
            items[b.name] = add_point_body(mbs, site, b.name, mass=b.mass, s=b.s)
        else:
            items[b.name] = add_rigid_body(mbs, site, b.name, mass=b.mass, inertia=b.inertia, s=b.s)
    for sd in layout.springs:
        add_suspension(mbs, site, sd.name, items[sd.upper], items[sd.lower], k=sd.k, c=sd.c, s=sd.s)
    bodies = [v for v in items.values() if isinstance(v, VehicleBody)]
    wheels = [v for v in items.values() if isinstance(v, Wheel)]
    outputs = [VehicleOutput(f"{b.name}.y", b.node, 1) for b in bodies]
    outputs += [VehicleOutput(f"{b.name}.theta", b.node, 2) for b in bodies if b.pitch]
    loads = vehicle_matrices(layout, site.gravity).static_wheel_loads
    return VehicleParts(wheel_markers=tuple(w.marker for w in wheels), wheel_s=tuple(w.s for w in wheels),
                        static_loads=tuple(float(W) for W in loads), outputs=tuple(outputs),
                        wheel_names=tuple(w.name for w in wheels), bodies=tuple(bodies))
