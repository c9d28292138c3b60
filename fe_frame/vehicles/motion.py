"""The prescribed motion of a train along the track: where its front end is at each time.

A train's wheels keep their places s behind its front end, so one function x_lead(t) (with
its velocity and acceleration) moves every wheel: x_i(t) = x_lead(t) − s_i. Every back end
asks a `TrainMotion` for positions, velocities and accelerations at its own times, and for
the time at which the train has travelled a given distance (deck entry and exit, the run's
end); none multiplies a speed by a time itself.

* `ConstantSpeed` is the motion of the thesis: the front end at x0 + V·t.
* `ConstantAcceleration`: v(t) = V + a·t from the entry speed V, x = x0 + V·t + a·t²/2; a
  braking train (a < 0) stops at t = V/|a| after V²/(2|a|) and stands there.
* `SpeedProfile`: v(t) piecewise linear through points (t_k, v_k), held at its first and last
  speed outside them; x(t) = x0 + ∫₀ᵗ v dt, piecewise quadratic. A profile ending at v = 0
  leaves the train standing from the last time v reaches 0.

Before t = 0 a constant acceleration is taken at its entry speed (the train arrived at it). A
distance the train never covers (it stops first) has `travel_time` inf; the run then ends at
its `stop_time` plus the free vibration (`run_duration`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from fe_frame._checks import non_negative
from fe_frame.ranges import number, physical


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
        """d²x_lead/dt² [m/s²] (right-continuous where it jumps)."""

    def travel_time(self, distance: np.ndarray | float) -> np.ndarray:
        """The time t [s] at which x_lead(t) − x_lead(0) first equals ``distance`` [m] (inf if never)."""

    @property
    def constant_speed(self) -> float | None:
        """The speed [m/s] if it never changes, else None (for models whose equations hold V fixed)."""

    @property
    def stop_time(self) -> float:
        """The time [s] from which the train stands still for good (inf if it never does)."""

    def max_speed(self, t_end: float) -> float:
        """The largest speed [m/s] over 0 ≤ t ≤ ``t_end``."""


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

    @property
    def stop_time(self) -> float:
        return 0.0 if self.speed == 0.0 else math.inf

    def max_speed(self, t_end: float) -> float:
        return self.speed


def _reach_time(v0: np.ndarray, a: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The first τ ≥ 0 with v0·τ + a·τ²/2 = d ≥ 0 (inf where the motion stops short of d).

    Written 2d/(v0 + √(v0² + 2ad)), which keeps its digits when a·d ≪ v0² and is exact at a = 0.
    """
    v0, a, d = np.broadcast_arrays(*(np.asarray(z, dtype=float) for z in (v0, a, d)))
    disc = v0**2 + 2.0 * a * d
    # A braking train that stops exactly at d still gets there: round-off slack on the discriminant.
    short = disc < -1e-12 * np.maximum(v0**2, 1e-300)
    den = v0 + np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(d == 0.0, 0.0, 2.0 * d / den)
    return np.where(short | ~np.isfinite(tau), np.where(d == 0.0, 0.0, np.inf), tau)


