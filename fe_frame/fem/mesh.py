"""Meshes: nodes, 2-node beam elements, members, supports, cracks and the deck chain.

DOF convention: node n carries global DOFs 3n (u_x), 3n+1 (u_y, upward) and 3n+2
(rotation θ_z, counter-clockwise). Element e runs from node ``elements[e, 0]`` to
``elements[e, 1]``; its local axis points that way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from fe_frame.structure.frames import Cantilever, Crack, PlaneFrame, SimplySupportedBeam, Structure
from fe_frame.structure.section import Section

DOF_PER_NODE = 3


@dataclass(frozen=True)
class Member:
    """A straight member split into equal elements.

    ``kind`` is "beam" or "column"; ``storey`` and ``bay`` locate it in the frame
    (a column's ``bay`` is its column line, 0 = leftmost).
    """

    kind: Literal["beam", "column"]
    storey: int
    bay: int
    start: tuple[float, float]
    end: tuple[float, float]
    elements: tuple[int, ...]
    section: Section

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)


@dataclass(frozen=True)
class ElementCrack:
    """A crack inside one element: ``xi`` is its position from the element's first node / length."""

    xi: float
    depth_ratio: float
    plane: Literal["strain", "stress"]


@dataclass(frozen=True)
class Mesh:
    """A finite-element mesh of a plane structure.

    Attributes
    ----------
    nodes : ndarray, shape (n_nodes, 2)
        Node coordinates [m].
    elements : ndarray of int, shape (n_elements, 2)
        Node indices of each element.
    element_member : ndarray of int, shape (n_elements,)
        Member index of each element.
    members : tuple of Member
        In the thesis's point-numbering order, so that element index + 1 is the thesis's
        point number (element centres numbered per storey: left column bottom to top, then
        per bay the beam left to right and the column at its right end top to bottom).
    fixed_dofs : ndarray of int
        Global DOFs held at zero.
    cracks : dict[int, tuple[ElementCrack, ...]]
        Cracked elements and their cracks, in the order the structure lists them (an element
        may hold several: `fe_frame.fem.cracked.multi_crack_local_stiffness`).
    deck_elements : ndarray of int
        The ordered chain of elements the train runs on, left to right.
    """

    nodes: np.ndarray
    elements: np.ndarray
    element_member: np.ndarray
    members: tuple[Member, ...]
    fixed_dofs: np.ndarray
    cracks: dict
    deck_elements: np.ndarray

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.elements.shape[0])

    @property
    def n_dofs(self) -> int:
        return DOF_PER_NODE * self.n_nodes

    def element_section(self, e: int) -> Section:
        return self.members[int(self.element_member[e])].section

    def element_length(self, e: int) -> float:
        a, b = self.elements[e]
        return float(np.hypot(*(self.nodes[b] - self.nodes[a])))

    def element_dofs(self, e: int) -> np.ndarray:
        """The 6 global DOFs of element ``e``: (u_x, u_y, θ) at node 1, then at node 2."""
        a, b = self.elements[e]
        return np.r_[3 * a : 3 * a + 3, 3 * b : 3 * b + 3]

    def total_mass(self) -> float:
        """Σ m·L over all elements [kg]."""
        return float(
            sum(self.element_section(e).mass_per_length * self.element_length(e) for e in range(self.n_elements))
        )

    def member_point(self, member: int, xi: float) -> tuple[int, float]:
        """(element, local ξ) of the point at fraction ``xi`` ∈ [0, 1] along ``member``."""
        if not 0 <= member < len(self.members):
            raise ValueError(f"member must be in [0, {len(self.members) - 1}], got {member!r}")
        if not 0.0 <= xi <= 1.0:
            raise ValueError(f"xi must lie in [0, 1] along the member, got {xi!r}")
        els = self.members[member].elements
        s = xi * len(els)
        k = min(int(s), len(els) - 1)
        return els[k], s - k

    def point(self, number: int) -> tuple[int, float]:
        """(element, 0.5) of the thesis's point ``number`` (1-based element-centre numbering)."""
        if isinstance(number, bool) or int(number) != number or not 1 <= number <= self.n_elements:
            raise ValueError(f"point number must be an integer in [1, {self.n_elements}], got {number!r}")
        return int(number) - 1, 0.5


