"""Benchmark: what the train's own longitudinal dynamics (`TrainDynamics`) costs per step against the prescribed
rigid-train force (`TrainInertia`) of the same run.

Five Lou coaches braking at 1 m/s² from 50 m/s over the thesis 3-bay viaduct (the braking study's case: 20
modes, Δt = 5 ms), on Exudyn, the two models alternated in one process; CPU time of the solve per step,
the best of ``--repeat`` rounds, BLAS on one thread. Also timed: the d'Alembert loads as Exudyn load user
functions (−m·a(t) evaluated by Exudyn at every residual) instead of `LoadCoordinate` values the PreStep sets.

    PYTHONPATH=. python benchmarks/bench_train_dynamics.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import os

from threadpoolctl import threadpool_limits

from exudyn_models import ExudynSystem
from fe_frame import Rayleigh, Scenario, Train, structure_by_name, vehicle_by_name
from fe_frame.vehicles.longitudinal import TrainDynamics, TrainInertia


def _user_function_loads(system: ExudynSystem) -> None:
    """Give every d'Alembert load a load user function −m·a(t) and stop the PreStep from setting it."""
    dynamics = system.loads.dynamics
    motion = system.template.motion
    for load, m in zip(dynamics.loads, dynamics.masses.tolist()):
        system.mbs.SetLoadParameter(load, "loadUserFunction",
                                    lambda mbs, t, load, m=m: -m * float(motion.acceleration(t)) if t > 0 else 0.0)
    dynamics.loads, dynamics.masses = [], dynamics.masses[:0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    threadpool_limits(1)
    sc = Scenario(structure_by_name("table_4_2_viaduct_3_bay"), Train.of(vehicle_by_name("lou2005_coach"), 5),
                  speed=50.0, acceleration=-1.0, dt=5e-3, entry=-20.0, free_vibration=0.5, damping=Rayleigh(0.02),
                  n_modes=20, longitudinal=TrainInertia(1.75))
    systems = {"TrainInertia": ExudynSystem(sc),
               "TrainDynamics": ExudynSystem(dataclasses.replace(sc, longitudinal=TrainDynamics(height=1.75))),
               "TrainDynamics, load user functions": ExudynSystem(dataclasses.replace(
                   sc, longitudinal=TrainDynamics(height=1.75)))}
    _user_function_loads(systems["TrainDynamics, load user functions"])
    best = dict.fromkeys(systems, float("inf"))
    for _ in range(args.repeat):
        for name, system in systems.items():
            r = system.run()
            best[name] = min(best[name], r.metadata.extras.solve_cpu_s / r.metadata.n_steps)
    base = best["TrainInertia"]
    for name, cost in best.items():
        print(f"{name}: {cost * 1e6:.0f} µs CPU per step, ratio {cost / base:.2f}")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
