"""The thesis's response numbers and our numbers beside them.

`THESIS_RESPONSES` is the ``responses`` table of shared/reference/thesis.json (numbers
the thesis states or reads off its plots; tests check the copy equals the shared file).
Each study returns `Comparison` rows keyed by the path of the thesis number in that table
(``"section_5_2_dmf_maxima/1_storey/dmf_max"``; list entries by index), and a
`ThesisStudyResult`; `uncovered` lists the thesis numbers no row compares.

What "agrees" means (`Comparison.status`):

* ``"speed_read"``: a speed the thesis read off a 3-D plot at 1 m/s resolution (thesis.json
  ``figure_read``): agreement within `SPEED_TOLERANCE_M_S` (the reading resolution on both
  sides plus the half-width of a resonance peak that a 1 m/s grid resolves).
* ``"value"``: a computed number: agreement within `RELATIVE_TOLERANCE` ("a few per cent").
* ``"exact"``: an integer (a mode number, a crack point): agreement only if equal.
* ``"input"``: a parameter we use as the thesis gives it (it is listed, not compared).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from scenarios.data import thesis_numbers

#: Speeds read off plots: agreement within this many m/s.
SPEED_TOLERANCE_M_S = 3.0

#: Other numbers: agreement within this relative difference.
RELATIVE_TOLERANCE = 0.05

Kind = Literal["speed_read", "value", "exact", "input"]

#: ``responses`` of shared/reference/thesis.json (SI units unless a key says otherwise).
THESIS_RESPONSES: dict = thesis_numbers()["responses"]


def thesis_number(key: str, responses: Mapping[str, Any] = THESIS_RESPONSES) -> float:
    """The thesis number at path ``key`` ("a/b/0/1") of ``responses``."""
    node: Any = responses
    for part in key.split("/"):
        if isinstance(node, Mapping):
            if part not in node:
                raise KeyError(f"thesis responses have no {key!r} (no {part!r})")
            node = node[part]
        else:
            node = node[int(part)]
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        raise KeyError(f"thesis responses {key!r} is not a number: {node!r}")
    return float(node)


def numeric_leaves(tree: Any = THESIS_RESPONSES, prefix: str = "") -> Iterator[tuple[str, float]]:
    """Every number of ``tree`` with its path (booleans and strings are not numbers)."""
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            yield from numeric_leaves(v, f"{prefix}/{k}" if prefix else str(k))
    elif isinstance(tree, (list, tuple)):
        for i, v in enumerate(tree):
            yield from numeric_leaves(v, f"{prefix}/{i}")
    elif not isinstance(tree, bool) and isinstance(tree, (int, float)):
        yield prefix, float(tree)


@dataclass(frozen=True)
class Comparison:
    """One thesis number beside ours.

    Attributes
    ----------
    key : str
        Path of the thesis number in `THESIS_RESPONSES`.
    label : str
        What is compared (structure, point, which peak), e.g. "2-bay frame, point 2: Sv at max I".
    thesis : float
    ours : float
        NaN if we could not determine it (the note says why).
    unit : str
        "m/s", "-", "Hz", "mm", or "" for counts and numbers.
    kind : {"speed_read", "value", "exact", "input"}
    note : str
        How ours was obtained and, where we differ, why.
    """

    key: str
    label: str
    thesis: float
    ours: float
    unit: str
    kind: Kind
    note: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("speed_read", "value", "exact", "input"):
            raise ValueError(f"Comparison.kind must be speed_read, value, exact or input, got {self.kind!r}")

    @property
    def difference(self) -> float:
        """ours − thesis, in ``unit``."""
        return float(self.ours) - float(self.thesis)

    @property
    def relative_difference(self) -> float:
        """(ours − thesis)/|thesis| [-]; NaN for a zero thesis value."""
        return self.difference / abs(self.thesis) if self.thesis != 0 else math.nan

    @property
    def status(self) -> str:
        """"agrees", "differs", "input" or "not determined" (see the module notes)."""
        if self.kind == "input":
            return "input"
        if not math.isfinite(self.ours):
            return "not determined"
        if self.kind == "exact":
            return "agrees" if round(self.ours) == round(self.thesis) else "differs"
        if self.kind == "speed_read":
            return "agrees" if abs(self.difference) <= SPEED_TOLERANCE_M_S + 1e-9 else "differs"
        return "agrees" if abs(self.relative_difference) <= RELATIVE_TOLERANCE + 1e-12 else "differs"


@dataclass(frozen=True)
class Figure:
    """A figure a study drew: PNG ``path`` and its ``caption`` (which thesis figure it re-creates)."""

    path: Path
    caption: str


@dataclass(frozen=True)
class SweepTiming:
    """Cases and wall time of one sweep of a study [s]."""

    name: str
    n_cases: int
    n_run: int
    wall_time_s: float


@dataclass(frozen=True)
class ThesisStudyResult:
    """What a study found.

    Attributes
    ----------
    key : str
        Study name (`scenarios.thesis.studies.STUDIES`), e.g. "2.3".
    title : str
    backend : str
    comparisons : list of Comparison
    figures : list of Figure
    assumptions : list of str
        Every parameter or convention we had to choose, and why.
    findings : list of str
        What the study shows beyond the table (dominant modes, explanations of differences).
    sweeps : list of SweepTiming
    wall_time_s : float
    numbers : dict
        Our numbers in machine-readable form (also written as JSON).
    """

    key: str
    title: str
    backend: str
    comparisons: list[Comparison] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    assumptions: list[str] = field(default_factory=list)
    findings: list[str] = field(default_factory=list)
    sweeps: list[SweepTiming] = field(default_factory=list)
    wall_time_s: float = 0.0
    numbers: dict = field(default_factory=dict)


def compare(key: str, label: str, ours: float, unit: str, kind: Kind, note: str = "",
            responses: Mapping[str, Any] = THESIS_RESPONSES) -> Comparison:
    """A `Comparison` of our ``ours`` with the thesis number at ``key``."""
    return Comparison(key, label, thesis_number(key, responses), float(ours), unit, kind, note)


def uncovered(comparisons: list[Comparison], responses: Mapping[str, Any] = THESIS_RESPONSES) -> list[str]:
    """Paths of the thesis numbers that no comparison covers."""
    have = {c.key for c in comparisons}
    return [k for k, _ in numeric_leaves(responses) if k not in have]
