"""Scenario TOML files: what they build, and that every mistake names its field."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import BogieCoach, MovingForce, Rayleigh, Sinusoid, SprungMass, mesh_structure
from scenarios import BUILTIN_DIR, load_scenario, parse_scenario
from scenarios.cli.run import builtin_names

BASE = """
name = "t"
[structure]
name = "neves_beam"
[train]
vehicle = "neves_sprung_mass"
count = 3
[run]
speed_kmh = 100.0
dt = 0.002
free_vibration = 0.5
"""


def test_named_vehicle_and_speed_in_kmh() -> None:
    sc = parse_scenario(BASE)
    assert sc.speed == pytest.approx(100 / 3.6)
    assert len(sc.train.vehicles) == 3 and isinstance(sc.train.vehicles[0], SprungMass)
    assert sc.train.offsets == (0.0, 3.0, 6.0)  # the Neves oscillators' 3 m spacing
    assert sc.damping is None and sc.irregularity is None


def test_inline_vehicle_damping_irregularity_outputs() -> None:
    text = BASE.replace('vehicle = "neves_sprung_mass"\ncount = 3', """count = 2
[train.vehicle]
type = "BogieCoach"
mv = 4.175e4
Jv = 2.08e6
mb = 3.04e3
Jb = 3.93e3
mw = 1.78e3
kp = 1.18e6
cp = 3.92e4
ks = 5.3e5
cs = 9.02e4
d1 = 8.75
d2 = 8.75
Lb = 1.25
Ld = 3.0""") + """
[damping]
type = "rayleigh"
zeta = 0.02
[irregularity]
type = "sinusoid"
amplitude = 0.5e-3
wavelength = 5.0
[[outputs]]
name = "mid"
deck_x = 12.5
"""
    sc = parse_scenario(text)
    assert isinstance(sc.train.vehicles[1], BogieCoach)
    assert sc.train.offsets[1] == pytest.approx(23.5)  # d1 + d2 + 2 Ld
    assert sc.damping == Rayleigh(0.02, (1, 2))
    assert isinstance(sc.irregularity, Sinusoid) and sc.irregularity.wavelength == 5.0
    assert sc.outputs[0].deck_x == 12.5


def test_moving_forces() -> None:
    text = BASE.replace('vehicle = "neves_sprung_mass"\ncount = 3', "loads = [50.0, 50.0, 50.0]\nspacing = 1.0")
    sc = parse_scenario(text)
    assert all(isinstance(v, MovingForce) for v in sc.train.vehicles)
    assert sc.train.offsets == (0.0, 1.0, 2.0)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("speed_kmh = 100.0", "speed_kmh = -5.0", r"run\.speed_kmh .* got -5\.0"),
        ("dt = 0.002", "dt = 0.0", r"run\.dt .* got 0\.0"),
        ("dt = 0.002", "dt = 0.002\nspeeed = 3", r"unknown key 'speeed' in \[run\]"),
        ('vehicle = "neves_sprung_mass"', 'vehicle = "tgv"', r"vehicle name 'tgv' is unknown"),
        ("count = 3", "count = 0", r"train\.count must be an integer >= 1, got 0"),
        ('name = "neves_beam"', 'name = "neves_beam"\nelement_size = 50.0', r"element_size = 50\.0 m is larger"),
        ("free_vibration = 0.5", "free_vibration = 0.5\nintegrator = 'rk4'", r"integrator must be .* got 'rk4'"),
    ],
)
def test_errors_name_field_and_value(old: str, new: str, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        parse_scenario(BASE.replace(old, new), source="case.toml")


def test_error_names_the_file() -> None:
    with pytest.raises(ValueError, match=r"^case\.toml: "):
        parse_scenario(BASE.replace("dt = 0.002", "dt = -1"), source="case.toml")


def test_missing_tables() -> None:
    with pytest.raises(ValueError, match=r"\[train\] is missing"):
        parse_scenario('[structure]\nname = "neves_beam"\n[run]\nspeed = 1.0\ndt = 0.01')


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_scenarios_load(name: str) -> None:
    sc = load_scenario(BUILTIN_DIR / f"{name}.toml")
    mesh = mesh_structure(sc.structure)
    assert sc.outputs, "a built-in scenario should record something"
    from fe_frame.fem.assembly import assemble
    from fe_frame.fem.deck import DeckPath

    deck = DeckPath.from_mesh(mesh, assemble(mesh).dofs)
    for p in sc.outputs:
        p.locate(mesh, deck)  # every output point lies on the structure


def test_moving_forces_single_and_coincident() -> None:
    from fe_frame.vehicles.train import Train, train_matrices

    one = Train.moving_forces([50.0])  # a single force needs no spacing
    assert train_matrices(one).wheel_s.tolist() == [0.0]
    two = Train.moving_forces([50.0, 50.0], positions=[0.0, 0.0])  # coincident forces are allowed
    assert train_matrices(two).static_loads.sum() == 100.0
    with pytest.raises(ValueError, match="non-decreasing"):
        Train.moving_forces([50.0, 50.0], positions=[1.0, 0.0])


def test_axle_reaching_the_deck_start_counts_whatever_the_rounding() -> None:
    from fe_frame.fem.assembly import assemble
    from fe_frame.fem.deck import DeckPath
    from fe_frame.fem.structure_library import structure_by_name

    mesh = mesh_structure(structure_by_name("table_2_1_frame_1_bay"))
    deck = DeckPath.from_mesh(mesh, assemble(mesh).dofs)
    # x0 + V·t may land a hair below 0 or above the end: still on the deck
    assert deck.on_deck(np.array([-1e-14, deck.length + 1e-14])).all()
    assert not deck.on_deck(np.array([-1e-6, deck.length + 1e-6])).any()
