"""Thesis §4.1–4.2: which modes of 1–3-bay viaduct frames a train excites (Figs 4.3–4.12).

``python -m scenarios.thesis.section_4_train_modes [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 4``) runs, through the sweep engine, five identical vehicles over the
viaduct frames of Table 4.3 at V = 5 … 100 m/s:

* §4.1: 2-axle 4-DOF cars of Table 3.2 (Yang et al. 1999), 25 m long. The thesis runs
  them over the 3-bay frame whose Table 4.1 frequencies are Table 4.3's 3-bay column;
  "beams and columns modelled as in Section 2.4.2" is the 30 m / 5 m-element mesh, the
  section (m = 1.2e4 kg/m) is Table 4.2's — Table 2.3's m = 2303 kg/m would give 2.28×
  higher frequencies. We also run them over the 1- and 2-bay frames.
* §4.2: 4-axle 10-DOF coaches of Table 4.2 (Lou et al. 2005), 23.5 m long.

For each speed the free vibration after the last axle leaves (10 s) is transformed at
p1 (horizontal, centre of the left column) and p2 (vertical, centre of the first top
beam): the velocity × frequency × amplitude maps of Figs 4.3, 4.7, 4.9, 4.11. Mode n's
amplitude over V is the map's slice at its natural frequency f_n; its largest value
within ±20 % of the resonance speed f_n·Lf (Lf: the vehicle length, eq. 2.20 with k = 1)
is the critical speed of mode n. The time histories of Figs 4.4, 4.8, 4.10, 4.12 are then
run with ten vehicles at our critical speeds.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fe_frame.fem.structure_library import VIADUCT_MEMBER_IMPLIED, viaduct_frame
from fe_frame.post.passage_measures import free_vibration_spectrum
from fe_frame.vehicles.library import vehicle_by_name
from scenarios.plotting.thesis_figures import Line, MapPanel, Mark, Panel, line_panels, map_panels
from scenarios.sweep.post import match_mode
from scenarios.thesis.compare import Comparison, Figure, SweepTiming, ThesisStudyResult, compare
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

KEY = "4"
TITLE = "§4.1–4.2 Modes of 1–3-bay frames excited by trains of 4-DOF cars and 10-DOF coaches (Figs 4.3–4.12)"


@dataclass(frozen=True)
class TrainCase:
    """A vehicle of the study.

    Attributes
    ----------
    tag : str
        "4dof" or "10dof".
    vehicle : str
        `fe_frame.vehicles.library` name.
    zeta : float
        Modal damping ratio of the frame [-] (the vehicle's source paper's).
    section : str
        Thesis section.
    """

    tag: str
    vehicle: str
    zeta: float
    section: str


CAR = TrainCase("4dof", "yang1999_car", 0.025, "§4.1")
COACH = TrainCase("10dof", "lou2005_coach", 0.02, "§4.2")

#: Vehicles in the train of the maps (thesis) and of the time histories (thesis).
N_CARS, N_CARS_HISTORY = 5, 10
#: Time step [s]: 31 steps per period of mode 7 (3.24 Hz), 20 of the bogie modes (≈ 5 Hz);
#: the modal path keeps every mode up to 10 Hz.
DT = 0.01
#: Free vibration transformed [s]: Hann main lobe ±0.2 Hz, inside the 0.25 Hz between
#: modes 2 and 3 of the 3-bay frame.
FREE_VIBRATION = 10.0
#: Frequencies of the maps [Hz].
F_MAX, F_STEP = 4.0, 0.01
#: Frame damping modes: all modes any back end keeps (the modal path keeps ≤ 20 here).
DAMPED_MODES = 40
#: p2 lies at the centre of the first top beam [m].
P2_X = VIADUCT_MEMBER_IMPLIED / 2.0


@dataclass(frozen=True)
class Grid:
    """(vehicle, bays) runs and speeds [m/s] of the maps."""

    runs: tuple[tuple[TrainCase, int], ...]
    speeds: tuple[float, ...]


FULL = Grid(runs=tuple((v, n) for v in (CAR, COACH) for n in (1, 2, 3)),
            speeds=tuple(float(v) for v in range(5, 101)))
QUICK = Grid(runs=((COACH, 1),), speeds=tuple(float(v) for v in range(39, 50, 2)))

#: Thesis entries: (vehicle tag, bays) -> (thesis.json key, [(mode number, map "p1"/"p2")]); mode
#: numbers and maps as the thesis's text labels its peaks (f1, f2, …; Fig. (a) p1, (b) p2).
THESIS_PEAKS: dict[tuple[str, int], tuple[str, tuple[tuple[int, str], ...]]] = {
    ("4dof", 3): ("section_4_1_3_bay_4dof_train_critical_V/peaks_f_hz_V_m_s",
                  ((1, "p1"), (2, "p1"), (3, "p1"), (7, "p1"))),
    ("10dof", 1): ("section_4_2_10dof_train_critical_V/1_bay", ((1, "p1"), (2, "p1"), (3, "p1"), (4, "p2"))),
    ("10dof", 2): ("section_4_2_10dof_train_critical_V/2_bay", ((1, "p1"), (2, "p1"), (3, "p1"), (4, "p1"))),
    ("10dof", 3): ("section_4_2_10dof_train_critical_V/3_bay",
                   ((1, "p1"), (2, "p1"), (3, "p1"), (4, "p1"), (7, "p1"))),
}


@dataclass(frozen=True)
class SpeedMaps:
    """Free-vibration amplitude maps of one (vehicle, bays) run.

    Attributes
    ----------
    train : TrainCase
    bays : int
    f_hz : ndarray
        Natural frequencies of the frame [Hz].
    length : float
        Vehicle length Lf [m].
    speeds : ndarray, shape (n_v,)
    frequency : ndarray, shape (n_f,)
        [Hz].
    amp : dict "p1"/"p2" -> ndarray, shape (n_f, n_v)
        Amplitude of the free vibration [m].
    """

    train: TrainCase
    bays: int
    f_hz: np.ndarray
    length: float
    speeds: np.ndarray
    frequency: np.ndarray
    amp: dict


def _data(train: TrainCase, bays: int, speeds: list[float], cars: int, structure) -> dict:  # noqa: ANN001
    return {
        "structure": {"name": f"table_4_2_viaduct_{bays}_bay"},
        "train": {"vehicle": train.vehicle, "count": cars},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION,
                "n_modes": modes_for_time_step(structure, DT)},
        "damping": {"type": "modal", "zeta": train.zeta,
                    "n_modes": min(DAMPED_MODES, mode_frequencies_hz(structure).size)},
        "outputs": [{"name": "p1", "member": 0, "xi": 0.5, "direction": "horizontal"},
                    {"name": "p2", "deck_x": P2_X}],
        "sweep": {"speed": speeds,
                  "options": {"dmf_points": ["p2"], "fft_point": "p2", "spectrum_bins": 2,
                              "histories": ["p1.displacement", "p2.displacement"], "n_frequencies": 8}},
    }


def _map_sweep(train: TrainCase, bays: int, grid: Grid, settings: StudySettings) -> tuple[SpeedMaps, StudySweep]:
    structure = viaduct_frame(bays)
    # Maps the thesis reads speeds off at 1 m/s; the others (4-DOF cars on 1 and 2 bays) at 2 m/s.
    speeds = list(grid.speeds) if (train.tag, bays) in THESIS_PEAKS or settings.quick else list(grid.speeds[::2])
    sw = run_study_sweep(f"4_map_{train.tag}_{bays}bay", _data(train, bays, speeds, N_CARS, structure), settings)
    freq = np.arange(0.0, F_MAX + 1e-9, F_STEP)
    amp = {p: np.full((freq.size, len(speeds)), np.nan) for p in ("p1", "p2")}
    for i, v in enumerate(speeds):
        row, arr = case_record(sw, speed=v)
        for p in amp:
            spec = free_vibration_spectrum(arr["t"], arr[f"{p}.displacement"], row["t_leave_s"])
            amp[p][:, i] = np.interp(freq, spec.frequency, spec.amplitude)
    length = vehicle_by_name(train.vehicle).layout().length
    return SpeedMaps(train, bays, mode_frequencies_hz(structure), length, np.asarray(speeds), freq, amp), sw


#: A mode's critical speed is the largest free vibration within this relative distance of f_n·Lf.
RESONANCE_WINDOW = 0.2


@dataclass(frozen=True)
class CriticalSpeed:
    """Mode ``mode`` [``f_hz`` Hz] on map ``point``: its free vibration peaks at ``v`` [m/s] near ``formula_v`` = f·Lf.

    ``v_global`` [m/s] is where the slice is largest over all speeds (it can be a high-speed
    transient rather than a resonance).
    """

    mode: int
    f_hz: float
    point: str
    v: float
    amplitude: float
    formula_v: float
    v_global: float


def critical_speed(maps: SpeedMaps, mode: int, point: str) -> CriticalSpeed:
    """Where mode ``mode``'s free-vibration amplitude (the map's slice at f_n) peaks within ±20 % of f_n·Lf."""
    f = float(maps.f_hz[mode - 1])
    slice_ = np.array([np.interp(f, maps.frequency, maps.amp[point][:, i]) for i in range(maps.speeds.size)])
    formula = f * maps.length
    inside = np.abs(maps.speeds - formula) <= RESONANCE_WINDOW * formula
    k_glob = int(np.nanargmax(slice_))
    if not np.any(inside):
        return CriticalSpeed(mode, f, point, math.nan, math.nan, formula, float(maps.speeds[k_glob]))
    idx = np.flatnonzero(inside)
    k = int(idx[np.nanargmax(slice_[idx])])
    return CriticalSpeed(mode, f, point, float(maps.speeds[k]), float(slice_[k]), formula, float(maps.speeds[k_glob]))


def _comparisons(maps: dict[tuple[str, int], SpeedMaps]) -> tuple[list[Comparison], dict[tuple[str, int], list]]:
    out: list[Comparison] = [
        Comparison("section_4_1_3_bay_4dof_train_critical_V/n_vehicles", "§4.1 vehicles in the map runs",
                   float(N_CARS), float(N_CARS), "", "input"),
        Comparison("section_4_2_10dof_train_critical_V/n_vehicles", "§4.2 vehicles in the map runs",
                   float(N_CARS), float(N_CARS), "", "input")]
    found: dict[tuple[str, int], list] = {}
    for (tag, n), (key, entries) in THESIS_PEAKS.items():
        m = maps.get((tag, n))
        if m is None:
            continue
        what = "4-DOF cars" if tag == "4dof" else "10-DOF coaches"
        crits = []
        for i, (mode, point) in enumerate(entries):
            c = critical_speed(m, mode, point)
            crits.append(c)
            label = f"{n}-bay, {what}: mode {mode}"
            out.append(compare(f"{key}/{i}/0", f"{label} frequency", c.f_hz, "Hz", "value",
                               f"our natural frequency f{mode} (the thesis labels this peak f{mode})"))
            out.append(compare(
                f"{key}/{i}/1", f"{label} critical speed ({'horizontal p1' if point == 'p1' else 'vertical p2'})",
                c.v, "m/s", "speed_read",
                f"largest free vibration of mode {mode} at {point} within ±{RESONANCE_WINDOW:.0%} of the resonance "
                f"speed f{mode}·Lf = {c.formula_v:.1f} m/s (Lf = {m.length} m, eq. 2.20 with k = 1); over all of "
                f"V = {m.speeds[0]:.0f} … {m.speeds[-1]:.0f} m/s it is largest at {c.v_global:.0f} m/s"))
        found[(tag, n)] = crits
    return out, found


def _map_figure(m: SpeedMaps, crits: list[CriticalSpeed], fig_dir: Path) -> Figure:
    hl = [(float(f), f"f{j + 1} = {f:.3f} Hz") for j, f in enumerate(m.f_hz) if f <= F_MAX]
    panels = []
    for p, what in (("p1", "horizontal displacement of p1 (left column centre)"),
                    ("p2", "vertical displacement of p2 (first top-beam centre)")):
        marks = [Mark(f"mode {c.mode}: V = {c.v:.0f} m/s", x=c.v, y=c.f_hz) for c in crits if c.point == p]
        panels.append(MapPanel(what, m.speeds, m.frequency, m.amp[p] * 1e3, "V [m/s]", "frequency [Hz]",
                               "free-vibration amplitude [mm]", hl, marks))
    what = "4-DOF cars" if m.train.tag == "4dof" else "10-DOF coaches"
    fig_no = ({1: "4.7", 2: "4.9", 3: "4.11"} if m.train.tag == "10dof" else {3: "4.3"}).get(m.bays, "—")
    path = map_panels(panels, fig_dir / f"4_map_{m.train.tag}_{m.bays}bay.png", ncols=2, gamma=0.5,
                      title=f"{m.bays}-bay frame, {N_CARS} {what}: velocity–frequency–amplitude, colour ∝ "
                            f"√amplitude (thesis Fig. {fig_no})")
    return Figure(path, f"{m.bays}-bay frame, {N_CARS} {what}: V × f × amplitude of the free vibration at p1 and p2 "
                        f"(thesis Fig. {fig_no})")


def _history_sweep(train: TrainCase, bays: int, crits: list[CriticalSpeed], settings: StudySettings
                   ) -> tuple[StudySweep, Figure, list[str]]:
    structure = viaduct_frame(bays)
    speeds = sorted({c.v for c in crits})
    sw = run_study_sweep(f"4_histories_{train.tag}_{bays}bay",
                         _data(train, bays, speeds, N_CARS_HISTORY, structure), settings)
    panels, findings = [], []
    f_hz = mode_frequencies_hz(structure)
    for v in speeds:
        row, arr = case_record(sw, speed=v)
        tl = row["t_leave_s"]
        modes = []
        for p, what in (("p1", "horizontal p1"), ("p2", "vertical p2")):
            u = arr[f"{p}.displacement"]
            spec = free_vibration_spectrum(arr["t"], u, tl)
            mode = match_mode(spec.dominant_frequency, f_hz).mode if spec.dominant_frequency > 0 else 0
            modes.append(mode)
            panels.append(Panel(f"V = {v:.0f} m/s, {what}: free vibration ≈ mode {mode} "
                                f"({spec.dominant_frequency:.3f} Hz)", "t / t_f", "displacement [mm]",
                                [Line(arr["t"] / tl, u * 1e3, "")], shade_from=1.0))
        excited = ", ".join(f"mode {c.mode}" for c in crits if c.v == v)
        findings.append(f"{bays}-bay, {N_CARS_HISTORY} {'cars' if train.tag == '4dof' else 'coaches'} at "
                        f"V = {v:.0f} m/s (critical for {excited}): free vibration at p1 ≈ mode {modes[0]}, "
                        f"at p2 ≈ mode {modes[1]}; peak |u| p1 {row['p1.displacement'] * 1e3:.2f} mm, "
                        f"p2 {row['p2.displacement'] * 1e3:.2f} mm")
    what = "4-DOF cars" if train.tag == "4dof" else "10-DOF coaches"
    fig_no = ({1: "4.8", 2: "4.10", 3: "4.12"} if train.tag == "10dof" else {3: "4.4"}).get(bays, "—")
    path = line_panels(panels, settings.figures / f"4_histories_{train.tag}_{bays}bay.png", ncols=2,
                       panel_size=(6.5, 2.6),
                       title=f"{bays}-bay frame, {N_CARS_HISTORY} {what} at our critical speeds (thesis Fig. {fig_no})")
    return sw, Figure(path, f"{bays}-bay frame, {N_CARS_HISTORY} {what}: displacement histories at p1 and p2 at the "
                            f"critical speeds (thesis Fig. {fig_no})"), findings


def _study(settings: StudySettings, result: ThesisStudyResult) -> None:
    """The §4 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grid (coaches on the 1-bay frame, V = 39 … 49 m/s every 2 m/s; smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    sweeps: list[StudySweep] = []
    maps: dict[tuple[str, int], SpeedMaps] = {}
    for train, n in grid.runs:
        m, sw = _map_sweep(train, n, grid, settings)
        maps[(train.tag, n)] = m
        sweeps.append(sw)
    comps, found = _comparisons(maps)
    result.comparisons.extend(comps)
    for (tag, n), m in maps.items():
        crits = list(found.get((tag, n)) or [critical_speed(m, 2, "p1")])
        # The vertical map at the same modes (the thesis's panels (b)), for the figure and the findings.
        vertical = [critical_speed(m, c.mode, "p2") for c in crits if c.point == "p1"]
        result.figures.append(_map_figure(m, crits + vertical, settings.figures))
        result.findings.append(
            f"{n}-bay, {'4-DOF cars' if tag == '4dof' else 'coaches'}, vertical map at p2: "
            + ", ".join(f"mode {c.mode} peaks at {c.v:.0f} m/s" for c in vertical if math.isfinite(c.v)) + ".")
    for (tag, n), crits in found.items():
        if settings.quick:
            crits = crits[1:2]  # one history: the mode-2 critical speed
        sw, fig, finds = _history_sweep(CAR if tag == "4dof" else COACH, n, crits, settings)
        sweeps.append(sw)
        result.figures.append(fig)
        result.findings.extend(finds)
    for (tag, n), crits in found.items():
        result.numbers[f"{tag}_{n}bay"] = [asdict(c) for c in crits]
        diffs = ", ".join(f"mode {c.mode}: {c.v:.0f} vs f·Lf = {c.formula_v:.1f}" for c in crits)
        result.findings.append(f"{n}-bay, {'4-DOF cars' if tag == '4dof' else 'coaches'}: critical speeds (ours) "
                               f"against the resonance formula V = f_n·Lf: {diffs} m/s.")
    trunc = {n: static_truncation(viaduct_frame(n), modes_for_time_step(viaduct_frame(n), DT), P2_X)
             for n in sorted({n for _, n in grid.runs})}
    result.assumptions.extend([
        "§4.1 frame: the 3-bay viaduct frame of Table 4.3 (30 m members, m = 1.2e4 kg/m): Table 4.1 equals "
        "Table 4.3's 3-bay column; 'modelled as in Section 2.4.2' is read as the 30 m / 5 m-element mesh of Table "
        "2.3 (Table 2.3's m = 2303 kg/m would raise every frequency 2.28×). Vehicle: Table 3.2's car (§3.2.2.1).",
        f"Frame damping: modal, ζ = {CAR.zeta} (Table 3.2, Yang et al. 1999) under the cars and ζ = {COACH.zeta} "
        "(Table 3.3, Lou et al. 2005) under the coaches, on every mode kept (§4 states none).",
        f"Speeds V = {grid.speeds[0]:.0f} … {grid.speeds[-1]:.0f} m/s in 1 m/s steps (the thesis: 1 … 100; the "
        "lowest peak it reads is at 11 m/s, and runs below 5 m/s cost as much as all those above 50); the maps of "
        "the 4-DOF cars on 1 and 2 bays, which the thesis does not show, in 2 m/s steps.",
        f"Spectra: Hann-windowed FFT of {FREE_VIBRATION:.0f} s of free vibration after the last axle leaves, "
        "zero-padded ×4; a mode's amplitude is the spectrum at its natural frequency.",
        f"Time step {DT} s. Exudyn back end (modal path): every mode up to 10 Hz: "
        + ", ".join(f"{n}-bay {modes_for_time_step(viaduct_frame(n), DT)} modes ({trunc[n]:.1%} of the static "
                    "deflection at p2)" for n in trunc) + "; the reference back end integrates the full FE model.",
        "Time histories (ten vehicles) at our critical speeds, not the thesis's.",
    ])
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())

