"""Static response to vertical point loads on the deck (for DMF and impact factors).

`static_response` is the one computation: the structure's static response K⁻¹f to downward
loads P at deck positions x, f = −GᵀP with G the deck operator there
(`fe_frame.fem.deck.DeckPath.probes`), read at output rows R or as the whole displacement
vector. It solves K on whichever side has fewer right-hand sides: the load cases
(u = K⁻¹f, then R·u), or the output rows (Maxwell–Betti: R K⁻¹ Gᵀ = (G K⁻¹ Rᵀ)ᵀ, the
influence lines of the rows evaluated at x), equal to round-off.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fe_frame.fem.assembly import Assembled
from fe_frame.fem.deck import DeckPath


def deck_load_vector(deck: DeckPath, n_free: int, loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Consistent nodal forces (eq. 2.14) of downward point loads [(x [m], P [N]), ...], shape (n_free,)."""
    if n_free != deck.n_free:
        raise ValueError(f"n_free = {n_free} differs from the deck's structure ({deck.n_free} free DOFs)")
    if len(loads) == 0:
        return np.zeros(n_free)
    return deck.point_loads([p[0] for p in loads], [p[1] for p in loads])


def static_response(system: Assembled, deck: DeckPath, x: np.ndarray, loads: np.ndarray | sp.spmatrix,
                    rows: sp.spmatrix | np.ndarray | None = None) -> np.ndarray:
    """Static response to downward point loads on the deck (module notes).

    Parameters
    ----------
    system : Assembled
        Its stiffness K on the free DOFs.
    deck : DeckPath
    x : ndarray, shape (n_x,)
        Load positions on the deck [m].
    loads : ndarray or sparse matrix, shape (n_cases, n_x)
        Downward loads [N] of each load case at the positions x.
    rows : sparse matrix or ndarray, shape (n_p, n_free), optional
        Output rows (`fe_frame.fem.model.StructureModel.output_matrix`); None: the displacements.

    Returns
    -------
    ndarray
        R·u of every case, shape (n_cases, n_p) [m or rad per row]; without ``rows`` the
        free-DOF displacements, shape (n_free, n_cases).
    """
    x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    P = loads if sp.issparse(loads) else np.atleast_2d(np.asarray(loads, dtype=float))
    if P.shape[1] != x.size:
        raise ValueError(f"loads must have one column per position ({x.size}), got shape {P.shape}")
    n_cases = P.shape[0]
    if rows is None or n_cases <= rows.shape[0]:
        pts = deck.points(x, derivatives=0, strict=True)
        dense = P.toarray() if sp.issparse(P) else P
        f = np.column_stack([pts.loads(-case) for case in dense])  # (n_free, n_cases)
        u = spla.spsolve(system.K, f[:, 0] if n_cases == 1 else f).reshape(f.shape)
        return u if rows is None else np.asarray(rows @ u).T
    R = rows.toarray() if sp.issparse(rows) else np.asarray(rows)
    Z = spla.spsolve(system.K.tocsc(), R.T[:, 0] if R.shape[0] == 1 else R.T).reshape(R.T.shape)  # K⁻¹Rᵀ
    influence = -np.atleast_2d(deck.points(x, derivatives=0, strict=True).evaluate(Z))  # (n_x, n_p) per unit load
    return np.asarray(P @ influence)


def static_deflection(system: Assembled, deck: DeckPath, loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Free-DOF displacements under downward deck point loads [(x, P), ...], shape (n_free,)."""
    if len(loads) == 0:
        return np.zeros(system.dofs.n_free)
    x = [p[0] for p in loads]
    return static_response(system, deck, x, [[p[1] for p in loads]])[:, 0]
