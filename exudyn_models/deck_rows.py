"""Deck interpolation rows in reduced coordinates, and the rail pieces a wheel rides on.

`DeckRows` gives w(x) and its x-derivatives as rows acting on the reduced coordinates q.
Each deck element's rows touch only the coordinates of the body it belongs to (all of q
for one modal body; a substructure's modes and interface DOFs for a component-mode
model), so the rows are stored on those ``element_coords`` only.
"""

from __future__ import annotations

import numpy as np

from fe_frame.fem.deck import DeckPath
from fe_frame.fem.elements import hermite
from fe_frame.fem.reduced_model import ReducedModel


def deck_branch(deck: DeckPath, x: np.ndarray) -> np.ndarray:
    """The piece of the rail each x lies on: -1 before the deck, the deck element's position
    0 … n−1 on it (a node belongs to the element on its right, the end node to the last),
    n past its end; shape of ``x``. Within one piece the rail height is one smooth function.

    "On the deck" is `DeckPath.on_deck`, the test the reference back end and the constraint
    rows use, so the three never disagree (it admits a round-off tolerance at both ends).
    """
    x = np.asarray(x, dtype=float)
    n = deck.elements.size
    k = np.clip(np.searchsorted(deck.x_start, x, side="right") - 1, 0, n - 1)
    return np.where(deck.on_deck(x), k, np.where(x < 0.5 * deck.length, -1, n))


class DeckRows:
    """Interpolation rows of the deck in reduced coordinates: w^(d)(x) = R[d] @ q[cols].

    Within deck element e the deflection is a cubic in ξ = (x − x_e)/L_e; its power
    coefficients on the coordinates ``element_coords[e]``, P[e] (4 × n_loc), are set up once
    from `fe_frame.fem.elements.hermite` (sampled at four ξ, which fixes a cubic) and the
    basis at the element's four DOFs (u_y, θ at both ends; zero where fixed). A row is then
    Σ_p (ξ^p)^(d) / L^d · P[e, p]: no shape-function evaluation per call (fe_frame's
    vectorised `hermite` took ≈0.1 ms per call even for a few points).

    Parameters
    ----------
    reduced : ReducedModel
    element_coords : ndarray of int, shape (n_e, n_loc), optional
        The coordinates of q each deck element's rows act on, padded with -1 (no coordinate,
        a zero row entry) where an element's body has fewer; default all of q.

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
        dofs = deck.dofs
        basis = np.where((dofs >= 0)[..., None], reduced.basis[np.where(dofs >= 0, dofs, 0)], 0.0)  # (n_e, 4, r)
        pad = self.element_coords < 0
        local = np.take_along_axis(basis, np.where(pad, 0, self.element_coords)[:, None, :], axis=2)
        local[np.broadcast_to(pad[:, None, :], local.shape)] = 0.0  # (n_e, 4, n_loc)
        outside = np.sum(np.abs(basis), axis=2) - np.sum(np.abs(local), axis=2)
        if np.any(outside > 1e-12 * max(float(np.max(np.abs(basis))), 1e-300)):
            e = int(np.argmax(np.max(outside, axis=1)))
            raise ValueError(f"deck element {e}: the basis is non-zero outside the coordinates its body holds")
        self.length = np.diff(deck.x_start)  # (n_e,)
        xi = np.linspace(0.0, 1.0, 4)
        xi_e, L_e = np.broadcast_arrays(xi[None, :], self.length[:, None])  # hermite wants equal shapes
        N = hermite(xi_e, L_e)[0]  # (n_e, 4 samples, 4 functions)
        C = np.linalg.solve(np.vander(xi, 4, increasing=True)[None], N)  # (n_e, 4 powers, 4 functions)
        self.power_basis = np.einsum("epj,ejr->epr", C, local)  # (n_e, 4 powers, n_loc)

    @property
    def n_loc(self) -> int:
        return int(self.element_coords.shape[1])

    def _powers(self, x: np.ndarray, element: np.ndarray | None, n_derivatives: int):  # noqa: ANN202
        deck = self.deck
        x = np.atleast_1d(np.asarray(x, dtype=float))
        k = deck_branch(deck, x) if element is None else np.asarray(element, dtype=int)
        k = np.clip(k, 0, deck.elements.size - 1)
        L = self.length[k]
        t = (x - deck.x_start[k]) / L
        one, zero = np.ones_like(t), np.zeros_like(t)
        pw = [np.stack([one, t, t**2, t**3], -1),
              np.stack([zero, one, 2 * t, 3 * t**2], -1) / L[:, None],
              np.stack([zero, zero, 2 * one, 6 * t], -1) / L[:, None] ** 2,
              np.stack([zero, zero, zero, 6 * one], -1) / L[:, None] ** 3]
        return k, np.stack(pw[:n_derivatives])  # (d, p, 4)

    def __call__(self, x: np.ndarray, n_derivatives: int = 3,
                 element: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Local rows of w, w', … (``n_derivatives`` ≤ 4) at points x and the coordinates they act on.

        Returns ``(rows, coords)``, shapes (n_derivatives, n_points, n_loc) and (n_points, n_loc):
        w^(d)(x_p) = rows[d, p] @ q[coords[p]]. Each point uses the cubic of deck element
        ``element`` (default: the element holding it, `deck_branch`); a point outside that
        element gets the element's cubic extended, the smooth continuation re-seating needs.
        """
        k, pw = self._powers(x, element, n_derivatives)
        return np.einsum("dpj,pjr->dpr", pw, self.power_basis[k]), self.element_coords[k]

    def values(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Deflection rows at many points, shape (n_points, n_loc), and their elements (n_points,).

        Points are grouped by element, one (n, 4) @ (4, n_loc) product per element, so no
        (n_points, 4, n_loc) temporary is formed.
        """
        k, pw = self._powers(x, None, 1)
        out = np.empty((k.size, self.n_loc))
        order = np.argsort(k, kind="stable")
        starts = np.flatnonzero(np.diff(k[order])) + 1
        for group in np.split(order, starts):
            if group.size:
                out[group] = pw[0, group] @ self.power_basis[k[group[0]]]
        return out, k
