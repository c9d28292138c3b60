"""A sprung mass that accelerates across a ramp: both back ends against independent solutions.

Exudyn holds each wheel by a position-level constraint y − G(x(t))·q − r(x(t)) = 0 whose rows it gets
per step from the wheel kinematics; its index-3 generalised-α solver differentiates that constraint in
time by itself, so the convective terms of a changing speed (2v G' q̇, v² G'' q, a G' q, v² r'', a r'),
which the reference back end writes out (`fe_frame.solver.coupled`), are in its contact force without
being coded. Two checks:

* on the rigid approach track (a ramp before the deck) the wheel's motion is exactly y = r(x(t)), so
  the body obeys M z̈ = k (y − z) and the rail force is P = W + m_w (v² r'' + a r') + k (y − z),
  integrated by ``solve_ivp`` (DOP853, rtol 1e-10). The a·r' term is 3.2 % of the dynamic force's
  peak here: a back end without it would fail the 1 % tolerance three times over. Measured: reference
  1e-5, Exudyn 0.10 % of that peak at dt = 0.5 ms (0.93 % at 1 ms, the ringing of λ at the Nyquist
  rate that generalised-α leaves on a prescribed coordinate; 0.4 % at constant speed);
* on the deck (a ramp at 8 m) the reference on the full FE model against the modal solution on the
  beam's exact modes 1–5 with the wheel mass on the deck, y = Σ φ_n q_n + r and ÿ written out as
  above (solve_ivp, rtol 1e-7): midspan deflection and body within 0.5 % of their peaks (measured
  0.07 %, 0.13 %); and Exudyn against the reference on the same reduced model, deflection within the
  cross-check's 0.5 % and the dynamic contact force P − W within its 1 % (measured 2e-6 and 0.41 %).
  On the deck the acceleration terms a·G'·q and a·r' move deflection and body by 0.11 % and 0.03 % only
  (a·w' ≪ v²·w''): there the check is of the motion itself, which moves the response by tens of percent.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exudyn_models import run_exudyn
from fe_frame import OutputPoint, Scenario, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.track.profiles import Ramp
from fe_frame.vehicles.models import GRAVITY, SprungMass

#: A heavy wheel on a soft spring: its inertia on the rail (m_w·ÿ) is a large part of the dynamic force.
VEHICLE = SprungMass(Mv=5750.0, kv=2e5, mw=5000.0)
W = (VEHICLE.Mv + VEHICLE.mw) * GRAVITY
L = 25.0
#: Agreement with the exact rigid-track solution, of the dynamic contact force's and the body's peaks.
TOLERANCE = 0.01


def _scenario(ramp: Ramp, **kw) -> Scenario:  # noqa: ANN003
    return Scenario(structure_by_name("neves_beam"), Train.of(VEHICLE, 1), speed=4.0, acceleration=6.0,
                    irregularity=ramp, outputs=(OutputPoint("mid", deck_x=L / 2),), n_modes=6, **kw)


def test_rigid_track_ramp_gives_the_exact_contact_force_with_its_acceleration_term() -> None:
    ramp = Ramp(height=5e-3, position=-30.0, length=2.0, rounding=0.5)
    sc = _scenario(ramp, dt=5e-4, entry=-32.0, t_end=2.0)
    m, s0, k, M = sc.motion, float(sc.wheel_s[0]), VEHICLE.kv, VEHICLE.Mv

    def rhs(t: float, state: np.ndarray) -> list[float]:
        return [state[1], k * (float(ramp(float(m.position(t)) - s0, 0)) - state[0]) / M]

    sol = solve_ivp(rhs, (0.0, 2.0), [0.0, 0.0], method="DOP853", dense_output=True, rtol=1e-10, atol=1e-14,
                    max_step=1e-3)
    ref, exu = run_reference(sc), run_exudyn(sc)
    t = ref.t
    x, v, a = m.position(t) - s0, m.velocity(t), m.acceleration(t)
    z = sol.sol(t)[0]
    spring = k * (ramp(x, 0) - z)
    P = W + VEHICLE.mw * (v**2 * ramp(x, 2) + a * ramp(x, 1)) + spring
    P_steady = W + VEHICLE.mw * v**2 * ramp(x, 2) + spring  # the same without the a·r' term
    dyn = np.max(np.abs(P - W))
    assert np.max(np.abs(P - P_steady)) > 3 * TOLERANCE * dyn
    for res in (ref, exu):
        backend = res.metadata.backend
        err = np.max(np.abs(res.contact_force[0] - P)) / dyn
        assert err < TOLERANCE, f"{backend}: contact force {err:.2%} of the dynamic peak off the exact one"
        err_z = np.max(np.abs(res.vehicle("car1.body.y") - z)) / np.max(np.abs(z))
        assert err_z < TOLERANCE, f"{backend}: body {err_z:.2%} off"


def _modal_solution(sc: Scenario, ramp: Ramp, t: np.ndarray, n_modes: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Midspan deflection and body displacement of the sprung mass on the beam's exact modes (module notes)."""
    m, EI = NEVES_SECTION.mass_per_length, NEVES_SECTION.E * NEVES_SECTION.I
    n = np.arange(1, n_modes + 1)
    kn = n * np.pi / L
    om2 = kn**4 * EI / m
    c = math.sqrt(2.0 / (m * L))
    mot, s0, mw, kv, Mv = sc.motion, float(sc.wheel_s[0]), VEHICLE.mw, VEHICLE.kv, VEHICLE.Mv
    N = n_modes

    def rhs(time: float, s: np.ndarray) -> np.ndarray:
        q, qd, z, zd = s[:N], s[N:2 * N], s[2 * N], s[2 * N + 1]
        x, v, a = float(mot.position(time)) - s0, float(mot.velocity(time)), float(mot.acceleration(time))
        on = 0.0 <= x <= L
        ph, ph1, ph2 = ((c * np.sin(kn * x), c * kn * np.cos(kn * x), -c * kn**2 * np.sin(kn * x)) if on
                        else (np.zeros(N),) * 3)
        y = ph @ q + float(ramp(x, 0))
        conv = 2 * v * (ph1 @ qd) + (v**2 * ph2 + a * ph1) @ q + v**2 * float(ramp(x, 2)) + a * float(ramp(x, 1))
        f = -om2 * q - ph * (W + mw * conv + kv * (y - z))
        qdd = f - ph * (mw * (ph @ f)) / (1 + mw * (ph @ ph))  # (I + m_w φφᵀ) q̈ = f by Sherman–Morrison
        return np.concatenate([qd, qdd, [zd, kv * (y - z) / Mv]])

    x0 = float(mot.position(0.0)) - s0
    breaks = [0.0, float(mot.travel_time(-x0)), float(mot.travel_time(L - x0)), float(t[-1])]
    s, out = np.zeros(2 * N + 2), np.zeros((2 * N + 2, t.size))
    for a_, b_ in zip(breaks[:-1], breaks[1:]):
        inside = (t >= a_) & (t <= b_)
        sol = solve_ivp(rhs, (a_, b_), s, method="DOP853", dense_output=True, rtol=1e-7, atol=1e-10)
        out[:, inside] = sol.sol(t[inside])
        s = sol.y[:, -1]
    return (c * np.sin(kn * L / 2)) @ out[:N], out[2 * N]


