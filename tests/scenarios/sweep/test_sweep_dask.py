"""The same sweep on a Dask cluster (an in-process LocalCluster) gives the local table; a killed scheduler is named."""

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


def test_a_killed_scheduler_is_named_with_the_stored_cases(tmp_path: Path) -> None:
    """A real scheduler and worker in their own processes; the scheduler is killed (SIGKILL) mid-sweep.

    Was: "ConnectionPool closing" from deep inside distributed. Now one message names the scheduler and
    the cases stored, and the rerun resumes (after the client's 30 s of trying to reconnect).
    """
    import json
    import os
    import subprocess
    import sys
    import time

    from conftest import REPO, stored_cases

    env = {**os.environ, "PYTHONPATH": str(REPO)}
    bin_dir = Path(sys.executable).parent
    sched_file = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", str(sched_file)], env=env, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(sched_file.read_text())["address"]
        worker = subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                   "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # Slow cases: 2 coaches over the thesis viaduct on Exudyn, ~0.3 s each, one worker.
        toml = tmp_path / "slow.toml"
        toml.write_text('name = "slow"\n[structure]\nname = "table_4_2_viaduct_3_bay"\n[train]\nvehicle = '
                        '"lou2005_coach"\ncount = 2\n[run]\nspeed = 50.0\ndt = 0.002\nfree_vibration = 1.0\n'
                        'n_modes = 10\n[[outputs]]\nname = "p1"\ndeck_x = 15.0\n[sweep]\n'
                        'speed = {start = 20.0, stop = 80.0, step = 0.5}\nbackend = "exudyn"\n', encoding="utf-8")
        out = tmp_path / "out"
        sweep = subprocess.Popen([sys.executable, "-m", "scenarios.cli.main", "sweep", str(toml), "--out", str(out),
                                  "--scheduler", address, "--no-progress"], env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        while not (out / "cases").is_dir() or len(list((out / "cases").glob("*.jsonl"))) < 2:
            assert sweep.poll() is None and time.monotonic() < deadline + 120, sweep.communicate()
            time.sleep(0.2)
        scheduler.kill()
        _, err = sweep.communicate(timeout=180)
        n = len(stored_cases(out))
        assert sweep.returncode == 1 and 0 < n < 121
        line = next(x for x in err.splitlines() if x.startswith("vsi sweep: stopped:"))
        assert f"the Dask scheduler {address}" in line and f"{n} case(s) of this run are stored" in line, err
        assert "Traceback" not in err
    finally:
        for p in (worker, scheduler):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait(timeout=30)


def test_a_frozen_dask_worker_does_not_hang_the_sweep(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """One case blocks its worker (a thread of an in-process cluster) for good: past its batch's time limit it is
    recorded as failed, and the other cases finish on the other worker."""
    import threading

    from conftest import on_each_case

    from scenarios.sweep import loop
    from scenarios.sweep.plan import SweepLimits

    monkeypatch.setattr(loop, "WATCHDOG_POLL_S", 0.2)
    release = threading.Event()
    on_each_case(monkeypatch, lambda sc: release.wait(300) if sc.speed == 55.0 else None)
    sweep = parse_sweep(frame_sweep_toml("frozen", "speed = [40.0, 55.0, 70.0, 85.0]"))
    try:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                      dashboard_address=None) as cluster:
            s = run_sweep(sweep, tmp_path / "s", scheduler=cluster.scheduler_address, progress=False,
                          limits=SweepLimits(case_time_limit_s=1.0))
            release.set()
    finally:
        release.set()
    assert s.n_ok == 3 and s.n_failed == 1
    from conftest import sweep_rows

    bad = [r for r in sweep_rows(tmp_path / "s") if r["status"] == "error"]
    assert bad[0]["speed"] == "55.0" and "a frozen or lost Dask worker" in bad[0]["error"]
