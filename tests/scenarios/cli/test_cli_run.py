"""`vsi run` end to end on a small scenario, through the CLI entry point."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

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


def test_vsi_run_record_every_and_format(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--record-every N writes every N-th step (t = 0 first), [run] record_every the same from the file;
    --format netcdf writes histories.nc; parquet without pyarrow is refused before the run, naming the extra."""
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO)
    assert main(["run", str(f), "--out", str(tmp_path / "a"), "--no-plots", "--record-every", "5",
                 "--format", "netcdf"]) == 0
    assert "histories.nc" in capsys.readouterr().out
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    with xr.open_dataset(tmp_path / "a" / "histories.nc", engine="scipy") as ds:
        assert ds.t.size == summary["n_steps"] // 5 + 1 and float(ds.t[1]) == pytest.approx(5 * 0.002)
        # The peak of the summary is every step's, at least that of the thinned record.
        assert summary["peaks"]["mid.acceleration"] >= float(np.abs(ds.acceleration.sel(point="mid")).max())
    f.write_text(SCENARIO.replace("free_vibration = 0.2", "free_vibration = 0.2\nrecord_every = 2"))
    assert main(["run", str(f), "--out", str(tmp_path / "b"), "--no-plots"]) == 0
    with open(tmp_path / "b" / "histories.csv", encoding="utf-8") as fh:
        assert len(list(csv.reader(fh))) - 1 == summary["n_steps"] // 2 + 1
    assert main(["run", str(f), "--out", str(tmp_path / "c"), "--record-every", "0"]) == 2
    assert "--record-every must be an integer >= 1, got 0" in capsys.readouterr().err
    if importlib.util.find_spec("pyarrow") is None:
        assert main(["run", str(f), "--out", str(tmp_path / "d"), "--format", "parquet"]) == 2
        assert "pip install 'frame-vsi[parquet]'" in capsys.readouterr().err and not (tmp_path / "d").exists()


def test_vsi_run_bad_file_is_reported(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(SCENARIO.replace("dt = 0.002", "dt = 0.5"))
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "dt = 0.5 s" in err and "small" in err


def test_vsi_run_unknown_builtin(capsys: pytest.CaptureFixture) -> None:
    assert main(["run", "--builtin", "nope"]) == 2
    assert "--builtin 'nope' is unknown" in capsys.readouterr().err
