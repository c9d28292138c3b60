"""Every bad value names the file, the field and the value; sizes are refused at once.

Bad values of every kind, each in a real file through ``vsi run`` (one line on stderr,
exit code 2, no traceback), and a hypothesis fuzz over the scenario schema.
"""

from __future__ import annotations

import copy
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fe_frame.fem.mesh import MAX_DOFS
from fe_frame.vehicles.train import MAX_WHEELS
from scenarios.cli.main import main
from scenarios.files.scenario_file import parse_scenario, scenario_from_mapping

BASE = """name = "t"
[structure]
name = "lou_beam"
[train]
vehicle = {{ type = "SprungMass", Mv = {Mv}, kv = 1.6e6, mw = 100.0 }}
[run]
speed = 30.0
dt = 0.005
free_vibration = {free_vibration}
entry = {entry}
[damping]
type = "rayleigh"
zeta = {zeta}
modes = {modes}
[irregularity]
type = "sinusoid"
amplitude = {amplitude}
wavelength = 5.0
phase = {phase}
[[outputs]]
name = "mid"
deck_x = {deck_x}
"""
GOOD = {"Mv": "2000.0", "free_vibration": "0.5", "entry": "0.0", "zeta": "0.02", "modes": "[1, 2]",
        "amplitude": "1e-3", "phase": "0.0", "deck_x": "16.0"}

#: (field placeholder, TOML value, the field and the value as the message must show them)
BAD = [
    ("Mv", '"2000"', "train.vehicle.Mv", "'2000'"), ("Mv", "true", "train.vehicle.Mv", "true"),
    ("Mv", "1e12", "train.vehicle.Mv", "1000000000000.0"),
    ("free_vibration", '"abc"', "run.free_vibration", "'abc'"), ("entry", '"x"', "run.entry", "'x'"),
    ("entry", "nan", "run.entry", "nan"), ("amplitude", '"big"', "irregularity.amplitude", "'big'"),
    ("phase", '"x"', "irregularity.phase", "'x'"), ("phase", "nan", "irregularity.phase", "nan"),
    ("phase", "inf", "irregularity.phase", "inf"), ("phase", "-inf", "irregularity.phase", "-inf"),
    ("deck_x", '"5"', "deck_x", "'5'"), ("modes", "[1, 2, 3]", "damping.modes", "[1, 2, 3]"),
    ("zeta", '"0.02"', "damping.zeta", "'0.02'"), ("zeta", "0.9", "damping.zeta", "0.9"),
]


def _write(tmp_path, **over):  # noqa: ANN001, ANN202
    p = tmp_path / "bad.toml"
    p.write_text(BASE.format(**{**GOOD, **over}), encoding="utf-8")
    return p


def test_the_good_file_runs(tmp_path) -> None:  # noqa: ANN001
    assert main(["run", str(_write(tmp_path)), "--no-plots", "--out", str(tmp_path / "o")]) == 0


