"""The wheel-unloading study (scenarios.wheel_unloading_study.study): its trains, the quick map, the full maps
(slow)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.wheel_unloading_study import study


def test_hslm_like_train_repeats_the_hslm_a1_axle_pattern() -> None:
    """Nine coaches: axle pairs 2 m apart every 18 m at 170 kN (EN 1991-2 Table 6.3, HSLM-A1)."""
    tm = train_matrices(Train.of(study.hslm_like_coach(), 9))
    s = np.sort(tm.wheel_s)
    assert np.allclose(np.diff(s)[0::2], 2.0) and np.allclose(np.diff(s)[1::2], 16.0)
    assert np.allclose(tm.static_loads, 170e3, rtol=1e-12)
    assert train_matrices(Train.of(study.hslm_like_coach(), 1)).static_loads.sum() == pytest.approx(
        4 * 170e3, rel=1e-12)
    assert study.hslm_like_coach().mv * GRAVITY < 4 * 170e3


def test_quick_map(tmp_path) -> None:  # noqa: ANN001
    """One coach on the 3-bay viaduct at 50/100 m/s on 0.5/6 mm irregularities (λ = 5 m).

    Physics checked: on the mild cell (50 m/s, 0.5 mm) no wheel leaves the rail and the Hertz
    unloading stays within 0.03 of the constraint's (measured 0.071 vs 0.059: the difference is
    the deck-end transition, which the constraint model re-seats over); on the severe cell
    (100 m/s, 6 mm: rail acceleration a·(2πV/λ)² ≈ 9.7 g) the constraint force turns negative
    and the Hertz wheels fly, so their unloading is exactly 1 while the constraint's exceeds it;
    the figure and the JSON are written.
    """
    res = study.run(tmp_path, quick=True)["viaduct"]
    hu, cu = np.array(res["hertz_unloading"]), np.array(res["constraint_unloading"])
    flies, loses = np.array(res["hertz_flies"]), np.array(res["constraint_loses_contact"])
    assert not flies[0, 0] and not loses[0, 0] and abs(hu[0, 0] - cu[0, 0]) < 0.03
    assert flies[1, 1] and loses[1, 1] and hu[1, 1] == pytest.approx(1.0) and cu[1, 1] > 1.0
    assert res["refined"][1][1] and np.isfinite(res["hertz_landing_N"][1][1])
    assert (tmp_path / "wheel_unloading_viaduct.png").stat().st_size > 10_000
    assert (tmp_path / "wheel_unloading.json").exists()
    assert "viaduct: Hertz: a wheel flies in 1 of 4 cells" in study.describe({"viaduct": res})


@pytest.mark.slow
def test_full_maps(tmp_path) -> None:  # noqa: ANN001
    """The full maps of both cases: flags consistent with ΔQ/Q₀, the constraint's ΔQ/Q₀ convex in the amplitude.

    The constraint model is linear: Q(t) = Q_deck(t) + a·Q_irr(t), so max_t ΔQ/Q₀ is a maximum of
    functions affine in a, hence convex in a at every speed (second divided differences ≥ 0). The
    Exudyn train's rigid bodies pitch with their exact kinematics, so Q is affine in a only to second
    order in the pitch angles (milliradians): the second differences may fall below 0 by a few parts in
    a million of the largest slope (measured 3.1e-6 on the HSLM-like train at 50 m/s); 2e-5 allows it.
    """
    results = study.run(tmp_path)
    for case, res in results.items():
        hu = np.array(res["hertz_unloading"])
        flies = np.array(res["hertz_flies"])
        assert np.all(hu[flies] == pytest.approx(1.0)), case
        assert np.all(hu[~flies] < 1.0), case
        cu, a = np.array(res["constraint_unloading"]), np.array(res["amplitudes_m"])
        slope = np.diff(cu, axis=1) / np.diff(a)
        assert np.all(np.diff(slope, axis=1) > -2e-5 * np.max(np.abs(slope))), case
        assert np.array_equal(np.array(res["constraint_loses_contact"]), cu > 1.0), case
        assert (tmp_path / f"wheel_unloading_{case}.png").exists()
