"""Free wheels on contact springs in Exudyn (exudyn_models.penalty_contact), checked four ways.

(b) flight over a rigid rail against the independent solve_ivp model (scenarios.validation.wheel_flight);
(c) energy and momentum across landings;
(a, d) in the stay-on regime, Hertz and linear penalty contact converging to the constraint back end
    (and Hertz to the reference) as the contact stiffness grows, with the observed order ≈ 1 in 1/k.

Where the convergence is taken, and why: a penalty spring turns any jump in the rail's slope or
curvature into a ringing of the wheel on its spring that does not vanish as k → ∞ (the
constraint back end re-seats the wheel there, an inelastic impact). A slope jump Δθ at speed V
rings with force amplitude V·Δθ·√(k·m_w), growing with k (measured on the 32 m beam for a coach:
its 2nd–4th wheels enter a deck whose end has rotated, and the force error grew 9.7 → 31 → 102
times the dynamic force from 1e9 to 1e11 N/m); a curvature jump rings with m_w·V²·Δw'', fixed
in k (a clamped deck end: 1.7 % of the dynamic force for every k). So the order is measured on
smooth rails: one sprung mass on the simply supported beam up to the moment it leaves (its
end has w'' = 0 and the deck is at rest when it enters), and a coach on a clamped cantilever
for the displacements until its first wheel reaches the free end. No rail irregularity on the
beam: a wheel starts on the rail consistent in height, velocity and acceleration
(`test_start_on_a_curved_rail_is_consistent`) but not in jerk, and on a sinusoid that rings with
an amplitude ∝ k^{−1/2} (measured: the contact force error then fell only 4.7× per decade).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from exudyn_models.backend import ExudynSystem
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.wheel_unloading import wheel_contacts
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import Cantilever
from fe_frame.track.contact import Constraint, Hertz, LinearPenalty
from fe_frame.track.irregularity import Sinusoid
from fe_frame.track.joints import DippedJoint, RailStep
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import GRAVITY, SprungMass
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.validation.wheel_flight import wheel_flight

#: Flight times and landing forces must agree with the independent model within this (1 %).
FLIGHT_TOLERANCE = 0.01

#: A wheel under a light body, so that it leaves the rail at a few mm: body 5 t on 1 MN/m over a 1 t wheel.
WHEEL = SprungMass(Mv=5000.0, kv=1e6, mw=1000.0, cv=0.0)
HERTZ = Hertz(1e11)
#: With Hunt–Crossley damping for ζ = 10 % of the wheel on its spring at the static load (χ = 3.81 s/m).
HERTZ_DAMPED = Hertz(1e11, damping=HERTZ.damping_for_ratio(0.1, 6000.0 * GRAVITY, 1000.0))
V = 40.0
ENTRY = -20.0  # the wheel runs on the rigid approach track, 20 m before the deck

def _model(name: str) -> StructureModel:
    """The structure model of ``name`` from the session's one model cache (`fe_frame.fem.model_cache`)."""
    structure = (Cantilever(40.0, structure_by_name("lou_beam").section, 2.0) if name == "cantilever"
                 else structure_by_name(name))
    return structure_model(structure, Rayleigh(0.02) if name == "cantilever" else None)


def rigid_rail_run(profile, dt: float, t_end: float = 0.1, law: Hertz = HERTZ):  # noqa: ANN001, ANN201
    """The wheel on the approach track (a rigid rail) over ``profile``; returns (sweep, result)."""
    model = _model("neves_beam")
    sc = Scenario(model.structure, Train.of(WHEEL, 1), speed=V, dt=dt, irregularity=profile, entry=ENTRY,
                  t_end=t_end, contact=law, name="wheel over a rail joint")
    sweep = ExudynSystem(sc, model=model, reduced=model.reduced(3))
    return sweep, sweep.run()


@pytest.mark.parametrize("law", [HERTZ, HERTZ_DAMPED], ids=["Hertz", "Hertz + Hunt-Crossley 10 %"])
@pytest.mark.parametrize("profile", [RailStep(ENTRY + 1.0, -2e-3), DippedJoint(ENTRY + 1.0, 3e-3, 0.3)],
                         ids=["2 mm step down", "3 mm dipped joint"])
