"""Member cross-sections and material."""

from __future__ import annotations

from dataclasses import dataclass

from fe_frame._checks import in_range, non_negative, positive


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
        positive("Section.E", self.E)
        positive("Section.A", self.A)
        positive("Section.I", self.I)
        positive("Section.mass_per_length", self.mass_per_length)
        non_negative("Section.b", self.b)
        non_negative("Section.h", self.h)
        in_range("Section.nu", self.nu, 0.0, 0.5, closed=False)

    @classmethod
    def rectangular(cls, *, E: float, rho: float, b: float, h: float, nu: float = 0.3) -> Section:
        """Solid rectangle b × h of density ``rho`` [kg/m³]: A = b·h, I = b·h³/12."""
        positive("Section.b", b)
        positive("Section.h", h)
        positive("rho", rho)
        return cls(E=E, A=b * h, I=b * h**3 / 12.0, mass_per_length=rho * b * h, b=b, h=h, nu=nu)

    @property
    def has_dimensions(self) -> bool:
        """True when b and h are known (a crack can be placed in this section)."""
        return self.b > 0.0 and self.h > 0.0
