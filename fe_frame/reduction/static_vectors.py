"""The static load cases of a passage and static residual vectors (the static correction).

`StaticLoadCases` places the train's static axle loads along the passage and solves the full
FE model for each: the quasi-static deflection a reduced model must reproduce (its residual ε_s
is the mode-selection rule's step 2). `static_correction` adds to a set of normal modes the
leading static residual vectors R = K⁻¹F − Φ Ω⁻² Φᵀ F, M-orthonormalised and diagonalised
(Ritz vectors): the mode-acceleration idea inside a Ritz basis.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from fe_frame.fem.modal import Modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.fem.static import deck_load_vector
from fe_frame.scenario import Scenario
from fe_frame.vehicles.train import static_axle_loads


class StaticLoadCases:
    """The train's static axle loads at positions along the passage, and their full-FE deck deflection.

    Parameters
    ----------
    model : StructureModel
    scenario : Scenario
    positions_per_element : int
        Train positions per deck element length (2: every half element).
    """

    def __init__(self, model: StructureModel, scenario: Scenario, *, positions_per_element: int = 2) -> None:
        if int(positions_per_element) != positions_per_element or positions_per_element < 1:
            raise ValueError(f"positions_per_element must be an integer >= 1, got {positions_per_element!r}")
        deck = model.deck
        s, W = static_axle_loads(scenario.train)
        s = s - s.min()
        step = model.min_deck_element() / positions_per_element
        leads = np.arange(0.0, deck.length + s.max() + step, step)
        cols = []
        for lead in leads:
            x = lead - s
            on = deck.on_deck(x)
            if np.any(on) and np.any(W[on] != 0):
                cols.append(deck_load_vector(deck, model.system.dofs.n_free, list(zip(x[on], W[on]))))
        if not cols:
            raise ValueError(f"scenario {scenario.name!r}: the train puts no static load on the deck")
        #: (n_free, n_cases) consistent load vectors [N]
        self.F = np.column_stack(cols)
        # Deck nodes and element centres: the static peaks lie at one or the other.
        xs = np.union1d(deck.x_start, 0.5 * (deck.x_start[:-1] + deck.x_start[1:]))
        #: (n_x,) evaluation points along the deck [m]
        self.x = xs
        lu = spla.splu(model.system.K.tocsc())
        #: (n_free, n_cases) full static displacements [m]
        self.u = lu.solve(np.asfortranarray(self.F))
        #: (n_x, n_cases) full static deck deflections [m]
        self.w = deck.deflection(self.u, xs)
        self.scale = float(np.max(np.abs(self.w)))
        if self.scale == 0.0:
            raise ValueError(f"scenario {scenario.name!r}: the static deck deflection is zero everywhere")
        self._deck = deck

    def residual(self, reduced: ReducedModel) -> float:
        """ε_s of ``reduced``: max |w_full − w_reduced| / max |w_full| over deck points and cases [-]."""
        q = sla.solve(reduced.K, reduced.basis.T @ self.F, assume_a="sym")
        w_r = reduced.deck_rows(self.x)[0] @ q
        return float(np.max(np.abs(self.w - w_r)) / self.scale)

    def modal_contributions(self, modes: Modes) -> tuple[np.ndarray, np.ndarray]:
        """Deck deflections of each mode's static share: (n_x, n_modes) shapes and (n_modes, n_cases) amplitudes."""
        shapes = self._deck.deflection(modes.shapes, self.x)  # (n_x, n_modes)
        amps = (modes.shapes.T @ self.F) / modes.omega[:, None] ** 2  # (n_modes, n_cases)
        return shapes, amps


def static_correction(
    model: StructureModel, base: ReducedModel, cases: StaticLoadCases, n_vectors: int, *,
    max_frequency_hz: float = np.inf,
) -> ReducedModel:
    """``base`` (normal modes) plus its ``n_vectors`` leading static residual vectors.

    The residual R = K⁻¹F − Φ Ω⁻² Φᵀ F of the load cases is what the modes miss of the
    static deflection; its leading left singular vectors are M-orthonormalised against the
    modes and among themselves and diagonalised (Ritz vectors), so M = I and K = diag(ω²).
    Ritz vectors above ``max_frequency_hz`` [Hz] are dropped.
    """
    if int(n_vectors) != n_vectors or n_vectors < 0:
        raise ValueError(f"n_vectors must be an integer >= 0, got {n_vectors!r}")
    if n_vectors == 0:
        return base
    phi = base.basis
    R = cases.u - phi @ ((phi.T @ cases.F) / base.omega[:, None] ** 2)
    U, s, _ = np.linalg.svd(R, full_matrices=False)
    U = U[:, : min(int(n_vectors), int(np.count_nonzero(s > s[0] * 1e-12)))]
    return _augment(model, base, _m_orthonormal(U, phi, model.system.M), max_frequency_hz)


def _m_orthonormal(V: np.ndarray, phi: np.ndarray, M) -> np.ndarray:  # noqa: ANN001
    """Columns of V made M-orthogonal to φ (twice, for round-off) and M-orthonormal among themselves."""
    for _ in range(2):
        V = V - phi @ (phi.T @ (M @ V))
    G = V.T @ (M @ V)
    lam, Q = np.linalg.eigh(0.5 * (G + G.T))
    ok = lam > lam.max() * 1e-12
    return V @ (Q[:, ok] / np.sqrt(lam[ok]))


def _augment(model: StructureModel, base: ReducedModel, psi: np.ndarray, f_max: float) -> ReducedModel:
    """Normal modes + M-orthonormal static vectors ψ, the ψ block diagonalised (Ritz vectors).

    Ritz vectors above ``f_max`` [Hz] are dropped (a capped time step cannot carry them).
    """
    Kpp = psi.T @ (model.system.K @ psi)
    lam, Q = np.linalg.eigh(0.5 * (Kpp + Kpp.T))
    om_r = np.sqrt(np.maximum(lam, 0.0))
    ok = om_r / (2 * np.pi) <= f_max
    T = np.hstack([base.basis, psi @ Q[:, ok]])
    om = np.concatenate([base.omega, om_r[ok]])
    D = T.T @ model.damping.matvec(model.system.M, model.system.K, T)
    return ReducedModel(
        M=np.eye(T.shape[1]), K=np.diag(om**2), D=0.5 * (D + D.T), basis=T, dofs=base.dofs, deck=base.deck,
        kind="static-correction", omega=om, mode_numbers=base.mode_numbers,
    )
