"""Wheel kinematics (fe_frame.vehicles.wheel_kinematics) and the consumers that take their rows from it.

The kinematics are checked against the motion and the deck operator written out directly
(x_i = x_lead(t) − s_i, on/off by `DeckPath.on_deck`, rows by `DeckPath.points`), the entry and
exit steps against the times of uniform motion, the moving axle loads against virtual work
(F(t)·u = −Σ P_a w(x_a(t)) for every u), their impulse-matched version against the exact impulse
of a crossing (∫F·u dt = −Σ P_a ∫w dx / V). Every consumer must produce the same numbers as the
one implementation: the reference's coupled system (full and reduced structure) and the
moving-load fast path.
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import Scenario, SimplySupportedBeam, Train, structure_by_name
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.moving_load import AxleSet
from fe_frame.solver.moving_load_run import modal_model, run_moving_load
from fe_frame.solver.structure_operator import FullStructure, ReducedStructure
from fe_frame.time_grid import sample_times, step_times
from fe_frame.vehicles.motion import ConstantSpeed
from fe_frame.vehicles.train import train_matrices
from fe_frame.vehicles.wheel_kinematics import (
    BLOCK_FLOATS,
    WheelKinematics,
    axle_loads,
    axle_loads_at,
    block_length,
    end_impulse_loads,
)


@pytest.fixture(scope="module")
def frame() -> StructureModel:
    return StructureModel.build(structure_by_name("table_4_2_viaduct_3_bay"))


def test_block_is_the_motion_and_the_deck_operator(frame: StructureModel) -> None:
    deck = frame.deck
    s = np.array([0.0, 2.5, 17.5, 20.0, 24.0])
    motion = ConstantSpeed(-1.0, 50.0)
    t = step_times(600, 5e-3)
    blk = WheelKinematics(deck, motion, s).block(t)
    x = motion.position(t)[:, None] - s[None, :]
    np.testing.assert_array_equal(blk.x, x)
    np.testing.assert_array_equal(blk.on, deck.on_deck(x))
    np.testing.assert_array_equal(blk.branch, deck.branch(x))
    np.testing.assert_array_equal(blk.velocity, motion.velocity(t))
    np.testing.assert_array_equal(blk.acceleration, 0.0)
    ref = deck.points(x[deck.on_deck(x)])
    np.testing.assert_array_equal(blk.points.weights, ref.weights)
    np.testing.assert_array_equal(blk.points.element, ref.element)
    np.testing.assert_array_equal(blk.counts, deck.on_deck(x).sum(axis=1))


@pytest.mark.parametrize("s", [np.arange(40) * 3.0, np.array([9.0, 0.0, 3.0, 3.0, 30.0, 12.0])],
                         ids=["long-train", "unsorted-coincident"])
def test_bisection_finds_the_same_wheels_as_the_dense_block(frame: StructureModel, s: np.ndarray) -> None:
    kin = WheelKinematics(frame.deck, ConstantSpeed(0.0, 40.0), s)
    t = step_times(4000, 1e-3)
    step, wheel, pts = kin.deck_points(t, derivatives=2)
    blk = kin.block(t)
    np.testing.assert_array_equal(step, blk.step)
    np.testing.assert_array_equal(wheel, blk.wheel)
    np.testing.assert_array_equal(pts.weights, blk.points.weights)


def test_entry_and_exit_steps_follow_the_motion(frame: StructureModel) -> None:
    L = frame.deck.length
    s = np.array([0.3, 7.7, 19.1])
    V, dt = 37.0, 1e-3
    kin = WheelKinematics(frame.deck, ConstantSpeed(0.05, V), s)
    t_in, t_out = kin.entry_exit_times()
    np.testing.assert_allclose(t_in, (s - 0.05) / V, rtol=1e-14)
    np.testing.assert_allclose(t_out, (L + s - 0.05) / V, rtol=1e-14)
    t = step_times(int(np.ceil(t_out.max() / dt)) + 5, dt)
    entry, exit_ = kin.entry_exit_steps(t)
    # first sample at or after entry; first sample past the exit (no sample falls on either here)
    np.testing.assert_array_equal(entry, np.maximum(np.ceil(t_in / dt), 0).astype(int))
    np.testing.assert_array_equal(exit_, np.floor(t_out / dt).astype(int) + 1)
    never = WheelKinematics(frame.deck, ConstantSpeed(-500.0, V), s).entry_exit_steps(t[:10])
    np.testing.assert_array_equal(never[0], 10)


def test_axle_loads_do_the_virtual_work_of_the_axles(frame: StructureModel) -> None:
    deck = frame.deck
    s, P = np.array([0.0, 2.5, 17.5, 20.0, 45.0]), np.array([1e5, 1.2e5, 0.9e5, 1e5, 2e5])
    motion = ConstantSpeed(0.0, 60.0)
    t = step_times(3000, 1e-3)
    F = axle_loads(WheelKinematics(deck, motion, s), P, t)
    assert F.shape == (t.size, deck.n_free)
    u = np.random.default_rng(2).normal(size=deck.n_free)
    x = motion.position(t)[:, None] - s[None, :]
    w = np.where(deck.on_deck(x), deck.points(x.ravel()).evaluate(u).reshape(x.shape), 0.0)
    np.testing.assert_allclose(F @ u, -(w @ P), rtol=1e-12, atol=1e-12 * np.abs(w @ P).max())
    k = 1200
    on = deck.on_deck(x[k])
    np.testing.assert_allclose(F[k].toarray().ravel(), deck.point_loads(x[k, on], P[on]), rtol=0, atol=1e-9)


@pytest.mark.parametrize("s", [np.arange(40) * 2.5, np.array([9.0, 0.0, 3.0, 3.0, 30.0, 12.0])],
                         ids=["long-train", "unsorted-coincident"])
def test_loads_on_the_deck_dofs_are_the_sparse_loads_summed(frame: StructureModel, s: np.ndarray) -> None:
    # The dense rows sum the axles per DOF before any product; the sparse ones keep an entry per axle:
    # the same loads to round-off (1e-12 of the largest load; measured ~1e-16), nothing off the deck DOFs.
    deck = frame.deck
    P = 1e5 * (1.0 + 0.1 * np.arange(s.size))
    kin = WheelKinematics(deck, ConstantSpeed(-1.0, 55.0), s)
    t = step_times(3000, 1e-3)
    dofs = np.unique(deck.dofs[deck.dofs >= 0])
    F = axle_loads(kin, P, t).toarray()
    D = axle_loads_at(kin, P, t, dofs)
    assert D.shape == (t.size, dofs.size)
    np.testing.assert_allclose(D, F[:, dofs], rtol=0, atol=1e-12 * np.abs(F).max())
    assert np.all(np.delete(F, dofs, axis=1) == 0.0)
    with pytest.raises(ValueError, match="every free DOF of the deck"):
        axle_loads_at(kin, P, t, dofs[1:])


def _deck_integral(deck, u: np.ndarray) -> float:  # noqa: ANN001
    """∫ w(x) dx over the deck of the field of DOF values ``u`` (2-point Gauss per element: exact for its cubics)."""
    xs, le = deck.x_start[:-1], np.diff(deck.x_start)
    g = 0.5 * (1 + np.array([-1, 1]) / np.sqrt(3))
    x = (xs[:, None] + le[:, None] * g[None, :]).ravel()
    return float(np.sum(deck.points(x).evaluate(u).reshape(-1, 2).sum(axis=1) * le / 2))


@pytest.mark.parametrize("x0", [0.3, 0.77])
def test_end_impulse_loads_give_the_load_held_linear_the_impulse_of_the_crossing(frame: StructureModel,
                                                                                 x0: float) -> None:
    # Every axle crosses the whole deck within the record: the time integral of F(t)·u is exactly
    # −Σ P_a ∫ w dx / V for any DOF values u. The frame's deck ends sit on column tops, so an
    # axle's load there jumps on entry and exit, between samples; held linear between the samples
    # (trapezoids) the impulse is off by P·w_end·Δt·(share on the deck − ½) per jump, first order.
    deck = frame.deck
    s, P = np.array([0.0, 2.5, 17.5, 20.0, 45.0]), np.array([1e5, 1.2e5, 0.9e5, 1e5, 2e5])
    V = 60.0
    motion = ConstantSpeed(-x0, V)  # the axles enter at (x0 + s_a)/V, between samples
    u = np.random.default_rng(3).normal(size=deck.n_free)
    exact = -P.sum() * _deck_integral(deck, u) / V
    kin = WheelKinematics(deck, motion, s)

    def error(dt: float, match: bool) -> float:
        t = step_times(int((deck.length + s.max() + 2.0) / V / dt), dt)
        f = axle_loads(kin, P, t, match_end_impulses=match) @ u
        return abs(dt * (f.sum() - 0.5 * (f[0] + f[-1])) / exact - 1)

    # Matched, what is left is the trapezoids' error on the smooth rest, second order: 8 times
    # smaller steps cut it by 48 and 115 (measured 3.5e-4 → 7.2e-6 and 3.4e-4 → 3.0e-6); plain,
    # the jumps' first-order share (measured 2.2e-3 and 3.0e-3 at 1 ms).
    assert error(4e-3, True) / error(5e-4, True) > 20
    assert error(1e-3, True) < 1e-4 < error(1e-3, False)
    # On a simply supported beam the deck ends are supports: nothing jumps, nothing is added.
    beam = StructureModel.build(SimplySupportedBeam(20.0, NEVES_SECTION, element_size=0.5))
    extra = end_impulse_loads(WheelKinematics(beam.deck, motion, s), P, step_times(1000, 1e-3))
    assert extra.shape == (1001, beam.deck.n_free) and not np.any(extra.data)


def test_block_length_rule() -> None:
    assert block_length(100, 10) == 100
    assert block_length(10**9, 1000) == BLOCK_FLOATS // 1000
    assert block_length(5, 10**9) == 1


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_coupled_system_rows_are_the_kinematics(frame: StructureModel, reduced: bool) -> None:
    tm = train_matrices(Train.moving_forces([1e5] * 4, spacing=6.0))
    op = (ReducedStructure(frame.reduced(8)) if reduced else
          FullStructure(frame.system.M, frame.system.K, frame.damping, frame.deck))
    motion = ConstantSpeed(-2.0, 45.0)
    system = CoupledSystem(op, tm, motion)
    system.set_time_grid(0.0, 2e-3, (0.0,), 2000)
    blk = WheelKinematics(frame.deck, motion, tm.wheel_s).block(step_times(2000, 2e-3))
    ends = np.cumsum(blk.counts)
    for k in (0, 10, 700, 1999):
        kin = system.kinematics(k * 2e-3)
        np.testing.assert_array_equal(kin.x, blk.x[k])
        np.testing.assert_array_equal(kin.on, blk.on[k])
        sel = slice(ends[k] - blk.counts[k], ends[k])
        pts = frame.deck.points(blk.x[k][blk.on[k]])
        expect = frame.reduced(8).rows(pts) if reduced else pts.weights
        np.testing.assert_allclose(kin.G, expect, rtol=1e-14, atol=0)
        np.testing.assert_array_equal(blk.step[sel], k)


def test_fast_path_uses_the_motion_and_the_axle_loads() -> None:
    beam = SimplySupportedBeam(20.0, NEVES_SECTION, 1.0)
    model = StructureModel.build(beam)
    train = Train.moving_forces([5e4, 7e4, 6e4], spacing=5.0)
    sc = Scenario(beam, train, speed=35.0, dt=2e-3, entry=-3.0, free_vibration=0.1)
    res = run_moving_load(sc, model=model)
    np.testing.assert_array_equal(res.t, sample_times(sc.duration(20.0), sc.dt))
    np.testing.assert_allclose(res.wheel_x, (sc.motion.position(res.t)[:, None] - sc.wheel_s[None, :]).T,
                               rtol=0, atol=1e-12)
    modal, _ = modal_model(sc, model)
    tm = train_matrices(train)
    axles = AxleSet(tm.wheel_s, tm.static_loads)
    F = modal.deck_loads(axles, sc.motion, res.t.size, sc.dt)
    ref = axle_loads(WheelKinematics(model.deck, sc.motion, axles.s), axles.loads, res.t)
    assert (F != ref).nnz == 0
    # The modal loads from the loads summed on the deck's DOFs: the sparse loads' product to round-off.
    T = np.random.default_rng(3).normal(size=(model.deck.n_free, 5))
    expect = ref @ T
    np.testing.assert_allclose(modal.modal_loads(axles, sc.motion, res.t.size, sc.dt, T), expect, rtol=0,
                               atol=1e-12 * np.abs(expect).max())
    assert F.shape == (res.t.size, model.deck.n_free)
    # A lone force keeps its resultant on the free vertical DOFs while it is off the end elements
    # (whose support DOF is fixed), and loads nothing once it has left.
    lone = modal.deck_loads(AxleSet(np.array([0.0]), np.array([1e4])), ConstantSpeed(0.0, 10.0), 211, 1e-2)
    vertical = np.asarray(lone[:, model.system.dofs.free % 3 == 1].sum(axis=1)).ravel()
    np.testing.assert_allclose(vertical[10:191], -1e4, rtol=1e-12)
    assert np.all(vertical[201:] == 0.0)

