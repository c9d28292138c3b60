"""Train descriptions: the one train language of scenario files, train files and sweeps.

A train is a table: a scenario file's ``[train]``, or a train file's top level::

    vehicle = "lou2005_coach"     # a named vehicle (fe_frame.vehicles.library) ...
    count = 5                     # ... repeated, coupled end to end (default 1)
    # or an inline vehicle, a class of fe_frame.vehicles.models with its fields in SI units:
    # vehicle = { type = "SprungMass", Mv = 5750.0, kv = 1.595e6, mw = 0.0, length = 26.0 }
    # or a vehicle an Exudyn plug-in builds (fe_frame.vehicles.plugin; the exudyn back end only):
    # vehicle = "package.module:builder"   or   vehicle = { plugin = "package.module:builder", clearance = 0.02 }

    vehicles = ["lou2005_coach", "yang1999_car"]   # mixed cars, front to rear (repeated count times);
    # an item may be an inline vehicle with its own count:  [[vehicles]]  type = "BogieCoach"  count = 8 ...

    loads = [170e3, 170e3]        # moving forces P_i [N] ...
    spacing = 12.5                # ... every Lf [m] (coincident at 0), or
    positions = [0.0, 3.0]        # ... at s_i [m] behind the first, non-decreasing

A train file (``vsi check --train FILE``) is such a table in TOML with an optional ``name`` and
``description``, or a CSV axle list: a header naming the columns ``s`` (axle position behind
the first [m]) and ``P`` (axle load [N]; or ``P_kN`` [kN]), one axle per row, sorted by s.

Every number is checked against the one table of `fe_frame.ranges.RANGES`: vehicle fields by
`fe_frame.vehicles.models.VEHICLE_FIELDS`, loads as "load", spacings as "vehicle_length";
booleans, strings and NaN are refused where numbers belong. `retrain` (the sweep parameters
``cars`` and ``spacing``) applies the same checks. Every mistake raises ValueError naming the
field and its value (the caller prefixes the file).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from fe_frame.input_files import input_path, parse_toml, read_text
from fe_frame.ranges import array, integer, number, physical, string
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import VEHICLE_TYPES, MovingForce, SprungMass, Vehicle, check_vehicle_fields
from fe_frame.vehicles.plugin import PluginVehicle, is_plugin_entry, plugin_vehicle
from fe_frame.vehicles.train import Train, check_wheel_count, vehicle_length, wheel_count

#: The keys of the train language.
TRAIN_KEYS = ("vehicle", "vehicles", "count", "loads", "spacing", "positions")
#: Keys of former train files, and what the train language calls them.
_RENAMED = {"s": "positions [m]", "P": "loads [N]", "P_kN": "loads [N]"}


def _field(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _check_keys(data: Any, allowed: tuple[str, ...], where: str) -> None:
    table = f"[{where}]" if where else "the train file"
    if not isinstance(data, Mapping):
        raise ValueError(f"{table} must be a table, got {data!r}")
    for k in data:
        if k not in allowed:
            hint = (f" (the train language calls it {_RENAMED[k]}, as in a scenario's [train])"
                    if k in _RENAMED else "")
            raise ValueError(f"unknown key {k!r} in {table}{hint}; allowed: {', '.join(sorted(allowed))}")


def train_from_mapping(data: Mapping[str, Any], *, where: str = "train", extra: tuple[str, ...] = ()) -> Train:
    """The train of a description in the train language (module docstring).

    ``where`` names the table in messages ("train" for a scenario's ``[train]``: fields read
    ``train.count``; "" for a train file's top level); ``extra`` are further keys the caller reads.
    """
    _check_keys(data, TRAIN_KEYS + tuple(extra), where)
    table = f"[{where}]" if where else "the train file"
    if "loads" in data:
        if "vehicle" in data or "vehicles" in data or "count" in data:
            raise ValueError(f"{table} give either loads (moving forces) or vehicle + count")
        loads = [physical(f"{_field(where, 'loads')}[{i}]", v, "load", lo_open=True)
                 for i, v in enumerate(array(_field(where, "loads"), data["loads"]))]
        check_wheel_count(len(loads))
        positions = ([number(f"{_field(where, 'positions')}[{i}]", v, lo=0.0, unit="m")
                      for i, v in enumerate(array(_field(where, "positions"), data["positions"]))]
                     if "positions" in data else None)
        spacing = (physical(_field(where, "spacing"), data["spacing"], "vehicle_length")
                   if "spacing" in data else None)
        return Train.moving_forces(loads, positions=positions, spacing=spacing)
    for k in ("spacing", "positions"):
        if k in data:
            raise ValueError(f"{_field(where, k)} goes with loads (moving forces); a train of vehicles is "
                             "coupled end to end (set a point vehicle's length for its spacing)")
    count = integer(_field(where, "count"), data.get("count", 1))
    if "vehicles" in data:
        if "vehicle" in data:
            raise ValueError(f"{table} give either vehicle (one kind of car) or vehicles (a list), not both")
        items = array(_field(where, "vehicles"), data["vehicles"])
        if not items:
            raise ValueError(f"{_field(where, 'vehicles')} must hold at least one vehicle, got []")
        sequence = [_vehicle_item(f"{_field(where, 'vehicles')}[{i}]", item) for i, item in enumerate(items)]
        n_wheels = count * sum(n * wheel_count(v) for v, n in sequence)
        check_wheel_count(n_wheels, f"count = {count} × {sum(n for _, n in sequence)} vehicles")
        return Train.coupled([v for v, n in sequence for _ in range(n)] * count)
    if "vehicle" not in data:
        raise ValueError(f"{_field(where, 'vehicle')} is missing (a vehicle name or an inline table with a type)"
                         if where else "give vehicle, vehicles or loads")
    return Train.of(vehicle_from_mapping(_field(where, "vehicle"), data["vehicle"]), count)


def vehicle_from_mapping(where: str, value: Any) -> Vehicle | PluginVehicle:
    """A named vehicle (a string: a library name, or a plug-in's "package.module:builder"), an inline one
    (a table with ``type`` and that class's fields) or a plug-in with builder parameters (a table
    with ``plugin`` and the builder's keyword arguments)."""
    if isinstance(value, str):
        return plugin_vehicle(value, where=where) if is_plugin_entry(value) else vehicle_by_name(value)
    if isinstance(value, Mapping) and "plugin" in value:
        if "type" in value:
            raise ValueError(f"{where} give either type (a built-in vehicle) or plugin (a builder), not both")
        entry = string(f"{where}.plugin", value["plugin"])
        return plugin_vehicle(entry, {k: v for k, v in value.items() if k != "plugin"}, where=f"{where}.plugin")
    if not isinstance(value, Mapping) or "type" not in value:
        raise ValueError(f"{where} must be a name or a table with a type (or a plugin), got {value!r}")
    kind = value["type"]
    cls = VEHICLE_TYPES.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ValueError(f"{where}.type must be one of {', '.join(VEHICLE_TYPES)}, got {kind!r}")
    fields = check_vehicle_fields({k: v for k, v in value.items() if k != "type"}, where, cls.POSITIVE)
    try:
        return cls(**fields)
    except TypeError as exc:  # an unknown or missing field: the class names it
        raise ValueError(f"{where} ({kind}): {exc}") from None


def _vehicle_item(where: str, item: Any) -> tuple[Vehicle | PluginVehicle, int]:
    """(vehicle, count) of an item of ``vehicles``: a name, or an inline vehicle with an optional count."""
    if isinstance(item, Mapping):
        count = integer(f"{where}.count", item.get("count", 1))
        return vehicle_from_mapping(where, {k: v for k, v in item.items() if k != "count"}), count
    return vehicle_from_mapping(where, string(where, item)), 1


# --- train files ---------------------------------------------------------------------------


def load_train(path: str | Path) -> tuple[str, Train]:
    """Read a train file (``.csv`` or ``.toml``); returns (name, train). The name defaults to the file stem."""
    p = input_path(path, "load_train: path")
    if p.suffix.lower() == ".csv":
        return p.stem, read_axle_csv(p)
    if p.suffix.lower() != ".toml":
        raise ValueError(f"train file {p}: the suffix must be .csv or .toml, got {p.suffix!r}")
    data = parse_toml(read_text(p), str(p))
    try:
        name = string("name", data.get("name", p.stem))
        if "description" in data:
            string("description", data["description"])
        return name, train_from_mapping(data, where="", extra=("name", "description"))
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{p}: {exc}") from None


def read_axle_csv(path: str | Path) -> Train:
    """Moving forces from a CSV file with columns ``s`` [m] and ``P`` [N] (or ``P_kN``), rows sorted by s."""
    p = input_path(path, "read_axle_csv: path")
    rows = [r for r in csv.reader(io.StringIO(read_text(p), newline=""))
            if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{p}: empty file; expected a header 's,P' and one row per axle")
    header = [h.strip() for h in rows[0]]
    if "s" not in header or not ({"P", "P_kN"} & set(header)):
        raise ValueError(f"{p}: the header must name columns 's' and 'P' (or 'P_kN'), got {header}")
    unknown = set(header) - {"s", "P", "P_kN"}
    if unknown or ("P" in header and "P_kN" in header):
        raise ValueError(f"{p}: header {header}: only 's' and one of 'P' [N] / 'P_kN' [kN] are allowed")
    i_s = header.index("s")
    load_col = "P" if "P" in header else "P_kN"
    i_p, scale = header.index(load_col), (1.0 if load_col == "P" else 1e3)
    axles = []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{p}: row {n} has {len(row)} values for {len(header)} columns: {row}")
        where = f"{p}: row {n}, column"
        s = number(f"{where} 's'", _cell(f"{where} 's'", row[i_s]), lo=0.0, unit="m")
        load = scale * _cell(f"{where} '{load_col}'", row[i_p])
        axles.append((s, physical(f"{where} '{load_col}'" + (" × 1000" if scale != 1.0 else ""), load, "load",
                                  lo_open=True)))
    if not axles:
        raise ValueError(f"{p}: no axle rows after the header")
    check_wheel_count(len(axles))
    axles.sort(key=lambda a: a[0])
    s0 = axles[0][0]
    return Train.moving_forces([a[1] for a in axles], positions=[a[0] - s0 for a in axles])


def _cell(where: str, text: str) -> float:
    """A CSV cell as a number (CSV has no types: the text is the value)."""
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{where} must be a number, got {text!r}") from None


# --- sweeps: the number of cars and their spacing -------------------------------------------


def _uniform_gap(train: Train) -> float | None:
    gaps = np.diff(train.offsets)
    if gaps.size and np.allclose(gaps, gaps[0], rtol=1e-12, atol=1e-12):
        return float(gaps[0])
    return None


@lru_cache(maxsize=1024)
def retrain(train: Train, *, cars: int | None = None, spacing: float | None = None) -> Train:
    """``train`` with ``cars`` vehicles (its sequence repeated) at front-end spacing ``spacing`` [m].

    Moving forces and sprung masses take the spacing as their length (what `Train.of`
    then spaces them by); other vehicles keep their length and must fit in ``spacing``.
    Moving forces at spacing 0 coincide: they become one force carrying their sum. Kept per
    argument (trains are frozen): a sweep's cases ask for the same few trains many times.
    """
    pattern = train.vehicles
    n = len(pattern) if cars is None else integer("cars", cars)
    per = [wheel_count(v) for v in pattern]
    check_wheel_count(sum(per) * (n // len(per)) + sum(per[: n % len(per)]), f"cars = {n}")
    vehicles = [pattern[i % len(pattern)] for i in range(n)]
    if spacing is None:
        d = _uniform_gap(train)
        if d is not None and d > 0 and all(isinstance(v, MovingForce | SprungMass) for v in pattern):
            # Point vehicles at a uniform gap: the gap is their spacing (the last one's own length is
            # only the train's tail, which repeating the pattern would make overlap the next car).
            return retrain(train, cars=n, spacing=d)
        if d is not None or len(pattern) == 1:
            gap = d if d is not None else vehicle_length(pattern[0])
            offsets = [i * gap for i in range(n)]
        else:
            base_gaps = list(np.diff(train.offsets)) + [vehicle_length(pattern[-1])]
            offsets = list(np.concatenate([[0.0], np.cumsum([base_gaps[i % len(pattern)] for i in range(n - 1)])]))
        return Train(tuple(vehicles), tuple(offsets))
    spacing = physical("spacing", spacing, "vehicle_length")
    if spacing == 0:
        if not all(isinstance(v, MovingForce) for v in vehicles):
            raise ValueError("spacing = 0 is possible for moving forces only (they merge into one)")
        return Train((MovingForce(float(sum(v.load for v in vehicles)), vehicles[0].length),), (0.0,))
    out = []
    for v in vehicles:
        if isinstance(v, MovingForce | SprungMass):
            out.append(replace(v, length=float(spacing)))
        else:
            if vehicle_length(v) > spacing * (1 + 1e-12):
                raise ValueError(f"spacing = {spacing!r} m is shorter than a {type(v).__name__} "
                                 f"({vehicle_length(v)} m long)")
            out.append(v)
    return Train(tuple(out), tuple(i * float(spacing) for i in range(n)))
