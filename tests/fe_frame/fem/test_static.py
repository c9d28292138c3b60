"""Static deflections under deck point loads against beam closed forms.

Hermite elements with consistent nodal loads give exact nodal displacements for
prismatic Euler–Bernoulli beams under point loads (the exact solution is cubic between
loads), so the tolerance is round-off: 1e-9 relative.
"""

import numpy as np
import pytest

from fe_frame import Cantilever, Section, SimplySupportedBeam, mesh_structure, structure_by_name
from fe_frame.fem.assembly import assemble
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.static import deck_load_vector, static_deflection

SEC = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=2303.0)
EI = SEC.E * SEC.I
L = 25.0
P = 60822.0  # N, the thesis's moving force (Table 2.3)


def solve(structure, loads):
    mesh = mesh_structure(structure)
    system = assemble(mesh)
    deck = DeckPath.from_mesh(mesh, system.dofs)
    return deck, static_deflection(system, deck, loads)


@pytest.mark.parametrize("n_elements", [2, 4, 10])
def test_simply_supported_midspan_deflection(n_elements):
    deck, u = solve(SimplySupportedBeam(L, SEC, L / n_elements), [(L / 2, P)])
    w = deck.deflection(u, L / 2)[0]
    assert w == pytest.approx(-P * L**3 / (48 * EI), rel=1e-9)


def test_simply_supported_off_centre_load_deflection_under_the_load():
    a = 7.5  # on a node of the 2.5 m mesh
    b = L - a
    deck, u = solve(SimplySupportedBeam(L, SEC, 2.5), [(a, P)])
    assert deck.deflection(u, a)[0] == pytest.approx(-P * a**2 * b**2 / (3 * EI * L), rel=1e-9)


def test_simply_supported_load_inside_an_element_gives_exact_nodal_values():
    # Load at x = 6.1 m inside an element; the deflection at node x = 12.5 m is
    # P a (L − x) (L² − a² − (L − x)²) / (6 EI L) for x ≥ a (the load at a).
    a, x = 6.1, 12.5
    deck, u = solve(SimplySupportedBeam(L, SEC, 2.5), [(a, P)])
    exact = P * a * (L - x) * (L**2 - a**2 - (L - x) ** 2) / (6 * EI * L)
    assert deck.deflection(u, x)[0] == pytest.approx(-exact, rel=1e-9)


@pytest.mark.parametrize("n_elements", [1, 3, 8])
def test_cantilever_tip_deflection_and_rotation(n_elements):
    deck, u = solve(Cantilever(L, SEC, L / n_elements), [(L, P)])
    assert deck.deflection(u, L)[0] == pytest.approx(-P * L**3 / (3 * EI), rel=1e-9)
    assert deck.deflection(u, L, derivative=1)[0] == pytest.approx(-P * L**2 / (2 * EI), rel=1e-9)


def test_superposition_and_reciprocity_on_a_frame():
    # Maxwell–Betti: the deflection at x2 under a load at x1 equals that at x1 under a load at x2.
    mesh = mesh_structure(structure_by_name("table_4_2_viaduct_3_bay"))
    system = assemble(mesh)
    deck = DeckPath.from_mesh(mesh, system.dofs)
    x1, x2 = 12.3, 71.0
    u1 = static_deflection(system, deck, [(x1, P)])
    u2 = static_deflection(system, deck, [(x2, P)])
    assert deck.deflection(u1, x2)[0] == pytest.approx(deck.deflection(u2, x1)[0], rel=1e-9)
    u12 = static_deflection(system, deck, [(x1, P), (x2, P)])
    assert np.allclose(u12, u1 + u2, rtol=0, atol=1e-12 * np.abs(u12).max())
    f = deck_load_vector(deck, system.dofs.n_free, [(x1, P)])
    vertical = system.dofs.free % 3 == 1
    assert f[vertical].sum() == pytest.approx(-P, rel=1e-12)  # consistent loads keep the resultant


def test_static_response_is_the_same_solved_on_either_side():
    # Loads side (u = K⁻¹f, then R u) and rows side (Maxwell–Betti: K⁻¹Rᵀ at the load points) are the
    # same numbers to round-off (measured 1.5e-14 here); the function picks the side with fewer right-hand sides.
    from fe_frame.fem.model import StructureModel
    from fe_frame.fem.points import OutputPoint
    from fe_frame.fem.static import static_response

    model = StructureModel.build(structure_by_name("table_4_2_viaduct_3_bay"))
    rows = model.output_matrix((OutputPoint("a", deck_x=15.0), OutputPoint("b", deck_x=47.0)))
    x = np.array([3.0, 15.0, 31.7, 62.2])
    one = np.array([[P, 0.0, 2 * P, P]])  # one case, two rows: solved on the loads side
    many = np.vstack([one] * 3 + [np.eye(4) * P])  # seven cases: solved on the rows side
    a = static_response(model.system, model.deck, x, one, rows)
    b = static_response(model.system, model.deck, x, many, rows)
    assert a.shape == (1, 2) and b.shape == (7, 2)
    assert np.allclose(b[:3], a, rtol=1e-9, atol=0)
    u = static_deflection(model.system, model.deck, list(zip(x, one[0])))
    assert np.allclose(rows @ u, a[0], rtol=1e-12, atol=0)
    # superposition over the unit-position cases
    assert np.allclose(one[0] @ (b[3:] / P), a[0], rtol=1e-9, atol=0)
