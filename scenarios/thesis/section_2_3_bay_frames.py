"""Thesis §2.3: multi-bay steel frames under a moving force and a series of ten (Figs 2.8–2.22).

``python -m scenarios.thesis.section_2_3_bay_frames [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 2.3``) runs, through the sweep engine:

1. **Impact factor** (Fig. 2.8): one 50 N force over the Table 2.1 frames of 1–3 bays with
   top beams L1 = 1, 1.5, 2 m; I = (Rd − Rs)/Rs at every top-beam centre over the speed
   parameter Sv = πV/(ω₂L1) = 0.01 … 1 (eq. 2.17). Rs is the static deflection under the
   force at that point (§2.3.1.1). Rd is taken three ways: while the force is on the
   point's own beam (the reading the thesis's statements fit, see the study's findings),
   while it is anywhere on the frame, and over the whole run with 0.08 s of free vibration.
2. **Top-beam length** (Fig. 2.9): the force at 10 m/s over 1–4 bays, 0.125 m elements.
3. **Ten forces** (Figs 2.10–2.22): N = 10 forces of 50 N at spacing Lf over the 1–3-bay
   frames (L1 = 1 m), V = 1 … 100 m/s. DMF = Rd / Rs with Rs the deflection under 10·F at
   the point (§2.3.1.3). Every spacing of a speed comes from one single-force run by
   superposition. Lf = 0 and the thesis's resonance spacings run at 1 m/s steps (the
   resonance and cancellation speeds are read there); the map spacings (0, 0.2, … 2 m and
   0.02 m steps in 0.60 … 0.74 m) at V = 1, 3, … 99 m/s: Sv × Lf/L1 × DMF surfaces and
   contours, the mean DMF over speeds (eq. 2.19) and its minimum. Then time and frequency
   responses at the resonance and cancellation speeds.

The cancellation speeds of the thesis (Sv = 0.331, 0.494, 0.588 for 1, 2, 3 bays) are not
the simply supported beam's 1/(2i − 1) for more than one bay: mode 2 of an n-bay frame
bends the n top beams as a chain of alternating half-sines, and one force crossing the
whole chain (time T = nL1/V) leaves it at rest when ω₂T = (n + 2m)π, i.e. at
Sv_m = n/(n + 2m), m = 1, 2, … (1/3, 1/2, 3/5 for m = 1). `chain_cancellation_sv` gives it;
the measured speed is the minimum of the single-force free vibration of mode 2 near it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.post.postprocess import free_vibration_spectrum, mean_dmf
from fe_frame.structure.library import SMALL_FRAME_COLUMN, small_frame
from scenarios.plotting.thesis_figures import Line, Mark, Panel, line_panels, surface_contour
from scenarios.sweep.post import match_mode
from scenarios.thesis.compare import Comparison, Figure, StudyResult, SweepTiming, compare
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    case_record,
    mode_frequencies_hz,
    modes_for_time_step,
    run_study_sweep,
)
from scenarios.thesis.template import study_command, study_runner

KEY = "2.3"
TITLE = "§2.3 Multi-bay frames under moving forces (Figs 2.8–2.22)"

#: Table 2.1: each moving force [N].
FORCE = 50.0
#: §2.3.1.3: forces in the series.
N_FORCES = 10
#: Time step of the L1 = 1 m frames [s]: 113 steps per period of mode 2 (58.8 Hz); the modal
#: path keeps every mode up to 667 Hz (10 steps per period), ≥ 99.7 % of the static deflection.
DT = 1.5e-4
#: Steps per period of mode 2 in the impact-factor runs (L1 = 1.5, 2 m frames are slower:
#: their step grows with their period, and their runs cost the same number of steps).
STEPS_PER_PERIOD = 113
#: Free vibration after the force leaves, impact factor runs [s]: > one period of mode 1
#: (14.9 Hz) and ~5 of mode 2, where an undamped free vibration reaches its largest value.
FREE_VIBRATION_IF = 0.08
#: Free vibration of the series runs [s]: an FFT resolution of 10 Hz separates mode 2
#: (≈ 57 Hz) from modes 1 (≈ 14 Hz) and 4–5 (≈ 96 Hz) of every frame.
FREE_VIBRATION_SERIES = 0.1
#: Free vibration of the time-history runs [s] (finer spectra: 3.3 Hz resolution).
FREE_VIBRATION_HISTORIES = 0.3
#: Element size of §2.3.1.2 [m].
FINE_ELEMENT = 0.125
#: |I| below this counts as the "small dynamic effect" of §2.3.1.1 (the thesis gives no level).
SMALL_EFFECT = 0.05
#: Resonance speed: largest DMF within this relative distance of f₂·Lf.
RESONANCE_WINDOW = 0.15
#: Cancellation speed: smallest mode-2 free vibration within this relative distance of Sv = n/(n + 2).
CANCELLATION_WINDOW = 0.25
#: Free-vibration spectra kept per case: bins on 0 … f_max [Hz].
SPECTRUM_BINS, SPECTRUM_F_MAX = 301, 150.0
#: Spectrum bins of sweeps that keep histories: a sweep keeping arrays with spectrum_bins = 0
#: trips `scenarios.sweep.table.collect` (it reads the arrays' names, not the arrays), so
#: these keep a token 2-bin spectrum.
HISTORY_SWEEP_BINS = 2
#: Point whose contour map the thesis reads its resonance and cancellation speeds from (per bay count).
READ_POINT = {1: 1, 2: 1, 3: 2}


@dataclass(frozen=True)
class Grid:
    """The study's grids.

    Attributes
    ----------
    sv : tuple of float
        Speed parameters of the impact-factor runs [-].
    if_frames : tuple of (int, float)
        (bays, L1 [m]) of the impact-factor frames.
    length_frames : tuple of (int, float)
        (bays, L1 [m]) of the Fig. 2.9 runs.
    series_bays : tuple of int
        Bay counts of the force-series study.
    speeds : tuple of float
        Speeds [m/s] of the series rows read at 1 m/s (Lf = 0 and the thesis's resonance spacings).
    map_speeds : tuple of float
        Speeds [m/s] of the map rows (surfaces and the mean DMF).
    spacings : tuple of float
        Spacings Lf [m] of the maps, common to every frame.
    """

    sv: tuple[float, ...]
    if_frames: tuple[tuple[int, float], ...]
    length_frames: tuple[tuple[int, float], ...]
    series_bays: tuple[int, ...]
    speeds: tuple[float, ...]
    map_speeds: tuple[float, ...]
    spacings: tuple[float, ...]


def _spacings() -> tuple[float, ...]:
    # The thesis's surface grid (Lf = 0, 0.2, …, 2 m) and, around the minimum of the mean
    # DMF, its 0.02 m step.
    coarse = np.round(np.arange(0.0, 2.0 + 1e-9, 0.2), 2)
    fine = np.round(np.arange(0.60, 0.74 + 1e-9, 0.02), 2)
    return tuple(float(v) for v in sorted(set(coarse) | set(fine)))


def _sv_grid() -> tuple[float, ...]:
    # 0.01 where a limit (small effect, Sv < 0.12) or a peak (0.40 … 0.90) is read, 0.02 elsewhere.
    parts = [np.arange(0.01, 0.12 + 1e-9, 0.01), np.arange(0.14, 0.38 + 1e-9, 0.02),
             np.arange(0.40, 0.90 + 1e-9, 0.01), np.arange(0.92, 1.0 + 1e-9, 0.02)]
    return tuple(float(v) for v in np.round(np.concatenate(parts), 2))


def impact_time_step(f2_hz: float) -> float:
    """Time step [s] of an impact-factor run: `STEPS_PER_PERIOD` steps per period of mode 2 (2 digits)."""
    return float(f"{1.0 / (STEPS_PER_PERIOD * f2_hz):.2g}")


FULL = Grid(
    sv=_sv_grid(),
    if_frames=tuple((n, L1) for L1 in (1.0, 1.5, 2.0) for n in (1, 2, 3)),
    length_frames=tuple((n, L1) for L1 in (1.0, 1.5, 2.0) for n in (1, 2, 3, 4)),
    series_bays=(1, 2, 3),
    speeds=tuple(float(v) for v in range(1, 101)),
    map_speeds=tuple(float(v) for v in range(1, 101, 2)),
    spacings=_spacings(),
)

QUICK = Grid(
    sv=(0.1, 0.3, 0.5, 0.6, 0.7, 0.8, 0.9),
    if_frames=((1, 1.0), (2, 1.0)),
    length_frames=((1, 1.0), (2, 1.0)),
    series_bays=(1,),
    speeds=tuple(float(v) for v in range(30, 91, 5)),
    map_speeds=tuple(float(v) for v in range(30, 91, 5)),
    spacings=(0.0, 0.6, 1.0),
)

#: The thesis's resonance spacings Lf [m] per bay count (thesis.json section_2_3_1_3_successive_forces).
THESIS_RESONANCE_LF = {1: (0.72, 1.0, 1.58), 2: (1.1, 1.34, 1.68), 3: (1.28, 1.44, 1.76)}


def chain_cancellation_sv(bays: int, m: int = 1) -> float:
    """Sv at which one force crossing ``bays`` top beams leaves mode 2 at rest: n/(n + 2m) (module notes)."""
    if bays < 1 or m < 1:
        raise ValueError(f"bays and m must be >= 1, got {bays!r} and {m!r}")
    return bays / (bays + 2.0 * m)


def window_peak(t: np.ndarray, u: np.ndarray, t0: float, t1: float) -> float:
    """max |u| over t0 ≤ t ≤ t1 [s]; ``t`` and ``u`` shape (n_t,)."""
    t = np.asarray(t)
    on = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    return float(np.max(np.abs(np.asarray(u)[on])))


def plateau(x: np.ndarray, y: np.ndarray, share: float = 0.02, *, kind: str = "max") -> tuple[float, float]:
    """(first, last) x of the contiguous stretch around the extremum of y that stays within ``share`` of it.

    ``kind`` "max": y ≥ (1 − share)·max y; "min": y ≤ (1 + share)·min y (y > 0). ``x``, ``y`` shape (n,), x ascending.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if kind == "max":
        k = int(np.nanargmax(y))
        inside = y >= (1.0 - share) * y[k]
    elif kind == "min":
        k = int(np.nanargmin(y))
        inside = y <= (1.0 + share) * y[k]
    else:
        raise ValueError(f"kind must be 'max' or 'min', got {kind!r}")
    lo = hi = k
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    while hi < y.size - 1 and inside[hi + 1]:
        hi += 1
    return float(x[lo]), float(x[hi])


def small_effect_limit(sv: np.ndarray, impact: np.ndarray, threshold: float = SMALL_EFFECT) -> float:
    """Largest Sv of the grid up to which |I| ≤ ``threshold`` everywhere (NaN: above it at the first point)."""
    sv = np.asarray(sv, dtype=float)
    bad = np.flatnonzero(np.abs(np.asarray(impact, dtype=float)) > threshold)
    if bad.size == 0:
        return float(sv[-1])
    return float(sv[bad[0] - 1]) if bad[0] > 0 else math.nan


def windowed_extremum(x: np.ndarray, y: np.ndarray, centre: float, window: float, *, kind: str) -> float:
    """x of the largest (``kind`` "max") or smallest ("min") y with |x − centre| ≤ window·centre; NaN if none."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    inside = (np.abs(x - centre) <= window * centre) & np.isfinite(y)
    if not np.any(inside):
        return math.nan
    idx = np.flatnonzero(inside)
    k = idx[np.argmax(y[idx])] if kind == "max" else idx[np.argmin(y[idx])]
    return float(x[k])


def _frame_name(bays: int, L1: float) -> str:
    return f"table_2_1_frame_{bays}_bay" if L1 == 1.0 else f"table_2_1_frame_{bays}_bay_L1_{L1}"


def _outputs(bays: int, L1: float) -> list[dict]:
    return [{"name": f"p{j}", "deck_x": (j - 0.5) * L1} for j in range(1, bays + 1)]


# --- 1. impact factor --------------------------------------------------------------------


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


def _impact_sweep(bays: int, L1: float, grid: Grid, settings: StudySettings) -> tuple[ImpactCurves, StudySweep]:
    structure = small_frame(bays, top_beam_length=L1)
    f2 = float(mode_frequencies_hz(structure)[1])
    speeds = [float(np.round(2.0 * sv * f2 * L1, 6)) for sv in grid.sv]  # V = Sv·ω₂·L1/π
    points = [f"p{j}" for j in range(1, bays + 1)]
    dt = impact_time_step(f2)
    data = {
        "structure": {"name": _frame_name(bays, L1)},
        "train": {"loads": [FORCE], "spacing": L1},
        "run": {"speed": speeds[0], "dt": dt, "free_vibration": FREE_VIBRATION_IF,
                "n_modes": modes_for_time_step(structure, dt)},
        "outputs": _outputs(bays, L1),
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


def _impact_comparisons(curves: dict[tuple[int, float], ImpactCurves]) -> tuple[list[Comparison], dict]:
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


def _impact_figure(curves: dict[tuple[int, float], ImpactCurves], path: Path) -> Path:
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


# --- 2. top-beam length ------------------------------------------------------------------


def _length_sweeps(grid: Grid, settings: StudySettings) -> tuple[dict, list[StudySweep]]:
    """Fig. 2.9 runs: {(bays, L1): (t, {point: u}, deck length)}."""
    out: dict = {}
    sweeps = []
    for n, L1 in grid.length_frames:
        structure = small_frame(n, top_beam_length=L1, element_size=FINE_ELEMENT)
        dt = DT  # V·dt = 1.5 mm ≪ the 0.125 m elements
        data = {
            "structure": {"kind": "frame", "bays": n, "bay_length": L1, "storeys": 1,
                          "storey_height": SMALL_FRAME_COLUMN, "element_size": FINE_ELEMENT,
                          "section": {"E": 200e9, "rho": 7800.0, "b": 0.02, "h": 0.02}},
            "train": {"loads": [FORCE], "spacing": L1},
            "run": {"speed": 10.0, "dt": dt, "free_vibration": 0.0, "n_modes": modes_for_time_step(structure, dt)},
            "outputs": _outputs(n, L1),
            "sweep": {"speed": [10.0],
                      "options": {"static": "lumped", "spectrum_bins": HISTORY_SWEEP_BINS,
                                  "histories": [f"p{j}.displacement" for j in range(1, n + 1)]}},
        }
        sw = run_study_sweep(f"2_3_beam_length_{n}bay_L1_{L1}", data, settings)
        _, arrays = case_record(sw, speed=10.0)
        out[(n, L1)] = (arrays["t"], {f"p{j}": arrays[f"p{j}.displacement"] for j in range(1, n + 1)}, n * L1)
        sweeps.append(sw)
    return out, sweeps


def _length_figure(runs: dict, path: Path) -> Path:
    panels = []
    for n in sorted({k[0] for k in runs}):
        lines = []
        for (nb, L1), (t, u, deck) in sorted(runs.items(), key=lambda kv: kv[0][1]):
            if nb == n:
                lines.append(Line(t * 10.0 / deck, u[f"p{n}"] * 1e3, f"L1 = {L1} m"))
        panels.append(Panel(f"{n}-bay frame, point {n}", "V·t / (n·L1) [-]  (force on the frame: 0 … 1)",
                            "vertical deflection [mm]", lines))
    return line_panels(panels, path, ncols=2, title="Effect of the top-beam length, one 50 N force at 10 m/s, "
                       "0.125 m elements (thesis Fig. 2.9)")


# --- 3. ten forces -----------------------------------------------------------------------


@dataclass(frozen=True)
class SeriesResult:
    """The force-series tables of one frame and what is read from them.

    Attributes
    ----------
    bays : int
    f_hz : ndarray
        Natural frequencies [Hz].
    speeds, spacings : ndarray
        Grid of the maps [m/s], [m].
    dmf : dict of str -> ndarray, shape (n_speeds, n_spacings)
        DMF per point on the map grid.
    mean : dict of str -> ndarray, shape (n_spacings,)
        Mean DMF over the map speeds (eq. 2.19) per point.
    read_speeds : ndarray
        Speeds [m/s] of the rows read at 1 m/s.
    amp2 : ndarray, shape (n_read_speeds,)
        Mode-2 free-vibration amplitude [m] of the read point after the ten forces at Lf = 0 (one 500 N force).
    resonance : list of (Lf, V)
        Our resonance speed [m/s] at each of the thesis's Lf [m].
    cancellation_v : float
        Our cancellation speed [m/s].
    mean_sampling : float
        Largest relative change of a row's mean DMF between the map speeds and every 1 m/s speed
        (on the rows run at 1 m/s) [-].
    """

    bays: int
    f_hz: np.ndarray
    speeds: np.ndarray
    spacings: np.ndarray
    dmf: dict
    mean: dict
    read_speeds: np.ndarray
    amp2: np.ndarray
    resonance: list
    cancellation_v: float
    mean_sampling: float


def _series_data(bays: int, speeds: list[float], spacings: list[float], *, spectra: bool) -> dict:
    structure = small_frame(bays)
    read = f"p{READ_POINT[bays]}"
    options: dict = {"static": "lumped", "fft_point": read,
                     "spectrum_bins": SPECTRUM_BINS if spectra else HISTORY_SWEEP_BINS}
    if spectra:
        options["spectrum_f_max"] = SPECTRUM_F_MAX
    return {
        "structure": {"name": _frame_name(bays, 1.0)},
        "train": {"loads": [FORCE] * N_FORCES, "spacing": 1.0},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION_SERIES,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": _outputs(bays, 1.0),
        "sweep": {"speed": speeds, "spacing": spacings, "options": options},
    }


def _dmf_grid(sw: StudySweep, points: list[str], speeds: np.ndarray) -> dict[str, np.ndarray]:
    ds = sw.table.sel(speed=speeds)
    return {p: np.asarray(ds[f"{p}.dmf"].transpose("speed", "spacing").values, dtype=float) for p in points}


def _series_sweep(bays: int, grid: Grid, settings: StudySettings) -> tuple[SeriesResult, list[StudySweep]]:
    """Two sweeps: the rows read at 1 m/s (Lf = 0 and the thesis's resonance spacings) and the map rows."""
    f = mode_frequencies_hz(small_frame(bays))
    thesis_lf = THESIS_RESONANCE_LF[bays] if not settings.quick else (1.0,)
    read_lf = sorted({0.0} | set(thesis_lf))
    map_lf = sorted(set(grid.spacings) - set(read_lf))
    points = [f"p{j}" for j in range(1, bays + 1)]
    read = f"p{READ_POINT[bays]}"
    sw_read = run_study_sweep(f"2_3_series_{bays}bay_read",
                              _series_data(bays, list(grid.speeds), read_lf, spectra=True), settings)
    sw_map = run_study_sweep(f"2_3_series_{bays}bay_map",
                             _series_data(bays, list(grid.map_speeds), map_lf, spectra=False), settings)
    ds = sw_read.table
    speeds = np.asarray(ds["speed"].values, dtype=float)
    lf_read = np.asarray(ds["spacing"].values, dtype=float)
    dmf_read = _dmf_grid(sw_read, points, speeds)
    # The maps and the mean DMF on the map speeds, the read rows merged in at those speeds.
    map_speeds = np.asarray(grid.map_speeds, dtype=float)
    lf = np.asarray(sorted(set(lf_read) | set(sw_map.table["spacing"].values.tolist())), dtype=float)
    a, b = _dmf_grid(sw_read, points, map_speeds), _dmf_grid(sw_map, points, map_speeds)
    cols_b = list(np.asarray(sw_map.table["spacing"].values, dtype=float))
    cols_a = list(lf_read)
    dmf = {p: np.column_stack([a[p][:, cols_a.index(L)] if L in cols_a else b[p][:, cols_b.index(L)] for L in lf])
           for p in points}
    mean = {p: np.asarray(mean_dmf(dmf[p], axis=0)) for p in points}
    # How much the mean over the map speeds moves from the mean over every speed (rows read at 1 m/s).
    sampling = max(float(np.max(np.abs(mean_dmf(a[p], axis=0) / mean_dmf(dmf_read[p], axis=0) - 1.0)))
                   for p in points) if map_speeds.size != speeds.size else 0.0
    freq = np.asarray(ds["frequency"].values, dtype=float)
    spec0 = np.asarray(ds["spectrum"].sel(spacing=0.0).transpose("speed", "frequency").values)
    amp2 = np.array([np.interp(f[1], freq, sp) for sp in spec0])
    resonance = []
    for L in thesis_lf:
        col = cols_a.index(L)
        v = windowed_extremum(speeds, dmf_read[read][:, col], f[1] * L, RESONANCE_WINDOW, kind="max")
        resonance.append((float(L), v))
    v_canc = windowed_extremum(speeds, amp2, 2.0 * f[1] * 1.0 * chain_cancellation_sv(bays), CANCELLATION_WINDOW,
                               kind="min")
    return SeriesResult(bays, f, map_speeds, lf, dmf, mean, speeds, amp2, resonance, v_canc, sampling), \
        [sw_read, sw_map]


def _series_comparisons(res: dict[int, SeriesResult]) -> tuple[list[Comparison], dict, list[str]]:
    k0 = "section_2_3_1_3_successive_forces"
    out = [Comparison(f"{k0}/n_forces", "forces in the series", float(N_FORCES), float(N_FORCES), "", "input"),
           Comparison(f"{k0}/F_each", "each force", FORCE, FORCE, "N", "input")]
    numbers: dict = {}
    findings: list[str] = []
    for n, r in sorted(res.items()):
        f2 = float(r.f_hz[1])
        nb = {}
        for p, m in r.mean.items():
            ok = r.spacings > 0
            k = int(np.nanargmin(np.where(ok, m, np.nan)))
            lo, hi = plateau(r.spacings[ok], m[ok], kind="min")
            nb[f"{p}_Lf_over_L1_min_mean_dmf"] = float(r.spacings[k])
            nb[f"{p}_min_mean_dmf"] = float(m[k])
            nb[f"{p}_Lf_within_2pc_of_min"] = [lo, hi]
            out.append(compare(f"{k0}/Lf_over_L1_min_mean_dmf", f"{n}-bay, point {p[1:]}: Lf/L1 of the least mean DMF",
                               r.spacings[k], "-", "value",
                               f"mean over V = {r.speeds[0]:.0f}, {r.speeds[1]:.0f}, … {r.speeds[-1]:.0f} m/s "
                               f"(eq. 2.19; over every 1 m/s the means of the rows run so differ by ≤ "
                               f"{r.mean_sampling:.1%}) = {m[k]:.3f}, "
                               f"within 2 % of it for Lf/L1 = {lo:.2f} … {hi:.2f}; eq. 2.18 (simple beam, i = 2): "
                               "0.667; our Lf step is 0.02 m in 0.60 … 0.74 m, 0.2 m elsewhere. The bottom is flat: "
                               "the thesis's 0.67 — eq. 2.18's 2/3 — and ours are within a few per cent of the same "
                               "mean DMF"))
        thesis_lf = [p[0] for p in _thesis_pairs(n)]
        for L, v in r.resonance:
            if L not in thesis_lf:
                continue  # a quick grid's spacing the thesis does not read
            key = f"{k0}/{n}_bay_resonances_Lf_V/{thesis_lf.index(L)}"
            out.append(Comparison(f"{key}/0", f"{n}-bay: resonance spacing Lf", L, L, "m", "input",
                                  "the thesis's choice; we read our resonance speed at it"))
            k_ratio = f2 * L / v if math.isfinite(v) and v > 0 else math.nan
            out.append(compare(f"{key}/1", f"{n}-bay, Lf = {L} m: resonance speed", v, "m/s", "speed_read",
                               f"largest DMF at point {READ_POINT[n]} within ±{RESONANCE_WINDOW:.0%} of "
                               f"f₂·Lf = {f2 * L:.1f} m/s (eq. 2.20, k = 1); f₂·Lf/V = {k_ratio:.3f} (eq. 2.21)"))
            nb[f"resonance_Lf_{L}_V_m_s"] = v
        sv_c = math.pi * r.cancellation_v / (2 * math.pi * f2 * 1.0)
        note = (f"least mode-2 free vibration ({f2:.2f} Hz) of point {READ_POINT[n]} after one 500 N force, within "
                f"±{CANCELLATION_WINDOW:.0%} of the chain-mode value Sv = {n}/{n + 2} = {chain_cancellation_sv(n):.3f} "
                f"(V = {2 * f2 * chain_cancellation_sv(n):.1f} m/s); the simple-beam formula 2fL/(2i − 1) gives "
                f"{2 * f2 / 3:.1f} m/s (i = 2) for every bay count")
        out.append(compare(f"{k0}/{n}_bay_cancellation_V", f"{n}-bay: cancellation speed", r.cancellation_v, "m/s",
                           "speed_read", note))
        out.append(compare(f"{k0}/{n}_bay_cancellation_Sv", f"{n}-bay: cancellation Sv", sv_c, "-", "value", note))
        nb["cancellation_V_m_s"] = r.cancellation_v
        nb["cancellation_Sv"] = sv_c
        nb["f_hz"] = [float(v) for v in r.f_hz[:6]]
        numbers[f"{n}_bay"] = nb
    if res:
        findings.append(
            "Cancellation speeds of multi-bay frames follow Sv = n/(n + 2m) (n bays, m = 1: 1/3, 1/2, 3/5), not the "
            "simple beam's 1/(2i − 1): mode 2 is a chain of alternating half-sines over all n top beams and the "
            "free vibration a force leaves in it vanishes when ω₂·nL1/V = (n + 2m)π. This explains the thesis's "
            "0.331, 0.494 and 0.588 for 1, 2 and 3 bays.")
    return out, numbers, findings


def _series_figures(res: dict[int, SeriesResult], fig_dir: Path) -> list[Figure]:
    figs: list[Figure] = []
    for n, r in sorted(res.items()):
        w2 = 2 * np.pi * r.f_hz[1]
        sv = np.pi * r.speeds / (w2 * 1.0)
        for p, z in r.dmf.items():
            lines = [Line(np.array([0.0, 1.0]), np.array([0.0, 2.0]), "resonance V = f₂·Lf (k = 1): Sv = L/2", "-"),
                     Line(np.array([0.0, 0.5]), np.array([0.0, 2.0]), "k = 2: Sv = L/4", "--", 1.0)]
            marks = [Mark(f"cancellation Sv = {n}/{n + 2} (chain mode)", x=chain_cancellation_sv(n))]
            marks += [Mark("thesis resonance (Lf, Vcr)", x=float(np.pi * v / (w2 * 1.0)), y=L)
                      for L, v in _thesis_pairs(n)]
            path = surface_contour(sv, r.spacings, z.T, fig_dir / f"2_3_surface_{n}bay_{p}.png",
                                   xlabel="Sv = πV/(ω₂L1) [-]", ylabel="L = Lf/L1 [-]", zlabel="DMF [-]",
                                   title=f"{n}-bay frame, point {p[1:]}: Sv–L–DMF, ten 50 N forces",
                                   lines=lines, marks=marks)
            figs.append(Figure(path, f"{n}-bay frame, point {p[1:]}: Sv × Lf/L1 × DMF and its contours "
                                     f"(thesis Fig. {_fig_no(n, 'surface')})"))
    panels = []
    for n, r in sorted(res.items()):
        lines = [Line(r.spacings, m, f"point {p[1:]}", "-o") for p, m in r.mean.items()]
        marks = [Mark("thesis minimum Lf/L1 = 0.67", x=0.67), Mark("eq. 2.18: L1/Lf = i − ½", x=2.0 / 3.0)]
        panels.append(Panel(f"{n}-bay frame", "L = Lf/L1 [-]", "mean DMF over V [-]", lines, marks))
    path = line_panels(panels, fig_dir / "2_3_mean_dmf.png", ncols=len(panels),
                       title="Mean DMF over the speeds (eq. 2.19; V = 1, 3, … 99 m/s) against Lf/L1 "
                             "(thesis Figs 2.12, 2.16, 2.20)")
    figs.append(Figure(path, "Mean DMF over the speeds against Lf/L1 (thesis Figs 2.12, 2.16, 2.20)"))
    panels = []
    for n, r in sorted(res.items()):
        f = r.f_hz
        marks = [Mark("chain-mode cancellation", x=2 * f[1] * chain_cancellation_sv(n, m)) for m in (1, 2, 3)]
        marks += [Mark("our cancellation speed", x=r.cancellation_v)]
        panels.append(Panel(f"{n}-bay frame, point {READ_POINT[n]}: one 500 N force (Lf = 0)", "speed V [m/s]",
                            "mode-2 free-vibration amplitude [mm]", [Line(r.read_speeds, r.amp2 * 1e3, "", "-o")],
                            marks))
    path = line_panels(panels, fig_dir / "2_3_cancellation.png", ncols=len(panels),
                       title="Free vibration of mode 2 left by one force: its zeros are the cancellation speeds")
    figs.append(Figure(path, "Mode-2 free vibration after one force over speed; minima = cancellation speeds"))
    return figs


def _thesis_pairs(n: int) -> list[tuple[float, float]]:
    from scenarios.thesis.compare import THESIS_RESPONSES

    return [tuple(p) for p in THESIS_RESPONSES["section_2_3_1_3_successive_forces"][f"{n}_bay_resonances_Lf_V"]]


def _fig_no(n: int, what: str) -> str:
    return {("surface", 1): "2.11", ("surface", 2): "2.15", ("surface", 3): "2.19",
            ("resonance", 1): "2.13", ("resonance", 2): "2.17", ("resonance", 3): "2.21",
            ("cancellation", 1): "2.14", ("cancellation", 2): "2.18", ("cancellation", 3): "2.22"}[(what, n)]


# --- 4. histories at resonance and cancellation ---------------------------------------------


def _history_sweep(r: SeriesResult, settings: StudySettings) -> tuple[StudySweep, list[float], list[float]]:
    n = r.bays
    structure = small_frame(n)
    speeds = sorted({float(v) for _, v in r.resonance if math.isfinite(v)}
                    | ({float(r.cancellation_v)} if math.isfinite(r.cancellation_v) else set())
                    | ({2.0} if n == 1 and not settings.quick else set()))
    spacings = sorted({float(L) for L, _ in r.resonance} | ({1.0} if n == 1 else set()))
    read = f"p{READ_POINT[n]}"
    data = {
        "structure": {"name": _frame_name(n, 1.0)},
        "train": {"loads": [FORCE] * N_FORCES, "spacing": 1.0},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION_HISTORIES,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": _outputs(n, 1.0),
        "sweep": {"speed": speeds, "spacing": spacings,
                  "options": {"static": "lumped", "fft_point": read, "spectrum_bins": HISTORY_SWEEP_BINS,
                              "histories": [f"{read}.displacement"]}},
    }
    return run_study_sweep(f"2_3_histories_{n}bay", data, settings), speeds, spacings


def _history_figures(r: SeriesResult, sw: StudySweep, fig_dir: Path) -> tuple[list[Figure], list[str]]:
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
            title=f"Ten forces at the resonance speeds (thesis Fig. {_fig_no(n, 'resonance')})")
        figs.append(Figure(path, f"{n}-bay frame: time and frequency responses at resonance "
                                 f"(thesis Fig. {_fig_no(n, 'resonance')})"))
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
                                 f"(thesis Fig. {_fig_no(n, 'cancellation')})")
        figs.append(Figure(path, f"{n}-bay frame: forced and free response at the cancellation speed "
                                 f"(thesis Fig. {_fig_no(n, 'cancellation')})"))
    if n == 1 and 2.0 in sw.table["speed"].values and 1.0 in sw.table["spacing"].values:
        _, arr = case_record(sw, speed=2.0, spacing=1.0)
        path = line_panels([Panel("1-bay frame, point 1: ten forces, Lf = 1 m, V = 2 m/s", "time t [s]",
                                  "deflection [mm]", [Line(arr["t"], arr["p1.displacement"] * 1e3, "")])],
                           fig_dir / "2_3_series_lf1_v2.png", panel_size=(9.0, 3.2),
                           title="Ten peaks Lf/V = 0.5 s apart (thesis Fig. 2.10)")
        figs.insert(0, Figure(path, "1-bay frame, point 1, Lf = 1 m, V = 2 m/s (thesis Fig. 2.10)"))
    return figs, findings


