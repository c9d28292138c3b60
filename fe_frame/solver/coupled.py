"""The coupled vehicle–structure system with wheels held on the rail (thesis eq. 3.9, 3.29, 3.50).

Unknowns X = (u, z): structure DOFs u (full FE or reduced) and the free vehicle DOFs z.
Each wheel follows the deck: y_i = G(x_i)·u + r(x_i), where G holds the deck interpolation at
the wheel's position x_i(t) = x_lead(t) − s_i (zero off the deck: rigid approach track), both
from the one wheel kinematics (`fe_frame.vehicles.wheel_kinematics`) of the train's prescribed
motion, with ẋ_i = v(t) and ẍ_i = a(t) the train's speed and acceleration. With ' = d/dx,
dG/dt = v G' and dv/dt = a, so

    ẏ = G u̇ + v G' u + v r',
    ÿ = G ü + 2v G' u̇ + v² G'' u + a G' u + v² r'' + a r'

(the derivative of v G' u is a G' u + v² G'' u + v G' u̇; that of G u̇ adds v G' u̇). The
convective terms 2v G' u̇ and v² G'' u are the moving contact point on a moving, deflected deck;
a G' u and a r' come from the change of speed, zero at constant speed. Eliminating y gives
(eq. 3.9 generalised to every vehicle model and to a changing speed)

    M(t) Ẍ + C(t) Ẋ + K(t) X = f(t),

whose structure block gains G^T m G (mass), G^T (2v m G' + c G) (convective damping) and
G^T (v² m G'' + a m G' + v c G' + k G) (stiffness), m, c, k the wheel's mass and the dampers and
springs on it. Vehicle DOFs are measured from static equilibrium on a level track, so the wheels
press the deck with their static loads W plus the dynamic part. A prescribed horizontal load
history on the deck (braking, traction: `fe_frame.vehicles.longitudinal`) adds to f(t).

The effective matrix A(t) = M + c_c·C + c_k·K of an implicit step differs from its
constant structure part A0 only through G, G', G'' of the wheels on the deck (and v, a). For
the full FE model the step solves with A0's factorisation (done once) and a Woodbury
correction of rank = number of wheels on the deck, using the columns of A0⁻¹ at the deck DOFs
(`fe_frame.solver.deck_columns`). No factorisation of the full system happens inside the time loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.fem.deck import transpose_rows
from fe_frame.solver.deck_columns import DeckColumns
from fe_frame.solver.structure_operator import FullStructure, StructureOperator
from fe_frame.track.irregularity import Irregularity
from fe_frame.vehicles.longitudinal import LongitudinalLoads
from fe_frame.vehicles.motion import ConstantSpeed, TrainMotion
from fe_frame.vehicles.plugin import refuse_plugins
from fe_frame.vehicles.train import TrainMatrices
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, block_length


@dataclass
class Kinematics:
    """Wheel positions, rail interpolation and the train's speed at one time.

    ``on`` (n_w,) marks wheels on the deck; ``idx`` (p, k) and ``G`` (3, p, k) are the row
    blocks of the p wheels on the deck; ``r`` (3, n_w) holds r, r', r'' at every wheel; ``v``
    [m/s] and ``a`` [m/s²] are the train's speed and acceleration; ``h`` the horizontal deck
    loads (row blocks (q, k), their values and forces (q,)), or None.
    """

    x: np.ndarray
    on: np.ndarray
    idx: np.ndarray
    G: np.ndarray
    r: np.ndarray
    v: float = 0.0
    a: float = 0.0
    h: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


class CoupledSystem:
    """Matrices, loads and step solves of the coupled system (built-in vehicles; a plug-in's is refused).

    Parameters
    ----------
    structure : FullStructure or ReducedStructure
    train : TrainMatrices
    motion : TrainMotion
        The train's prescribed motion (`fe_frame.vehicles.motion`), at any speed history.
    irregularity : callable or None
        r(x, derivative) [m]; None for a smooth rail.
    longitudinal : LongitudinalLoads or None
        Horizontal forces of the train on the deck (braking, traction), added to f(t).
    """

    def __init__(self, structure: StructureOperator, train: TrainMatrices, motion: TrainMotion,
                 irregularity: Irregularity | None = None, longitudinal: LongitudinalLoads | None = None) -> None:
        refuse_plugins(train, "the coupled system")  # its matrices hold the wheels, not the bodies
        self.s = structure
        self.tr = train
        self.motion = motion
        self.wheels = WheelKinematics(structure.deck, motion, train.wheel_s)
        self.irr = irregularity
        self.longitudinal = longitudinal
        self.n_s = structure.n
        self.n_z = train.n_z
        self.n = self.n_s + self.n_z
        self._coeffs: tuple[float, float] | None = None
        self._columns: DeckColumns | None = None
        self._solves_before = 0
        self._kin_cache: tuple[float, Kinematics] | None = None
        self._grid: tuple[float, float, tuple[float, ...], int] | None = None
        self._blocks: dict[float, tuple[int, list[Kinematics]]] = {}

    @property
    def n_column_solves(self) -> int:
        """Solves of the structure for the wheels' deck columns (`fe_frame.solver.deck_columns`)."""
        return self._solves_before + (self._columns.n_column_solves if self._columns is not None else 0)

    # -- kinematics ---------------------------------------------------------------------
    def set_time_grid(self, t0: float, dt: float, phases: tuple[float, ...], n_steps: int) -> None:
        """Announce that kinematics will be asked at t0 + (k + phase)·dt, k = 0 … ``n_steps``.

        They are then computed in vectorised blocks of steps (`block_length`), which removes
        most of the per-step Python cost of locating wheels and evaluating rows. Any other
        time still works (computed on its own).
        """
        self._grid = (float(t0), float(dt), tuple(float(p) for p in phases), int(n_steps))
        self._blocks = {}

    def kinematics(self, t: float) -> Kinematics:
        """Wheel positions and deck rows at time t (the last one is cached: a step asks 3 times)."""
        if self._kin_cache is not None and self._kin_cache[0] == t:
            return self._kin_cache[1]
        kin = self._from_grid(t)
        if kin is None:
            kin = self._kinematics_many(np.array([t]))[0]
        self._kin_cache = (t, kin)
        return kin

    def _from_grid(self, t: float) -> Kinematics | None:
        if self._grid is None:
            return None
        t0, dt, phases, n_steps = self._grid
        for ph in phases:
            kf = (t - t0) / dt - ph
            k = int(round(kf))
            if k < 0 or abs(kf - k) > 1e-7:
                continue
            start, block = self._blocks.get(ph, (0, []))
            if not start <= k < start + len(block):
                # Per wheel: 4 numbers (3 derivatives, an index) per row entry, and r, r', r'', x.
                per_wheel = 4 * self.n_s + 4 if self.s.dense else 20
                size = block_length(max(n_steps + 1 - k, 1), self.tr.n_w * per_wheel)
                times = t0 + (k + ph + np.arange(size)) * dt
                block = self._kinematics_many(times)
                start = k
                self._blocks[ph] = (start, block)
            return block[k - start]
        return None

    def _kinematics_many(self, times: np.ndarray) -> list[Kinematics]:
        """Kinematics at each of ``times`` (n_t,), computed in one vectorised pass."""
        blk = self.wheels.block(times)
        x, on, counts = blk.x, blk.on, blk.counts
        if blk.step.size:
            idx_all, G_all = self.s.deck_rows(blk.points)  # rows in time-major order
        else:
            idx_all, G_all = np.zeros((0, 4), dtype=int), np.zeros((3, 0, 4))
        if self.irr is None:
            r_all = np.zeros((3,) + x.shape)
        else:
            r_all = np.stack([self.irr(x, d) for d in range(3)])
        ends = np.cumsum(counts)
        speeds, accelerations = blk.velocity.tolist(), blk.acceleration.tolist()
        h = self._horizontal(times)
        out = []
        for i in range(times.size):
            a, b = ends[i] - counts[i], ends[i]
            out.append(Kinematics(x[i], on[i], idx_all[a:b], G_all[:, a:b], r_all[:, i], speeds[i], accelerations[i],
                                  None if h is None else h[i]))
        return out

    def _horizontal(self, times: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
        """Per time, the horizontal deck loads as (row columns (q, k), row values (q, k), forces (q,)), or None."""
        if self.longitudinal is None:
            return None
        step, points, fx = self.longitudinal.forces(times)
        cols, vals = self.s.horizontal_rows(points, self.longitudinal.height)
        ends = np.searchsorted(step, np.arange(times.size + 1))
        return [(cols[a:b], vals[a:b], fx[a:b]) for a, b in zip(ends[:-1], ends[1:])]

    def _g(self, kin: Kinematics, d: int, u: np.ndarray) -> np.ndarray:
        """G^(d) u for the wheels on the deck, shape (p,)."""
        return np.einsum("pk,pk->p", kin.G[d], u[kin.idx]) if kin.idx.size else np.zeros(0)

    def _gt(self, kin: Kinematics, w: np.ndarray) -> np.ndarray:
        """Gᵀ w for on-deck wheel forces w (p,), shape (n_s,)."""
        return transpose_rows(kin.idx, kin.G[0], w, self.n_s)

    def wheel_motion(self, kin: Kinematics, u, v, a=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # noqa: ANN001
        """(y, ẏ, ÿ) of every wheel, each (n_w,), from the structure state (u, v, a); a = None: ü = 0 (module notes)."""
        V, A = kin.v, kin.a
        y = kin.r[0].copy()
        yd = V * kin.r[1]
        ydd = V**2 * kin.r[2] + A * kin.r[1]
        if kin.idx.size:
            on, idx = kin.on, kin.idx
            gu = np.einsum("dpk,pk->dp", kin.G, u[idx])
            gv = np.einsum("dpk,pk->dp", kin.G[:2], v[idx])
            y[on] += gu[0]
            yd[on] += gv[0] + V * gu[1]
            ydd[on] += 2 * V * gv[1] + V**2 * gu[2] + A * gu[1]
            if a is not None:
                ydd[on] += self._g(kin, 0, a)
        return y, yd, ydd

    def contact_forces(self, kin: Kinematics, y, yd, ydd, z, zd) -> np.ndarray:
        """Upward rail force on each wheel, static load included [N], shape (n_w,)."""
        tr = self.tr
        return tr.static_loads + tr.m_w * ydd + tr.c_w * yd + tr.k_w * y + tr.Cwz @ zd + tr.Kwz @ z

    # -- step operators -----------------------------------------------------------------
    def residual(self, t: float, X: np.ndarray, Xd: np.ndarray) -> np.ndarray:
        """f(t) − C(t)·Ẋ − K(t)·X, shape (n,): the right-hand side for the accelerations."""
        kin = self.kinematics(t)
        u, z = X[: self.n_s], X[self.n_s :]
        v, zd = Xd[: self.n_s], Xd[self.n_s :]
        y, yd, ydd_no_a = self.wheel_motion(kin, u, v)
        # Wheel forces with the (unknown) structure acceleration left out: they move to A.
        P = self.contact_forces(kin, y, yd, ydd_no_a, z, zd)
        b_u = -self.s.damping_stiffness_matvec(v, u)
        if kin.idx.size:
            b_u -= self._gt(kin, P[kin.on])
        if kin.h is not None and kin.h[2].size:
            b_u += transpose_rows(kin.h[0], kin.h[1], kin.h[2], self.n_s)
        tr = self.tr
        b_z = -(tr.Czz @ zd + tr.Kzz @ z + tr.Cwz.T @ yd + tr.Kwz.T @ y)
        return np.concatenate([b_u, b_z])

    def set_coefficients(self, cc: float, ck: float, *, cm: float = 1.0) -> None:
        """Fix A = cm·M + cc·C + ck·K for all later `solve` calls and factorise its constant parts
        (cm = 0, cc = 0, ck = 1 with V = 0 gives the static stiffness, see `static_state`)."""
        self._coeffs = (cc, ck)
        self._lambda_cache = None
        tr = self.tr
        self.Azz = cm * tr.Mzz + cc * tr.Czz + ck * tr.Kzz
        # n_z is small (≤ ~10 per car): an explicit inverse makes each use one matvec.
        self.Azz_inv = np.linalg.inv(self.Azz) if self.n_z else np.zeros((0, 0))
        self.F = cc * tr.Cwz + ck * tr.Kwz  # (n_w, n_z)
        if self.n_z:
            AzF = self.Azz_inv @ self.F.T  # Azz⁻¹ Fᵀ, (n_z, n_w)
            self.Q0 = self.F @ AzF  # F Azz⁻¹ Fᵀ
            self._FAC = self.F @ (self.Azz_inv @ tr.Cwz.T)  # Q1 = ck·v·F Azz⁻¹ Cwzᵀ at speed v
        else:
            self.Q0 = np.zeros((tr.n_w, tr.n_w))
            self._FAC = np.zeros((tr.n_w, tr.n_w))
        self.pa = cm * tr.m_w + cc * tr.c_w + ck * tr.k_w
        # Wheels that change the effective matrix: a moving force (no mass, no spring) does not,
        # so a moving-force run needs no Woodbury correction at all. At constant speed the terms
        # are those of that speed; a changing speed takes every term that some speed makes non-zero.
        V = self.motion.constant_speed
        pb, pc, Q1 = self._speed_terms(V, 0.0) if V is not None else self._speed_terms(1.0, 1.0)
        self._coupled = (self.pa != 0) | (pb != 0) | (pc != 0) | np.any(self.Q0 != 0, 1) | np.any(Q1 != 0, 1)
        if isinstance(self.s, FullStructure):
            self.A0 = self.s.factor(cm, cc, ck)
            if self._columns is not None:
                self._solves_before += self._columns.n_column_solves
            span = float(tr.wheel_s.max() - tr.wheel_s.min()) if tr.n_w else 0.0
            self._columns = DeckColumns(self.A0, self.s.deck, self.n_s, span, tr.n_w)
        else:
            self.A0_dense = self.s.effective(cm, cc, ck)

    def _speed_terms(self, V: float, A: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pb, pc, Q1) of the effective matrix at speed V [m/s] and acceleration A [m/s²] (module notes):
        the wheels' G' and G'' weights 2cc·V·m + ck·V·c + ck·A·m and ck·V²·m, and ck·V·F Azz⁻¹ Cwzᵀ."""
        cc, ck = self._coeffs
        tr = self.tr
        pb = 2 * cc * V * tr.m_w + ck * V * tr.c_w + ck * A * tr.m_w
        return pb, ck * V**2 * tr.m_w, ck * V * self._FAC

    def _lambda(self, kin: Kinematics, on: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """P0, P1, P2 (p, p) of W = P0 G + P1 G' + P2 G'' for the wheels ``on`` at the speed of ``kin``
        (cached by set and speed)."""
        key = (on.tobytes(), kin.v, kin.a)
        if self._lambda_cache is not None and self._lambda_cache[0] == key:
            return self._lambda_cache[1]
        P = self._lambda_uncached(on, *self._speed_terms(kin.v, kin.a))
        self._lambda_cache = (key, P)
        return P

    def _coupled_rows(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(mask over all wheels, idx, G) of the on-deck wheels that enter the effective matrix."""
        sel = self._coupled[kin.on]
        return kin.on & self._coupled, kin.idx[sel], kin.G[:, sel]

    def _lambda_uncached(self, on: np.ndarray, pb: np.ndarray, pc: np.ndarray,
                         Q1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        P0 = np.diag(self.pa[on]) - self.Q0[np.ix_(on, on)]
        P1 = np.diag(pb[on]) - Q1[np.ix_(on, on)]
        P2 = np.diag(pc[on])
        return P0, P1, P2

    def solve(self, t: float, b: np.ndarray) -> np.ndarray:
        """Solve A(t)·Ẍ = b with the coefficients of `set_coefficients`, shape (n,)."""
        if self._coeffs is None:
            raise RuntimeError("call set_coefficients before solve")
        kin = self.kinematics(t)
        b_u, b_z = b[: self.n_s], b[self.n_s :]
        on = kin.on
        if self.n_z:
            Azb = self.Azz_inv @ b_z
            c = b_u - (self._gt(kin, (self.F @ Azb)[on]) if kin.idx.size else 0.0)
        else:
            Azb = np.zeros(0)
            c = b_u
        if not self.s.dense:
            a_u = self._solve_woodbury(kin, c)
        else:
            a_u = self._solve_dense(kin, c)
        if self.n_z:
            # A_zu a_u = Fᵀ G a_u + ck V Cwzᵀ G' a_u (on-deck wheels only)
            ga = np.zeros(self.tr.n_w)
            gpa = np.zeros(self.tr.n_w)
            if kin.idx.size:
                ga[on] = self._g(kin, 0, a_u)
                gpa[on] = self._g(kin, 1, a_u)
            ck = self._coeffs[1]
            hz = self.F.T @ ga + ck * kin.v * (self.tr.Cwz.T @ gpa)
            a_z = Azb - self.Azz_inv @ hz
        else:
            a_z = np.zeros(0)
        return np.concatenate([a_u, a_z])

    def _solve_dense(self, kin: Kinematics, c: np.ndarray) -> np.ndarray:
        A = self.A0_dense.copy()
        on, _, G = self._coupled_rows(kin)
        if G.shape[1]:
            P = self._lambda(kin, on)
            # (p, r) rows: idx is 0..r-1 in every row of a reduced model
            A += G[0].T @ (P[0] @ G[0] + P[1] @ G[1] + P[2] @ G[2])
        return np.linalg.solve(A, c)

    def _solve_woodbury(self, kin: Kinematics, c: np.ndarray) -> np.ndarray:
        y = self.A0.solve(c)
        on, idx, G = self._coupled_rows(kin)
        if not idx.size:
            return y
        p, k = idx.shape
        f, inv = np.unique(idx.ravel(), return_inverse=True)  # active DOFs; (p k,) -> f
        S = self._columns.block(f)  # A0⁻¹ restricted to the active DOFs, (n_f, n_f)
        # Row blocks as (n_f, p) matrices: B_d[f(i,l), i] += G_d[i, l]
        owner = np.repeat(np.arange(p), k)
        B = np.zeros((3, f.size, p))
        np.add.at(B, (slice(None), inv, owner), G.reshape(3, -1))
        X = S @ B[0]  # (n_f, p): A0⁻¹ Gᵀ at the active DOFs
        P = self._lambda(kin, on)
        cap = np.eye(p) + sum(P[d] @ (B[d].T @ X) for d in range(3))
        yf = y[f]
        s = np.linalg.solve(cap, sum(P[d] @ (B[d].T @ yf) for d in range(3)))
        g_s = np.zeros(self.n_s)
        np.add.at(g_s, f, B[0] @ s)  # Gᵀ s
        return y - self.A0.solve(g_s)

    # -- initial state ------------------------------------------------------------------
    def initial_state(self, t: float) -> np.ndarray:
        """X (n,) to start from at t: `static_state` if a vehicle wheel (mass, spring or damper on it) is on
        the deck, else zeros (undeformed structure at rest, vehicles in their static equilibrium).

        Moving forces keep the rest start: a run of them must stay the sum of its time-shifted
        single-force runs (a sweep's superposition of moving forces), each arriving on an unloaded structure.
        """
        tr = self.tr
        vehicle = (tr.m_w != 0) | (tr.k_w != 0) | (tr.c_w != 0)
        if tr.n_z:
            vehicle |= np.any(tr.Kwz != 0, 1) | np.any(tr.Cwz != 0, 1)
        if not np.any(self.kinematics(t).on & vehicle):
            return np.zeros(self.n)
        return self.static_state(t)

    def static_state(self, t: float) -> np.ndarray:
        """X (n,) of structure and vehicles at rest in static equilibrium with the wheels where they are at t.

        Why: a wheel on an unloaded structure at rest is a load step: the node under it (a frame
        joint, held by the column's axial stiffness) accelerates at once, the contact force starts
        below the static load and unresolved stiff modes ring. Solved with V = 0: A = K of the
        coupled system (no inertia, no convective terms).
        """
        at_rest = CoupledSystem(self.s, self.tr, ConstantSpeed(float(self.motion.position(t)), 0.0), self.irr)
        at_rest.set_coefficients(0.0, 1.0, cm=0.0)
        zero = np.zeros(self.n)
        return at_rest.solve(0.0, at_rest.residual(0.0, zero, zero))  # under the weights: braking acts from t = 0

    def initial_acceleration(self, t: float, X: np.ndarray, Xd: np.ndarray) -> np.ndarray:
        """Ẍ(t) from M(t) Ẍ = f − C Ẋ − K X, with one factorisation of M(t) (before the loop)."""
        saved = self._coeffs
        self.set_coefficients(0.0, 0.0)
        a = self.solve(t, self.residual(t, X, Xd))
        if saved is not None:
            self.set_coefficients(*saved)
        else:
            self._coeffs = None
        return a
