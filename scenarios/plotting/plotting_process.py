"""A process that imports the plotting library while a command starts, and draws its figures at its end.

A command whose work is numeric until its figures (`vsi check`: imports, modes, then passages on
one worker process per core) would import matplotlib (~0.8 s of CPU) in a thread while its
workers run, taking that time from them. Forked first, before the command's own imports, a
`PlottingProcess` imports it on the core those imports leave idle, then carries out calls
(`PlottingProcess.call`: a function and picklable arguments, its result sent back) until closed.
"""

from __future__ import annotations

import importlib
import multiprocessing
from collections.abc import Callable, Sequence
from typing import Any


class PlottingProcess:
    """A forked process holding matplotlib (on Agg) and the modules ``preload`` names, serving calls.

    Parameters
    ----------
    preload : sequence of str
        Modules imported after matplotlib (those the calls' functions live in).

    Where processes are not forked (`start` returns None there) there is nothing to gain. `close`
    it when done (the process also ends when this one does: its pipe closes).
    """

    def __init__(self, preload: Sequence[str] = ()) -> None:
        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        # Not a daemon: a call may fork processes of its own (`scenarios.check.check_figures.plot_check`).
        self._process = context.Process(target=_serve, args=(child, self._conn, tuple(preload)), name="plotting")
        self._process.start()
        child.close()

    @classmethod
    def start(cls, preload: Sequence[str] = ()) -> PlottingProcess | None:
        """A new `PlottingProcess`, or None where the platform does not fork."""
        if "fork" not in multiprocessing.get_all_start_methods():
            return None
        return cls(preload)

    def call(self, func: Callable[..., Any], *args: Any) -> Any:
        """``func(*args)`` in the plotting process (its exception raised here); here if that process has gone."""
        try:
            self._conn.send((func, args))
            ok, value = self._conn.recv()
        except (EOFError, OSError):
            self.close()
            return func(*args)
        if not ok:
            raise value
        return value

    def close(self) -> None:
        """End the process (it exits once its end of the pipe closes)."""
        self._conn.close()
        self._process.join(timeout=5.0)
        if self._process.is_alive():
            self._process.terminate()


def _serve(conn: Any, parent_end: Any, preload: tuple[str, ...]) -> None:
    """The plotting process: import, then answer (func, args) with (True, result) or (False, exception)."""
    try:
        _answer(conn, parent_end, preload)
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the command reports it, not this
        return


def _answer(conn: Any, parent_end: Any, preload: tuple[str, ...]) -> None:
    parent_end.close()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    for name in preload:
        importlib.import_module(name)
    while True:
        try:
            func, args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            reply = (True, func(*args))
        except Exception as exc:  # noqa: BLE001 (sent back and raised in the caller)
            reply = (False, exc)
        conn.send(reply)
