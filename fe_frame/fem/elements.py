"""The 6-DOF plane beam element (thesis §2.1, eq. 2.2–2.13).

Local DOF order per node is (u, w, θ): axial, transverse, rotation — the global order
(u_x, u_y, θ_z) of the same node once rotated. Bending uses the cubic Hermite functions
of eq. 2.6, the axial part the linear functions of eq. 2.7; the integrals of
eq. 2.2–2.5 are written out in closed form.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

_W = np.array([1, 2, 4, 5])  # bending DOFs (w1, θ1, w2, θ2) in the local 6-vector
_U = np.array([0, 3])  # axial DOFs (u1, u2)


def bending_stiffness(EI: float, L: float) -> np.ndarray:
    """kb = EI ∫ N''N''ᵀ dx (eq. 2.3) on (w1, θ1, w2, θ2), shape (4, 4)."""
    return (EI / L**3) * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )


def bending_mass(m: float, L: float) -> np.ndarray:
    """mb = ρA ∫ N Nᵀ dx (eq. 2.2) on (w1, θ1, w2, θ2), shape (4, 4)."""
    return (m * L / 420.0) * np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L**2, 13 * L, -3 * L**2],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
        ]
    )


def local_stiffness(EA: float, EI: float, L: float) -> np.ndarray:
    """Intact element stiffness (eq. 2.9) in local (u, w, θ) × 2 order, shape (6, 6)."""
    k = np.zeros((6, 6))
    k[np.ix_(_W, _W)] = bending_stiffness(EI, L)
    k[np.ix_(_U, _U)] = (EA / L) * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return k


def local_mass(m: float, L: float, *, kind: Literal["consistent", "lumped"] = "consistent") -> np.ndarray:
    """Element mass (eq. 2.8), shape (6, 6).

    ``kind="consistent"`` integrates the shape functions (axial ma = mL/6·[[2,1],[1,2]]);
    ``kind="lumped"`` puts m·L/2 on each node's translations and no rotary inertia.
    """
    M = np.zeros((6, 6))
    if kind == "consistent":
        M[np.ix_(_W, _W)] = bending_mass(m, L)
        M[np.ix_(_U, _U)] = (m * L / 6.0) * np.array([[2.0, 1.0], [1.0, 2.0]])
    elif kind == "lumped":
        M[[0, 1, 3, 4], [0, 1, 3, 4]] = m * L / 2.0
    else:
        raise ValueError(f"mass kind must be 'consistent' or 'lumped', got {kind!r}")
    return M


def rotation(dx: float, dy: float) -> np.ndarray:
    """Δ of eq. 2.11–2.12: local = Δ · global for an element along (dx, dy), shape (6, 6)."""
    L = float(np.hypot(dx, dy))
    c, s = dx / L, dy / L
    r = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    T = np.zeros((6, 6))
    T[:3, :3] = r
    T[3:, 3:] = r
    return T


def to_global(k_local: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Δᵀ k Δ (eq. 2.13)."""
    return T.T @ k_local @ T


def hermite(xi: np.ndarray | float, L: np.ndarray | float, derivatives: int = 2) -> np.ndarray:
    """Bending shape functions on (w1, θ1, w2, θ2) and their x-derivatives at ξ = x/L.

    ``xi`` and the element length(s) ``L`` [m] broadcast against each other; ξ outside [0, 1]
    continues the element's cubics.

    Parameters
    ----------
    derivatives : {0, 1, 2, 3}
        Highest x-derivative returned (values only cost a third of values and two derivatives).

    Returns
    -------
    ndarray, shape (derivatives + 1, 4) or (derivatives + 1, n, 4)
        Rows: N, dN/dx, d²N/dx², d³N/dx³ (eq. 2.6 with the rotations scaled by L, eq. 2.15).
    """
    if derivatives not in (0, 1, 2, 3):
        raise ValueError(f"derivatives must be 0, 1, 2 or 3, got {derivatives!r}")
    xi, L = np.asarray(xi, dtype=float), np.asarray(L, dtype=float)
    out = np.empty((derivatives + 1,) + np.broadcast_shapes(xi.shape, L.shape) + (4,))
    # Written slot by slot: a few points at a time (re-seating) pay per numpy call, not per number.
    xi2 = xi * xi
    xi3 = xi2 * xi  # not xi**3: pow() costs 20× a product
    N = out[0]
    N[..., 0] = 1 - 3 * xi2 + 2 * xi3
    N[..., 1] = L * (xi - 2 * xi2 + xi3)
    N[..., 2] = 3 * xi2 - 2 * xi3
    N[..., 3] = L * (-xi2 + xi3)
    if derivatives >= 1:
        dN = out[1]
        dN[..., 0] = (-6 * xi + 6 * xi2) / L
        dN[..., 1] = 1 - 4 * xi + 3 * xi2
        dN[..., 2] = (6 * xi - 6 * xi2) / L
        dN[..., 3] = -2 * xi + 3 * xi2
    if derivatives >= 2:
        ddN = out[2]
        ddN[..., 0] = (-6 + 12 * xi) / L**2
        ddN[..., 1] = (-4 + 6 * xi) / L
        ddN[..., 2] = (6 - 12 * xi) / L**2
        ddN[..., 3] = (-2 + 6 * xi) / L
    if derivatives == 3:
        d3N = out[3]
        d3N[..., 0] = 12 / L**3
        d3N[..., 1] = 6 / L**2
        d3N[..., 2] = -12 / L**3
        d3N[..., 3] = 6 / L**2
    return out
