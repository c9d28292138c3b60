"""Rail irregularity profiles r(x) [m] (upward positive), with x-derivatives.

Every wheel meets the same profile at its own position x, on and off the deck.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from fe_frame.ranges import number, physical

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline


@dataclass(frozen=True)
class Sinusoid:
    """r(x) = a0·sin(2πx/λ + φ) (thesis eq. 3.19); ``amplitude`` a0 [m], ``wavelength`` λ [m]."""

    amplitude: float
    wavelength: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        physical("Sinusoid.amplitude", self.amplitude, "amplitude")
        physical("Sinusoid.wavelength", self.wavelength, "wavelength")
        number("Sinusoid.phase", self.phase, unit="rad")

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        k = 2 * np.pi / self.wavelength
        arg = k * np.asarray(x, dtype=float) + self.phase
        if derivative == 0:
            return self.amplitude * np.sin(arg)
        if derivative == 1:
            return self.amplitude * k * np.cos(arg)
        if derivative == 2:
            return -self.amplitude * k**2 * np.sin(arg)
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")


@dataclass(frozen=True)
class SampledProfile:
    """A measured or generated profile r(x_i), interpolated by a C²-continuous cubic spline.

    Outside [x[0], x[-1]] the rail is taken as perfectly level (r = 0).
    """

    x: np.ndarray
    r: np.ndarray
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        r = np.asarray(self.r, dtype=float)
        if x.ndim != 1 or x.shape != r.shape or x.size < 4:
            raise ValueError(f"SampledProfile needs 1-D x and r of equal length >= 4, got {x.shape} and {r.shape}")
        if np.any(np.diff(x) <= 0):
            raise ValueError("SampledProfile.x must be strictly increasing")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "r", r)
        from scipy.interpolate import CubicSpline  # here, not at import: only sampled profiles need it

        object.__setattr__(self, "_spline", CubicSpline(x, r, bc_type="natural"))

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        x = np.asarray(x, dtype=float)
        inside = (x >= self.x[0]) & (x <= self.x[-1])
        return np.where(inside, self._spline(np.clip(x, self.x[0], self.x[-1]), derivative), 0.0)


@dataclass(frozen=True)
class CallableProfile:
    """A user profile given as functions r(x), r'(x), r''(x) (vectorised over x)."""

    r: Callable[[np.ndarray], np.ndarray]
    dr: Callable[[np.ndarray], np.ndarray]
    ddr: Callable[[np.ndarray], np.ndarray]

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        f = (self.r, self.dr, self.ddr)
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        return np.asarray(f[derivative](np.asarray(x, dtype=float)), dtype=float)


Irregularity = Sinusoid | SampledProfile | CallableProfile
