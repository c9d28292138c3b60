"""User trains from files: axle loads from CSV, axle loads or vehicle strings from TOML.

CSV: a header row naming the columns, then one axle per row::

    s,P            # s: axle position behind the first axle [m]; P: axle load [N]
    0.0,170000
    3.0,170000

``P_kN`` may replace ``P`` (loads in kN); other columns are errors. Rows are sorted by s.

TOML, either axle loads::

    name = "my train"
    s = [0.0, 3.0, 14.0, 17.0]        # [m]
    P = [170e3, 170e3, 170e3, 170e3]  # [N]   (or P_kN = [...])

or a string of vehicles, front to back::

    name = "coaches"
    [[vehicles]]
    type = "BogieCoach"               # or "TwoAxleCar", "SprungMass", "MovingForce"
    count = 8                         # optional, default 1
    mv = 41750.0                      # ... that class's fields, SI units
    ...

Every mistake raises ValueError naming the file, the field (or row and column) and its value.
"""

from __future__ import annotations

import csv
import io
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from fe_frame.io_safety import read_utf8
from fe_frame.vehicles.models import VEHICLE_TYPES
from fe_frame.vehicles.train import Train


def load_train(path: str | Path) -> tuple[str, Train]:
    """Read a train file (``.csv`` or ``.toml``); returns (name, train). The name defaults to the file stem."""
    p = Path(path)
    if p.suffix.lower() == ".csv":
        return p.stem, read_axle_csv(p)
    if p.suffix.lower() == ".toml":
        try:
            data = tomllib.loads(read_utf8(p))
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{p}: not valid TOML: {exc}") from None
        try:
            return str(data.get("name", p.stem)), train_from_mapping(data)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{p}: {exc}") from None
    raise ValueError(f"train file {p}: the suffix must be .csv or .toml, got {p.suffix!r}")


def read_axle_csv(path: str | Path) -> Train:
    """Moving forces from a CSV file with columns ``s`` [m] and ``P`` [N] (or ``P_kN``)."""
    p = Path(path)
    rows = [r for r in csv.reader(io.StringIO(read_utf8(p), newline=""))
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
    s, P = [], []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{p}: row {n} has {len(row)} values for {len(header)} columns: {row}")
        s.append(_number(f"{p}: row {n}, column 's'", row[i_s], allow_zero=True))
        P.append(scale * _number(f"{p}: row {n}, column '{load_col}'", row[i_p]))
    if not s:
        raise ValueError(f"{p}: no axle rows after the header")
    return _axles(s, P, str(p))


def train_from_mapping(data: Mapping[str, Any]) -> Train:
    """Build a train from a parsed TOML description (format: module docstring)."""
    allowed = {"name", "description", "s", "P", "P_kN", "vehicles"}
    for k in data:
        if k not in allowed:
            raise ValueError(f"unknown key {k!r}; allowed: {', '.join(sorted(allowed))}")
    has_axles = "s" in data or "P" in data or "P_kN" in data
    if has_axles == ("vehicles" in data):
        raise ValueError("give either axle loads (s with P or P_kN) or [[vehicles]], not both and not neither")
    if has_axles:
        if "s" not in data or ("P" in data) == ("P_kN" in data):
            raise ValueError("axle loads need s [m] and exactly one of P [N] or P_kN [kN]")
        key, scale = ("P", 1.0) if "P" in data else ("P_kN", 1e3)
        s_list, p_list = data["s"], data[key]
        if not isinstance(s_list, list) or not isinstance(p_list, list):
            raise ValueError(f"s and {key} must be arrays, got {s_list!r} and {p_list!r}")
        if len(s_list) != len(p_list):
            raise ValueError(f"s has {len(s_list)} entries but {key} has {len(p_list)}")
        s = [_number(f"s[{i}]", v, allow_zero=True) for i, v in enumerate(s_list)]
        P = [scale * _number(f"{key}[{i}]", v) for i, v in enumerate(p_list)]
        return _axles(s, P, "the axle list")
    items = data["vehicles"]
    if not isinstance(items, list) or not items:
        raise ValueError(f"vehicles must be a non-empty array of tables [[vehicles]], got {items!r}")
    vehicles = []
    for i, item in enumerate(items):
        if not isinstance(item, Mapping) or "type" not in item:
            raise ValueError(f"vehicles[{i}] must be a table with a type, got {item!r}")
        cls = VEHICLE_TYPES.get(item["type"])
        if cls is None:
            raise ValueError(f"vehicles[{i}].type must be one of {', '.join(VEHICLE_TYPES)}, got {item['type']!r}")
        count = item.get("count", 1)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ValueError(f"vehicles[{i}].count must be an integer >= 1, got {count!r}")
        fields = {k: v for k, v in item.items() if k not in ("type", "count")}
        try:
            vehicle = cls(**fields)
        except TypeError as exc:
            raise ValueError(f"vehicles[{i}] ({item['type']}): {exc}") from None
        vehicles += [vehicle] * count
    return Train.coupled(vehicles)


def _number(field: str, value: Any, *, allow_zero: bool = False) -> float:
    try:
        v = float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{field} must be a finite number {bound}, got {value!r}")
    return v


def _axles(s: list[float], P: list[float], where: str) -> Train:
    order = sorted(range(len(s)), key=lambda i: s[i])
    s_sorted = [s[i] for i in order]
    if len(set(s_sorted)) != len(s_sorted):
        raise ValueError(f"{where}: two axles share a position s; merge their loads")
    s0 = s_sorted[0]
    return Train.moving_forces([P[i] for i in order], positions=[v - s0 for v in s_sorted])
