"""Output folders of the CLI: a safe default from the scenario's name, and no overwriting of others' files.

A scenario's ``name`` is free text; used as a folder name unchanged, ``"../../../../X"`` or an
absolute name writes anywhere. `default_out` turns it into one path component of letters,
digits, ``.``, ``_`` and ``-`` under ``out/<command>/``; a name that had to be changed gets
a short hash of itself appended, so that two names (``..`` and ``...``) never share a
folder. `claim` marks a folder the tool writes with a `MARKER` file: only a folder holding
the marker is the tool's. It refuses an existing folder without the marker that holds one of
the tool's file names (someone else's file), a folder that is a link, and a folder whose
files (or ``cases/``) are links: the files are written by `fe_frame.io_safety`, which never
follows a link.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

from fe_frame.io_safety import MARKER, claim

__all__ = ["MARKER", "claim", "default_out", "out_arg", "slug"]

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def slug(name: str) -> str:
    """``name`` as one safe path component: separators and other characters become "_", no leading dots.

    A name that is changed on the way (or cut to 100 characters) gets ``-`` and 8 hex digits of
    its SHA-256 appended: distinct names give distinct folders.
    """
    text = str(name)
    s = re.sub(r"\.{2,}", "_", _UNSAFE.sub("_", text))  # no ".."
    s = re.sub(r"_+", "_", s).strip("._-")[:100]  # no hidden folder, no empty name
    if s and s == text:
        return s
    return f"{s or 'scenario'}-{hashlib.sha256(text.encode('utf-8', 'surrogatepass')).hexdigest()[:8]}"


def default_out(command: str, name: str) -> Path:
    """``out/<command>/<slug(name)>``: always below ``out/`` of the working folder."""
    return Path("out") / command / slug(name)


def out_arg(value: str | None, default: str | Path, *, option: str = "--out") -> Path:
    """The path of an ``--out`` (or ``--json``) option: ``default`` when not given; an empty value is refused.

    An empty ``--out ''`` would be the working folder, which the tool would then mark as its own.
    """
    if value is None:
        return Path(default)
    if not str(value).strip():
        raise ValueError(f"{option} {value!r} names no path; give one (e.g. {option} {default})")
    return Path(value)
