"""EN 1991-2 workflow: the code's rules, and the HSLM envelope of a simply supported beam
against an independent closed-form modal solution.

Reference for the envelope: the damped modal series of a simply supported Euler–Bernoulli
beam under a series of moving forces (Frýba, *Vibration of solids and structures under
moving loads*, 3rd ed. 1999, §1.3 and §1.5 with viscous modal damping): every mode
q̈ + 2ζω q̇ + ω² q = −(2P/(mL))·sin(jπVτ/L) while an axle is on the span, solved in closed
form (steady-state harmonic part + decaying transient), free vibration after it leaves,
superposed over axles and modes. It shares nothing with the FE reference but the beam
data: no mesh, no time integrator.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import HSLM_A, CheckResult, CheckSettings, Section, SimplySupportedBeam, lowpass, run_check
from fe_frame.codes.en1991 import (
    BridgeType,
    TrackForm,
    additional_damping,
    design_damping_ratio,
    design_speeds,
    lower_damping_limit,
)

# --- the code's rules ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kind", "span", "percent"),
    [
        # EN 1991-2 Table 6.6, evaluated by hand: base + slope·(20 − L) below 20 m.
        (BridgeType.STEEL_COMPOSITE, 10.0, 0.5 + 0.125 * 10),
        (BridgeType.PRESTRESSED_CONCRETE, 10.0, 1.0 + 0.07 * 10),
        (BridgeType.REINFORCED_CONCRETE, 10.0, 1.5 + 0.07 * 10),
        (BridgeType.STEEL_COMPOSITE, 25.0, 0.5),
        (BridgeType.PRESTRESSED_CONCRETE, 20.0, 1.0),
        (BridgeType.REINFORCED_CONCRETE, 40.0, 1.5),
    ],
)
def test_table_6_6(kind: BridgeType, span: float, percent: float) -> None:
    assert lower_damping_limit(span, kind) == pytest.approx(percent / 100, rel=1e-12)


def test_additional_damping_eq_6_13() -> None:
    # eq. (6.13) by hand at L = 10 m: (0.187 − 0.064)/(1 − 0.441 − 0.44 + 0.255) = 0.123/0.374 %.
    assert additional_damping(10.0) == pytest.approx(0.123 / 0.374 / 100, rel=1e-12)
    # L = 20 m: (0.374 − 0.256)/(1 − 0.882 − 1.76 + 2.04) = 0.118/0.398 %.
    assert additional_damping(20.0) == pytest.approx(0.118 / 0.398 / 100, rel=1e-12)
    # Figure 6.15 stops at 30 m, where the formula is ≈ 0 (slightly negative): no addition.
    assert additional_damping(30.0) == 0.0 and additional_damping(45.0) == 0.0
    # Δζ stays within Figure 6.15's range (below 0.7 %) over the spans it covers.
    L = np.linspace(1.0, 29.9, 300)
    dz = np.array([additional_damping(v) for v in L])
    assert np.all(dz >= 0) and dz.max() < 0.007
    assert design_damping_ratio(10.0, "steel-composite") == pytest.approx(0.0175 + additional_damping(10.0))
    assert design_damping_ratio(10.0, "steel-composite", vehicle_interaction=False) == pytest.approx(0.0175)


def test_design_speeds_end_at_1_2_line_speed() -> None:
    v = design_speeds(300.0, start_kmh=150.0, step_kmh=10.0)
    assert v[0] == 150.0 and v[-1] == pytest.approx(360.0) and np.allclose(np.diff(v), 10.0)
    v = design_speeds(250.0, start_kmh=100.0, step_kmh=15.0)  # 1.2 × 250 = 300 is not on the grid: appended
    assert v[-1] == pytest.approx(300.0) and v[-2] == pytest.approx(295.0)
    with pytest.raises(ValueError, match="start_kmh = 400"):
        design_speeds(300.0, start_kmh=400.0, step_kmh=5.0)


def test_acceleration_limits_and_bad_settings() -> None:
    assert CheckSettings(300, "prestressed-concrete", "ballasted").acceleration_limit == 3.5
    assert CheckSettings(300, "prestressed-concrete", TrackForm.DIRECT_FASTENING).acceleration_limit == 5.0
    with pytest.raises(ValueError, match="bridge type must be one of"):
        CheckSettings(300, "timber", "ballasted")
    with pytest.raises(ValueError, match="track form"):
        CheckSettings(300, "steel-composite", "slab")


# --- HSLM envelope of a simply supported beam against the closed form -------------------------

# A 20 m prestressed-concrete span, f1 = 4 Hz: m = 12 t/m, EI = m·(2L²f1/π)².
L_SPAN = 20.0
M_BEAM = 12e3
F1 = 4.0
EI = M_BEAM * (2 * L_SPAN**2 * F1 / np.pi) ** 2
BEAM = SimplySupportedBeam(L_SPAN, Section(E=35e9, A=6.0, I=EI / 35e9, mass_per_length=M_BEAM), 0.5)


def closed_form_acceleration(
    x: np.ndarray, t: np.ndarray, s: np.ndarray, P: np.ndarray, speed: float, zeta: float, n_modes: int
) -> np.ndarray:
    """Vertical acceleration a(x, t) [m/s²], shape (n_x, n_t), of the damped SS beam under forces
    P_i [N] at s_i [m] behind the first axle, which enters at t = 0 (modes 1 … n_modes)."""
    acc = np.zeros((x.size, t.size))
    T = L_SPAN / speed
    for j in range(1, n_modes + 1):
        w = (j * np.pi / L_SPAN) ** 2 * np.sqrt(EI / M_BEAM)
        wd = w * np.sqrt(1 - zeta**2)
        Om = j * np.pi * speed / L_SPAN
        F = -2.0 / (M_BEAM * L_SPAN)  # per newton of axle load
        den = (w**2 - Om**2) ** 2 + (2 * zeta * w * Om) ** 2
        A, B = F * (w**2 - Om**2) / den, -F * 2 * zeta * w * Om / den
        C = -B
        D = (zeta * w * C - A * Om) / wd
        tau = t[None, :] - s[:, None] / speed  # (n_axles, n_t), time since each axle entered
        on = (tau >= 0) & (tau <= T)
        e = np.exp(-zeta * w * np.clip(tau, 0, T))
        ct, st = np.cos(wd * tau), np.sin(wd * tau)
        q_on = A * np.sin(Om * tau) + B * np.cos(Om * tau) + e * (C * ct + D * st)
        qd_on = (A * Om * np.cos(Om * tau) - B * Om * np.sin(Om * tau)
                 + e * ((-zeta * w * C + wd * D) * ct + (-zeta * w * D - wd * C) * st))
        # state at exit, then free vibration
        eT = np.exp(-zeta * w * T)
        cT, sT = np.cos(wd * T), np.sin(wd * T)
        qT = A * np.sin(Om * T) + B * np.cos(Om * T) + eT * (C * cT + D * sT)
        qdT = A * Om * np.cos(Om * T) - B * Om * np.sin(Om * T) + eT * ((-zeta * w * C + wd * D) * cT
                                                                        + (-zeta * w * D - wd * C) * sT)
        u = tau - T
        ef = np.exp(-zeta * w * np.clip(u, 0, None))
        q_off = ef * (qT * np.cos(wd * u) + (qdT + zeta * w * qT) / wd * np.sin(wd * u))
        qd_off = ef * (-zeta * w * (qT * np.cos(wd * u) + (qdT + zeta * w * qT) / wd * np.sin(wd * u))
                       + (-qT * wd * np.sin(wd * u) + (qdT + zeta * w * qT) * np.cos(wd * u)))
        after = tau > T
        q = np.where(on, q_on, np.where(after, q_off, 0.0))
        qd = np.where(on, qd_on, np.where(after, qd_off, 0.0))
        force = np.where(on, F * np.sin(Om * tau), 0.0)
        qdd = (P[:, None] * (force - 2 * zeta * w * qd - w**2 * q)).sum(axis=0)
        acc += np.sin(j * np.pi * x[:, None] / L_SPAN) * qdd[None, :]
    return acc


def _closed_form_peaks(result: CheckResult, name: str, n_modes: int) -> tuple[list[float], list[float]]:
    ut = HSLM_A[name]
    s, P = ut.axle_positions(), ut.axle_loads()
    raw, filt = [], []
    for v in result.speeds_kmh:
        V = v / 3.6
        t_end = (L_SPAN + s.max()) / V + result.settings.free_vibration
        dt = result.dt_moving_forces
        t = dt * np.arange(int(np.floor(t_end / dt + 1e-9)) + 1)
        a = closed_form_acceleration(result.deck_x, t, s, P, V, result.damping_moving_forces, n_modes)
        raw.append(float(np.abs(a).max()))
        filt.append(float(np.abs(lowpass(a, dt, result.basis.cutoff_hz)).max()))
    return raw, filt


def _check_envelope(names: tuple[str, ...], settings: CheckSettings, rtol: float) -> CheckResult:
    trains = {n: HSLM_A[n].train() for n in names}
    result = run_check(BEAM, trains, settings, workers=2)
    # modes kept: bending 1, 2, 3 (4, 16, 36 Hz ≤ cut-off 36 Hz); the axial mode (52 Hz) is above.
    assert result.basis.cutoff_hz == pytest.approx(9 * F1, rel=1e-4) and result.basis.n_keep == 3
    for i, name in enumerate(names):
        raw, filt = _closed_form_peaks(result, name, n_modes=3)
        np.testing.assert_allclose(result.peak_acceleration_unfiltered[i], raw, rtol=rtol)
        np.testing.assert_allclose(result.peak_acceleration[i], filt, rtol=rtol)
    return result


def test_hslm_peak_acceleration_matches_closed_form_near_resonance() -> None:
    # HSLM-A1 (D = 18 m) resonates with f1 = 4 Hz at V = f1·D = 72 m/s = 259 km/h.
    settings = CheckSettings(260.0 / 1.2, "prestressed-concrete", "ballasted", start_kmh=250.0, step_kmh=10.0)
    assert settings.speeds_kmh.tolist() == [250.0, 260.0]
    # Tolerance 0.05 %: the modal recursion's load interpolation between samples (measured on the
    # unfiltered peaks 0.033 % and 0.022 % at 250 and 260 km/h at the default 18 steps per period,
    # 0.032 % and 0.018 % at 20, 0.008 % and 0.003 % at 40; Newmark, the route before, 0.40 % at
    # 260 km/h at 40).
    result = _check_envelope(("HSLM-A1",), settings, rtol=5e-4)
    # Δζ of eq. 6.13 is in the damping of moving-force runs: ζ = 1.0 % + 0.296 %.
    assert result.damping_moving_forces == pytest.approx(0.01 + 0.118 / 0.398 / 100)
    # The resonance is real: far above the 3.5 m/s² limit.
    assert result.peak_acceleration[0].max() > 3.5


def test_peak_acceleration_converges_to_closed_form_at_second_order() -> None:
    # Off resonance (HSLM-A2 at 200 km/h) the third mode shapes the peak. The modal recursion
    # has no period error; what is left is the modal load taken linear between samples, an
    # O(Δt²) error: halving Δt must cut it by 4 (measured 0.126 %, 0.031 %, 0.0074 % at 20,
    # 40, 80 steps per period; Newmark, the route before, had 1.7 % at 40).
    errors = []
    for steps in (20, 40):
        settings = CheckSettings(200.0 / 1.2, "prestressed-concrete", "ballasted", start_kmh=200.0, step_kmh=10.0,
                                 moving_force_steps_per_period=steps)
        result = run_check(BEAM, {"HSLM-A2": HSLM_A["HSLM-A2"].train()}, settings)
        raw, _ = _closed_form_peaks(result, "HSLM-A2", n_modes=3)
        errors.append(abs(result.peak_acceleration_unfiltered[0, 0] / raw[0] - 1))
    order = np.log2(errors[0] / errors[1])
    assert 1.7 < order < 2.5, f"observed order {order:.2f} from errors {errors}"
    assert errors[0] < 2e-3  # 20 steps per period (0.17 % at the default 18)


def test_check_equals_direct_runs_of_the_train() -> None:
    """run_check's moving-force peaks come from the fast path in array form: a direct
    `run_moving_load` of the whole train on the same modes and time grid gives them to
    round-off; the reference back end (Newmark) on the same modes agrees within its period
    error (measured 0.17 % on the acceleration, 2e-5 on the displacement at 40 steps per
    period of mode 3)."""
    from fe_frame.dynamic_check.en1991_sweep import solved_basis
    from fe_frame.fem.damping import Modal
    from fe_frame.fem.points import OutputPoint
    from fe_frame.scenario import Scenario
    from fe_frame.solver.moving_load_run import run_moving_load
    from fe_frame.solver.reference import run_reference

    settings = CheckSettings(250.0 / 1.2, "prestressed-concrete", "ballasted", start_kmh=250.0, step_kmh=10.0,
                             static_correction=False)
    train = HSLM_A["HSLM-A3"].train()
    result = run_check(BEAM, {"A3": train}, settings)
    zeta = result.damping_moving_forces
    model = solved_basis(BEAM)[1].with_damping(Modal(zeta, 3))  # the modes the check solved
    points = tuple(OutputPoint(f"a{k}", deck_x=float(x)) for k, x in enumerate(result.deck_x))
    points += tuple(OutputPoint(f"m{k}", deck_x=float(x)) for k, x in enumerate(result.midspans))
    sc = Scenario(BEAM, train, speed=250.0 / 3.6, dt=result.dt_moving_forces, damping=Modal(zeta, 3), outputs=points,
                  free_vibration=settings.free_vibration)
    n = result.deck_x.size
    fast = run_moving_load(sc, model=model, reduced=model.reduced(3), static_correction=False)
    assert result.peak_acceleration_unfiltered[0, 0] == pytest.approx(np.abs(fast.acceleration[:n]).max(), rel=1e-12)
    assert result.peak_displacement[0, 0, 0] == pytest.approx(np.abs(fast.displacement[n:]).max(), rel=1e-12)
    direct = run_reference(replace(sc, dt=result.dt), model=model, reduced=model.reduced(3))
    assert result.peak_acceleration_unfiltered[0, 0] == pytest.approx(np.abs(direct.acceleration[:n]).max(), rel=4e-3)
    assert result.peak_displacement[0, 0, 0] == pytest.approx(np.abs(direct.displacement[n:]).max(), rel=2e-4)
    # The static correction adds the quasi-static response of the modes above the cut-off:
    # 0.2 % of a static midspan deflection (Σ_{j≥5, odd} j⁻⁴ / Σ_{odd} j⁻⁴), measured +0.033 %
    # of this near-resonant dynamic peak.
    corrected = run_check(BEAM, {"A3": train}, replace(settings, static_correction=True))
    gain = corrected.peak_displacement[0, 0, 0] / result.peak_displacement[0, 0, 0] - 1
    assert 1e-4 < gain < 2e-3, gain


@pytest.mark.slow
def test_hslm_envelope_all_ten_trains_matches_closed_form() -> None:
    # Tolerance 2.5 %: the largest time-step error measured over these trains and speeds at
    # the default 40 steps per period is 1.7 % (off-resonance peaks shaped by mode 3).
    settings = CheckSettings(300.0, "prestressed-concrete", "ballasted", start_kmh=200.0, step_kmh=20.0)
    result = _check_envelope(tuple(HSLM_A), settings, rtol=0.025)
    env, governing = result.envelope()
    assert env.shape == result.speeds_kmh.shape and set(governing) <= set(HSLM_A)
    # Each train's own resonance V = f1·D moves with its coach length: the governing train's D grows with speed.
    lengths = [HSLM_A[g].coach_length for g in governing]
    assert lengths[-1] > lengths[0]
