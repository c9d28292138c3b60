"""Track irregularity profiles r(x) [m]: random ones from the usual spectra, and deterministic shapes.

Random profiles
---------------
Every spectrum gives a **one-sided** power spectral density G(n) of the vertical profile
over the spatial frequency n [cycles/m] ≥ 0, in m²/(cycle/m) = m³, so that the profile
variance over a band is σ² = ∫ G(n) dn. Spectra published over the angular wavenumber
Ω = 2πn [rad/m] as S(Ω) [m²/(rad/m)] (one-sided in Ω, σ² = ∫ S dΩ) convert as
G(n) = 2π·S(2πn).

* **FRA classes 1–6** (US Federal Railroad Administration; class 6 is the best track):
  S(Ω) = k·A_v·Ω_c² / (Ω²·(Ω² + Ω_c²)), k = 0.25, Ω_c = 0.8245 rad/m,
  A_v = 1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339 cm²·rad/m, valid for wavelengths
  1.524–304.8 m (5–1000 ft). Values as tabulated by A. R. B. Berawi (PhD thesis, Porto)
  and coded in D. Cantero's TTB-2D (``A04_Options.m``, "FRA version 2"); a second code
  (a Python train–bridge script indexed with the German spectra below) has the same six
  A_v in m²·rad/m (×1e-4) with Ω_c = 0.8245 rad/m over 1.5–300 m.
* **German high-speed spectra, low and high disturbance** ("geringe/hohe Störung"):
  S(Ω) = A_v·Ω_c² / ((Ω² + Ω_r²)·(Ω² + Ω_c²)), Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m,
  A_v = 4.032e-7 m·rad (low) and 1.080e-6 m·rad (high). Sources: Guo, Xia, De Roeck & Liu,
  *Computers & Structures* 112–113 (2012) 205–216 (low disturbance, via TTB-2D), and two
  independent codes that list both levels (4.032e-7 / 10.80e-7, with Ω_c, Ω_r as here).
  Default band 0.5–80 m, the band those codes use.
* **ISO 8608 classes A–H** (road profiles, used for rough approach slabs or as a generic
  roughness): G(n) = G(n₀)·(n/n₀)^(−2), n₀ = 0.1 cycles/m, G(n₀) the class's geometric mean
  16·4^k × 10⁻⁶ m³ for A, B, … (k = 0, 1, …) (ISO 8608:1995 Table 1; class bounds are half
  and twice that; wanglongqi/RoadProfile codes the upper bounds 32·4^k × 10⁻⁶ m³).
  Default band n = 0.011–2.83 cycles/m (ISO 8608's classification range).

Synthesis is the spectral representation (Shinozuka & Deodatis 1991) evaluated by FFT:
r(x_j) = Σ_k √(2·G(n_k)·Δn_k)·cos(2π·n_k·x_j + φ_k) with n_k = k·Δn, Δn_k the part of
[n_k − Δn/2, n_k + Δn/2] inside the band, φ_k uniform on [0, 2π) from
``numpy.random.default_rng(seed)``. The grid spacing defaults to
λ_min/16 so that the C² cubic spline of `SampledProfile` reproduces r, r' and r'' of the
shortest wavelength to within 0.01 %, 0.1 % and 1.5 % of their amplitudes (measured:
6e-5, 5e-4, 1.3e-2; tests/test_track.py). The period 1/Δn is at least ten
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
from typing import Literal

import numpy as np

from fe_frame._checks import non_negative, positive
from fe_frame.track.irregularity import SampledProfile

# --- spectra -------------------------------------------------------------------------------

#: FRA vertical profile A_v [cm²·rad/m] by track class (Berawi; TTB-2D A04_Options.m).
FRA_A_V_CM2 = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
FRA_OMEGA_C = 0.8245  # rad/m (same sources)
FRA_K = 0.25  # the FRA formula's constant (same sources)
FRA_BAND = (1.524, 304.8)  # wavelengths [m] (5 ft … 1000 ft, TTB-2D)

#: German spectra A_v [m·rad] (Guo et al. 2012; codes cited in the module docstring).
GERMAN_A_V = {"low": 4.032e-7, "high": 1.080e-6}
GERMAN_OMEGA_C = 0.8246  # rad/m
GERMAN_OMEGA_R = 0.0206  # rad/m
GERMAN_BAND = (0.5, 80.0)  # wavelengths [m]

#: ISO 8608 Table 1: geometric-mean G_d(n0) [m³] of classes A … H.
ISO8608_GD_N0 = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}
ISO8608_N0 = 0.1  # cycles/m
ISO8608_WAVINESS = 2.0  # the exponent w of ISO 8608
ISO8608_N_BAND = (0.011, 2.83)  # cycles/m


def _band(name: str, band: tuple[float, float]) -> tuple[float, float]:
    lo, hi = (float(v) for v in band)
    positive(f"{name}.band[0]", lo)
    positive(f"{name}.band[1]", hi)
    if lo >= hi:
        raise ValueError(f"{name}.band must be (shortest, longest) wavelength with shortest < longest, got {band!r}")
    return lo, hi


@dataclass(frozen=True)
class FRASpectrum:
    """FRA vertical-profile spectrum of track class ``track_class`` (1 … 6).

    ``band`` is (shortest, longest) wavelength [m] synthesised.
    """

    track_class: int
    band: tuple[float, float] = FRA_BAND

    def __post_init__(self) -> None:
        if self.track_class not in FRA_A_V_CM2:
            raise ValueError(f"FRASpectrum.track_class must be one of 1 … 6, got {self.track_class!r}")
        object.__setattr__(self, "band", _band("FRASpectrum", self.band))

    @property
    def name(self) -> str:
        return f"FRA class {self.track_class}"

    def psd_omega(self, omega: np.ndarray) -> np.ndarray:
        """S(Ω) [m²/(rad/m)] at Ω [rad/m] > 0."""
        om = np.asarray(omega, dtype=float)
        a_v = FRA_A_V_CM2[self.track_class] * 1e-4  # cm² -> m²
        return FRA_K * a_v * FRA_OMEGA_C**2 / (om**2 * (om**2 + FRA_OMEGA_C**2))

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided G(n) [m³] at spatial frequency n [cycles/m] > 0."""
        return 2 * np.pi * self.psd_omega(2 * np.pi * np.asarray(n, dtype=float))


