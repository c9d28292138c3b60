"""Sweeps over the train's acceleration, and braking in sweeps: the axis, its checks and the back end chosen.

A train of moving forces accelerating on the Table 2.1 frame runs on the moving-load fast path (its loads
are computed step by step from the motion, `fe_frame.solver.moving_load`): each case's peak is the one
`run_moving_load` gives for that scenario alone, and the acceleration changes it. Braking forces have no
place on that path: a sweep with ``[braking]`` runs its moving-force cases on the sweep's back end, and
``superposition = "on"`` (which forces the fast path) is refused before any case runs, naming the field.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import FRAME_SWEEP, sweep_rows

from fe_frame.solver.moving_load_run import run_moving_load
from scenarios.files.sweep_file import parse_sweep
from scenarios.sweep.engine import run_sweep

FORCES = "loads = [50.0, 50.0]\nspacing = 0.5"


def test_an_acceleration_axis_runs_each_case_on_its_own_motion(tmp_path: Path) -> None:
    text = FRAME_SWEEP.format(train=FORCES,
                              sweep="acceleration = [-8.0, 0.0, 8.0]\nspeed = 4.0\n[sweep.options]\nspectrum_bins = 0")
    sweep = parse_sweep(text)
    assert [a.name for a in sweep.axes] == ["acceleration"]
    out = tmp_path / "out"
    run_sweep(sweep, out, workers=1)
    rows = sweep_rows(out)
    assert [float(r["acceleration"]) for r in rows] == [-8.0, 0.0, 8.0]
    assert all(r["status"] == "ok" and r["backend_run"].startswith("modal") for r in rows)
    peaks = []
    for r, case in zip(rows, sweep.cases()):
        alone = run_moving_load(sweep.case_scenario(case.params)).peaks()["p1.displacement"]
        assert float(r["p1.displacement"]) == pytest.approx(alone, rel=1e-12)
        peaks.append(alone)
    assert len({round(p, 12) for p in peaks}) == 3  # the acceleration moves the peak


@pytest.mark.parametrize("axis, message", [
    ("acceleration = [-1.0, -12.0, 1.0]", r"sweep.acceleration\[1\] = -12.0: Scenario.acceleration must lie in "
                                         r"\[-10, 10\] \[m/s²\], got -12.0"),
    ("acceleration = [-1.0, -9.0]\nspeed = 4.0", ""),  # accepted: the train still reaches the deck (entry = 0)
])
def test_acceleration_values_are_checked_before_any_case(axis: str, message: str) -> None:
    text = FRAME_SWEEP.format(train=FORCES, sweep=axis)
    if message:
        with pytest.raises(ValueError, match=message):
            parse_sweep(text)
    else:
        parse_sweep(text)


def test_a_braking_train_that_stops_before_the_deck_is_refused_naming_the_case() -> None:
    text = FRAME_SWEEP.format(train=FORCES, sweep="acceleration = [-1.0, -9.0]\nspeed = 4.0").replace(
        "free_vibration = 0.05", "free_vibration = 0.05\nentry = -1.0")
    with pytest.raises(ValueError, match=r"sweep.acceleration\[1\] = -9.0: .*stops the train after 0.8889 m, before its"
                                         r" first axle reaches the deck 1 m ahead"):
        parse_sweep(text)


def test_braking_cases_leave_the_fast_path(tmp_path: Path) -> None:
    braking = FRAME_SWEEP.format(train=FORCES, sweep="speed = [4.0, 6.0]\nbackend = \"reference\"").replace(
        "[sweep]", '[braking]\ntype = "adhesion"\nmu = 0.2\n[sweep]')
    sweep = parse_sweep(braking)
    case = next(iter(sweep.cases()))
    assert sweep.case_backend(sweep.case_scenario(case.params), case.params) == "reference"
    forced = braking.replace('backend = "reference"', 'backend = "reference"\n[sweep.options]\nsuperposition = "on"')
    with pytest.raises(ValueError, match=r"longitudinal = AxleBraking\(mu=0.2.*cannot be represented on the modal "
                                         r"fast path"):
        parse_sweep(forced)


def test_a_braking_sweep_records_base_shears_and_trains_that_stop(tmp_path: Path) -> None:
    """Coaches braking on the 1-bay viaduct over an acceleration axis, down to a stop on the deck: the table
    holds every case's base shear, and a case whose train never leaves the deck is an ordinary row."""
    text = """name = "brake"
[structure]
name = "table_4_2_viaduct_1_bay"
[train]
vehicle = "neves_sprung_mass"
count = 2
[run]
speed = 20.0
dt = 0.004
free_vibration = 0.2
n_modes = 10
[braking]
type = "inertia"
[[outputs]]
name = "sway"
member = 1
xi = 0.0
direction = "horizontal"
[[outputs]]
name = "V0"
member = 0
force = "horizontal"
[sweep]
acceleration = [-2.0, -8.0]
[sweep.options]
spectrum_bins = 0
"""
    sweep = parse_sweep(text)
    out = tmp_path / "out"
    run_sweep(sweep, out, workers=1)
    rows = sweep_rows(out)
    assert [r["status"] for r in rows] == ["ok", "ok"], [r["error"] for r in rows]
    assert all(float(r["V0.force"]) > 0 for r in rows)
    t_leave = [float(r["t_leave_s"]) for r in rows]
    assert t_leave[0] < 10 and not t_leave[1] < 10  # at 8 m/s² the train stops after 25 m, on the 30 m deck
