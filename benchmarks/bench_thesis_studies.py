"""Benchmark: the thesis's moving-force studies §2.3 and §2.4 as ``vsi study`` runs them, wall and CPU.

Each study runs in a fresh process (``python -m scenarios.cli.main study NAME --out DIR --workers N``)
from an empty folder, as a user runs it: its wall time, its CPU time (the process and its worker
processes), the cases of its sweeps (from their ``manifest.json``) and the milliseconds per case;
the load average before and after each run is printed beside it (the machine is shared: a load above
its core count stretches the wall time, and the CPU time somewhat too).

With ``--baseline DIR`` (another checkout of the package, e.g. ``git worktree add /tmp/base main``)
the same studies run on that code too, alternating with this one ``--repeat`` times, and the
ratios of the fastest runs are printed: both sides see the same load. Without it the figures are
those of the reference measurement below (the code before the sweep engine wrote its table from
memory and the modal recursion summed the outputs mode by mode).

Against the code before a sweep's workers left the filtered accelerations out of the plausibility
check (and before the other changes listed in the changelog beside it), alternating on a shared machine
at load averages 2.4–4.8 on 2 cores, 2 workers: CPU 0.76–1.01 × for §2.3 and 0.75–0.97 × for §2.4 (4
pairs each, with 1 worker 0.85 × and 0.99 ×), the outputs identical (`compare_study_outputs.py`: largest
relative change 0, every PNG the same bytes). Wall times at that load are not a measure.

    PYTHONPATH=. python benchmarks/bench_thesis_studies.py [--studies 2.3 2.4] [--workers 2]
        [--baseline DIR] [--repeat 1] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Wall times [s] of the studies in ``vsi report thesis`` with 2 workers before this code (11,267 cases).
REFERENCE_WALL_S = {"2.3": 41.6, "2.4": 31.3}


def run_study(code: Path, name: str, out: Path, workers: int) -> dict[str, float]:
    """Wall and CPU [s] of ``vsi study name`` on the package at ``code``, its cases and the load around it."""
    env = {**os.environ, "PYTHONPATH": str(code)}
    load0 = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "scenarios.cli.main", "study", name, "--out", str(out),
                           "--workers", str(workers)], cwd=code, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"vsi study {name} on {code} failed:\n{proc.stderr[-2000:]}")
    cases = sum(json.loads(m.read_text())["n_cases"] for m in (out / "sweeps").glob("*/manifest.json"))
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return {"wall": wall, "cpu": cpu, "cases": cases, "load0": load0, "load1": os.getloadavg()[0]}


def line(label: str, name: str, r: dict[str, float]) -> str:
    n = r["cases"]
    return (f"{label:9s} §{name}: {n:6d} cases, wall {r['wall']:6.1f} s ({r['wall'] / n * 1e3:.2f} ms "
            f"per case), CPU {r['cpu']:6.1f} s ({r['cpu'] / n * 1e3:.2f} ms per case), load average "
            f"{r['load0']:.2f} -> {r['load1']:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--studies", nargs="+", default=["2.3", "2.4"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--baseline", type=Path, help="another checkout to run the same studies on, alternating")
    parser.add_argument("--repeat", type=int, default=1, help="runs per side (the fastest counts)")
    parser.add_argument("--keep", type=Path, help="keep the output folders here (<side>/<study>)")
    args = parser.parse_args()
    sides = {"this": ROOT} | ({"baseline": args.baseline.resolve()} if args.baseline else {})
    work = Path(tempfile.mkdtemp(prefix="bench_studies_"))
    best: dict[tuple[str, str], dict[str, float]] = {}
    try:
        for rep in range(args.repeat):
            for name in args.studies:
                for side, code in sides.items():
                    out = work / f"{side}_{rep}" / name
                    r = run_study(code, name, out, args.workers)
                    print(line(side, name, r), flush=True)
                    key = (side, name)
                    if key not in best or r["wall"] < best[key]["wall"]:
                        best[key] = r
                        if args.keep is not None:
                            dest = args.keep / side / name
                            shutil.rmtree(dest, ignore_errors=True)
                            shutil.copytree(out, dest)
                    shutil.rmtree(out)
        total = {side: sum(best[(side, n)]["wall"] for n in args.studies) for side in sides}
        cpu = {side: sum(best[(side, n)]["cpu"] for n in args.studies) for side in sides}
        parts = " + ".join(f"{best['this', n]['wall']:.1f}" for n in args.studies)
        print(f"this code: {parts} = {total['this']:.1f} s wall, {cpu['this']:.1f} s CPU with {args.workers} workers")
        if args.baseline:
            for n in args.studies:
                b, t = best[("baseline", n)], best[("this", n)]
                print(f"§{n}: wall {t['wall'] / b['wall']:.2f} x, CPU {t['cpu'] / b['cpu']:.2f} x the baseline's")
            print(f"both: wall {total['this'] / total['baseline']:.2f} x, CPU {cpu['this'] / cpu['baseline']:.2f} x")
        else:
            ref = sum(REFERENCE_WALL_S.get(n, float("nan")) for n in args.studies)
            print(f"reference (before, `vsi report thesis`, 2 workers): {ref:.1f} s wall; this / reference "
                  f"{total['this'] / ref:.2f}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
