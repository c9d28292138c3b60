"""The lock of a sweep folder: one `vsi sweep` at a time per folder, released when it ends however it ends.

The lock is an advisory `fcntl.flock` on ``.vsi-sweep.lock`` (the PID of its holder inside), so the
operating system releases it when the holder's descriptor closes, a ``kill -9`` included. Two
things would keep it held after its sweep: a forked worker process inheriting the descriptor (the
lock belongs to the open file, shared by every copy), and a file left behind looking stale. So the
descriptor is opened close-on-exec and registered with `fe_frame.parallel.close_in_workers` (every
worker closes its copy first, and workers end with their parent), and the file is removed when the
sweep ends: unlinked while still locked, and a process that had opened the old file before it
went notices (its file is no longer the folder's) and opens the new one.
"""

from __future__ import annotations

import fcntl
import os
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from fe_frame.io_safety import check_target, make_folder
from fe_frame.parallel import close_in_workers

#: The lock file of a sweep folder, holding the PID of the process that runs the sweep.
LOCK_NAME = ".vsi-sweep.lock"

#: Attempts at taking a lock whose file another process removes or replaces meanwhile.
ATTEMPTS = 20


@contextmanager
def sweep_lock(out: Path) -> Iterator[Path]:
    """Hold the lock of sweep folder ``out`` while the block runs; remove the lock file after it.

    Raises
    ------
    BlockingIOError
        If another process holds it: two sweeps on one folder would compute every case twice
        and race on the table. The message names that process's PID.
    ValueError
        If the lock file is a link or not a regular file.
    """
    path = Path(out) / LOCK_NAME
    make_folder(path.parent)
    fd = _take(path, out)
    close_in_workers(fd)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield path
    finally:
        close_in_workers(fd, close=False)
        try:
            if _is_ours(fd, path):
                os.unlink(path)  # still locked: whoever opens the name next gets a fresh file
        except OSError:
            pass  # removed already, or a read-only folder: the lock itself is released below
        os.close(fd)


def _take(path: Path, out: Path) -> int:
    for _ in range(ATTEMPTS):
        fd = _open(path)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise BlockingIOError(
                f"{out} is in use by another vsi sweep (PID {holder}); wait for it to finish, or give another --out"
            ) from None
        except BaseException:
            os.close(fd)
            raise
        if _is_ours(fd, path):
            return fd
        os.close(fd)  # the file was removed (its sweep ended) or replaced while we waited: take the new one
    raise BlockingIOError(f"{path} keeps being replaced by another process; give another --out")


def _open(path: Path) -> int:
    check_target(path)
    try:  # never through a link, never blocking on a FIFO, never inherited by an exec'd program
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        check_target(path)  # a link put there since: refused by name
        raise OSError(exc.errno, f"cannot open {path}: {exc.strerror}") from exc
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise ValueError(f"{path} is not a regular file; remove it")
    return fd


def _is_ours(fd: int, path: Path) -> bool:
    """Whether ``path`` still names the file open as ``fd``."""
    try:
        st = os.stat(path, follow_symlinks=False)
    except FileNotFoundError:
        return False
    held = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (held.st_dev, held.st_ino)
