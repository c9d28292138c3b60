"""Following modes across changes of a structure: the modal assurance criterion (MAC) and the assignment it gives.

When a parameter changes (a crack deepens, a section stiffens), two modes may cross in frequency, so
"mode 2" by frequency order is not one physical mode along the change. Mode shapes are followed
instead: MAC(φ_a, φ_b) = (φ_aᵀ M φ_b)² / ((φ_aᵀ M φ_a)(φ_bᵀ M φ_b)) (Allemang & Brown 1982), weighted by
the mass matrix so that it is the square of the cosine between the shapes in the kinetic-energy
inner product, 1 for the same shape and 0 for M-orthogonal ones; each previous mode is given the
new mode that maximises the sum of MAC over a one-to-one assignment (the Hungarian algorithm,
`scipy.optimize.linear_sum_assignment`), which stays right where two similar shapes would both
pick the same mode by their largest MAC alone.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment


def mac(a: np.ndarray, b: np.ndarray, M=None) -> np.ndarray:  # noqa: ANN001 (dense or sparse mass matrix)
    """MAC between the columns of ``a`` (n, p) and ``b`` (n, q), M-weighted if ``M`` (n, n) is given: shape (p, q)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[0] != b.shape[0]:
        raise ValueError(f"mode shapes must be (n, p) and (n, q) arrays of one structure, got {a.shape} and {b.shape}")
    Mb = b if M is None else np.asarray(M @ b)
    Ma = a if M is None else np.asarray(M @ a)
    cross = a.T @ Mb
    na = np.einsum("ip,ip->p", a, Ma)
    nb = np.einsum("iq,iq->q", b, Mb)
    return cross**2 / np.maximum(np.outer(na, nb), 1e-300)


def follow(previous: np.ndarray, current: np.ndarray, M=None) -> np.ndarray:  # noqa: ANN001
    """For each column of ``previous`` (n, p), the column of ``current`` (n, q ≥ p) that is the same mode.

    Returns
    -------
    ndarray of int, shape (p,)
        0-based column of ``current`` followed by each previous mode (a one-to-one assignment maximising
        the summed MAC).
    """
    m = mac(previous, current, M)
    if m.shape[1] < m.shape[0]:
        raise ValueError(f"cannot follow {m.shape[0]} modes into {m.shape[1]}: compute at least as many")
    rows, cols = linear_sum_assignment(-m)
    out = np.empty(m.shape[0], dtype=int)
    out[rows] = cols
    return out
