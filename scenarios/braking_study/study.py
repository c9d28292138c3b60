"""A train braking on a frame: how far it sways the piers and loads the column bases, against the thesis's model.

The thesis's trains act vertically only; a braking train also pushes the deck along its axis, and the first
modes of these frames are the columns' sway. Two frames: the thesis's 3-bay viaduct (Table 4.2/4.3,
``table_4_2_viaduct_3_bay``: 30 m bays on 30 m columns) and its 3-storey frame (§5.2,
``section_5_2_storey_frame_3_storey``: one 25 m bay, three 25 m storeys), Rayleigh ζ = 2 % on modes 1–2,
under the thesis's §4.2 train, five 10-DOF coaches (Lou et al. 2005) entering at 50 m/s. Cases per frame:

* ``vertical``: the thesis's model, 50 m/s throughout and vertical wheel forces only, the first axle
  starting 20 m before the deck (`ENTRY`);
* ``braking bay k``: 50 m/s until the first axle reaches the start of bay k, then braking at 1 m/s²
  (a speed profile), with the train's inertia on the rail, F = −(W/g)·a on every axle on the deck
  (`fe_frame.vehicles.longitudinal.TrainInertia`: a rigid train decelerating as prescribed), at rail
  level `RAIL_HEIGHT` above the deck's neutral axis;
* ``decelerating bay k``: the same motion without the longitudinal forces: what the change of speed alone does;
* ``EN 1991-2``: 50 m/s with the characteristic braking load of §6.5.3 (20 kN/m over the train's length on
  the deck) at the same height, the code's load case beside the train's own inertia.

Recorded: the sway (horizontal displacement) and horizontal acceleration of every top-storey joint, the
base shear of every ground-storey column (`fe_frame.fem.member_forces`), the midspan deflection of every
top-storey beam. Reported per case: the peak sway over the joints, its peak horizontal acceleration (low-pass
filtered at f_EN, EN 1990 A2.4.4.2.1: the raw one holds the full FE model's axial ringing under the force
step of each axle that enters), the peak of the summed base shears, the peak deflection, each beside the
vertical-only value.

Run ``python -m scenarios.braking_study [--quick] [--backend reference|exudyn] --out DIR``: ``braking_study.md``
(the table), ``braking_study.json`` and the figures (`scenarios.braking_study.figures`) go to DIR.

Found (reference back end, full run): the change of speed alone leaves sway and deflection as they are
(≤ 1 % and ≤ 2 %). The braking force sways the viaduct 6.5–8.7 times as far as the vertical-only model
(24.5–32.5 mm against 3.7 mm; its static sway under the whole train's 275 kN is 25 mm) and raises the
summed base shear 2.2–3.3 times (346–509 kN against 156 kN); the later the braking starts, the more of
the train is on the deck when its force comes on, and the larger the peak. The 3-storey frame, whose
sway period (5.0 s) is longer than the train's stay on it, sways 62 mm against 0.69 mm (its static sway
under 275 kN: 158 mm), base shear 154 against 15 kN. The deck deflection hardly changes (≤ 3 %). EN
1991-2's characteristic braking (20 kN/m, 2.4 MN on the viaduct's loaded length) sways these soft frames
(E = 2.87 GPa) 204 and 534 mm: the code's load case is an order of magnitude above a train's service braking.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.member_forces import MemberForce
from fe_frame.fem.model_cache import mesh_of, structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.io_safety import make_folder, write_text
from fe_frame.scenario import Scenario
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.longitudinal import EN1991Longitudinal, TrainInertia
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.backends import simulate

FRAMES = ("table_4_2_viaduct_3_bay", "section_5_2_storey_frame_3_storey")
SPEED = 50.0  # [m/s], the thesis's §4.2 speed
DECELERATION = 1.0  # [m/s²]
#: Rail level above the deck's neutral axis [m]: half the 2 m deck depth plus 0.75 m of ballast, sleeper
#: and rail (assumed; the thesis gives no track).
RAIL_HEIGHT = 1.75
DT = 0.005  # [s], as the built-in ``coaches_3_bay_viaduct``
#: The first axle starts this far before the deck [m]: every force then comes onto the deck axle by axle,
#: none is switched on at t = 0 with the train already on it.
ENTRY = -20.0
FREE_VIBRATION = 2.0  # [s]


def channels(structure: object) -> tuple[tuple[OutputPoint, ...], tuple[MemberForce, ...]]:
    """Sway points at the top-storey joints, midspan points of the top beams, base shears of the ground columns."""
    mesh = mesh_of(structure)
    top = max(m.storey for m in mesh.members)
    beams = [i for i, m in enumerate(mesh.members) if m.kind == "beam" and m.storey == top]
    sway = [OutputPoint(f"joint{j}", member=b, xi=0.0, direction="horizontal") for j, b in enumerate(beams)]
    sway.append(OutputPoint(f"joint{len(beams)}", member=beams[-1], xi=1.0, direction="horizontal"))
    mids = [OutputPoint(f"mid{j + 1}", member=b, xi=0.5) for j, b in enumerate(beams)]
    bases = [MemberForce(f"base{j}", i, "bottom") for j, i in enumerate(
        i for i, m in enumerate(mesh.members) if m.kind == "column" and m.storey == 0)]
    return tuple(sway + mids), tuple(bases)


def cases(frame: str, *, quick: bool = False) -> dict[str, Scenario]:
    """The study's scenarios on ``frame`` (module notes), by case label; ``quick``: 2 coaches, 0.5 s free vibration."""
    structure = structure_by_name(frame)
    outputs, bases = channels(structure)
    train = Train.of(vehicle_by_name("lou2005_coach"), 2 if quick else 5)
    base = Scenario(structure, train, speed=SPEED, dt=DT, free_vibration=0.5 if quick else FREE_VIBRATION,
                    damping=Rayleigh(0.02), outputs=outputs, member_forces=bases, n_modes=20, entry=ENTRY, name=frame)
    out = {"vertical": base}
    starts = np.concatenate([[0.0], np.cumsum(structure.bay_lengths)[:-1]])
    for k, x in enumerate(starts, start=1):
        t_k = (float(x) - ENTRY) / SPEED  # when the first axle reaches the bay's start
        profile = ((0.0, SPEED), (t_k, SPEED), (t_k + SPEED / DECELERATION, 0.0))
        moving = dataclasses.replace(base, speed_profile=profile, name=f"{frame} decelerating bay {k}")
        out[f"decelerating bay {k}"] = moving
        out[f"braking bay {k}"] = dataclasses.replace(moving, longitudinal=TrainInertia(RAIL_HEIGHT),
                                                      name=f"{frame} braking bay {k}")
    out["EN 1991-2"] = dataclasses.replace(base, longitudinal=EN1991Longitudinal("braking", RAIL_HEIGHT),
                                           name=f"{frame} EN 1991-2 braking")
    return out


