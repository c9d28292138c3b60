"""The moving-window runner's metadata (`exudyn_models.moving_window`): its segments, where its CPU time went."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class MovingWindowExtras:
    """The moving-window runner's metadata.

    Attributes
    ----------
    lead_bays, segment_bays : int
        Bays kept each side of those reached; bays advanced per segment.
    segments : list of (float, float, int, int)
        Each segment's start and end time [s] and its window's first and last bay (1-based).
    build_cpu_s, solve_cpu_s, rest_cpu_s : float
        CPU time [s] building the segments' systems (condensation, Exudyn items, start states), in Exudyn's
        solves, and in the hand-overs, the bays left behind and the histories.
    newton_iterations : int
        Newton iterations over all segments.
    max_unknowns : int
        Unknowns of the largest segment's Newton system.
    exudyn_timers_s : dict of str -> float
        Exudyn's CPU-timer shares [s] summed over the segments (empty unless timers were on).
    """

    lead_bays: int
    segment_bays: int
    segments: list[tuple[float, float, int, int]]
    build_cpu_s: float
    solve_cpu_s: float
    rest_cpu_s: float
    newton_iterations: int
    max_unknowns: int
    exudyn_timers_s: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"window": "moving", "lead_bays": self.lead_bays, "segment_bays": self.segment_bays,
                "segments": [list(s) for s in self.segments], "build_cpu_s": self.build_cpu_s,
                "solve_cpu_s": self.solve_cpu_s, "rest_cpu_s": self.rest_cpu_s,
                "newton_iterations": self.newton_iterations, "max_unknowns": self.max_unknowns,
                "exudyn_timers_s": dict(self.exudyn_timers_s)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> MovingWindowExtras:
        return cls(int(values["lead_bays"]), int(values["segment_bays"]),
                   [(float(a), float(b), int(c), int(d)) for a, b, c, d in values["segments"]],
                   float(values["build_cpu_s"]), float(values["solve_cpu_s"]), float(values["rest_cpu_s"]),
                   int(values["newton_iterations"]), int(values["max_unknowns"]),
                   {k: float(v) for k, v in values["exudyn_timers_s"].items()})
