"""The Exudyn back end against the reference back end, case by case.

Cross-checks run `run_reference(scenario, reduced=R)` and `run_exudyn(scenario, reduced=R)`
on the SAME reduced model R, so the only differences left are those of the two
co-simulations: Newmark average acceleration with the wheels eliminated (reference) against
Exudyn's generalised-α (ρ∞ = 0.9) with the wheels as bodies held by time-varying
constraints. Each metric must agree within 0.5 % of the reference's peak over the whole
history, max_t |x_Exudyn(t) − x_ref(t)| ≤ 0.005·max_t |x_ref(t)|, for

* deck deflection and deck acceleration (five points along the deck),
* car-body displacement and acceleration (the bodies' vertical DOFs "…body.y"),
* contact force (upward rail force on each wheel, static load included).

The time step is 1 ms everywhere. It gives ≥ 10 steps per period of the highest mode
kept (3 modes of the 10-element beams, ≤ 36.1 Hz; 10 modes of the frames, ≤ 20.5 Hz).
Measured at it over all 25 cases, the worst differences are 0.051 % of the peak (deck
acceleration of the beams, the two integrators' O(h²) difference on the highest mode
kept), ≤ 0.03 % for every other metric, and ≤ 0.15 % of the dynamic part P − W of the
contact force alone (cars on the cracked frame), which the 0.5 %-of-peak criterion on P
would not resolve; so the tolerance has a margin of ten.

Separately, with enough modes kept the reduced model itself matches the full FE model on
displacements (`test_reduced_matches_full_fe_on_displacement`).

The full matrix (5 trains × 5 structures) is marked slow; the default run keeps a
representative subset that covers every train, every structure type and both the
branch-change treatment at the deck ends and the element-crossing one (cracked frame).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exudyn_models import ExudynSystem, run_exudyn
from fe_frame import (
    Modal,
    OutputPoint,
    Rayleigh,
    Scenario,
    SimulationError,
    Sinusoid,
    Train,
    craig_bampton,
    run_reference,
    structure_by_name,
    vehicle_by_name,
)
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.reduced_model import deck_boundary_dofs
from fe_frame.track.irregularity import CallableProfile
from fe_frame.vehicles.train import train_matrices

#: Agreement required of every metric, as a fraction of the reference's peak (0.5 %: the reduced back ends' target).
TOLERANCE = 0.005

#: Agreement required of the dynamic contact force P − W, as a fraction of its own peak. The
#: static load W is 90–98 % of P, so the 0.5 % criterion on P alone would pass a dynamic part
#: wrong by 5–25 %; measured ≤ 0.15 %, while a re-seating at rail-piece changes without
#: generalised-α's state corrections gave 1.3–2.9 %.
DYNAMIC_TOLERANCE = 0.01

#: train key -> (train, speed [m/s], rail irregularity, its thesis beam, the beam's damping)
TRAINS = {
    # Table 3.1 (Neves et al. 2012): F = 60822 N and the sprung mass at 100 km/h, no damping given.
    "force": (lambda: Train.of(vehicle_by_name("neves_force"), 1), 100 / 3.6, None, "neves_beam", None),
    "oscillator": (lambda: Train.of(vehicle_by_name("neves_sprung_mass"), 1), 100 / 3.6, None, "neves_beam", None),
    # §3.1.1.1: 50 sprung masses 3 m apart at 47.7 km/h on r(x) = 0.5 mm·sin(2πx/5 m).
    "oscillators50": (lambda: Train.of(vehicle_by_name("neves_sprung_mass"), 50), 47.7 / 3.6,
                      Sinusoid(0.5e-3, 5.0), "neves_beam", None),
    # Table 3.2 (Yang et al. 1999): 5 cars at 140 km/h, ζ = 0.025.
    "cars5": (lambda: Train.of(vehicle_by_name("yang1999_car"), 5), 140 / 3.6, None, "yang_beam", Rayleigh(0.025)),
    # Table 3.3/4.2 (Lou et al. 2005): 5 coaches; ζ = 0.02; 50 m/s as in the benchmarks.
    "coaches5": (lambda: Train.of(vehicle_by_name("lou2005_coach"), 5), 50.0, None, "lou_beam", Rayleigh(0.02)),
}

#: structure key -> (library name, damping, modes kept, time step [s]); "beam" is each
#: train's own thesis beam. See the module docstring for the steps.
STRUCTURES = {
    "beam": (None, None, 3, 0.001),
    # Table 4.2 viaduct, 30 m members and A = 8.7 m² as fe_frame.fem.structure_library derives them from Table 4.3.
    "frame_1_bay": ("table_4_2_viaduct_1_bay", Rayleigh(0.02), 10, 0.001),
    "frame_3_bay": ("table_4_2_viaduct_3_bay", Rayleigh(0.02), 10, 0.001),
    "frame_2_storey": ("section_5_2_storey_frame_2_storey", Rayleigh(0.02), 10, 0.001),
    # §5.2: crack a/h = 0.4 at the top-beam centre (point 8), modal damping ζ = 0.02.
    "frame_cracked": ("section_5_2_cracked_storey_frame_1_storey", Modal(0.02), 10, 0.001),
}

#: The default run: every train, every structure type, both kinds of branch change.
DEFAULT_CASES = [
    ("force", "beam"),
    ("oscillator", "frame_1_bay"),
    ("oscillators50", "beam"),
    ("cars5", "beam"),
    ("cars5", "frame_cracked"),
    ("coaches5", "frame_3_bay"),
    ("coaches5", "frame_2_storey"),
]
ALL_CASES = [(t, s) for t in TRAINS for s in STRUCTURES]
SLOW_CASES = [c for c in ALL_CASES if c not in DEFAULT_CASES]

def build(train_key: str, structure_key: str, *, t_end: float | None = None, n_modes_built: int = 20):
    """(scenario, model, reduced model) of a case; models come from the session's one model cache."""
    make_train, speed, irregularity, beam, beam_damping = TRAINS[train_key]
    name, damping, n_modes, dt = STRUCTURES[structure_key]
    if name is None:
        name, damping = beam, beam_damping
    model = structure_model(structure_by_name(name), damping, n_modes=n_modes_built)
    L = model.deck.length
    points = tuple(OutputPoint(f"deck{i}", deck_x=float(x)) for i, x in enumerate(np.linspace(0.0, L, 7)[1:-1]))
    scenario = Scenario(model.structure, make_train(), speed=speed, dt=dt, damping=damping, irregularity=irregularity,
                        outputs=points, t_end=t_end, name=f"{train_key} on {structure_key}")
    return scenario, model, model.reduced(n_modes)


