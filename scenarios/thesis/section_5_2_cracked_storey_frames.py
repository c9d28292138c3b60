"""Thesis §5.2: cracked 1–3-storey frames under five coaches (Figs 5.22–5.25).

``python -m scenarios.thesis.section_5_2_cracked_storey_frames [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 5.2``) runs, through the sweep engine, five 10-DOF coaches of Table 4.2
over one-bay frames of 1–3 storeys with 25 m members (Table 4.2's section, 5 m elements,
modal damping ζ = 0.02), one crack a/h = 0.4 at an element centre:

1. **Crack at the top-beam centre** (points 8, 23, 38): V = 35 … 75 m/s in 1 m/s steps:
   the DMF of the top-beam centre and the largest displacement of the third coach's body.
   DMF = largest |deflection| / largest static deflection there under the axle loads P1,
   P2 of eq. 5.2–5.3 as the train crosses (the static deflection of the cracked frame).
   The same row again with Rayleigh damping ζ = 0.02 at modes 1 and 2 (eq. 3.49), V =
   42 … 60 m/s: the thesis's multi-storey DMFs are those of this damping, not of the
   modal ζ = 0.02 on every mode its text states.
2. **Crack location × V × DMF** (Figs 5.22a, 5.24a, 5.25a) and the third coach's body
   displacement (Figs 5.23a, 5.24b, 5.25b): the crack at each element of the top beam, at
   the centres of the top storey's columns and of every lower beam, V = 20 … 90 m/s in
   10 m/s steps and in 1 m/s steps within ±3 m/s of the resonance.
3. **Histories** (Figs 5.22b, 5.23b): the top-beam centre and the coach bodies at the speeds
   of the largest DMF and of the largest body displacement.

A frame crossed by a train of coaches 23.5 m long resonates at V = f·23.5 m: the cracked
frames' first deck-bending modes (2.50, 2.19, 2.11 Hz) give 58.8, 51.5 and 49.7 m/s, where
the thesis finds its DMF maxima (58, 50, 48 m/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.fem.structure_library import SECTION_5_2_CRACK_POINTS, VIADUCT_MEMBER_STATED, cracked_storey_frame
from fe_frame.post.passage_measures import bogie_coach_axle_loads
from fe_frame.vehicles.library import vehicle_by_name
from scenarios.plotting.thesis_figures import Line, MapPanel, Mark, Panel, line_panels, map_panels
from scenarios.sweep.post import match_mode
from scenarios.thesis.compare import THESIS_RESPONSES, Comparison, Figure, SweepTiming, ThesisStudyResult, compare
from scenarios.thesis.curve_readings import plateau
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

KEY = "5.2"
TITLE = "§5.2 Cracked 1–3-storey frames under five coaches (Figs 5.22–5.25)"

#: §5.2: coaches in the train, the third one's body is followed.
N_COACHES, FOLLOWED = 5, 3
#: §5.2: modal damping ratio of every mode.
ZETA = 0.02
#: Modes damped (every mode a back end keeps here).
DAMPED_MODES = 60
#: Time step [s]: 40 steps per period of the resonating deck mode (2.5 Hz), 20 of the bogie
#: modes (≈ 5 Hz); the modal path keeps every mode up to 10 Hz.
DT = 0.01
#: Free vibration after the last axle [s] (the largest deflection can follow the train).
FREE_VIBRATION = 1.0
#: The top-beam centre [m].
MID_X = VIADUCT_MEMBER_STATED / 2.0
#: Body DOF of the followed coach.
BODY = f"car{FOLLOWED}.body.y"


@dataclass(frozen=True)
class Grid:
    """Speeds [m/s] of the study.

    Attributes
    ----------
    storeys : tuple of int
    fine : tuple of float
        Centre-crack rows (1 m/s).
    rayleigh : tuple of float
        Centre-crack rows with Rayleigh damping (the thesis's eq. 3.49 reading), 1 m/s.
    coarse : tuple of float
        Crack-location maps, to which a 1 m/s window of ±`MAP_WINDOW` m/s around the resonance is added.
    """

    storeys: tuple[int, ...]
    fine: tuple[float, ...]
    rayleigh: tuple[float, ...]
    coarse: tuple[float, ...]


FULL = Grid(storeys=(1, 2, 3), fine=tuple(float(v) for v in range(35, 76)),
            rayleigh=tuple(float(v) for v in range(42, 61)), coarse=tuple(float(v) for v in range(20, 91, 10)))
QUICK = Grid(storeys=(1,), fine=tuple(float(v) for v in range(52, 65, 2)), rayleigh=(58.0,), coarse=())

#: Half-width of the 1 m/s window of the crack-location maps around the deck-mode resonance [m/s].
MAP_WINDOW = 3


def surface_points(storeys: int) -> tuple[int, ...]:
    """Crack locations of the maps (thesis numbering, 15 points per storey).

    Every element of the top beam, the centres of the top storey's columns and of every lower beam.
    """
    top = 15 * (storeys - 1)
    lower_beams = tuple(15 * s + 8 for s in range(storeys - 1))
    return lower_beams + (top + 3,) + tuple(range(top + 6, top + 11)) + (top + 13,)


def _data(storeys: int, speeds: list[float], *, crack_points: list[int] | None, histories: list[str],
          rayleigh: bool = False) -> dict:
    structure = cracked_storey_frame(storeys, crack_point=SECTION_5_2_CRACK_POINTS[storeys])
    sweep: dict = {"speed": speeds}
    if crack_points is not None:
        sweep["crack_point"] = crack_points
    options: dict = {"dmf_points": ["mid"], "static": "crossing", "fft_point": "mid", "spectrum_bins": 2}
    if histories:
        options["histories"] = histories
    sweep["options"] = options
    return {
        "structure": {"name": f"section_5_2_cracked_storey_frame_{storeys}_storey"},
        "train": {"vehicle": "lou2005_coach", "count": N_COACHES},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION,
                "n_modes": modes_for_time_step(structure, DT)},
        "damping": ({"type": "rayleigh", "zeta": ZETA, "modes": [1, 2]} if rayleigh else
                    {"type": "modal", "zeta": ZETA, "n_modes": min(DAMPED_MODES, mode_frequencies_hz(structure).size)}),
        "outputs": [{"name": "mid", "deck_x": MID_X}],
        "sweep": sweep,
    }


@dataclass(frozen=True)
class CentreRow:
    """The centre-crack row of one frame: DMF and coach-3 body displacement over V.

    Attributes
    ----------
    storeys : int
    f_hz : ndarray
        Frequencies of the frame cracked at the top-beam centre [Hz].
    speeds, dmf, body : ndarray, shape (n,)
        [m/s], [-], largest |y| of the third coach's body [m].
    static : float
        Largest static deflection of the top-beam centre under the train [m] (signed).
    deck_mode : int
        Mode dominating the free vibration at the largest DMF.
    rayleigh : tuple of ndarray or None
        (speeds, dmf, body) of the same row with Rayleigh damping ζ = 0.02 at modes 1 and 2.
    """

    storeys: int
    f_hz: np.ndarray
    speeds: np.ndarray
    dmf: np.ndarray
    body: np.ndarray
    static: float
    deck_mode: int
    rayleigh: tuple | None


def _row_arrays(sw: StudySweep) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ds = sw.table
    return (np.asarray(ds["speed"].values, dtype=float), np.asarray(ds["mid.dmf"].values, dtype=float),
            np.asarray(ds[f"{BODY}.displacement"].values, dtype=float))


def _centre_row(n: int, grid: Grid, settings: StudySettings) -> tuple[CentreRow, list[StudySweep]]:
    sw = run_study_sweep(f"5_2_centre_crack_{n}storey", _data(n, list(grid.fine), crack_points=None, histories=[]),
                         settings)
    sweeps = [sw]
    sp, dmf, body = _row_arrays(sw)
    f = mode_frequencies_hz(cracked_storey_frame(n, crack_point=SECTION_5_2_CRACK_POINTS[n]))
    k = int(np.nanargmax(dmf))
    row, _ = case_record(sw, speed=float(sp[k]))
    mode = int(row.get("fft.mode", 0) or 0)
    rayleigh = None
    if grid.rayleigh:
        swr = run_study_sweep(f"5_2_centre_crack_rayleigh_{n}storey",
                              _data(n, list(grid.rayleigh), crack_points=None, histories=[], rayleigh=True), settings)
        sweeps.append(swr)
        rayleigh = _row_arrays(swr)
    static = float(np.asarray(sw.table["mid.static_m"].values, dtype=float)[0])
    return CentreRow(n, f, sp, dmf, body, static, mode, rayleigh), sweeps


def _surface(n: int, grid: Grid, settings: StudySettings, row: CentreRow
             ) -> tuple[StudySweep, np.ndarray, np.ndarray, dict]:
    pts = list(surface_points(n))
    v_res = float(row.speeds[int(np.nanargmax(row.dmf))])
    speeds = sorted(set(grid.coarse) | {float(v) for v in range(int(v_res) - MAP_WINDOW, int(v_res) + MAP_WINDOW + 1)})
    sw = run_study_sweep(f"5_2_surface_{n}storey", _data(n, speeds, crack_points=pts, histories=[]), settings)
    ds = sw.table
    z = {"dmf": np.asarray(ds["mid.dmf"].transpose("crack_point", "speed").values, dtype=float),
         "body": np.asarray(ds[f"{BODY}.displacement"].transpose("crack_point", "speed").values, dtype=float)}
    return sw, np.asarray(ds["speed"].values, dtype=float), np.asarray(pts), z


def _comparisons(rows: dict[int, CentreRow], surfaces: dict[int, tuple]) -> list[Comparison]:
    k0 = "section_5_2_dmf_maxima"
    out = []
    coach = vehicle_by_name("lou2005_coach")
    p1, p2 = bogie_coach_axle_loads(coach)
    for n, r in sorted(rows.items()):
        cp = SECTION_5_2_CRACK_POINTS[n]
        k = int(np.nanargmax(r.dmf))
        kb = int(np.nanargmax(r.body))
        fm = float(r.f_hz[r.deck_mode - 1]) if r.deck_mode else math.nan
        length = coach.layout().length
        resonance = f"; resonance f{r.deck_mode}·Lf = {fm:.3f} Hz × {length} m = {fm * length:.1f} m/s" \
            if r.deck_mode else ""
        ray_dmf = ray_body = ""
        if r.rayleigh is not None:
            rs, rd, rb = r.rayleigh
            kr, krb = int(np.nanargmax(rd)), int(np.nanargmax(rb))
            ray_dmf = (f"; with Rayleigh damping ζ = {ZETA} at modes 1 and 2 (the thesis's eq. 3.49) instead of ζ on "
                       f"every mode: DMF {rd[kr]:.3f} at {rs[kr]:.0f} m/s")
            ray_body = (f"; with Rayleigh damping at modes 1 and 2: {rb[krb] * 1e3:.2f} mm at {rs[krb]:.0f} m/s")
        out.append(compare(f"{k0}/{n}_storey/dmf_max", f"{n}-storey, crack at {cp}: largest DMF", r.dmf[k], "-",
                           "value",
                           f"modal damping ζ = {ZETA} on every mode (as §5.2 states); static reference "
                           f"{abs(r.static) * 1e3:.3f} mm: the largest static deflection of the cracked frame's "
                           f"top-beam centre under the five coaches' axle loads P1 = P2 = {p1 / 1e3:.2f} kN "
                           f"(eq. 5.2–5.3) as they cross{ray_dmf}"))
        out.append(compare(f"{k0}/{n}_storey/V_m_s", f"{n}-storey, crack at {cp}: V of the largest DMF",
                           r.speeds[k], "m/s", "speed_read",
                           f"free vibration at the largest DMF dominated by mode {r.deck_mode}{resonance}"))
        ours_cp = math.nan
        note = "crack locations of our maps: " + ", ".join(str(p) for p in surface_points(n))
        if n in surfaces:
            _, sp, pts, z = surfaces[n]
            kk = np.unravel_index(int(np.nanargmax(z["dmf"])), z["dmf"].shape)
            ours_cp = float(pts[kk[0]])
            note = (f"largest DMF of our crack-location map ({z['dmf'][kk]:.3f} at {sp[kk[1]]:.0f} m/s; 1 m/s steps "
                    f"within ±{MAP_WINDOW} m/s of the resonance, 10 m/s elsewhere); " + note)
        out.append(compare(f"{k0}/{n}_storey/crack_point", f"{n}-storey: crack point of the largest DMF", ours_cp,
                           "", "exact", note))
        lo, hi = plateau(r.speeds, r.body)
        at_res = float(np.interp(r.speeds[k], r.speeds, r.body))
        out.append(compare(f"{k0}/{n}_storey/car3_body_max_disp_mm",
                           f"{n}-storey, crack at {cp}: largest coach-3 body displacement", r.body[kb] * 1e3, "mm",
                           "value",
                           f"largest |y| of the third coach's body from its static equilibrium (downward){ray_body}. "
                           f"The curve is flat: within 2 % of its top for V = {lo:.0f} … {hi:.0f} m/s; at the "
                           f"frame's resonance ({r.speeds[k]:.0f} m/s) it is {at_res * 1e3:.2f} mm. On the 1-storey "
                           "frame Wilson-θ (θ = 1.4, the thesis's integrator) instead of Newmark and half the time "
                           "step move it by < 0.5 %, the full-FE reference back end by < 1 %; the rest is not "
                           "explained — it may lie in the coach model, and the thesis gives no response of the coach "
                           "alone to compare with"))
        out.append(compare(f"{k0}/{n}_storey/car3_V_m_s", f"{n}-storey, crack at {cp}: V of the largest body "
                           "displacement", r.speeds[kb], "m/s", "speed_read",
                           "the body's own bounce (0.6 Hz) and pitch are excited where the coach-passing frequency "
                           "V/Lf meets the frame's deck mode, just below the frame's resonance"))
    return out


def _row_figure(rows: dict[int, CentreRow], fig_dir: Path) -> Figure:
    panels = []
    for n, r in sorted(rows.items()):
        th = THESIS_RESPONSES["section_5_2_dmf_maxima"][f"{n}_storey"]
        cp = SECTION_5_2_CRACK_POINTS[n]
        dmf_lines = [Line(r.speeds, r.dmf, "ours: modal ζ = 0.02, every mode", "-o")]
        body_lines = [Line(r.speeds, r.body * 1e3, "ours: modal ζ = 0.02, every mode", "-o")]
        if r.rayleigh is not None:
            rs, rd, rb = r.rayleigh
            dmf_lines.append(Line(rs, rd, "ours: Rayleigh ζ = 0.02 at modes 1, 2", "-s"))
            body_lines.append(Line(rs, rb * 1e3, "ours: Rayleigh ζ = 0.02 at modes 1, 2", "-s"))
        panels.append(Panel(f"{n}-storey, crack at {cp}: DMF of the top-beam centre", "V [m/s]", "DMF [-]",
                            dmf_lines, [Mark("thesis maximum", x=float(th["V_m_s"]), y=float(th["dmf_max"]))]))
        panels.append(Panel(f"{n}-storey, crack at {cp}: coach {FOLLOWED} body", "V [m/s]", "max |y| [mm]",
                            body_lines,
                            [Mark("thesis maximum", x=float(th["car3_V_m_s"]), y=float(th["car3_body_max_disp_mm"]))]))
    path = line_panels(panels, fig_dir / "5_2_centre_crack_rows.png", ncols=2, panel_size=(6.2, 3.2),
                       title="Crack at the top-beam centre: DMF and coach-3 body displacement over V (stars: thesis)")
    return Figure(path, "Crack at the top-beam centre: DMF and the third coach's body displacement over V, with the "
                        "thesis's maxima")


def _surface_figure(n: int, sp: np.ndarray, pts: np.ndarray, z: dict, fig_dir: Path) -> Figure:
    labels = [str(p) for p in pts]
    y = np.arange(len(pts), dtype=float)
    panels = [MapPanel("DMF of the top-beam centre", sp, y, z["dmf"], "V [m/s]", "crack location (index)", "DMF [-]"),
              MapPanel(f"largest |y| of coach {FOLLOWED}'s body", sp, y, z["body"] * 1e3, "V [m/s]",
                       "crack location (index)", "max |y| [mm]")]
    figs = {1: "5.22a, 5.23a", 2: "5.24", 3: "5.25"}[n]
    path = map_panels(panels, fig_dir / f"5_2_surface_{n}storey.png", ncols=2, panel_size=(6.8, 4.4),
                      title=f"{n}-storey frame, five coaches: V × crack location (points {', '.join(labels)}) "
                            f"(thesis Figs {figs})")
    return Figure(path, f"{n}-storey frame: V × crack location × DMF and × coach-3 body displacement; crack "
                        f"locations, bottom to top: points {', '.join(labels)} (thesis Figs {figs})")


def _histories(r: CentreRow, settings: StudySettings) -> tuple[StudySweep, Figure, str]:
    k, kb = int(np.nanargmax(r.dmf)), int(np.nanargmax(r.body))
    speeds = sorted({float(r.speeds[k]), float(r.speeds[kb])})
    hist = ["mid.displacement"] + [f"car{c}.body.y.displacement" for c in range(1, N_COACHES + 1)]
    sw = run_study_sweep(f"5_2_histories_{r.storeys}storey",
                         _data(r.storeys, speeds, crack_points=None, histories=hist), settings)
    panels = []
    for v in speeds:
        row, arr = case_record(sw, speed=v)
        tl = row["t_leave_s"]
        what = "largest DMF" if v == r.speeds[k] else "largest coach-3 body displacement"
        panels.append(Panel(f"V = {v:.0f} m/s ({what}): top-beam centre", "t / t_f", "deflection [mm]",
                            [Line(arr["t"] / tl, arr["mid.displacement"] * 1e3, "")], shade_from=1.0))
        panels.append(Panel(f"V = {v:.0f} m/s: coach bodies", "t / t_f", "body displacement y [mm]",
                            [Line(arr["t"] / tl, arr[f"car{c}.body.y.displacement"] * 1e3, f"coach {c}")
                             for c in range(1, N_COACHES + 1)], shade_from=1.0))
    path = line_panels(panels, settings.figures / f"5_2_histories_{r.storeys}storey.png", ncols=2,
                       panel_size=(6.5, 3.0), title=f"{r.storeys}-storey frame, crack at "
                       f"{SECTION_5_2_CRACK_POINTS[r.storeys]}: histories (thesis Figs 5.22b, 5.23b)")
    row, arr = case_record(sw, speed=float(r.speeds[k]))
    m = match_mode(row["fft.frequency_hz"], r.f_hz) if row.get("fft.frequency_hz", 0) > 0 else None
    finding = (f"{r.storeys}-storey: at the largest DMF (V = {r.speeds[k]:.0f} m/s) the top-beam centre resonates in "
               f"mode {m.mode if m else '?'} ({m.frequency_hz if m else math.nan:.3f} Hz); the coach bodies "
               f"move at most {max(row[f'car{c}.body.y.displacement'] for c in range(1, N_COACHES + 1)) * 1e3:.2f} "
               "mm there (thesis: resonance of the frame, none of the bodies)")
    return sw, Figure(path, f"{r.storeys}-storey frame: top-beam centre and coach bodies at the speeds of the largest "
                            "DMF and of the largest body displacement (thesis Figs 5.22b, 5.23b)"), finding


def _study(settings: StudySettings, result: ThesisStudyResult) -> None:
    """The §5.2 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grid (1 storey, V = 52 … 64 m/s every 2 m/s, no crack-location map; smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    sweeps: list[StudySweep] = []
    rows: dict[int, CentreRow] = {}
    surfaces: dict[int, tuple] = {}
    for n in grid.storeys:
        rows[n], sws = _centre_row(n, grid, settings)
        sweeps += sws
        if grid.coarse:
            surfaces[n] = _surface(n, grid, settings, rows[n])
            sweeps.append(surfaces[n][0])
            result.figures.append(_surface_figure(n, *surfaces[n][1:], settings.figures))
    result.comparisons.extend(_comparisons(rows, surfaces))
    result.figures.insert(0, _row_figure(rows, settings.figures))
    for n, r in sorted(rows.items()):
        sw, fig, finding = _histories(r, settings)
        sweeps.append(sw)
        result.figures.append(fig)
        result.findings.append(finding)
        result.numbers[f"{n}_storey"] = {"f_hz": [float(v) for v in r.f_hz[:6]], "static_m": r.static,
                                         "dmf_max": float(np.nanmax(r.dmf)),
                                         "V_dmf_max": float(r.speeds[int(np.nanargmax(r.dmf))]),
                                         "body_max_m": float(np.nanmax(r.body)),
                                         "V_body_max": float(r.speeds[int(np.nanargmax(r.body))])}
    for n, r in sorted(rows.items()):
        if r.rayleigh is None or not r.deck_mode:
            continue
        w = 2 * np.pi * r.f_hz
        wd = w[r.deck_mode - 1]
        zeta_deck = ZETA * (w[0] * w[1] / wd + wd) / (w[0] + w[1])  # Rayleigh ζ(ω) fitted at ω1, ω2
        rd = r.rayleigh[1]
        th = THESIS_RESPONSES["section_5_2_dmf_maxima"][f"{n}_storey"]["dmf_max"]
        result.findings.append(
            f"{n}-storey: the resonating deck mode is mode {r.deck_mode} ({r.f_hz[r.deck_mode - 1]:.3f} Hz). Rayleigh "
            f"damping fitted to ζ = {ZETA} at modes 1 and 2 damps it with ζ = {zeta_deck:.4f}; then the largest DMF "
            f"is {np.nanmax(rd):.3f} (thesis {th}), against {np.nanmax(r.dmf):.3f} with ζ = {ZETA} on every mode. "
            + ("Mode 2 is the deck mode here, so both dampings agree." if r.deck_mode == 2 else
               "The thesis's DMF is that of Rayleigh damping (its eq. 3.49), not of the modal damping its text "
               "states."))
    trunc = {n: static_truncation(cracked_storey_frame(n, crack_point=SECTION_5_2_CRACK_POINTS[n]),
                                  modes_for_time_step(cracked_storey_frame(n, crack_point=SECTION_5_2_CRACK_POINTS[n]),
                                                      DT), MID_X) for n in grid.storeys}
    result.assumptions.extend([
        "Frames: one bay, 25 m members (§5.2 numbers 15 elements of 5 m per storey), Table 4.2's section with "
        "A = 8.7 m² and b × h = 4.35 × 2.0 m (assumed: §5.2 cracks a section the thesis gives no depth for); crack "
        "a/h = 0.4, plane strain; modal damping ζ = 0.02 on every mode.",
        "DMF static reference: the largest static deflection of the top-beam centre of the cracked frame under the "
        "five coaches' axle loads (eq. 5.2–5.3, every axle) as they cross, found by influence line; the dynamic "
        "deflection includes the static part (the frame starts undeformed, the deck carries the wheel loads).",
        f"Speeds: {grid.fine[0]:.0f} … {grid.fine[-1]:.0f} m/s in 1 m/s steps with the crack at the top-beam centre "
        "(the thesis's maxima lie at 45 … 58 m/s); the crack-location maps at 20 … 90 m/s in 10 m/s steps and 1 m/s "
        f"steps within ±{MAP_WINDOW} m/s of the resonance, the crack at the points listed under each map (the "
        "thesis: every element).",
        "Damping as §5.2 states it: modal, ζ = 0.02 on every mode. The same rows are also run with Rayleigh damping "
        "ζ = 0.02 at modes 1 and 2 (eq. 3.49, the damping the thesis's code implements), which the thesis's "
        "multi-storey DMFs fit (see the notes).",
        f"Time step {DT} s. Exudyn back end (modal path): every mode up to 10 Hz: "
        + ", ".join(f"{n} storeys {modes_for_time_step(cracked_storey_frame(n), DT)} modes ({trunc[n]:.1%} of the "
                    "static deflection of the top-beam centre)" for n in grid.storeys)
        + "; the reference integrates the full FE model.",
    ])
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())
