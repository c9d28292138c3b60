"""The per-quantity truncation estimate (fe_frame.reduction.truncation) and its decoupled passage
(fe_frame.reduction.passage_proxy): against the moving-load fast path, invariants, and the bound it claims."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import OutputPoint, Rayleigh, Scenario, StructureModel, Train, structure_by_name, vehicle_by_name
from fe_frame.fem.reduced_model import modal_reduction
from fe_frame.reduction.bands import modes_up_to
from fe_frame.reduction.error import peak_errors
from fe_frame.reduction.truncation import QUANTITIES, TruncationEstimator
from fe_frame.solver.moving_load_run import run_moving_load
from fe_frame.vehicles.real_trains import axle_load_train
from fe_frame.vehicles.train import train_matrices

FRAME = structure_by_name("table_4_2_viaduct_3_bay")
POINTS = tuple(OutputPoint(f"bay{i + 1}", deck_x=15.0 + 30.0 * i) for i in range(3))


@pytest.fixture(scope="module")
def forces():
    """Three coaches' axle loads at 47 m/s, entering from 20 m before the deck (no load at t = 0)."""
    model = StructureModel.build(FRAME, Rayleigh(0.02), n_modes=20)
    train = axle_load_train(Train.of(vehicle_by_name("lou2005_coach"), 3))
    sc = Scenario(FRAME, train, speed=47.0, dt=1e-3, entry=-20.0, free_vibration=0.3, damping=Rayleigh(0.02),
                  outputs=POINTS, name="forces")
    return model, sc, TruncationEstimator(model, sc, filter_hz=30.0, cutoff_hz=58.2)


def test_the_full_modal_set_is_the_fast_path_with_its_static_correction(forces):
    # The same modes by the same exact recursion, plus the static residual of the rest: the fast path's
    # displacements (`fe_frame.solver.moving_load`, the mode-acceleration method) to round-off.
    model, sc, est = forces
    modes = modes_up_to(model, est.f_dynamic)
    keep = np.flatnonzero(modes.frequencies_hz <= est.f_dynamic)
    fast = run_moving_load(sc, model=model, reduced=modal_reduction(model.system, model.deck, modes, keep,
                                                                    model.damping))
    ours = est.answer_full.u
    assert ours.shape == fast.displacement.shape
    assert np.max(np.abs(ours - fast.displacement)) <= 1e-9 * np.max(np.abs(fast.displacement))


def test_for_moving_forces_the_likely_error_is_the_error_and_the_bound_holds(forces):
    # Moving forces on a classically damped structure: the passage is exact, so the peak change the
    # estimate predicts is the measured one, and the largest missed response bounds it.
    model, sc, est = forces
    modes = modes_up_to(model, est.f_dynamic)
    keep = np.flatnonzero(modes.frequencies_hz <= est.f_dynamic)
    full = run_moving_load(sc, model=model, reduced=modal_reduction(model.system, model.deck, modes, keep,
                                                                    model.damping))
    for n in (6, 12, 20):
        red = model.reduced(n)
        e = est.estimate(red)
        run = run_moving_load(sc, model=model, reduced=red, static_correction=False)
        measured = peak_errors(run, full, train_matrices(sc.train).static_loads, filter_hz=30.0)
        assert e["deck_deflection"].likely_relative == pytest.approx(measured["deck_deflection"], rel=1e-6)
        # Accelerations: the full model's static residual enters as second differences (1e-3 of the peak).
        assert e["deck_acceleration"].likely_relative == pytest.approx(measured["deck_acceleration"], rel=0.05,
                                                                       abs=1e-4)
        for q in ("deck_deflection", "deck_acceleration"):
            assert e[q].relative >= e[q].likely_relative >= 0
        assert np.isnan(e["contact_force"].relative) and np.isnan(e["car_body_acceleration"].relative)


def test_normal_modes_as_oscillators_of_the_full_set_or_as_ritz_modes_give_one_estimate(forces):
    model, sc, est = forces
    red = model.reduced(10)
    as_ritz = red.__class__(**{**red.__dict__, "kind": "craig-bampton"})  # the generic path: eigen-solved again
    a, b = est.estimate(red), est.estimate(as_ritz)
    for q in ("deck_deflection", "deck_acceleration"):
        assert a[q].error == pytest.approx(b[q].error, rel=1e-6)


def test_a_basis_of_every_mode_misses_nothing():
    beam = structure_by_name("lou_beam")
    model = StructureModel.build(beam, Rayleigh(0.02))
    sc = Scenario(beam, Train.of(vehicle_by_name("lou2005_coach"), 1), speed=30.0, dt=1e-3, free_vibration=0.2,
                  damping=Rayleigh(0.02), outputs=(OutputPoint("mid", deck_x=16.0),), name="coach")
    est = TruncationEstimator(model, sc, filter_hz=30.0, cutoff_hz=60.0)
    every = model.reduced(model.system.dofs.n_free)
    e = est.estimate(every)
    assert set(e) == set(QUANTITIES)
    for q in QUANTITIES:
        assert e[q].relative < 1e-8, q
