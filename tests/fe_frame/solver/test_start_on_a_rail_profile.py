"""The initial state on a rough rail, as the README states it, on both back ends (wheels held on the rail).

With a vehicle wheel on the deck at t = 0 every vehicle starts at rest in static equilibrium on the rail under
its wheels: a coach off the deck stands on the rigid track's profile, each bogie at the mean height of its two
wheels, the body at the mean of its bogies (a symmetric coach), its springs carrying the static loads; the
wheels move with the rail, so their contact force is W + c·V·r'(x) + m_w·V²·r''(x). With no wheel on the deck
the bodies start at their level-track equilibrium (0) and the primary springs also carry k·r(x).
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.scenario import Scenario
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.backends import simulate

#: 1 mm over 25 m with a phase: rail height, slope and curvature non-zero under the wheels (car 2: mean 0.53 mm).
RAIL = Sinusoid(1e-3, 25.0, 1.0)
V = 40.0


def _scenario(entry: float) -> Scenario:
    return Scenario(structure_by_name("table_4_2_viaduct_1_bay"), Train.of(vehicle_by_name("lou2005_coach"), 2),
                    speed=V, dt=1e-3, irregularity=RAIL, entry=entry, t_end=0.01, n_modes=8,
                    outputs=(OutputPoint("mid", deck_x=15.0),))


def _off_deck_dynamics(sc: Scenario, wheels: np.ndarray, x: np.ndarray) -> np.ndarray:
    tm = train_matrices(sc.train)
    return tm.static_loads[wheels] + tm.c_w[wheels] * V * RAIL(x, 1) + tm.m_w[wheels] * V**2 * RAIL(x, 2)


@pytest.mark.parametrize("backend", ["reference", "exudyn"])
def test_a_wheel_on_the_deck_starts_every_vehicle_on_the_rail_profile(backend: str) -> None:
    """entry = 0: car 1's first wheel stands on the frame's first joint; car 2 stands on the rigid approach."""
    sc = _scenario(0.0)
    r = simulate(sc, backend)
    tm = train_matrices(sc.train)
    car2 = np.flatnonzero(tm.wheel_car == 1)
    x = r.wheel_x[car2, 0]
    assert np.all(x < 0.0)
    h = RAIL(x)
    assert r.vehicle("car2.bogie1.y")[0] == pytest.approx(h[:2].mean(), abs=1e-12)
    assert r.vehicle("car2.bogie2.y")[0] == pytest.approx(h[2:].mean(), abs=1e-12)
    assert r.vehicle("car2.body.y")[0] == pytest.approx(h.mean(), abs=1e-12)
    assert abs(h.mean()) > 1e-4  # the body is displaced by the rail, not at its level-track 0
    assert np.all(r.vehicle_velocity[:, 0] == pytest.approx(0.0, abs=1e-12))
    np.testing.assert_allclose(r.contact_force[car2, 0], _off_deck_dynamics(sc, car2, x), rtol=1e-9)
    assert np.max(np.abs(r.contact_force[car2, 0] / tm.static_loads[car2] - 1)) > 1e-3  # not W on a rough rail


@pytest.mark.parametrize("backend", ["reference", "exudyn"])
def test_no_wheel_on_the_deck_starts_the_bodies_on_the_level_track(backend: str) -> None:
    """entry = -30 m: the structure undeformed, the bodies at 0, the wheels on the rail:
    F = W + k·r + c·V·r' + m·V²·r''."""
    sc = _scenario(-30.0)
    r = simulate(sc, backend)
    tm = train_matrices(sc.train)
    wheels = np.arange(tm.n_w)
    x = r.wheel_x[:, 0]
    assert np.all(r.vehicle_displacement[:, 0] == 0.0) and np.all(r.displacement[:, 0] == 0.0)
    expected = _off_deck_dynamics(sc, wheels, x) + tm.k_w * RAIL(x)
    np.testing.assert_allclose(r.contact_force[:, 0], expected, rtol=1e-9)
