"""Benchmark: what one moving-force passage costs around its modal recursion, and against `sweep_peaks`.

1. Around its core: `run_moving_load` of HSLM-A4 over a 20 m beam (0.5 m elements, 8 modes,
   Δt = 1 ms, 0.5 s of free vibration) against its core in the same process: the modal histories
   of the same run (`MovingLoadModel.histories`, the axle loads and the recursion). The ratio is
   what a passage adds to its core: the scenario's wheels and run length, the train's matrices for
   the result's wheel names and loads, the time grid, the `Result` and its plausibility check.
2. The per-passage API against the array API: HSLM-A1 on a 25 m simply supported beam (0.5 m
   elements, the 3 bending modes, ζ = 1 %, Δt = 1 ms, 57 speeds 140 … 420 km/h, 7 deck points;
   the case of `bench_moving_load.py`). Per passage: `sweep_peaks` over the 57 speeds in one call
   (peaks only, accelerations filtered at 45 Hz), `run_moving_load` called once per speed as a
   user's loop would (a full `Result` each; what does not depend on the speed is built by the
   first call and kept), and `moving_load_results` over the 57 scenarios (the sweep engine's
   batch). Ratios to `sweep_peaks`.

CPU time (`time.process_time`), BLAS on one thread, the best of ``--repeat`` rounds.

    PYTHONPATH=. python benchmarks/bench_passage_overhead.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from threadpoolctl import threadpool_limits

from fe_frame import HSLM_A, Modal, OutputPoint, Rayleigh, Scenario, Section, SimplySupportedBeam, StructureModel
from fe_frame.codes.hslm import hslm_trains
from fe_frame.fem.modal import participation
from fe_frame.fem.reduced_model import modal_reduction
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.solver.moving_load import MovingLoadModel
from fe_frame.solver.moving_load_peaks import sweep_peaks
from fe_frame.solver.moving_load_run import axle_set, modal_model, moving_load_results, run_moving_load
from fe_frame.time_grid import step_count


def _best(f, repeat: int, per: int = 1) -> float:  # noqa: ANN001
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        f()
        best = min(best, (time.process_time() - t) / per)
    return best


def around_core(repeat: int) -> None:
    beam = SimplySupportedBeam(20.0, NEVES_SECTION, 0.5)
    model = StructureModel.build(beam, Rayleigh(0.02))
    train = hslm_trains()["HSLM-A4"]
    sc = Scenario(beam, train, speed=70.0, dt=1e-3, outputs=(OutputPoint("mid", deck_x=10.0),), n_modes=8,
                  damping=Rayleigh(0.02), free_vibration=0.5)
    modal, _ = modal_model(sc, model)
    n_t = step_count(sc.duration(model.deck.length), sc.dt) + 1
    run = [(axle_set(train), sc.motion, n_t)]

    def ten(f):  # noqa: ANN001, ANN202
        return lambda: [f() for _ in range(10)]

    passage = _best(ten(lambda: run_moving_load(sc, modal=modal)), repeat, 10)
    core = _best(ten(lambda: next(modal.histories(run, sc.dt))), repeat, 10)
    print(f"1. run_moving_load {passage * 1e3:.2f} ms per passage, its modal histories {core * 1e3:.2f} ms: "
          f"ratio {passage / core:.2f}")


def against_sweep_peaks(repeat: int) -> None:
    beam = SimplySupportedBeam(25.0, Section(E=35e9, A=7.0, I=1.6961, mass_per_length=15000.0), element_size=0.5)
    damping = Modal(0.01, 4)
    model = StructureModel.build(beam, damping, n_modes=6)
    share = participation(model.mesh, model.system, model.modes).deck_vertical
    keep = np.flatnonzero(share >= 0.5)[:3]  # the bending modes 1, 2, 4 (mode 3 is axial)
    reduced = modal_reduction(model.system, model.deck, model.modes, keep, model.damping)
    points = tuple(OutputPoint(f"a{k}", deck_x=25.0 * k / 8) for k in range(1, 8))
    train = HSLM_A["HSLM-A1"].train()
    speeds = np.arange(140.0, 420.0 + 1e-9, 5.0) / 3.6
    scenarios = [Scenario(beam, train, speed=float(v), dt=1e-3, damping=damping, outputs=points,
                          free_vibration=0.5) for v in speeds]
    modal = MovingLoadModel(model, reduced, points, static_correction=False)
    n = speeds.size
    t_peaks = _best(lambda: sweep_peaks(modal, [axle_set(train)], speeds, 1e-3, free_vibration=0.5, f_cut=45.0),
                    repeat, n)
    t_loop = _best(lambda: [run_moving_load(sc, model=model, reduced=reduced, static_correction=False)
                            for sc in scenarios], repeat, n)
    t_batch = _best(lambda: list(moving_load_results(scenarios, model=model, reduced=reduced,
                                                     static_correction=False)), repeat, n)
    print(f"2. HSLM-A1, 25 m beam, 3 modes, dt 1 ms, {n} speeds, {len(points)} points: per passage "
          f"sweep_peaks {t_peaks * 1e3:.2f} ms, run_moving_load {t_loop * 1e3:.2f} ms "
          f"({t_loop / t_peaks:.2f}x), moving_load_results {t_batch * 1e3:.2f} ms ({t_batch / t_peaks:.2f}x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    threadpool_limits(1)
    print(f"load average {os.getloadavg()[0]:.2f}")
    around_core(args.repeat)
    against_sweep_peaks(args.repeat)


if __name__ == "__main__":
    main()
