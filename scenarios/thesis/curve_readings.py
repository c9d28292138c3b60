"""Readings of response curves the thesis studies share: peaks in a time window, the flat stretch
around an extremum, the extremum inside a window around a formula's value.
"""

from __future__ import annotations

import math

import numpy as np


def window_peak(t: np.ndarray, u: np.ndarray, t0: float, t1: float) -> float:
    """max |u| over t0 ≤ t ≤ t1 [s]; ``t`` and ``u`` shape (n_t,)."""
    t = np.asarray(t)
    on = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    return float(np.max(np.abs(np.asarray(u)[on])))


def plateau(x: np.ndarray, y: np.ndarray, share: float = 0.02, *, kind: str = "max") -> tuple[float, float]:
    """(first, last) x of the contiguous stretch around the extremum of y that stays within ``share`` of it.

    ``kind`` "max": y ≥ (1 − share)·max y; "min": y ≤ (1 + share)·min y (y > 0). ``x``, ``y`` shape (n,), x ascending.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if kind == "max":
        k = int(np.nanargmax(y))
        inside = y >= (1.0 - share) * y[k]
    elif kind == "min":
        k = int(np.nanargmin(y))
        inside = y <= (1.0 + share) * y[k]
    else:
        raise ValueError(f"kind must be 'max' or 'min', got {kind!r}")
    lo = hi = k
    while lo > 0 and inside[lo - 1]:
        lo -= 1
    while hi < y.size - 1 and inside[hi + 1]:
        hi += 1
    return float(x[lo]), float(x[hi])


def windowed_extremum(x: np.ndarray, y: np.ndarray, centre: float, window: float, *, kind: str) -> float:
    """x of the largest (``kind`` "max") or smallest ("min") y with |x − centre| ≤ window·centre; NaN if none."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    inside = (np.abs(x - centre) <= window * centre) & np.isfinite(y)
    if not np.any(inside):
        return math.nan
    idx = np.flatnonzero(inside)
    k = idx[np.argmax(y[idx])] if kind == "max" else idx[np.argmin(y[idx])]
    return float(x[k])


