"""Thesis §5.1: cracked 1–3-bay frames under ten moving oscillators (Figs 5.3–5.18).

``python -m scenarios.thesis.section_5_1_cracked_bay_frames [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 5.1``) runs, through the sweep engine, ten oscillators of §5.1 (Mv = 5750 kg
on kv = 1595 kN/m over a 450 kg wheel, Lf = 26 m apart, no irregularity) over the
frames of 35 m members (5 m elements, crack a/h = 0.4 at an element centre):

1. **Critical speeds** (crack at point 11, the top-beam centre): the largest horizontal
   displacement of point 4 (left-column centre), vertical displacement of point 11 and
   of the fifth sprung mass over V, in 1 m/s steps within ±6 m/s of f₁·Lf and f₂·Lf
   (eq. 5.1 with k = 1, our cracked frequencies) and 10 m/s steps elsewhere. Vc1 is the
   largest point-4 response near f₁·Lf, Vc2 the largest point-11 response near f₂·Lf
   (the thesis reads them on Figs 5.3/5.4, 5.13/5.14, 5.16/5.17).
2. **Crack location × speed × maximum displacement** (Figs 5.3–5.5, 5.13–5.15,
   5.16–5.18): the crack at the centre of each member (and at point 9, a quarter of the
   first beam) at 10 m/s steps and 2 m/s steps near the two critical speeds.
3. **Histories at Vc1 and Vc2** (Figs 5.6–5.11): displacement, velocity and acceleration
   of points 4, 11 and the fifth sprung mass; passenger comfort of every sprung mass by
   its peak vertical acceleration (EN 1990 A2: 1.0 / 1.3 / 2.0 m/s²).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.codes.en1990 import COMFORT_LEVELS, comfort_level
from fe_frame.fem.structure_library import cracked_bay_frame
from fe_frame.vehicles.library import vehicle_by_name
from scenarios.plotting.thesis_figures import Line, MapPanel, Mark, Panel, line_panels, map_panels
from scenarios.thesis.compare import THESIS_RESPONSES, Comparison, Figure, SweepTiming, ThesisStudyResult, compare
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    case_record,
    mode_frequencies_hz,
    modes_for_time_step,
    run_study_sweep,
    static_truncation,
)
from scenarios.thesis.template import study_command, study_runner

KEY = "5.1"
TITLE = "§5.1 Cracked 1–3-bay frames under ten moving oscillators (Figs 5.3–5.18)"

#: §5.1: oscillators and their spacing Lf [m] (the vehicle length of `section_5_1_oscillator`).
N_OSCILLATORS, LF = 10, 26.0
#: Time step [s]: 75 steps per period of the oscillator (2.65 Hz); the modal path keeps every mode up to 20 Hz.
DT = 0.005
#: Free vibration after the last oscillator leaves [s]: 1.4 periods of mode 1 (0.71 Hz), where a
#: sway resonance reaches its largest swing after the train has left.
FREE_VIBRATION = 2.0
#: Half-width of the 1 m/s windows around f·Lf [m/s], and of the 2 m/s windows of the surfaces.
FINE_WINDOW, SURFACE_WINDOW = 6, 4
#: The response channels: (row key, label).
CHANNELS = (("p4.displacement", "horizontal displacement of point 4"),
            ("p11.displacement", "vertical displacement of point 11"),
            ("car5.body.y.displacement", "vertical displacement of the 5th sprung mass"))
#: Crack locations of the maps: members' centre points (thesis numbering, 7 elements per member), point 9
#: (a quarter of the first beam) and, for one bay, the members' ends.
SURFACE_POINTS = {1: (1, 4, 7, 9, 11, 14, 18, 21), 2: (4, 9, 11, 18, 25, 32), 3: (4, 11, 18, 25, 32, 39, 46)}


@dataclass(frozen=True)
class Grid:
    """Bay counts, coarse speeds [m/s] and whether the crack-location surfaces are run."""

    bays: tuple[int, ...]
    coarse: tuple[float, ...]
    surfaces: bool
    fine_window: int
    surface_window: int


FULL = Grid(bays=(1, 2, 3), coarse=tuple(float(v) for v in range(10, 101, 10)), surfaces=True,
            fine_window=FINE_WINDOW, surface_window=SURFACE_WINDOW)
QUICK = Grid(bays=(1,), coarse=(), surfaces=False, fine_window=3, surface_window=0)


def formula_speeds(bays: int) -> tuple[float, float, np.ndarray]:
    """(f₁·Lf, f₂·Lf [m/s], frequencies [Hz]) of the frame cracked at point 11 (eq. 5.1, k = 1)."""
    f = mode_frequencies_hz(cracked_bay_frame(bays))
    return float(f[0] * LF), float(f[1] * LF), f


def _window(centre: float, half: int, step: int) -> set[float]:
    c = round(centre)
    return {float(v) for v in range(c - half, c + half + 1, step) if v > 0}


def _data(bays: int, speeds: list[float], *, crack_points: list[int] | None, histories: list[str]) -> dict:
    structure = cracked_bay_frame(bays)
    sweep: dict = {"speed": speeds}
    if crack_points is not None:
        sweep["crack_point"] = crack_points
    sweep["options"] = {"dmf_points": ["p11"], "fft_point": "p11", "spectrum_bins": 2, "histories": histories}
    if not histories:
        sweep["options"].pop("histories")
    return {
        "structure": {"name": f"section_5_1_cracked_frame_{bays}_bay"},
        "train": {"vehicle": "section_5_1_oscillator", "count": N_OSCILLATORS},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": [{"name": "p4", "point": 4, "direction": "horizontal"}, {"name": "p11", "point": 11}],
        "sweep": sweep,
    }


@dataclass(frozen=True)
class CriticalRow:
    """The crack-at-point-11 row of one frame.

    Attributes
    ----------
    bays : int
    f_hz : ndarray
        Cracked frame's frequencies [Hz].
    speeds : ndarray, shape (n,)
    peaks : dict channel -> ndarray, shape (n,)
        Largest |response| over the run [m].
    a5 : ndarray, shape (n,)
        Peak vertical acceleration of the 5th sprung mass [m/s²].
    a_all : ndarray, shape (n,)
        Peak vertical acceleration of the worst sprung mass [m/s²].
    vc1, vc2 : float
        Our critical speeds [m/s].
    """

    bays: int
    f_hz: np.ndarray
    speeds: np.ndarray
    peaks: dict
    a5: np.ndarray
    a_all: np.ndarray
    vc1: float
    vc2: float


def _peak_near(speeds: np.ndarray, y: np.ndarray, centre: float, half: float) -> float:
    inside = np.abs(speeds - centre) <= half + 1e-9
    if not np.any(inside):
        return math.nan
    idx = np.flatnonzero(inside)
    return float(speeds[idx[int(np.nanargmax(y[idx]))]])


def _critical_row(bays: int, grid: Grid, settings: StudySettings) -> tuple[CriticalRow, StudySweep]:
    v1, v2, f = formula_speeds(bays)
    speeds = sorted(set(grid.coarse) | _window(v1, grid.fine_window, 1) | _window(v2, grid.fine_window, 1))
    sw = run_study_sweep(f"5_1_crack11_{bays}bay", _data(bays, speeds, crack_points=None, histories=[]), settings)
    ds = sw.table
    sp = np.asarray(ds["speed"].values, dtype=float)
    peaks = {k: np.asarray(ds[k].values, dtype=float) for k, _ in CHANNELS}
    a5 = np.asarray(ds["car5.body.y.acceleration"].values, dtype=float)
    a_all = np.asarray(ds["comfort.a_max_m_s2"].values, dtype=float)
    vc1 = _peak_near(sp, peaks["p4.displacement"], v1, grid.fine_window)
    vc2 = _peak_near(sp, peaks["p11.displacement"], v2, grid.fine_window)
    return CriticalRow(bays, f, sp, peaks, a5, a_all, vc1, vc2), sw


def _comparisons(rows: dict[int, CriticalRow]) -> list[Comparison]:
    k0 = "section_5_1_critical_speeds"
    out = []
    for n, r in sorted(rows.items()):
        for i, (v, ch) in enumerate(((r.vc1, "p4.displacement"), (r.vc2, "p11.displacement"))):
            formula = float(r.f_hz[i] * LF)
            out.append(compare(f"{k0}/{n}_bay/formula_m_s/{i}", f"{n}-bay: f{i + 1}·Lf (crack at point 11)", formula,
                               "m/s", "value", f"our cracked f{i + 1} = {r.f_hz[i]:.4f} Hz × Lf = {LF} m"))
            y = r.peaks[ch]
            k_all = int(np.nanargmax(y))
            edge = ""
            if math.isfinite(v) and abs(v - round(formula)) >= FINE_WINDOW:
                edge = "; at the edge of the 1 m/s window: the peak may lie outside it"
            what = "horizontal point 4" if i == 0 else "vertical point 11"
            out.append(compare(f"{k0}/{n}_bay/read_m_s/{i}", f"{n}-bay: Vc{i + 1} (largest {what})", v, "m/s",
                               "speed_read",
                               f"largest {what} within ±{FINE_WINDOW} m/s of f{i + 1}·Lf = {formula:.1f} m/s "
                               f"({y[np.searchsorted(r.speeds, v)] * 1e3:.2f} mm); over all speeds the largest is at "
                               f"{r.speeds[k_all]:.0f} m/s{edge}"))
    comfort = THESIS_RESPONSES["en1990_comfort_vertical_car_body_acceleration_m_s2"]
    for level, limit in comfort.items():
        out.append(Comparison(f"en1990_comfort_vertical_car_body_acceleration_m_s2/{level}",
                              f"EN 1990 comfort limit '{level.replace('_', ' ')}'", float(limit), float(limit),
                              "m/s²", "input", "the limits we classify the sprung masses' peak accelerations by"))
    return out


def _surface(bays: int, grid: Grid, settings: StudySettings, row: CriticalRow) -> tuple[StudySweep, dict]:
    v1, v2, _ = formula_speeds(bays)
    speeds = sorted(set(grid.coarse) | _window(v1, grid.surface_window, 2) | _window(v2, grid.surface_window, 2))
    points = [p for p in SURFACE_POINTS[bays] if p != 11]
    sw = run_study_sweep(f"5_1_surface_{bays}bay", _data(bays, speeds, crack_points=points, histories=[]), settings)
    ds = sw.table
    out = {}
    all_points = sorted(points + [11])
    for k, _ in CHANNELS:
        z = np.full((len(all_points), len(speeds)), np.nan)
        for i, p in enumerate(all_points):
            if p == 11:
                z[i] = np.interp(speeds, row.speeds, row.peaks[k])  # every surface speed is a row speed
            else:
                z[i] = np.asarray(ds[k].sel(crack_point=p).values, dtype=float)
        out[k] = (np.asarray(speeds), np.asarray(all_points), z)
    return sw, out


def _surface_figure(bays: int, surf: dict, row: CriticalRow, fig_dir: Path) -> Figure:
    panels = []
    for k, label in CHANNELS:
        sp, pts, z = surf[k]
        marks = [Mark(f"Vc1 = {row.vc1:.0f} m/s (crack at 11)", x=row.vc1, y=11.0),
                 Mark(f"Vc2 = {row.vc2:.0f} m/s (crack at 11)", x=row.vc2, y=11.0)]
        panels.append(MapPanel(f"max {label}", sp, pts.astype(float), z * 1e3, "V [m/s]", "crack at point",
                               "max |displacement| [mm]", (), marks))
    figs = {1: "5.3–5.5", 2: "5.13–5.15", 3: "5.16–5.18"}[bays]
    path = map_panels(panels, fig_dir / f"5_1_surface_{bays}bay.png", ncols=3, panel_size=(6.0, 4.4),
                      title=f"{bays}-bay frame, ten oscillators: crack location × speed × maximum displacement "
                            f"(thesis Figs {figs})")
    return Figure(path, f"{bays}-bay frame: crack location × V × maximum displacement of point 4, point 11 and the "
                        f"5th sprung mass (thesis Figs {figs})")


def _row_figure(rows: dict[int, CriticalRow], fig_dir: Path) -> Figure:
    panels = []
    for n, r in sorted(rows.items()):
        for i, (k, label) in enumerate(CHANNELS):
            marks = [Mark("f₁·Lf, f₂·Lf", x=float(r.f_hz[0] * LF)), Mark("f₁·Lf, f₂·Lf", x=float(r.f_hz[1] * LF))]
            v_th = THESIS_RESPONSES["section_5_1_critical_speeds"][f"{n}_bay"]["read_m_s"]
            marks += [Mark("thesis Vc1, Vc2", x=float(v)) for v in v_th]
            panels.append(Panel(f"{n}-bay, crack at 11: max {label}", "V [m/s]", "max |displacement| [mm]",
                                [Line(r.speeds, r.peaks[k] * 1e3, "", "-o")], marks if i < 2 else marks[:2]))
    path = line_panels(panels, fig_dir / "5_1_crack11_rows.png", ncols=3, panel_size=(5.6, 3.2),
                       title="Crack at point 11: maximum displacements over V, resonance speeds f·Lf (eq. 5.1)")
    return Figure(path, "Crack at point 11: maximum displacements over the speed, with f₁·Lf, f₂·Lf and the "
                        "thesis's critical speeds")


def _comfort_figure(rows: dict[int, CriticalRow], fig_dir: Path) -> Figure:
    panels = []
    for n, r in sorted(rows.items()):
        marks = [Mark(f"EN 1990: {lvl} ≤ {lim} m/s²", y=lim) for lim, lvl in COMFORT_LEVELS]
        marks += [Mark("Vc1, Vc2", x=r.vc1), Mark("Vc1, Vc2", x=r.vc2)]
        panels.append(Panel(f"{n}-bay, crack at 11", "V [m/s]", "peak vertical acceleration [m/s²]",
                            [Line(r.speeds, r.a5, "5th sprung mass", "-o"),
                             Line(r.speeds, r.a_all, "worst sprung mass", ":", 1.0)], marks))
    path = line_panels(panels, fig_dir / "5_1_comfort.png", ncols=len(panels), panel_size=(5.6, 3.6),
                       title="Passenger comfort (EN 1990 A2): peak vertical acceleration of the sprung masses")
    return Figure(path, "Peak vertical acceleration of the sprung masses over V and the EN 1990 comfort limits")


def _histories(r: CriticalRow, settings: StudySettings) -> tuple[StudySweep, list[Figure], list[str]]:
    speeds = sorted({v for v in (r.vc1, r.vc2) if math.isfinite(v)})
    hist = [f"{c}.{q}" for c in ("p4", "p11", "car5.body.y") for q in ("displacement", "velocity", "acceleration")]
    sw = run_study_sweep(f"5_1_histories_{r.bays}bay", _data(r.bays, speeds, crack_points=None, histories=hist),
                         settings)
    figs, findings = [], []
    fig_no = {0: "5.6–5.8", 1: "5.9–5.11"}
    for j, v in enumerate(speeds):
        row, arr = case_record(sw, speed=v)
        tl = row["t_leave_s"]
        panels = []
        for q, unit, scale in (("displacement", "mm", 1e3), ("velocity", "mm/s", 1e3), ("acceleration", "m/s²", 1.0)):
            for c, label in (("p4", "point 4, horizontal"), ("p11", "point 11, vertical"),
                             ("car5.body.y", "5th sprung mass")):
                marks = [Mark(f"EN 1990: {lvl}", y=lim) for lim, lvl in COMFORT_LEVELS] \
                    if (c == "car5.body.y" and q == "acceleration") else []
                panels.append(Panel(f"{label}: {q}", "t / t_f", f"{q} [{unit}]",
                                    [Line(arr["t"] / tl, arr[f"{c}.{q}"] * scale, "")], marks, shade_from=1.0))
        which = "Vc1" if v == r.vc1 else "Vc2"
        no = fig_no[0] if which == "Vc1" else fig_no[1]
        title = f"{r.bays}-bay frame, crack at 11, ten oscillators at {which} = {v:.0f} m/s"
        if r.bays == 1:
            title += f" (thesis Figs {no})"
        path = line_panels(panels, settings.figures / f"5_1_histories_{r.bays}bay_{which}.png", ncols=3,
                           panel_size=(5.2, 2.6), title=title)
        figs.append(Figure(path, f"{r.bays}-bay frame at {which} = {v:.0f} m/s: displacement, velocity and "
                                 f"acceleration of points 4, 11 and the 5th sprung mass"
                                 + (f" (thesis Figs {no})" if r.bays == 1 else "")))
        a5 = row["car5.body.y.acceleration"]
        a_worst = row["comfort.a_max_m_s2"]
        findings.append(f"{r.bays}-bay at {which} = {v:.0f} m/s: 5th sprung mass peak acceleration {a5:.2f} m/s² "
                        f"('{comfort_level(a5)}'); worst sprung mass {a_worst:.2f} m/s² ('{comfort_level(a_worst)}')"
                        + (". Thesis (Figs 5.8c, 5.11c): below 1 m/s² ('very good') at Vc1, above 2 m/s² (not "
                           "acceptable) at Vc2" if r.bays == 1 and j == len(speeds) - 1 else ""))
    return sw, figs, findings


def _study(settings: StudySettings, result: ThesisStudyResult) -> None:
    """The §5.1 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grid (1-bay frame, ±3 m/s around both critical speeds, no surfaces; smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    sweeps: list[StudySweep] = []
    rows: dict[int, CriticalRow] = {}
    for n in grid.bays:
        rows[n], sw = _critical_row(n, grid, settings)
        sweeps.append(sw)
    result.comparisons.extend(_comparisons(rows))
    result.figures.append(_row_figure(rows, settings.figures))
    if grid.surfaces:
        for n in grid.bays:
            sw, surf = _surface(n, grid, settings, rows[n])
            sweeps.append(sw)
            result.figures.append(_surface_figure(n, surf, rows[n], settings.figures))
            p11 = surf["p11.displacement"]
            k = np.unravel_index(int(np.nanargmax(p11[2])), p11[2].shape)
            result.findings.append(f"{n}-bay: the largest vertical displacement of point 11 over our crack locations "
                                   f"and speeds is with the crack at point {int(p11[1][k[0]])}, V = "
                                   f"{p11[0][k[1]]:.0f} m/s ({p11[2][k] * 1e3:.2f} mm); the thesis finds the crack at "
                                   "point 11 gives the largest (Fig. 5.4).")
            peak4 = np.nanmax(surf["p4.displacement"][2], axis=1)  # per crack location, over V
            peak11 = np.nanmax(p11[2], axis=1)
            s4, s11 = np.nanmax(peak4) / np.nanmin(peak4) - 1, np.nanmax(peak11) / np.nanmin(peak11) - 1
            result.findings.append(
                f"{n}-bay: over the crack locations the largest horizontal displacement of point 4 (over V) ranges "
                f"{np.nanmin(peak4) * 1e3:.2f} … {np.nanmax(peak4) * 1e3:.2f} mm ({s4:.1%}; thesis: no significant "
                f"effect of the crack position), the largest vertical displacement of point 11 "
                f"{np.nanmin(peak11) * 1e3:.2f} … {np.nanmax(peak11) * 1e3:.2f} mm ({s11:.1%}).")
    result.figures.append(_comfort_figure(rows, settings.figures))
    for n, r in sorted(rows.items()):
        sw, figs, finds = _histories(r, settings)
        sweeps.append(sw)
        result.figures.extend(figs)
        result.findings.extend(finds)
        result.numbers[f"{n}_bay"] = {"f_hz": [float(v) for v in r.f_hz[:4]], "vc1_m_s": r.vc1, "vc2_m_s": r.vc2,
                                      "formula_m_s": [float(r.f_hz[0] * LF), float(r.f_hz[1] * LF)]}
    mass = vehicle_by_name("section_5_1_oscillator")
    trunc = {n: static_truncation(cracked_bay_frame(n), modes_for_time_step(cracked_bay_frame(n), DT), 17.5)
             for n in grid.bays}
    result.assumptions.extend([
        f"Oscillator: Mv = {mass.Mv:.0f} kg, kv = {mass.kv:.4g} N/m (Table 3.1, 'Section 3.2' in the text), "
        f"mw = {mass.mw:.0f} kg, no damper; {N_OSCILLATORS} oscillators {LF} m apart; no rail irregularity.",
        "Frame: 35 m members, m, E, I of Table 3.1, A = 8.7 m² and b × h = 4.35 × 2.0 m (what the thesis's cracked "
        "frequencies imply, `fe_frame.fem.structure_library`), crack a/h = 0.4, plane strain; no structural damping "
        "(none given).",
        f"Maximum displacements over the run including {FREE_VIBRATION:.0f} s of free vibration; the sprung mass's "
        "from its static equilibrium.",
        f"Speeds: 1 m/s within ±{FINE_WINDOW} m/s of our f₁·Lf and f₂·Lf, 10 m/s elsewhere (10 … 100 m/s); the "
        f"crack-location maps at 10 m/s steps and 2 m/s steps within ±{SURFACE_WINDOW} m/s of them, with the crack "
        "at every member's centre, at point 9 and, for one bay, at the members' ends — the thesis's maps use every "
        "element and 1 m/s.",
        f"Time step {DT} s. Exudyn back end (modal path): every mode up to 20 Hz: "
        + ", ".join(f"{n}-bay {modes_for_time_step(cracked_bay_frame(n), DT)} modes ({trunc[n]:.1%} of the static "
                    "deflection at point 11)" for n in grid.bays) + "; the reference integrates the full FE model.",
    ])
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())
