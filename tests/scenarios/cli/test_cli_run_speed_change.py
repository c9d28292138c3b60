"""`vsi run` of a train whose speed changes, with braking, a base shear and a rail profile: what it prints and
writes (the entry and exit speeds, the member force, ``profile.png``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scenarios.cli.main import main

SCENARIO = """
name = "braking"
[structure]
name = "table_4_2_viaduct_1_bay"
[train]
vehicle = "neves_sprung_mass"
count = 2
[run]
speed = {v}
acceleration = {a}
dt = 0.004
free_vibration = 0.3
n_modes = 10
[braking]
type = "inertia"
height = 1.0
[irregularity]
type = "points"
x = [5.0, 10.0, 10.5, 20.0]
r = [0.0, 0.0, 1e-3, 0.0]
smoothing = 0.5
[[outputs]]
name = "sway"
member = 1
xi = 0.0
direction = "horizontal"
[[outputs]]
name = "V0"
member = 0
force = "horizontal"
"""


@pytest.mark.parametrize("v, a, speeds", [
    (30.0, -1.0, "entering the deck at 30 m/s (108 km/h), leaving it at 28.88 m/s (104 km/h)"),
    (20.0, -10.0, "stopping on the deck at t = 2 s (first axle at x = 20 m)"),  # 20²/(2·10) m, of a 30 m deck
])
def test_vsi_run_prints_the_speeds_and_draws_the_profile(tmp_path: Path, capsys: pytest.CaptureFixture, v: float,
                                                         a: float, speeds: str) -> None:
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO.format(v=v, a=a), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert speeds in text, text
    assert "V0" in text and "kN (member end force)" in text
    assert (out / "profile.png").stat().st_size > 1000 and (out / "histories.png").exists()
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["peaks"]["V0.force"] > 0
    assert (summary["t_leave_s"] is None) == (a == -10.0)  # a train that stops never leaves
