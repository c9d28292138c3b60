"""The thesis's structures, built by name.

Every structure the thesis analyses is available from `structure_by_name`; `NAMES` lists
them and `describe` says where each comes from. Parameters are those of the thesis's
tables; where a table leaves a value out, or states one its own numbers contradict, the
value used here is the one the thesis's frequencies imply (found by fitting them, see
the notes below and tests/fe_frame/fem/test_frequencies_thesis.py):

* Table 4.2 (viaduct frames) states 25 m members and no area A. Its Table 4.3
  frequencies are those of **30 m** members (the Table 2.3 geometry) with A = 8.7 m²,
  m = 1.2e4 kg/m, E = 2.87e9 Pa, I = 2.9 m⁴ and 5 m elements: all 15 values agree to
  0.016 %, while 25 m members miss by 43 % whatever A is. A least-squares fit of A alone
  (30 m members) gives 8.698 m². The ``table_4_2_viaduct_*`` frames therefore use 30 m;
  the ``*_25m`` variants keep the stated length.
* §5.2 (cracked storey frames, "the structure of Table 4.2") numbers 15 elements per
  storey with the top-beam centre at point 8, i.e. 5 elements of 5 m per member: 25 m
  members, as stated. Its critical speeds fit this too (cracked deck mode × car length
  23.5 m = 58.8, 51.5, 49.7 m/s against DMF maxima at 58, 50, 48 m/s).
* §5.1 (cracked bay frames) gives neither A nor the b × h the crack needs. Its first two
  frequencies fit A = 8.7 m² (Table 2.3's) and a rectangle of h = 2.0 m, b = 4.35 m
  (so A = b·h and I = b·h³/12 = 2.9 m⁴) with a plane-strain crack: fitting h alone gives
  1.9994, 1.9988, 2.0001 m for the 1-, 2-, 3-bay frames; all six values then agree to
  0.005 %. The same b × h is given to the other 2.87e9 Pa / 2.9 m⁴ sections so that
  cracks can be placed in them (an assumption where the thesis cracks none of them).
* Table 3.4 (cracked cantilever) is reproduced to all printed digits with 16 elements
  (0.05 m) and a plane-strain crack; the text's "E' = E for plane stress" gives 26.1063
  instead of 26.1141 Hz.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import replace
from typing import Literal

from fe_frame._checks import in_range, positive_int
from fe_frame.fem.mesh import Mesh, mesh_structure
from fe_frame.structure.frames import Cantilever, Crack, PlaneFrame, SimplySupportedBeam, Structure
from fe_frame.structure.section import Section

# --- Sections -------------------------------------------------------------------------

#: Table 2.1: 2 × 2 cm steel, E = 200 GPa, ρ = 7800 kg/m³.
SMALL_FRAME_SECTION = Section.rectangular(E=200e9, rho=7800.0, b=0.02, h=0.02)

#: b × h [m] implied by the §5.1 frequencies for A = 8.7 m², I = 2.9 m⁴ (see module notes).
IMPLIED_B_H = (4.35, 2.0)

#: Table 2.3 (Yang et al. 1997): E = 2.87e9 Pa, I = 2.9 m⁴, A = 8.7 m², m = 2303 kg/m.
STOREY_FRAME_SECTION = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=2303.0, b=IMPLIED_B_H[0], h=IMPLIED_B_H[1])

#: §5.1 frame: m, E, I of Table 3.1 (= Table 2.3); A and b × h implied by its frequencies.
CRACKED_BAY_FRAME_SECTION = STOREY_FRAME_SECTION

#: Table 4.2 (Lou et al. 2005 values): E = 2.87e9 Pa, I = 2.9 m⁴, m = 1.2e4 kg/m; A = 8.7 m²
#: implied by Table 4.3 (not stated), b × h as §5.1 (assumed; used by the §5.2 cracks).
VIADUCT_SECTION = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=1.2e4, b=IMPLIED_B_H[0], h=IMPLIED_B_H[1])

#: Table 3.1 (Neves et al. 2012): E, I, m as Table 2.3. A is not stated and does not enter
#: the bending modes of a simply supported beam; Table 2.3's 8.7 m² is used.
NEVES_SECTION = STOREY_FRAME_SECTION

#: Table 3.2 (Yang et al. 1999): E = 29.43 GPa, A = 7.94 m², I = 8.72 m⁴, m = 36e3 kg/m.
YANG_SECTION = Section(E=29.43e9, A=7.94, I=8.72, mass_per_length=36e3)

#: Table 3.3 (Lou et al. 2005): E = 2.943e10 Pa, I = 2.88 m⁴, m = 1.2e4 kg/m. A is not stated
#: and only moves the beam's axial modes, which a vertical load does not excite; 8.7 m² is used.
LOU_SECTION = Section(E=2.943e10, A=8.7, I=2.88, mass_per_length=1.2e4)

#: §3.4.1 (Shifrin & Ruotolo 1999): 2 × 2 cm, E = 210 GPa, ν = 0.3, ρ = 7800 kg/m³.
CANTILEVER_SECTION = Section.rectangular(E=210e9, rho=7800.0, b=0.02, h=0.02, nu=0.3)

# --- Geometry -------------------------------------------------------------------------

SMALL_FRAME_COLUMN = 1.0  # L2 of Table 2.1 [m]
SMALL_FRAME_ELEMENT = 0.25  # §2.3.1.1 [m]
SMALL_FRAME_ELEMENT_FINE = 0.125  # §2.3.1.2 [m]
STOREY_FRAME_MEMBER = 30.0  # Table 2.3 [m]
VIADUCT_MEMBER_IMPLIED = 30.0  # what Table 4.3's frequencies imply [m]
VIADUCT_MEMBER_STATED = 25.0  # Table 4.2 and §5.2 [m]
CRACKED_BAY_FRAME_MEMBER = 35.0  # §5.1 [m]
THESIS_ELEMENT = 5.0  # Tables 2.3, 4.3, §5.1, §5.2 [m]
CRACK_DEPTH_RATIO_CH5 = 0.4  # §5.1, §5.2
CANTILEVER_ELEMENTS = 16  # reproduces Table 3.4 to all printed digits
BEAM_ELEMENTS = 10  # chapter 3 beams: the thesis gives no mesh; 10 elements per span


def crack_at_point(
    structure: Structure, point: int, depth_ratio: float, plane: Literal["strain", "stress"] = "strain", *,
    mesh: Mesh | None = None,
) -> Crack:
    """A crack at the centre of the element the thesis numbers ``point`` (1-based).

    Parameters
    ----------
    structure : PlaneFrame, SimplySupportedBeam or Cantilever
        The structure (its mesh fixes which member and where the point lies).
    point : int
        Thesis point number: element index + 1 (see `fe_frame.fem.mesh.Mesh.point`).
    depth_ratio : float
        a/h [-].
    plane : {"strain", "stress"}
        Crack flexibility model.
    mesh : Mesh, optional
        ``structure``'s mesh, if the caller has it (else it is meshed here).

    Returns
    -------
    Crack
        Referring to the member, at the element centre's distance from the member start [m].
    """
    mesh = mesh_structure(structure) if mesh is None else mesh
    e, xi = mesh.point(point)
    m = int(mesh.element_member[e])
    k = mesh.members[m].elements.index(e)
    return Crack(m, (k + xi) * mesh.element_length(e), depth_ratio, plane)


def small_frame(
    bays: int, *, top_beam_length: float = 1.0, element_size: float = SMALL_FRAME_ELEMENT
) -> PlaneFrame:
    """The Table 2.1 steel frame: ``bays`` beams of L1 = ``top_beam_length`` [m] on 1 m columns."""
    return PlaneFrame.regular(
        bays=bays, storeys=1, bay_length=top_beam_length, storey_height=SMALL_FRAME_COLUMN,
        section=SMALL_FRAME_SECTION, element_size=element_size,
    )


def storey_frame(storeys: int) -> PlaneFrame:
    """The Table 2.3 one-bay frame of ``storeys`` storeys, 30 m members, 5 m elements."""
    return PlaneFrame.regular(
        bays=1, storeys=storeys, bay_length=STOREY_FRAME_MEMBER, storey_height=STOREY_FRAME_MEMBER,
        section=STOREY_FRAME_SECTION, element_size=THESIS_ELEMENT,
    )


def viaduct_frame(bays: int, *, member_length: float = VIADUCT_MEMBER_IMPLIED) -> PlaneFrame:
    """The Table 4.2 viaduct: ``bays`` bays, one storey, 5 m elements.

    ``member_length`` defaults to the 30 m that the Table 4.3 frequencies imply; pass 25.0
    for the length the table states.
    """
    return PlaneFrame.regular(
        bays=bays, storeys=1, bay_length=member_length, storey_height=member_length,
        section=VIADUCT_SECTION, element_size=THESIS_ELEMENT,
    )


def cracked_bay_frame(
    bays: int, *, crack_point: int | None = 11, depth_ratio: float = CRACK_DEPTH_RATIO_CH5
) -> PlaneFrame:
    """The §5.1 frame: ``bays`` bays of 35 m members, 5 m elements (21 for one bay).

    ``crack_point`` is the thesis point number of the cracked element centre (None: intact).
    """
    frame = PlaneFrame.regular(
        bays=bays, storeys=1, bay_length=CRACKED_BAY_FRAME_MEMBER, storey_height=CRACKED_BAY_FRAME_MEMBER,
        section=CRACKED_BAY_FRAME_SECTION, element_size=THESIS_ELEMENT,
    )
    if crack_point is None:
        return frame
    return replace(frame, cracks=(crack_at_point(frame, crack_point, depth_ratio),))


def cracked_storey_frame(
    storeys: int, *, crack_point: int | None = None, depth_ratio: float = CRACK_DEPTH_RATIO_CH5
) -> PlaneFrame:
    """The §5.2 frame: one bay, ``storeys`` storeys of the Table 4.2 viaduct, 25 m members, 5 m elements.

    ``crack_point`` is the thesis point number of the cracked element centre (None: intact).
    """
    frame = PlaneFrame.regular(
        bays=1, storeys=storeys, bay_length=VIADUCT_MEMBER_STATED, storey_height=VIADUCT_MEMBER_STATED,
        section=VIADUCT_SECTION, element_size=THESIS_ELEMENT,
    )
    if crack_point is None:
        return frame
    return replace(frame, cracks=(crack_at_point(frame, crack_point, depth_ratio),))


def cracked_cantilever(*, elements: int = CANTILEVER_ELEMENTS, depth_ratio: float = 0.1) -> Cantilever:
    """§3.4.1: 0.8 m steel cantilever, crack a/h = ``depth_ratio`` 0.12 m from the clamp, plane strain."""
    positive_int("elements", elements)
    in_range("depth_ratio", depth_ratio, 0.0, 0.8)
    return Cantilever(0.8, CANTILEVER_SECTION, 0.8 / elements, cracks=(Crack(0, 0.12, depth_ratio, "strain"),))


def _beam(length: float, section: Section) -> SimplySupportedBeam:
    return SimplySupportedBeam(length, section, length / BEAM_ELEMENTS)


#: §5.2: the crack point of each frame's largest DMF (thesis.json section_5_2_dmf_maxima).
SECTION_5_2_CRACK_POINTS = {1: 8, 2: 23, 3: 38}

def _registry() -> dict[str, tuple[Callable[[], Structure], str]]:
    """name -> (builder, one-line description), in the order of the thesis."""
    reg: dict[str, tuple[Callable[[], Structure], str]] = {}
    for n in range(1, 5):
        reg[f"table_2_1_frame_{n}_bay"] = (
            lambda n=n: small_frame(n),
            f"Table 2.1/2.2: {n}-bay steel frame, L1 = L2 = 1 m, 2×2 cm, 0.25 m elements",
        )
    for n in range(1, 4):
        for L1 in (1.5, 2.0):
            reg[f"table_2_1_frame_{n}_bay_L1_{L1}"] = (
                lambda n=n, L1=L1: small_frame(n, top_beam_length=L1),
                f"§2.3.1.1: {n}-bay steel frame with top beams L1 = {L1} m, 1 m columns, 0.25 m elements",
            )
        reg[f"section_2_3_1_2_frame_{n}_bay"] = (
            lambda n=n: small_frame(n, element_size=SMALL_FRAME_ELEMENT_FINE),
            f"§2.3.1.2: {n}-bay steel frame, L1 = L2 = 1 m, 0.125 m elements",
        )
    for n in range(1, 5):
        reg[f"table_2_3_storey_frame_{n}"] = (
            lambda n=n: storey_frame(n),
            f"Table 2.3/2.4: 1-bay {n}-storey frame, 30 m members, m = 2303 kg/m, 5 m elements",
        )
    for n in range(1, 4):
        reg[f"table_4_2_viaduct_{n}_bay"] = (
            lambda n=n: viaduct_frame(n),
            f"Table 4.2/4.3: {n}-bay viaduct frame, 30 m members (implied by Table 4.3; stated 25 m), "
            "m = 1.2e4 kg/m, A = 8.7 m² (implied), 5 m elements",
        )
        reg[f"table_4_2_viaduct_{n}_bay_25m"] = (
            lambda n=n: viaduct_frame(n, member_length=VIADUCT_MEMBER_STATED),
            f"Table 4.2 as stated: {n}-bay viaduct frame, 25 m members, A = 8.7 m², 5 m elements",
        )
    for n in range(1, 4):
        reg[f"section_5_1_frame_{n}_bay"] = (
            lambda n=n: cracked_bay_frame(n, crack_point=None),
            f"§5.1 intact: {n}-bay frame, 35 m members, m = 2303 kg/m, 5 m elements",
        )
        reg[f"section_5_1_cracked_frame_{n}_bay"] = (
            lambda n=n: cracked_bay_frame(n),
            f"§5.1: {n}-bay frame, 35 m members, crack a/h = 0.4 at point 11 (top-beam centre), plane strain",
        )
    for n in range(1, 4):
        reg[f"section_5_2_storey_frame_{n}_storey"] = (
            lambda n=n: cracked_storey_frame(n),
            f"§5.2 intact: 1-bay {n}-storey viaduct frame, 25 m members, m = 1.2e4 kg/m, 5 m elements",
        )
        reg[f"section_5_2_cracked_storey_frame_{n}_storey"] = (
            lambda n=n: cracked_storey_frame(n, crack_point=SECTION_5_2_CRACK_POINTS[n]),
            f"§5.2: 1-bay {n}-storey viaduct frame, 25 m members, crack a/h = 0.4 at point "
            f"{SECTION_5_2_CRACK_POINTS[n]} (top-beam centre, largest DMF)",
        )
    reg["neves_beam"] = (
        lambda: _beam(25.0, NEVES_SECTION),
        "Table 3.1 (Neves et al. 2012): simply supported 25 m beam, m = 2303 kg/m, 10 elements",
    )
    reg["yang_beam"] = (
        lambda: _beam(30.0, YANG_SECTION),
        "Table 3.2 (Yang et al. 1999): simply supported 30 m beam, m = 36e3 kg/m, 10 elements",
    )
    reg["lou_beam"] = (
        lambda: _beam(32.0, LOU_SECTION),
        "Table 3.3 (Lou et al. 2005): simply supported 32 m beam, m = 1.2e4 kg/m, 10 elements",
    )
    reg["cracked_cantilever"] = (
        cracked_cantilever,
        "§3.4.1/Table 3.4: 0.8 m cantilever, 2×2 cm, crack a = 2 mm at 0.12 m from the clamp, 16 elements",
    )
    reg["intact_cantilever"] = (
        lambda: replace(cracked_cantilever(), cracks=()),
        "§3.4.1 without its crack: 0.8 m cantilever, 2×2 cm, 16 elements",
    )
    return reg


_BUILDERS = _registry()

#: Every name `structure_by_name` accepts, in registration order.
NAMES: tuple[str, ...] = tuple(_BUILDERS)

#: The structure `vsi modes` analyses when given none (the 3-bay frame of Table 4.3).
DEFAULT_NAME = "table_4_2_viaduct_3_bay"


def structure_by_name(name: str) -> Structure:
    """The thesis structure called ``name`` (one of `NAMES`).

    Raises
    ------
    ValueError
        If ``name`` is unknown; the message suggests near matches.
    """
    try:
        builder, _ = _BUILDERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"structure name {name!r} is unknown; {_suggest(name)}") from None
    return builder()


def describe(name: str) -> str:
    """One line saying what the structure ``name`` is and where its parameters come from."""
    if name not in _BUILDERS:
        raise ValueError(f"structure name {name!r} is unknown; {_suggest(name)}")
    return _BUILDERS[name][1]


def _suggest(name: object) -> str:
    stem = re.split(r"_\d", str(name))[0]
    near = [n for n in NAMES if n.startswith(stem)] if stem else []
    listing = near if near else list(NAMES)
    return "known names: " + ", ".join(listing)
