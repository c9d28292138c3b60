"""The braking study (scenarios.braking_study), quick form: what its numbers must satisfy.

Checked against physics rather than pinned numbers:

* the change of speed alone (no longitudinal force) moves the sway and the deck deflection by little
  (< 20 % and < 5 % of the vertical-only values): at 1 m/s² the motion hardly changes in one crossing;
* the train's braking force on the deck is what sways the frame: with it the peak sway is larger than the
  vertical-only one on every frame and for every bay the braking starts at;
* the column bases take the braking force back: the peak of the summed base shears exceeds the
  braking force acting while the train is on the deck (M·a), less the share still on the approach
  (there are fewer axles on the deck than in the train), i.e. at least half of M·a;
* the EN 1991-2 characteristic braking load (20 kN/m) is far larger than a 1 m/s² train's own, and sways
  the frame more.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scenarios.braking_study.study import FRAMES, main


@pytest.mark.slow
def test_braking_study_quick(tmp_path: Path) -> None:
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "braking_study.json").read_text(encoding="utf-8"))
    for frame in FRAMES:
        cases = data[frame]["cases"]
        v = cases["vertical"]
        braking = [k for k in cases if k.startswith("braking")]
        assert braking, frame
        for k in braking:
            d = cases[k.replace("braking", "decelerating")]
            assert abs(d["sway_m"] / v["sway_m"] - 1) < 0.2 and abs(d["deflection_m"] / v["deflection_m"] - 1) < 0.05
            assert cases[k]["sway_m"] > 1.5 * v["sway_m"], (frame, k)
        assert max(cases[k]["base_shear_N"] for k in braking) > 0.5 * data[frame]["braking_force_N"]
        assert cases["EN 1991-2"]["sway_m"] > max(cases[k]["sway_m"] for k in braking)
    for name in ("braking_study.md", "peaks.png", *(f"{f}_sway.png" for f in FRAMES)):
        assert (tmp_path / name).stat().st_size > 500, name
