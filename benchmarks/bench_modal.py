"""Benchmark of the modal analysis: first 20 modes of a 10-bay × 5-storey frame.

The frame has 25 m members (the viaduct section of Table 4.2); the reference case uses
0.5 m elements, and coarser and finer meshes of the same frame show how the cost grows.
For each mesh: wall time of meshing + assembly and of the sparse shift-invert eigensolver
(`fe_frame.fem.modal.solve_modes`, method="sparse"), best of ``--repeat`` runs; the ratio of
each to a baseline measured in the same process (a dense LAPACK ``eigh`` of the coarsest
mesh); and the fitted exponent p of time ∝ (free DOFs)^p.

    python benchmarks/bench_modal.py [--repeat 3] [--sizes 5 2.5 1.25 0.5 0.25 0.125]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence

import numpy as np

from fe_frame import PlaneFrame, mesh_structure, solve_modes
from fe_frame.fem.assembly import assemble
from fe_frame.fem.structure_library import VIADUCT_SECTION

BAYS, STOREYS, MEMBER = 10, 5, 25.0
N_MODES = 20
REFERENCE_ELEMENT_SIZE = 0.5


def frame(element_size: float) -> PlaneFrame:
    """The 10-bay × 5-storey frame of 25 m members with ``element_size`` [m] elements."""
    return PlaneFrame.regular(bays=BAYS, storeys=STOREYS, bay_length=MEMBER, storey_height=MEMBER,
                              section=VIADUCT_SECTION, element_size=element_size)


def best_time(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Smallest wall time [s] of ``repeat`` calls, and the last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def fit_exponent(n: Sequence[float], t: Sequence[float]) -> float:
    """Least-squares slope of log t against log n."""
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per case, best kept (default 3)")
    parser.add_argument("--sizes", type=float, nargs="+", default=[5.0, 2.5, 1.25, 0.5, 0.25, 0.125],
                        help="element sizes [m], coarsest first (default 5 2.5 1.25 0.5 0.25 0.125)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")
    sizes = sorted(args.sizes, reverse=True)

    coarse = assemble(mesh_structure(frame(sizes[0])))
    t_base, base_modes = best_time(lambda: solve_modes(coarse, N_MODES, method="dense"), args.repeat)
    print(f"{BAYS}-bay × {STOREYS}-storey frame, {MEMBER:g} m members, first {N_MODES} modes")
    print(f"baseline: dense eigh, {sizes[0]:g} m elements, {coarse.dofs.n_free} free DOFs: {t_base:.3f} s\n")
    head = (f"{'h [m]':>6} {'elements':>8} {'free DOFs':>9} {'assemble [s]':>12} {'solve [s]':>10} "
            f"{'solve/base':>10} {'f1 [Hz]':>9} {'f20 [Hz]':>9}")
    print(head)
    rows = []
    for h in sizes:
        t_asm, system = best_time(lambda h=h: assemble(mesh_structure(frame(h))), args.repeat)
        t_solve, modes = best_time(lambda s=system: solve_modes(s, N_MODES, method="sparse"), args.repeat)
        f = modes.frequencies_hz
        rows.append((h, system.dofs.n_free, t_asm, t_solve))
        n_el = mesh_structure(frame(h)).n_elements
        mark = "  <- reference case" if abs(h - REFERENCE_ELEMENT_SIZE) < 1e-12 else ""
        print(f"{h:>6g} {n_el:>8} {system.dofs.n_free:>9} {t_asm:>12.3f} {t_solve:>10.3f} "
              f"{t_solve / t_base:>10.3f} {f[0]:>9.5f} {f[-1]:>9.5f}{mark}")
        if h == sizes[0]:
            dev = np.abs(modes.omega / base_modes.omega - 1).max()
            print(f"{'':>6} sparse vs dense on this mesh: max relative difference {dev:.1e}")
    if len(rows) >= 2:
        n = [r[1] for r in rows]
        print(f"\ngrowth with free DOFs: solve ∝ N^{fit_exponent(n, [r[3] for r in rows]):.2f}, "
              f"assembly ∝ N^{fit_exponent(n, [r[2] for r in rows]):.2f}, "
              f"total ∝ N^{fit_exponent(n, [r[2] + r[3] for r in rows]):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
