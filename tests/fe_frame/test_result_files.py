"""The files of a result: a unit in every CSV header, per-channel units in xarray, thinned histories and formats.

A hand-made `Result` (no solver): one vertical point, a car body's bounce and pitch, one wheel,
so that every kind of channel and unit appears, and the numbers are known.
"""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from fe_frame.result_tables import column_unit, header, split_header
from fe_frame.results import Result

N_T = 11


def small_result() -> Result:
    t = np.linspace(0.0, 1.0, N_T)
    z = np.vstack([np.sin(t), 0.1 * np.cos(t)])  # car1.body.y [m], car1.body.theta [rad]
    return Result(t=t, point_names=("mid",), displacement=-1e-3 * np.sin(np.pi * t)[None, :],
                  velocity=np.cos(t)[None, :], acceleration=np.sin(3 * t)[None, :],
                  vehicle_dof_names=("car1.body.y", "car1.body.theta"), vehicle_displacement=z,
                  vehicle_velocity=2 * z, vehicle_acceleration=3 * z, wheel_names=("car1.wheel1",),
                  wheel_x=(10 * t)[None, :], contact_force=(5e4 + t)[None, :], t_leave=0.6)


def _rows(path: Path) -> list[list[str]]:
    with open(path, encoding="utf-8") as fh:
        return list(csv.reader(fh))


def test_every_histories_column_is_headed_with_its_unit(tmp_path: Path) -> None:
    r = small_result()
    head = _rows(r.write(tmp_path) / "histories.csv")[0]
    assert head[:2] == ["t [s]", "mid.displacement [m]"]
    assert "car1.body.theta.velocity [rad/s]" in head and "car1.body.y.acceleration [m/s^2]" in head
    assert "car1.wheel1.x [m]" in head and "car1.wheel1.contact_force [N]" in head
    # One unit table: the header's unit is column_unit's for every column, and split_header reads it back.
    assert [split_header(h) for h in head] == [(c, column_unit(c)) for c in r.columns()]
    assert split_header(header("status", None)) == ("status", None)


def test_xarray_units_are_per_channel_rotations_in_rad(tmp_path: Path) -> None:
    ds = small_result().to_xarray()
    assert {v: ds[v].attrs["units"] for v in ds.data_vars if v.startswith("vehicle_")} == {
        "vehicle_displacement": "m", "vehicle_velocity": "m/s", "vehicle_acceleration": "m/s^2",
        "vehicle_rotation": "rad", "vehicle_angular_velocity": "rad/s", "vehicle_angular_acceleration": "rad/s^2"}
    assert list(ds.vehicle_rotation_dof.values) == ["car1.body.theta"]
    np.testing.assert_array_equal(ds.vehicle_angular_velocity.sel(vehicle_rotation_dof="car1.body.theta"),
                                  0.2 * np.cos(np.linspace(0.0, 1.0, N_T)))


def test_record_every_thins_the_file_not_the_peaks(tmp_path: Path) -> None:
    r = small_result()
    d = r.write(tmp_path, record_every=3)
    rows = _rows(d / "histories.csv")
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(data[:, 0], r.t[::3])  # t = 0, 0.3, 0.6, 0.9
    summary = json.loads((d / "summary.json").read_text())
    assert summary["histories"] == {"file": "histories.csv", "format": "csv", "record_every": 3}
    # The peaks are those of every step: |sin(3t)| peaks at t = 0.5 (sampled), not at a thinned sample.
    assert summary["peaks"]["mid.acceleration"] == pytest.approx(float(np.max(np.abs(np.sin(3 * r.t)))), rel=1e-15)
    assert summary["peaks"]["mid.acceleration"] > float(np.max(np.abs(data[:, 3])))
    with pytest.raises(ValueError, match="record_every must be an integer >= 1, got 0"):
        r.write(tmp_path / "bad", record_every=0)


def test_netcdf_histories_read_back(tmp_path: Path) -> None:
    r = small_result()
    d = r.write(tmp_path, format="netcdf", record_every=2)
    with xr.open_dataset(d / "histories.nc", engine="scipy") as ds:
        np.testing.assert_array_equal(ds.t, r.t[::2])
        np.testing.assert_array_equal(ds.displacement.sel(point="mid"), r.displacement[0, ::2])
        assert ds.vehicle_angular_acceleration.attrs["units"] == "rad/s^2"
    assert json.loads((d / "summary.json").read_text())["histories"]["file"] == "histories.nc"


def test_parquet_is_written_with_pyarrow_or_refused_naming_it(tmp_path: Path) -> None:
    r = small_result()
    if importlib.util.find_spec("pyarrow") is None:
        with pytest.raises(ValueError, match=r"format 'parquet' needs pyarrow: pip install 'frame-vsi\[parquet\]'"):
            r.write(tmp_path, format="parquet")
        assert not (tmp_path / "summary.json").exists()  # refused before anything is written
        return
    import pandas as pd

    df = pd.read_parquet(r.write(tmp_path, format="parquet") / "histories.parquet")
    assert list(df.columns)[:2] == ["t [s]", "mid.displacement [m]"]
    np.testing.assert_array_equal(df["car1.wheel1.contact_force [N]"], r.contact_force[0])


def test_an_unknown_format_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="format must be one of csv, netcdf, parquet, got 'xlsx'"):
        small_result().write(tmp_path, format="xlsx")
