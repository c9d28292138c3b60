"""The process that imports matplotlib while a command starts and draws its figures (`PlottingProcess`)."""

from __future__ import annotations

import os
import sys
from dataclasses import replace

import pytest

from scenarios.plotting.plotting_process import PlottingProcess


def _pid_and_modules(names: tuple[str, ...]) -> tuple[int, list[bool]]:
    return os.getpid(), [n in sys.modules for n in names]


def _fail(message: str) -> None:
    raise ValueError(message)


def test_calls_run_in_a_process_holding_matplotlib_and_the_preloaded_modules() -> None:
    plotting = PlottingProcess.start(("scenarios.check.check_figures",))
    if plotting is None:
        pytest.skip("no fork on this platform")
    try:
        pid, loaded = plotting.call(_pid_and_modules, ("matplotlib.pyplot", "scenarios.check.check_figures"))
        assert pid != os.getpid() and loaded == [True, True]
        with pytest.raises(ValueError, match="bad figure"):  # its exception raised here; the process goes on
            plotting.call(_fail, "bad figure")
        assert plotting.call(_pid_and_modules, ())[0] == pid
    finally:
        plotting.close()
    assert plotting.call(_pid_and_modules, ())[0] == os.getpid()  # closed: the call runs here


def test_vsi_check_draws_its_figures_in_the_plotting_process(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The figures come from the process `vsi` started (this process never imports them for the check).
    import scenarios.check.en1991_check as check
    from scenarios.cli.main import main

    calls = []
    real = PlottingProcess.call

    def call(self, func, *args):  # noqa: ANN001, ANN002, ANN202
        calls.append(func.__name__)
        return real(self, func, *args)

    monkeypatch.setattr(PlottingProcess, "call", call)
    small = check.BUILTIN_CHECKS[check.DEFAULT_CHECK]
    few = replace(small.settings, line_speed_kmh=100.0, start_kmh=110.0, step_kmh=10.0, refine_tolerance=None)
    monkeypatch.setitem(check.BUILTIN_CHECKS, "small", check.BuiltinCheck(small.scenario, few, "two speeds"))
    out = tmp_path / "c"
    assert main(["check", "--builtin", "small", "--trains", "hslm", "--no-progress", "--jobs", "1",
                 "--out", str(out)]) == 0
    assert calls == ["plot_check"]
    assert (out / "acceleration.png").stat().st_size > 0 and (out / "dynamic_factor.png").stat().st_size > 0
