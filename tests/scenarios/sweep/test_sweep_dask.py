"""The same sweep on a Dask cluster (an in-process LocalCluster) gives the local table."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import assert_same_tables, frame_sweep_toml

from scenarios import parse_sweep, run_sweep

distributed = pytest.importorskip("distributed")

SWEEP = frame_sweep_toml("dask_sweep", "speed = [40.0, 55.0, 70.0]\nspacing = [0.5, 1.0]\ncars = [2, 3]", forces=3)


def test_dask_local_cluster_gives_the_local_table(tmp_path: Path) -> None:
    sweep = parse_sweep(SWEEP)
    local = run_sweep(sweep, tmp_path / "local", workers=2, progress=False)
    assert local.n_ok == 12
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(sweep, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)
    assert remote.n_ok == 12 and remote.n_run == 12
    # Same arithmetic in another thread: at most last-bit differences of BLAS sums.
    assert_same_tables(tmp_path / "local", tmp_path / "dask")
