"""Output folders: links are refused (never written through), paths never escape, a user's files stay theirs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from conftest import frame_sweep_toml

from scenarios.cli.main import main
from scenarios.cli.output import MARKER, default_out

SWEEP = frame_sweep_toml("NAME", "speed = [40.0, 50.0]", free_vibration=0.02)


@pytest.fixture()
def outside(tmp_path: Path) -> Path:
    target = tmp_path / "outside.txt"
    target.write_text("precious", encoding="utf-8")
    return target


def _marked(d: Path) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    (d / MARKER).write_text("written by vsi\n", encoding="utf-8")
    return d


def _sweep_file(tmp_path: Path, name: str = "links") -> Path:
    toml = tmp_path / f"{name}.toml"
    toml.write_text(SWEEP.replace("NAME", name), encoding="utf-8")
    return toml


def _sweep(tmp_path: Path, out: Path) -> int:
    return main(["sweep", str(_sweep_file(tmp_path)), "--out", str(out), "--workers", "1", "--no-progress"])


@pytest.mark.parametrize("name", ["summary.json", "histories.csv", "histories.png", MARKER])
def test_vsi_run_refuses_a_link_in_its_folder_before_running(tmp_path: Path, outside: Path, capsys,  # noqa: ANN001
                                                             name: str) -> None:
    d = _marked(tmp_path / "run")
    if name == MARKER:
        (d / MARKER).unlink()
    (d / name).symlink_to(outside)
    assert main(["run", "--out", str(d)]) == 2
    err = capsys.readouterr().err
    assert f"{d / name} is a symbolic link" in err and "does not write through links" in err
    assert outside.read_text(encoding="utf-8") == "precious"


@pytest.mark.parametrize("name", ["sweep.toml", "manifest.json", "sweep.csv", "cases/index.csv", ".vsi-sweep.lock",
                                  "cases"])
def test_vsi_sweep_refuses_a_link_in_its_folder(tmp_path: Path, outside: Path, capsys, name: str) -> None:  # noqa: ANN001
    d = _marked(tmp_path / "s")
    (d / "cases").mkdir()
    if name == "cases":
        (d / "cases").rmdir()
        elsewhere = tmp_path / "elsewhere"
        elsewhere.mkdir()
        (d / "cases").symlink_to(elsewhere)
    else:
        (d / name).symlink_to(outside)
    assert _sweep(tmp_path, d) == 2
    assert f"{d / name} is a symbolic link" in capsys.readouterr().err
    assert outside.read_text(encoding="utf-8") == "precious"
    if name == "cases":
        assert list((tmp_path / "elsewhere").iterdir()) == []


def test_a_link_at_an_old_temporary_name_does_not_redirect_the_manifest(tmp_path: Path, outside: Path) -> None:
    d = _marked(tmp_path / "s")
    (d / "manifest.json.tmp").symlink_to(outside)
    assert _sweep(tmp_path, d) == 0
    assert outside.read_text(encoding="utf-8") == "precious"
    assert '"n_cases": 2' in (d / "manifest.json").read_text(encoding="utf-8")


@pytest.fixture()
def swept(tmp_path: Path) -> Path:
    d = tmp_path / "swept"
    assert _sweep(tmp_path, d) == 0
    return d


def test_vsi_plot_refuses_a_link_in_place_of_a_plot(swept: Path, outside: Path, capsys) -> None:  # noqa: ANN001
    assert main(["plot", str(swept)]) == 0
    png = next((swept / "plots").glob("*.png"))
    png.unlink()
    png.symlink_to(outside)
    assert main(["plot", str(swept)]) == 2
    assert f"{png} is a symbolic link" in capsys.readouterr().err
    assert outside.read_text(encoding="utf-8") == "precious"


def test_vsi_check_refuses_a_link_at_check_json_before_running(tmp_path: Path, outside: Path, capsys) -> None:  # noqa: ANN001
    d = _marked(tmp_path / "check")
    (d / "check.json").symlink_to(outside)
    assert main(["check", "--out", str(d), "--trains", "hslm", "--no-progress"]) == 2
    assert f"{d / 'check.json'} is a symbolic link" in capsys.readouterr().err
    assert outside.read_text(encoding="utf-8") == "precious"


# --- paths that escaped --------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["../../../x", "/etc/passwd", "0123456789abcdef", "PEAK"])
def test_vsi_plot_case_must_be_a_case_of_the_sweep(swept: Path, capsys, case: str) -> None:  # noqa: ANN001
    before = {p for p in swept.parent.rglob("*")}
    assert main(["plot", str(swept), "--case", case]) == 2
    assert f"--case {case!r} is not" in capsys.readouterr().err
    assert {p for p in swept.parent.rglob("*")} == before  # nothing drawn, inside or outside


def test_vsi_run_builtin_is_a_name_not_a_path(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    assert main(["run", "--builtin", "../examples/my_frame", "--out", str(tmp_path / "run")]) == 2
    assert "--builtin '../examples/my_frame' is unknown" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_distinct_names_never_share_a_folder() -> None:
    names = ["..", "...", ".", "", "a b", "a_b", "a/b", "x" * 101, "x" * 100]
    folders = [default_out("sweep", n) for n in names]
    assert len(set(folders)) == len(names)
    assert default_out("sweep", "a_b") == Path("out/sweep/a_b")  # a safe name is kept as it is


@pytest.mark.parametrize("argv", [["run", "--out", ""], ["sweep", "SWEEP", "--out", ""], ["modes", "--out", ""],
                                  ["plot", "SWEPT", "--out", ""], ["check", "--out", " "], ["modes", "--json", ""]])
def test_an_empty_out_is_refused(tmp_path: Path, swept: Path, monkeypatch, capsys, argv: list[str]) -> None:  # noqa: ANN001
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    argv = [str(_sweep_file(tmp_path)) if a == "SWEEP" else str(swept) if a == "SWEPT" else a for a in argv]
    assert main(argv) == 2
    assert "names no path" in capsys.readouterr().err
    assert list(work.iterdir()) == []  # the working folder is neither written nor marked


# --- a user's files -------------------------------------------------------------------------------


@pytest.mark.parametrize("mine", ["cases/index.csv", "manifest.json"])
def test_a_folder_without_the_marker_is_not_the_tools(tmp_path: Path, capsys, mine: str) -> None:  # noqa: ANN001
    d = tmp_path / "mine"
    (d / "cases").mkdir(parents=True)
    (d / mine).write_text("my own", encoding="utf-8")
    if mine == "manifest.json":  # was taken for a sweep folder of the tool's: its sweep.csv was overwritten
        (d / "sweep.csv").write_text("my table", encoding="utf-8")
    assert _sweep(tmp_path, d) == 2
    assert "exists and was not written by vsi" in capsys.readouterr().err
    assert (d / mine).read_text(encoding="utf-8") == "my own" and not (d / MARKER).exists()
    assert not (d / "sweep.csv").exists() or (d / "sweep.csv").read_text(encoding="utf-8") == "my table"


def test_the_python_api_marks_its_sweep_folder(tmp_path: Path) -> None:
    from scenarios import parse_sweep, run_sweep

    d = tmp_path / "api"
    run_sweep(parse_sweep(SWEEP.replace("NAME", "api")), d, workers=1, progress=False)
    assert (d / MARKER).is_file()
    assert _sweep(tmp_path, d) == 0  # the CLI takes it as the tool's


def test_vsi_modes_does_not_overwrite_a_png_it_did_not_write(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    d = tmp_path / "modes"
    d.mkdir()
    png = d / "table_2_1_frame_1_bay_modes.png"
    png.write_bytes(b"my figure")
    assert main(["modes", "--name", "table_2_1_frame_1_bay", "--n-modes", "2", "--out", str(d)]) == 2
    assert f"{png} exists and was not written by vsi" in capsys.readouterr().err
    assert png.read_bytes() == b"my figure"
    fresh = tmp_path / "fresh"
    assert main(["modes", "--name", "table_2_1_frame_1_bay", "--n-modes", "2", "--out", str(fresh)]) == 0
    assert main(["modes", "--name", "table_2_1_frame_1_bay", "--n-modes", "2", "--out", str(fresh)]) == 0
    assert (fresh / MARKER).is_file() and (fresh / "table_2_1_frame_1_bay_modes.png").stat().st_size > 1000
    assert not os.path.islink(fresh / "table_2_1_frame_1_bay_modes.png")
