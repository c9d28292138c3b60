"""The [contact] table of scenario files, and back ends that cannot run a contact model refusing it."""

from __future__ import annotations

import re

import pytest

from fe_frame.solver.reference import run_reference
from fe_frame.track.contact import Constraint, Hertz, LinearPenalty, hertz_coefficient
from scenarios.files.scenario_file import parse_scenario

BASE = """
name = "t"
[structure]
name = "neves_beam"
[train]
vehicle = "neves_sprung_mass"
[run]
speed = 20.0
dt = 0.002
"""


def test_default_is_the_constraint() -> None:
    assert parse_scenario(BASE).contact == Constraint()


def test_linear_and_hertz_tables() -> None:
    sc = parse_scenario(BASE + '[contact]\nmodel = "linear"\nstiffness = 1e10\ndamping = 1e4\n')
    assert sc.contact == LinearPenalty(1e10, 1e4)
    sc = parse_scenario(BASE + '[contact]\nmodel = "hertz"\ncoefficient = 9e10\n')
    assert sc.contact == Hertz(9e10)
    sc = parse_scenario(BASE + '[contact]\nmodel = "hertz"\nwheel_radius = 0.46\nrail_profile_radius = 0.3\n'
                               'young_modulus = 2.1e11\npoisson_ratio = 0.3\n')
    assert sc.contact.coefficient == pytest.approx(
        hertz_coefficient(wheel_radius=0.46, rail_profile_radius=0.3, young_modulus=2.1e11, poisson_ratio=0.3))


@pytest.mark.parametrize(("table", "match"), [
    ('[contact]\nstiffness = 1e9\n', "contact.model is missing"),
    ('[contact]\nmodel = "penalty"\n', "contact.model must be one of 'constraint', 'linear', 'hertz', got 'penalty'"),
    ('[contact]\nmodel = "linear"\n', "contact.stiffness is missing"),
    ('[contact]\nmodel = "linear"\nstiffness = 0\n', "contact.stiffness must lie in [10000, 1e+13] [N/m], got 0"),
    ('[contact]\nmodel = "hertz"\ncoefficient = 1e11\nstiffnes = 1\n', "contact.stiffnes is not a field"),
    ('contact = 3\n', "[contact] must be a table, got 3"),
])
def test_bad_contact_tables_name_field_and_value(table: str, match: str) -> None:
    text = table + BASE if table.startswith("contact =") else BASE + table
    with pytest.raises(ValueError, match=re.escape(match)) as info:
        parse_scenario(text, source="s.toml")
    assert str(info.value).startswith("s.toml: ")


def test_reference_back_end_refuses_free_wheels() -> None:
    sc = parse_scenario(BASE + '[contact]\nmodel = "hertz"\ncoefficient = 9e10\n')
    with pytest.raises(ValueError, match="contact model .hertz. is not run by the reference back end.*--backend"):
        run_reference(sc)
