"""sweep.nc explains itself: CF units and long_name on every variable and coordinate; cases/index.csv
names the axis values of every stored case."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from scenarios.cli.main import main
from scenarios.sweep.cf_attrs import cf_attrs
from scenarios.sweep.store import batch_file
from scenarios.sweep.table import read_rows

#: Two 2-axle cars over a cracked 3-bay viaduct, 2 speeds × 2 crack depths, with spectra and
#: kept histories: every kind of column the case row writes (peaks, DMF, FFT, comfort).
SWEEP = """
name = "cars_sweep"
[structure]
name = "table_4_2_viaduct_3_bay"
[[structure.cracks]]
point = 11
depth_ratio = 0.3
[train]
vehicle = "yang1999_car"
count = 2
[run]
speed = 10.0
dt = 0.005
free_vibration = 0.5
[[outputs]]
name = "bay1_mid"
deck_x = 15.0
[sweep]
speed = [30.0, 50.0]
crack_depth = [0.1, 0.3]
[sweep.options]
histories = ["bay1_mid.displacement"]
spectrum_bins = 20
"""


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("attrs")
    f = d / "sweep.toml"
    f.write_text(SWEEP)
    assert main(["sweep", str(f), "--out", str(d / "out"), "--workers", "1", "--no-progress"]) == 0
    return d / "out"


def test_every_variable_and_coordinate_has_units_and_long_name(sweep_dir: Path) -> None:
    with xr.open_dataset(sweep_dir / "sweep.nc", engine="scipy") as ds:
        names = [*ds.data_vars, *ds.coords]
        assert {"spectrum", "frequency", "speed", "crack_depth", "bay1_mid.dmf", "comfort.a_max_m_s2"} <= set(names)
        for name in names:
            attrs = ds[name].attrs
            assert attrs.get("long_name"), name
            if np.issubdtype(ds[name].dtype, np.number):
                assert attrs.get("units"), f"{name} has no units"
            else:  # text: no units in CF
                assert "units" not in attrs, name
        assert ds["speed"].attrs["units"] == "m/s"
        assert ds["crack_depth"].attrs["units"] == "1"
        assert ds["car1.body.theta.acceleration"].attrs["units"] == "rad/s^2"
        assert ds["car1.wheel1.contact_force.min"].attrs["units"] == "N"
        assert ds["f2_hz"].attrs == {"units": "Hz", "long_name": "natural frequency of mode 2 (mode 2 of the first "
                                                           "case, followed across the sweep by its shape)"}


def test_an_unknown_column_gets_a_long_name_but_no_invented_unit() -> None:
    assert cf_attrs("some.new_figure") == {"long_name": "some.new_figure"}


def test_cases_index_gives_the_axis_values_of_every_stored_case(sweep_dir: Path) -> None:
    rows = read_rows(sweep_dir / "cases" / "index.csv")
    assert [(float(r["speed"]), float(r["crack_depth"])) for r in rows] == [(30.0, 0.1), (30.0, 0.3), (50.0, 0.1),
                                                                         (50.0, 0.3)]
    for r in rows:
        assert r["status"] == "ok" and batch_file(sweep_dir, r["case_id"]).exists()


def test_lines_break_across_unsampled_stretches() -> None:
    from scenarios.plotting.sweep_maps import break_gaps, quantity_label

    x, y = break_gaps(np.array([10.0, 20.0, 30.0, 80.0, 90.0]), np.arange(5.0))
    assert np.isnan(x[3]) and np.isnan(y[3]) and x.size == 6
    assert quantity_label("bay1_mid.dmf") == "dynamic magnification factor at bay1_mid [-]"
    assert quantity_label("p1.acceleration") == "peak |acceleration| of p1 [m/s²]"  # drawn; sweep.nc says m/s^2
    assert quantity_label("p1.displacement") == "peak |displacement| of p1 [mm]"
