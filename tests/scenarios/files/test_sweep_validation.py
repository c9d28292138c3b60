"""Every case of a sweep is checked before the first one runs (`scenarios.files.sweep_checks`).

A bad value in the middle of an axis used to let every case run and fail (or only some); it is
now refused when the file is read, naming the axis, the value and the field.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import FRAME_SWEEP

from fe_frame.fem.model_cache import structure_model
from fe_frame.solver.reference import run_reference
from scenarios.cli.main import main
from scenarios.files.sweep_checks import history_channels
from scenarios.files.sweep_file import parse_sweep

FORCES = "loads = [50.0, 50.0]\nspacing = 0.5"
OSCILLATOR = 'vehicle = { type = "SprungMass", Mv = 1.0, kv = 1e3, mw = 0.1, length = 0.5 }'


def _text(sweep: str, train: str = FORCES) -> str:
    return FRAME_SWEEP.format(train=train, sweep=sweep)


@pytest.mark.parametrize(("axis", "field"), [
    ("speed = [10.0, 500.0, 20.0]", "Scenario.speed must lie in (0, 200] [m/s], got 500.0"),
    ("zeta = [0.02, 0.8, 0.05]", "Rayleigh.zeta must lie in [0, 0.5] [-], got 0.8"),
    ("zeta = [0.02, -0.1, 0.05]", "Rayleigh.zeta must lie in [0, 0.5] [-], got -0.1"),
    ("dt = [5e-4, 0.0, 1e-4]", "Scenario.dt must be a finite number > 0, got 0.0"),
    ("n_modes = [6, 0, 4]", "Scenario.n_modes must be an integer >= 1, got 0"),
    ("bays = [1, 0, 2]", "bays must be >= 1, got 0"),
    ("cars = [2, 100000, 3]", "100000 wheels/axles (cars = 100000), more than the 2000 accepted"),
    ("crack_depth = [0.2, 0.95, 0.4]\ncrack_point = 3", "Crack.depth_ratio must lie in [0.0, 0.8], got 0.95"),
    ("crack_point = [2, 999, 4]\ncrack_depth = 0.3", "point number must be an integer in [1, 12], got 999"),
    ("free_vibration = [0.05, 1e7, 0.1]", "exceed the limit of 2000000"),
])
def test_a_bad_value_in_the_middle_of_an_axis_is_refused_naming_it(axis: str, field: str) -> None:
    name = axis.split(" =")[0]
    with pytest.raises(ValueError, match=rf"s.toml: sweep\.{name}\[1\] = .*: .*{re.escape(field)}"):
        parse_sweep(_text(axis), source="s.toml")


def test_a_bad_combination_is_refused_naming_the_case() -> None:
    """Each value alone is fine; a 10 µs step over 30 s of free vibration is 3e6 steps, too many."""
    with pytest.raises(ValueError, match=r"sweep case with dt = 1e-05, free_vibration = 30.0: .*time steps"):
        parse_sweep(_text("dt = [5e-4, 1e-5]\nfree_vibration = [0.05, 30.0]"), source="s.toml")


def test_an_unknown_history_channel_is_refused() -> None:
    text = _text("speed = [10.0, 20.0]") + '[sweep.options]\nhistories = ["p1.displacement", "car9.body.y"]\n'
    with pytest.raises(ValueError, match=r"sweep.options.histories names \['car9.body.y'\], not channels"):
        parse_sweep(text, source="s.toml")


def test_the_modal_back_end_with_a_sprung_mass_train_is_refused_before_any_case(tmp_path: Path, capsys) -> None:  # noqa: ANN001, E501
    sweep = parse_sweep(_text("speed = [10.0, 20.0]", train=OSCILLATOR), source="s.toml")
    with pytest.raises(ValueError, match=r"the modal fast path needs a train of moving forces only"):
        sweep.with_constant("backend", "modal")
    p = tmp_path / "s.toml"
    p.write_text(_text("speed = [10.0, 20.0]", train=OSCILLATOR), encoding="utf-8")
    assert main(["sweep", str(p), "--backend", "modal", "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "moving forces only" in err and not (tmp_path / "o" / "cases").exists()


def test_parameters_held_at_parsing_are_those_of_with_constant_and_checked_once(monkeypatch) -> None:  # noqa: ANN001
    """``parse_sweep(held=...)`` gives the sweep ``with_constant`` gives (constants, digest, case ids), its
    cases checked with the held back end, once; a held axis and a back end a case cannot take are refused."""
    from scenarios.files import sweep_checks, sweep_file

    text = _text("speed = [10.0, 20.0]")
    later = parse_sweep(text, source="s.toml").with_constant("backend", "modal")
    checks: list[int] = []
    real = sweep_checks.validate_cases
    monkeypatch.setattr(sweep_file, "validate_cases", lambda sw: checks.append(1) or real(sw))
    held = parse_sweep(text, source="s.toml", held={"backend": "modal"})
    assert checks == [1]
    assert (held.constants, held.digest, held.text) == (later.constants, later.digest, later.text)
    assert [c.case_id for c in held.cases()] == [c.case_id for c in later.cases()]
    with pytest.raises(ValueError, match="s.toml: speed is an axis of this sweep"):
        parse_sweep(text, source="s.toml", held={"speed": 5.0})
    with pytest.raises(ValueError, match=r"the modal fast path needs a train of moving forces only"):
        parse_sweep(_text("speed = [10.0, 20.0]", train=OSCILLATOR), source="s.toml", held={"backend": "modal"})


def test_history_channels_are_those_of_the_results() -> None:
    """The channel names the check expects are the names a run writes (reference back end; moving
    forces and a sprung mass)."""
    for train in (FORCES, OSCILLATOR):
        sweep = parse_sweep(_text("speed = [10.0, 20.0]", train=train))
        sc = sweep.case_scenario({"speed": 10.0})
        result = run_reference(sc, model=structure_model(sc.structure, sc.damping))
        assert history_channels(sc) == set(result.columns())
