"""`vsi run` with free wheels: the wheel-unloading report, and the reference back end refusing them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scenarios.cli.main import main

#: A 1 t wheel under a 5 t body on the rigid approach track, 20 m before the Neves beam.
SCENARIO = """
name = "wheel_over_a_step"
[structure]
name = "neves_beam"
[train.vehicle]
type = "SprungMass"
Mv = 5000.0
kv = 1e6
mw = 1000.0
[run]
speed = 40.0
dt = 1e-4
entry = -20.0
t_end = 0.1
n_modes = 3
[contact]
model = "hertz"
coefficient = 1e11
"""


def test_vsi_run_reports_flights(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Scenario files know sinusoids only: 2 mm over λ = 1 m at 40 m/s throws the wheel off.

    Rail acceleration a·(2πV/λ)² = 126 g ≫ W/m_w = 6 g: the wheel flies on every wave.
    """
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO + '[irregularity]\ntype = "sinusoid"\namplitude = 2e-3\nwavelength = 1.0\n')
    out = tmp_path / "out"
    assert main(["run", str(f), "--backend", "exudyn", "--out", str(out), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "wheel unloading (hertz contact): max ΔQ/Q0 = 1.000 (car1.wheel)" in text
    assert "max landing force" in text
    s = json.loads((out / "summary.json").read_text())
    assert s["contact_model"] == "hertz" and s["metadata"]["contact"] == "penalty-hertz"
    u = s["wheel_unloading"]
    assert u["max_unloading"] == pytest.approx(1.0) and u["n_flights"] >= 3
    w = u["wheels"][0]
    assert w["static_load_N"] == pytest.approx(6000 * 9.81)
    assert all(b is None or b > a for a, b in w["flights_s"])
    assert s["peaks"]["car1.wheel.contact_force.min"] == 0.0  # unilateral: exactly zero in flight


def test_reference_back_end_refuses_hertz_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO)
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "contact model 'hertz' is not run by the reference back end" in err and "--backend exudyn" in err
