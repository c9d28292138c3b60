"""Typed readers of TOML values and the physical ranges of the scenario fields.

TOML gives booleans, strings, integers and floats apart; these readers keep them apart:
a boolean is never a number (``Mv = true`` is not 1 kg), a string is never coerced
(``zeta = "0.02"`` is refused), NaN and infinities are refused. Every message names the
field and its value; the file is prefixed by the caller.

`RANGES` states, per physical quantity, the interval outside which a value cannot belong
to any bridge or train the tool models (lab frames of 2 cm steel bars included). They are
refusals, not warnings: 1e12 kg cars and 1e-3 Pa decks run to meaningless answers.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from fe_frame.io_safety import read_utf8

#: quantity -> (lowest, highest, unit) accepted; the README states the same table.
RANGES: dict[str, tuple[float, float, str]] = {
    "speed": (0.0, 200.0, "m/s"),  # 720 km/h, above any railway (maglev record 168 m/s)
    "mass": (0.0, 1.0e6, "kg"),  # a vehicle body or wheel: 1000 t
    "inertia": (0.0, 1.0e9, "kg·m²"),
    "load": (0.0, 1.0e7, "N"),  # a moving axle force: 1000 t
    "stiffness": (0.0, 1.0e11, "N/m"),  # suspensions 1e5-1e7, stiff contact springs 1e9-1e10
    "damper": (0.0, 1.0e9, "N·s/m"),
    "vehicle_length": (0.0, 1.0e3, "m"),
    "zeta": (0.0, 0.5, "-"),  # structural damping; 0.5 is already far beyond any structure
    "amplitude": (0.0, 0.1, "m"),  # rail irregularity; 0.1 m is a derailment
    "wavelength": (0.01, 1.0e4, "m"),  # corrugation ≥ 1-3 cm
    "E": (1.0e6, 1.2e12, "Pa"),  # soft polymers to diamond
    "mass_per_length": (1.0e-3, 1.0e7, "kg/m"),
    "rho": (1.0, 1.0e5, "kg/m³"),
}

#: Inline vehicle field -> quantity of `RANGES`.
VEHICLE_FIELDS: dict[str, str] = {
    "Mv": "mass", "mv": "mass", "mb": "mass", "mw": "mass", "Jv": "inertia", "Jb": "inertia",
    "kv": "stiffness", "k": "stiffness", "kp": "stiffness", "ks": "stiffness",
    "cv": "damper", "c": "damper", "cp": "damper", "cs": "damper",
    "length": "vehicle_length", "Lb": "vehicle_length", "Ld": "vehicle_length", "load": "load",
}


def read_text(path: str | Path) -> str:
    """The text of a UTF-8 file (`fe_frame.io_safety.read_utf8`); another encoding, a FIFO or a device is
    refused naming the file."""
    return read_utf8(Path(path))


def real(field: str, value: Any, *, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
         unit: str = "") -> float:
    """``value`` as a float if it is an int or float (not a bool), finite and in [lo, hi] ((lo, hi] if ``lo_open``)."""
    u = f" [{unit}]" if unit else ""
    if isinstance(value, bool):  # TOML spells it true/false; Python would take it for 1/0
        raise ValueError(f"{field} must be a number{u}, got {str(value).lower()} (a boolean)")
    if not isinstance(value, (int, float)):
        raise ValueError(f"{field} must be a number{u}, got {value!r} ({type(value).__name__})")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{field} must be a finite number{u}, got {value!r}")
    if (v <= lo if lo_open else v < lo) or v > hi:
        left = "(" if lo_open else "["
        raise ValueError(f"{field} must lie in {left}{lo:g}, {hi:g}]{u}, got {value!r}")
    return v


def in_physical_range(field: str, value: Any, quantity: str, *, lo_open: bool = False) -> float:
    """`real` with the interval of `RANGES` [quantity]."""
    lo, hi, unit = RANGES[quantity]
    try:
        return real(field, value, lo=lo, hi=hi, lo_open=lo_open, unit=unit)
    except ValueError as exc:
        if quantity == "speed" and isinstance(value, (int, float)) and not isinstance(value, bool) and value > hi:
            raise ValueError(f"{exc}: did you mean speed_kmh = {value!r}?") from None
        raise


def integer(field: str, value: Any, *, lo: int = 1) -> int:
    """``value`` if it is an int (not a bool, not a float) >= ``lo``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ValueError(f"{field} must be an integer >= {lo}, got {value!r}")
    return value


def string(field: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"{field} must be a string, got {value!r}")
    return value


def array(field: str, value: Any) -> list:
    if not isinstance(value, list):
        raise ValueError(f"{field} must be an array, got {value!r}")
    return value


def parse_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: not valid TOML: {exc}") from None
