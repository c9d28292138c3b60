"""Wheel–rail contact laws: the rigid constraint, a linear penalty, and unilateral Hertz.

A scenario's ``contact`` is a registered law (`fe_frame.track.contact_law`); the built-in ones are

* `Constraint` — the thesis's model: every wheel is held on the rail (a kinematic
  constraint); its force may turn negative, which then only flags a loss of contact;
* `LinearPenalty` — a bilateral spring-damper of stiffness k and damping c between the
  wheel (a free mass) and the rail: F = W + k·(δ − δ₀) + c·δ̇, the classical penalty
  regularisation of the constraint, which it approaches as k → ∞ (error ∝ 1/k);
* `Hertz` — the nonlinear unilateral wheel–rail spring F = C_H·δ^{3/2} for compression
  δ > 0 and F = 0 for δ ≤ 0 (the wheel flies), with C_H given or from Hertz theory
  (`hertz_coefficient`).

δ is the compression (overlap) of the contact [m], positive when the wheel presses on the
rail; δ₀ is its static value under the static wheel load W [N]. The laws are pure
functions of δ (and δ̇) so that both the Exudyn back end and the independent validation
model (scenarios.validation.wheel_flight) use the very same numbers.

Rail transition (the free-wheel laws' ``rail_transition``, `rail_transition_weight`). Where
the rail passes from the rigid track onto the deck, the deck's end rotation (and, on a
frame, its end displacement) is a kink (a step) in the rail. A wheel held by a constraint is
re-seated there (an inelastic impact); a free wheel on a stiff contact spring meets it as a
velocity jump V·Δθ and rings with a force amplitude V·Δθ·√(k·m_w), which grows with the
contact stiffness (measured: 5 coaches on the thesis's 3-bay viaduct at 50 m/s with Hertz
contact flew off at the deck exit 447 times, landing at up to 1.7 MN, on a kinked rail). A
real rail bends over the gap: its deflection under a point load spreads over ≈ π/β with β =
(k_f/(4·E·I_rail))^{1/4} ≈ 1.4 m⁻¹ for a UIC 60 rail on a 100 MN/m² foundation, i.e. ≈ 2 m.
``rail_transition`` = ℓ blends the rail over x_end ± ℓ/2 as y = s(x)·w_e(x) + (1 − s(x))·0,
with w_e the end element's cubic continued beyond the deck and s the C² smoothstep 6u⁵ −
15u⁴ + 10u³ (so rail height, slope and curvature stay continuous); the wheel's load reaches
the deck through the same blended rows, so work and momentum stay consistent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipe, ellipk

from fe_frame._checks import in_range
from fe_frame.ranges import physical
from fe_frame.track.contact_law import check_fields


@dataclass(frozen=True)
class Constraint:
    """Every wheel held on the rail (thesis §1.2): no contact stiffness, no flight."""

    model = "constraint"  # a class attribute, not a field (as on the other laws)
    unilateral = False  # the force may turn negative: it then flags a loss of contact

    @property
    def exponent(self) -> float:
        """Exponent n of F ∝ δⁿ used to locate contact-loss instants (a constraint force is linear in time)."""
        return 1.0

    @classmethod
    def from_fields(cls, **fields: float) -> Constraint:
        """The constraint takes no fields."""
        check_fields(cls.model, fields, ())
        return cls()


@dataclass(frozen=True)
class LinearPenalty:
    """Bilateral linear penalty contact: F = W + k·(δ − δ₀) + c·δ̇ (may turn negative).

    Parameters
    ----------
    stiffness : float
        k [N/m], > 0.
    damping : float
        c [N·s/m], ≥ 0.
    rail_transition : float
        Length [m] over which the rail passes smoothly from the rigid track to the deck at each
        deck end (module docstring, *Rail transition*); 0 keeps the kinked rail of the constraint model.
    """

    stiffness: float
    damping: float = 0.0
    rail_transition: float = 0.0
    model = "linear"
    unilateral = False  # bilateral: the wheel never leaves the rail, its force may turn negative

    def __post_init__(self) -> None:
        physical("contact.stiffness", self.stiffness, "contact_stiffness")
        physical("contact.damping", self.damping, "damper")
        physical("contact.rail_transition", self.rail_transition, "rail_transition")

    @property
    def exponent(self) -> float:
        return 1.0

    @classmethod
    def from_fields(cls, **fields: float) -> LinearPenalty:
        """``stiffness`` [N/m], optional ``damping`` [N·s/m] and ``rail_transition`` [m]."""
        check_fields(cls.model, fields, ("stiffness", "damping", "rail_transition"))
        if "stiffness" not in fields:
            raise ValueError("contact.stiffness is missing (penalty stiffness [N/m], e.g. 1e10)")
        return cls(float(fields["stiffness"]), float(fields.get("damping", 0.0)),
                   float(fields.get("rail_transition", 0.0)))

    def static_compression(self, load: np.ndarray | float) -> np.ndarray:
        """δ₀ = W/k [m] for static wheel loads W [N]."""
        return np.asarray(load, dtype=float) / self.stiffness

    def compression(self, force: np.ndarray | float) -> np.ndarray:
        """δ [m] at which the spring alone (δ̇ = 0) carries ``force`` [N] (any sign: bilateral)."""
        return np.asarray(force, dtype=float) / self.stiffness

    def force(self, delta: np.ndarray, delta_rate: np.ndarray) -> np.ndarray:
        """Upward rail force on the wheel [N] at compression δ [m] and its rate δ̇ [m/s]."""
        return self.stiffness * np.asarray(delta) + self.damping * np.asarray(delta_rate)

    def tangent(self, delta: np.ndarray, delta_rate: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(∂F/∂δ [N/m], ∂F/∂δ̇ [N·s/m]) at δ, shape of δ (constant: the law is linear)."""
        d = np.asarray(delta, dtype=float)
        return np.full_like(d, self.stiffness), np.full_like(d, self.damping)

    def linearised_stiffness(self, load: np.ndarray | float) -> np.ndarray:
        """∂F/∂δ at the static load [N/m] (k for every load)."""
        return np.full_like(np.asarray(load, dtype=float), self.stiffness)


