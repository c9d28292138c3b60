"""One process-pool helper (`fe_frame.parallel.process_pool`): every worker's BLAS on one thread, whatever the
start method, and no other pool in the packages."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import REPO

from fe_frame.parallel import process_pool


def _blas_threads() -> list[int]:
    from threadpoolctl import threadpool_info

    np.ones((4, 4)) @ np.ones((4, 4))  # BLAS is loaded
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def _held(x: int) -> int:
    return _HELD["x"] + x


_HELD: dict = {}


def _hold(x: int) -> None:
    _HELD["x"] = x


@pytest.mark.parametrize("start_method", [None, "spawn"])
def test_workers_run_blas_on_one_thread_and_the_callers_initializer(start_method: str | None) -> None:
    with process_pool(2, initializer=_hold, initargs=(40,), start_method=start_method) as pool:
        threads = [pool.submit(_blas_threads).result() for _ in range(2)]
        assert pool.submit(_held, 2).result() == 42
    assert all(t and set(t) == {1} for t in threads), threads


def test_a_bad_worker_count_is_named() -> None:
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        process_pool(0)


def test_no_module_builds_a_process_pool_of_its_own() -> None:
    """The moving-load fast path, the EN check, the sweep engine and the reduction study all use the helper."""
    own = []
    for package in ("fe_frame", "exudyn_models", "scenarios"):
        for path in (REPO / package).rglob("*.py"):
            if path.name == "parallel.py" and path.parent.name == "fe_frame":
                continue
            if re.search(r"ProcessPoolExecutor\(|multiprocessing\.Pool\(|get_context\(", path.read_text("utf-8")):
                own.append(str(path.relative_to(REPO)))
    assert own == []
    users = [p for p in ("fe_frame/solver/moving_load_peaks.py", "fe_frame/dynamic_check/en1991_sweep.py",
                         "scenarios/sweep/executors.py", "scenarios/reduction_study/study.py")
             if "process_pool(" in (REPO / p).read_text("utf-8")]
    assert len(users) == 4, users
