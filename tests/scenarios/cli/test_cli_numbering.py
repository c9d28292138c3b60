"""`vsi modes` echoes the cracks (text and JSON) and, with --numbering, draws the numbering they refer to."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from matplotlib.image import imread

from scenarios.cli.main import main

STRUCTURE = """
name = "section_5_1_frame_1_bay"
[[cracks]]
point = 11
depth_ratio = 0.4
[[cracks]]
member = 0
position = 3.0
depth_ratio = 0.2
"""


def test_vsi_modes_echoes_cracks_and_draws_the_numbering(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "s.toml"
    f.write_text(STRUCTURE)
    js = tmp_path / "m.json"
    assert main(["modes", str(f), "--n-modes", "2", "--no-plots", "--numbering", "--out", str(tmp_path),
                 "--json", str(js)]) == 0
    out = capsys.readouterr().out
    # Point 11 is the centre of element 10, the middle of the 35 m beam (member 1) at 17.5 m;
    # 3 m up the left column (member 0, 5 m elements) is element 0, point 1.
    assert "crack: member 1 at 17.5 m from its start, a/h = 0.4 (plane strain): element 10, thesis point 11" in out
    assert "crack: member 0 at 3 m from its start, a/h = 0.2 (plane strain): element 0, thesis point 1" in out
    record = json.loads(js.read_text())
    assert [(c["member"], c["point"], c["depth_ratio"]) for c in record["cracks"]] == [(1, 11, 0.4), (0, 1, 0.2)]
    png = Path(record["numbering_plot"])
    assert png.name == "section_5_1_frame_1_bay_numbering.png"
    assert imread(png).shape[1] > 800


def test_vsi_modes_says_when_there_is_no_crack(capsys: pytest.CaptureFixture) -> None:
    assert main(["modes", "--name", "table_2_1_frame_1_bay", "--n-modes", "1", "--no-plots"]) == 0
    assert "no cracks" in capsys.readouterr().out
