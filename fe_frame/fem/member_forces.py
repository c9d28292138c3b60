"""Member end forces as outputs: the force a member takes at one of its ends, e.g. a column's base shear.

The end forces of element e are its nodal forces f_e = K_e·u_e (global axes; K_e the element's
stiffness, cracked where it holds a crack, `fe_frame.fem.assembly.element_matrices`): the forces the
rest of the structure (or a support) exerts on the element at its two nodes. At a fixed column base
they are the support's reaction: ``component = "horizontal"`` at the bottom end is the column's base
shear [N]. Each force is linear in the displacements, so it is one row R (n_free,) with F = R·u,
evaluated on the full displacements by the reference and on Φ·q by reduced back ends.

They are static end forces: the element's own inertia and damping forces (small for an element
of a fine mesh) are not in them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from fe_frame.fem.assembly import DofMap, element_matrices
from fe_frame.fem.mesh import Mesh
from fe_frame.fem.points import RESERVED_NAME

ENDS = ("start", "end", "bottom", "top")
COMPONENTS = ("horizontal", "vertical")
_NAME = re.compile(r"\S.*", re.DOTALL)


@dataclass(frozen=True)
class MemberForce:
    """The end force of ``member`` at ``end`` in global direction ``component`` (module notes).

    Parameters
    ----------
    name : str
        Channel prefix: the history is ``<name>.force`` [N].
    member : int
        0-based member index (thesis order, `fe_frame.fem.mesh.Mesh.members`).
    end : {"start", "end", "bottom", "top"}
        The member's start or end node, or its lower or upper one (a column's base: "bottom").
    component : {"horizontal", "vertical"}
        Global x force (rightward) or y force (upward) [N] on the member at that end.
    """

    name: str
    member: int
    end: Literal["start", "end", "bottom", "top"] = "bottom"
    component: Literal["horizontal", "vertical"] = "horizontal"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise ValueError(f"MemberForce.name must be a non-empty text, got {self.name!r}")
        if RESERVED_NAME.fullmatch(self.name):
            raise ValueError(f"MemberForce {self.name!r}: the name is taken by the train's channels (car<N>.…) or the "
                             "time column t; rename it")
        if isinstance(self.member, bool) or not isinstance(self.member, int | np.integer) or self.member < 0:
            raise ValueError(f"MemberForce {self.name!r}: member must be an integer >= 0, got {self.member!r}")
        if self.end not in ENDS:
            raise ValueError(f"MemberForce {self.name!r}: end must be one of {', '.join(map(repr, ENDS))}, "
                             f"got {self.end!r}")
        if self.component not in COMPONENTS:
            raise ValueError(f"MemberForce {self.name!r}: component must be one of "
                             f"{', '.join(map(repr, COMPONENTS))}, got {self.component!r}")

    def locate(self, mesh: Mesh) -> tuple[int, int]:
        """(element, 0 or 1: which of its nodes) of this end in ``mesh``; a member that does not exist is refused."""
        if self.member >= len(mesh.members):
            raise ValueError(f"MemberForce {self.name!r}: member = {self.member} does not exist; the structure has "
                             f"{len(mesh.members)} members (0..{len(mesh.members) - 1})")
        m = mesh.members[self.member]
        first, last = (m.elements[0], 0), (m.elements[-1], 1)
        if self.end in ("start", "end"):
            return first if self.end == "start" else last
        if abs(m.start[1] - m.end[1]) < 1e-9 * max(m.length, 1.0):
            raise ValueError(f"MemberForce {self.name!r}: member {self.member} is horizontal, it has no "
                             f"{self.end}; use end = 'start' or 'end'")
        lower = first if m.start[1] < m.end[1] else last
        upper = last if lower is first else first
        return lower if self.end == "bottom" else upper


def force_row(mesh: Mesh, dofs: DofMap, force: MemberForce) -> np.ndarray:
    """R (n_free,) with the end force F = R·u [N] for free-DOF displacements u [m, rad]."""
    e, node = force.locate(mesh)
    K_e, _ = element_matrices(mesh, e)
    row = K_e[3 * node + COMPONENTS.index(force.component)]
    out = np.zeros(dofs.n_free)
    idx = dofs.index[mesh.element_dofs(e)]
    keep = idx >= 0
    np.add.at(out, idx[keep], row[keep])
    return out


def force_matrix(mesh: Mesh, dofs: DofMap, forces: tuple[MemberForce, ...]) -> sp.csr_matrix:
    """Sparse (n_forces, n_free) map from free DOFs to the end forces."""
    if not forces:
        return sp.csr_matrix((0, dofs.n_free))
    return sp.csr_matrix(np.vstack([force_row(mesh, dofs, f) for f in forces]))
