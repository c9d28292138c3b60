"""Benchmark: the cost of a passage per simulated second against the length of the viaduct (1–40 bays).

5 Lou et al. (2005) coaches at 50 m/s over regular viaducts of 25 m bays and 25 m piers (the thesis's
viaduct section, 1 m elements), Rayleigh ζ = 2 %, 2 s of the passage, one output point per bay; the
structure as component modes (one Craig–Bampton substructure per bay, fixed-interface modes up to
30 Hz; `fe_frame.reduction.component_modes`) on the Exudyn back end (`exudyn_models.backend`), at the
largest step dt = 2 ms / k that gives 10 steps per period of the model's highest frequency.

Printed per length: free DOFs, reduced coordinates r, bodies, the step, CPU seconds per simulated
second of `ExudynSystem.run` (the system built beforehand), µs per step, and Exudyn's own timers
(their shares of its total): where the time goes as the viaduct grows. The ratio 40 / 10 bays is the
figure of merit (the target: below 2).

CPU time (`time.process_time`), BLAS on one thread, the best of ``--repeat`` runs; the load average
is printed (the machine is shared).

    PYTHONPATH=. python benchmarks/bench_long_viaduct.py [--bays 1,2,5,10,20,40] [--repeat 1]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from threadpoolctl import threadpool_limits

from exudyn_models.backend import ExudynSystem
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.reduction.component_modes import component_modes
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train

DAMPING = Rayleigh(0.02)
#: Exudyn timers shown, in this order (the rest are folded into "other").
TIMERS = ("factorization", "totalJacobian", "reactionForces", "AERHS", "ODE2RHS", "python", "writeSolution")


def run(bays: int, repeat: int) -> tuple[float, dict]:
    structure = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0,
                                   section=VIADUCT_SECTION, element_size=1.0)
    model = StructureModel.build(structure, DAMPING, n_modes=2)
    cms = component_modes(model, max_frequency_hz=30.0)
    f_top = float(cms.reduced.omega.max()) / (2 * np.pi)
    dt = 0.002 / max(1, math.ceil(0.002 * 10.0 * f_top * (1 + 1e-9)))
    L = model.deck.length
    points = tuple(OutputPoint(f"bay{i + 1}", deck_x=(i + 0.5) * L / bays) for i in range(bays))
    sc = Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), 5), speed=50.0, dt=dt, damping=DAMPING,
                  outputs=points, t_end=2.0, name=f"{bays} bays")
    system = ExudynSystem(sc, model=model, substructures=cms)
    best, res = math.inf, None
    for _ in range(repeat):
        t = time.process_time()
        res = system.run(timers=True)
        best = min(best, time.process_time() - t)
    timers = res.metadata.extras.exudyn_timers_s
    info = {"dofs": model.system.dofs.n_free, "r": cms.reduced.n, "bodies": system.structure.n_bodies, "dt": dt,
            "steps": res.metadata.n_steps, "timers": timers}
    return best, info


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bays", default="1,2,5,10,20,40")
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    threadpool_limits(1)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'bays':>4} {'DOFs':>6} {'r':>5} {'bodies':>6} {'dt':>7} {'s/sim s':>8} {'µs/step':>8}   Exudyn timers "
          f"(share of their total): " + ", ".join(TIMERS))
    cost = {}
    for bays in (int(b) for b in args.bays.split(",")):
        t, info = run(bays, args.repeat)
        cost[bays] = t / 2.0
        tm = info["timers"]
        total = max(tm.get("total", 0.0), 1e-12)
        shares = " ".join(f"{tm.get(k, 0.0) / total:5.0%}" for k in TIMERS)
        print(f"{bays:>4} {info['dofs']:>6} {info['r']:>5} {info['bodies']:>6} {info['dt']:7.4f} {t / 2.0:8.3f} "
              f"{t / info['steps'] * 1e6:8.0f}   {shares}")
    if 10 in cost and 40 in cost:
        print(f"cost per simulated second, 40 / 10 bays: {cost[40] / cost[10]:.2f}")


if __name__ == "__main__":
    main()
