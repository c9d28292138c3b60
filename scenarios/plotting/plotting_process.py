"""A process that imports the plotting library while a command starts, and draws its figures at its end.

A command whose work is numeric until its figures (`vsi check`: imports, modes, then passages on
one worker process per core) would import matplotlib (~0.8 s of CPU) in a thread while its
workers run, taking that time from them. Forked first, before the command's own imports, a
`PlottingProcess` (one worker of `fe_frame.parallel.process_pool`) imports it on the core those
imports leave idle, then carries out calls (`PlottingProcess.call`: a function and picklable
arguments, its result sent back) until closed.
"""

from __future__ import annotations

import importlib
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from fe_frame.parallel import process_pool


class PlottingProcess:
    """A forked process holding matplotlib (on Agg) and the modules ``preload`` names, serving calls.

    Parameters
    ----------
    preload : sequence of str
        Modules imported after matplotlib (those the calls' functions live in).

    Where processes are not forked (`start` returns None there) there is nothing to gain. `close`
    it when done.
    """

    def __init__(self, preload: Sequence[str] = ()) -> None:
        self._pool = process_pool(1, initializer=_preload, initargs=(tuple(preload),), start_method="fork")
        self._pool.submit(int)  # the worker starts (and imports) now, not at the first call

    @classmethod
    def start(cls, preload: Sequence[str] = ()) -> PlottingProcess | None:
        """A new `PlottingProcess`, or None where the platform does not fork."""
        if "fork" not in multiprocessing.get_all_start_methods():
            return None
        return cls(preload)

    def call(self, func: Callable[..., Any], *args: Any) -> Any:
        """``func(*args)`` in the plotting process (its exception raised here); here if that process has gone."""
        try:
            future = self._pool.submit(func, *args)
        except (BrokenProcessPool, RuntimeError):  # gone, or closed
            return func(*args)
        try:
            return future.result()
        except BrokenProcessPool:
            return func(*args)

    def close(self) -> None:
        """End the process."""
        self._pool.shutdown(wait=True, cancel_futures=True)


def _preload(preload: tuple[str, ...]) -> None:
    """The plotting process's initializer: matplotlib on Agg and pyplot, then ``preload``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    for name in preload:
        importlib.import_module(name)
