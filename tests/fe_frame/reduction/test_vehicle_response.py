"""The train on a prescribed rail (fe_frame.reduction.vehicle_response) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import SprungMass, Train, vehicle_by_name
from fe_frame.reduction.vehicle_response import vehicle_response
from fe_frame.vehicles.train import GRAVITY, train_matrices


def test_sprung_mass_on_a_sinusoidal_rail_has_the_base_excitation_transmissibility() -> None:
    # Body M on spring k and damper c over a wheel m_w following y = a sin ωt: in the steady state
    # |z/a| = sqrt(k² + (cω)²) / sqrt((k − Mω²)² + (cω)²) (any vibrations text, base excitation), and the
    # rail force is W + m_w ÿ + M z̈ (the body's and the wheel's inertia on top of their weight).
    M, k, c, mw = 5000.0, 2.0e6, 2.0e4, 800.0
    tm = train_matrices(Train.of(SprungMass(M, k, mw=mw, cv=c), 1))
    a, f = 1e-3, 4.0  # m, Hz (the body's own frequency is sqrt(k/M)/2π = 3.2 Hz)
    w = 2 * np.pi * f
    dt = 1e-3
    t = np.arange(0.0, 20.0, dt)
    y = a * np.sin(w * t)[None]
    r = vehicle_response(tm, y, a * w * np.cos(w * t)[None], -a * w**2 * np.sin(w * t)[None], dt)
    steady = t > 15.0  # ζ = c / (2 sqrt(kM)) = 0.1: transients decay as exp(−ζω_n t), 1e-8 by 15 s
    z = r.z[0, steady]
    expected = np.sqrt(k**2 + (c * w) ** 2) / np.sqrt((k - M * w**2) ** 2 + (c * w) ** 2)
    # Inputs linear between samples (the exact first-order hold): sampling at 250 per period leaves
    # (ωdt)²/24 ≈ 7e-5 of the amplitude.
    assert np.max(np.abs(z)) / a == pytest.approx(expected, rel=2e-4)
    W = (M + mw) * GRAVITY
    assert r.contact_force[0, steady] == pytest.approx(W + mw * y[0, steady] * -(w**2) + M * r.z_acc[0, steady],
                                                       rel=1e-9, abs=1e-6 * W)


def test_a_coach_standing_still_presses_the_rail_with_its_weight() -> None:
    tm = train_matrices(Train.of(vehicle_by_name("lou2005_coach"), 2))
    n = 50
    still = np.zeros((tm.n_w, n))
    r = vehicle_response(tm, still, still, still, 1e-3)
    assert np.allclose(r.contact_force, tm.static_loads[:, None], rtol=0, atol=1e-9 * tm.static_loads.max())
    assert np.allclose(r.z, 0.0) and np.allclose(r.z_acc, 0.0)
    # A rail 1 mm lower everywhere from the start: the train stands on it in equilibrium, nothing moves.
    low = np.full((tm.n_w, n), -1e-3)
    r = vehicle_response(tm, low, still, still, 1e-3, static=False)
    assert np.allclose(r.contact_force, 0.0, atol=1e-6) and np.allclose(r.z_acc, 0.0, atol=1e-9)


def test_bad_shapes_are_refused() -> None:
    tm = train_matrices(Train.of(vehicle_by_name("lou2005_coach"), 1))
    y = np.zeros((tm.n_w + 1, 10))
    with pytest.raises(ValueError, match="y, yd, ydd must have shape"):
        vehicle_response(tm, y, y, y, 1e-3)
