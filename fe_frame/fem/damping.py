"""Structural damping: Rayleigh (thesis eq. 3.48–3.49) and modal.

Every damping model here is C = α·M + β·K + U·diag(d)·Uᵀ, with U of shape (n, r) and
r small; `DampingModel` holds (α, β, U, d). Modal damping on the first r modes is the
low-rank part with U = M·Φ_r and d = 2ζω_r (modes above r are undamped).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from fe_frame._checks import positive_int
from fe_frame.fem.modal import Modes
from fe_frame.ranges import physical


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh damping with ratio ``zeta`` at modes ``modes`` (1-based, thesis: first two)."""

    zeta: float
    modes: tuple[int, int] = (1, 2)

    def __post_init__(self) -> None:
        physical("Rayleigh.zeta", self.zeta, "zeta")
        if not isinstance(self.modes, tuple | list) or len(self.modes) != 2:
            raise ValueError(f"Rayleigh.modes must name two modes (i, j), got {self.modes!r}")
        i, j = self.modes
        positive_int("Rayleigh.modes[0]", i)
        positive_int("Rayleigh.modes[1]", j)
        if i == j:
            raise ValueError(f"Rayleigh.modes must name two different modes, got {self.modes!r}")


@dataclass(frozen=True)
class Modal:
    """Damping ratio ``zeta`` on each of the first ``n_modes`` modes."""

    zeta: float
    n_modes: int = 20

    def __post_init__(self) -> None:
        physical("Modal.zeta", self.zeta, "zeta")
        positive_int("Modal.n_modes", self.n_modes)


def rayleigh_coefficients(zeta: float, omega_i: float, omega_j: float) -> tuple[float, float]:
    """(α, β) of eq. 3.49: ζ at both ω_i and ω_j [rad/s]."""
    alpha = 2.0 * zeta * omega_i * omega_j / (omega_i + omega_j)
    beta = 2.0 * zeta / (omega_i + omega_j)
    return alpha, beta


@dataclass(frozen=True)
class DampingModel:
    """C = α M + β K + U diag(d) Uᵀ.

    Attributes
    ----------
    alpha : float [1/s]
    beta : float [s]
    U : ndarray, shape (n, r)
    d : ndarray, shape (r,)
    """

    alpha: float
    beta: float
    U: np.ndarray
    d: np.ndarray

    def matvec(self, M: sp.spmatrix, K: sp.spmatrix, v: np.ndarray) -> np.ndarray:
        """C @ v for v of shape (n,) or (n, k)."""
        out = self.alpha * (M @ v) + self.beta * (K @ v)
        if self.d.size:
            uv = self.U.T @ v  # (r,) or (r, k)
            d = self.d if uv.ndim == 1 else self.d[:, None]
            out = out + self.U @ (d * uv)
        return out

    def matrix(self, M, K):  # noqa: ANN001, ANN201
        """The matrix C, dense if the low-rank part is present, else sparse."""
        C = self.alpha * M + self.beta * K
        if self.d.size:
            C = (C.toarray() if sp.issparse(C) else C) + (self.U * self.d) @ self.U.T
        return C

    def modal_ratios(self, modes: Modes, M) -> np.ndarray:  # noqa: ANN001
        """ζ_k = φ_kᵀ C φ_k / (2 ω_k) for each mode (exact for Rayleigh and modal damping)."""
        phi = modes.shapes
        c = self.alpha + self.beta * modes.omega**2
        if self.d.size:
            c = c + np.einsum("ik,k,ik->i", (self.U.T @ phi).T, self.d, (self.U.T @ phi).T)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(modes.omega > 0, c / (2 * modes.omega), 0.0)


def damping_model(spec: Rayleigh | Modal | None, M, modes: Modes) -> DampingModel:  # noqa: ANN001
    """Realise a damping specification on a system with mass matrix ``M`` and its ``modes``."""
    n = M.shape[0]
    none = (np.zeros((n, 0)), np.zeros(0))
    if spec is None:
        return DampingModel(0.0, 0.0, *none)
    if isinstance(spec, Rayleigh):
        i, j = spec.modes
        if max(i, j) > modes.n_modes:
            raise ValueError(f"Rayleigh.modes = {spec.modes} needs {max(i, j)} modes, only {modes.n_modes} computed")
        a, b = rayleigh_coefficients(spec.zeta, modes.omega[i - 1], modes.omega[j - 1])
        return DampingModel(a, b, *none)
    if isinstance(spec, Modal):
        r = spec.n_modes
        if r > modes.n_modes:
            raise ValueError(f"Modal.n_modes = {r} exceeds the {modes.n_modes} modes computed")
        U = np.asarray(M @ modes.shapes[:, :r])
        return DampingModel(0.0, 0.0, U, 2.0 * spec.zeta * modes.omega[:r])
    raise TypeError(f"damping must be Rayleigh, Modal or None, got {type(spec).__name__}")
