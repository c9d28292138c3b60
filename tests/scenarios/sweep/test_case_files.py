"""Case records that parse but are not what they claim: each is reported damaged and recomputed.

The store checks every record of a batch file against the case it is read for
(`scenarios.sweep.record_checks.check_record`, `check_arrays`): its own id and parameters, a row of
numbers (text only for the back end and comfort levels), a spectrum of the sweep's length, arrays
whose sizes are checked before any is read, and regular files only.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import numpy as np
import pytest
from conftest import frame_sweep_toml

from scenarios import parse_sweep, run_sweep
from scenarios.sweep import record_checks
from scenarios.sweep.store import DAMAGED, batch_file, read_case, scan
from scenarios.sweep.table import read_rows, write_table

SWEEP = frame_sweep_toml("case_files", "speed = [40.0, 55.0, 70.0]", options="spectrum_bins = 8")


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
    """Apply ``change`` to the stored record of ``case_id`` in its batch file (an editor's work)."""
    path = batch_file(out, case_id)
    lines = path.read_text(encoding="utf-8").splitlines()
    for k, line in enumerate(lines[1:], start=1):
        rec = json.loads(line)
        if rec["case_id"] == case_id:
            change(rec)
            lines[k] = json.dumps(rec)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def test_a_copied_batch_file_is_damage_and_its_cases_are_recomputed(tmp_path: Path) -> None:
    """Two batches (a sweep widened by one speed); ``cp cases/A.jsonl cases/B.jsonl`` puts A's cases in B's place."""
    out = tmp_path / "s"
    run_sweep(parse_sweep(SWEEP.replace("[40.0, 55.0, 70.0]", "[40.0, 55.0]")), out, workers=1, progress=False)
    sweep = parse_sweep(SWEEP)
    assert run_sweep(sweep, out, workers=1, progress=False).n_run == 1
    before = _rows(out)
    a, b = (batch_file(out, c.case_id) for c in list(sweep.cases())[::2])
    assert a != b
    b.write_bytes(a.read_bytes())
    stored, unattributed = scan(out, {c.case_id: c.params for c in sweep.cases()})
    assert len(stored) == 2 and f"holds batch {a.stem!r}, not {b.stem!r}" in unattributed[0][1]
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 1 and b.name in s.damaged[0]
    after = _rows(out)
    assert after[2]["p1.displacement"] == before[2]["p1.displacement"] != before[0]["p1.displacement"]


def test_a_record_copied_over_another_cases_is_damage(done) -> None:  # noqa: ANN001
    sweep, out, cases, before = done
    a, b = cases[0], cases[2]
    path = batch_file(out, a.case_id)
    lines = path.read_text(encoding="utf-8").splitlines()
    ia, ib = (next(k for k, line in enumerate(lines) if f'"case_id": "{c.case_id}"' in line) for c in (a, b))
    lines[ib] = lines[ia]  # B's record replaced by A's
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    rec = read_case(out, b.case_id, params=b.params)
    assert rec["status"] == DAMAGED and f"holds case {a.case_id!r} a second time" in rec["error"]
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
    """Replace the arrays of ``case_id`` in its batch archive (the other cases' kept as they are)."""
    npz = batch_file(out, case_id).with_suffix(".npz")
    with np.load(npz) as data:
        members = {k: data[k] for k in data.files if not k.startswith(f"{case_id}/")}
    members.update({f"{case_id}/{k}": v for k, v in arrays.items()})
    with open(npz, "wb") as fh:
        (np.savez_compressed if compressed else np.savez)(fh, **members)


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
    assert batch_file(out, cases[0].case_id).with_suffix(".npz").stat().st_size < 50_000
    monkeypatch.setattr(record_checks, "MAX_ARRAY_BYTES", 2**20)

    def no_read(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        raise AssertionError("an archive that unpacks beyond the limit was decompressed")

    monkeypatch.setattr(record_checks, "read_arrays", no_read)
    monkeypatch.setattr(record_checks, "archive_damage", no_read)
    rec = read_case(out, cases[0].case_id, arrays=True)
    assert rec["status"] == DAMAGED and f"unpacks to {8 * 2**20 + 128 + 2 * (8 * 8 + 128)} bytes, more than the " \
        f"3 × {2**20}" in rec["error"]


def test_a_fifo_in_place_of_a_batch_file_does_not_block(done) -> None:  # noqa: ANN001
    sweep, out, cases, _ = done
    path = batch_file(out, cases[1].case_id)
    path.unlink()
    os.mkfifo(path)
    found: list = []
    reader = threading.Thread(target=lambda: found.append(scan(out)), daemon=True)
    reader.start()
    reader.join(timeout=10)
    assert not reader.is_alive(), "reading the FIFO blocked"
    stored, unattributed = found[0]
    assert not stored and "is a FIFO (named pipe), not a regular file" in unattributed[0][1]
    table = write_table(sweep, out)
    assert table["n_ok"] == 0 and table["n_missing"] == 3
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 3 and path.name in s.damaged[0]
