"""Sweep files: axes, constants, case identity, and how parameters change a scenario."""

from __future__ import annotations

import pytest

from fe_frame import MovingForce, SprungMass, Train, crack_at_point, train_by_names, vehicle_by_name
from fe_frame.vehicles.train import train_matrices
from scenarios import SWEEPS_DIR, parse_scenario, parse_sweep
from scenarios.files.sweep_params import retrain

BASE = """
name = "s"
[structure]
name = "section_5_1_cracked_frame_1_bay"
[train]
vehicle = "section_5_1_oscillator"
count = 3
[run]
speed = 20.0
dt = 0.01
free_vibration = 0.5
[damping]
type = "rayleigh"
zeta = 0.02
[[outputs]]
name = "p11"
point = 11
"""


def sweep(extra: str, base: str = BASE):  # noqa: ANN201
    return parse_sweep(base + "\n[sweep]\n" + extra)


def test_ranges_are_inclusive_and_clean() -> None:
    s = sweep("speed = {start = 0.1, stop = 0.7, step = 0.1}\ncrack_point = {start = 1, stop = 21, step = 5}")
    assert s.axes[0].values == (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)  # no 0.30000000000000004
    assert s.axes[1].values == (1, 6, 11, 16, 21)
    assert s.shape == (7, 5) and s.n_cases == 35
    s = sweep("speed = {start = 10.0, stop = 20.0, num = 3}")
    assert s.axes[0].values == (10.0, 15.0, 20.0)


def test_cases_are_the_product_last_axis_fastest() -> None:
    s = sweep("speed = [10.0, 20.0]\ncrack_depth = [0.0, 0.2, 0.4]")
    cases = list(s.cases())
    assert [c.params for c in cases[:3]] == [{"speed": 10.0, "crack_depth": d} for d in (0.0, 0.2, 0.4)]
    assert len({c.case_id for c in cases}) == 6


def test_case_ids_survive_a_changed_range_but_not_a_changed_scenario() -> None:
    a = {c.params["speed"]: c.case_id for c in sweep("speed = [10.0, 20.0]").cases()}
    b = {c.params["speed"]: c.case_id for c in sweep("speed = [10.0, 20.0, 30.0]").cases()}
    assert a[10.0] == b[10.0] and a[20.0] == b[20.0]
    c = {c.params["speed"]: c.case_id for c in sweep("speed = [10.0, 20.0]", BASE.replace("0.01", "0.005")).cases()}
    assert c[10.0] != a[10.0]
    d = {c.params["speed"]: c.case_id for c in sweep("speed = [10.0, 20.0]\n[sweep.options]\nstatic = 'lumped'")
         .cases()}
    assert d[10.0] != a[10.0]  # post-processing options are part of a case's identity


