"""The file readers' names for the checks of `fe_frame.ranges` and the readers of `fe_frame.input_files`.

One table of ranges and one set of typed checks serve the Python constructors and every file
format; this module adds only what is particular to files: a speed beyond the range is most
likely given in km/h, and the message says so.
"""

from __future__ import annotations

from typing import Any

from fe_frame.input_files import input_path, load_toml, parse_toml, read_text
from fe_frame.ranges import RANGES, array, integer, physical, string
from fe_frame.ranges import number as real
from fe_frame.vehicles.models import VEHICLE_FIELDS

__all__ = ["RANGES", "VEHICLE_FIELDS", "array", "in_physical_range", "input_path", "integer", "load_toml",
           "parse_toml", "read_text", "real", "string"]


def in_physical_range(field: str, value: Any, quantity: str, *, lo_open: bool = False) -> float:
    """`fe_frame.ranges.physical`; a speed beyond the range suggests ``speed_kmh``."""
    try:
        return physical(field, value, quantity, lo_open=lo_open)
    except ValueError as exc:
        hi = RANGES[quantity][1]
        if quantity == "speed" and isinstance(value, int | float) and not isinstance(value, bool) and value > hi:
            raise ValueError(f"{exc}: did you mean speed_kmh = {value!r}?") from None
        raise
