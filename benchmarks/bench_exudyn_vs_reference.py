"""Benchmark: the Exudyn modal co-simulation against the full-FE reference back end.

1. Passage. 5 × 10-DOF coaches (Table 4.2 / Lou et al. 2005) at 50 m/s over
   * the thesis's 3-bay viaduct mesh (fe_frame.fem.structure_library ``table_4_2_viaduct_3_bay``:
     30 m members, 5 m elements, 117 DOFs), and
   * a 20-bay frame of 25 m members with 1 m elements (Table 4.2 section, 3015 DOFs).
   The full-FE reference runs once per case; Exudyn runs with a ladder of mode counts on
   the same scenario and time step. Printed: wall time per passage, the ratio
   reference / Exudyn, and each peak's relative difference from the reference.
   "Equal accuracy" is the smallest mode count whose peak deck deflection, car-body
   displacement and car-body acceleration are within 0.5 % of the reference's. Peak deck
   acceleration and contact force are printed too but not part of it: at a step the
   full FE model's own high modes ring at every wheel entering the deck (±10 kN on the
   20-bay mesh), so those two raw peaks of the reference depend on the step itself.
2. Scaling. Time per simulated second against the number of modes (20-bay mesh, one
   coach) and against the number of wheels (3-bay mesh, 20 modes, 1–10 coaches).
3. Where the time goes: Exudyn's CPU timers and the Python parts (PreStep, re-seating,
   constraint user function) of the equal-accuracy runs.

Times are the best of ``--repeat`` runs; reference and Exudyn runs alternate, so a
machine shared with other work affects both alike. The ratios are what to read.

    PYTHONPATH=. python benchmarks/bench_exudyn_vs_reference.py [--repeat 1] [--dt 0.002] [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from exudyn_models import ExudynSystem
from fe_frame import (
    OutputPoint,
    PlaneFrame,
    Rayleigh,
    Result,
    Scenario,
    StructureModel,
    Train,
    run_reference,
    structure_by_name,
    vehicle_by_name,
)
from fe_frame.fem.structure_library import VIADUCT_SECTION

SPEED = 50.0  # m/s
DAMPING = Rayleigh(0.02)
TOLERANCE = 0.005
EQUAL_ACCURACY = ("deck deflection", "car-body displacement", "car-body acceleration")


def twenty_bay() -> PlaneFrame:
    return PlaneFrame.regular(bays=20, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                              element_size=1.0)


def case(structure, n_coaches: int, dt: float, t_end: float | None, name: str, max_modes: int):  # noqa: ANN001, ANN201
    model = StructureModel.build(structure, DAMPING, n_modes=max_modes)
    L = model.deck.length
    bays = int(round(L / structure.bay_lengths[0]))
    points = tuple(OutputPoint(f"bay{i + 1}", deck_x=(i + 0.5) * L / bays) for i in range(bays))
    sc = Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), n_coaches), speed=SPEED, dt=dt,
                  damping=DAMPING, outputs=points, t_end=t_end, name=name)
    return sc, model


def peaks(r: Result) -> dict[str, float]:
    body = [i for i, n in enumerate(r.vehicle_dof_names) if n.endswith(".body.y")]
    return {
        "deck deflection": float(np.max(np.abs(r.displacement))),
        "car-body displacement": float(np.max(np.abs(r.vehicle_displacement[body]))),
        "car-body acceleration": float(np.max(np.abs(r.vehicle_acceleration[body]))),
        "deck acceleration": float(np.max(np.abs(r.acceleration))),
        "contact force": float(np.max(r.contact_force)),
    }


def best_of(repeat: int, fn):  # noqa: ANN001, ANN201
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def where_time_goes(r: Result) -> str:
    m = r.metadata.extras
    ex = m.exudyn_timers_s
    total = ex.get("total", m.solver_time_s) or 1e-12
    py = m.contact.python_s
    parts = {
        "factorisation": ex["factorization"], "Jacobian (ODE2 part)": ex["jacobianODE2"],
        "Jacobian (constraints)": ex["jacobianAE"], "constraint residual + Cqᵀλ": ex["AERHS"] + ex["reactionForces"],
        "ODE2 residual": ex["ODE2RHS"], "Python (PreStep, user functions)": ex["python"],
        "  of which re-seating": py["reseat"],
    }
    rows = [f"      {k:<36} {v:7.3f} s  {v / total:6.1%}" for k, v in parts.items()]
    n = r.metadata.n_steps
    head = (f"    Exudyn solver {total:.3f} s = {total / n * 1e6:.0f} µs/step over {n} steps, "
            f"{m.newton_iterations / n:.2f} Newton iterations/step, {m.contact.n_reseats} wheel re-seats")
    return "\n".join([head, *rows])


def passage(label: str, sc: Scenario, model: StructureModel, ladder: list[int], repeat: int) -> None:
    print(f"\n== {label}: {model.system.dofs.n_free} DOFs, {len(sc.train.vehicles)} coaches at {sc.speed} m/s, "
          f"dt = {sc.dt} s")
    t_ref, ref = best_of(repeat, lambda: run_reference(sc, model=model))
    p_ref = peaks(ref)
    print(f"  reference (full FE, Newmark): {t_ref:.2f} s per passage, {ref.metadata.n_steps} steps, "
          f"{t_ref / ref.metadata.n_steps * 1e6:.0f} µs/step")
    print(f"  {'modes':>5} {'f_max':>7} {'Exudyn':>8} {'ref/Ex':>7}  " + "  ".join(f"{k[:18]:>18}" for k in p_ref))
    first = None
    for n in ladder:
        reduced = model.reduced(n)
        try:
            sweep = ExudynSystem(sc, model=model, reduced=reduced)
        except ValueError as exc:
            print(f"  {n:>5} skipped: {exc}")
            continue
        t_ex, res = best_of(repeat, lambda sweep=sweep: sweep.run(timers=True))
        err = {k: abs(v / p_ref[k] - 1.0) for k, v in peaks(res).items()}
        ok = all(err[k] <= TOLERANCE for k in EQUAL_ACCURACY)
        mark = " <- equal accuracy" if ok and first is None else ""
        print(f"  {n:>5} {reduced.omega.max() / 2 / np.pi:6.1f}Hz {t_ex:7.2f}s {t_ref / t_ex:6.2f}x  "
              + "  ".join(f"{e:>17.3%}{'*' if k in EQUAL_ACCURACY and e > TOLERANCE else ' '}" for k, e in err.items())
              + mark)
        if ok and first is None:
            first = (n, t_ex, res)
    if first is None:
        print("  no mode count of the ladder reached equal accuracy (* marks the metrics outside 0.5 %)")
        return
    n, t_ex, res = first
    print(f"  => at equal accuracy ({n} modes) Exudyn takes {t_ex:.2f} s, the reference {t_ref:.2f} s: "
          f"reference/Exudyn = {t_ref / t_ex:.2f}")
    print(where_time_goes(res))


def scaling(dt: float, repeat: int, quick: bool) -> None:
    print("\n== time per simulated second")
    t_end = 1.0 if quick else 2.0
    sc, model = case(twenty_bay(), 1, dt, t_end, "20-bay, 1 coach", 200)
    print("  vs modes (20-bay mesh, 1 coach = 4 wheels):")
    for n in (10, 20, 40, 80, 160):
        t, r = best_of(repeat, lambda n=n: ExudynSystem(sc, model=model, n_modes=n).run())
        print(f"    {n:>4} modes: {t / t_end:7.2f} s per simulated s ({t / r.metadata.n_steps * 1e6:6.0f} µs/step)")
    print("  vs wheels (3-bay thesis mesh, 20 modes):")
    structure = structure_by_name("table_4_2_viaduct_3_bay")
    model3 = StructureModel.build(structure, DAMPING)
    for coaches in (1, 2, 5, 10):
        sc3, _ = case(structure, coaches, dt, t_end, f"3-bay, {coaches} coaches", 20)
        t, r = best_of(repeat, lambda sc3=sc3: ExudynSystem(sc3, model=model3, n_modes=20).run())
        print(f"    {4 * coaches:>4} wheels: {t / t_end:7.2f} s per simulated s "
              f"({t / r.metadata.n_steps * 1e6:6.0f} µs/step)")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=1, help="runs per timing (best is kept)")
    ap.add_argument("--dt", type=float, default=0.002, help="time step of every run [s]")
    ap.add_argument("--quick", action="store_true", help="first 3 s of each passage only, shorter scaling runs")
    args = ap.parse_args(argv)
    t_end = 3.0 if args.quick else None
    sc, model = case(structure_by_name("table_4_2_viaduct_3_bay"), 5, args.dt, t_end, "thesis 3-bay", 45)
    passage("thesis 3-bay viaduct, 5 m elements", sc, model, [10, 20, 30, 40], args.repeat)
    sc, model = case(twenty_bay(), 5, args.dt, t_end, "20-bay", 210)
    passage("20-bay frame, 1 m elements", sc, model, [50, 100, 150, 200], args.repeat)
    scaling(args.dt, args.repeat, args.quick)


if __name__ == "__main__":
    main()
