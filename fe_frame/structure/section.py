"""Member cross-sections and material."""

from __future__ import annotations

import math
from dataclasses import dataclass

from fe_frame._checks import in_range, non_negative, positive
from fe_frame.ranges import physical


@dataclass(frozen=True)
class Section:
    """Euler–Bernoulli member section and material.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    A : float
        Cross-section area [m²] (axial stiffness E·A).
    I : float
        Second moment of area about the bending axis [m⁴].
    mass_per_length : float
        Mass per unit length m = ρ·A [kg/m].
    b, h : float, optional
        Width and depth of the rectangular section [m]; needed only by a cracked element
        (the crack runs across the width b into the depth h). 0 means "not given".
    nu : float
        Poisson's ratio [-], used by the plane-strain crack flexibility.
    """

    E: float
    A: float
    I: float  # noqa: E741 (the book's name)
    mass_per_length: float
    b: float = 0.0
    h: float = 0.0
    nu: float = 0.3

    def __post_init__(self) -> None:
        physical("Section.E", self.E, "E")
        physical("Section.A", self.A, "area")
        physical("Section.I", self.I, "second_moment")
        physical("Section.mass_per_length", self.mass_per_length, "mass_per_length")
        non_negative("Section.b", self.b)
        non_negative("Section.h", self.h)
        in_range("Section.nu", self.nu, 0.0, 0.5, closed=False)

    @classmethod
    def rectangular(cls, *, E: float, rho: float, b: float, h: float, nu: float = 0.3) -> Section:
        """Solid rectangle b × h of density ``rho`` [kg/m³]: A = b·h, I = b·h³/12."""
        positive("Section.b", b)
        positive("Section.h", h)
        physical("Section.rho", rho, "rho")
        return cls(E=E, A=b * h, I=b * h**3 / 12.0, mass_per_length=rho * b * h, b=b, h=h, nu=nu)

    @property
    def radius_of_gyration(self) -> float:
        """r = √(I/A) [m]."""
        return math.sqrt(self.I / self.A)

    @property
    def has_dimensions(self) -> bool:
        """True when b and h are known (a crack can be placed in this section)."""
        return self.b > 0.0 and self.h > 0.0


def check_member_length(section: Section, length: float, where: str) -> None:
    """Refuse a member shorter than its section's radius of gyration r = √(I/A).

    Such a member is a block, not a beam: the Euler–Bernoulli element (plane sections, no
    shear strain, no rotary inertia) overestimates its first bending frequency about 1/0.16 ≈ 6
    times at L = r (Timoshenko's factor 1/√(1 + π²(r/L)²(1 + E/(κG))), E/(κG) ≈ 3.1 for a
    solid rectangle). Beams and columns of the thesis have L/r ≥ 11; an I of 1e6 m⁴ typed for
    1e-6 gives r of kilometres.
    """
    if not isinstance(section, Section):
        raise ValueError(f"{where}: the member's section must be a Section, got {section!r}")
    r = section.radius_of_gyration
    if r > length:
        raise ValueError(f"{where}: the section's radius of gyration √(I/A) = √({section.I:g} m⁴ / {section.A:g} m²) "
                         f"= {r:.4g} m exceeds the member's length {length:g} m (a block, not a beam); "
                         "check A and I")
