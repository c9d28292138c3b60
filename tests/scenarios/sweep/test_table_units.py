"""sweep.csv carries the units of sweep.nc in its headers; speed_kmh is an axis; moving forces carry no
constant contact-force columns; [run] record_every thins the kept histories; vsi run's file options."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from scenarios import parse_sweep, run_sweep
from scenarios.cli.main import main
from scenarios.sweep.cf_attrs import cf_attrs
from scenarios.sweep.store import read_case
from scenarios.sweep.table import read_rows
from tests.conftest import frame_sweep_toml


@pytest.fixture(scope="module")
def kmh_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    text = frame_sweep_toml("kmh", "speed_kmh = [144.0, 180.0]", forces=2,
                            options='histories = ["p1.displacement"]\nspectrum_bins = 8')
    text = text.replace("free_vibration = 0.05\n", "free_vibration = 0.05\nrecord_every = 4\n")
    out = tmp_path_factory.mktemp("units") / "out"
    assert run_sweep(parse_sweep(text), out, workers=1, progress=False).n_ok == 2
    return out


def test_every_numeric_header_carries_the_unit_of_sweep_nc(kmh_sweep: Path) -> None:
    with open(kmh_sweep / "sweep.csv", encoding="utf-8") as fh:
        head = next(csv.reader(fh))
    with xr.open_dataset(kmh_sweep / "sweep.nc", engine="scipy") as ds:
        for h in head:
            name, _, unit = h.partition(" [")
            units = (ds[name].attrs if name in ds.variables else cf_attrs(name)).get("units")
            assert (unit[:-1] if unit else None) == units, h
    assert "speed_kmh [km/h]" in head and "p1.dmf [1]" in head and "case_id" in head and "backend_run" in head
    rows = read_rows(kmh_sweep / "sweep.csv")  # read back by name, units off
    assert [float(r["speed_kmh"]) for r in rows] == [144.0, 180.0]


def test_speed_kmh_is_an_axis_in_km_h(kmh_sweep: Path) -> None:
    rows = read_rows(kmh_sweep / "sweep.csv")
    # 144 km/h = 40 m/s: the speed parameter Sv = πV/(ω₂L) of the case is that of 40 m/s.
    sv = [float(r["Sv"]) for r in rows]
    assert sv[1] / sv[0] == pytest.approx(180.0 / 144.0, rel=1e-12)
    speeds = read_rows(kmh_sweep / "speeds.csv")
    assert float(speeds[0]["speed_at_max_dmf"]) in (pytest.approx(40.0), pytest.approx(50.0))  # m/s
    with pytest.raises(ValueError, match=r"give speed \[m/s\] or speed_kmh \[km/h\], not both"):
        parse_sweep(frame_sweep_toml("both", "speed_kmh = [144.0]\nspeed = [40.0]"))
    with pytest.raises(ValueError, match=r"sweep.speed_kmh\[1\] = 900.0: .*speed"):
        parse_sweep(frame_sweep_toml("fast", "speed_kmh = [144.0, 900.0]"))


def test_moving_forces_carry_no_constant_contact_force_columns(kmh_sweep: Path) -> None:
    head = list(read_rows(kmh_sweep / "sweep.csv")[0])
    assert not [h for h in head if "contact_force" in h]
    assert "signed" in cf_attrs("p1.static_m")["long_name"]


def test_record_every_thins_the_kept_histories(kmh_sweep: Path) -> None:
    row = read_rows(kmh_sweep / "sweep.csv")[0]
    rec = read_case(kmh_sweep, row["case_id"], arrays=True)
    t = rec["arrays"]["t"]
    assert t[0] == 0.0 and np.diff(t) == pytest.approx(4 * 5e-4) and t.size == int(float(row["n_steps"])) // 4 + 1


SCENARIO = """
name = "small"
[structure]
kind = "simply_supported_beam"
length = 10.0
element_size = 1.0
[structure.section]
E = 2.0e11
A = 0.02
I = 1.0e-4
m = 500.0
[train]
loads = [1e4]
[run]
speed = 20.0
dt = 0.002
free_vibration = 0.1
[[outputs]]
name = "mid"
deck_x = 5.0
"""


def test_vsi_run_record_every_and_format(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "s.toml"
    f.write_text(SCENARIO)
    assert main(["run", str(f), "--backend", "modal", "--out", str(tmp_path / "a"), "--no-plots",
                 "--record-every", "5", "--format", "netcdf"]) == 0
    assert "histories.nc" in capsys.readouterr().out
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    with xr.open_dataset(tmp_path / "a" / "histories.nc", engine="scipy") as ds:
        assert ds.t.size == summary["n_steps"] // 5 + 1 and float(ds.t[1]) == pytest.approx(5 * 0.002)
    f.write_text(SCENARIO.replace("free_vibration = 0.1", "free_vibration = 0.1\nrecord_every = 2"))
    assert main(["run", str(f), "--backend", "modal", "--out", str(tmp_path / "b"), "--no-plots"]) == 0
    with open(tmp_path / "b" / "histories.csv", encoding="utf-8") as fh:
        assert len(list(csv.reader(fh))) - 1 == summary["n_steps"] // 2 + 1
    assert main(["run", str(f), "--out", str(tmp_path / "c"), "--record-every", "0"]) == 2
    assert "--record-every must be an integer >= 1, got 0" in capsys.readouterr().err
    if importlib.util.find_spec("pyarrow") is None:  # refused before the run, naming what it needs
        assert main(["run", str(f), "--out", str(tmp_path / "d"), "--format", "parquet"]) == 2
        assert "pip install 'frame-vsi[parquet]'" in capsys.readouterr().err and not (tmp_path / "d").exists()
