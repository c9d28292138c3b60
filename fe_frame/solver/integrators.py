"""Implicit direct integrators for M(t)Ẍ + C(t)Ẋ + K(t)X = f(t) (thesis §2.2, Bathe 1996).

They follow the shape of scipy's ``OdeSolver``: construct with the system, initial state,
``t_bound`` and the step; call `step()` until ``status`` is "finished" (or "failed");
read ``t``, ``X``, ``Xd``, ``Xdd``; counters ``n_steps`` and ``n_solves``. They see only a
system with ``residual(t, X, Xd)`` (= f − CẊ − KX), ``set_coefficients(cc, ck)``,
``solve(t, b)`` (solves (M + cc·C + ck·K)Ẍ = b at time t) and ``initial_acceleration``.

Both are written in acceleration form, so the effective matrix coefficients are constant
for a constant step and the system can factorise its constant part once.
"""

from __future__ import annotations

from typing import ClassVar, Protocol

import numpy as np

from fe_frame._checks import positive
from fe_frame.time_grid import step_count


class SecondOrderSystem(Protocol):
    n: int

    def residual(self, t: float, X: np.ndarray, Xd: np.ndarray) -> np.ndarray: ...
    def set_coefficients(self, cc: float, ck: float) -> None: ...
    def solve(self, t: float, b: np.ndarray) -> np.ndarray: ...
    def initial_acceleration(self, t: float, X: np.ndarray, Xd: np.ndarray) -> np.ndarray: ...


class _ImplicitSolver:
    """Shared driver: fixed step ``dt``, times t_k = t0 + k·dt exactly."""

    name: ClassVar[str] = ""

    def __init__(
        self, system: SecondOrderSystem, t0: float, X0: np.ndarray, Xd0: np.ndarray, t_bound: float, dt: float
    ) -> None:
        positive("dt", dt)
        if t_bound <= t0:
            raise ValueError(f"t_bound = {t_bound} s must exceed t0 = {t0} s")
        self.system = system
        self.t0 = float(t0)
        self.dt = float(dt)
        self.n_total = step_count(t_bound - t0, dt)
        self.t_bound = self.t0 + self.n_total * self.dt
        self.X = np.array(X0, dtype=float)
        self.Xd = np.array(Xd0, dtype=float)
        self.Xdd = system.initial_acceleration(self.t0, self.X, self.Xd)
        self.t = self.t0
        self.n_steps = 0
        self.n_solves = 1
        self.status = "running"
        self._setup()

    def _setup(self) -> None:
        raise NotImplementedError

    def step(self) -> str | None:
        """Advance one step; returns an error message when the step failed, else None."""
        if self.status != "running":
            raise RuntimeError(f"attempt to step a solver whose status is {self.status!r}")
        try:
            self._advance()
        except (np.linalg.LinAlgError, FloatingPointError, RuntimeError) as exc:
            self.status = "failed"
            return f"{self.name} step {self.n_steps + 1} at t = {self.t:.6g} s failed: {exc}"
        if not (np.all(np.isfinite(self.X)) and np.all(np.isfinite(self.Xdd))):
            self.status = "failed"
            return f"{self.name} produced non-finite values at t = {self.t:.6g} s"
        self.n_steps += 1
        self.n_solves += 1
        self.t = self.t0 + self.n_steps * self.dt
        if self.n_steps >= self.n_total:
            self.status = "finished"
        return None


class Newmark(_ImplicitSolver):
    """Newmark's method; default β = 1/4, γ = 1/2 (constant average acceleration, thesis's α, δ)."""

    name = "Newmark"

    def __init__(self, system, t0, X0, Xd0, t_bound, dt, *, beta: float = 0.25, gamma: float = 0.5) -> None:  # noqa: ANN001
        if not (0.0 <= beta <= 0.5 and 0.0 <= gamma <= 1.0):
            raise ValueError(f"Newmark needs 0 <= beta <= 0.5 and 0 <= gamma <= 1, got beta={beta}, gamma={gamma}")
        self.beta = float(beta)
        self.gamma = float(gamma)
        super().__init__(system, t0, X0, Xd0, t_bound, dt)

    def _setup(self) -> None:
        self.system.set_coefficients(self.gamma * self.dt, self.beta * self.dt**2)
        if hasattr(self.system, "set_time_grid"):
            self.system.set_time_grid(self.t0, self.dt, (0.0,), self.n_total)

    def _advance(self) -> None:
        h, b, g = self.dt, self.beta, self.gamma
        u_p = self.X + h * self.Xd + (0.5 - b) * h**2 * self.Xdd
        v_p = self.Xd + (1.0 - g) * h * self.Xdd
        t1 = self.t0 + (self.n_steps + 1) * h
        a1 = self.system.solve(t1, self.system.residual(t1, u_p, v_p))
        self.X = u_p + b * h**2 * a1
        self.Xd = v_p + g * h * a1
        self.Xdd = a1


class WilsonTheta(_ImplicitSolver):
    """Wilson-θ (linear acceleration over θ·Δt); θ = 1.4 as in the thesis (§2.2.2).

    The equation of motion is enforced at t + θΔt with the loads and positions evaluated
    there (for moving loads that is exact, where Bathe extrapolates the load vector).
    """

    name = "Wilson-theta"

    def __init__(self, system, t0, X0, Xd0, t_bound, dt, *, theta: float = 1.4) -> None:  # noqa: ANN001
        if theta < 1.0:
            raise ValueError(f"Wilson theta must be >= 1 (>= 1.37 for unconditional stability), got {theta}")
        self.theta = float(theta)
        super().__init__(system, t0, X0, Xd0, t_bound, dt)

    def _setup(self) -> None:
        tau = self.theta * self.dt
        self.system.set_coefficients(tau / 2.0, tau**2 / 6.0)
        if hasattr(self.system, "set_time_grid"):
            # equilibrium at t + θΔt, states recorded at the step ends
            self.system.set_time_grid(self.t0, self.dt, (0.0, self.theta % 1.0), self.n_total)

    def _advance(self) -> None:
        h, th = self.dt, self.theta
        tau = th * h
        u_p = self.X + tau * self.Xd + tau**2 / 3.0 * self.Xdd
        v_p = self.Xd + tau / 2.0 * self.Xdd
        t_theta = self.t0 + (self.n_steps + th) * h
        a_theta = self.system.solve(t_theta, self.system.residual(t_theta, u_p, v_p))
        a1 = self.Xdd + (a_theta - self.Xdd) / th
        self.X = self.X + h * self.Xd + h**2 / 6.0 * (a1 + 2.0 * self.Xdd)
        self.Xd = self.Xd + h / 2.0 * (self.Xdd + a1)
        self.Xdd = a1


INTEGRATORS = {"newmark": Newmark, "wilson": WilsonTheta}
