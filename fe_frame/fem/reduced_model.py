"""Model reduction: truncated normal modes and Craig–Bampton.

A `ReducedModel` is everything a time integrator or Exudyn needs: reduced M, K, D on
coordinates q (u ≈ Φ q), the basis Φ on the free DOFs, the DOF map, and the deck path,
so that the deck deflection at any x is ``deck_rows(x) @ q``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from fe_frame.fem.assembly import Assembled, DofMap
from fe_frame.fem.damping import DampingModel
from fe_frame.fem.deck import DeckPath, DeckPoints
from fe_frame.fem.modal import Modes, Participation, lowest_eigenpairs


@dataclass(frozen=True)
class ReducedModel:
    """A reduced structure.

    Attributes
    ----------
    M, K, D : ndarray, shape (r, r)
        Reduced mass, stiffness and damping (diagonal for mass-normalised normal modes).
    basis : ndarray, shape (n_free, r)
        Φ: free-DOF displacements u = Φ q.
    dofs : DofMap
    deck : DeckPath
    kind : {"modal", "craig-bampton", "static-correction", "component-modes"}
    omega : ndarray, shape (r,)
        Circular frequencies of the reduced model [rad/s] (eigenvalues of (K, M)).
    mode_numbers : ndarray of int
        For "modal": the 1-based numbers of the kept modes; empty for Craig–Bampton.
    dynamic_hz : float or None
        The band whose dynamics the model carries [Hz] (its normal or fixed-interface modes);
        coordinates above it are static shapes (static residual vectors, constraint modes) that
        answer the moving loads quasi-statically, so a time step need only resolve this band.
        None: every frequency of the model counts.
    """

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    basis: np.ndarray
    dofs: DofMap
    deck: DeckPath
    kind: Literal["modal", "craig-bampton", "static-correction", "component-modes"]
    omega: np.ndarray
    mode_numbers: np.ndarray
    dynamic_hz: float | None = None

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    @property
    def step_frequency_hz(self) -> float:
        """The highest frequency a time step must resolve [Hz]: ``dynamic_hz``, else the model's highest."""
        top = float(self.omega.max()) / (2 * np.pi)
        return top if self.dynamic_hz is None else min(float(self.dynamic_hz), top)

    def deck_rows(self, x: np.ndarray | float) -> np.ndarray:
        """Rows R with w^(k)(x) = R[k] @ q for k = 0, 1, 2 at points x on the deck; shape (3, n_points, r)."""
        return self.rows(self.deck.points(x, strict=True))

    def rows(self, points: DeckPoints) -> np.ndarray:
        """The deck operator at ``points`` on the reduced coordinates, shape (n_derivatives, n_points, r)."""
        return np.einsum("kpj,pjr->kpr", points.weights, np.take(self.basis, points.columns, axis=0))

    def horizontal_rows(self, points: DeckPoints, height: float = 0.0) -> np.ndarray:
        """Generalised forces of unit forces along +x at ``points``, ``height`` [m] above the deck's neutral
        axis (`fe_frame.fem.deck.DeckPath.horizontal_rows` projected on the basis), shape (n_points, r)."""
        cols, vals = self.deck.horizontal_rows(points, height)
        return np.einsum("pj,pjr->pr", vals, np.take(self.basis, cols, axis=0))


def select_modes(
    modes: Modes,
    *,
    count: int | None = None,
    max_frequency_hz: float | None = None,
    participation: Participation | None = None,
    min_deck_share: float | None = None,
) -> np.ndarray:
    """0-based indices of the modes to keep.

    Exactly one rule: the first ``count`` modes; all modes up to ``max_frequency_hz``; or,
    among all computed modes, those whose deck-vertical energy share is ≥ ``min_deck_share``.
    """
    rules = [count is not None, max_frequency_hz is not None, min_deck_share is not None]
    if sum(rules) != 1:
        raise ValueError("give exactly one of count, max_frequency_hz, min_deck_share")
    if count is not None:
        if (isinstance(count, bool) or not isinstance(count, (int, float, np.integer, np.floating))
                or not np.isfinite(count) or int(count) != count or not 1 <= count <= modes.n_modes):
            raise ValueError(f"count must be an integer in [1, {modes.n_modes}], got {count!r}")
        return np.arange(int(count))
    if max_frequency_hz is not None:
        keep = np.flatnonzero(modes.frequencies_hz <= max_frequency_hz)
        if keep.size == 0:
            raise ValueError(f"max_frequency_hz = {max_frequency_hz} is below the first frequency")
        if keep.size == modes.n_modes:
            raise ValueError(
                f"max_frequency_hz = {max_frequency_hz} is above all {modes.n_modes} computed modes; compute more"
            )
        return keep
    if participation is None:
        raise ValueError("min_deck_share needs the modes' participation")
    keep = np.flatnonzero(participation.deck_vertical >= min_deck_share)
    if keep.size == 0:
        raise ValueError(f"no mode has a deck share >= min_deck_share = {min_deck_share}")
    return keep


