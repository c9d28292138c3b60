"""Scenario files shipped with the package: the built-in runs, EN checks and example sweeps.

``BUILTIN_DIR`` holds the scenarios of ``vsi run --builtin`` (and the default of ``vsi run`` and
``vsi check``), ``CHECK_BUILTIN_DIR`` the extra bridges of ``vsi check --builtin``, ``SWEEPS_DIR`` the
sweep files of the README and the thesis studies, ``EXAMPLES_DIR`` the annotated examples.
``thesis.json`` is the package's copy of the thesis's
numbers (the steering repository's ``shared/reference/thesis.json``; a test keeps the two identical), read by
`thesis_numbers`.
"""

import json
from functools import cache
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent
BUILTIN_DIR = DATA_DIR / "builtin"
CHECK_BUILTIN_DIR = DATA_DIR / "check_builtin"
SWEEPS_DIR = DATA_DIR / "sweeps"
#: Annotated starting points: your own frame, an HSLM check and a sweep.
EXAMPLES_DIR = DATA_DIR / "examples"
THESIS_JSON = DATA_DIR / "thesis.json"


@cache
def thesis_numbers() -> dict:
    """The thesis's numbers: ``about``, ``parameters``, ``frequencies_hz`` [Hz] and ``responses`` (SI units)."""
    return json.loads(THESIS_JSON.read_text(encoding="utf-8"))

__all__ = ["BUILTIN_DIR", "CHECK_BUILTIN_DIR", "DATA_DIR", "EXAMPLES_DIR", "SWEEPS_DIR", "THESIS_JSON",
           "thesis_numbers"]
