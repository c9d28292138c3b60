"""Thesis §2.3.1.2–2.3.1.3 (Table 2.1 frames): Figs 2.9 and 2.10.

Steel frames of Table 2.1 — 2 × 2 cm section, E = 200 GPa, ρ = 7800 kg/m³, columns
L2 = 1 m fixed at their bases, top beams L1 — meshed with 0.125 m elements.

* Fig. 2.9: a 50 N force crosses the i-bay frame (i = 1..4) at 10 m/s; the deflection of
  the midpoint of bay i (the last bay, "point i") over the dimensionless time t·V/(i·L1),
  for the top-beam lengths L1 = 1, 1.5 and 2 m of §2.3.1.2. The thesis: the loaded bay
  deflects in the force's direction, the adjacent bays upwards; longer beams deflect more.
* Fig. 2.10: ten 50 N forces at Lf = 1 m cross the 1-bay frame (L1 = 1 m) at 2 m/s: ten
  equal peaks Lf/V = 0.5 s apart at point 1.

Run ``python -m scenarios.validation.table_2_1_frames --out DIR``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import small_frame
from fe_frame.post.passage_measures import peak_abs
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.vehicles.models import MovingForce
from fe_frame.vehicles.train import Train
from scenarios.plotting.comparison import Curve, Panel, save_panels
from scenarios.validation.step_check import check_step

FORCE = 50.0  # N, Table 2.1
ELEMENT = 0.125  # m, §2.3.1.2
SPEED_FIG_2_9 = 10.0  # m/s
SPEED_FIG_2_10 = 2.0  # m/s
N_FORCES = 10
SPACING = 1.0  # Lf [m]
TOP_BEAM_LENGTHS = (1.0, 1.5, 2.0)  # L1 [m], §2.3.1.1–2.3.1.2
#: Half-width of the parabola fitted to each hump of Fig. 2.10 to locate its centre [s]: about
#: five periods of the 58.8 Hz ripple of mode 2, a third of the hump's half-width.
PEAK_FIT_HALF_WIDTH = 0.08


def _fig_2_9_run(bays: int, top_beam_length: float, dt: float) -> Result:
    frame = small_frame(bays, top_beam_length=top_beam_length, element_size=ELEMENT)
    outs = tuple(OutputPoint(f"point{b + 1}", deck_x=(b + 0.5) * top_beam_length) for b in range(bays))
    return run_reference(Scenario(frame, Train.of(MovingForce(FORCE), 1), SPEED_FIG_2_9, dt, outputs=outs,
                                  name=f"fig2.9-{bays}bay-L1={top_beam_length:g}"))


def _fig_2_10_run(dt: float, n_forces: int = N_FORCES) -> Result:
    frame = small_frame(1, element_size=ELEMENT)
    return run_reference(Scenario(frame, Train.moving_forces([FORCE] * n_forces, spacing=SPACING), SPEED_FIG_2_10, dt,
                                  outputs=(OutputPoint("point1", deck_x=0.5),), free_vibration=0.5, name="fig2.10"))


def hump_centres(t: np.ndarray, w: np.ndarray, *, half_width: float = PEAK_FIT_HALF_WIDTH
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Centres of the deflection humps of ``w`` (downward peaks deeper than half the largest).

    Each hump's centre is the vertex of a parabola least-squares fitted to ``w`` within
    ± ``half_width`` [s] of its sampled minimum, which averages out the high-mode ripple.

    Parameters
    ----------
    t, w : ndarray, shape (n,)
        Times [s] and deflection [m].

    Returns
    -------
    times, values : ndarray, shape (n_humps,)
        Vertex times [s] and vertex deflections [m].
    """
    idx, _ = find_peaks(-w, prominence=0.5 * np.max(-w))
    times, values = [], []
    for i in idx:
        m = np.abs(t - t[i]) < half_width
        c = np.polyfit(t[m] - t[i], w[m], 2)
        tv = -c[1] / (2 * c[0])
        times.append(t[i] + tv)
        values.append(np.polyval(c, tv))
    return np.array(times), np.array(values)


