"""The moving window as a scenario file asks for it: ``[reduction] window = "moving"``, read, checked, run, refused.

A user reaches `exudyn_models.moving_window` through the ``[reduction]`` table and the Exudyn back
end (`scenarios.backends.simulate`, what ``vsi run`` calls). Checked here: the fields are read and
range-checked by name; a run on it is the full component-mode run's passage (the physics is tested
against the full run in tests/exudyn_models/test_moving_window.py: here only that the file's choice
reaches the runner, with its ``lead_bays``); what cannot apply is refused naming the field.
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import Reduction
from scenarios.backends import simulate
from scenarios.files.scenario_file import parse_scenario

VIADUCT = """
name = "long viaduct"
[structure]
kind = "frame"
bays = {bays}
bay_length = 25.0
storeys = 1
storey_height = 25.0
element_size = 5.0
[structure.section]
E = 3.5e10
A = 8.0
I = 4.0
m = 2.0e4
[train]
vehicle = "lou2005_coach"
count = 1
[run]
speed = 50.0
dt = 1e-3
t_end = 2.0
[damping]
type = "rayleigh"
zeta = 0.02
[[outputs]]
name = "bay1"
deck_x = 12.5
[[outputs]]
name = "bay5"
deck_x = 112.5
[reduction]
method = "cms"
cutoff_hz = 30.0
"""


def test_the_reduction_table_asks_for_a_moving_window():
    sc = parse_scenario(VIADUCT.format(bays=6) + 'window = "moving"\nlead_bays = 1\n')
    assert sc.reduction == Reduction("cms", cutoff_hz=30.0, window="moving", lead_bays=1)
    assert "moving window" in sc.reduction.describe()


@pytest.mark.parametrize(("table", "message"), [
    ('window = "sliding"', r"reduction.window must be one of 'moving', got 'sliding'"),
    ('window = "moving"\nlead_bays = 0', r"reduction.lead_bays must be an integer >= 1, got 0"),
    ('window = "moving"\nlead_bays = 2.5', r"reduction.lead_bays must be an integer >= 1, got 2.5"),
    ("lead_bays = 3", r"reduction.lead_bays = 3 belongs to a window"),
])
def test_bad_window_fields_are_refused_by_name(table, message):
    with pytest.raises(ValueError, match=message):
        parse_scenario(VIADUCT.format(bays=6) + table + "\n", source="f.toml")


def test_a_window_needs_a_component_mode_model():
    text = VIADUCT.format(bays=6).replace('method = "cms"', 'method = "modes"') + 'window = "moving"\n'
    with pytest.raises(ValueError, match=r"reduction.window = 'moving' .* needs reduction.method = 'cms', not 'modes'"):
        parse_scenario(text)


def test_the_window_runs_on_the_exudyn_back_end_and_is_refused_elsewhere():
    sc = parse_scenario(VIADUCT.format(bays=6) + 'window = "moving"\nlead_bays = 1\n')
    result = simulate(sc, "exudyn")
    extras = result.metadata.extras
    assert extras.lead_bays == 1 and len(extras.segments) > 1
    assert result.metadata.mode_selection.method == "cms"
    assert abs(result.t[-1] - 2.0) < 1e-9 and np.all(np.isfinite(result.acceleration))
    for backend in ("reference", "modal"):
        with pytest.raises(ValueError, match=rf"reduction.window = 'moving' runs on the exudyn back end only, "
                                             rf"not on '{backend}'"):
            simulate(sc, backend)


def test_a_viaduct_of_one_bay_is_refused():
    sc = parse_scenario(VIADUCT.format(bays=1).replace('name = "bay5"\ndeck_x = 112.5', 'name = "b"\ndeck_x = 5.0')
                        + 'window = "moving"\n')
    with pytest.raises(ValueError, match="several bays, this one has 1"):
        simulate(sc, "exudyn")
