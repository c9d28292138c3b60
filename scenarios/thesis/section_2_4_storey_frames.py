"""Thesis §2.4: multi-storey frames under moving forces; which mode resonates (Figs 2.26–2.34).

``python -m scenarios.thesis.section_2_4_storey_frames [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 2.4``) runs, through the sweep engine:

1. **Validation** (Fig. 2.26): four forces of F = 60822 N at Lf = 30 m, V = 2 m/s, over the
   2-storey Table 2.3 frame; deflection of both beam centres.
2. **V × Lf/L × DMF** (Figs 2.28–2.31): ten forces over the 1–4-storey frames (30 m
   members, m = 2303 kg/m), V = 1 … 100 m/s, Lf/L = 0.25 … 1 in steps of 1/12, of 1/24 in
   0.5 … 0.75 (the thesis's L = 0.5417 is 13/24), and 0.7. DMF at the top-beam centre against the largest
   static deflection there as the forces cross (§2.4.3.2). One single-force run per
   speed gives every spacing by superposition.
3. **P1–P3** (Figs 2.32–2.34): at each of the thesis's L values, the local DMF maximum
   over V nearest to the thesis's speed; the mode that dominates its free vibration
   (FFT of 6 s after the last force leaves) and the resonance speed f·Lf/k of that mode;
   then time and frequency responses at those points.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fe_frame.fem.structure_library import STOREY_FRAME_MEMBER, storey_frame
from fe_frame.post.passage_measures import free_vibration_spectrum
from scenarios.plotting.thesis_figures import Line, Mark, Panel, line_panels, surface_contour
from scenarios.sweep.post import local_extrema, match_mode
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

KEY = "2.4"
TITLE = "§2.4 Multi-storey frames under moving forces (Figs 2.26–2.34)"

#: Table 2.3: each moving force [N].
FORCE = 60822.0
#: Forces in the train: §2.4.3.2 does not say; ten as in §2.3.1.3 (the thesis's peak speeds fit
#: ten, see the module notes). Four (§2.4.3.1's validation run) are run on the thesis's rows too.
N_FORCES = 10
N_FORCES_ALT = 4
#: Time step [s]: 40 steps per period of the highest mode that resonates (mode 7 of the
#: 4-storey frame, 4.45 Hz); the modal path keeps every mode up to 20 Hz.
DT = 0.005
#: Free vibration after the last force [s]: a Hann-windowed FFT separates modes 0.33 Hz
#: apart (modes 5–7 of the 4-storey frame are 0.5 Hz apart).
FREE_VIBRATION = 6.0
#: Histories of the validation run (Fig. 2.26).
VALIDATION_SPEED, VALIDATION_SPACING = 2.0, 30.0
#: Spectrum kept per case: bins on 0 … f_max [Hz].
SPECTRUM_BINS, SPECTRUM_F_MAX = 2, 8.0
#: Reading the thesis's peak points: DMF local maxima within this distance of the thesis's speed [m/s].
PEAK_SEARCH_M_S = 15.0


@dataclass(frozen=True)
class Grid:
    """Storeys, speeds [m/s] and spacing ratios Lf/L [-] of the study."""

    storeys: tuple[int, ...]
    speeds: tuple[float, ...]
    ratios: tuple[float, ...]


def _ratios() -> tuple[float, ...]:
    # Steps of 1/12 over 0.25 … 1; 1/24 (the thesis's 0.5417 = 13/24) over 0.5 … 0.75, where its
    # peak points lie; and its L = 0.7.
    return tuple(sorted({round(k / 12.0, 6) for k in range(3, 13)} | {round(k / 24.0, 6) for k in range(12, 19)}
                        | {0.7}))


FULL = Grid(storeys=(1, 2, 3, 4), speeds=tuple(float(v) for v in range(1, 101)), ratios=_ratios())
QUICK = Grid(storeys=(1,), speeds=tuple(float(v) for v in range(50, 76, 5)), ratios=(0.5, 0.7))


def _top_x() -> float:
    return STOREY_FRAME_MEMBER / 2.0


def _spacing(ratio: float) -> float:
    return float(np.round(ratio * STOREY_FRAME_MEMBER, 6))


@dataclass(frozen=True)
class PeakPoint:
    """One of the thesis's peak points P1–P3 and ours.

    Attributes
    ----------
    name : str
        "P1", "P2", "P3".
    thesis_v, ratio : float
        The thesis's speed [m/s] and Lf/L [-].
    lf : float
        Our grid's spacing at that Lf/L [m].
    v : float
        Our local DMF maximum at that Lf/L nearest to the thesis's speed [m/s] (NaN if none).
    dmf : float
    mode : int
        Mode dominating the free vibration there (0 if not determined).
    mode_hz : float
    k : int
        Order of the resonance V = f·Lf/k nearest to ``v``.
    band : tuple of float
        Speeds [m/s] around ``v`` over which the DMF stays within 2 % of its peak value.
    """

    name: str
    thesis_v: float
    ratio: float
    lf: float
    v: float
    dmf: float
    mode: int
    mode_hz: float
    k: int
    band: tuple[float, float] = (math.nan, math.nan)


def peak_band(speeds: np.ndarray, y: np.ndarray, v: float, share: float = 0.02) -> tuple[float, float]:
    """Speeds (first, last) of the contiguous stretch around ``v`` where y ≥ (1 − share)·y(v); shapes (n,)."""
    k = int(np.argmin(np.abs(np.asarray(speeds) - v)))
    level = (1.0 - share) * y[k]
    lo = hi = k
    while lo > 0 and y[lo - 1] >= level:
        lo -= 1
    while hi < y.size - 1 and y[hi + 1] >= level:
        hi += 1
    return float(speeds[lo]), float(speeds[hi])


def _frame_sweep(storeys: int, speeds: list[float], ratios: list[float], settings: StudySettings, *,
                 forces: int = N_FORCES) -> StudySweep:
    structure = storey_frame(storeys)
    data = {
        "structure": {"name": f"table_2_3_storey_frame_{storeys}"},
        "train": {"loads": [FORCE] * forces, "spacing": STOREY_FRAME_MEMBER},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": [{"name": "top", "deck_x": _top_x()}],
        "sweep": {"speed": speeds, "spacing": [_spacing(r) for r in ratios],
                  "options": {"static": "crossing", "fft_point": "top", "spectrum_bins": SPECTRUM_BINS,
                              "spectrum_f_max": SPECTRUM_F_MAX, "n_frequencies": 8}},
    }
    tag = "" if forces == N_FORCES else f"_{forces}forces"
    return run_study_sweep(f"2_4_dmf_{storeys}storey{tag}", data, settings)


def peak_points(sw: StudySweep, storeys: int, f_hz: np.ndarray) -> list[PeakPoint]:
    """Our P1–P3 of the ``storeys``-storey frame (see the module notes)."""
    ds = sw.table
    speeds = np.asarray(ds["speed"].values, dtype=float)
    out = []
    thesis = THESIS_RESPONSES["section_2_4_storey_frames_peak_points_V_Lratio"][f"{storeys}_storey"]
    grid_lf = np.asarray(ds["spacing"].values, dtype=float)
    for i, (tv, ratio) in enumerate(thesis):
        # The thesis prints Lf/L to 4 digits (0.5417 = 13/24): the grid row within that rounding.
        j = int(np.argmin(np.abs(grid_lf - ratio * STOREY_FRAME_MEMBER)))
        if abs(grid_lf[j] / STOREY_FRAME_MEMBER - ratio) > 5e-5 + 1e-12:
            continue
        lf = float(grid_lf[j])
        y = np.asarray(ds["top.dmf"].sel(spacing=lf).values, dtype=float)
        peaks = [p for p in local_extrema(speeds, y, kind="max", count=len(speeds))
                 if abs(p[0] - tv) <= PEAK_SEARCH_M_S]
        if not peaks:
            out.append(PeakPoint(f"P{i + 1}", float(tv), float(ratio), lf, math.nan, math.nan, 0, math.nan, 0))
            continue
        v, d = min(peaks, key=lambda p: abs(p[0] - tv))
        row, _ = case_record(sw, speed=v, spacing=lf)
        mode = int(row.get("fft.mode", 0) or 0)
        fm = float(f_hz[mode - 1]) if mode else math.nan
        k = max(1, int(round(fm * lf / v))) if mode else 0
        out.append(PeakPoint(f"P{i + 1}", float(tv), float(ratio), lf, float(v), float(d), mode, fm, k,
                             peak_band(speeds, y, v)))
    return out


def _comparisons(points: dict[int, list[PeakPoint]], alt: dict[int, list[PeakPoint]]) -> list[Comparison]:
    k0 = "section_2_4_storey_frames_peak_points_V_Lratio"
    out = []
    thesis_modes = {1: (2, 2, 2), 2: (3, 4, 3), 3: (4, 5, 4), 4: (5, 6, 7)}  # §2.4.4 text, P1–P3
    for n, pts in sorted(points.items()):
        for p in pts:
            idx = int(p.name[1]) - 1
            out.append(Comparison(f"{k0}/{n}_storey/{idx}/1", f"{n}-storey {p.name}: Lf/L", p.ratio, p.ratio, "-",
                                  "input", "the thesis's choice; we read our DMF maximum at it"))
            if p.mode:
                formula = p.mode_hz * p.lf / p.k
                inside = p.band[0] <= p.thesis_v <= p.band[1]
                how = (f"DMF {p.dmf:.3f}, within 2 % of it for V = {p.band[0]:.0f} … {p.band[1]:.0f} m/s "
                       f"({'the thesis speed lies inside' if inside else 'the thesis speed lies outside'}); free "
                       f"vibration dominated by mode {p.mode} ({p.mode_hz:.4f} Hz), resonance f·Lf/k = "
                       f"{formula:.1f} m/s with k = {p.k}; the thesis's text gives mode {thesis_modes[n][idx]} at "
                       "this point")
                q = next((a for a in alt.get(n, []) if a.name == p.name), None)
                if q is not None:
                    how += (f"; with {N_FORCES_ALT} forces (the number §2.4.3.1's validation uses; §2.4.3.2 gives "
                            f"none) the peak is at {q.v:.0f} m/s" if math.isfinite(q.v) else
                            f"; with {N_FORCES_ALT} forces there is no peak within ±{PEAK_SEARCH_M_S:.0f} m/s")
                    how += (" — fewer forces give broader peaks riding on the DMF trend over V, whose tops drift "
                            "from f·Lf/k")
            else:
                how = "no DMF maximum within ±15 m/s of the thesis's speed on our grid"
            out.append(compare(f"{k0}/{n}_storey/{idx}/0", f"{n}-storey {p.name} (Lf/L = {p.ratio}): speed", p.v,
                               "m/s", "speed_read", how))
            if idx == 0:
                out.append(compare(f"{k0}/dominant_mode_at_P1/{n}_storey", f"{n}-storey P1: dominant mode",
                                   float(p.mode) if p.mode else math.nan, "", "exact",
                                   f"mode nearest to the free vibration's FFT peak; f = {p.mode_hz:.4f} Hz"))
    return out


def _validation(settings: StudySettings) -> tuple[StudySweep, Figure]:
    structure = storey_frame(2)
    data = {
        "structure": {"name": "table_2_3_storey_frame_2"},
        "train": {"loads": [FORCE] * 4, "spacing": VALIDATION_SPACING},
        "run": {"speed": VALIDATION_SPEED, "dt": DT, "free_vibration": 0.0, "n_modes": modes_for_time_step(structure,
                                                                                                          DT)},
        # The beam centres of storey 1 (member 1) and storey 2 (member 4), thesis points 1 and 2.
        "outputs": [{"name": "point1", "member": 1, "xi": 0.5}, {"name": "point2", "member": 4, "xi": 0.5}],
        "sweep": {"speed": [VALIDATION_SPEED],
                  "options": {"static": "crossing", "spectrum_bins": SPECTRUM_BINS,
                              "histories": ["point1.displacement", "point2.displacement"]}},
    }
    sw = run_study_sweep("2_4_validation_2storey", data, settings)
    _, arr = case_record(sw, speed=VALIDATION_SPEED)
    lines = [Line(arr["t"], arr[f"point{j}.displacement"] * 1e3, f"point {j} (beam centre, storey {j})")
             for j in (1, 2)]
    path = line_panels([Panel("2-storey frame: four 60822 N forces, Lf = 30 m, V = 2 m/s", "time t [s]",
                              "vertical deflection [mm]", lines)], settings.figures / "2_4_validation.png",
                       panel_size=(10.0, 3.8), title="Four peaks Lf/V = 15 s apart (thesis Fig. 2.26)")
    return sw, Figure(path, "Deflection of the beam centres of the 2-storey frame, V = 2 m/s (thesis Fig. 2.26)")


def _surface(sw: StudySweep, n: int, pts: list[PeakPoint], f_hz: np.ndarray, fig_dir: Path) -> Figure:
    ds = sw.table
    speeds = np.asarray(ds["speed"].values, dtype=float)
    ratios = np.asarray(ds["spacing"].values, dtype=float) / STOREY_FRAME_MEMBER
    z = np.asarray(ds["top.dmf"].transpose("spacing", "speed").values, dtype=float)
    lines = []
    styles = {0: "-", 1: "--", 2: "-."}
    for i, p in enumerate(pts):
        if p.mode:
            r = np.array([ratios.min(), ratios.max()])
            v = p.mode_hz * r * STOREY_FRAME_MEMBER / p.k
            lines.append(Line(v, r, f"{p.name}: V = f{p.mode}·Lf/{p.k}", styles[i % 3], 1.0))
    marks = [Mark("thesis P1–P3", x=p.thesis_v, y=p.ratio) for p in pts]
    marks += [Mark("ours P1–P3", x=p.v, y=p.ratio) for p in pts if math.isfinite(p.v)]
    path = surface_contour(speeds, ratios, z, fig_dir / f"2_4_surface_{n}storey.png", xlabel="V [m/s]",
                           ylabel="L = Lf/L [-]", zlabel="DMF at the top-beam centre [-]",
                           title=f"{n}-storey frame: V–L–DMF, {N_FORCES} forces of 60822 N", lines=lines, marks=marks)
    fig_no = {1: "2.28", 2: "2.29", 3: "2.30", 4: "2.31"}[n]
    return Figure(path, f"{n}-storey frame: V × Lf/L × DMF and its 2-D projection with the resonance lines "
                        f"of P1–P3 (thesis Fig. {fig_no})")


def _point_histories(points: dict[int, list[PeakPoint]], f_hz: dict[int, np.ndarray],
                     settings: StudySettings) -> tuple[list[StudySweep], list[Figure], list[str]]:
    sweeps, figs, findings = [], [], []
    runs: dict[tuple[int, str], tuple] = {}
    for n, pts in sorted(points.items()):
        ok = [p for p in pts if math.isfinite(p.v)]
        if not ok:
            continue
        structure = storey_frame(n)
        data = {
            "structure": {"name": f"table_2_3_storey_frame_{n}"},
            "train": {"loads": [FORCE] * N_FORCES, "spacing": STOREY_FRAME_MEMBER},
            "run": {"speed": ok[0].v, "dt": DT, "free_vibration": FREE_VIBRATION,
                    "n_modes": modes_for_time_step(structure, DT)},
            "outputs": [{"name": "top", "deck_x": _top_x()}],
            "sweep": {"speed": sorted({p.v for p in ok}), "spacing": sorted({p.lf for p in ok}),
                      "options": {"static": "crossing", "fft_point": "top", "spectrum_bins": SPECTRUM_BINS,
                                  "spectrum_f_max": SPECTRUM_F_MAX, "histories": ["top.displacement"]}},
        }
        sw = run_study_sweep(f"2_4_points_{n}storey", data, settings)
        sweeps.append(sw)
        for p in ok:
            row, arr = case_record(sw, speed=p.v, spacing=p.lf)
            runs[(n, p.name)] = (arr["t"], arr["top.displacement"], row["t_leave_s"], p)
    fig_no = {"P1": "2.32", "P2": "2.33", "P3": "2.34"}
    for name in ("P1", "P2", "P3"):
        t_lines, f_lines = [], []
        for (n, pn), (t, u, tl, p) in sorted(runs.items()):
            if pn != name:
                continue
            spec = free_vibration_spectrum(t, u, tl)
            m = match_mode(spec.dominant_frequency, f_hz[n])
            t_lines.append(Line(t / tl, u * 1e3, f"{n}-storey: V = {p.v:.0f} m/s, L = {p.ratio}"))
            keep = spec.frequency <= SPECTRUM_F_MAX
            f_lines.append(Line(spec.frequency[keep], spec.amplitude[keep] * 1e3,
                                f"{n}-storey: peak {spec.dominant_frequency:.3f} Hz ≈ mode {m.mode}"))
        if not t_lines:
            continue
        path = line_panels(
            [Panel(f"{name}: top-beam centre", "t / t_f  (t_f: last force leaves)", "deflection [mm]", t_lines,
                   shade_from=1.0),
             Panel(f"{name}: spectrum of the free vibration (t > t_f)", "frequency [Hz]", "amplitude [mm]", f_lines)],
            settings.figures / f"2_4_{name}.png", ncols=2, panel_size=(7.5, 4.2),
            title=f"Time and frequency responses at {name} (thesis Fig. {fig_no[name]})")
        figs.append(Figure(path, f"Forced and free response at {name} and its spectrum (thesis Fig. {fig_no[name]})"))
    for n, pts in sorted(points.items()):
        desc = ", ".join(f"{p.name}: mode {p.mode} ({p.mode_hz:.3f} Hz, k = {p.k})" for p in pts if p.mode)
        findings.append(f"{n}-storey frame: {desc}. The resonating modes are those with vertical motion of the top "
                        "beam; the column modes below them (1 … N) do not resonate under vertical forces.")
    return sweeps, figs, findings


def _study(settings: StudySettings, result: ThesisStudyResult) -> None:
    """The §2.4 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grids (1 storey, Lf/L = 0.5 and 0.7, V = 50 … 75 m/s every 5 m/s, no validation run;
    smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    sweeps: list[StudySweep] = []
    if not settings.quick:
        sw, fig = _validation(settings)
        sweeps.append(sw)
        result.figures.append(fig)
    points: dict[int, list[PeakPoint]] = {}
    f_hz: dict[int, np.ndarray] = {}
    alt: dict[int, list[PeakPoint]] = {}
    for n in grid.storeys:
        f_hz[n] = mode_frequencies_hz(storey_frame(n))
        sw = _frame_sweep(n, list(grid.speeds), list(grid.ratios), settings)
        sweeps.append(sw)
        points[n] = peak_points(sw, n, f_hz[n])
        result.figures.append(_surface(sw, n, points[n], f_hz[n], settings.figures))
        if not settings.quick:
            rows = sorted({r for _, r in THESIS_RESPONSES["section_2_4_storey_frames_peak_points_V_Lratio"]
                           [f"{n}_storey"]})
            rows = [float(min(grid.ratios, key=lambda g, r=r: abs(g - r))) for r in rows]
            sw4 = _frame_sweep(n, list(grid.speeds), rows, settings, forces=N_FORCES_ALT)
            sweeps.append(sw4)
            alt[n] = peak_points(sw4, n, f_hz[n])
    result.comparisons.extend(_comparisons(points, alt))
    sws, figs, finds = _point_histories(points, f_hz, settings)
    sweeps += sws
    result.figures.extend(figs)
    result.findings.extend(finds)
    result.numbers.update({f"{n}_storey": {"f_hz": [float(v) for v in f_hz[n][:8]],
                                           "points": [asdict(p) for p in pts]} for n, pts in points.items()})
    truncation = {n: static_truncation(storey_frame(n), modes_for_time_step(storey_frame(n), DT), _top_x())
                  for n in grid.storeys}
    result.assumptions.extend([
        f"{N_FORCES} forces of {FORCE:.0f} N (Table 2.3), as in §2.3.1.3: §2.4.3.2 does not give the number; "
        f"§2.4.3.1's validation uses four. Both are run at the thesis's Lf/L rows; with {N_FORCES_ALT} the peaks are "
        "broad and two of the twelve points move by 4 and 8 m/s from the thesis's, with ten all lie within 3 m/s "
        "(notes). The thesis most likely used ten.",
        "DMF = largest |deflection| of the top-beam centre (forced and 6 s of free vibration) over the largest "
        "static deflection there as the forces cross (thesis: 'one of the forces applied at the centre').",
        f"Time step {DT} s; no structural damping (Table 2.3, from Yang et al. 1997, gives none).",
        "The thesis's peak points are read on our surface as the local DMF maximum over V at the thesis's Lf/L "
        f"nearest to its speed (within ±{PEAK_SEARCH_M_S:.0f} m/s); Lf/L on steps of 1/12, 1/24 in 0.5 … 0.75, "
        "and 0.7.",
        "Exudyn back end (modal path): every mode up to 1/(10·dt) = 20 Hz is kept: "
        + ", ".join(f"{n} storeys {modes_for_time_step(storey_frame(n), DT)} modes "
                    f"({truncation[n]:.1%} of the static top-beam deflection)" for n in grid.storeys)
        + "; the reference back end integrates the full FE model.",
    ])
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())
