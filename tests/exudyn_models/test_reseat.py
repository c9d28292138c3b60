"""Where wheels are re-seated (exudyn_models.reseat): the curvature-jump measure and the node choice."""

from __future__ import annotations

import numpy as np

from exudyn_models.deck_rows import DeckRows
from exudyn_models.reseat import CURVATURE_JUMP, curvature_jumps, pieces, reseat_nodes
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import structure_by_name


def test_full_basis_has_no_curvature_jump() -> None:
    """With every mode the reduced model is the FE model, whose static deflection under a nodal
    point load is exact (cubic between nodes, Euler–Bernoulli), so the moment, hence w'', is
    continuous at the loaded node: the measure is round-off. Truncated, it is not."""
    model = StructureModel.build(structure_by_name("lou_beam"), Rayleigh(0.02), n_modes=20)
    full = model.reduced(model.system.dofs.n_free)
    assert np.max(curvature_jumps(DeckRows(full), full.K)) < 1e-8
    three = model.reduced(3)
    assert np.max(curvature_jumps(DeckRows(three), three.K)) > CURVATURE_JUMP


def test_cracked_element_nodes_are_always_reseated() -> None:
    model = StructureModel.build(structure_by_name("section_5_2_cracked_storey_frame_1_storey"), Rayleigh(0.02))
    reduced = model.reduced(10)
    rows = DeckRows(reduced)
    nodes = reseat_nodes(model.mesh, rows, reduced.K)
    cracked = [k for k, e in enumerate(model.deck.elements) if int(e) in model.mesh.cracks]
    assert cracked and all(k in nodes and k + 1 in nodes for k in cracked if 0 < k)
    every = reseat_nodes(model.mesh, rows, reduced.K, every_node=True)
    np.testing.assert_array_equal(every, np.arange(1, model.deck.elements.size))


def test_pieces_change_only_at_reseat_nodes() -> None:
    branch = np.array([-1, 0, 1, 2, 3, 4, 5])  # 5 deck elements, then past the end
    p = pieces(branch, np.array([2]), 5)
    np.testing.assert_array_equal(p, [-1, 0, 0, 1, 1, 1, 2])
