"""Invariants of the beam element (thesis §2.1) and the Qian cracked element (§3.4)."""

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import Section, mesh_structure, structure_by_name
from fe_frame.fem.assembly import assemble, element_matrices
from fe_frame.fem.cracked import cracked_local_stiffness
from fe_frame.fem.elements import local_mass, local_stiffness, rotation, to_global

# A deep rectangular section (b × h = 0.3 × 0.6 m, concrete-like), one 2.5 m element.
SEC = Section.rectangular(E=30e9, rho=2500.0, b=0.3, h=0.6)
L = 2.5


def _cracked(xi: float, ratio: float, plane: str = "strain") -> np.ndarray:
    return cracked_local_stiffness(
        E=SEC.E, A=SEC.A, I=SEC.I, L=L, b=SEC.b, h=SEC.h, xi=xi, depth_ratio=ratio, nu=SEC.nu, plane=plane
    )


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("angle", [0.0, 0.3, np.pi / 2, 2.2])
@pytest.mark.parametrize("mass_kind", ["consistent", "lumped"])
def test_element_matrices_symmetric_and_positive(angle, mass_kind):
    T = rotation(np.cos(angle), np.sin(angle))
    for k in (local_stiffness(SEC.E * SEC.A, SEC.E * SEC.I, L), _cracked(0.3, 0.5)):
        K = to_global(k, T)
        # Symmetry holds to round-off of the entries (largest ~ EA/L ~ 1e11).
        assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    M = to_global(local_mass(SEC.mass_per_length, L, kind=mass_kind), T)
    assert np.allclose(M, M.T, rtol=0, atol=1e-14 * np.abs(M).max())
    assert np.linalg.eigvalsh(M).min() >= -1e-12 * np.abs(M).max()


@pytest.mark.parametrize("angle", [0.0, 0.7, np.pi / 2])
@pytest.mark.parametrize("crack", [None, (0.25, 0.6)])
def test_free_element_has_three_rigid_body_modes(angle, crack):
    T = rotation(np.cos(angle), np.sin(angle))
    k = local_stiffness(SEC.E * SEC.A, SEC.E * SEC.I, L) if crack is None else _cracked(*crack)
    K = to_global(k, T)
    lam = np.sort(np.abs(np.linalg.eigvalsh(K)))
    # Three zero eigenvalues (two translations, one rotation) to round-off, three positive.
    assert np.all(lam[:3] < 1e-9 * lam[-1])
    assert np.all(lam[3:] > 1e-6 * lam[-1])
    # The rigid rotation about node 1 in global axes: u = -θ·y, v = θ·x.
    x2, y2 = L * np.cos(angle), L * np.sin(angle)
    r = np.array([0.0, 0.0, 1.0, -y2, x2, 1.0])
    assert np.linalg.norm(K @ r) < 1e-9 * np.linalg.norm(K)


@pytest.mark.parametrize("name", ["table_4_2_viaduct_2_bay", "table_2_3_storey_frame_2", "neves_beam"])
@pytest.mark.parametrize("mass_kind", ["consistent", "lumped"])
def test_total_mass_is_exact(name, mass_kind):
    mesh = mesh_structure(structure_by_name(name))
    free = replace(mesh, fixed_dofs=np.zeros(0, dtype=int))  # no supports: the full M
    M = assemble(free, mass=mass_kind).M
    total = sum(free.element_section(e).mass_per_length * free.element_length(e) for e in range(free.n_elements))
    n = free.n_nodes
    for d in (0, 1):  # a rigid translation in x, then in y, carries Σ m·L
        r = np.zeros(3 * n)
        r[d::3] = 1.0
        assert r @ (M @ r) == pytest.approx(total, rel=1e-12)
    if mass_kind == "lumped":
        diag = M.diagonal()
        assert diag[0::3].sum() == pytest.approx(total, rel=1e-12)
        assert diag[1::3].sum() == pytest.approx(total, rel=1e-12)
    assert free.total_mass() == pytest.approx(total, rel=1e-12)


@pytest.mark.parametrize("xi", [0.0, 0.37, 1.0])
@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_vanishing_crack_gives_intact_element(xi, plane):
    intact = local_stiffness(SEC.E * SEC.A, SEC.E * SEC.I, L)
    # a/h = 0 exactly: only the inversion's round-off separates the two.
    assert _rel(_cracked(xi, 0.0, plane), intact) < 1e-12
    # The crack flexibility grows like (a/h)²: 1e-7 leaves ~1e-14 relative change.
    assert _rel(_cracked(xi, 1e-7, plane), intact) < 1e-12
    # ... and a real crack is visible.
    assert _rel(_cracked(xi, 0.2, plane), intact) > 1e-3


@pytest.mark.parametrize("xi", [0.1, 0.3, 0.5])
def test_mirrored_crack_gives_mirrored_matrix(xi):
    # Mirror x -> L - x: node 1 <-> node 2, axial u and rotation θ change sign, w does not.
    P = np.zeros((6, 6))
    for i, (j, s) in enumerate([(3, -1), (4, 1), (5, -1), (0, -1), (1, 1), (2, -1)]):
        P[i, j] = s
    K = _cracked(xi, 0.5)
    K_mirror = _cracked(1.0 - xi, 0.5)
    assert _rel(K_mirror, P @ K @ P.T) < 1e-12


@pytest.mark.parametrize("ratio", [0.1, 0.4, 0.8])
def test_crack_lowers_stiffness(ratio):
    intact = local_stiffness(SEC.E * SEC.A, SEC.E * SEC.I, L)
    cracked = _cracked(0.4, ratio)
    # K_intact − K_cracked is positive semi-definite: no deformation gets stiffer.
    lam = np.linalg.eigvalsh(intact - cracked)
    assert lam.min() > -1e-10 * np.abs(intact).max()
    # Axial stiffness is untouched (the crack opens under bending and shear only).
    assert cracked[0, 0] == pytest.approx(intact[0, 0], rel=1e-12)
    # Deeper cracks are softer: compare the bending (w1, θ1, w2, θ2) block norm.
    deeper = _cracked(0.4, min(ratio + 0.05, 0.8))
    assert np.linalg.norm(deeper[1:3, 1:3]) <= np.linalg.norm(cracked[1:3, 1:3])


def test_cracked_element_in_a_mesh_uses_the_cracked_stiffness():
    mesh = mesh_structure(structure_by_name("section_5_1_cracked_frame_1_bay"))
    (e,) = mesh.cracks
    K_e, M_e = element_matrices(mesh, e)
    intact = mesh_structure(structure_by_name("section_5_1_frame_1_bay"))
    K_0, M_0 = element_matrices(intact, e)
    assert np.array_equal(M_e, M_0)  # a crack leaves the mass unchanged (§3.4)
    assert np.linalg.eigvalsh(K_0 - K_e).min() > -1e-10 * np.abs(K_0).max()
    assert _rel(K_e, K_0) > 1e-3
