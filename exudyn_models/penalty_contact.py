"""Wheels as free masses on a contact spring: the linear penalty and the unilateral Hertz contact.

Where `exudyn_models.contact.WheelRailContact` holds each wheel on the rail by a
constraint, here each wheel is a free mass pressed on the rail by the contact law of the
scenario (`fe_frame.track.contact`): with δ_i the compression of wheel i,

    δ_i = δ₀_i + G(x_i)·q + r(x_i) − y_i,   δ̇_i = G·q̇ + V·G'·q + V·r'(x_i) − ẏ_i,

the upward force F_i = F(δ_i, δ̇_i) acts on the wheel and −F_i on the deck at x_i
(generalised force −G(x_i)ᵀ F_i on the modal coordinates); G is the deck interpolation row
(zero off the deck: the rigid approach track), r the rail profile, δ₀ the static compression
under the static wheel load W_i, which acts on the wheel as a constant load −W_i (the
suspension pre-load plus the wheel's weight; coordinates from static equilibrium, no
gravity in the model, as in `exudyn_models.vehicles`). At rest on a level rigid rail
F_i = W_i and everything balances.

All wheels share one `ObjectGenericODE2` over (q, y) with a force user function and its
analytic Jacobian: −(f_q·∂f/∂(q, y) + f_v·∂f/∂(q̇, ẏ)) with f = B·F, B = [−Gᵀ; I], so the
Newton matrix gets f_q·B·diag(∂F/∂δ)·Bᵀ + f_v·B·diag(∂F/∂δ̇)·Bᵀ (and the small V·G' term
of the damper). The rows G, G' and the rail terms are computed in blocks of steps before
the run needs them and written for each step by the PreStep function (for the step's end,
the time the generalised-α residual is evaluated at).

Contact and flight need no switching logic: the Hertz force C_H·δ^{3/2} and its tangent
(3/2)·C_H·δ^{1/2} vanish continuously at δ = 0, so Newton sees a C¹ residual and converges
through lift-off and landing without Exudyn's discontinuous iteration (which
`ObjectContactCoordinate` needs for its active set; measured against this in
benchmarks/bench_contact_mechanisms.py). The linear penalty is bilateral (never leaves).
"""

from __future__ import annotations

import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.contact import BLOCK, DeckRows
from exudyn_models.modal_body import ModalBody, matrix_container
from exudyn_models.vehicles import TrainBodies
from fe_frame.reduction.reduced_model import ReducedModel
from fe_frame.track.contact import Hertz, LinearPenalty
from fe_frame.track.irregularity import Irregularity


