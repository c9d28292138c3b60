"""Contact laws (fe_frame.track.contact): Hertz theory against an independent surface integral, the laws' algebra."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fe_frame.track.contact import Constraint, Hertz, LinearPenalty, hertz_coefficient
from fe_frame.track.contact_law import contact_law

STEEL = dict(young_modulus=2.1e11, poisson_ratio=0.3)
E_STAR = 2.1e11 / (2 * (1 - 0.3**2))


def surface_displacement(x0: float, y0: float, a: float, b: float, p0: float, n_phi: int = 4000) -> float:
    """Normal surface displacement × E* at (x0, y0) under p0·√(1 − x²/a² − y²/b²), by Boussinesq.

    u = (1/(πE*)) ∫∫ p/ρ dA; in polar coordinates about (x0, y0) the 1/ρ cancels the Jacobian and the
    radial integral of √(quadratic) is closed-form (a circular segment); the periodic φ integral
    is done by the trapezoidal rule (spectrally accurate). No elliptic integral is used.
    """
    phi = np.linspace(0.0, 2 * np.pi, n_phi, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    g = c**2 / a**2 + s**2 / b**2
    beta = x0 * c / a**2 + y0 * s / b**2
    alpha = 1.0 - x0**2 / a**2 - y0**2 / b**2
    disc = np.sqrt(beta**2 + alpha * g)
    r1, r0 = (-beta + disc) / g, (-beta - disc) / g  # roots of α − 2βρ − gρ² (r0 < 0 < r1)
    m, h = 0.5 * (r1 + r0), 0.5 * (r1 - r0)
    seg = 0.5 * (h**2 * np.pi / 2) - 0.5 * (-m * np.sqrt(h**2 - m**2) + h**2 * np.arcsin(-m / h))
    return float(p0 / np.pi * np.mean(np.sqrt(g) * seg) * 2 * np.pi)


@pytest.mark.parametrize("a_over_b", [1.0, 1.6, 3.0])
def test_hertz_coefficient_matches_boussinesq_integral(a_over_b: float) -> None:
    """C_H from the elliptic-integral solution = P/δ^{3/2} of an ellipsoidal pressure integrated numerically.

    For semi-axes a, b and p0 the surface integral gives δ = u(0, 0) and the curvatures of the gap,
    A = (u(0,0) − u(x,0))/x², B = (u(0,0) − u(0,y))/y² (exactly quadratic inside the contact for
    Hertz's pressure); R_w = 1/(2A), R_r = 1/(2B), P = (2/3)πabp0. Agreement to 1e-6 checks the
    elimination in `hertz_coefficient`; the integral's own error is < 1e-9 at 4000 angles.
    """
    b, p0 = 5e-3, 1e9
    a = a_over_b * b
    u0 = surface_displacement(0, 0, a, b, p0) / E_STAR
    A = (u0 - surface_displacement(0.5 * a, 0, a, b, p0) / E_STAR) / (0.5 * a) ** 2
    B = (u0 - surface_displacement(0, 0.5 * b, a, b, p0) / E_STAR) / (0.5 * b) ** 2
    P = 2 / 3 * np.pi * a * b * p0
    expected = P / u0**1.5
    got = hertz_coefficient(wheel_radius=1 / (2 * A), rail_profile_radius=1 / (2 * B), **STEEL)
    assert got == pytest.approx(expected, rel=1e-6)


def test_hertz_circular_closed_form_and_symmetry() -> None:
    """Equal radii: C_H = (4/3)·E*·√R with 1/R = 1/R_w + ... = 2A (Hertz 1882); the radii may be swapped."""
    c = hertz_coefficient(wheel_radius=0.45, rail_profile_radius=0.45, **STEEL)
    assert c == pytest.approx(4 / 3 * E_STAR * math.sqrt(0.45), rel=1e-14)
    assert hertz_coefficient(wheel_radius=0.46, rail_profile_radius=0.3, **STEEL) == pytest.approx(
        hertz_coefficient(wheel_radius=0.3, rail_profile_radius=0.46, **STEEL), rel=1e-12)


def test_hertz_wheel_on_rail_magnitude() -> None:
    """R_w = 0.46 m on a 0.3 m crown: C_H ≈ 9.4e10 N/m^1.5, k_lin ≈ 1.3e9 N/m at 80 kN.

    Literature for steel wheels: C_H ≈ 0.85–1.0e11 (Zhai's G = 4.57e-8·R^−0.149 m/N^{2/3}
    gives 8.5e10 for a 0.43 m worn conical tread) and linearised stiffness ≈ 1–2e9 N/m;
    the equivalent-sphere R_e = √(R_w R_r) estimate is within 0.5 % at this ratio (Johnson §4.2).
    """
    law = Hertz.from_geometry(wheel_radius=0.46, rail_profile_radius=0.3, **STEEL)
    assert 0.9e11 < law.coefficient < 1.0e11
    sphere = 4 / 3 * E_STAR * math.sqrt(math.sqrt(0.46 * 0.3))
    assert abs(sphere / law.coefficient - 1) < 0.005
    k = float(law.linearised_stiffness(80e3))
    d0 = float(law.static_compression(80e3))
    assert float(law.force(d0)) == pytest.approx(80e3, rel=1e-12)
    eps = 1e-9
    assert k == pytest.approx((law.force(d0 + eps) - law.force(d0 - eps)) / (2 * eps), rel=1e-6)
    assert 1e9 < k < 2e9


def test_hertz_is_unilateral_and_c1() -> None:
    law = Hertz(1e11)
    d = np.array([-1e-4, 0.0, 1e-12, 1e-4])
    assert np.array_equal(law.force(d)[:2], [0.0, 0.0])
    kt, ct = law.tangent(d)
    assert kt[0] == 0.0 and kt[3] == pytest.approx(1.5e11 * 1e-2)
    assert kt[2] < 1e-3 * kt[3]  # the tangent vanishes continuously at δ = 0 (√δ)
    assert np.all(ct == 0.0)


def test_linear_penalty_law() -> None:
    law = LinearPenalty(1e10, 2e5)
    assert float(law.static_compression(1e5)) == pytest.approx(1e-5)
    assert float(law.force(-1e-5, 0.0)) == pytest.approx(-1e5)  # bilateral: pulls
    assert float(law.force(1e-5, 1.0)) == pytest.approx(1e5 + 2e5)
    assert law.exponent == 1.0 and Hertz(1e11).exponent == 1.5 and Constraint().exponent == 1.0


def test_contact_law_from_fields() -> None:
    assert contact_law("constraint") == Constraint()
    assert contact_law("linear", stiffness=1e9) == LinearPenalty(1e9, 0.0)
    assert contact_law("hertz", coefficient=1e11) == Hertz(1e11)
    h = contact_law("hertz", wheel_radius=0.46, rail_profile_radius=0.3, **STEEL)
    assert h.coefficient == pytest.approx(hertz_coefficient(wheel_radius=0.46, rail_profile_radius=0.3, **STEEL))


@pytest.mark.parametrize(("model", "fields", "match"), [
    ("rigid", {}, "contact.model must be one of 'constraint', 'linear', 'hertz', got 'rigid'"),
    ("linear", {}, "contact.stiffness is missing"),
    ("linear", {"stiffness": -1.0}, r"contact.stiffness must lie in \[10000, 1e\+13\] \[N/m\], got -1.0"),
    ("linear", {"stiffness": 1e9, "coefficient": 1.0}, "contact.coefficient is not a field of contact model 'linear'"),
    ("linear", {"stiffness": "big"}, "contact.stiffness must be a number, got 'big'"),
    ("hertz", {"wheel_radius": 0.46}, "contact.rail_profile_radius is missing"),
    ("hertz", {"coefficient": 1e11, "wheel_radius": 0.4}, "give coefficient or the geometry"),
    ("hertz", {"wheel_radius": 0.46, "rail_profile_radius": 0.3, "young_modulus": 2e11, "poisson_ratio": 0.5},
     r"contact.poisson_ratio must lie in \(-1.0, 0.5\), got 0.5"),
    ("constraint", {"stiffness": 1e9}, "contact.stiffness is not a field of contact model 'constraint'"),
])
def test_contact_law_bad_input(model: str, fields: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        contact_law(model, **fields)


def test_rail_transition_weight_is_c2_and_its_derivative() -> None:
    """s: 0 → 1 over x_end ± ℓ/2 with s, s', s'' continuous (s'' from differences); ds/dx matches s."""
    from fe_frame.track.contact import rail_transition_weight

    L, ell = 30.0, 2.0
    x = np.linspace(-3.0, 33.0, 360001)
    s, ds = rail_transition_weight(x, L, ell)
    assert s[x < -1.0].max() == 0.0 and s[(x > 1.0) & (x < 29.0)].min() == 1.0 and s[x > 31.0].max() == 0.0
    assert s[np.argmin(np.abs(x))] == pytest.approx(0.5) and s[np.argmin(np.abs(x - L))] == pytest.approx(0.5)
    h = x[1] - x[0]
    assert np.max(np.abs(np.gradient(s, h) - ds)) < 1e-6
    d2 = np.diff(ds) / h
    assert np.max(np.abs(np.diff(d2))) < 1e-3  # no jump in s'' (max |s''| = 5.77/ℓ² ≈ 1.44 m⁻²)
    s0, ds0 = rail_transition_weight(x, L, 0.0)
    assert np.array_equal(s0, ((x >= 0) & (x <= L)).astype(float)) and not np.any(ds0)
    with pytest.raises(ValueError, match="contact.rail_transition = 40.0 m must not exceed the deck length 30.0 m"):
        rail_transition_weight(x, L, 40.0)
    with pytest.raises(ValueError, match=r"contact.rail_transition must lie in \[0, 1000\] \[m\], got -1.0"):
        Hertz(1e11, rail_transition=-1.0)
    assert contact_law("hertz", coefficient=1e11, rail_transition=2.0) == Hertz(1e11, 2.0)


def test_hunt_crossley_damping_law_and_tangent() -> None:
    """F = max(C·δ^{3/2}(1 + χδ̇), 0): continuous at δ = 0, tangents = finite differences, ζ from χ."""
    law = Hertz(1e11, damping=2.0)
    assert float(law.force(0.0, 5.0)) == 0.0 and float(law.force(-1e-5, 5.0)) == 0.0
    assert float(law.force(1e-4, -1.0)) == 0.0  # separating faster than 1/χ: no pull
    d, v, e = 1e-4, 0.05, 1e-10
    kt, ct = law.tangent(d, v)
    assert float(kt) == pytest.approx(float(law.force(d + e, v) - law.force(d - e, v)) / (2 * e), rel=1e-6)
    assert float(ct) == pytest.approx(float(law.force(d, v + 1e-6) - law.force(d, v - 1e-6)) / 2e-6, rel=1e-6)
    W, m = 1.2e5, 1780.0
    chi = law.damping_for_ratio(0.1, W, m)
    c = chi * W  # linear damper at the static load: ∂F/∂δ̇ = C·δ₀^{3/2}·χ = W·χ
    assert float(Hertz(1e11, damping=chi).tangent(law.static_compression(W), 0.0)[1]) == pytest.approx(c)
    assert c / (2 * math.sqrt(float(law.linearised_stiffness(W)) * m)) == pytest.approx(0.1)
    assert contact_law("hertz", coefficient=1e11, damping=2.0) == law
