"""The train's own longitudinal dynamics (`TrainDynamics`, `exudyn_models.train_longitudinal`) against
independent references.

* Force balance: once the start transient has died out, the wheels of a train braking at a constant a
  push the deck with Σm·|a| of the whole train (bodies, bogies, wheelsets; the layout's masses), to 1e-3:
  a coach (bogies on primary links) and two two-axle cars (bodies on primary links, a coupler). The
  deck does not act back on the links (`exudyn_models.train_longitudinal`), so the thesis viaducts serve
  as a rigid deck would; the forces are those written to the deck each step.
* The chain: the car body's and bogies' longitudinal displacements of a coach against the same three
  equations assembled here by hand and integrated by `scipy.integrate.solve_ivp` (DOP853, rtol 1e-10).
  Exudyn's loads are its step values, 0 at t = 0 and −m·a from the first step on: a ramp over the first
  step, which the hand-built equations take too (against a step at t = 0 the error would be of first
  order, half a step's shift). Generalised-α is of second order: the error must fall by ≥ 3 when dt halves.
* Stiff links: with every link stiff (1e10 N/m, damped near critically) the bodies move as one, and on
  the thesis 3-bay viaduct the sway and base shears equal the reference back end's rigid `TrainInertia`
  within the 0.5 % of the braking cross-check (tests/exudyn_models/test_braking_backends.py: its
  settings). The train starts 5 m before the deck so that its start transient has died out on arrival.
* Default links: the brake application at t = 0 sets the car bodies swinging on their traction rods
  (2.32 Hz, ζ = 6.5 %: not died out on arrival), which modulates the deck force around Σm·|a|.
"""

from __future__ import annotations

import dataclasses

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exudyn_models import ExudynSystem
from exudyn_models.examples.jacobs_pair import jacobs_pair
from fe_frame import Rayleigh, Scenario, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.model_cache import structure_model
from fe_frame.vehicles.longitudinal import TrainDynamics, TrainInertia
from scenarios.braking_study.study import channels
from scenarios.files.scenario_file import scenario_from_mapping

TOLERANCE = 0.005  # the braking cross-check's, of each channel's peak
BALANCE = 1e-3
A = -1.0  # [m/s²]
#: Heavily damped links (slowest decay 8.6 /s): the start transient is 1e-10 of itself when the coach is on the deck.
DAMPED = TrainDynamics(c_primary=1e5, c_secondary=4e5)
STIFF = TrainDynamics(k_primary=1e10, c_primary=8e6, k_secondary=1e10, c_secondary=1e7, k_coupler=1e10,
                      c_coupler=1e7, height=1.5)


def _run_recording(sc: Scenario) -> tuple[ExudynSystem, object, dict[int, np.ndarray], list[np.ndarray]]:
    """Run ``sc`` on Exudyn, recording the wheels' longitudinal forces per step and every body's coordinates."""
    system = ExudynSystem(sc, n_modes=10)
    dynamics = system.loads.dynamics
    step, forces = dynamics.step, {}

    def recording(mbs: exu.MainSystem, k: int) -> np.ndarray:
        out = step(mbs, k)
        forces[k] = dynamics.forces[1]
        return out

    dynamics.step = recording
    xyz = exu.OutputVariableType.Coordinates
    sensors = [system.mbs.AddSensor(eii.SensorNode(nodeNumber=b.node, outputVariableType=xyz, storeInternal=True,
                                                   writeToFile=False)) for b in system.train.bodies]
    result = system.run()
    return system, result, forces, [np.asarray(system.mbs.GetSensorStoredData(s)) for s in sensors]


def _coach_matrices(coach: object, links: TrainDynamics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, C of the coach's car body, bogie 1, bogie 2 along x, by hand (a bogie carries 2 axles)."""
    M = np.diag([coach.mv, coach.mb, coach.mb])
    ks, cs, kp, cp = links.k_secondary, links.c_secondary, 2 * links.k_primary, 2 * links.c_primary
    K = np.array([[2 * ks, -ks, -ks], [-ks, ks + kp, 0.0], [-ks, 0.0, ks + kp]])
    C = np.array([[2 * cs, -cs, -cs], [-cs, cs + cp, 0.0], [-cs, 0.0, cs + cp]])
    return M, K, C


def _coach_chain(coach: object, links: TrainDynamics, t: np.ndarray, dt: float) -> np.ndarray:
    """ξ of car body, bogie 1, bogie 2 at t (n,), shape (3, n), the loads ramped in over the first step."""
    M, K, C = _coach_matrices(coach, links)
    Mi = np.linalg.inv(M)
    A_ = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ C]])
    g = np.concatenate([np.zeros(3), -np.diag(M) * A @ Mi])

    def rhs(time: float, y: np.ndarray) -> np.ndarray:
        return A_ @ y + g * min(time / dt, 1.0)

    # The ramp's kink at t = dt: two pieces, each smooth.
    first = solve_ivp(rhs, (0.0, dt), np.zeros(6), method="DOP853", rtol=1e-12, atol=1e-16)
    rest = solve_ivp(rhs, (dt, t[-1]), first.y[:, -1], t_eval=t[t >= dt], method="DOP853", rtol=1e-10, atol=1e-14)
    y = np.zeros((6, t.size))
    y[:, t >= dt] = rest.y
    return y[:3]