def history_errors(result, reference) -> dict[str, float]:  # noqa: ANN001
    """max_t |Δ| / max_t |reference| of each metric [-] (car-body metrics only for trains with bodies)."""

    def rel(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))

    out = {
        "deck deflection": rel(result.displacement, reference.displacement),
        "deck acceleration": rel(result.acceleration, reference.acceleration),
        "contact force": rel(result.contact_force, reference.contact_force),
    }
    body = [i for i, n in enumerate(reference.vehicle_dof_names) if n.endswith(".body.y")]
    if body:
        out["car-body displacement"] = rel(result.vehicle_displacement[body], reference.vehicle_displacement[body])
        out["car-body acceleration"] = rel(result.vehicle_acceleration[body], reference.vehicle_acceleration[body])
    return out


def dynamic_contact_error(result, reference, train: Train) -> float:  # noqa: ANN001
    """max_t |ΔP| / max_t |P_ref − W| [-], W the train's static wheel loads."""
    W = train_matrices(train).static_loads[:, None]
    diff = np.max(np.abs(result.contact_force - reference.contact_force))
    return float(diff / np.max(np.abs(reference.contact_force - W)))


def check_case(train_key: str, structure_key: str, *, t_end: float | None = None) -> None:
    scenario, model, reduced = build(train_key, structure_key, t_end=t_end)
    reference = run_reference(scenario, model=model, reduced=reduced)
    result = run_exudyn(scenario, model=model, reduced=reduced)
    np.testing.assert_allclose(result.t, reference.t, rtol=0, atol=1e-12)
    assert result.vehicle_dof_names == reference.vehicle_dof_names
    assert result.wheel_names == reference.wheel_names
    np.testing.assert_allclose(result.wheel_x, reference.wheel_x, rtol=0, atol=1e-9)
    errors = history_errors(result, reference)
    bad = {k: f"{v:.3%}" for k, v in errors.items() if not v <= TOLERANCE}
    assert not bad, f"{scenario.name}: Exudyn and reference differ by more than {TOLERANCE:.1%} of the peak: {bad}"
    if "car-body displacement" in errors:  # trains with bodies: the contact force has a dynamic part
        dyn = dynamic_contact_error(result, reference, scenario.train)
        assert dyn <= DYNAMIC_TOLERANCE, f"{scenario.name}: dynamic contact force differs by {dyn:.2%} of its peak"


