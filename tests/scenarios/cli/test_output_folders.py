"""Output folders stay under out/ and never replace a file vsi did not write."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import frame_sweep_toml

from scenarios.cli.main import main
from scenarios.cli.output import MARKER, claim, default_out, slug


def _sweep(name: str) -> str:
    return frame_sweep_toml(name, "speed = [40.0]", free_vibration=0.02)


@pytest.mark.parametrize("name", ["../../../../X", "/etc/passwd", "..", "a/../../b", "C:\\\\x\\\\..\\\\y", "", "."])
def test_a_name_becomes_one_safe_component_below_out(name: str) -> None:
    s = slug(name)
    assert s and "/" not in s and "\\" not in s and ".." not in s and not s.startswith(".")
    p = default_out("sweep", name)
    assert p.parts[:2] == ("out", "sweep") and len(p.parts) == 3


def test_vsi_sweep_with_a_traversing_name_writes_below_out(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    work = tmp_path / "a" / "b" / "work"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    toml = work / "s.toml"
    toml.write_text(_sweep("../../../../X"), encoding="utf-8")
    assert main(["sweep", str(toml), "--workers", "1", "--no-progress"]) == 0
    (written,) = tmp_path.rglob("sweep.csv")
    assert written.relative_to(work).parts[:2] == ("out", "sweep") and written.parent.name.startswith("X-")


def test_a_file_the_tool_did_not_write_is_not_overwritten(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "report.md").write_text("my notes", encoding="utf-8")
    with pytest.raises(ValueError, match="report.md exists and was not written by vsi"):
        claim(mine, ["report.md"])
    toml = tmp_path / "s.toml"
    toml.write_text(_sweep("n"), encoding="utf-8")
    (mine / "sweep.csv").write_text("mine", encoding="utf-8")
    assert main(["sweep", str(toml), "--out", str(mine), "--workers", "1", "--no-progress"]) == 2
    assert "sweep.csv exists and was not written by vsi" in capsys.readouterr().err
    assert (mine / "sweep.csv").read_text(encoding="utf-8") == "mine" and not (mine / "cases").exists()
    # a folder the tool wrote is its own to replace: a second run and a resume work
    ours = tmp_path / "ours"
    assert main(["sweep", str(toml), "--out", str(ours), "--workers", "1", "--no-progress"]) == 0
    assert (ours / MARKER).exists()
    assert main(["sweep", str(toml), "--out", str(ours), "--workers", "1", "--no-progress"]) == 0
