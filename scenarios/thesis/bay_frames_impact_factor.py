"""§2.3.1.1, Fig. 2.8: the impact factor of one moving force over the speed parameter Sv on 1–3-bay
frames, with Rd read while the force is on the point's beam, on the frame, and over the whole run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.fem.structure_library import small_frame
from scenarios.plotting.thesis_figures import Line, Mark, Panel, line_panels
from scenarios.thesis.bay_frames_parameters import (
    FORCE,
    FREE_VIBRATION_IF,
    HISTORY_SWEEP_BINS,
    SMALL_EFFECT,
    Grid,
    force_outputs,
    frame_name,
    impact_time_step,
)
from scenarios.thesis.compare import Comparison, compare
from scenarios.thesis.curve_readings import plateau, window_peak
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    case_record,
    mode_frequencies_hz,
    modes_for_time_step,
    run_study_sweep,
)


def small_effect_limit(sv: np.ndarray, impact: np.ndarray, threshold: float = SMALL_EFFECT) -> float:
    """Largest Sv of the grid up to which |I| ≤ ``threshold`` everywhere (NaN: above it at the first point)."""
    sv = np.asarray(sv, dtype=float)
    bad = np.flatnonzero(np.abs(np.asarray(impact, dtype=float)) > threshold)
    if bad.size == 0:
        return float(sv[-1])
    return float(sv[bad[0] - 1]) if bad[0] > 0 else math.nan


@dataclass(frozen=True)
class ImpactCurves:
    """Impact factor of one frame over Sv, with Rd taken over three time windows.

    Attributes
    ----------
    bays, L1 : int, float
    f2_hz : float
        Second natural frequency [Hz] (ω₂ of Sv).
    sv, speeds : ndarray, shape (n,)
        Speed parameter [-] and speed [m/s].
    on_beam, on_frame, whole : ndarray, shape (bays, n)
        I at points 1..bays with Rd the largest deflection while the force is on beam j
        (the beam of point j), while it is anywhere on the frame, and over the whole run.
    """

    bays: int
    L1: float
    f2_hz: float
    sv: np.ndarray
    speeds: np.ndarray
    on_beam: np.ndarray
    on_frame: np.ndarray
    whole: np.ndarray


def impact_sweep(bays: int, L1: float, grid: Grid, settings: StudySettings) -> tuple[ImpactCurves, StudySweep]:
    structure = small_frame(bays, top_beam_length=L1)
    f2 = float(mode_frequencies_hz(structure)[1])
    speeds = [float(np.round(2.0 * sv * f2 * L1, 6)) for sv in grid.sv]  # V = Sv·ω₂·L1/π
    points = [f"p{j}" for j in range(1, bays + 1)]
    dt = impact_time_step(f2)
    data = {
        "structure": {"name": frame_name(bays, L1)},
        "train": {"loads": [FORCE], "spacing": L1},
        "run": {"speed": speeds[0], "dt": dt, "free_vibration": FREE_VIBRATION_IF,
                "n_modes": modes_for_time_step(structure, dt)},
        "outputs": force_outputs(bays, L1),
        "sweep": {"speed": speeds,
                  "options": {"static": "lumped", "histories": [f"{p}.displacement" for p in points],
                              "spectrum_bins": HISTORY_SWEEP_BINS}},
    }
    sw = run_study_sweep(f"2_3_impact_{bays}bay_L1_{L1}", data, settings)
    on_beam, on_frame, whole = (np.full((bays, len(speeds)), np.nan) for _ in range(3))
    for i, v in enumerate(speeds):
        row, arrays = case_record(sw, speed=v)
        t = arrays["t"]
        for j, p in enumerate(points):
            rs = abs(row[f"{p}.static_m"])
            u = arrays[f"{p}.displacement"]
            on_beam[j, i] = window_peak(t, u, j * L1 / v, (j + 1) * L1 / v) / rs - 1.0
            on_frame[j, i] = window_peak(t, u, 0.0, row["t_leave_s"]) / rs - 1.0
            whole[j, i] = row[f"{p}.impact_factor"]
    return ImpactCurves(bays, L1, f2, np.asarray(grid.sv), np.asarray(speeds), on_beam, on_frame, whole), sw


def impact_comparisons(curves: dict[tuple[int, float], ImpactCurves]) -> tuple[list[Comparison], dict]:
    out: list[Comparison] = []
    numbers: dict = {}
    k0 = "section_2_3_impact_factor_peaks"
    for (n, L1), c in sorted(curves.items()):
        for j in range(n):
            i_b, i_f, i_w = (int(np.nanargmax(a[j])) for a in (c.on_beam, c.on_frame, c.whole))
            lo, hi = plateau(c.sv, c.on_beam[j])
            numbers[f"{n}_bay_L1_{L1}_point_{j + 1}"] = {
                "sv_at_max_on_beam": float(c.sv[i_b]), "I_max_on_beam": float(c.on_beam[j, i_b]),
                "sv_within_2pc_of_max": [lo, hi],
                "sv_at_max_on_frame": float(c.sv[i_f]), "I_max_on_frame": float(c.on_frame[j, i_f]),
                "sv_at_max_whole": float(c.sv[i_w]), "I_max_whole": float(c.whole[j, i_w])}
            note = (f"Rd while the force is on beam {j + 1}: I = {c.on_beam[j, i_b]:.3f}, within 2 % of it for "
                    f"Sv = {lo:.2f} … {hi:.2f}; Rd while the force is anywhere on the frame: max at Sv = "
                    f"{c.sv[i_f]:.2f} (I = {c.on_frame[j, i_f]:.3f}); over the whole run with free vibration: "
                    f"max at Sv = {c.sv[i_w]:.2f} (I = {c.whole[j, i_w]:.3f})")
            label = f"{n}-bay, L1 = {L1} m, point {j + 1}"
            key = f"{k0}/speed_parameter_at_max_point_1" if j == 0 else f"{k0}/speed_parameter_at_max_point_j_ge_2"
            thesis_sv = 0.58 if j == 0 else 0.73
            if lo <= thesis_sv <= hi:
                note += ("; the thesis's Sv lies inside that 2 % band: the peak is too flat to place more precisely "
                         "than the band")
            elif j >= 1 and n == 3:
                note += ("; the thesis's 0.73 lies outside the band: points 2 and 3 of the 3-bay frame peak at "
                         "Sv ≈ 0.77–0.80 for every L1, while point 2 of the 2-bay frame peaks at 0.73–0.76. A force "
                         "reaches beam j with it already swinging from the crossing of the j − 1 beams before, in a "
                         "phase that depends on Sv and on j: the thesis's 'independent of the number of bays' holds "
                         "for the 2-bay frame it also quotes speeds for, not for the 3-bay one")
            else:
                note += "; the thesis's Sv lies outside that band"
            out.append(compare(key, f"{label}: Sv at max I", c.sv[i_b], "-", "value", note))
            v_note = (f"V = Sv·ω₂·L1/π with our f₂ = {c.f2_hz:.4f} Hz; the thesis's speed is its Sv "
                      "converted the same way, so it differs exactly as Sv does")
            if n == 1 and j == 0:
                out.append(compare(f"{k0}/speeds_at_max_1_bay_m_s/L1_{L1}", f"{label}: V at max I",
                                   c.speeds[i_b], "m/s", "value", v_note))
            if L1 == 1.0 and n >= 2 and j <= 1:
                out.append(compare(f"{k0}/speeds_at_max_L1_1m_m_s/{n}_bay_point_{j + 1}", f"{label}: V at max I",
                                   c.speeds[i_b], "m/s", "value", v_note))
    c = curves.get((1, 1.0))
    if c is not None:
        lim = small_effect_limit(c.sv, c.whole[0])
        numbers["small_effect_limit_sv"] = lim
        v = lim * 2.0 * c.f2_hz * c.L1 if math.isfinite(lim) else math.nan
        above = c.sv[c.sv > lim] if math.isfinite(lim) else c.sv
        nxt = float(above[0]) if above.size else math.nan
        note = (f"largest Sv up to which |I| ≤ {SMALL_EFFECT} at every speed of our grid (1-bay, L1 = 1 m, "
                f"point 1, whole run); |I| first exceeds it at Sv = {nxt:.2f}, so the limit lies between "
                f"{lim:.2f} and {nxt:.2f} (the thesis: 0.085, V ≈ 10 m/s); the thesis states no level")
        out.append(compare(f"{k0}/small_dynamic_effect_below/Sv", "1-bay, point 1: small-effect limit Sv",
                           lim, "-", "value", note))
        out.append(compare(f"{k0}/small_dynamic_effect_below/V_m_s", "1-bay, point 1: small-effect limit V",
                           v, "m/s", "speed_read", note))
    return out, numbers


def impact_figure(curves: dict[tuple[int, float], ImpactCurves], path: Path) -> Path:
    panels = []
    order = [(1, 1), (2, 1), (3, 1), (2, 2), (3, 2), (3, 3)]
    colours = {1.0: "tab:blue", 1.5: "tab:orange", 2.0: "tab:green"}
    for n, j in order:
        lines = []
        for (nb, L1), c in sorted(curves.items(), key=lambda kv: kv[0][1]):
            if nb != n:
                continue
            col = colours.get(L1, "k")
            lines.append(Line(c.sv, c.on_beam[j - 1], f"L1 = {L1} m", "-", 1.4, col))
            if n > 1 and j < n:
                lines.append(Line(c.sv, c.on_frame[j - 1], "", "--", 0.9, col))
            lines.append(Line(c.sv, c.whole[j - 1], "", ":", 0.9, col))
        if not lines:
            continue
        thesis = 0.58 if j == 1 else 0.73
        panels.append(Panel(f"{n}-bay frame, point {j}", "speed parameter Sv = πV/(ω₂L1) [-]",
                            "impact factor I [-]", lines, [Mark(f"thesis max at Sv = {thesis}", x=thesis)]))
    return line_panels(panels, path, ncols=3, title="Impact factor over the speed parameter (thesis Fig. 2.8). "
                       "Rd while the force is on the point's beam (solid), anywhere on the frame (dashed), "
                       "over the whole run with free vibration (dotted)")


def impact_finding(curves: dict[tuple[int, float], ImpactCurves]) -> str:
    c1, c3 = curves.get((1, 1.0)), curves.get((3, 1.0))
    if c1 is None:
        return "Impact factor: no 1-bay run."
    i_b, i_w = int(np.nanargmax(c1.on_beam[0])), int(np.nanargmax(c1.whole[0]))
    text = (f"Impact factor, 1-bay, L1 = 1 m, point 1: while the force is on the beam I peaks at Sv = {c1.sv[i_b]:.2f} "
            f"(thesis 0.58); the free vibration after it leaves is larger above Sv ≈ 0.7 and puts the whole-run "
            f"maximum at Sv = {c1.sv[i_w]:.2f}. So the thesis's Rd is the largest deflection while the load is on the "
            "frame.")
    if c3 is not None:
        i_f, i_b3 = int(np.nanargmax(c3.on_frame[0])), int(np.nanargmax(c3.on_beam[0]))
        text += (f" For point 1 of the 3-bay frame 'on the frame' is not enough: bay 1's free vibration while the "
                 f"force crosses bays 2 and 3 gives the maximum at Sv = {c3.sv[i_f]:.2f}; only with Rd taken while "
                 f"the force is on beam 1 does the maximum fall at Sv = {c3.sv[i_b3]:.2f}, as the thesis states for "
                 "point 1 of every frame. We therefore take Rd of point j while the force is on beam j (for the "
                 "last beam the two readings coincide). The maxima are flat: I stays within 2 % of its largest "
                 "value over a band of Sv about 0.1 wide (table notes), which bounds how well a peak Sv is defined.")
    return text