def measures(result) -> dict[str, float]:  # noqa: ANN001
    """Peaks of a case: sway [m], horizontal acceleration [m/s²], summed base shear [N], deck deflection [m]."""
    sway = [n for n in result.point_names if n.startswith("joint")]
    mids = [n for n in result.point_names if n.startswith("mid")]
    return {
        "sway_m": max(float(np.max(np.abs(result.point(n)))) for n in sway),
        # Filtered at f_EN: the raw one holds the full FE model's axial ringing under each axle's force step.
        "sway_acceleration_m_s2": max(result.metadata.plausibility.filtered_peaks[f"{n}.acceleration"] for n in sway),
        "base_shear_N": float(np.max(np.abs(result.member_force.sum(axis=0)))),
        "deflection_m": max(float(np.max(np.abs(result.point(n)))) for n in mids),
    }


def run(out: str | Path, *, quick: bool = False, backend: str = "reference") -> dict:
    """Run every case on both frames; write the table, JSON and figures into ``out``; return the results.

    Returns
    -------
    dict
        ``{frame: {"cases": {label: measures}, "histories": {label: (t, sway of joint 0, speed)},
        "braking_force_N": peak train inertia force}}``.
    """
    from scenarios.braking_study.figures import plot_peaks, plot_sway

    out = make_folder(Path(out))
    results: dict = {}
    t0 = time.perf_counter()
    for frame in FRAMES:
        per: dict = {"cases": {}, "histories": {}}
        scenarios = cases(frame, quick=quick)
        for label, sc in scenarios.items():
            res = simulate(sc, backend, model=structure_model(sc.structure, sc.damping))
            per["cases"][label] = measures(res)
            per["histories"][label] = (res.t, res.point("joint0"), sc.motion.velocity(res.t))
        W = train_matrices(scenarios["vertical"].train).static_loads
        per["train_mass_kg"] = float(W.sum() / GRAVITY)
        per["cars"] = len(scenarios["vertical"].train.vehicles)
        per["entry_m"] = ENTRY
        per["braking_force_N"] = per["train_mass_kg"] * DECELERATION
        per["sway_figure"] = str(plot_sway(per, frame, out / f"{frame}_sway.png"))
        results[frame] = per
    figure = plot_peaks(results, out / "peaks.png")
    write_text(out / "braking_study.md", report(results, backend, time.perf_counter() - t0, figure))
    write_text(out / "braking_study.json", json.dumps(
        {f: {"cases": r["cases"], "train_mass_kg": r["train_mass_kg"], "braking_force_N": r["braking_force_N"]}
         for f, r in results.items()}, indent=2))
    return results


