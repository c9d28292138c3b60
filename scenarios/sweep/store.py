"""The case store of a sweep folder: one JSON file (+ ``.npz`` of kept arrays) per case.

A case file is written atomically (a temporary file renamed into place), arrays first, so a
``cases/<case_id>.json`` that exists marks a finished case. ``software_version`` identifies the
code that wrote a folder.
"""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

#: Status values of a stored case ("damaged": its files exist but do not read back whole).
OK, ERROR, DAMAGED = "ok", "error", "damaged"

#: The lock file of a sweep folder, holding the PID of the process that runs the sweep.
LOCK_NAME = ".vsi-sweep.lock"


def software_version() -> dict[str, str]:
    """Installed ``frame-vsi`` version (importlib.metadata) and the git commit of the source, if any."""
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


# --- the case store -------------------------------------------------------------------


def case_file(out: Path, case_id: str) -> Path:
    """The JSON file of case ``case_id`` in sweep folder ``out``."""
    return Path(out) / "cases" / f"{case_id}.json"


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def write_case(out: Path, record: dict[str, Any]) -> None:
    """Store one case record: arrays in ``<id>.npz`` first, then ``<id>.json`` (its presence marks it done)."""
    path = case_file(out, record["case_id"])
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = record.get("arrays") or {}
    if arrays:
        npz = path.with_suffix(".npz")

        def save(p: Path) -> None:
            with open(p, "wb") as fh:
                np.savez(fh, **{k: np.asarray(v) for k, v in arrays.items()})

        atomic_write(npz, save)
    meta = {k: v for k, v in record.items() if k != "arrays"}
    meta["arrays"] = sorted(arrays)
    atomic_write(path, lambda p: p.write_text(json.dumps(_jsonable(meta), allow_nan=True)))


def read_case(out: Path, case_id: str, *, arrays: bool = False) -> dict[str, Any] | None:
    """The stored record of ``case_id`` (with its arrays if asked), or None if it is not stored.

    A case whose JSON or ``.npz`` does not read back whole (a disk that filled up, a copy cut
    short, an editor) gives ``{"case_id", "status": "damaged", "error": why}``: the engine
    recomputes it and the table shows it, rather than a silent "missing".
    """
    path = case_file(out, case_id)
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (json.JSONDecodeError, UnicodeDecodeError, OSError) as exc:
        return _damaged(case_id, f"{path.name} does not read back ({type(exc).__name__}: {exc})")
    if not isinstance(rec, dict) or rec.get("status") not in (OK, ERROR):
        return _damaged(case_id, f"{path.name} holds no case record")
    names = rec.get("arrays") or []
    if names:
        npz = path.with_suffix(".npz")
        try:
            with np.load(npz) as data:
                loaded = {k: data[k] for k in data.files}  # reads every array: a truncated one fails here
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            return _damaged(case_id, f"{npz.name} does not read back ({type(exc).__name__}: {exc})")
        if sorted(loaded) != sorted(names):
            return _damaged(case_id, f"{npz.name} holds {sorted(loaded)}, the record lists {sorted(names)}")
        if arrays:
            rec["arrays"] = loaded
    elif arrays:
        rec["arrays"] = {}
    return rec


def _damaged(case_id: str, why: str) -> dict[str, Any]:
    return {"case_id": case_id, "status": DAMAGED, "error": why, "row": {}}


def stored_status(out: Path, case_id: str) -> str | None:
    """"ok", "error", "damaged" or None (not stored)."""
    rec = read_case(out, case_id)
    return None if rec is None else rec.get("status")


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


@contextmanager
def sweep_lock(out: Path) -> Iterator[Path]:
    """Hold the advisory lock of sweep folder ``out`` while the block runs (fcntl, released by the OS on exit).

    Raises
    ------
    BlockingIOError
        If another process holds it: two sweeps on one folder would compute every case twice
        and race on the table. The message names that process's PID.
    """
    path = Path(out) / LOCK_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise BlockingIOError(
                f"{out} is in use by another vsi sweep (PID {holder}); wait for it to finish, or give another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield path
    finally:
        os.close(fd)  # closing releases the lock; the file stays (removing it would race a waiting process)
