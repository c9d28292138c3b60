"""Track irregularities: spectra, random synthesis (PSD by Welch against the target),
reproducibility, coverage of every wheel's path, and the C² deterministic shapes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.signal import welch

from fe_frame import DippedJoint, Ramp, Scenario, Section, SimplySupportedBeam, Step, random_profile, spectrum_by_name
from fe_frame.codes.hslm import hslm_a
from fe_frame.track.irregularity import SampledProfile
from fe_frame.track.profiles import ProfileSum, random_profile_for, wheel_path
from fe_frame.track.spectra import FRASpectrum, GermanSpectrum, ISO8608Spectrum, band_variance

SPECTRA = [FRASpectrum(1), FRASpectrum(6), GermanSpectrum("low"), GermanSpectrum("high"),
           ISO8608Spectrum("A"), ISO8608Spectrum("D")]


def test_spectrum_values_by_hand() -> None:
    # FRA class 6 at Ω = Ω_c: S = 0.25·0.0339e-4·Ω_c²/(Ω_c²·2Ω_c²) = 0.25·0.0339e-4/(2·0.8245²) m²/(rad/m).
    s = FRASpectrum(6).psd_omega(np.array([0.8245]))[0]
    assert s == pytest.approx(0.25 * 0.0339e-4 / (2 * 0.8245**2), rel=1e-12)
    # One-sided per cycle/m: G(n) = 2π·S(2πn).
    assert FRASpectrum(6).psd(0.8245 / (2 * np.pi)) == pytest.approx(2 * np.pi * s, rel=1e-12)
    # German high/low differ by A_v only: 1.080e-6 / 4.032e-7.
    n = np.array([0.05, 0.3])
    np.testing.assert_allclose(GermanSpectrum("high").psd(n) / GermanSpectrum("low").psd(n), 1.080e-6 / 4.032e-7)
    # ISO 8608: G_d(n0) = 16e-6 m³ for class A, × 4 per class; slope −2.
    assert ISO8608Spectrum("A").psd(0.1) == pytest.approx(16e-6)
    assert ISO8608Spectrum("C").psd(0.2) == pytest.approx(256e-6 / 4)
    assert spectrum_by_name("FRA4") == FRASpectrum(4) and spectrum_by_name("iso-b") == ISO8608Spectrum("B")
    with pytest.raises(ValueError, match="track_class must be one of 1 … 6, got 7"):
        FRASpectrum(7)
    with pytest.raises(ValueError, match="spectrum name 'fra' is unknown"):
        spectrum_by_name("fra")
    with pytest.raises(ValueError, match="shortest < longest"):
        GermanSpectrum("low", band=(10.0, 1.0))


# One spectrum per family: within a family only the level A_v (or G(n0)) differs, which
# scales the profile and leaves the ratio estimate/target unchanged.
@pytest.mark.parametrize("spectrum", [FRASpectrum(6), GermanSpectrum("low"), ISO8608Spectrum("A")],
                         ids=lambda s: s.name)
def test_generated_psd_matches_target(spectrum) -> None:  # noqa: ANN001
    """Welch PSD of generated profiles against G(n) over the band.

    Each profile is 80 longest wavelengths long, Welch segments 8 longest wavelengths (Hann,
    50 % overlap, 19 segments), averaged over 8 seeds, then over 11 log-spaced sub-bands of
    the band (≥ 6 bins each). For a Gaussian process that estimate has ν ≈ 2·0.94·19·8·6 =
    1715 degrees of freedom at least, a relative standard deviation √(2/ν) ≤ 3.4 %; the
    random-phase synthesis scatters less (its amplitudes are not random; measured ≤ 0.8 %).
    Tolerance 10 %: 3σ. Bins within a factor 1.5 of
    the band edges are left out, where Hann leakage across the band's hard edges biases
    the estimate by construction.
    """
    lam_lo, lam_hi = spectrum.band
    length = 80 * lam_hi
    estimates = []
    for seed in range(8):
        p = random_profile(spectrum, 0.0, length, seed=seed)
        f, G = welch(p.profile.r, fs=1 / p.dx, nperseg=int(8 * lam_hi / p.dx), window="hann")
        estimates.append(G)
    G = np.mean(estimates, axis=0)
    edges = np.geomspace(1.5 / lam_hi, 1 / (1.5 * lam_lo), 12)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (f >= a) & (f < b)
        assert sel.sum() >= 6
        ratio = G[sel].mean() / spectrum.psd(f[sel]).mean()
        assert ratio == pytest.approx(1.0, abs=0.10), f"{spectrum.name}: n in [{a:.4g}, {b:.4g}] 1/m, ratio {ratio:.3f}"


@pytest.mark.parametrize("spectrum", SPECTRA, ids=lambda s: s.name)
def test_variance_over_one_period_equals_band_integral(spectrum) -> None:  # noqa: ANN001
    # Over a full synthesis period the cosines are orthogonal: variance = Σ G(n_k)Δn_k, a
    # midpoint sum of ∫ G dn over the band; with Δn ≤ 1/(10 λ_max) its error on these
    # spectra (steepest: n⁻⁴) stays below 2 %.
    p = random_profile(spectrum, 0.0, 10 * spectrum.band[1], seed=1)
    assert p.period == pytest.approx(p.dx * np.ceil(p.period / p.dx))
    n_full = int(round(p.period / p.dx))
    q = random_profile(spectrum, 0.0, p.dx * (n_full - 1), seed=1)
    assert q.period == pytest.approx(p.period)
    assert np.var(q.profile.r) == pytest.approx(band_variance(spectrum), rel=0.02)


def test_fft_synthesis_is_the_cosine_sum() -> None:
    spec = GermanSpectrum("low", band=(2.0, 20.0))
    p = random_profile(spec, -10.0, 50.0, seed=3)
    dn = 1 / p.period
    k = np.arange(int(np.floor(1 / (spec.band[1] * dn))), int(np.ceil(1 / (spec.band[0] * dn))) + 1)
    phase = np.random.default_rng(3).uniform(0, 2 * np.pi, size=int(round(p.period / p.dx)) // 2 + 1)[k]
    n = k * dn
    x = p.profile.x
    w = np.clip(np.minimum(n + dn / 2, 1 / spec.band[0]) - np.maximum(n - dn / 2, 1 / spec.band[1]), 0, dn)
    amp = np.sqrt(2 * spec.psd(n) * w)[:, None]
    direct = np.sum(amp * np.cos(2 * np.pi * n[:, None] * (x - x[0]) + phase[:, None]), axis=0)
    np.testing.assert_allclose(p.profile.r, direct, atol=1e-12 * np.abs(direct).max())


def test_seeded_and_reproducible() -> None:
    spec = FRASpectrum(5)
    a = random_profile(spec, -400.0, 100.0, seed=7)
    b = random_profile(spec, -400.0, 100.0, seed=7)
    c = random_profile(spec, -400.0, 100.0, seed=8)
    np.testing.assert_array_equal(a.profile.r, b.profile.r)
    assert np.max(np.abs(a.profile.r - c.profile.r)) > 0.1 * np.std(a.profile.r)
    with pytest.raises(ValueError, match="dx = 1.0 m is too coarse"):
        random_profile(spec, 0.0, 10.0, seed=1, dx=1.0)


def test_spline_accuracy_at_sixteen_points_per_shortest_wavelength() -> None:
    # The accuracy the track module states for its default grid: r, r', r'' of the shortest
    # wavelength within 0.01 %, 0.1 %, 1.5 % of their amplitudes.
    lam = 1.0
    x = np.arange(-5.0, 15.0, lam / 16)
    k = 2 * np.pi / lam
    p = SampledProfile(x, np.sin(k * x))
    xe = np.linspace(0.0, 10.0, 10001)
    exact = [np.sin(k * xe), k * np.cos(k * xe), -(k**2) * np.sin(k * xe)]
    for d, tol in enumerate((1e-4, 1e-3, 1.5e-2)):
        assert np.max(np.abs(p(xe, d) - exact[d])) / k**d < tol


def test_profile_covers_every_wheel_on_and_off_the_deck() -> None:
    beam = SimplySupportedBeam(20.0, Section(E=35e9, A=6.0, I=1.0, mass_per_length=12e3), 1.0)
    train = hslm_a(1).train()
    sc = Scenario(beam, train, speed=50.0, dt=0.01, entry=-30.0, free_vibration=1.0)
    lo, hi = wheel_path(sc)
    # First axle starts at entry; last axle starts 397.525 m behind it; the front ends 1 s
    # after the last axle has left the deck.
    assert lo == pytest.approx(-30.0 - 397.525)
    assert hi == pytest.approx(20.0 + 397.525 + 50.0)
    prof = random_profile_for(sc, GermanSpectrum("low"), seed=2)
    assert prof.profile.x[0] < lo and prof.profile.x[-1] > hi
    # Every wheel meets the same profile at its own position: r at wheel i and time t is r(x_i(t)).
    sc2 = dataclasses.replace(sc, irregularity=prof)
    assert sc2.irregularity(np.array([lo, 0.0, hi])).shape == (3,)


@pytest.mark.parametrize(
    "profile",
    [Step(height=0.002, position=5.0, length=1.5), Ramp(height=-0.01, position=2.0, length=6.0, rounding=1.0),
     DippedJoint(depth=0.003, position=4.0, length=2.0)],
    ids=["step", "ramp", "dipped joint"],
)
def test_deterministic_profiles_are_c2(profile) -> None:  # noqa: ANN001
    x = np.linspace(-2.0, 12.0, 140001)
    h = x[1] - x[0]
    r, d1, d2 = (profile(x, d) for d in range(3))
    # Derivatives are the derivatives: central differences are O(h²) (h = 1e-4 m), O(h) only
    # where r''' jumps (the ends of each smoothstep), hence 1e-3 of the largest value.
    np.testing.assert_allclose(np.gradient(r, h)[1:-1], d1[1:-1], atol=1e-6 * np.abs(d1).max() + 1e-12)
    np.testing.assert_allclose(np.gradient(d1, h)[1:-1], d2[1:-1], atol=1e-3 * np.abs(d2).max())
    # r'' is continuous: no jump between neighbouring samples beyond its Lipschitz bound.
    assert np.max(np.abs(np.diff(d2))) < 1e-3 * np.abs(d2).max()
    # Flat far away; level change where intended.
    assert d1[0] == 0.0 and d1[-1] == 0.0 and d2[0] == 0.0 and d2[-1] == 0.0


def test_deterministic_profile_values() -> None:
    step = Step(height=0.002, position=5.0, length=1.5)
    assert step(np.array([4.9, 5.75, 7.0])).tolist() == pytest.approx([0.0, 0.001, 0.002])
    ramp = Ramp(height=-0.01, position=2.0, length=6.0, rounding=1.0)
    assert ramp(np.array([0.0, 5.0, 20.0])).tolist() == pytest.approx([0.0, -0.005, -0.01])
    assert ramp(np.array([5.0]), 1)[0] == pytest.approx(-0.01 / 6.0)  # the ramp's slope between the corners
    dip = DippedJoint(depth=0.003, position=4.0, length=2.0)
    assert dip(np.array([4.0]))[0] == pytest.approx(-0.003)
    xs = np.linspace(3.0, 5.0, 20001)
    assert np.max(np.abs(dip(xs, 1))) == pytest.approx(dip.max_slope, rel=1e-6)
    both = ProfileSum((step, dip))
    assert both(np.array([4.0]))[0] == pytest.approx(step(np.array([4.0]))[0] - 0.003)
    with pytest.raises(ValueError, match="Ramp.rounding must be a finite number > 0"):
        Ramp(0.01, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="derivative must be 0, 1 or 2, got 3"):
        dip(np.array([0.0]), 3)
