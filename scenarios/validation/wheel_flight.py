"""An independent small model of a wheel leaving a rigid rail: the check of the Exudyn contact models.

A sprung mass on a wheel (`fe_frame.vehicles.models.SprungMass`: body M on a spring k_s and
damper c_s over a wheel m_w) runs at speed V over a rigid rail of profile r(x) (a step or
a dipped joint, `fe_frame.track.joints`), the wheel pressing on it through a contact law
of `fe_frame.track.contact` (Hertz or linear penalty). Coordinates are measured from static
equilibrium on a level rail, as in the back ends; the weight W = (M + m_w)·g acts on the
wheel as a constant load (the suspension's pre-load plus the wheel's own weight):

    m_w·ÿ_w = F(δ, δ̇) − W + k_s·(y_b − y_w) + c_s·(ẏ_b − ẏ_w)
    M·ÿ_b   = −k_s·(y_b − y_w) − c_s·(ẏ_b − ẏ_w)
    δ = δ₀ + r(x₀ + V·t) − y_w,   δ̇ = V·r'(x) − ẏ_w,   F(δ₀) = W.

It shares nothing with Exudyn: `scipy.integrate.solve_ivp` (DOP853, rtol 1e-11) integrates
it piece by piece between the profile's kinks and the contact switches δ = 0, found as
terminal events, so that every piece has a smooth right-hand side (flight: F = 0; contact:
the law). The landing force is the value of F at the event δ̇ = 0 (maximum compression)
after each landing, exact for a law that grows with δ; with Hunt–Crossley damping (which the
law may carry) contact means F > 0 and the landing force is F at dF/dt = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from fe_frame.track.contact import Hertz, LinearPenalty
from fe_frame.vehicles.models import GRAVITY, SprungMass

#: solve_ivp tolerances: far below the 1 % the comparison asks for (checked by halving them).
RTOL, ATOL = 1e-11, 1e-15


@dataclass(frozen=True)
class WheelFlight:
    """What the small model found.

    Attributes
    ----------
    lift_off, landing : tuple of float
        Times [s] of every lift-off and landing (δ crossing zero).
    landing_forces : tuple of float
        Contact force [N] at the first maximum compression after each landing.
    t, state, force : ndarray
        Dense output: times (n,), states (4, n) = (y_w, ẏ_w, y_b, ẏ_b) [m, m/s], F (n,) [N].
    """

    lift_off: tuple[float, ...]
    landing: tuple[float, ...]
    landing_forces: tuple[float, ...]
    t: np.ndarray = field(repr=False)
    state: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)


def wheel_flight(vehicle: SprungMass, law: Hertz | LinearPenalty, profile, *, speed: float, x0: float,  # noqa: ANN001
                 t_end: float, kinks: tuple[float, ...] = (), samples: int = 4001) -> WheelFlight:
    """Integrate the wheel of ``vehicle`` over ``profile`` from t = 0 (at x₀ [m]) to ``t_end`` [s].

    Parameters
    ----------
    vehicle : SprungMass
        Body Mv, spring kv, damper cv, wheel mw (> 0: a free wheel needs a mass).
    law : Hertz or LinearPenalty
    profile : callable r(x, derivative)
        Rigid rail [m]; smooth between ``kinks`` (x [m]).
    speed : float
        V [m/s].
    samples : int
        Points of the dense output.
    """
    if vehicle.mw <= 0:
        raise ValueError(f"SprungMass.mw must be > 0 for a wheel that can fly, got {vehicle.mw!r}")
    M, m, k, c = vehicle.Mv, vehicle.mw, vehicle.kv, vehicle.cv
    W = (M + m) * GRAVITY
    d0 = float(law.static_compression(W))
    V = float(speed)

    piece = [0.0, t_end]  # the rail is read strictly inside the current piece, so that a step or kink
    # at its end is not seen by the last stage of the step that ends there (1e-12 s moves r by < 1e-13 m).

    def compression(t: float, s: np.ndarray) -> tuple[float, float]:
        x = x0 + V * min(max(t, piece[0] + 1e-12), piece[1] - 1e-12)
        return d0 + float(profile(x, 0)) - s[0], V * float(profile(x, 1)) - s[1]

    def rhs(contact: bool):  # noqa: ANN202
        def f(t: float, s: np.ndarray) -> list[float]:
            d, dd = compression(t, s)
            F = float(law.force(d, dd)) if contact else 0.0
            spring = k * (s[2] - s[0]) + c * (s[3] - s[1])
            return [s[1], (F - W + spring) / m, s[3], -spring / M]
        return f

    chi = law.damping if isinstance(law, Hertz) else 0.0

    def gap_event(direction: float):  # noqa: ANN202
        # The wheel carries load where F > 0: δ > 0 and, with Hunt–Crossley damping, 1 + χ·δ̇ > 0.
        # The switching function δ·(1 + χ·δ̇) for δ > 0 (δ otherwise) has the sign of F and is
        # continuous. Directed, so that a piece starting at the switch does not stop at once.
        def gap(t: float, s: np.ndarray) -> float:
            d, dd = compression(t, s)
            return d * (1.0 + chi * dd) if d > 0.0 else d

        gap.terminal = True
        gap.direction = direction
        return gap

    def rate(t: float, s: np.ndarray) -> float:
        # dF/dt = ∂F/∂δ·δ̇ + ∂F/∂δ̇·δ̈ (δ̈ = V²·r'' − ÿ_w); from + to −: the force peaks.
        d, dd = compression(t, s)
        if not chi or not isinstance(law, Hertz):
            return dd
        x = x0 + V * min(max(t, piece[0] + 1e-12), piece[1] - 1e-12)
        ddd = V**2 * float(profile(x, 2)) - rhs(True)(t, s)[1]
        kt, ct = law.tangent(d, dd)
        return float(kt * dd + ct * ddd)

    rate.direction = -1.0

    breaks = sorted({0.0, t_end, *[(xk - x0) / V for xk in kinks if 0.0 < (xk - x0) / V < t_end]})
    s = np.zeros(4)
    t = 0.0
    contact = True
    lift, land, peaks, pieces = [], [], [], []
    waiting_peak = False
    switched = False
    while t < t_end - 1e-15:
        t_stop = next(b for b in breaks if b > t + 1e-15)
        piece[:] = [t, t_stop]
        if not switched and isinstance(law, Hertz):
            # A new piece of rail: which side of δ = 0 it starts on (at a step the rail leaves at once).
            d, dd = compression(t, s)
            now = (d > 0.0 and 1.0 + chi * dd > 0.0) or (d == 0.0 and dd > 0.0)
            if now != contact:
                (land if now else lift).append(t)
                waiting_peak = now
                contact = now
        if isinstance(law, LinearPenalty):
            events = [gap_event(0.0), rate]  # bilateral: δ = 0 is no switch (gap non-terminal below)
            events[0].terminal = False
        else:
            events = [gap_event(-1.0), rate] if contact else [gap_event(1.0)]
        sol = solve_ivp(rhs(contact), (t, t_stop), s, method="DOP853", rtol=RTOL, atol=ATOL, events=events,
                        dense_output=True)
        if sol.status == -1:
            raise RuntimeError(f"solve_ivp failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        pieces.append(sol)
        if contact and len(sol.t_events) > 1 and sol.t_events[1].size and waiting_peak:
            te, ye = sol.t_events[1][0], sol.y_events[1][0]
            peaks.append(float(law.force(*compression(te, ye))))
            waiting_peak = False
        s, t = sol.y[:, -1].copy(), float(sol.t[-1])
        switched = sol.status == 1
        if switched:  # δ = 0 (Hertz): switch side; the directed events keep the next piece from re-firing
            contact = not contact
            (land if contact else lift).append(t)
            waiting_peak = contact
    tt = np.linspace(0.0, t_end, samples)
    state = np.empty((4, tt.size))
    for p in pieces:
        sel = (tt >= p.t[0]) & (tt <= p.t[-1])
        state[:, sel] = p.sol(tt[sel])
    x = x0 + V * tt
    delta = d0 + profile(x, 0) - state[0]
    rate_ = V * profile(x, 1) - state[1]
    force = np.where(delta > 0, law.force(delta, rate_), 0.0) if isinstance(law, Hertz) else law.force(delta, rate_)
    while len(peaks) < len(land):
        peaks.append(math.nan)
    return WheelFlight(tuple(lift), tuple(land), tuple(peaks), tt, state, np.asarray(force, dtype=float))
