"""Writing and reading the tool's files without following links: every writer of the package goes through here.

An output folder may hold a symbolic link planted where the tool writes (``summary.json``
→ ``~/.bashrc``): opening it for writing would replace the file outside the folder. So a
file is never written in place: `write_file` writes a fresh temporary file in the same
folder (``O_CREAT | O_EXCL``, which never follows a link) and renames it over the target,
and refuses when the target or its folder is a link (or the target is not a regular
file). A reader gets the same guard: `read_regular` opens without following a link and
without blocking (a FIFO in place of a file), and refuses what is not a regular file or
is larger than it should be. Every ``OSError`` names the path it is about ("No space left
on device" alone does not say which file). `claim` marks a folder as the tool's (`MARKER`) and
refuses one that holds someone else's files.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable, Iterable
from functools import lru_cache
from pathlib import Path
from typing import IO, Any

#: Written into every output folder of the tool (`claim`): the files beside it are the tool's to replace.
MARKER = ".vsi-output"

#: Refused by `read_regular` unless the caller gives its own limit [bytes].
DEFAULT_READ_LIMIT = 64 * 2**20


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def _link_text(path: Path) -> str:
    try:
        return f" (to {os.readlink(path)})"
    except OSError:
        return ""


def _refuse_link(path: Path, what: str) -> None:
    raise ValueError(f"{path} is a symbolic link{_link_text(path)}; vsi does not {what} through links: "
                     "remove the link, or give another folder")


def check_folder(folder: str | Path) -> Path:
    """``folder`` if it exists as a real folder (not a link to one); raises ValueError naming it otherwise."""
    folder = Path(folder)
    try:
        st = os.lstat(folder)
    except FileNotFoundError:
        raise ValueError(f"folder {folder} does not exist") from None
    if stat.S_ISLNK(st.st_mode):
        _refuse_link(folder, "write")
    if not stat.S_ISDIR(st.st_mode):
        raise ValueError(f"{folder} is {_kind(st.st_mode)}, not a folder; give another folder")
    return folder


def make_folder(folder: str | Path) -> Path:
    """Create ``folder`` (and its parents) if needed; refuse if it is a link or not a folder (ValueError)."""
    folder = Path(folder)
    if os.path.lexists(folder):
        return check_folder(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _named(exc, folder) from exc
    return check_folder(folder)


def check_target(path: str | Path) -> Path:
    """``path`` if writing it replaces at most a regular file; raises ValueError naming the link, folder or FIFO."""
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return path
    if stat.S_ISLNK(st.st_mode):
        _refuse_link(path, "write")
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{path} is {_kind(st.st_mode)}, not a regular file; vsi does not replace it")
    return path


def refuse_links(folder: str | Path, names: Iterable[str]) -> None:
    """Refuse (ValueError, naming it) the first of ``names`` inside ``folder`` that is a symbolic link."""
    for name in names:
        p = Path(folder) / name
        if p.is_symlink():
            _refuse_link(p, "write")


@lru_cache(maxsize=1)
def _file_mode() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _named(exc: OSError, path: Path) -> OSError:
    """``exc`` with ``path`` in its message (errno kept)."""
    if exc.filename is not None and str(exc.filename) == str(path):
        return exc
    return OSError(exc.errno, f"cannot write {path}: {exc.strerror or exc}")


def write_file(path: str | Path, write: Callable[[IO[Any]], None], *, text: bool = False) -> Path:
    """Write ``path`` atomically, never through a link: ``write(fh)`` fills a temporary file, renamed over ``path``.

    Parameters
    ----------
    path : str or Path
        The file to (re)place. Its folder is created if needed.
    write : callable
        Called with an open file object: binary, or with ``text`` UTF-8 text with no newline translation
        (what the ``csv`` module wants).

    Raises
    ------
    ValueError
        If ``path`` or its folder is a symbolic link, or ``path`` is a folder, FIFO or device.
    OSError
        A failed write (a full disk, no permission), its message naming ``path``.
    """
    def fill(fd: int, tmp: Path) -> None:
        with (os.fdopen(fd, "w", encoding="utf-8", newline="") if text else os.fdopen(fd, "wb")) as fh:
            write(fh)

    return _replace(Path(path), fill)


def write_text(path: str | Path, text: str) -> Path:
    """`write_file` of a UTF-8 text."""
    return write_file(path, lambda fh: fh.write(text), text=True)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """`write_file` of bytes."""
    return write_file(path, lambda fh: fh.write(data))


def write_by_name(path: str | Path, write: Callable[[Path], None]) -> Path:
    """`write_file` for writers that take only a file name (e.g. Pillow's GIF writer): ``write(tmp_path)``.

    The temporary file ends in the target's suffix, from which such writers take the format.
    """
    def fill(fd: int, tmp: Path) -> None:
        os.close(fd)
        write(tmp)

    return _replace(Path(path), fill)


def _replace(path: Path, fill: Callable[[int, Path], None]) -> Path:
    """Create a temporary file beside ``path``, ``fill(fd, tmp)`` it (closing ``fd``), rename it over ``path``."""
    folder = make_folder(path.parent)
    check_target(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
    except OSError as exc:
        raise _named(exc, path) from exc
    try:
        os.fchmod(fd, _file_mode())  # mkstemp's 0600 would hide the results from the group the umask allows
    except OSError as exc:
        os.close(fd)
        _discard(tmp)
        raise _named(exc, path) from exc
    try:
        fill(fd, Path(tmp))
        check_target(path)  # a link put there while the file was written is refused, not replaced
        os.replace(tmp, path)
    except OSError as exc:
        _discard(tmp)
        raise _named(exc, path) from exc
    except BaseException:
        _discard(tmp)
        raise
    return path


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """``fig.savefig`` (matplotlib) into ``path`` by `write_file`; the format is the suffix of ``path``."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    return write_file(path, lambda fh: fig.savefig(fh, format=fmt, **kwargs))


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass  # already gone: nothing left behind


def read_regular(path: str | Path, *, limit: int = DEFAULT_READ_LIMIT, follow_links: bool = False) -> bytes:
    """The bytes of regular file ``path``, read without following a link (unless ``follow_links``: a file the
    user names) and without blocking.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If ``path`` is a link, a FIFO, a device or a folder, or larger than ``limit`` bytes.
    OSError
        A failed read, naming ``path``.
    """
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | (0 if follow_links else os.O_NOFOLLOW))
    except FileNotFoundError:
        raise
    except OSError as exc:
        if not follow_links and os.path.islink(path):
            _refuse_link(path, "read")
        raise OSError(exc.errno, f"cannot read {path}: {exc.strerror or exc}") from exc
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ValueError(f"{path} is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > limit:
            raise ValueError(f"{path} holds {st.st_size} bytes, more than the {limit} expected of it")
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot read {path}: {exc.strerror or exc}") from exc
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ValueError(f"{path} holds more than the {limit} bytes expected of it")
    return data



def claim(out: str | Path, files: Iterable[str]) -> Path:
    """Create ``out`` (if needed) for the tool's ``files`` and mark it, or refuse.

    ``files`` are names inside ``out`` (``cases/index.csv``) or glob patterns (``*.png``).

    Raises
    ------
    ValueError
        If ``out`` is empty, a file or a link; if it exists without `MARKER` and holds one of
        ``files`` (writing would replace a file the tool did not write); or if the marker or one
        of ``files`` in it is a link.
    """
    files = tuple(files)
    if not str(out).strip():
        raise ValueError(f"output folder {str(out)!r} names no folder; give a folder")
    d = Path(out)
    if d.exists() and not d.is_symlink() and not d.is_dir():
        raise ValueError(f"output folder {d} is a file, not a folder; give another --out")
    if d.is_dir() and not d.is_symlink():
        refuse_links(d, (MARKER, *(f for f in files if not _is_pattern(f))))
        refuse_links(d, (str(p.relative_to(d)) for f in files if _is_pattern(f) for p in d.glob(f)))
        if not (d / MARKER).is_file():
            clash = [f for f in files if (any(d.glob(f)) if _is_pattern(f) else (d / f).exists())]
            if clash:
                first = next(iter(d.glob(clash[0]))) if _is_pattern(clash[0]) else d / clash[0]
                raise ValueError(f"{first} exists and was not written by vsi (no {MARKER} in {d}); not "
                                 "overwriting it. Move it, or give another --out")
    make_folder(d)
    write_text(d / MARKER, "written by vsi; the files of this folder may be replaced by the next run\n")
    return d


def _is_pattern(name: str) -> bool:
    return any(c in name for c in "*?[")