def report(results: dict, backend: str, wall: float, figure: Path) -> str:
    """The Markdown table of the study: every case's peaks beside the vertical-only model's."""
    n_cars = results[FRAMES[0]]["cars"]
    lines = ["# Braking trains on the thesis's frames", "",
             f"{n_cars} Lou et al. coaches from {SPEED:g} m/s; braking at {DECELERATION:g} m/s² with the train's "
             f"inertia at rail level ({RAIL_HEIGHT:g} m above the deck's axis); {backend} back end; {wall:.0f} s.", ""]
    for frame, per in results.items():
        v = per["cases"]["vertical"]
        lines += [f"## {frame}", "", f"Train mass {per['train_mass_kg'] / 1e3:.0f} t: braking force "
                  f"{per['braking_force_N'] / 1e3:.0f} kN at {DECELERATION:g} m/s².", "",
                  "| case | peak sway [mm] | × vertical | sway acc. ≤ f_EN [m/s²] | base shear [kN] | × vertical "
                  "| deflection [mm] |", "|---|---|---|---|---|---|---|"]
        for label, m in per["cases"].items():
            lines.append(f"| {label} | {m['sway_m'] * 1e3:.2f} | {m['sway_m'] / v['sway_m']:.2f} | "
                         f"{m['sway_acceleration_m_s2']:.3f} | {m['base_shear_N'] / 1e3:.1f} | "
                         f"{m['base_shear_N'] / v['base_shear_N']:.2f} | {m['deflection_m'] * 1e3:.2f} |")
        lines += ["", f"![sway]({Path(per['sway_figure']).name})", ""]
    lines += [f"![peaks]({figure.name})", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m scenarios.braking_study", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="two coaches, 0.5 s of free vibration")
    ap.add_argument("--backend", default="reference", choices=("reference", "exudyn"))
    ap.add_argument("--out", default="out/braking_study", help="output folder")
    args = ap.parse_args(argv)
    results = run(args.out, quick=args.quick, backend=args.backend)
    for frame, per in results.items():
        v = per["cases"]["vertical"]
        worst = max((k for k in per["cases"] if k.startswith("braking")), key=lambda k: per["cases"][k]["sway_m"])
        m = per["cases"][worst]
        print(f"{frame}: peak sway {v['sway_m'] * 1e3:.2f} mm vertical-only, {m['sway_m'] * 1e3:.2f} mm {worst} "
              f"(× {m['sway_m'] / v['sway_m']:.2f}); base shear {v['base_shear_N'] / 1e3:.0f} → "
              f"{m['base_shear_N'] / 1e3:.0f} kN")
    print(f"  wrote {Path(args.out) / 'braking_study.md'}")
    return 0
