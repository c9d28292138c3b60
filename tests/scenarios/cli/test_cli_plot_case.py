"""`vsi plot --case` runs the case again on the back end the sweep ran it on, and its numbers are the table's."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import frame_sweep_toml, sweep_rows

import scenarios.sweep.case as sweep_case
from scenarios.cli.main import main


def test_plot_case_peak_reruns_on_the_sweeps_back_end(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Moving forces run on the modal fast path in the sweep (backend_run "modal-<n>"): the case drawn again must
    come from the same back end, so that its raw deck acceleration is the table's (to round-off)."""
    f = tmp_path / "sw.toml"
    f.write_text(frame_sweep_toml("forces", "speed = [20.0, 40.0, 60.0]", forces=3, free_vibration=0.1,
                                  options='dmf_points = ["p1"]'))
    out = tmp_path / "o"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    rows = sweep_rows(out)
    peak = max(rows, key=lambda r: float(r["p1.dmf"]))
    assert peak["backend_run"].startswith("modal-")
    ran = []
    original = sweep_case.simulate_case

    def recording(scenario, backend):  # noqa: ANN001, ANN202
        ran.append((backend, result := original(scenario, backend)))
        return result

    monkeypatch.setattr(sweep_case, "simulate_case", recording)
    capsys.readouterr()
    assert main(["plot", str(out), "--case", "peak"]) == 0
    (backend, result), = ran
    assert backend == "modal" and result.metadata.backend == peak["backend_run"]
    assert result.peaks()["p1.acceleration"] == pytest.approx(float(peak["p1.acceleration"]), rel=1e-9)
    text = capsys.readouterr().out
    assert f"case {peak['case_id']} (speed = {peak['speed']}): running it again on modal, the back end the sweep ran " \
           f"it on ({peak['backend_run']})" in text
