"""A vehicle sweep over speed × crack location (thesis §5.1) and the deformed-shape samples of the GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fe_frame import Scenario, Train, comfort_level, run_reference, structure_by_name, vehicle_by_name
from scenarios import parse_sweep, read_table, run_sweep
from scenarios.plotting.animation import member_histories, with_shape_points
from scenarios.sweep.table import collect

SWEEP = """
name = "oscillators_5_1"
[structure]
name = "section_5_1_frame_1_bay"
[train]
vehicle = "section_5_1_oscillator"
count = 3
[run]
speed = 20.0
dt = 0.01
free_vibration = 2.0
[[outputs]]
name = "p4"
point = 4
direction = "horizontal"
[[outputs]]
name = "p11"
point = 11
[sweep]
speed = [20.0, 77.0]
crack_point = [4, 11]
crack_depth = 0.4
"""


def test_speed_by_crack_location_sweep_with_comfort(tmp_path: Path) -> None:
    sweep = parse_sweep(SWEEP)
    summary = run_sweep(sweep, tmp_path, workers=1, progress=False)
    assert summary.n_ok == 4
    cols, _ = collect(sweep, tmp_path)
    # Every car body gets a level, consistent with its peak acceleration (EN 1990 A2).
    for k in (1, 2, 3):
        levels = cols[f"car{k}.body.comfort"]
        accel = cols[f"car{k}.body.y.acceleration"]
        assert all(lvl == comfort_level(a) for lvl, a in zip(levels, accel))
    np.testing.assert_allclose(cols["comfort.a_max_m_s2"],
                               np.max([cols[f"car{k}.body.y.acceleration"] for k in (1, 2, 3)], axis=0))
    # Wheel unloading ΔQ/Q₀ from each wheel's minimum force; Q₀ = (5750 + 450 kg)·9.81 m/s² (§5.1 oscillator).
    q0 = (5750.0 + 450.0) * 9.81
    np.testing.assert_allclose(cols["wheel.max_unloading"],
                               np.max([(q0 - np.asarray(cols[f"car{k}.wheel.contact_force.min"])) / q0
                                       for k in (1, 2, 3)], axis=0), rtol=1e-12)
    # The crack at the top-beam centre (point 11) softens the deck mode more than one in a column.
    ds = read_table(tmp_path)
    assert ds["p11.dmf"].dims == ("speed", "crack_point")
    f2 = ds["f2_hz"].sel(speed=20.0)
    assert float(f2.sel(crack_point=11)) < float(f2.sel(crack_point=4))
    # §5.1.3: cracked at point 11, f₂ = 2.9726 Hz (thesis.json / text), so Vcr = f₂·Lf = 77.29 m/s.
    assert float(f2.sel(crack_point=11)) == pytest.approx(2.9726, rel=2e-3)
    assert float(ds["Lf_m"].max()) == 26.0


def test_shape_samples_of_members_meet_at_the_joints(structure_model) -> None:  # noqa: ANN001
    # The GIF draws members from samples at their nodes; samples of the column top and the
    # beam end at a joint are one point and must move together (rigid joint).
    frame = structure_by_name("table_2_1_frame_1_bay")
    model = structure_model(frame, None)
    s = Scenario(frame, Train.of(vehicle_by_name("neves_force"), 1), speed=20.0, dt=1e-3, free_vibration=0.01)
    result = run_reference(with_shape_points(s, model), model=model)
    members = member_histories(model, result)
    ends = []
    for xy, ux, uy in members:
        ends += [(xy[0], ux[0], uy[0]), (xy[-1], ux[-1], uy[-1])]
    joints = 0
    for i in range(len(ends)):
        for j in range(i + 1, len(ends)):
            if np.allclose(ends[i][0], ends[j][0]):
                joints += 1
                np.testing.assert_allclose(ends[i][1], ends[j][1], atol=1e-15)
                np.testing.assert_allclose(ends[i][2], ends[j][2], atol=1e-15)
    assert joints == 2  # the two top corners of the one-bay frame
    assert max(np.abs(uy).max() for _, _, uy in members) > 0
