"""Wheel–rail contact: time-varying point constraints between the wheels and the modal body.

Every wheel that is a body is held on the rail by one row of a single
`ObjectConnectorCoordinateVector` between the modal coordinates q (marker 0) and the
wheel coordinates y (marker 1):

    y_i − G(x_i(t))·q − r(x_i(t)) = 0,      x_i(t) = x_lead0 + V·t − s_i,

with G the deck interpolation rows (zero for a wheel off the deck: the rigid approach
track) and r the rail irregularity. A PreStep user function sets, for the end of the
coming step, the rows G, the offsets r(x_i) and the deck load vector −Σ W_i·G(x_i)ᵀ
(static wheel loads and moving forces) on the modal body; the rows are computed for
blocks of steps at once. The rows reach the connector either as its ``scalingMarker0``
(X1·q1 − X0·q0 − v_off = 0 with X1 = I, X0 = G, v_off = r) or through a constraint user
function and its Jacobian [−G, I] (`ConstraintMode`). The Lagrange multiplier λ_i is the
dynamic part of the downward force on the rail: the upward rail force on wheel i is
W_i − λ_i.

Changes of rail piece are treated as the reference back end treats them
(fe_frame.solver.coupled), where a wheel's motion is whatever the rail prescribes at each
instant. The rail is piecewise smooth: the approach track before the deck, one cubic per
deck element, the track after it. Where a wheel passes from one piece to the next its
prescribed height (deck-end settlement of a frame), slope (deck-end rotation) or
curvature (Hermite elements: w'' jumps at nodes) jumps. An index-3 constraint alone turns
these into an impulse m·Δẏ (and c·Δy in the damper) within one step and a ringing of λ
that ρ∞ = 0.9 damps only slowly (measured without this treatment: contact-force peaks
309 % off the reference for cars on a beam; with it only at the deck ends, still 0.77 %
on the cracked frame, where the curvature jumps at the crack element's nodes). So in the
PreStep of the step in which a wheel changes piece, its start-of-step state is moved by
the jump between the two pieces' motions, extended smoothly back to the start of the
step, in the form generalised-α's own state takes and with a correction for its
algorithmic acceleration, which Exudyn keeps internally and Python cannot set (see
`WheelRailContact._reseat`). The same re-seating at the first step supplies the
V²·r''(x) term of the initial wheel accelerations that Exudyn's initial-acceleration
solve leaves out (it imposes C_q·q̈ = 0).
"""

from __future__ import annotations

import time
from typing import Literal

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.modal_body import ModalBody, matrix_container, zero_jacobian
from exudyn_models.vehicles import TrainBodies
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.elements import hermite
from fe_frame.reduction.reduced_model import ReducedModel
from fe_frame.track.irregularity import Irregularity

#: Steps whose constraint rows are computed together (memory BLOCK × n_w × r floats).
BLOCK = 256

#: How the constraint rows reach Exudyn: "scaling" writes them into the connector's
#: ``scalingMarker0`` each step (no Python inside Newton); "user-function" keeps them in
#: Python and gives Exudyn the constraint and its Jacobian by user functions. Exudyn 1.13
#: multiplies ``scalingMarker0`` (n_c × r) by its marker's r × r identity Jacobian at every
#: residual, O(n_c·r²): ≈1.5 ms per step at r = 200, n_c = 20 (measured), against a few
#: Python calls for the user functions.
ConstraintMode = Literal["scaling", "user-function"]
CONSTRAINT_MODES: tuple[str, ...] = ("scaling", "user-function")


