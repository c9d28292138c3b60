"""Rail discontinuities that throw wheels off: a step in the rail and a dipped joint.

Both are irregularity profiles r(x, derivative) [m] like `fe_frame.track.irregularity`
(upward positive, same profile for every wheel at its own x). Their kinks (and the step's
jump) are where the wheel loses contact; the penalty and Hertz contact models of the
Exudyn back end take them, the constraint model would turn them into infinite impulses
and accelerations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame._checks import positive


def _derivative(derivative: int) -> int:
    if derivative not in (0, 1, 2):
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
    return derivative


@dataclass(frozen=True)
class RailStep:
    """r(x) = 0 for x < ``x_step``, ``rise`` for x ≥ ``x_step`` [m] (rise < 0: a step down)."""

    x_step: float
    rise: float

    def __post_init__(self) -> None:
        if not np.isfinite(self.rise) or self.rise == 0.0:
            raise ValueError(f"RailStep.rise must be a finite non-zero height [m], got {self.rise!r}")

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if _derivative(derivative):
            return np.zeros_like(x)  # the jump itself has no finite derivative
        return np.where(x >= self.x_step, self.rise, 0.0)

    def kinks(self) -> tuple[float, ...]:
        """x [m] where the profile is not smooth."""
        return (self.x_step,)


@dataclass(frozen=True)
class DippedJoint:
    """A dipped rail joint: a symmetric V of ``depth`` [m] and half-length ``half_length`` [m] at ``x_joint``.

    r(x) = −depth·(1 − |x − x_joint|/half_length) for |x − x_joint| < half_length, else 0: the rail
    turns down by the angle depth/half_length at x_joint − half_length, up by twice it at the
    joint (where the wheel lands or is kicked up) and back to level at x_joint + half_length.
    """

    x_joint: float
    depth: float
    half_length: float

    def __post_init__(self) -> None:
        positive("DippedJoint.depth", self.depth)
        positive("DippedJoint.half_length", self.half_length)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        u = np.asarray(x, dtype=float) - self.x_joint
        inside = np.abs(u) < self.half_length
        slope = self.depth / self.half_length
        d = _derivative(derivative)
        if d == 0:
            return np.where(inside, -self.depth + slope * np.abs(u), 0.0)
        if d == 1:
            return np.where(inside, slope * np.sign(u), 0.0)
        return np.zeros_like(u)

    def kinks(self) -> tuple[float, ...]:
        return (self.x_joint - self.half_length, self.x_joint, self.x_joint + self.half_length)
