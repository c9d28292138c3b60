"""The lumped-mass option: frequencies converge to the same limit as the consistent mass.

A lumped mass (m·L/2 per node, no rotary inertia) is not variationally consistent: its
frequencies converge from below, at order 2 in h in general (measured 2.0 for the
cantilever; the simply supported beam's symmetric mode happens to show 4), while the
consistent mass converges at order 4 from above. Both must approach the Euler–Bernoulli
value; the massless rotations are condensed out by the eigensolver.
"""

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import Cantilever, Section, SimplySupportedBeam, mesh_structure, solve_modes, structure_by_name
from fe_frame.fem.assembly import assemble

SEC = Section.rectangular(E=210e9, rho=7800.0, b=0.05, h=0.01)
L = 2.0
C = np.sqrt(SEC.E * SEC.I / SEC.mass_per_length)
EXACT_SS_1 = (np.pi / L) ** 2 * C  # first bending mode of a simply supported beam [rad/s]
EXACT_CANTILEVER_1 = 1.875104068711961**2 * C / L**2


@pytest.mark.parametrize(
    ("make", "exact", "order_range"),
    [
        (lambda n: SimplySupportedBeam(L, SEC, L / n), EXACT_SS_1, (3.5, 4.5)),
        (lambda n: Cantilever(L, SEC, L / n), EXACT_CANTILEVER_1, (1.7, 2.3)),
    ],
)
def test_lumped_and_consistent_converge_to_the_same_frequency(make, exact, order_range):
    counts = np.array([4, 8, 16, 32])
    lumped = np.array([solve_modes(assemble(mesh_structure(make(n)), mass="lumped"), 1).omega[0] for n in counts])
    consistent = np.array([solve_modes(assemble(mesh_structure(make(n))), 1).omega[0] for n in counts])
    err_l = np.abs(lumped / exact - 1)
    err_c = np.abs(consistent / exact - 1)
    assert np.all(lumped < exact) and np.all(consistent > exact)  # bounds from both sides
    assert np.all(np.diff(err_l) < 0) and np.all(np.diff(err_c) < 0)
    order = np.polyfit(np.log(L / counts), np.log(err_l), 1)[0]
    assert order_range[0] <= order <= order_range[1]
    # 32 elements: lumped within 0.1 % (cantilever measured 0.045 %), consistent far closer.
    assert err_l[-1] < 1e-3 and err_c[-1] < 1e-7
    assert abs(lumped[-1] / consistent[-1] - 1) < 1e-3


def test_lumped_mass_on_a_frame_dense_and_sparse_agree():
    frame = replace(structure_by_name("table_4_2_viaduct_3_bay"), element_size=1.0)
    system = assemble(mesh_structure(frame), mass="lumped")
    dense = solve_modes(system, 6, method="dense")
    sparse = solve_modes(system, 6, method="sparse")
    assert np.allclose(dense.omega, sparse.omega, rtol=1e-9)
    # Mass-normalised on the lumped M, and the rotations are filled in (not left at zero).
    assert np.allclose(dense.shapes.T @ (system.M @ dense.shapes), np.eye(6), atol=1e-9)
    rot = system.dofs.free % 3 == 2
    assert np.abs(dense.shapes[rot]).max() > 0
    # With 1 m elements the lumped frame is within 0.1 % of the consistent one (Table 4.3 modes).
    consistent = solve_modes(assemble(mesh_structure(frame)), 6)
    assert np.abs(dense.omega / consistent.omega - 1).max() < 1e-3


def test_lumped_mass_mode_count_is_limited_to_massive_dofs():
    system = assemble(mesh_structure(SimplySupportedBeam(L, SEC, L / 4)), mass="lumped")
    n_mass = int(np.count_nonzero(system.dofs.free % 3 != 2))
    solve_modes(system, n_mass)
    with pytest.raises(ValueError, match=r"n_modes.*carry mass.*got 13"):
        solve_modes(system, 13)