@pytest.mark.parametrize(("extra", "message"), [
    ("sped = [1.0]", "unknown sweep parameter 'sped'"),
    ("speed = []", r"sweep.speed must hold at least one value"),
    ("speed = {start = 1.0, stop = 5.0}", r"sweep.speed must be a list or a range"),
    ("speed = {start = 5.0, stop = 1.0, step = 1.0}", "stop = 1.0 is below start = 5.0"),
    ("cars = [1, 2.5]", r"sweep.cars\[1\] must be a whole number"),
    ("backend = 'ansys'", "sweep.backend must be one of reference, exudyn, modal, got 'ansys'"),
    ("speed = [1.0, 1.0]", "repeats values"),
    ("crack_point = [1, 99]", "point number must be an integer in"),
    ("bays = [0, 1]", "bays must be >= 1"),
    ("speed = [10.0]\n[sweep.options]\ndmf_points = ['nowhere']", "dmf_points names 'nowhere'"),
])
def test_bad_sweeps_name_the_field_and_value(extra: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        sweep(extra)


def test_crack_parameters_move_the_structures_last_crack() -> None:
    s = sweep("crack_point = [4, 11]\ncrack_depth = 0.3")
    frame = s.scenario.structure
    assert len(frame.cracks) == 1
    moved = s.case_scenario({"crack_point": 4}).structure
    assert moved.cracks == (crack_at_point(frame, 4, 0.3),)
    # By deck position: x = 17.5 m is the centre of the top beam, the thesis's point 11.
    s = sweep("crack_deck_x = [17.5]")
    assert s.case_scenario({"crack_deck_x": 17.5}).structure.cracks == (crack_at_point(frame, 11, 0.4),)
    s = sweep("crack_member = [1]\ncrack_position = [5.0, 30.0]")
    c = s.case_scenario({"crack_member": 1, "crack_position": 30.0}).structure.cracks[-1]
    assert (c.member, c.position, c.depth_ratio) == (1, 30.0, 0.4)


def test_a_structure_without_cracks_needs_a_depth() -> None:
    intact = BASE.replace("section_5_1_cracked_frame_1_bay", "section_5_1_frame_1_bay")
    with pytest.raises(ValueError, match="crack_depth"):
        sweep("crack_point = [4, 11]", intact)
    s = sweep("crack_point = [4, 11]\ncrack_depth = 0.4", intact)
    assert s.case_scenario({"crack_point": 11}).structure == \
        parse_scenario(BASE).structure  # the library's cracked frame is crack 0.4 at point 11


def test_geometry_parameters_resize_the_frame() -> None:
    s = sweep("bays = [1, 3]\nstoreys = [1, 2]")
    f = s.case_scenario({"bays": 3, "storeys": 2}).structure
    assert f.bay_lengths == (35.0,) * 3 and f.storey_heights == (35.0,) * 2


def test_train_parameters() -> None:
    s = sweep("cars = [1, 5]\nspacing = [26.0, 30.0]")
    t = s.case_scenario({"cars": 5, "spacing": 30.0}).train
    assert len(t.vehicles) == 5 and t.offsets == tuple(30.0 * i for i in range(5))
    assert all(isinstance(v, SprungMass) and v.length == 30.0 for v in t.vehicles)
    forces = retrain(train_by_names(["neves_force"], count=10), spacing=0.0)
    # Coincident forces are one force carrying their sum (the thesis's Lf = 0: "10 × F").
    assert len(forces.vehicles) == 1 and forces.vehicles[0].load == pytest.approx(10 * 60822.0)
    with pytest.raises(ValueError, match="spacing = 0 is possible for moving forces only"):
        retrain(train_by_names(["neves_sprung_mass"], count=2), spacing=0.0)
    coach = train_by_names(["lou2005_coach"], count=2)
    with pytest.raises(ValueError, match="shorter than a BogieCoach"):
        retrain(coach, spacing=20.0)
    # More cars of a moving-force series keep its spacing.
    mf = retrain(Train.moving_forces([50.0, 50.0], spacing=1.5), cars=4)
    assert mf.offsets == (0.0, 1.5, 3.0, 4.5) and all(isinstance(v, MovingForce) for v in mf.vehicles)


def test_run_parameters_and_zeta() -> None:
    s = sweep("speed = [30.0]\ndt = [0.005]\nzeta = [0.05]\nfree_vibration = [1.0]")
    sc = s.case_scenario({"speed": 30.0, "dt": 0.005, "zeta": 0.05, "free_vibration": 1.0})
    assert (sc.speed, sc.dt, sc.damping.zeta, sc.free_vibration) == (30.0, 0.005, 0.05, 1.0)
    with pytest.raises(ValueError, match="zeta = 0.05 needs a \\[damping\\] table"):
        sweep("zeta = [0.05]", BASE.replace('[damping]\ntype = "rayleigh"\nzeta = 0.02\n', ""))


def test_constants_apply_to_every_case_and_clash_with_axes() -> None:
    s = sweep("speed = [10.0, 20.0]\nbackend = 'reference'")
    assert s.constants == {"backend": "reference"} and s.axis_names == ("speed",)
    with pytest.raises(ValueError, match="speed is an axis"):
        s.with_constant("speed", 5.0)
    assert s.with_constant("backend", "exudyn").backend_of({}) == "exudyn"


def test_mixed_trains_by_name_in_scenario_files() -> None:
    text = BASE.replace('vehicle = "section_5_1_oscillator"\ncount = 3',
                        'vehicles = ["lou2005_coach", "yang1999_car"]\ncount = 2')
    t = parse_scenario(text).train
    coach, car = vehicle_by_name("lou2005_coach"), vehicle_by_name("yang1999_car")
    assert t.vehicles == (coach, car, coach, car)
    L1, L2 = coach.layout().length, car.layout().length
    assert t.offsets == pytest.approx((0.0, L1, L1 + L2, 2 * L1 + L2))
    assert train_matrices(t).n_w == 2 * (4 + 2)
    with pytest.raises(ValueError, match="vehicle name 'tgv' is unknown"):
        parse_scenario(BASE.replace('vehicle = "section_5_1_oscillator"', 'vehicles = ["tgv"]'))
    with pytest.raises(ValueError, match="not both"):
        parse_scenario(BASE.replace('count = 3', 'vehicles = ["lou2005_coach"]'))


def test_the_example_sweeps_of_the_thesis_parse() -> None:

    from scenarios.files.sweep_file import load_sweep
    from scenarios.sweep.engine import uses_superposition

    files = sorted(SWEEPS_DIR.glob("*.toml"))
    assert len(files) >= 3
    for f in files:
        s = load_sweep(f)
        assert s.n_cases > 100 and "speed" in s.axis_names, f.name
    forces = load_sweep(files[0])
    assert forces.shape == (100, 101) and uses_superposition(forces)
