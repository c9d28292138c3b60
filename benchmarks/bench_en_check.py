"""Benchmark: where the time of `vsi check --trains hslm` on the built-in default goes, part by part.

The built-in check (the thesis's 3-bay viaduct, 36 modes up to 30 Hz, HSLM-A1…A10 at 29 speeds
100 … 240 km/h, refined around each train's peaks) runs in this process, once per route:

* ``now``: the check as it runs (`CheckSettings` defaults);
* ``old``: the fast path as it ran before its own time step, at the vehicle-model step of
  40 steps per period and without the impulse matching of the axles' steps onto the deck's
  ends (`fe_frame.vehicles.wheel_kinematics.end_impulse_loads`): the same code otherwise.

Each part's wall time (and CPU time of this process) is printed: modes (`solved_basis`), static
maxima, the grid (290 passages on the fast path), the refinement, plots and report (matplotlib
imported beforehand: `vsi check` has it by then, its plotting process
`scenarios.plotting.plotting_process` imports it while the command starts). The workers'
CPU is counted once the pool has ended (``workers`` > 1: the grid and the refinement share it).
Then the command end to end as a user runs it (a subprocess from an empty folder: imports, pool,
plots included), the import of the command alone and ``vsi --help``. ``--compare DIR`` runs the
command end to end alternately from this tree and from DIR (another tree of the project, e.g.
``git -C /work/main archive <commit> | tar -x -C DIR``), ``--repeat`` times each, and prints the
ratios of wall and CPU time: other work on the machine then loads both sides alike. The load
average is printed beside every figure; run it on a quiet machine.

Measured (2 cores, other work running, load average 3.3-3.9, three alternated pairs): CPU of the
command 8.7-10.7 s against 10.8-13.4 s before the block recursion, lazy imports and plotting
process (ratio ~0.8); import of the command 0.9-1.1 s against 1.8-2.4 s.
With the modal loads summed on the deck's DOFs (`fe_frame.vehicles.wheel_kinematics.axle_loads_at`)
and the filter writing into the FFT's buffer: the grid's 290 passages in one process 15.2-16.6 ms
each against 17.5-18.8 ms (CPU, three alternated pairs, load 2.5-2.8: ratio 0.87-0.89); end to end
the command's CPU ratio was 0.85-1.00 against that tree and 0.66-0.92 against the one before the
block recursion (load 2.9-4.2: the command's own share of the gain, ~8 %, is within that noise).

    PYTHONPATH=. python benchmarks/bench_en_check.py [--workers 2] [--skip-old] [--repeat 1] [--compare DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

import fe_frame.dynamic_check.en1991_sweep as sweep
import scenarios.check.en1991_check as check
from fe_frame.fem import model_cache
from fe_frame.parallel import limit_blas_threads, retain_freed_memory
from scenarios.files.scenario_file import load_scenario

ROOT = Path(__file__).resolve().parents[1]
PLOTTING = "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot"
HELP = "import sys, runpy; sys.argv = ['vsi', '--help']; runpy.run_module('scenarios.cli.main', run_name='__main__')"
PARTS = (("solved_basis", "modes"), ("static_maximum", "static maxima"), ("_refined_curves", "refinement"))


def load() -> str:
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class Timers:
    """Wall and CPU (this process) per part, by wrapping the module functions that do each part.

    The fast path's calls made inside the refinement count as the refinement's, not the grid's.
    """

    def __init__(self) -> None:
        self.wall: dict[str, float] = defaultdict(float)
        self.cpu: dict[str, float] = defaultdict(float)
        self.refining = False
        self._saved: list[tuple[object, str, object]] = []

    def wrap(self, module: object, name: str, label: str, replacement: object = None) -> None:
        real = getattr(module, name)
        inner = real if replacement is None else replacement

        def timed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
            counted = not (label == "grid" and self.refining)
            self.refining |= label == "refinement"
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                return inner(*args, **kwargs)
            finally:
                if label == "refinement":
                    self.refining = False
                if counted:
                    self.wall[label] += time.perf_counter() - t0
                    self.cpu[label] += time.process_time() - c0

        self._saved.append((module, name, real))
        setattr(module, name, timed)

    def restore(self) -> None:
        for module, name, real in reversed(self._saved):
            setattr(module, name, real)
        self._saved.clear()


def old_model(real):  # noqa: ANN001, ANN201
    """`MovingLoadModel` as the fast path built it before the impulse matching of the deck's ends."""
    def model(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        kwargs["match_end_impulses"] = False
        return real(*args, **kwargs)

    return model


def run_parts(route: str, workers: int, out: Path) -> tuple[dict, dict, float, float, object]:
    """One in-process check: ({part: wall}, {part: CPU}, total wall, total CPU with the workers', result)."""
    b = check.BUILTIN_CHECKS[check.DEFAULT_CHECK]
    scenario = load_scenario(b.scenario)
    settings = b.settings
    timers = Timers()
    if route == "old":
        settings = replace(settings, moving_force_steps_per_period=settings.steps_per_period)
        timers.wrap(sweep, "MovingLoadModel", "building the fast path", old_model(sweep.MovingLoadModel))
    model_cache.clear()  # the modes are solved in the part that solves them, not found in the cache
    for name, label in PARTS:
        timers.wrap(sweep, name, label)
    timers.wrap(sweep, "_moving_force_peaks", "grid")
    timers.wrap(check, "write_report", "plots and report")
    try:
        c_child = children_cpu()
        t0, c0 = time.perf_counter(), time.process_time()
        result = check.check_scenario(scenario, settings, trains="hslm", workers=workers, progress_bar=False)
        check.write_report(result, out, title=scenario.name, description="benchmark", structure=scenario.structure)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0 + children_cpu() - c_child
    finally:
        timers.restore()
    return dict(timers.wall), dict(timers.cpu), wall, cpu, result


def end_to_end(workers: int, root: Path = ROOT) -> tuple[float, float]:
    """(wall, CPU of the process and its workers) of ``vsi check --trains hslm`` from an empty folder,
    the project's code taken from ``root``."""
    env = dict(os.environ, PYTHONPATH=str(root))
    with tempfile.TemporaryDirectory() as d:
        c0 = children_cpu()
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "scenarios.cli.main", "check", "--trains", "hslm", "--out", "out",
                        "--no-progress", "--jobs", str(workers)], cwd=d, env=env, check=True, capture_output=True)
        return time.perf_counter() - t0, children_cpu() - c0


