"""Vehicles users bring: the two shipped plug-ins against independent models, and the plug-in's bad input.

* The bump-stop coach (`exudyn_models.examples.bump_stop_coach`) riding a wavy approach track
  (12 mm at the body's bounce frequency) against its equations integrated by
  `scipy.integrate.solve_ivp` (DOP853, rtol 1e-10) over the same prescribed wheel motion
  r(x_i(t)): once with stops of 5 mm clearance, which the secondary suspension compresses by
  up to 7.4 mm (the stops change the body's bounce by 76 % of its peak), once with 30 mm,
  which it never reaches (13 mm). The independent model uses the linearised levers a·θ,
  Exudyn's rigid bodies the exact ones (θ ≤ 2.6e-3 rad here: differences of order θ²); and
  generalised-α at h = 1 ms has its O(h²) error on the 5 Hz bogie modes. Measured ≤ 3.7e-5 of
  each channel's peak in both cases, so `ODE_TOLERANCE` = 5e-4.
* The Jacobs pair (`exudyn_models.examples.jacobs_pair`): Exudyn's static wheel loads on a level
  track against the hand calculation of the lever rule (written out here, from the numbers).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exudyn_models import run_exudyn
from exudyn_models.examples.bump_stop_coach import COACH, bump_stop_coach
from exudyn_models.examples.jacobs_pair import PAIR, jacobs_pair
from exudyn_models.multibody_train import level_state
from exudyn_models.vehicle_items import VehicleSite, add_rigid_body, add_wheel
from exudyn_models.vehicle_plugin import VehicleParts
from fe_frame import OutputPoint, Scenario, SimulationError, Sinusoid, Train, structure_by_name
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.plugin import VEHICLE_PLUGINS, PluginVehicle, vehicle_plugin
from scenarios.backends import simulate
from scenarios.data import EXAMPLES_DIR
from scenarios.files.scenario_file import load_scenario

#: Exudyn against solve_ivp on the bump-stop coach, of each channel's peak (module notes).
ODE_TOLERANCE = 5e-4
BEAM = structure_by_name("lou_beam")
SPEED = 30.0


def _approach(vehicle: PluginVehicle, amplitude: float, t_end: float = 4.0) -> Scenario:
    """The vehicle on the approach track 2 km before the deck, over r(x) = amplitude·sin(2πx/33 m) (0.9 Hz at 30 m/s:
    the body's bounce)."""
    return Scenario(BEAM, Train.of(vehicle, 1), speed=SPEED, dt=1e-3, entry=-2000.0, t_end=t_end,
                    irregularity=Sinusoid(amplitude, 33.0), outputs=(OutputPoint("mid", deck_x=16.0),), n_modes=2,
                    name="bump stops")


def coach_by_solve_ivp(scenario: Scenario, clearance: float, stop_stiffness: float, t: np.ndarray) -> dict:
    """The coach's equations about its static equilibrium, wheels prescribed, by solve_ivp: {DOF name: history}."""
    c = COACH
    s_c, s_b = c.Ld + c.d2, np.array([c.Ld, c.Ld + c.d2 + c.d1])
    s_w = np.array([s_b[0] - c.Lb, s_b[0] + c.Lb, s_b[1] - c.Lb, s_b[1] + c.Lb])
    a = s_c - s_b  # body levers at the bogies
    e = np.array([s_b[0], s_b[0], s_b[1], s_b[1]]) - s_w  # bogie levers at the wheels
    owner = np.array([0, 0, 1, 1])
    irr, motion = scenario.irregularity, scenario.motion

    def wheels(tt: float) -> tuple[np.ndarray, np.ndarray]:
        x = motion.position(tt) - s_w  # the train's prescribed motion (its front end), as both back ends move it
        return irr(x, 0), SPEED * irr(x, 1)

    def rhs(tt: float, u: np.ndarray) -> np.ndarray:
        q, v = u[:6], u[6:]  # (y_b, θ_b, y_1, θ_1, y_2, θ_2)
        w, wd = wheels(tt)
        delta = q[[2, 4]] - (q[0] + a * q[1])  # secondary compressions from static
        delta_d = v[[2, 4]] - (v[0] + a * v[1])
        gap = np.maximum(delta - clearance, 0.0)
        F = c.ks * delta + c.cs * delta_d + stop_stiffness * gap**2  # up on the body, down on the bogie
        p = w - (q[2 + 2 * owner] + e * q[3 + 2 * owner])  # primary compressions
        P = c.kp * p + c.cp * (wd - (v[2 + 2 * owner] + e * v[3 + 2 * owner]))
        f = np.array([F.sum(), (a * F).sum(), -F[0] + P[:2].sum(), (e * P)[:2].sum(), -F[1] + P[2:].sum(),
                      (e * P)[2:].sum()])
        return np.concatenate([v, f / np.array([c.mv, c.Jv, c.mb, c.Jb, c.mb, c.Jb])])

    sol = solve_ivp(rhs, (0.0, float(t[-1])), np.zeros(12), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-13)
    assert sol.success
    names = ("body.y", "body.theta", "bogie1.y", "bogie1.theta", "bogie2.y", "bogie2.theta")
    out = {f"car1.{n}": sol.y[i] for i, n in enumerate(names)}
    q = sol.y[:6]
    out["stop compression"] = np.max(q[[2, 4]] - (q[0] + a[:, None] * q[1]), axis=0)  # beyond static
    return out


@pytest.mark.parametrize(("amplitude", "clearance", "engaged"), [(0.012, 0.005, True), (0.012, 0.03, False)])
def test_bump_stop_coach_follows_its_equations(amplitude: float, clearance: float, engaged: bool) -> None:
    stiffness = 2.0e9
    vehicle = bump_stop_coach.vehicle.with_parameters(clearance=clearance, stop_stiffness=stiffness)
    sc = _approach(vehicle, amplitude)
    r = run_exudyn(sc)
    ref = coach_by_solve_ivp(sc, clearance, stiffness, r.t)
    assert (np.max(ref["stop compression"]) > clearance) == engaged
    for i, name in enumerate(r.vehicle_dof_names):
        err = np.max(np.abs(r.vehicle_displacement[i] - ref[name])) / np.max(np.abs(ref[name]))
        assert err <= ODE_TOLERANCE, f"{name}: {err:.3%} of its peak"
    linear = coach_by_solve_ivp(sc, clearance, 0.0, r.t)["car1.body.y"]
    change = np.max(np.abs(linear - ref["car1.body.y"])) / np.max(np.abs(ref["car1.body.y"]))
    assert (change > 20 * ODE_TOLERANCE) if engaged else (change == 0.0)


def test_jacobs_pair_static_loads_by_hand() -> None:
    """Car a (30 t, centre midway) on the leading and shared bogies; car b (26 t, centre 0.45 of its span behind the
    joint) on the joint and the trailing bogie; bogies 2.8 t, wheelsets 1.9 t."""
    g = GRAVITY
    joint = 26.0e3 * g * 0.55  # car b's weight share at its front support, the joint
    springs = np.array([30.0e3 * g / 2, 30.0e3 * g / 2 + joint, 26.0e3 * g * 0.45])
    by_hand = np.repeat(springs / 2 + (2.8e3 / 2 + 1.9e3) * g, 2)
    level = level_state(Train.of(jacobs_pair.vehicle, 2))
    # The secondary springs of unequal load pitch the bodies (9e-3 rad): a nonlinear static problem, solved by
    # Exudyn's Newton to a residual of 1e-8 of its start; measured 5e-10 off the hand calculation.
    np.testing.assert_allclose(level.static_loads, np.tile(by_hand, 2), rtol=1e-8)
    assert np.sum(level.static_loads) == pytest.approx(2 * (56.0e3 + 3 * 2.8e3 + 6 * 1.9e3) * g, rel=1e-8)
    assert PAIR.static_wheel_loads() == pytest.approx(tuple(by_hand), rel=1e-15)


def test_the_example_scenarios_run_on_exudyn_and_the_reference_refuses_them() -> None:
    for name, n_dofs in (("bump_stop_coach.toml", 6), ("jacobs_pair.toml", 10)):
        sc = load_scenario(EXAMPLES_DIR / name)
        short = dataclasses.replace(sc, t_end=0.3, free_vibration=0.0)
        r = simulate(short, "exudyn")
        assert len(r.vehicle_dof_names) == n_dofs * len(sc.train.vehicles)
        assert np.all(np.isfinite(r.contact_force)) and np.max(np.abs(r.displacement)) > 0.0
        with pytest.raises(UnsupportedScenarioError, match=f"vehicle '{sc.train.vehicles[0].label}'.*--backend exudyn"):
            simulate(short, "reference")
        with pytest.raises(UnsupportedScenarioError, match="--backend exudyn"):
            simulate(short, "modal")


# --- bad input ------------------------------------------------------------------------------------------


def _wheel_s() -> tuple[float, ...]:
    return (2.0, 8.0)


def no_wheels(mbs, site: VehicleSite) -> VehicleParts:  # noqa: ANN001
    add_rigid_body(mbs, site, "body", mass=1e4, inertia=1e5, s=5.0)
    return VehicleParts(wheel_markers=(), wheel_s=(), static_loads=())


def marker_on_a_body_coordinate(mbs, site: VehicleSite) -> VehicleParts:  # noqa: ANN001
    body = add_rigid_body(mbs, site, "body", mass=1e4, inertia=1e5, s=5.0)
    return VehicleParts(wheel_markers=(body.y_marker, body.x_marker), wheel_s=_wheel_s(), static_loads=(5e4, 5e4))


def broken_item(mbs, site: VehicleSite) -> VehicleParts:  # noqa: ANN001
    import exudyn.itemInterface as eii

    wheel = add_wheel(mbs, site, "wheel1", mass=1e3, s=2.0)
    mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(markerNumbers=[wheel.position, 10**6]))
    return VehicleParts(wheel_markers=(wheel.marker,), wheel_s=(2.0,), static_loads=(9810.0,))


