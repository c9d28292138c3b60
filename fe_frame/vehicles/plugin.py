"""Vehicles users bring: the description fe_frame keeps of a vehicle an Exudyn plug-in builds.

A user's vehicle — another topology, a nonlinear suspension, a bump stop — is a *builder*: a
Python callable ``build(mbs, site, **parameters)`` that adds its bodies, joints and connectors to
an Exudyn system and returns its wheel markers (`exudyn_models.vehicle_plugin`: the rules, the
building blocks and the checks). fe_frame never imports Exudyn, so it keeps only what the
kinematics, the static reference and the checks of a run need: the vehicle's length, its wheel
positions s behind its front end and their static loads on a level track (`PluginVehicle`).
Only the Exudyn back end runs such a vehicle; the reference back end, which assembles the
matrices of the layouts of `fe_frame.vehicles.models`, refuses it.

A builder states its description with the `vehicle_plugin` decorator::

    @vehicle_plugin(length=26.0, wheel_s=(3.0, 23.0), static_loads=(2.2e5, 2.2e5))
    def my_car(mbs, site):
        ...  # Exudyn items, exudyn_models.vehicle_items
        return VehicleParts(...)

and is then named by its entry, ``"package.module:my_car"``: in Python `plugin_vehicle` (or
``my_car.vehicle``), in a scenario file ``[train] vehicle = "package.module:my_car"`` (or an inline
``vehicle = { plugin = "package.module:my_car", clearance = 0.02 }`` with keyword parameters for
the builder). Entries are resolved through `VEHICLE_PLUGINS` (a `fe_frame.registry.Registry`,
imported on first use), where a plug-in may also register a short name.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fe_frame.errors import UnsupportedScenarioError
from fe_frame.ranges import number, physical
from fe_frame.registry import Registry, split_entry
from fe_frame.vehicles.models import VehicleMatrices


def _parameter(field: str, value: Any) -> Any:  # noqa: ANN401
    """A builder parameter: a number, a string or a boolean (hashable, as a train's vehicles must be)."""
    if isinstance(value, bool | str):
        return value
    if isinstance(value, numbers.Real):
        return number(field, value)
    raise ValueError(f"{field} must be a number, a string or a boolean, got {value!r}")


@dataclass(frozen=True)
class PluginVehicle:
    """A vehicle built by an Exudyn plug-in, as fe_frame sees it.

    Parameters
    ----------
    builder : str
        The builder, ``"package.module:function"``.
    length : float
        Length [m]: the next car of a train starts this far behind its front end.
    wheel_s : tuple of float
        Wheel positions behind its front end [m], each in [0, length], in the builder's wheel order.
    static_loads : tuple of float
        Downward static load of each wheel on a level rigid track [N] (the back end checks it
        against Exudyn's static solve).
    label : str
        Its name in messages (default: the builder).
    parameters : mapping or tuple of (name, value)
        Keyword arguments of the builder (numbers, strings, booleans), kept sorted by name.
    """

    builder: str
    length: float
    wheel_s: tuple[float, ...]
    static_loads: tuple[float, ...]
    label: str = ""
    parameters: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        try:
            split_entry(self.builder) if isinstance(self.builder, str) else split_entry("")
        except ValueError:
            raise ValueError(f"PluginVehicle.builder must read 'package.module:function', got {self.builder!r}") \
                from None
        where = f"PluginVehicle {self.label or self.builder!r}"
        length = physical(f"{where}.length", self.length, "vehicle_length", lo_open=True)
        s = tuple(number(f"{where}.wheel_s[{i}]", v, lo=0.0, hi=length, unit="m")
                  for i, v in enumerate(np.atleast_1d(np.asarray(self.wheel_s, dtype=object)).tolist()))
        loads = tuple(physical(f"{where}.static_loads[{i}]", v, "load", lo_open=True)
                      for i, v in enumerate(np.atleast_1d(np.asarray(self.static_loads, dtype=object)).tolist()))
        if not s:
            raise ValueError(f"{where}.wheel_s = () — a vehicle needs at least one wheel")
        if len(loads) != len(s):
            raise ValueError(f"{where}: {len(s)} wheel positions (wheel_s) but {len(loads)} static_loads")
        items = self.parameters.items() if isinstance(self.parameters, Mapping) else tuple(self.parameters)
        params = tuple(sorted((str(k), _parameter(f"{where}.parameters[{k!r}]", v)) for k, v in items))
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "wheel_s", s)
        object.__setattr__(self, "static_loads", loads)
        object.__setattr__(self, "parameters", params)
        object.__setattr__(self, "label", self.label or self.builder)

    def with_parameters(self, **parameters: Any) -> PluginVehicle:  # noqa: ANN401
        """The same vehicle with builder ``parameters`` added (or replaced)."""
        merged = dict(self.parameters) | parameters
        return PluginVehicle(self.builder, self.length, self.wheel_s, self.static_loads, self.label, merged)

    def matrices(self) -> VehicleMatrices:
        """What fe_frame's stacked train matrices hold of it: its wheels (positions, static loads) and no body.

        The zero matrices are not a model of the vehicle: `fe_frame.vehicles.train.TrainMatrices.plugins`
        marks the train, and every solver that would use them refuses it.
        """
        n = len(self.wheel_s)
        z = np.zeros((n, n))
        return VehicleMatrices(M=z, C=z.copy(), K=z.copy(), n_body=0,
                               dof_names=tuple(f"wheel{i + 1}.y" for i in range(n)),
                               wheel_s=np.array(self.wheel_s), static_wheel_loads=np.array(self.static_loads),
                               gravity_body=np.zeros(0))


