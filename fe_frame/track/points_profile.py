"""A rail profile through given points (x_j, r_j): measured, designed or read from a file.

r is upward positive (a bump lifts the wheel). Beyond its first and last points the rail goes
on level at the end heights.

Interpolation
-------------
* ``"cubic"``: the C² cubic spline with zero end slopes (``clamped``), so the profile joins the
  level rail beyond its ends with a continuous slope (r'' jumps there, by a finite amount).
* ``"linear"``: straight pieces between the points. At every point the slope jumps by Δs_j, so
  r'' holds a Dirac impulse Δs_j·δ(x − x_j): a wheel of mass m at speed V on a rail held to the
  wheel meets it as an impulse m·V·Δs_j on its contact force, its vertical velocity jumping by
  V·Δs_j. The profile smooths every corner over a length ``smoothing`` = ℓ set by the user: the
  slope passes from s_{j−1} to s_j along the quintic smoothstep S of `fe_frame.track.profiles` on
  [x_j − ℓ/2, x_j + ℓ/2], so r is C² (r'' = Δs_j·S'(ξ)/ℓ there) and equal to the straight pieces
  outside those intervals. As ℓ → 0 the contact-force pulse tends to the impulse m·V·Δs_j and the
  responses to those of the sharp corner (tests/fe_frame/track/test_points_profile.py shows the
  limit). ℓ must be resolved by the time step: a corner passed in fewer steps than a few is a
  load the integrators sample, not follow (`fe_frame.post.plausibility` warns).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from fe_frame.input_files import read_text
from fe_frame.ranges import RANGES, number
from fe_frame.track.profiles import smoothstep, smoothstep_integral

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

INTERPOLATIONS = ("linear", "cubic")


def check_points(x: object, r: object, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(x, r) as float arrays, or ValueError naming ``where`` and the offending index and value.

    Refused: fewer than 2 points, unequal lengths, a NaN or infinity, x not strictly increasing,
    |r| beyond the irregularity range of `fe_frame.ranges.RANGES` (0.1 m: a profile in mm by mistake).
    """
    xs, rs = np.asarray(x, dtype=float).ravel(), np.asarray(r, dtype=float).ravel()
    if xs.size != rs.size or xs.size < 2:
        raise ValueError(f"{where}: x and r need as many values, at least 2, got {xs.size} and {rs.size}")
    for name, arr in (("x", xs), ("r", rs)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise ValueError(f"{where}: {name}[{bad[0]}] must be a finite number, got {arr[bad[0]]!r}")
    back = np.flatnonzero(np.diff(xs) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise ValueError(f"{where}: x must increase strictly, got x[{k}] = {xs[k]:g} m after x[{k - 1}] = "
                         f"{xs[k - 1]:g} m")
    hi = RANGES["amplitude"][1]
    big = np.flatnonzero(np.abs(rs) > hi)
    if big.size:
        k = int(big[0])
        raise ValueError(f"{where}: r[{k}] = {rs[k]:g} m is beyond {hi:g} m: the heights must be in metres "
                         "(a profile in mm by mistake?)")
    return xs, rs


def read_profile_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(x [m], r [m]) of a profile file: two columns x, r per row, comma-separated; ``#`` comments and a
    header row of non-numbers are skipped. Every refusal names the file and the row (1-based line)."""
    p = Path(path)
    xs, rs = [], []
    for line_no, row in enumerate(csv.reader(io.StringIO(read_text(p), newline="")), start=1):
        cells = [c.strip() for c in row]
        if not cells or not any(cells) or cells[0].startswith("#"):
            continue
        if len(cells) != 2:
            raise ValueError(f"profile file {p}: row {line_no} has {len(cells)} column(s) {row}; expected two, "
                             "x [m] and r [m]")
        try:
            x, r = float(cells[0]), float(cells[1])
        except ValueError:
            if not xs:
                continue  # a header
            raise ValueError(f"profile file {p}: row {line_no}: x and r must be numbers, got {row}") from None
        if not (np.isfinite(x) and np.isfinite(r)):
            raise ValueError(f"profile file {p}: row {line_no}: x and r must be finite numbers, got {row}")
        if xs and x <= xs[-1][0]:
            raise ValueError(f"profile file {p}: row {line_no}: x = {x:g} m does not increase (the row before "
                             f"has x = {xs[-1][0]:g} m)")
        if abs(r) > RANGES["amplitude"][1]:
            raise ValueError(f"profile file {p}: row {line_no}: r = {r:g} m is beyond {RANGES['amplitude'][1]:g} m: "
                             "the heights must be in metres (a profile in mm by mistake?)")
        xs.append((x, line_no))
        rs.append(r)
    if len(xs) < 2:
        raise ValueError(f"profile file {p}: {len(xs)} data row(s); a profile needs at least two rows x [m], r [m]")
    return np.array([x for x, _ in xs]), np.array(rs)


@dataclass(frozen=True)
class PointsProfile:
    """r(x) through the points (``x``, ``r``) [m], by ``interpolation``; level beyond the ends (module notes).

    Parameters
    ----------
    x, r : array_like, shape (n,)
        Positions along the track [m], strictly increasing, and rail heights [m], upward positive.
    interpolation : {"linear", "cubic"}
    smoothing : float or None
        ℓ [m] over which a linear profile's corners are rounded, > 0 and at most the closest
        spacing of the points; required for "linear", not taken by "cubic".
    """

    x: np.ndarray
    r: np.ndarray
    interpolation: Literal["linear", "cubic"] = "cubic"
    smoothing: float | None = None
    _spline: CubicSpline | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        x, r = check_points(self.x, self.r, "PointsProfile")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "r", r)
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"PointsProfile.interpolation must be 'linear' or 'cubic', got {self.interpolation!r}")
        if self.interpolation == "cubic":
            if self.smoothing is not None:
                raise ValueError(f"PointsProfile.smoothing = {self.smoothing!r} m is for interpolation = 'linear' "
                                 "(a cubic spline has no corners)")
            from scipy.interpolate import CubicSpline  # here, not at import: scipy.interpolate costs ~0.2 s

            object.__setattr__(self, "_spline", CubicSpline(x, r, bc_type="clamped"))
            return
        if self.smoothing is None:
            raise ValueError("PointsProfile.smoothing is missing: a linear profile's corners are rounded over a "
                             "length ℓ [m] you choose (module notes; the sharp corner is the limit ℓ → 0)")
        gap = float(np.min(np.diff(x)))
        ell = number("PointsProfile.smoothing", self.smoothing, lo=0.0, hi=gap, lo_open=True, unit="m")
        object.__setattr__(self, "smoothing", ell)

    @property
    def feature_length(self) -> float:
        """The shortest length [m] over which the profile changes: ℓ, or the closest spacing of the points."""
        return float(self.smoothing) if self.smoothing is not None else float(np.min(np.diff(self.x)))

    def slope_jumps(self) -> np.ndarray:
        """Δs_j [-] at every point of a linear profile, the level rail beyond the ends included, shape (n,)."""
        s = np.concatenate([[0.0], np.diff(self.r) / np.diff(self.x), [0.0]])
        return np.diff(s)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        x = np.asarray(x, dtype=float)
        xs = self.x
        if self._spline is not None:
            inside = (x >= xs[0]) & (x <= xs[-1])
            value = self._spline(np.clip(x, xs[0], xs[-1]), derivative)
            return np.where(inside, value, np.interp(x, xs, self.r) if derivative == 0 else 0.0)
        # Straight pieces, plus the rounding of the one corner within ℓ/2 (corners are ≥ ℓ apart).
        ell = float(self.smoothing)
        near = np.clip(np.searchsorted(xs, x), 1, xs.size - 1)
        j = np.where(np.abs(x - xs[near - 1]) <= np.abs(x - xs[near]), near - 1, near)
        xi = (x - xs[j]) / ell + 0.5
        ds = self.slope_jumps()[j] * ((xi > 0.0) & (xi < 1.0))
        if derivative == 0:
            return np.interp(x, xs, self.r) + ds * ell * (smoothstep_integral(xi) - np.maximum(xi - 0.5, 0.0))
        if derivative == 1:
            k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
            slope = np.where((x >= xs[0]) & (x < xs[-1]), np.diff(self.r)[k] / np.diff(xs)[k], 0.0)
            return slope + ds * (smoothstep(xi, 0) - (xi >= 0.5))
        return ds * smoothstep(xi, 1) / ell
