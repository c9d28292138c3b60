"""What a stored case record must be to be read back: its own identity and parameters, a row of numbers,
arrays whose sizes are checked before any is read.

A record that parses but is not what it claims (a record copied from another case, parameters other
than the case's, a row value of the wrong kind, a spectrum of the wrong length, an archive that would
unpack to gigabytes) is damage: the engine recomputes the case and the table reports it, rather than
a silent "missing" or another case's numbers (`scenarios.sweep.store`).
"""

from __future__ import annotations

import zipfile
from collections.abc import Mapping
from typing import IO, Any

import numpy as np

#: Status values of a stored case ("damaged": its files exist but do not read back whole).
OK, ERROR, DAMAGED = "ok", "error", "damaged"

#: Keys of a case row that hold text (`scenarios.sweep.case.case_row`); every other value is a number or null.
TEXT_KEYS = ("backend_run", "comfort.worst")
#: Suffixes of text row keys: the comfort level of each car body.
TEXT_SUFFIXES = (".comfort",)

#: A case's record (one line of its batch file) larger than this [bytes] is damage: a row of peaks is a few
#: tens of kB.
MAX_RECORD_BYTES = 16 * 2**20
#: A case's arrays unpacking to more than this [bytes] are not read: 20 kept histories of 10⁶ steps are 160 MB.
MAX_ARRAY_BYTES = 2**30


def jsonable(x: Any) -> Any:
    """``x`` with tuples as lists, numpy scalars as Python numbers and keys as text (the JSON of a record)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def is_text_key(key: str) -> bool:
    """Whether row key ``key`` holds text (`scenarios.sweep.case.case_row`): the back end run and comfort levels."""
    return key in TEXT_KEYS or key.endswith(TEXT_SUFFIXES)


def check_record(rec: Any, case_id: str, *, params: Mapping[str, Any] | None = None) -> str | None:
    """Why the parsed case record ``rec`` is not the stored record of ``case_id`` (None if it is).

    It must be an object with status "ok" or "error", its own ``case_id`` (a copy of another
    case's record is not this case), the case's ``params`` when given, a ``row`` of numbers (or
    null) keyed by text, text only under `is_text_key`, and a list of array names.
    """
    if not isinstance(rec, dict) or rec.get("status") not in (OK, ERROR):
        return "holds no case record"
    if rec.get("case_id") != case_id:
        return f"holds case {rec.get('case_id')!r}, not {case_id!r} (a copy of another case's record?)"
    if params is not None and rec.get("params") != jsonable(dict(params)):
        return f"holds the parameters {rec.get('params')!r}, the case has {jsonable(dict(params))!r}"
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


def member_name(case_id: str, name: str) -> str:
    """The member of a batch archive (``.npz``) that holds array ``name`` of case ``case_id``."""
    return f"{case_id}/{name}.npy"


def archive_index(zf: zipfile.ZipFile) -> dict[str, dict[str, zipfile.ZipInfo]]:
    """Case id → {member name without the case's prefix: its entry} of the batch archive ``zf``."""
    index: dict[str, dict[str, zipfile.ZipInfo]] = {}
    for info in zf.infolist():
        case_id, _, name = info.filename.partition("/")
        index.setdefault(case_id, {})[name] = info
    return index


def check_arrays(zf: zipfile.ZipFile, case_id: str, names: list[str], *,
                 spectrum_bins: int | None = None, members: dict[str, zipfile.ZipInfo] | None = None) -> str | None:
    """Why the members of ``case_id`` in the open batch archive ``zf`` are not the ``names`` its record lists.

    Checked from the archive's directory and each array's header before any data is read: the
    members are exactly ``names``, at most `MAX_ARRAY_BYTES` in all, plain numbers only, each as long
    as its header says; ``spectrum`` of ``spectrum_bins`` values; the histories of one length. (The
    checksums of the whole archive are verified once per archive, `archive_damage`.) ``members``: the
    case's entries of `archive_index`, when the caller has indexed the archive.
    """
    if members is None:
        members = archive_index(zf).get(case_id, {})
    held = sorted(m[: -len(".npy")] for m in members if m.endswith(".npy"))
    if held != sorted(names) or len(members) != len(names):
        return f"holds {sorted(members)} for it, the record lists {sorted(names)}"
    total = sum(i.file_size for i in members.values())
    if total > MAX_ARRAY_BYTES:
        return f"unpacks to {total} bytes for it, more than the {MAX_ARRAY_BYTES} a case keeps"
    shapes = {}
    for name in names:
        info = members[f"{name}.npy"]
        with zf.open(info) as fh:
            shape, dtype, header = _array_header(fh)
        if dtype.hasobject or dtype.kind not in "biuf":
            return f"holds {name} of dtype {dtype}, not numbers"
        data = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        if header is not None and header + data != info.file_size:
            return f"holds {name} of shape {shape}, {data} bytes, but {info.file_size - header} stored"
        shapes[name] = shape
    return _array_shapes(shapes, spectrum_bins)


def archive_damage(zf: zipfile.ZipFile) -> str | None:
    """Why the batch archive ``zf`` does not read back whole (a member's checksum), or None."""
    bad = zf.testzip()
    return None if bad is None else f"has a damaged member {bad}"


def read_arrays(zf: zipfile.ZipFile, case_id: str, names: list[str]) -> dict[str, np.ndarray]:
    """The arrays ``names`` of ``case_id`` from the batch archive ``zf`` (after `check_arrays`)."""
    out = {}
    for name in names:
        with zf.open(member_name(case_id, name)) as fh:
            out[name] = np.lib.format.read_array(fh, allow_pickle=False)
    return out


def _array_header(fh: IO[bytes]) -> tuple[tuple[int, ...], np.dtype, int | None]:
    version = np.lib.format.read_magic(fh)
    read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                   else np.lib.format.read_array_header_2_0)
    shape, _, dtype = read_header(fh)
    return shape, dtype, (fh.tell() if fh.seekable() else None)


def _array_shapes(shapes: dict[str, tuple[int, ...]], spectrum_bins: int | None) -> str | None:
    spectrum = shapes.pop("spectrum", None)
    if spectrum is not None and spectrum_bins and spectrum != (spectrum_bins,):
        return f"holds a spectrum of shape {spectrum}, the sweep keeps {spectrum_bins} values"
    lengths = {s for s in shapes.values()}
    if any(len(s) != 1 for s in lengths) or len(lengths) > 1:
        return f"holds histories of shapes {sorted(lengths)}, not one length"
    return None
