"""A sweep table names modes by their shapes (scenarios.sweep.mode_tracking): f<k>_hz is one physical mode."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scenarios.cli.main import main
from scenarios.sweep.table import read_rows

#: Two forces over a 3-span frame whose middle span cracks from a/h = 0.6 to 0.8: its deck mode falls
#: through the 7.56 Hz mode (between 0.7 and 0.75), so by frequency order f1 and f2 swap.
SWEEP = """
name = "crossing"
[structure]
kind = "frame"
bay_lengths = [25.0, 25.0, 25.0]
storey_heights = [10.0]
element_size = 2.5
[structure.beam_section]
E = 3.0e10
A = 7.0
I = 3.5
m = 1.8e4
b = 4.0
h = 1.75
[structure.column_section]
E = 3.0e10
A = 6.0
I = 4.5
m = 1.5e4
[[structure.cracks]]
member = 3
position = 12.5
depth_ratio = 0.3
[train]
loads = [100e3, 100e3]
spacing = 10.0
[run]
speed = 30.0
dt = 2e-3
free_vibration = 0.2
[[outputs]]
name = "mid2"
deck_x = 37.5
[sweep]
crack_depth = [0.6, 0.7, 0.75, 0.8]
[sweep.options]
spectrum_bins = 0
"""


def test_a_crack_depth_sweep_keeps_each_frequency_column_one_mode(tmp_path: Path) -> None:
    f = tmp_path / "crossing.toml"
    f.write_text(SWEEP)
    assert main(["sweep", str(f), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"]) == 0
    rows = read_rows(tmp_path / "out" / "sweep.csv")  # by name: the headers carry their units
    f1 = np.array([float(r["f1_hz"]) for r in rows])
    f2 = np.array([float(r["f2_hz"]) for r in rows])
    # f1 is the mode the crack hardly touches (7.56 Hz within 0.01 %), f2 the cracked span's deck mode, falling
    # through it; sorted by frequency they would swap at a/h = 0.75.
    assert np.ptp(f1) < 1e-4 * f1[0]
    assert np.all(np.diff(f2) < 0) and f2[0] > f1[0] > f2[-1]
    assert [r["modes.order"].split()[:2] for r in rows] == [["1", "2"], ["1", "2"], ["2", "1"], ["2", "1"]]
