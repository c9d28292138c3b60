"""Where a train's wheels are on the deck over a time grid: positions, deck rows, entry and exit.

Wheel i sits s_i behind the train's front end, so at time t it is at x_i(t) = x_lead(t) − s_i
(`fe_frame.vehicles.motion`). For a block of times `WheelKinematics` gives every wheel's
position, whether it is on the deck and on which rail piece, and for the wheels on the deck
the deck operator there (`fe_frame.fem.deck.DeckPoints`: element, ξ, Hermite weights of w,
w', w''). Every back end takes its wheel positions and deck rows from here: the reference's
coupled system, the moving-load fast path, the Exudyn constraint rows, contact springs,
re-seating and deck loads.

Moving axle loads (`axle_loads`, `step_loads`) are the consistent nodal loads of point forces
at the wheels at every step, one sparse row per step (`axle_loads_at`: dense on the deck's DOFs);
`end_impulse_loads` gives a solver that holds them linear between samples the impulse of the axles'
steps onto and off a deck end.
Work ahead of a solver is done in blocks of steps of one size rule (`block_length`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from fe_frame.fem.deck import DeckPath, DeckPoints
from fe_frame.vehicles.motion import TrainMotion

#: Floats of precomputed per-step data (rows, loads, kinematics) held at once: ~32 MB. Beyond it
#: the steps are computed in blocks (`block_length`).
BLOCK_FLOATS = 2**22

#: Slack [share of the deck length, at least 1 m] by which `WheelKinematics.deck_points` widens
#: its search for wheels on the deck before `DeckPath.on_deck` decides at its own tolerance.
SEARCH_SLACK = 1e-6


def block_length(n_steps: int, floats_per_step: int) -> int:
    """Steps computed together: all ``n_steps`` while they fit in `BLOCK_FLOATS`, else as many as fit (≥ 1)."""
    return max(1, min(int(n_steps), BLOCK_FLOATS // max(1, int(floats_per_step))))


@dataclass(frozen=True)
class WheelBlock:
    """The wheels over a block of n_t times.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Times [s].
    x : ndarray, shape (n_t, n_w)
        Wheel positions along the deck [m].
    velocity, acceleration : ndarray, shape (n_t,)
        The train's (every wheel's) velocity [m/s] and acceleration [m/s²] along the track.
    branch : ndarray of int, shape (n_t, n_w)
        Rail piece of each wheel (`fe_frame.fem.deck.DeckPath.branch`).
    on : ndarray of bool, shape (n_t, n_w)
        Wheels on the deck.
    step, wheel : ndarray of int, shape (p,)
        Time index and wheel of each on-deck (time, wheel) pair, time-major, wheels in order.
    points : DeckPoints
        The deck operator at the p on-deck pairs (``x[step, wheel]``).
    """

    t: np.ndarray
    x: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    branch: np.ndarray
    on: np.ndarray
    step: np.ndarray
    wheel: np.ndarray
    points: DeckPoints

    @property
    def counts(self) -> np.ndarray:
        """Wheels on the deck at each time, shape (n_t,)."""
        return np.bincount(self.step, minlength=self.t.size)


class WheelKinematics:
    """Wheels at positions s behind the front of a train moving by ``motion`` along ``deck``.

    Parameters
    ----------
    deck : DeckPath
    motion : TrainMotion
    s : ndarray, shape (n_w,)
        Wheel positions behind the train's front end [m], in the caller's wheel order.
    """

    def __init__(self, deck: DeckPath, motion: TrainMotion, s: np.ndarray) -> None:
        self.deck = deck
        self.motion = motion
        self.s = np.asarray(s, dtype=float).ravel()
        self._order = np.argsort(self.s, kind="stable")
        self._sorted_s = self.s[self._order]
        self._in_order = bool(np.all(self._order == np.arange(self.s.size)))

    @property
    def n_wheels(self) -> int:
        return int(self.s.size)

    def positions(self, t: np.ndarray | float) -> np.ndarray:
        """x_i(t) = x_lead(t) − s_i [m], shape (n_t, n_w) for times t (n_t,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        return self.motion.position(t)[:, None] - self.s[None, :]

    def block(self, t: np.ndarray, *, derivatives: int = 2) -> WheelBlock:
        """Everything about the wheels at times t (n_t,): see `WheelBlock` (deck weights up to ``derivatives``)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        x = self.positions(t)
        branch = self.deck.branch(x)
        on = (branch >= 0) & (branch < self.deck.elements.size)
        step, wheel = np.nonzero(on)
        points = self.deck.points(x[on], derivatives=derivatives)
        return WheelBlock(t, x, self.motion.velocity(t), self.motion.acceleration(t), branch, on, step, wheel,
                          points)

    def deck_points(self, t: np.ndarray, *, derivatives: int = 0) -> tuple[np.ndarray, np.ndarray, DeckPoints]:
        """(step, wheel, points) of the on-deck (time, wheel) pairs at times t, as in `block`, for many wheels.

        Only the wheels near the deck are evaluated: sorted by s, the wheels on the deck at one
        time are a contiguous run, found by bisection; a long train over a short deck costs its
        wheels on the deck per step, not all of them.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        L = self.deck.length
        s = self._sorted_s
        front = self.motion.position(t)
        slack = SEARCH_SLACK * max(L, 1.0)
        a0 = np.searchsorted(s, front - L - slack, side="left")
        a1 = np.searchsorted(s, front + slack, side="right")
        counts = a1 - a0
        step = np.repeat(np.arange(t.size), counts)
        a = np.repeat(a0 - (np.cumsum(counts) - counts), counts) + np.arange(int(counts.sum()))
        x = front[step] - s[a]
        on = self.deck.on_deck(x)
        step, wheel, x = step[on], self._order[a[on]], x[on]
        if not self._in_order:
            order = np.lexsort((wheel, step))
            step, wheel, x = step[order], wheel[order], x[order]
        return step, wheel, self.deck.points(x, derivatives=derivatives)

    def entry_exit_times(self) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] at which each wheel reaches the deck's start and its end, each (n_w,)."""
        x0 = self.motion.position(0.0)
        return (self.motion.travel_time(self.s - x0),
                self.motion.travel_time(self.deck.length + self.s - x0))

    def entry_exit_steps(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per wheel, the first sample of t (n_t,) on the deck and the first after it has left, each (n_w,).

        By the on-deck test of `block` (its round-off tolerance included); n_t where a wheel never
        enters, or has not left by the last sample.
        """
        on = self.block(t, derivatives=0).on
        n_t = on.shape[0]
        seen = on.any(axis=0)
        entry = np.where(seen, np.argmax(on, axis=0), n_t)
        last = n_t - 1 - np.argmax(on[::-1], axis=0)
        return entry, np.where(seen, last + 1, n_t)


def step_loads(step: np.ndarray, forces: np.ndarray, columns: np.ndarray, values: np.ndarray, n_steps: int,
               n_columns: int) -> sp.csr_matrix:
    """Loads of point forces at every step as sparse rows, shape (n_steps, n_columns).

    Row k is Σ forces[p]·values[p, :] at columns[p, :] over the points p with step[p] = k:
    the transposed deck rows of the points (``values``, (p, m): Hermite weights at free DOFs, or
    rows on reduced coordinates) times the upward forces there. ``step`` must be ascending.
    """
    counts = np.bincount(step, minlength=n_steps)
    m = values.shape[1]
    indptr = np.concatenate([[0], np.cumsum(m * counts)])
    data = (forces[:, None] * values).ravel()
    return sp.csr_matrix((data, np.asarray(columns).ravel(), indptr), shape=(n_steps, n_columns))


def axle_loads(kinematics: WheelKinematics, loads: np.ndarray, t: np.ndarray, *,
               match_end_impulses: bool = False) -> sp.csr_matrix:
    """Consistent nodal loads F(t_k) [N] of downward axle loads at times t (n_t,), shape (n_t, n_free).

    Axle a (``loads[a]``, downward, at s_a of ``kinematics``) loads the deck while it is on it,
    upward positive: row k is −Σ_a P_a N(x_a(t_k))ᵀ, with 4 entries per axle on the deck.
    ``match_end_impulses`` adds `end_impulse_loads` (for a solver that holds the load linear
    between samples).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
    step, wheel, pts = kinematics.deck_points(t, derivatives=0)
    P = np.asarray(loads, dtype=float).ravel()
    F = step_loads(step, -P[wheel], pts.columns, pts.weights[0], t.size, pts.n_free)
    return F + end_impulse_loads(kinematics, P, t) if match_end_impulses else F


def axle_loads_at(kinematics: WheelKinematics, loads: np.ndarray, t: np.ndarray, dofs: np.ndarray) -> np.ndarray:
    """`axle_loads` at the free DOFs ``dofs`` (n_d,) only, dense, shape (n_t, n_d) [N].

    ``dofs`` must hold every free DOF of the deck (`fe_frame.fem.deck.DeckPath.dofs`). Each row sums
    the axles loading the same DOF, so a product with it is one dense (BLAS) product over the deck's
    DOFs per step where the sparse rows hold 4 × (axles on the deck) entries for scipy's loop: as many
    numbers or fewer once a few axles are on a short deck (HSLM on the 3-bay viaduct: ~35 entries per
    step against its 38 deck DOFs), multiplied ~2.5 times faster.
    """
    deck = kinematics.deck
    dofs = np.asarray(dofs, dtype=int).ravel()
    if not np.isin(deck.dofs[deck.dofs >= 0], dofs).all():
        raise ValueError("axle_loads_at needs every free DOF of the deck among dofs")
    t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
    step, wheel, pts = kinematics.deck_points(t, derivatives=0)
    local = np.zeros(deck.n_free, dtype=np.intp)  # a fixed DOF's column (0, zero weight) may go anywhere
    local[dofs] = np.arange(dofs.size)
    P = np.asarray(loads, dtype=float).ravel()
    index = step[:, None] * dofs.size + np.take(local, pts.columns)
    rows = np.bincount(index.ravel(), weights=(-P[wheel][:, None] * pts.weights[0]).ravel(),
                       minlength=t.size * dofs.size)
    return rows.reshape(t.size, dofs.size)


def end_impulse_loads(kinematics: WheelKinematics, loads: np.ndarray, t: np.ndarray) -> sp.csr_matrix:
    """Corrections to `axle_loads` that give a load held linear between the samples t (n_t,) the impulse
    of the axles' steps on and off the deck, shape (n_t, n_free) [N].

    Where a deck end can move (a frame's deck on a column top) an axle's load there jumps by
    J = −P·N(x_end)ᵀ as it enters or leaves, between two samples. Held linear between the samples,
    the jump is smeared over the step that holds it, whatever part of the step the axle spent on
    the deck: the impulse is off by J·Δt·(share on the deck − ½), a first-order error in Δt
    (peaks of the 3-bay viaduct moved by up to 1 % between 40 and 160 steps per period of its
    highest mode). The sample next to the jump on the off-deck side gets J·(share − ½), which
    restores the impulse and leaves a second-order error in its timing. Zero where the deck end
    is fixed (a support's weights are zero), and for a jump at or before t[0] (the load is
    switched on there) or after t[-1].
    """
    t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
    deck, n_t = kinematics.deck, t.size
    P = np.asarray(loads, dtype=float).ravel()
    ends = deck.points(np.array([0.0, deck.length]), derivatives=0)
    rows, cols, vals = [], [], []
    for end, times in enumerate(kinematics.entry_exit_times()):
        m = np.searchsorted(t, times, side="left")  # first sample at or after the jump
        ok = np.isfinite(times) & (m >= 1) & (m < n_t)
        wheels, m = np.flatnonzero(ok), m[ok]
        # The on-deck test's round-off tolerance may count the sample just before an entry as on,
        # or the one at an exit: the jump then lies a step earlier, or later.
        probe = m - 1 if end == 0 else m
        on = deck.on_deck(kinematics.motion.position(t[probe]) - kinematics.s[wheels])
        m = np.where(on, m - 1, m) if end == 0 else np.where(on, m + 1, m)
        keep = (m >= 1) & (m < n_t)
        wheels, m = wheels[keep], m[keep]
        after = np.clip((t[m] - times[wheels]) / (t[m] - t[m - 1]), 0.0, 1.0)  # share of the step after the jump
        share_on = after if end == 0 else 1.0 - after
        sample = m - 1 if end == 0 else m  # the off-deck sample next to the jump
        rows.append(np.repeat(sample, 4))
        cols.append(np.tile(ends.columns[end], sample.size))
        vals.append((-P[wheels] * (share_on - 0.5))[:, None] * ends.weights[0][end][None, :])
    data = np.concatenate([v.ravel() for v in vals])
    return sp.csr_matrix((data, (np.concatenate(rows), np.concatenate(cols))), shape=(n_t, deck.n_free))