@pytest.mark.parametrize("name, count", [("lou2005_coach", 1), ("yang1999_car", 2)])
def test_braking_train_pushes_the_deck_with_its_mass_times_a(name: str, count: int) -> None:
    vehicle = vehicle_by_name(name)
    structure = "table_4_2_viaduct_1_bay" if count == 1 else "table_4_2_viaduct_3_bay"
    sc = Scenario(structure_by_name(structure), Train.of(vehicle, count), speed=20.0, acceleration=A, dt=2e-3,
                  entry=-30.0, damping=Rayleigh(0.02), longitudinal=DAMPED)
    system, result, forces, _ = _run_recording(sc)
    mass = count * sum(b.mass for b in vehicle.layout().bodies)
    L = system.model.deck.length
    on = np.all((result.wheel_x >= 0.0) & (result.wheel_x <= L), axis=0)
    steps = [k for k in np.flatnonzero(on) if k in forces]
    assert len(steps) > 100
    total = np.array([forces[k].sum() for k in steps])
    assert np.max(np.abs(total - mass * abs(A))) < BALANCE * mass * abs(A)


def test_coach_chain_against_solve_ivp() -> None:
    coach = vehicle_by_name("lou2005_coach")
    errors = []
    for dt in (2e-3, 1e-3):
        sc = Scenario(structure_by_name("table_4_2_viaduct_1_bay"), Train.of(coach, 1), speed=20.0, acceleration=A,
                      dt=dt, entry=-30.0, damping=Rayleigh(0.02), longitudinal=DAMPED)
        system, _, _, records = _run_recording(sc)
        assert [b.name for b in system.train.bodies] == ["body", "bogie1", "bogie2"]
        t = records[0][:, 0]
        xi = np.array([r[:, 1] for r in records])  # the x coordinate of each body
        expected = _coach_chain(coach, DAMPED, t, dt)
        errors.append(np.max(np.abs(xi - expected), axis=1) / np.max(np.abs(expected), axis=1))
    # Measured at 2 ms: 6.3e-5 (body), 3.8e-4 (bogies: 99 rad/s with their 12 % damping at ωdt = 0.2).
    assert np.all(errors[0] < [2e-4, 1e-3, 1e-3]), errors[0]
    assert np.all(errors[0] / errors[1] > 3.0), errors  # second order (measured 4.0, 3.7)


def _viaduct(longitudinal: object) -> Scenario:
    structure = structure_by_name("table_4_2_viaduct_3_bay")
    outputs, bases = channels(structure)
    return Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), 2), speed=30.0, acceleration=A, dt=2e-3,
                    entry=-5.0, free_vibration=0.5, damping=Rayleigh(0.02), outputs=outputs, member_forces=bases,
                    longitudinal=longitudinal)


def _sway_and_shear(result: object) -> tuple[np.ndarray, np.ndarray]:
    return result.point("joint0"), result.member_force.sum(axis=0)


