"""EN 1991-2 rules for the dynamic analysis of railway bridges (every number carries its clause).

* speeds from a start to the maximum design speed 1.2 × maximum line speed in fixed
  steps (EN 1991-2 §6.4.6.2(1));
* structural damping: the lower limits ζ of EN 1991-2 Table 6.6 by bridge type and span
  L, plus the additional damping Δζ of eq. (6.13) (§6.4.6.3.1(3), Figure 6.15) that
  accounts for vehicle–bridge mass interaction on spans below 30 m;
* peak deck acceleration limits γ_bt = 3.5 m/s² (ballasted track) and γ_df = 5 m/s²
  (direct fastening) of EN 1990 A2.4.4.2.1(4)P, for the modes up to f_EN
  (`fe_frame.codes.en1990`).

The check itself is `fe_frame.dynamic_check.en1991_sweep` (the speed sweep) with its settings and
result in `fe_frame.codes.en1991_settings`.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np

from fe_frame._checks import positive
from fe_frame.ranges import RANGES
from fe_frame.structure.frames import Structure


class BridgeType(StrEnum):
    """Bridge types of EN 1991-2 Table 6.6."""

    STEEL_COMPOSITE = "steel-composite"
    PRESTRESSED_CONCRETE = "prestressed-concrete"
    REINFORCED_CONCRETE = "reinforced-concrete"  # "filler beam and reinforced concrete"


class TrackForm(StrEnum):
    """Track forms of EN 1990 A2.4.4.2.1(4)P."""

    BALLASTED = "ballasted"
    DIRECT_FASTENING = "direct-fastening"


#: EN 1991-2 Table 6.6: ζ [%] = base + slope·(20 − L) for L < 20 m, = base for L ≥ 20 m.
TABLE_6_6 = {
    BridgeType.STEEL_COMPOSITE: (0.5, 0.125),
    BridgeType.PRESTRESSED_CONCRETE: (1.0, 0.07),
    BridgeType.REINFORCED_CONCRETE: (1.5, 0.07),
}
#: EN 1991-2 §6.4.6.3.1(3), Figure 6.15: Δζ of eq. (6.13) applies to spans below 30 m.
ADDITIONAL_DAMPING_MAX_SPAN = 30.0
#: EN 1990 A2.4.4.2.1(4)P, recommended values: γ_bt and γ_df [m/s²].
DECK_ACCELERATION_LIMIT = {TrackForm.BALLASTED: 3.5, TrackForm.DIRECT_FASTENING: 5.0}
#: EN 1991-2 §6.4.6.2(1): maximum design speed = 1.2 × maximum line speed.
DESIGN_SPEED_FACTOR = 1.2
#: Speeds a dynamic check runs at most (the train × speed runs are held in arrays).
MAX_DESIGN_SPEEDS = 5000


def bridge_type(value: str | BridgeType) -> BridgeType:
    """Parse a bridge type ("steel-composite", "prestressed-concrete", "reinforced-concrete")."""
    try:
        return BridgeType(value)
    except ValueError:
        allowed = ", ".join(b.value for b in BridgeType)
        raise ValueError(f"bridge type must be one of {allowed}, got {value!r}") from None


def track_form(value: str | TrackForm) -> TrackForm:
    """Parse a track form ("ballasted", "direct-fastening")."""
    try:
        return TrackForm(value)
    except ValueError:
        raise ValueError(f"track form must be one of {', '.join(t.value for t in TrackForm)}, got {value!r}") from None


def lower_damping_limit(span: float, kind: str | BridgeType) -> float:
    """Lower limit of the damping ratio ζ [-] of EN 1991-2 Table 6.6 for span ``span`` [m]."""
    L = positive("span", span)
    base, slope = TABLE_6_6[bridge_type(kind)]
    percent = base + slope * (20.0 - L) if L < 20.0 else base
    return percent / 100.0


def additional_damping(span: float) -> float:
    """Δζ [-] of EN 1991-2 eq. (6.13) for span ``span`` [m]; 0 from 30 m on (Figure 6.15).

    Δζ [%] = (0.0187 L − 0.00064 L²) / (1 − 0.0441 L − 0.0044 L² + 0.000255 L³).
    """
    L = positive("span", span)
    if L >= ADDITIONAL_DAMPING_MAX_SPAN:
        return 0.0
    percent = (0.0187 * L - 0.00064 * L**2) / (1 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3)
    return max(percent, 0.0) / 100.0


def design_damping_ratio(span: float, kind: str | BridgeType, *, vehicle_interaction: bool = True) -> float:
    """ζ + Δζ [-] (Table 6.6 plus eq. 6.13), or ζ alone when ``vehicle_interaction`` is False.

    EN 1991-2 §6.4.6.3.1(3) allows Δζ only when the vehicles are moving forces; a run with
    vehicle models (sprung masses, coaches) already contains the mass interaction.
    """
    z = lower_damping_limit(span, kind)
    return z + additional_damping(span) if vehicle_interaction else z


def design_speeds(line_speed_kmh: float, *, start_kmh: float, step_kmh: float) -> np.ndarray:
    """Speeds [km/h] from ``start_kmh`` to 1.2 × ``line_speed_kmh`` in steps of ``step_kmh`` (both ends kept)."""
    v_line = positive("line_speed_kmh", line_speed_kmh)
    v0 = positive("start_kmh", start_kmh)
    dv = positive("step_kmh", step_kmh)
    v_max = DESIGN_SPEED_FACTOR * v_line
    top = RANGES["speed"][1] * 3.6
    if v_max > top * (1 + 1e-12):
        raise ValueError(f"line_speed_kmh = {v_line:g} km/h: its maximum design speed 1.2 × {v_line:g} = {v_max:g} "
                         f"km/h is beyond the {top:g} km/h of any train the tool models (speed range (0, "
                         f"{RANGES['speed'][1]:g}] m/s); give a line speed of at most "
                         f"{top / DESIGN_SPEED_FACTOR:g} km/h")
    if v0 > v_max:
        raise ValueError(f"start_kmh = {v0} exceeds the maximum design speed 1.2 × {v_line} = {v_max:g} km/h")
    n = int(np.floor((v_max - v0) / dv + 1e-9))
    if n + 1 > MAX_DESIGN_SPEEDS:
        raise ValueError(f"step_kmh = {dv:g} km/h gives {n + 1} speeds from {v0:g} to {v_max:g} km/h, more than the "
                         f"{MAX_DESIGN_SPEEDS} a check runs; give a larger step (EN 1991-2 asks for steps of a few "
                         "km/h, finer around resonances)")
    v = v0 + dv * np.arange(n + 1)
    if v_max - v[-1] > 1e-9:
        v = np.append(v, v_max)
    return v


def spans(structure: Structure) -> tuple[float, ...]:
    """Span lengths along the deck [m]: the bays of a frame, else the beam's length."""
    if hasattr(structure, "bay_lengths"):
        return tuple(float(b) for b in structure.bay_lengths)
    return (float(structure.length),)
