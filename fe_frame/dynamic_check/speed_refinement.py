"""Refining an EN 1991-2 check's speed grid around each train's resonance peaks.

A peak of the deck acceleration over speed is as sharp as the damping is low: on a 5 km/h
grid the largest value is where the grid happens to fall, and the curve is drawn with a kink.
`refine` bisects the grid around the resonance peaks of one train's curve: each level adds the
speeds half-way from the largest value to its neighbours (5 → 2.5 → 1.25 → … km/h), so the true
maximum stays bracketed. Once the spacing there is down to `MIN_SPACING` of the grid's (the
curve may hold two close peaks on the grid's scale), it stops when `peak_bound` — the most the
curve can rise between the samples if it is concave around its peak, from the slopes of the
samples on either side — is less than ``rel_tol`` above the largest value. The first level
bisects around every strong peak (local maxima of at least `PEAK_SHARE` of the largest, at
most `MAX_PEAKS`), the later ones around the largest. Speeds stay within the check's range
[start, 1.2 × line speed] (EN 1991-2 §6.4.6.2(1)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Local maxima of at least this share of a train's largest value get the first level.
PEAK_SHARE = 0.7
#: At most this many peaks per train get the first level.
MAX_PEAKS = 3
#: Refinement goes on at least until the spacing at the peak is this fraction of the grid's.
MIN_SPACING = 1 / 8


@dataclass(frozen=True)
class Refinement:
    """What `refine` added to one train's curve.

    Attributes
    ----------
    speeds_kmh : ndarray, shape (n_r,)
        The added speeds [km/h], in the order they were run.
    rows : tuple of ndarray
        What ``peaks_at`` returned for them, each array's first axis over ``speeds_kmh``.
    peak_changes : tuple of float
        Relative change of the train's largest value by each level [-].
    remaining : float
        `peak_bound` of the final samples: the most the largest value may still be short of the
        curve's maximum (relative) [-]; NaN where it cannot be bounded (at an end of the range).
    """

    speeds_kmh: np.ndarray
    rows: tuple[np.ndarray, ...]
    peak_changes: tuple[float, ...]
    remaining: float = float("nan")


def peak_indices(values: np.ndarray, *, share: float = PEAK_SHARE, n_max: int = MAX_PEAKS) -> np.ndarray:
    """Indices of the local maxima of ``values`` (ends included) of at least ``share`` × max, largest first."""
    v = np.asarray(values, dtype=float)
    if v.size == 0 or not np.any(np.isfinite(v)):
        return np.zeros(0, dtype=int)
    padded = np.concatenate([[-np.inf], np.nan_to_num(v, nan=-np.inf), [-np.inf]])
    is_max = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:]) & (v >= share * np.nanmax(v))
    idx = np.flatnonzero(is_max)
    return idx[np.argsort(-v[idx], kind="stable")][:n_max]


def _line(x0: float, y0: float, x1: float, y1: float, x: np.ndarray) -> np.ndarray:
    return y0 + (y1 - y0) / (x1 - x0) * (np.asarray(x) - x0)


def peak_bound(speeds: np.ndarray, values: np.ndarray) -> float:
    """How far above the largest of ``values`` a concave curve through the samples can rise (relative) [-].

    Between the largest sample k and a neighbour, a concave curve lies below the secants of the
    two sample pairs outside that interval, extended into it; the bound is the highest point of
    the lower of the two lines. NaN when the largest sample has fewer than two samples on a side.
    """
    order = np.argsort(speeds, kind="stable")
    x, y = np.asarray(speeds, dtype=float)[order], np.asarray(values, dtype=float)[order]
    k = int(np.nanargmax(y))
    if k < 2 or k > x.size - 3 or y[k] <= 0:
        return float("nan")
    top = y[k]
    for a, b in ((k - 1, k), (k, k + 1)):  # the intervals either side of the largest sample
        grid = np.linspace(x[a], x[b], 65)
        left = _line(x[a - 1], y[a - 1], x[a], y[a], grid)  # secant from the left, extended right
        right = _line(x[b], y[b], x[b + 1], y[b + 1], grid)  # secant from the right, extended left
        top = max(top, float(np.max(np.minimum(left, right))))
    return float(top / y[k] - 1.0)


def refine(
    speeds_kmh: np.ndarray,
    values: np.ndarray,
    peaks_at: Callable[[np.ndarray], tuple[np.ndarray, ...]],
    *,
    step_kmh: float,
    rel_tol: float = 1e-3,
    levels: int = 8,
) -> Refinement:
    """Refine one train's curve ``values`` over ``speeds_kmh`` around its peaks (module docstring).

    Parameters
    ----------
    speeds_kmh, values : ndarray, shape (n_v,)
        The check's speeds [km/h] and the train's peak deck acceleration there [m/s²].
    peaks_at : callable(speeds_kmh) -> tuple of ndarray
        Runs the train at the given speeds; the first array is the value refined on, shape (n,).
    step_kmh : float
        The grid's spacing [km/h].
    rel_tol : float
        Refinement stops once `peak_bound` is below this (relative).
    levels : int
        At most this many levels (the spacing near the peak ends at ``step_kmh`` / 2**levels).
    """
    v = np.asarray(speeds_kmh, dtype=float)
    have_v, have_a = v.copy(), np.asarray(values, dtype=float).copy()
    added: list[np.ndarray] = []
    rows: list[tuple[np.ndarray, ...]] = []
    changes: list[float] = []
    centres = v[peak_indices(have_a)]
    for level in range(levels):
        order = np.argsort(have_v, kind="stable")
        sv = have_v[order]
        new = []
        for c in centres:
            k = int(np.searchsorted(sv, c))
            new += [0.5 * (sv[k - 1] + c)] if k > 0 else []
            new += [0.5 * (c + sv[k + 1])] if k < sv.size - 1 else []
        new = np.unique(np.round(new, 9))
        new = new[np.min(np.abs(new[:, None] - have_v[None, :]), axis=1) > 1e-9] if new.size else new
        if new.size == 0:
            break
        out = tuple(np.asarray(a) for a in peaks_at(new))
        before = float(np.nanmax(have_a))
        have_v, have_a = np.concatenate([have_v, new]), np.concatenate([have_a, out[0]])
        added.append(new)
        rows.append(out)
        changes.append(float(np.nanmax(have_a)) / before - 1.0 if before > 0 else 0.0)
        bound = peak_bound(have_v, have_a)
        fine = level + 1 >= np.log2(1 / MIN_SPACING) - 1e-9
        if fine and ((bound < rel_tol) if np.isfinite(bound) else (abs(changes[-1]) < rel_tol)):
            break
        centres = have_v[[int(np.nanargmax(have_a))]]
    remaining = peak_bound(have_v, have_a)
    if not added:
        return Refinement(np.zeros(0), (), (), remaining)
    n_rows = len(rows[0])
    return Refinement(np.concatenate(added), tuple(np.concatenate([r[k] for r in rows]) for k in range(n_rows)),
                      tuple(changes), remaining)
