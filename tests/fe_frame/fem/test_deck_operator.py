"""The deck operator (fe_frame.fem.deck): rows, their transpose, on/off the deck, rail pieces.

Independent facts: the Hermite cubics reproduce any cubic exactly, so rows evaluating the
nodal values of a cubic give the cubic and its derivatives to round-off; slopes and curvatures
match central differences of the rows (O(h²)); virtual work fixes the consistent loads
(fᵀu = −P·w(x) for every u); the simply supported beam's closed forms and Maxwell–Betti
reciprocity check Gᵀ through K⁻¹.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fe_frame import Section, SimplySupportedBeam, mesh_structure, structure_by_name
from fe_frame.fem.assembly import assemble
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.elements import hermite

SEC = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=2303.0)
L = 25.0


def _model(structure):  # noqa: ANN001, ANN202
    mesh = mesh_structure(structure)
    system = assemble(mesh)
    return system, DeckPath.from_mesh(mesh, system.dofs)


@pytest.fixture(scope="module")
def frame():  # noqa: ANN201
    return _model(structure_by_name("table_4_2_viaduct_3_bay"))


@pytest.fixture(scope="module")
def beam():  # noqa: ANN201
    return _model(SimplySupportedBeam(L, SEC, 2.5))


def _nodal(deck: DeckPath, w, dw) -> np.ndarray:  # noqa: ANN001
    """Free-DOF vector holding u_y = w(x), θ = w'(x) at every deck node (0 elsewhere)."""
    u = np.zeros(deck.n_free)
    x = deck.x_start
    for k in range(deck.elements.size):
        vals = (w(x[k]), dw(x[k]), w(x[k + 1]), dw(x[k + 1]))
        for d, v in zip(deck.dofs[k], vals):
            if d >= 0:
                u[d] = v
    return u


def test_rows_reproduce_a_cubic_exactly(beam) -> None:  # noqa: ANN001
    _, deck = beam
    # A cubic through the supports (u_y = 0 there, so fixed DOFs lose nothing).
    c = 7.3
    w = lambda x: x * (L - x) * (x - c)  # noqa: E731
    dw = lambda x: -3 * x**2 + 2 * (L + c) * x - L * c  # noqa: E731
    ddw = lambda x: -6 * x + 2 * (L + c)  # noqa: E731
    u = _nodal(deck, w, dw)
    x = np.random.default_rng(3).uniform(0.0, L, 400)
    pts = deck.points(x)
    for d, exact in enumerate((w, dw, ddw)):
        scale = np.max(np.abs(exact(np.linspace(0, L, 101))))
        # Round-off of the cubics (measured ≤ 7e-15 of each scale).
        assert np.max(np.abs(pts.evaluate(u, d) - exact(x))) < 1e-13 * scale
        # the sparse matrix gives the same numbers
        assert np.allclose(deck.probes(x, d) @ u, pts.evaluate(u, d), rtol=0, atol=1e-14 * scale)


def test_slope_and_curvature_are_derivatives_of_the_rows(frame) -> None:  # noqa: ANN001
    _, deck = frame
    u = np.random.default_rng(5).normal(size=deck.n_free)
    # Points inside elements (a central difference must not straddle a node, where w'' jumps).
    k = np.arange(deck.elements.size)
    x = deck.x_start[k] + np.random.default_rng(6).uniform(0.2, 0.8, k.size) * np.diff(deck.x_start)
    h = 1e-4
    for d in (1, 2):
        fd = (deck.deflection(u, x + h, d - 1) - deck.deflection(u, x - h, d - 1)) / (2 * h)
        exact = deck.deflection(u, x, d)
        # O(h²) with the next derivative of a cubic (bounded): measured ~1e-9 of the scale.
        assert np.max(np.abs(fd - exact)) < 1e-6 * np.max(np.abs(exact))
    # And the third derivative of the shape functions (constant per element).
    xi, le = 0.37, 1.3
    fd3 = (hermite(xi + h / le, le)[2] - hermite(xi - h / le, le)[2]) / (2 * h)
    assert np.allclose(fd3, hermite(xi, le, 3)[3], rtol=1e-8, atol=0)


