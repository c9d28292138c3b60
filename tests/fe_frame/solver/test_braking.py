"""Braking and traction forces on a frame: the load models, the static sway, and the dynamic sway.

* the static sway of a fixed-base portal under a horizontal force H on its beam against slope-deflection:
  Δ = H / k, k = (24 E I_c / h³)(1 + 6ρ)/(4 + 6ρ), ρ = (I_b/L)/(I_c/h) (axial deformations neglected:
  the sections' area makes them 1e-5 of Δ), wherever on the beam H acts; each column's base shear is −H/2
  (the reactions, by the portal's symmetry), from the member-force rows;
* a force at rail level, a height e above the axis, adds the moment −e·F on the node it stands on;
* the dynamic sway under an EN 1991-2 braking load as the train crosses, from the reference back end
  (full FE, Newmark), against the portal's first (sway) mode as a single-degree-of-freedom oscillator
  under the same force history (solve_ivp). They differ by the other modes' share of the sway, 0.11 % of
  the static sway here; measured 0.15 % of the peak sway, the tolerance is 1 %. The base shears' sum
  follows the braking force, 400 kN, overshooting it by the sway's inertia (measured 4.6 %);
* the load models' totals against their definitions (μ·ΣW, −Σ(W/g)·a, min(q·L, cap)).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp

from fe_frame import MovingForce, OutputPoint, PlaneFrame, Rayleigh, Scenario, Section, Train, run_reference
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.member_forces import MemberForce
from fe_frame.fem.model import StructureModel
from fe_frame.solver.moving_load_run import run_moving_load
from fe_frame.vehicles.longitudinal import AxleBraking, EN1991Longitudinal, LongitudinalLoads, TrainInertia
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.motion import ConstantAcceleration, ConstantSpeed

L, H_COL = 20.0, 10.0
BEAM = Section(E=3.0e10, A=1000.0, I=2.0, mass_per_length=2.0e4)
COLUMN = Section(E=3.0e10, A=1000.0, I=1.5, mass_per_length=1.5e4)
PORTAL = PlaneFrame(bay_lengths=(L,), storey_heights=(H_COL,), beam_section=BEAM, column_section=COLUMN,
                    element_size=1.0)
#: Members of a 1-bay portal in thesis order: left column (bottom to top), beam, right column (top to bottom).
BASES = (MemberForce("V_left", 0, "bottom"), MemberForce("V_right", 2, "bottom"))
SWAY = OutputPoint("sway", member=1, xi=0.0, direction="horizontal")


@pytest.fixture(scope="module")
def portal() -> StructureModel:
    return StructureModel.build(PORTAL, Rayleigh(0.02))


def _static(model: StructureModel, x: float, height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """u (free DOFs) under a unit +x force at x on the deck, and the load vector."""
    points = model.deck.points(np.array([x]), derivatives=1)
    cols, vals = model.deck.horizontal_rows(points, height)
    f = np.zeros(model.system.dofs.n_free)
    np.add.at(f, cols.ravel(), vals.ravel())
    return spla.spsolve(model.system.K.tocsc(), f), f


@pytest.mark.parametrize("x", [0.0, 3.3, 10.0, 20.0])
def test_static_sway_and_base_shears_of_a_portal_against_slope_deflection(portal: StructureModel, x: float) -> None:
    rho = (BEAM.I / L) / (COLUMN.I / H_COL)
    k = 24 * COLUMN.E * COLUMN.I / H_COL**3 * (1 + 6 * rho) / (4 + 6 * rho)
    u, _ = _static(portal, x)
    sway = float((portal.output_matrix((SWAY,)) @ u)[0])
    assert sway == pytest.approx(1.0 / k, rel=1e-3)
    shears = portal.force_matrix(BASES) @ u
    np.testing.assert_allclose(shears, [-0.5, -0.5], rtol=1e-3)  # the supports take H back, half each


def test_a_force_at_rail_level_adds_its_moment_on_the_deck(portal: StructureModel) -> None:
    x = float(portal.deck.x_start[7])  # a deck node: the moment falls on its rotation alone
    _, f0 = _static(portal, x)
    _, f1 = _static(portal, x, height=1.5)
    node = int(portal.mesh.elements[portal.deck.elements[7], 0])
    rot = int(portal.system.dofs.index[3 * node + 2])
    diff = f1 - f0
    assert diff[rot] == pytest.approx(-1.5) and np.count_nonzero(np.abs(diff) > 1e-12) == 1


def _train() -> Train:
    return Train.moving_forces([1.5e5] * 8, spacing=8.0)  # 56 m between first and last axle


def test_dynamic_sway_against_the_first_sway_mode(portal: StructureModel) -> None:
    en = EN1991Longitudinal("braking")
    base = Scenario(PORTAL, _train(), speed=25.0, dt=2e-3, free_vibration=1.0, damping=Rayleigh(0.02),
                    outputs=(SWAY,), member_forces=BASES)
    with_braking = run_reference(dataclasses.replace(base, longitudinal=en))
    without = run_reference(base)
    sway = with_braking.point("sway") - without.point("sway")  # the braking's own part (linear superposition)
    # the first mode is the portal's sway mode
    phi = portal.modes.shapes[:, 0]
    top = float((portal.output_matrix((SWAY,)) @ phi)[0])
    omega = 2 * np.pi * portal.modes.frequencies_hz[0]
    loads = dataclasses.replace(base, longitudinal=en).longitudinal_loads(portal.deck)

    # the modal force φ₁ᵀ f(t) on a grid 4× finer than the run's (the EN load is piecewise linear in t)
    fine = np.linspace(0.0, float(with_braking.t[-1]), 4 * with_braking.t.size)
    step, points, fx = loads.forces(fine)
    cols, vals = portal.deck.horizontal_rows(points, 0.0)
    p = np.bincount(step, weights=np.sum(fx[:, None] * vals * phi[cols], axis=1), minlength=fine.size)
    alpha, beta = portal.damping.alpha, portal.damping.beta
    zeta = 0.5 * (alpha / omega + beta * omega)
    t = with_braking.t
    sol = solve_ivp(lambda tt, y: [y[1], np.interp(tt, fine, p) - 2 * zeta * omega * y[1] - omega**2 * y[0]],
                    (0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-12, max_step=base.dt)
    sdof = top * sol.y[0]
    assert np.max(np.abs(sway)) > 1e-4  # a sway worth checking: 0.1 mm and more
    assert np.max(np.abs(sway - sdof)) < 0.01 * np.max(np.abs(sway))
    # the base shears take the braking force: their sum is −F at every quasi-static moment
    total = loads.total(t)
    shear = with_braking.member_force.sum(axis=0) - without.member_force.sum(axis=0)
    assert np.max(np.abs(total)) == pytest.approx(20e3 * L, rel=1e-9)  # q·L with the deck fully loaded
    assert np.max(np.abs(shear)) == pytest.approx(np.max(np.abs(total)), rel=0.1)  # ± the sway's inertia


def test_load_models_give_their_totals(portal: StructureModel) -> None:
    train = _train()
    from fe_frame.vehicles.train import train_matrices

    tm = train_matrices(train)
    W, s = tm.static_loads, tm.wheel_s
    motion = ConstantAcceleration(float(s.min()), 25.0, -2.0)
    t = np.array([0.5, 1.0, 2.0])
    on = [(0 <= motion.position(tt) - s) & (motion.position(tt) - s <= L) for tt in t]
    mk = lambda force: LongitudinalLoads(force, portal.deck, motion, s, W, train.length)  # noqa: E731
    np.testing.assert_allclose(mk(AxleBraking(0.2)).total(t), [0.2 * W[m].sum() for m in on], rtol=1e-12)
    np.testing.assert_allclose(mk(AxleBraking(0.2, "traction", axles=(0, 1))).total(t),
                               [-0.2 * W[m & (np.arange(W.size) < 2)].sum() for m in on], rtol=1e-12)
    np.testing.assert_allclose(mk(TrainInertia()).total(t), [2.0 * W[m].sum() / GRAVITY for m in on], rtol=1e-12)
    front = motion.position(t)
    loaded = np.clip(front, 0, L) - np.clip(front - train.length, 0, L)
    np.testing.assert_allclose(mk(EN1991Longitudinal("traction")).total(t), -33e3 * loaded, rtol=1e-12)
    # a long train on a long deck: 20 kN/m × 400 m = 8000 kN is capped at 6000 kN
    long_deck = StructureModel.build(dataclasses.replace(PORTAL, bay_lengths=(400.0,), element_size=10.0))
    long = LongitudinalLoads(EN1991Longitudinal(), long_deck.deck, ConstantSpeed(400.0, 10.0), s, W, 400.0)
    assert float(long.total(np.array([0.0]))[0]) == pytest.approx(6.0e6, rel=1e-12)
    # a train at rest brakes no more: the adhesion and EN forces act while it moves
    rest = LongitudinalLoads(AxleBraking(0.2), portal.deck, motion, s, W, train.length)
    assert float(rest.total(np.array([20.0]))[0]) == 0.0


def test_braking_on_the_fast_path_and_bad_braking_inputs_are_refused() -> None:
    sc = Scenario(PORTAL, _train(), speed=25.0, dt=2e-3, longitudinal=AxleBraking(0.1))
    with pytest.raises(UnsupportedScenarioError, match=r"longitudinal = AxleBraking\(mu=0.1.*cannot be represented "
                                                       r"on the modal fast path"):
        run_moving_load(sc)
    with pytest.raises(ValueError, match=r"AxleBraking.mu must lie in \(0, 1\] \[-\], got 1.5"):
        AxleBraking(1.5)
    with pytest.raises(ValueError, match=r"Scenario.longitudinal.axles = \[9\] names axle 9, but the train has 8"):
        Scenario(PORTAL, _train(), speed=25.0, dt=2e-3, longitudinal=AxleBraking(0.1, axles=(9,)))
    with pytest.raises(ValueError, match="action must be 'braking' or 'traction', got 'coasting'"):
        EN1991Longitudinal("coasting")
    with pytest.raises(ValueError, match="spread over the train's length, which is 0.0 m"):
        Scenario(PORTAL, Train.of(MovingForce(1e5, length=0.0), 1), speed=25.0, dt=2e-3,
                 longitudinal=EN1991Longitudinal())
