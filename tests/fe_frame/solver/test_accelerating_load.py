"""A moving force whose speed changes, on a simply supported beam, against the modal solution of the same problem.

The independent solution: the beam's exact modes φ_n(x) = √(2/(mL))·sin(nπx/L), ω_n = (nπ/L)²√(EI/m),
each forced by −P·φ_n(x(t)) while the force is on the span, with x(t) = x0 + v0·t + a·t²/2 until the
force stops (then it stands there), integrated by ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-8) on
the odd modes up to `N_MAX` (the even ones vanish at midspan): the midspan deflection converges like
1/n⁴ in the modes, so those leave ~3e-4 of it.

Against it: the reference back end on the full FE model (10 Hermite elements, Newmark at dt = 1 ms) and
the moving-load fast path (exact modal recursion on the FE modes + the static correction). Tolerance: 0.5 %
of the peak over the whole history (the reduced back ends' target). Measured: ≤ 0.13 % (reference: Newmark's
O(h²) period error and the mesh), ≤ 0.04 % (fast path), against the modes-up-to-7 series, which is itself
0.03 % off the series up to 15. A motion taken at its entry speed is 31–86 % off: the test sees the acceleration.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fe_frame import MovingForce, OutputPoint, Scenario, Train, run_reference, structure_by_name
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.solver.moving_load_run import run_moving_load
from fe_frame.vehicles.library import NEVES_FORCE
from fe_frame.vehicles.motion import ConstantSpeed

N_MAX = 7
TOLERANCE = 0.005
L = 25.0


def modal_midspan(motion, t: np.ndarray, P: float) -> np.ndarray:  # noqa: ANN001
    """Midspan deflection [m] at times t of a downward force P moving by ``motion`` over the exact beam modes."""
    m, EI = NEVES_SECTION.mass_per_length, NEVES_SECTION.E * NEVES_SECTION.I
    n = np.arange(1, N_MAX + 1, 2)
    r = n.size
    k = n * np.pi / L
    omega = k**2 * math.sqrt(EI / m)
    c = math.sqrt(2.0 / (m * L))

    def rhs(time: float, y: np.ndarray) -> np.ndarray:
        q, qd = y[:r], y[r:]
        x = float(motion.position(time))
        f = -P * c * np.sin(k * x) if 0.0 <= x <= L else np.zeros(r)
        return np.concatenate([qd, f - omega**2 * q])

    t_exit = float(motion.travel_time(L - float(motion.position(0.0))))
    breaks = sorted({0.0, float(t[-1]), *([t_exit] if t_exit < t[-1] else [])})
    y = np.zeros(2 * r)
    q = np.zeros((r, t.size))
    for a, b in zip(breaks[:-1], breaks[1:]):
        inside = (t >= a) & (t <= b)
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", dense_output=True, rtol=1e-8, atol=1e-11)
        q[:, inside] = sol.sol(t[inside])[:r]
        y = sol.y[:, -1]
    return (c * np.sin(k * L / 2)) @ q


CASES = {
    "accelerating from 10 m/s at +6 m/s²": (10.0, 6.0),
    "braking from 30 m/s at -8 m/s²": (30.0, -8.0),
    "stopping on the span: 15 m/s at -6 m/s²": (15.0, -6.0),  # 18.75 m: stands 6.25 m before the end
}


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def case(request) -> tuple[Scenario, np.ndarray]:  # noqa: ANN001
    v0, a = CASES[request.param]
    sc = Scenario(structure_by_name("neves_beam"), Train.of(MovingForce(NEVES_FORCE), 1), speed=v0, dt=1e-3,
                  acceleration=a, free_vibration=0.5, outputs=(OutputPoint("mid", deck_x=L / 2),), n_modes=6)
    t = np.arange(int(round(sc.duration(L) / sc.dt)) + 1) * sc.dt
    return sc, modal_midspan(sc.motion, t, NEVES_FORCE)


def test_reference_matches_the_modal_solution_of_an_accelerating_force(case) -> None:  # noqa: ANN001
    sc, exact = case
    r = run_reference(sc)
    assert r.t.size == exact.size
    err = np.max(np.abs(r.point("mid") - exact)) / np.max(np.abs(exact))
    assert err < TOLERANCE, f"max |reference − modal| = {err:.2%} of the peak"
    if np.isinf(sc.leave_time(L)):  # stopped on the span: the force's static deflection there, and no exit
        assert np.isinf(r.t_leave) and r.wheel_x[0, -1] == pytest.approx(sc.speed**2 / (-2 * sc.acceleration))


def test_fast_path_matches_the_modal_solution_of_an_accelerating_force(case) -> None:  # noqa: ANN001
    sc, exact = case
    r = run_moving_load(sc)
    err = np.max(np.abs(r.point("mid") - exact)) / np.max(np.abs(exact))
    assert err < TOLERANCE, f"max |fast path − modal| = {err:.2%} of the peak"
    # its wheel positions are those of the prescribed motion
    np.testing.assert_allclose(r.wheel_x[0], sc.motion.position(r.t) - sc.wheel_s[0], rtol=0, atol=1e-12)


def test_the_acceleration_changes_the_response(case) -> None:  # noqa: ANN001
    """The comparisons above would not pass a motion taken at its entry speed: that differs by far more."""
    sc, exact = case
    t = np.arange(exact.size) * sc.dt
    steady = modal_midspan(ConstantSpeed(sc.motion.position(0.0), sc.speed), t, NEVES_FORCE)
    assert np.max(np.abs(steady - exact)) > 10 * TOLERANCE * np.max(np.abs(exact))
