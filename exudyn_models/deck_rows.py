"""Deck interpolation rows in reduced coordinates.

`DeckRows` gives w(x) and its x-derivatives as rows acting on the reduced coordinates q:
the deck operator's rows (`fe_frame.fem.deck`) times the reduced basis.
Each deck element's rows touch only the coordinates of the body it belongs to (all of q
for one modal body; a substructure's modes and interface DOFs for a component-mode
model), so the rows are stored on those ``element_coords`` only. Horizontal forces along the
deck (braking, traction) use the deck operator's horizontal rows
(`fe_frame.fem.deck.DeckPath.horizontal_rows`: the axial DOFs and the slope) on the same coordinates.
"""

from __future__ import annotations

import numpy as np

from fe_frame.fem.deck import DeckPoints
from fe_frame.fem.reduced_model import ReducedModel


class DeckRows:
    """Interpolation rows of the deck in reduced coordinates: w^(d)(x) = R[d] @ q[cols].

    The rows are the deck operator's (`fe_frame.fem.deck.DeckPath.points`: element, ξ, Hermite
    weights) times the basis at the element's four DOFs (u_y, θ at both ends; zero where
    fixed), restricted to the coordinates ``element_coords[e]`` of the body the element
    belongs to: ``local_basis[e]`` (4 × n_loc), set up once.

    Parameters
    ----------
    reduced : ReducedModel
    element_coords : ndarray of int, shape (n_e, n_loc), optional
        The coordinates of q each deck element's rows act on, padded with -1 (no coordinate,
        a zero row entry) where an element's body has fewer; default all of q. An element of
        -1 only has zero rows (a deck no wheel reaches).

    Raises
    ------
    ValueError
        If the basis at an element's DOFs is non-zero outside its ``element_coords``.
    """

    def __init__(self, reduced: ReducedModel, element_coords: np.ndarray | None = None) -> None:
        deck = reduced.deck
        self.deck = deck
        n_e = deck.elements.size
        if element_coords is None:
            element_coords = np.broadcast_to(np.arange(reduced.n), (n_e, reduced.n))
        self.element_coords = np.asarray(element_coords, dtype=int)
        dofs = deck.dofs if deck.axial_dofs is None else np.hstack([deck.axial_dofs, deck.dofs])  # (n_e, 6)
        # Gathered straight onto each element's coordinates: no (n_e, 6, r) temporary (a long viaduct's window
        # has r of several hundred and a thousand deck elements).
        free, pad = dofs >= 0, self.element_coords < 0
        rows = np.where(free, dofs, 0)
        local = reduced.basis[rows[:, :, None], np.where(pad, 0, self.element_coords)[:, None, :]]  # (n_e, 6, n_loc)
        local[~free[:, :, None] | pad[:, None, :]] = 0.0
        magnitude = np.abs(reduced.basis)
        has_rows = np.any(~pad, axis=1)[:, None]
        outside = np.where(free & has_rows, magnitude.sum(axis=1)[rows], 0.0) - np.sum(np.abs(local), axis=2)
        if np.any(outside > 1e-12 * max(float(magnitude.max(initial=0.0)), 1e-300)):
            e = int(np.argmax(np.max(outside, axis=1)))
            raise ValueError(f"deck element {e}: the basis is non-zero outside the coordinates its body holds")
        self.length = np.diff(deck.x_start)  # (n_e,)
        # Bending DOFs (u_y1, θ1, u_y2, θ2) and, first, the axial DOFs (u_x1, u_x2), each (n_e, ·, n_loc).
        self.local_basis = local[:, -4:]
        self.local_all = local

    @property
    def n_loc(self) -> int:
        return int(self.element_coords.shape[1])

    def of(self, points: DeckPoints) -> tuple[np.ndarray, np.ndarray]:
        """Local rows of the deck operator ``points`` and the coordinates they act on.

        Returns ``(rows, coords)``, shapes (n_derivatives, n_points, n_loc) and (n_points, n_loc):
        w^(d)(x_p) = rows[d, p] @ q[coords[p]].
        """
        return (np.einsum("dpj,pjr->dpr", points.weights, np.take(self.local_basis, points.element, axis=0)),
                np.take(self.element_coords, points.element, axis=0))

    def __call__(self, x: np.ndarray, n_derivatives: int = 3,
                 element: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Local rows of w, w', … (``n_derivatives`` ≤ 4) at points x and the coordinates they act on (`of`).

        Each point uses the element holding it (zero rows off the deck), or the cubic of deck
        element ``element``, continued beyond it where x lies outside (what re-seating needs).
        """
        return self.of(self.deck.points(x, derivatives=n_derivatives - 1, element=element))

    def horizontal_values(self, points: DeckPoints, height: float) -> np.ndarray:
        """Generalised forces of unit forces along +x at ``points``, ``height`` [m] above the neutral axis,
        on each point's body coordinates, shape (n_points, n_loc)."""
        _, vals = self.deck.horizontal_rows(points, height)  # (p, 6): u_x1, u_x2, then u_y1, θ1, u_y2, θ2
        return np.einsum("pj,pjr->pr", vals, np.take(self.local_all, points.element, axis=0))

    def values(self, points: DeckPoints) -> np.ndarray:
        """Deflection rows of the deck operator ``points``, shape (n_points, n_loc).

        Points are grouped by element, one (n, 4) @ (4, n_loc) product per element, so no
        (n_points, 4, n_loc) temporary is formed.
        """
        k = points.element
        out = np.empty((k.size, self.n_loc))
        order = np.argsort(k, kind="stable")
        starts = np.flatnonzero(np.diff(k[order])) + 1
        for group in np.split(order, starts):
            if group.size:
                out[group] = points.weights[0, group] @ self.local_basis[k[group[0]]]
        return out
