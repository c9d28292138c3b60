"""Validation of physical inputs: every failure names the field and its value.

Short forms of `fe_frame.ranges.number` for the common bounds; a boolean, a string or any other
non-number is refused by all of them (``Section(E="2e11")`` is not kept as a string).
"""

from __future__ import annotations

import math
import numbers


def _real(name: str, value: object) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number, got {value!r} (a boolean)")
    if not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r} ({type(value).__name__})")
    return float(value)


def positive(name: str, value: float) -> float:
    """Return ``value`` as float if it is finite and > 0, else raise ValueError naming ``name``."""
    v = _real(name, value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def non_negative(name: str, value: float) -> float:
    """Return ``value`` as float if it is finite and >= 0, else raise ValueError naming ``name``."""
    v = _real(name, value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def in_range(name: str, value: float, lo: float, hi: float, *, closed: bool = True) -> float:
    """Return ``value`` if lo <= value <= hi (or lo < value < hi when not ``closed``)."""
    v = _real(name, value)
    ok = (lo <= v <= hi) if closed else (lo < v < hi)
    if not math.isfinite(v) or not ok:
        brackets = "[{}, {}]" if closed else "({}, {})"
        raise ValueError(f"{name} must lie in {brackets.format(lo, hi)}, got {value!r}")
    return v


def positive_int(name: str, value: int) -> int:
    """Return ``value`` if it is an integer >= 1."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or int(value) != value or int(value) < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)
