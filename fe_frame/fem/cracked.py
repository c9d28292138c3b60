"""Cracked beam element of Qian et al. (1990), thesis §3.4 (eq. 3.60–3.70).

The element is seen as a cantilever clamped at its first node and loaded at its second
by shear P1, moment P2 and axial force P3. Its flexibility is the intact one (eq. 3.60,
3.65) plus the crack's (eq. 3.61, 3.66), from the strain energy release of the mode-I
and mode-II stress-intensity factors (eq. 3.62–3.64); equilibrium (eq. 3.68–3.69) then
gives the free–free stiffness Kc = T C⁻¹ Tᵀ (eq. 3.70). The axial force does not open
the crack in this model (as in the thesis), so the axial flexibility is the intact one.

Several cracks in one element: each crack's flexibility is that of a local rotational and
shear compliance at its section, loaded by the section's moment P1·lc + P2 and shear P1. In
the statically determinate cantilever these depend on the crack's own lc only, so the
strain energies of separate cracks add (Castigliano), and so do their flexibilities C⁽¹⁾
(`multi_crack_local_stiffness`). As in Qian's single-crack element, the cracks are taken
not to interact (their stress fields apart: more than about a section depth h).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from fe_frame._checks import in_range, positive


def F1(s: float | np.ndarray) -> np.ndarray:
    """Bending correction of K_I at depth ratio s = a/h (eq. 3.63, Tada)."""
    g = np.pi * np.asarray(s, dtype=float) / 2.0
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.where(g > 0, np.tan(g) / np.where(g > 0, g, 1.0), 1.0))
    return root * (0.923 + 0.199 * (1.0 - np.sin(g)) ** 4) / np.cos(g)


def F2(s: float | np.ndarray) -> np.ndarray:
    """Shear correction of K_II at depth ratio s = a/h (eq. 3.64)."""
    s = np.asarray(s, dtype=float)
    return (3 * s - 2 * s**2) * (1.122 - 0.561 * s + 0.085 * s**2 + 0.18 * s**3) / np.sqrt(1.0 - s)


def crack_flexibility(
    *, E: float, b: float, h: float, depth_ratio: float, lc: float, nu: float, plane: Literal["strain", "stress"]
) -> np.ndarray:
    """Additional flexibility C⁽¹⁾ on (P1, P2) of a crack ``lc`` [m] from the loaded end.

    Returns
    -------
    ndarray, shape (2, 2)
        ∂²W⁽¹⁾/∂Pi∂Pj [m/N, 1/N, 1/(N·m)].
    """
    if plane == "strain":
        Ep = E / (1.0 - nu**2)
    elif plane == "stress":
        Ep = E
    else:
        raise ValueError(f"plane must be 'strain' or 'stress', got {plane!r}")
    if depth_ratio == 0.0:
        return np.zeros((2, 2))
    from scipy.integrate import quad  # here, not at import: scipy.integrate costs ~0.2 s, and only cracks need it

    # ∫0^a π a F(a/h)² da = π h² ∫0^s σ F(σ)² dσ
    i1 = np.pi * h**2 * quad(lambda t: t * F1(t) ** 2, 0.0, depth_ratio)[0]
    i2 = np.pi * h**2 * quad(lambda t: t * F2(t) ** 2, 0.0, depth_ratio)[0]
    kb = 6.0 / (b * h**2)  # K_I per unit bending moment at the crack / sqrt(πa) F1
    ks = 1.0 / (b * h)  # K_II per unit shear / sqrt(πa) F2
    f = 2.0 * b / Ep
    c11 = f * (kb**2 * lc**2 * i1 + ks**2 * i2)
    c12 = f * kb**2 * lc * i1
    c22 = f * kb**2 * i1
    return np.array([[c11, c12], [c12, c22]])


def multi_crack_local_stiffness(
    *,
    E: float,
    A: float,
    I: float,  # noqa: E741
    L: float,
    b: float,
    h: float,
    cracks: Sequence[tuple[float, float, Literal["strain", "stress"]]],
    nu: float = 0.3,
) -> np.ndarray:
    """Stiffness of a beam element with cracks ``(xi, depth_ratio, plane)`` at ξ = xi from its first node.

    The flexibility is the intact one plus the sum of the cracks' (eq. 3.60–3.66, see the
    module docstring), then Kc = T C⁻¹ Tᵀ (eq. 3.70). Local DOF order (u, w, θ) × 2, as
    `fe_frame.fem.elements.local_stiffness`; shape (6, 6).
    """
    positive("L", L)
    if len(cracks) == 0:
        raise ValueError("cracks must hold at least one (xi, depth_ratio, plane), got none")
    C = np.zeros((3, 3))
    C[:2, :2] = np.array([[L**3 / (3 * E * I), L**2 / (2 * E * I)], [L**2 / (2 * E * I), L / (E * I)]])
    for k, (xi, depth_ratio, plane) in enumerate(cracks):
        in_range(f"cracks[{k}] xi", xi, 0.0, 1.0)
        in_range(f"cracks[{k}] depth_ratio", depth_ratio, 0.0, 0.95)
        lc = (1.0 - xi) * L  # distance from the loaded end (node 2)
        C[:2, :2] += crack_flexibility(E=E, b=b, h=h, depth_ratio=depth_ratio, lc=lc, nu=nu, plane=plane)
    C[2, 2] = L / (E * A)
    # Nodal forces (u1, w1, θ1, u2, w2, θ2) in terms of (P1 shear, P2 moment, P3 axial) at node 2.
    T = np.zeros((6, 3))
    T[1, 0], T[2, 0], T[2, 1], T[0, 2] = -1.0, -L, -1.0, -1.0
    T[4, 0], T[5, 1], T[3, 2] = 1.0, 1.0, 1.0
    return T @ np.linalg.solve(C, T.T)


def cracked_local_stiffness(
    *,
    E: float,
    A: float,
    I: float,  # noqa: E741
    L: float,
    b: float,
    h: float,
    xi: float,
    depth_ratio: float,
    nu: float = 0.3,
    plane: Literal["strain", "stress"] = "strain",
) -> np.ndarray:
    """Stiffness of a beam element with a crack at ξ = ``xi`` from its first node (eq. 3.70).

    Local DOF order (u, w, θ) × 2, as `fe_frame.fem.elements.local_stiffness`; shape (6, 6).
    """
    return multi_crack_local_stiffness(E=E, A=A, I=I, L=L, b=b, h=h, cracks=((xi, depth_ratio, plane),), nu=nu)