def _divisions(length: float, size: float) -> int:
    return max(1, math.ceil(length / size - 1e-9))


class _MeshBuilder:
    """Collects nodes (merged by grid key) and elements member by member."""

    def __init__(self) -> None:
        self.coords: list[tuple[float, float]] = []
        self.keys: dict[tuple, int] = {}
        self.elements: list[tuple[int, int]] = []
        self.element_member: list[int] = []
        self.members: list[Member] = []

    def node(self, key: tuple, xy: tuple[float, float]) -> int:
        if key not in self.keys:
            self.keys[key] = len(self.coords)
            self.coords.append(xy)
        return self.keys[key]

    def member(self, kind, storey, bay, start_key, start, end_key, end, section, size) -> None:
        n = _divisions(math.dist(start, end), size)
        idx = len(self.members)
        nodes = [self.node(start_key, start)]
        for k in range(1, n):
            t = k / n
            xy = (start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))
            nodes.append(self.node(("m", idx, k), xy))
        nodes.append(self.node(end_key, end))
        first = len(self.elements)
        for a, b in zip(nodes[:-1], nodes[1:]):
            self.elements.append((a, b))
            self.element_member.append(idx)
        self.members.append(
            Member(kind, storey, bay, start, end, tuple(range(first, first + n)), section)
        )

    def finish(self, fixed_nodes_dofs, cracks, deck_elements) -> Mesh:
        members = tuple(self.members)
        _refuse_coincident(cracks)
        element_cracks: dict[int, tuple[ElementCrack, ...]] = {}
        for i, c in enumerate(cracks):
            e, crack = _place_crack(members, c, i)
            element_cracks[e] = element_cracks.get(e, ()) + (crack,)  # a second crack adds, never replaces
        return Mesh(
            nodes=np.asarray(self.coords, dtype=float),
            elements=np.asarray(self.elements, dtype=int),
            element_member=np.asarray(self.element_member, dtype=int),
            members=members,
            fixed_dofs=np.asarray(sorted(fixed_nodes_dofs), dtype=int),
            cracks=element_cracks,
            deck_elements=np.asarray(deck_elements, dtype=int),
        )


def _refuse_coincident(cracks: tuple[Crack, ...]) -> None:
    """Two cracks at one section of one member are refused, naming both: their flexibilities do not add
    (one section holds one crack; give it the combined depth)."""
    seen: dict[tuple[int, float], int] = {}
    for i, c in enumerate(cracks):
        key = (int(c.member), float(c.position))
        if key in seen:
            j = seen[key]
            raise ValueError(f"cracks[{j}] and cracks[{i}] both lie at position = {c.position} m on member {c.member}; "
                             "one section holds one crack: give a single crack of the combined depth")
        seen[key] = i


def _place_crack(members: tuple[Member, ...], crack: Crack, i: int) -> tuple[int, ElementCrack]:
    if crack.member >= len(members):
        raise ValueError(
            f"cracks[{i}].member = {crack.member} does not exist (the structure has {len(members)} members)"
        )
    m = members[crack.member]
    if crack.position > m.length * (1 + 1e-12):
        raise ValueError(
            f"cracks[{i}].position = {crack.position} m lies outside member {crack.member} "
            f"of length {m.length} m"
        )
    if not m.section.has_dimensions:
        raise ValueError(
            f"cracks[{i}] is in member {crack.member}, whose section has no b × h (Section.b, Section.h)"
        )
    n = len(m.elements)
    s = min(crack.position / m.length, 1.0) * n
    k = min(int(s), n - 1)
    return m.elements[k], ElementCrack(xi=s - k, depth_ratio=crack.depth_ratio, plane=crack.plane)


