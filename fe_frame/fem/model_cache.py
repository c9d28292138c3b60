"""Structure models built once per process, keyed by what determines the eigen-solution.

A model's mesh, matrices and modes depend on the structure description (geometry, sections,
cracks, element size), the mass model and the number of modes solved; its damping does not.
`structure_model` keeps the solved, undamped models (least recently used beyond
`MODEL_CACHE_SIZE`) and applies each caller's damping to them
(`fe_frame.fem.model.StructureModel.with_damping`), so a sweep over the damping ratio meshes and
solves once, and an EN check over bridge types solves its two eigenproblems (the band search, the
kept modes) for the first type only. `mesh_of` keeps the meshes, so that a file
reader that meshes a structure to check it and the run that follows mesh it once.

Structures are frozen dataclasses, hashed by value: two equal descriptions share one model.
The models are shared, not copied: treat them as read-only (every `StructureModel` method does).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.mesh import Mesh, mesh_structure
from fe_frame.fem.model import DEFAULT_MODES, StructureModel, modes_needed
from fe_frame.structure.frames import Structure

#: Solved models kept per process; a sweep over crack positions holds one per position.
MODEL_CACHE_SIZE = 32
#: Meshes kept per process (a mesh is small beside its model's matrices and modes).
MESH_CACHE_SIZE = 64


@lru_cache(maxsize=MESH_CACHE_SIZE)
def mesh_of(structure: Structure) -> Mesh:
    """The mesh of ``structure`` (`fe_frame.fem.mesh.mesh_structure`), built once per process."""
    return mesh_structure(structure)


@lru_cache(maxsize=MODEL_CACHE_SIZE)
def solved_model(structure: Structure, n_modes: int = DEFAULT_MODES,
                 mass: Literal["consistent", "lumped"] = "consistent") -> StructureModel:
    """The undamped `StructureModel` of ``structure`` with its lowest ``n_modes`` modes, solved once per process."""
    return StructureModel.solve(structure, n_modes, mass=mass, mesh=mesh_of(structure))


def structure_model(structure: Structure, damping: Rayleigh | Modal | None = None, *,
                    n_modes: int = DEFAULT_MODES) -> StructureModel:
    """`StructureModel.build` (ζ, modes and all: the same numbers) from the process's solved models."""
    return solved_model(structure, modes_needed(damping, n_modes)).with_damping(damping)


def clear() -> None:
    """Forget every kept mesh and model (tests that count solves start from an empty cache)."""
    mesh_of.cache_clear()
    solved_model.cache_clear()
