"""What the console says about a run besides its peaks: the speed in both units and the back end's caveats.

Shared by ``vsi run``, ``vsi sweep`` and ``vsi compare`` so each prints the same words.
"""

from __future__ import annotations

import math

from fe_frame.run_metadata import ModeSelectionInfo, RunMetadata
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario

#: km/h per m/s.
KMH_PER_M_S = 3.6
#: Above this speed [m/s] (540 km/h, beyond any train in service) a value is more likely km/h given as m/s.
PLAUSIBLE_MAX_M_S = 150.0


def speed_text(speed_m_s: float) -> str:
    """"V = 50 m/s (180 km/h)" for a speed [m/s]."""
    return f"V = {speed_m_s:.4g} m/s ({speed_m_s * KMH_PER_M_S:.4g} km/h)"


def motion_text(scenario: Scenario) -> str:
    """`speed_text` of a constant speed; for a changing one, the speeds as the train enters and leaves the deck."""
    if not scenario.varying_speed:
        return speed_text(scenario.speed)
    v_in, v_out = scenario.deck_speeds()
    how = (f"acceleration {scenario.acceleration:g} m/s²" if scenario.speed_profile is None
           else f"speed profile of {len(scenario.speed_profile)} points")
    text = f"{how}: entering the deck at {speed_text(v_in)[4:]}"
    if v_out is not None:
        return text + f", leaving it at {speed_text(v_out)[4:]}"
    t_stop = scenario.motion.stop_time
    front = float(scenario.motion.position(t_stop)) - float(scenario.wheel_s.min())
    return text + f", stopping on the deck at t = {t_stop:.4g} s (first axle at x = {front:.4g} m)"


def speed_range_text(speeds_m_s: list[float]) -> str:
    """The speed of one case, or the range of a speed axis, in m/s and km/h."""
    lo, hi = min(speeds_m_s), max(speeds_m_s)
    if lo == hi:
        return speed_text(lo)
    return (f"V = {lo:.4g} … {hi:.4g} m/s ({lo * KMH_PER_M_S:.4g} … {hi * KMH_PER_M_S:.4g} km/h, "
            f"{len(speeds_m_s)} speeds)")


def speed_warning(speed_m_s: float, *, field: str = "speed") -> str | None:
    """A warning if ``speed_m_s`` [m/s] is implausibly high (likely meant in km/h), else None."""
    if speed_m_s <= PLAUSIBLE_MAX_M_S:
        return None
    return (f"warning: {field} = {speed_m_s:.4g} m/s ({speed_m_s * KMH_PER_M_S:.4g} km/h) is above "
            f"{PLAUSIBLE_MAX_M_S:.0f} m/s, faster than any train: did you mean speed_kmh = {speed_m_s:.4g}?")


#: How the console names the estimated quantities (`fe_frame.reduction.truncation.QUANTITIES`).
QUANTITY_WORDS = {"deck_deflection": "deck deflection", "deck_acceleration": "deck acceleration ≤ f_EN",
                  "contact_force": "contact force ≤ f_EN", "car_body_acceleration": "car-body acceleration"}


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3g} ms"


def estimates_text(sel: ModeSelectionInfo) -> str:
    """ "deck deflection 0.12 %, deck acceleration ≤ f_EN 2.8 % (likely 1.1 %), …" of a selection's estimates."""
    parts = []
    for q, e in sel.estimates.items():
        if math.isnan(e):
            continue
        likely = sel.likely.get(q, math.nan)
        extra = f" (likely {100 * likely:.2g} %)" if not math.isnan(likely) and likely < 0.5 * e else ""
        parts.append(f"{QUANTITY_WORDS.get(q, q)} {100 * e:.2g} %{extra}")
    return ", ".join(parts)


def reduction_note(sel: ModeSelectionInfo, dt: float, *, backend: str = "exudyn", before: bool = False,
                   in_compare: bool = False) -> str:
    """One sentence on a reduced run's structure: what it keeps, the step it needs, its estimated errors.

    ``before``: said before the run ("keeps" the same). A run held back by its step says what the
    rule wanted, the step that would give it, and what the errors are estimated at with what was kept;
    the alternative is a smaller step or the static-correction method (its static vectors need none);
    ``vsi compare`` is suggested unless ``in_compare``.
    """
    cap = 1.0 / (STEPS_PER_PERIOD * dt)
    n = "" if sel.n_coordinates is None else f"{sel.n_coordinates} coordinates"
    method = sel.method or "modal"
    est = estimates_text(sel)
    tol = "" if sel.tolerance is None else f" (tolerance {100 * sel.tolerance:.2g} %)"
    if not sel.limited_by_time_step:
        need = "" if sel.max_time_step_s is None else f", needing dt <= {_ms(sel.max_time_step_s)} (dt = {_ms(dt)})"
        return (f"reduction: the {backend} back end {'runs' if before else 'ran'} {method}, {n} resolving "
                f"{sel.max_frequency_hz or 0.0:.4g} Hz{need}; estimated errors: {est}{tol}.")
    wanted = sel.wanted_frequency_hz
    why = (f"below the {wanted:.4g} Hz the automatic rule wanted (dt <= {_ms(1.0 / (STEPS_PER_PERIOD * wanted))})"
           if wanted else "where the rule could not bring every estimate within the tolerance")
    fix = (f"use dt <= {_ms(1.0 / (STEPS_PER_PERIOD * wanted))}" if wanted else "use a smaller dt")
    if method == "modal" and "static-correction" not in sel.alternatives:
        fix += ' or [reduction] method = "static-correction" (its static vectors need no smaller step)'
    tried = "".join(f" ({m} was estimated at {100 * e:.2g} %)" for m, e in sel.alternatives.items())
    compare = "" if in_compare else ", and `vsi compare` runs both back ends side by side"
    within = sel.estimated_error is not None and sel.tolerance is not None and sel.estimated_error <= sel.tolerance
    end = "; within the tolerance" if within else f"{tried}; for the tolerance {fix}{compare}"
    return (f"note: dt = {_ms(dt)} resolves modes up to {cap:.3g} Hz ({STEPS_PER_PERIOD} steps per period), {why}, "
            f"so the {backend} back end {'keeps' if before else 'kept'} {method} with {n} up to "
            f"{sel.max_frequency_hz or cap:.4g} Hz, estimated errors: {est}{tol}{end}.")


def mode_cap_note(metadata: RunMetadata, *, in_compare: bool = False) -> str | None:
    """What a run's metadata says about a reduction held back by the time step (`reduction_note`), or None."""
    sel = metadata.mode_selection
    if sel is None or not sel.limited_by_time_step:
        return None
    return reduction_note(sel, metadata.dt_s, in_compare=in_compare)
