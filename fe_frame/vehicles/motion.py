"""The prescribed motion of a train along the track: where its front end is at each time.

A train's wheels keep their places s behind its front end, so one function x_lead(t) (with
its velocity and acceleration) moves every wheel: x_i(t) = x_lead(t) − s_i. Every back end
asks a `TrainMotion` for positions, velocities and accelerations at its own times, and for
the time at which the train has travelled a given distance (deck entry and exit, the run's
end); none multiplies a speed by a time itself. A motion with a varying speed is another
class with the same five members.

`ConstantSpeed` is the motion of the thesis: the front end at x0 + V·t.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from fe_frame._checks import non_negative


@runtime_checkable
class TrainMotion(Protocol):
    """Position x_lead(t) [m] of a train's front end (s = 0) along the track, t [s] ≥ 0.

    Every method takes an array of times (or distances) and returns an array of its shape.
    The front never moves backwards (x_lead is non-decreasing).
    """

    def position(self, t: np.ndarray | float) -> np.ndarray:
        """x_lead(t) [m]."""

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        """dx_lead/dt [m/s]."""

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        """d²x_lead/dt² [m/s²]."""

    def travel_time(self, distance: np.ndarray | float) -> np.ndarray:
        """The time t [s] at which x_lead(t) − x_lead(0) first equals ``distance`` [m] (inf if never)."""

    @property
    def constant_speed(self) -> float | None:
        """The speed [m/s] if it never changes, else None (for models whose equations hold V fixed)."""


@dataclass(frozen=True)
class ConstantSpeed:
    """The front end at x0 + V·t.

    Parameters
    ----------
    x0 : float
        Front-end position at t = 0 [m].
    speed : float
        V [m/s], ≥ 0 (0: a train standing still, e.g. for its static state).
    """

    x0: float
    speed: float

    def __post_init__(self) -> None:
        if not math.isfinite(float(self.x0)):
            raise ValueError(f"ConstantSpeed.x0 must be a finite number, got {self.x0!r}")
        object.__setattr__(self, "x0", float(self.x0))
        object.__setattr__(self, "speed", float(non_negative("ConstantSpeed.speed", self.speed)))

    def position(self, t: np.ndarray | float) -> np.ndarray:
        return self.x0 + self.speed * np.asarray(t, dtype=float)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        return np.full(np.shape(t), self.speed)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        return np.zeros(np.shape(t))

    def travel_time(self, distance: np.ndarray | float) -> np.ndarray:
        """distance / V (negative for a negative distance: where the train was before t = 0)."""
        d = np.asarray(distance, dtype=float)
        if self.speed == 0.0:
            return np.where(d == 0.0, 0.0, np.inf)
        return d / self.speed

    @property
    def constant_speed(self) -> float:
        return self.speed


def time_at(motion: TrainMotion, x: np.ndarray | float) -> np.ndarray:
    """The time [s] at which the front end reaches x [m]."""
    return motion.travel_time(np.asarray(x, dtype=float) - motion.position(0.0))


def leave_time(motion: TrainMotion, deck_length: float, entry: float, train_span: float) -> float:
    """t [s] at which the last axle leaves the deck.

    The first axle is at x = ``entry`` [m] at t = 0 and the last ``train_span`` [m] behind it,
    so the train has travelled (deck_length − entry) + train_span by then.
    """
    return float(motion.travel_time(deck_length - entry + train_span))


def run_duration(motion: TrainMotion, deck_length: float, entry: float, train_span: float, *,
                 free_vibration: float = 0.0, t_end: float | None = None) -> float:
    """The end time of a passage [s]: ``t_end`` if given, else `leave_time` + ``free_vibration``."""
    if t_end is not None:
        return float(t_end)
    return leave_time(motion, deck_length, entry, train_span) + free_vibration


def constant_speed(motion: TrainMotion, who: str) -> float:
    """The motion's constant speed [m/s], for ``who`` (a model whose equations hold V fixed).

    Raises
    ------
    ValueError
        If the speed changes along the motion.
    """
    v = motion.constant_speed
    if v is None:
        raise ValueError(f"{who} needs a train at constant speed, got the motion {motion!r}")
    return float(v)
