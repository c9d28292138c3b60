"""Observed convergence of Hermite-beam frequencies to Euler–Bernoulli closed forms.

Cubic Hermite bending with a consistent mass matrix approximates eigenvalues with error
O(h⁴) (h = element length), so a log–log fit of the relative frequency error over a few
meshes must give a slope ≈ 4; we accept [3.5, 4.5]. Meshes are coarse enough that the
errors (1e-3 … 1e-8) stay far above the eigensolver's round-off (~1e-13).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from fe_frame import Cantilever, Section, SimplySupportedBeam, mesh_structure, participation, solve_modes
from fe_frame.fem.assembly import assemble

# A slender steel strip: axial modes lie far above the bending modes we compare.
SEC = Section.rectangular(E=210e9, rho=7800.0, b=0.05, h=0.01)
L = 2.0
C = np.sqrt(SEC.E * SEC.I / SEC.mass_per_length)  # ω = (β L)² C / L²


def bending_omegas(structure, n: int) -> np.ndarray:
    """The lowest ``n`` circular frequencies of modes dominated by vertical motion [rad/s]."""
    mesh = mesh_structure(structure)
    system = assemble(mesh)
    modes = solve_modes(system, min(n + 4, system.dofs.n_free))
    vertical = participation(mesh, system, modes).vertical > 0.5
    return modes.omega[vertical][:n]


def observed_order(sizes: np.ndarray, errors: np.ndarray) -> float:
    """Slope of log(error) against log(h) by least squares."""
    return float(np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def cantilever_beta_l(k: int) -> float:
    """k-th root (1-based) of cos βL · cosh βL = −1."""
    guess = (k - 0.5) * np.pi
    return brentq(lambda x: np.cos(x) * np.cosh(x) + 1.0, guess - 0.6, guess + 0.6)


@pytest.mark.parametrize("mode", [1, 2, 3])
def test_simply_supported_beam_converges_at_order_4(mode):
    exact = (mode * np.pi / L) ** 2 * C
    counts = np.array([4, 6, 8, 12]) * mode
    errors = np.array([bending_omegas(SimplySupportedBeam(L, SEC, L / n), mode)[-1] / exact - 1 for n in counts])
    assert np.all(errors > 0)  # consistent mass gives upper bounds (Rayleigh–Ritz)
    assert np.all(np.diff(errors) < 0)
    assert 3.5 <= observed_order(L / counts, errors) <= 4.5
    assert errors[-1] < 1e-4


@pytest.mark.parametrize("mode", [1, 2, 3])
def test_cantilever_converges_at_order_4(mode):
    exact = cantilever_beta_l(mode) ** 2 * C / L**2
    counts = np.array([3, 4, 6, 8]) * mode
    errors = np.array([bending_omegas(Cantilever(L, SEC, L / n), mode)[-1] / exact - 1 for n in counts])
    assert np.all(errors > 0)
    assert np.all(np.diff(errors) < 0)
    assert 3.5 <= observed_order(L / counts, errors) <= 4.5
    assert errors[-1] < 1e-4


def test_cantilever_roots():
    # Tabulated βL of a clamped–free beam (e.g. Blevins, Table 8-1).
    assert [round(cantilever_beta_l(k), 4) for k in (1, 2, 3)] == [1.8751, 4.6941, 7.8548]
