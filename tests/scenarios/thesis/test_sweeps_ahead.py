"""`scenarios.thesis.sweeps_ahead`: a study's sweeps run ahead on threads give the sweeps run one by one.

The §2.3 quick impact-factor and beam-length sweeps (two frames each, Exudyn modal path), started
together inside `sweeps_ahead` on a shared pool of two workers, against the same sweeps run one after
another into another folder: the curves, the tables and every stored array equal bit for bit (the
cases are the same batches; nothing in a case depends on which thread submitted it). A block left on
a Ctrl-C stops its running sweeps with what they finished stored and drops the others: a rerun ends
with the same results, running exactly the cases not stored. A sweep that cannot run raises where its result is asked
for, and the others still run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from scenarios.sweep.executors import shared_workers
from scenarios.thesis.bay_frames_beam_length import start_length_sweeps
from scenarios.thesis.bay_frames_impact_factor import start_impact_sweep
from scenarios.thesis.bay_frames_parameters import QUICK
from scenarios.thesis.sweeps import StudySettings, StudySweep
from scenarios.thesis.sweeps_ahead import SWEEPS_AHEAD, start_study_sweep, sweeps_ahead


def _run(out: Path, *, ahead: bool) -> tuple[dict, list[StudySweep]]:
    settings = StudySettings(out, "exudyn", True, 2, False)
    with shared_workers(2):
        if ahead:
            with sweeps_ahead():
                impacts = [start_impact_sweep(n, L1, QUICK, settings) for n, L1 in QUICK.if_frames]
                lengths = start_length_sweeps(QUICK, settings)
                curves = [finish() for finish in impacts]
                runs, sws = lengths()
        else:  # outside the block each sweep runs at once, one after another
            curves = [start_impact_sweep(n, L1, QUICK, settings)() for n, L1 in QUICK.if_frames]
            runs, sws = start_length_sweeps(QUICK, settings)()
    return {"curves": [c for c, _ in curves], "runs": runs}, [sw for _, sw in curves] + sws


def _assert_same(a: tuple[dict, list[StudySweep]], b: tuple[dict, list[StudySweep]]) -> None:
    (ra, sa), (rb, sb) = a, b
    for ca, cb in zip(ra["curves"], rb["curves"], strict=True):
        for k in ("speeds", "on_beam", "on_frame", "whole"):
            np.testing.assert_array_equal(getattr(ca, k), getattr(cb, k))
    assert ra["runs"].keys() == rb["runs"].keys()
    for key, (t, u, deck) in ra["runs"].items():
        np.testing.assert_array_equal(t, rb["runs"][key][0])
        assert deck == rb["runs"][key][2]
        for p in u:
            np.testing.assert_array_equal(u[p], rb["runs"][key][1][p])
    assert [s.name for s in sa] == [s.name for s in sb]
    for x, y in zip(sa, sb, strict=True):
        assert x.n_cases == y.n_cases
        for var in x.table.data_vars:
            if var == "wall_time_s":  # a case's run time, the one column that may differ
                continue
            np.testing.assert_array_equal(x.table[var].values, y.table[var].values)
        for cid in x.stored:
            got, want = x.arrays(cid), y.arrays(cid)
            assert got.keys() == want.keys()
            for k in got:
                np.testing.assert_array_equal(got[k], want[k])


def test_sweeps_run_ahead_equal_the_sweeps_run_one_by_one(tmp_path: Path) -> None:
    sequential = _run(tmp_path / "one_by_one", ahead=False)
    ahead = _run(tmp_path / "ahead", ahead=True)
    _assert_same(ahead, sequential)
    assert all(s.n_run == s.n_cases for s in ahead[1])


def test_a_block_left_on_an_exception_resumes_to_the_same_results(tmp_path: Path) -> None:
    sequential = _run(tmp_path / "one_by_one", ahead=False)
    out = tmp_path / "stopped"
    settings = StudySettings(out, "exudyn", True, 2, False)
    with shared_workers(2), pytest.raises(KeyboardInterrupt), sweeps_ahead():
        for n, L1 in QUICK.if_frames:
            start_impact_sweep(n, L1, QUICK, settings)
        start_length_sweeps(QUICK, settings)
        raise KeyboardInterrupt  # Ctrl-C in the main process while the sweeps run
    # The running sweeps stored what they finished; those not started were dropped.
    stored = {p.parent.name: json.loads(p.read_text())["last_run"]["cases_run"]
              for p in (out / "sweeps").glob("*/manifest.json")}
    assert len(stored) <= SWEEPS_AHEAD
    resumed = _run(out, ahead=True)
    _assert_same(resumed, sequential)
    for s in resumed[1]:
        assert s.n_run == s.n_cases - stored.get(s.name, 0)  # only the cases not stored are run


def test_a_sweep_that_cannot_run_raises_at_its_result_and_the_others_run(tmp_path: Path) -> None:
    settings = StudySettings(tmp_path, "exudyn", True, 2, False)
    with shared_workers(2), sweeps_ahead():
        bad = start_study_sweep("bad", {"structure": {"name": "no_such_structure"}}, settings)
        good = start_impact_sweep(1, 1.0, QUICK, settings)
        with pytest.raises(ValueError, match=r"sweep bad: \[sweep\] is missing"):
            bad.result()
        curves, sw = good()
    assert sw.n_run == sw.n_cases == len(QUICK.sv)
    assert np.all(np.isfinite(curves.whole))
