"""The annotated examples shipped in scenarios/data/examples parse, and the passages run."""

from __future__ import annotations

from dataclasses import replace

import pytest

from fe_frame.fem.points import OutputPoint
from scenarios.backends import simulate
from scenarios.data import EXAMPLES_DIR
from scenarios.files.scenario_file import load_scenario
from scenarios.files.sweep_file import load_sweep


def test_the_examples_are_there_and_parse() -> None:
    assert sorted(p.name for p in EXAMPLES_DIR.glob("*.toml")) == ["bump_stop_coach.toml", "hslm_check.toml",
                                                                  "jacobs_pair.toml", "my_frame.toml", "my_sweep.toml"]
    frame = load_scenario(EXAMPLES_DIR / "my_frame.toml")
    assert frame.speed == pytest.approx(40.0)  # speed_kmh = 144
    assert frame.structure.cracks[0].member == 1
    check = load_scenario(EXAMPLES_DIR / "hslm_check.toml")
    assert check.structure.length == 20.0
    sweep = load_sweep(EXAMPLES_DIR / "my_sweep.toml")
    assert sweep.n_cases == 18 and sweep.axis_names == ("speed", "crack_depth")
    # The vehicles users bring (run in tests/exudyn_models/test_vehicle_plugins.py).
    stops = load_scenario(EXAMPLES_DIR / "bump_stop_coach.toml").train.vehicles[0]
    assert stops.label == "bump_stop_coach" and dict(stops.parameters)["clearance"] == 0.005
    assert load_scenario(EXAMPLES_DIR / "jacobs_pair.toml").train.length == pytest.approx(2 * 42.8)


def test_my_frame_runs_and_its_pier_top_moves() -> None:
    sc = load_scenario(EXAMPLES_DIR / "my_frame.toml")
    short = replace(sc, free_vibration=0.0, t_end=0.5)  # the first half second: enough to move everything
    r = simulate(short, "reference")
    assert isinstance(sc.outputs[1], OutputPoint) and sc.outputs[1].direction == "horizontal"
    # The pier-top output sits at the joint, not the fixed base (xi = 0 on a top-to-bottom column).
    assert abs(r.point("pier_top")).max() > 1e-8
    assert abs(r.point("span1_mid")).max() > 1e-5
