"""Sparse assembly of K and M, supports, and the map between full and free DOFs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from fe_frame.fem.cracked import multi_crack_local_stiffness
from fe_frame.fem.elements import local_mass, local_stiffness, rotation, to_global
from fe_frame.fem.mesh import Mesh


@dataclass(frozen=True)
class DofMap:
    """Free DOFs of a mesh: ``free[k]`` is the global DOF of reduced index k.

    ``index[g]`` is the reduced index of global DOF g, or -1 where it is fixed.
    """

    n_full: int
    free: np.ndarray
    index: np.ndarray

    @classmethod
    def from_mesh(cls, mesh: Mesh) -> DofMap:
        mask = np.ones(mesh.n_dofs, dtype=bool)
        mask[mesh.fixed_dofs] = False
        free = np.flatnonzero(mask)
        index = np.full(mesh.n_dofs, -1, dtype=int)
        index[free] = np.arange(free.size)
        return cls(mesh.n_dofs, free, index)

    @property
    def n_free(self) -> int:
        return int(self.free.size)

    def expand(self, u_free: np.ndarray) -> np.ndarray:
        """Full-DOF vector(s) from free-DOF vector(s) (zeros at supports); axis 0 is DOFs."""
        u_free = np.asarray(u_free)
        out = np.zeros((self.n_full,) + u_free.shape[1:], dtype=u_free.dtype)
        out[self.free] = u_free
        return out


def element_matrices(mesh: Mesh, e: int, *, mass: Literal["consistent", "lumped"] = "consistent"):
    """Global-axis (K_e, M_e) of element ``e``, each shape (6, 6)."""
    a, b = mesh.elements[e]
    dx, dy = mesh.nodes[b] - mesh.nodes[a]
    L = float(np.hypot(dx, dy))
    sec = mesh.element_section(e)
    cracks = mesh.cracks.get(e, ())
    if not cracks:
        k = local_stiffness(sec.E * sec.A, sec.E * sec.I, L)
    else:
        k = multi_crack_local_stiffness(
            E=sec.E, A=sec.A, I=sec.I, L=L, b=sec.b, h=sec.h,
            cracks=[(c.xi, c.depth_ratio, c.plane) for c in cracks], nu=sec.nu,
        )
    m = local_mass(sec.mass_per_length, L, kind=mass)  # a crack leaves the mass unchanged (§3.4)
    T = rotation(dx, dy)
    return to_global(k, T), to_global(m, T)


@dataclass(frozen=True)
class Assembled:
    """K and M on the free DOFs (CSC, symmetric) and their `DofMap`."""

    K: sp.csc_matrix
    M: sp.csc_matrix
    dofs: DofMap


def assemble(mesh: Mesh, *, mass: Literal["consistent", "lumped"] = "consistent") -> Assembled:
    """Assemble global K and M, then remove the fixed DOFs."""
    ne = mesh.n_elements
    rows = np.empty((ne, 36), dtype=int)
    cols = np.empty((ne, 36), dtype=int)
    kv = np.empty((ne, 36))
    mv = np.empty((ne, 36))
    for e in range(ne):
        d = mesh.element_dofs(e)
        ke, me = element_matrices(mesh, e, mass=mass)
        rows[e] = np.repeat(d, 6)
        cols[e] = np.tile(d, 6)
        kv[e] = ke.ravel()
        mv[e] = me.ravel()
    n = mesh.n_dofs
    shape = (n, n)
    K = sp.coo_matrix((kv.ravel(), (rows.ravel(), cols.ravel())), shape=shape).tocsc()
    M = sp.coo_matrix((mv.ravel(), (rows.ravel(), cols.ravel())), shape=shape).tocsc()
    dofs = DofMap.from_mesh(mesh)
    f = dofs.free
    K = K[f][:, f]
    M = M[f][:, f]
    # Exact symmetry (assembly sums in different orders may leave 1-ulp differences).
    K = ((K + K.T) * 0.5).tocsc()
    M = ((M + M.T) * 0.5).tocsc()
    return Assembled(K, M, dofs)
