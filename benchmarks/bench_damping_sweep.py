"""A sweep over the damping ratio: the eigenproblem solved once (damping applied to the solved model)
against once per damping ratio (the model rebuilt for each, as a cache keyed by the damping did).

Run from the repository root::

    PYTHONPATH=. python benchmarks/bench_damping_sweep.py           # ~1 min on 2 idle cores
    PYTHONPATH=. python benchmarks/bench_damping_sweep.py --quick

1. Models: N damping ratios on one structure, `StructureModel.build(structure, damping)` for each
   (the baseline) against one `StructureModel.solve` and N `with_damping`; CPU seconds and ratio.
2. A sweep file with a ``zeta`` axis (moving forces on the modal fast path, one speed), run serially:
   the baseline's sweep worker keeps its models per (structure, damping), as it did before damping
   was applied to solved models (each damping ratio meshes and solves again); CPU seconds,
   eigen-solves and the ratio.

Both sides run alternately in this process, CPU time (`time.process_time`), best of ``--repeat``;
the load average is printed beside the ratios.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import fe_frame.fem.modal as modal
import scenarios.sweep.case as sweep_case
from fe_frame.fem import model_cache
from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import structure_by_name
from scenarios import parse_sweep, run_sweep

SWEEP = """name = "zeta_sweep"
[structure]
name = "{structure}"
[train]
loads = [60822.0, 60822.0, 60822.0, 60822.0, 60822.0]
spacing = 15.0
[run]
speed = 40.0
dt = 2e-3
free_vibration = 0.5
n_modes = 12
[damping]
type = "rayleigh"
zeta = 0.02
[[outputs]]
name = "mid"
deck_x = 15.0
[sweep]
zeta = {{start = 0.005, stop = 0.05, num = {n}}}
[sweep.options]
spectrum_bins = 0
"""

_SOLVES = {"n": 0}
_REAL = modal.lowest_eigenpairs


def _counting(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
    _SOLVES["n"] += 1
    return _REAL(*args, **kwargs)


def _cpu(fn) -> float:  # noqa: ANN001
    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def models(structure_name: str, zetas: list[float], repeat: int, element_size: float | None = None) -> None:
    structure = structure_by_name(structure_name)
    if element_size is not None:
        structure = replace(structure, element_size=element_size)
        structure_name += f" at {element_size:g} m elements"
    dampings = [Modal(z, 30) for z in zetas] + [Rayleigh(z) for z in zetas]

    def rebuilt() -> None:
        for d in dampings:
            StructureModel.build(structure, d, n_modes=30)

    def applied() -> None:
        base = StructureModel.solve(structure, 30)
        for d in dampings:
            base.with_damping(d)

    best = {"rebuilt": float("inf"), "applied": float("inf")}
    for _ in range(repeat):
        for name, fn in (("rebuilt", rebuilt), ("applied", applied)):
            best[name] = min(best[name], _cpu(fn))
    n_free = StructureModel.solve(structure, 1).system.dofs.n_free
    print(f"  {structure_name} ({n_free} free DOFs), {len(dampings)} dampings: rebuilt {best['rebuilt']:.3f} s, "
          f"applied {best['applied']:.3f} s, ratio {best['rebuilt'] / best['applied']:.1f}")


def sweep(structure_name: str, n: int, repeat: int) -> None:
    sw = parse_sweep(SWEEP.format(structure=structure_name, n=n))
    shared = sweep_case.structure_model
    best: dict[str, tuple[float, int]] = {}
    for _ in range(repeat):
        for name in ("re-solved per case", "solved once"):
            per_damping = lru_cache(maxsize=16)(lambda structure, damping=None: StructureModel.build(structure,
                                                                                                    damping))
            sweep_case.structure_model = per_damping if name == "re-solved per case" else shared
            out = Path(tempfile.mkdtemp(prefix="bench_zeta_"))
            model_cache.clear()
            _SOLVES["n"] = 0
            try:
                cpu = _cpu(lambda: run_sweep(sw, out, workers=1, progress=False))  # noqa: B023
            finally:
                sweep_case.structure_model = shared
                shutil.rmtree(out, ignore_errors=True)
            if name not in best or cpu < best[name][0]:
                best[name] = (cpu, _SOLVES["n"])
    (a, na), (b, nb) = best["re-solved per case"], best["solved once"]
    print(f"  {structure_name}, {n} damping ratios: re-solved per case {a:.3f} s ({na} eigen-solves), "
          f"solved once {b:.3f} s ({nb} eigen-solves), ratio {a / b:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    modal.lowest_eigenpairs = _counting
    repeat = 1 if args.quick else args.repeat
    zetas = [0.005, 0.01, 0.02, 0.03, 0.05]
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    print(f"1. models (CPU s, best of {repeat})")
    models("table_2_3_storey_frame_2", zetas, repeat)
    if not args.quick:
        models("table_4_2_viaduct_3_bay", zetas, repeat)
        models("table_4_2_viaduct_3_bay", zetas, repeat, element_size=0.25)  # 2511 DOFs: the sparse solver
    print(f"2. a sweep over zeta, serially (CPU s, best of {repeat})")
    sweep("table_2_3_storey_frame_2", 4 if args.quick else 10, repeat)
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")


if __name__ == "__main__":
    main()
