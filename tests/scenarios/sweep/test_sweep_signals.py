"""A sweep killed, terminated, hung up on, or stuck on a frozen worker: no orphan, no stale lock, nothing lost.

Real processes: `vsi sweep` with 2 workers runs in a subprocess whose batches are slowed (0.3 s per
case) so that the signal arrives mid-sweep. After ``kill -9`` its workers die with it (they must not
live on holding the folder's lock) and a rerun completes the sweep; SIGTERM and SIGHUP stop it as
Ctrl-C does: one line on stderr, exit code 128 + the signal, the finished batches stored, no worker and
no lock file left. A worker that freezes (SIGSTOP) is given up after its batch's time limit, its cases
recorded as failed, and the sweep goes on.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import REPO, frame_sweep_toml, on_each_case, stored_cases

from scenarios import parse_sweep, run_sweep
from scenarios.sweep import loop
from scenarios.sweep.plan import SweepLimits
from scenarios.sweep.store import LOCK_NAME

SPEEDS = [40.0 + 2.0 * i for i in range(16)]
SWEEP = frame_sweep_toml("signals", f"speed = {SPEEDS}")

#: `vsi sweep` with every case's hand-over delayed by 0.3 s (the workers are forked: they inherit it).
DRIVER = """
import sys, time
from scenarios.sweep import case as sweep_case
from scenarios.cli.main import main
real = sweep_case.simulate_batch
def slow(scenarios, backend, model):
    for i, r in real(scenarios, backend, model):
        time.sleep(0.3)
        yield i, r
sweep_case.simulate_batch = slow
sys.exit(main(sys.argv[1:]))
"""


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie waiting for a parent to reap it has ended)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _workers(pid: int) -> list[int]:
    """The worker processes of ``pid`` (its children but the multiprocessing resource tracker)."""
    with open(f"/proc/{pid}/task/{pid}/children", encoding="ascii") as fh:
        kids = [int(p) for p in fh.read().split()]
    out = []
    for k in kids:
        try:
            with open(f"/proc/{k}/cmdline", "rb") as fh:
                if b"resource_tracker" not in fh.read():
                    out.append(k)
        except FileNotFoundError:
            continue
    return out


def _start(tmp_path: Path) -> tuple[subprocess.Popen, Path, Path, list[int]]:
    toml = tmp_path / "signals.toml"
    toml.write_text(SWEEP, encoding="utf-8")
    out = tmp_path / "s"
    proc = subprocess.Popen([sys.executable, "-c", DRIVER, "sweep", str(toml), "--out", str(out), "--workers", "2",
                             "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(REPO)})
    deadline = time.monotonic() + 120
    while not (list((out / "cases").glob("*.jsonl")) if (out / "cases").is_dir() else []):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no batch stored in 120 s"
        time.sleep(0.1)
    workers = _workers(proc.pid)
    assert len(workers) == 2, workers
    return proc, toml, out, workers


def _gone(pids: list[int], timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not any(_alive(p) for p in pids)


def _rerun(toml: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "scenarios.cli.main", "sweep", str(toml), "--out", str(out),
                           "--workers", "2", "--no-progress"], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(REPO)})


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_takes_the_workers_with_it_and_the_rerun_is_not_refused(tmp_path: Path) -> None:
    proc, toml, out, workers = _start(tmp_path)
    proc.kill()
    proc.communicate(timeout=30)
    assert _gone(workers), "workers outlived their killed parent"
    again = _rerun(toml, out)
    assert again.returncode == 0, again.stderr  # was: "in use by another vsi sweep (PID <dead pid>)"
    assert sorted(stored_cases(out).values()) == ["ok"] * len(SPEEDS)
    assert not (out / LOCK_NAME).exists()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_stop_the_sweep_as_ctrl_c_does(tmp_path: Path, signum: int) -> None:
    proc, toml, out, workers = _start(tmp_path)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and f"interrupted by {signal.Signals(signum).name}" in lines[0], err
    assert _gone(workers) and not (out / LOCK_NAME).exists()
    kept = stored_cases(out)
    assert 0 < len(kept) < len(SPEEDS) and set(kept.values()) == {"ok"}
    again = _rerun(toml, out)
    assert again.returncode == 0, again.stderr
    assert len(stored_cases(out)) == len(SPEEDS)


def test_a_frozen_worker_is_given_up_and_the_sweep_goes_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(loop, "WATCHDOG_POLL_S", 0.2)

    def freeze(scenario):  # noqa: ANN001, ANN202
        if scenario.speed == SPEEDS[3]:
            os.kill(os.getpid(), signal.SIGSTOP)  # in the worker: it stops, as `kill -STOP` would stop it

    on_each_case(monkeypatch, freeze)
    t0 = time.monotonic()
    s = run_sweep(parse_sweep(SWEEP), tmp_path / "s", workers=2, progress=False,
                  limits=SweepLimits(case_time_limit_s=5.0))
    assert time.monotonic() - t0 < 120
    assert s.n_failed >= 1 and s.n_ok + s.n_failed == len(SPEEDS)
    from conftest import sweep_rows

    failed = [r for r in sweep_rows(tmp_path / "s") if r["status"] == "error"]
    assert float(failed[0]["speed"]) == SPEEDS[3] or any(float(r["speed"]) == SPEEDS[3] for r in failed)
    assert all("froze or stopped" in r["error"] for r in failed)