@dataclass(frozen=True)
class Hertz:
    """Unilateral Hertzian wheel–rail spring F = C_H·max(δ, 0)^{3/2}, optionally with Hunt–Crossley damping.

    The law and its tangent 1.5·C_H·δ^{1/2} are continuous at δ = 0 (the force leaves
    and regains the rail without a jump), which is why the Exudyn back end needs no
    active-set switching for it (exudyn_models.penalty_contact). With ``damping`` χ > 0 the
    force is Hunt and Crossley's (1975) F = max(C_H·δ^{3/2}·(1 + χ·δ̇), 0), still continuous at
    δ = 0 (the damping scales with the contact's own force); at the static load it is a linear
    damper c = χ·W, a damping ratio ζ = χ·W/(2·√(k_lin·m_w)) of the wheel on its spring.

    Parameters
    ----------
    coefficient : float
        C_H [N/m^{3/2}], > 0 (e.g. from `hertz_coefficient`; ≈ 1e11 for steel wheels on rails).
    rail_transition : float
        As for `LinearPenalty`.
    damping : float
        χ [s/m], ≥ 0: Hunt–Crossley damping (0: the pure, undamped Hertz spring).
    """

    coefficient: float
    rail_transition: float = 0.0
    damping: float = 0.0
    model = "hertz"
    unilateral = True  # zero force in tension: a wheel at zero force flies

    def __post_init__(self) -> None:
        physical("contact.coefficient", self.coefficient, "contact_coefficient")
        physical("contact.rail_transition", self.rail_transition, "rail_transition")
        physical("contact.damping", self.damping, "hunt_crossley")

    @property
    def exponent(self) -> float:
        return 1.5

    #: The fields giving C_H from the contact's geometry (`from_geometry`).
    GEOMETRY = ("wheel_radius", "rail_profile_radius", "young_modulus", "poisson_ratio")

    @classmethod
    def from_fields(cls, **fields: float) -> Hertz:
        """``coefficient`` [N/m^{3/2}], or `GEOMETRY` (``wheel_radius``, ``rail_profile_radius`` [m],
        ``young_modulus`` [Pa], ``poisson_ratio``); optional Hunt–Crossley ``damping`` [s/m] and
        ``rail_transition`` [m]."""
        geometry = cls.GEOMETRY
        check_fields(cls.model, fields, ("coefficient", *geometry, "rail_transition", "damping"))
        optional = {"rail_transition": float(fields.get("rail_transition", 0.0)),
                    "damping": float(fields.get("damping", 0.0))}
        given = [k for k in geometry if k in fields]
        if "coefficient" in fields:
            if given:
                raise ValueError(f"contact: give coefficient or the geometry ({', '.join(geometry)}), not both "
                                 f"(got coefficient and {given[0]})")
            return cls(float(fields["coefficient"]), **optional)
        missing = [k for k in geometry if k not in fields]
        if missing:
            raise ValueError(f"contact.{missing[0]} is missing: the hertz model needs coefficient [N/m^1.5] or "
                             f"all of {', '.join(geometry)}")
        return cls.from_geometry(**{k: float(fields[k]) for k in geometry}, **optional)

    def static_compression(self, load: np.ndarray | float) -> np.ndarray:
        """δ₀ = (W/C_H)^{2/3} [m] for static wheel loads W [N] (≥ 0)."""
        return (np.asarray(load, dtype=float) / self.coefficient) ** (2.0 / 3.0)

    def compression(self, force: np.ndarray | float) -> np.ndarray:
        """δ = (F/C_H)^{2/3} [m] carrying ``force`` [N] at rest; 0 for F ≤ 0 (the wheel just touches)."""
        return (np.maximum(np.asarray(force, dtype=float), 0.0) / self.coefficient) ** (2.0 / 3.0)

    def force(self, delta: np.ndarray, delta_rate: np.ndarray | float = 0.0) -> np.ndarray:
        """Upward rail force on the wheel [N] at compression δ [m] and rate δ̇ [m/s]; zero in tension (δ ≤ 0)."""
        d = np.maximum(np.asarray(delta, dtype=float), 0.0)
        elastic = self.coefficient * d * np.sqrt(d)
        if not self.damping:
            return elastic
        return np.maximum(elastic * (1.0 + self.damping * np.asarray(delta_rate, dtype=float)), 0.0)

    def tangent(self, delta: np.ndarray, delta_rate: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(∂F/∂δ [N/m], ∂F/∂δ̇ [N·s/m]) at δ, δ̇ (zero where the damped force is clipped at 0)."""
        d = np.maximum(np.asarray(delta, dtype=float), 0.0)
        kt = 1.5 * self.coefficient * np.sqrt(d)
        if not self.damping:
            return kt, np.zeros_like(d)
        factor = 1.0 + self.damping * np.asarray(delta_rate, dtype=float)
        on = factor > 0.0
        return np.where(on, kt * factor, 0.0), np.where(on, self.coefficient * d * np.sqrt(d) * self.damping, 0.0)

    def linearised_stiffness(self, load: np.ndarray | float) -> np.ndarray:
        """∂F/∂δ at static load W [N]: 1.5·C_H^{2/3}·W^{1/3} [N/m]."""
        return 1.5 * self.coefficient ** (2.0 / 3.0) * np.asarray(load, dtype=float) ** (1.0 / 3.0)

    def damping_for_ratio(self, zeta: float, load: float, wheel_mass: float) -> float:
        """χ [s/m] giving damping ratio ``zeta`` to a wheel of ``wheel_mass`` [kg] at static ``load`` [N]."""
        return float(2.0 * zeta * np.sqrt(self.linearised_stiffness(load) * wheel_mass) / load)

    @classmethod
    def from_geometry(cls, *, wheel_radius: float, rail_profile_radius: float, young_modulus: float,
                      poisson_ratio: float, rail_transition: float = 0.0, damping: float = 0.0) -> Hertz:
        """Hertz law of a wheel of rolling radius R_w on a rail head of crown radius R_r (`hertz_coefficient`)."""
        return cls(hertz_coefficient(wheel_radius=wheel_radius, rail_profile_radius=rail_profile_radius,
                                     young_modulus=young_modulus, poisson_ratio=poisson_ratio), rail_transition,
                   damping)


#: Curvature ratio B/A below which `hertz_coefficient` uses the equivalent sphere.
NEAR_CIRCULAR = 1.001


def hertz_coefficient(*, wheel_radius: float, rail_profile_radius: float, young_modulus: float,
                      poisson_ratio: float) -> float:
    """Hertz constant C_H [N/m^{3/2}] of a wheel on a rail, both of the same elastic material.

    The wheel tread is taken cylindrical (rolling radius R_w in the running direction,
    flat across) and the rail head straight along the track with crown radius R_r across,
    so the principal relative curvatures are A = 1/(2R_w), B = 1/(2R_r) on aligned axes.
    Hertz's solution for the elliptical contact (Johnson, *Contact Mechanics*, 1985,
    eqs. 4.39, with the pressure p₀√(1 − x²/a² − y²/b²), a ≥ b, e² = 1 − b²/a²) gives

        B'/A' = ((a/b)²·E(e) − K(e)) / (K(e) − E(e)),   A' = min(A, B), B' = max(A, B),
        δ = (p₀/E*)·b·K(e),   A' = (p₀/E*)·b·(K − E)/(e²a²),   P = (2/3)π·a·b·p₀,

    K, E the complete elliptic integrals of modulus e. Eliminating a, b, p₀:

        P = C_H·δ^{3/2},   C_H = (2/3)π·E*·K(e)^{−3/2}·((K(e) − E(e))/(A'·e²))^{1/2},

    with E* = E/(2(1 − ν²)) for two bodies of the same material. For A = B it becomes the
    circular (4/3)·E*·√R with 1/R = 2A (checked in the tests).

    Parameters
    ----------
    wheel_radius, rail_profile_radius : float
        R_w, R_r [m], > 0.
    young_modulus : float
        E [Pa], > 0 (wheel and rail steel alike).
    poisson_ratio : float
        ν, in (−1, 0.5).
    """
    Rw = physical("contact.wheel_radius", wheel_radius, "contact_radius")
    Rr = physical("contact.rail_profile_radius", rail_profile_radius, "contact_radius")
    E = physical("contact.young_modulus", young_modulus, "E")
    nu = in_range("contact.poisson_ratio", poisson_ratio, -1.0, 0.5, closed=False)
    e_star = E / (2.0 * (1.0 - nu**2))
    A, B = sorted((1.0 / (2.0 * Rw), 1.0 / (2.0 * Rr)))
    ratio = B / A
    if ratio < NEAR_CIRCULAR:
        # Nearly circular: the elliptic relations cancel to round-off (both sides O(e²)), while
        # the equivalent sphere R_e = 1/(2√(AB)) is exact to < 1e-7 here (measured at B/A = 1.002).
        return 4.0 / 3.0 * e_star * math.sqrt(1.0 / (2.0 * math.sqrt(A * B)))

    def curvature_ratio(m: float) -> float:  # m = e²
        K, Ee = ellipk(m), ellipe(m)
        return (Ee / (1.0 - m) - K) / (K - Ee) - ratio

    # The ratio grows monotonically from 1 (m → 0) to ∞ (m → 1); bracket away from both ends.
    from scipy.optimize import brentq  # here, not at import: scipy.optimize costs ~0.1 s

    m = brentq(curvature_ratio, 1e-12, 1.0 - 1e-15, xtol=1e-15, rtol=1e-14)
    K, Ee = ellipk(m), ellipe(m)
    return float(2.0 / 3.0 * math.pi * e_star * K**-1.5 * math.sqrt((K - Ee) / (A * m)))


def rail_transition_weight(x: np.ndarray, deck_length: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Weight s(x) of the deck's motion in the rail height and ds/dx [1/m] (module docstring, *Rail transition*).

    s = 1 on the deck and 0 off it farther than ``length``/2 [m] from its ends; in between the
    C² smoothstep 6u⁵ − 15u⁴ + 10u³ of u = (x + ℓ/2)/ℓ at the entry, (L + ℓ/2 − x)/ℓ at the exit.
    ``length`` 0 gives the kinked rail: s = 1 on [0, L], 0 outside. Shapes of ``x``.
    """
    x = np.asarray(x, dtype=float)
    L, ell = float(deck_length), float(length)
    if ell <= 0.0:
        return ((x >= 0.0) & (x <= L)).astype(float), np.zeros_like(x)
    if ell > L:
        raise ValueError(f"contact.rail_transition = {ell} m must not exceed the deck length {L} m")
    u_in, u_out = (x + 0.5 * ell) / ell, (L + 0.5 * ell - x) / ell
    u = np.clip(np.minimum(u_in, u_out), 0.0, 1.0)
    sign = np.where(u_in <= u_out, 1.0, -1.0)
    w = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    dw = 30.0 * u**2 * (1.0 - u) ** 2 * sign / ell
    return w, np.where((u > 0.0) & (u < 1.0), dw, 0.0)