def test_flight_and_landing_match_the_independent_model(profile, law: Hertz) -> None:  # noqa: ANN001
    """Every flight time and landing force of the first three flights within 1 % of solve_ivp's.

    At dt = 50 µs (≈ 70 steps per Hertz contact period at the landing force) the worst differences
    measured are, undamped, 0.3 % (flight time after the step, whose lift-off falls between
    samples) and 0.2 % (landing forces), at 100 µs 0.6 % and 0.3 %; with damping 0.45 % and 0.2 %
    (at 100 µs 2.1 % and 0.4 %). Damped, "in the air" means F = 0, which starts before δ = 0
    where the rail falls away faster than 1/χ.
    """
    ref = wheel_flight(WHEEL, law, profile, speed=V, x0=ENTRY, t_end=0.1, kinks=profile.kinks())
    _, r = rigid_rail_run(profile, 5e-5, law=law)
    w = wheel_contacts(r, train_matrices(Train.of(WHEEL, 1)).static_loads, law.exponent)[0]
    n = min(3, len(ref.landing))
    assert len(w.flights) >= n >= 2
    for i in range(n):
        (a, b), t_off, t_on = w.flights[i], ref.lift_off[i], ref.landing[i]
        assert b - a == pytest.approx(t_on - t_off, rel=FLIGHT_TOLERANCE), f"flight {i + 1}"
        assert w.landing_forces[i] == pytest.approx(ref.landing_forces[i], rel=FLIGHT_TOLERANCE), f"landing {i + 1}"
    assert w.max_unloading == pytest.approx(1.0)  # in the air the wheel carries nothing
    assert np.all(r.contact_force >= 0.0)  # unilateral


def test_energy_and_momentum_across_landings() -> None:
    """After a 2 mm step down the rail is level and at rest: energy is conserved and Δp = ∫(F − W) dt.

    Energy E = ½m_w ẏ_w² + ½M ẏ_b² + ½k_s(y_b − y_w)² + W·y_w + (2/5)·C_H·δ^{5/2} (undamped
    suspension, the constant load −W on the wheel, the Hertz potential). Generalised-α with
    ρ∞ = 0.9 dissipates a little at the contact frequency: over four landings the energy moves by
    0.13 % of the kinetic energy at the first impact at dt = 50 µs (0.50 % at 100 µs: O(dt²));
    the bound is 0.5 %. Momentum of wheel + body between two instants in flight changes by
    ∫(F − W) dt over the contact between them: measured 2e-7 of ∫F dt (trapezoidal rule on the
    recorded force); the bound is 1e-5.
    """
    step = RailStep(ENTRY + 1.0, -2e-3)
    dt = 5e-5
    sweep, r = rigid_rail_run(step, dt)
    W = (WHEEL.Mv + WHEEL.mw) * GRAVITY
    yw, vw = (a[0] for a in sweep.contact.wheel_states(r.t.size))
    yb, vb = r.vehicle("car1.body.y"), r.vehicle("car1.body.y", "velocity")
    x = r.wheel_x[0]
    delta = float(HERTZ.static_compression(W)) + step(x) - yw
    E = (0.5 * WHEEL.mw * vw**2 + 0.5 * WHEEL.Mv * vb**2 + 0.5 * WHEEL.kv * (yb - yw) ** 2 + W * yw
         + 0.4 * HERTZ.coefficient * np.maximum(delta, 0.0) ** 2.5)
    after = r.t > (step.x_step - ENTRY) / V + 2 * dt
    w = wheel_contacts(r, np.array([W]), HERTZ.exponent)[0]
    landing_speed = abs(np.interp(w.flights[0][1], r.t, vw))
    kinetic = 0.5 * WHEEL.mw * landing_speed**2
    assert len(w.flights) >= 4
    assert np.ptp(E[after]) <= 5e-3 * kinetic, np.ptp(E[after]) / kinetic
    p = WHEEL.mw * vw + WHEEL.Mv * vb
    F = r.contact_force[0]
    for (_, land), (lift, _) in zip(w.flights[:-1], w.flights[1:]):
        i, j = np.searchsorted(r.t, land) - 2, np.searchsorted(r.t, lift) + 2  # both in flight
        impulse = np.trapezoid(F[i: j + 1], r.t[i: j + 1])
        assert p[j] - p[i] == pytest.approx(impulse - W * (r.t[j] - r.t[i]), abs=1e-5 * impulse)


def _order(errors: list[float], stiffness: list[float]) -> np.ndarray:
    return -np.diff(np.log(errors)) / np.diff(np.log(stiffness))


def _sprung_mass_runs(laws: list) -> tuple:  # noqa: ANN001
    """The §5.1 oscillator (450 kg wheel) crossing the 25 m Neves beam at 100 km/h, dt = 0.1 ms."""
    model = _model("neves_beam")
    L = model.deck.length
    sc = Scenario(model.structure, Train.of(vehicle_by_name("section_5_1_oscillator"), 1), speed=100 / 3.6,
                  dt=1e-4, outputs=(OutputPoint("mid", deck_x=L / 2), OutputPoint("quarter", deck_x=L / 4)),
                  name="sprung mass on the Neves beam")
    reduced = model.reduced(3)
    runs = [ExudynSystem(dataclasses.replace(sc, contact=law), model=model, reduced=reduced).run() for law in laws]
    return sc, model, reduced, runs