class DeckRows:
    """Interpolation rows of the deck in reduced coordinates: w^(d)(x) = R[d] @ q.

    Within deck element e the deflection is a cubic in ξ = (x − x_e)/L_e; its power
    coefficients in reduced coordinates, P[e] (4 × r), are set up once from
    `fe_frame.fem.elements.hermite` (sampled at four ξ, which fixes a cubic) and the basis at
    the element's four DOFs (u_y, θ at both ends; zero where fixed). A row is then
    Σ_p (ξ^p)^(d) / L^d · P[e, p]: no shape-function evaluation per call, which mattered
    (fe_frame's vectorised `hermite` took ≈0.1 ms per call here even for a few points).

    Parameters
    ----------
    reduced : ReducedModel
    """

    def __init__(self, reduced: ReducedModel) -> None:
        deck = reduced.deck
        self.deck = deck
        dofs = deck.dofs
        basis = np.where((dofs >= 0)[..., None], reduced.basis[np.where(dofs >= 0, dofs, 0)], 0.0)  # (n_e, 4, r)
        self.length = np.diff(deck.x_start)  # (n_e,)
        xi = np.linspace(0.0, 1.0, 4)
        xi_e, L_e = np.broadcast_arrays(xi[None, :], self.length[:, None])  # hermite wants equal shapes
        N = hermite(xi_e, L_e)[0]  # (n_e, 4 samples, 4 functions)
        C = np.linalg.solve(np.vander(xi, 4, increasing=True)[None], N)  # (n_e, 4 powers, 4 functions)
        self.power_basis = np.einsum("epj,ejr->epr", C, basis)  # (n_e, 4 powers, r)

    def _powers(self, x: np.ndarray, element: np.ndarray | None, n_derivatives: int):  # noqa: ANN202
        deck = self.deck
        x = np.atleast_1d(np.asarray(x, dtype=float))
        k = deck_branch(deck, x) if element is None else np.asarray(element, dtype=int)
        k = np.clip(k, 0, deck.elements.size - 1)
        L = self.length[k]
        t = (x - deck.x_start[k]) / L
        one, zero = np.ones_like(t), np.zeros_like(t)
        pw = [np.stack([one, t, t**2, t**3], -1),
              np.stack([zero, one, 2 * t, 3 * t**2], -1) / L[:, None],
              np.stack([zero, zero, 2 * one, 6 * t], -1) / L[:, None] ** 2,
              np.stack([zero, zero, zero, 6 * one], -1) / L[:, None] ** 3]
        return k, np.stack(pw[:n_derivatives])  # (d, p, 4)

    def __call__(self, x: np.ndarray, n_derivatives: int = 3, element: np.ndarray | None = None) -> np.ndarray:
        """Rows of w, w', … (``n_derivatives`` ≤ 4 of them) at points x, shape (n_derivatives, n_points, r).

        Each point uses the cubic of deck element ``element`` (positions in ``deck.elements``),
        by default the element holding it (`deck_branch`); a point outside that element gets
        the element's cubic extended, the smooth continuation `WheelRailContact._reseat`
        needs. Inside [0, L] with the default element the rows equal `ReducedModel.deck_rows`.
        """
        k, pw = self._powers(x, element, n_derivatives)
        return np.einsum("dpj,pjr->dpr", pw, self.power_basis[k])

    def values(self, x: np.ndarray) -> np.ndarray:
        """Deflection rows (derivative 0) at many points on the deck, shape (n_points, r).

        Points are grouped by element, one (n, 4) @ (4, r) product per element, so no
        (n_points, 4, r) temporary is formed.
        """
        k, pw = self._powers(x, None, 1)
        out = np.empty((k.size, self.power_basis.shape[2]))
        order = np.argsort(k, kind="stable")
        starts = np.flatnonzero(np.diff(k[order])) + 1
        for group in np.split(order, starts):
            if group.size:
                out[group] = pw[0, group] @ self.power_basis[k[group[0]]]
        return out


def deck_branch(deck: DeckPath, x: np.ndarray) -> np.ndarray:
    """The piece of the rail each x lies on: -1 before the deck, the deck element's position
    0 … n−1 on it (a node belongs to the element on its right, the end node to the last),
    n past its end; shape of ``x``. Within one piece the rail height is one smooth function.

    "On the deck" is `DeckPath.on_deck`, the test the reference back end and the constraint
    rows use, so the three never disagree (it admits a round-off tolerance at both ends).
    """
    x = np.asarray(x, dtype=float)
    n = deck.elements.size
    k = np.clip(np.searchsorted(deck.x_start, x, side="right") - 1, 0, n - 1)
    return np.where(deck.on_deck(x), k, np.where(x < 0.5 * deck.length, -1, n))


