"""Moving-force sweep cases on the fast path (back end "modal") against explicit reference runs.

Structure: the Table 2.1 one-bay steel frame (1 m members, 0.25 m elements), 50 N forces,
the thesis's §2.3.1.3 set-up (its resonances (Lf, Vcr) = (1, 59) and (0.72, 43)). The
deck starts and ends on column tops, so a force stepping onto the deck loads the frame
suddenly: the hardest case for a time integrator.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import OutputPoint, Scenario, StructureModel, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.solver.moving_load_run import run_moving_load
from scenarios.backends import simulate

FRAME = structure_by_name("table_2_1_frame_1_bay")
OUTPUTS = (OutputPoint("p1", point=6), OutputPoint("column", member=0, xi=0.5, direction="horizontal"))


@pytest.fixture(scope="module")
def model(structure_model) -> StructureModel:  # noqa: ANN001
    return structure_model(FRAME, None)


def _series(n: int, spacing: float, speed: float, dt: float) -> Scenario:
    return Scenario(FRAME, Train.moving_forces([50.0] * n, spacing=spacing), speed=speed, dt=dt,
                    free_vibration=0.05, outputs=OUTPUTS)


@pytest.mark.parametrize(("speed", "spacing"), [(60.0, 1.0), (43.0, 0.72)])
def test_fast_path_matches_the_full_model_within_newmarks_error(model: StructureModel, speed: float,
                                                                spacing: float) -> None:
    # The reference integrates the full FE model with Newmark; its displacement history moves
    # towards the fast path's as Δt shrinks (measured at 60 m/s: 2.3 %, 0.77 %, 0.25 % of the
    # peak at Δt = 2e-4, 1e-4, 5e-5 s), so the fast path is the converged answer of the
    # model. Peaks at Δt = 2e-4 s: displacement within 0.5 % (measured ≤ 0.35 %), velocity
    # within 2.5 % (≤ 1.9 %). Accelerations (the sudden entry on a column top excites
    # modes near the Nyquist frequency of the reference run) are not compared.
    sc = _series(10, spacing, speed, 2e-4)
    fast = run_moving_load(sc, model=model)
    ref = run_reference(sc, model=model)
    np.testing.assert_array_equal(fast.t, ref.t)
    pf, pr = fast.peaks(), ref.peaks()
    for name in ("p1", "column"):
        d = pr[f"{name}.displacement"]
        assert abs(pf[f"{name}.displacement"] - d) / d < 5e-3
        v = pr[f"{name}.velocity"]
        assert abs(pf[f"{name}.velocity"] - v) / v < 2.5e-2
    # Histories: the difference shrinks by 2–3 when Δt is halved (the reference converging).
    finer = run_reference(replace(sc, dt=1e-4), model=model)
    n = min(fast.t.size, finer.t[::2].size)
    coarse_err = np.abs(fast.displacement - ref.displacement)[:, :n].max(axis=1)
    fine_err = np.abs(fast.displacement[:, :n] - finer.displacement[:, ::2][:, :n]).max(axis=1)
    assert np.all(fine_err < 0.6 * coarse_err), (coarse_err, fine_err)


def test_modal_back_end_refuses_vehicles_with_mass(model: StructureModel) -> None:
    sc = replace(_series(3, 1.0, 40.0, 2e-4), train=Train.of(vehicle_by_name("neves_sprung_mass"), 2))
    with pytest.raises(ValueError, match="moving forces only.*--backend reference"):
        simulate(sc, "modal", model=model)
