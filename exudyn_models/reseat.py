"""Re-seating a wheel where its rail piece changes: generalised-α state corrections.

The rail is piecewise smooth: the approach track before the deck, one cubic per deck
element, the track after it. Where a wheel passes from one piece to the next its
prescribed height (deck-end settlement of a frame), slope (deck-end rotation) or
curvature (Hermite elements: w'' jumps at nodes) can jump. An index-3 constraint alone
turns a height or slope jump into an impulse m·Δẏ (and c·Δy in the damper) within one
step and a ringing of λ that ρ∞ = 0.9 damps only slowly (DESIGN: ~800× the contact force's
dynamic peak at the deck ends). So in the PreStep of the step in which a wheel crosses
such a point, its start-of-step state is moved by the jump between the two pieces'
motions, extended smoothly back to the start of the step (`Reseater.apply`).

Where the pieces join with equal height and slope (interior deck nodes) only the
curvature jumps; `reseat_nodes` picks the interior nodes where that still matters: the
nodes of cracked deck elements and the nodes where the mesh's curvature jump is not
small (`curvature_jumps`; coarse elements, column joints). On a fine mesh most interior
nodes are left out, which is what saves time: each re-seat reads and writes the whole
ODE2 state.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import exudyn as exu
import numpy as np

from exudyn_models.deck_rows import DeckRows
from fe_frame.fem.mesh import Mesh
from fe_frame.track.irregularity import Irregularity
from fe_frame.vehicles.motion import ConstantSpeed, TrainMotion

#: Interior deck nodes are re-seated where the curvature of the static deflection under a
#: unit load at the node jumps by more than this fraction (`curvature_jumps`). Measured on
#: cars over the cracked frame (5 deck elements): re-seating only at the crack element's
#: nodes (jumps 0.36) left the dynamic contact force 2.3 % of its peak off the reference, adding
#: its other two nodes (jumps 0.029) 0.15 %, as re-seating at every node.
CURVATURE_JUMP = 0.005


def curvature_jumps(rows: DeckRows, K: np.ndarray) -> np.ndarray:
    """Relative jump of w'' at each interior deck node of the static deflection under a unit load there.

    For a unit load at node j the reduced model deflects as q = K⁻¹ G(x_j)ᵀ; exact beam theory
    gives a continuous moment at the load, a Hermite mesh a jump |w''_R − w''_L| / max(|w''_L|, |w''_R|)
    that shrinks with the element size. Shape (n_e − 1,); entry j − 1 is node j.
    """
    xs = rows.deck.x_start
    j = np.arange(1, xs.size - 1)
    if j.size == 0:
        return np.zeros(0)
    r = K.shape[0]

    def full(G: np.ndarray, coords: np.ndarray) -> np.ndarray:  # local rows (p, n_loc) -> (p, r)
        out = np.zeros((G.shape[0], r + 1))
        np.add.at(out, (np.arange(G.shape[0])[:, None], np.where(coords < 0, r, coords)), G)
        return out[:, :r]

    GL, cL = rows(xs[j], 3, element=j - 1)
    GR, cR = rows(xs[j], 3, element=j)
    S = np.linalg.solve(K, full(GR[0], cR).T)  # (r, n_nodes)
    wl = np.einsum("pr,rp->p", full(GL[2], cL), S)
    wr = np.einsum("pr,rp->p", full(GR[2], cR), S)
    scale = np.maximum(np.abs(wl), np.abs(wr))
    return np.where(scale > 0, np.abs(wr - wl) / np.where(scale > 0, scale, 1.0), 0.0)


def reseat_nodes(mesh: Mesh, rows: DeckRows, K: np.ndarray, *, every_node: bool = False) -> np.ndarray:
    """Interior deck node positions j (node j starts deck element j) where wheels are re-seated.

    The deck ends are always re-seated (the approach track meets the deck there: height and
    slope jump). Inside the deck: both nodes of every cracked deck element, and every node
    whose `curvature_jumps` exceeds `CURVATURE_JUMP`; or every node if ``every_node``.
    """
    deck_elements = np.asarray(rows.deck.elements)
    n = int(deck_elements.size)
    if every_node:
        return np.arange(1, n)
    out = set((np.flatnonzero(curvature_jumps(rows, K) > CURVATURE_JUMP) + 1).tolist())
    for k, e in enumerate(deck_elements):
        if int(e) in mesh.cracks:
            out.update({k, k + 1})
    return np.array(sorted(j for j in out if 0 < j < n), dtype=int)


def pieces(branch: np.ndarray, nodes: np.ndarray, n_elements: int) -> np.ndarray:
    """The smooth rail piece of each branch (`fe_frame.fem.deck.DeckPath.branch`): -1, 0 … len(nodes), or
    len(nodes) + 1 past the deck."""
    p = np.searchsorted(nodes, branch, side="right")
    return np.where(branch < 0, -1, np.where(branch >= n_elements, nodes.size + 1, p))


class Reseater:
    """Moves wheels' start-of-step states from one rail piece's motion to the next one's.

    Parameters
    ----------
    rows : DeckRows
    irregularity : Irregularity or None
        Rail profile r(x, derivative) [m].
    wheel_mass : ndarray, shape (n_c,)
        Masses of the contact wheel coordinates [kg].
    """

    def __init__(self, rows: DeckRows, irregularity: Irregularity | None, wheel_mass: np.ndarray) -> None:
        self.rows = rows
        self.irregularity = irregularity
        self.wheel_mass = np.asarray(wheel_mass, dtype=float)
        self.q_index = np.zeros(0, dtype=int)
        self.wheel_index = np.zeros(0, dtype=int)
        #: A rail moved by a motion outside the model, (x, branch, t) -> its deck part (4, n) as `deck_part`'s:
        #: re-seats move the wheels by its jumps too (`exudyn_models.contact.ConstraintContact.prescribe_offsets`).
        self.moving_rail: Callable[[np.ndarray, np.ndarray, float], np.ndarray] | None = None
        self.reset(ConstantSpeed(0.0, 0.0), 1.0)

    def reset(self, motion: TrainMotion, dt: float) -> None:
        """Start a run of the train's ``motion`` (any speed history) with step ``dt`` [s]."""
        self.motion, self.dt = motion, float(dt)
        self.n_reseats = 0
        self.time_s = 0.0
        self.initial_force_correction = np.zeros(self.wheel_mass.size)

    def rail(self, x: np.ndarray, derivative: int) -> np.ndarray:
        """r^(derivative)(x) [m, 1, 1/m] (zero without irregularity)."""
        if self.irregularity is None:
            return np.zeros_like(x)
        return np.asarray(self.irregularity(x, derivative), dtype=float)

    def weights(self, x: np.ndarray, branch: np.ndarray) -> np.ndarray:
        """The deck operator's weights of w … w⁽³⁾ of rail piece ``branch`` at x, shape (4, n, 4).

        The cubic of deck element ``branch`` continued to x; zero off the deck. The contact model
        computes them in blocks of steps ahead of the solver, so a re-seat costs no deck look-up.
        """
        out = np.zeros((4, x.size, 4))
        on = np.flatnonzero((branch >= 0) & (branch < self.rows.deck.elements.size))
        if on.size:
            out[:, on] = self.rows.deck.points(x[on], derivatives=3, element=branch[on]).weights
        return out

    def deck_part(self, x: np.ndarray, branch: np.ndarray, state: tuple[np.ndarray, ...],
                  weights: np.ndarray | None = None, t: float = 0.0) -> np.ndarray:
        """Deck part of the prescribed wheel motion on rail piece ``branch`` at x, at time ``t``, shape (4, n).

        Rows (y, ẏ, ÿ, y⃛) = (G q, G q̇ + V G' q, G q̈ + 2V G' q̇ + V² G'' q + A G' q,
        3V G' q̈ + 3V² G⁽²⁾ q̇ + V³ G⁽³⁾ q + 3A G' q̇ + 3VA G'' q) with G the cubic of deck element
        ``branch`` continued to x (' = d/dx, ẋ = V, ẍ = A, the train's speed and acceleration at t;
        `fe_frame.solver.coupled` derives the terms); zero off the deck. ``state`` is (q, q̇, q̈) of
        the whole reduced model. The jerk term ȦG'q of y⃛ is left out (zero for a constant
        acceleration and between the corners of a speed profile), and so is G q⃛: q⃛ is not in the state, and
        estimating it from the modes' algorithmic lead (a − q̈)/((α_m − α_f)·h) amplified their
        ringing 2·10⁴ times (contact force of cars on the cracked frame 0.39 % of its peak off
        the reference instead of 0.011 %); where pieces meet, G q⃛ hardly jumps. ``weights``: those of
        `weights` at (x, branch), if already at hand.
        """
        out = np.zeros((4, x.size))
        rows = self.rows
        V, A = float(self.motion.velocity(t)), float(self.motion.acceleration(t))
        if weights is None:
            weights = self.weights(x, branch)
        q3 = np.stack(state, axis=1)  # (r, 3): q, q̇, q̈
        for p in np.flatnonzero((branch >= 0) & (branch < rows.deck.elements.size)):  # a few wheels: small products
            e = int(branch[p])
            c = rows.element_coords[e]
            W = weights[:, p] @ (rows.local_basis[e][:, c >= 0] @ q3[c[c >= 0]])  # (4 derivatives, 3 states)
            out[0, p] = W[0, 0]
            out[1, p] = W[0, 1] + V * W[1, 0]
            out[2, p] = W[0, 2] + 2 * V * W[1, 1] + V**2 * W[2, 0] + A * W[1, 0]
            out[3, p] = 3 * V * W[1, 2] + 3 * V**2 * W[2, 1] + V**3 * W[3, 0] + 3 * A * (W[1, 1] + V * W[2, 0])
        return out

    def apply(self, mbs: exu.MainSystem, wheels: np.ndarray, x: np.ndarray, old: np.ndarray, new: np.ndarray,
              first: bool, weights: tuple[np.ndarray, np.ndarray] | None = None, t: float = 0.0) -> None:
        """Move contact wheels ``wheels`` at x (their positions at t_n = t_{k−1} = ``t``) from piece ``old`` to ``new``.

        ``weights``: `weights` of (x, new) and (x, old), if computed ahead.

        On a piece the prescribed motion is smooth; the new piece's, continued back to t_n, is

            y = G q + r,  ẏ = G q̇ + V G' q + V r',
            ÿ = G q̈ + 2V G' q̇ + V² G'' q + A G' q + V² r'' + A r'

        on deck element e (G its cubic, ' = d/dx, ẋ = V and ẍ = A at t_n), or the rail's r, V r',
        V² r'' + A r'.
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
        solver = mbs.sys["dynamicSolver"]
        a_alg = np.asarray(solver.GetAAlgorithmic())
        cur = exu.ConfigurationType.Current
        X = np.array(mbs.systemData.GetODE2Coordinates(configuration=cur))
        Xd = np.array(mbs.systemData.GetODE2Coordinates_t(configuration=cur))
        Xdd = np.array(mbs.systemData.GetODE2Coordinates_tt(configuration=cur))
        am, af, beta, gamma = solver.alphaM, solver.alphaF, solver.newmarkBeta, solver.newmarkGamma
        D = am - af
        C = 1.0 / 6.0 - beta - 0.5 * D
        h = self.dt
        V, A = float(self.motion.velocity(t)), float(self.motion.acceleration(t))
        iq, idx = self.q_index, self.wheel_index[wheels]
        state = (X[iq], Xd[iq], Xdd[iq])
        w_new, w_old = (None, None) if weights is None else weights
        if first:
            jump = self.deck_part(x, new, state, w_new, t)
            r1, r2 = self.rail(x, 1), self.rail(x, 2)
            rail = np.stack([self.rail(x, 0), V * r1, V**2 * r2 + A * r1, 3 * V * A * r2])
            if self.irregularity is not None and V > 0:
                e = 0.5 * V * h  # the profiles give derivatives up to 2: r⁽³⁾ by a central difference
                rail[3] += V**3 * (self.rail(x + e, 2) - self.rail(x - e, 2)) / (2 * e)
            target = rail + jump  # (y, ẏ, ÿ, y⃛) of the smooth ride
            y_t, v_t = target[0], target[1] + C * h**2 * target[3]
            ydd_t, a_t = target[2], target[2] + D * h * target[3]
            # Exudyn's λ at t = 0 came with its own wheel accelerations; the upward force −λ
            # gains m·(ÿ* − ÿ) once the wheels accelerate as the rail demands.
            self.initial_force_correction[wheels] = self.wheel_mass[wheels] * (ydd_t - Xdd[idx])
        else:
            both_w = None if weights is None else np.concatenate([w_new, w_old], axis=1)
            both = self.deck_part(np.concatenate([x, x]), np.concatenate([new, old]), state, both_w, t)
            if self.moving_rail is not None:
                both = both + self.moving_rail(np.concatenate([x, x]), np.concatenate([new, old]), t)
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
        self.time_s += time.perf_counter() - t0