def modal_reduction(
    system: Assembled, deck: DeckPath, modes: Modes, keep: Sequence[int], damping: DampingModel
) -> ReducedModel:
    """Normal-mode reduction on the modes ``keep`` (0-based indices into ``modes``)."""
    keep = np.asarray(keep, dtype=int)
    phi = modes.shapes[:, keep]
    om = modes.omega[keep]
    D = phi.T @ damping.matvec(system.M, system.K, phi)
    return ReducedModel(
        M=np.eye(keep.size), K=np.diag(om**2), D=0.5 * (D + D.T), basis=phi, dofs=system.dofs,
        deck=deck, kind="modal", omega=om, mode_numbers=keep + 1,
    )


def craig_bampton(
    system: Assembled, deck: DeckPath, boundary: Sequence[int], n_fixed_interface: int, damping: DampingModel
) -> ReducedModel:
    """Craig–Bampton reduction: static constraint modes of the ``boundary`` free DOFs plus
    ``n_fixed_interface`` fixed-interface normal modes.

    Coordinates are ordered (fixed-interface modal amplitudes, boundary DOF values).
    """
    n = system.dofs.n_free
    given = list(boundary)
    bad = [v for v in given if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer))]
    if bad:  # 3.7 would silently be DOF 3
        raise ValueError(f"boundary must hold integer free-DOF indices, got {bad[0]!r} in {given!r}")
    b = np.unique(np.asarray(given, dtype=int))
    if b.size == 0 or b.min() < 0 or b.max() >= n:
        raise ValueError(f"boundary must hold free-DOF indices in [0, {n - 1}], got {given!r}")
    if isinstance(n_fixed_interface, bool) or int(n_fixed_interface) != n_fixed_interface or n_fixed_interface < 0:
        raise ValueError(f"n_fixed_interface must be an integer >= 0, got {n_fixed_interface!r}")
    interior = np.setdiff1d(np.arange(n), b)
    K, M = system.K.tocsc(), system.M.tocsc()
    Kii, Kib = K[interior][:, interior], K[interior][:, b]
    Mii = M[interior][:, interior]
    lu = spla.splu(Kii.tocsc())
    psi = -lu.solve(Kib.toarray())  # constraint modes, (n_i, n_b)
    if n_fixed_interface > 0:
        # dense below DENSE_LIMIT interior DOFs, else shift-invert; massless DOFs condensed
        _, phi_i = lowest_eigenpairs(Kii, Mii, n_fixed_interface)
    else:
        phi_i = np.zeros((interior.size, 0))
    T = np.zeros((n, phi_i.shape[1] + b.size))
    T[np.ix_(interior, np.arange(phi_i.shape[1]))] = phi_i
    T[np.ix_(interior, phi_i.shape[1] + np.arange(b.size))] = psi
    T[b, phi_i.shape[1] + np.arange(b.size)] = 1.0
    Mr = T.T @ (M @ T)
    Kr = T.T @ (K @ T)
    Dr = T.T @ damping.matvec(M, K, T)
    Mr, Kr, Dr = (0.5 * (A + A.T) for A in (Mr, Kr, Dr))
    om = np.sqrt(np.maximum(sla.eigh(Kr, Mr, eigvals_only=True), 0.0))
    return ReducedModel(Mr, Kr, Dr, T, system.dofs, deck, "craig-bampton", om, np.zeros(0, dtype=int))


def deck_boundary_dofs(deck: DeckPath, n_points: int, *, rotations: bool = False) -> np.ndarray:
    """Free DOFs of ``n_points`` deck nodes spread evenly along the deck (u_y, and θ if asked)."""
    nodes_dofs = np.vstack([deck.dofs[:, :2], deck.dofs[-1:, 2:]])  # (n_nodes_on_deck, 2)
    pick = np.unique(np.round(np.linspace(0, nodes_dofs.shape[0] - 1, n_points)).astype(int))
    sel = nodes_dofs[pick] if rotations else nodes_dofs[pick, :1]
    sel = sel.ravel()
    return sel[sel >= 0]


