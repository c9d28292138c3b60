"""The case store of a sweep folder: one JSON file (+ ``.npz`` of kept arrays) per case.

A case file is written atomically (a temporary file renamed into place), arrays first, so a
``cases/<case_id>.json`` that exists marks a finished case. ``software_version`` identifies the
code that wrote a folder.
"""

from __future__ import annotations

import fcntl
import json
import os
import stat
import subprocess
import zipfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from fe_frame.io_safety import check_target, make_folder, read_regular, write_file, write_text

#: Status values of a stored case ("damaged": its files exist but do not read back whole).
OK, ERROR, DAMAGED = "ok", "error", "damaged"

#: The lock file of a sweep folder, holding the PID of the process that runs the sweep.
LOCK_NAME = ".vsi-sweep.lock"

#: Keys of a case row that hold text (`scenarios.sweep.case.case_row`); every other value is a number or null.
TEXT_KEYS = ("backend_run", "comfort.worst")
#: Suffixes of text row keys: the comfort level of each car body.
TEXT_SUFFIXES = (".comfort",)

#: A case's JSON record larger than this [bytes] is not read: a row of peaks is a few tens of kB.
MAX_RECORD_BYTES = 16 * 2**20
#: A case's ``.npz`` unpacking to more than this [bytes] is not read: 20 kept histories of 10⁶ steps are 160 MB.
MAX_ARRAY_BYTES = 2**30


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


def write_case(out: Path, record: dict[str, Any]) -> None:
    """Store one case record: arrays in ``<id>.npz`` first, then ``<id>.json`` (its presence marks it done).

    Both are written by `fe_frame.io_safety.write_file` (temporary file renamed into place; a
    link in ``cases/``, or ``cases/`` itself a link, is refused).
    """
    path = case_file(out, record["case_id"])
    make_folder(path.parent)
    arrays = record.get("arrays") or {}
    if arrays:
        write_file(path.with_suffix(".npz"), lambda fh: np.savez(fh, **{k: np.asarray(v) for k, v in arrays.items()}))
    meta = {k: v for k, v in record.items() if k != "arrays"}
    meta["arrays"] = sorted(arrays)
    write_text(path, json.dumps(_jsonable(meta), allow_nan=True))


def read_case(out: Path, case_id: str, *, arrays: bool = False, params: Mapping[str, Any] | None = None,
              spectrum_bins: int | None = None) -> dict[str, Any] | None:
    """The stored record of ``case_id`` (with its arrays if asked), or None if it is not stored.

    A case whose files do not read back whole (a disk that filled up, a copy cut short, an
    editor), or that are not what they claim (`check_record`, `check_arrays`: another case's
    file copied over, parameters other than the case's ``params``, a row value of the wrong
    kind, a spectrum of other than ``spectrum_bins`` values, arrays too large), gives
    ``{"case_id", "status": "damaged", "error": why}``: the engine recomputes it and the table
    shows it, rather than a silent "missing" or another case's numbers. Only regular files are
    read (a link or a FIFO is damage, never followed or waited on).
    """
    path = case_file(out, case_id)
    try:
        rec = json.loads(read_regular(path, limit=MAX_RECORD_BYTES).decode("utf-8"))
    except FileNotFoundError:
        return None
    except (ValueError, UnicodeDecodeError, OSError) as exc:  # JSONDecodeError is a ValueError
        return _damaged(case_id, f"{path.name} does not read back ({type(exc).__name__}: {exc})")
    why = check_record(rec, case_id, params=params)
    if why:
        return _damaged(case_id, f"{path.name} {why}")
    names = rec["arrays"]
    if names:
        npz = path.with_suffix(".npz")
        loaded = check_arrays(npz, names, spectrum_bins=spectrum_bins, load=arrays)
        if isinstance(loaded, str):
            return _damaged(case_id, f"{npz.name} {loaded}")
        if arrays:
            rec["arrays"] = loaded
    elif arrays:
        rec["arrays"] = {}
    return rec


def is_text_key(key: str) -> bool:
    """Whether row key ``key`` holds text (`scenarios.sweep.case.case_row`): the back end run and comfort levels."""
    return key in TEXT_KEYS or key.endswith(TEXT_SUFFIXES)


