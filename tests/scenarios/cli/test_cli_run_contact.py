"""`vsi run` with free wheels: the wheel-unloading report, and the reference back end refusing them."""

from __future__ import annotations

import json
from dataclasses import replace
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


WAVES = '[irregularity]\ntype = "sinusoid"\namplitude = 2e-3\nwavelength = 1.0\n'


def _run(tmp_path: Path, text: str, *extra: str) -> tuple[int, dict | None]:
    f = tmp_path / "s.toml"
    f.write_text(text)
    out = tmp_path / "out"
    code = main(["run", str(f), "--backend", "exudyn", "--out", str(out), "--no-plots", *extra])
    return code, json.loads((out / "summary.json").read_text()) if code == 0 else None


def test_longest_flight_and_total_time_in_the_air_are_reported_apart(tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture) -> None:
    """Two landed flights of the one wheel (a third is open at the end): the longest (46 ms) is not the total (65 ms).

    Both are recomputed here from the flight intervals of summary.json, the console line from them.
    """
    code, s = _run(tmp_path, SCENARIO + WAVES)
    assert code == 0
    u = s["wheel_unloading"]
    flights = [(a, b) for a, b in u["wheels"][0]["flights_s"] if b is not None]
    durations = [b - a for a, b in flights]
    assert len(durations) >= 2 and max(durations) < 0.9 * sum(durations)
    assert u["longest_flight"]["duration_s"] == pytest.approx(max(durations), rel=1e-12)
    assert u["longest_flight"]["lift_off_s"] == pytest.approx(flights[durations.index(max(durations))][0])
    assert u["most_time_in_air"]["flight_time_s"] == pytest.approx(sum(durations), rel=1e-12)
    assert u["wheels"][0]["longest_flight_s"] == pytest.approx(max(durations), rel=1e-12)
    text = capsys.readouterr().out
    assert f"longest single flight {max(durations) * 1e3:.2f} ms (car1.wheel" in text
    assert f"{sum(durations) * 1e3:.2f} ms in total over {len(flights)} landed flights" in text


def test_a_flying_wheel_is_a_loss_of_contact(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Under Hertz contact the force is zero in flight, never negative: loss of contact is the first sample at 0."""
    code, s = _run(tmp_path, SCENARIO + WAVES)
    assert code == 0
    first_flight = s["wheel_unloading"]["wheels"][0]["flights_s"][0][0]
    (lost,) = s["loss_of_contact"]
    assert lost["wheel"] == "car1.wheel"
    assert 0.0 <= lost["t_s"] - first_flight <= 1e-4  # the first sample in the air, within one step of lift-off
    assert "LOSS OF CONTACT of 1 wheel(s), first car1.wheel" in capsys.readouterr().out


def test_hertz_contact_unresolved_by_the_step_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """dt = 5 ms for the 1 t wheel under 58.9 kN on C_H = 1e11: k = 1.5·C_H^{2/3}·W^{1/3}, f = √(k/m)/2π.

    The closed form gives f = 178 Hz, 1.1 steps of 5 ms per period: fewer than 2 are refused, naming dt, the
    wheel, its frequency and the step that resolves it (ω·dt ≤ 1).
    """
    W, m, C = 6000.0 * 9.81, 1000.0, 1e11
    k = 1.5 * C ** (2 / 3) * W ** (1 / 3)
    omega = (k / m) ** 0.5
    code, _ = _run(tmp_path, SCENARIO.replace("dt = 1e-4", "dt = 5e-3"))
    assert code == 2
    err = capsys.readouterr().err
    assert "Scenario.dt = 0.005 s does not resolve the wheels on their hertz contact springs" in err
    assert f"car1.wheel (m_w = 1000 kg on k = {k:.3g} N/m at 58.86 kN): {omega / (2 * 3.141592653589793):.4g} Hz" in err
    assert f"use dt <= {1 / omega:.3g} s" in err


def test_a_step_that_resolves_the_wheel_badly_is_warned_about(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """dt = 2 ms: ω·dt = 2.2, between the warning (1) and the refusal (π); the run goes on and says so."""
    code, s = _run(tmp_path, SCENARIO.replace("dt = 1e-4", "dt = 2e-3"))
    assert code == 0
    warnings = s["metadata"]["plausibility"]["warnings"]
    assert any("does not resolve the wheels on their contact springs at the static load" in w for w in warnings)
    assert "WARNING: wheel_over_a_step: dt = 0.002 s does not resolve" in capsys.readouterr().err


def test_verify_step_compares_the_landing_forces_at_dt_and_dt_half(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture) -> None:
    """At dt = 0.8 ms the landings (3.3 MN) stiffen the Hertz spring to 350 Hz, 3.6 steps per period: the run warns,
    and --verify-step reruns at 0.4 ms and warns that the largest landing force moved by more than 2 %.

    The comparison is checked against the two runs made here independently of the command.
    """
    from fe_frame.post.wheel_unloading import contact_summary
    from fe_frame.vehicles.train import train_matrices
    from scenarios.backends import simulate
    from scenarios.files.scenario_file import parse_scenario

    text = SCENARIO.replace("dt = 1e-4", "dt = 8e-4") + WAVES
    code, s = _run(tmp_path, text, "--verify-step")
    assert code == 0
    sc = parse_scenario(text)
    landing = []
    for dt in (8e-4, 4e-4):
        r = simulate(replace(sc, dt=dt), "exudyn")
        landing.append(contact_summary(r, train_matrices(sc.train).static_loads, 1.5)["max_landing_force_N"])
    check = s["step_check"]
    assert check["peaks_dt"]["wheels.max_landing_force"] == pytest.approx(landing[0], rel=1e-9)
    assert check["peaks_dt_half"]["wheels.max_landing_force"] == pytest.approx(landing[1], rel=1e-9)
    change = abs(landing[1] - landing[0]) / landing[1]
    assert check["relative_changes"]["wheels.max_landing_force"] == pytest.approx(change, rel=1e-9)
    assert change > 0.02 and not check["converged"]
    err = capsys.readouterr().err
    assert "the largest contact force stiffens the contact spring" in err
    assert f"halving dt = 0.0008 s changes wheels.max_landing_force by {100 * change:.1f} %" in err
