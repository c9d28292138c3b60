"""Wheel unloading, flight intervals and landing forces (fe_frame.post.wheel_unloading) on closed-form histories."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fe_frame.post.wheel_unloading import (
    contact_summary,
    flight_intervals,
    landing_force,
    unloading_ratio,
    wheel_contacts,
)
from fe_frame.results import Result

C_H, D0, AMP, OMEGA = 1e11, 1e-4, 2.5e-4, 2 * np.pi * 10.0  # δ(t) = D0 + AMP·sin(ωt): flies once per period


def hertz_history(dt: float, t_end: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    delta = D0 + AMP * np.sin(OMEGA * t)
    return t, C_H * np.maximum(delta, 0.0) ** 1.5


def exact_flights(t_end: float = 0.25) -> list[tuple[float, float]]:
    """sin(ωt) = −D0/AMP: lift-off at ωt = π + asin(D0/AMP), landing at 2π − asin(D0/AMP), per period."""
    s = math.asin(D0 / AMP)
    out = []
    for k in range(10):
        a, b = (np.pi + s + 2 * np.pi * k) / OMEGA, (2 * np.pi - s + 2 * np.pi * k) / OMEGA
        if a < t_end:
            out.append((a, b if b <= t_end else math.nan))
    return out


def test_flight_intervals_of_a_hertz_force_are_second_order() -> None:
    """Lift-off and landing placed to O(Δt²) by extrapolating δ ∝ F^{2/3} from the contact side.

    Linear extrapolation over the two samples within 2Δt of the crossing errs in δ by at most
    ½·max|δ''|·2Δt·Δt = AMP·ω²·Δt², i.e. in time by AMP·ω·Δt²/|δ'| with |δ'| = ω·√(AMP² − D0²) at
    the crossing. Taking the zero sample itself (first order) would err by up to Δt, 15× the
    bound at Δt = 1 ms.
    """
    bound_per_dt2 = AMP * OMEGA / math.sqrt(AMP**2 - D0**2)
    for dt in (1e-3, 5e-4, 2.5e-4):
        t, f = hertz_history(dt)
        got = flight_intervals(t, f, exponent=1.5)
        exact = exact_flights()
        assert len(got) == len(exact)
        err = max(abs(g - e) for gi, ei in zip(got, exact) for g, e in zip(gi, ei) if math.isfinite(e))
        assert err <= bound_per_dt2 * dt**2, (dt, err)


def test_flight_intervals_of_a_negative_constraint_force() -> None:
    """A force turning negative (constraint model): the crossings of F are interpolated, exact for a linear F."""
    t = np.linspace(0.0, 1.0, 101)
    f = 1e4 * (0.5 - np.abs(t - 0.5)) - 2e3  # zero at t = 0.2 and 0.8, negative outside
    assert flight_intervals(t, f) == [(0.0, pytest.approx(0.2)), (pytest.approx(0.8), math.nan)]


def test_landing_force_is_the_first_peak_after_landing() -> None:
    t, f = hertz_history(1e-3)
    peak = C_H * (D0 + AMP) ** 1.5
    for _, b in exact_flights()[:-1]:
        assert landing_force(t, f, b) == pytest.approx(peak, rel=2e-4)
    assert math.isnan(landing_force(t, f, math.nan))


def test_unloading_ratio_and_summary() -> None:
    t, f = hertz_history(5e-4)
    q0 = C_H * D0**1.5
    assert unloading_ratio(np.array([q0, 0.0, 2 * q0]), q0) == pytest.approx([0.0, 1.0, -1.0])
    n = t.size
    steady = np.full(n, q0)
    r = Result(t=t, point_names=(), displacement=np.zeros((0, n)), velocity=np.zeros((0, n)),
               acceleration=np.zeros((0, n)), vehicle_dof_names=(), vehicle_displacement=np.zeros((0, n)),
               vehicle_velocity=np.zeros((0, n)), vehicle_acceleration=np.zeros((0, n)),
               wheel_names=("w1", "w2"), wheel_x=np.zeros((2, n)), contact_force=np.vstack([steady, f]),
               t_leave=t[-1])
    w1, w2 = wheel_contacts(r, np.array([q0, q0]), 1.5)
    assert w1.flights == () and w1.max_unloading == pytest.approx(0.0)
    assert w2.max_unloading == pytest.approx(1.0) and len(w2.flights) == len(exact_flights())
    closed = [b - a for a, b in exact_flights() if math.isfinite(b)]
    assert w2.flight_time == pytest.approx(sum(closed), rel=1e-3)
    s = contact_summary(r, np.array([q0, q0]), 1.5)
    assert s["max_unloading_wheel"] == "w2" and s["n_flights"] == len(exact_flights())
    assert s["max_landing_force_N"] == pytest.approx(C_H * (D0 + AMP) ** 1.5, rel=1e-3)
    assert [w["wheel"] for w in s["wheels"]] == ["w2"]
    with pytest.raises(ValueError, match="static_loads must have one entry per wheel"):
        wheel_contacts(r, np.array([q0]))
