"""Trains whose speed changes: the motions of fe_frame.vehicles.motion and the scenario's use of them.

Checked against kinematics written out independently: x(t) = x0 + ∫₀ᵗ v dt by the trapezoidal rule on
a fine grid (exact for a piecewise-linear v at its corners, second order between), the inverse of x(t)
by bisection, and the stopping time and distance of uniform deceleration V/|a| and V²/(2|a|).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fe_frame import MovingForce, Scenario, SimplySupportedBeam, Train
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.scenario import check_element_crossing
from fe_frame.vehicles.motion import (
    ConstantAcceleration,
    ConstantSpeed,
    SpeedProfile,
    TrainMotion,
    check_speed_profile,
    deck_speeds,
    leave_time,
    run_duration,
)

BEAM = SimplySupportedBeam(20.0, NEVES_SECTION, 1.0)
FORCES = Train.moving_forces([1e4, 2e4], spacing=4.0)


def _integrated(motion: TrainMotion, t_end: float, n: int = 200_001) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, t_end, n)
    v = motion.velocity(t)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    return t, x


def _bisect(motion: TrainMotion, d: float, t_hi: float) -> float:
    lo, hi = 0.0, t_hi
    x0 = float(motion.position(0.0))
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(motion.position(mid)) - x0 < d else (lo, mid)
    return hi


@pytest.mark.parametrize("motion", [
    ConstantAcceleration(-3.0, 20.0, 2.5),
    ConstantAcceleration(1.0, 30.0, -4.0),          # stops at 7.5 s after 112.5 m
    ConstantAcceleration(0.0, 0.0, 1.5),            # starts from rest
    SpeedProfile(0.0, (0.0, 4.0, 6.0, 9.0), (30.0, 10.0, 10.0, 25.0)),
    SpeedProfile(2.0, (1.0, 3.0, 5.0), (12.0, 0.0, 8.0)),  # stands still at t = 3 s, then starts again
    SpeedProfile(0.0, (0.0, 5.0), (20.0, 0.0)),     # stops for good at 5 s after 50 m
])
def test_position_is_the_integral_of_the_speed_and_travel_time_its_inverse(motion: TrainMotion) -> None:
    assert isinstance(motion, TrainMotion)
    t, x = _integrated(motion, 12.0)
    np.testing.assert_allclose(motion.position(t) - motion.position(0.0), x, rtol=0, atol=1e-6)
    # the acceleration is the derivative of the speed (away from the profile's corners)
    h = 1e-6
    tm = np.array([0.5, 2.0, 4.9, 7.7, 11.0])
    dv = (motion.velocity(tm + h) - motion.velocity(tm - h)) / (2 * h)
    np.testing.assert_allclose(motion.acceleration(tm), dv, rtol=0, atol=1e-6)
    for d in (0.0, 5.0, 40.0, 90.0):
        t_d = float(motion.travel_time(d))
        reach = float(motion.position(12.0) - motion.position(0.0))
        if d > reach + 1e-9 and math.isfinite(motion.stop_time):
            assert np.isinf(t_d)
        elif d <= reach:
            assert t_d == pytest.approx(_bisect(motion, d, 12.0), abs=1e-9)


def test_a_braking_train_stops_where_and_when_uniform_deceleration_says() -> None:
    m = ConstantAcceleration(0.0, 50.0, -1.0)
    assert m.stop_time == 50.0 and m.stop_distance == 1250.0
    assert float(m.position(80.0)) == 1250.0 and float(m.velocity(80.0)) == 0.0 and float(m.acceleration(80.0)) == 0
    assert float(m.travel_time(1250.0)) == pytest.approx(50.0) and np.isinf(m.travel_time(1250.01))
    assert m.max_speed(100.0) == 50.0 and ConstantAcceleration(0.0, 10.0, 2.0).max_speed(5.0) == 20.0
    # a train that stops on a 1000 m deck never leaves it: the run ends free_vibration after it stops
    assert np.isinf(leave_time(m, 1000.0, 0.0, 300.0))
    assert run_duration(m, 1000.0, 0.0, 300.0, free_vibration=2.0) == 52.0
    assert deck_speeds(m, 1000.0, 0.0, 300.0) == (50.0, None)
    v_in, v_out = deck_speeds(m, 300.0, -100.0, 50.0)  # enters after 100 m, leaves after 450 m
    assert v_in == pytest.approx(math.sqrt(50.0**2 - 2 * 100.0)) and v_out == pytest.approx(math.sqrt(2500 - 900.0))


def test_a_profile_that_ends_at_rest_stops_at_its_last_zero() -> None:
    p = SpeedProfile(0.0, (0.0, 2.0, 3.0, 4.0, 6.0), (10.0, 0.0, 0.0, 5.0, 0.0))
    assert p.stop_time == 6.0 and np.isinf(p.travel_time(1e3))
    assert SpeedProfile(0.0, (0.0, 10.0), (20.0, 30.0)).stop_time == math.inf
    assert ConstantSpeed(0.0, 3.0).stop_time == math.inf and ConstantSpeed(0.0, 0.0).stop_time == 0.0


@pytest.mark.parametrize("points, message", [
    ([[0.0, 20.0], [5.0, 10.0], [4.0, 5.0]], r"profile\[2\] = \[4.0, 5.0\]: times must increase strictly, got a time "
                                             r"before the one it follows \(5 s\)"),
    ([[0.0, 20.0], [5.0, -1.0]], r"profile\[1\] speed must lie in \[0, 200\] \[m/s\], got -1.0"),
    ([[0.0, 20.0], [5.0, 10.0], [5.0, 15.0]], r"profile\[2\] = \[5.0, 15.0\]: .*a jump of the speed from 10 to 15 m/s"),
    ([[0.0, 0.0], [5.0, 0.0]], "every speed is 0 m/s"),
    ([[0.0, 20.0, 1.0]], r"profile\[0\] must be a pair"),
    ([], "non-empty list of pairs"),
])
def test_bad_speed_profiles_are_refused_by_index_and_value(points: list, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        check_speed_profile(points, "profile")


def test_scenario_speed_changes_and_their_refusals() -> None:
    sc = Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, acceleration=-4.0, free_vibration=0.5)
    assert isinstance(sc.motion, ConstantAcceleration) and sc.varying_speed
    assert sc.duration(20.0) == pytest.approx(sc.leave_time(20.0) + 0.5)
    stops = Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, acceleration=-10.0, free_vibration=0.5)
    assert np.isinf(stops.leave_time(20.0)) and stops.duration(20.0) == pytest.approx(2.0 + 0.5)
    prof = Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, speed_profile=((0, 20), (1, 10)))
    assert isinstance(prof.motion, SpeedProfile) and prof.speed_profile == ((0.0, 20.0), (1.0, 10.0))
    const = Scenario(BEAM, FORCES, speed=20.0, dt=1e-3)
    assert isinstance(const.motion, ConstantSpeed) and not const.varying_speed
    with pytest.raises(ValueError, match=r"acceleration = -4 m/s² \(from speed = 20 m/s\) stops the train after "
                                         r"50 m, before its first axle reaches the deck 60 m ahead \(entry = -60 m\)"):
        Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, acceleration=-4.0, entry=-60.0)
    with pytest.raises(ValueError, match=r"reaches 236.1 m/s by the end of the run, beyond the speed range"):
        Scenario(BEAM, FORCES, speed=190.0, dt=1e-3, acceleration=9.0, free_vibration=5.0)
    with pytest.raises(ValueError, match="acceleration = 1.0 m/s² or a speed_profile, not both"):
        Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, acceleration=1.0, speed_profile=((0, 20), (1, 10)))
    with pytest.raises(ValueError, match=r"Scenario.speed = 10.0 m/s must be the speed_profile's speed at t = 0, 20"):
        Scenario(BEAM, FORCES, speed=10.0, dt=1e-3, speed_profile=((0, 20), (1, 10)))
    with pytest.raises(ValueError, match=r"Scenario.acceleration must lie in \[-10, 10\] \[m/s²\], got -12"):
        Scenario(BEAM, FORCES, speed=20.0, dt=1e-3, acceleration=-12.0)
    with pytest.raises(ValueError, match=r"Scenario.speed must lie in \(0, 200\]"):
        Scenario(BEAM, FORCES, speed=0.0, dt=1e-3)
    Scenario(BEAM, FORCES, speed=0.0, dt=1e-3, acceleration=2.0)  # a start from rest


def test_element_crossing_is_checked_at_the_largest_speed_on_the_deck() -> None:
    # 1 m elements: at dt = 0.02 s an axle may move at most 50 m/s; accelerating from 40 m/s at 8 m/s²
    # it crosses the 20 m deck (and the 4 m train) at up to sqrt(40² + 2·8·24) ≈ 44.5 m/s.
    fine = Scenario(BEAM, FORCES, speed=40.0, dt=0.02, acceleration=8.0)
    assert fine.max_speed == pytest.approx(math.sqrt(40.0**2 + 2 * 8.0 * 24.0), rel=1e-9)
    check_element_crossing(fine, 1.0)
    fast = Scenario(BEAM, FORCES, speed=40.0, dt=0.02, acceleration=8.0, entry=-200.0)
    with pytest.raises(ValueError, match=r"V = 72 m/s \(the run's largest speed\) cross more than one deck element"):
        check_element_crossing(fast, 1.0)
    # the speed reached after the last axle has left does not count: a train accelerating away
    away = Scenario(BEAM, FORCES, speed=40.0, dt=0.02, acceleration=8.0, free_vibration=5.0)
    assert away.max_speed == pytest.approx(fine.max_speed, rel=1e-9)
    check_element_crossing(away, 1.0)


def test_a_single_force_train_still_runs_when_it_stops_on_the_deck() -> None:
    train = Train.of(MovingForce(1e4), 1)
    sc = Scenario(BEAM, train, speed=10.0, dt=1e-3, acceleration=-5.0, free_vibration=0.3)
    assert sc.duration(20.0) == pytest.approx(2.0 + 0.3) and sc.deck_speeds() == (10.0, None)
