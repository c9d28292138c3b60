"""The free vibration of a whole reduced structure, started by initial states added at any time.

A linear structure's motion is the sum of any split of it: a moving window carries the response it
can represent and hands the rest, the residual state r, ṙ its next window cannot, to the free
vibration of the full model (`exudyn_models.moving_window`). That free vibration needs no implicit
solve. With the full model's modes Φ (K Φ = M Φ Ω², Φᵀ M Φ = I) and a damping that they decouple
(Φᵀ D Φ = diag(2ζω): Rayleigh or modal damping), each mode is a damped oscillator advanced exactly
from step to step by e^{Ah} (`fe_frame.fem.modal_recursion.ModalRecursion`, no load), and a residual
added at t_k enters as the modal initial state η = Φᵀ M r, η̇ = Φᵀ M ṙ: superposition, exact to
round-off whatever the step.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from fe_frame.fem.modal_recursion import ModalRecursion
from fe_frame.fem.reduced_model import ReducedModel

#: Largest off-diagonal entry of Φᵀ D Φ accepted, relative to the geometric mean of its two diagonal entries:
#: above it the modes do not decouple (non-proportional damping) and the free vibration is refused.
COUPLING_TOLERANCE = 1e-8


class FreeVibration:
    """The free vibration of ``reduced`` at step ``dt`` [s]: a modal state, advanced exactly (module notes).

    Parameters
    ----------
    reduced : ReducedModel
        The whole structure (its M, K, D on r coordinates); all r modes are kept.
    dt : float
        Step [s] of `advance`.

    Attributes
    ----------
    modes : ndarray, shape (r, r)
        Φ, mass-normalised.
    omega, zeta : ndarray, shape (r,)
        Circular frequencies [rad/s] and damping ratios [-].
    eta : ndarray, shape (2, r)
        The modal state (η, η̇) now.

    Raises
    ------
    ValueError
        If a frequency is not > 0 (a free rigid-body motion), or the damping couples the modes
        (`COUPLING_TOLERANCE`), naming the worst pair.
    """

    def __init__(self, reduced: ReducedModel, dt: float) -> None:
        w2, phi = sla.eigh(reduced.K, reduced.M)
        if not np.all(w2 > 0.0):
            raise ValueError(f"the structure has a mode of frequency² {w2.min():.3g} (rad/s)²: free vibration needs "
                             "a supported structure")
        omega = np.sqrt(w2)
        d = phi.T @ reduced.D @ phi
        diag = np.sqrt(np.abs(np.outer(np.diag(d), np.diag(d)))) + 1e-300
        coupling = np.abs(d - np.diag(np.diag(d))) / diag
        if coupling.max(initial=0.0) > COUPLING_TOLERANCE:
            i, j = np.unravel_index(int(np.argmax(coupling)), coupling.shape)
            raise ValueError(f"the damping couples modes {i + 1} and {j + 1} ({coupling[i, j]:.2g} of their diagonal "
                             "entries): the free vibration needs damping the modes decouple (Rayleigh or modal)")
        self.modes, self.omega = phi, omega
        self.zeta = np.diag(d) / (2.0 * omega)
        self.M = reduced.M
        self.step = ModalRecursion.cached(omega, self.zeta, dt)
        self.eta = np.zeros((2, omega.size))

    @property
    def at_rest(self) -> bool:
        """Whether nothing has been added yet (every later state stays exactly zero)."""
        return not np.any(self.eta)

    def modal(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The modal state (η, η̇) = Φᵀ M (q, q̇), shape (2, r), of a state q, q̇ (r,)."""
        return (self.modes.T @ (self.M @ np.stack([q, qd], axis=1))).T

    def acceleration(self, eta: np.ndarray) -> np.ndarray:
        """η̈ = −2ζω η̇ − ω² η of a modal state ``eta`` (2, r) (the equation of motion without load)."""
        return -2.0 * self.zeta * self.omega * eta[1] - self.omega**2 * eta[0]

    def add(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Start the free vibration of the state q, q̇ (r,) now, on top of the present one; its modal state (2, r)."""
        eta = self.modal(q, qd)
        self.eta = self.eta + eta
        return eta

    def advance(self, n: int) -> np.ndarray:
        """The modal histories over the next ``n`` steps, now included, and the state moved to their end.

        Returns
        -------
        ndarray, shape (3, r, n + 1)
            η, η̇, η̈ at t_now + k·dt, k = 0 … n.
        """
        f = self.step.phi
        out = np.empty((3, self.omega.size, n + 1))
        q, v = self.eta
        out[0, :, 0], out[1, :, 0] = q, v
        for k in range(1, n + 1):
            q, v = f[:, 0, 0] * q + f[:, 0, 1] * v, f[:, 1, 0] * q + f[:, 1, 1] * v
            out[0, :, k], out[1, :, k] = q, v
        out[2] = -2.0 * (self.zeta * self.omega)[:, None] * out[1] - (self.omega**2)[:, None] * out[0]
        self.eta = np.stack([q, v])
        return out
