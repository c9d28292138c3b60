"""The [reduction] table of scenario files and the reduction axes of sweeps: read, checked by field, refused early."""

from __future__ import annotations

import pytest

from fe_frame import Reduction
from scenarios.files.scenario_file import parse_scenario
from scenarios.files.sweep_file import parse_sweep

BASE = """
name = "r"
[structure]
name = "table_4_2_viaduct_1_bay"
[train]
vehicle = "lou2005_coach"
count = 1
[run]
speed = 40.0
dt = 1e-3
free_vibration = 0.2
[damping]
type = "rayleigh"
zeta = 0.02
[[outputs]]
name = "mid"
deck_x = 15.0
"""


def test_a_reduction_table_becomes_the_scenarios_reduction():
    sc = parse_scenario(BASE + '[reduction]\nmethod = "cms"\ncutoff_hz = 60.0\ntolerance = 0.01\n')
    assert sc.reduction == Reduction("cms", cutoff_hz=60.0, tolerance=0.01)
    assert parse_scenario(BASE + '[reduction]\nn_modes = "auto"\n').reduction == Reduction()
    assert parse_scenario(BASE).reduction is None


@pytest.mark.parametrize(("table", "message"), [
    ('method = "guess"', r"reduction.method must be one of 'modes', 'static-correction', 'craig-bampton', 'cms', "
                         r"got 'guess'"),
    ("n_modes = 2.5", r"reduction.n_modes must be an integer >= 1, got 2.5"),
    ('cutoff_hz = "fast"', r"reduction.cutoff_hz must be a number, got 'fast'"),
    ("colour = 1", r"unknown key 'colour' in \[reduction\]"),
    ('method = "cms"\ninterfaces = "x"', r"reduction.interfaces must be an array, got 'x'"),
    ("tolerance = 2.0", r"reduction.tolerance must lie in \(0, 1\)"),
])
def test_a_bad_reduction_table_is_refused_naming_the_field(table, message):
    with pytest.raises(ValueError, match=message):
        parse_scenario(BASE + "[reduction]\n" + table + "\n", source="f.toml")


def test_run_n_modes_and_a_reduction_table_are_not_both_given():
    text = BASE.replace("free_vibration = 0.2", "free_vibration = 0.2\nn_modes = 8") + "[reduction]\n"
    with pytest.raises(ValueError, match=r"give run.n_modes or a \[reduction\] table, not both"):
        parse_scenario(text)


def test_the_reduction_method_is_a_sweep_axis_of_reduced_back_ends_only():
    sweep = parse_sweep(BASE + '[sweep]\nreduction = ["modes", "cms"]\ncutoff_hz = 40.0\nbackend = "exudyn"\n')
    methods = [sweep.case_scenario(c.params).reduction for c in sweep.cases()]
    assert methods == [Reduction("modes", cutoff_hz=40.0), Reduction("cms", cutoff_hz=40.0)]
    with pytest.raises(ValueError, match=r"sweep parameter reduction chooses the reduced structure of a reduced back "
                                         r"end .* the reference back end runs the full FE model"):
        parse_sweep(BASE + '[sweep]\nreduction = ["modes", "cms"]\n')
    with pytest.raises(ValueError, match=r"sweep.reduction\[1\] must be one of modes, static-correction"):
        parse_sweep(BASE + '[sweep]\nreduction = ["modes", "pod"]\nbackend = "exudyn"\n')
    modal = BASE.replace('type = "rayleigh"', 'type = "modal"')
    with pytest.raises(ValueError, match=r"sweep.reduction\[1\] = 'cms': reduction method 'cms' needs Rayleigh"):
        parse_sweep(modal + '[sweep]\nreduction = ["modes", "cms"]\nbackend = "exudyn"\n')


def test_n_modes_on_a_scenario_with_a_reduction_table_sizes_that_reduction():
    sweep = parse_sweep(BASE + '[reduction]\nmethod = "cms"\n[sweep]\nn_modes = [2, 4]\nbackend = "exudyn"\n')
    assert [sweep.case_scenario(c.params).reduction for c in sweep.cases()] == [Reduction("cms", n_modes=2),
                                                                                   Reduction("cms", n_modes=4)]
