"""Sweep throughput (serial vs local processes) and memory over a 10,000-case sweep.

Run from the repository root::

    PYTHONPATH=. python benchmarks/bench_sweep.py            # everything (~6 min on 2 idle cores)
    PYTHONPATH=. python benchmarks/bench_sweep.py --quick    # smaller sweeps

1. Throughput: the same sweep of moving-force cases on the Table 3.1 beam run serially
   in this process (the baseline) and on 2 worker processes; cases per second and the
   ratio to the baseline, for tiny cases (~10 ms, where hand-over costs show) and for
   cases of ~0.1 s.
2. Memory: 10,000 cases (100 speeds × 100 force spacings, by superposition: 100
   single-force runs) run serially in this process; resident set size (from
   /proc/self/statm) and Python heap (tracemalloc) every 1,000 cases, and their growth.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
import tracemalloc
from pathlib import Path

from scenarios import parse_sweep, run_sweep

BEAM = """
name = "{name}"
[structure]
name = "neves_beam"
[train]
loads = {loads}
spacing = 3.0
[run]
speed = 20.0
dt = {dt}
free_vibration = 0.5
[[outputs]]
name = "mid"
deck_x = 12.5
[sweep]
{axes}
[sweep.options]
superposition = "{superposition}"
"""


def _sweep(name: str, axes: str, *, loads: str = "[60822.0]", dt: float = 0.01, superposition: str = "off"):  # noqa: ANN202
    return parse_sweep(BEAM.format(name=name, axes=axes, loads=loads, dt=dt, superposition=superposition))


def _rss_mib() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def throughput(n_cases: int) -> None:
    print(f"1. throughput (cases/s; ratio to the serial baseline in this process; {os.cpu_count()} cores)")
    for label, loads, dt in (("tiny cases (1 force, ~75 steps)", "[60822.0]", 0.01),
                             ("0.1 s cases (5 forces, ~750 steps)", "[60822.0, 60822.0, 60822.0, 60822.0, 60822.0]",
                              0.002)):
        axes = f"speed = {{start = 10.0, stop = {10.0 + 0.1 * (n_cases - 1):.1f}, step = 0.1}}"
        sweep = _sweep("throughput", axes, loads=loads, dt=dt)
        rates = {}
        for workers in (1, 2):
            d = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
            t0 = time.perf_counter()
            s = run_sweep(sweep, d, workers=workers, progress=False)
            wall = time.perf_counter() - t0
            assert s.n_ok == n_cases, s
            rates[workers] = n_cases / wall
            shutil.rmtree(d)
        print(f"   {label:<40} serial {rates[1]:7.1f}/s   2 workers {rates[2]:7.1f}/s   "
              f"ratio {rates[2] / rates[1]:.2f}")


def memory(n_speeds: int, n_spacings: int) -> None:
    n = n_speeds * n_spacings
    print(f"2. memory over a sweep of {n} cases ({n_speeds} speeds × {n_spacings} spacings, superposition, serial)")
    axes = (f"speed = {{start = 10.0, stop = {10.0 + n_speeds - 1:.1f}, step = 1.0}}\n"
            f"spacing = {{start = 0.5, stop = {0.5 * n_spacings:.1f}, step = 0.5}}")
    sweep = _sweep("memory", axes, loads="[60822.0, 60822.0, 60822.0, 60822.0, 60822.0]", superposition="auto")
    d = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    samples: list[tuple[int, float, float]] = []
    count = 0
    every = max(1, n // 10)
    tracemalloc.start()

    def on_record(_rec: dict) -> None:
        nonlocal count
        count += 1
        if count % every == 0:
            samples.append((count, _rss_mib(), tracemalloc.get_traced_memory()[0] / 2**20))

    t0 = time.perf_counter()
    s = run_sweep(sweep, d, workers=1, progress=False, on_record=on_record)
    wall = time.perf_counter() - t0
    heap_end = tracemalloc.get_traced_memory()[0] / 2**20
    tracemalloc.stop()
    assert s.n_ok == n, s
    print(f"   {n} cases in {wall:.1f} s ({n / wall:.0f} cases/s); table written at the end")
    print("   cases    RSS [MiB]   Python heap [MiB]")
    for c, rss, heap in samples:
        print(f"   {c:6d}   {rss:9.1f}   {heap:9.2f}")
    (c0, r0, h0), (c1, r1, h1) = samples[0], samples[-1]
    print(f"   growth from case {c0} to {c1}: RSS {r1 - r0:+.1f} MiB, heap {h1 - h0:+.2f} MiB "
          f"({(h1 - h0) * 2**20 / (c1 - c0):.0f} B/case); heap after the table: {heap_end:.1f} MiB")
    shutil.rmtree(d)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="100 throughput cases, 2,000 memory cases")
    parser.add_argument("--only", choices=("throughput", "memory"), default=None, help="run one part only")
    args = parser.parse_args()
    if args.only != "memory":
        throughput(100 if args.quick else 200)
    if args.only != "throughput":
        memory(40 if args.quick else 100, 50 if args.quick else 100)


if __name__ == "__main__":
    main()
