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

Eliminating the state gives a second-order IIR filter per mode with denominator
1 − tr(Φ) z⁻¹ + det(Φ) z⁻², run by `scipy.signal.lfilter` in compiled code along the time
axis, vectorised over any leading axes (runs, speeds, trains).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.signal import lfilter

from fe_frame._checks import positive

#: Recursions kept by `ModalRecursion.cached` (one per set of modes, damping and step in use).
CACHE_SIZE = 64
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

    def filters(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The recursion as two 2nd-order IIR filters per mode, p → q and p → q̇ (module notes).

        Returns
        -------
        b_q, b_qd : ndarray, shape (r, 3)
            Numerators adj(I − Φz⁻¹)(G1 + G0 z⁻¹), first and second row.
        z_q, z_qd : ndarray, shape (r, 2)
            Initial filter states (transposed direct form of `scipy.signal.lfilter`) per unit
            p_0 that give the response to G1 p_0 alone at k = 0; minus p_0 times them keeps x_0 = 0.
        a : ndarray, shape (r, 3)
            Denominators 1 − tr(Φ) z⁻¹ + det(Φ) z⁻².
        """
        f00, f01, f10, f11 = (self.phi[:, i, j] for i, j in ((0, 0), (0, 1), (1, 0), (1, 1)))
        g0q, g0v, g1q, g1v = self.g0[:, 0], self.g0[:, 1], self.g1[:, 0], self.g1[:, 1]
        a = np.stack([np.ones_like(f00), -(f00 + f11), f00 * f11 - f01 * f10], axis=1)
        b_q = np.stack([g1q, g0q - f11 * g1q + f01 * g1v, -f11 * g0q + f01 * g0v], axis=1)
        b_qd = np.stack([g1v, g0v + f10 * g1q - f00 * g1v, f10 * g0q - f00 * g0v], axis=1)
        # A delta of weight p_0 through the numerator adj(I − Φz⁻¹)G1 equals the initial
        # state (its two coefficients) of the transposed direct form.
        z_q = np.stack([g1q, -f11 * g1q + f01 * g1v], axis=1)
        z_qd = np.stack([g1v, f10 * g1q - f00 * g1v], axis=1)
        return b_q, b_qd, z_q, z_qd, a

    def _modes(self, p: np.ndarray, velocity: bool) -> Iterator[tuple[int, np.ndarray, np.ndarray | None, np.ndarray]]:
        """Per mode n: (n, q_n, q̇_n or None, q̈_n), each of shape p.shape[:-2] + (n_t,) (`integrate`)."""
        w = self.omega
        c = 2.0 * self.zeta * w
        if p.shape[-1] < 2:
            for n in range(self.n):
                zero = np.zeros_like(p[..., n, :])
                yield n, zero, (zero if velocity else None), p[..., n, :] - c[n] * zero - w[n] ** 2 * zero
            return
        b_q, b_qd, z_q, z_qd, a = self.filters()
        zshape = p.shape[:-2] + (2,)
        one = int(np.prod(p.shape[:-2])) == 1  # a single run: its modes' rows filtered as 1-D arrays

        def run(b: np.ndarray, z: np.ndarray, pn: np.ndarray, n: int) -> np.ndarray:
            # The rest state x_0 = 0 whatever p_0: the filter's initial state cancels the
            # response to p_0·G1 at k = 0 (what the state update never sees). One run's row goes in
            # as 1-D, the same numbers for a fifth less time than through the N-D path.
            if one:
                return lfilter(b, a[n], pn.reshape(-1), zi=-pn.reshape(-1)[:1] * z)[0].reshape(pn.shape)
            return lfilter(b, a[n], pn, axis=-1, zi=np.broadcast_to(-pn[..., :1] * z, zshape))[0]

        if velocity:
            for n in range(self.n):
                pn = p[..., n, :]
                qn = run(b_q[n], z_q[n], pn, n)
                qdn = run(b_qd[n], z_qd[n], pn, n)
                yield n, qn, qdn, pn - c[n] * qdn - w[n] ** 2 * qn
            return
        # q̈ = p − 2ζω q̇ − ω² q, p = lfilter(a, a, p): one more filter with these combinations.
        b_a = a - c[:, None] * b_qd - (w**2)[:, None] * b_q
        z_a = -c[:, None] * z_qd - (w**2)[:, None] * z_q
        for n in range(self.n):
            pn = p[..., n, :]
            yield n, run(b_q[n], z_q[n], pn, n), None, run(b_a[n], z_a[n], pn, n)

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
            Return q̇; without it q̇ is None and q̈ comes from its own filter (the equation of
            motion applied to the filters' coefficients), which saves the q̇ histories.

        Returns
        -------
        q, qd, qdd : ndarray, shape (..., r, n_t)
            Modal displacement, velocity and acceleration; q̈_k = p_k − 2ζω q̇_k − ω² q_k
            (the equation of motion holds at every sample, to round-off without ``velocity``).
        """
        p = self._loads(p)
        q = np.empty_like(p)
        qd = np.empty_like(p) if velocity else None
        qdd = np.empty_like(p)
        for n, qn, qdn, qddn in self._modes(p, velocity):
            q[..., n, :] = qn
            if qd is not None:
                qd[..., n, :] = qdn
            qdd[..., n, :] = qddn
        return q, qd, qdd

    def project(self, p: np.ndarray, rows_q: np.ndarray, rows_qd: np.ndarray, rows_qdd: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows_q·q, rows_qd·q̇, rows_qdd·q̈) under modal loads ``p``, without the modal histories.

        `integrate` followed by the products with the rows (output points' mode shapes), summed
        mode by mode as each mode is integrated: equal to round-off (the order of the sum), and
        the modal histories of all modes are never held (a few outputs of tens of modes).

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
        for n, qn, qdn, qddn in self._modes(p, velocity=rows_qd.shape[0] > 0):
            for out, rows, x in zip(outs, (rows_q, rows_qd, rows_qdd), (qn, qdn, qddn)):
                if rows.shape[0]:  # one broadcast product per mode: a loop over points costs a call each
                    out += rows[:, n, None] * x[..., None, :]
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
