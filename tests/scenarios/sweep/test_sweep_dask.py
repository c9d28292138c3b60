"""The same sweep on a Dask cluster (an in-process LocalCluster) gives the local table."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from scenarios import parse_sweep, run_sweep

distributed = pytest.importorskip("distributed")

SWEEP = """
name = "dask_sweep"
[structure]
name = "table_2_1_frame_1_bay"
[train]
loads = [50.0, 50.0, 50.0]
spacing = 1.0
[run]
speed = 10.0
dt = 5e-4
free_vibration = 0.05
[[outputs]]
name = "p1"
point = 6
[sweep]
speed = [40.0, 55.0, 70.0]
spacing = [0.5, 1.0]
cars = [2, 3]
"""


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "sweep.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r.pop("wall_time_s")
    return rows


def test_dask_local_cluster_gives_the_local_table(tmp_path: Path) -> None:
    sweep = parse_sweep(SWEEP)
    local = run_sweep(sweep, tmp_path / "local", workers=2, progress=False)
    assert local.n_ok == 12
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(sweep, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)
    assert remote.n_ok == 12 and remote.n_run == 12
    a, b = _rows(tmp_path / "local"), _rows(tmp_path / "dask")
    assert [r["case_id"] for r in a] == [r["case_id"] for r in b]
    for x, y in zip(a, b):
        for k in x:
            if x[k] != y[k]:
                # Same arithmetic in another thread: at most last-bit differences of BLAS sums.
                assert float(x[k]) == pytest.approx(float(y[k]), rel=1e-12), (x["case_id"], k)
