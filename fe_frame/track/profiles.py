"""Track irregularity profiles r(x) [m]: random ones from the usual spectra, and deterministic shapes.

Random profiles
---------------
Synthesised from a spectrum of `fe_frame.track.spectra` (FRA classes 1–6, German low/high
disturbance, ISO 8608 A–H). Synthesis is the spectral representation (Shinozuka & Deodatis 1991) evaluated by FFT:
r(x_j) = Σ_k √(2·G(n_k)·Δn_k)·cos(2π·n_k·x_j + φ_k) with n_k = k·Δn, Δn_k the part of
[n_k − Δn/2, n_k + Δn/2] inside the band, φ_k uniform on [0, 2π) from
``numpy.random.default_rng(seed)``. The grid spacing defaults to
λ_min/16 so that the C² cubic spline of `SampledProfile` reproduces r, r' and r'' of the
shortest wavelength to within 0.01 %, 0.1 % and 1.5 % of their amplitudes (measured:
6e-5, 5e-4, 1.3e-2; tests/fe_frame/track/test_track.py). The period 1/Δn is at least ten
longest wavelengths and at least the profile's length, so no part of a run sees a repeat.

Deterministic profiles
----------------------
`Step`, `Ramp` and `DippedJoint` are built from the quintic smoothstep
S(ξ) = 10ξ³ − 15ξ⁴ + 6ξ⁵, whose first and second derivatives vanish at ξ = 0 and 1, so
every profile is C² (continuous r, r', r'') as the coupled equations need (they use
r'' of every wheel); a sharp step or kink would put a Dirac impulse into r''.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame._checks import non_negative, positive
from fe_frame.track.irregularity import SampledProfile
from fe_frame.track.spectra import Spectrum

# --- synthesis -----------------------------------------------------------------------------


@dataclass(frozen=True)
class RandomProfile:
    """A sampled random profile and how it was made.

    Attributes
    ----------
    profile : SampledProfile
        r(x) on the grid, C² spline between samples, 0 outside [x[0], x[-1]].
    spectrum : FRASpectrum, GermanSpectrum or ISO8608Spectrum
    seed : int
    dx : float
        Grid spacing [m].
    period : float
        1/Δn, the length after which the synthesis would repeat [m] (≥ the profile's length).
    """

    profile: SampledProfile
    spectrum: Spectrum
    seed: int
    dx: float
    period: float

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        return self.profile(x, derivative)


def random_profile(
    spectrum: Spectrum, x_min: float, x_max: float, *, seed: int, dx: float | None = None
) -> RandomProfile:
    """Synthesise a profile of ``spectrum`` on [x_min, x_max] [m], reproducibly from ``seed``.

    Parameters
    ----------
    spectrum : FRASpectrum, GermanSpectrum or ISO8608Spectrum
        Its ``band`` (shortest, longest wavelength) [m] bounds the synthesised components.
    x_min, x_max : float
        Range to cover [m]: every wheel's path, from the approach track over the deck and beyond.
    seed : int
        Seed of the phases; equal seeds give identical profiles.
    dx : float, optional
        Grid spacing [m]; default shortest wavelength / 16. Must resolve the shortest
        wavelength with at least 4 samples.

    Returns
    -------
    RandomProfile
        Callable as r(x, derivative) like every irregularity.
    """
    if not np.isfinite(x_min) or not np.isfinite(x_max) or x_max <= x_min:
        raise ValueError(f"random_profile needs x_min < x_max (finite), got x_min={x_min!r}, x_max={x_max!r}")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:  # numpy's generators take seeds >= 0
        raise ValueError(f"random_profile seed must be an integer >= 0, got {seed!r}")
    lam_lo, lam_hi = spectrum.band
    h = lam_lo / 16 if dx is None else positive("random_profile dx", dx)
    if h > lam_lo / 4:
        raise ValueError(f"random_profile dx = {h} m is too coarse for the shortest wavelength {lam_lo} m "
                         f"(it needs dx <= {lam_lo / 4} m)")
    length = x_max - x_min
    n_x = int(np.ceil(length / h)) + 1
    # FFT length: a fast size covering both the profile and ten longest wavelengths.
    from scipy.fft import next_fast_len

    n_fft = next_fast_len(max(n_x, int(np.ceil(10 * lam_hi / h))), real=True)
    n_fft += n_fft % 2
    period = n_fft * h
    dn = 1.0 / period
    k = np.arange(n_fft // 2 + 1)
    n = k * dn
    # Component k stands for the interval [n_k − Δn/2, n_k + Δn/2]; weighting by the part of it
    # inside the band gives the band's variance at its edges too (a full bin there would add,
    # a dropped one lose, half a bin of the steep low-frequency end: 4 % for FRA spectra).
    overlap = np.clip(np.minimum(n + dn / 2, 1 / lam_lo) - np.maximum(n - dn / 2, 1 / lam_hi), 0.0, dn)
    inside = (overlap > 0) & (k > 0) & (k < n_fft // 2)
    amp = np.zeros(k.size)
    amp[inside] = np.sqrt(2.0 * spectrum.psd(n[inside]) * overlap[inside])
    rng = np.random.default_rng(int(seed))
    phase = rng.uniform(0.0, 2 * np.pi, size=k.size)
    # irfft(X)_j = (1/N)(X_0 + 2 Σ Re(X_k e^{2πi kj/N}) + ...): X_k = (N/2)·A_k·e^{iφ_k} gives Σ A_k cos(...).
    r = np.fft.irfft(0.5 * n_fft * amp * np.exp(1j * phase), n=n_fft)[:n_x]
    x = x_min + h * np.arange(n_x)
    return RandomProfile(SampledProfile(x, r), spectrum, int(seed), float(h), float(period))


def wheel_path(scenario) -> tuple[float, float]:  # noqa: ANN001 (Scenario: imported lazily, module stays light)
    """[x_min, x_max] [m] covered by every wheel of ``scenario`` from t = 0 to its end time.

    The front end never moves backwards (`fe_frame.vehicles.motion`): its path runs from its
    position at t = 0 to that at the end.
    """
    s = scenario.wheel_s
    start, end = scenario.motion.position(np.array([0.0, scenario.duration(scenario.deck_length())]))
    return float(start - s.max()), float(end - s.min())


def random_profile_for(scenario, spectrum: Spectrum, *, seed: int, dx: float | None = None) -> RandomProfile:  # noqa: ANN001
    """A random profile covering every wheel's path in ``scenario`` (plus one grid step each side)."""
    lo, hi = wheel_path(scenario)
    h = spectrum.band[0] / 16 if dx is None else dx
    return random_profile(spectrum, lo - 2 * h, hi + 2 * h, seed=seed, dx=dx)


# --- deterministic shapes ------------------------------------------------------------------


def smoothstep(xi: np.ndarray, derivative: int) -> np.ndarray:
    """S(ξ) = 10ξ³ − 15ξ⁴ + 6ξ⁵ on [0, 1] (0 before, 1 after) and its derivatives in ξ."""
    x = np.clip(xi, 0.0, 1.0)
    inside = (xi > 0.0) & (xi < 1.0)
    if derivative == 0:
        return x**3 * (10 - 15 * x + 6 * x**2)
    if derivative == 1:
        return np.where(inside, 30 * x**2 * (1 - x) ** 2, 0.0)
    if derivative == 2:
        return np.where(inside, 60 * x * (1 - x) * (1 - 2 * x), 0.0)
    raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")


def smoothstep_integral(xi: np.ndarray) -> np.ndarray:
    """∫₀^ξ S: 0 before 0, 2.5ξ⁴ − 3ξ⁵ + ξ⁶ on [0, 1], ξ − 1/2 after."""
    x = np.clip(xi, 0.0, 1.0)
    return np.where(xi > 1.0, xi - 0.5, x**4 * (2.5 - 3 * x + x**2))


def _check_derivative(derivative: int) -> None:
    if derivative not in (0, 1, 2):
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")


@dataclass(frozen=True)
class Step:
    """A step of ``height`` [m] (up if > 0) at ``position`` [m], smoothed over ``length`` [m] (C²)."""

    height: float
    position: float
    length: float

    def __post_init__(self) -> None:
        positive("Step.length", self.length)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        _check_derivative(derivative)
        xi = (np.asarray(x, dtype=float) - self.position) / self.length
        return self.height * smoothstep(xi, derivative) / self.length**derivative


@dataclass(frozen=True)
class Ramp:
    """A rise of ``height`` [m] over ``length`` [m] from ``position`` [m], corners rounded over ``rounding`` [m].

    r' ramps from 0 to height/length by a smoothstep of width ``rounding`` centred on each
    corner, so r is C³ (a plain ramp is only C⁰: Dirac impulses in r'' at its kinks).
    """

    height: float
    position: float
    length: float
    rounding: float

    def __post_init__(self) -> None:
        positive("Ramp.length", self.length)
        positive("Ramp.rounding", self.rounding)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        _check_derivative(derivative)
        b, ell = self.rounding, self.length
        x = np.asarray(x, dtype=float)
        xi1 = (x - self.position + b / 2) / b
        xi2 = (x - self.position - ell + b / 2) / b
        slope = self.height / ell
        if derivative == 0:
            return slope * b * (smoothstep_integral(xi1) - smoothstep_integral(xi2))
        return slope * (smoothstep(xi1, derivative - 1) - smoothstep(xi2, derivative - 1)) / b ** (derivative - 1)


@dataclass(frozen=True)
class DippedJoint:
    """A symmetric dip of ``depth`` [m] (> 0 goes down) and total ``length`` [m] centred at ``position`` [m].

    Shape r = −depth·(1 − ξ²)³ for |ξ| = |x − position|/(length/2) ≤ 1, 0 outside: r, r'
    and r'' vanish at both ends (C²). Its steepest slope, the "dip angle" of a dipped rail
    joint, is `max_slope` = 6/√5·(4/5)²·depth/(length/2) ≈ 3.43·depth/length.
    """

    depth: float
    position: float
    length: float

    def __post_init__(self) -> None:
        non_negative("DippedJoint.depth", self.depth)
        positive("DippedJoint.length", self.length)

    @property
    def max_slope(self) -> float:
        """Largest |r'| [-] (at ξ = ±1/√5)."""
        return 6 / np.sqrt(5) * 0.64 * self.depth / (self.length / 2)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        _check_derivative(derivative)
        a = self.length / 2
        xi = (np.asarray(x, dtype=float) - self.position) / a
        inside = np.abs(xi) < 1.0
        u = np.where(inside, 1 - xi**2, 0.0)
        if derivative == 0:
            f = u**3
        elif derivative == 1:
            f = -6 * xi * u**2 / a
        else:
            f = (-6 * u**2 + 24 * xi**2 * u) / a**2
        return np.where(inside, -self.depth * f, 0.0)


@dataclass(frozen=True)
class ProfileSum:
    """The sum of several profiles (e.g. a random profile plus a dipped joint on the deck)."""

    parts: tuple

    def __post_init__(self) -> None:
        object.__setattr__(self, "parts", tuple(self.parts))
        if not self.parts:
            raise ValueError("ProfileSum.parts must hold at least one profile, got none")

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        _check_derivative(derivative)
        return sum(p(x, derivative) for p in self.parts)

    def kinks(self) -> tuple[float, ...]:
        """x [m] where a part is not smooth (`fe_frame.track.joints`)."""
        return tuple(x for p in self.parts if hasattr(p, "kinks") for x in p.kinks())

    @property
    def feature_length(self) -> float | None:
        """The shortest `feature_length` [m] of the parts that state one."""
        lengths = [p.feature_length for p in self.parts if getattr(p, "feature_length", None) is not None]
        return min(lengths) if lengths else None