def test_consistent_loads_are_the_virtual_work_of_the_rows(frame) -> None:  # noqa: ANN001
    _, deck = frame
    rng = np.random.default_rng(8)
    x = rng.uniform(0.0, deck.length, 12)
    P = rng.uniform(1e4, 1e5, 12)
    f = deck.point_loads(x, P)
    for _ in range(3):
        u = rng.normal(size=deck.n_free)
        # f·u = −Σ P_a w(x_a): the work of the downward loads on any displacement
        assert f @ u == pytest.approx(-np.sum(P * deck.deflection(u, x)), rel=1e-12)
    assert np.allclose(f, -(deck.probes(x).T @ P), rtol=0, atol=1e-12 * np.abs(f).max())


def test_point_load_at_midspan_deflects_by_PL3_over_48EI(beam) -> None:  # noqa: ANN001
    system, deck = beam
    P = 60822.0
    for x in (L / 2, 6.1):  # on a node and inside an element (nodal values stay exact)
        u = spla.spsolve(system.K, deck.point_loads(x, P))
        if x == L / 2:
            assert deck.deflection(u, L / 2)[0] == pytest.approx(-P * L**3 / (48 * SEC.E * SEC.I), rel=1e-9)
        else:
            xn = 12.5  # node beyond the load: P a (L − xn)(L² − a² − (L − xn)²)/(6 EI L)
            exact = P * x * (L - xn) * (L**2 - x**2 - (L - xn) ** 2) / (6 * SEC.E * SEC.I * L)
            assert deck.deflection(u, xn)[0] == pytest.approx(-exact, rel=1e-9)


def test_reciprocity_between_any_two_deck_points(frame) -> None:  # noqa: ANN001
    system, deck = frame
    x = np.array([3.3, 47.9, 71.05, 88.8])
    G = deck.probes(x)
    F = spla.spsolve(system.K.tocsc(), np.asarray(G.T.todense()))  # K⁻¹Gᵀ: unit loads at each x
    W = np.asarray(G @ F)  # W[i, j] = deflection at x_i under a unit load at x_j
    assert np.allclose(W, W.T, rtol=1e-10, atol=0)


def test_on_and_off_the_deck_and_rail_pieces(frame) -> None:  # noqa: ANN001
    _, deck = frame
    n, Ld = deck.elements.size, deck.length
    tiny = 1e-12 * Ld  # inside the round-off tolerance (1e-9 of the length)
    x = np.array([-1e-3, -tiny, 0.0, deck.x_start[3], Ld - tiny, Ld, Ld + tiny, Ld + 1e-3])
    pts = deck.points(x)
    np.testing.assert_array_equal(pts.on, [False, True, True, True, True, True, True, False])
    np.testing.assert_array_equal(deck.branch(x), [-1, 0, 0, 3, n - 1, n - 1, n - 1, n])
    np.testing.assert_array_equal(pts.element[pts.on], [0, 0, 3, n - 1, n - 1, n - 1])  # a node: the right element
    assert pts.xi[1] == 0.0 and pts.xi[6] == 1.0  # clipped inside the tolerance
    assert np.all(pts.weights[:, ~pts.on] == 0.0)  # the rigid approach track
    # A given element's cubic continues beyond the deck (re-seating, rail transitions).
    cont = deck.points(x[[0, -1]], element=np.array([0, n - 1]))
    assert np.any(cont.weights != 0.0) and cont.xi[0] < 0.0 < cont.xi[1] - 1.0
    with pytest.raises(ValueError, match="lies outside the deck"):
        deck.point_loads(-1e-3, 1.0)
    with pytest.raises(ValueError, match="one deck element"):
        deck.points(x[:2], element=np.array([0, n]))