# The 50-oscillator train needs 13 s to pass; the default run follows its first 4 s
# (26 oscillators have entered, the deck carries 8 at a time), the slow matrix all of it.
@pytest.mark.parametrize(("train_key", "structure_key"), DEFAULT_CASES)
def test_exudyn_matches_reference(train_key: str, structure_key: str) -> None:
    check_case(train_key, structure_key, t_end=4.0 if train_key == "oscillators50" else None)


@pytest.mark.slow
@pytest.mark.parametrize(("train_key", "structure_key"), SLOW_CASES + [("oscillators50", "beam")])
def test_exudyn_matches_reference_full_matrix(train_key: str, structure_key: str) -> None:
    check_case(train_key, structure_key)


def test_craig_bampton_body_matches_reference() -> None:
    """A Craig–Bampton model (full M, K, D) on the modal body: 3 deck nodes + 8 fixed-interface modes."""
    scenario, model, _ = build("coaches5", "frame_1_bay")
    cb = craig_bampton(model.system, model.deck, deck_boundary_dofs(model.deck, 3), 8, model.damping)
    assert np.count_nonzero(cb.M - np.diag(np.diag(cb.M))) > 0  # the case is meant to exercise full matrices
    scenario = dataclasses.replace(scenario, train=Train.of(vehicle_by_name("lou2005_coach"), 2))
    errors = history_errors(run_exudyn(scenario, model=model, reduced=cb),
                            run_reference(scenario, model=model, reduced=cb))
    assert max(errors.values()) <= TOLERANCE, errors


def test_constraint_modes_agree() -> None:
    """The rows written into ``scalingMarker0`` and the user-function constraint are one model."""
    scenario, model, reduced = build("cars5", "frame_cracked", t_end=1.5)
    a = run_exudyn(scenario, model=model, reduced=reduced, constraint="scaling")
    b = run_exudyn(scenario, model=model, reduced=reduced, constraint="user-function")
    # Both solve the same linear equations to Newton's tolerance (relative 1e-8 of the residual).
    for x, y in ((a.displacement, b.displacement), (a.vehicle_acceleration, b.vehicle_acceleration),
                 (a.contact_force, b.contact_force)):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-6 * np.max(np.abs(y)))


def test_sweep_reuse_equals_fresh_build() -> None:
    """One assembled system run at 3 speeds gives what a fresh system gives at the last one."""
    scenario, model, reduced = build("cars5", "frame_1_bay")
    sweep = ExudynSystem(scenario, model=model, reduced=reduced)
    sweep.run(30.0)
    sweep.run(45.0)
    reused = sweep.run(38.0)
    fresh = run_exudyn(dataclasses.replace(scenario, speed=38.0), model=model, reduced=reduced)
    assert reused.t.size == fresh.t.size
    for name in ("displacement", "acceleration", "vehicle_displacement", "vehicle_acceleration", "contact_force"):
        np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name), err_msg=name)


def test_record_every_keeps_every_kth_step() -> None:
    """Thinned histories are the full run's samples k·7 (1000 steps: the last one is not a multiple)."""
    scenario, model, reduced = build("cars5", "frame_1_bay", t_end=1.0)
    full = run_exudyn(scenario, model=model, reduced=reduced)
    thin = run_exudyn(scenario, model=model, reduced=reduced, record_every=7)
    assert thin.t.size == run_reference(scenario, model=model, reduced=reduced, record_every=7).t.size == 143
    np.testing.assert_array_equal(thin.t, full.t[::7])
    np.testing.assert_array_equal(thin.contact_force, full.contact_force[:, ::7])
    np.testing.assert_array_equal(thin.vehicle_acceleration, full.vehicle_acceleration[:, ::7])


def test_moving_force_contact_force_is_the_load() -> None:
    """A moving force has no body: its 'contact force' is its constant load, as in the reference."""
    scenario, model, reduced = build("force", "beam", t_end=0.2)
    result = run_exudyn(scenario, model=model, reduced=reduced)
    np.testing.assert_array_equal(result.contact_force, np.full_like(result.contact_force, 60822.0))
    assert result.vehicle_dof_names == ()


