"""Natural frequencies and mass-normalised mode shapes."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fe_frame.fem.assembly import Assembled
from fe_frame.fem.mesh import Mesh

#: Below this many free DOFs a dense generalized eigensolver is both faster and exact.
DENSE_LIMIT = 1500


@dataclass(frozen=True)
class Modes:
    """Modes of a structure, ascending in frequency.

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Circular frequencies [rad/s].
    shapes : ndarray, shape (n_free, n_modes)
        Mass-normalised mode shapes on the free DOFs (Φᵀ M Φ = I).
    """

    omega: np.ndarray
    shapes: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)


def solve_modes(system: Assembled, n_modes: int, *, method: str = "auto") -> Modes:
    """Lowest ``n_modes`` modes of K φ = ω² M φ.

    ``method`` is "dense" (LAPACK), "sparse" (ARPACK shift-invert about 0, for large meshes)
    or "auto" (dense below `DENSE_LIMIT` free DOFs). DOFs without mass (the rotations of a
    lumped mass matrix) are condensed out statically, which is exact for them.
    """
    lam, phi = lowest_eigenpairs(system.K, system.M, n_modes, method=method)
    # Normalise to unit modal mass and a positive largest component, so shapes are reproducible.
    mm = np.einsum("ij,ij->j", phi, system.M @ phi)
    phi = phi / np.sqrt(mm)
    idx = np.argmax(np.abs(phi), axis=0)
    phi = phi * np.sign(phi[idx, np.arange(phi.shape[1])])
    return Modes(np.sqrt(np.maximum(lam, 0.0)), phi)


def lowest_eigenpairs(
    K: sp.spmatrix, M: sp.spmatrix, n_modes: int, *, method: str = "auto"
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` eigenpairs (λ ascending, φ of shape (n, n_modes)) of K φ = λ M φ.

    K must be positive definite; M positive semi-definite. DOFs whose row of M is zero
    carry no inertia: they are condensed out (K_c = K_mm − K_mr K_rr⁻¹ K_rm) and recovered
    as φ_r = −K_rr⁻¹ K_rm φ_m. φ is not normalised.
    """
    K = sp.csc_matrix(K)
    M = sp.csc_matrix(M)
    n = K.shape[0]
    row_mass = np.asarray(abs(M).sum(axis=1)).ravel()
    massless = np.flatnonzero(row_mass == 0.0)
    n_dyn = n - massless.size
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 1 <= n_modes <= n_dyn:
        what = "the free DOFs" if massless.size == 0 else "the free DOFs that carry mass"
        raise ValueError(f"n_modes must be an integer in [1, {n_dyn}] ({what}), got {n_modes!r}")
    n_modes = int(n_modes)
    if method not in ("auto", "dense", "sparse"):
        raise ValueError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    if method == "auto":
        method = "dense" if n <= DENSE_LIMIT or n_modes >= n_dyn - 1 else "sparse"
    elif method == "sparse" and n_modes >= n_dyn:  # ARPACK finds fewer eigenpairs than the dimension
        raise ValueError(f"method = 'sparse' (ARPACK) finds at most {n_dyn - 1} modes of these {n_dyn} DOFs, got "
                         f"n_modes = {n_modes}; use method 'dense' for all of them")
    if massless.size == 0:
        if method == "dense":
            return sla.eigh(K.toarray(), M.toarray(), subset_by_index=[0, n_modes - 1])
        lam, phi = spla.eigsh(K, k=n_modes, M=M, sigma=0.0, which="LM")
        order = np.argsort(lam)
        return lam[order], phi[:, order]
    m = np.setdiff1d(np.arange(n), massless)
    r = massless
    Kmm, Kmr, Krr = K[m][:, m], K[m][:, r], K[r][:, r].tocsc()
    Mmm = M[m][:, m]
    lu_r = spla.splu(Krr)
    if method == "dense":
        Kc = Kmm.toarray() - Kmr @ lu_r.solve(Kmr.T.toarray())
        lam, phi_m = sla.eigh(0.5 * (Kc + Kc.T), Mmm.toarray(), subset_by_index=[0, n_modes - 1])
    else:
        # Shift-invert about 0 without forming K_c: K_c⁻¹ b is the massive part of K⁻¹ [b; 0].
        lu = spla.splu(K)

        def kc_inv(b: np.ndarray) -> np.ndarray:
            full = np.zeros(n)
            full[m] = np.ravel(b)
            return lu.solve(full)[m]

        def kc(x: np.ndarray) -> np.ndarray:
            x = np.ravel(x)
            return Kmm @ x - Kmr @ lu_r.solve(Kmr.T @ x)

        op_inv = spla.LinearOperator((m.size, m.size), matvec=kc_inv, dtype=float)
        op_k = spla.LinearOperator((m.size, m.size), matvec=kc, dtype=float)
        lam, phi_m = spla.eigsh(op_k, k=n_modes, M=Mmm, sigma=0.0, which="LM", OPinv=op_inv)
        order = np.argsort(lam)
        lam, phi_m = lam[order], phi_m[:, order]
    phi = np.zeros((n, n_modes))
    phi[m] = phi_m
    phi[r] = -lu_r.solve(np.asarray(Kmr.T @ phi_m))
    return lam, phi


