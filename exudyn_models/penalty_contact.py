"""Wheels as free masses on a contact spring: the linear penalty and the unilateral Hertz contact.

Where `exudyn_models.contact.ConstraintContact` holds each wheel on the rail by a
constraint, here each wheel is a free mass pressed on the rail by the contact law of the
scenario (any `fe_frame.track.contact_law.FreeWheelLaw`; built in: `fe_frame.track.contact`'s
LinearPenalty and Hertz): with δ_i the compression of wheel i,

    δ_i = δ₀_i + G(x_i)·q + r(x_i) − y_i,   δ̇_i = G·q̇ + v·G'·q + v·r'(x_i) − ẏ_i,

the upward force F_i = F(δ_i, δ̇_i) acts on the wheel and −F_i on the deck at x_i
(generalised force −G(x_i)ᵀ F_i on the modal coordinates); x_i(t) and the train's velocity v(t)
come from its motion (`fe_frame.vehicles.wheel_kinematics`), G is the deck interpolation row
(zero off the deck: the rigid approach track), r the rail profile, δ₀ the static compression
under the static wheel load W_i, which the wheel carries down to the rail (the vehicle's weight
in the multibody train, a constant load −W_i in the one-matrix train: `exudyn_models.train_body`).
At rest on a level rigid rail F_i = W_i and everything balances.

All wheels share one `ObjectGenericODE2` over (q, y) with a force user function and its
analytic Jacobian: −(f_q·∂f/∂(q, y) + f_v·∂f/∂(q̇, ẏ)) with f = B·F, B = [−Gᵀ; I], so the
Newton matrix gets f_q·B·diag(∂F/∂δ)·Bᵀ + f_v·B·diag(∂F/∂δ̇)·Bᵀ (and the small V·G' term
of the damper). The rows G, G' and the rail terms are computed in blocks of steps before
the run needs them and selected for each step by the PreStep function (for the step's end,
the time the generalised-α residual is evaluated at). Nothing needs re-seating: a free wheel
meets a jump in the rail's slope (deck ends) as a finite change of its spring force.

Contact and flight need no switching logic: the Hertz force C_H·δ^{3/2} and its tangent
(3/2)·C_H·δ^{1/2} vanish continuously at δ = 0, so Newton sees a C¹ residual and converges
through lift-off and landing without Exudyn's discontinuous iteration (which
`ObjectContactCoordinate` needs for its active set; measured against this in
benchmarks/bench_contact_mechanisms.py). The linear penalty is bilateral (never leaves).
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.contact_models import ContactInfo, ContactSetup
from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies, matrix_container
from exudyn_models.train_body import TrainBody, set_wheel_states
from fe_frame.track.contact import rail_transition_weight
from fe_frame.track.contact_law import FreeWheelLaw
from fe_frame.track.irregularity import Irregularity
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, block_length


class PenaltyContact:
    """The contact springs of one train on one reduced structure (one body or substructures).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, before `Assemble`.
    structure : StructureBodies
    rows : DeckRows
        Deck rows on the structure's coordinates (`exudyn_models.deck_rows`).
    train : TrainBody
        Its contact wheels get a spring each; moving-force axles are `exudyn_models.deck_loads`'.
    irregularity : callable r(x, derivative) or None
    law : FreeWheelLaw
        E.g. `fe_frame.track.contact.LinearPenalty` or `Hertz`.
    """

    constraint = "none"  # no wheel–rail constraint rows
    starts_static = False  # `configure` starts each wheel on its spring

    @classmethod
    def separate_wheels(cls, setup: ContactSetup) -> bool:
        """Whether the train needs one node per wheel: no, the springs take one node for all or one each."""
        return False

    @classmethod
    def build(cls, setup: ContactSetup, train: TrainBody) -> PenaltyContact:
        """The contact springs of ``train`` under the scenario's law."""
        sc = setup.scenario
        return cls(setup.mbs, setup.structure, setup.rows, train, sc.irregularity, sc.contact)

    def info(self) -> ContactInfo:
        """What the contact model did in the last run, for the run's metadata (no re-seating: free wheels)."""
        return ContactInfo(self.name, self.constraint)

    def __init__(self, mbs: exu.MainSystem, structure: StructureBodies, rows: DeckRows, train: TrainBody,
                 irregularity: Irregularity | None, law: FreeWheelLaw) -> None:
        if not isinstance(law, FreeWheelLaw):
            raise ValueError(f"PenaltyContact needs a free-wheel contact law (fe_frame.track.contact_law."
                             f"FreeWheelLaw: force, tangent, compression, ...), got {law!r}")
        self.mbs, self.structure, self.rows, self.train = mbs, structure, rows, train
        self.irregularity, self.law = irregularity, law
        self.name = f"penalty-{law.model}"
        self.wheels = np.flatnonzero(train.contact)
        self.n_c = int(self.wheels.size)
        self.static_loads = np.asarray(train.static_loads, dtype=float)[self.wheels]
        self.delta0 = np.asarray(law.static_compression(self.static_loads), dtype=float)
        self.damped = law.damping > 0.0  # δ̇ enters the law (linear damper or Hunt–Crossley)
        # Diagonal wheel stiffness and damping of the suspensions (the train's K_ww, C_ww), for the start.
        self.wheel_stiffness = np.asarray(train.wheel_stiffness, dtype=float)
        self.wheel_damping = np.asarray(train.wheel_damping, dtype=float)
        r, n = structure.n, self.n_c
        # The spring object's coordinates: the structure nodes' (q in node order), then the wheels'.
        perm = np.concatenate(structure.node_coords)
        self._position = np.empty(r, dtype=int)
        self._position[perm] = np.arange(r)
        ovt = exu.OutputVariableType
        self._sensors: list[tuple[int, int]] = []
        if n:
            nodes = list(structure.nodes) + list(train.wheel_nodes)
            mbs.AddObject(eii.ObjectGenericODE2(
                nodeNumbers=nodes, massMatrix=matrix_container(np.zeros((r + n, r + n))),
                forceUserFunction=self._force_uf, jacobianUserFunction=self._jacobian_uf, name="wheel-rail springs"))
            for node in nodes:  # the states the contact forces are evaluated from afterwards
                self._sensors.append(tuple(int(mbs.AddSensor(eii.SensorNode(
                    nodeNumber=node, outputVariableType=v, storeInternal=True, writeToFile=False)))
                    for v in (ovt.Coordinates, ovt.Coordinates_t)))
        self._f = np.zeros(r + n)
        self._jac = np.zeros((r + n, r + n))
        self.kinematics: WheelKinematics | None = None  # of all wheels, set by `configure`
        self.dt, self.n_steps = 1.0, 0
        self._vk = 0.0

    # -- kinematics ---------------------------------------------------------------------
    def wheel_x(self, t: np.ndarray | float) -> np.ndarray:
        """Wheel positions along the deck [m], shape (n_t, n_w) for times t (n_t,)."""
        return self.kinematics.positions(t)

    def _rail(self, x: np.ndarray, derivative: int) -> np.ndarray:
        if self.irregularity is None:
            return np.zeros_like(x)
        return np.asarray(self.irregularity(x, derivative), dtype=float)

    def deck_rows(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rail rows G and G' = dG/dx at x (m,) in the spring object's q order, each (m, r).

        G is the deck interpolation row (zero off the deck), blended with the rigid track over
        the law's ``rail_transition`` at both deck ends (`fe_frame.track.contact.rail_transition_weight`):
        there G = s·G_e and G' = s'·G_e + s·G_e', G_e the end element's cubic continued beyond the deck.
        """
        x = np.asarray(x, dtype=float).ravel()
        deck = self.rows.deck
        G = np.zeros((2, x.size, self.structure.n))
        ell = self.law.rail_transition
        if ell > 0.0:
            s, ds = rail_transition_weight(x, deck.length, ell)
            near = s > 0.0
        else:  # the kinked rail: exactly the constraint model's rows (same on-deck test)
            near = deck.on_deck(x)
            s, ds = near.astype(float), np.zeros(x.size)
        if np.any(near):
            xs = x[near]
            # Beyond the deck ends the end element's cubic continues: the branch clipped into the deck.
            element = np.clip(deck.branch(xs), 0, deck.elements.size - 1) if ell > 0.0 else None
            local, coords = self.rows(xs, 2, element=element)  # (2, p, n_loc), (p, n_loc)
            local = np.stack([s[near][:, None] * local[0], ds[near][:, None] * local[0] + s[near][:, None] * local[1]])
            p = np.broadcast_to(np.flatnonzero(near)[:, None], coords.shape)
            used = coords >= 0
            for d in range(2):
                G[d][p[used], self._position[coords[used]]] = local[d][used]
        return G[0], G[1]

    def _fill(self, block: int) -> None:
        b = self._block_size
        k = np.arange(block * b, min((block + 1) * b, self.n_steps + 1))
        t = k * self.dt
        x = self.kinematics.positions(t)[:, self.wheels]  # (n_k, n)
        v = self.kinematics.motion.velocity(t)  # (n_k,)
        G, Gx = self.deck_rows(x)
        shape = x.shape + (self.structure.n,)
        self._G, self._Gx = G.reshape(shape), Gx.reshape(shape)
        self._offsets = self.delta0 + self._rail(x, 0)
        self._offset_rates = v[:, None] * self._rail(x, 1)
        self._v = v.tolist()  # per-step look-ups in `apply` without numpy calls
        self._block = block

    def apply(self, mbs: exu.MainSystem, k: int) -> None:
        """PreStep work for step k (ending at t_k): select its rows and rail terms."""
        block, j = divmod(k, self._block_size)
        if block != self._block:
            self._fill(block)
        self._Gk, self._Gxk = self._G[j], self._Gx[j]
        self._offk, self._ratek, self._vk = self._offsets[j], self._offset_rates[j], self._v[j]

    # -- the contact law in Exudyn ---------------------------------------------------------
    # Kept lean: these run once per Newton iteration (force) and once per step (Jacobian), and
    # at ~10 numpy calls each their overhead, not their arithmetic, is the cost.
    def _compression(self, X: np.ndarray, Xd: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | float]:
        """(δ, δ̇) [m, m/s] of the contact wheels for the current step, from the object's coordinates.

        δ̇ only where the law has damping (0.0 otherwise: Hertz and an undamped penalty ignore it).
        """
        r = self.structure.n
        delta = self._offk + self._Gk @ X[:r] - X[r:]
        if not self.damped or Xd is None:
            return delta, 0.0
        return delta, self._ratek + self._Gk @ Xd[:r] - Xd[r:] + self._vk * (self._Gxk @ X[:r])

    def _force_uf(self, mbs, t, item, q, q_t):  # noqa: ANN001, ANN202
        """Generalised contact forces [−Gᵀ F; F] (Exudyn forceUserFunction of the spring object)."""
        F = self.law.force(*self._compression(np.asarray(q), np.asarray(q_t) if self.damped else None))
        f = self._f
        r = self.structure.n
        f[:r] = -(F @ self._Gk)
        f[r:] = F
        return f

    def _jacobian_uf(self, mbs, t, item, q, q_t, f_q, f_v):  # noqa: ANN001, ANN202
        """−(f_q·∂f/∂X + f_v·∂f/∂Ẋ) of f = B·F(δ, δ̇), B = [−Gᵀ; I], ∂δ/∂X = ∂δ̇/∂Ẋ = −Bᵀ.

        With K = diag(f_q·∂F/∂δ + f_v·∂F/∂δ̇) that is B·K·Bᵀ = [[GᵀKG, −GᵀK], [−KG, K]], written
        block by block; the damper's V·G'·q term adds −f_q·B·diag(∂F/∂δ̇)·V·G' to the q columns.
        """
        r = self.structure.n
        if self.damped:
            delta, rate = self._compression(np.asarray(q), np.asarray(q_t))
            kt, ct = self.law.tangent(delta, rate)
            k = f_q * kt + f_v * ct
        else:
            delta, _ = self._compression(np.asarray(q), None)
            k = f_q * self.law.tangent(delta)[0]
        KG = k[:, None] * self._Gk  # (n, r)
        J = self._jac
        J[:r, :r] = self._Gk.T @ KG
        J[r:, :r] = -KG
        J[:r, r:] = -KG.T
        J[r:, r:] = np.diag(k)
        if self.damped:  # δ̇ also depends on q through V·G'·q
            CG = (f_q * self._vk * ct)[:, None] * self._Gxk
            J[:r, :r] += self._Gk.T @ CG
            J[r:, :r] -= CG
        return J

    # -- run set-up -----------------------------------------------------------------------
    def configure(self, motion: TrainMotion, dt: float, n_steps: int) -> None:
        """Set a run's motion and time grid, the t = 0 rows and the wheels' initial states (before `Assemble` or a
        re-run).

        The structure starts undeformed at rest, the car bodies at rest in static equilibrium
        (z = 0), and each wheel moving with the rail, ẏ = V·r'(x), compressed so that its spring
        carries what the constraint back end's rail carries at t = 0: the static load, the force
        that gives the wheel the rail's acceleration and its suspension's pull,
        F = W + m_w·V²·r''(x) + k_w·y + c_w·ẏ (y = r(x) + δ₀ − δ(F), solved by fixed-point
        iteration; on a level rail F = W, y = 0). Started at the static compression instead, a
        wheel on a curved rail rings on its contact spring from t = 0 with an amplitude that no
        damping removes (measured for a sprung mass starting on a 1 mm crest of a 5 m wave:
        0.38 of the dynamic contact force, for every C_H from 1e11 to 1e13).
        """
        self.kinematics = WheelKinematics(self.rows.deck, motion, self.train.wheel_s)
        self.dt, self.n_steps = float(dt), int(n_steps)
        if not self.n_c:
            return
        self._block_size = block_length(self.n_steps + 1, 2 * self.n_c * self.structure.n)
        self._block = -1
        self.apply(self.mbs, 0)
        x0 = self.wheel_x(0.0)[0, self.wheels]
        speed = float(motion.velocity(0.0))
        r0, v0 = self._rail(x0, 0), speed * self._rail(x0, 1)
        # The force the rail must give each wheel at t = 0: its static load, its inertia on the
        # rail's curvature, and its suspension, stretched by y (the bodies start at rest at z = 0).
        inertia = self.train.wheel_mass * speed**2 * self._rail(x0, 2) + self.wheel_damping * v0
        y0 = r0.copy()
        for _ in range(4):  # y and the suspension force depend on each other weakly (k_w ≪ contact stiffness)
            force = self.static_loads + inertia + self.wheel_stiffness * y0
            y0 = r0 + self.delta0 - np.asarray(self.law.compression(force), dtype=float)
        set_wheel_states(self.mbs, self.train, y0, v0)

    def after_assemble(self) -> None:
        """Nothing to look up: the springs need no global indices."""

    # -- results ----------------------------------------------------------------------------
    def states(self, n_keep: int) -> tuple[np.ndarray, np.ndarray]:
        """Recorded coordinates and velocities of the spring object, each (r + n, n_keep) in its order."""
        out = []
        for j in range(2):
            out.append(np.vstack([np.asarray(self.mbs.GetSensorStoredData(s[j]))[:n_keep, 1:].T
                                  for s in self._sensors]))
        return out[0], out[1]

    def wheel_states(self, n_keep: int) -> tuple[np.ndarray, np.ndarray]:
        """Recorded wheel displacement y and velocity ẏ [m, m/s], each (n_c, n_keep), from static equilibrium."""
        X, Xd = self.states(n_keep)
        r = self.structure.n
        return X[r:], Xd[r:]

    def contact_force(self, keep: np.ndarray) -> np.ndarray:
        """Upward rail force on every wheel [N], shape (n_w, n_keep), at the kept step numbers ``keep``.

        Moving-force axles carry their load; the wheels' forces are the law evaluated on the
        recorded states exactly as in the user function (Hertz: exactly zero in flight).
        """
        keep = np.asarray(keep, dtype=int)
        cf = np.tile(self.train.static_loads[:, None], (1, keep.size))
        if not self.n_c:
            return cf
        X, Xd = self.states(keep.size)
        r = self.structure.n
        t = keep * self.dt
        x = self.wheel_x(t)[:, self.wheels]  # (n_keep, n)
        v = self.kinematics.motion.velocity(t)  # (n_keep,)
        G, Gx = (a.reshape(x.shape + (r,)) for a in self.deck_rows(x))
        delta = self.delta0[:, None] + self._rail(x, 0).T + np.einsum("tnr,rt->nt", G, X[:r]) - X[r:]
        rate = v * self._rail(x, 1).T + np.einsum("tnr,rt->nt", G, Xd[:r]) - Xd[r:]
        if self.damped:
            rate = rate + v * np.einsum("tnr,rt->nt", Gx, X[:r])
        cf[self.wheels] = np.asarray(self.law.force(delta, rate), dtype=float)
        return cf
