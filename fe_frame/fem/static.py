"""Static response to vertical point loads on the deck (for DMF and impact factors)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse.linalg as spla

from fe_frame.fem.assembly import Assembled
from fe_frame.fem.deck import DeckPath


def deck_load_vector(deck: DeckPath, n_free: int, loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Consistent nodal forces (eq. 2.14) of downward point loads [(x [m], P [N]), ...], shape (n_free,)."""
    f = np.zeros(n_free)
    if len(loads) == 0:
        return f
    x = np.array([p[0] for p in loads], dtype=float)
    P = np.array([p[1] for p in loads], dtype=float)
    d, v = deck.shape_rows(x)
    np.add.at(f, d.ravel(), (-P[:, None] * v[0]).ravel())
    return f


def static_deflection(system: Assembled, deck: DeckPath, loads: Sequence[tuple[float, float]]) -> np.ndarray:
    """Free-DOF displacements under downward deck point loads [(x, P), ...], shape (n_free,)."""
    f = deck_load_vector(deck, system.dofs.n_free, loads)
    return spla.spsolve(system.K, f)