def mesh_plane_frame(frame: PlaneFrame) -> Mesh:
    """Mesh a `PlaneFrame`; members in the thesis's point-numbering order."""
    xs = np.concatenate([[0.0], np.cumsum(frame.bay_lengths)])
    ys = np.concatenate([[0.0], np.cumsum(frame.storey_heights)])
    nb, ns = frame.n_bays, frame.n_storeys
    size = frame.element_size
    mb = _MeshBuilder()

    def joint(i: int, j: int):
        return ("j", i, j), (float(xs[i]), float(ys[j]))

    for s in range(ns):
        k0, p0 = joint(0, s)
        k1, p1 = joint(0, s + 1)
        mb.member("column", s, 0, k0, p0, k1, p1, frame.column_section, size)
        for b in range(nb):
            ka, pa = joint(b, s + 1)
            kb, pb = joint(b + 1, s + 1)
            mb.member("beam", s, b, ka, pa, kb, pb, frame.beam_section, size)
            kt, pt = joint(b + 1, s + 1)
            kd, pd = joint(b + 1, s)
            mb.member("column", s, b + 1, kt, pt, kd, pd, frame.column_section, size)

    fixed = [3 * mb.keys[("j", i, 0)] + d for i in range(nb + 1) for d in range(3)]
    deck = [e for m in mb.members if m.kind == "beam" and m.storey == ns - 1 for e in m.elements]
    return mb.finish(fixed, frame.cracks, deck)


def mesh_single_beam(beam: SimplySupportedBeam | Cantilever, *, supports: str) -> Mesh:
    """Mesh a single horizontal beam with ``supports`` "pinned-roller" or "clamped-free"."""
    mb = _MeshBuilder()
    mb.member("beam", 0, 0, ("j", 0), (0.0, 0.0), ("j", 1), (beam.length, 0.0), beam.section, beam.element_size)
    left, right = mb.keys[("j", 0)], mb.keys[("j", 1)]
    if supports == "pinned-roller":
        fixed = [3 * left, 3 * left + 1, 3 * right + 1]
    elif supports == "clamped-free":
        fixed = [3 * left, 3 * left + 1, 3 * left + 2]
    else:
        raise ValueError(f"supports must be 'pinned-roller' or 'clamped-free', got {supports!r}")
    return mb.finish(fixed, beam.cracks, list(mb.members[0].elements))


#: A structure meshed into more DOFs than this is refused before any array is built: the reference
#: back end's column cache and histories grow with it, and 1e-4 m elements on a 210 m frame
#: (6e6 DOFs) ran for minutes without a word.
MAX_DOFS = 200_000


def estimated_dofs(structure: Structure) -> tuple[int, int]:
    """(elements, DOFs) the mesh of ``structure`` will have (3 per node, supports included), without meshing."""
    size = structure.element_size
    if isinstance(structure, PlaneFrame):
        nb, ns = len(structure.bay_lengths), len(structure.storey_heights)
        n_el = (sum(_divisions(h, size) for h in structure.storey_heights) * (nb + 1)
                + sum(_divisions(b, size) for b in structure.bay_lengths) * ns)
        members = (nb + 1) * ns + nb * ns
        n_nodes = n_el - members + (nb + 1) * (ns + 1)  # interior nodes of every member + the joints
    else:
        n_el = _divisions(structure.length, size)
        n_nodes = n_el + 1
    return n_el, 3 * n_nodes


def check_mesh_size(structure: Structure) -> None:
    """Refuse a structure whose mesh would exceed `MAX_DOFS`, naming its element size and the counts."""
    n_el, n_dof = estimated_dofs(structure)
    if n_dof > MAX_DOFS:
        raise ValueError(
            f"element_size = {structure.element_size:g} m gives {n_el} elements ({n_dof} DOFs), more than the "
            f"{MAX_DOFS} DOFs accepted; use a larger element_size"
        )


def mesh_structure(structure: Structure) -> Mesh:
    """The mesh of any structure description: frames in the thesis's point order, beams pinned-roller,
    cantilevers clamped-free. Refused before any work when it would exceed `MAX_DOFS`, or when it is not a
    structure description (naming what it got)."""
    if not isinstance(structure, PlaneFrame | SimplySupportedBeam | Cantilever):
        raise ValueError(f"structure must be a PlaneFrame, SimplySupportedBeam or Cantilever (fe_frame.structure; "
                         "a thesis structure by name: fe_frame.fem.structure_library.structure_by_name), got "
                         f"{structure!r}")
    check_mesh_size(structure)
    if isinstance(structure, PlaneFrame):
        return mesh_plane_frame(structure)
    if isinstance(structure, SimplySupportedBeam):
        return mesh_single_beam(structure, supports="pinned-roller")
    if isinstance(structure, Cantilever):
        return mesh_single_beam(structure, supports="clamped-free")
    raise TypeError("structure must be a PlaneFrame, SimplySupportedBeam or Cantilever, "
                    f"not {type(structure).__name__}")
