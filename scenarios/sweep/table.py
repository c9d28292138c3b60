"""The sweep table: one row per case, as CSV and as a gridded NetCDF file, plus speed summaries.

Files written into the sweep folder by `write_table`:

* ``sweep.csv``: one row per case in grid order: ``case_id``, ``status``, the axis
  values, then every peak of `Result.peaks` (max |value| in SI units; contact forces
  ``.max``/``.min``) and the derived figures of `scenarios.sweep.case.case_row`, ``error`` last.
  Every numeric column is headed ``name [unit]`` with the unit of ``sweep.nc`` (`cf_attrs`; "1"
  for a pure number), text columns by their name alone; `read_rows` reads it back by name.
* ``sweep.nc``: the same numbers on the sweep's grid (NetCDF-3 via xarray): one
  dimension per axis with its values as coordinate, one variable per column (NaN / ""
  for failed cases), ``spectrum`` over (axes..., frequency) when spectra are kept;
  attributes ``scenario_toml`` (the sweep file), ``software`` (JSON: version, git commit),
  ``constants`` and ``options`` (JSON).
* ``speeds.csv`` (sweeps over speed): per combination of the other axes and DMF point,
  the speeds of the largest DMF peaks and troughs beside the critical speeds f·Lf/k and
  the cancellation speeds 2fL/(2i − 1) of the dominant free-vibration mode.
* ``mean_dmf.csv`` (sweeps over speed): the mean DMF over the speeds, eq. 2.19.
* ``cases/index.csv``: ``case_id``, ``status`` and the axis values (headed as in ``sweep.csv``) of every case,
  beside the batch files ``cases/<batch_id>.jsonl`` that hold them.

Every variable and coordinate of ``sweep.nc`` carries CF ``long_name`` and (numbers)
``units`` (`scenarios.sweep.cf_attrs`).

NetCDF rather than Parquet: a product sweep is a grid, and NetCDF keeps it one, with
labelled axes (``ds["p1.dmf"].sel(spacing=1.0)``), per-case spectra as one more
dimension, and the scenario and software version in the same self-describing file; it
is written by scipy's NetCDF-3 writer (no HDF5 or Arrow binaries) and read by xarray,
netCDF4, MATLAB, ncdump and ParaView alike.
"""

from __future__ import annotations

import csv
import io
import json
import math
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np

from fe_frame.io_safety import read_regular, write_bytes, write_file
from fe_frame.result_tables import header, split_header
from scenarios.files.sweep_file import SweepFile
from scenarios.files.sweep_params import SPEED_AXES, speed_axis
from scenarios.sweep.case import spectrum_f_max
from scenarios.sweep.cf_attrs import cf_attrs
from scenarios.sweep.mode_tracking import track_modes
from scenarios.sweep.post import compare_speeds, frequency_outliers
from scenarios.sweep.store import OK, scan, software_version
from scenarios.sweep.table_columns import TableColumns

#: A ``sweep.nc`` larger than this [bytes] is not read: a table of 10⁵ cases × 200 columns is 160 MB.
MAX_TABLE_BYTES = 2**31

#: Columns that lead every row, in this order (then the axes, the figures, and "error" last).
LEAD = ("case_id", "status")


def collect(sweep: SweepFile, out: Path) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
    """Read every stored case of ``sweep`` into columns (grid order) and the spectra (`TableColumns`).

    Returns
    -------
    columns : dict of str -> ndarray, shape (n_cases,)
        float64 for numbers (NaN where missing), object (str, "" where missing) otherwise.
        Cases not stored have status "missing".
    spectra : ndarray, shape (n_cases, spectrum_bins), or None
    """
    stored, _ = scan(out, {c.case_id: c.params for c in sweep.cases()}, spectrum_bins=sweep.options.spectrum_bins)
    table = TableColumns(sweep)
    table.add_stored(stored)
    return table.columns()


def write_table(sweep: SweepFile, out: str | Path, columns: TableColumns | None = None) -> dict[str, Any]:
    """Write ``sweep.csv``, ``sweep.nc`` and the speed summaries; returns their paths and counts.

    ``columns``: the cases' records as the engine stored them (default: read from the store, `collect`).
    """
    out = Path(out)
    cols, spectra = collect(sweep, out) if columns is None else columns.columns()
    cols = track_modes(sweep, cols)  # f<k>_hz: one physical mode along every axis
    status = cols["status"]
    paths: dict[str, Any] = {"n_ok": int(np.sum(status == OK)), "n_failed": int(np.sum(status == "error")),
                             "n_missing": int(np.sum(status == "missing"))}
    paths["csv"] = _write_csv(out / "sweep.csv", cols)
    paths["netcdf"] = _write_netcdf(out / "sweep.nc", sweep, cols, spectra)
    if (out / "cases").is_dir():
        # The batch files are named by a hash; this index says which axis values each case has.
        paths["index"] = _write_csv(out / "cases" / "index.csv",
                                    {k: cols[k] for k in (*LEAD, *sweep.axis_names)})
    if speed_axis(sweep.axis_names):
        paths["speeds"] = _write_rows(out / "speeds.csv", speed_summary(sweep, cols))
        paths["mean_dmf"] = _write_rows(out / "mean_dmf.csv", mean_dmf_summary(sweep, cols))
    return paths


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return v