@dataclass(frozen=True)
class GermanSpectrum:
    """German high-speed track spectrum, ``level`` "low" or "high" disturbance."""

    level: Literal["low", "high"]
    band: tuple[float, float] = GERMAN_BAND

    def __post_init__(self) -> None:
        if self.level not in GERMAN_A_V:
            raise ValueError(f"GermanSpectrum.level must be 'low' or 'high', got {self.level!r}")
        object.__setattr__(self, "band", _band("GermanSpectrum", self.band))

    @property
    def name(self) -> str:
        return f"German {self.level} disturbance"

    def psd_omega(self, omega: np.ndarray) -> np.ndarray:
        """S(Ω) [m²/(rad/m)] at Ω [rad/m]."""
        om2 = np.asarray(omega, dtype=float) ** 2
        return GERMAN_A_V[self.level] * GERMAN_OMEGA_C**2 / ((om2 + GERMAN_OMEGA_R**2) * (om2 + GERMAN_OMEGA_C**2))

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided G(n) [m³] at n [cycles/m]."""
        return 2 * np.pi * self.psd_omega(2 * np.pi * np.asarray(n, dtype=float))


@dataclass(frozen=True)
class ISO8608Spectrum:
    """ISO 8608 class ``road_class`` ("A" … "H") with its geometric-mean G_d(n₀)."""

    road_class: str
    band: tuple[float, float] = (1 / ISO8608_N_BAND[1], 1 / ISO8608_N_BAND[0])

    def __post_init__(self) -> None:
        if self.road_class not in ISO8608_GD_N0:
            raise ValueError(f"ISO8608Spectrum.road_class must be one of A … H, got {self.road_class!r}")
        object.__setattr__(self, "band", _band("ISO8608Spectrum", self.band))

    @property
    def name(self) -> str:
        return f"ISO 8608 class {self.road_class}"

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided G_d(n) [m³] at n [cycles/m] > 0."""
        n = np.asarray(n, dtype=float)
        return ISO8608_GD_N0[self.road_class] * (n / ISO8608_N0) ** (-ISO8608_WAVINESS)


Spectrum = FRASpectrum | GermanSpectrum | ISO8608Spectrum


def spectrum_by_name(name: str) -> Spectrum:
    """"fra1" … "fra6", "german-low", "german-high", "iso-a" … "iso-h" (case-insensitive)."""
    key = str(name).strip().lower()
    if key.startswith("fra") and key[3:].isdigit():
        return FRASpectrum(int(key[3:]))
    if key in ("german-low", "german-high"):
        return GermanSpectrum(key.split("-")[1])  # type: ignore[arg-type]
    if key.startswith("iso-") and len(key) == 5:
        return ISO8608Spectrum(key[4].upper())
    raise ValueError(f"spectrum name {name!r} is unknown; use fra1 … fra6, german-low, german-high, iso-a … iso-h")


def band_variance(spectrum: Spectrum) -> float:
    """σ² = ∫ G(n) dn over the spectrum's band [m²] (by adaptive quadrature in log n)."""
    from scipy.integrate import quad

    lam_lo, lam_hi = spectrum.band
    val, _ = quad(lambda u: float(spectrum.psd(np.exp(u))) * np.exp(u), np.log(1 / lam_hi), np.log(1 / lam_lo),
                  limit=200)
    return float(val)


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
    if isinstance(seed, bool) or int(seed) != seed:
        raise ValueError(f"random_profile seed must be an integer, got {seed!r}")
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
    """[x_min, x_max] [m] covered by every wheel of ``scenario`` from t = 0 to its end time."""
    from fe_frame.vehicles.train import train_matrices

    s = train_matrices(scenario.train).wheel_s
    t_end = scenario.duration(scenario.deck_length())
    x_lead0 = scenario.x_lead0
    return float(x_lead0 - s.max()), float(x_lead0 + scenario.speed * t_end - s.min())


def random_profile_for(scenario, spectrum: Spectrum, *, seed: int, dx: float | None = None) -> RandomProfile:  # noqa: ANN001
    """A random profile covering every wheel's path in ``scenario`` (plus one grid step each side)."""
    lo, hi = wheel_path(scenario)
    h = spectrum.band[0] / 16 if dx is None else dx
    return random_profile(spectrum, lo - 2 * h, hi + 2 * h, seed=seed, dx=dx)


# --- deterministic shapes ------------------------------------------------------------------


def _smoothstep(xi: np.ndarray, derivative: int) -> np.ndarray:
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


def _smoothstep_integral(xi: np.ndarray) -> np.ndarray:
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
        return self.height * _smoothstep(xi, derivative) / self.length**derivative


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
            return slope * b * (_smoothstep_integral(xi1) - _smoothstep_integral(xi2))
        return slope * (_smoothstep(xi1, derivative - 1) - _smoothstep(xi2, derivative - 1)) / b ** (derivative - 1)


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