@dataclass(frozen=True)
class ConstantAcceleration:
    """The front end at x0 + V·t + a·t²/2 from the entry speed V; braking (a < 0) ends at rest.

    Parameters
    ----------
    x0 : float
        Front-end position at t = 0 [m].
    speed : float
        V [m/s] at t = 0, ≥ 0.
    rate : float
        a [m/s²], finite (< 0: braking). With a < 0 the train stops at t = V/|a| and stands there.
    """

    x0: float
    speed: float
    rate: float

    def __post_init__(self) -> None:
        for name in ("x0", "rate"):
            value = getattr(self, name)
            if isinstance(value, bool) or not math.isfinite(float(value)):
                raise ValueError(f"ConstantAcceleration.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        object.__setattr__(self, "speed", float(non_negative("ConstantAcceleration.speed", self.speed)))
        if self.speed == 0.0 and self.rate <= 0.0:
            raise ValueError(f"ConstantAcceleration: a train at speed = 0 m/s needs rate > 0 m/s² to move, "
                             f"got {self.rate!r}")

    @property
    def stop_time(self) -> float:
        return self.speed / -self.rate if self.rate < 0 else math.inf

    @property
    def stop_distance(self) -> float:
        """Distance covered until the train stops, V²/(2|a|) [m] (inf if it never does)."""
        return self.speed**2 / (-2.0 * self.rate) if self.rate < 0 else math.inf

    def position(self, t: np.ndarray | float) -> np.ndarray:
        tau = np.minimum(np.asarray(t, dtype=float), self.stop_time)
        return self.x0 + self.speed * tau + 0.5 * self.rate * np.maximum(tau, 0.0) ** 2

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        return self.speed + self.rate * np.clip(np.asarray(t, dtype=float), 0.0, self.stop_time)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.where((t >= 0.0) & (t < self.stop_time), self.rate, 0.0)

    def travel_time(self, distance: np.ndarray | float) -> np.ndarray:
        """The first t with x(t) − x0 = distance: inf beyond the stopping distance, d/V before t = 0."""
        d = np.asarray(distance, dtype=float)
        ahead = _reach_time(self.speed, self.rate, np.maximum(d, 0.0))
        with np.errstate(divide="ignore"):
            behind = d / self.speed if self.speed > 0 else np.where(d < 0, -np.inf, 0.0)
        return np.where(d < 0.0, behind, ahead)

    @property
    def constant_speed(self) -> float | None:
        return self.speed if self.rate == 0.0 else None

    def max_speed(self, t_end: float) -> float:
        return float(max(self.speed, float(self.velocity(max(float(t_end), 0.0)))))


@dataclass(frozen=True)
class SpeedProfile:
    """v(t) piecewise linear through (``times``[k], ``speeds``[k]); x(t) = x0 + ∫₀ᵗ v dt.

    Parameters
    ----------
    x0 : float
        Front-end position at t = 0 [m].
    times : tuple of float
        t_k [s], strictly increasing (two equal times would be a jump of the speed).
    speeds : tuple of float
        v_k [m/s], ≥ 0, one per time. Before the first time the speed is v_0, after the last v_n.
    """

    x0: float
    times: tuple[float, ...]
    speeds: tuple[float, ...]
    #: Knot times T (t = 0 among them), speeds V, distances S from t = 0, slopes (set at construction).
    _knots: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not math.isfinite(float(self.x0)):
            raise ValueError(f"SpeedProfile.x0 must be a finite number, got {self.x0!r}")
        object.__setattr__(self, "x0", float(self.x0))
        if len(self.times) != len(self.speeds):
            raise ValueError(f"SpeedProfile needs as many times as speeds, got {len(self.times)} times and "
                             f"{len(self.speeds)} speeds")
        t, v = zip(*check_speed_profile(tuple(zip(self.times, self.speeds)), "SpeedProfile"))
        T, V = np.array(t, dtype=float), np.array(v, dtype=float)
        object.__setattr__(self, "times", tuple(T.tolist()))
        object.__setattr__(self, "speeds", tuple(V.tolist()))
        if not np.any(T == 0.0):
            k = int(np.searchsorted(T, 0.0))
            T, V = np.insert(T, k, 0.0), np.insert(V, k, float(np.interp(0.0, T, V)))
        S = np.concatenate([[0.0], np.cumsum(0.5 * (V[1:] + V[:-1]) * np.diff(T))])
        S -= S[int(np.flatnonzero(T == 0.0)[0])]
        slope = np.diff(V) / np.diff(T) if T.size > 1 else np.zeros(0)
        object.__setattr__(self, "_knots", (T, V, S, slope))

    def _segment(self, t: np.ndarray) -> np.ndarray:
        T = self._knots[0]
        return np.clip(np.searchsorted(T, t, side="right") - 1, 0, max(T.size - 2, 0))

    def position(self, t: np.ndarray | float) -> np.ndarray:
        T, V, S, slope = self._knots
        t = np.asarray(t, dtype=float)
        if T.size == 1:
            return self.x0 + V[0] * t
        k = self._segment(t)
        tau = t - T[k]
        inside = S[k] + V[k] * tau + 0.5 * slope[k] * tau**2
        out = np.where(t < T[0], S[0] + V[0] * (t - T[0]), np.where(t > T[-1], S[-1] + V[-1] * (t - T[-1]), inside))
        return self.x0 + out

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        T, V, _, _ = self._knots
        return np.interp(np.asarray(t, dtype=float), T, V)

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        T, _, _, slope = self._knots
        t = np.asarray(t, dtype=float)
        if T.size == 1:
            return np.zeros(t.shape)
        return np.where((t >= T[0]) & (t < T[-1]), slope[self._segment(t)], 0.0)

    def travel_time(self, distance: np.ndarray | float) -> np.ndarray:
        """The first t at which x(t) − x0 = distance (inf if the train stops before it gets there)."""
        T, V, S, slope = self._knots
        d = np.asarray(distance, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            before = T[0] + (d - S[0]) / V[0] if V[0] > 0 else np.full(d.shape, -np.inf)
            after = T[-1] + (d - S[-1]) / V[-1] if V[-1] > 0 else np.full(d.shape, np.inf)
        if T.size == 1:
            return np.where(d <= S[0], before, after)
        # The first knot interval whose end reaches d (a stretch standing still adds no distance).
        k = np.clip(np.searchsorted(S, d, side="left") - 1, 0, T.size - 2)
        inside = np.minimum(T[k] + _reach_time(V[k], slope[k], np.maximum(d - S[k], 0.0)), T[k + 1])
        tol = 1e-12 * max(float(S[-1] - S[0]), 1.0)
        return np.where(d < S[0], before, np.where(d <= S[-1] + tol, inside, after))

    @property
    def constant_speed(self) -> float | None:
        V = self._knots[1]
        return float(V[0]) if np.all(V == V[0]) else None

    @property
    def stop_time(self) -> float:
        T, V, _, _ = self._knots
        if V[-1] > 0.0:
            return math.inf
        return max(0.0, float(T[np.flatnonzero(V > 0.0)[-1] + 1]))

    def max_speed(self, t_end: float) -> float:
        T, V, _, _ = self._knots
        ends = self.velocity(np.array([0.0, max(float(t_end), 0.0)]))
        return float(max(np.max(ends), np.max(V[(T >= 0.0) & (T <= t_end)], initial=0.0)))


def check_speed_profile(points: object, field: str) -> tuple[tuple[float, float], ...]:
    """``points`` [(t [s], v [m/s]), …] as float pairs, or ValueError naming ``field``, the index and the value.

    Refused: anything but pairs of numbers, no pair, a speed outside [0, 200] m/s
    (`fe_frame.ranges.RANGES`), times that do not increase strictly (equal times: a jump of the
    speed), and a profile whose every speed is 0.
    """
    if isinstance(points, str) or not isinstance(points, tuple | list) or not points:
        raise ValueError(f"{field} must be a non-empty list of pairs [t [s], v [m/s]], got {points!r}")
    out: list[tuple[float, float]] = []
    for k, tv in enumerate(points):
        if isinstance(tv, str) or not isinstance(tv, tuple | list) or len(tv) != 2:
            raise ValueError(f"{field}[{k}] must be a pair [t [s], v [m/s]], got {tv!r}")
        tk = number(f"{field}[{k}] time", tv[0], unit="s")
        vk = physical(f"{field}[{k}] speed", tv[1], "speed")
        if out and tk <= out[-1][0]:
            what = (f"a jump of the speed from {out[-1][1]:g} to {vk:g} m/s at t = {tk:g} s" if tk == out[-1][0]
                    else f"a time before the one it follows ({out[-1][0]:g} s)")
            raise ValueError(f"{field}[{k}] = {list(tv)!r}: times must increase strictly, got {what}")
        out.append((tk, vk))
    if max(v for _, v in out) == 0.0:
        raise ValueError(f"{field}: every speed is 0 m/s, the train never moves")
    return tuple(out)


def time_at(motion: TrainMotion, x: np.ndarray | float) -> np.ndarray:
    """The time [s] at which the front end reaches x [m]."""
    return motion.travel_time(np.asarray(x, dtype=float) - motion.position(0.0))


def leave_time(motion: TrainMotion, deck_length: float, entry: float, train_span: float) -> float:
    """t [s] at which the last axle leaves the deck (inf if the train stops before).

    The first axle is at x = ``entry`` [m] at t = 0 and the last ``train_span`` [m] behind it,
    so the train has travelled (deck_length − entry) + train_span by then.
    """
    return float(motion.travel_time(deck_length - entry + train_span))


def run_duration(motion: TrainMotion, deck_length: float, entry: float, train_span: float, *,
                 free_vibration: float = 0.0, t_end: float | None = None) -> float:
    """The end time of a passage [s]: ``t_end`` if given, else `leave_time` + ``free_vibration``.

    A train that stops before its last axle has left the deck (`leave_time` inf) vibrates freely
    ``free_vibration`` seconds after it has come to rest (`TrainMotion.stop_time`).

    Raises
    ------
    ValueError
        If the train neither leaves the deck nor stops.
    """
    if t_end is not None:
        return float(t_end)
    t_leave = leave_time(motion, deck_length, entry, train_span)
    if math.isfinite(t_leave):
        return t_leave + free_vibration
    t_stop = float(motion.stop_time)
    if not math.isfinite(t_stop):
        raise ValueError(f"the train of motion {motion!r} neither leaves the deck nor stops: give t_end")
    return t_stop + free_vibration


def deck_speeds(motion: TrainMotion, deck_length: float, entry: float,
                train_span: float) -> tuple[float, float | None]:
    """(entry, exit) speed [m/s]: as the first axle reaches the deck's start, and as the last leaves its end.

    The exit speed is None for a train that stops with an axle on the deck.
    """
    t_in = float(motion.travel_time(-entry)) if entry < 0 else 0.0
    t_out = leave_time(motion, deck_length, entry, train_span)
    return float(motion.velocity(t_in)), (float(motion.velocity(t_out)) if math.isfinite(t_out) else None)
