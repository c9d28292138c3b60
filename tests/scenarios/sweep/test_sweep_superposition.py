"""Moving-force series by superposition of one single-force run, against explicit runs.

Structure: the Table 2.1 one-bay steel frame (1 m members, 0.25 m elements), 50 N forces,
the thesis's §2.3.1.3 set-up. The frame's deck starts and ends on column tops, so a
force stepping onto the deck loads the frame suddenly: the hardest case for the shift.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import OutputPoint, Scenario, StructureModel, Train, run_reference, structure_by_name, vehicle_by_name
from scenarios.sweep.superposition import single_force_scenario, superpose, time_grid

FRAME = structure_by_name("table_2_1_frame_1_bay")
OUTPUTS = (OutputPoint("p1", point=6), OutputPoint("column", member=0, xi=0.5, direction="horizontal"))


@pytest.fixture(scope="module")
def model() -> StructureModel:
    return StructureModel.build(FRAME, None)


def _series(n: int, spacing: float, speed: float, dt: float, entry: float = 0.0) -> Scenario:
    return Scenario(FRAME, Train.moving_forces([50.0] * n, spacing=spacing), speed=speed, dt=dt,
                    free_vibration=0.05, entry=entry, outputs=OUTPUTS)


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.max(np.abs(a - b), axis=-1) / np.max(np.abs(a), axis=-1)


def test_on_grid_shifts_reproduce_explicit_runs_to_round_off(model: StructureModel) -> None:
    # V = 50 m/s, Lf = 1 m, dt = 2e-4 s: each force follows 100 steps later. Entry half a
    # step before the deck keeps entries off the sample times (an entry exactly on a sample
    # decides on/off the deck by a rounding of x = 0, a whole step of load).
    dt, V = 2e-4, 50.0
    series = [_series(n, 1.0, V, dt, entry=-0.5 * V * dt) for n in (10, 3)]
    single = run_reference(single_force_scenario(series, 1.0), model=model)
    for s in series:
        explicit = run_reference(s, model=model)
        sup = superpose(single, s, 1.0)
        assert sup.t.shape == explicit.t.shape
        np.testing.assert_array_equal(sup.t, explicit.t)
        for q in ("displacement", "velocity", "acceleration"):
            # Same arithmetic up to summation order: round-off only.
            assert np.all(_rel(getattr(explicit, q), getattr(sup, q)) < 1e-10), q
        np.testing.assert_allclose(sup.wheel_x, explicit.wheel_x, rtol=0, atol=1e-12)
        np.testing.assert_allclose(sup.contact_force, explicit.contact_force, rtol=1e-12)
        assert sup.wheel_names == explicit.wheel_names
        assert sup.t_leave == explicit.t_leave


@pytest.mark.parametrize(("speed", "spacing"), [(60.0, 1.0), (43.0, 0.72)])
def test_off_grid_shifts_match_explicit_runs_within_the_integration_error(
    model: StructureModel, speed: float, spacing: float
) -> None:
    # The thesis's (Lf, Vcr) = (1, 59) and (0.72, 43) resonances; shifts are fractions of dt,
    # so u₁ is interpolated (Hermite with u and u̇). Tolerances: displacement peaks 1e-3
    # (measured ≤ 4e-4, while the explicit run's own peaks move by 1e-3 .. 5e-3 when dt is
    # halved), velocity peaks 2.5e-2 (measured ≤ 1.7e-2; the explicit run's move by up to
    # 4e-2 on halving dt): the shortcut is as good as the run it replaces. Accelerations
    # (the sudden entry on a column top excites modes near the Nyquist frequency) change
    # by ~50 % on halving dt and are not compared.
    dt = 2e-4
    series = [_series(n, spacing, speed, dt) for n in (10, 3)]
    single = run_reference(single_force_scenario(series, 1.0), model=model)
    for s in series:
        explicit = run_reference(s, model=model)
        sup = superpose(single, s, 1.0)
        peaks_x, peaks_s = explicit.peaks(), sup.peaks()
        for name in ("p1", "column"):
            d = peaks_x[f"{name}.displacement"]
            assert abs(peaks_s[f"{name}.displacement"] - d) / d < 1e-3
            v = peaks_x[f"{name}.velocity"]
            assert abs(peaks_s[f"{name}.velocity"] - v) / v < 2.5e-2
        assert np.all(_rel(explicit.displacement, sup.displacement) < 2e-3)


def test_single_force_run_covers_the_longest_series() -> None:
    series = [_series(n, 0.5, 40.0, 2e-4) for n in (2, 10)]
    single = single_force_scenario(series, 1.0)
    assert len(single.train.vehicles) == 1
    assert time_grid(single, 1.0)[-1] == pytest.approx(time_grid(series[1], 1.0)[-1], abs=1e-12)


def test_superposition_refuses_vehicles_and_other_differences() -> None:
    forces = _series(3, 1.0, 40.0, 2e-4)
    with pytest.raises(ValueError, match="moving forces only"):
        single_force_scenario([replace(forces, train=Train.of(vehicle_by_name("neves_sprung_mass"), 2))], 1.0)
    with pytest.raises(ValueError, match="more than its train"):
        single_force_scenario([forces, replace(forces, speed=41.0)], 1.0)