def test_stiff_links_are_the_rigid_train_and_default_links_modulate_it() -> None:
    rigid = _viaduct(TrainInertia(height=1.5))
    reduced = structure_model(rigid.structure, rigid.damping).reduced(10)
    ref = run_reference(rigid, reduced=reduced)
    stiff = ExudynSystem(dataclasses.replace(rigid, longitudinal=STIFF), reduced=reduced, reseat_every_node=True).run()
    for name in ref.point_names:
        a, b = ref.point(name), stiff.point(name)
        assert np.max(np.abs(b - a)) < TOLERANCE * np.max(np.abs(a)), name
    for i, name in enumerate(ref.force_names):
        a, b = ref.member_force[i], stiff.member_force[i]
        assert np.max(np.abs(b - a)) < TOLERANCE * np.max(np.abs(a)), name
    default = ExudynSystem(dataclasses.replace(rigid, longitudinal=TrainDynamics(height=1.5)), reduced=reduced,
                           reseat_every_node=True).run()
    sway0, shear0 = _sway_and_shear(ref)
    sway, shear = _sway_and_shear(default)
    peak0 = np.max(np.abs(sway0))
    # The links show: the sway history moves by more than the cross-check's tolerance (measured 0.87 % of its peak).
    sway_change = np.max(np.abs(sway - sway0)) / peak0
    assert sway_change > TOLERANCE
    # ... but the peak sway little: the car bodies swing at f_b = 2.32 Hz, far above the first sway mode
    # (0.426 Hz), which passes at most f1²/(f_b² − f1²) = 3.5 % of a force at f_b; the swing is at most the
    # braking force itself (a step response's overshoot). Measured: −0.35 %.
    f1 = float(reduced.omega[0]) / (2 * np.pi)
    M, K, _ = _coach_matrices(vehicle_by_name("lou2005_coach"), TrainDynamics())
    fb = float(np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real))) / (2 * np.pi)
    assert fb == pytest.approx(2.32, abs=0.01)  # as TrainDynamics states
    assert abs(np.max(np.abs(sway)) / peak0 - 1.0) < f1**2 / (fb**2 - f1**2)
    # The base shears carry the higher modes too (up to 6.5 Hz here), nearer f_b: they follow the swing
    # more than the sway does (measured 5.1 % of the peak in the history, +1.3 % on the peak).
    assert np.max(np.abs(shear - shear0)) / np.max(np.abs(shear0)) > 3 * sway_change


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="TrainDynamics.k_primary"):
        TrainDynamics(k_primary=-1e7)
    with pytest.raises(ValueError, match="TrainDynamics.c_coupler"):
        TrainDynamics(c_coupler=-1.0)
    with pytest.raises(ValueError, match="TrainDynamics.k_secondary"):
        TrainDynamics(k_secondary=0.0)
    sc = _viaduct(TrainDynamics())
    with pytest.raises(UnsupportedScenarioError, match=r"TrainDynamics.*--backend exudyn"):
        run_reference(sc)
    with pytest.raises(UnsupportedScenarioError, match="train_model = 'one-matrix'"):
        ExudynSystem(dataclasses.replace(sc, train_model="one-matrix"), n_modes=4)
    forces = Train.moving_forces([1.5e5] * 4, spacing=8.0)
    with pytest.raises(ValueError, match=r"Scenario.longitudinal = TrainDynamics.*moving force"):
        dataclasses.replace(sc, train=forces)
    with pytest.raises(UnsupportedScenarioError, match=r"vehicle 1 .*plug-in"):
        ExudynSystem(dataclasses.replace(sc, train=Train.of(jacobs_pair.vehicle, 1)), n_modes=4)


def test_scenario_file_braking_dynamics() -> None:
    table = {"structure": {"name": "table_4_2_viaduct_1_bay"}, "train": {"vehicle": "lou2005_coach"},
             "run": {"speed": 30.0, "dt": 0.002},
             "braking": {"type": "dynamics", "k_primary": 3e7, "c_coupler": 0.0, "height": 1.5}}
    sc = scenario_from_mapping(table)
    assert sc.longitudinal == TrainDynamics(k_primary=3e7, c_coupler=0.0, height=1.5)
    table["braking"]["k_secondary"] = -5e6
    with pytest.raises(ValueError, match="TrainDynamics.k_secondary"):
        scenario_from_mapping(table)
    table["braking"] = {"type": "dynamics", "mu": 0.1}
    with pytest.raises(ValueError, match="mu"):
        scenario_from_mapping(table)


@pytest.mark.slow
def test_the_approximations_of_the_deck_forces() -> None:
    """The two approximations of `exudyn_models.train_longitudinal`, measured on the viaduct case.

    The step's start state carried to its end: halving dt moves the peak sway by less than 1e-3 (measured
    2.9e-4, against 1.4e-4 for the prescribed `TrainInertia` and 4.5e-4 without the Taylor term). The
    train's mass left out of the deck's sway: added rigidly to the deck of the rigid-train model, it moves
    the peak sway by less than 3 % (measured +1.7 %).
    """
    sc = _viaduct(TrainDynamics(height=1.5))
    reduced = structure_model(sc.structure, sc.damping).reduced(10)
    changes = {}
    for predictor in (True, False):
        peaks = []
        for dt in (2e-3, 1e-3):
            system = ExudynSystem(dataclasses.replace(sc, dt=dt), reduced=reduced, reseat_every_node=True)
            system.loads.dynamics.predictor = predictor
            peaks.append(np.max(np.abs(system.run().point("joint0"))))
        changes[predictor] = abs(peaks[0] / peaks[1] - 1.0)
    assert changes[True] < 1e-3
    assert changes[True] < changes[False]
    rigid = dataclasses.replace(sc, longitudinal=TrainInertia(height=1.5), dt=1e-3)
    beam = rigid.structure.beam_section
    mass = 2 * sum(b.mass for b in vehicle_by_name("lou2005_coach").layout().bodies)
    heavy = dataclasses.replace(rigid, structure=dataclasses.replace(rigid.structure, beam_section=dataclasses.replace(
        beam, mass_per_length=beam.mass_per_length + mass / sum(rigid.structure.bay_lengths))))
    peaks = [np.max(np.abs(run_reference(s, reduced=structure_model(s.structure, s.damping).reduced(10)).point(
        "joint0"))) for s in (rigid, heavy)]
    assert abs(peaks[1] / peaks[0] - 1.0) < 0.03
