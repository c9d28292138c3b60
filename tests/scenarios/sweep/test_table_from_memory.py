"""The sweep table written from the records as the engine stores them equals the table read back from the store.

The engine fills `TableColumns` batch by batch and writes ``sweep.csv`` / ``sweep.nc`` without reading
its batch files again; `write_table` without columns reads them back (`collect`). Both must give the
same files, whatever order the records come in, and the CSV writer that formats a column at a time
must write the bytes of the row-by-row writer it replaces (kept here as the reference).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import frame_sweep_toml

from fe_frame.result_tables import header
from scenarios import parse_sweep, run_sweep
from scenarios.sweep.cf_attrs import cf_attrs
from scenarios.sweep.store import scan
from scenarios.sweep.table import _write_csv, collect, read_table, write_table
from scenarios.sweep.table_columns import TableColumns

SWEEP = frame_sweep_toml("memory", "speed = [40.0, 55.0]\nspacing = [0.5, 1.0]", forces=2,
                         options="spectrum_bins = 8")


def _row_by_row_csv(cols: dict[str, np.ndarray]) -> str:
    """The table CSV as it was written before: one row at a time, each cell formatted on its own."""

    def fmt(v: object) -> object:
        if isinstance(v, float):
            return "" if math.isnan(v) else repr(v)
        return v

    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    names = list(cols)
    w.writerow([header(k, cf_attrs(k).get("units")) for k in names])
    for i in range(len(cols["case_id"])):
        w.writerow([fmt(cols[k][i].item() if isinstance(cols[k][i], np.generic) else cols[k][i]) for k in names])
    return fh.getvalue()


@pytest.fixture(scope="module")
def done(tmp_path_factory: pytest.TempPathFactory) -> tuple:
    sweep = parse_sweep(SWEEP)
    out = tmp_path_factory.mktemp("memory") / "s"
    assert run_sweep(sweep, out, workers=1, progress=False).n_ok == 4
    return sweep, out


def test_the_table_from_memory_is_the_table_read_back(done: tuple) -> None:
    sweep, out = done
    csv_mem = (out / "sweep.csv").read_bytes()
    nc_mem = read_table(out)
    write_table(sweep, out)  # the same table from the batch files
    assert (out / "sweep.csv").read_bytes() == csv_mem
    nc_store = read_table(out)
    assert list(nc_store.variables) == list(nc_mem.variables)
    for k in nc_mem.variables:
        np.testing.assert_array_equal(nc_store[k].values, nc_mem[k].values, err_msg=str(k))


def test_records_in_any_order_and_a_replaced_record_give_the_grid_order_columns(done: tuple) -> None:
    sweep, out = done
    ref_cols, ref_spectra = collect(sweep, out)
    stored, _ = scan(out)
    records = [dict(e.record) for e in stored.values()]
    table = TableColumns(sweep)
    first = dict(records[0], status="error", error="an older failure", row={"only.in.the.old": 1.0})
    table.add(first)  # replaced below: none of it stays (the column, the error)
    spectra = dict(zip((c.case_id for c in sweep.cases()), ref_spectra))
    for rec in reversed(records):  # completion order, not grid order
        table.add(rec, spectra[rec["case_id"]])
    cols, got_spectra = table.columns()
    assert list(cols) == list(ref_cols)
    for k in ref_cols:
        np.testing.assert_array_equal(cols[k], ref_cols[k], err_msg=k)
    np.testing.assert_array_equal(got_spectra, ref_spectra)


def test_the_column_writer_writes_the_row_by_row_writers_bytes(done: tuple, tmp_path: Path) -> None:
    sweep, out = done
    cols, _ = collect(sweep, out)
    cols = dict(cols)
    n = len(cols["case_id"])
    # Every kind of cell: NaN, ±0, inf, integers, text needing quotes, an empty text.
    cols["edge [m]"] = np.array([math.nan, -0.0, math.inf, 1e-300][:n])
    cols["count"] = np.arange(n, dtype=np.int64)
    cols["note"] = np.array(['with "quotes", and a comma', "", "plain", "line\nbreak"][:n], dtype=object)
    _write_csv(tmp_path / "t.csv", cols)
    assert (tmp_path / "t.csv").read_bytes().decode("utf-8") == _row_by_row_csv(cols)
