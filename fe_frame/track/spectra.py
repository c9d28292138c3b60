"""Track irregularity spectra: one-sided PSDs G(n) of the vertical rail profile.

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

Synthesis of a profile from a spectrum: `fe_frame.track.profiles.random_profile`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from fe_frame._checks import positive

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