def _cells(col: np.ndarray) -> list[Any]:
    """The CSV cells of one column: floats in their shortest round-trip form (`repr`), "" for NaN."""
    if col.dtype.kind == "f":
        return [repr(v) if v == v else "" for v in col.tolist()]  # v != v: NaN
    if col.dtype.kind in "iub":
        return col.tolist()
    return [_fmt(v.item() if isinstance(v, np.generic) else v) for v in col.tolist()]


def _write_csv(path: Path, cols: dict[str, np.ndarray]) -> Path:
    """``cols`` as a CSV, headed ``name [unit]``: formatted a column at a time, written in one call."""
    names = list(cols)
    rows = list(zip(*(_cells(cols[k]) for k in names)))

    def write(fh) -> None:  # noqa: ANN001
        w = csv.writer(fh)
        w.writerow([header(k, cf_attrs(k).get("units")) for k in names])
        w.writerows(rows)

    return write_file(path, write, text=True)


def _write_rows(path: Path, rows: list[dict[str, Any]]) -> Path:
    names: list[str] = []
    for r in rows:
        names += [k for k in r if k not in names]

    def write(fh) -> None:  # noqa: ANN001
        w = csv.DictWriter(fh, fieldnames=names)
        w.writeheader()
        for r in rows:
            w.writerow({k: _fmt(v) for k, v in r.items()})

    return write_file(path, write, text=True)


def _write_netcdf(path: Path, sweep: SweepFile, cols: dict[str, np.ndarray], spectra: np.ndarray | None) -> Path:
    import xarray as xr

    if sweep.axes:
        dims = sweep.axis_names
        shape = sweep.shape
        coords: dict[str, Any] = {a.name: list(a.values) for a in sweep.axes}
    else:
        dims, shape, coords = ("case",), (1,), {"case": [0]}
    data = {}
    for k, v in cols.items():
        if k in sweep.axis_names:
            continue
        data[k] = (dims, v.reshape(shape))
    if spectra is not None:

        f = np.linspace(0.0, spectrum_f_max(sweep), spectra.shape[1])
        coords["frequency"] = f
        data["spectrum"] = ((*dims, "frequency"), spectra.reshape(*shape, f.size))
    ds = xr.Dataset(data, coords=coords)
    for name in (*ds.data_vars, *ds.coords):
        ds[name].attrs.update(cf_attrs(str(name)) if name != "case" else {"long_name": "case number"})
    ds.attrs.update({
        "title": f"sweep {sweep.scenario.name}",
        "scenario_toml": sweep.text,
        "software": json.dumps(software_version()),
        "constants": json.dumps(sweep.constants),
        "options": json.dumps({k: (list(v) if isinstance(v, tuple) else v)
                               for k, v in sweep.options.__dict__.items()}),
        "axes": json.dumps(list(sweep.axis_names)),
    })
    return write_bytes(path, bytes(ds.to_netcdf(engine="scipy")))


def _groups(sweep: SweepFile) -> tuple[int, list[tuple[dict[str, Any], np.ndarray]]]:
    """(speed axis position, [(other-axis values, flat case indices along speed)]) in grid order; the speed axis
    is ``speed`` or ``speed_kmh``."""
    names = sweep.axis_names
    ks = names.index(speed_axis(names))
    shape = sweep.shape
    flat = np.arange(sweep.n_cases).reshape(shape)
    others = [i for i in range(len(names)) if i != ks]
    groups = []
    for o in product(*(range(shape[i]) for i in others)):
        index: list[Any] = [0] * len(names)
        for i, v in zip(others, o):
            index[i] = v
        index[ks] = slice(None)
        params = {names[i]: sweep.axes[i].values[v] for i, v in zip(others, o)}
        groups.append((params, flat[tuple(index)]))
    return ks, groups


def _dmf_points(cols: dict[str, np.ndarray]) -> list[str]:
    return [k[: -len(".dmf")] for k in cols if k.endswith(".dmf")]