def _errors(r, c, window: np.ndarray) -> dict[str, float]:  # noqa: ANN001
    """Max differences in the window, relative to the constraint run's peaks (force: its dynamic part)."""
    W = c.contact_force[:, :1]
    dyn = np.max(np.abs(c.contact_force[:, window] - W))
    body = [i for i, n in enumerate(c.vehicle_dof_names) if n.endswith("body.y")]

    def rel(a: np.ndarray, b: np.ndarray, scale: float) -> float:
        return float(np.max(np.abs(a[..., window] - b[..., window])) / scale)

    return {"deck": rel(r.displacement, c.displacement, np.max(np.abs(c.displacement))),
            "body": rel(r.vehicle_displacement[body], c.vehicle_displacement[body],
                        np.max(np.abs(c.vehicle_displacement[body]))),
            "force": rel(r.contact_force, c.contact_force, dyn)}


def test_linear_penalty_converges_to_the_constraint_as_1_over_k_sprung_mass() -> None:
    """k = 1e9, 1e10, 1e11 N/m: deck, body and contact force fall ×10 per decade.

    Measured orders: deck 0.999, 1.000; body 1.000, 1.000; contact force 0.985 (errors 6.5e-3,
    6.7e-4, 1.4e-4 of its dynamic part). The force reaches the constraint run's own floor at
    1e11 (≈ 1.4e-4 of its dynamic part,
    the re-seating at element nodes, which moves the constraint force by that much: measured
    constant in dt), so its order is asserted between 1e9 and 1e10 and its 1e11 error bounded.
    """
    ks = [1e9, 1e10, 1e11]
    sc, model, reduced, (c, *runs) = _sprung_mass_runs([Constraint()] + [LinearPenalty(k) for k in ks])
    window = c.t < c.t_leave - 0.02
    errs = [_errors(r, c, window) for r in runs]
    for key in ("deck", "body"):
        order = _order([e[key] for e in errs], ks)
        assert np.all(np.abs(order - 1.0) < 0.05), (key, order)
    assert abs(_order([errs[0]["force"], errs[1]["force"]], ks[:2])[0] - 1.0) < 0.05
    assert errs[0]["force"] < 0.02 and errs[2]["force"] < 1e-3
    assert all(r.metadata.extras.newton_iterations == r.metadata.n_steps for r in runs)  # linear: one per step


def test_hertz_converges_to_the_constraint_and_the_reference() -> None:
    """C_H = 1e11 … 1e13 N/m^1.5: the error falls as 1/k_lin (k_lin = 1.5·C_H^{2/3}·W^{1/3}).

    Measured orders in k_lin: deck 0.999, 1.000; body 1.000, 1.000; contact force 0.97 from
    1e11 to 1e12 (errors 5.1e-3, 1.2e-3, 3.4e-4 of its dynamic part), then the floor. Against
    the reference back end on the same reduced model the deck errors 1.1e-4, 2.4e-5, 5.2e-6
    approach the constraint back end's own difference from it, 6.7e-8 (the two integrators' O(h²)
    difference). Newton iterations per step: 1.01, 1.21, 1.60.
    """
    Cs = [1e11, 1e12, 1e13]
    sc, model, reduced, (c, *runs) = _sprung_mass_runs([Constraint()] + [Hertz(C) for C in Cs])
    W = float(train_matrices(sc.train).static_loads[0])
    k_lin = [float(Hertz(C).linearised_stiffness(W)) for C in Cs]
    window = c.t < c.t_leave - 0.02
    errs = [_errors(r, c, window) for r in runs]
    for key in ("deck", "body"):
        order = _order([e[key] for e in errs], k_lin)
        assert np.all(np.abs(order - 1.0) < 0.05), (key, order)
    assert 0.8 < _order([errs[0]["force"], errs[1]["force"]], k_lin[:2])[0] < 1.1
    ref = run_reference(sc, model=model, reduced=reduced)
    floor = _errors(c, ref, window)["deck"]
    to_ref = [_errors(r, ref, window)["deck"] for r in runs]
    assert to_ref[0] > 10 * floor  # at a realistic C_H the contact compliance dominates the difference
    assert to_ref[-1] < 1.5 * floor + errs[-1]["deck"]
    assert np.all(np.diff(to_ref) < 0)


