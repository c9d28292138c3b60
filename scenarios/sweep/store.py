"""The case store of a sweep folder: one JSON file (+ ``.npz`` of kept arrays) per case.

A case file is written atomically (a temporary file renamed into place), arrays first, so a
``cases/<case_id>.json`` that exists marks a finished case. ``software_version`` identifies the
code that wrote a folder.
"""

from __future__ import annotations

import json
import os
import subprocess
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

#: Status values of a stored case.
OK, ERROR = "ok", "error"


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
    """The stored record of ``case_id`` (with its arrays if asked), or None if it is not stored."""
    path = case_file(out, case_id)
    try:
        rec = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (json.JSONDecodeError, UnicodeDecodeError):
        return None  # a torn file cannot come from the atomic writer; treat as not done
    if arrays:
        rec["arrays"] = {}
        npz = path.with_suffix(".npz")
        if npz.exists():
            with np.load(npz) as data:
                rec["arrays"] = {k: data[k] for k in data.files}
    return rec


def stored_status(out: Path, case_id: str) -> str | None:
    """"ok", "error" or None (not stored)."""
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
