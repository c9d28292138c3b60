"""Wheel unloading, flight and landing from the contact-force histories of any back end.

Works on `fe_frame.results.Result.contact_force` (upward rail force on each wheel, static
load included) whatever made it:

* ΔQ/Q₀ = (Q₀ − Q(t))/Q₀, the wheel unloading ratio of the safety assessment (Q₀ the
  static wheel load on a level rigid track); 1 means the wheel carries nothing, > 1 (only
  under the constraint model) that the rail would have to pull it down: loss of contact;
* flight intervals: where Q ≤ 0. A unilateral law (Hertz) gives Q = 0 exactly in flight;
  the instants of lift-off and landing are placed between samples by extrapolating
  δ ∝ Q^{1/n} (n the law's exponent, 1.5 for Hertz) linearly from the two contact
  samples next to the crossing, which is exact to O(Δt²) where δ crosses zero with a
  non-zero slope; for a force that turns negative, Q^{1/n} is interpolated across zero;
* the landing impact force: the first peak of Q after each landing, refined by a parabola
  through the three samples around it (O(Δt²) like the force itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fe_frame.results import Result


@dataclass(frozen=True)
class WheelContact:
    """Contact statistics of one wheel over one run.

    Attributes
    ----------
    name : str
    static_load : float
        Q₀ [N].
    min_force, max_force : float
        Extremes of the contact force [N].
    max_unloading : float
        max ΔQ/Q₀ = (Q₀ − min Q)/Q₀ [-].
    flights : tuple of (float, float)
        (lift-off, landing) times [s]; landing is nan if the wheel is airborne at the end.
    landing_forces : tuple of float
        Peak contact force after each landing [N] (nan where the run ends first).
    """

    name: str
    static_load: float
    min_force: float
    max_force: float
    max_unloading: float
    flights: tuple[tuple[float, float], ...]
    landing_forces: tuple[float, ...]

    @property
    def flight_time(self) -> float:
        """Total time in the air over all flights [s] (a flight still open at the end of the run not counted)."""
        return float(sum(b - a for a, b in self.flights if math.isfinite(b)))

    @property
    def longest_flight(self) -> tuple[float, float] | None:
        """(lift-off, landing) [s] of the longest single flight that landed; None if none landed."""
        landed = [f for f in self.flights if math.isfinite(f[1])]
        return max(landed, key=lambda f: f[1] - f[0]) if landed else None


def unloading_ratio(force: np.ndarray, static_load: np.ndarray | float) -> np.ndarray:
    """ΔQ/Q₀ = (Q₀ − Q)/Q₀ for forces (n_w, n_t) [N] and static loads (n_w,) [N]."""
    q0 = np.asarray(static_load, dtype=float)
    if np.any(q0 <= 0):
        raise ValueError(f"static wheel loads must be > 0, got {q0!r}")
    f = np.asarray(force, dtype=float)
    return (q0[..., None] - f) / q0[..., None] if f.ndim > q0.ndim else (q0 - f) / q0


def _scaled(f: np.ndarray, exponent: float) -> np.ndarray:
    """sign(Q)·|Q|^{1/n}: proportional to the compression for F ∝ δⁿ."""
    return np.sign(f) * np.abs(f) ** (1.0 / exponent)


def _crossing(t: np.ndarray, s: np.ndarray, inside: int, outside: int, beyond_inside: int) -> float:
    """Zero of s between samples ``inside`` (s > 0) and ``outside`` (s ≤ 0)."""
    if s[outside] < 0.0:  # the force turned negative: interpolate across zero
        return float(t[inside] + (t[outside] - t[inside]) * s[inside] / (s[inside] - s[outside]))
    # Q = 0 exactly (a unilateral law): extrapolate the compression from the contact side.
    if 0 <= beyond_inside < t.size and s[beyond_inside] > 0.0 and s[beyond_inside] != s[inside]:
        slope = (s[inside] - s[beyond_inside]) / (t[inside] - t[beyond_inside])
        tc = t[inside] - s[inside] / slope
        lo, hi = sorted((t[inside], t[outside]))
        if lo <= tc <= hi:
            return float(tc)
    return float(t[outside])


def flight_intervals(t: np.ndarray, force: np.ndarray, exponent: float = 1.0) -> list[tuple[float, float]]:
    """(lift-off, landing) times [s] where ``force`` (n_t,) [N] is ≤ 0 (landing nan if still in flight).

    A wheel already airborne at the first sample has lift-off t[0].
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(force, dtype=float)
    air = f <= 0.0
    if not np.any(air):
        return []
    s = _scaled(f, exponent)
    edges = np.diff(air.astype(int))
    starts = list(np.flatnonzero(edges == 1) + 1)  # first airborne sample
    ends = list(np.flatnonzero(edges == -1) + 1)  # first sample back in contact
    if air[0]:
        starts.insert(0, 0)
    out = []
    for k in starts:
        t_off = float(t[0]) if k == 0 else _crossing(t, s, k - 1, k, k - 2)
        later = [j for j in ends if j > k]
        t_on = _crossing(t, s, later[0], later[0] - 1, later[0] + 1) if later else math.nan
        out.append((t_off, t_on))
    return out


