"""Benchmark: what one moving-force passage costs around its modal recursion.

`run_moving_load` of HSLM-A4 over a 20 m beam (0.5 m elements, 8 modes, Δt = 1 ms, 0.5 s of
free vibration) against its core in the same process: the modal histories of the same run
(`MovingLoadModel.histories`, the axle loads and the recursion). The ratio is what a passage
adds to its core: the scenario's wheels and run length, the train's matrices for the result's
wheel names and loads, the time grid, the `Result`. CPU time, BLAS on one thread, the best of
``--repeat`` rounds of 10 passages.

    PYTHONPATH=. python benchmarks/bench_passage_overhead.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

from threadpoolctl import threadpool_limits

from fe_frame import OutputPoint, Rayleigh, Scenario, SimplySupportedBeam, StructureModel
from fe_frame.codes.hslm import hslm_trains
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.solver.moving_load_run import axle_set, modal_model, run_moving_load
from fe_frame.time_grid import step_count


def _best(f, repeat: int) -> float:  # noqa: ANN001
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        for _ in range(10):
            f()
        best = min(best, (time.process_time() - t) / 10)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    threadpool_limits(1)
    beam = SimplySupportedBeam(20.0, NEVES_SECTION, 0.5)
    model = StructureModel.build(beam, Rayleigh(0.02))
    train = hslm_trains()["HSLM-A4"]
    sc = Scenario(beam, train, speed=70.0, dt=1e-3, outputs=(OutputPoint("mid", deck_x=10.0),), n_modes=8,
                  damping=Rayleigh(0.02), free_vibration=0.5)
    modal, _ = modal_model(sc, model)
    n_t = step_count(sc.duration(model.deck.length), sc.dt) + 1
    run = [(axle_set(train), sc.motion, n_t)]
    passage = _best(lambda: run_moving_load(sc, modal=modal), args.repeat)
    core = _best(lambda: next(modal.histories(run, sc.dt)), args.repeat)
    print(f"run_moving_load {passage * 1e3:.2f} ms per passage, its modal histories {core * 1e3:.2f} ms: "
          f"ratio {passage / core:.2f}")


if __name__ == "__main__":
    main()
