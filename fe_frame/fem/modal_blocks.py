"""The exact modal recursion evaluated a block of steps at a time, by matrix products: `BlockWeights`.

`fe_frame.fem.modal_recursion.ModalRecursion` advances each mode's state x = (q, q̇) by
x_{k+1} = Φ x_k + G0 p_k + G1 p_{k+1}. Over a block of B steps from sample s the states are
linear in the block's B + 1 loads and its first state:

    x_{s+j} = Σ_{i=0}^{j} C_{j,i} p_{s+i} + Φ^j x_s,   j = 1 … B,
    C_{j,i} = [i < j] Φ^{j−i−1} G0 + [i ≥ 1] Φ^{j−i} G1

(the G1 term of p_s belongs to the step that ends the block before), and q̈ = p − 2ζω q̇ − ω² q
at every sample. So all blocks of a run, for all modes, take one batched matrix product per output
with the zero-state weights C (lower triangular, B + 1 loads to B samples) and the free response
Φ^j of their first states side by side; only the first states, one 2-vector per block and mode,
are carried from block to block, themselves G blocks at a time (a loop of n_t / (B·G) steps).
The same numbers as the step-by-step update (to round-off), in compiled matrix products
throughout and without an IIR filter routine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

#: Steps per block: the products cost ~B multiply-adds per sample and output, the loop over the
#: blocks a few µs per group of blocks (36 modes, 6800 samples: 32 ran fastest of 16, 32 and 64).
BLOCK_STEPS = 32
#: Blocks whose first states are found together, by one more product (a loop over groups of blocks).
GROUP_BLOCKS = 16


@dataclass(frozen=True)
class BlockWeights:
    """The block form of r oscillators' recursion at one step (module notes).

    Attributes
    ----------
    steps : int
        Steps per block B.
    weights : ndarray, shape (3, r, B + 3, B)
        Weights of a block's loads p_{s+i}, i = 0 … B, and of its first state (q_s, q̇_s) (axis 2) in
        q, q̇ and q̈ (axis 0) at its samples s + j, j = 1 … B (axis 3).
    within : ndarray, shape (r, 2 G, 2 (G + 1))
        Weights of the zero-state last states of G consecutive blocks in the first states of the
        blocks of the group and of the next, from a zero first state (`GROUP_BLOCKS`).
    group_free : ndarray, shape (r, 2, G + 1, 2)
        (Φ^{lB})ᵀ, l = 0 … G: a group's first state to the first states of its blocks and the next group's.
    """

    steps: int
    weights: np.ndarray
    within: np.ndarray
    group_free: np.ndarray

    @classmethod
    def build(cls, phi: np.ndarray, g0: np.ndarray, g1: np.ndarray, omega: np.ndarray, zeta: np.ndarray,
              steps: int = BLOCK_STEPS) -> BlockWeights:
        """Weights from the one-step update Φ (r, 2, 2), G0, G1 (r, 2) of modes ``omega``, ``zeta`` (r,)."""
        B = int(steps)
        if B < 1:
            raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
        r = omega.size
        powers = np.empty((B + 1, r, 2, 2))
        powers[0] = np.eye(2)
        for k in range(1, B + 1):
            powers[k] = powers[k - 1] @ phi
        k0 = np.zeros((B + 1, r, 2))
        k0[1:] = (powers[:-1] @ g0[..., None])[..., 0]  # d = j − i ≥ 1: Φ^{d−1} G0
        k1 = (powers @ g1[..., None])[..., 0]  # d ≥ 0: Φ^d G1
        j = np.arange(1, B + 1)[:, None]
        i = np.arange(B + 1)[None, :]
        d = np.clip(j - i, 0, B)
        x = ((j - i >= 1)[..., None, None] * k0[d]
             + ((j - i >= 0) & (i >= 1))[..., None, None] * k1[d])  # (B, B + 1, r, 2): x_{s+j} per unit p_{s+i}
        wq, wqd = x[..., 0].transpose(2, 1, 0), x[..., 1].transpose(2, 1, 0)  # (r, B + 1, B)
        c, w2 = (2.0 * zeta * omega)[:, None, None], (omega**2)[:, None, None]
        at_sample = (i.T == j.T)[None]  # q̈_{s+j} = p_{s+j} − 2ζω q̇ − ω² q
        wqdd = at_sample - c * wqd - w2 * wq
        fq, fqd = powers[1:, :, 0, :].transpose(1, 2, 0), powers[1:, :, 1, :].transpose(1, 2, 0)  # (r, 2, B)
        # The blocks' first states s_b obey s_{b+1} = s_b Aᵀ + e_b (A = Φ^B, e_b the zero-state end of
        # block b): the same scheme once more, G blocks at a time,
        # s_{gG+l} = s_{gG} (Aᵀ)^l + Σ_{l'<l} e_{gG+l'} (Aᵀ)^{l−1−l'}.
        G = GROUP_BLOCKS
        a_pow = np.empty((G + 1, r, 2, 2))
        a_pow[0] = np.eye(2)
        for k in range(1, G + 1):
            a_pow[k] = a_pow[k - 1] @ powers[B].transpose(0, 2, 1)
        within = np.zeros((r, G, 2, G + 1, 2))  # e_{gG+l'} (axes 1, 2) to s_{gG+l}, l ≤ G (axes 3, 4)
        for l in range(1, G + 1):
            for lp in range(l):
                within[:, lp, :, l, :] = a_pow[l - 1 - lp]
        weights = np.concatenate([np.stack([wq, wqd, wqdd]), np.stack([fq, fqd, -c * fqd - w2 * fq])], axis=2)
        return cls(B, weights, within.reshape(r, 2 * G, 2 * (G + 1)), np.ascontiguousarray(a_pow.transpose(1, 2, 0, 3)))

    def subset(self, modes: slice | np.ndarray) -> BlockWeights:
        """The weights of some of the modes (an index or slice along the modes)."""
        return BlockWeights(self.steps, self.weights[:, modes], self.within[modes], self.group_free[modes])

    def _first_states(self, ends: np.ndarray) -> np.ndarray:
        """The blocks' first states (r, m, nb, 2) from their zero-state last states ``ends`` (r, m, nb, 2)."""
        r, m, nb, _ = ends.shape
        G = (self.within.shape[-1] - 2) // 2
        ng = -(-nb // G)
        e = np.zeros((r, m, ng * G, 2))
        e[:, :, :nb] = ends
        part = np.matmul(e.reshape(r, m * ng, 2 * G), self.within).reshape(r, m, ng, G + 1, 2)
        starts = np.empty((r, m, ng, 2))
        state = np.zeros((r, m, 2))
        carry = self.group_free[..., G, :]  # (r, 2, 2): (Aᵀ)^G
        for g in range(ng):
            starts[:, :, g] = state
            state = np.matmul(state, carry) + part[:, :, g, G]
        free = np.matmul(starts, self.group_free[..., :G, :].reshape(r, 1, 2, 2 * G)).reshape(r, m, ng, G, 2)
        return (part[:, :, :, :G] + free).reshape(r, m, ng * G, 2)[:, :, :nb]

    def integrate(self, p: np.ndarray, *, velocity: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """(q, q̇ or None, q̈) from rest at t = 0 under modal loads ``p`` (..., r, n_t), each of p's shape.

        The state at t = 0 is zero whatever p_0 (`fe_frame.fem.modal_recursion.ModalRecursion.integrate`).
        The histories are views of arrays a block longer: the products write straight into them.
        """
        p = np.asarray(p, dtype=float)
        lead, (r, n_t) = p.shape[:-2], p.shape[-2:]
        B = self.steps
        outs = (0, 1, 2) if velocity else (0, 2)
        nb = max(1, -(-(n_t - 1) // B))
        hists = [np.empty(lead + (r, nb * B + 1)) for _ in outs]
        for h in hists:
            h[..., 0] = 0.0
        hists[-1][..., 0] = p[..., 0]  # q̈_0 = p_0 at rest
        full = (n_t - 1) // B  # blocks whose B + 1 loads are all samples
        rows = np.zeros((r, nb, B + 3))
        # (r, B + 1, 2): the loads to q, q̇ at a block's end
        ends_w = np.ascontiguousarray(self.weights[:2, :, :B + 1, -1].transpose(1, 2, 0))
        for j in np.ndindex(*lead):
            pj = p[j]
            if full:
                rows[:, :full, :B + 1] = sliding_window_view(pj[:, :full * B + 1], B + 1, axis=-1)[:, ::B]
            if full < nb:  # the last block, short of samples: zero loads past the record (they act after it)
                tail = pj[:, full * B:]
                rows[:, full, :tail.shape[-1]] = tail
                rows[:, full, tail.shape[-1]:B + 1] = 0.0
            ends = np.matmul(rows[..., :B + 1], ends_w)  # (r, nb, 2)
            rows[..., B + 1:] = self._first_states(ends[:, None])[:, 0]
            for h, o in zip(hists, outs):
                np.matmul(rows, self.weights[o], out=h[j][:, 1:].reshape(r, nb, B))
        q = [h[..., :n_t] for h in hists]
        return q[0], (q[1] if velocity else None), q[-1]
