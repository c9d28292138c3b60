"""`run_check` on a portal frame, whose deck ends sit on column tops: the step each kind of train
runs at, and the same numbers from the pool's workers as from one process (the static maxima,
the grid and the refinement run on the workers)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import HSLM_A, CheckSettings, Section, run_check
from fe_frame.structure.frames import PlaneFrame

PORTAL = PlaneFrame(bay_lengths=(20.0,), storey_heights=(8.0,),
                    beam_section=Section(E=3.0e10, A=6.0, I=1.2, mass_per_length=1.2e4),
                    column_section=Section(E=3.0e10, A=4.0, I=0.8, mass_per_length=1.0e4), element_size=1.0)
SETTINGS = CheckSettings(250.0 / 1.2, "prestressed-concrete", "ballasted", start_kmh=230.0, step_kmh=10.0)
TRAINS = {name: HSLM_A[name].train() for name in ("HSLM-A1", "HSLM-A4")}


@pytest.fixture(scope="module")
def one_process():  # noqa: ANN201
    return run_check(PORTAL, TRAINS, SETTINGS, workers=1)


def test_moving_forces_take_their_own_step(one_process) -> None:  # noqa: ANN001
    r = one_process
    f_top = r.basis.frequencies_hz[r.basis.n_keep - 1]
    # 18 steps per period of the highest mode kept for the fast path, 40 for vehicle models (Newmark):
    # an axle crosses a 1 m element in 14 ms at 250 km/h, more than either step.
    assert r.dt_moving_forces == pytest.approx(1 / (SETTINGS.moving_force_steps_per_period * f_top), rel=1e-12)
    assert r.dt == pytest.approx(1 / (SETTINGS.steps_per_period * f_top), rel=1e-12)
    assert r.to_dict()["dt_moving_forces_s"] == r.dt_moving_forces


def test_workers_give_the_numbers_of_one_process(one_process) -> None:  # noqa: ANN001
    two = run_check(PORTAL, TRAINS, SETTINGS, workers=2)
    np.testing.assert_allclose(two.static_displacement, one_process.static_displacement, rtol=1e-13)
    for a, b in zip(two.curves, one_process.curves):
        np.testing.assert_array_equal(a.speeds_kmh, b.speeds_kmh)
        np.testing.assert_allclose(a.peak_acceleration, b.peak_acceleration, rtol=1e-12)
        np.testing.assert_allclose(a.peak_displacement, b.peak_displacement, rtol=1e-12)
    assert one_process.metadata["n_refined_runs"] > 0


def test_the_structure_is_solved_once(count_eigen_solves) -> None:  # noqa: ANN001
    # The modes up to the cut-off come from one eigen-solve, shared by the static maxima, the grid, the
    # refinement and (forked with the model) the workers.
    run_check(PORTAL, {"HSLM-A1": HSLM_A["HSLM-A1"].train()}, SETTINGS, workers=1)
    assert count_eigen_solves["n"] == 1
