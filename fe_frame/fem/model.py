"""A structure made ready for analysis: mesh, matrices, deck, modes and damping, built once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.fem.assembly import Assembled, assemble
from fe_frame.fem.damping import DampingModel, Modal, Rayleigh, damping_model
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.mesh import Mesh, mesh_structure
from fe_frame.fem.modal import Modes, solve_modes
from fe_frame.fem.points import OutputPoint, output_matrix
from fe_frame.fem.reduced_model import ReducedModel, modal_reduction
from fe_frame.structure.frames import Structure


@dataclass(frozen=True)
class StructureModel:
    """Everything derived from a `Structure` and its damping, shared by both back ends."""

    structure: Structure
    mesh: Mesh
    system: Assembled
    deck: DeckPath
    modes: Modes
    damping: DampingModel

    @classmethod
    def build(
        cls, structure: Structure, damping: Rayleigh | Modal | None = None, *, n_modes: int = 20
    ) -> StructureModel:
        mesh = mesh_structure(structure)
        system = assemble(mesh)
        deck = DeckPath.from_mesh(mesh, system.dofs)
        need = n_modes
        if isinstance(damping, Rayleigh):
            need = max(need, *damping.modes)
        elif isinstance(damping, Modal):
            need = max(need, damping.n_modes)
        modes = solve_modes(system, min(need, system.dofs.n_free))
        return cls(structure, mesh, system, deck, modes, damping_model(damping, system.M, modes))

    def output_matrix(self, points: tuple[OutputPoint, ...]):  # noqa: ANN201
        """Sparse (n_points, n_free) map from free DOFs to the points' displacements."""
        return output_matrix(self.mesh, self.system.dofs, self.deck, points)

    def reduced(self, n_modes: int) -> ReducedModel:
        """Normal-mode model on the first ``n_modes`` modes (more are computed if needed)."""
        modes = self.modes
        if n_modes > modes.n_modes:
            modes = solve_modes(self.system, n_modes)
        return modal_reduction(self.system, self.deck, modes, np.arange(n_modes), self.damping)

    def min_deck_element(self) -> float:
        return float(np.min(np.diff(self.deck.x_start)))
