"""Output folders of the CLI: a safe default from the scenario's name, and no overwriting of others' files.

A scenario's ``name`` is free text; used as a folder name unchanged, ``"../../../../X"`` or an
absolute name writes anywhere. `default_out` turns it into one path component of letters,
digits, ``.``, ``_`` and ``-`` under ``out/<command>/``. `claim` marks a folder the tool
writes with a `MARKER` file and refuses to write into an existing folder that holds one of
the tool's file names without the marker: that file is someone else's.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

#: Written into every output folder of the CLI: the files beside it are the tool's to replace.
MARKER = ".vsi-output"

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def slug(name: str) -> str:
    """``name`` as one safe path component: separators and other characters become "_", no leading dots."""
    s = re.sub(r"\.{2,}", "_", _UNSAFE.sub("_", str(name)))  # no ".."
    s = re.sub(r"_+", "_", s).strip("._-")  # no hidden folder, no empty name
    return s[:100] or "scenario"


def default_out(command: str, name: str) -> Path:
    """``out/<command>/<slug(name)>``: always below ``out/`` of the working folder."""
    return Path("out") / command / slug(name)


def claim(out: str | Path, files: Iterable[str], *, written_by_tool: Iterable[str] = ()) -> Path:
    """Create ``out`` (if needed) for the tool's ``files`` and mark it, or refuse.

    Raises
    ------
    ValueError
        If ``out`` exists without `MARKER` (and without any of ``written_by_tool``, files only
        the tool writes, e.g. a sweep's manifest.json from before the marker) and holds one
        of ``files``: writing would replace a file the tool did not write.
    """
    d = Path(out)
    if d.exists() and not d.is_dir():
        raise ValueError(f"output folder {d} is a file, not a folder; give another --out")
    if d.is_dir() and not (d / MARKER).exists() and not any((d / f).exists() for f in written_by_tool):
        clash = [f for f in files if (d / f).exists()]
        if clash:
            raise ValueError(f"{d / clash[0]} exists and was not written by vsi; not overwriting it. "
                             "Move it, or give another --out")
    d.mkdir(parents=True, exist_ok=True)
    (d / MARKER).write_text("written by vsi; the files of this folder may be replaced by the next run\n",
                            encoding="utf-8")
    return d
