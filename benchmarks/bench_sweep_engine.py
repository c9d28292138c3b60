"""Benchmark: the sweep engine's cost per case beside the back end's own time.

The thesis's §2.3.1.3 force-series map on the 1-bay frame (ten 50 N forces, 50 speeds × 15 spacings =
750 moving-force cases, Δt = 0.15 ms, 22 modes; `scenarios.thesis.section_2_3_bay_frames`) and a coupled
sweep (10 moving oscillators over the §5.1 cracked frame, 10 speeds, the Exudyn back end), each run
serially in this process from an empty folder: the CPU time of `run_sweep` as a whole, of its back end
(the time spent inside `scenarios.backends.simulate_many`: integration, the `Result`s and their
plausibility check), of the table rows (`scenarios.sweep.case.case_row`: peaks, DMF, the
free-vibration spectrum) and of the engine around them per case: the plan (the cases' estimates), the
cases' scenarios, writing and reading the batch files, the table (CSV, NetCDF; xarray imported and one
NetCDF file written before: the imports, 2–3 s with the dask modules xarray's writer loads, are once per
process, not per sweep).

CPU time (`time.process_time`), BLAS on one thread; the load average is printed.

    PYTHONPATH=. python benchmarks/bench_sweep_engine.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

from scenarios import load_sweep, parse_sweep, run_sweep
from scenarios.sweep import case as sweep_case
from scenarios.sweep import engine, loop
from scenarios.sweep import table as engine_table
from scenarios.thesis.sweeps import toml_text

FORCE_MAP = {
    "structure": {"name": "table_2_1_frame_1_bay"},
    "train": {"loads": [50.0] * 10, "spacing": 1.0},
    "run": {"speed": 1.0, "dt": 0.00015, "free_vibration": 0.1, "n_modes": 22},
    "outputs": [{"name": "p1", "deck_x": 0.5}],
    "sweep": {"speed": [float(v) for v in range(1, 100, 2)],
              "spacing": [0.2, 0.4, 0.6, 0.62, 0.64, 0.66, 0.68, 0.7, 0.72, 0.74, 0.8, 1.0, 1.4, 1.8, 2.0],
              "options": {"static": "lumped", "fft_point": "p1", "spectrum_bins": 2}},
}


class _Timer:
    """Accumulated CPU time inside a function of a module (replaced for the run)."""

    def __init__(self, module, name: str, generator: bool = False) -> None:  # noqa: ANN001
        self.module, self.name, self.real, self.s = module, name, getattr(module, name), 0.0
        real = self.real

        def timed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
            t = time.process_time()
            try:
                return real(*args, **kwargs)
            finally:
                self.s += time.process_time() - t

        def timed_gen(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
            it = iter(real(*args, **kwargs))
            while True:
                t = time.process_time()
                try:
                    item = next(it)
                except StopIteration:
                    self.s += time.process_time() - t
                    return
                self.s += time.process_time() - t
                yield item

        setattr(module, name, timed_gen if generator else timed)

    def restore(self) -> None:
        setattr(self.module, self.name, self.real)


def report(label: str, sweep) -> None:  # noqa: ANN001
    d = Path(tempfile.mkdtemp(prefix="bench_engine_"))
    timers = {"back end": _Timer(sweep_case, "simulate_batch", generator=True), "rows": _Timer(sweep_case, "case_row"),
              "store writes": _Timer(loop, "write_batch"), "plan": _Timer(engine, "plan"),
              "store reads": _Timer(engine, "scan"), "table": _Timer(engine_table, "write_table")}
    try:
        t = time.process_time()
        s = run_sweep(sweep, d / "s", workers=1, progress=False)
        total = time.process_time() - t
    finally:
        for tm in timers.values():
            tm.restore()
        shutil.rmtree(d)
    n = s.n_cases
    assert s.n_ok == n, s
    parts = {k: v.s for k, v in timers.items()}
    engine_s = total - parts["back end"] - parts["rows"]
    print(f"{label}: {n} cases, run_sweep {total:.2f} s CPU = back end {parts['back end']:.2f} s "
          f"({parts['back end'] / n * 1e3:.2f} ms per case) + table rows {parts['rows']:.2f} s "
          f"({parts['rows'] / n * 1e3:.2f} ms per case) + the engine {engine_s:.2f} s ({engine_s / n * 1e3:.2f} ms "
          f"per case: " + ", ".join(f"{k} {parts[k] / n * 1e3:.2f}" for k in ("plan", "store writes", "store reads",
                                                                              "table"))
          + f" ms); engine / back end {engine_s / parts['back end']:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer speeds")
    args = parser.parse_args()
    threadpool_limits(1)
    import xarray  # once per process (1-2 s), not per sweep: the table's NetCDF writer

    # Its first file imports dask and distributed (0.7 s), once per process too.
    xarray.Dataset({"x": ("i", [0.0])}).to_netcdf(engine="scipy")
    print(f"load average {os.getloadavg()[0]:.2f}")
    data = dict(FORCE_MAP)
    if args.quick:
        data = {**data, "sweep": {**data["sweep"], "speed": data["sweep"]["speed"][::5]}}
    report("§2.3.1.3 force-series map, 1 bay (modal fast path)", parse_sweep(toml_text({"name": "map", **data})))
    sweeps = Path(__file__).resolve().parents[1] / "scenarios" / "data" / "sweeps"
    coupled = load_sweep(sweeps / "thesis_5_1_cracked_frame_1_bay.toml")
    coupled = parse_sweep(coupled.text.replace("speed = {start = 2.0, stop = 100.0, step = 2.0}",
                                               "speed = {start = 10.0, stop = 100.0, step = 10.0}")
                          .replace("crack_point = {start = 1, stop = 21, step = 1}", "crack_point = 11"))
    report("§5.1 ten oscillators, 10 speeds (Exudyn)", coupled.with_constant("backend", "exudyn"))


if __name__ == "__main__":
    main()
