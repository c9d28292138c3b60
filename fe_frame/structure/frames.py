"""Structure descriptions: plane frames (bays × storeys), simply supported beams, cantilevers.

Each description is a frozen, validated dataclass; `fe_frame.fem.mesh.mesh_structure` turns it
into a `Mesh`.
Members of a frame are generated in the thesis's point-numbering order (see `Mesh`), so
element index + 1 is the thesis's element-centre point number.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

from fe_frame._checks import in_range, non_negative, positive, positive_int
from fe_frame.structure.section import Section, check_member_length

#: The depth ratios a/h for which the Tada stress-intensity fits of Qian et al. (1990)
#: are used here. F1 is quoted to 0.5 % for any a/h; the shear fit F2 carries a
#: 1/sqrt(1 - a/h) singularity and is unreliable beyond about 0.8.
CRACK_DEPTH_RATIO_MAX = 0.8


@dataclass(frozen=True)
class Crack:
    """An open edge crack (Qian et al. 1990) in one member.

    Parameters
    ----------
    member : int
        Member index (0-based, in the order of `Mesh.members`).
    position : float
        Distance of the crack from the member's start node [m].
    depth_ratio : float
        Crack depth over section depth, a/h [-], 0 ≤ a/h ≤ `CRACK_DEPTH_RATIO_MAX`.
    plane : {"strain", "stress"}
        E' = E/(1-ν²) (plane strain) or E' = E (plane stress) in the energy release rate.
    """

    member: int
    position: float
    depth_ratio: float
    plane: Literal["strain", "stress"] = "strain"

    def __post_init__(self) -> None:
        if isinstance(self.member, bool) or int(self.member) != self.member or self.member < 0:
            raise ValueError(f"Crack.member must be an integer >= 0, got {self.member!r}")
        non_negative("Crack.position", self.position)
        in_range("Crack.depth_ratio", self.depth_ratio, 0.0, CRACK_DEPTH_RATIO_MAX)
        if self.plane not in ("strain", "stress"):
            raise ValueError(f"Crack.plane must be 'strain' or 'stress', got {self.plane!r}")


@dataclass(frozen=True)
class PlaneFrame:
    """A rectangular plane frame of ``len(bay_lengths)`` bays and ``len(storey_heights)`` storeys.

    Column bases are fixed, joints rigid. The deck is the chain of top-storey beams.

    Parameters
    ----------
    bay_lengths : tuple of float
        Beam length of each bay, left to right [m].
    storey_heights : tuple of float
        Column height of each storey, bottom to top [m].
    beam_section, column_section : Section
        Sections of all beams and all columns.
    element_size : float
        Target element length [m]; each member gets ceil(L / size) equal elements.
    cracks : tuple of Crack
        Cracks, referring to members by index.
    """

    bay_lengths: tuple[float, ...]
    storey_heights: tuple[float, ...]
    beam_section: Section
    column_section: Section
    element_size: float
    cracks: tuple[Crack, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "bay_lengths", _lengths("PlaneFrame.bay_lengths", self.bay_lengths))
        object.__setattr__(self, "storey_heights", _lengths("PlaneFrame.storey_heights", self.storey_heights))
        _check_sections("PlaneFrame", beam_section=self.beam_section, column_section=self.column_section)
        object.__setattr__(self, "cracks", _cracks("PlaneFrame.cracks", self.cracks))
        if len(self.bay_lengths) == 0:
            raise ValueError("PlaneFrame.bay_lengths must hold at least one bay, got 0 bays")
        if len(self.storey_heights) == 0:
            raise ValueError("PlaneFrame.storey_heights must hold at least one storey, got 0 storeys")
        for i, v in enumerate(self.bay_lengths):
            positive(f"PlaneFrame.bay_lengths[{i}]", v)
        for j, v in enumerate(self.storey_heights):
            positive(f"PlaneFrame.storey_heights[{j}]", v)
        positive("PlaneFrame.element_size", self.element_size)
        for i, v in enumerate(self.bay_lengths):
            check_member_length(self.beam_section, v, f"PlaneFrame.bay_lengths[{i}]")
        for j, v in enumerate(self.storey_heights):
            check_member_length(self.column_section, v, f"PlaneFrame.storey_heights[{j}]")
        shortest = min(self.bay_lengths + self.storey_heights)
        if self.element_size > shortest * (1 + 1e-12):
            raise ValueError(
                f"PlaneFrame.element_size = {self.element_size} m is larger than the shortest "
                f"member ({shortest} m)"
            )

    @classmethod
    def regular(
        cls,
        *,
        bays: int,
        storeys: int,
        bay_length: float,
        storey_height: float,
        section: Section,
        element_size: float,
        column_section: Section | None = None,
        cracks: tuple[Crack, ...] = (),
    ) -> PlaneFrame:
        """Equal bays and equal storeys; the columns share the beams' section unless given."""
        positive_int("bays", bays)
        positive_int("storeys", storeys)
        return cls(
            bay_lengths=(bay_length,) * bays,
            storey_heights=(storey_height,) * storeys,
            beam_section=section,
            column_section=column_section or section,
            element_size=element_size,
            cracks=cracks,
        )

    @property
    def n_bays(self) -> int:
        return len(self.bay_lengths)

    @property
    def n_storeys(self) -> int:
        return len(self.storey_heights)


