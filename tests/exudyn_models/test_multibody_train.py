"""The multibody train (every vehicle built from its layout in Exudyn items) against independent models.

* Linearised at its level-track equilibrium (Exudyn's own static solve and
  ``ComputeLinearizedSystem``), every built-in vehicle has the M, C, K that
  `fe_frame.vehicles.train.train_matrices` assembles from the same layout, and the same static
  wheel loads: two independent derivations of one model (a wrong term in either shows).
* A passage on the multibody train gives the one-matrix train's result (the reference's
  matrices as one body). They differ by the rigid bodies' exact kinematics (a point at lever a
  moves a·sin θ, its lever turns to a·cos θ) against the linearised a·θ: measured relative
  differences grow as θ² — 1.6e-6, 4.6e-7, 1.2e-7 of the peak pitch for the cars on the 3-bay
  frame with peak pitches 1.8e-3, 9.5e-4, 4.9e-4 rad (masses and stiffnesses halved twice);
  ≤ 2.4e-7 of the peaks on the deck, contact-force and car-body channels over every
  cross-check case. `EQUIVALENCE` leaves a margin of four over that.
* Both back ends start from the same state: Exudyn's static solve of the assembled system and
  the reference's static state give the same deck deflection and vehicle offsets at t = 0 (to
  round-off) and the same contact forces (to the wheels' inertia at t = 0).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exudyn_models import ExudynSystem, run_exudyn
from exudyn_models.multibody_train import level_state
from fe_frame import Sinusoid, Train, run_reference, vehicle_by_name
from fe_frame.track.contact import Hertz
from fe_frame.vehicles.real_trains import ICE3_CAR, ICE3_CENTRE_CAR, MANCHESTER_COACH
from fe_frame.vehicles.train import train_matrices
from tests.exudyn_models.test_exudyn_crosscheck import build, history_errors

#: Largest relative difference of the multibody and one-matrix trains (module notes).
EQUIVALENCE = 1e-6

BUILT_IN = [vehicle_by_name(n) for n in ("lou2005_coach", "yang1999_car", "neves_sprung_mass",
                                          "section_5_1_oscillator")] + [ICE3_CAR, ICE3_CENTRE_CAR, MANCHESTER_COACH]


def stacked(train: Train) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of `train_matrices` on (z, wheels)."""
    tm = train_matrices(train)
    z = np.zeros((tm.n_z, tm.n_w))
    M = np.block([[tm.Mzz, z], [z.T, np.diag(tm.m_w)]])
    C = np.block([[tm.Czz, tm.Cwz.T], [tm.Cwz, np.diag(tm.c_w)]])
    K = np.block([[tm.Kzz, tm.Kwz.T], [tm.Kwz, np.diag(tm.k_w)]])
    return M, C, K


