"""The case store of a sweep folder: the records of each finished task in one batch file.

A task of the sweep engine runs a batch of cases; its records go to ``cases/<batch_id>.jsonl``
(JSON Lines: a header naming the batch and its case ids, then one record per case) and their
kept arrays to ``cases/<batch_id>.npz`` (members ``<case_id>/<name>.npy``). ``batch_id`` hashes the
case ids. Both are written atomically (`fe_frame.io_safety.write_file`: a temporary file renamed
into place), the archive first, so a batch file that exists marks its cases done. A few hundred
cases per file: a sweep of 10⁴ cases writes tens of files, not 2·10⁴.

Reading (`scan`) checks every record against the case it is read for
(`scenarios.sweep.record_checks`): a batch file or archive that does not read back whole (a disk
that filled up, a copy cut short), a record that is not what it claims (another case's record, other
parameters, a row of the wrong kind, a spectrum of the wrong length, arrays too large) marks its
cases "damaged": the engine recomputes them and the table reports them. Only regular files are read
(a link or a FIFO is damage, never followed or waited on). A case stored more than once (a retried
failure, a recomputed damage) reads as its newest sound record. ``software_version`` identifies the
code that wrote a folder.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from fe_frame.io_safety import check_target, make_folder, read_regular, write_file, write_text
from scenarios.sweep import record_checks
from scenarios.sweep.lock import LOCK_NAME, sweep_lock
from scenarios.sweep.record_checks import DAMAGED, ERROR, OK, check_record, jsonable, member_name

__all__ = ["DAMAGED", "ERROR", "LOCK_NAME", "OK", "Stored", "batch_file", "load_arrays", "load_arrays_of", "read_case",
           "scan", "set_aside", "software_version", "stored_status", "sweep_lock", "write_batch"]

#: First key of a batch file's header line, with the format's version.
FORMAT = "vsi_sweep_batch"
VERSION = 1
#: A batch file larger than this [bytes] is not read (a few hundred rows of peaks are a few MB).
MAX_BATCH_BYTES = 512 * 2**20


@lru_cache(maxsize=1)
def software_version() -> dict[str, str]:
    """Installed ``frame-vsi`` version (importlib.metadata) and the git commit of the source, if any.

    Asked once per process (two ``git`` calls): every table and manifest of a command carries it.
    """
    try:
        version = metadata.version("frame-vsi")
    except metadata.PackageNotFoundError:
        version = "not installed"
    info = {"frame_vsi": version}
    root = Path(__file__).resolve().parents[2]
    try:
        proc = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=False)
        if proc.returncode == 0:
            info["git_commit"] = proc.stdout.strip()
            dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=10, check=False)
            info["git_dirty"] = "yes" if dirty.stdout.strip() else "no"
    except (OSError, subprocess.SubprocessError):
        pass  # no git: the package version alone identifies the software
    return info


# --- writing -----------------------------------------------------------------------------


def batch_id(case_ids: Iterable[str]) -> str:
    """16 hex digits naming the batch of ``case_ids`` (in their order)."""
    return hashlib.sha256("\n".join(case_ids).encode()).hexdigest()[:16]


def write_batch(out: Path, records: list[dict[str, Any]]) -> Path:
    """Store the records of one task: arrays in ``<batch_id>.npz`` first, then ``<batch_id>.jsonl``.

    Both are written by `fe_frame.io_safety.write_file` (temporary file renamed into place; a
    link in ``cases/``, or ``cases/`` itself a link, is refused). Returns the batch file.
    """
    ids = [r["case_id"] for r in records]
    path = Path(out) / "cases" / f"{batch_id(ids)}.jsonl"
    make_folder(path.parent)
    arrays = {member_name(r["case_id"], k)[: -len(".npy")]: np.asarray(v)
              for r in records for k, v in (r.get("arrays") or {}).items()}
    if arrays:
        write_file(path.with_suffix(".npz"), lambda fh: np.savez(fh, **arrays))
    lines = [json.dumps({FORMAT: VERSION, "batch": path.stem, "cases": ids})]
    for r in records:
        meta = {k: v for k, v in r.items() if k != "arrays"}
        meta["arrays"] = sorted(r.get("arrays") or {})
        lines.append(json.dumps(jsonable(meta), allow_nan=True))
    write_text(path, "\n".join(lines) + "\n")
    return path


# --- reading -----------------------------------------------------------------------------


@dataclass
class Stored:
    """A case as the store holds it.

    Attributes
    ----------
    record : dict
        Its record (`scenarios.sweep.case`: case_id, params, status, error, wall_time_s, row,
        array names), or ``{"case_id", "status": "damaged", "error": why, "row": {}}``.
    batch : Path or None
        Its batch file (None: damage found before any file was attributed to it).
    """

    record: dict[str, Any]
    batch: Path | None

    @property
    def status(self) -> str:
        return str(self.record["status"])


def scan(out: Path, cases: Mapping[str, Mapping[str, Any] | None] | None = None, *,
         spectrum_bins: int | None = None) -> tuple[dict[str, Stored], list[tuple[Path, str]]]:
    """Every case stored in sweep folder ``out``, checked; and the damage no case can be named for.

    Parameters
    ----------
    cases : mapping case_id -> params (or None: parameters not checked), optional
        The cases asked for; records of other cases (a narrowed range) are passed over. None:
        every record, parameters unchecked.
    spectrum_bins : int, optional
        The length a kept spectrum must have.

    Returns
    -------
    stored : dict case_id -> Stored
        Per case its newest sound record, else why it is damaged.
    unattributed : list of (Path, str)
        (file, why) for batch files whose cases cannot be told from the file (cut before its
        header line ended, not a batch file, a copy of another batch's file): their cases count as
        not stored, and the damage is still reported.
    """
    folder = Path(out) / "cases"
    stored: dict[str, Stored] = {}
    unattributed: list[tuple[Path, str]] = []
    if not folder.is_dir():
        return stored, unattributed
    files = []
    for p in folder.glob("*.jsonl"):
        try:
            files.append((os.lstat(p).st_mtime_ns, p.name, p))
        except FileNotFoundError:
            continue
    for _, _, path in sorted(files):  # oldest first: a newer sound record replaces an older one
        damage = _read_batch(path, cases, spectrum_bins, stored)
        if damage is not None:
            unattributed.append((path, damage))
    return stored, unattributed


def _read_batch(path: Path, cases: Mapping[str, Any] | None, bins: int | None,
                stored: dict[str, Stored]) -> str | None:
    """Read one batch file into ``stored``; returns damage that names no case (None otherwise)."""
    try:
        lines = read_regular(path, limit=MAX_BATCH_BYTES).decode("utf-8").split("\n")
        header = json.loads(lines[0])
    except (ValueError, UnicodeDecodeError, OSError) as exc:  # JSONDecodeError is a ValueError
        return f"does not read back ({type(exc).__name__}: {exc})"
    ids = header.get("cases") if isinstance(header, dict) and header.get(FORMAT) == VERSION else None
    if not isinstance(ids, list) or not all(isinstance(i, str) for i in ids):
        return "holds no batch header (a file vsi did not write?)"
    wanted = [i for i in ids if cases is None or i in cases]
    if header.get("batch") != path.stem or batch_id(ids) != path.stem:
        why = f"holds batch {header.get('batch')!r}, not {path.stem!r} (a copy of another batch's file?)"
        for cid in wanted:
            _keep(stored, cid, Stored(_damaged(cid, f"{path.name} {why}"), path))
        return why
    records: dict[str, Any] = {}
    broken: list[str] = []
    for k, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        try:
            if len(line) > record_checks.MAX_RECORD_BYTES:
                raise ValueError(f"{len(line)} bytes, more than {record_checks.MAX_RECORD_BYTES}")
            rec = json.loads(line)
        except ValueError as exc:
            broken.append(f"line {k} does not read back ({type(exc).__name__}: {exc})")
            continue
        cid = rec.get("case_id") if isinstance(rec, dict) else None
        if cid in records:
            broken.append(f"line {k} holds case {cid!r} a second time (a copy of another case's record?)")
        elif cid in ids:
            records[cid] = rec
        else:
            broken.append(f"line {k} holds case {cid!r}, not one of its batch's cases")
    archive = _Archive(path.with_suffix(".npz"), len(ids))
    try:
        for cid in wanted:
            rec = records.get(cid)
            if rec is None:
                why = "holds no record of it" + (f" ({'; '.join(broken)})" if broken else "")
                _keep(stored, cid, Stored(_damaged(cid, f"{path.name} {why}"), path))
                continue
            why = check_record(rec, cid, params=None if cases is None else cases[cid])
            if why is None and rec["arrays"]:
                why = archive.damage(cid, rec["arrays"], bins)
                where = archive.path.name
            else:
                where = path.name
            _keep(stored, cid, Stored(rec if why is None else _damaged(cid, f"{where} {why}"), path))
    finally:
        archive.close()
    return None


def _keep(stored: dict[str, Stored], case_id: str, entry: Stored) -> None:
    old = stored.get(case_id)
    if old is None or entry.status != DAMAGED or old.status == DAMAGED:
        stored[case_id] = entry


class _Archive:
    """A batch's ``.npz``, opened and checked once for all its records."""

    def __init__(self, path: Path, n_cases: int) -> None:
        self.path = path
        self.n_cases = max(1, n_cases)
        self._zf: zipfile.ZipFile | None = None
        self._why: str | None = None
        self._opened = False
        self._index: dict[str, dict[str, zipfile.ZipInfo]] = {}

    def open(self) -> zipfile.ZipFile | str:
        if not self._opened:
            self._opened = True
            try:
                check_target(self.path)
                if not self.path.exists():
                    self._why = "does not exist"
                else:
                    self._zf = zipfile.ZipFile(self.path)
                    total = sum(i.file_size for i in self._zf.infolist())
                    most = self.n_cases * record_checks.MAX_ARRAY_BYTES
                    if total > most:  # before any member is decompressed (a zip bomb)
                        self._why = (f"unpacks to {total} bytes, more than the {self.n_cases} × "
                                     f"{record_checks.MAX_ARRAY_BYTES} its {self.n_cases} case(s) may keep")
                    else:
                        self._why = record_checks.archive_damage(self._zf)
                        self._index = record_checks.archive_index(self._zf)
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as exc:
                self._why = f"does not read back ({type(exc).__name__}: {exc})"
        return self._why if self._why is not None or self._zf is None else self._zf

    def damage(self, case_id: str, names: list[str], bins: int | None) -> str | None:
        zf = self.open()
        if isinstance(zf, str):
            return zf
        try:
            return record_checks.check_arrays(zf, case_id, names, spectrum_bins=bins,
                                              members=self._index.get(case_id, {}))
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            return f"does not read back ({type(exc).__name__}: {exc})"

    def close(self) -> None:
        if self._zf is not None:
            self._zf.close()


def set_aside(path: Path) -> None:
    """Rename a damaged batch file and its archive to ``<name>.damaged`` (kept for a look, no longer read),
    so that its recomputed cases can take the name again."""
    for p in (path, path.with_suffix(".npz")):
        if os.path.lexists(p):
            os.replace(p, p.with_name(p.name + ".damaged"))


def load_arrays(entry: Stored) -> dict[str, np.ndarray]:
    """The kept arrays of a sound stored case (read from its batch archive)."""
    return load_arrays_of([entry]).get(entry.record["case_id"], {})


def load_arrays_of(entries: Iterable[Stored]) -> dict[str, dict[str, np.ndarray]]:
    """Case id → kept arrays of sound stored cases, each batch archive opened once."""
    by_batch: dict[Path, list[Stored]] = {}
    for e in entries:
        if e.batch is not None and e.record.get("arrays"):
            by_batch.setdefault(e.batch, []).append(e)
    out: dict[str, dict[str, np.ndarray]] = {}
    for batch, group in by_batch.items():
        with zipfile.ZipFile(batch.with_suffix(".npz")) as zf:
            for e in group:
                out[e.record["case_id"]] = record_checks.read_arrays(zf, e.record["case_id"], e.record["arrays"])
    return out


def read_case(out: Path, case_id: str, *, arrays: bool = False, params: Mapping[str, Any] | None = None,
              spectrum_bins: int | None = None) -> dict[str, Any] | None:
    """The stored record of ``case_id`` (with its arrays if asked), or None if it is not stored.

    A damaged case (`scan`) gives ``{"case_id", "status": "damaged", "error": why}``.
    """
    stored, _ = scan(out, {case_id: params}, spectrum_bins=spectrum_bins)
    entry = stored.get(case_id)
    if entry is None:
        return None
    rec = dict(entry.record)
    if arrays and rec["status"] != DAMAGED:
        try:
            rec["arrays"] = load_arrays(entry)
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            return _damaged(case_id, f"{entry.batch.with_suffix('.npz').name} does not read back "
                                     f"({type(exc).__name__}: {exc})")
    return rec


def batch_file(out: Path, case_id: str) -> Path | None:
    """The batch file holding the stored record of ``case_id`` (None if it is not stored)."""
    stored, _ = scan(out, {case_id: None})
    entry = stored.get(case_id)
    return None if entry is None else entry.batch


def stored_status(out: Path, case_id: str, *, params: Mapping[str, Any] | None = None,
                  spectrum_bins: int | None = None) -> str | None:
    """"ok", "error", "damaged" or None (not stored); the checks of `scan`, the arrays not loaded."""
    rec = read_case(out, case_id, params=params, spectrum_bins=spectrum_bins)
    return None if rec is None else rec.get("status")


def _damaged(case_id: str, why: str) -> dict[str, Any]:
    return {"case_id": case_id, "status": DAMAGED, "error": why, "row": {}}

