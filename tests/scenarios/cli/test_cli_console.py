"""What the console tells a user: speeds in both units, implausible speeds, the Exudyn mode cap,
both back ends side by side, whole descriptions, the named trains and the version."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import frame_sweep_toml

import fe_frame
from fe_frame.post.filters import lowpass
from fe_frame.vehicles.library import VEHICLE_NAMES
from scenarios.cli.compare import compare_results
from scenarios.cli.main import main
from scenarios.cli.notes import mode_cap_note, speed_warning
from scenarios.cli.run import builtin_names, description
from scenarios.data import BUILTIN_DIR

#: Two 2-axle cars over the 3-bay viaduct at dt = 0.01 s: the Exudyn mode selection wants
#: modes up to ~33 Hz but dt resolves 10 Hz, so it caps (about 2 s per back end).
CAPPED = """
name = "capped"
[structure]
name = "table_4_2_viaduct_3_bay"
[train]
vehicle = "yang1999_car"
count = 2
[run]
speed = {speed}
dt = 0.01
free_vibration = 0.5
[[outputs]]
name = "bay1_mid"
deck_x = 15.0
"""


def _file(tmp_path: Path, speed: float = 50.0) -> Path:
    f = tmp_path / "capped.toml"
    f.write_text(CAPPED.format(speed=speed))
    return f


def test_vsi_run_prints_the_speed_in_both_units_and_warns_on_km_h_given_as_m_s(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = _file(tmp_path)
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    cap = capsys.readouterr()
    assert "V = 50 m/s (180 km/h)" in cap.out
    assert "speed_kmh" not in cap.err
    f.write_text(CAPPED.format(speed=180.0))  # plausible as km/h, possible as m/s: run, with a warning
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    cap = capsys.readouterr()
    assert "V = 180 m/s (648 km/h)" in cap.out
    assert "run.speed = 180 m/s" in cap.err and "did you mean speed_kmh = 180?" in cap.err
    f.write_text(CAPPED.format(speed=300.0))  # beyond any railway (the speed range): refused, with the hint
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "run.speed must lie in (0, 200] [m/s], got 300.0" in err and "did you mean speed_kmh = 300.0?" in err


def test_speed_warning_threshold() -> None:
    assert speed_warning(150.0) is None
    assert "speed_kmh = 150.1" in speed_warning(150.1)


def test_vsi_run_on_exudyn_prints_the_mode_cap_and_compare_shows_what_it_costs(
        tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = _file(tmp_path)
    assert main(["run", str(f), "--backend", "exudyn", "--out", str(tmp_path / "x"), "--no-plots"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    # One sentence, said before the run, with this run's numbers: the step's limit, what the rule wanted
    # (1.94 f_EN, f_EN = 30 Hz) and the step that gives it, what was kept and its estimated errors.
    note = out[out.index("note: "):out.index("capped:")].strip()
    assert "dt = 10 ms resolves modes up to 10 Hz" in note and "the 58.2 Hz the automatic rule wanted" in note
    assert "use dt <= 1.72 ms" in note and "`vsi compare`" in note and note.count(". ") == 0
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    meta = summary["metadata"]
    assert meta["mode_selection_limited_by_time_step"] is True
    assert f"deck deflection {100 * meta['mode_selection_estimates']['deck_deflection']:.2g} %" in note
    # The deflection is estimated at a few per cent (measured below 0.3 %), the filtered deck acceleration at
    # tens: no single "estimated error 100 %" for a run whose deflections are right.
    assert meta["mode_selection_estimates"]["deck_deflection"] < 0.05 < meta["mode_selection_estimates"][
        "deck_acceleration"]

    js = tmp_path / "cmp.json"
    assert main(["compare", str(f), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "V = 50 m/s (180 km/h)" in out and "f_EN = 30 Hz" in out and "resolves modes up to 10 Hz" in out
    assert "vsi compare" not in out  # not told to run what it is running
    rows = {r["quantity"]: r for r in json.loads(js.read_text())["rows"]}
    defl, acc = rows["bay1_mid max |deflection|"], rows["bay1_mid max |acceleration| ≤ 30 Hz"]
    # The cap at 10 Hz costs the deflection little and the filtered deck acceleration much.
    assert abs(defl["difference"]) < 0.02 and acc["difference"] < -0.3
    assert f"{100 * acc['difference']:+.2f} %" in out
    assert defl["reference"] == pytest.approx(18.88, rel=0.01)  # [mm], as `vsi run` reports


def test_a_run_compared_with_itself_differs_by_nothing(tmp_path: Path) -> None:
    from scenarios.backends import simulate
    from scenarios.files.scenario_file import load_scenario

    r = simulate(load_scenario(_file(tmp_path)), "reference")
    rows = compare_results(r, r, 30.0)
    assert {row.unit for row in rows} == {"mm", "m/s²", "kN"}
    assert all(row.difference == 0.0 for row in rows)
    # The filtered row is the one EN filter applied to the history (a low-pass may raise a peak:
    # gain <= 1 bounds the spectrum, not the time history's maximum).
    raw, filt = (next(x for x in rows if x.quantity == q) for q in
                 ("bay1_mid max |acceleration|", "bay1_mid max |acceleration| ≤ 30 Hz"))
    dt = float(r.t[1] - r.t[0])
    assert raw.reference == pytest.approx(float(np.max(np.abs(r.acceleration[0]))), rel=1e-12)
    assert filt.reference == pytest.approx(float(np.max(np.abs(lowpass(r.acceleration[0], dt, 30.0)))), rel=1e-12)


def test_mode_cap_note_only_when_capped() -> None:
    from fe_frame.run_metadata import ModeSelectionInfo, RunMetadata

    def meta(dt: float, selection: ModeSelectionInfo | None) -> RunMetadata:
        return RunMetadata("exudyn-modal-5", "s", "generalized-alpha", dt, 50.0, 5, 0, 1, 100, 0.1, "constraint",
                           mode_selection=selection)

    assert mode_cap_note(meta(0.01, None)) is None
    assert mode_cap_note(meta(0.01, ModeSelectionInfo("rule", 0.01, False))) is None
    capped = ModeSelectionInfo("rule", 0.2, True, method="modal", estimates={"deck_deflection": 0.01,
                               "deck_acceleration": 0.2, "contact_force": float("nan")}, tolerance=0.005,
                               n_coordinates=5, max_frequency_hz=48.0, wanted_frequency_hz=80.0)
    note = mode_cap_note(meta(0.002, capped))
    assert note.startswith("note: dt = 2 ms resolves modes up to 50 Hz (10 steps per period)")
    assert "80 Hz the automatic rule wanted (dt <= 1.25 ms)" in note and "with 5 coordinates up to 48 Hz" in note
    assert "deck deflection 1 %, deck acceleration ≤ f_EN 20 % (tolerance 0.5 %)" in note
    assert "contact force" not in note  # NaN: the passage has no such quantity
    assert "`vsi compare`" in note and "`vsi compare`" not in mode_cap_note(meta(0.002, capped), in_compare=True)


def test_vsi_run_list_prints_whole_descriptions(capsys: pytest.CaptureFixture) -> None:
    assert main(["run", "--list"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    for name in builtin_names():
        text = description(BUILTIN_DIR / f"{name}.toml")
        assert text.endswith("."), f"{name}: the description should be whole sentences: {text!r}"
        assert f"{name} {text}" in out


def test_vsi_vehicles_lists_thesis_vehicles_hslm_and_real_trains(capsys: pytest.CaptureFixture) -> None:
    assert main(["vehicles"]) == 0
    out = capsys.readouterr().out
    for name in (*VEHICLE_NAMES, *(f"HSLM-A{k}" for k in range(1, 11)), "ICE3-coaches", "Manchester-8-axle-loads"):
        assert f"  {name} " in out, name
    # HSLM-A1: 18 coaches, D = 18 m, d = 2 m, P = 170 kN, 2N + 14 = 50 axles (EN 1991-2 Table 6.3).
    assert "HSLM-A1          18   18.0    2.0     170     50" in out


def test_vsi_version(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"vsi {fe_frame.__version__}"
    assert fe_frame.__version__[0].isdigit()


def test_vsi_sweep_header_gives_the_speed_range_in_both_units(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "sw.toml"
    f.write_text(frame_sweep_toml("two_speeds", "speed = [40.0, 60.0]", free_vibration=0.02))
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1", "--no-progress"]) == 0
    assert "V = 40 … 60 m/s (144 … 216 km/h, 2 speeds)" in capsys.readouterr().out
