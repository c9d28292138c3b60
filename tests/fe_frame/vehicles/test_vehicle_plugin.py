"""The fe_frame side of vehicles users bring: the plug-in's description, its name in train files, the refusals.

No Exudyn here: fe_frame keeps a plug-in's geometry and static loads (`PluginVehicle`) and never
builds it; the reference back end and the modal fast path refuse it, naming it and the back end
that runs it. Also the layouts' own checks (a negative mass or stiffness, a spring to no body).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fe_frame import OutputPoint, Scenario, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.solver.moving_load_run import is_moving_force_train, run_moving_load
from fe_frame.vehicles.models import Body, SpringDamper, VehicleLayout
from fe_frame.vehicles.plugin import PluginVehicle, plugin_vehicle, vehicle_plugin
from fe_frame.vehicles.train import static_axle_loads, train_matrices
from fe_frame.vehicles.train_file import retrain, train_from_mapping

ENTRY = f"{__name__}:three_axle_wagon"


@vehicle_plugin(length=12.0, wheel_s=(2.0, 6.0, 10.0), static_loads=(8e4, 9e4, 8e4), label="wagon")
def three_axle_wagon(mbs, site):  # noqa: ANN001, ANN201
    """Never built here: fe_frame only reads its description."""
    raise AssertionError("fe_frame must not build a plug-in")


def not_a_plugin(mbs, site):  # noqa: ANN001, ANN201
    raise AssertionError


def test_the_decorator_describes_the_builder_and_the_train_carries_its_wheels() -> None:
    wagon = three_axle_wagon.vehicle
    assert wagon == PluginVehicle(ENTRY, 12.0, (2.0, 6.0, 10.0), (8e4, 9e4, 8e4), "wagon")
    train = Train.of(wagon, 2)
    tm = train_matrices(train)
    assert tm.plugins == ("wagon", "wagon") and tm.n_z == 0
    np.testing.assert_array_equal(tm.wheel_s, [2.0, 6.0, 10.0, 14.0, 18.0, 22.0])
    np.testing.assert_array_equal(static_axle_loads(train)[1], [8e4, 9e4, 8e4] * 2)
    assert tm.wheel_names[:2] == ("car1.wheel1", "car1.wheel2")
    assert not is_moving_force_train(train)  # no mass in the matrices, but a vehicle: not the fast path's
    assert retrain(train, cars=3).length == 36.0


def test_a_train_file_names_a_plugin_by_its_builder_with_parameters() -> None:
    t = train_from_mapping({"vehicle": ENTRY, "count": 2})
    assert t.vehicles == (three_axle_wagon.vehicle,) * 2
    t = train_from_mapping({"vehicle": {"plugin": ENTRY, "stiffness": 2e6, "soft": True}})
    assert t.vehicles[0].parameters == (("soft", True), ("stiffness", 2e6))
    mixed = train_from_mapping({"vehicles": ["yang1999_car", ENTRY]})
    assert mixed.offsets == (0.0, 25.0) and mixed.length == 37.0


@pytest.mark.parametrize(("vehicle", "match"), [
    ("no_such_module_xyz:build", r"train.vehicle = 'no_such_module_xyz:build': the plug-in cannot be imported"),
    (f"{__name__}:not_a_plugin", r"is not a vehicle plug-in: decorate its builder with .*vehicle_plugin"),
    ({"plugin": ENTRY, "type": "BogieCoach"}, r"train.vehicle give either type .* or plugin"),
    ({"plugin": ENTRY, "stiffness": [1, 2]}, r"parameters\['stiffness'\] must be a number, a string or a boolean"),
    ({"plugin": ENTRY, "k": float("nan")}, r"parameters\['k'\] must be a finite number, got nan"),
])
def test_a_bad_plugin_name_is_refused_naming_the_field(vehicle: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        train_from_mapping({"vehicle": vehicle})


@pytest.mark.parametrize(("fields", "match"), [
    ({"builder": "no colon"}, r"PluginVehicle.builder must read 'package.module:function', got 'no colon'"),
    ({"length": -1.0}, r"length must lie in \(0, 1000\] \[m\], got -1.0"),
    ({"wheel_s": (2.0, 13.0)}, r"wheel_s\[1\] must lie in \[0, 12\] \[m\], got 13.0"),
    ({"wheel_s": ()}, r"wheel_s = \(\) — a vehicle needs at least one wheel"),
    ({"static_loads": (8e4, -1.0, 8e4)}, r"static_loads\[1\] must lie in \(0, 1e\+07\] \[N\], got -1.0"),
    ({"static_loads": (8e4,)}, r"3 wheel positions \(wheel_s\) but 1 static_loads"),
])
def test_a_bad_description_is_refused(fields: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(three_axle_wagon.vehicle, **fields)


def test_the_reference_and_the_fast_path_refuse_a_plugin_naming_it() -> None:
    beam = structure_by_name("lou_beam")
    sc = Scenario(beam, Train.of(plugin_vehicle(ENTRY), 1), speed=30.0, dt=2e-3, t_end=0.1,
                  outputs=(OutputPoint("mid", deck_x=16.0),), name="wagon run")
    with pytest.raises(UnsupportedScenarioError,
                       match=r"Scenario 'wagon run': vehicle 'wagon' is built by an Exudyn plug-in .* "
                             r"\(vsi run --backend exudyn\)"):
        run_reference(sc)
    with pytest.raises(UnsupportedScenarioError, match=r"got vehicles PluginVehicle; use --backend exudyn$"):
        run_moving_load(sc)


@pytest.mark.parametrize(("make", "match"), [
    (lambda: Body("bogie", -3.0e3, 4.0, inertia=1e3), r"Body 'bogie'.mass must lie in \(0, 1e\+06\] \[kg\], got -3000"),
    (lambda: Body("wheel", -1.0, 4.0, is_wheel=True), r"Body 'wheel'.mass must lie in \[0, 1e\+06\] \[kg\], got -1.0"),
    (lambda: Body("body", 1e4, 4.0, inertia=0.0), r"Body 'body'.inertia must lie in \(0, 1e\+09\]"),
    (lambda: SpringDamper("primary1", -1e6, 0.0, 2.0, "bogie", "wheel"),
     r"SpringDamper 'primary1'.k must lie in \[0, 1e\+11\] \[N/m\], got -1000000.0"),
    (lambda: SpringDamper("primary1", 1e6, -5.0, 2.0, "bogie", "wheel"), r"SpringDamper 'primary1'.c must lie in"),
    (lambda: VehicleLayout(10.0, (Body("body", 1e4, 5.0),), (SpringDamper("s", 1e6, 0.0, 5.0, "body", "wheel"),)),
     r"SpringDamper 's'.lower = 'wheel' is not a body of the layout \(body\)"),
])
def test_a_layout_with_a_negative_mass_or_stiffness_is_refused(make, match: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=match):
        make()


def test_the_built_in_layouts_pass_their_checks() -> None:
    for name in ("lou2005_coach", "yang1999_car", "neves_sprung_mass", "section_5_1_oscillator", "neves_force"):
        assert vehicle_by_name(name).layout().length >= 0.0
