"""One scenario description for both back ends: structure, train, speed, time grid, outputs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np

from fe_frame._checks import non_negative, positive
from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.member_forces import MemberForce
from fe_frame.fem.points import OutputPoint
from fe_frame.ranges import RANGES, choice, integer, number, physical
from fe_frame.reduction_choice import Reduction
from fe_frame.structure.frames import Cantilever, PlaneFrame, SimplySupportedBeam, Structure
from fe_frame.track.contact import Constraint
from fe_frame.track.contact_law import ContactLaw, check_contact_law, is_unilateral
from fe_frame.track.contact_step import check_contact_step
from fe_frame.track.irregularity import Irregularity
from fe_frame.vehicles.longitudinal import LongitudinalForce, LongitudinalLoads, check_longitudinal
from fe_frame.vehicles.motion import (
    ConstantAcceleration,
    ConstantSpeed,
    SpeedProfile,
    TrainMotion,
    check_speed_profile,
    deck_speeds,
    leave_time,
    run_duration,
)
from fe_frame.vehicles.train import Train, train_matrices

#: How the Exudyn back end builds a train (``Scenario.train_model``): every vehicle from its own
#: description in Exudyn items (the default), or the linear built-in vehicles as one body of the
#: reference back end's matrices (cheaper per step, for long sweeps).
TRAIN_MODELS: tuple[str, ...] = ("multibody", "one-matrix")

#: A run of more steps than this is refused: it would take hours and its histories would
#: not fit in memory; split it or coarsen the step.
MAX_STEPS = 2_000_000


@dataclass(frozen=True)
class Scenario:
    """A train crossing a structure at a constant or a changing speed.

    Time t = 0 when the train's first axle is at x = ``entry`` (0: the deck's left end;
    negative: on the approach track before the deck). The run ends at ``t_end`` if given,
    else ``free_vibration`` seconds after the last axle has left the deck (or, for a train
    that stops on the deck, after it has come to rest). Both back ends move the wheels by
    `motion` (`fe_frame.vehicles.motion`) from their places `wheel_s`.

    Parameters
    ----------
    structure : PlaneFrame, SimplySupportedBeam or Cantilever
    train : Train
    speed : float
        V [m/s] at t = 0, > 0 (≥ 0 when ``acceleration`` > 0 or a ``speed_profile`` moves the train).
    dt : float
        Time step [s]; under a contact law whose wheels may fly (Hertz) at least 2 steps per period of
        each wheel on its contact spring (`fe_frame.track.contact_step`).
    damping : Rayleigh, Modal or None
        Structural damping (vehicle dampers are part of the vehicles).
    irregularity : callable r(x, derivative) or None
    entry : float
        x of the first axle at t = 0 [m], ≤ 0.
    t_end : float or None
        End time [s].
    free_vibration : float
        Seconds of free vibration after the last axle leaves [s] (when ``t_end`` is None).
    outputs : tuple of OutputPoint
        Structure points whose displacement, velocity and acceleration are recorded.
    integrator : {"newmark", "wilson"}
        Direct integrator of the reference back end.
    n_modes : int or None
        Normal modes kept by reduced back ends (Exudyn, the moving-load fast path): the same as
        ``reduction = Reduction("modes", n_modes=n)``; None lets ``reduction`` (or the back end) choose.
    max_frequency_hz : float or None
        Highest structural frequency the run must resolve; dt must give ≥ 10 steps per period.
    name : str
    contact : ContactLaw
        Wheel–rail contact law, any registered in `fe_frame.track.contact_law.CONTACT_LAWS`
        (built in: `fe_frame.track.contact`'s Constraint, LinearPenalty, Hertz); the default
        `Constraint` holds every wheel on the rail (the thesis's model, the only one the
        reference back end runs).
    record_every : int
        Every ``record_every``-th time step (from t = 0) is written to history files (`Result.write`, the
        histories a sweep keeps); the run and every peak use each step. (The back ends' own option of
        that name thins what they record, and so the peaks.)
    train_model : {"multibody", "one-matrix"}
        How the Exudyn back end builds the train (`TRAIN_MODELS`); the reference assembles its matrices.
    reduction : Reduction or None
        The reduced structure of reduced back ends (`fe_frame.reduction_choice`); None: normal modes
        of the automatic rule (or ``n_modes``).
    acceleration : float
        a [m/s²] from the entry speed (`fe_frame.vehicles.motion.ConstantAcceleration`; < 0:
        braking, the train stops at V/|a|); 0: constant speed.
    speed_profile : tuple of (t [s], v [m/s]) or None
        A piecewise-linear speed history instead (`fe_frame.vehicles.motion.SpeedProfile`);
        ``speed`` must then be its speed at t = 0.
    longitudinal : AxleBraking, TrainInertia, EN1991Longitudinal, TrainDynamics or None
        Braking or traction forces of the train on the deck (`fe_frame.vehicles.longitudinal`).
    member_forces : tuple of MemberForce
        Member end forces recorded (column base shears, `fe_frame.fem.member_forces`).
    """

    structure: Structure
    train: Train
    speed: float
    dt: float
    damping: Rayleigh | Modal | None = None
    irregularity: Irregularity | None = None
    entry: float = 0.0
    t_end: float | None = None
    free_vibration: float = 0.0
    outputs: tuple[OutputPoint, ...] = field(default=())
    integrator: Literal["newmark", "wilson"] = "newmark"
    n_modes: int | None = None
    max_frequency_hz: float | None = None
    name: str = "scenario"
    contact: ContactLaw = Constraint()
    record_every: int = 1
    train_model: str = TRAIN_MODELS[0]
    reduction: Reduction | None = None

    acceleration: float = 0.0
    speed_profile: tuple[tuple[float, float], ...] | None = None
    longitudinal: LongitudinalForce | None = None
    member_forces: tuple[MemberForce, ...] = field(default=())

    def __post_init__(self) -> None:
        if not isinstance(self.structure, PlaneFrame | SimplySupportedBeam | Cantilever):
            raise ValueError(f"Scenario.structure must be a PlaneFrame, SimplySupportedBeam or Cantilever, got "
                             f"{self.structure!r}")
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"Scenario.name must be a non-empty text, got {self.name!r}")
        if self.irregularity is not None and not callable(self.irregularity):
            raise ValueError(f"Scenario.irregularity must be a rail profile r(x, derivative) (fe_frame.track) or None, "
                             f"got {self.irregularity!r}")
        integer("Scenario.record_every", self.record_every)
        physical("Scenario.acceleration", self.acceleration, "acceleration")
        self._check_speed_change()
        positive("Scenario.dt", self.dt)
        non_negative("Scenario.free_vibration", self.free_vibration)
        if number("Scenario.entry", self.entry, unit="m") > 0:
            raise ValueError(f"Scenario.entry must be <= 0 (the first axle starts on or before the deck), "
                             f"got {self.entry!r}")
        if self.t_end is not None:
            positive("Scenario.t_end", self.t_end)
        if self.n_modes is not None:
            integer("Scenario.n_modes", self.n_modes)
        if self.reduction is not None:
            if not isinstance(self.reduction, Reduction):
                raise ValueError(f"Scenario.reduction must be a Reduction or None, got {self.reduction!r}")
            if self.n_modes is not None:
                raise ValueError(f"give Scenario.n_modes = {self.n_modes} or Scenario.reduction, not both "
                                 "(reduction.n_modes holds the mode count)")
        if not isinstance(self.integrator, str) or self.integrator not in ("newmark", "wilson"):
            raise ValueError(f"Scenario.integrator must be 'newmark' or 'wilson', got {self.integrator!r}")
        if self.damping is not None and not isinstance(self.damping, Rayleigh | Modal):
            raise ValueError(f"Scenario.damping must be Rayleigh, Modal or None, got {self.damping!r}")
        check_contact_law(self.contact, field="Scenario.contact")
        if not isinstance(self.train, Train):
            raise ValueError(f"Scenario.train must be a Train, got {self.train!r}")
        check_contact_law(self.contact, field="Scenario.contact")
        choice("Scenario.train_model", self.train_model, TRAIN_MODELS)
        kinks = getattr(self.irregularity, "kinks", None)
        if kinks is not None and kinks() and self.contact.model == "constraint":
            raise ValueError(f"Scenario.irregularity = {self.irregularity!r} has a jump or a sharp corner at x = "
                             f"{list(kinks())} m, an infinite impulse for a wheel held on the rail (contact model "
                             "'constraint'): smooth it (a step or joint with a length) or free the wheels "
                             "([contact] model = 'hertz' or 'linear')")
        if is_unilateral(self.contact):  # wheels that may fly: dt must resolve them on their contact springs
            check_contact_step(self.contact, train_matrices(self.train), self.dt)
        if isinstance(self.outputs, str) or not all(isinstance(p, OutputPoint) for p in self.outputs):
            raise ValueError(f"Scenario.outputs must be OutputPoint objects, got {self.outputs!r}")
        object.__setattr__(self, "outputs", tuple(self.outputs))
        if isinstance(self.member_forces, str) or not all(isinstance(f, MemberForce) for f in self.member_forces):
            raise ValueError(f"Scenario.member_forces must be MemberForce objects, got {self.member_forces!r}")
        object.__setattr__(self, "member_forces", tuple(self.member_forces))
        names = [p.name for p in self.outputs] + [f.name for f in self.member_forces]
        if len(set(names)) != len(names):
            raise ValueError(f"Scenario.outputs names must be unique, got {names}")
        if self.longitudinal is not None:
            check_longitudinal(self.longitudinal, self.wheel_s.size, self.train.length, "Scenario.longitudinal",
                               self.train.vehicles)
        deck_len = self.deck_length()
        for p in self.outputs:
            if p.deck_x is not None and p.deck_x > deck_len * (1 + 1e-12):
                raise ValueError(f"Scenario.outputs: OutputPoint {p.name!r} has deck_x = {p.deck_x} m, beyond the "
                                 f"deck (0 to {deck_len} m)")
        if self.max_frequency_hz is not None:
            positive("Scenario.max_frequency_hz", self.max_frequency_hz)
            check_time_step(self.dt, self.max_frequency_hz, "Scenario.max_frequency_hz")
        self._check_motion(deck_len)
        span = self.duration(self.deck_length())
        steps = span / self.dt
        if steps > MAX_STEPS:
            how = (f"t_end = {self.t_end} s" if self.t_end is not None else
                   f"{self.leave_time(deck_len):.4g} s to cross from entry = {self.entry} m at speed = "
                   f"{self.speed:.4g} m/s with a train of {self.train.length:.4g} m, + free_vibration = "
                   f"{self.free_vibration} s")
            raise ValueError(
                f"Scenario {self.name!r}: {steps:.3g} time steps (dt = {self.dt} s over {span:.4g} s: {how}) "
                f"exceed the limit of {MAX_STEPS}; shorten the run or coarsen the step"
            )

    def deck_length(self) -> float:
        s = self.structure
        return float(sum(s.bay_lengths)) if hasattr(s, "bay_lengths") else float(s.length)

    @cached_property
    def wheel_s(self) -> np.ndarray:
        """Positions s of the train's wheels (and moving-force axles) behind its front end [m], shape (n_w,).

        Computed once per scenario (from the train's stacked matrices) and read-only.
        """
        s = np.array(train_matrices(self.train).wheel_s, dtype=float)
        s.flags.writeable = False
        return s

    @property
    def train_span(self) -> float:
        """First to last wheel [m]."""
        return float(self.wheel_s.max() - self.wheel_s.min())

    @property
    def x_lead0(self) -> float:
        """Position of the train's front end (s = 0) at t = 0 [m]."""
        return self.entry + float(np.min(self.wheel_s))

    @cached_property
    def motion(self) -> TrainMotion:
        """The train's prescribed motion (`fe_frame.vehicles.motion`): its front end from x_lead0 at ``speed``,
        changed by ``acceleration`` or ``speed_profile``."""
        if self.speed_profile is not None:
            t, v = zip(*self.speed_profile)
            return SpeedProfile(self.x_lead0, t, v)
        if self.acceleration != 0.0:
            return ConstantAcceleration(self.x_lead0, self.speed, self.acceleration)
        return ConstantSpeed(self.x_lead0, self.speed)

    def longitudinal_loads(self, deck: DeckPath) -> LongitudinalLoads | None:
        """The train's horizontal forces on ``deck`` over time (None without ``longitudinal``): what every back
        end applies to its own structure model."""
        if self.longitudinal is None:
            return None
        loads = train_matrices(self.train).static_loads
        return LongitudinalLoads(self.longitudinal, deck, self.motion, self.wheel_s, loads, self.train.length)

    @property
    def varying_speed(self) -> bool:
        """Whether the speed changes during the run (``acceleration`` or ``speed_profile``)."""
        return self.motion.constant_speed is None

    @property
    def max_speed(self) -> float:
        """The largest speed [m/s] while an axle is on the deck (what sets the axles' distance per step)."""
        L = self.deck_length()
        return float(self.motion.max_speed(min(self.leave_time(L), self.duration(L))))

    def deck_speeds(self) -> tuple[float, float | None]:
        """(entry, exit) speeds [m/s] as the first axle reaches the deck and the last leaves it (exit None:
        the train stops on the deck)."""
        return deck_speeds(self.motion, self.deck_length(), self.entry, self.train_span)

    def _check_speed_change(self) -> None:
        """The speed at t = 0, the acceleration and the speed profile, each alone and together."""
        if self.speed_profile is None:
            physical("Scenario.speed", self.speed, "speed", lo_open=not self.acceleration > 0.0)
            return
        if self.acceleration != 0.0:
            raise ValueError(f"Scenario: give acceleration = {self.acceleration!r} m/s² or a speed_profile, not both")
        pairs = check_speed_profile(self.speed_profile, "Scenario.speed_profile")
        object.__setattr__(self, "speed_profile", pairs)
        v0 = float(SpeedProfile(0.0, *zip(*pairs)).velocity(0.0))
        if not math.isclose(physical("Scenario.speed", self.speed, "speed"), v0, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"Scenario.speed = {self.speed!r} m/s must be the speed_profile's speed at t = 0, "
                             f"{v0:g} m/s")

    def _check_motion(self, deck_length: float) -> None:
        """A changing speed: the train reaches the deck, and stays within the speed range over the run."""
        if not self.varying_speed:
            return
        what = (f"acceleration = {self.acceleration:g} m/s² (from speed = {self.speed:g} m/s)"
                if self.speed_profile is None else f"speed_profile = {[list(p) for p in self.speed_profile]}")
        if self.entry < 0 and not np.isfinite(self.motion.travel_time(-self.entry)):
            reach = float(self.motion.position(self.motion.stop_time) - self.motion.position(0.0))
            raise ValueError(f"Scenario {self.name!r}: {what} stops the train after {reach:.4g} m, before its first "
                             f"axle reaches the deck {-self.entry:g} m ahead (entry = {self.entry:g} m)")
        if self.t_end is None and not np.isfinite(self.motion.stop_time) and not np.isfinite(
                self.leave_time(deck_length)):
            raise ValueError(f"Scenario {self.name!r}: with {what} the train neither leaves the deck nor stops; "
                             "give t_end")
        lo, hi, unit = RANGES["speed"]
        v_max = float(self.motion.max_speed(self.duration(deck_length)))
        if v_max > hi:
            raise ValueError(f"Scenario {self.name!r}: {what} reaches {v_max:.4g} m/s by the end of the run, beyond "
                             f"the speed range (0, {hi:g}] {unit}")

    def leave_time(self, deck_length: float) -> float:
        """t at which the last axle leaves the deck [s]."""
        return leave_time(self.motion, deck_length, self.entry, self.train_span)

    def duration(self, deck_length: float) -> float:
        """End time of the run [s]: ``t_end``, or `leave_time` + ``free_vibration``."""
        return run_duration(self.motion, deck_length, self.entry, self.train_span,
                            free_vibration=self.free_vibration, t_end=self.t_end)


def max_step_for_elements(speed: float, min_element: float) -> float:
    """The largest dt [s] with which an axle at ``speed`` [m/s] crosses at most one deck element
    of length ``min_element`` [m] per step (the deck interpolation of both back ends assumes it)."""
    return min_element / speed


def check_element_crossing(scenario: Scenario, min_element: float) -> None:
    """Refuse a step that lets an axle cross more than one deck element (shortest ``min_element`` [m]) at the
    run's largest speed."""
    speed = scenario.max_speed
    dt_max = max_step_for_elements(speed, min_element)
    if scenario.dt > dt_max * (1 + 1e-9):
        largest = "" if not scenario.varying_speed else " (the run's largest speed)"
        raise ValueError(
            f"Scenario {scenario.name!r}: dt = {scenario.dt} s lets an axle at V = {speed:g} m/s{largest} cross more "
            f"than one deck element ({min_element:.4g} m) per step; use dt <= {dt_max:.3g} s"
        )


#: A run resolves a mode with at least this many steps per period (both back ends refuse fewer).
STEPS_PER_PERIOD = 10


def check_time_step(dt: float, f_max_hz: float, what: str) -> None:
    """Refuse a step giving fewer than `STEPS_PER_PERIOD` steps per period of ``f_max_hz`` (what the run
    must resolve)."""
    dt_max = 1.0 / (STEPS_PER_PERIOD * f_max_hz)
    if dt > dt_max:
        raise ValueError(
            f"time step dt = {dt} s is too large for {what} = {f_max_hz:.4g} Hz: "
            f"it needs dt <= {dt_max:.3g} s ({STEPS_PER_PERIOD} steps per period)"
        )
