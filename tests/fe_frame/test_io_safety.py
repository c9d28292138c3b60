"""fe_frame.io_safety: files are replaced by rename, never written through a link; errors name the path."""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

import numpy as np
import pytest

from fe_frame import io_safety
from fe_frame.input_files import read_text
from fe_frame.io_safety import make_folder, read_regular, write_file, write_text
from fe_frame.results import Result


def _outside(tmp_path: Path) -> Path:
    target = tmp_path / "outside.txt"
    target.write_text("precious", encoding="utf-8")
    return target


def test_a_link_in_place_of_the_file_is_refused_and_its_target_untouched(tmp_path: Path) -> None:
    target = _outside(tmp_path)
    d = tmp_path / "out"
    d.mkdir()
    (d / "summary.json").symlink_to(target)
    with pytest.raises(ValueError, match=r"summary.json is a symbolic link .*vsi does not write through links"):
        write_text(d / "summary.json", "{}")
    assert target.read_text(encoding="utf-8") == "precious"
    assert [p.name for p in d.iterdir()] == ["summary.json"]  # no temporary file left behind


def test_a_folder_that_is_a_link_is_refused(tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "cases").symlink_to(elsewhere)
    with pytest.raises(ValueError, match="cases is a symbolic link"):
        write_text(tmp_path / "cases" / "index.csv", "case_id\n")
    with pytest.raises(ValueError, match="cases is a symbolic link"):
        make_folder(tmp_path / "cases")
    assert list(elsewhere.iterdir()) == []


def test_a_stale_temporary_name_cannot_redirect_the_write(tmp_path: Path) -> None:
    """The old writer used ``<name>.tmp``: a link there sent the file outside. Temporary names are fresh now."""
    target = _outside(tmp_path)
    d = tmp_path / "out"
    d.mkdir()
    (d / "manifest.json.tmp").symlink_to(target)
    write_text(d / "manifest.json", '{"ok": true}')
    assert target.read_text(encoding="utf-8") == "precious"
    assert (d / "manifest.json").read_text(encoding="utf-8") == '{"ok": true}'


def test_replacing_keeps_hard_links_outside_untouched_and_files_readable(tmp_path: Path) -> None:
    target = _outside(tmp_path)
    d = tmp_path / "out"
    d.mkdir()
    os.link(target, d / "histories.csv")  # a hard link: writing in place would change the file outside
    write_text(d / "histories.csv", "t\n0.0\n")
    assert target.read_text(encoding="utf-8") == "precious"
    mode = stat.S_IMODE(os.stat(d / "histories.csv").st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask  # not mkstemp's private 0600


def test_a_full_disk_names_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A real ENOSPC: the temporary file is /dev/full, whose every write fails with "No space left on device"."""
    real = tempfile.mkstemp

    def full(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        fd, name = real(*args, **kwargs)
        os.close(fd)
        return os.open("/dev/full", os.O_WRONLY), name

    monkeypatch.setattr(io_safety.tempfile, "mkstemp", full)
    with pytest.raises(OSError, match=r"cannot write .*histories.csv: No space left on device") as info:
        write_file(tmp_path / "histories.csv", lambda fh: fh.write("x" * 2**20), text=True)
    assert info.value.errno == errno.ENOSPC
    assert [p.name for p in tmp_path.iterdir()] == []


def test_reading_refuses_links_fifos_and_oversized_files_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "case.json"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="is a FIFO"):
        read_regular(fifo)  # opened non-blocking: no writer needed to return
    big = tmp_path / "big.json"
    big.write_bytes(b"0" * 101)
    with pytest.raises(ValueError, match="holds 101 bytes, more than the 100"):
        read_regular(big, limit=100)
    link = tmp_path / "link.json"
    link.symlink_to(big)
    with pytest.raises(ValueError, match="link.json is a symbolic link"):
        read_regular(link)
    assert read_regular(link, follow_links=True) == b"0" * 101  # a file the user names may be a link


def test_a_non_utf8_file_is_refused_naming_it_and_the_line(tmp_path: Path) -> None:
    p = tmp_path / "train.csv"
    p.write_bytes("s,P\n0,1e5\n# café\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"train.csv: not a UTF-8 text file \(byte b'\\xe9' at line 3\)"):
        read_text(p)


def _result() -> Result:
    t = np.linspace(0.0, 1.0, 5)
    z = np.zeros((1, 5))
    return Result(t, ("mid",), z, z, z, (), np.zeros((0, 5)), np.zeros((0, 5)), np.zeros((0, 5)), (), np.zeros((0, 5)),
                  np.zeros((0, 5)), 0.5)


def test_result_write_refuses_a_file_path_and_links(tmp_path: Path) -> None:
    f = tmp_path / "histories.csv"
    f.write_text("mine", encoding="utf-8")
    with pytest.raises(ValueError, match=r"Result.write: directory = '.*histories.csv' is a file, not a folder"):
        _result().write(f)
    assert f.read_text(encoding="utf-8") == "mine"
    target = _outside(tmp_path)
    d = tmp_path / "run"
    d.mkdir()
    (d / "summary.json").symlink_to(target)
    with pytest.raises(ValueError, match="summary.json is a symbolic link"):
        _result().write(d)
    assert target.read_text(encoding="utf-8") == "precious" and not (d / "histories.csv").exists()
    out = _result().write(tmp_path / "fresh")
    assert (out / "histories.csv").read_text(encoding="utf-8").splitlines()[0].startswith("t [s],mid.displacement [m]")
