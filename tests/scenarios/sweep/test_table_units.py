"""sweep.csv carries the units of sweep.nc in its headers; speed_kmh is an axis; moving forces carry no
constant contact-force columns; [run] record_every thins the kept histories."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from scenarios import parse_sweep, run_sweep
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
