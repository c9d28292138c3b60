"""The validation scripts on coarse settings: they run, write their plots, and their numbers are physical.

Coarse = 1 m beam elements and steps of 2–4 ms (errors ~0.1 %, far below the checks'
bounds); the scripts' defaults are the converged settings.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fe_frame import OutputPoint, StructureModel
from fe_frame.fem.structure_library import LOU_SECTION, YANG_SECTION, small_frame
from fe_frame.post.passage_measures import static_response
from fe_frame.vehicles.models import GRAVITY
from scenarios.validation import lou2005 as validation_lou2005
from scenarios.validation import neves as validation_neves
from scenarios.validation import table_2_1_frames
from scenarios.validation import yang1999 as validation_yang1999


def _pngs_written(out: dict) -> None:
    assert out["plots"]
    for p in out["plots"]:
        assert Path(p).suffix == ".png" and Path(p).stat().st_size > 10_000


def test_neves_script(tmp_path: Path) -> None:
    out = validation_neves.run(tmp_path, element_size=1.0, dt=4e-3, n_masses=10, check_dt=False, verbose=False)
    _pngs_written(out)
    # Table 3.1's stated values: ω1 = 30.02 rad/s, ωv = 16.66 rad/s, Mv/(mL) = 0.1.
    assert out["omega1_rad_s"] == pytest.approx(30.02, abs=0.005)
    assert out["omega_v_rad_s"] == pytest.approx(16.66, abs=0.005)
    assert out["mass_ratio"] == pytest.approx(0.1, abs=2e-4)
    # Mass ratio 0.1 and an oscillator (2.65 Hz) much faster than the load's crossing (V/2L =
    # 0.56 Hz): the sprung mass follows the deck quasi-statically, its inertia force Mv·z̈
    # is a small fraction of Mv·g, and the midspan deflection is within a few % of the
    # moving force Mv·g (measured +0.5 %; bound 3 %).
    assert abs(out["single_vsi_over_force_weight"] - 1.0) < 0.03
    # Linearity: Table 3.1's F = 60822 N scales the moving-force result by F/(Mv g).
    p = out["peaks_m"]
    assert p["single.force_table.midspan"] / p["single.force_weight.midspan"] == pytest.approx(
        60822.0 / (5750.0 * GRAVITY), rel=1e-9)
    # The body follows the deck's deflection with a small dynamic overshoot (factor 1/(1 − r²)
    # with r = 0.56/2.65 gives 1.05; measured 1.075).
    assert 1.0 < p["single.sprung_mass_y"] / p["single.vsi.midspan"] < 1.2
    # The rail excites the oscillators at resonance: V/λ·2π equals ωv to 0.03 %.
    assert out["excitation_rad_s"] == pytest.approx(out["omega_v_rad_s"], rel=1e-3)
    # On the beam the first mass's bounce grows like the resonant envelope a0·ωv·t/2 (7.86 mm
    # at the end of the crossing) plus at most the beam's own deflection under it.
    env = out["multi_rigid_rail_envelope_m"]
    assert 0.8 * env < out["multi_first_y_peak_on_beam_m"] < env + 1.2 * p["multi.midspan"]
    assert out["multi_loss_of_contact"] == []


def test_yang1999_script(tmp_path: Path) -> None:
    out = validation_yang1999.run(tmp_path, element_size=1.0, dt=4e-3, check_dt=False, verbose=False)
    _pngs_written(out)
    # f1 of the SS beam: (π/L)²√(EI/m)/2π; 1 m Hermite elements are exact to 1e-8.
    EI, m = YANG_SECTION.E * YANG_SECTION.I, YANG_SECTION.mass_per_length
    assert out["f1_hz"] == pytest.approx((np.pi / 30.0) ** 2 * np.sqrt(EI / m) / (2 * np.pi), rel=1e-6)
    # 140 km/h is the k = 3 resonance speed f1·d/3 of the 25 m cars, to 0.2 %.
    assert out["resonance_speeds_m_s"][2] == pytest.approx(out["speed_m_s"], rel=2e-3)
    # Both second-order integrators at dt = T1/54: peaks agree to ~0.1 % (bound 0.5 %).
    assert out["wilson_vs_newmark"] < 5e-3
    # A third-harmonic (weak) resonance with 2.5 % damping: a moderate DMF (measured 1.115).
    assert 1.05 < out["dmf"] < 1.3
    # The cars' suspensions and inertia change the deck response by a few % only (car mass
    # 58 t against a 1080 t span): measured 0.985 of the moving forces; bound ±5 %.
    assert abs(out["vsi_over_forces"] - 1.0) < 0.05
    assert out["loss_of_contact"] == []


def _static_max_closed_form(loads: np.ndarray, s: np.ndarray, L: float, EI: float) -> float:
    """Largest midspan deflection of a SS beam under axle loads at offsets s, over all positions [m]."""
    lead = np.linspace(0.0, L + s.max(), 200001)
    x = lead[:, None] - s[None, :]
    a = np.minimum(x, L - x)
    eta = np.where((x >= 0) & (x <= L), a * (3 * L**2 - 4 * a**2) / (48 * EI), 0.0)
    return float(np.max(eta @ loads))


def test_lou2005_script(tmp_path: Path) -> None:
    out = validation_lou2005.run(tmp_path, element_size=1.0, dt=2e-3, speeds_kmh=(100.0,), check_dt=False,
                                 verbose=False)
    _pngs_written(out)
    c = validation_lou2005.COACH
    p1, p2 = out["axle_loads_N"]
    assert p1 == pytest.approx((c.mw + c.mb / 2 + c.mv / 4) * GRAVITY) and p2 == pytest.approx(p1)  # d1 = d2
    # Static maximum against the Euler–Bernoulli closed form with the four axles swept over
    # the beam (midspan is a node of the 1 m mesh: exact up to the position grid, 1e-6).
    s = np.array([c.Ld - c.Lb, c.Ld + c.Lb, c.Ld + c.d1 + c.d2 - c.Lb, c.Ld + c.d1 + c.d2 + c.Lb])
    ref = _static_max_closed_form(np.full(4, p1), s, 32.0, LOU_SECTION.E * LOU_SECTION.I)
    assert -out["static_max_m"] == pytest.approx(ref, rel=1e-6)
    # Speed parameter α = V/(2 f1 L) = 0.106 at 100 km/h: a DMF slightly above 1 (measured 1.02).
    assert 1.0 < out["dmf"][100.0] < 1.15
    # The two suspension stages filter the deck's motion: the body moves less than the midspan.
    assert out["peaks"]["100kmh.body.y"] < out["peaks"]["100kmh.midspan"]
    assert out["loss_of_contact"][100.0] == []


def test_lou2005_cli(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    validation_lou2005.main(["--out", str(tmp_path), "--element-size", "2", "--dt", "4e-3", "--speeds", "200",
                             "--no-dt-check"])
    text = capsys.readouterr().out
    assert "V = 200 km/h: midspan peak" in text
    assert (tmp_path / "fig_3_15_lou2005_coach.png").exists()


def test_table_2_1_frames_script(tmp_path: Path) -> None:
    out = table_2_1_frames.run(tmp_path, bays=(2,), top_beam_lengths=(1.0,), dt_fig_2_9=2e-4, dt_fig_2_10=5e-4,
                               n_forces=3, check_dt=False, verbose=False)
    _pngs_written(out)
    p = out["fig_2_9_peaks_m"]
    # The adjacent bay rises while the other is loaded (thesis §2.3.1.2), by a fraction of the
    # loaded bay's sag (measured 0.29).
    assert 0.1 < p["2bay.L1=1.point1.up"] / p["2bay.L1=1.point2.down"] < 0.5
    # One hump per force, Lf/V = 0.5 s apart (Fig. 2.10), to within the step.
    assert len(out["fig_2_10_hump_times_s"]) == 3
    assert np.all(np.abs(np.array(out["fig_2_10_hump_spacings_s"]) - 0.5) < 5e-4)
    # At 2 m/s (Sv ≈ 0.02) each hump is the static deflection under one force at midspan
    # (the parabola vertex averages out the ripple; measured within 0.12 %, bound 1 %).
    model = StructureModel.build(small_frame(1, element_size=0.125))
    static = static_response(model, OutputPoint("p1", deck_x=0.5), [(0.5, 50.0)])
    np.testing.assert_allclose(out["fig_2_10_hump_values_m"], static, rtol=0.01)
