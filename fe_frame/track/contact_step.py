"""The time step a wheel on a contact spring needs: its contact frequency, and what dt resolves it.

A free wheel (contact models "linear" and "hertz") is a mass m_w on the contact spring. Linearised
at a contact force F, the spring has the stiffness k(F) = ∂F/∂δ (the law's ``linearised_stiffness``:
k for the linear penalty, 1.5·C_H^{2/3}·F^{1/3} for Hertz), and the wheel vibrates on it at

    f_c = √(k(F)/m_w) / 2π,

the suspension above it being far softer (≈ 1e6 N/m against ≈ 1e9 N/m). Measured against this in
the wheel-flight validation (`scenarios.validation.wheel_flight`): a 1.8 t wheelset under 135 kN on
C_H = 1e11 N/m^1.5 vibrates at ≈ 150 Hz, and a landing at 3 MN stiffens its spring 2.8-fold.

Two bounds on ω·dt (ω = 2π·f_c), for the second-order integrators of both back ends:

* `RESOLVED` = 1 (2π ≈ 6.3 steps per period): their period error (ω·dt)²/12 stays below 8 %;
  beyond, flight times, landing instants and landing forces depend on dt (measured: landing forces
  of 5.9 MN at dt = 1 ms and 6.7 MN at 0.1 ms on a 5 mm / 3 m rail);
* `NYQUIST` = π (2 steps per period): beyond, the step cannot represent the oscillation at all.

Which is refused and which is warned about: a wheel that may leave the rail (a unilateral law,
`fe_frame.track.contact_law.is_unilateral`) flies and lands on this spring, so a step beyond
`NYQUIST` at the static load is refused (`fe_frame.scenario.Scenario`) and one beyond `RESOLVED` is
warned about, at the static load and at the largest force of the run
(`fe_frame.post.plausibility.assess`). A bilateral penalty never lets the wheel go: its spring is a
regularisation of the constraint, and the numerical damping of the generalised-α scheme removes
the unresolved spring mode (measured: k = 1e11 N/m on a 450 kg wheel at ω·dt = 1.5 stays within
1.4e-4 of the constraint), so it is neither refused nor warned about.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fe_frame.track.contact_law import is_unilateral
from fe_frame.vehicles.train import TrainMatrices

#: ω·dt up to which a wheel on its contact spring counts as resolved (period error < 8 %).
RESOLVED = 1.0
#: ω·dt = π: two steps per period, the step's Nyquist frequency.
NYQUIST = math.pi


@dataclass(frozen=True)
class ContactFrequency:
    """One wheel on its contact spring, linearised at a contact force.

    Attributes
    ----------
    wheel : str
    mass : float
        m_w [kg].
    force : float
        Contact force the spring is linearised at [N].
    stiffness : float
        k(F) [N/m].
    """

    wheel: str
    mass: float
    force: float
    stiffness: float

    @property
    def omega(self) -> float:
        """ω = √(k/m_w) [rad/s]."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2.0 * math.pi)

    def steps_per_period(self, dt: float) -> float:
        return 2.0 * math.pi / (self.omega * dt)

    def dt_max(self, bound: float = RESOLVED) -> float:
        """The largest dt [s] with ω·dt ≤ ``bound``."""
        return bound / self.omega

    def describe(self, dt: float) -> str:
        """"car1.wheel1 (m_w = 1780 kg on k = 1.66e+09 N/m at 134.8 kN): 153 Hz, 1.3 steps of dt = 0.005 s"."""
        return (f"{self.wheel} (m_w = {self.mass:.4g} kg on k = {self.stiffness:.3g} N/m at {self.force / 1e3:.4g} kN)"
                f": {self.frequency_hz:.4g} Hz, {self.steps_per_period(dt):.2g} steps of dt = {dt:g} s per period")


def stiffest_wheel(law: object, train: TrainMatrices, forces: np.ndarray | None = None) -> ContactFrequency | None:
    """The wheel of highest contact frequency, its spring linearised at ``forces`` (n_w,) [N] (default:
    the static loads); None when ``law`` has no contact spring (``linearised_stiffness``) or no wheel has mass."""
    stiffness = getattr(law, "linearised_stiffness", None)
    if stiffness is None:
        return None
    F = np.asarray(train.static_loads if forces is None else forces, dtype=float)
    m = np.asarray(train.m_w, dtype=float)
    ok = (m > 0.0) & (F > 0.0) & np.isfinite(F)
    if not np.any(ok):
        return None
    k = np.zeros_like(F)
    k[ok] = np.asarray(stiffness(F[ok]), dtype=float)
    omega2 = np.where(ok, k / np.where(ok, m, 1.0), -np.inf)
    i = int(np.argmax(omega2))
    return ContactFrequency(train.wheel_names[i], float(m[i]), float(F[i]), float(k[i]))


def check_contact_step(law: object, train: TrainMatrices, dt: float, *, field: str = "Scenario.dt") -> None:
    """Refuse a step beyond `NYQUIST` for the stiffest wheel at its static load, if it may fly (module docstring)."""
    if not is_unilateral(law):
        return
    c = stiffest_wheel(law, train)
    if c is not None and c.omega * dt > NYQUIST:
        raise ValueError(
            f"{field} = {dt:g} s does not resolve the wheels on their {law.model} contact springs: {c.describe(dt)}; "  # type: ignore[attr-defined]
            f"fewer than 2 steps per period cannot represent a flight or a landing: use dt <= {c.dt_max():.3g} s "
            f"(ω·dt <= {RESOLVED:g}, {2 * math.pi / RESOLVED:.1f} steps per period)")


def contact_step_warnings(law: object, train: TrainMatrices, dt: float, peak_forces: np.ndarray | None = None
                          ) -> list[str]:
    """Warnings when dt does not resolve (ω·dt > `RESOLVED`) the stiffest wheel at its static load, or at the
    largest contact forces of the run ``peak_forces`` (n_w,) [N], for a law whose wheels may fly."""
    if not is_unilateral(law):
        return []
    out = []
    c = stiffest_wheel(law, train)
    if c is not None and c.omega * dt > RESOLVED:
        out.append(f"dt = {dt:g} s does not resolve the wheels on their contact springs at the static load: "
                   f"{c.describe(dt)}; flights and contact forces depend on dt: use dt <= {c.dt_max():.3g} s")
    if peak_forces is not None:
        p = stiffest_wheel(law, train, peak_forces)
        if p is not None and p.omega * dt > RESOLVED and (c is None or p.omega > c.omega * (1 + 1e-9)):
            out.append(f"the largest contact force stiffens the contact spring: {p.describe(dt)}; landing forces "
                       f"are not converged in dt: use dt <= {p.dt_max():.3g} s, or compare with a run at dt/2 "
                       "(vsi run --verify-step)")
    return out
