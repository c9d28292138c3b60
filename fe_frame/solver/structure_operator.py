"""The structure side of a coupled run: full FE (sparse) or reduced (dense), one interface.

Both expose the deck operator at points (`fe_frame.fem.deck.DeckPoints`) as row blocks
``idx`` (p, k) and ``vals`` (3, p, k) with w^(d)(x_i) = Σ_k vals[d, i, k]·u[idx[i, k]]. For the
full FE model k = 4 (the element's u_y, θ at both nodes); for a reduced model k = r and
idx = 0..r-1. Horizontal forces along the deck (`fe_frame.fem.deck.DeckPath.horizontal_rows`)
come as row blocks of the same kind: k = 6 (u_x at both nodes, then u_y, θ) or k = r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dpbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from fe_frame.fem.damping import DampingModel
from fe_frame.fem.deck import DeckPath, DeckPoints
from fe_frame.fem.reduced_model import ReducedModel


@dataclass
class FullStructure:
    """Full FE structure on its free DOFs: sparse M, K and a `DampingModel`."""

    M: sp.csc_matrix
    K: sp.csc_matrix
    damping: DampingModel
    deck: DeckPath
    dense = False

    @property
    def n(self) -> int:
        return int(self.M.shape[0])

    def deck_rows(self, points: DeckPoints) -> tuple[np.ndarray, np.ndarray]:
        return points.columns, points.weights

    def horizontal_rows(self, points: DeckPoints, height: float) -> tuple[np.ndarray, np.ndarray]:
        return self.deck.horizontal_rows(points, height)

    def __post_init__(self) -> None:
        d = self.damping
        self._C = (d.alpha * self.M + d.beta * self.K).tocsr()  # one sparse matvec per step
        self.K = self.K.tocsr()

        self._CK = sp.hstack([self._C, self.K]).tocsr()

    def damping_matvec(self, v: np.ndarray) -> np.ndarray:
        out = self._C @ v
        if self.damping.d.size:
            out += self.damping.U @ (self.damping.d * (self.damping.U.T @ v))
        return out

    def damping_stiffness_matvec(self, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """C v + K u in one sparse product (the per-call overhead dominates at this size)."""
        out = self._CK @ np.concatenate([v, u])
        if self.damping.d.size:
            out += self.damping.U @ (self.damping.d * (self.damping.U.T @ v))
        return out

    def factor(self, cm: float, cc: float, ck: float) -> _SparseFactor:
        """Factorise A0 = cm·M + cc·C + ck·K once (C's low-rank part by a constant Woodbury)."""
        d = self.damping
        S = (cm * self.M + (cc * d.alpha) * self.M + (cc * d.beta + ck) * self.K).tocsc()
        return _SparseFactor(_SPDFactor(S), d.U, cc * d.d)


class _BandedCholesky:
    """S = LLᵀ of an SPD matrix in band storage after a reverse Cuthill–McKee ordering.

    For frames the RCM bandwidth is small (15 for a 20-bay portal with 3000 DOFs), and
    LAPACK's banded solve is ~1.5× faster than SuperLU's single right-hand-side solve.
    """

    def __init__(self, S: sp.spmatrix, perm: np.ndarray, bandwidth: int) -> None:
        n = S.shape[0]
        P = S.tocsr()[perm][:, perm].tocoo()
        low = P.row >= P.col
        ab = np.zeros((bandwidth + 1, n))
        ab[P.row[low] - P.col[low], P.col[low]] = P.data[low]
        self.cb = sla.cholesky_banded(ab, lower=True)
        self.perm = perm
        self.iperm = np.argsort(perm)

    def solve(self, b: np.ndarray) -> np.ndarray:
        x, info = dpbtrs(self.cb, b[self.perm], lower=1)
        if info != 0:
            raise np.linalg.LinAlgError(f"banded Cholesky solve failed (LAPACK info = {info})")
        return x[self.iperm]


class _SPDFactor:
    """Factorisations of an SPD matrix: banded Cholesky for single right-hand sides (when the
    RCM band is thin) and SuperLU for blocks of them, where SuperLU is ~2.5× faster per column
    (both measured on a 3000-DOF frame: 117 µs vs 194 µs single, 152 µs vs 61 µs per column of 32)."""

    def __init__(self, S: sp.spmatrix) -> None:
        self.lu = spla.splu(S.tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        self.banded = None
        perm = reverse_cuthill_mckee(S.tocsr(), symmetric_mode=True)
        P = S.tocsr()[perm][:, perm].tocoo()
        bw = int(np.max(np.abs(P.row - P.col))) if P.nnz else 0
        # Band storage costs n·(bw+1) numbers and n·bw² flops: worth it while the band is thin.
        if bw <= max(8, int(np.sqrt(S.shape[0]))):
            try:
                self.banded = _BandedCholesky(S, perm, bw)
            except np.linalg.LinAlgError:
                self.banded = None  # not numerically SPD: LU only

    def solve(self, b: np.ndarray) -> np.ndarray:
        if b.ndim == 1 and self.banded is not None:
            return self.banded.solve(b)
        return self.lu.solve(b)


class _SparseFactor:
    """Solves (S + U diag(e) Uᵀ) x = b with a factorisation of S and a precomputed capacitance."""

    def __init__(self, lu, U: np.ndarray, e: np.ndarray) -> None:  # noqa: ANN001
        self.lu = lu
        # Zero entries add nothing to S (cc = 0 in the initial-acceleration solve, or ζ = 0)
        # and would make the capacitance diag(1/e) infinite: leave them out.
        keep = np.flatnonzero(e != 0.0)
        U, e = U[:, keep], e[keep]
        self.U = U
        if e.size:
            self.Z = lu.solve(np.asfortranarray(U))  # S⁻¹U, shape (n, r): memory linear in n
            cap = np.diag(1.0 / e) + U.T @ self.Z
            self.cap = sla.lu_factor(cap)
        else:
            self.Z = None

    def solve(self, b: np.ndarray) -> np.ndarray:
        x = self.lu.solve(b)
        if self.Z is not None:
            x = x - self.Z @ sla.lu_solve(self.cap, self.U.T @ x)
        return x


@dataclass
class ReducedStructure:
    """A `ReducedModel` (normal modes or Craig–Bampton): dense r × r matrices."""

    model: ReducedModel
    dense = True

    @property
    def n(self) -> int:
        return self.model.n

    @property
    def M(self) -> np.ndarray:
        return self.model.M

    @property
    def K(self) -> np.ndarray:
        return self.model.K

    @property
    def deck(self) -> DeckPath:
        return self.model.deck

    def deck_rows(self, points: DeckPoints) -> tuple[np.ndarray, np.ndarray]:
        vals = self.model.rows(points)
        idx = np.broadcast_to(np.arange(self.n), vals.shape[1:])
        return idx, vals

    def horizontal_rows(self, points: DeckPoints, height: float) -> tuple[np.ndarray, np.ndarray]:
        vals = self.model.horizontal_rows(points, height)
        return np.broadcast_to(np.arange(self.n), vals.shape), vals

    def damping_matvec(self, v: np.ndarray) -> np.ndarray:
        return self.model.D @ v

    def damping_stiffness_matvec(self, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.model.D @ v + self.model.K @ u

    def effective(self, cm: float, cc: float, ck: float) -> np.ndarray:
        return cm * self.model.M + cc * self.model.D + ck * self.model.K


StructureOperator = FullStructure | ReducedStructure
