"""Figures drawn by the command's worker processes while the main process goes on.

A thesis study alternates sweeps and their figures; drawn in the main process, a figure (0.3–1 s
of matplotlib each, tens per study) keeps both workers idle. Inside `figures_in_workers` a
function marked `drawn` (the figure functions of `scenarios.plotting.thesis_figures`) is handed to
the command's pool (`scenarios.sweep.executors.shared_workers`) and returns its file's path at
once; the block's end waits for every figure and raises the first error. Without a pool of several
workers the figure is drawn in place. A figure whose worker was lost (a pool restarted after a
frozen batch) is drawn again in the main process.
"""

from __future__ import annotations

import importlib
import inspect
import os
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Path])

#: The figures of the block running now: the pool, the process that owns them and the pending jobs.
_ACTIVE: dict[str, Any] = {}


def drawn(fn: F) -> F:
    """Mark figure function ``fn`` (its ``path`` argument: the file it writes; it returns that path) as one
    `figures_in_workers` may hand to a worker."""
    signature = inspect.signature(fn)

    @wraps(fn)
    def draw(*args: Any, **kwargs: Any) -> Path:
        pool = _ACTIVE.get("pool")
        if pool is None or _ACTIVE.get("pid") != os.getpid():  # no block, or a worker: draw here
            return fn(*args, **kwargs)
        path = Path(signature.bind(*args, **kwargs).arguments["path"])
        job = (fn.__module__, fn.__name__, args, kwargs)
        _ACTIVE["jobs"].append((pool.submit(_draw, *job), job))
        return path

    return draw  # type: ignore[return-value]


def _draw(module: str, name: str, args: tuple, kwargs: dict[str, Any]) -> Path:
    """Run figure function ``module.name`` itself (not its `drawn` wrapper) in this process."""
    return getattr(importlib.import_module(module), name).__wrapped__(*args, **kwargs)


@contextmanager
def figures_in_workers() -> Iterator[None]:
    """While the block runs, `drawn` figures go to the command's pool; at its end they are all written."""
    from scenarios.sweep.executors import shared_pool

    pool = shared_pool()
    if pool is None or "pool" in _ACTIVE:
        yield
        return
    jobs: list[tuple[Future, tuple]] = []
    _ACTIVE.update(pool=pool, pid=os.getpid(), jobs=jobs)
    try:
        yield
    except BaseException:  # the study failed: its figures are not waited for
        _ACTIVE.clear()
        for fut, _ in jobs:
            fut.cancel()
        raise
    _ACTIVE.clear()
    for fut, job in jobs:
        try:
            fut.result()
        except BrokenProcessPool:  # its worker is gone with a restarted pool: drawn here
            _draw(*job)
