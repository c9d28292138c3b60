"""The independent wheel-flight model (scenarios.validation.wheel_flight) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import scenarios.validation.wheel_flight as wf
from fe_frame.track.contact import Hertz, LinearPenalty
from fe_frame.track.joints import RailStep
from fe_frame.vehicles.models import GRAVITY, SprungMass
from scenarios.validation.wheel_flight import wheel_flight

#: A wheel under a body on a vanishing spring: in flight it only feels the constant load W.
FREE = SprungMass(Mv=5000.0, kv=1e-9, mw=1000.0)
W = (FREE.Mv + FREE.mw) * GRAVITY
LAW = Hertz(1e11)


def test_ballistic_flight_and_hertz_impact() -> None:
    """After a step down h the wheel falls h − δ₀ under a = W/m_w and lands with v = a·√(2(h − δ₀)/a).

    Its first peak force follows from energy: ½·m·v² + W·δ_m = (2/5)·C_H·δ_m^{5/2}, F = C_H·δ_m^{3/2}.
    Both to 1e-7 (the event location and the integration tolerances, far below the 1 % the
    Exudyn comparison needs).
    """
    h = 2e-3
    step = RailStep(1.0, -h)
    r = wheel_flight(FREE, LAW, step, speed=40.0, x0=0.0, t_end=0.06, kinks=step.kinks())
    d0 = float(LAW.static_compression(W))
    a = W / FREE.mw
    assert r.lift_off[0] == pytest.approx(1.0 / 40.0, abs=1e-12)
    fall = h - d0  # the wheel sat δ₀ deep in the rail; it falls until it just touches the lower rail
    t_fall = math.sqrt(2 * fall / a)
    assert r.landing[0] - r.lift_off[0] == pytest.approx(t_fall, rel=1e-7)
    v = a * t_fall
    dm = brentq(lambda d: 0.4 * LAW.coefficient * d**2.5 - W * d - 0.5 * FREE.mw * v**2, 1e-9, 1e-2, xtol=1e-16)
    assert r.landing_forces[0] == pytest.approx(LAW.coefficient * dm**1.5, rel=1e-7)


def test_linear_penalty_stays_on_and_tolerances_are_converged() -> None:
    """A bilateral law never switches (no lift-off recorded), and halving the tolerances changes nothing."""
    law = LinearPenalty(1e9)
    step = RailStep(1.0, -2e-3)
    r = wheel_flight(FREE, law, step, speed=40.0, x0=0.0, t_end=0.05, kinks=step.kinks())
    assert r.lift_off == () and r.landing == ()
    assert np.min(r.force) < 0.0  # it pulls the wheel down instead
    base = wheel_flight(SprungMass(5000.0, 1e6, 1000.0), LAW, step, speed=40.0, x0=0.0, t_end=0.06,
                        kinks=step.kinks())
    rtol, atol = wf.RTOL, wf.ATOL
    try:
        wf.RTOL, wf.ATOL = rtol / 10, atol / 10
        fine = wheel_flight(SprungMass(5000.0, 1e6, 1000.0), LAW, step, speed=40.0, x0=0.0, t_end=0.06,
                            kinks=step.kinks())
    finally:
        wf.RTOL, wf.ATOL = rtol, atol
    assert np.allclose(base.landing, fine.landing, rtol=0, atol=1e-9)
    assert np.allclose(base.landing_forces, fine.landing_forces, rtol=1e-7)
