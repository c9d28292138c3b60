"""The time segments of a passage on a moving window: when a segment ends, which bays its window keeps.

A passage over a long viaduct runs in segments, each on the window of the bays the wheels reach
during it plus a lead each side (`exudyn_models.moving_window`). The rule (`plan_segments`): a
segment is the time the train's front takes to advance ``segment_bays`` mean bay lengths; its
window is the components the wheels reach then (`fe_frame.reduction.viaduct_window.reached_components`),
``lead_bays`` more ahead and ``trail_bays`` behind (default ``lead_bays`` + `TRAIL_EXTRA_BAYS`). Windows
never move back (the train's front never does), so the stretch ahead only shrinks and the one behind only
grows. Each stretch keeps its fixed-edge modes up to `default_stretch_modes_hz` by default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.ranges import integer
from fe_frame.reduction.component_modes import ComponentModes
from fe_frame.reduction.viaduct_window import reached_components
from fe_frame.scenario import Scenario
from fe_frame.time_grid import step_count, step_times

#: Bays kept beyond those the wheels reach (the run window measured 5.0, 0.96, 0.48 and 0.43 % errors in the
#: 30 Hz deck accelerations with 1, 2, 3 and 4).
LEAD_BAYS = 4
#: Mean bay lengths the train advances per segment. Measured (40 bays, 5 coaches, a whole passage of 22.3 s,
#: `benchmarks/bench_long_viaduct.py --moving 4`): 1 bay: 45 segments, CPU of the builds 15.8 s, of the solves
#: 22.2 s; 2 bays: 23 segments, 9.0 s and 25.2 s (load 4-5).
SEGMENT_BAYS = 2
#: Bays kept behind the wheels beyond ``lead_bays``. A bay the window leaves behind becomes part of a superelement
#: that keeps only its stretch's modes up to a cut-off; at that hand-over its modes above the cut-off, which were
#: following the window's edge through their inertia coupling, are handed to the free vibration and ring at their
#: own frequency, in proportion to the edge's acceleration then: the further behind the wheels, the less.
#: Measured (the largest error, of the 30 Hz low-passed acceleration at the bay just left behind, right after the
#: hand-over; 10 bays, 5 coaches, lead_bays = 4, stretch modes to 15 Hz, `benchmarks/bench_long_viaduct.py`):
#: trail_bays 4: 0.60 %, 5: 0.43 %, 6: 0.29 % of the peak.
TRAIL_EXTRA_BAYS = 2


#: The stretches outside a window keep their fixed-edge modes up to this share of the component-mode model's
#: fixed-interface cut-off by default when the window's edges lie `LEAD_BAYS` or more bays from the wheels
#: (`default_stretch_modes_hz`). What a stretch's dropped modes would do is answer its edge's motion; that motion
#: decays with the edge's distance from the wheels, and the modes' cost grows with the stretch (a whole viaduct's
#: worth of modes at the start and the end of a long passage). Measured (errors of the 30 Hz low-passed deck
#: accelerations over their peak, cut-off 30 Hz, `benchmarks/bench_long_viaduct.py --moving 4`, 5 coaches, whole
#: passages, trail_bays 6): 1/2: 10 / 20 / 40 bays 0.30 / 0.17 / 0.12 %, 2/5: 0.44 / 0.23 / 0.14 %; 20 bays,
#: 2 coaches, 8 s, lead_bays = trail_bays = 4: 1/3: 0.68 %, 1/2: 0.084 %, 2/3: 0.046 %, 1: 0.0013 %.
STRETCH_MODES_SHARE = 0.5
#: The share with edges nearer the wheels: 6 bays of 5 m elements, 1 coach, lead_bays = 1, trail_bays = 3: 1/2:
#: 1.7 %, 1: 0.02 % (the stretch ahead's modes up to the cut-off answer an edge a bay from the wheels).
NEAR_STRETCH_MODES_SHARE = 1.0


def default_stretch_modes_hz(cut_hz: float, lead_bays: int) -> float:
    """The stretches' default mode cut-off [Hz] for a component-mode model of fixed-interface cut-off ``cut_hz``
    [Hz] and windows ``lead_bays`` beyond the wheels: `STRETCH_MODES_SHARE` of it from `LEAD_BAYS` lead bays on,
    `NEAR_STRETCH_MODES_SHARE` below."""
    share = STRETCH_MODES_SHARE if lead_bays >= LEAD_BAYS else NEAR_STRETCH_MODES_SHARE
    # A hair above: a stretch of identical bays has fixed-edge modes at the bays' own top frequency, exactly at
    # the cut-off, that round-off would otherwise keep or drop (measured, 10 bays: 0.01 % or 0.06 %).
    return share * cut_hz * (1.0 + 1e-6)


@dataclass(frozen=True)
class Segment:
    """Global steps ``start`` … ``stop`` of a passage run on the window of components ``first`` … ``last`` (0-based),
    the wheels on components ``reached`` (first, last) in it (None: anywhere in the window)."""

    start: int
    stop: int
    first: int
    last: int
    reached: tuple[int, int] | None = None


def plan_segments(cms: ComponentModes, scenario: Scenario, *, lead_bays: int = LEAD_BAYS,
                  segment_bays: int = SEGMENT_BAYS, trail_bays: int | None = None) -> tuple[Segment, ...]:
    """The segments of ``scenario``'s passage on ``cms`` (module notes); consecutive ones with equal windows merged.

    A segment ends at the first step at which the train's front has advanced another ``segment_bays`` mean bay
    lengths; its window holds the components the wheels reach during it (`reached_components`; the end
    component when none is on the deck), ``lead_bays`` more ahead and ``trail_bays`` (default ``lead_bays`` +
    `TRAIL_EXTRA_BAYS`) behind.
    """
    lead_bays, segment_bays = integer("lead_bays", lead_bays), integer("segment_bays", segment_bays)
    trail_bays = lead_bays + TRAIL_EXTRA_BAYS if trail_bays is None else integer("trail_bays", trail_bays)
    S, L = len(cms.components), cms.reduced.deck.length
    n = step_count(scenario.duration(L), scenario.dt)
    x = np.asarray(scenario.motion.position(step_times(n, scenario.dt)), dtype=float)
    part = np.floor((x - x[0]) / (segment_bays * L / S) + 1e-9).astype(int)
    bounds = np.concatenate([[0], np.flatnonzero(np.diff(part)) + 1, [n]])
    segments: list[Segment] = []
    for k0, k1 in zip(bounds[:-1], bounds[1:]):
        if k1 <= k0:
            continue
        try:
            lo, hi = reached_components(cms, scenario, (k0 * scenario.dt, k1 * scenario.dt))
        except ValueError:  # no wheel on the deck: before it (the first bay) or after it (the last)
            lo = hi = 0 if x[k0] - float(scenario.wheel_s.max()) <= 0.0 else S - 1
        first, last = max(0, lo - trail_bays), min(S - 1, hi + lead_bays)
        if segments and (segments[-1].first, segments[-1].last) == (first, last):
            lo = min(lo, segments[-1].reached[0])
            segments[-1] = Segment(segments[-1].start, int(k1), first, last, (lo, max(hi, segments[-1].reached[1])))
        else:
            segments.append(Segment(int(k0), int(k1), first, last, (lo, hi)))
    return tuple(segments)


def check_segments(segments: tuple[Segment, ...], n: int, n_bays: int) -> tuple[Segment, ...]:
    """``segments`` if they run from step 0 to ``n`` without gaps, each window in the viaduct and none moving back."""
    for i, s in enumerate(segments):
        start = 0 if i == 0 else segments[i - 1].stop
        back = i > 0 and (s.first < segments[i - 1].first or s.last < segments[i - 1].last)
        if s.start != start or s.stop <= s.start or not 0 <= s.first <= s.last < n_bays or back:
            raise ValueError(f"segments[{i}] = {s!r}: segments must run from step 0 to {n} without gaps, "
                             f"windows within bays 0 … {n_bays - 1} that never move back")
    if not segments or segments[-1].stop != n:
        raise ValueError(f"segments must end at the run's last step {n}, got {segments[-1].stop if segments else None}")
    return segments