def _peaks_2_9(runs: dict[tuple[int, float], Result]) -> dict[str, float]:
    p = {}
    for (bays, L1), r in runs.items():
        last = r.point(f"point{bays}")
        p[f"{bays}bay.L1={L1:g}.point{bays}.down"] = float(-last.min())
        if bays > 1:
            p[f"{bays}bay.L1={L1:g}.point{bays - 1}.up"] = float(r.point(f"point{bays - 1}").max())
    return p


def run(out_dir: str | Path | None = "out/table_2_1_frames", *, bays: Sequence[int] = (1, 2, 3, 4),
        top_beam_lengths: Sequence[float] = TOP_BEAM_LENGTHS, dt_fig_2_9: float = 1e-5, dt_fig_2_10: float = 1.25e-4,
        n_forces: int = N_FORCES, check_dt: bool = True, verbose: bool = True) -> dict:
    """Compute Figs 2.9 and 2.10, write them as PNGs in ``out_dir`` (None: no plots).

    Parameters
    ----------
    out_dir : str, Path or None
    bays : sequence of int
        Frames of Fig. 2.9 (numbers of bays).
    top_beam_lengths : sequence of float
        L1 values of Fig. 2.9 [m].
    dt_fig_2_9, dt_fig_2_10 : float
        Time steps [s]. A force entering at the left column's top joint, and crossing each
        node, excites the undamped frame's kHz modes (a ≈ 1.15 kHz axial ripple of 0.15 µm is
        0.08 % of the 2-bay peak); the peaks of Fig. 2.9 carry its dt-dependent phase: halving
        1e-4 s moves them by up to 0.25 %, 2e-5 s by 0.12 % (4-bay frame), 1e-5 s by < 0.07 %.
        The Fig. 2.10 peak (slower force, larger hump) converges to < 0.1 % at 1.25e-4 s.
        At the defaults the study takes ~4 min of CPU, its dt check ~8 more.
    n_forces : int
        Forces of Fig. 2.10 (10 in the thesis).
    check_dt : bool
        Rerun at dt/2 and report the change of every peak.
    verbose : bool
        Print the peaks.

    Returns
    -------
    dict
        Fig. 2.9 peaks (downward deflection of point i, upward of point i−1) [m]; Fig. 2.10 peak
        deflection [m], hump times and spacings [s]; dt checks; plots.
    """
    runs = {(b, L1): _fig_2_9_run(b, L1, dt_fig_2_9) for b in bays for L1 in top_beam_lengths}
    ten = _fig_2_10_run(dt_fig_2_10, n_forces)
    centres, hump_values = hump_centres(ten.t, ten.point("point1"))
    w10 = ten.point("point1")
    out: dict = {
        "fig_2_9_peaks_m": _peaks_2_9(runs),
        "fig_2_10_peak_m": peak_abs(w10),
        "fig_2_10_hump_times_s": centres.tolist(),
        "fig_2_10_hump_spacings_s": np.diff(centres).tolist(),
        "fig_2_10_hump_values_m": hump_values.tolist(),
        "fig_2_10_expected_spacing_s": SPACING / SPEED_FIG_2_10,
        "frequencies_hz": {b: StructureModel.build(small_frame(b, element_size=ELEMENT)).modes.frequencies_hz[:4]
                           .tolist() for b in bays},
        "plots": [],
    }
    if out_dir is not None:
        out["plots"] = _plots(Path(out_dir), runs, ten, (centres, hump_values), bays, top_beam_lengths, n_forces)
    if check_dt:
        out["dt_check_fig_2_9"] = check_step(
            lambda h: _peaks_2_9({(b, L1): _fig_2_9_run(b, L1, h) for b in bays for L1 in top_beam_lengths}),
            dt_fig_2_9, out["fig_2_9_peaks_m"]).record()
        out["dt_check_fig_2_10"] = check_step(
            lambda h: {"point1": peak_abs(_fig_2_10_run(h, n_forces).point("point1"))},
            dt_fig_2_10, {"point1": out["fig_2_10_peak_m"]}).record()
    if verbose:
        _report(out)
    return out


