"""Case files that parse but are not what they claim: each is reported damaged and recomputed.

The store checks every record against the case it is read for (`scenarios.sweep.store.check_record`,
`check_arrays`): its own id and parameters, a row of numbers (text only for the back end and comfort
levels), a spectrum of the sweep's length, arrays whose sizes are checked before any is read, and
regular files only.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import numpy as np
import pytest

from scenarios import parse_sweep, run_sweep
from scenarios.sweep import store
from scenarios.sweep.store import DAMAGED, case_file, read_case
from scenarios.sweep.table import read_rows, write_table

SWEEP = """
name = "case_files"
[structure]
name = "table_2_1_frame_1_bay"
[train]
loads = [50.0]
[run]
speed = 10.0
dt = 5e-4
free_vibration = 0.05
[[outputs]]
name = "p1"
point = 6
[sweep]
speed = [40.0, 55.0, 70.0]
[sweep.options]
spectrum_bins = 8
"""


def _rows(out: Path) -> list[dict[str, str]]:
    return read_rows(out / "sweep.csv")


@pytest.fixture()
def done(tmp_path: Path):  # noqa: ANN201
    sweep = parse_sweep(SWEEP)
    out = tmp_path / "s"
    assert run_sweep(sweep, out, workers=1, progress=False).n_ok == 3
    cases = list(sweep.cases())
    return sweep, out, cases, _rows(out)


def _edit(out: Path, case_id: str, change) -> None:  # noqa: ANN001
    path = case_file(out, case_id)
    rec = json.loads(path.read_text(encoding="utf-8"))
    change(rec)
    path.write_text(json.dumps(rec), encoding="utf-8")


def test_a_copied_case_file_is_damaged_and_recomputed(done) -> None:  # noqa: ANN001
    sweep, out, cases, before = done
    a, b = cases[0], cases[2]
    case_file(out, b.case_id).write_bytes(case_file(out, a.case_id).read_bytes())  # cp cases/A.json cases/B.json
    rec = read_case(out, b.case_id, params=b.params)
    assert rec["status"] == DAMAGED and f"holds case {a.case_id!r}, not {b.case_id!r}" in rec["error"]
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 1 and b.case_id in s.damaged[0]
    after = _rows(out)
    assert after[2]["p1.displacement"] == before[2]["p1.displacement"] != before[0]["p1.displacement"]


def test_parameters_other_than_the_cases_are_damage(done) -> None:  # noqa: ANN001
    sweep, out, cases, _ = done
    _edit(out, cases[1].case_id, lambda r: r["params"].update(speed=70.0))
    rec = read_case(out, cases[1].case_id, params=cases[1].params)
    assert rec["status"] == DAMAGED and "the parameters {'speed': 70.0}, the case has {'speed': 55.0}" in rec["error"]


@pytest.mark.parametrize(("change", "why"), [
    (lambda r: r.update(row="p1.displacement = 1"), "holds a row of type str"),
    (lambda r: r["row"].update({"p1.displacement": "large"}), "row['p1.displacement'] = 'large', not a number"),
    (lambda r: r["row"].update({"p1.dmf": [1.0, 2.0]}), "row['p1.dmf'] = [1.0, 2.0], not a number"),
    (lambda r: r["row"].update({"p1.dmf": True}), "row['p1.dmf'] = True, not a number"),
    (lambda r: r["row"].update({"backend_run": 3.0}), "row['backend_run'] = 3.0, not a text"),
    (lambda r: r.update(arrays="spectrum"), "holds arrays = 'spectrum', not a list of names"),
])
def test_a_row_of_the_wrong_kind_is_damage_and_the_table_is_still_written(done, change, why: str) -> None:  # noqa: ANN001
    sweep, out, cases, before = done
    _edit(out, cases[1].case_id, change)
    table = write_table(sweep, out)  # was a traceback or an unnamed ValueError, and no table
    rows = _rows(out)
    assert table["n_ok"] == 2 and rows[1]["status"] == DAMAGED and why in rows[1]["error"]
    assert rows[0]["p1.displacement"] == before[0]["p1.displacement"]
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 1 and s.n_ok == 3 and why in s.damaged[0]


def _rewrite_npz(out: Path, case_id: str, compressed: bool = False, **arrays: np.ndarray) -> None:
    npz = case_file(out, case_id).with_suffix(".npz")
    with open(npz, "wb") as fh:
        (np.savez_compressed if compressed else np.savez)(fh, **arrays)


def test_a_spectrum_of_the_wrong_length_is_damage(done) -> None:  # noqa: ANN001
    sweep, out, cases, _ = done
    _rewrite_npz(out, cases[0].case_id, spectrum=np.zeros(5))
    rec = read_case(out, cases[0].case_id, params=cases[0].params, spectrum_bins=8)
    assert rec["status"] == DAMAGED and "a spectrum of shape (5,), the sweep keeps 8 values" in rec["error"]
    assert write_table(sweep, out)["n_ok"] == 2  # was "could not broadcast input array from shape (5,)"


def test_an_archive_that_unpacks_too_large_is_refused_before_it_is_read(done, monkeypatch) -> None:  # noqa: ANN001
    """A zip bomb: 8 MB of zeros compress to a few kB. The limit is lowered to 1 MB so the test stays small."""
    sweep, out, cases, _ = done
    _rewrite_npz(out, cases[0].case_id, compressed=True, spectrum=np.zeros(2**20))
    assert case_file(out, cases[0].case_id).with_suffix(".npz").stat().st_size < 50_000
    monkeypatch.setattr(store, "MAX_ARRAY_BYTES", 2**20)

    def no_load(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        raise AssertionError("np.load called on an archive that unpacks beyond the limit")

    monkeypatch.setattr(store.np, "load", no_load)
    rec = read_case(out, cases[0].case_id, arrays=True)
    assert rec["status"] == DAMAGED and f"unpacks to {8 * 2**20 + 128} bytes, more than the {2**20}" in rec["error"]


def test_a_fifo_in_place_of_a_case_file_does_not_block(done) -> None:  # noqa: ANN001
    sweep, out, cases, _ = done
    path = case_file(out, cases[1].case_id)
    path.unlink()
    os.mkfifo(path)
    found: list[dict] = []
    reader = threading.Thread(target=lambda: found.append(read_case(out, cases[1].case_id)), daemon=True)
    reader.start()
    reader.join(timeout=10)
    assert not reader.is_alive(), "reading the FIFO blocked"
    assert found[0]["status"] == DAMAGED and "is a FIFO (named pipe), not a regular file" in found[0]["error"]
    table = write_table(sweep, out)
    assert table["n_ok"] == 2
