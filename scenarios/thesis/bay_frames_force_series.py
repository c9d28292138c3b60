"""§2.3.1.3, Figs 2.11–2.22: ten forces at spacing Lf over the 1–3-bay frames: DMF surfaces, the mean DMF
over speeds (eq. 2.19), resonance speeds at the thesis's spacings and the chain-mode cancellation speed.

The cancellation speed of an n-bay frame is Sv = n/(n + 2m) (`chain_cancellation_sv`; see
`scenarios.thesis.section_2_3_bay_frames`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.fem.structure_library import small_frame
from fe_frame.post.passage_measures import mean_dmf
from scenarios.plotting.thesis_figures import Line, Mark, Panel, line_panels, surface_contour
from scenarios.thesis.bay_frames_parameters import (
    CANCELLATION_WINDOW,
    DT,
    FORCE,
    FREE_VIBRATION_SERIES,
    HISTORY_SWEEP_BINS,
    N_FORCES,
    READ_POINT,
    RESONANCE_WINDOW,
    SPECTRUM_BINS,
    SPECTRUM_F_MAX,
    THESIS_RESONANCE_LF,
    Grid,
    force_outputs,
    frame_name,
)
from scenarios.thesis.compare import THESIS_RESPONSES, Comparison, Figure, compare
from scenarios.thesis.curve_readings import plateau, windowed_extremum
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    mode_frequencies_hz,
    modes_for_time_step,
    run_study_sweep,
)


def chain_cancellation_sv(bays: int, m: int = 1) -> float:
    """Sv at which one force crossing ``bays`` top beams leaves mode 2 at rest: n/(n + 2m) (module notes)."""
    if bays < 1 or m < 1:
        raise ValueError(f"bays and m must be >= 1, got {bays!r} and {m!r}")
    return bays / (bays + 2.0 * m)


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
        "structure": {"name": frame_name(bays, 1.0)},
        "train": {"loads": [FORCE] * N_FORCES, "spacing": 1.0},
        "run": {"speed": speeds[0], "dt": DT, "free_vibration": FREE_VIBRATION_SERIES,
                "n_modes": modes_for_time_step(structure, DT)},
        "outputs": force_outputs(bays, 1.0),
        "sweep": {"speed": speeds, "spacing": spacings, "options": options},
    }


def _dmf_grid(sw: StudySweep, points: list[str], speeds: np.ndarray) -> dict[str, np.ndarray]:
    ds = sw.table.sel(speed=speeds)
    return {p: np.asarray(ds[f"{p}.dmf"].transpose("speed", "spacing").values, dtype=float) for p in points}


def series_sweep(bays: int, grid: Grid, settings: StudySettings) -> tuple[SeriesResult, list[StudySweep]]:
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


def series_comparisons(res: dict[int, SeriesResult]) -> tuple[list[Comparison], dict, list[str]]:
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
        thesis_lf = [p[0] for p in thesis_pairs(n)]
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


def series_figures(res: dict[int, SeriesResult], fig_dir: Path) -> list[Figure]:
    figs: list[Figure] = []
    for n, r in sorted(res.items()):
        w2 = 2 * np.pi * r.f_hz[1]
        sv = np.pi * r.speeds / (w2 * 1.0)
        for p, z in r.dmf.items():
            lines = [Line(np.array([0.0, 1.0]), np.array([0.0, 2.0]), "resonance V = f₂·Lf (k = 1): Sv = L/2", "-"),
                     Line(np.array([0.0, 0.5]), np.array([0.0, 2.0]), "k = 2: Sv = L/4", "--", 1.0)]
            marks = [Mark(f"cancellation Sv = {n}/{n + 2} (chain mode)", x=chain_cancellation_sv(n))]
            marks += [Mark("thesis resonance (Lf, Vcr)", x=float(np.pi * v / (w2 * 1.0)), y=L)
                      for L, v in thesis_pairs(n)]
            path = surface_contour(sv, r.spacings, z.T, fig_dir / f"2_3_surface_{n}bay_{p}.png",
                                   xlabel="Sv = πV/(ω₂L1) [-]", ylabel="L = Lf/L1 [-]", zlabel="DMF [-]",
                                   title=f"{n}-bay frame, point {p[1:]}: Sv–L–DMF, ten 50 N forces",
                                   lines=lines, marks=marks)
            figs.append(Figure(path, f"{n}-bay frame, point {p[1:]}: Sv × Lf/L1 × DMF and its contours "
                                     f"(thesis Fig. {figure_number(n, 'surface')})"))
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


def thesis_pairs(n: int) -> list[tuple[float, float]]:

    return [tuple(p) for p in THESIS_RESPONSES["section_2_3_1_3_successive_forces"][f"{n}_bay_resonances_Lf_V"]]


def figure_number(n: int, what: str) -> str:
    return {("surface", 1): "2.11", ("surface", 2): "2.15", ("surface", 3): "2.19",
            ("resonance", 1): "2.13", ("resonance", 2): "2.17", ("resonance", 3): "2.21",
            ("cancellation", 1): "2.14", ("cancellation", 2): "2.18", ("cancellation", 3): "2.22"}[(what, n)]


