"""Vehicles in Exudyn: what a vehicle builder returns, and the builder of each vehicle of a train.

A *vehicle builder* is a callable ``build(mbs, site, **parameters) -> VehicleParts`` that adds one
vehicle's bodies, joints, connectors and gravity loads to an Exudyn `MainSystem` at
``site`` (`exudyn_models.vehicle_items.VehicleSite`: its front end's x in the train's frame, g, a
ground marker, a name prefix) and returns its `VehicleParts`: the wheel markers (with their
positions s behind the vehicle's front and their static loads) and the coordinates to record.
The built-in vehicles (`fe_frame.vehicles.models`) are built from their layouts by
`exudyn_models.layout_vehicle.build_layout`; a user's vehicle is a plug-in
(`fe_frame.vehicles.plugin.PluginVehicle`, naming its builder "package.module:function"). Both are
built, checked and numbered the same way (`build_vehicle`).

A builder's rules:

* every wheel is a `Node1D` + `ObjectMass1D` whose coordinate is its vertical displacement
  (`exudyn_models.vehicle_items.add_wheel`); its wheel marker is the `MarkerNodeCoordinate` on it;
  the wheel–rail contact holds that coordinate on the rail (or presses it with a contact spring);
* the vehicle stands under gravity (a load −m·g on each body's vertical coordinate) with every
  spring unloaded at the reference geometry; its static wheel loads are what its wheels carry
  on a level rigid track. The back end solves that equilibrium with Exudyn and refuses a builder
  whose stated loads differ from Exudyn's by more than `LOAD_TOLERANCE`;
* every coordinate is held by a spring, a joint or a constraint (the bodies' x by their holds),
  so that the static equilibrium exists;
* its outputs name coordinates (``"body.y"``, ``"body.theta"``: the names the post-processing reads
  car bodies by), recorded from their level-track equilibrium.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from typing import Any

import exudyn as exu

from exudyn_models.layout_vehicle import build_layout
from exudyn_models.vehicle_items import VehicleOutput, VehicleParts, VehicleSite
from fe_frame.errors import SimulationError
from fe_frame.ranges import physical
from fe_frame.registry import import_entry
from fe_frame.vehicles.models import Vehicle
from fe_frame.vehicles.plugin import PluginVehicle

__all__ = ["LOAD_TOLERANCE", "POSITION_TOLERANCE", "VehicleBuilder", "VehicleOutput", "VehicleParts", "build_vehicle",
           "builder_of", "check_parts", "vehicle_label"]

#: Largest relative difference between a builder's stated static wheel loads (and the fe_frame
#: description's) and those of Exudyn's static solve on a level track: what the solve's Newton
#: tolerance leaves (measured 5e-10 for the pitched bodies of the Jacobs pair, 1e-16 for the
#: built-in vehicles); a misstated load is off by far more.
LOAD_TOLERANCE = 1e-6

#: Largest difference [m] between a builder's wheel positions and the fe_frame description's.
POSITION_TOLERANCE = 1e-9


#: A vehicle builder: (mbs, site, **parameters) -> VehicleParts.
VehicleBuilder = Callable[..., VehicleParts]


def vehicle_label(vehicle: Vehicle | PluginVehicle) -> str:
    """How messages name a vehicle: a plug-in by its label or builder, a built-in vehicle by its class."""
    if isinstance(vehicle, PluginVehicle):
        return vehicle.label
    return type(vehicle).__name__


def builder_of(vehicle: Vehicle | PluginVehicle) -> tuple[VehicleBuilder, dict[str, Any]]:
    """The builder of ``vehicle`` and its keyword parameters.

    Raises
    ------
    ValueError
        If a plug-in's builder cannot be imported or is not callable (naming the vehicle).
    """
    if not isinstance(vehicle, PluginVehicle):
        return build_layout, {"layout": vehicle.layout()}
    try:
        build = import_entry(vehicle.builder)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ValueError(f"vehicle {vehicle.label!r}: its builder {vehicle.builder!r} cannot be imported: {exc}") \
            from None
    if not callable(build):
        raise ValueError(f"vehicle {vehicle.label!r}: its builder {vehicle.builder!r} is {build!r}, not a callable")
    return build, dict(vehicle.parameters)


def _body_nodes(mbs: exu.MainSystem, start: int) -> set[int]:
    """Nodes carrying a body object added since object ``start`` (objects with one ``nodeNumber``)."""
    out = set()
    for i in range(start, mbs.systemData.NumberOfObjects()):
        node = mbs.GetObject(i).get("nodeNumber")
        if isinstance(node, int | exu.NodeIndex) and int(node) >= 0:
            out.add(int(node))
    return out


def check_parts(mbs: exu.MainSystem, parts: Any, vehicle: Vehicle | PluginVehicle,  # noqa: ANN401
                first_object: int) -> VehicleParts:
    """``parts`` if they are a valid `VehicleParts` of ``vehicle`` built from object ``first_object`` on.

    Raises
    ------
    ValueError
        Naming the vehicle, the field and the value: not a `VehicleParts`, no wheel markers,
        lists of different lengths, a wheel marker that is not the `MarkerNodeCoordinate` of a
        `Node1D` carrying one of the vehicle's bodies, a static load outside the load range, an
        output on a node or coordinate that does not exist, or (a plug-in) wheel positions and
        loads other than its fe_frame description's.
    """
    label = vehicle_label(vehicle)
    if not isinstance(parts, VehicleParts):
        raise ValueError(f"vehicle {label!r}: its builder returned {parts!r}, not an "
                         "exudyn_models.vehicle_plugin.VehicleParts")
    n = len(parts.wheel_markers)
    if n == 0:
        raise ValueError(f"vehicle {label!r}: VehicleParts.wheel_markers = () — a vehicle needs at least one wheel "
                         "marker (exudyn_models.vehicle_items.add_wheel)")
    for name in ("wheel_s", "static_loads", "wheel_names"):
        if len(getattr(parts, name)) != n:
            raise ValueError(f"vehicle {label!r}: VehicleParts.{name} has {len(getattr(parts, name))} entries for "
                             f"{n} wheel markers")
    bodies = _body_nodes(mbs, first_object)
    n_markers = mbs.systemData.NumberOfMarkers()
    for i, m in enumerate(parts.wheel_markers):
        field = f"vehicle {label!r}: VehicleParts.wheel_markers[{i}]"
        if isinstance(m, bool) or not isinstance(m, int | exu.MarkerIndex) or not 0 <= int(m) < n_markers:
            raise ValueError(f"{field} = {m!r} is not a marker of the system")
        marker = mbs.GetMarker(int(m))
        node = marker.get("nodeNumber", -1)
        ok = marker["markerType"] == "NodeCoordinate" and marker.get("coordinate") == 0 and int(node) >= 0 and \
            mbs.GetNode(int(node))["nodeType"] == "1D"
        if not ok or int(node) not in bodies:
            raise ValueError(f"{field} = {int(m)} ({marker['markerType']} marker) is not on a wheel body: a wheel "
                             "marker is the MarkerNodeCoordinate of a Node1D that carries an ObjectMass1D of the "
                             "vehicle (exudyn_models.vehicle_items.add_wheel)")
    for i, W in enumerate(parts.static_loads):
        physical(f"vehicle {label!r}: VehicleParts.static_loads[{i}]", W, "load", lo_open=True)
    n_nodes = mbs.systemData.NumberOfNodes()
    for out in parts.outputs:
        if not (isinstance(out, VehicleOutput) and 0 <= int(out.node) < n_nodes
                and 0 <= out.coordinate < len(mbs.GetNode(int(out.node))["referenceCoordinates"])):
            raise ValueError(f"vehicle {label!r}: VehicleParts.outputs holds {out!r}, not a VehicleOutput on a "
                             "coordinate of a node of the system")
    if isinstance(vehicle, PluginVehicle):
        for name, tol in (("wheel_s", POSITION_TOLERANCE), ("static_loads", None)):
            got, want = getattr(parts, name), getattr(vehicle, name)
            bad = [i for i, (a, b) in enumerate(zip(got, want))
                   if not math.isclose(a, b, rel_tol=LOAD_TOLERANCE if tol is None else 0.0, abs_tol=tol or 0.0)]
            if len(got) != len(want) or bad:
                raise ValueError(f"vehicle {label!r}: its builder returned {name} = {tuple(got)}, its description "
                                 f"(PluginVehicle.{name}) says {tuple(want)}")
    return parts


def build_vehicle(mbs: exu.MainSystem, site: VehicleSite, vehicle: Vehicle | PluginVehicle,
                  builder: tuple[VehicleBuilder, Mapping[str, Any]] | None = None) -> VehicleParts:
    """Build ``vehicle`` into ``mbs`` at ``site`` with its builder (`builder_of`) and check what it returns.

    Raises
    ------
    ValueError
        For bad parts (`check_parts`) or a builder that refuses its input (naming the field).
    SimulationError
        If Exudyn refuses an item the builder adds (naming the vehicle and Exudyn's reason).
    """
    build, parameters = builder_of(vehicle) if builder is None else builder
    label = vehicle_label(vehicle)
    try:
        signature = inspect.signature(build)
    except (TypeError, ValueError):  # a callable without a signature: its call will tell
        signature = None
    if signature is not None:
        try:
            signature.bind(mbs, site, **parameters)
        except TypeError as exc:
            raise ValueError(f"vehicle {label!r}: its builder does not take the parameters "
                             f"{dict(parameters)!r}: {exc}") from None
    first = mbs.systemData.NumberOfObjects()
    try:
        parts = build(mbs, site, **parameters)
    except exu.ExudynError as exc:  # Exudyn refused an item: a broken vehicle model, not a bad input field
        raise SimulationError(f"vehicle {label!r} ({site.name}): its Exudyn assembly failed: {exc}") from exc
    except (RuntimeError, TypeError, KeyError, IndexError, AttributeError) as exc:
        raise SimulationError(f"vehicle {label!r} ({site.name}): its builder failed: {type(exc).__name__}: {exc}") \
            from exc
    return check_parts(mbs, parts, vehicle, first)
