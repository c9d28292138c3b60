"""A damaged case store, two sweeps on one folder, a Dask cluster without workers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, drop_cases, frame_sweep_toml, sweep_rows

from scenarios import parse_sweep, run_sweep
from scenarios.cli.main import main
from scenarios.sweep import loop
from scenarios.sweep.store import DAMAGED, LOCK_NAME, batch_file, read_case, sweep_lock

SWEEP = frame_sweep_toml("faults", "speed = [40.0, 55.0, 70.0]", options="spectrum_bins = 8")


def _statuses(out: Path) -> list[str]:
    return [r["status"] for r in sweep_rows(out)]


@pytest.fixture()
def done(tmp_path: Path):  # noqa: ANN201
    sweep = parse_sweep(SWEEP)
    out = tmp_path / "s"
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_ok == 3
    ids = [c.case_id for c in sweep.cases()]
    assert all(read_case(out, i)["arrays"] for i in ids)  # the spectra are kept in .npz files
    return sweep, out, ids


def test_a_truncated_batch_file_is_reported_and_recomputed(done) -> None:  # noqa: ANN001
    sweep, out, ids = done
    path = batch_file(out, ids[1])
    path.write_text(path.read_text()[:40])  # its header line cut: the file names no case
    assert read_case(out, ids[1]) is None
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 3 and s.n_ok == 3 and len(s.damaged) == 1 and path.name in s.damaged[0]
    assert _statuses(out) == ["ok"] * 3 and path.with_name(path.name + ".damaged").exists()


def test_a_batch_file_cut_after_its_second_record_loses_only_the_third(done) -> None:  # noqa: ANN001
    sweep, out, ids = done
    path = batch_file(out, ids[0])
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:3]) + "\n" + lines[3][:50])  # header, two records, a third cut short
    assert [read_case(out, i)["status"] for i in ids] == ["ok", "ok", DAMAGED]
    s = run_sweep(sweep, out, workers=1, progress=False)
    assert s.n_run == 1 and len(s.damaged) == 1 and ids[2] in s.damaged[0] and "line 4" in s.damaged[0]
    assert _statuses(out) == ["ok"] * 3


def test_a_truncated_npz_is_reported_by_the_table_and_recomputed_by_the_cli(done, capsys) -> None:  # noqa: ANN001
    sweep, out, ids = done
    npz = batch_file(out, ids[0]).with_suffix(".npz")
    npz.write_bytes(npz.read_bytes()[:100])
    from scenarios.sweep.table import write_table

    table = write_table(sweep, out)  # was zipfile.BadZipFile, no table
    assert table["n_ok"] == 0 and _statuses(out) == [DAMAGED] * 3  # the three cases' spectra were in it
    toml = out.parent / "faults.toml"
    toml.write_text(SWEEP, encoding="utf-8")
    assert main(["sweep", str(toml), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "DAMAGED case file recomputed" in err and ids[0] in err and "BadZipFile" in err
    assert _statuses(out) == ["ok"] * 3


def test_a_second_sweep_process_on_the_same_folder_is_refused(tmp_path: Path) -> None:
    """Two real processes: one holds the folder's lock, `vsi sweep` in another refuses naming its PID."""
    out = tmp_path / "s"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys; from pathlib import Path; from scenarios.sweep.store import sweep_lock\n"
         f"with sweep_lock(Path({str(out)!r})):\n    print('locked', flush=True); sys.stdin.readline()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert holder.stdout.readline().strip() == "locked"
        toml = tmp_path / "faults.toml"
        toml.write_text(SWEEP, encoding="utf-8")
        second = subprocess.run([sys.executable, "-m", "scenarios.cli.main", "sweep", str(toml), "--out", str(out),
                                 "--workers", "1", "--no-progress"], capture_output=True, text=True, env=env,
                                timeout=120)
        assert second.returncode == 2
        assert f"PID {holder.pid}" in second.stderr and "in use by another vsi sweep" in second.stderr
        assert "Traceback" not in second.stderr and not list((out / "cases").glob("*.jsonl"))
    finally:
        holder.communicate("\n", timeout=30)
    assert not (out / LOCK_NAME).exists()  # removed by the holder as it finished: no stale lock left
    with sweep_lock(out):  # released when the holder exits
        assert (out / LOCK_NAME).read_text().strip() == str(os.getpid())
    assert not (out / LOCK_NAME).exists()


def test_a_dask_cluster_without_workers_stops_the_sweep_and_keeps_the_stored_cases(done, monkeypatch) -> None:  # noqa: ANN001
    distributed = pytest.importorskip("distributed")
    sweep, out, ids = done
    drop_cases(out, {ids[2]})
    monkeypatch.setattr(loop, "WATCHDOG_POLL_S", 0.2)
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster:
        with pytest.raises(RuntimeError, match="no worker for 1 s; 0 case"):
            run_sweep(sweep, out, scheduler=cluster.scheduler_address, progress=False, no_worker_timeout_s=1.0)
    assert [read_case(out, i) is not None for i in ids] == [True, True, False]
