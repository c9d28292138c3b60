"""CF-style ``units`` and ``long_name`` of every column and axis of a sweep table (``sweep.nc``).

Units follow the CF conventions (UDUNITS strings; "1" for a dimensionless number). Text
columns (case id, status, comfort level, back end, error) carry a ``long_name`` only: CF
units describe numbers.
"""

from __future__ import annotations

import re

from fe_frame.result_tables import column_unit
from scenarios.files.sweep_params import PARAMETERS

#: Columns of `scenarios.sweep.case.case_row` and the table: name -> (units or None for text, long_name).
FIXED: dict[str, tuple[str | None, str]] = {
    "case_id": (None, "case id (hash of the scenario, the options and the case's parameters)"),
    "status": (None, "case status: ok, error or missing"),
    "error": (None, "error message of a failed case"),
    "backend_run": (None, "back end that ran the case"),
    "comfort.worst": (None, "worst EN 1990 A2 comfort level of the car bodies"),
    "comfort.a_max_m_s2": ("m/s^2", "largest car-body vertical acceleration"),
    "wheel.max_unloading": ("1", "largest wheel unloading dQ/Q0 = (Q0 - min Q)/Q0 over the wheels"),
    "span_m": ("m", "span L1 of Sv and Lf/L1"),
    "Lf_m": ("m", "distance Lf between the front ends of consecutive vehicles"),
    "Lf_over_L": ("1", "Lf / L1"),
    "Sv": ("1", "speed parameter Sv"),
    "t_leave_s": ("s", "time the last axle leaves the deck"),
    "n_steps": ("1", "time steps"),
    "wall_time_s": ("s", "wall time of the case"),
    "fft.frequency_hz": ("Hz", "dominant free-vibration frequency of the FFT point"),
    "fft.amplitude": ("m", "free-vibration amplitude at the dominant frequency"),
    "fft.mode": ("1", "mode the dominant free-vibration frequency matches (numbered as followed across the sweep)"),
    "modes.order": (None, "frequency rank in this case of each mode followed across the sweep"),
    "fft.mode_frequency_hz": ("Hz", "natural frequency of that mode"),
    "spectrum": ("m", "free-vibration amplitude spectrum of the FFT point"),
    "frequency": ("Hz", "frequency of the free-vibration spectrum"),
}

#: Suffix of a per-point or per-body column -> (units, long_name template with {0} the point / body).
SUFFIXES: tuple[tuple[str, str | None, str], ...] = (
    (".static_m", "m", "static response Rs at {0}, signed (upward positive; peaks are magnitudes, DMF = peak/|Rs|)"),
    (".dmf", "1", "dynamic magnification factor at {0}"),
    (".impact_factor", "1", "impact factor (DMF - 1, eq. 2.17) at {0}"),
    (".contact_force.max", "N", "largest contact force of {0}"),
    (".contact_force.min", "N", "smallest contact force of {0}"),
    (".comfort", None, "EN 1990 A2 comfort level of {0}"),
)


def _parameter(name: str) -> tuple[str, str]:
    kind, text = PARAMETERS[name]
    m = re.search(r"\s*\[([^\]]+)\]\s*$", text)
    if m:
        unit = m.group(1)
        return ("1" if unit == "-" else unit), text[: m.start()]
    return ("1" if kind is int else ""), text


def cf_attrs(name: str) -> dict[str, str]:
    """``{"units": ..., "long_name": ...}`` of a table column or axis (no units for text columns)."""
    if name in PARAMETERS:
        units, long_name = _parameter(name)
        return {"long_name": long_name} | ({"units": units} if units else {})
    if name in FIXED:
        units, long_name = FIXED[name]
        return {"long_name": long_name} | ({"units": units} if units else {})
    m = re.fullmatch(r"f(\d+)_hz", name)
    if m:
        return {"units": "Hz", "long_name": f"natural frequency of mode {m.group(1)} (mode {m.group(1)} of the first "
                                            "case, followed across the sweep by its shape)"}
    for suffix, units, template in SUFFIXES:
        if name.endswith(suffix):
            return {"long_name": template.format(name[: -len(suffix)])} | ({"units": units} if units else {})
    head, _, quantity = name.rpartition(".")
    if head and quantity in ("displacement", "velocity", "acceleration"):
        return {"units": column_unit(name), "long_name": f"peak |{quantity}| of {head}"}
    # A column this module does not know yet is written without units rather than failing a finished
    # sweep; the table test sees every column the case row writes and fails until it is added above.
    return {"long_name": name}