def check_record(rec: Any, case_id: str, *, params: Mapping[str, Any] | None = None) -> str | None:
    """Why the parsed case record ``rec`` is not the stored record of ``case_id`` (None if it is).

    It must be an object with status "ok" or "error", its own ``case_id`` (a copy of another
    case's file is not this case), the case's ``params`` when given, a ``row`` of numbers (or
    null) keyed by text, text only under `is_text_key`, and a list of array names.
    """
    if not isinstance(rec, dict) or rec.get("status") not in (OK, ERROR):
        return "holds no case record"
    if rec.get("case_id") != case_id:
        return f"holds case {rec.get('case_id')!r}, not {case_id!r} (a copy of another case's file?)"
    if params is not None and rec.get("params") != _jsonable(dict(params)):
        return f"holds the parameters {rec.get('params')!r}, the case has {_jsonable(dict(params))!r}"
    row = rec.get("row", {})
    if not isinstance(row, dict):
        return f"holds a row of type {type(row).__name__}, not an object of named values"
    for key, value in row.items():
        if is_text_key(key):
            if not (value is None or isinstance(value, str)):
                return f"holds row[{key!r}] = {value!r}, not a text"
        elif value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            return f"holds row[{key!r}] = {value!r}, not a number"
    if not (rec.get("error") is None or isinstance(rec["error"], str)):
        return f"holds error = {rec['error']!r}, not a text"
    wall = rec.get("wall_time_s", 0.0)
    if isinstance(wall, bool) or not isinstance(wall, (int, float)):
        return f"holds wall_time_s = {wall!r}, not a number"
    names = rec.setdefault("arrays", [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        return f"holds arrays = {names!r}, not a list of names"
    return None


def check_arrays(npz: Path, names: list[str], *, spectrum_bins: int | None = None,
                 load: bool = False) -> dict[str, np.ndarray] | str:
    """The arrays of ``npz`` (empty unless ``load``), or why they are not the ``names`` a record lists.

    The sizes are checked from the archive's directory and each array's header before any
    data is read (at most `MAX_ARRAY_BYTES` in all, plain numbers only, the data as long as
    its header says; ``spectrum`` of ``spectrum_bins`` values; the histories one length),
    then every member's checksum is verified without keeping it, and only with ``load`` are
    the arrays read.
    """
    try:
        check_target(npz)
        if not npz.exists():
            return "does not exist"
        with zipfile.ZipFile(npz) as zf:
            members = {i.filename: i for i in zf.infolist()}
            held = sorted(m[: -len(".npy")] for m in members if m.endswith(".npy"))
            if held != sorted(names) or len(members) != len(names):
                return f"holds {sorted(members)}, the record lists {sorted(names)}"
            total = sum(i.file_size for i in members.values())
            if total > MAX_ARRAY_BYTES:
                return f"unpacks to {total} bytes, more than the {MAX_ARRAY_BYTES} a case keeps"
            shapes = {}
            for name in names:
                info = members[f"{name}.npy"]
                with zf.open(info) as fh:
                    version = np.lib.format.read_magic(fh)
                    read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                                   else np.lib.format.read_array_header_2_0)
                    shape, _, dtype = read_header(fh)
                    header = fh.tell() if fh.seekable() else None
                if dtype.hasobject or dtype.kind not in "biuf":
                    return f"holds {name} of dtype {dtype}, not numbers"
                data = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
                if header is not None and header + data != info.file_size:
                    return f"holds {name} of shape {shape}, {data} bytes, but {info.file_size - header} stored"
                shapes[name] = shape
            bad = zf.testzip()
            if bad is not None:
                return f"has a damaged member {bad}"
            why = _array_shapes(shapes, spectrum_bins)
            if why:
                return why
            if not load:
                return {}
            with np.load(npz) as data:
                return {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as exc:
        return f"does not read back ({type(exc).__name__}: {exc})"


def _array_shapes(shapes: dict[str, tuple[int, ...]], spectrum_bins: int | None) -> str | None:
    spectrum = shapes.pop("spectrum", None)
    if spectrum is not None and spectrum_bins and spectrum != (spectrum_bins,):
        return f"holds a spectrum of shape {spectrum}, the sweep keeps {spectrum_bins} values"
    lengths = {s for s in shapes.values()}
    if any(len(s) != 1 for s in lengths) or len(lengths) > 1:
        return f"holds histories of shapes {sorted(lengths)}, not one length"
    return None


def _damaged(case_id: str, why: str) -> dict[str, Any]:
    return {"case_id": case_id, "status": DAMAGED, "error": why, "row": {}}


def stored_status(out: Path, case_id: str, *, params: Mapping[str, Any] | None = None,
                  spectrum_bins: int | None = None) -> str | None:
    """"ok", "error", "damaged" or None (not stored); the checks of `read_case`, the arrays not loaded."""
    rec = read_case(out, case_id, params=params, spectrum_bins=spectrum_bins)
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
    make_folder(path.parent)
    check_target(path)
    try:  # never through a link, never blocking on a FIFO
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644)
    except OSError as exc:
        check_target(path)  # a link put there since: refused by name
        raise OSError(exc.errno, f"cannot open {path}: {exc.strerror}") from exc
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError(f"{path} is not a regular file; remove it")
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