@dataclass(frozen=True)
class SimplySupportedBeam:
    """A single-span beam, pinned at x = 0 and on a roller at x = L; its deck is the beam."""

    length: float
    section: Section
    element_size: float
    cracks: tuple[Crack, ...] = field(default=())

    def __post_init__(self) -> None:
        positive("SimplySupportedBeam.length", self.length)
        positive("SimplySupportedBeam.element_size", self.element_size)
        _check_sections("SimplySupportedBeam", section=self.section)
        check_member_length(self.section, self.length, "SimplySupportedBeam.length")
        object.__setattr__(self, "cracks", _cracks("SimplySupportedBeam.cracks", self.cracks))
        if self.element_size > self.length * (1 + 1e-12):
            raise ValueError(
                f"SimplySupportedBeam.element_size = {self.element_size} m is larger than the "
                f"member ({self.length} m)"
            )


@dataclass(frozen=True)
class Cantilever:
    """A beam clamped at x = 0 and free at x = L (the thesis's crack validation, §3.4.1)."""

    length: float
    section: Section
    element_size: float
    cracks: tuple[Crack, ...] = field(default=())

    def __post_init__(self) -> None:
        positive("Cantilever.length", self.length)
        positive("Cantilever.element_size", self.element_size)
        _check_sections("Cantilever", section=self.section)
        check_member_length(self.section, self.length, "Cantilever.length")
        object.__setattr__(self, "cracks", _cracks("Cantilever.cracks", self.cracks))
        if self.element_size > self.length * (1 + 1e-12):
            raise ValueError(
                f"Cantilever.element_size = {self.element_size} m is larger than the member "
                f"({self.length} m)"
            )


Structure = PlaneFrame | SimplySupportedBeam | Cantilever


def _lengths(field_name: str, values: object) -> tuple[float, ...]:
    """``values`` as a tuple of floats, each a number (not a boolean or a string; `positive` checks the sign later)."""
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise ValueError(f"{field_name} must be a sequence of lengths [m], got {values!r}")
    values = list(values)
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise ValueError(f"{field_name}[{i}] must be a length [m], got {v!r}")
    return tuple(float(v) for v in values)


def _check_sections(owner: str, **sections: object) -> None:
    for name, sec in sections.items():
        if not isinstance(sec, Section):
            raise ValueError(f"{owner}.{name} must be a fe_frame.Section, got {sec!r}")


def _cracks(field_name: str, cracks: object) -> tuple[Crack, ...]:
    if isinstance(cracks, str | bytes) or not isinstance(cracks, Iterable):
        raise ValueError(f"{field_name} must be a sequence of fe_frame.Crack, got {cracks!r}")
    cracks = tuple(cracks)
    for i, c in enumerate(cracks):
        if not isinstance(c, Crack):
            raise ValueError(f"{field_name}[{i}] must be a fe_frame.Crack, got {c!r}")
    return cracks
