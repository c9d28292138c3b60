"""Exact discrete solution of uncoupled damped oscillators under a load linear over each step.

Each mode n obeys q̈ + 2ζω q̇ + ω² q = p(t). With the state x = (q, q̇) and the load taken
linear in time between its samples p_k = p(k·h), the state at the next sample is exactly

    x_{k+1} = Φ x_k + G0 p_k + G1 p_{k+1},

Φ = e^{Ah}, A = [[0, 1], [−ω², −2ζω]]. Φ, G0 and G1 come from one matrix exponential of
the system augmented by the load and its slope (Van Loan 1978): ż = [[A, b, 0], [0, 0, 1],
[0, 0, 0]]·z, z = (x, p, ṗ), b = (0, 1), holds p(t) linear, so e^{Mh} carries (x_k, p_k,
ṗ_k) to (x_{k+1}, p_{k+1}, ṗ_k) for any ζ ≥ 0 (under-, critically or over-damped) with no
case split. There is no stability limit and no period error: for a load that is linear
between samples (a ramp, a triangle) the recursion is exact to round-off at any h, and
for a smooth load its only error is the linear interpolation of p between samples.

The update is evaluated a block of steps at a time by matrix products
(`fe_frame.fem.modal_blocks`), in compiled code along the time axis, for any leading axes
(runs, speeds, trains).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla

from fe_frame._checks import positive
from fe_frame.fem.modal_blocks import BlockWeights

#: Recursions kept by `ModalRecursion.cached` (one per set of modes, damping and step in use).
CACHE_SIZE = 64
#: Modes integrated together by `ModalRecursion.project` (their histories held, then summed into the outputs).
PROJECTED_MODES = 8
_CACHE: OrderedDict[tuple[bytes, bytes, float], ModalRecursion] = OrderedDict()


@dataclass(frozen=True)
class ModalRecursion:
    """The exact one-step update of r uncoupled oscillators at step h (module notes).

    Attributes
    ----------
    omega : ndarray, shape (r,)
        Circular frequencies ω [rad/s], > 0.
    zeta : ndarray, shape (r,)
        Damping ratios ζ [-], ≥ 0.
    dt : float
        Step h [s].
    phi : ndarray, shape (r, 2, 2)
        e^{Ah} per mode.
    g0, g1 : ndarray, shape (r, 2)
        Weights of p_k and p_{k+1} in the state update [s², s].
    """

    omega: np.ndarray
    zeta: np.ndarray
    dt: float
    phi: np.ndarray
    g0: np.ndarray
    g1: np.ndarray

    @classmethod
    def build(cls, omega: np.ndarray, zeta: np.ndarray, dt: float) -> ModalRecursion:
        """Coefficients for frequencies ``omega`` [rad/s] and ratios ``zeta`` [-] at step ``dt`` [s]."""
        h = positive("dt", dt)
        om = np.atleast_1d(np.asarray(omega, dtype=float))
        ze = np.broadcast_to(np.asarray(zeta, dtype=float), om.shape).copy()
        if np.any(~np.isfinite(om)) or np.any(om <= 0):
            raise ValueError(f"omega must hold finite frequencies > 0 rad/s, got {om[~(om > 0)][:3]}")
        if np.any(~np.isfinite(ze)) or np.any(ze < 0):
            raise ValueError(f"zeta must hold finite damping ratios >= 0, got {ze[~(ze >= 0)][:3]}")
        phi = np.empty((om.size, 2, 2))
        g0 = np.empty((om.size, 2))
        g1 = np.empty((om.size, 2))
        for n, (w, z) in enumerate(zip(om, ze)):
            M = np.zeros((4, 4))
            M[0, 1] = 1.0
            M[1, 0], M[1, 1] = -(w**2), -2.0 * z * w
            M[1, 2] = 1.0  # the load p drives q̈
            M[2, 3] = 1.0  # ṗ = slope
            E = sla.expm(M * h)
            phi[n] = E[:2, :2]
            # x_{k+1} = Φ x_k + E[:2,2] p_k + E[:2,3] (p_{k+1} − p_k)/h
            g1[n] = E[:2, 3] / h
            g0[n] = E[:2, 2] - g1[n]
        return cls(om, ze, h, phi, g0, g1)

    @classmethod
    def cached(cls, omega: np.ndarray, zeta: np.ndarray, dt: float) -> ModalRecursion:
        """`build`, kept per process by value of ``omega``, ``zeta`` and ``dt`` (least recently used beyond
        `CACHE_SIZE`): a sweep builds the coefficients of its modes once, not once per case.

        The coefficients take one 4 × 4 matrix exponential per mode, 0.05 ms each with BLAS on one
        thread but up to 8 ms with multi-threaded BLAS on a loaded machine.
        """
        om = np.atleast_1d(np.asarray(omega, dtype=float))
        ze = np.broadcast_to(np.asarray(zeta, dtype=float), om.shape)
        key = (om.tobytes(), np.ascontiguousarray(ze).tobytes(), float(dt))
        rec = _CACHE.get(key)
        if rec is None:
            rec = _CACHE[key] = cls.build(om, ze, dt)
            while len(_CACHE) > CACHE_SIZE:
                _CACHE.popitem(last=False)
        else:
            _CACHE.move_to_end(key)
        return rec

    @property
    def n(self) -> int:
        return int(self.omega.size)

    @cached_property
    def blocks(self) -> BlockWeights:
        """The recursion in blocks of steps (`fe_frame.fem.modal_blocks`), built on first use."""
        return BlockWeights.build(self.phi, self.g0, self.g1, self.omega, self.zeta)

    def _loads(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        if p.ndim < 2 or p.shape[-2] != self.n:
            raise ValueError(f"p must have shape (..., {self.n}, n_t), got {p.shape}")
        return p

    def integrate(self, p: np.ndarray, *, velocity: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """(q, q̇, q̈) at the samples from rest at t = 0 under modal loads ``p``.

        Parameters
        ----------
        p : ndarray, shape (..., r, n_t)
            Modal loads at t_k = k·dt [N/kg for mass-normalised modes]; p[..., 0] acts from
            t = 0 on (the state at t = 0 is zero whatever p_0: a load that is switched on).
        velocity : bool
            Return q̇; without it q̇ is None and q̈ comes from its own weights (the equation of
            motion applied to the weights of q and q̇), which saves the q̇ histories.

        Returns
        -------
        q, qd, qdd : ndarray, shape (..., r, n_t)
            Modal displacement, velocity and acceleration; q̈_k = p_k − 2ζω q̇_k − ω² q_k
            (the equation of motion holds at every sample, to round-off without ``velocity``).
        """
        return self.blocks.integrate(self._loads(p), velocity=velocity)

    def project(self, p: np.ndarray, rows_q: np.ndarray, rows_qd: np.ndarray, rows_qdd: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows_q·q, rows_qd·q̇, rows_qdd·q̈) under modal loads ``p``, without the modal histories.

        `integrate` followed by the products with the rows (output points' mode shapes), summed
        over groups of `PROJECTED_MODES` modes as they are integrated: equal to round-off (the order
        of the sum), and the modal histories of all modes are never held (a few outputs of tens of modes).

        Parameters
        ----------
        p : ndarray, shape (..., r, n_t)
        rows_q, rows_qd, rows_qdd : ndarray, shapes (n_u, r), (n_v, r), (n_a, r)
            Any of them may have no rows; an empty ``rows_qd`` spares the q̇ histories.

        Returns
        -------
        u, v, a : ndarray, shapes (..., n_u, n_t), (..., n_v, n_t), (..., n_a, n_t)
        """
        p = self._loads(p)
        lead, n_t = p.shape[:-2], p.shape[-1]
        outs = [np.zeros(lead + (rows.shape[0], n_t)) for rows in (rows_q, rows_qd, rows_qdd)]
        velocity = rows_qd.shape[0] > 0
        for n0 in range(0, self.n, PROJECTED_MODES):
            modes = slice(n0, min(n0 + PROJECTED_MODES, self.n))
            hists = self.blocks.subset(modes).integrate(p[..., modes, :], velocity=velocity)
            for out, rows, x in zip(outs, (rows_q, rows_qd, rows_qdd), hists):
                if rows.shape[0]:
                    out += np.matmul(rows[:, modes], x)
        return outs[0], outs[1], outs[2]

    def integrate_states(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) by the state update itself, a Python loop over steps (slow; for checking `integrate`).

        ``p`` of shape (r, n_t); returns two arrays of that shape.
        """
        p = np.asarray(p, dtype=float)
        x = np.zeros((self.n, 2))
        out = np.zeros((2,) + p.shape)
        for k in range(1, p.shape[-1]):
            x = np.einsum("nij,nj->ni", self.phi, x) + self.g0 * p[:, k - 1, None] + self.g1 * p[:, k, None]
            out[:, :, k] = x.T
        return out[0], out[1]
