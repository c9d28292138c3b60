"""Output-point names never collide with the train's channels (``car<N>.…``) or the time column."""

from __future__ import annotations

import pytest

from fe_frame import OutputPoint, Scenario, Train, structure_by_name, vehicle_by_name
from fe_frame.solver.reference import run_reference
from scenarios import parse_scenario

BASE = """
name = "names"
[structure]
name = "neves_beam"
[train]
vehicle = "neves_sprung_mass"
count = 2
[run]
speed = 20.0
dt = 0.002
free_vibration = 0.0
[[outputs]]
name = "NAME"
deck_x = 12.5
"""


@pytest.mark.parametrize("name", ["car1.body.y", "car2.wheel1", "car12.axle3.y", "car1.", "t"])
def test_a_name_of_the_trains_channels_is_refused(name: str) -> None:
    with pytest.raises(ValueError, match=rf"OutputPoint {name!r}: the name is taken by the train's channels"):
        OutputPoint(name, deck_x=1.0)
    with pytest.raises(ValueError, match=rf"<string>: OutputPoint {name!r}: the name is taken"):
        parse_scenario(BASE.replace("NAME", name))


@pytest.mark.parametrize("name", ["", "   "])
def test_an_empty_name_is_refused(name: str) -> None:
    with pytest.raises(ValueError, match="OutputPoint.name must be a non-empty text"):
        OutputPoint(name, deck_x=1.0)


def test_names_near_the_channels_keep_every_column_apart() -> None:
    """``car1`` and ``cart.x`` are allowed: no column of theirs equals a vehicle's (the histories keep both)."""
    outputs = tuple(OutputPoint(n, deck_x=12.5) for n in ("car1", "cart.x", "mid"))
    scenario = Scenario(structure_by_name("neves_beam"), Train.of(vehicle_by_name("neves_sprung_mass"), 2), speed=20.0,
                        dt=0.002, free_vibration=0.0, outputs=outputs)
    result = run_reference(scenario)
    cols = result.columns()
    n_histories = 1 + 3 * (len(result.point_names) + len(result.vehicle_dof_names)) + 2 * len(result.wheel_names)
    assert len(cols) == n_histories  # no name written twice (a dict would have kept only the last)
    assert cols["car1.displacement"] is not cols["car1.body.y.displacement"]