@pytest.mark.parametrize(("key", "value", "field", "shown"), BAD)
def test_a_bad_value_is_one_line_naming_file_field_and_value(tmp_path, capsys, key, value, field, shown) -> None:  # noqa: ANN001, E501
    p = _write(tmp_path, **{key: value})
    assert main(["run", str(p), "--no-plots", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert str(p) in err and field in err
    assert f"got {shown}" in err


def test_moving_force_loads_must_be_numbers(tmp_path, capsys) -> None:  # noqa: ANN001
    p = tmp_path / "l.toml"
    p.write_text('[structure]\nname = "lou_beam"\n[train]\nloads = ["a"]\n[run]\nspeed = 30.0\ndt = 0.01\n')
    assert main(["run", str(p), "--no-plots", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert str(p) in err and "train.loads[0]" in err and "'a'" in err


def test_a_non_utf8_file_is_named(tmp_path, capsys) -> None:  # noqa: ANN001
    p = tmp_path / "latin1.toml"
    p.write_bytes('name = "Brücke"\n'.encode("latin-1"))
    assert main(["run", str(p), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert str(p) in err and "UTF-8" in err and "line 1" in err


def test_a_failed_simulation_is_one_line(monkeypatch, tmp_path, capsys) -> None:  # noqa: ANN001
    import scenarios.cli.run as run_cli
    from fe_frame.errors import SimulationError

    def fail(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise SimulationError("scenario 't': non-finite state at step 3")

    monkeypatch.setattr(run_cli, "simulate", fail)
    assert main(["run", str(_write(tmp_path)), "--no-plots", "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "simulation failed" in err and "step 3" in err


# --- class 5: sizes refused before any work ---------------------------------------------------

def test_a_tiny_element_size_is_refused_with_the_dof_count() -> None:
    text = BASE.format(**GOOD).replace('name = "lou_beam"', 'name = "table_4_2_viaduct_3_bay"\nelement_size = 1e-4')
    with pytest.raises(ValueError, match=r"element_size = 0.0001 m gives \d+ elements \((\d+) DOFs\)") as e:
        parse_scenario(text.replace("deck_x = 16.0", "deck_x = 1.0"), source="big.toml")
    n_dofs = int(e.value.args[0].split("(")[1].split()[0])
    assert n_dofs > MAX_DOFS and "big.toml" in str(e.value)


def test_a_million_cars_are_refused_with_the_axle_count() -> None:
    text = BASE.format(**GOOD).replace("mw = 100.0 }", "mw = 100.0, length = 10.0 }").replace(
        "[run]", "count = 1000000\n[run]")
    with pytest.raises(ValueError, match=f"1000000 wheels/axles .*more than the {MAX_WHEELS}"):
        parse_scenario(text, source="long.toml")


# --- the fuzz: a valid Scenario or a ValueError naming the field -------------------------------

BASE_MAP = {
    "name": "fuzz",
    "structure": {"name": "lou_beam"},
    "train": {"vehicle": {"type": "SprungMass", "Mv": 2000.0, "kv": 1.6e6, "mw": 100.0, "cv": 0.0}},
    "run": {"speed": 30.0, "dt": 0.005, "free_vibration": 0.5, "entry": 0.0, "n_modes": 3},
    "damping": {"type": "rayleigh", "zeta": 0.02, "modes": [1, 2]},
    "irregularity": {"type": "sinusoid", "amplitude": 1e-3, "wavelength": 5.0, "phase": 0.0},
    "outputs": [{"name": "mid", "deck_x": 16.0}],
}
#: Every leaf of the schema the fuzz replaces: (path, the name the message must hold).
LEAVES = [
    (("name",), "name"), (("structure", "name"), "name"), (("structure", "element_size"), "element_size"),
    (("train", "vehicle", "Mv"), "Mv"), (("train", "vehicle", "kv"), "kv"), (("train", "vehicle", "mw"), "mw"),
    (("train", "vehicle", "cv"), "cv"), (("train", "count"), "count"),
    (("run", "speed"), "speed"), (("run", "dt"), "dt"), (("run", "free_vibration"), "free_vibration"),
    (("run", "entry"), "entry"), (("run", "n_modes"), "n_modes"), (("run", "integrator"), "integrator"),
    (("run", "t_end"), "t_end"), (("run", "max_frequency_hz"), "max_frequency_hz"),
    (("damping", "zeta"), "zeta"), (("damping", "modes"), "modes"), (("damping", "type"), "type"),
    (("irregularity", "amplitude"), "amplitude"), (("irregularity", "wavelength"), "wavelength"),
    (("irregularity", "phase"), "phase"), (("outputs", 0, "deck_x"), "deck_x"),
    (("outputs", 0, "name"), "name"), (("outputs", 0, "direction"), "direction"),
]
VALUES = st.one_of(
    st.booleans(), st.integers(-10**7, 10**7), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6), st.lists(st.one_of(st.integers(-3, 5), st.text(max_size=2)), max_size=4),
    st.sampled_from(["newmark", "wilson", "rayleigh", "modal", "vertical", "horizontal", "lou_beam"]),
)


@settings(max_examples=120, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(leaf=st.sampled_from(LEAVES), value=VALUES)
def test_fuzz_one_field_gives_a_scenario_or_a_message_naming_it(leaf, value) -> None:  # noqa: ANN001
    path, name = leaf
    data = copy.deepcopy(BASE_MAP)
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    try:
        sc = scenario_from_mapping(data)
    except ValueError as exc:
        assert name in str(exc), f"{path} = {value!r}: {exc}"
        return
    assert math.isfinite(sc.speed) and sc.dt > 0 and sc.free_vibration >= 0 and sc.entry <= 0
