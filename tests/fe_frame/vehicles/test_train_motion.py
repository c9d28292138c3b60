"""The prescribed train motion (fe_frame.vehicles.motion) and the scenario's use of it.

Checked against the kinematics of uniform motion written out by hand: x = x0 + V·t, the time
to cover a distance d is d/V, and the last axle of a train of span S that starts with its first
axle at `entry` leaves a deck of length L after (L − entry + S)/V.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from fe_frame import MovingForce, Scenario, SimplySupportedBeam, Train
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.structure_operator import ReducedStructure
from fe_frame.vehicles.motion import (
    ConstantAcceleration,
    ConstantSpeed,
    TrainMotion,
    leave_time,
    run_duration,
    time_at,
)
from fe_frame.vehicles.train import train_matrices


def test_constant_speed_is_uniform_motion() -> None:
    m = ConstantSpeed(-3.0, 20.0)
    t = np.array([0.0, 0.5, 1.25])
    np.testing.assert_array_equal(m.position(t), [-3.0, 7.0, 22.0])
    np.testing.assert_array_equal(m.velocity(t), [20.0] * 3)
    np.testing.assert_array_equal(m.acceleration(t), [0.0] * 3)
    assert m.position(t).shape == m.velocity(t).shape == m.acceleration(t).shape == (3,)
    # the time at a position is the inverse of the position at a time
    assert np.allclose(m.position(time_at(m, np.array([-3.0, 0.0, 41.0]))), [-3.0, 0.0, 41.0], rtol=0, atol=1e-12)
    assert float(m.travel_time(30.0)) == pytest.approx(1.5)
    assert m.constant_speed == 20.0 and isinstance(m, TrainMotion)


def test_a_standing_train_never_travels() -> None:
    m = ConstantSpeed(4.0, 0.0)
    assert float(m.position(10.0)) == 4.0
    assert float(m.travel_time(0.0)) == 0.0 and np.isinf(m.travel_time(1.0))


@pytest.mark.parametrize("field, value, message", [("x0", float("nan"), "ConstantSpeed.x0"),
                                                   ("speed", -1.0, "ConstantSpeed.speed")])
def test_bad_motion_names_the_field(field: str, value: float, message: str) -> None:
    kw = {"x0": 0.0, "speed": 10.0, field: value}
    with pytest.raises(ValueError, match=message):
        ConstantSpeed(**kw)


def test_leave_time_and_duration() -> None:
    m = ConstantSpeed(-2.0 + 1.0, 25.0)  # first axle at entry = −2 m, 1 m behind the front
    assert leave_time(m, 30.0, -2.0, 12.0) == pytest.approx((30.0 + 2.0 + 12.0) / 25.0, rel=1e-15)
    assert run_duration(m, 30.0, -2.0, 12.0, free_vibration=0.5) == pytest.approx(44.0 / 25.0 + 0.5)
    assert run_duration(m, 30.0, -2.0, 12.0, free_vibration=0.5, t_end=0.3) == 0.3


def test_scenario_motion_uses_its_wheels_computed_once() -> None:
    beam = SimplySupportedBeam(20.0, NEVES_SECTION, 1.0)
    train = Train.moving_forces([1e4, 2e4, 3e4], spacing=4.0)
    sc = Scenario(beam, train, speed=30.0, dt=1e-3, entry=-1.5, free_vibration=0.2)
    s = train_matrices(train).wheel_s
    np.testing.assert_array_equal(sc.wheel_s, s)
    assert sc.wheel_s is sc.wheel_s and not sc.wheel_s.flags.writeable  # cached, read-only
    assert sc.motion.x0 == sc.x_lead0 == -1.5 + s.min() and sc.motion.speed == 30.0
    # The train's matrices are built once and shared read-only.
    assert train_matrices(train) is train_matrices(train) and not train_matrices(train).static_loads.flags.writeable
    # t_leave: the last axle (8 m behind the first) passes x = 20 m
    assert sc.leave_time(20.0) == pytest.approx((20.0 + 1.5 + 8.0) / 30.0, rel=1e-15)
    assert sc.duration(20.0) == pytest.approx(sc.leave_time(20.0) + 0.2, rel=1e-15)


@dataclass(frozen=True)
class _Braking:
    """A test motion with a varying speed: x = x0 + v0·t − a·t²/2 until it stops."""

    x0: float
    v0: float
    a: float

    def _t(self, t):  # noqa: ANN001, ANN202
        return np.minimum(np.asarray(t, dtype=float), self.v0 / self.a)

    def position(self, t):  # noqa: ANN001, ANN201
        tt = self._t(t)
        return self.x0 + self.v0 * tt - 0.5 * self.a * tt**2

    def velocity(self, t):  # noqa: ANN001, ANN201
        return self.v0 - self.a * self._t(t)

    def acceleration(self, t):  # noqa: ANN001, ANN201
        return np.where(np.asarray(t) < self.v0 / self.a, -self.a, 0.0)

    def travel_time(self, distance):  # noqa: ANN001, ANN201
        d = np.asarray(distance, dtype=float)
        disc = self.v0**2 - 2 * self.a * d
        return np.where(disc >= 0, (self.v0 - np.sqrt(np.maximum(disc, 0.0))) / self.a, np.inf)

    @property
    def constant_speed(self) -> None:
        return None


def test_constant_acceleration_matches_braking_written_out_by_hand() -> None:
    """ConstantAcceleration(a < 0) against the kinematics of uniform deceleration written out above."""
    ref = _Braking(0.0, 20.0, 4.0)  # stops after 5 s and 50 m
    m = ConstantAcceleration(0.0, 20.0, -4.0)
    assert isinstance(m, TrainMotion) and m.constant_speed is None
    t = np.linspace(0.0, 8.0, 33)
    np.testing.assert_allclose(m.position(t), ref.position(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.velocity(t), ref.velocity(t), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(m.acceleration(t), ref.acceleration(t))
    d = np.array([0.0, 10.0, 30.0, 49.999, 50.0])
    np.testing.assert_allclose(m.travel_time(d), ref.travel_time(d), rtol=1e-12, atol=1e-12)
    assert np.isinf(m.travel_time(60.0)) and m.stop_time == 5.0 and m.stop_distance == 50.0
    model = StructureModel.build(SimplySupportedBeam(20.0, NEVES_SECTION, 2.0))
    tm = train_matrices(Train.of(MovingForce(1e4), 1))
    system = CoupledSystem(ReducedStructure(model.reduced(3)), tm, m)  # a changing speed is taken
    kin = system.kinematics(1.0)
    assert kin.v == pytest.approx(16.0) and kin.a == -4.0
