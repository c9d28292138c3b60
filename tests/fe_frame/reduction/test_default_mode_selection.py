"""The Exudyn runner picks its modes by the automatic rule when no mode count is given."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import OutputPoint, Rayleigh, Scenario, Train, run_reference, structure_by_name, vehicle_by_name

backend = pytest.importorskip("exudyn_models.backend")


def test_runner_uses_the_selection_rule_and_reports_it() -> None:
    beam = structure_by_name("yang_beam")
    sc = Scenario(beam, Train.of(vehicle_by_name("yang1999_car"), 2), speed=140 / 3.6, dt=5e-4,
                  damping=Rayleigh(0.025), outputs=(OutputPoint("mid", deck_x=15.0),), free_vibration=0.2,
                  name="auto-modes")
    assert sc.n_modes is None
    ex = backend.run_exudyn(sc)
    sel = ex.metadata.mode_selection
    assert sel.rule and not sel.limited_by_time_step
    assert sel.estimated_error < 0.005
    full = run_reference(sc)
    # Deflection and car-body acceleration within the rule's 0.5 % target of the full FE model
    # (the integrators differ by < 0.05 % at this step, so the rest is truncation).
    for name, q in (("mid", "displacement"),):
        ref = np.abs(full.point(name, q)).max()
        assert np.abs(ex.point(name, q)).max() == pytest.approx(ref, rel=5e-3)
    a_ref = np.abs(full.vehicle("car1.body.y", "acceleration")).max()
    assert np.abs(ex.vehicle("car1.body.y", "acceleration")).max() == pytest.approx(a_ref, rel=5e-3)
