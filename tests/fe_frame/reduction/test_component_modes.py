"""Component-mode synthesis (fe_frame.reduction.component_modes) against the full FE model.

Checks, each against something independent of the substructure code:

* the assembled matrices are the Galerkin projection Tᵀ M T, Tᵀ K T of the full FE model on
  the global basis T (assembly by substructure = projection of the assembled model);
* frequencies: Craig–Bampton is a Rayleigh–Ritz method, so every frequency of the
  assembly lies above the full model's, the error falls as the fixed-interface cut-off
  rises, and with every fixed-interface mode kept the basis spans the whole space (exact);
* static: constraint modes make a load on the interface DOFs exact;
* bad splits are refused naming the field or the crack.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.reduction.component_modes import component_modes
from fe_frame.structure.frames import Crack


@pytest.fixture(scope="module")
def viaduct() -> StructureModel:
    """The thesis 3-bay viaduct (Table 4.2; 5 m elements, 117 free DOFs), Rayleigh ζ = 2 %."""
    return StructureModel.build(structure_by_name("table_4_2_viaduct_3_bay"), Rayleigh(0.02), n_modes=30)


def test_one_substructure_per_bay(viaduct: StructureModel) -> None:
    cms = component_modes(viaduct, max_frequency_hz=30.0)
    assert [c.name for c in cms.components] == ["bay1", "bay2", "bay3"]
    assert cms.interface_nodes.size == 2  # the two interior column joints
    # Every element in exactly one substructure.
    els = np.sort(np.concatenate([c.elements for c in cms.components]))
    np.testing.assert_array_equal(els, np.arange(viaduct.mesh.n_elements))
    # A deck element's rows touch only its substructure's coordinates.
    B = cms.reduced.basis
    for k, e in enumerate(viaduct.deck.dofs):
        rows = B[e[e >= 0]]
        outside = np.setdiff1d(np.arange(cms.reduced.n), cms.components[cms.deck_component[k]].coords)
        assert np.max(np.abs(rows[:, outside]), initial=0.0) == 0.0


def test_assembly_is_the_projection_of_the_full_model(viaduct: StructureModel) -> None:
    cms = component_modes(viaduct, max_frequency_hz=40.0)
    T, M, K = cms.reduced.basis, viaduct.system.M, viaduct.system.K
    # Round-off only: sums of element products in a different order (relative 1e-12 of the largest entry).
    np.testing.assert_allclose(cms.reduced.M, T.T @ (M @ T), rtol=0, atol=1e-12 * np.max(np.abs(cms.reduced.M)))
    np.testing.assert_allclose(cms.reduced.K, T.T @ (K @ T), rtol=0, atol=1e-12 * np.max(np.abs(cms.reduced.K)))
    d = viaduct.damping
    np.testing.assert_allclose(cms.reduced.D, d.alpha * cms.reduced.M + d.beta * cms.reduced.K, rtol=1e-12)


def test_frequencies_converge_to_the_full_model_from_above(viaduct: StructureModel) -> None:
    exact = viaduct.modes.frequencies_hz[:10]
    errors = []
    for f_cut in (20.0, 40.0, 80.0, 160.0):
        f = np.sort(component_modes(viaduct, max_frequency_hz=f_cut).reduced.omega)[:10] / (2 * np.pi)
        assert np.all(f >= exact * (1 - 1e-10)), f"f_cut = {f_cut} Hz: a frequency below the full model's"
        errors.append(float(np.max(f / exact - 1)))
    # Measured 7.8e-4, 1.1e-4, 8.3e-6, 4.3e-7: each doubling of the cut-off gains > 5×.
    assert all(b < a / 5 for a, b in zip(errors, errors[1:])), errors
    assert errors[0] < 2e-3
    every = component_modes(viaduct, max_frequency_hz=1e6)  # all fixed-interface modes: the full space
    assert every.reduced.n == viaduct.system.dofs.n_free
    f = np.sort(every.reduced.omega)[:10] / (2 * np.pi)
    np.testing.assert_allclose(f, exact, rtol=1e-9)


def test_interface_load_is_static_exact(viaduct: StructureModel) -> None:
    """A load on an interface DOF: constraint modes reproduce K⁻¹F exactly, even without any mode."""
    cms = component_modes(viaduct, max_frequency_hz=0.0)  # no fixed-interface mode: constraint modes alone
    assert all(c.n_modes == 0 for c in cms.components)
    dof = viaduct.system.dofs.index[3 * cms.interface_nodes[0] + 1]  # u_y of the first joint
    F = np.zeros(viaduct.system.dofs.n_free)
    F[dof] = -1e6
    u = spla.spsolve(viaduct.system.K.tocsc(), F)
    T = cms.reduced.basis
    ur = T @ np.linalg.solve(cms.reduced.K, T.T @ F)
    np.testing.assert_allclose(ur, u, rtol=0, atol=1e-9 * np.max(np.abs(u)))


def test_crack_on_an_interface_is_refused() -> None:
    frame = structure_by_name("table_4_2_viaduct_3_bay")
    # Member 3 is the second bay's deck beam; position 0 is its left end, the joint at x = 30 m.
    cracked = dataclasses.replace(frame, cracks=(Crack(member=3, position=0.0, depth_ratio=0.3),))
    model = StructureModel.build(cracked, Rayleigh(0.02))
    with pytest.raises(ValueError, match=r"crack in element \d+ .*lies on the substructure interface node at \(30"):
        component_modes(model, max_frequency_hz=30.0)
    # Away from the joint the same crack is fine, and the split puts it inside bay 2.
    inside = dataclasses.replace(frame, cracks=(Crack(member=3, position=15.0, depth_ratio=0.3),))
    cms = component_modes(StructureModel.build(inside, Rayleigh(0.02)), max_frequency_hz=30.0)
    (e,) = StructureModel.build(inside, Rayleigh(0.02)).mesh.cracks
    assert e in cms.components[1].elements


def test_bad_splits_are_refused(viaduct: StructureModel) -> None:
    with pytest.raises(ValueError, match=r"interfaces\[0\] = 31.0 m is not an interior deck node"):
        component_modes(viaduct, max_frequency_hz=30.0, interfaces=[31.0])
    with pytest.raises(ValueError, match=r"interfaces\[1\] = 0.0 m is not an interior deck node"):
        component_modes(viaduct, max_frequency_hz=30.0, interfaces=[30.0, 0.0])
    with pytest.raises(ValueError, match="max_frequency_hz must be a frequency >= 0"):
        component_modes(viaduct, max_frequency_hz=-1.0)
    modal = StructureModel.build(viaduct.structure, Modal(0.02))
    with pytest.raises(ValueError, match="needs Rayleigh damping or none"):
        component_modes(modal, max_frequency_hz=30.0)


def test_custom_interfaces(viaduct: StructureModel) -> None:
    """One interface at the first joint: two substructures, bays 2–3 together."""
    cms = component_modes(viaduct, max_frequency_hz=30.0, interfaces=[30.0])
    assert len(cms.components) == 2 and cms.interface_nodes.size == 1
    exact = viaduct.modes.frequencies_hz[:5]
    f = np.sort(cms.reduced.omega)[:5] / (2 * np.pi)
    assert np.all(f >= exact * (1 - 1e-10)) and np.max(f / exact - 1) < 2e-3