def test_static_equilibrium_at_rest_on_the_approach_track() -> None:
    """A car standing off the deck stays at z = 0 with its static wheel loads (DOFs from equilibrium)."""
    scenario, model, reduced = build("cars5", "beam")
    # The train's front axle starts 200 m before the deck: for 1 s nothing reaches it.
    scenario = dataclasses.replace(scenario, entry=-200.0, t_end=1.0)
    result = run_exudyn(scenario, model=model, reduced=reduced)
    assert np.max(np.abs(result.vehicle_displacement)) < 1e-12
    assert np.max(np.abs(result.displacement)) < 1e-15
    W = np.array([284490.0] * 10)  # (48000/2 + 5000) kg · 9.81 m/s², Table 3.2
    np.testing.assert_allclose(result.contact_force, np.tile(W[:, None], (1, result.t.size)), rtol=1e-9)


def test_failed_solve_names_the_scenario() -> None:
    """A rail profile that turns NaN at x = 10 m makes the Newton iteration fail there."""
    scenario, model, reduced = build("cars5", "beam")
    broken = CallableProfile(lambda x: np.where(x > 10.0, np.nan, 0.0), lambda x: 0.0 * x, lambda x: 0.0 * x)
    scenario = dataclasses.replace(scenario, irregularity=broken, name="broken rail")
    # The first axle starts at x = 0 and reaches x = 10 m at t = 10 m / (140 km/h) = 0.257 s.
    with pytest.raises(SimulationError, match="scenario 'broken rail'.*t = 0\\.25[0-9]* s"):
        run_exudyn(scenario, model=model, reduced=reduced)


def test_invalid_reduced_model_is_refused() -> None:
    """A mass matrix that is not positive definite would integrate to 1e12 m without an error."""
    scenario, model, reduced = build("cars5", "beam")
    M = reduced.M.copy()
    M[1, 1] = -1e-3
    with pytest.raises(ValueError, match="ReducedModel.M is not positive definite"):
        run_exudyn(scenario, model=model, reduced=dataclasses.replace(reduced, M=M))


def test_coarse_step_for_the_modes_kept_is_refused() -> None:
    scenario, model, _ = build("cars5", "beam")
    with pytest.raises(ValueError, match="too large for the highest mode kept"):
        run_exudyn(scenario, model=model, n_modes=12)


# Modal truncation: how many modes make the reduced run match the full FE model on the
# displacements (deck deflection, car-body displacement) within 0.5 % of their peaks over
# the whole history. The deck deflection under the axles is mostly quasi-static, and the
# static deflection under a point load converges slowly in the modes. Measured at dt = 2 ms
# (history errors deck / car body):
#   5 cars on the Table 3.2 beam:  2 or 3 modes (the 3rd is axial) 1.28 % / 1.72 %; 4 modes 0.30 % / 0.38 %
#   5 coaches on the 3-bay frame: 10 modes 3.0 % / 6.0 %; 20: 0.99 % / 1.26 %; 25: 0.39 % / 0.66 %;
#                                 30 modes 0.13 % / 0.26 % (up to 24.8 Hz); 40: 0.07 % / 0.07 %
# so the tests keep 4 and 30 modes. Accelerations need more modes and converge only below a
# cut-off frequency (the full FE model's high modes ring at every wheel entering the deck:
# 3-bay deck-acceleration history errors 18 %, 19 %, 10 %, 6.8 %, 15 % for 10…40 modes), so
# they are not asserted. At 2 ms the two integrators differ by < 0.01 % on these displacements.
TRUNCATION_CASES = [("cars5", "beam", 4), ("coaches5", "frame_3_bay", 30)]


@pytest.mark.parametrize(("train_key", "structure_key", "n_modes"), TRUNCATION_CASES)
def test_reduced_matches_full_fe_on_displacement(train_key: str, structure_key: str, n_modes: int) -> None:
    scenario, model, _ = build(train_key, structure_key, n_modes_built=max(20, n_modes))
    scenario = dataclasses.replace(scenario, dt=0.002)
    reduced = model.reduced(n_modes)
    full = run_reference(scenario, model=model)
    result = run_exudyn(scenario, model=model, reduced=reduced)
    body = [i for i, n in enumerate(full.vehicle_dof_names) if n.endswith(".body.y")]
    for label, a, b in (("deck deflection", result.displacement, full.displacement),
                        ("car-body displacement", result.vehicle_displacement[body], full.vehicle_displacement[body])):
        err = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
        assert err <= TOLERANCE, f"{scenario.name}, {n_modes} modes: {label} differs by {err:.3%} of the peak"
