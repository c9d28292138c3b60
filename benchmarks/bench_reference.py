"""Benchmark of the reference back end: time per step vs structure DOF count.

Runs 5 × 10-DOF coaches (Table 4.2 / Lou et al. 2005) at 50 m/s over the thesis's 3-bay
viaduct (5 m elements) and over portal frames of 5 … 40 bays of 25 m members with 1 m
elements (the 20-bay reference case among them). Prints wall time per step (the best of
``--repeat`` runs), its ratio to the 3-bay baseline measured in the same process, the number of
A0⁻¹ column solves, and the fitted growth exponent of time per step with DOF count.

    python benchmarks/bench_reference.py [--repeat 3] [--t-end 4]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fe_frame import (
    BogieCoach,
    OutputPoint,
    PlaneFrame,
    Rayleigh,
    Scenario,
    Section,
    StructureModel,
    Train,
    run_reference,
)

SECTION = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=1.2e4)
COACH = BogieCoach(mv=4.175e4, mw=1.78e3, Jv=2.08e6, d1=8.75, d2=8.75, Ld=3.0, kp=1.18e6, cp=3.92e4,
                   ks=5.3e5, cs=9.02e4, mb=3.04e3, Jb=3.93e3, Lb=1.25)


def time_case(bays: int, element_size: float, t_end: float, repeat: int) -> dict:
    frame = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0, section=SECTION,
                               element_size=element_size)
    damping = Rayleigh(0.02)
    model = StructureModel.build(frame, damping)
    sc = Scenario(frame, Train.of(COACH, 5), speed=50.0, dt=0.01, damping=damping,
                  outputs=(OutputPoint("p2", deck_x=12.5),), t_end=t_end, name=f"{bays}-bay")
    best = np.inf
    for _ in range(repeat):
        c0 = time.perf_counter()
        r = run_reference(sc, model=model)
        best = min(best, time.perf_counter() - c0)
    n = r.metadata.n_steps
    return {"bays": bays, "element": element_size, "dofs": model.system.dofs.n_free, "us_per_step": best / n * 1e6,
            "column_solves": r.metadata.extras.n_column_solves, "steps": n}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--t-end", type=float, default=4.0, help="simulated time per case [s]")
    args = ap.parse_args(argv)
    base = time_case(3, 5.0, args.t_end, args.repeat)
    rows = [base] + [time_case(b, 1.0, args.t_end, args.repeat) for b in (5, 10, 20, 40)]
    print(f"{'case':>16} {'DOFs':>6} {'µs/step':>9} {'× 3-bay':>8} {'col.solves':>10}")
    for r in rows:
        print(f"{r['bays']:>3}-bay, {r['element']:>3} m el {r['dofs']:>6} {r['us_per_step']:>9.0f} "
              f"{r['us_per_step'] / base['us_per_step']:>8.2f} {r['column_solves']:>10}")
    d = np.array([r["dofs"] for r in rows[1:]], dtype=float)
    t = np.array([r["us_per_step"] for r in rows[1:]])
    slope = np.polyfit(np.log(d), np.log(t), 1)[0]
    print(f"time per step grows as DOFs^{slope:.2f} (1 m-element frames, {d[0]:.0f}–{d[-1]:.0f} DOFs)")
    twenty = next(r for r in rows if r["bays"] == 20)
    print(f"20-bay frame, 1 m elements: {twenty['us_per_step']:.0f} µs per step (target ≤ 1000 µs)")


if __name__ == "__main__":
    main()
