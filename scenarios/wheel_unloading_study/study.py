"""Which speeds and irregularities make the wheels leave the rail: a map over speed × irregularity amplitude.

Two cases:

* ``viaduct`` — the thesis's §4.2 train, five 10-DOF coaches (Lou et al. 2005), over its
  3-bay viaduct frame (Table 4.2/4.3), Rayleigh ζ = 2 % on modes 1–2 (as the built-in
  scenario ``coaches_3_bay_viaduct``), 20 normal modes;
* ``hslm`` — an HSLM-like train on a 25 m simply supported span (the ``ss_beam_25m`` check
  span, f₁ = 5.0 Hz): nine bogie coaches whose axles repeat HSLM-A1's pattern (pairs d = 2 m
  apart every D = 18 m, EN 1991-2 Table 6.3) at its axle load P = 170 kN, each a 36 m car
  with bogies 18 m apart and 9 m overhangs so that the bogie pitch is D along the whole train;
  ICE 3 suspension, bogie and wheelset masses (fe_frame.vehicles.real_trains); ζ = 1 %
  (EN 1991-2 Table 6.6, prestressed concrete, L ≥ 20 m); 4 normal modes (up to 80 Hz, which
DT resolves; the fifth is at 121 Hz). Resonance
  V = f₁·D = 90 m/s.

Every cell runs twice on the Exudyn back end: with unilateral Hertz contact (C_H from
R_w = 0.46 m on a 0.30 m rail crown, steel, ≈ 9.4e10 N/m^1.5; 2 m rail transition at the
deck ends, see fe_frame.track.contact) and with the wheels held on the rail (constraint,
the thesis's model). Rail irregularity r(x) = a·sin(2πx/λ), λ = 5 m (thesis eq. 3.19), on
the deck and the approach track alike. Reported per cell: the Hertz model's max ΔQ/Q₀,
whether any wheel flies and the largest landing force (cells with flights re-run at a
tenth of the step, `REFINE`), and the constraint model's max ΔQ/Q₀ and its loss-of-contact
flag (a negative contact force).

Run ``python -m scenarios.wheel_unloading_study [--quick] [--out DIR]``; figures and
``wheel_unloading.json`` go to DIR.

Found (full maps, speeds 30/40–110/120 m/s × amplitudes 0–6 mm): the two models agree on where
contact is lost — the constraint's force turns negative in 4 (viaduct) and 3 (HSLM-like) of 63
cells, and the Hertz wheels fly in those and in 2 and 1 neighbouring cells where the
constraint's ΔQ/Q₀ is already 0.88–0.99 (viaduct: 90 m/s at 6 mm, 100 at ≥ 4, 110 at ≥ 3 mm).
Below 50 m/s their ΔQ/Q₀ agree within 0.01. At high speed on a smooth rail the Hertz
unloading is larger (viaduct at 80 m/s, 0 mm: 0.43 against 0.09), and it is reached within
4 m of a deck end in 51 of the viaduct's 63 cells: the deck-end transition, where the
constraint model re-seats the wheels (an inelastic impact) and a free wheel rings on its
spring; those values depend on ``rail_transition``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from exudyn_models.backend import ExudynSystem
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.io_safety import make_folder, save_figure, write_text
from fe_frame.post.wheel_unloading import contact_summary
from fe_frame.scenario import Scenario
from fe_frame.track.contact import Constraint, Hertz
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import GRAVITY, BogieCoach
from fe_frame.vehicles.real_trains import ICE3_CAR
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.data import CHECK_BUILTIN_DIR
from scenarios.files.scenario_file import load_scenario

#: Hertz contact of the study: a 0.46 m wheel on a 0.30 m rail crown (steel), 2 m transition at the deck ends.
HERTZ = Hertz.from_geometry(wheel_radius=0.46, rail_profile_radius=0.3, young_modulus=2.1e11, poisson_ratio=0.3,
                            rail_transition=2.0)
WAVELENGTH = 5.0  # [m], thesis eq. 3.19
#: Time step [s]: 6.6 steps per period of the wheel on its Hertz spring (150 Hz at the static load,
#: ω·dt = 0.95: within `fe_frame.track.contact_step.RESOLVED`).
DT = 1e-3
#: Cells where a wheel flies are run again at DT/REFINE: a landing stiffens the Hertz spring
#: (k = 1.5·C_H^{2/3}·F^{1/3}), and at 1 MN its half period (≈ 2 ms for a 1.8 t wheelset) spans
#: only two steps of DT (measured on the quick map's 100 m/s, 6 mm cell: largest landing force
#: 6.16 MN at DT, 7.31 MN at DT/10, 7.30 MN at DT/20).
REFINE = 10


@dataclass(frozen=True)
class Grid:
    """Speeds [m/s] and irregularity amplitudes [m] of a map."""

    speeds: tuple[float, ...]
    amplitudes: tuple[float, ...]


FULL = {"viaduct": Grid(tuple(np.arange(30.0, 110.1, 10.0)), (0.0, 0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3, 6e-3)),
        "hslm": Grid(tuple(np.arange(40.0, 120.1, 10.0)), (0.0, 0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3, 6e-3))}
QUICK = {"viaduct": Grid((50.0, 100.0), (0.5e-3, 6e-3))}


def hslm_like_coach(D: float = 18.0, d: float = 2.0, P: float = 170e3) -> BogieCoach:
    """A bogie coach whose train repeats an HSLM axle pattern: axle pairs d [m] apart every D [m] at load P [N]."""
    mb, mw = ICE3_CAR.mb, ICE3_CAR.mw
    mv = 4 * P / GRAVITY - 2 * mb - 4 * mw
    L = 2 * D
    return dataclasses.replace(ICE3_CAR, mv=mv, Jv=mv * L**2 / 12, d1=D / 2, d2=D / 2, Lb=d / 2, Ld=D / 2)


def case_scenario(case: str, *, quick: bool = False) -> Scenario:
    """The template scenario of ``case`` (speed and irregularity are set per cell)."""
    if case == "viaduct":
        model_name = "table_4_2_viaduct_3_bay"
        train = Train.of(vehicle_by_name("lou2005_coach"), 1 if quick else 5)
        return Scenario(structure_by_name(model_name), train, speed=50.0, dt=DT, damping=Rayleigh(0.02, (1, 2)),
                        free_vibration=0.0 if quick else 0.5, n_modes=8 if quick else 20, name="viaduct")
    if case == "hslm":
        base = load_scenario(CHECK_BUILTIN_DIR / "ss_beam_25m.toml")
        return dataclasses.replace(base, train=Train.of(hslm_like_coach(), 3 if quick else 9), dt=DT,
                                   damping=Rayleigh(0.01, (1, 2)), free_vibration=0.0 if quick else 0.5, n_modes=4,
                                   outputs=(), name="hslm")
    raise ValueError(f"case must be 'viaduct' or 'hslm', got {case!r}")


def _worst_x(result, q0: np.ndarray) -> float:  # noqa: ANN001
    """Where along the deck [m] the largest unloading occurs (the first such sample)."""
    u = (q0[:, None] - result.contact_force) / q0[:, None]
    i, k = np.unravel_index(int(np.argmax(u)), u.shape)
    return float(result.wheel_x[i, k])


def run_map(case: str, grid: Grid, *, quick: bool = False) -> dict:
    """Both contact models on every cell of ``grid``; JSON-ready arrays indexed [speed, amplitude]."""
    template = case_scenario(case, quick=quick)
    model = StructureModel.build(template.structure, template.damping)
    q0 = train_matrices(template.train).static_loads
    n_v, n_a = len(grid.speeds), len(grid.amplitudes)
    keys = ("hertz_unloading", "hertz_unloading_x_m", "hertz_landing_N", "hertz_flight_s", "constraint_unloading",
            "constraint_unloading_x_m")
    out = {k: np.full((n_v, n_a), np.nan) for k in keys}
    flags = {k: np.zeros((n_v, n_a), dtype=bool) for k in ("hertz_flies", "constraint_loses_contact")}
    refined = np.zeros((n_v, n_a), dtype=bool)
    for j, a in enumerate(grid.amplitudes):
        sc = dataclasses.replace(template, irregularity=Sinusoid(a, WAVELENGTH) if a > 0 else None)
        hertz = ExudynSystem(dataclasses.replace(sc, contact=HERTZ), model=model)
        constraint = ExudynSystem(dataclasses.replace(sc, contact=Constraint()), model=model, reduced=hertz.reduced)
        for i, v in enumerate(grid.speeds):
            rh = hertz.run(v)
            s = contact_summary(rh, q0, HERTZ.exponent)
            if s["n_flights"]:
                rh = hertz.run(v, dt=DT / REFINE)
                s = contact_summary(rh, q0, HERTZ.exponent)
                refined[i, j] = True
            out["hertz_unloading_x_m"][i, j] = _worst_x(rh, q0)
            out["hertz_unloading"][i, j] = s["max_unloading"]
            flags["hertz_flies"][i, j] = s["n_flights"] > 0
            out["hertz_landing_N"][i, j] = s["max_landing_force_N"] if s["max_landing_force_N"] else np.nan
            out["hertz_flight_s"][i, j] = max((w["flight_time_s"] for w in s["wheels"]), default=0.0)
            rc = constraint.run(v)
            out["constraint_unloading"][i, j] = float(np.max((q0 - rc.contact_force.min(axis=1)) / q0))
            out["constraint_unloading_x_m"][i, j] = _worst_x(rc, q0)
            flags["constraint_loses_contact"][i, j] = bool(rc.loss_of_contact())
    return {"case": case, "speeds_m_s": list(grid.speeds), "amplitudes_m": list(grid.amplitudes),
            "wavelength_m": WAVELENGTH, "dt_s": DT, "hertz_coefficient": HERTZ.coefficient,
            "rail_transition_m": HERTZ.rail_transition, "n_cars": len(template.train.vehicles),
            "deck_length_m": float(model.deck.length),
            "refined_dt_s": DT / REFINE, "refined": refined.tolist(),
            **{k: v.tolist() for k, v in out.items()}, **{k: v.tolist() for k, v in flags.items()}}


def plot_map(result: dict, path: Path) -> Path:
    """Hertz max ΔQ/Q₀ over speed × amplitude, flights marked, the constraint's loss-of-contact boundary beside it."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    V = np.array(result["speeds_m_s"])
    a = np.array(result["amplitudes_m"]) * 1e3
    fig = Figure(figsize=(11, 4.2))
    for k, (key, flag, title) in enumerate((
            ("hertz_unloading", "hertz_flies", "Hertz contact: max ΔQ/Q₀ (× = a wheel flies)"),
            ("constraint_unloading", "constraint_loses_contact", "constraint: max ΔQ/Q₀ (× = Q < 0)"))):
        ax = fig.add_subplot(1, 2, k + 1)
        z = np.array(result[key], dtype=float)
        im = ax.pcolormesh(V, a, np.minimum(z, 1.5).T, shading="nearest", vmin=0.0, vmax=1.5, cmap="viridis")
        f = np.array(result[flag])
        iv, ia = np.nonzero(f)
        ax.plot(V[iv], a[ia], "x", color="red", ms=8, mew=2)
        ax.set_xlabel("speed V [m/s]")
        ax.set_ylabel(f"irregularity amplitude [mm] (λ = {result['wavelength_m']:g} m)")
        ax.set_title(title, fontsize=9)
        fig.colorbar(im, ax=ax, label="ΔQ/Q₀ (clipped at 1.5)")
    n = result['n_cars']
    fig.suptitle(f"wheel unloading: {result['case']} ({n} car{'s' if n > 1 else ''})")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    return path