def speed_summary(sweep: SweepFile, cols: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """Critical / cancellation speeds beside the numerical DMF peaks and troughs (rows of ``speeds.csv``).

    Every speed of ``speeds.csv`` is in m/s, also for a sweep over ``speed_kmh``.

    The mode is the one the free vibration's FFT identifies at the largest DMF of the
    group (mode 2, as the thesis, where the FFT is not available); ``fft_outliers`` names the
    speeds whose dominant free-vibration mode is another (`scenarios.sweep.post.frequency_outliers`).
    """
    ks, groups = _groups(sweep)
    axis = sweep.axes[ks]
    speeds = np.asarray(axis.values, dtype=float) * SPEED_AXES[axis.name]  # [m/s] whatever the axis's unit
    rows = []
    for params, idx in groups:
        for p in _dmf_points(cols):
            y = cols[f"{p}.dmf"][idx].astype(float)
            if not np.any(np.isfinite(y)):
                continue
            best = idx[int(np.nanargmax(y))]
            mode = cols.get("fft.mode", np.full(len(cols["case_id"]), np.nan))[best]
            f = cols.get("fft.mode_frequency_hz", np.full(len(cols["case_id"]), np.nan))[best]
            if not np.isfinite(f):
                mode, f = 2, cols["f2_hz"][best]
            cmp = compare_speeds(speeds, y, frequency_hz=float(f), spacing=float(cols["Lf_m"][best]),
                                 span=float(cols["span_m"][best]))
            row: dict[str, Any] = dict(params)
            row.update({"point": p, "mode": int(mode), "f_hz": float(f), "Lf_m": cmp.spacing, "L_m": cmp.span,
                        "max_dmf": float(np.nanmax(y)), "speed_at_max_dmf": float(speeds[int(np.nanargmax(y))])})
            nan = np.full(len(cols["case_id"]), np.nan)
            row["fft_outliers"] = frequency_outliers(speeds, cols.get("fft.frequency_hz", nan)[idx].astype(float),
                                                     cols.get("fft.mode", nan)[idx].astype(float))
            for j, (v, d) in enumerate(cmp.peaks, 1):
                row[f"peak{j}_speed"], row[f"peak{j}_dmf"] = v, d
            for j, (v, d) in enumerate(cmp.troughs, 1):
                row[f"trough{j}_speed"], row[f"trough{j}_dmf"] = v, d
            for j, v in enumerate(cmp.critical, 1):
                row[f"critical_k{j}"] = float(v)
            for j, v in enumerate(cmp.cancellation, 1):
                row[f"cancellation_i{j}"] = float(v)
            rows.append(row)
    return rows


def mean_dmf_summary(sweep: SweepFile, cols: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """Mean DMF over the swept speeds, eq. 2.19, per combination of the other axes and DMF point.

    The mean is over the cases that finished; ``n_speeds`` says how many that was.
    """
    from fe_frame.post.passage_measures import mean_dmf

    _, groups = _groups(sweep)
    rows = []
    for params, idx in groups:
        for p in _dmf_points(cols):
            y = cols[f"{p}.dmf"][idx].astype(float)
            ok = np.isfinite(y)
            if not np.any(ok):
                continue
            row: dict[str, Any] = dict(params)
            row.update({"point": p, "Lf_over_L": float(np.nanmean(cols["Lf_over_L"][idx])),
                        "mean_dmf": float(mean_dmf(y[ok])), "n_speeds": int(ok.sum())})
            rows.append(row)
    return rows


def read_table(out: str | Path):  # noqa: ANN201 (xarray is imported lazily)
    """The sweep table of folder ``out`` as an ``xarray.Dataset`` (from ``sweep.nc``)."""
    import xarray as xr

    path = Path(out) / "sweep.nc"
    try:
        data = read_regular(path, limit=MAX_TABLE_BYTES)
    except FileNotFoundError:
        raise ValueError(f"{path} does not exist: run `vsi sweep` into {out} first") from None
    try:
        with xr.open_dataset(io.BytesIO(data), engine="scipy") as ds:
            return ds.load()
    except Exception as exc:  # scipy's reader raises TypeError/ValueError/IndexError… on a damaged file
        raise ValueError(f"{path} does not read back ({type(exc).__name__}: {exc}); rerun `vsi sweep` into {out} "
                         "to write the table again") from None


def read_rows(path: str | Path) -> list[dict[str, str]]:
    """The rows of a table CSV (``sweep.csv``, ``cases/index.csv``) keyed by column name, the units of the
    headers (``"p1.dmf [1]"``) taken off: `cf_attrs` gives them."""
    text = read_regular(Path(path)).decode("utf-8")
    reader = csv.reader(io.StringIO(text))
    names = [split_header(h)[0] for h in next(reader, [])]
    return [dict(zip(names, r)) for r in reader]


def stored_case_ids(out: str | Path) -> list[str]:
    """Case ids stored in folder ``out`` (in no particular order)."""
    return sorted(p.stem for p in (Path(out) / "cases").glob("*.json"))