def negative_mass(mbs, site: VehicleSite) -> VehicleParts:  # noqa: ANN001
    add_rigid_body(mbs, site, "body", mass=-1e4, inertia=1e5, s=5.0)
    raise AssertionError("not reached")


@pytest.mark.parametrize(("build", "error", "match"), [
    (no_wheels, ValueError, r"VehicleParts.wheel_markers = \(\) — a vehicle needs at least one wheel marker"),
    (marker_on_a_body_coordinate, ValueError, r"wheel_markers\[0\] = \d+ \(NodeCoordinate marker\) is not on a wheel"),
    (broken_item, SimulationError, r"vehicles 'broken': their Exudyn assembly failed: .*invalid \(global\) marker"),
    (negative_mass, ValueError, r"car1.body.mass must lie in \(0, 1e\+06\] \[kg\], got -10000.0"),
])
def test_a_bad_plugin_is_refused_naming_the_field(build, error: type, match: str) -> None:  # noqa: ANN001
    loads = (9810.0,) if build is broken_item else (5e4, 5e4)
    s = (2.0,) if build is broken_item else _wheel_s()
    vehicle = PluginVehicle(f"{__name__}:{build.__name__}", 10.0, s, loads, label="broken")
    with pytest.raises(error, match=match):
        level_state(Train.of(vehicle, 1))


