"""What the console says about a run besides its peaks: the speed in both units and the back end's caveats.

Shared by ``vsi run``, ``vsi sweep`` and ``vsi compare`` so each prints the same words.
"""

from __future__ import annotations

import re

from fe_frame.run_metadata import RunMetadata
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


def mode_cap_note(metadata: RunMetadata) -> str | None:
    """What a run's metadata says about modes capped by the time step (Exudyn back end), or None.

    The automatic mode selection keeps modes only up to 1/(`STEPS_PER_PERIOD`·dt); when its
    rule wanted more (``mode_selection.limited_by_time_step``), the response above that
    frequency is missing, which matters most for deck accelerations and contact forces.
    """
    sel = metadata.mode_selection
    if sel is None or not sel.limited_by_time_step:
        return None
    dt = metadata.dt_s
    cap = 1.0 / (STEPS_PER_PERIOD * dt)
    wanted = re.search(r"f_cut = ([0-9.eE+-]+) Hz", sel.rule)
    error = float("nan") if sel.estimated_error is None else sel.estimated_error
    text = (f"note: the Exudyn back end kept only the modes up to 1/({STEPS_PER_PERIOD}·dt) = {cap:.3g} Hz "
            f"(dt = {dt:g} s)")
    if wanted:
        f_cut = float(wanted.group(1))
        text += (f"; its rule wanted modes up to {f_cut:.3g} Hz (dt <= {1.0 / (STEPS_PER_PERIOD * f_cut):.2g} s)")
    text += (f", estimated error {error:.0%}. Deflections come mostly from the low modes kept; deck "
             "accelerations and contact forces miss their content above the cap: lower dt "
             "(`vsi compare` shows both back ends side by side).")
    return text