@pytest.mark.parametrize("kind", ["linear", "hertz"])
def test_penalty_coach_converges_to_the_constraint_as_1_over_k(kind: str) -> None:
    """A 10-DOF coach (Lou 2005) over a clamped 40 m cantilever at 30 m/s, until its first wheel reaches the free end.

    Deck and car-body displacements fall as 1/k (measured orders 1.00 linear, 1.00 Hertz in
    k_lin); the contact force rings at the clamped end's curvature jump (see the module
    docstring) and is not compared here.
    """
    model = _model("cantilever")
    L = model.deck.length
    coach = vehicle_by_name("lou2005_coach")
    sc = Scenario(model.structure, Train.of(coach, 1), speed=30.0, dt=1e-4, damping=Rayleigh(0.02),
                  outputs=(OutputPoint("mid", deck_x=L / 2), OutputPoint("tip", deck_x=L)), t_end=(L - 0.5) / 30.0,
                  name="coach on a cantilever")
    reduced = model.reduced(4)
    W = float(np.max(train_matrices(sc.train).static_loads))
    if kind == "linear":
        laws, k = [LinearPenalty(k) for k in (1e9, 1e10, 1e11)], [1e9, 1e10, 1e11]
    else:
        laws = [Hertz(C) for C in (1e11, 1e12, 1e13)]
        k = [float(law.linearised_stiffness(W)) for law in laws]
    c, *runs = [ExudynSystem(dataclasses.replace(sc, contact=law), model=model, reduced=reduced).run()
                for law in [Constraint()] + laws]
    window = np.ones(c.t.size, dtype=bool)
    errs = [_errors(r, c, window) for r in runs]
    for key in ("deck", "body"):
        order = _order([e[key] for e in errs], k)
        assert np.all(np.abs(order - 1.0) < 0.1), (key, order)
    assert errs[-1]["deck"] < 1e-6  # measured 5.5e-9 (linear, 1e11 N/m) and 1.6e-8 (Hertz, 1e13)


def test_damped_linear_penalty_has_an_exact_jacobian() -> None:
    """With contact damping the law is still linear: one Newton iteration per step shows the Jacobian exact.

    The damper sees δ̇ = G·q̇ + V·G'·q + V·r' − ẏ; with the V·G' term left out of the Jacobian
    the same run took 17969 iterations in 9000 steps (measured). The
    damped run also stays within the undamped one's 1/k distance of the constraint.
    """
    law = LinearPenalty(1e10, damping=2 * 0.1 * math.sqrt(1e10 * 450.0))  # ζ = 10 % on the 450 kg wheel
    _, _, _, (c, r) = _sprung_mass_runs([Constraint(), law])
    assert r.metadata.extras.newton_iterations == r.metadata.n_steps
    window = c.t < c.t_leave - 0.02
    assert _errors(r, c, window)["deck"] < 1e-4


def test_start_on_a_curved_rail_is_consistent() -> None:
    """A wheel starting on a crest of the irregularity carries at t = 0 what the constraint's rail carries.

    F(0) = W + m_w·V²·r''(x₀) + k_s·(y_w − y_b) (the bodies start at rest at z = 0, the wheel on
    the rail): started at its static compression instead, the wheel rang on its spring with 0.38
    of the dynamic force whatever C_H. Measured over 0.4 s on the rigid approach track (1 mm,
    5 m wave, crest at x₀, 40 m/s): errors 1.3e-3, 2.8e-4, 5.7e-5 of the dynamic force for
    C_H = 1e11, 1e12, 1e13 (order 1.0 in k_lin).
    """
    model = _model("neves_beam")
    vehicle = SprungMass(Mv=5750.0, kv=1595e3, mw=450.0)
    sc = Scenario(model.structure, Train.of(vehicle, 1), speed=40.0, dt=1e-4,
                  irregularity=Sinusoid(1e-3, 5.0, math.pi / 2), entry=-20.0, t_end=0.4, name="crest start")
    reduced = model.reduced(3)
    c, *runs = [ExudynSystem(dataclasses.replace(sc, contact=law), model=model, reduced=reduced).run()
                for law in (Constraint(), Hertz(1e11), Hertz(1e12))]
    W = (vehicle.Mv + vehicle.mw) * GRAVITY
    r2 = -1e-3 * (2 * math.pi / 5.0) ** 2  # r'' at the crest
    assert c.contact_force[0, 0] == pytest.approx(W + vehicle.mw * 40.0**2 * r2 + vehicle.kv * 1e-3, rel=1e-9)
    dyn = np.max(np.abs(c.contact_force - c.contact_force[:, :1]))
    errs = [float(np.max(np.abs(r.contact_force - c.contact_force)) / dyn) for r in runs]
    assert errs[0] < 3e-3
    k = [float(Hertz(C).linearised_stiffness(W)) for C in (1e11, 1e12)]
    assert 0.8 < _order(errs, k)[0] < 1.2