# --- the study ---------------------------------------------------------------------------------


def _study(settings: StudySettings, result: StudyResult) -> None:
    """The §2.3 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grids (1–2 bays, L1 = 1 m, a few speeds; smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    fig_dir = settings.figures
    sweeps: list[StudySweep] = []

    curves = {}
    for n, L1 in grid.if_frames:
        c, sw = _impact_sweep(n, L1, grid, settings)
        curves[(n, L1)] = c
        sweeps.append(sw)
    comps, nums = _impact_comparisons(curves)
    result.comparisons.extend(comps)
    result.numbers["impact_factor"] = nums
    result.figures.append(Figure(_impact_figure(curves, fig_dir / "2_3_impact_factor.png"),
                                 "Impact factor over Sv, 1–3 bays, L1 = 1, 1.5, 2 m (thesis Fig. 2.8)"))

    runs, sws = _length_sweeps(grid, settings)
    sweeps += sws
    result.figures.append(Figure(_length_figure(runs, fig_dir / "2_3_beam_length.png"),
                                 "Centre deflection of the last top beam, L1 = 1, 1.5, 2 m (thesis Fig. 2.9)"))

    series: dict[int, SeriesResult] = {}
    for n in grid.series_bays:
        r, sws = _series_sweep(n, grid, settings)
        series[n] = r
        sweeps += sws
    comps, nums, finds = _series_comparisons(series)
    result.comparisons.extend(comps)
    result.numbers["series"] = nums
    result.findings.extend(finds)
    result.figures.extend(_series_figures(series, fig_dir))
    for _, r in sorted(series.items()):
        sw, _, _ = _history_sweep(r, settings)
        sweeps.append(sw)
        figs, finds = _history_figures(r, sw, fig_dir)
        result.figures.extend(figs)
        result.findings.extend(finds)

    result.assumptions.extend(_assumptions(grid))
    result.findings.insert(0, _impact_finding(curves))
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


def _impact_finding(curves: dict[tuple[int, float], ImpactCurves]) -> str:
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


def _assumptions(grid: Grid) -> list[str]:
    return [
        f"Time step {DT} s for the L1 = 1 m frames (the thesis gives none): {STEPS_PER_PERIOD} steps per period of "
        "mode 2; the impact-factor runs of the L1 = 1.5, 2 m frames keep that many steps per period of their mode 2.",
        "Impact factor: Rs = static deflection at the point under F applied there (thesis §2.3.1.1); Rd of point j "
        "= largest deflection while the force is on beam j (see the findings; the other two readings are given "
        "in the notes and the figure).",
        "Impact-factor speeds on a grid of Sv (step 0.01 below 0.12 and in 0.40 … 0.90, 0.02 elsewhere), i.e. "
        "V = Sv·ω₂·L1/π with each frame's own ω₂, instead of V = 1, 2, … m/s.",
        "Series: Rs = static deflection at the point under 10·F there (thesis: 'the load is applied separately to the "
        "centre of each beam and taken as 10 × F'); Rd over the whole run (0.1 s of free vibration).",
        "Series spacings: the thesis's surface grid Lf = 0, 0.2, …, 2 m, its 0.02 m step only in 0.60 … 0.74 m "
        "(where the mean-DMF minimum lies), at V = 1, 3, … 99 m/s; the mean DMF (eq. 2.19) is over those 50 speeds "
        "(the thesis: V = 1 … 100). Lf = 0 and the thesis's resonance spacings at V = 1 … 100 m/s in 1 m/s steps, "
        "where the thesis reads speeds.",
        "Resonance speed at a given Lf: the largest DMF within ±15 % of f₂·Lf (the thesis reads it on the k = 1 line).",
        "Cancellation speed: the least mode-2 free vibration after one force (the Lf = 0 row: one 500 N force), "
        "within ±25 % of the chain-mode value Sv = n/(n + 2).",
        f"'Small dynamic effect' = |I| ≤ {SMALL_EFFECT} (the thesis gives no level).",
        "No structural damping (none is given for Table 2.1).",
    ]


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())

