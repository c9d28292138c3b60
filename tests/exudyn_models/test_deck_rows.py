"""The Exudyn side takes its wheel positions and rows from the one kinematics and deck operator.

Each Exudyn consumer (the rows of `DeckRows` on each body's coordinates, the constraint rows
and deck loads it precomputes per step, the contact springs' rows, the re-seating weights)
must equal the deck operator at the wheel kinematics' positions times the reduced basis
(`fe_frame.fem.deck.DeckPath.points`, `fe_frame.fem.reduced_model.ReducedModel.rows`,
`fe_frame.vehicles.wheel_kinematics`) to round-off: 1e-13 of each row's scale.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exudyn_models.backend import ExudynSystem
from exudyn_models.deck_rows import DeckRows
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import NEVES_SECTION, VIADUCT_SECTION
from fe_frame.reduction.component_modes import component_modes
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame, SimplySupportedBeam
from fe_frame.track.contact import Constraint, LinearPenalty
from fe_frame.vehicles.models import MovingForce, SprungMass
from fe_frame.vehicles.train import Train
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, axle_loads

BEAM = SimplySupportedBeam(20.0, NEVES_SECTION, 1.0)


@pytest.fixture(scope="module")
def beam() -> StructureModel:
    return StructureModel.build(BEAM, Rayleigh(0.02))


def _close(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(np.abs(b).max(), 1e-300))


def test_rows_are_the_deck_operator_times_the_basis(beam: StructureModel) -> None:
    reduced = beam.reduced(6)
    rows = DeckRows(reduced)
    x = np.random.default_rng(4).uniform(0.0, 20.0, 50)
    local, coords = rows(x, 3)
    full = reduced.rows(beam.deck.points(x))
    for d in range(3):
        _close(local[d], full[d])
    np.testing.assert_array_equal(coords, np.broadcast_to(np.arange(reduced.n), coords.shape))
    # The end element's cubic continued beyond the deck, as the re-seating and rail transitions use it.
    ends = np.array([-0.3, 20.4])
    element = np.array([0, beam.deck.elements.size - 1])
    _close(rows(ends, 3, element=element)[0][0], reduced.rows(beam.deck.points(ends, element=element))[0])


def test_substructure_rows_are_the_full_rows_restricted_to_each_body() -> None:
    frame = PlaneFrame.regular(bays=2, storeys=1, bay_length=20.0, storey_height=10.0, section=VIADUCT_SECTION,
                               element_size=5.0)
    model = StructureModel.build(frame, Rayleigh(0.02), n_modes=20)
    cms = component_modes(model, max_frequency_hz=30.0)
    sw = ExudynSystem(Scenario(frame, Train.of(MovingForce(1e5), 1), speed=20.0, dt=2e-3), model=model,
                     substructures=cms)
    rows = sw.loads.rows
    x = np.linspace(0.0, model.deck.length, 37)
    local, coords = rows(x, 2)
    scattered = np.zeros((2, x.size, cms.reduced.n + 1))
    for d in range(2):
        np.add.at(scattered[d], (np.arange(x.size)[:, None], np.where(coords < 0, cms.reduced.n, coords)), local[d])
    full = cms.reduced.rows(model.deck.points(x, derivatives=1))
    for d in range(2):
        _close(scattered[d, :, :-1], full[d])


def _run_setup(sw: ExudynSystem, sc: Scenario) -> int:
    n = int(round(sc.duration(sw.model.deck.length) / sc.dt))
    sw.loads.configure(sc.motion, sc.dt, n)
    sw.contact.configure(sc.motion, sc.dt, n)
    return n


def test_constraint_rows_and_deck_loads_are_the_kinematics(beam: StructureModel) -> None:
    train = Train((SprungMass(5750.0, 1595e3, mw=450.0, length=6.0), MovingForce(3e4, length=3.0),
                   SprungMass(5750.0, 1595e3, mw=450.0, length=6.0)), (0.0, 6.0, 9.0))
    sc = Scenario(BEAM, train, speed=30.0, dt=2e-3, entry=-4.0, free_vibration=0.05, damping=Rayleigh(0.02),
                  n_modes=6)
    sw = ExudynSystem(sc, model=beam)
    n = _run_setup(sw, sc)
    t = np.arange(n + 1) * sc.dt
    reduced = sw.reduced
    # Constraint rows of every step: the deck operator at the contact wheels, zero off the deck.
    contact = sw.contact
    wheels = WheelKinematics(beam.deck, sc.motion, sw.train.wheel_s[contact.wheels]).block(t)
    expect = np.zeros(wheels.x.shape + (reduced.n,))
    expect[wheels.step, wheels.wheel] = reduced.rows(wheels.points)[0]
    b = contact._block_size  # the rows are computed in blocks of steps
    for block in range(n // b + 1):
        contact._fill(block)
        _close(contact._rows, expect[block * b:(block + 1) * b])
    np.testing.assert_array_equal(contact.wheel_x(t), sc.motion.position(t)[:, None] - sc.wheel_s[None, :])
    # Moving-force loads: the axle loads on the modal coordinates.
    loads = sw.loads
    F = axle_loads(WheelKinematics(beam.deck, sc.motion, loads.s), loads.loads, t) @ reduced.basis
    _close(loads._f[:, 0, :], F)


def test_penalty_rows_and_reseat_weights_are_the_deck_operator(beam: StructureModel) -> None:
    sc = Scenario(BEAM, Train.of(SprungMass(5750.0, 1595e3, mw=450.0, length=6.0), 2), speed=30.0, dt=2e-3,
                  damping=Rayleigh(0.02), n_modes=6, contact=LinearPenalty(1e9))
    sw = ExudynSystem(sc, model=beam)
    _run_setup(sw, sc)
    x = np.array([-1.0, 0.0, 3.3, 12.0, 20.0, 21.0])
    G, Gx = sw.contact.deck_rows(x)
    pts = beam.deck.points(x, derivatives=1)
    full = sw.reduced.rows(pts)  # the spring object holds q in node order: one body, the same order
    _close(G, full[0])
    _close(Gx, full[1])
    # Re-seating weights: the deck operator to w''' of the given pieces, zero off the deck.
    cs = ExudynSystem(dataclasses.replace(sc, contact=Constraint()), model=beam)
    branch = beam.deck.branch(x)
    w = cs.contact.reseater.weights(x, branch)
    on = (branch >= 0) & (branch < beam.deck.elements.size)
    np.testing.assert_array_equal(w[:, on], beam.deck.points(x[on], derivatives=3, element=branch[on]).weights)
    assert np.all(w[:, ~on] == 0.0)
