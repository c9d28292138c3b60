"""Moving forces on a normal-mode model: exact modal recursion, vectorised over runs.

A moving force carries no mass, so the structure stays linear and time invariant and each
kept mode is an independent oscillator q̈_n + 2ζ_nω_n q̇_n + ω_n² q_n = φ_nᵀ F(t) with
F(t) = −Σ_a P_a N(x_a(t))ᵀ, the consistent load of the axles on the deck (downward P_a,
shape functions N of the deck element under axle a at x_a(t) = x_lead(t) − s_a: the moving
axle loads of `fe_frame.vehicles.wheel_kinematics.axle_loads`). The
oscillators are integrated by `fe_frame.fem.modal_recursion.ModalRecursion` (exact for
the load linear between samples; no period error, no stability limit).

Displacements carry the static correction of the truncated modes (the mode-acceleration
method): u = Φq + (K⁻¹ − ΦΩ⁻²Φᵀ)F(t), exact in the quasi-static limit whatever the number
of modes kept. Velocities and accelerations are those of the kept modes (the EN check
counts accelerations only up to its cut-off, which the kept modes cover).

Damping must be diagonal on the kept modes (Rayleigh, or modal damping): a damping that
couples them (a non-proportional one, or a Craig–Bampton model) is refused by name.

Histories are computed in batches of runs (any trains × any speeds): per run, the loads of
all axles at all steps summed on the deck's DOFs (steps × deck DOFs) and one product of them with
the deck rows of the modes and of the static correction; per batch, the recursion of all
modes in blocks of steps (`fe_frame.fem.modal_blocks`).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fe_frame.fem.modal_recursion import ModalRecursion
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.post.filters import lowpass
from fe_frame.time_grid import step_times
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, axle_loads, axle_loads_at, end_impulse_loads

#: Largest off-diagonal term of ΦᵀCΦ, as a share of its largest diagonal term, before the
#: damping counts as coupling the modes (Rayleigh and modal damping leave ~1e-14 round-off).
COUPLING_TOLERANCE = 1e-8
#: Floats held per batch of runs (modal loads, states, histories): ~16 MB. Larger batches
#: gain nothing (the IIR and the products run per mode or per run anyway) and pay for fresh
#: pages: 160 MB batches made a cold 57-speed HSLM sweep 2.4x slower.
BATCH_FLOATS = 2_000_000
#: Output operators kept by `output_operators` (one per structure and set of output points in use).
OPERATOR_CACHE_SIZE = 32
_OPERATORS: OrderedDict[tuple[int, tuple[OutputPoint, ...], bool], tuple[Any, Any, np.ndarray | None]] = OrderedDict()


def output_operators(model: StructureModel, outputs: tuple[OutputPoint, ...],
                     static_correction: bool) -> tuple[Any, np.ndarray | None]:
    """(R, Z): the sparse map R (n_p, n_free) from free DOFs to the ``outputs``, and with ``static_correction``
    Z = (K⁻¹Rᵀ)ᵀ on the deck DOFs, shape (n_p, n_dd) (else None).

    Kept per process for each structure's matrices (models that differ in damping share them) and set
    of points: the factorisation of K is the dearest part of a `MovingLoadModel`, and it depends on
    neither the speed, the train nor the damping.
    """
    key = (id(model.system), tuple(outputs), bool(static_correction))
    hit = _OPERATORS.get(key)
    if hit is not None and hit[0] is model.system:
        _OPERATORS.move_to_end(key)
        return hit[1], hit[2]
    R = model.output_matrix(tuple(outputs))
    Z = None
    if static_correction and outputs:
        deck = model.deck
        deck_dofs = np.unique(deck.dofs[deck.dofs >= 0])
        lu = spla.splu(model.system.K.tocsc())
        Z = lu.solve(np.asarray(R.T.todense()))[deck_dofs].T  # K⁻¹Rᵀ on the deck DOFs
    _OPERATORS[key] = (model.system, R, Z)  # the model's matrices held: their id stays theirs
    while len(_OPERATORS) > OPERATOR_CACHE_SIZE:
        _OPERATORS.popitem(last=False)
    return R, Z


@dataclass(frozen=True)
class AxleSet:
    """The axles of one moving-force train.

    Attributes
    ----------
    s : ndarray, shape (n_a,)
        Positions behind the train's front end [m] (the first axle need not be at 0).
    loads : ndarray, shape (n_a,)
        Downward forces P [N].
    """

    s: np.ndarray
    loads: np.ndarray

    def __post_init__(self) -> None:
        s = np.asarray(self.s, dtype=float).ravel()
        P = np.asarray(self.loads, dtype=float).ravel()
        if s.size == 0 or s.shape != P.shape:
            raise ValueError(f"AxleSet needs as many loads as axle positions (at least one), got {s.size} "
                             f"positions and {P.size} loads")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(P))):
            raise ValueError("AxleSet.s and AxleSet.loads must be finite")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "loads", P)

    @property
    def length(self) -> float:
        """First to last axle [m]."""
        return float(self.s.max() - self.s.min())


class MovingLoadModel:
    """A normal-mode model with its output points, ready for moving-force runs.

    Parameters
    ----------
    model : StructureModel
        The full FE model (stiffness for the static correction, deck path, output rows).
    reduced : ReducedModel
        Mass-normalised normal modes (``kind == "modal"``) with a diagonal damping.
    outputs : tuple of OutputPoint
        Points whose histories are computed (any structure point, in its direction).
    static_correction : bool
        Add (K⁻¹ − ΦΩ⁻²Φᵀ)F to the displacements (module notes).
    match_end_impulses : bool
        Give the load held linear between samples the impulse of each axle's step on and off a
        deck end that can move (`fe_frame.vehicles.wheel_kinematics.end_impulse_loads`): the
        error of such a step falls from first to second order in dt.

    Raises
    ------
    ValueError
        If ``reduced`` is not a normal-mode model or its damping couples the modes.
    """

    def __init__(self, model: StructureModel, reduced: ReducedModel, outputs: tuple[OutputPoint, ...], *,
                 static_correction: bool = True, match_end_impulses: bool = False) -> None:
        if reduced.kind != "modal":
            raise ValueError(f"the moving-load fast path needs a normal-mode model, got reduced.kind = "
                             f"{reduced.kind!r}; use the reference back end")
        if not np.allclose(reduced.M, np.eye(reduced.n), rtol=0, atol=1e-9):
            raise ValueError("the moving-load fast path needs mass-normalised modes (reduced.M = I)")
        D = np.asarray(reduced.D)
        off = np.abs(D - np.diag(np.diag(D)))
        if off.max(initial=0.0) > COUPLING_TOLERANCE * max(np.abs(np.diag(D)).max(initial=0.0), 1e-300):
            i, j = np.unravel_index(np.argmax(off), D.shape)
            raise ValueError(
                f"damping couples modes {i + 1} and {j + 1} (ΦᵀCΦ[{i}, {j}] = {D[i, j]:.3g} against diagonal "
                f"{D[i, i]:.3g}, {D[j, j]:.3g}): the modal recursion needs damping that is diagonal on the modes "
                "(Rayleigh or modal); use the reference back end for this damping"
            )
        self.model = model
        self.reduced = reduced
        self.outputs = tuple(outputs)
        self.static_correction = bool(static_correction)
        self.match_end_impulses = bool(match_end_impulses)
        self.omega = np.asarray(reduced.omega, dtype=float)
        self.zeta = np.diag(D) / (2.0 * self.omega)
        deck = model.deck
        self.deck = deck
        free = deck.dofs[deck.dofs >= 0]
        self.deck_dofs = np.unique(free)  # (n_dd,) free DOFs the axles load
        self.basis_deck = np.asarray(reduced.basis[self.deck_dofs])  # (n_dd, r)
        R, Z = output_operators(model, self.outputs, self.static_correction)
        self.rows = np.asarray(R @ reduced.basis)  # (n_p, r)
        if Z is not None:
            self.residual = Z - (self.rows / self.omega**2) @ self.basis_deck.T
        else:
            self.residual = np.zeros((len(self.outputs), self.deck_dofs.size))

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    def recursion(self, dt: float) -> ModalRecursion:
        """The `ModalRecursion` of the kept modes at step ``dt`` [s] (`ModalRecursion.cached`)."""
        return ModalRecursion.cached(self.omega, self.zeta, dt)

    # -- loads ------------------------------------------------------------------------------
    def deck_loads(self, axles: AxleSet, motion: TrainMotion, n_t: int, dt: float) -> sp.csr_matrix:
        """Consistent loads F(t_k) [N] of ``axles`` moving by ``motion`` at t_k = k·dt, sparse, shape (n_t, n_free).

        `fe_frame.vehicles.wheel_kinematics.axle_loads`: row k holds the 4 shape-function
        weights of every axle on the deck at t_k, so a product with it costs 4 × (axles on the
        deck) per step, not the deck's DOF count (with ``match_end_impulses``, a few more at the
        samples next to the axles' entries and exits).
        """
        return axle_loads(WheelKinematics(self.deck, motion, axles.s), axles.loads, step_times(n_t - 1, dt),
                          match_end_impulses=self.match_end_impulses)

    def modal_loads(self, axles: AxleSet, motion: TrainMotion, n_t: int, dt: float, T: np.ndarray) -> np.ndarray:
        """`deck_loads` times ``T`` (n_free, k), shape (n_t, k), equal to round-off: the loads on the deck's
        DOFs summed per step (`fe_frame.vehicles.wheel_kinematics.axle_loads_at`) times T's deck rows, one
        dense product; the end impulses' few rows multiplied apart (a sparse sum less per run)."""
        kinematics, t = WheelKinematics(self.deck, motion, axles.s), step_times(n_t - 1, dt)
        out = axle_loads_at(kinematics, axles.loads, t, self.deck_dofs) @ T[self.deck_dofs]
        if self.match_end_impulses:
            out += end_impulse_loads(kinematics, axles.loads, t) @ T
        return out

    # -- runs -------------------------------------------------------------------------------
    def histories(self, runs: Sequence[tuple[AxleSet, TrainMotion, int]], dt: float, *,
                  f_cut: float | None = None, filtered: np.ndarray | None = None,
                  displacement: np.ndarray | None = None, velocity: np.ndarray | None = None,
                  acceleration: np.ndarray | None = None,
                  ) -> Iterator[tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]]:
        """Output-point histories of moving-force runs, computed in batches.

        Parameters
        ----------
        runs : sequence of (AxleSet, TrainMotion, n_t)
            Each run: its axles, the train's motion (`fe_frame.vehicles.motion`) and number of
            samples t_k = k·dt, k < n_t.
        dt : float
            Step [s].
        f_cut : float, optional
            Also low-pass filter the accelerations of the points ``filtered`` (indices, default
            all) at ``f_cut`` [Hz] with `fe_frame.post.filters.lowpass`, each run on its own
            record. The filter is linear, so it runs on whichever is fewer, the modal
            accelerations or the points' (equal to round-off).
        displacement, velocity, acceleration : ndarray of int, optional
            Indices of the output points whose histories of that quantity are computed
            (default all; an empty array: none). Only the displacement points get the static
            correction.

        Yields
        ------
        (i, u, v, a, a_f) : int, ndarrays of shapes (n_u, n_t_i), (n_v, n_t_i), (n_a, n_t_i), and (n_f, n_t_i) or None
            Run index into ``runs`` and its displacement (static correction included when
            enabled), velocity and acceleration at the chosen points [m, m/s, m/s²], and the
            filtered accelerations (None without ``f_cut``). Runs come in batches of
            similar length, not in the order given.
        """
        rec = self.recursion(dt)
        r, n_p = self.n_modes, len(self.outputs)

        def chosen(idx: np.ndarray | None) -> np.ndarray:
            return np.arange(n_p) if idx is None else np.asarray(idx, dtype=int).ravel()

        filt, iu, iv, ia = (chosen(k) for k in (filtered, displacement, velocity, acceleration))
        rows_f, rows_u, rows_v, rows_a = (self.rows[k] for k in (filt, iu, iv, ia))
        n_u = iu.size if self.static_correction else 0
        # Modal loads and the displacement points' static corrections from the deck-DOF loads in one product.
        T_deck = np.hstack([self.basis_deck, self.residual[iu].T]) if n_u else self.basis_deck  # (n_dd, r + n_u)
        T = np.zeros((self.deck.n_free, T_deck.shape[1]))  # zero rows off the deck: loads act on deck DOFs only
        T[self.deck_dofs] = T_deck
        order = np.argsort([run[2] for run in runs], kind="stable")[::-1]
        modal_filtered = f_cut is not None and rows_f.shape[0] > r
        # Few points of many modes: their histories summed mode by mode (`ModalRecursion.project`, no modal
        # histories held); as many points as modes or more: the modes integrated, then one matrix product
        # (`vsi check`, 63 rows of 36 modes, CPU: 15.7 s summed point by point, 13.7-14.2 s mode by mode, 13-14 s
        # integrated: the choice matters little there and saves the modal histories where points are few).
        same_rows = np.array_equal(filt, ia)  # the filtered points are the acceleration points: one product serves
        n_rows = iu.size + iv.size + ia.size + (rows_f.shape[0] if f_cut is not None else 0)
        by_mode = not modal_filtered and n_rows < r
        per_sample = 5 * r + n_u + iu.size + iv.size + ia.size
        i = 0
        while i < order.size:
            n_max = int(runs[order[i]][2])
            size = max(1, min(order.size - i, BATCH_FLOATS // max(per_sample * n_max, 1)))
            batch = order[i:i + size]
            p = np.zeros((size, r, n_max))
            corr = np.zeros((size, n_u, n_max)) if n_u else None
            for b, j in enumerate(batch):
                axles, motion, n_t = runs[j]
                n_t = int(n_t)
                PS = self.modal_loads(axles, motion, n_t, dt, T).T  # (r + n_u, n_t)
                p[b, :, :n_t] = PS[:r]
                if n_u:
                    corr[b, :, :n_t] = PS[r:]
            if by_mode:  # the points' histories summed mode by mode, the filtered points' accelerations among them
                extra = f_cut is not None and not same_rows
                u, v, a = rec.project(p, rows_u, rows_v, np.vstack([rows_a, rows_f]) if extra else rows_a)
                a, a_points = (a[:, :ia.size], a[:, ia.size:]) if extra else (a, a)
            else:
                q, qd, qdd = rec.integrate(p, velocity=bool(iv.size))
                u, v, a = rows_u @ q, (rows_v @ qd if iv.size else np.zeros((size, 0, n_max))), rows_a @ qdd
                if f_cut is not None and not modal_filtered:  # fewer filtered points than modes: theirs are filtered
                    a_points = a if same_rows else rows_f @ qdd
                del q, qd
            del p
            if n_u:
                u += corr
            for b, j in enumerate(batch):
                n_t = int(runs[j][2])
                a_f = None
                if f_cut is not None:
                    if modal_filtered:
                        a_f = rows_f @ lowpass(qdd[b, :, :n_t], dt, f_cut)
                    else:
                        a_f = lowpass(a_points[b, :, :n_t], dt, f_cut)
                yield int(j), u[b, :, :n_t], v[b, :, :n_t], a[b, :, :n_t], a_f
            i += size