def test_deck_ramp_accelerating_against_the_modal_solution_and_between_back_ends() -> None:
    ramp = Ramp(height=5e-3, position=8.0, length=2.0, rounding=0.5)
    sc = _scenario(ramp, dt=5e-4, entry=-2.0, free_vibration=0.3)
    full = run_reference(sc)
    mid, z = _modal_solution(sc, ramp, full.t)
    assert np.max(np.abs(full.point("mid") - mid)) < 0.005 * np.max(np.abs(mid))
    assert np.max(np.abs(full.vehicle("car1.body.y") - z)) < 0.005 * np.max(np.abs(z))
    # the motion matters: the same train at its entry speed is far off
    steady = run_reference(dataclasses.replace(sc, acceleration=0.0, t_end=full.t[-1]))
    assert np.max(np.abs(steady.point("mid") - mid)) > 0.1 * np.max(np.abs(mid))
    reduced = structure_model(sc.structure, sc.damping).reduced(6)
    ref, exu = run_reference(sc, reduced=reduced), run_exudyn(sc, reduced=reduced)
    assert np.max(np.abs(exu.point("mid") - ref.point("mid"))) < 0.005 * np.max(np.abs(ref.point("mid")))
    dyn = ref.contact_force[0] - W
    assert np.max(np.abs(exu.contact_force[0] - ref.contact_force[0])) < 0.01 * np.max(np.abs(dyn))


@pytest.mark.parametrize("how", ["acceleration", "speed_profile"])
def test_a_train_that_stops_on_the_deck_vibrates_freely_in_both_back_ends(how: str) -> None:
    """Braking to rest on the span (from 12 m/s at 6 m/s²: 12 m), then 0.5 s standing: re-seating and the
    stopped wheel's constraint rows in Exudyn against the reference on the same reduced model (§5.1's
    oscillator, a 450 kg wheel; measured 1e-5 on deflection and ≤ 0.4 % of the dynamic contact force at
    dt = 0.5 ms). At 1 ms the two integrators' O(h²) difference is 1.5 % of this slow train's small dynamic
    force, as much as at a constant 6 m/s (1.7 %, 0.44 % at 0.5 ms): the step, not the braking."""
    kw = ({"acceleration": -6.0} if how == "acceleration"
          else {"speed_profile": ((0.0, 12.0), (1.0, 6.0), (3.0, 0.0))})
    vehicle = vehicle_by_name("section_5_1_oscillator")
    sc = Scenario(structure_by_name("neves_beam"), Train.of(vehicle, 1), speed=12.0, dt=5e-4, free_vibration=0.5,
                  outputs=(OutputPoint("mid", deck_x=L / 2),), n_modes=6, **kw)
    assert np.isinf(sc.leave_time(L))
    reduced = structure_model(sc.structure, sc.damping).reduced(6)
    ref, exu = run_reference(sc, reduced=reduced), run_exudyn(sc, reduced=reduced)
    assert ref.t[-1] == pytest.approx(sc.motion.stop_time + 0.5, abs=sc.dt) and exu.t.size == ref.t.size
    assert np.max(np.abs(exu.point("mid") - ref.point("mid"))) < 0.005 * np.max(np.abs(ref.point("mid")))
    dyn = ref.contact_force[0] - (vehicle.Mv + vehicle.mw) * GRAVITY
    assert np.max(np.abs(exu.contact_force[0] - ref.contact_force[0])) < 0.01 * np.max(np.abs(dyn))
    np.testing.assert_allclose(exu.wheel_x[0, -50:], ref.wheel_x[0, -50:], rtol=0, atol=1e-12)  # standing still
