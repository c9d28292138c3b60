"""The physical ranges of every input, and the typed checks that apply them.

One table (`RANGES`) and one set of checks serve the Python constructors (sections, vehicles,
damping, contact laws, irregularities, `Scenario`) and every file reader (scenario, structure,
sweep and train files): a value is refused the same way whichever door it comes through.

The checks keep TOML's and Python's types apart: a boolean is never a number (``Mv = true``
is not 1 kg), a string is never coerced (``Section(E="2e11")`` is refused, not kept), NaN and
infinities are refused. Every message names the field and its value.

`RANGES` states, per physical quantity, the interval outside which a value cannot belong to
any bridge or train the tool models (lab frames of 2 cm steel bars included). They are
refusals, not warnings: 1e12 kg cars and 1e-3 Pa decks run to meaningless answers. The README
states the same table (a test checks they agree).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

#: quantity -> (lowest, highest, unit) accepted.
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
    # A 1 mm² wire to a 1000 m² solid block (box girders of long viaducts: 10-20 m²).
    "area": (1.0e-6, 1.0e3, "m²"),
    # A 1 mm × 1 mm wire (8e-14 m⁴) to 1e5 m⁴ (the deepest box girders: a few hundred m⁴).
    "second_moment": (1.0e-14, 1.0e5, "m⁴"),
    # Wheel-rail contact. Hertz C_H: a rubber lab wheel (E = 10 MPa, R = 5 cm: 2e6) to steel on
    # steel at any radius (1e11-5e11) with margin; linear penalty k: 1e4 (a 50 N lab axle sinks
    # 5 mm) to 1e13 (stiffer than any steel contact, whose linearised k is 1e9-2e9 N/m).
    "contact_coefficient": (1.0e6, 1.0e14, "N/m^1.5"),
    "contact_stiffness": (1.0e4, 1.0e13, "N/m"),
    "contact_radius": (1.0e-3, 1.0e3, "m"),  # wheel rolling radius, rail-head crown radius
    "hunt_crossley": (0.0, 10.0, "s/m"),  # χ; steel impacts 0.08-0.32 s/m
    "rail_transition": (0.0, 1.0e3, "m"),
    # A train's acceleration: service braking ~0.5-1, emergency ~1.5-2.5 m/s²; 1 g is beyond any train.
    "acceleration": (-10.0, 10.0, "m/s²"),
    # Wheel-rail adhesion μ of braking / traction: 0.05 (wet leaves) to 0.4; 1 is beyond any rail.
    "friction": (0.0, 1.0, "-"),
}


def _fmt(x: float) -> str:
    return f"{x:g}"


def number(field: str, value: Any, *, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
           hi_open: bool = False, unit: str = "") -> float:
    """``value`` as a float if it is a real number (not a bool, not a string), finite and in the interval.

    The interval is [lo, hi], with ``lo_open`` / ``hi_open`` excluding an end.

    Raises
    ------
    ValueError
        Naming ``field`` and the value: a boolean, a non-number, NaN or an infinity, or a value
        outside the interval.
    """
    u = f" [{unit}]" if unit else ""
    if isinstance(value, bool):  # TOML spells it true/false; Python would take it for 1/0
        raise ValueError(f"{field} must be a number{u}, got {str(value).lower()} (a boolean)")
    if not isinstance(value, numbers.Real):
        raise ValueError(f"{field} must be a number{u}, got {value!r} ({type(value).__name__})")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{field} must be a finite number{u}, got {value!r}")
    if (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi):
        if math.isinf(hi):
            bound = f"be a finite number {'>' if lo_open else '>='} {_fmt(lo)}"
        elif math.isinf(lo):
            bound = f"be a finite number {'<' if hi_open else '<='} {_fmt(hi)}"
        else:
            bound = f"lie in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"
        raise ValueError(f"{field} must {bound}{u}, got {value!r}")
    return v


def physical(field: str, value: Any, quantity: str, *, lo_open: bool = False) -> float:
    """`number` with the interval of `RANGES` [``quantity``] (``lo_open``: the lowest value excluded)."""
    lo, hi, unit = RANGES[quantity]
    return number(field, value, lo=lo, hi=hi, lo_open=lo_open, unit=unit)


def integer(field: str, value: Any, *, lo: int = 1, hi: int | None = None) -> int:
    """``value`` if it is an integer (not a bool, not a float) in [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < lo or (
            hi is not None and value > hi):
        bound = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{field} must be an integer {bound}, got {value!r}")
    return int(value)


def string(field: str, value: Any) -> str:
    """``value`` if it is a string."""
    if not isinstance(value, str):
        raise ValueError(f"{field} must be a string, got {value!r}")
    return value


def choice(field: str, value: Any, allowed: tuple[str, ...]) -> str:
    """``value`` if it is one of the strings ``allowed`` (a list or a number is refused by name, not hashed)."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{field} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def array(field: str, value: Any) -> list:
    """``value`` if it is a list (a TOML array)."""
    if not isinstance(value, list):
        raise ValueError(f"{field} must be an array, got {value!r}")
    return value
