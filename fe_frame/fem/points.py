"""Response points of a structure: where and in which direction a history is recorded."""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.elements import hermite, rotation
from fe_frame.fem.mesh import Mesh

#: Output-point names refused: the train's channel prefix ``car<N>.`` (vehicle DOFs and wheels) and the time ``t``.
RESERVED_NAME = re.compile(r"t|car\d+\..*", re.DOTALL)


def _real(value: object) -> bool:
    """Whether ``value`` is a real number (a boolean or a string is not)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class OutputPoint:
    """A structure point, given by exactly one of: the thesis's element-centre ``point``
    number (1-based), a ``member`` with fraction ``xi`` along it, or a ``deck_x`` [m].

    ``direction`` is "vertical" (u_y, upward) or "horizontal" (u_x, rightward).

    ``name`` becomes the channel prefix ``<name>.displacement`` …; a name of the train's
    channels (``car<N>.…``: ``car1.body.y``, ``car1.wheel1``) or the time column ``t`` is refused,
    since its columns would replace the vehicle's in the histories and the sweep table.
    """

    name: str
    direction: Literal["vertical", "horizontal"] = "vertical"
    point: int | None = None
    member: int | None = None
    xi: float | None = None
    deck_x: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"OutputPoint.name must be a non-empty text, got {self.name!r}")
        if RESERVED_NAME.fullmatch(self.name):
            raise ValueError(f"OutputPoint {self.name!r}: the name is taken by the train's channels (car<N>.…, e.g. "
                             "car1.body.y, car1.wheel1) or the time column t, whose histories it would replace; "
                             "rename the point")
        if self.direction not in ("vertical", "horizontal"):
            raise ValueError(f"OutputPoint.direction must be 'vertical' or 'horizontal', got {self.direction!r}")
        given = [self.point is not None, self.member is not None, self.deck_x is not None]
        if sum(given) != 1:
            raise ValueError(f"OutputPoint {self.name!r}: give exactly one of point, member (+ xi), deck_x")
        if self.member is not None and self.xi is None:
            raise ValueError(f"OutputPoint {self.name!r}: member needs xi (fraction along the member, 0..1)")
        for field_name in ("point", "member"):
            v = getattr(self, field_name)
            lo = 1 if field_name == "point" else 0
            if v is not None and (isinstance(v, bool) or int(v) != v or v < lo):
                raise ValueError(f"OutputPoint {self.name!r}: {field_name} must be an integer >= {lo}, got {v!r}")
        if self.xi is not None and not (_real(self.xi) and 0.0 <= float(self.xi) <= 1.0):
            raise ValueError(f"OutputPoint {self.name!r}: xi must lie in [0, 1] along the member, got {self.xi!r}")
        if self.deck_x is not None and not (_real(self.deck_x) and math.isfinite(float(self.deck_x))
                                            and float(self.deck_x) >= 0.0):
            raise ValueError(f"OutputPoint {self.name!r}: deck_x must be a finite number >= 0 m, got {self.deck_x!r}")

    def locate(self, mesh: Mesh, deck: DeckPath) -> tuple[int, float]:
        """(element, ξ) of this point in ``mesh``; a point outside the structure is refused by name."""
        if self.point is not None:
            if self.point > mesh.n_elements:
                raise ValueError(f"OutputPoint {self.name!r}: point = {self.point} does not exist; the structure has "
                                 f"{mesh.n_elements} element-centre points (1..{mesh.n_elements})")
            return mesh.point(self.point)
        if self.member is not None:
            if self.member >= len(mesh.members):
                raise ValueError(f"OutputPoint {self.name!r}: member = {self.member} does not exist; the structure "
                                 f"has {len(mesh.members)} members (0..{len(mesh.members) - 1})")
            return mesh.member_point(self.member, float(self.xi))
        if self.deck_x > deck.length * (1 + 1e-12):
            raise ValueError(f"OutputPoint {self.name!r}: deck_x = {self.deck_x} m lies beyond the deck, "
                             f"which runs from 0 to {deck.length} m")
        k, xi = deck.locate(self.deck_x)
        return int(deck.elements[k[0]]), float(xi[0])


def point_row(mesh: Mesh, dofs: DofMap, element: int, xi: float, direction: str) -> np.ndarray:
    """Coefficients c (n_free,) such that the displacement at (element, ξ) in ``direction`` is c·u."""
    a, b = mesh.elements[element]
    dx, dy = mesh.nodes[b] - mesh.nodes[a]
    L = float(np.hypot(dx, dy))
    c, s = dx / L, dy / L
    T = rotation(dx, dy)
    Nw = hermite(xi, L)[0]  # (w1, θ1, w2, θ2)
    row_u = np.array([1 - xi, 0, 0, xi, 0, 0])  # local axial
    row_w = np.array([0, Nw[0], Nw[1], 0, Nw[2], Nw[3]])  # local transverse
    if direction == "horizontal":
        local = c * row_u - s * row_w
    elif direction == "vertical":
        local = s * row_u + c * row_w
    else:
        raise ValueError(f"direction must be 'vertical' or 'horizontal', got {direction!r}")
    glob = local @ T
    out = np.zeros(dofs.n_free)
    idx = dofs.index[mesh.element_dofs(element)]
    keep = idx >= 0
    np.add.at(out, idx[keep], glob[keep])
    return out


def output_matrix(mesh: Mesh, dofs: DofMap, deck: DeckPath, points: tuple[OutputPoint, ...]) -> sp.csr_matrix:
    """Sparse (n_points, n_free) matrix mapping free DOFs to the points' displacements."""
    rows = [point_row(mesh, dofs, *p.locate(mesh, deck), p.direction) for p in points]
    if not rows:
        return sp.csr_matrix((0, dofs.n_free))
    return sp.csr_matrix(np.vstack(rows))