@pytest.mark.parametrize("vehicle", BUILT_IN, ids=lambda v: type(v).__name__ + f"-{id(v) % 997}")
def test_linearised_vehicle_is_train_matrices(vehicle) -> None:  # noqa: ANN001
    """Two cars: the blocks of both, and no coupling between them."""
    train = Train.of(vehicle, 2) if getattr(vehicle, "length", 1.0) else Train.coupled([vehicle])
    level = level_state(train)
    M, C, K = stacked(train)
    tm = train_matrices(train)
    scale = np.max(np.abs(K))
    np.testing.assert_allclose(level.K, K, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(level.D, C, rtol=0, atol=1e-12 * max(np.max(np.abs(C)), 1.0))
    massless = np.flatnonzero(tm.m_w == 0) + tm.n_z  # a massless wheel's solver mass: 1e-6 of its car's sprung mass
    keep = np.setdiff1d(np.arange(M.shape[0]), massless)
    np.testing.assert_allclose(level.M[np.ix_(keep, keep)], M[np.ix_(keep, keep)], rtol=1e-14, atol=0)
    assert np.all(level.M[massless, massless] <= 1e-6 * np.sum(np.diag(tm.Mzz)) / 2 * (1 + 1e-12))
    # The static wheel loads: the holds' reactions of Exudyn's level-track solve.
    np.testing.assert_allclose(level.static_loads, tm.static_loads, rtol=1e-12)


EQUIVALENT_CASES = [("coaches5", "frame_3_bay"), ("cars5", "frame_cracked"), ("oscillator", "frame_1_bay"),
                    ("force", "beam")]


@pytest.mark.parametrize(("train_key", "structure_key"), EQUIVALENT_CASES)
def test_multibody_train_is_the_one_matrix_train(train_key: str, structure_key: str) -> None:
    scenario, model, reduced = build(train_key, structure_key)
    a = run_exudyn(scenario, model=model, reduced=reduced)
    b = run_exudyn(scenario, model=model, reduced=reduced, train_model="one-matrix")
    assert (a.metadata.extras.train_model, b.metadata.extras.train_model) == ("multibody", "one-matrix")
    assert a.vehicle_dof_names == b.vehicle_dof_names and a.wheel_names == b.wheel_names
    errors = history_errors(a, b)
    assert max(errors.values()) <= EQUIVALENCE, errors
    if b.vehicle_dof_names:  # every DOF, bogie pitch included
        err = np.max(np.abs(a.vehicle_displacement - b.vehicle_displacement), axis=1)
        assert np.all(err <= 4 * EQUIVALENCE * np.max(np.abs(b.vehicle_displacement), axis=1)), err


def test_wheel_masses_and_an_irregular_rail_on_substructures() -> None:
    """Oscillators with wheel mass on a rough rail over a component-mode model (one connector per wheel and
    substructure: the wheels' own nodes)."""
    from fe_frame.reduction.component_modes import component_modes

    scenario, model, _ = build("oscillator", "frame_3_bay", t_end=2.5)
    scenario = dataclasses.replace(scenario, train=Train.of(vehicle_by_name("section_5_1_oscillator"), 3),
                                   irregularity=Sinusoid(0.5e-3, 5.0))
    cms = component_modes(model, max_frequency_hz=25.0)
    runs = [run_exudyn(scenario, model=model, substructures=cms, constraint="scaling", train_model=m)
            for m in ("multibody", "one-matrix")]
    errors = history_errors(*runs)
    assert max(errors.values()) <= EQUIVALENCE, errors


def test_free_wheels_on_hertz_springs_are_the_same_train() -> None:
    scenario, model, reduced = build("cars5", "beam", t_end=1.2)
    scenario = dataclasses.replace(scenario, contact=Hertz(coefficient=1e11), dt=2.5e-4)
    runs = [run_exudyn(scenario, model=model, reduced=reduced, train_model=m) for m in ("multibody", "one-matrix")]
    errors = history_errors(*runs)
    assert max(errors.values()) <= EQUIVALENCE, errors


def test_both_back_ends_start_from_the_same_static_state() -> None:
    """A car's front axle at the deck's end at t = 0, on a wavy rail: the frame's column top yields under it, the
    cars settle on the waves. Exudyn's static solve against the reference's static state, at t = 0."""
    scenario, model, reduced = build("cars5", "frame_1_bay", t_end=0.01)
    scenario = dataclasses.replace(scenario, irregularity=Sinusoid(2e-3, 7.0))
    ref = run_reference(scenario, model=model, reduced=reduced)
    exu = run_exudyn(scenario, model=model, reduced=reduced)
    assert np.max(np.abs(ref.displacement[:, 0])) > 1e-6  # the start is not the rest state
    assert np.max(np.abs(ref.vehicle_displacement[:, 0])) > 1e-4
    # Measured: 5e-20 m (deflections of 3e-4 m), 2e-17 m and rad (offsets of 3e-4): round-off.
    for a, b in ((exu.displacement, ref.displacement), (exu.vehicle_displacement, ref.vehicle_displacement)):
        np.testing.assert_allclose(a[:, 0], b[:, 0], rtol=0, atol=1e-12 * np.max(np.abs(b[:, 0])))
    # The contact force at t = 0 also holds the wheels' inertia, from initial accelerations each integrator finds
    # its own way: 0.94 N (3e-6 of the load) on the wheel on the deck, as when Exudyn copied the reference's start.
    W = train_matrices(scenario.train).static_loads
    np.testing.assert_allclose(exu.contact_force[:, 0], ref.contact_force[:, 0], rtol=0, atol=1e-5 * np.max(W))
    assert np.max(np.abs(ref.contact_force[:, 0] - W)) > 1e3  # the waves redistribute the loads


def test_a_reused_system_restarts_statically_at_every_speed() -> None:
    """The static start is solved again each run (the system is assembled once)."""
    scenario, model, reduced = build("coaches5", "frame_2_storey", t_end=0.3)
    scenario = dataclasses.replace(scenario, irregularity=Sinusoid(1e-3, 9.0))
    system = ExudynSystem(scenario, model=model, reduced=reduced)
    system.run(35.0)
    again = system.run(50.0)
    fresh = run_exudyn(scenario, model=model, reduced=reduced)
    np.testing.assert_array_equal(again.contact_force, fresh.contact_force)
    np.testing.assert_array_equal(again.vehicle_displacement, fresh.vehicle_displacement)


def test_bodies_keep_their_place_along_the_train() -> None:
    """No force acts along x in a run: every body's longitudinal coordinate stays at its reference."""
    scenario, model, reduced = build("coaches5", "frame_1_bay", t_end=0.5)
    system = ExudynSystem(scenario, model=model, reduced=reduced)
    system.run()
    X = np.asarray(system.mbs.systemData.GetODE2Coordinates())
    x = [X[system.mbs.GetNodeODE2Index(b.node)] for b in system.train.bodies]
    assert len(x) == 15 and np.max(np.abs(x)) == 0.0


def test_a_scenario_file_chooses_the_one_matrix_train() -> None:
    """``[run] train_model`` reaches the back end (a sweep's base scenario carries it to every case)."""
    from scenarios.backends import simulate
    from scenarios.files.scenario_file import parse_scenario

    text = ('[structure]\nname = "lou_beam"\n[train]\nvehicle = "yang1999_car"\n[run]\nspeed = 30.0\ndt = 2e-3\n'
            't_end = 0.2\nn_modes = 3\ntrain_model = "{}"\n[[outputs]]\nname = "mid"\ndeck_x = 16.0\n')
    runs = {m: simulate(parse_scenario(text.format(m)), "exudyn") for m in ("one-matrix", "multibody")}
    assert {m: r.metadata.extras.train_model for m, r in runs.items()} == {m: m for m in runs}
    with pytest.raises(ValueError, match=r"run.train_model must be one of 'multibody', 'one-matrix', got 'rigid'"):
        parse_scenario(text.format("rigid"))
