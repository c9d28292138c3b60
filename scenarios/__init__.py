"""scenarios: files, the ``vsi`` command line, sweeps, the EN check and the thesis's studies.

The data flow, from what a user writes to what they read::

    scenario file ─► Scenario ─► simulate(scenario, backend) ─► Result ─► sweep table / report
    scenarios.files              scenarios.backends                       scenarios.sweep, .check, .thesis

The names below are imported on first use (so that ``vsi``, the sweep workers and the studies
load only what they need)::

    from scenarios import load_scenario, simulate
    result = simulate(load_scenario("my_frame.toml"), "exudyn")
"""

from importlib import import_module
from typing import Any

#: Public name -> module that defines it.
_EXPORTS = {
    "BACKENDS": "scenarios.backends",
    "simulate": "scenarios.backends",
    "load_scenario": "scenarios.files.scenario_file",
    "parse_scenario": "scenarios.files.scenario_file",
    "load_structure": "scenarios.files.structure_file",
    "load_sweep": "scenarios.files.sweep_file",
    "parse_sweep": "scenarios.files.sweep_file",
    "SweepFile": "scenarios.files.sweep_file",
    "run_sweep": "scenarios.sweep.engine",
    "SweepSummary": "scenarios.sweep.engine",
    "read_table": "scenarios.sweep.table",
    "read_case": "scenarios.sweep.store",
    "check_scenario": "scenarios.check.en1991_check",
    "write_report": "scenarios.check.en1991_check",
    "BUILTIN_DIR": "scenarios.data",
    "SWEEPS_DIR": "scenarios.data",
    "__version__": "fe_frame",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'scenarios' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