#: The kinds of mode, in the order of `Participation.parts`.
KINDS = ("deck", "sway", "vertical")
#: A second share at least this fraction of the largest makes a mode mixed (`Participation.kind_labels`).
MIXED_SHARE = 0.9
#: The rule of the "dominant" column of a mode table, in words.
KIND_RULE = ("dominant: the largest of three shares of the mode's kinetic energy: deck (deck-vert, the deck's "
             "vertical motion), sway (horiz, all horizontal motion) and vertical (vert - deck-vert, vertical motion "
             f"off the deck); a second share at least {MIXED_SHARE:g} of the largest is named after it (sway/deck: "
             "a mixed mode)")


@dataclass(frozen=True)
class Participation:
    """Per-mode split of translational kinetic energy, with element masses lumped to nodes.

    Attributes
    ----------
    deck_vertical : ndarray, shape (n_modes,)
        Share in vertical motion of the deck elements.
    horizontal : ndarray, shape (n_modes,)
        Share in horizontal (sway) motion of the whole structure.
    vertical : ndarray, shape (n_modes,)
        Share in vertical motion of the whole structure (deck included).
    """

    deck_vertical: np.ndarray
    horizontal: np.ndarray
    vertical: np.ndarray

    def parts(self) -> np.ndarray:
        """The three disjoint shares of each mode's energy, shape (n_modes, 3): deck (vertical motion of the
        deck), sway (horizontal motion of the whole structure), vertical (vertical motion off the deck:
        columns and lower beams); each row sums to 1."""
        return np.column_stack([self.deck_vertical, self.horizontal, self.vertical - self.deck_vertical])

    def dominant(self) -> list[str]:
        """Per mode, the kind of the largest of its three `parts` ("deck", "sway" or "vertical"; ties go in
        that order)."""
        return [KINDS[int(np.argmax(row))] for row in self.parts()]

    def kind_labels(self) -> list[str]:
        """Per mode, `dominant`, followed by "/" and the second kind when that share is at least
        `MIXED_SHARE` of the largest (a mixed mode: "sway/deck")."""
        out = []
        for row in self.parts():
            order = np.argsort(-row, kind="stable")
            first, second = int(order[0]), int(order[1])
            mixed = row[second] >= MIXED_SHARE * row[first]
            out.append(KINDS[first] + (f"/{KINDS[second]}" if mixed else ""))
        return out


#: Participations kept by `participation` (every run's plausibility check asks for its model's).
PARTICIPATION_CACHE_SIZE = 16
_PARTICIPATIONS: OrderedDict[tuple[int, int, int], tuple[tuple[Mesh, Assembled, Modes], Participation]] = OrderedDict()


def participation(mesh: Mesh, system: Assembled, modes: Modes) -> Participation:
    """Energy shares of each mode: Σ (m·L/2)·φ² over element ends, per direction, normalised.

    Kept per process for the last `PARTICIPATION_CACHE_SIZE` (mesh, system, modes) objects: models are
    shared read-only (`fe_frame.fem.model_cache`), so a sweep computes each model's shares once.
    """
    key = (id(mesh), id(system), id(modes))
    hit = _PARTICIPATIONS.get(key)
    if hit is not None and all(a is b for a, b in zip(hit[0], (mesh, system, modes))):
        _PARTICIPATIONS.move_to_end(key)
        return hit[1]
    shares = _participation(mesh, system, modes)
    _PARTICIPATIONS[key] = ((mesh, system, modes), shares)  # the objects held: their ids stay theirs
    while len(_PARTICIPATIONS) > PARTICIPATION_CACHE_SIZE:
        _PARTICIPATIONS.popitem(last=False)
    return shares


def _participation(mesh: Mesh, system: Assembled, modes: Modes) -> Participation:
    full = system.dofs.expand(modes.shapes)  # (n_dofs, n_modes)
    half_mass = np.array(
        [mesh.element_section(e).mass_per_length * mesh.element_length(e) / 2 for e in range(mesh.n_elements)]
    )
    ends = mesh.elements  # (n_elements, 2)
    ux2 = full[3 * ends] ** 2  # (n_elements, 2, n_modes)
    uy2 = full[3 * ends + 1] ** 2
    e_h = np.einsum("e,ekm->m", half_mass, ux2)
    e_v_el = np.einsum("e,ekm->em", half_mass, uy2)
    e_v = e_v_el.sum(0)
    e_dv = e_v_el[mesh.deck_elements].sum(0)
    tot = e_h + e_v
    return Participation(deck_vertical=e_dv / tot, horizontal=e_h / tot, vertical=e_v / tot)