class WheelRailContact:
    """The wheel constraints and deck loads of one train on one reduced structure.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, before `Assemble`.
    modal : ModalBody
    reduced : ReducedModel
    bodies : TrainBodies
    irregularity : callable r(x, derivative) or None
        Rail profile [m], the same on and off the deck.
    constraint : {"user-function", "scaling"}
        How the rows reach the connector (see `ConstraintMode`).
    """

    def __init__(
        self,
        mbs: exu.MainSystem,
        modal: ModalBody,
        reduced: ReducedModel,
        bodies: TrainBodies,
        irregularity: Irregularity | None,
        *,
        constraint: ConstraintMode = "user-function",
    ) -> None:
        if constraint not in CONSTRAINT_MODES:
            raise ValueError(f"constraint must be one of {CONSTRAINT_MODES}, got {constraint!r}")
        self.constraint = constraint
        self.mbs = mbs
        self.modal = modal
        self.reduced = reduced
        self.bodies = bodies
        self.irregularity = irregularity
        self.deck_rows = DeckRows(reduced)
        self.wheels = np.flatnonzero(bodies.contact)  # indices into the train's wheels
        self.n_c = int(self.wheels.size)
        self.connector = -1
        if self.n_c:
            nodes = [int(n) for n in bodies.wheel_node[self.wheels]]
            # A carrier with zero matrices bundles the wheel coordinates for one marker, so
            # that one connector holds all rows: one parameter write per step, not one per wheel.
            carrier = mbs.AddObject(eii.ObjectGenericODE2(
                nodeNumbers=nodes, massMatrix=matrix_container(np.zeros((self.n_c, self.n_c))),
                jacobianUserFunction=zero_jacobian(self.n_c), name="wheels"))
            marker = mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=carrier))
            if constraint == "scaling":
                item = eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[modal.marker, marker], scalingMarker0=np.zeros((self.n_c, modal.n)),
                    scalingMarker1=np.eye(self.n_c), offset=np.zeros(self.n_c), name="wheel-rail")
            else:
                # scalingMarker0 only sets the number of equations; the user functions use the
                # rows and offsets the PreStep function stores for the step.
                item = eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[modal.marker, marker], scalingMarker0=np.zeros((self.n_c, 1)),
                    constraintUserFunction=self._constraint_uf, jacobianUserFunction=self._jacobian_uf,
                    name="wheel-rail")
            self.connector = mbs.AddObject(item)
            self._jac = np.zeros((self.n_c, modal.n + self.n_c))
            self._jac[:, modal.n:] = np.eye(self.n_c)
            self._rows_k = np.zeros((self.n_c, modal.n))
            self._offset_k = np.zeros(self.n_c)
        self.speed = 0.0
        self.x_lead0 = 0.0
        self.dt = 1.0
        self.n_steps = 0
        self.error: BaseException | None = None
        self.initial_force_correction = np.zeros(self.n_c)
        self.n_reseats = 0
        self.timers = dict.fromkeys(("pre_step", "reseat", "constraint_function"), 0.0)

    # -- kinematics ---------------------------------------------------------------------
    def wheel_x(self, t: np.ndarray | float) -> np.ndarray:
        """Wheel positions along the deck [m], shape (n_t, n_w) for times t (n_t,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self.x_lead0 + self.speed * t[:, None] - self.bodies.wheel_s[None, :]

    def _rail(self, x: np.ndarray, derivative: int) -> np.ndarray:
        if self.irregularity is None:
            return np.zeros_like(x)
        return np.asarray(self.irregularity(x, derivative), dtype=float)

    def _fill(self, block: int) -> None:
        """Rows, offsets and deck loads of steps block·BLOCK … (block+1)·BLOCK − 1."""
        k = np.arange(block * BLOCK, min((block + 1) * BLOCK, self.n_steps + 1))
        x = self.wheel_x(k * self.dt)  # (b, n_w)
        on = self.reduced.deck.on_deck(x)
        rows = np.zeros(x.shape + (self.modal.n,))
        if np.any(on):
            rows[on] = self.deck_rows.values(x[on])
        self._block = block
        self._branch = deck_branch(self.reduced.deck, x[:, self.wheels])
        self._rows = rows if self.n_c == self.bodies.n_w else rows[:, self.wheels]
        self._offset = self._rail(x[:, self.wheels], 0)
        self._force = -np.tensordot(rows, self.bodies.static_loads, axes=([1], [0]))  # (b, r)

    def _apply(self, k: int) -> np.ndarray:
        """Write step k's rows, offsets and deck load; return the contact wheels' branches at k."""
        block, j = divmod(k, BLOCK)
        if block != self._block:
            self._fill(block)
        mbs = self.mbs
        mbs.SetObjectParameter(self.modal.object, "forceVector", self._force[j])
        if self.n_c:
            if self.constraint == "scaling":
                mbs.SetObjectParameter(self.connector, "scalingMarker0", self._rows[j])
                mbs.SetObjectParameter(self.connector, "offset", self._offset[j])
            else:
                self._rows_k = self._rows[j]
                self._offset_k = self._offset[j]
                self._jac[:, : self.modal.n] = -self._rows_k
        return self._branch[j]

    def _constraint_uf(self, mbs, t, item, q, q_t, velocity_level):  # noqa: ANN001, ANN202
        """y − G q − r for the step's rows (Exudyn constraintUserFunction; q = (modal q, wheel y))."""
        t0 = time.perf_counter()
        q = np.asarray(q)
        n = self.modal.n
        if velocity_level:  # the index-3 generalised-α solver asks for the position level only
            raise RuntimeError("the wheel-rail constraint is position-level only")
        c = q[n:] - self._rows_k @ q[:n] - self._offset_k
        self.timers["constraint_function"] += time.perf_counter() - t0
        return c

    def _jacobian_uf(self, mbs, t, item, q, q_t, velocity_level):  # noqa: ANN001, ANN202
        """∂c/∂(q, y) = [−G, I] (Exudyn jacobianUserFunction)."""
        return self._jac

    # -- run set-up -----------------------------------------------------------------------
    def configure(self, speed: float, x_lead0: float, dt: float, n_steps: int) -> None:
        """Set a run's kinematics and write the t = 0 rows, loads and wheel initial states.

        Call before `Assemble` (first run) or before `AssembleInitializeSystemCoordinates`
        (re-used system): Exudyn computes the initial accelerations from the parameters
        and node initial values present when the solver starts.
        """
        self.speed, self.x_lead0, self.dt, self.n_steps = float(speed), float(x_lead0), float(dt), int(n_steps)
        self.error = None
        self.n_reseats = 0
        self.timers = dict.fromkeys(("pre_step", "reseat", "constraint_function"), 0.0)
        self.initial_force_correction = np.zeros(self.n_c)
        self._block = -1
        self._last_branch = self._apply(0)
        x0 = self.wheel_x(0.0)[0, self.wheels]
        # The structure starts undeformed at rest (q = q̇ = 0): each wheel is at r(x), moving with V·r'(x).
        y0 = self._rail(x0, 0)
        v0 = self.speed * self._rail(x0, 1)
        for i, node in enumerate(self.bodies.wheel_node[self.wheels]):
            self.mbs.SetNodeParameter(int(node), "initialCoordinates", [float(y0[i])])
            self.mbs.SetNodeParameter(int(node), "initialVelocities", [float(v0[i])])

    def pre_step(self, mbs: exu.MainSystem, t: float) -> bool:
        """Exudyn PreStep user function: ``t`` is the end of the coming step.

        Returns True (False, or None, would stop the simulation). An exception is kept in
        ``error`` and stops the run, because Exudyn reports user-function errors only as text.
        """
        t0 = time.perf_counter()
        try:
            k = int(round(t / self.dt))
            if abs(t - k * self.dt) > 1e-6 * self.dt or not 1 <= k <= self.n_steps:
                raise RuntimeError(f"PreStep at t = {t!r} s is off the time grid k·{self.dt} s, k = 1 … {self.n_steps}")
            before, after = self._last_branch, self._apply(k)
            self._last_branch = after
            if self.n_c:
                if k == 1:
                    self._reseat(np.arange(self.n_c), before, after, k)
                else:
                    change = np.flatnonzero(before != after)
                    if change.size:
                        self._reseat(change, before[change], after[change], k)
            self.timers["pre_step"] += time.perf_counter() - t0
            return True
        except Exception as exc:  # noqa: BLE001 - re-raised by the back end after the solver returns
            self.error = exc
            return False

    def _deck_part(self, x: np.ndarray, branch: np.ndarray, state: tuple[np.ndarray, ...]) -> np.ndarray:
        """Deck part of the prescribed wheel motion on rail piece ``branch`` at x, shape (4, n).

        Rows (y, ẏ, ÿ, y⃛) = (G q, G q̇ + V G' q, G q̈ + 2V G' q̇ + V² G'' q,
        3V G' q̈ + 3V² G⁽²⁾ q̇ + V³ G⁽³⁾ q) with G the cubic of deck element ``branch``
        continued to x (' = d/dx, ẋ = V); zero off the deck. ``state`` is (q, q̇, q̈). The
        G q⃛ part of y⃛ is left out: q⃛ is not in the state, and estimating it from the modes'
        algorithmic lead (a − q̈)/((α_m − α_f)·h) amplified their ringing 2·10⁴ times (the
        contact force of cars on the cracked frame then differed by 0.39 % of its peak from the
        reference instead of 0.011 %); where pieces meet, G q⃛ hardly jumps.
        """
        out = np.zeros((4, x.size))
        on = (branch >= 0) & (branch < self.reduced.deck.elements.size)
        if np.any(on):
            q, qd, qdd = state
            V = self.speed
            G = self.deck_rows(x[on], 4, element=branch[on])  # (4, p, r): w and its 3 x-derivatives
            out[0, on] = G[0] @ q
            out[1, on] = G[0] @ qd + V * (G[1] @ q)
            out[2, on] = G[0] @ qdd + 2 * V * (G[1] @ qd) + V**2 * (G[2] @ q)
            out[3, on] = 3 * V * (G[1] @ qdd) + 3 * V**2 * (G[2] @ qd) + V**3 * (G[3] @ q)
        return out

    def _reseat(self, wheels: np.ndarray, old: np.ndarray, new: np.ndarray, k: int) -> None:
        """Move contact wheels ``wheels`` at t_n = t_{k−1} from rail piece ``old`` to ``new``.

        On a piece the prescribed motion is smooth; the new piece's, continued back to t_n, is

            y = G q + r,  ẏ = G q̇ + V G' q + V r',  ÿ = G q̈ + 2V G' q̇ + V² G'' q + V² r''

        on deck element e (G its cubic, ' = d/dx, ẋ = V), or the rail's r, V r', V² r''.
        Riding a smooth prescribed motion, Exudyn's generalised-α state (y, v, ÿ, a), with a the
        algorithmic acceleration, is not the exact one: with D = α_m − α_f and
        C = 1/6 − β − D/2 (inserting a cubic y(t) into the update formulas; C = −0.084 at
        ρ∞ = 0.9) it is

            v = ẏ + C·h²·y⃛,   a = ÿ + D·h·y⃛,   ÿ exact to O(h²).

        The wheel's state is therefore moved by the jump J = (new − old) of the two pieces'
        motions at t_n, with those corrections applied to J: what both pieces share (the
        rail irregularity, the slowly varying deck motion) keeps the state the scheme built.
        At the first step there is no such state: Exudyn starts the wheels at the exact y, ẏ
        and at accelerations without the V²·r'' term (its initial-acceleration solve imposes
        C_q·q̈ = 0), so the target is the corrected smooth ride itself, with y⃛ of the rail
        from a central difference of r''. An inconsistent state is not a small error:
        generalised-α with ρ∞ = 0.9 amplifies an inconsistent start of a constrained coordinate
        many times over some 20 steps before damping it (the recurrence of a prescribed-motion
        coordinate has a triple root at −ρ∞). Started from the exact kinematics a coach on a
        1 mm irregularity rang at ±2.9 kN; re-seated on the exact (uncorrected) new piece,
        contact forces differed from the reference by 1–3 % of their dynamic peaks, with the
        jump J by ≤ 0.15 %.

        Python cannot set a. Exudyn's step from (y, v, ÿ, a) starts from

            y⁰ = y + h v + h²(½−β) a,  v⁰ = v + h(1−γ) a,  ā = (−α_m a + α_f ÿ)/(1−α_m),

        so for a target (y*, v*, ÿ*, a*) and Δ = a − a* the state y = y* + h²(½ − γ + β) Δ,
        v = v* − h(1−γ) Δ, ÿ = ÿ* + (α_m/α_f) Δ gives the same y⁰, v⁰, ā.
        """
        t0 = time.perf_counter()
        mbs = self.mbs
        solver = mbs.sys["dynamicSolver"]
        a_alg = np.asarray(solver.GetAAlgorithmic())
        cur = exu.ConfigurationType.Current
        X = np.array(mbs.systemData.GetODE2Coordinates(configuration=cur))
        Xd = np.array(mbs.systemData.GetODE2Coordinates_t(configuration=cur))
        Xdd = np.array(mbs.systemData.GetODE2Coordinates_tt(configuration=cur))
        am, af, beta, gamma = solver.alphaM, solver.alphaF, solver.newmarkBeta, solver.newmarkGamma
        D = am - af
        C = 1.0 / 6.0 - beta - 0.5 * D
        V, h = self.speed, self.dt
        iq, idx = self._q_index, self._wheel_index[wheels]
        state = (X[iq], Xd[iq], Xdd[iq])
        x = self.wheel_x((k - 1) * h)[0, self.wheels[wheels]]
        if k == 1:
            jump = self._deck_part(x, new, state)
            rail = np.stack([self._rail(x, 0), V * self._rail(x, 1), V**2 * self._rail(x, 2), np.zeros_like(x)])
            if self.irregularity is not None:
                e = 0.5 * V * h  # the profiles give derivatives up to 2: r⁽³⁾ by a central difference
                rail[3] = V**3 * (self._rail(x + e, 2) - self._rail(x - e, 2)) / (2 * e)
            target = rail + jump  # (y, ẏ, ÿ, y⃛) of the smooth ride
            y_t, v_t = target[0], target[1] + C * h**2 * target[3]
            ydd_t, a_t = target[2], target[2] + D * h * target[3]
            # Exudyn's λ at t = 0 came with its own wheel accelerations; the upward force −λ
            # gains m·(ÿ* − ÿ) once the wheels accelerate as the rail demands.
            self.initial_force_correction[wheels] = self.bodies.wheel_mass[self.wheels[wheels]] * (ydd_t - Xdd[idx])
        else:
            both = self._deck_part(np.concatenate([x, x]), np.concatenate([new, old]), state)  # one row evaluation
            jump = both[:, : x.size] - both[:, x.size :]
            y_t, v_t = X[idx] + jump[0], Xd[idx] + jump[1] + C * h**2 * jump[3]
            ydd_t, a_t = Xdd[idx] + jump[2], a_alg[idx] + jump[2] + D * h * jump[3]
        delta = a_alg[idx] - a_t
        X[idx] = y_t + h**2 * (0.5 - gamma + beta) * delta
        Xd[idx] = v_t - h * (1.0 - gamma) * delta
        Xdd[idx] = ydd_t + (am / af) * delta
        mbs.systemData.SetODE2Coordinates(X.tolist(), configuration=cur)
        mbs.systemData.SetODE2Coordinates_t(Xd.tolist(), configuration=cur)
        mbs.systemData.SetODE2Coordinates_tt(Xdd.tolist(), configuration=cur)
        self.n_reseats += int(wheels.size)
        self.timers["reseat"] += time.perf_counter() - t0

    def after_assemble(self) -> None:
        """Look up the global ODE2 indices of q and of the wheel coordinates (after `Assemble`)."""
        mbs = self.mbs
        i0 = mbs.GetNodeODE2Index(self.modal.node)
        self._q_index = np.arange(i0, i0 + self.modal.n)
        self._wheel_index = np.array([mbs.GetNodeODE2Index(int(n)) for n in self.bodies.wheel_node[self.wheels]],
                                     dtype=int)
