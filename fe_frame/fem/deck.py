"""The deck path: the chain of elements a train runs on, and interpolation along it.

x is measured along the deck from its left end [m]. For a point at x on deck element e
(local ξ), the vertical deflection is w(x) = N(ξ)·q_e, with q_e = (u_y, θ) at both element
nodes and N the Hermite functions of eq. 2.6 (rotations scaled by the element length, as
in eq. 2.15). Deck elements are horizontal, so local transverse = global vertical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.elements import hermite
from fe_frame.fem.mesh import Mesh


@dataclass(frozen=True)
class DeckPath:
    """Ordered deck elements with their start coordinates.

    Attributes
    ----------
    elements : ndarray of int, shape (n,)
        Deck element indices, left to right.
    x_start : ndarray, shape (n + 1,)
        x of each element's left node; ``x_start[-1]`` is the deck length [m].
    dofs : ndarray of int, shape (n, 4)
        Free-DOF indices of (u_y1, θ1, u_y2, θ2) of each element, -1 where the DOF is fixed.
    """

    elements: np.ndarray
    x_start: np.ndarray
    dofs: np.ndarray

    @classmethod
    def from_mesh(cls, mesh: Mesh, dofs: DofMap) -> DeckPath:
        els = np.asarray(mesh.deck_elements, dtype=int)
        a, b = mesh.elements[els, 0], mesh.elements[els, 1]
        xa, xb = mesh.nodes[a], mesh.nodes[b]
        if np.any(np.abs(xa[:, 1] - xb[:, 1]) > 1e-9) or np.any(xb[:, 0] <= xa[:, 0]):
            raise ValueError("deck elements must be horizontal and run left to right")
        if np.any(np.abs(xb[:-1, 0] - xa[1:, 0]) > 1e-9):
            raise ValueError("deck elements must form a continuous chain")
        x0 = xa[0, 0]
        x_start = np.r_[xa[:, 0], xb[-1, 0]] - x0
        glob = np.stack([3 * a + 1, 3 * a + 2, 3 * b + 1, 3 * b + 2], axis=1)
        return cls(els, x_start, dofs.index[glob])

    @property
    def length(self) -> float:
        return float(self.x_start[-1])

    def locate(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(k, ξ): position in ``elements`` and local coordinate of each x in [0, length].

        Points exactly on a node go to the element on the right (the last node to the last element).
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        tol = 1e-9 * max(self.length, 1.0)
        if np.any(x < -tol) or np.any(x > self.length + tol):
            bad = x[(x < -tol) | (x > self.length + tol)][0]
            raise ValueError(f"x = {bad} m lies outside the deck [0, {self.length}] m")
        k = np.clip(np.searchsorted(self.x_start, x, side="right") - 1, 0, self.elements.size - 1)
        le = self.x_start[k + 1] - self.x_start[k]
        xi = np.clip((x - self.x_start[k]) / le, 0.0, 1.0)
        return k, xi

    def on_deck(self, x: np.ndarray | float) -> np.ndarray:
        """Boolean mask: which x lie on the deck (0 ≤ x ≤ length, to a round-off tolerance).

        The tolerance (1e-9 of the deck length, as in `locate`) makes an axle that reaches x = 0 exactly at
        a sample time count as on the deck whatever the rounding of x0 + V·t: on a frame the
        deck starts on a column top, and a flipped test there would move a whole step of load.
        """
        x = np.asarray(x, dtype=float)
        tol = 1e-9 * max(self.length, 1.0)
        return (x >= -tol) & (x <= self.length + tol)

    def shape_rows(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Interpolation rows at points x on the deck.

        Returns
        -------
        dofs : ndarray of int, shape (n_points, 4)
            Free-DOF index of each coefficient (-1: fixed DOF, coefficient to be ignored).
        values : ndarray, shape (3, n_points, 4)
            Coefficients of w, dw/dx, d²w/dx² [1, 1/m, 1/m²].
        """
        k, xi = self.locate(x)
        le = self.x_start[k + 1] - self.x_start[k]
        vals = hermite(xi, le)  # (3, n_points, 4): ξ and L broadcast together
        d = self.dofs[k]
        vals = np.where(d[None] >= 0, vals, 0.0)
        return np.where(d >= 0, d, 0), vals

    def deflection(self, u_free: np.ndarray, x: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """w (or its ``derivative``-th x-derivative) at x from free-DOF vector(s) ``u_free``.

        ``u_free`` has shape (n_free,) or (n_free, n_cols); the result (n_points,) or (n_points, n_cols).
        """
        d, v = self.shape_rows(x)
        return np.einsum("pk,pk...->p...", v[derivative], np.asarray(u_free)[d])
