"""One train language (`fe_frame.vehicles.train_file`) for scenario files, train files, sweeps and the reduction
study, with the one range table: what a train file let through before is refused, naming the field and value."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pytest

from fe_frame.vehicles.train import MAX_WHEELS, Train, train_matrices
from fe_frame.vehicles.train_file import load_train, retrain, train_from_mapping
from scenarios.cli.main import main
from scenarios.files.scenario_file import parse_scenario
from scenarios.reduction_study.cases import CASES, build_train

COACH = ('type = "BogieCoach"\nmv = 32000.0\nJv = 1.97e6\nmb = 2615.0\nJb = 1476.0\nmw = 1813.0\nkp = 2.4e6\n'
         'cp = 8e3\nks = 8.6e5\ncs = 4e4\nd1 = 9.5\nd2 = 9.5\nLb = 1.28\nLd = 3.0\n')
SCENARIO = """name = "t"
[structure]
name = "lou_beam"
[train]
{train}
[run]
speed = 30.0
dt = 0.005
"""


@pytest.mark.parametrize(("body", "field", "shown"), [
    (COACH.replace("mv = 32000.0", "mv = true"), "vehicles[0].mv", "true (a boolean)"),
    (COACH.replace("mv = 32000.0", 'mv = "2000"'), "vehicles[0].mv", "'2000' (str)"),
    (COACH.replace("mv = 32000.0", "mv = 1e12"), "vehicles[0].mv", "1000000000000.0"),
    (COACH.replace("d1 = 9.5", "d1 = true"), "vehicles[0].d1", "true (a boolean)"),
    (COACH.replace("count", "x") + "count = 0\n", "vehicles[0].count", "0"),
])
def test_a_train_file_applies_the_range_table(tmp_path: Path, body: str, field: str, shown: str) -> None:
    """Before: ``mv = true`` ran as 1 kg, 1e12 kg ran, ``mv = "2000"`` gave a traceback."""
    p = tmp_path / "coaches.toml"
    p.write_text("[[vehicles]]\n" + body, encoding="utf-8")
    with pytest.raises(ValueError, match=rf"{p}: {re.escape(field)} must .*got {re.escape(shown)}"):
        load_train(p)


@pytest.mark.parametrize(("loads", "shown"), [("[1e30]", "1e+30"), ('["170e3"]', "'170e3' (str)"),
                                               ("[true]", "true (a boolean)"), ("[nan]", "nan")])
def test_train_file_loads_are_numbers_in_range(tmp_path: Path, loads: str, shown: str) -> None:
    """Before: P = 1e30 N reported a deck acceleration of 1.1e26 m/s²."""
    p = tmp_path / "axles.toml"
    p.write_text(f"loads = {loads}\n", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"{p}: loads\[0\] must .*got {re.escape(shown)}"):
        load_train(p)


def test_a_csv_load_beyond_the_range_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "axles.csv"
    p.write_text("s,P_kN\n0.0,1e30\n", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"{p}: row 2, column 'P_kN' × 1000 must lie in \(0, 1e\+07\] \[N\]"):
        load_train(p)


def test_vsi_check_train_with_a_bad_field_is_one_line(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    p = tmp_path / "coaches.toml"
    p.write_text("[[vehicles]]\n" + COACH.replace("mv = 32000.0", "mv = true"), encoding="utf-8")
    assert main(["check", "--train", str(p), "--trains", "hslm", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err and str(p) in err and "vehicles[0].mv" in err


def test_an_inline_vehicle_field_outside_the_old_table_refuses_a_boolean() -> None:
    """``d1 = true`` in a scenario's inline car ran as 1 m."""
    car = "vehicle = { type = \"TwoAxleCar\", mv = 1e4, Jv = 1e5, mw = 500.0, k = 1e6, c = 1e4, d1 = true, " \
          "d2 = 4.0, Ld = 1.0 }"
    with pytest.raises(ValueError, match=r"s.toml: train.vehicle.d1 must be a number \[m\], got true"):
        parse_scenario(SCENARIO.format(train=car), source="s.toml")
    with pytest.raises(ValueError, match=r"s.toml: train.vehicle.d1 must be a number \[m\], got \[1.0\]"):
        parse_scenario(SCENARIO.format(train=car.replace("d1 = true", "d1 = [1.0]")), source="s.toml")


def test_one_description_one_train_in_a_scenario_and_a_train_file(tmp_path: Path) -> None:
    """The same table gives the same train as a scenario's [train] and as a train file; the train file's
    ``[[vehicles]]`` tables are the scenario's ``vehicles`` items."""
    table = "[[train.vehicles]]\n" + COACH + "count = 2\n"
    from_scenario = parse_scenario(SCENARIO.format(train="").replace("[train]\n", table)).train
    p = tmp_path / "t.toml"
    p.write_text("[[vehicles]]\n" + COACH + "count = 2\n", encoding="utf-8")
    name, from_file = load_train(p)
    assert name == "t" and from_file == from_scenario and len(from_file.vehicles) == 2
    forces = {"loads": [1.7e5, 1.7e5, 1.7e5], "spacing": 12.5}
    assert train_from_mapping(forces, where="train") == train_from_mapping(forces, where="") == \
        Train.moving_forces([1.7e5] * 3, spacing=12.5)


def test_retrain_checks_cars_and_spacing_with_the_same_table() -> None:
    """Before: 100 000 cars built the list before any check; a negative spacing had its own message."""
    base = Train.moving_forces([50.0, 50.0], spacing=1.0)
    with pytest.raises(ValueError, match=rf"200000 wheels/axles \(cars = 200000\), more than the {MAX_WHEELS}"):
        retrain(base, cars=200000)
    with pytest.raises(ValueError, match=r"spacing must lie in \[0, 1000\] \[m\], got -1.0"):
        retrain(base, spacing=-1.0)
    with pytest.raises(ValueError, match=r"cars must be an integer >= 1, got 0"):
        retrain(base, cars=0)
    assert train_matrices(retrain(base, cars=3, spacing=2.0)).wheel_s.tolist() == [0.0, 2.0, 4.0]


def test_more_forces_at_their_uniform_spacing_keep_it() -> None:
    """Before: 3 cars of two forces 0.5 m apart refused "overlap" (the last force's 1 m tail length)."""
    forces = retrain(Train.moving_forces([50.0, 60.0], spacing=0.5), cars=5)
    assert train_matrices(forces).wheel_s.tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert [v.load for v in forces.vehicles] == [50.0, 60.0, 50.0, 60.0, 50.0]


def test_the_reduction_study_cases_are_read_by_the_one_parser() -> None:
    """Every case's train is a description in the train language (no string language of its own)."""
    for c in CASES:
        assert isinstance(c.train, dict) and build_train(c).length > 0
    bad = replace(CASES[0], train={"loads": [1e30] * 10, "spacing": 0.72})
    with pytest.raises(ValueError, match=rf"case {bad.key}: train.loads\[0\] must lie in \(0, 1e\+07\] \[N\]"):
        build_train(bad)
    axle = next(c for c in CASES if c.axle_loads)
    tm = train_matrices(build_train(axle))
    assert tm.n_z == 0 and tm.n_w == 12  # three coaches' 12 wheelsets as moving forces
