"""A passage without the coupling solve: the structure under given wheel forces, by modes, and the train on it.

The error estimates of a reduced structure (`fe_frame.reduction.truncation`) compare two
structures under the same moving wheel forces P_i(t) at the wheels' positions x_i(t): the full FE
model and the reduced one. Both are taken apart into uncoupled oscillators:

* the full model: its normal modes up to ``f_dynamic`` integrated exactly
  (`fe_frame.fem.modal_recursion.ModalRecursion`), and everything above as its static
  residual (K⁻¹ − Φ Ω⁻² Φᵀ) F(t): exact in the quasi-static limit (the mode-acceleration method);
* a reduced model: the eigenvectors of its (K_r, M_r) (its Ritz modes), those up to
  ``f_dynamic`` integrated exactly, those above quasi-statically.

``f_dynamic`` is at most a quarter of the sampling rate: a mode above it would ring at a
frequency the samples alias into the filter band, while both back ends integrate such a mode
with a step longer than a tenth of its period, where it answers as a static shape with a
ringing at the step's Nyquist rate (above the filter band). Accelerations of the quasi-static
parts are the second differences of their displacements. Every structure starts at rest in
static equilibrium under the forces at t = 0, as the coupled runs do (a wheel on the deck at t = 0
stands on its static deflection).

`Passage` holds one scenario's time grid, wheel positions, rail and output rows; `Passage.coordinates`
integrates a structure (`ModalSet`) under wheel forces, and `Passage.answer` gives its histories at the
output points and under the wheels: y, ẏ = G u̇ + V G′u and ÿ = G ü + 2V G′u̇ + V² G″u + a G′u along each
wheel's path (V(t), a(t) the train's speed and acceleration: every wheel of a rigid train shares them), as
the coupled system has them (`fe_frame.solver.coupled`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from fe_frame.fem.modal_recursion import ModalRecursion
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.reduction.bands import modes_up_to
from fe_frame.scenario import Scenario
from fe_frame.time_grid import sample_times
from fe_frame.vehicles.train import train_matrices
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, step_loads

#: Highest mode integrated dynamically, as a share of the sampling rate 1/dt (module notes).
DYNAMIC_SHARE = 0.25
#: Floats of the deck histories held at once (deck DOFs × steps): long runs go in blocks of steps.
BLOCK_FLOATS = 4_000_000


@dataclass(frozen=True)
class ModalSet:
    """A structure as uncoupled oscillators on the deck DOFs and output points.

    Attributes
    ----------
    deck : ndarray, shape (n_dd, m)
        The oscillators' shapes at the deck DOFs (`Passage.deck_dofs`).
    out : ndarray, shape (n_p, m)
        Their shapes at the output points.
    omega, zeta : ndarray, shape (m,)
        Circular frequencies [rad/s] and damping ratios [-].
    residual_deck, residual_out : ndarray, shapes (n_dd, n_dd) and (n_p, n_dd), or None
        The static residual flexibility of the rest (the full model only) [m/N].
    """

    deck: np.ndarray
    out: np.ndarray
    omega: np.ndarray
    zeta: np.ndarray
    residual_deck: np.ndarray | None = None
    residual_out: np.ndarray | None = None


@dataclass(frozen=True)
class Answer:
    """Histories of a structure under wheel forces.

    Attributes
    ----------
    u, a : ndarray, shape (n_p, n_t)
        Displacement [m] and acceleration [m/s²] (unfiltered) at the output points.
    y, yd, ydd : ndarray, shape (n_w, n_t)
        Deck deflection under each wheel and its time derivatives along the wheel's path
        [m, m/s, m/s²] (0 off the deck).
    """

    u: np.ndarray
    a: np.ndarray
    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray

    def __sub__(self, other: Answer) -> Answer:
        return Answer(*(getattr(self, k) - getattr(other, k) for k in ("u", "a", "y", "yd", "ydd")))

    def __add__(self, other: Answer) -> Answer:
        return Answer(*(getattr(self, k) + getattr(other, k) for k in ("u", "a", "y", "yd", "ydd")))


@dataclass(frozen=True)
class Coordinates:
    """The oscillators' histories under one set of wheel forces.

    Attributes
    ----------
    q, qd, qdd : ndarray, shape (m, n_t)
        Coordinates and their first and second time derivatives.
    loads : sparse matrix, shape (n_t, n_dd), or None
        The deck loads (kept for the full model's static residual).
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    loads: object = None


def _derivative(h: np.ndarray, dt: float) -> np.ndarray:
    """dh/dt along the last axis by backward differences, 0 at the start (at rest).

    Backward, as an implicit integrator sees it: the state at a step does not know the next one.
    A wheel's last sample on the deck must not feel the step of the deck's static residual when
    its load leaves the deck in the next one (a central difference put that step into its
    acceleration, and 20 times the measured error into the contact-force estimate).
    """
    d = np.zeros_like(h)
    d[..., 1:] = np.diff(h, axis=-1) / dt
    return d


class Passage:
    """One scenario's passage, ready to load structures with wheel forces.

    Parameters
    ----------
    model : StructureModel
    scenario : Scenario
        Train, motion (constant speed), rail, time grid and output points; a scenario without
        outputs is read at ``points`` instead.
    points : tuple of OutputPoint
        The output points (default: the scenario's).
    """

    def __init__(self, model: StructureModel, scenario: Scenario, points: tuple) -> None:
        self.model = model
        self.scenario = scenario
        self.dt = float(scenario.dt)
        self.t = sample_times(scenario.duration(model.deck.length), self.dt)
        self.speed = np.asarray(scenario.motion.velocity(self.t), dtype=float)  # (n_t,) V(t) [m/s]
        self.accel = np.asarray(scenario.motion.acceleration(self.t), dtype=float)  # (n_t,) a(t) [m/s²]
        self.train = train_matrices(scenario.train)
        deck = model.deck
        dd = deck.dofs[deck.dofs >= 0]
        self.deck_dofs = np.unique(dd)
        self._deck_pos = np.full(model.system.dofs.n_free, -1, dtype=int)
        self._deck_pos[self.deck_dofs] = np.arange(self.deck_dofs.size)
        kin = WheelKinematics(deck, scenario.motion, np.asarray(scenario.wheel_s))
        self.step, self.wheel, pts = kin.deck_points(self.t, derivatives=2)
        self._cols = np.maximum(self._deck_pos[pts.columns], 0)  # a fixed DOF's weight is 0 (`DeckPoints.columns`)
        self._w = pts.weights  # (3, n_pairs, 4): w, w', w'' of the wheels on the deck at each step
        self._w0 = pts.weights[0]
        x = kin.positions(self.t).T  # (n_w, n_t)
        irr = scenario.irregularity
        if irr is None:
            self.rail = tuple(np.zeros_like(x) for _ in range(3))
        else:
            V, A = self.speed, self.accel
            r1 = irr(x, 1)
            self.rail = (irr(x, 0), V * r1, V**2 * irr(x, 2) + A * r1)
        self.points = tuple(points)
        self.out_rows = model.output_matrix(self.points)  # (n_p, n_free), sparse
        self._lu = None
        self._recursions: dict = {}

    @property
    def n_t(self) -> int:
        return int(self.t.size)

    # -- structures ---------------------------------------------------------------------
    def _zeta(self, shapes: np.ndarray, omega: np.ndarray) -> np.ndarray:
        m = self.model
        D = shapes.T @ m.damping.matvec(m.system.M, m.system.K, shapes)
        return np.maximum(np.diag(D), 0.0) / (2.0 * omega)

    def full_set(self, f_dynamic: float) -> ModalSet:
        """The full FE model: its modes up to ``f_dynamic`` [Hz] and the static residual of the rest."""
        modes = modes_up_to(self.model, f_dynamic)
        keep = np.flatnonzero(modes.frequencies_hz <= f_dynamic)
        phi, om = modes.shapes[:, keep], modes.omega[keep]
        deck_phi = phi[self.deck_dofs]
        out_phi = np.asarray(self.out_rows @ phi)
        if self._lu is None:
            self._lu = spla.splu(self.model.system.K.tocsc())
        n_free = self.model.system.dofs.n_free
        E = np.zeros((n_free, self.deck_dofs.size))
        E[self.deck_dofs, np.arange(self.deck_dofs.size)] = 1.0
        flex = self._lu.solve(E)  # K⁻¹ at the deck DOFs' unit loads, (n_free, n_dd)
        res_deck = flex[self.deck_dofs] - (deck_phi / om**2) @ deck_phi.T
        res_out = np.asarray(self.out_rows @ flex) - (out_phi / om**2) @ deck_phi.T
        return ModalSet(deck_phi, out_phi, om, self._zeta(phi, om), 0.5 * (res_deck + res_deck.T), res_out)

    def reduced_set(self, reduced: ReducedModel) -> ModalSet:
        """A reduced structure as its Ritz modes (module notes)."""
        lam, vec = sla.eigh(reduced.K, reduced.M)
        om = np.sqrt(np.maximum(lam, 0.0))
        T = reduced.basis @ vec
        D = vec.T @ reduced.D @ vec
        zeta = np.maximum(np.diag(D), 0.0) / (2.0 * np.maximum(om, 1e-300))
        return ModalSet(T[self.deck_dofs], np.asarray(self.out_rows @ T), om, zeta)

    # -- loads and answers --------------------------------------------------------------
    def deck_loads(self, forces: np.ndarray):  # noqa: ANN201 (sparse matrix)
        """Consistent deck loads of upward rail forces on the wheels ``forces`` (n_w, n_t) [N]: sparse (n_t, n_dd)."""
        return step_loads(self.step, -forces[self.wheel, self.step], self._cols, self._w0, self.n_t,
                          self.deck_dofs.size)

    def coordinates(self, structure: ModalSet, forces: np.ndarray, f_dynamic: float) -> Coordinates:
        """The oscillators' histories under the rail forces ``forces`` (n_w, n_t) [N] (module notes)."""
        dt = self.dt
        F = self.deck_loads(forces)  # (n_t, n_dd)
        p = np.asarray((F @ structure.deck).T)  # (m, n_t)
        om = structure.omega
        dyn = om / (2 * np.pi) <= f_dynamic
        q, qd, qdd = np.empty_like(p), np.empty_like(p), np.empty_like(p)
        if np.any(dyn):
            p0 = p[dyn, :1]
            rec = self._recursion(om[dyn], structure.zeta[dyn])
            qq, qv, qa = rec.integrate(p[dyn] - p0)
            q[dyn] = qq + p0 / om[dyn, None] ** 2  # from static equilibrium under the loads at t = 0
            qd[dyn], qdd[dyn] = qv, qa
        qs = ~dyn
        if np.any(qs):
            q[qs] = p[qs] / om[qs, None] ** 2
            qd[qs] = _derivative(q[qs], dt)
            qdd[qs] = _derivative(qd[qs], dt)
        return Coordinates(q, qd, qdd, F if structure.residual_deck is not None else None)

    def _recursion(self, omega: np.ndarray, zeta: np.ndarray) -> ModalRecursion:
        key = (omega.tobytes(), zeta.tobytes())
        rec = self._recursions.get(key)
        if rec is None:
            rec = self._recursions[key] = ModalRecursion.build(omega, zeta, self.dt)
        return rec

    def answer(self, structure: ModalSet, coords: Coordinates, subset: np.ndarray | None = None) -> Answer:
        """Histories at the output points and under the wheels of ``structure`` from its ``coords``
        (only the oscillators ``subset``, and no static residual, if given)."""
        dt = self.dt
        pick = slice(None) if subset is None else np.asarray(subset, dtype=int)
        q, qd, qdd = coords.q[pick], coords.qd[pick], coords.qdd[pick]
        out, deck = structure.out[:, pick], structure.deck[:, pick]
        u, a = out @ q, out @ qdd
        residual = subset is None and structure.residual_deck is not None
        if residual:
            res_out = np.asarray(coords.loads @ structure.residual_out.T).T  # (n_p, n_t)
            u = u + res_out
            a = a + _derivative(_derivative(res_out, dt), dt)
        n_w = self.train.n_w
        y, yd, ydd = (np.zeros((n_w, self.n_t)) for _ in range(3))
        per_step = max(1, deck.shape[0] * 4)
        block = max(1, min(self.n_t, BLOCK_FLOATS // per_step))
        for k0 in range(0, self.n_t, block):
            k1 = min(self.n_t, k0 + block)
            # Deck displacement, velocity, acceleration over the steps k0 … k1 (n_dd, n_b) each.
            ud, vd, ad = deck @ q[:, k0:k1], deck @ qd[:, k0:k1], deck @ qdd[:, k0:k1]
            if residual:
                lo, hi = max(k0 - 2, 0), min(k1 + 2, self.n_t)  # margin for the differences
                res = np.asarray(coords.loads[lo:hi] @ structure.residual_deck).T
                res_v = _derivative(res, dt)
                res_a = _derivative(res_v, dt)
                ud, vd, ad = (ud + res[:, k0 - lo:k1 - lo], vd + res_v[:, k0 - lo:k1 - lo],
                              ad + res_a[:, k0 - lo:k1 - lo])
            sel = (self.step >= k0) & (self.step < k1)
            st, wh, cols = self.step[sel] - k0, self.wheel[sel], self._cols[sel]
            w0, w1, w2 = self._w[0][sel], self._w[1][sel], self._w[2][sel]
            su, sv, sa = ud[cols, st[:, None]], vd[cols, st[:, None]], ad[cols, st[:, None]]
            y[wh, st + k0] = np.einsum("pk,pk->p", w0, su)
            V, A = self.speed[st + k0], self.accel[st + k0]
            slope_u = np.einsum("pk,pk->p", w1, su)
            yd[wh, st + k0] = np.einsum("pk,pk->p", w0, sv) + V * slope_u
            ydd[wh, st + k0] = (np.einsum("pk,pk->p", w0, sa) + 2 * V * np.einsum("pk,pk->p", w1, sv)
                                + V**2 * np.einsum("pk,pk->p", w2, su) + A * slope_u)
        return Answer(u, a, y, yd, ydd)
