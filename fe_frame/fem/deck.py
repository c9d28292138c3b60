"""The deck path: the chain of elements a train runs on, and the deck operator that evaluates it.

x is measured along the deck from its left end [m]. For a point at x on deck element e
(local ξ), the vertical deflection is w(x) = N(ξ)·q_e, with q_e = (u_y, θ) at both element
nodes and N the Hermite functions of eq. 2.6 (rotations scaled by the element length, as
in eq. 2.15). Deck elements are horizontal, so local transverse = global vertical.

The deck operator (in the spirit of scikit-fem's ``probes`` and ``point_source``): for points
x along the deck, `DeckPath.points` finds each point's element, ξ and Hermite weights once
(`DeckPoints`); its sparse matrix G (n_points × n_free) evaluates w, w', w'' there, and Gᵀ
turns point forces there into consistent nodal loads (eq. 2.14). Points off the deck get
zero rows: the rigid approach track. Every back end locates wheels through it, so "on the
deck", "which element" and "which rail piece" have one answer.

Horizontal forces along the deck (braking, traction) use the same points: the deck's axial
displacement u(x) = (1 − ξ)·u_x1 + ξ·u_x2 (the linear axial shape functions of eq. 2.6) takes a
force F_x at the deck's axis, and a force at rail level, a height e above the neutral axis, adds
the moment M = −e·F_x, whose consistent load is M·N'(x)ᵀ on (u_y, θ) (virtual work M·δw'). Both
together are one row block per point (`DeckPath.horizontal_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.elements import hermite
from fe_frame.fem.mesh import Mesh

#: A point counts as on the deck within this fraction of the deck length (at least 1 m) of its ends.
ROUND_OFF = 1e-9


def transpose_rows(columns: np.ndarray, values: np.ndarray, forces: np.ndarray, size: int) -> np.ndarray:
    """Gᵀf of point rows: Σ_p forces[p]·values[p, :] added at columns[p, :], shape (size,).

    ``columns`` and ``values`` (n_points, k) are row blocks (deck weights at free DOFs, or rows on
    reduced coordinates); ``forces`` (n_points,) the upward forces at the points.
    """
    return np.bincount(np.asarray(columns).ravel(), weights=(values * forces[:, None]).ravel(), minlength=size)


@dataclass(frozen=True)
class DeckPoints:
    """The deck interpolation at points x: element, local coordinate and Hermite weights of each.

    Attributes
    ----------
    x : ndarray, shape (n,)
        Positions along the deck [m].
    element : ndarray of int, shape (n,)
        Position in `DeckPath.elements` of the element whose cubic the weights use.
    xi : ndarray, shape (n,)
        Local coordinate in that element (outside [0, 1] for an element's cubic continued).
    on : ndarray of bool, shape (n,)
        Points on the deck (`DeckPath.on_deck`).
    columns : ndarray of int, shape (n, 4)
        Free DOF of each weight (u_y1, θ1, u_y2, θ2); a fixed DOF is sent to 0 with a zero weight.
    weights : ndarray, shape (n_derivatives, n, 4)
        Weights of w, w', w'', … [1, 1/m, 1/m², 1/m³]: zero at fixed DOFs, and off the deck
        unless the element was given (`DeckPath.points`).
    n_free : int
        Free DOFs of the structure.
    """

    x: np.ndarray
    element: np.ndarray
    xi: np.ndarray
    on: np.ndarray
    columns: np.ndarray
    weights: np.ndarray
    n_free: int

    def matrix(self, derivative: int = 0) -> sp.csr_matrix:
        """G^(derivative): the sparse (n, n_free) matrix with w^(d)(x_p) = (G u)[p]."""
        n = self.x.size
        indptr = np.arange(0, 4 * n + 1, 4)
        return sp.csr_matrix((self.weights[derivative].ravel(), self.columns.ravel(), indptr),
                             shape=(n, self.n_free))

    def evaluate(self, u: np.ndarray, derivative: int = 0) -> np.ndarray:
        """w^(d) at the points from free-DOF vector(s) u (n_free,) or (n_free, n_cols): (n,) or (n, n_cols)."""
        return np.einsum("pk,pk...->p...", self.weights[derivative], np.asarray(u)[self.columns])

    def loads(self, forces: np.ndarray) -> np.ndarray:
        """Consistent nodal loads Gᵀf (eq. 2.14) of upward point forces f (n,) [N] at the points, shape (n_free,)."""
        return transpose_rows(self.columns, self.weights[0], np.asarray(forces, dtype=float), self.n_free)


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
    n_free : int
        Free DOFs of the structure (the columns of the deck operator).
    axial_dofs : ndarray of int, shape (n, 2), or None
        Free-DOF indices of u_x at each element's two nodes, -1 where fixed (None: a deck
        without axial rows, which refuses horizontal forces).
    """

    elements: np.ndarray
    x_start: np.ndarray
    dofs: np.ndarray
    n_free: int
    axial_dofs: np.ndarray | None = None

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
        return cls(els, x_start, dofs.index[glob], int(dofs.n_free), dofs.index[np.stack([3 * a, 3 * b], axis=1)])

    @property
    def length(self) -> float:
        return float(self.x_start[-1])

    @property
    def _tolerance(self) -> float:
        return ROUND_OFF * max(self.length, 1.0)

    @cached_property
    def _columns(self) -> np.ndarray:
        """`dofs` with fixed DOFs sent to 0 (`DeckPoints.columns`), shape (n, 4)."""
        return np.where(self.dofs >= 0, self.dofs, 0)

    @cached_property
    def _free(self) -> np.ndarray:
        """1.0 at free DOFs, 0.0 at fixed ones, shape (n, 4): the weights' mask."""
        return (self.dofs >= 0).astype(float)

    def on_deck(self, x: np.ndarray | float) -> np.ndarray:
        """Boolean mask: which x lie on the deck (0 ≤ x ≤ length, to a round-off tolerance).

        The tolerance (`ROUND_OFF` of the deck length) makes an axle that reaches x = 0 exactly at
        a sample time count as on the deck whatever the rounding of x0 + V·t: on a frame the
        deck starts on a column top, and a flipped test there would move a whole step of load.
        """
        x = np.asarray(x, dtype=float)
        tol = self._tolerance
        return (x >= -tol) & (x <= self.length + tol)

    def branch(self, x: np.ndarray | float) -> np.ndarray:
        """The piece of the rail each x lies on: -1 before the deck, the deck element's position
        0 … n−1 on it (a node belongs to the element on its right, the end node to the last),
        n past its end; shape of ``x``. Within one piece the rail height is one smooth function.
        """
        x = np.asarray(x, dtype=float)
        n = self.elements.size
        k = np.minimum(np.maximum(np.searchsorted(self.x_start, x, side="right") - 1, 0), n - 1)
        return np.where(self.on_deck(x), k, np.where(x < 0.5 * self.length, -1, n))

    def points(self, x: np.ndarray | float, *, derivatives: int = 2, element: np.ndarray | None = None,
               strict: bool = False) -> DeckPoints:
        """The deck operator at points x (n,): element, ξ and the weights of w … w^(derivatives).

        Each point uses the element holding it (`branch`; ξ clipped to [0, 1] inside the round-off
        tolerance at the deck ends) and gets zero weights off the deck, or with ``element`` (n,)
        given, that element's cubic continued to x (the smooth continuation re-seating and rail
        transitions need). ``strict`` refuses points off the deck.
        """
        x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
        on = self.on_deck(x)
        if strict and not on.all():
            raise ValueError(f"x = {x[~on][0]} m lies outside the deck [0, {self.length}] m")
        n = self.elements.size
        if element is None:
            # The element holding x (`branch`, clipped into the deck), ξ clipped within the tolerance.
            k = np.searchsorted(self.x_start, x, side="right") - 1
            np.minimum(np.maximum(k, 0, out=k), n - 1, out=k)
        else:
            k = np.asarray(element, dtype=int).ravel()
            if k.shape != x.shape or np.any((k < 0) | (k >= n)):
                raise ValueError(f"element must hold one deck element (0 … {n - 1}) per point, got {k}")
        # np.take: row gathers by index arrays cost a tenth of fancy indexing (the fast path's hot loop).
        x0 = np.take(self.x_start, k)
        le = np.take(self.x_start, k + 1) - x0
        xi = (x - x0) / le
        if element is None:
            np.minimum(np.maximum(xi, 0.0, out=xi), 1.0, out=xi)
        weights = hermite(xi, le, derivatives)
        mask = np.take(self._free, k, axis=0)
        if element is None and not on.all():
            mask *= on[:, None]
        weights *= mask  # zero at fixed DOFs (and off the deck)
        return DeckPoints(x, k, xi, on, np.take(self._columns, k, axis=0), weights, self.n_free)

    def horizontal_rows(self, points: DeckPoints, height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Consistent nodal loads of unit forces along +x at ``points``, ``height`` [m] above the neutral axis.

        Row p holds the axial weights (1 − ξ, ξ) at the element's u_x and −height·N'(ξ) at its
        (u_y1, θ1, u_y2, θ2) (module notes); zero off the deck and at fixed DOFs. ``points`` must
        carry the weights of w' (`points` with ``derivatives`` ≥ 1) when ``height`` ≠ 0.

        Returns
        -------
        columns : ndarray of int, shape (n_points, 6)
            Free DOFs (u_x1, u_x2, u_y1, θ1, u_y2, θ2); a fixed one sent to 0 with a zero value.
        values : ndarray, shape (n_points, 6)
            Loads per newton of F_x [N/N, N·m/N].
        """
        if self.axial_dofs is None:
            raise ValueError("this deck path has no axial rows (built without axial DOFs): it takes no horizontal "
                             "forces")
        k = points.element
        axial = np.take(self.axial_dofs, k, axis=0)
        mask = (axial >= 0) & points.on[:, None]
        values = np.zeros((k.size, 6))
        values[:, 0] = (1.0 - points.xi) * mask[:, 0]
        values[:, 1] = points.xi * mask[:, 1]
        if height != 0.0:
            if points.weights.shape[0] < 2:
                raise ValueError("horizontal_rows at a height needs the deck points' slope weights (derivatives >= 1)")
            values[:, 2:] = -float(height) * points.weights[1]
        return np.hstack([np.where(axial >= 0, axial, 0), points.columns]), values

    def probes(self, x: np.ndarray | float, derivative: int = 0) -> sp.csr_matrix:
        """The sparse (n_points, n_free) matrix evaluating w^(derivative) at x on the deck."""
        return self.points(x, derivatives=derivative, strict=True).matrix(derivative)

    def point_loads(self, x: np.ndarray | float, loads: np.ndarray | float) -> np.ndarray:
        """Consistent nodal forces (eq. 2.14) of downward point loads P [N] at x on the deck, shape (n_free,)."""
        pts = self.points(x, derivatives=0, strict=True)
        return pts.loads(-np.broadcast_to(np.asarray(loads, dtype=float).ravel(), pts.x.shape))

    def locate(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(k, ξ): position in ``elements`` and local coordinate of each x in [0, length].

        Points exactly on a node go to the element on the right (the last node to the last element).
        """
        pts = self.points(x, derivatives=0, strict=True)
        return pts.element, pts.xi

    def shape_rows(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Interpolation rows at points x on the deck.

        Returns
        -------
        dofs : ndarray of int, shape (n_points, 4)
            Free-DOF index of each coefficient (fixed DOFs sent to 0 with a zero coefficient).
        values : ndarray, shape (3, n_points, 4)
            Coefficients of w, dw/dx, d²w/dx² [1, 1/m, 1/m²].
        """
        pts = self.points(x, strict=True)
        return pts.columns, pts.weights

    def deflection(self, u_free: np.ndarray, x: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """w (or its ``derivative``-th x-derivative) at x from free-DOF vector(s) ``u_free``.

        ``u_free`` has shape (n_free,) or (n_free, n_cols); the result (n_points,) or (n_points, n_cols).
        """
        return self.points(x, derivatives=derivative, strict=True).evaluate(u_free, derivative)
