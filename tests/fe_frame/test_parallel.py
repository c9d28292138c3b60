"""One process-pool helper (`fe_frame.parallel.process_pool`): every worker's BLAS on one thread, whatever the
start method, and no other pool in the packages."""

from __future__ import annotations

import re
import sys

import numpy as np
import pytest
from conftest import REPO

from fe_frame.parallel import process_pool, retain_freed_memory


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


def _page_faults_of_passages() -> int:
    """Minor page faults of the EN filter on 20 records of 21 points, 6000 … 7900 samples (a speed sweep's)."""
    import resource

    from fe_frame.post.filters import lowpass

    y = np.random.default_rng(0).standard_normal((21, 8000))
    lowpass(y, 1.7e-3, 30.0)  # the heap grows to the largest temporaries once
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for n in range(6000, 8000, 100):
        lowpass(y[:, :n], 1.7e-3, 30.0)
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_workers_keep_the_memory_they_free() -> None:
    # glibc maps the filter's few-MB temporaries afresh as their sizes change (measured 51641 page
    # faults over these records in a fresh interpreter); kept on the heap, they reuse its pages
    # (measured 175).
    with process_pool(1) as pool:
        assert pool.submit(_page_faults_of_passages).result() < 2000
    assert retain_freed_memory()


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
