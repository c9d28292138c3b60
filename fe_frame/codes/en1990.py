"""EN 1990 Annex A2 rules for railway bridges: the acceleration band of the deck and passenger comfort.

* A2.4.4.2.1(4)P: deck accelerations count for the modes up to f_EN = max(30 Hz, 1.5·f₁, f₃),
  f₁ and f₃ the first and third modes "of the member being considered" — here the deck, so
  f₁ and f₃ are taken among the modes whose kinetic energy is at least `DECK_MODE_SHARE`
  vertical deck motion (the first *structural* mode of a frame is often a sway mode the deck
  hardly feels);
* Table A2.9: levels of comfort by the peak vertical car-body acceleration b_v.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from fe_frame._checks import non_negative, positive

#: A2.4.4.2.1(4)P: modes up to max(30 Hz, 1.5 f1, f3).
CUTOFF_FLOOR_HZ = 30.0
CUTOFF_F1_FACTOR = 1.5

#: A mode counts as a deck mode (for f₁, f₃) when at least this share of its kinetic energy is
#: vertical deck motion (the sway and column modes of the thesis's frames are < 0.06, the deck
#: modes > 0.1).
DECK_MODE_SHARE = 0.1

#: Table A2.9: upper limit of the peak vertical car-body acceleration b_v [m/s²] per level,
#: best level first, as (limit, level).
COMFORT_LEVELS: tuple[tuple[float, str], ...] = ((1.0, "very good"), (1.3, "good"), (2.0, "acceptable"))
NOT_ACCEPTABLE = "not acceptable"
_ORDER = [level for _, level in COMFORT_LEVELS] + [NOT_ACCEPTABLE]


def acceleration_cutoff_hz(f1_hz: float, f3_hz: float) -> float:
    """max(30 Hz, 1.5·f₁, f₃) [Hz] for the first and third deck modes f₁, f₃ [Hz]."""
    positive("f1_hz", f1_hz)
    positive("f3_hz", f3_hz)
    return max(CUTOFF_FLOOR_HZ, CUTOFF_F1_FACTOR * f1_hz, f3_hz)


def deck_mode_indices(deck_share: np.ndarray, *, min_share: float = DECK_MODE_SHARE) -> np.ndarray:
    """0-based indices of the modes whose vertical-deck energy share [-] is at least ``min_share``."""
    return np.flatnonzero(np.asarray(deck_share, dtype=float) >= min_share)


def deck_f1_f3(frequencies_hz: np.ndarray, deck_share: np.ndarray) -> tuple[float, float]:
    """(f₁, f₃) [Hz]: the first and third deck modes among the computed ones.

    Raises ValueError when fewer than three deck modes were computed: f₃ is then unknown
    (only bounded below), and the caller must compute more modes or refine the mesh.
    """
    f = np.asarray(frequencies_hz, dtype=float)
    deck = deck_mode_indices(deck_share)
    if deck.size < 3:
        raise ValueError(
            f"{deck.size} of the {f.size} computed modes (up to {f[-1]:.4g} Hz) are deck modes (vertical deck "
            f"share >= {DECK_MODE_SHARE}); the EN 1990 band max(30 Hz, 1.5 f1, f3) needs the third: compute more "
            "modes or refine the mesh"
        )
    return float(f[deck[0]]), float(f[deck[2]])


def deck_cutoff_hz(frequencies_hz: np.ndarray, deck_share: np.ndarray) -> float:
    """f_EN [Hz] of a structure from its computed modes and their vertical-deck shares."""
    return acceleration_cutoff_hz(*deck_f1_f3(frequencies_hz, deck_share))


def comfort_level(acceleration: float) -> str:
    """Table A2.9 level for a peak car-body acceleration [m/s²] (its magnitude counts): "very good",
    "good", "acceptable" or "not acceptable". A value on a limit belongs to the better level (b_v ≤ limit)."""
    a = non_negative("acceleration", abs(float(acceleration)))
    for limit, level in COMFORT_LEVELS:
        if a <= limit:
            return level
    return NOT_ACCEPTABLE


def worst_comfort(levels: Iterable[str]) -> str:
    """The worst of several Table A2.9 levels (a train is as comfortable as its worst car)."""
    levels = list(levels)
    unknown = [lv for lv in levels if lv not in _ORDER]
    if unknown:
        raise ValueError(f"comfort level must be one of {', '.join(_ORDER)}, got {unknown[0]!r}")
    if not levels:
        raise ValueError("worst_comfort needs at least one level, got none")
    return max(levels, key=_ORDER.index)
