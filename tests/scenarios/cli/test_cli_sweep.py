"""`vsi sweep` end to end: interrupt and resume, failing cases, parallel and serial tables, `vsi plot`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import assert_same_tables, frame_sweep_toml, on_each_case, stored_cases, sweep_rows

from scenarios.cli.main import main

#: 5 forces of 50 N on the Table 2.1 frame (the thesis's §2.3.1.3), 4 speeds × 3 spacings:
#: 12 moving-force cases in 4 groups (one per speed) on the fast path, each a few hundred steps.
SWEEP = frame_sweep_toml(
    "small_sweep", "speed = [40.0, 50.0, 60.0, 70.0]\nspacing = [0.5, 1.0, 1.5]", forces=5,
    outputs='[[outputs]]\nname = "column"\nmember = 0\nxi = 0.5\ndirection = "horizontal"\n',
    options='histories = ["p1.displacement"]\nspectrum_bins = 64')

#: The same without superposition: each case integrates its own train.
SWEEP_DIRECT = frame_sweep_toml(
    "direct", "speed = [40.0, 50.0, 60.0, 70.0]\ncars = [1, 2]", forces=5,
    outputs='[[outputs]]\nname = "column"\nmember = 0\nxi = 0.5\ndirection = "horizontal"\n',
    options='histories = ["p1.displacement"]\nspectrum_bins = 64\nsuperposition = "off"')


def _interrupt_at(speed: float, monkeypatch: pytest.MonkeyPatch) -> None:
    def stop(scenario):  # noqa: ANN001, ANN202
        if scenario.speed == speed:
            raise KeyboardInterrupt

    on_each_case(monkeypatch, stop)


@pytest.mark.parametrize("workers", [1, 2])
def test_an_interrupted_sweep_resumes_to_the_uninterrupted_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, workers: int
) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP)
    full, part = tmp_path / "full", tmp_path / "part"
    assert main(["sweep", str(f), "--out", str(full), "--workers", "1", "--no-progress"]) == 0

    with monkeypatch.context() as m:
        _interrupt_at(60.0, m)  # the third of four speeds
        assert main(["sweep", str(f), "--out", str(part), "--workers", str(workers), "--no-progress"]) == 130
    done_before = stored_cases(part)
    assert 0 < len(done_before) < 12 and set(done_before.values()) == {"ok"}
    assert not (part / "sweep.csv").exists()  # no table from an interrupted run

    calls: list[float] = []
    on_each_case(monkeypatch, lambda scenario: calls.append(scenario.speed))
    assert main(["sweep", str(f), "--out", str(part), "--workers", "1", "--no-progress"]) == 0
    # One run per missing case: those finished before the interruption are kept.
    assert 60.0 in calls and len(calls) == 12 - len(done_before)
    assert_same_tables(full, part)
    # A third run has nothing left to do.
    calls.clear()
    assert main(["sweep", str(f), "--out", str(part), "--workers", "1", "--no-progress"]) == 0
    assert calls == []


def test_a_failing_case_is_recorded_and_the_others_complete(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP_DIRECT)
    out = tmp_path / "out"

    def failing(scenario):  # noqa: ANN001, ANN202
        if scenario.speed == 50.0 and len(scenario.train.vehicles) == 2:
            raise ValueError(f"made to fail at speed = {scenario.speed}")

    with monkeypatch.context() as m:
        on_each_case(m, failing)
        assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-progress"]) == 1
    rows = sweep_rows(out)
    assert len(rows) == 8
    bad = [r for r in rows if r["status"] == "error"]
    assert [(r["speed"], r["cars"]) for r in bad] == [("50.0", "2")]
    assert "ValueError: made to fail at speed = 50.0" in bad[0]["error"]
    assert bad[0]["p1.displacement"] == ""
    assert all(r["status"] == "ok" and float(r["p1.dmf"]) > 0 for r in rows if r is not bad[0])
    assert "FAILED" in capsys.readouterr().out
    # Failed cases stay failed on a plain rerun and are run again with --retry-failed.
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-progress"]) == 1
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-progress", "--retry-failed"]) == 0
    assert all(r["status"] == "ok" for r in sweep_rows(out))


def test_parallel_workers_give_the_serial_table_and_files_beside_it(tmp_path: Path) -> None:
    import json

    import xarray as xr

    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP_DIRECT)
    assert main(["sweep", str(f), "--out", str(tmp_path / "serial"), "--workers", "1", "--no-progress"]) == 0
    assert main(["sweep", str(f), "--out", str(tmp_path / "pool"), "--workers", "2", "--no-progress"]) == 0
    assert_same_tables(tmp_path / "serial", tmp_path / "pool")
    out = tmp_path / "pool"
    assert (out / "sweep.toml").read_text() == SWEEP_DIRECT
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["software"]["frame_vsi"] and manifest["n_cases"] == 8
    with xr.open_dataset(out / "sweep.nc", engine="scipy") as ds:
        assert ds["p1.dmf"].dims == ("speed", "cars") and ds["p1.dmf"].shape == (4, 2)
        assert ds.attrs["scenario_toml"] == SWEEP_DIRECT
        assert json.loads(ds.attrs["software"])["frame_vsi"] == manifest["software"]["frame_vsi"]
        assert ds["spectrum"].dims == ("speed", "cars", "frequency")
        rows = sweep_rows(out)
        assert float(ds["p1.dmf"].sel(speed=60.0, cars=2).item()) == pytest.approx(
            next(float(r["p1.dmf"]) for r in rows if r["speed"] == "60.0" and r["cars"] == "2"), rel=1e-15)
    # Every peak of Result.peaks() is a column, but the moving forces' constant "contact forces"; the derived
    # figures too.
    cols = rows[0].keys()
    for k in ("p1.displacement", "p1.velocity", "p1.acceleration", "column.displacement",
              "p1.dmf", "p1.impact_factor", "Sv", "fft.frequency_hz", "fft.mode"):
        assert k in cols
    assert not [k for k in cols if ".contact_force." in k]


def test_vsi_plot_draws_the_maps_and_one_case(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from PIL import Image

    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["plot", str(out), "--case", "peak", "--animate", "--frames", "6"]) == 0
    plots = out / "plots"
    for name in ("p1_dmf_over_speed.png", "p1_dmf_map_speed_spacing.png", "p1_dmf_surface_speed_spacing.png",
                 "mean_dmf.png", "spectrum_map_speed.png", "spectrum_surface_speed.png", "kept_histories.png"):
        with Image.open(plots / name) as im:
            assert im.size[0] > 400 and im.size[1] > 300, name
            assert np.asarray(im.convert("L")).std() > 5, name  # not a blank canvas
    gif = next(plots.glob("case_*_crossing.gif"))
    with Image.open(gif) as im:
        assert im.n_frames == 6
    assert next(plots.glob("case_*_histories.png")).stat().st_size > 10_000
    assert main(["plot", str(out), "--quantity", "column.displacement"]) == 0
    assert (plots / "column_displacement_map_speed_spacing.png").exists()
    assert main(["plot", str(out), "--quantity", "nothing.here"]) == 2
    with pytest.raises(SystemExit):
        main(["plot"])
    assert main(["plot", str(tmp_path / "nowhere")]) == 2
