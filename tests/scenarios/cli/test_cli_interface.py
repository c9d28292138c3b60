"""The command line says what it does: a first line at once, every back end in the help and the README, EN 1990
deck accelerations only where EN 1990 applies, the back end of a sweep."""

from __future__ import annotations

import io
import re
import sys
from pathlib import Path

import pytest
from conftest import frame_sweep_toml

import scenarios.cli.check as cli_check
from scenarios.backends import BACKENDS
from scenarios.cli.main import build_parser, main

ROOT = Path(__file__).resolve().parents[3]

#: Ten 50 N forces over the Table 2.1 lab frame, with a deck point, a column point across and one along the column.
FRAME = """
name = "lab_frame"
[structure]
name = "table_2_1_frame_1_bay"
[train]
loads = [50.0, 50.0]
spacing = 0.2
[run]
speed = 10.0
dt = 5e-4
free_vibration = 0.05
[[outputs]]
name = "deck_mid"
point = 6
[[outputs]]
name = "column_across"
member = 0
xi = 0.5
direction = "horizontal"
[[outputs]]
name = "column_along"
member = 0
xi = 0.5
"""


def test_vsi_check_prints_its_first_line_before_the_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With stdout a pipe (block-buffered), the header must reach it before the minutes of runs begin."""
    raw = io.BytesIO()
    piped = io.TextIOWrapper(raw, encoding="utf-8", line_buffering=False, write_through=False)
    seen: list[bytes] = []

    def runs(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        seen.append(raw.getvalue())
        raise KeyboardInterrupt  # stop here: what matters is what the pipe held when the runs began

    monkeypatch.setattr(cli_check, "check_scenario", runs)
    monkeypatch.setattr(sys, "stdout", piped)
    with pytest.raises(KeyboardInterrupt):
        cli_check.run(build_parser().parse_args(["check", "--out", str(tmp_path / "o"), "--no-progress"]))
    assert seen and seen[0].decode().startswith("vsi check coaches_3_bay_viaduct: speeds 100 … 240 km/h")


def test_every_back_end_is_in_vsi_run_help_and_in_the_readme_table(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    row = next(line for line in readme.splitlines() if line.startswith("| `vsi run "))
    for name in BACKENDS:
        assert f"{name}:" in help_text, name
        assert name in row, name
    assert "--verify-step" in help_text and "--verify-step" in row


def test_en_1990_accelerations_only_for_vertical_points_on_the_deck(tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture) -> None:
    """A column's horizontal and vertical points keep their raw peaks but are not listed against EN 1990."""
    f = tmp_path / "f.toml"
    f.write_text(FRAME)
    assert main(["run", str(f), "--backend", "modal", "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    lines = {m.group(1): m.group(0) for m in re.finditer(r"^  (\w+) +max \|u\|.*$", capsys.readouterr().out, re.M)}
    assert set(lines) == {"deck_mid", "column_across", "column_along"}
    assert "≤ f_EN" in lines["deck_mid"]
    assert "≤ f_EN" not in lines["column_across"] and "≤ f_EN" not in lines["column_along"]


def test_vsi_sweep_says_which_back_end_it_runs_on(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "sw.toml"
    f.write_text(frame_sweep_toml("forces", "speed = [40.0, 60.0]", free_vibration=0.02))
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "back end: reference (the default; --backend or backend in [sweep] chooses another); trains of moving " \
           "forces run on the modal fast path" in out
    assert main(["sweep", str(f), "--out", str(tmp_path / "p"), "--workers", "1", "--no-progress",
                 "--backend", "modal"]) == 0
    assert "back end: modal (the sweep's backend)" in capsys.readouterr().out