class PenaltyContact:
    """The contact springs and deck loads of one train on one reduced structure.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, before `Assemble`.
    modal : ModalBody
    reduced : ReducedModel
    bodies : TrainBodies
        Wheels with ``wheel_node`` ≥ 0 get a contact spring; moving-force axles load the deck directly.
    irregularity : callable r(x, derivative) or None
    law : LinearPenalty or Hertz
    """

    constraint = "penalty"  # reported as the back end's constraint mode

    def __init__(self, mbs: exu.MainSystem, modal: ModalBody, reduced: ReducedModel, bodies: TrainBodies,
                 irregularity: Irregularity | None, law: LinearPenalty | Hertz) -> None:
        if not isinstance(law, (LinearPenalty, Hertz)):
            raise ValueError(f"PenaltyContact needs a LinearPenalty or Hertz law, got {law!r}")
        self.mbs, self.modal, self.reduced, self.bodies = mbs, modal, reduced, bodies
        self.irregularity, self.law = irregularity, law
        self.deck_rows = DeckRows(reduced)
        self.wheels = np.flatnonzero(bodies.contact)
        self.n_c = 0  # no constraint rows (the back end's Lagrange-multiplier sensor is not needed)
        self.n = int(self.wheels.size)
        self.static_loads = np.asarray(bodies.static_loads, dtype=float)[self.wheels]
        self.delta0 = np.asarray(law.static_compression(self.static_loads), dtype=float)
        self.damped = isinstance(law, LinearPenalty) and law.damping > 0.0
        r = modal.n
        self.object = -1
        if self.n:
            nodes = [modal.node] + [int(k) for k in bodies.wheel_node[self.wheels]]
            self.object = mbs.AddObject(eii.ObjectGenericODE2(
                nodeNumbers=nodes, massMatrix=matrix_container(np.zeros((r + self.n, r + self.n))),
                forceUserFunction=self._force_uf, jacobianUserFunction=self._jacobian_uf, name="wheel-rail springs"))
            for i, node in enumerate(bodies.wheel_node[self.wheels]):
                marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=int(node), coordinate=0))
                mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=-float(self.static_loads[i])))
        self._G = np.zeros((self.n, r))
        self._Gx = np.zeros((self.n, r))
        self._off = np.zeros(self.n)
        self._off_rate = np.zeros(self.n)
        self._f = np.zeros(r + self.n)
        self._jac = np.zeros((r + self.n, r + self.n))
        self.speed = self.x_lead0 = 0.0
        self.dt, self.n_steps = 1.0, 0
        self.error: BaseException | None = None
        self.n_reseats = 0
        self.initial_force_correction = np.zeros(0)
        self.timers = dict.fromkeys(("pre_step", "force_function", "jacobian_function"), 0.0)

    # -- kinematics ---------------------------------------------------------------------
    def wheel_x(self, t: np.ndarray | float) -> np.ndarray:
        """Wheel positions along the deck [m], shape (n_t, n_w) for times t (n_t,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self.x_lead0 + self.speed * t[:, None] - self.bodies.wheel_s[None, :]

    def _rail(self, x: np.ndarray, derivative: int) -> np.ndarray:
        if self.irregularity is None:
            return np.zeros_like(x)
        return np.asarray(self.irregularity(x, derivative), dtype=float)

    def rows(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Deck rows G and G' = dG/dx at wheel positions x (..., n_w), shape (..., n_w, r); zero off the deck."""
        x = np.asarray(x, dtype=float)
        on = self.reduced.deck.on_deck(x)
        G = np.zeros(x.shape + (self.modal.n,))
        Gx = np.zeros_like(G)
        if np.any(on):
            R = self.deck_rows(x[on], 2)
            G[on], Gx[on] = R[0], R[1]
        return G, Gx

    def _fill(self, block: int) -> None:
        k = np.arange(block * BLOCK, min((block + 1) * BLOCK, self.n_steps + 1))
        x = self.wheel_x(k * self.dt)  # (b, n_w)
        G, Gx = self.rows(x)
        moving = ~self.bodies.contact
        # Moving-force axles load the deck directly; the wheels' loads come through their springs.
        self._force = -np.tensordot(G[:, moving], self.bodies.static_loads[moving], axes=([1], [0]))  # (b, r)
        xc = x[:, self.wheels]
        self._rows, self._rows_x = G[:, self.wheels], Gx[:, self.wheels]
        self._offsets = self.delta0 + self._rail(xc, 0)
        self._offset_rates = self.speed * self._rail(xc, 1)
        self._block = block

    def _apply(self, k: int) -> None:
        block, j = divmod(k, BLOCK)
        if block != self._block:
            self._fill(block)
        self.mbs.SetObjectParameter(self.modal.object, "forceVector", self._force[j])
        self._G, self._Gx = self._rows[j], self._rows_x[j]
        self._off, self._off_rate = self._offsets[j], self._offset_rates[j]

    # -- the contact law in Exudyn ---------------------------------------------------------
    def compression(self, q: np.ndarray, y: np.ndarray, qd: np.ndarray,
                    yd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(δ, δ̇) [m, m/s] of the contact wheels for the current step's rows."""
        delta = self._off + self._G @ q - y
        rate = self._off_rate + self._G @ qd - yd
        if self.damped:
            rate = rate + self.speed * (self._Gx @ q)
        return delta, rate

    def _force_uf(self, mbs, t, item, q, q_t):  # noqa: ANN001, ANN202
        """Generalised contact forces [−Gᵀ F; F] (Exudyn forceUserFunction of the spring object)."""
        t0 = time.perf_counter()
        X, Xd = np.asarray(q), np.asarray(q_t)
        r = self.modal.n
        F = self.law.force(*self.compression(X[:r], X[r:], Xd[:r], Xd[r:]))
        f = self._f
        f[:r] = -(F @ self._G)
        f[r:] = F
        self.timers["force_function"] += time.perf_counter() - t0
        return f

    def _jacobian_uf(self, mbs, t, item, q, q_t, f_q, f_v):  # noqa: ANN001, ANN202
        """−(f_q·∂f/∂X + f_v·∂f/∂Ẋ) of f = B·F(δ, δ̇), B = [−Gᵀ; I], ∂δ/∂X = ∂δ̇/∂Ẋ = −Bᵀ."""
        t0 = time.perf_counter()
        X = np.asarray(q)
        r = self.modal.n
        delta, _ = self.compression(X[:r], X[r:], np.zeros(r), np.zeros(self.n))
        kt, ct = self.law.tangent(delta)
        B = np.vstack([-self._G.T, np.eye(self.n)])  # (r + n, n)
        J = B @ ((f_q * kt + f_v * ct)[:, None] * B.T)
        if self.damped:
            J[:, :r] -= f_q * B @ (ct[:, None] * self.speed * self._Gx)
        self.timers["jacobian_function"] += time.perf_counter() - t0
        return J

    # -- run set-up -----------------------------------------------------------------------
    def configure(self, speed: float, x_lead0: float, dt: float, n_steps: int) -> None:
        """Set a run's kinematics, the t = 0 rows and loads and the wheels' initial states.

        The structure starts undeformed at rest, each wheel at its static compression on the
        rail: y = r(x), ẏ = V·r'(x), so F = W at t = 0 on a level rail.
        """
        self.speed, self.x_lead0, self.dt, self.n_steps = float(speed), float(x_lead0), float(dt), int(n_steps)
        self.error = None
        self.timers = dict.fromkeys(self.timers, 0.0)
        self._block = -1
        self._apply(0)
        x0 = self.wheel_x(0.0)[0, self.wheels]
        y0, v0 = self._rail(x0, 0), self.speed * self._rail(x0, 1)
        for i, node in enumerate(self.bodies.wheel_node[self.wheels]):
            self.mbs.SetNodeParameter(int(node), "initialCoordinates", [float(y0[i])])
            self.mbs.SetNodeParameter(int(node), "initialVelocities", [float(v0[i])])

    def after_assemble(self) -> None:
        """Nothing to look up: the springs need no global indices."""

    def pre_step(self, mbs: exu.MainSystem, t: float) -> bool:
        """Exudyn PreStep user function: the rows of the coming step's end ``t``; returns True."""
        t0 = time.perf_counter()
        try:
            k = int(round(t / self.dt))
            if abs(t - k * self.dt) > 1e-6 * self.dt or not 1 <= k <= self.n_steps:
                raise RuntimeError(f"PreStep at t = {t!r} s is off the time grid k·{self.dt} s, k = 1 … {self.n_steps}")
            self._apply(k)
            self.timers["pre_step"] += time.perf_counter() - t0
            return True
        except Exception as exc:  # noqa: BLE001 - re-raised by the back end after the solver returns
            self.error = exc
            return False

    # -- results ----------------------------------------------------------------------------
    def contact_forces(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray, y: np.ndarray,
                       yd: np.ndarray) -> np.ndarray:
        """Upward rail force on the contact wheels [N], (n, n_t), from recorded states.

        ``q``, ``qd`` (r, n_t) modal coordinates and velocities; ``y``, ``yd`` (n, n_t) wheel
        displacements and velocities at times ``t`` (n_t,). The law is evaluated exactly as in
        the user function (Hertz: exactly zero in flight).
        """
        x = self.wheel_x(t)[:, self.wheels]  # (n_t, n)
        G, Gx = self.rows(x)
        delta = self.delta0[:, None] + self._rail(x, 0).T + np.einsum("tnr,rt->nt", G, q) - y
        rate = self.speed * self._rail(x, 1).T + np.einsum("tnr,rt->nt", G, qd) - yd
        if self.damped:
            rate = rate + self.speed * np.einsum("tnr,rt->nt", Gx, q)
        return np.asarray(self.law.force(delta, rate), dtype=float)
