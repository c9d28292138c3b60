"""Work and memory bounded before the work: what a sweep, a run or a check would cost is refused or said first.

Each case below was accepted before and then wrote gigabytes, was killed by the out-of-memory killer,
raised MemoryError or ran for minutes: a spectrum of 10⁹ bins (8 GB per case), 10⁶ natural frequencies
per row, 10⁶ cases, an axis of 10⁷ values (minutes of checks before the first case), 1999 forces at
6 m/s (24.8 GiB of wheel positions), a line speed of 10⁶ or 10⁹ km/h, a train of 10⁹ cars.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from conftest import frame_sweep_toml

from scenarios import parse_sweep, run_sweep
from scenarios.cli.main import main
from scenarios.files import sweep_file
from scenarios.sweep.plan import SweepLimits


def _error(capsys: pytest.CaptureFixture, command: str) -> str:
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.startswith(f"vsi {command}: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize(("option", "why"), [
    ("spectrum_bins = 1000000000", "spectrum_bins = 1000000000 is more than the 100000 a case keeps (7.63e+03 MiB"),
    ("n_frequencies = 1000000", "n_frequencies = 1000000 is more than the 200 columns"),
])
def test_options_that_would_fill_the_disk_are_refused(option: str, why: str) -> None:
    with pytest.raises(ValueError, match="sweep.options." + why.replace("(", r"\(").replace("+", r"\+")):
        parse_sweep(frame_sweep_toml("big", "speed = [40.0, 50.0]", options=option))


def test_a_million_cases_are_refused_naming_the_count_and_the_option() -> None:
    text = frame_sweep_toml("many", "speed = {start = 1.0, stop = 100.9, step = 0.1}\n"
                                    "zeta = {start = 0.0, stop = 0.0999, step = 0.0001}")
    with pytest.raises(ValueError, match=r"at least 1000000 cases \(speed\[1000\] × zeta\[1000\]\), more than "
                                         r"max_cases = 100000; .*--max-cases"):
        parse_sweep(text)


def test_an_axis_of_ten_million_values_is_refused_before_it_is_built(monkeypatch: pytest.MonkeyPatch) -> None:
    def never(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        raise AssertionError("the axis' values were built (and would then be checked case by case)")

    monkeypatch.setattr(sweep_file, "_axis_values", never)
    with pytest.raises(ValueError, match=r"10000000 cases \(speed\[10000000\]\)"):
        parse_sweep(frame_sweep_toml("long", "speed = {start = 1.0, stop = 100.0, num = 10000000}"))


def test_a_case_that_would_not_fit_in_memory_is_refused_before_any_case_runs(tmp_path: Path) -> None:
    # 1999 forces 1 m apart at 6 m/s: 2 km of train over 2e-4 s steps, the position of each force at each of the
    # 1.7e6 steps: 25 GiB by the estimate, refused before anything is allocated.
    text = frame_sweep_toml("heavy", "speed = 6.0\ncars = [1, 1999]", forces=2).replace("dt = 5e-4", "dt = 2e-4")
    sweep = parse_sweep(text)
    with pytest.raises(ValueError, match=r"\(cars = 1999\) would hold about 2\d\.\d GiB of memory, more than the 8 GiB "
                                         r"allowed \(--max-memory\)"):
        run_sweep(sweep, tmp_path / "s", workers=1, progress=False)
    assert not list((tmp_path / "s" / "cases").glob("*.jsonl"))  # nothing ran


def test_kept_arrays_beyond_the_disk_limit_and_hours_of_work_are_refused(tmp_path: Path) -> None:
    sweep = parse_sweep(frame_sweep_toml("kept", "speed = [40.0, 50.0]", options='histories = ["p1.displacement"]'))
    with pytest.raises(ValueError, match=r"keep about .* of arrays .*more than the 1e-06 GiB allowed \(--max-disk\)"):
        run_sweep(sweep, tmp_path / "a", workers=1, progress=False, limits=SweepLimits(disk_gib=1e-6))
    with pytest.raises(ValueError, match=r"CPU time .*more than the 1e-09 h allowed \(--max-cpu-hours\)"):
        run_sweep(sweep, tmp_path / "b", workers=1, progress=False, limits=SweepLimits(cpu_hours=1e-9))


def test_a_long_sweep_is_announced_with_its_estimate(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    sweep = parse_sweep(frame_sweep_toml("announced", "speed = [40.0, 50.0]"))
    run_sweep(sweep, tmp_path / "s", workers=1, progress=True, limits=SweepLimits(announce_s=1e-9))
    err = capsys.readouterr().err
    assert "announced: estimate: 2 case(s)" in err and "samples (steps × channels)" in err and "CPU time" in err


@pytest.mark.parametrize(("argv", "why"), [
    (["--line-speed", "1e9"], "line_speed_kmh = 1e+09 km/h: its maximum design speed"),
    (["--line-speed", "1e6"], "beyond the 720 km/h of any train the tool models"),
    (["--step", "1e-7"], "gives 1400000001 speeds from 100 to 240 km/h, more than the 5000 a check runs"),
])
def test_vsi_check_refuses_speeds_that_would_not_fit_in_memory(argv: list[str], why: str, tmp_path: Path,
                                                               capsys: pytest.CaptureFixture) -> None:
    assert main(["check", *argv, "--trains", "hslm", "--out", str(tmp_path / "c"), "--no-progress"]) == 2
    assert why in _error(capsys, "check")


def test_vsi_check_refuses_a_train_file_of_a_billion_cars(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    train = tmp_path / "big.toml"
    train.write_text('name = "big"\nvehicle = "yang1999_car"\ncount = 1000000000\n', encoding="utf-8")
    assert main(["check", "--train", str(train), "--trains", "hslm", "--out", str(tmp_path / "c"),
                 "--no-progress"]) == 2
    assert "more than the 2000 accepted" in _error(capsys, "check")


def test_vsi_run_refuses_a_run_beyond_its_memory_and_announces_a_long_one(tmp_path: Path, monkeypatch,  # noqa: ANN001
                                                                          capsys: pytest.CaptureFixture) -> None:
    from scenarios.cli import estimate

    toml = tmp_path / "force.toml"
    toml.write_text(frame_sweep_toml("force", "").split("[sweep]")[0], encoding="utf-8")
    run = ["run", str(toml), "--backend", "modal", "--no-plots"]
    assert main([*run, "--out", str(tmp_path / "a"), "--max-memory", "1e-6"]) == 2
    line = _error(capsys, "run")
    assert "steps × " in line and "more memory than the 1e-06 GiB allowed (--max-memory)" in line
    monkeypatch.setattr(estimate, "ANNOUNCE_S", 0.0)
    assert main([*run, "--out", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert "steps × " in err and "of CPU time" in err


if sys.platform == "win32":  # pragma: no cover - the CLI's paths are POSIX here
    pytestmark = pytest.mark.skip("POSIX paths")