def vehicle_plugin(*, length: float, wheel_s: tuple[float, ...], static_loads: tuple[float, ...],
                   label: str = "") -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate a vehicle builder with its fe_frame description (`PluginVehicle`, as its attribute ``vehicle``)."""

    def decorate(build: Callable[..., Any]) -> Callable[..., Any]:
        entry = f"{build.__module__}:{build.__qualname__}"
        build.vehicle = PluginVehicle(entry, length, tuple(wheel_s), tuple(static_loads), label or build.__name__)
        return build

    return decorate


#: Vehicle plug-ins by name: a builder's entry ("package.module:function", registered on first use)
#: or a short name a plug-in registers, ``VEHICLE_PLUGINS.register("my_car", "package.module:my_car")``.
VEHICLE_PLUGINS: Registry[Callable[..., Any]] = Registry(
    "train.vehicle plug-in", protocol="a vehicle builder decorated with fe_frame.vehicles.plugin.vehicle_plugin",
    members=("vehicle",))


def is_plugin_entry(name: str) -> bool:
    """Whether a vehicle name is a plug-in: a builder entry ("module:function") or a registered plug-in name."""
    return ":" in name or name in VEHICLE_PLUGINS


def plugin_vehicle(entry: str, parameters: Mapping[str, Any] | None = None, *, where: str = "vehicle") -> PluginVehicle:
    """The `PluginVehicle` of a builder entry ``"package.module:function"`` (or a registered name), with
    builder ``parameters`` (keyword arguments).

    Raises
    ------
    ValueError
        Naming ``where`` and the entry, if it cannot be imported or is not a decorated builder.
    """
    registered_here = entry not in VEHICLE_PLUGINS
    if registered_here:
        try:
            VEHICLE_PLUGINS.register(entry, entry)
        except ValueError as exc:
            raise ValueError(f"{where} = {entry!r}: {exc}") from None
    try:
        build = VEHICLE_PLUGINS[entry]
    except (ImportError, AttributeError) as exc:
        if registered_here:
            VEHICLE_PLUGINS.unregister(entry)
        raise ValueError(f"{where} = {entry!r}: the plug-in cannot be imported: {exc}") from None
    except TypeError:
        if registered_here:
            VEHICLE_PLUGINS.unregister(entry)
        raise ValueError(f"{where} = {entry!r} is not a vehicle plug-in: decorate its builder with "
                         "fe_frame.vehicles.plugin.vehicle_plugin") from None
    vehicle = build.vehicle
    if not isinstance(vehicle, PluginVehicle):
        raise ValueError(f"{where} = {entry!r}: its attribute 'vehicle' is {vehicle!r}, not a PluginVehicle")
    return vehicle.with_parameters(**dict(parameters)) if parameters else vehicle


def refuse_plugins(train: Any, where: str) -> None:  # noqa: ANN401 (a TrainMatrices: plugin.py sits below train.py)
    """Refuse a train (its `fe_frame.vehicles.train.TrainMatrices`) with a vehicle an Exudyn plug-in builds:
    its matrices hold its wheels, not its bodies.

    Raises
    ------
    UnsupportedScenarioError
        Naming ``where``, the vehicle and the back end that runs it.
    """
    if train.plugins:
        raise UnsupportedScenarioError(
            f"{where}: vehicle {train.plugins[0]!r} is built by an Exudyn plug-in (fe_frame.vehicles.plugin); the "
            "reference back end assembles only the vehicles of fe_frame.vehicles.models from their layouts; run it "
            "on the exudyn back end (vsi run --backend exudyn)")
