"""A structure made ready for analysis: mesh, matrices, deck, modes and damping, built once.

The eigen-solution depends on the structure (geometry, sections, cracks, element size), the
mass model and the number of modes only, not on the damping: `StructureModel.solve` builds the
undamped model and `StructureModel.with_damping` applies a damping to it without re-meshing or
re-solving (a sweep over the damping ratio solves the eigenproblem once). `StructureModel.build`
does both. `fe_frame.fem.model_cache.structure_model` keeps solved models per process.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from fe_frame.fem.assembly import Assembled, assemble
from fe_frame.fem.damping import DampingModel, Modal, Rayleigh, damping_model
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.member_forces import MemberForce, force_matrix
from fe_frame.fem.mesh import Mesh, mesh_structure
from fe_frame.fem.modal import Modes, solve_modes
from fe_frame.fem.points import OutputPoint, output_matrix
from fe_frame.fem.reduced_model import ReducedModel, modal_reduction
from fe_frame.ranges import integer
from fe_frame.structure.frames import Structure

#: Modes solved by default (and the fewest `StructureModel.build` solves).
DEFAULT_MODES = 20


def modes_needed(damping: Rayleigh | Modal | None, n_modes: int = 0) -> int:
    """The modes a model must hold for ``damping`` and ``n_modes`` more: the larger of ``n_modes``,
    Rayleigh's higher mode and Modal's count."""
    if isinstance(damping, Rayleigh):
        return max(n_modes, *damping.modes)
    if isinstance(damping, Modal):
        return max(n_modes, damping.n_modes)
    return n_modes


@dataclass(frozen=True)
class StructureModel:
    """Everything derived from a `Structure` and its damping, shared by both back ends.

    Models that differ only in damping (`with_damping`) share the mesh, the matrices, the deck,
    the modes and the modes solved later on demand (`lowest_modes`).
    """

    structure: Structure
    mesh: Mesh
    system: Assembled
    deck: DeckPath
    modes: Modes
    damping: DampingModel
    #: Modes solved beyond ``modes``, by count, shared by every model of the same eigen-solution.
    solved: dict[int, Modes] = field(default_factory=dict, compare=False, repr=False)
    #: Normal-mode models made by `reduced`, by count, with the modes and damping they were made of.
    reductions: dict[int, tuple[Modes, DampingModel, ReducedModel]] = field(default_factory=dict, compare=False,
                                                                            repr=False)

    @classmethod
    def solve(cls, structure: Structure, n_modes: int = DEFAULT_MODES, *,
              mass: Literal["consistent", "lumped"] = "consistent", mesh: Mesh | None = None) -> StructureModel:
        """The undamped model with the lowest min(``n_modes``, free DOFs) modes (``mesh``: the structure's, if
        already meshed)."""
        mesh = mesh_structure(structure) if mesh is None else mesh
        system = assemble(mesh, mass=mass)
        deck = DeckPath.from_mesh(mesh, system.dofs)
        modes = solve_modes(system, min(n_modes, system.dofs.n_free))
        return cls(structure, mesh, system, deck, modes, damping_model(None, system.M, modes))

    @classmethod
    def build(
        cls, structure: Structure, damping: Rayleigh | Modal | None = None, *, n_modes: int = DEFAULT_MODES
    ) -> StructureModel:
        """`solve` with the modes ``damping`` needs (at least ``n_modes``), then `with_damping`."""
        return cls.solve(structure, modes_needed(damping, n_modes)).with_damping(damping)

    def with_damping(self, damping: Rayleigh | Modal | None) -> StructureModel:
        """This model with ``damping`` instead of its own; nothing is re-meshed or re-assembled.

        A damping needing more modes than the model holds (Rayleigh at a higher mode, Modal on
        more modes) extends them, solving once per count (`lowest_modes`).
        """
        model = self
        need = min(modes_needed(damping), self.system.dofs.n_free)
        if need > self.modes.n_modes:
            model = replace(self, modes=self.lowest_modes(need))
        return replace(model, damping=damping_model(damping, model.system.M, model.modes))

    def lowest_modes(self, n_modes: int) -> Modes:
        """The lowest ``n_modes`` modes: the model's own if it holds that many, else solved once and kept."""
        if n_modes == self.modes.n_modes:
            return self.modes
        if n_modes not in self.solved:
            self.solved[n_modes] = solve_modes(self.system, n_modes)
        return self.solved[n_modes]

    def output_matrix(self, points: tuple[OutputPoint, ...]):  # noqa: ANN201
        """Sparse (n_points, n_free) map from free DOFs to the points' displacements."""
        return output_matrix(self.mesh, self.system.dofs, self.deck, points)

    def force_matrix(self, forces: tuple[MemberForce, ...]):  # noqa: ANN201
        """Sparse (n_forces, n_free) map from free DOFs to member end forces (`fe_frame.fem.member_forces`)."""
        return force_matrix(self.mesh, self.system.dofs, forces)

    def reduced(self, n_modes: int) -> ReducedModel:
        """Normal-mode model on the first ``n_modes`` modes (more are computed if needed).

        Raises
        ------
        ValueError
            If ``n_modes`` is not an integer from 1 to the free DOFs (naming it).
        """
        integer("StructureModel.reduced: n_modes", n_modes, hi=self.system.dofs.n_free)
        modes = self.modes
        if n_modes > modes.n_modes:
            modes = self.lowest_modes(n_modes)
        # Kept: a sweep asks for the same modes once per case. Models that differ in damping share the
        # dict (`with_damping`), so an entry counts only for the modes and damping it was made of.
        hit = self.reductions.get(n_modes)
        if hit is not None and hit[0] is modes and hit[1] is self.damping:
            return hit[2]
        reduced = modal_reduction(self.system, self.deck, modes, np.arange(n_modes), self.damping)
        self.reductions[n_modes] = (modes, self.damping, reduced)
        return reduced

    def min_deck_element(self) -> float:
        return float(np.min(np.diff(self.deck.x_start)))
