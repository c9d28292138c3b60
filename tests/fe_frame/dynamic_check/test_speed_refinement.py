"""The EN check's speed grid refined around each train's resonance peaks.

Against a closed form first: the steady-state amplification of a damped oscillator over speed,
a resonance peak as sharp as a train's on a bridge with little damping, where a 5 km/h grid
misses the peak by percents. Then on a simply supported beam under HSLM-A1 (f1 = 4 Hz, the
resonance V = f1·D = 259 km/h): the refined peak against a run on a dense grid.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import HSLM_A, CheckSettings, Section, SimplySupportedBeam, run_check
from fe_frame.dynamic_check.speed_refinement import peak_bound, peak_indices, refine

V0, ZETA = 187.3, 0.01  # resonance speed [km/h] and damping ratio of the closed form


def amplification(v: np.ndarray) -> np.ndarray:
    r = np.asarray(v, dtype=float) / V0
    return 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * ZETA * r) ** 2)


def test_refinement_finds_a_sharp_resonance_peak_the_grid_misses() -> None:
    grid = np.arange(140.0, 240.0 + 1e-9, 5.0)
    calls: list[np.ndarray] = []

    def peaks_at(v: np.ndarray) -> tuple[np.ndarray, ...]:
        calls.append(v)
        return (amplification(v), 2 * v)

    true_max = 1.0 / (2 * ZETA * np.sqrt(1 - ZETA**2))  # at r = sqrt(1 - 2ζ²)
    on_grid = amplification(grid).max()
    assert on_grid < 0.9 * true_max  # 5 km/h steps miss this peak by more than 10 %
    ref = refine(grid, amplification(grid), peaks_at, step_kmh=5.0, rel_tol=1e-3)
    found = max(on_grid, ref.rows[0].max())
    assert found == pytest.approx(true_max, rel=2e-3)  # the tolerance asked, and the bound's honesty
    assert 0 <= ref.remaining < 1e-3
    np.testing.assert_array_equal(ref.rows[1], 2 * ref.speeds_kmh)  # every array of peaks_at is kept
    assert np.all((ref.speeds_kmh > grid[0]) & (ref.speeds_kmh < grid[-1]))
    assert ref.speeds_kmh.size == sum(c.size for c in calls) <= 30


def test_peak_bound_bounds_a_concave_curve_and_peaks_are_found() -> None:
    x = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    y = 10.0 - (x - 2.3) ** 2  # concave, maximum 10 at 2.3 between the samples
    bound = peak_bound(x, y)
    assert (1 + bound) * y.max() >= 10.0 - 1e-12 and bound < 0.15
    assert np.isnan(peak_bound(x[:3], y[:3]))  # the largest sample at an end: no bound
    assert peak_indices(np.array([1.0, 3.0, 1.0, 2.5, 1.0, 0.5])).tolist() == [1, 3]


L_SPAN, M_BEAM, F1 = 20.0, 12e3, 4.0
EI = M_BEAM * (2 * L_SPAN**2 * F1 / np.pi) ** 2
BEAM = SimplySupportedBeam(L_SPAN, Section(E=35e9, A=6.0, I=EI / 35e9, mass_per_length=M_BEAM), 0.5)


def test_check_refines_around_the_resonance_and_keeps_the_grid() -> None:
    trains = {"HSLM-A1": HSLM_A["HSLM-A1"].train()}
    settings = CheckSettings(280.0 / 1.2, "prestressed-concrete", "ballasted", start_kmh=235.0, step_kmh=10.0)
    coarse = run_check(BEAM, trains, replace(settings, refine_tolerance=None))
    fine = run_check(BEAM, trains, settings)
    # The grid's numbers do not move; the refined speeds come on top.
    np.testing.assert_array_equal(fine.peak_acceleration, coarse.peak_acceleration)
    assert fine.dt_moving_forces == coarse.dt_moving_forces and not coarse.curves
    c = fine.curve(0)
    assert np.all(np.diff(c.speeds_kmh) > 0) and c.refined.sum() == fine.metadata["n_refined_runs"] > 0
    # Against a dense grid (0.25 km/h) around the resonance with the same time step: the refined peak is
    # within 0.2 % of the dense grid's, the 10 km/h grid's is not.
    dense_settings = replace(settings, start_kmh=250.0, step_kmh=0.25, refine_tolerance=None)
    dense = run_check(BEAM, trains, replace(dense_settings, line_speed_kmh=270.0 / 1.2))
    assert dense.dt_moving_forces <= fine.dt_moving_forces
    a_dense = dense.peak_acceleration.max()
    a_fine, i, v, _ = fine.max_acceleration()
    assert a_fine == pytest.approx(a_dense, rel=2e-3)
    assert coarse.peak_acceleration.max() < (1 - 5e-3) * a_dense
    assert abs(v - dense.speeds_kmh[np.argmax(dense.peak_acceleration[0])]) <= 0.5
    d = fine.to_dict()
    assert d["max_peak_acceleration_m_s2"] == a_fine and d["refined_speeds"]["HSLM-A1"]["speeds_kmh"]
