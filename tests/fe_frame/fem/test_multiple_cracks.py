"""Several cracks in one element: their flexibilities add (Qian's element, thesis §3.4, generalised).

Checks against what does not use the element's code:

* statics, exact: a cantilever with two cracks under a tip load is a beam with a rotational
  and a shear compliance at each crack (the Tada/Qian energy-release integrals written out
  here), so the tip deflection is P·[L³/3EI + Σ c_θ,i (L − x_i)² + c_s,i]. The cracked element's
  flexibility is exact for end loads, so one element holding both cracks, and a mesh with one
  crack per element, must both meet it to round-off;
* dynamics, by mesh convergence: the README's 2-bay frame with cracks at 5.2 m and 5.8 m on
  member 1 (a/h = 0.6), both in one 2.5 m element, against a fine mesh with each crack in its own
  element, within the coarse mesh's own error with one crack per element; the last crack alone
  (what was computed when the second one replaced the first) is further off than that;
* two cracks at one section are refused, naming both.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from fe_frame import Cantilever, Crack, PlaneFrame, Section, mesh_structure
from fe_frame.fem.assembly import assemble, element_matrices
from fe_frame.fem.cracked import F1, F2
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.modal import solve_modes
from fe_frame.fem.static import static_deflection

SEC = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=2303.0, b=4.35, h=2.0)
L = 10.0
P = 6.0e4  # N
CRACKS = (Crack(member=0, position=3.0, depth_ratio=0.5), Crack(member=0, position=7.0, depth_ratio=0.3))


def _spring_compliances(depth_ratio: float) -> tuple[float, float]:
    """(c_θ [1/(N·m)], c_s [m/N]) of an edge crack: 72π/(E'bh²)∫σF1² dσ and 2π/(E'b)∫σF2² dσ (plane strain)."""
    ep = SEC.E / (1 - SEC.nu**2)
    j1 = quad(lambda s: s * F1(s) ** 2, 0.0, depth_ratio)[0]
    j2 = quad(lambda s: s * F2(s) ** 2, 0.0, depth_ratio)[0]
    return 72 * np.pi * j1 / (ep * SEC.b * SEC.h**2), 2 * np.pi * j2 / (ep * SEC.b)


def _tip_deflection(element_size: float, cracks: tuple[Crack, ...]) -> tuple[float, dict]:
    mesh = mesh_structure(Cantilever(L, SEC, element_size, cracks=cracks))
    system = assemble(mesh)
    deck = DeckPath.from_mesh(mesh, system.dofs)
    u = static_deflection(system, deck, [(L, P)])
    return float(deck.deflection(u, L)[0]), {e: len(c) for e, c in mesh.cracks.items()}


@pytest.mark.parametrize(("element_size", "held"), [(L, {0: 2}), (L / 2, {0: 1, 1: 1}), (L / 4, {1: 1, 2: 1})])
def test_tip_deflection_of_a_cantilever_with_two_cracks_is_exact(element_size: float, held: dict) -> None:
    w, placed = _tip_deflection(element_size, CRACKS)
    assert placed == held
    expected = P * L**3 / (3 * SEC.E * SEC.I)
    for c in CRACKS:
        c_theta, c_s = _spring_compliances(c.depth_ratio)
        expected += P * (c_theta * (L - c.position) ** 2 + c_s)
    # Exact in statics (the element flexibility is exact for end loads): round-off, 1e-9 relative.
    assert w == pytest.approx(-expected, rel=1e-9)
    one, _ = _tip_deflection(element_size, CRACKS[1:])
    assert abs(w - one) > 0.01 * abs(w)  # the first crack counts: dropping it changes the tip by > 1 %


def test_the_order_of_the_cracks_in_an_element_does_not_matter() -> None:
    a = mesh_structure(Cantilever(L, SEC, L, cracks=CRACKS))
    b = mesh_structure(Cantilever(L, SEC, L, cracks=CRACKS[::-1]))
    np.testing.assert_allclose(element_matrices(a, 0)[0], element_matrices(b, 0)[0], rtol=1e-12, atol=0)


DECK = Section(E=3.0e10, A=7.0, I=3.5, mass_per_length=1.8e4, b=4.0, h=1.75)
PIER = Section(E=3.0e10, A=6.0, I=4.5, mass_per_length=1.5e4)
TWO = (Crack(member=1, position=5.2, depth_ratio=0.6), Crack(member=1, position=5.8, depth_ratio=0.6))


def _frequencies(element_size: float, cracks: tuple[Crack, ...], n: int = 4) -> tuple[np.ndarray, dict]:
    frame = PlaneFrame(bay_lengths=(25.0, 25.0), storey_heights=(10.0,), beam_section=DECK, column_section=PIER,
                       element_size=element_size, cracks=cracks)
    mesh = mesh_structure(frame)
    return solve_modes(assemble(mesh), n).frequencies_hz, {e: len(c) for e, c in mesh.cracks.items()}


def test_two_cracks_in_one_element_match_a_fine_mesh_with_one_crack_per_element() -> None:
    coarse, held = _frequencies(2.5, TWO)
    fine, held_fine = _frequencies(0.15625, TWO)
    assert held == {6: 2} and sorted(held_fine.values()) == [1, 1]
    # The coarse mesh's own discretisation error with one crack per element (the single-crack element the
    # thesis tables check): the largest over these modes, 0.6 % (mode 4).
    one_coarse, _ = _frequencies(2.5, TWO[1:])
    one_fine, _ = _frequencies(0.15625, TWO[1:])
    tol = float(np.max(np.abs(one_coarse / one_fine - 1.0)))
    assert 1e-3 < tol < 1e-2
    assert np.max(np.abs(coarse / fine - 1.0)) < tol
    # The last crack alone (the second one dropped) is off by more than the mesh error: 1.4 % in f1.
    assert abs(one_coarse[0] / fine[0] - 1.0) > 2 * tol


def test_two_cracks_at_one_section_are_refused_naming_both() -> None:
    twice = (Crack(member=1, position=5.2, depth_ratio=0.3), Crack(member=1, position=5.2, depth_ratio=0.4))
    with pytest.raises(ValueError, match=r"cracks\[0\] and cracks\[1\] both lie at position = 5.2 m on member 1"):
        _frequencies(2.5, twice)