def import_time(statement: str) -> float:
    """Wall time [s] of a fresh interpreter running ``statement``."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", statement], env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def summary(result) -> str:  # noqa: ANN001
    a, i, v, _ = result.max_acceleration()
    dyn = max(result.curve_dynamic_factor(k).max() for k in range(len(result.train_names)))
    return (f"max a = {a:.4f} m/s² ({result.train_names[i]} at {v:g} km/h), max y_dyn/y_stat = {dyn:.4f}, "
            f"{result.metadata['n_runs']} + {result.metadata['n_refined_runs']} refined passages, "
            f"dt = {result.dt_moving_forces * 1e3:.3f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2, help="worker processes (1: in this process)")
    ap.add_argument("--skip-old", action="store_true", help="only the check as it runs now")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each route (the fastest is printed)")
    ap.add_argument("--compare", metavar="DIR", help="another tree of the project: end-to-end runs alternated with it")
    a = ap.parse_args()
    if a.compare:
        compare(Path(a.compare).resolve(), a.workers, a.repeat)
        return
    limit_blas_threads(1)  # as `vsi` does (scenarios.cli.main)
    retain_freed_memory()
    exec(PLOTTING)  # `vsi check` imports it while the runs go on: the plots' part is the drawing
    routes = ("now",) if a.skip_old else ("now", "old")
    labels = ("modes", "static maxima", "grid", "refinement", "plots and report")
    best: dict[str, tuple] = {}
    with tempfile.TemporaryDirectory() as d:
        for _ in range(a.repeat):
            for route in routes:  # alternated, so that both see the same load
                got = run_parts(route, a.workers, Path(d) / route)
                if route not in best or got[2] < best[route][2]:
                    best[route] = got
                print(f"  ran {route}: {got[2]:.2f} s wall ({load()})", flush=True)
    print(f"\n`vsi check --trains hslm` parts in this process, {a.workers} worker(s) [s]:")
    print(f"{'part':<18}" + "".join(f"{r + ' wall':>12}{r + ' cpu':>11}" for r in routes)
          + ("   old/now wall" if len(routes) == 2 else ""))
    for label in labels:
        row = f"{label:<18}"
        for r in routes:
            row += f"{best[r][0].get(label, 0.0):12.3f}{best[r][1].get(label, 0.0):11.3f}"
        if len(routes) == 2 and best["now"][0].get(label, 0.0) > 0:
            row += f"{best['old'][0].get(label, 0.0) / best['now'][0][label]:15.2f}"
        print(row)
    row = f"{'total':<18}" + "".join(f"{best[r][2]:12.3f}{best[r][3]:11.3f}" for r in routes)
    if len(routes) == 2:
        row += f"{best['old'][2] / best['now'][2]:15.2f}"
    print(row + "   (cpu: this process and its workers)")
    for r in routes:
        print(f"  {r}: {summary(best[r][4])}")
    if len(routes) == 2:
        old, now = best["old"][4], best["now"][4]
        rel = now.peak_acceleration / old.peak_acceleration - 1
        print(f"  grid peak accelerations now/old - 1: max |.| {np.abs(rel).max():.2%}, "
              f"rms {np.sqrt(np.mean(rel**2)):.2%}")
    print(f"\nimport scenarios.cli.check: {import_time('import scenarios.cli.check'):.2f} s ({load()})")
    print(f"import matplotlib.pyplot (Agg): {import_time(PLOTTING):.2f} s, in `vsi check`'s plotting process while "
          f"the command starts ({load()})")
    for w in sorted({1, a.workers}):
        wall, cpu = end_to_end(w)
        print(f"vsi check --trains hslm --jobs {w}, end to end: {wall:.2f} s wall, {cpu:.2f} s CPU ({load()})")
    print(f"vsi --help: {import_time(HELP):.2f} s ({load()})")


def compare(other: Path, workers: int, repeat: int) -> None:
    """End-to-end runs alternated between this tree and ``other``; their wall and CPU ratios."""
    rows = []
    for _ in range(repeat):
        for root in (ROOT, other):
            wall, cpu = end_to_end(workers, root)
            rows.append((root, wall, cpu))
            print(f"  {root}: {wall:.2f} s wall, {cpu:.2f} s CPU ({load()})", flush=True)
    this = [(w, c) for r, w, c in rows if r == ROOT]
    that = [(w, c) for r, w, c in rows if r == other]
    for label, k in (("wall", 0), ("CPU", 1)):
        ratios = [x[k] / y[k] for x, y in zip(this, that)]
        print(f"{label} this/other: " + ", ".join(f"{q:.2f}" for q in ratios)
              + f" (best {min(x[k] for x in this):.2f} s against {min(y[k] for y in that):.2f} s)")


if __name__ == "__main__":
    main()