def landing_force(t: np.ndarray, force: np.ndarray, t_landing: float) -> float:
    """First peak of ``force`` [N] after ``t_landing`` [s] (parabola through the three samples around it)."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(force, dtype=float)
    if not math.isfinite(t_landing):
        return math.nan
    i = int(np.searchsorted(t, t_landing, side="right"))
    while i + 1 < t.size and f[i + 1] > f[i] and f[i + 1] > 0.0:
        i += 1
    if i + 1 >= t.size or f[i] <= 0.0:
        return math.nan  # the run ended, or the wheel left again, before the force peaked
    a, b, c = f[i - 1], f[i], f[i + 1]
    curvature = a - 2 * b + c
    if curvature >= 0.0:
        return float(b)
    shift = 0.5 * (a - c) / curvature  # vertex of the parabola, in steps from sample i
    return float(b - 0.25 * (a - c) * shift)


def wheel_contacts(result: Result, static_loads: np.ndarray, exponent: float = 1.0) -> tuple[WheelContact, ...]:
    """`WheelContact` of every wheel of ``result``; ``static_loads`` Q₀ (n_w,) [N], ``exponent`` of F ∝ δⁿ."""
    q0 = np.asarray(static_loads, dtype=float)
    if q0.shape != (len(result.wheel_names),):
        raise ValueError(f"static_loads must have one entry per wheel ({len(result.wheel_names)}), "
                         f"got shape {q0.shape}")
    out = []
    for name, f, w in zip(result.wheel_names, result.contact_force, q0):
        flights = tuple(flight_intervals(result.t, f, exponent))
        out.append(WheelContact(
            name=name, static_load=float(w), min_force=float(f.min()), max_force=float(f.max()),
            max_unloading=float((w - f.min()) / w), flights=flights,
            landing_forces=tuple(landing_force(result.t, f, b) for _, b in flights),
        ))
    return tuple(out)


def _duration(flight: tuple[float, float] | None) -> float | None:
    return None if flight is None else flight[1] - flight[0]


def contact_summary(result: Result, static_loads: np.ndarray, exponent: float = 1.0) -> dict:
    """JSON-ready summary: max ΔQ/Q₀ (and its wheel), flights and landing forces per wheel.

    ``longest_flight`` is the longest single flight (wheel, lift-off time, duration [s]);
    ``most_time_in_air`` the wheel with the largest total flight time (its sum over its landed
    flights, ``flight_time_s``, and their number ``n_landed``); both None without a landed flight.
    """
    wheels = wheel_contacts(result, static_loads, exponent)
    worst = max(wheels, key=lambda w: w.max_unloading) if wheels else None
    landing = [f for w in wheels for f in w.landing_forces if math.isfinite(f)]
    landed = [(w, w.longest_flight) for w in wheels if w.longest_flight is not None]
    longest = max(landed, key=lambda x: x[1][1] - x[1][0]) if landed else None
    most = max((w for w, _ in landed), key=lambda w: w.flight_time) if landed else None
    return {
        "max_unloading": worst.max_unloading if worst else 0.0,
        "max_unloading_wheel": worst.name if worst else None,
        "n_flights": sum(len(w.flights) for w in wheels),
        "n_flying_wheels": sum(bool(w.flights) for w in wheels),
        "max_landing_force_N": max(landing) if landing else None,
        "longest_flight": None if longest is None else {
            "wheel": longest[0].name, "lift_off_s": longest[1][0], "duration_s": _duration(longest[1])},
        "most_time_in_air": None if most is None else {
            "wheel": most.name, "flight_time_s": most.flight_time,
            "n_landed": sum(math.isfinite(b) for _, b in most.flights)},
        "wheels": [
            {"wheel": w.name, "static_load_N": w.static_load, "min_force_N": w.min_force, "max_force_N": w.max_force,
             "max_unloading": w.max_unloading, "flight_time_s": w.flight_time,
             "longest_flight_s": _duration(w.longest_flight),
             "flights_s": [[a, b if math.isfinite(b) else None] for a, b in w.flights],
             "landing_forces_N": [f if math.isfinite(f) else None for f in w.landing_forces]}
            for w in wheels if w.flights or w is worst
        ],
    }