def _plots(out: Path, runs: dict, ten: Result, humps: tuple[np.ndarray, np.ndarray], bays: Sequence[int],
           top_beam_lengths: Sequence[float], n_forces: int) -> list[str]:
    mm = 1e3
    styles = ("-", "--", ":", "-.")
    panels = []
    for b in bays:
        curves = []
        for k, L1 in enumerate(top_beam_lengths):
            r = runs[(b, L1)]
            tau = r.t * SPEED_FIG_2_9 / (b * L1)
            curves.append(Curve(tau, r.point(f"point{b}") * mm, f"point {b}, L1 = {L1:g} m", styles[k % 4]))
            if b > 1 and k == 0:
                curves.append(Curve(tau, r.point(f"point{b - 1}") * mm, f"point {b - 1} (adjacent), L1 = {L1:g} m",
                                    "-", 0.8, "0.45"))
        panels.append(Panel(f"({'abcd'[(b - 1) % 4]}) {b}-bay frame, point {b}", "t·V / (i·L1)  [-]",
                            "vertical deflection [mm]", tuple(curves)))
    p1 = save_panels(out / "fig_2_9_top_beam_length.png", panels, ncols=2,
                     suptitle=f"Fig. 2.9: {FORCE:g} N at {SPEED_FIG_2_9:g} m/s over i-bay frames (0.125 m elements)")
    w = ten.point("point1")
    fig = Panel(f"Fig. 2.10: {n_forces} forces of {FORCE:g} N, Lf = {SPACING:g} m, V = {SPEED_FIG_2_10:g} m/s, "
                f"1-bay frame, point 1", "time t [s]", "vertical deflection [mm]",
                (Curve(ten.t, w * mm, "point 1 (top-beam midpoint)"),
                 Curve(humps[0], humps[1] * mm, "hump centres (parabola vertex)", "o")),
                vlines=((ten.t_leave, "last force leaves"),))
    p2 = save_panels(out / "fig_2_10_ten_forces.png", [fig], panel_size=(9.0, 3.8))
    return [str(p1), str(p2)]


def _report(out: dict) -> None:
    print("Table 2.1 frames, thesis §2.3.1.2-2.3.1.3 (Figs 2.9, 2.10)")
    for b, f in out["frequencies_hz"].items():
        print(f"  {b}-bay frame (L1 = 1 m, 0.125 m elements): f = " + ", ".join(f"{x:.4f}" for x in f) + " Hz")
    for k, v in out["fig_2_9_peaks_m"].items():
        print(f"  Fig. 2.9 {k}: {v * 1e3:.5f} mm")
    print(f"  Fig. 2.10: peak deflection {out['fig_2_10_peak_m'] * 1e3:.5f} mm; hump spacings "
          + ", ".join(f"{s:.4f}" for s in out["fig_2_10_hump_spacings_s"])
          + f" s (thesis: Lf/V = {out['fig_2_10_expected_spacing_s']:g} s, ten peaks)")
    print("  (the thesis prints no peak values for Figs 2.9-2.10; it compares with ANSYS graphically)")
    for key in ("dt_check_fig_2_9", "dt_check_fig_2_10"):
        if key in out:
            d = out[key]
            print(f"  {key}: halving dt = {d['dt_s']:.4g} s changes the peaks by at most "
                  f"{100 * d['worst']['relative_change']:.4f} % ({d['worst']['peak']}); converged: {d['converged']}")
    for path in out["plots"]:
        print(f"  wrote {path}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/table_2_1_frames", help="directory for the PNGs")
    ap.add_argument("--no-dt-check", action="store_true", help="skip the reruns at dt/2")
    a = ap.parse_args(argv)
    run(a.out, check_dt=not a.no_dt_check)


if __name__ == "__main__":
    main()
