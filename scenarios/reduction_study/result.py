"""The reduction study's result (`ReductionStudyResult`) and its vocabulary: the error target and the variant
families."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from fe_frame.reduction.mode_selection import BAND_FACTOR

#: The error target on every metric, relative to the full-FE reference [-].
TARGET = 0.005

#: κ of the selection rule (every mode up to κ·f_EN is kept).
KAPPA = BAND_FACTOR

#: Families of reduced structures, in the order of the tables and figures.
FAMILIES = ("first-n", "deck-share", "cut-off", "craig-bampton", "component-modes", "static-correction", "rule")


@dataclass
class ReductionStudyResult:
    """All cases of one study run, and the files written."""

    cases: list[dict]
    files: dict[str, Path] = field(default_factory=dict)
    wall_time_s: float = 0.0
