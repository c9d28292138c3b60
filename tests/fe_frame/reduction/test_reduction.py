"""Model reduction (truncated modes, Craig–Bampton) and damping models (thesis eq. 3.48–3.49)."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg as sla

from fe_frame import (
    Modal,
    Rayleigh,
    craig_bampton,
    mesh_structure,
    modal_reduction,
    participation,
    solve_modes,
    structure_by_name,
)
from fe_frame.fem.assembly import assemble
from fe_frame.fem.damping import damping_model, rayleigh_coefficients
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.reduced_model import deck_boundary_dofs, select_modes

N_CHECK = 6  # low modes compared with the full model


@pytest.fixture(scope="module")
def viaduct():
    mesh = mesh_structure(structure_by_name("table_4_2_viaduct_3_bay"))
    system = assemble(mesh)
    modes = solve_modes(system, 12)
    deck = DeckPath.from_mesh(mesh, system.dofs)
    return mesh, system, modes, deck


# Craig–Bampton on the Table 4.3 3-bay frame, boundary = u_y of 7 deck nodes. Largest
# relative error of the first 6 frequencies, measured 1.3e-2, 1.0e-2, 3.7e-4, 4.1e-5 for
# 5, 10, 20, 40 fixed-interface modes; bounds carry a 2–3× margin.
CB_TOLERANCE = {5: 3e-2, 10: 2e-2, 20: 1e-3, 40: 1e-4}


def test_craig_bampton_reproduces_low_frequencies(viaduct):
    mesh, system, modes, deck = viaduct
    boundary = deck_boundary_dofs(deck, 7)
    assert boundary.size == 7
    none = damping_model(None, system.M, modes)
    previous = np.inf
    for n_fixed, tol in CB_TOLERANCE.items():
        red = craig_bampton(system, deck, boundary, n_fixed, none)
        assert red.n == n_fixed + boundary.size and red.kind == "craig-bampton"
        err = red.omega[:N_CHECK] / modes.omega[:N_CHECK] - 1.0
        # Rayleigh–Ritz: reduced frequencies are upper bounds (to eigensolver round-off) ...
        assert err.min() > -1e-9
        assert np.abs(err).max() < tol
        # ... and nested bases (more fixed-interface modes) never do worse.
        assert np.abs(err).max() <= previous * (1 + 1e-9)
        previous = np.abs(err).max()


def test_craig_bampton_sparse_interior_path():
    # 0.25 m elements on 3 bays: > 1500 interior DOFs, so the fixed-interface modes come from ARPACK.
    frame = replace(structure_by_name("table_4_2_viaduct_3_bay"), element_size=0.25)
    mesh = mesh_structure(frame)
    system = assemble(mesh)
    assert system.dofs.n_free > 1500
    modes = solve_modes(system, N_CHECK, method="sparse")
    deck = DeckPath.from_mesh(mesh, system.dofs)
    red = craig_bampton(system, deck, deck_boundary_dofs(deck, 5), 30, damping_model(None, system.M, modes))
    err = red.omega[:N_CHECK] / modes.omega[:N_CHECK] - 1.0
    assert err.min() > -1e-9 and err.max() < 1e-3


def test_craig_bampton_deck_interpolation_matches_full_field(viaduct):
    mesh, system, modes, deck = viaduct
    red = craig_bampton(system, deck, deck_boundary_dofs(deck, 7), 10, damping_model(None, system.M, modes))
    q = np.random.default_rng(0).normal(size=red.n)
    x = np.linspace(0.0, deck.length, 23)
    rows = red.deck_rows(x)
    for k in range(3):
        assert np.allclose(rows[k] @ q, deck.deflection(red.basis @ q, x, derivative=k), rtol=1e-12, atol=1e-14)


def test_modal_reduction_is_exact(viaduct):
    mesh, system, modes, deck = viaduct
    keep = select_modes(modes, count=7)
    red = modal_reduction(system, deck, modes, keep, damping_model(None, system.M, modes))
    assert np.array_equal(red.omega, modes.omega[keep])
    assert np.allclose(red.M, np.eye(7), rtol=0, atol=1e-12)
    # The reduced (K, M) pair has exactly the kept eigenvalues.
    lam = sla.eigh(red.K, red.M, eigvals_only=True)
    assert np.allclose(np.sqrt(lam), modes.omega[keep], rtol=1e-12)
    # ... and the basis projects the full matrices onto the same diagonal.
    phi = red.basis
    assert np.allclose(phi.T @ (system.K @ phi), red.K, rtol=0, atol=1e-9 * red.K.max())
    assert list(red.mode_numbers) == list(range(1, 8))


def test_mode_selection_rules(viaduct):
    mesh, system, modes, deck = viaduct
    f = modes.frequencies_hz
    assert list(select_modes(modes, max_frequency_hz=f[4] + 1e-9)) == [0, 1, 2, 3, 4]
    part = participation(mesh, system, modes)
    by_deck = select_modes(modes, participation=part, min_deck_share=0.5)
    assert 0 not in by_deck and 1 in by_deck  # mode 1 is sway, mode 2 the first deck mode (Table 4.3)
    with pytest.raises(ValueError, match="count"):
        select_modes(modes, count=0)
    with pytest.raises(ValueError, match="exactly one"):
        select_modes(modes, count=2, max_frequency_hz=3.0)


@pytest.mark.parametrize("pair", [(1, 2), (2, 4), (1, 6)])
def test_rayleigh_damping_ratio_exact_at_the_chosen_modes(viaduct, pair):
    mesh, system, modes, deck = viaduct
    zeta = 0.02
    model = damping_model(Rayleigh(zeta, pair), system.M, modes)
    C = model.matrix(system.M, system.K)
    phi = modes.shapes
    ratios = np.einsum("ik,ik->k", phi, C @ phi) / (2.0 * modes.omega)
    i, j = pair
    assert ratios[i - 1] == pytest.approx(zeta, rel=1e-10)
    assert ratios[j - 1] == pytest.approx(zeta, rel=1e-10)
    # Between the two modes ζ dips below the target, beyond them it rises (ζ = α/2ω + βω/2).
    between = ratios[i : j - 1]
    assert np.all(between < zeta) if between.size else True
    assert np.all(ratios[j:] > zeta)
    a, b = rayleigh_coefficients(zeta, modes.omega[i - 1], modes.omega[j - 1])
    assert (model.alpha, model.beta) == (a, b)
    assert np.allclose(model.modal_ratios(modes, system.M), ratios, rtol=1e-10)


def test_modal_damping_gives_zeta_on_the_damped_modes_only(viaduct):
    mesh, system, modes, deck = viaduct
    model = damping_model(Modal(0.02, 5), system.M, modes)
    C = model.matrix(system.M, system.K)
    phi = modes.shapes
    ratios = np.einsum("ik,ik->k", phi, C @ phi) / (2.0 * modes.omega)
    assert np.allclose(ratios[:5], 0.02, rtol=1e-10)
    assert np.allclose(ratios[5:], 0.0, atol=1e-12)
    red = modal_reduction(system, deck, modes, np.arange(8), model)
    assert np.allclose(red.D, np.diag(np.r_[2 * 0.02 * modes.omega[:5], np.zeros(3)]), rtol=1e-10, atol=1e-12)


def test_damping_input_errors_name_the_field():
    with pytest.raises(ValueError, match=r"Rayleigh.zeta.*-0.1"):
        Rayleigh(-0.1)
    with pytest.raises(ValueError, match=r"Rayleigh.modes.*\(2, 2\)"):
        Rayleigh(0.02, (2, 2))
    with pytest.raises(ValueError, match=r"Modal.n_modes.*0"):
        Modal(0.02, 0)
