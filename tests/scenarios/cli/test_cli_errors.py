"""Errors that were tracebacks or said nothing about their cause: each is one line naming the path or the field."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from conftest import frame_sweep_toml, stored_cases

from scenarios.cli.main import main
from scenarios.sweep.store import batch_file

SCENARIO = """
name = "NAME"
[structure]
name = "neves_beam"
[train]
vehicle = "neves_sprung_mass"
count = 2
[run]
speed = 20.0
dt = 0.002
free_vibration = 0.1
[[outputs]]
name = "mid"
deck_x = 12.5
"""

SWEEP = frame_sweep_toml("errors", "speed = [40.0, 55.0]", options='histories = ["p1.displacement"]')


def _one_error_line(capsys, command: str) -> str:  # noqa: ANN001
    err = capsys.readouterr().err
    assert "Traceback" not in err
    (line,) = [x for x in err.splitlines() if x.startswith(f"vsi {command}: error: ")]
    return line


def test_sparse_modes_beyond_what_arpack_finds_are_refused(capsys) -> None:  # noqa: ANN001
    # The Table 2.1 frame has 33 free DOFs: ARPACK finds at most 32 (was a scipy TypeError).
    argv = ["modes", "--name", "table_2_1_frame_1_bay", "--method", "sparse", "--no-plots", "--n-modes"]
    assert main([*argv, "33"]) == 2
    assert "method = 'sparse' (ARPACK) finds at most 32 modes" in _one_error_line(capsys, "modes")
    assert main([*argv, "32"]) == 0


@pytest.fixture()
def swept(tmp_path: Path) -> tuple[Path, list[str]]:
    toml = tmp_path / "errors.toml"
    toml.write_text(SWEEP, encoding="utf-8")
    out = tmp_path / "s"
    assert main(["sweep", str(toml), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    return out, sorted(stored_cases(out))


def test_plot_case_on_a_truncated_npz_names_the_damage(swept, capsys) -> None:  # noqa: ANN001
    out, ids = swept
    npz = batch_file(out, ids[0]).with_suffix(".npz")
    npz.write_bytes(npz.read_bytes()[:100])
    assert main(["plot", str(out), "--case", ids[0]]) == 2  # was KeyError: 'params'
    line = _one_error_line(capsys, "plot")
    assert f"--case {ids[0]!r}: {npz.name} does not read back" in line and "rerun `vsi sweep`" in line


def test_plot_on_a_truncated_table_names_the_file(swept, capsys) -> None:  # noqa: ANN001
    out, _ = swept
    nc = out / "sweep.nc"
    nc.write_bytes(nc.read_bytes()[:200])
    assert main(["plot", str(out)]) == 2  # was "Unexpected header." alone
    assert f"{nc} does not read back" in _one_error_line(capsys, "plot")


def test_a_full_disk_names_the_file(tmp_path: Path, monkeypatch, capsys) -> None:  # noqa: ANN001
    """Every temporary file is /dev/full: the kernel's own ENOSPC, as on a full disk."""
    real = tempfile.mkstemp

    def full(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        fd, name = real(*args, **kwargs)
        os.close(fd)
        return os.open("/dev/full", os.O_WRONLY), name

    monkeypatch.setattr(tempfile, "mkstemp", full)
    toml = tmp_path / "run.toml"
    toml.write_text(SCENARIO.replace("NAME", "full"), encoding="utf-8")
    out = tmp_path / "run"
    assert main(["run", str(toml), "--out", str(out), "--no-plots"]) == 2
    line = _one_error_line(capsys, "run")
    assert "No space left on device" in line and str(out) in line  # which file, not only what went wrong


def test_a_negative_seed_is_refused_by_name(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    out = tmp_path / "check"
    assert main(["check", "--irregularity", "fra1", "--seed", "-1", "--no-progress", "--out", str(out)]) == 2
    assert "seed must be an integer >= 0, got -1" in _one_error_line(capsys, "check")  # was numpy's, unnamed
    assert not out.exists()


def test_a_latin1_train_file_is_refused_naming_it(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    train = tmp_path / "my_train.csv"
    train.write_bytes("# Zug für die Brücke\ns,P\n0,1e5\n3,1e5\n".encode("latin-1"))
    assert main(["check", "--train", str(train), "--no-progress", "--out", str(tmp_path / "c")]) == 2
    assert f"{train}: not a UTF-8 text file (byte b'\\xfc' at line 1)" in _one_error_line(capsys, "check")


def test_escape_sequences_in_names_are_printed_as_escapes(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    toml = tmp_path / "run.toml"
    toml.write_text(SCENARIO.replace("NAME", "\\u001b]0;owned\\u0007\\u001b[2Jevil"), encoding="utf-8")
    assert main(["run", str(toml), "--out", str(tmp_path / "run"), "--no-plots"]) == 0
    captured = capsys.readouterr()
    assert "\x1b" not in captured.out + captured.err and "\x07" not in captured.out + captured.err
    assert "\\x1b]0;owned\\x07\\x1b[2Jevil: reference back end" in captured.out
