"""§2.3.1.3, Figs 2.10, 2.13, 2.14, 2.17, 2.18, 2.21, 2.22: time and frequency responses of ten forces at
the resonance and cancellation speeds the force series found.
"""

from __future__ import annotations

import math
from pathlib import Path

from fe_frame.fem.structure_library import small_frame
from fe_frame.post.passage_measures import free_vibration_spectrum
from scenarios.plotting.thesis_figures import Line, Mark, Panel, line_panels
from scenarios.sweep.post import match_mode
from scenarios.thesis.bay_frames_force_series import SeriesResult, figure_number
from scenarios.thesis.bay_frames_parameters import (
    DT,
    FORCE,
    FREE_VIBRATION_HISTORIES,
    HISTORY_SWEEP_BINS,
    N_FORCES,
    READ_POINT,
    SPECTRUM_F_MAX,
    force_outputs,
    frame_name,
)
from scenarios.thesis.compare import Figure
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    case_record,
    modes_for_time_step,
    run_study_sweep,
)


def history_sweep(r: SeriesResult, settings: StudySettings) -> tuple[StudySweep, list[float], list[float]]:
    n = r.bays
    structure = small_frame(n)
    speeds = sorted({float(v) for _, v in r.resonance if math.isfinite(v)}
                    | ({float(r.cancellation_v)} if math.isfinite(r.cancellation_v) else set())
                    | ({2.0} if n == 1 and not settings.quick else set()))
    spacings = sorted({float(L) for L, _ in r.resonance} | ({1.0} if n == 1 else set()))
    read = f"p{READ_POINT[n]}"
    data = {
        "structure": {"name": frame_name(n, 1.0)},
        "train": {"loads": [FORCE] * N_FORCES, "spacing": 1.0},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION_HISTORIES,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": force_outputs(n, 1.0),
        "sweep": {"speed": speeds, "spacing": spacings,
                  "options": {"static": "lumped", "fft_point": read, "spectrum_bins": HISTORY_SWEEP_BINS,
                              "histories": [f"{read}.displacement"]}},
    }
    return run_study_sweep(f"2_3_histories_{n}bay", data, settings), speeds, spacings


def history_figures(r: SeriesResult, sw: StudySweep, fig_dir: Path) -> tuple[list[Figure], list[str]]:
    n = r.bays
    read = f"p{READ_POINT[n]}"
    figs: list[Figure] = []
    findings: list[str] = []
    f = r.f_hz
    t_lines, f_lines, modes = [], [], []
    for L, v in r.resonance:
        if not math.isfinite(v):
            continue
        row, arr = case_record(sw, speed=v, spacing=L)
        t, u, tl = arr["t"], arr[f"{read}.displacement"], row["t_leave_s"]
        spec = free_vibration_spectrum(t, u, tl)
        m = match_mode(spec.dominant_frequency, f)
        modes.append(m.mode)
        t_lines.append(Line(t / tl, u * 1e3, f"Lf = {L} m, V = {v:.0f} m/s"))
        keep = spec.frequency <= SPECTRUM_F_MAX
        f_lines.append(Line(spec.frequency[keep], spec.amplitude[keep] * 1e6,
                            f"Lf = {L} m, V = {v:.0f} m/s: peak {spec.dominant_frequency:.1f} Hz ≈ mode {m.mode}"))
    if t_lines:
        marks = [Mark(f"mode {k + 1}", x=float(f[k])) for k in range(min(5, f.size)) if f[k] <= SPECTRUM_F_MAX]
        path = line_panels(
            [Panel(f"{n}-bay frame, point {READ_POINT[n]}: resonance", "t / t_f  (t_f: last force leaves)",
                   "deflection [mm]", t_lines, shade_from=1.0),
             Panel("free-vibration spectrum", "frequency [Hz]", "amplitude [µm]", f_lines, marks)],
            fig_dir / f"2_3_resonance_{n}bay.png", ncols=2, panel_size=(7.5, 4.0),
            title=f"Ten forces at the resonance speeds (thesis Fig. {figure_number(n, 'resonance')})")
        figs.append(Figure(path, f"{n}-bay frame: time and frequency responses at resonance "
                                 f"(thesis Fig. {figure_number(n, 'resonance')})"))
        findings.append(f"{n}-bay frame: at the resonance speeds the free vibration of point {READ_POINT[n]} is "
                        f"dominated by mode(s) {sorted(set(modes))} (f₂ = {f[1]:.4f} Hz); the thesis finds mode 2.")
    if math.isfinite(r.cancellation_v):
        panels = []
        for L, _ in r.resonance:
            row, arr = case_record(sw, speed=r.cancellation_v, spacing=L)
            t, u, tl = arr["t"], arr[f"{read}.displacement"], row["t_leave_s"]
            panels.append(Panel(f"Lf = {L} m at the cancellation speed V = {r.cancellation_v:.0f} m/s",
                                "t / t_f", "deflection [mm]", [Line(t / tl, u * 1e3, "")], shade_from=1.0))
        path = line_panels(panels, fig_dir / f"2_3_cancellation_{n}bay.png", ncols=1, panel_size=(9.0, 2.6),
                           title=f"{n}-bay frame, point {READ_POINT[n]}: ten forces at the cancellation speed "
                                 f"(thesis Fig. {figure_number(n, 'cancellation')})")
        figs.append(Figure(path, f"{n}-bay frame: forced and free response at the cancellation speed "
                                 f"(thesis Fig. {figure_number(n, 'cancellation')})"))
    if n == 1 and 2.0 in sw.table["speed"].values and 1.0 in sw.table["spacing"].values:
        _, arr = case_record(sw, speed=2.0, spacing=1.0)
        path = line_panels([Panel("1-bay frame, point 1: ten forces, Lf = 1 m, V = 2 m/s", "time t [s]",
                                  "deflection [mm]", [Line(arr["t"], arr["p1.displacement"] * 1e3, "")])],
                           fig_dir / "2_3_series_lf1_v2.png", panel_size=(9.0, 3.2),
                           title="Ten peaks Lf/V = 0.5 s apart (thesis Fig. 2.10)")
        figs.insert(0, Figure(path, "1-bay frame, point 1, Lf = 1 m, V = 2 m/s (thesis Fig. 2.10)"))
    return figs, findings