def run(out: str | Path = "out/wheel_unloading", *, quick: bool = False) -> dict:
    """Run the maps (``quick``: a 2 × 2 map of one coach on the viaduct), save JSON and PNGs in ``out``."""
    d = Path(out)
    grids = QUICK if quick else FULL
    make_folder(d)
    results = {}
    for case, grid in grids.items():  # each case saved as soon as it is done
        res = results[case] = run_map(case, grid, quick=quick)
        res["figure"] = str(plot_map(res, d / f"wheel_unloading_{case}.png"))
        write_text(d / "wheel_unloading.json", json.dumps(results, indent=1, allow_nan=True))
    return results


def describe(results: dict) -> str:
    """A few lines per case: where each model loses contact first."""
    lines = []
    for case, r in results.items():
        V, a = np.array(r["speeds_m_s"]), np.array(r["amplitudes_m"])
        x = np.array(r["hertz_unloading_x_m"])
        L = r["deck_length_m"]
        near_end = (np.abs(x) < 2 * HERTZ.rail_transition) | (np.abs(x - L) < 2 * HERTZ.rail_transition)
        lines.append(f"{case}: Hertz's largest unloading within {2 * HERTZ.rail_transition:g} m of a deck end in "
                     f"{int(near_end.sum())} of {near_end.size} cells")
        for flag, label in (("hertz_flies", "Hertz: a wheel flies"), ("constraint_loses_contact", "constraint: Q < 0")):
            f = np.array(r[flag])
            cells = [f"{V[i]:g} m/s / {a[j] * 1e3:g} mm" for i, j in zip(*np.nonzero(f))]
            lines.append(f"{case}: {label} in {len(cells)} of {f.size} cells" + (f", e.g. {cells[0]}" if cells else ""))
        worst = float(np.nanmax(r["hertz_unloading"]))
        landing = np.array(r["hertz_landing_N"], dtype=float)
        lines.append(f"{case}: max ΔQ/Q0 (Hertz) {worst:.3f}; max landing force "
                     + (f"{np.nanmax(landing) / 1e3:.0f} kN" if np.any(np.isfinite(landing)) else "none"))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m scenarios.wheel_unloading_study", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a 2 × 2 map of one coach on the viaduct")
    ap.add_argument("--out", default="out/wheel_unloading", help="output folder")
    args = ap.parse_args(argv)
    results = run(args.out, quick=args.quick)
    print(describe(results))
    for r in results.values():
        print(f"  figure: {r['figure']}")
    return 0 if all(math.isfinite(float(np.nanmax(r["hertz_unloading"]))) for r in results.values()) else 1
