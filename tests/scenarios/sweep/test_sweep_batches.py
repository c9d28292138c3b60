"""Sweeps in batches: the cases of one structure reach the back end together, and the store writes batches.

Moving-force cases of one set of modes are integrated in one recursion call (`MovingLoadModel.histories`)
over all their speeds and spacings; coupled cases that differ only in speed re-run one Exudyn system;
neither repeats an eigen-solution for a case that differs in speed or damping. The batched numbers are
those of one passage at a time: the modal recursion filters each run on its own record (the padding of
shorter runs in a batch comes after their last sample), so they agree to round-off (measured: equal to
the last bit here; 1e-12 allows a BLAS product of another shape).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import frame_sweep_toml

from fe_frame.solver import moving_load
from scenarios import parse_sweep, run_sweep
from scenarios.sweep.store import scan

#: 4 speeds × 3 spacings of 5 forces on the Table 2.1 frame (moving-force cases of a few hundred steps).
SWEEP = frame_sweep_toml("batches", "speed = [40.0, 50.0, 60.0, 70.0]\nspacing = [0.5, 1.0, 1.5]", forces=5,
                         options="spectrum_bins = 16")


def _count_histories(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    calls: list[int] = []
    real = moving_load.MovingLoadModel.histories

    def counting(self, runs, dt, **kwargs):  # noqa: ANN001, ANN003, ANN202
        calls.append(len(runs))
        return real(self, runs, dt, **kwargs)

    monkeypatch.setattr(moving_load.MovingLoadModel, "histories", counting)
    return calls


def test_a_moving_force_sweep_is_one_recursion_call_and_one_batch_file(tmp_path: Path, monkeypatch,  # noqa: ANN001
                                                                        count_eigen_solves) -> None:
    from fe_frame.fem import model_cache

    one = SWEEP.replace("speed = [40.0, 50.0, 60.0, 70.0]\nspacing = [0.5, 1.0, 1.5]", "speed = [40.0]")
    run_sweep(parse_sweep(one), tmp_path / "one", workers=1, progress=False)
    solves_of_one_case = count_eigen_solves["n"]  # the model's modes, and those the mode rule asks for
    model_cache.clear()
    count_eigen_solves["n"] = 0
    calls = _count_histories(monkeypatch)
    out = tmp_path / "s"
    s = run_sweep(parse_sweep(SWEEP), out, workers=1, progress=False)
    assert s.n_ok == 12
    assert calls == [12]  # the 12 passages of the one set of modes in one call
    assert count_eigen_solves["n"] == solves_of_one_case
    assert len(list((out / "cases").glob("*.jsonl"))) == 1 and len(list((out / "cases").glob("*.npz"))) == 1


def test_batched_cases_give_the_numbers_of_single_passages(tmp_path: Path) -> None:
    from scenarios.backends import simulate

    sweep = parse_sweep(SWEEP)
    out = tmp_path / "s"
    run_sweep(sweep, out, workers=1, progress=False)
    stored, _ = scan(out)
    for case in list(sweep.cases())[::5]:
        scenario = sweep.case_scenario(case.params)
        alone = simulate(scenario, "modal").peaks()  # one passage, the per-passage API
        row = stored[case.case_id].record["row"]
        for k in ("p1.displacement", "p1.velocity", "p1.acceleration"):
            assert row[k] == pytest.approx(alone[k], rel=1e-12), (case.params, k)


def test_a_damping_axis_costs_no_eigen_solve_of_its_own(tmp_path: Path, count_eigen_solves) -> None:  # noqa: ANN001
    text = frame_sweep_toml("zeta", "speed = [40.0, 60.0]\nzeta = [0.01, 0.02, 0.05]")
    text = text.replace("[[outputs]]", '[damping]\ntype = "rayleigh"\nzeta = 0.02\nmodes = [1, 2]\n\n[[outputs]]', 1)
    run_sweep(parse_sweep(text.replace("zeta = [0.01, 0.02, 0.05]", "zeta = 0.02")), tmp_path / "one", workers=1,
              progress=False)
    solves_of_one_damping = count_eigen_solves["n"]
    s = run_sweep(parse_sweep(text), tmp_path / "s", workers=1, progress=False)
    assert s.n_ok == 6 and count_eigen_solves["n"] == solves_of_one_damping


@pytest.mark.parametrize("workers", [1, 2])
def test_the_batch_split_keeps_every_worker_busy_and_the_table_whole(tmp_path: Path, workers: int) -> None:
    from scenarios.sweep.plan import plan

    sweep = parse_sweep(SWEEP)
    work = plan(sweep, lambda c: True, workers)
    assert sum(len(t.cases) for t in work.tasks) == 12
    assert len(work.tasks) == (1 if workers == 1 else 6)  # ceil(12 / (4 per worker × 2 workers)) = 2 cases each
    s = run_sweep(sweep, tmp_path / "s", workers=workers, progress=False)
    assert s.n_ok == 12 and len(scan(tmp_path / "s")[0]) == 12


def test_coupled_cases_of_one_speed_series_rerun_one_exudyn_system(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    pytest.importorskip("exudyn")
    import exudyn_models.backend as eb

    built: list[float] = []
    real = eb.ExudynSystem.__init__

    def counting(self, scenario, **kwargs):  # noqa: ANN001, ANN003, ANN202
        built.append(scenario.speed)
        real(self, scenario, **kwargs)

    monkeypatch.setattr(eb.ExudynSystem, "__init__", counting)
    text = frame_sweep_toml("coupled", "speed = [40.0, 50.0, 60.0]\nbackend = \"exudyn\"\nn_modes = 4")
    text = text.replace('loads = [50.0]', 'vehicle = "neves_sprung_mass"\ncount = 1')
    sweep = parse_sweep(text)
    s = run_sweep(sweep, tmp_path / "s", workers=1, progress=False)
    assert s.n_ok == 3 and built == [40.0]  # one system, re-run at 50 and 60 m/s
    from scenarios.backends import simulate

    stored, _ = scan(tmp_path / "s")
    case = list(sweep.cases())[2]
    fresh = simulate(sweep.case_scenario(case.params), "exudyn").peaks()
    row = stored[case.case_id].record["row"]
    assert np.isclose(row["p1.displacement"], fresh["p1.displacement"], rtol=1e-12, atol=0)


def test_rows_are_those_of_fully_checked_results_without_their_low_pass(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    """A sweep's worker leaves the filtered accelerations out of the plausibility check (no row carries them):
    no low-pass runs, and every row equals the one of the same passage checked in full."""
    from fe_frame.post import plausibility
    from scenarios.backends import simulate
    from scenarios.sweep.case import case_row

    filtered: list[int] = []
    real = plausibility.lowpass
    monkeypatch.setattr(plausibility, "lowpass", lambda *a, **k: filtered.append(1) or real(*a, **k))
    sweep = parse_sweep(SWEEP)
    out = tmp_path / "s"
    run_sweep(sweep, out, workers=1, progress=False)
    assert filtered == []
    stored, _ = scan(out)
    for case in sweep.cases():
        scenario = sweep.case_scenario(case.params)
        result = simulate(scenario, "modal")
        assert result.metadata.plausibility.filtered_peaks  # outside a sweep's worker: checked in full
        row, _ = case_row(scenario, result, sweep.options, spectrum_f_max=None, spacing=case.params["spacing"])
        got = stored[case.case_id].record["row"]
        assert got.keys() == row.keys()
        assert all(got[k] == v or (v != v and got[k] != got[k]) for k, v in row.items()), case.params  # NaN = NaN
    assert len(filtered) == sweep.n_cases
