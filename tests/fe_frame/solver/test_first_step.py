"""A wheel on the deck at t = 0 presses it with its static load, on both back ends.

Started from an unloaded structure at rest, a wheel standing on a frame's first joint (free
vertical DOF: column axial) would be a load step: 0.938 W at t = 0
for the Lou coach on the 1-bay viaduct (0.842 W for the Yang car on the 3-bay viaduct), then
ringing above W. A simply supported beam's first node is fixed, so beams would not show it.
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame.fem.structure_library import structure_by_name
from fe_frame.scenario import Scenario
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.backends import simulate

STRUCTURES = ["table_4_2_viaduct_1_bay", "lou_beam"]
VEHICLES = ["section_5_1_oscillator", "lou2005_coach"]
BACKENDS = ["reference", "exudyn"]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("structure", STRUCTURES)
def test_contact_force_at_t0_is_the_static_load(structure: str, vehicle: str, backend: str) -> None:
    if backend == "exudyn":
        pytest.importorskip("exudyn")
    train = Train.of(vehicle_by_name(vehicle), 1)
    sc = Scenario(structure=structure_by_name(structure), train=train, speed=50.0, dt=0.002, t_end=0.02,
                  n_modes=4, entry=0.0)
    r = simulate(sc, backend)
    W = train_matrices(train).static_loads
    assert r.wheel_x[0, 0] == pytest.approx(0.0, abs=1e-12)  # the first wheel stands on the deck's first point
    # The only departure from W at t = 0 is the wheel riding at V over the static deflection
    # (convective c·V·w' terms): 7e-5 W for the coach on the frame. The load step was 6 %.
    np.testing.assert_allclose(r.contact_force[:, 0], W, rtol=1e-3)
    # And no ringing in the first steps: within 0.2 % of W (it was 0.94 W, 0.975 W, 1.006 W).
    np.testing.assert_allclose(r.contact_force[:, :5], np.repeat(W[:, None], 5, 1), rtol=2e-3)