def test_stated_loads_that_are_not_exudyns_are_refused() -> None:
    wrong = dataclasses.replace(bump_stop_coach.vehicle, static_loads=(1.3e5,) * 4)
    with pytest.raises(ValueError, match=r"bump_stop_coach.*builder returned static_loads = .* description"):
        level_state(Train.of(wrong, 1))


def test_a_negative_clearance_is_refused() -> None:
    vehicle = bump_stop_coach.vehicle.with_parameters(clearance=-0.002)
    with pytest.raises(ValueError, match=r"bump_stop_coach.clearance must be a finite number >= 0 \[m\], got -0.002"):
        level_state(Train.of(vehicle, 1))


def test_an_unknown_builder_parameter_is_refused() -> None:
    vehicle = bump_stop_coach.vehicle.with_parameters(clearence=0.01)
    with pytest.raises(ValueError, match=r"'bump_stop_coach': its builder does not take the parameters .*clearence"):
        level_state(Train.of(vehicle, 1))


@vehicle_plugin(length=6.0, wheel_s=(3.0,), static_loads=(9.81e3 + 9.81e2,), label="unicycle")
def unicycle(mbs, site: VehicleSite) -> VehicleParts:  # noqa: ANN001
    """A body of 1 t on one 100 kg wheel: the smallest vehicle (a point mass held by its spring)."""
    from exudyn_models.vehicle_items import add_point_body, add_suspension

    body = add_point_body(mbs, site, "body", mass=1e3, s=3.0)
    wheel = add_wheel(mbs, site, "wheel1", mass=100.0, s=3.0)
    add_suspension(mbs, site, "spring", body, wheel, k=1e5, c=1e3, s=3.0)
    return VehicleParts(wheel_markers=(wheel.marker,), wheel_s=(3.0,), static_loads=(9.81e3 + 9.81e2,),
                        outputs=(), bodies=(body,))


def test_a_registered_name_reaches_the_builder() -> None:
    """A plug-in under a short name, from a train description, at rest on the approach track."""
    from fe_frame.vehicles.train_file import train_from_mapping

    VEHICLE_PLUGINS.register("unicycle", unicycle.vehicle.builder, replace=True)
    try:
        train = train_from_mapping({"vehicle": "unicycle", "count": 2})
    finally:
        VEHICLE_PLUGINS.unregister("unicycle")
    assert train.vehicles[0] == unicycle.vehicle
    sc = dataclasses.replace(_approach(unicycle.vehicle, 0.0, t_end=0.2), train=train, irregularity=None)
    r = run_exudyn(sc)
    np.testing.assert_allclose(r.contact_force, 9.81e3 + 9.81e2, rtol=1e-12)
    assert r.vehicle_dof_names == ()


def test_the_readme_plugin_example_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """The README's plug-in block, as a module of its own, named from a train description with a parameter."""
    import sys
    import types
    from pathlib import Path

    from fe_frame.vehicles.train_file import train_from_mapping

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    start = text.index("@vehicle_plugin(length=8.0")
    block = text[text.rindex("```python", 0, start) + len("```python"): text.index("```", start)]
    module = types.ModuleType("readme_plugin")
    monkeypatch.setitem(sys.modules, "readme_plugin", module)
    exec(compile(block, "README.md", "exec"), module.__dict__)  # noqa: S102 - the README's own example
    train = train_from_mapping({"vehicle": {"plugin": "readme_plugin:sprung_wagon", "k": 3e6}, "count": 3})
    sc = dataclasses.replace(_approach(train.vehicles[0], 0.0, t_end=0.2), train=train, irregularity=None,
                             entry=0.0, n_modes=3)
    r = run_exudyn(sc)
    assert r.vehicle_dof_names == ("car1.body.y", "car2.body.y", "car3.body.y")
    np.testing.assert_allclose(r.contact_force[:, 0], 5500.0 * 9.81, rtol=1e-6)
