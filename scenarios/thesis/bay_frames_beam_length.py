"""§2.3.1.2, Fig. 2.9: the effect of the top-beam length, one force at 10 m/s on 1–4-bay frames with
0.125 m elements.
"""

from __future__ import annotations

from pathlib import Path

from fe_frame.fem.structure_library import SMALL_FRAME_COLUMN, small_frame
from scenarios.plotting.thesis_figures import Line, Panel, line_panels
from scenarios.thesis.bay_frames_parameters import DT, FINE_ELEMENT, FORCE, HISTORY_SWEEP_BINS, Grid, force_outputs
from scenarios.thesis.sweeps import (
    StudySettings,
    StudySweep,
    case_record,
    modes_for_time_step,
    run_study_sweep,
)


def length_sweeps(grid: Grid, settings: StudySettings) -> tuple[dict, list[StudySweep]]:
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
            "outputs": force_outputs(n, L1),
            "sweep": {"speed": [10.0],
                      "options": {"static": "lumped", "spectrum_bins": HISTORY_SWEEP_BINS,
                                  "histories": [f"p{j}.displacement" for j in range(1, n + 1)]}},
        }
        sw = run_study_sweep(f"2_3_beam_length_{n}bay_L1_{L1}", data, settings)
        _, arrays = case_record(sw, speed=10.0)
        out[(n, L1)] = (arrays["t"], {f"p{j}": arrays[f"p{j}.displacement"] for j in range(1, n + 1)}, n * L1)
        sweeps.append(sw)
    return out, sweeps


def length_figure(runs: dict, path: Path) -> Path:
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


