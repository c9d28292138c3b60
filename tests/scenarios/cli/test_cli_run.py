"""`vsi run` end to end on a small scenario, through the CLI entry point."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from scenarios.cli.main import main

SCENARIO = """
name = "small"
[structure]
name = "neves_beam"
[train]
vehicle = "neves_sprung_mass"
count = 2
[run]
speed_kmh = 100.0
dt = 0.002
free_vibration = 0.2
[[outputs]]
name = "mid"
deck_x = 12.5
"""


def test_vsi_run_writes_histories_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO)
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out), "--no-plots"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["metadata"]["backend"] == "reference"
    assert summary["metadata"]["scenario"] == "small"
    with open(out / "histories.csv") as fh:
        rows = list(csv.reader(fh))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t [s]" and "mid.displacement [m]" in header and "car1.wheel.contact_force [N]" in header
    mid = data[:, header.index("mid.displacement [m]")]
    # The CSV holds what summary.json calls the peak.
    assert summary["peaks"]["mid.displacement"] == pytest.approx(np.abs(mid).max(), rel=1e-12)
    # Two 5750 kg bodies on a 25 m beam deflect it by millimetres, downward.
    assert 1e-3 < -mid.min() < 1e-2
    assert "small: reference back end" in capsys.readouterr().out


def test_vsi_run_bad_file_is_reported(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(SCENARIO.replace("dt = 0.002", "dt = 0.5"))
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "dt = 0.5 s" in err and "small" in err


def test_vsi_run_unknown_builtin(capsys: pytest.CaptureFixture) -> None:
    assert main(["run", "--builtin", "nope"]) == 2
    assert "--builtin 'nope' is unknown" in capsys.readouterr().err
