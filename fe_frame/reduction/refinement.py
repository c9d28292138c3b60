"""Step 3 of the reduction rule: grow the start basis until every estimated error is within the tolerance.

From the start (`fe_frame.reduction.start_bases`), each method grows its basis one step at a time
and the error of each quantity is estimated on the grown basis (`fe_frame.reduction.truncation`):

- "modal": the normal modes up to `GROWTH` times the highest kept frequency (at least one more);
- "static-correction": more static residual vectors (half as many again, at least two), and when
  they stop helping, the band of normal modes up to `GROWTH` times its top;
- "craig-bampton": the boundary's deck nodes from n to 2n − 1, and the fixed-interface modes up
  to `GROWTH` times their top, in turn;
- "cms": the fixed-interface modes of every substructure up to `GROWTH` times the cut-off.

The first basis whose every estimate is within the tolerance is kept. Growth stops at the
highest frequency the time step resolves (normal and fixed-interface modes; static shapes
answer quasi-statically and are not limited) and after `MAX_STEPS` steps; the basis with the
smallest worst estimate is then kept, and the selection says that the tolerance was not met.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator

import numpy as np

from fe_frame.fem.modal import Modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel, deck_boundary_dofs, modal_reduction
from fe_frame.reduction.selection_result import ErrorEstimate, ModeSelection, worst_relative
from fe_frame.reduction.start_bases import craig_bampton_up_to
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction

#: Each growth step raises the top kept frequency by this factor [-].
GROWTH = 1.25
#: Growth steps tried at most.
MAX_STEPS = 24

#: A grown basis: the reduced model and what was added, in words.
Step = tuple[ReducedModel, str]


def _hz(reduced: ReducedModel) -> float:
    return float(reduced.omega.max() / (2 * np.pi))


def grow_modal(model: StructureModel, modes: Modes, keep: np.ndarray, f_max: float) -> Iterator[Step]:
    """Normal modes up to ever higher frequencies (at most ``f_max`` [Hz]), from the 0-based ``keep``."""
    f = modes.frequencies_hz
    keep = np.asarray(keep, dtype=int)
    while True:
        rest = np.setdiff1d(np.flatnonzero(f <= f_max), keep)
        if rest.size == 0:
            return
        top = GROWTH * float(f[keep].max()) if keep.size else float(f[rest[0]])
        add = rest[f[rest] <= top]
        if add.size == 0:
            add = rest[:1]
        keep = np.union1d(keep, add)
        yield (modal_reduction(model.system, model.deck, modes, keep, model.damping),
               f"{keep.size} modes up to {f[keep].max():.4g} Hz")


def grow_static_correction(model: StructureModel, modes: Modes, cases: StaticLoadCases, keep: np.ndarray,
                           n_vectors: int, f_max: float) -> Iterator[Step]:
    """More static vectors, then more normal modes (with as many vectors), up to ``f_max`` [Hz] for the modes."""
    f = modes.frequencies_hz
    keep = np.asarray(keep, dtype=int)
    n_vec = int(n_vectors)
    rank = cases.F.shape[1]
    grow_vectors = True
    while True:
        if grow_vectors and n_vec < rank:
            n_vec = min(rank, n_vec + max(2, n_vec // 2))
        else:
            rest = np.setdiff1d(np.flatnonzero(f <= f_max), keep)
            if rest.size == 0:
                return
            add = rest[f[rest] <= GROWTH * float(f[keep].max())]
            keep = np.union1d(keep, add if add.size else rest[:1])
        grow_vectors = not grow_vectors
        base = modal_reduction(model.system, model.deck, modes, keep, model.damping)
        red = static_correction(model, base, cases, n_vec)
        red = dataclasses.replace(red, dynamic_hz=_hz(base))
        yield red, f"{keep.size} modes up to {f[keep].max():.4g} Hz + {red.n - base.n} static vectors"


def grow_craig_bampton(model: StructureModel, n_points: int, f_lim: float, f_max: float) -> Iterator[Step]:
    """More boundary deck nodes and fixed-interface modes up to higher frequencies (at most ``f_max`` [Hz])."""
    n_nodes = model.deck.elements.size + 1
    n_pts, top = int(n_points), float(f_lim)
    for k in range(2 * MAX_STEPS):
        if k % 2 == 0 and n_pts < n_nodes:
            n_pts = min(2 * n_pts - 1, n_nodes)
        elif top < f_max:
            top = min(GROWTH * top, f_max)
        elif n_pts >= n_nodes:
            return
        boundary = deck_boundary_dofs(model.deck, n_pts)
        red, n_fixed = craig_bampton_up_to(model, boundary, top)
        yield (dataclasses.replace(red, dynamic_hz=top),
               f"u_y of {boundary.size} deck nodes + {n_fixed} fixed-interface modes <= {top:.4g} Hz")


def refine(start: ModeSelection, steps: Iterator[Step], estimate: Callable[[ReducedModel], dict[str, ErrorEstimate]],
           tolerance: float, cases: StaticLoadCases) -> tuple[ModeSelection, bool]:
    """The first basis of ``start`` and then ``steps`` whose every estimate is within ``tolerance``.

    Returns the selection (its ``estimates`` filled, its rule extended by what was added) and whether
    the tolerance was met; if not, the basis with the smallest worst estimate.
    """
    best = (start.reduced_model, "", estimate(start.reduced_model))
    if worst_relative(best[2]) <= tolerance:
        return _with(start, *best, tolerance, cases), True
    for k, (red, what) in enumerate(steps):
        est = estimate(red)
        if worst_relative(est) < worst_relative(best[2]):
            best = (red, what, est)
        if worst_relative(est) <= tolerance:
            return _with(start, red, what, est, tolerance, cases), True
        if k + 1 >= MAX_STEPS:
            break
    return _with(start, *best, tolerance, cases), False


def _with(start: ModeSelection, red: ReducedModel, what: str, est: dict[str, ErrorEstimate],
          tolerance: float, cases: StaticLoadCases) -> ModeSelection:
    worst = worst_relative(est)
    words = ", ".join(f"{q.replace('_', ' ')} {100 * e.relative:.2g} %" for q, e in est.items()
                      if np.isfinite(e.relative))
    grown = f"; grown by the error estimate to {what}" if what else ""
    rule = f"{start.rule}{grown}; estimated errors: {words} (tolerance {100 * tolerance:.2g} %)"
    numbers = red.mode_numbers if red.kind in ("modal", "static-correction") else start.mode_numbers
    n_extra = red.n - numbers.size if red.kind in ("modal", "static-correction") else start.n_extra
    eps = start.static_residual if red is start.reduced_model else cases.residual(red)
    return dataclasses.replace(start, reduced_model=red, n_modes=red.n, rule=rule, estimated_error=worst,
                               mode_numbers=np.asarray(numbers), n_extra=int(n_extra), estimates=est,
                               tolerance=tolerance, static_residual=eps)
