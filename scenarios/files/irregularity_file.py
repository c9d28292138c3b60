"""The ``[irregularity]`` table of a scenario file: any rail profile r(x) [m], upward positive.

::

    [irregularity]
    type = "sinusoid"            # r = amplitude·sin(2πx/wavelength + phase)
    amplitude = 0.5e-3           # [m]
    wavelength = 5.0             # [m]

    type = "points"              # through points (a bump lifts the wheel) ...
    x = [0.0, 10.0, 10.5, 30.0]  # [m], increasing
    r = [0.0, 0.0, 2e-3, 0.0]    # [m]
    # file = "profile.csv"       # ... or two columns x [m], r [m] (relative to the scenario file)
    interpolation = "linear"     # or "cubic" (C² spline, zero end slopes)
    smoothing = 0.2              # [m] linear only: every corner rounded over this length

    type = "ramp"                # height [m] over length [m] from position [m], corners rounded over rounding [m]
    type = "step"                # height [m] at position [m], smoothed over length [m] (0: sharp, Hertz/linear only)
    type = "dipped_joint"        # depth [m] (> 0 down) over length [m] centred at position [m];
                                 #   shape = "smooth" (C²) or "v" (kinked, Hertz/linear contact only)
    type = "random"              # a random profile of a track spectrum:
    spectrum = "fra4"            #   fra1 … fra6, german-low, german-high, iso-a … iso-h
    band = [1.0, 50.0]           #   shortest, longest wavelength [m] (default: the spectrum's)
    seed = 1                     #   equal seeds give equal profiles
    # start = -50.0, length = 200.0  [m] (default: every wheel's path in the run); dx [m] grid step

``[[irregularity]]`` (an array of tables) adds the profiles. Beyond a points profile's ends the
rail goes on level at the end heights; beyond a random one's it is level at 0. Every mistake is
refused naming the field and the value, and for a profile file the file and the row.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from fe_frame.track.irregularity import Sinusoid
from fe_frame.track.joints import DippedJoint as VJoint
from fe_frame.track.joints import RailStep
from fe_frame.track.points_profile import INTERPOLATIONS, PointsProfile, read_profile_csv
from fe_frame.track.profiles import DippedJoint, ProfileSum, Ramp, Step, random_profile
from fe_frame.track.spectra import spectrum_by_name
from scenarios.files.values import array, in_physical_range, integer, real, string

_KEYS = {
    "sinusoid": {"amplitude", "wavelength", "phase"},
    "points": {"x", "r", "file", "interpolation", "smoothing"},
    "ramp": {"height", "position", "length", "rounding"},
    "step": {"height", "position", "length"},
    "dipped_joint": {"depth", "position", "length", "shape"},
    "random": {"spectrum", "band", "seed", "start", "length", "dx"},
}


def irregularity_from_mapping(table: Any, *, base_dir: Path, wheel_path: Callable[[], tuple[float, float]]):  # noqa: ANN201
    """The profile of an ``[irregularity]`` table (or of an array of them: their sum); None for no table.

    ``base_dir`` is where a profile ``file`` is looked for (the scenario file's folder);
    ``wheel_path()`` gives the [x_min, x_max] [m] every wheel covers in the run (a random profile's default).
    """
    if table is None:
        return None
    if isinstance(table, list):
        if not table:
            raise ValueError("[[irregularity]] holds no profile")
        parts = tuple(_one(t, f"irregularity[{i}]", base_dir, wheel_path) for i, t in enumerate(table))
        return parts[0] if len(parts) == 1 else ProfileSum(parts)
    return _one(table, "irregularity", base_dir, wheel_path)


def _one(r: Any, where: str, base_dir: Path, wheel_path: Callable[[], tuple[float, float]]):  # noqa: ANN202
    if not isinstance(r, Mapping):
        raise ValueError(f"[{where}] must be a table, got {r!r}")
    kind = r.get("type")
    if kind not in _KEYS:
        raise ValueError(f"{where}.type must be one of {', '.join(map(repr, _KEYS))}, got {kind!r}")
    for k in r:
        if k != "type" and k not in _KEYS[kind]:
            raise ValueError(f"unknown key {k!r} in [{where}] of type {kind!r}; allowed: "
                             f"{', '.join(sorted(_KEYS[kind]))}")

    def need(key: str) -> Any:
        if key not in r:
            raise ValueError(f"{where}.{key} is missing (type {kind!r} needs {', '.join(sorted(_KEYS[kind]))})")
        return r[key]

    def height(key: str) -> float:  # a signed rail height within the irregularity range
        value = real(f"{where}.{key}", need(key), unit="m")
        in_physical_range(f"{where}.{key} (its size)", abs(value), "amplitude")
        return value

    def length(key: str, *, zero: bool = False) -> float:
        return real(f"{where}.{key}", need(key), lo=0.0, lo_open=not zero, unit="m")

    if kind == "sinusoid":
        return Sinusoid(in_physical_range(f"{where}.amplitude", need("amplitude"), "amplitude"),
                        in_physical_range(f"{where}.wavelength", need("wavelength"), "wavelength"),
                        real(f"{where}.phase", r.get("phase", 0.0), unit="rad"))
    if kind == "points":
        return _points(r, where, base_dir)
    if kind == "random":
        return _random(r, where, wheel_path, need)
    position = real(f"{where}.position", need("position"), unit="m")
    if kind == "ramp":
        return Ramp(height("height"), position, length("length"), length("rounding"))
    if kind == "step":
        ell = length("length", zero=True)
        h = height("height")
        if h == 0.0:
            raise ValueError(f"{where}.height must be a non-zero rise [m], got 0")
        return Step(h, position, ell) if ell > 0 else RailStep(position, h)
    depth = real(f"{where}.depth", need("depth"), lo=0.0, lo_open=True, unit="m")  # the dipped joint
    in_physical_range(f"{where}.depth", depth, "amplitude")
    shape = string(f"{where}.shape", r.get("shape", "smooth"))
    if shape not in ("smooth", "v"):
        raise ValueError(f"{where}.shape must be 'smooth' or 'v', got {shape!r}")
    ell = length("length")
    return DippedJoint(depth, position, ell) if shape == "smooth" else VJoint(position, depth, ell / 2)


def _points(r: Mapping[str, Any], where: str, base_dir: Path) -> PointsProfile:
    if "file" in r:
        if "x" in r or "r" in r:
            raise ValueError(f"[{where}]: give the points as x and r arrays or as a file, not both")
        x, h = read_profile_csv(base_dir / string(f"{where}.file", r["file"]))
    else:
        if "x" not in r or "r" not in r:
            raise ValueError(f"[{where}] of type 'points' needs x and r arrays [m], or file = \"profile.csv\"")
        x = [real(f"{where}.x[{i}]", v, unit="m") for i, v in enumerate(array(f"{where}.x", r["x"]))]
        h = [real(f"{where}.r[{i}]", v, unit="m") for i, v in enumerate(array(f"{where}.r", r["r"]))]
    interpolation = string(f"{where}.interpolation", r.get("interpolation", "linear"))
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"{where}.interpolation must be 'linear' or 'cubic', got {interpolation!r}")
    smoothing = None
    if interpolation == "linear":
        if "smoothing" not in r:
            raise ValueError(f"{where}.smoothing is missing: a linear profile's corners are slope jumps, impulses "
                             "for a wheel with mass; give the length [m] over which each corner is rounded "
                             "(the sharp corner is its limit → 0), or interpolation = \"cubic\"")
        smoothing = real(f"{where}.smoothing", r["smoothing"], lo=0.0, lo_open=True, unit="m")
    elif "smoothing" in r:
        raise ValueError(f"{where}.smoothing is for interpolation = \"linear\" (a cubic spline has no corners)")
    try:
        return PointsProfile(x, h, interpolation, smoothing)
    except ValueError as exc:
        raise ValueError(str(exc).replace("PointsProfile", where)) from None


def _random(r: Mapping[str, Any], where: str, wheel_path: Callable[[], tuple[float, float]],
            need: Callable[[str], Any]):  # noqa: ANN202
    name = string(f"{where}.spectrum", need("spectrum"))
    try:
        spectrum = spectrum_by_name(name)
    except ValueError as exc:
        raise ValueError(f"{where}.spectrum: {exc}") from None
    if "band" in r:
        band = array(f"{where}.band", r["band"])
        if len(band) != 2:
            raise ValueError(f"{where}.band must be [shortest, longest] wavelength [m], got {band!r}")
        lo = in_physical_range(f"{where}.band[0]", band[0], "wavelength")
        hi = in_physical_range(f"{where}.band[1]", band[1], "wavelength")
        if lo >= hi:
            raise ValueError(f"{where}.band must be [shortest, longest] wavelength, shortest first, got {band!r}")
        spectrum = replace(spectrum, band=(lo, hi))
    seed = integer(f"{where}.seed", r.get("seed", 0), lo=0)
    dx = real(f"{where}.dx", r["dx"], lo=0.0, lo_open=True, unit="m") if "dx" in r else None
    h = spectrum.band[0] / 16 if dx is None else dx
    if "start" in r or "length" in r:
        lo_path, hi_path = wheel_path() if ("start" not in r or "length" not in r) else (0.0, 0.0)
        start = real(f"{where}.start", r["start"], unit="m") if "start" in r else lo_path - 2 * h
        span = (real(f"{where}.length", r["length"], lo=0.0, lo_open=True, unit="m") if "length" in r
                else hi_path + 2 * h - start)
        if span <= 0:
            raise ValueError(f"{where}.start = {start!r} m lies beyond the wheels' path (which ends at {hi_path:g} m)")
    else:
        lo_path, hi_path = wheel_path()
        start, span = lo_path - 2 * h, hi_path - lo_path + 4 * h
    try:
        return random_profile(spectrum, start, start + span, seed=seed, dx=dx)
    except ValueError as exc:
        raise ValueError(f"[{where}]: {exc}") from None
