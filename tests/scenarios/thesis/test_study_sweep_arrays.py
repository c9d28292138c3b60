"""`StudySweep.arrays`: the kept arrays a study reads back case by case, each batch archive read once.

Against `scenarios.sweep.store.load_arrays` (one case, its archive opened for it): the same arrays,
bit for bit, whichever batch the cases come from and in whatever order they are read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import frame_sweep_toml

from scenarios import parse_sweep, run_sweep
from scenarios.sweep import store
from scenarios.sweep.table import read_table
from scenarios.thesis.sweeps import StudySweep

SPEEDS = "speed = [30.0, 40.0, 50.0, 60.0]"


def test_arrays_read_batch_by_batch_are_those_of_each_case(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    out = tmp_path / "s"
    options = 'histories = ["p1.displacement"]\nspectrum_bins = 8'
    # Two batch files: one speed first, then the rest (the stored case is not run again).
    run_sweep(parse_sweep(frame_sweep_toml("arrays", "speed = [30.0]", options=options)), out, workers=1,
              progress=False)
    sweep = parse_sweep(frame_sweep_toml("arrays", SPEEDS, options=options))
    run_sweep(sweep, out, workers=1, progress=False)
    sw = StudySweep("arrays", out, read_table(out), sweep.n_cases, 3, 0.0)
    assert len({e.batch for e in sw.stored.values()}) == 2
    opened: list[int] = []
    real = store.load_arrays_of
    monkeypatch.setattr(store, "load_arrays_of", lambda entries: opened.append(1) or real(entries))
    ids = [c.case_id for c in sweep.cases()]
    for cid in ids + ids[::-1]:  # batch after batch, then back
        got = sw.arrays(cid)
        want = real([sw.stored[cid]])[cid]  # this case alone, its archive opened for it
        assert got.keys() == want.keys() == {"t", "p1.displacement", "spectrum"}
        for k in want:
            np.testing.assert_array_equal(got[k], want[k])
            assert not got[k].flags.writeable
    assert len(opened) == 3  # the 1-case batch, the 3-case batch (both ways in a row), the 1-case batch again
    with pytest.raises(ValueError, match="read-only"):
        sw.arrays(ids[1])["t"][0] = 1.0
