"""Longitudinal (braking and traction) forces of a train on the deck, as a prescribed load history.

A braking train pushes the rail forward, in its direction of travel (+x), a train under traction
pushes it back. Three models give the force F_x [N] on the deck at each time:

* `AxleBraking`: F_x = μ·W_a at every braking axle a (W_a its static load) while the train
  moves (v > 0), at the axle's position; the adhesion limit of a braking (or driving) axle.
* `TrainInertia`: F_x = −(W_a/g)·a(t) at every axle: each axle carries its share W_a/g of the
  train's mass, so this is the force that gives a rigid train the acceleration a(t) its motion
  prescribes (a braking train, a < 0, pushes forward). Zero at constant speed.
* `EN1991Longitudinal`: the characteristic values of EN 1991-2 §6.5.3, a load distributed
  uniformly over the train's length on the deck while the train moves: traction
  33 kN/m × L ≤ 1000 kN, braking 20 kN/m × L ≤ 6000 kN (L the loaded length).

The forces act at rail level, ``height`` [m] above the deck's neutral axis (0: at the axis): on
the deck they are an axial force and a moment −F_x·height (`fe_frame.fem.deck.DeckPath.horizontal_rows`
turns them into consistent nodal loads). Every back end takes the forces from `LongitudinalLoads`
and applies them to its own structure model, like the wheels' positions.

These three are prescribed histories. A fourth, `TrainDynamics`, makes the forces an outcome of the
vehicles' own longitudinal equations (the car bodies' and bogies' inertia passed through traction rods,
primary guidance and couplers to the wheels): only a back end that builds the vehicles' bodies solves
them (`exudyn_models.train_longitudinal`); `LongitudinalLoads` refuses it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.deck import DeckPath, DeckPoints
from fe_frame.ranges import number, physical
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.wheel_kinematics import WheelKinematics

#: EN 1991-2 §6.5.3(2): traction Q_lak = 33 kN/m × L ≤ 1000 kN, braking Q_lbk = 20 kN/m × L ≤ 6000 kN
#: (load models 71, SW/0, SW/2, HSLM), as (per metre [N/m], cap [N]).
EN1991_LONGITUDINAL = {"traction": (33.0e3, 1000.0e3), "braking": (20.0e3, 6000.0e3)}
ACTIONS = ("braking", "traction")
#: Gauss–Legendre points on [0, 1] per element piece of a distributed load: exact for the axial (linear)
#: and the moment (quadratic Hermite slope) weights.
_GAUSS = (0.5 - 0.5 / np.sqrt(3.0), 0.5 + 0.5 / np.sqrt(3.0))


def _action(where: str, action: str) -> float:
    if action not in ACTIONS:
        raise ValueError(f"{where}.action must be 'braking' or 'traction', got {action!r}")
    return 1.0 if action == "braking" else -1.0


def _height(where: str, height: float) -> float:
    return number(f"{where}.height", height, lo=-100.0, hi=100.0, unit="m")


@dataclass(frozen=True)
class AxleBraking:
    """F_x = μ·W_a at each braking axle while the train moves (module notes).

    Parameters
    ----------
    mu : float
        Adhesion (or braking) coefficient μ [-], in (0, 1].
    action : {"braking", "traction"}
        Braking pushes the deck forward (+x), traction backward.
    axles : tuple of int or None
        0-based indices of the braking axles in the train's wheel order; None: every axle.
    height : float
        Rail level above the deck's neutral axis [m] (0: the force acts at the axis).
    """

    mu: float
    action: Literal["braking", "traction"] = "braking"
    axles: tuple[int, ...] | None = None
    height: float = 0.0

    def __post_init__(self) -> None:
        physical("AxleBraking.mu", self.mu, "friction", lo_open=True)
        _action("AxleBraking", self.action)
        _height("AxleBraking", self.height)
        if self.axles is not None:
            axles = tuple(self.axles)
            if not axles or any(isinstance(a, bool) or not isinstance(a, int | np.integer) or a < 0 for a in axles):
                raise ValueError(f"AxleBraking.axles must be 0-based axle indices (integers >= 0), got {self.axles!r}")
            object.__setattr__(self, "axles", tuple(int(a) for a in axles))


@dataclass(frozen=True)
class TrainInertia:
    """F_x = −(W_a/g)·a(t) at every axle: the train's inertia under its prescribed acceleration (module notes).

    ``height``: rail level above the deck's neutral axis [m].
    """

    height: float = 0.0

    def __post_init__(self) -> None:
        _height("TrainInertia", self.height)


@dataclass(frozen=True)
class EN1991Longitudinal:
    """EN 1991-2 §6.5.3 traction or braking, uniform over the train's length on the deck (module notes).

    ``height``: rail level above the deck's neutral axis [m].
    """

    action: Literal["braking", "traction"] = "braking"
    height: float = 0.0

    def __post_init__(self) -> None:
        _action("EN1991Longitudinal", self.action)
        _height("EN1991Longitudinal", self.height)

    @property
    def per_metre_and_cap(self) -> tuple[float, float]:
        """(q [N/m], largest total [N]) of EN 1991-2 §6.5.3(2)."""
        return EN1991_LONGITUDINAL[self.action]


@dataclass(frozen=True)
class TrainDynamics:
    """The train's longitudinal dynamics: its bodies' inertia reaches the rail through the vehicles' links.

    In the train's frame, which moves with the prescribed motion x(t) and so accelerates with a(t),
    every car body and bogie carries the d'Alembert force −m·a(t) on its longitudinal coordinate; a
    car body is tied to each of its bogies by a traction rod (``k_secondary``, ``c_secondary``),
    a bogie — or a vehicle body without bogies (sprung mass, two-axle car) — to the track by the
    primary longitudinal guidance of each of its axles (``k_primary``, ``c_primary``, per axle),
    adjacent car bodies by a coupler (``k_coupler``, ``c_coupler``). The force in a body's primary
    link is the longitudinal wheel–rail force of its axles, shared equally between them; a wheelset
    has no longitudinal coordinate and puts its own −m_w·a(t) on the rail directly. In a steady
    braking the deck receives Σm·|a| of the whole train, as with `TrainInertia`; after a change
    of a(t) the links' oscillation adds to it. The brakes are applied at t = 0: the links are
    unloaded then.

    Defaults are typical orders of magnitude for a passenger coach, not measured values: primary
    longitudinal guidance 1e7–5e7 N/m per wheelset (axle-box guidance bushes or links), a traction rod
    5e6–1e7 N/m per bogie, a draw gear or coupler 1e6–1e8 N/m; dampings giving modal damping ratios of a
    few per cent (rubber bushes, draft gear friction). For the Lou et al. (2005) coach (`lou2005_coach`)
    they give a car-body mode of 2.32 Hz (ζ = 6.5 %) on the traction rods and bogie modes of 19.4 Hz
    (ζ = 12 %) on the primary guidance.

    Parameters
    ----------
    k_primary, c_primary : float
        Primary longitudinal stiffness [N/m] (> 0) and damping [N·s/m] (≥ 0) per axle, bogie (or body
        without bogies) to track.
    k_secondary, c_secondary : float
        Longitudinal stiffness [N/m] (> 0) and damping [N·s/m] (≥ 0) per car body–bogie link.
    k_coupler, c_coupler : float
        Coupler stiffness [N/m] and damping [N·s/m] (≥ 0; 0: the cars do not act on each other).
    height : float
        Rail level above the deck's neutral axis [m] (0: the forces act at the axis).
    """

    k_primary: float = 2.0e7
    c_primary: float = 2.0e4
    k_secondary: float = 5.0e6
    c_secondary: float = 5.0e4
    k_coupler: float = 1.0e7
    c_coupler: float = 5.0e4
    height: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_primary", "k_secondary"):
            physical(f"TrainDynamics.{name}", getattr(self, name), "stiffness", lo_open=True)
        physical("TrainDynamics.k_coupler", self.k_coupler, "stiffness")
        for name in ("c_primary", "c_secondary", "c_coupler"):
            physical(f"TrainDynamics.{name}", getattr(self, name), "damper")
        _height("TrainDynamics", self.height)


LongitudinalForce = AxleBraking | TrainInertia | EN1991Longitudinal | TrainDynamics
LONGITUDINAL_TYPES = {"adhesion": AxleBraking, "inertia": TrainInertia, "en1991": EN1991Longitudinal,
                      "dynamics": TrainDynamics}


def refuse_train_dynamics(force: object, where: str) -> None:
    """Refuse `TrainDynamics` on a back end without the vehicles' longitudinal coordinates, naming ``where``.

    Raises
    ------
    UnsupportedScenarioError
        If ``force`` is a `TrainDynamics`.
    """
    if isinstance(force, TrainDynamics):
        raise UnsupportedScenarioError(
            f"{where}: longitudinal = {force!r} makes the braking forces an outcome of the car bodies' and bogies' "
            "longitudinal equations, which only the exudyn back end builds (vsi run --backend exudyn); here give a "
            "prescribed force history (TrainInertia, AxleBraking, EN1991Longitudinal)")


def check_longitudinal(force: object, n_axles: int, train_length: float, field: str,
                       vehicles: Sequence[object] = ()) -> None:
    """Refuse a longitudinal force model that does not fit the train (``vehicles``: its vehicles, front to
    rear), naming ``field`` and the value."""
    if not isinstance(force, AxleBraking | TrainInertia | EN1991Longitudinal | TrainDynamics):
        raise ValueError(f"{field} must be AxleBraking, TrainInertia, EN1991Longitudinal, TrainDynamics or None, "
                         f"got {force!r}")
    if isinstance(force, AxleBraking) and force.axles is not None and max(force.axles) >= n_axles:
        raise ValueError(f"{field}.axles = {list(force.axles)} names axle {max(force.axles)}, but the train has "
                         f"{n_axles} axles (0 … {n_axles - 1})")
    if isinstance(force, TrainDynamics):
        for i, v in enumerate(vehicles):
            layout = getattr(v, "layout", None)
            if layout is not None and layout().axle_loads:
                raise ValueError(f"{field} = {force!r}: vehicle {i + 1} of the train ({v!r}) is a moving force, "
                                 "without bodies to carry the train's inertia; give TrainInertia (the rigid "
                                 "train's inertia at its axles) for a train of moving forces")
    if isinstance(force, EN1991Longitudinal) and not train_length > 0:
        raise ValueError(f"{field}: the EN 1991-2 load is spread over the train's length, which is "
                         f"{train_length!r} m")


class LongitudinalLoads:
    """The horizontal forces of ``force`` on the deck over time: where they act and how large they are.

    Parameters
    ----------
    force : AxleBraking, TrainInertia or EN1991Longitudinal
    deck : DeckPath
    motion : TrainMotion
    wheel_s : ndarray, shape (n_w,)
        Axle positions behind the train's front end [m].
    axle_loads : ndarray, shape (n_w,)
        Static (downward) axle loads W [N].
    train_length : float
        Front of the first vehicle to the rear of the last [m] (the EN load's extent).
    """

    def __init__(self, force: LongitudinalForce, deck: DeckPath, motion: TrainMotion, wheel_s: np.ndarray,
                 axle_loads: np.ndarray, train_length: float) -> None:
        refuse_train_dynamics(force, "LongitudinalLoads")
        self.force, self.deck, self.motion = force, deck, motion
        self.height = float(force.height)
        self.wheels = WheelKinematics(deck, motion, wheel_s)
        W = np.asarray(axle_loads, dtype=float).ravel()
        if isinstance(force, AxleBraking):
            share = np.zeros(W.size) if force.axles is not None else np.ones(W.size)
            if force.axles is not None:
                share[list(force.axles)] = 1.0
            self._per_axle = _action("AxleBraking", force.action) * force.mu * W * share
        else:
            self._per_axle = W / GRAVITY  # the axles' masses [kg], for TrainInertia
        self.train_length = float(train_length)

    def forces(self, t: np.ndarray) -> tuple[np.ndarray, DeckPoints, np.ndarray]:
        """(step, points, fx) at times t (n_t,): the p forces on the deck, their time index (ascending),
        the deck operator where they act (weights up to w') and their size F_x [N] (+x: forward)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        if isinstance(self.force, EN1991Longitudinal):
            step, x, fx = self._distributed(t)
            return step, self.deck.points(x, derivatives=1), fx
        step, wheel, points = self.wheels.deck_points(t, derivatives=1)
        if isinstance(self.force, TrainInertia):
            fx = -self._per_axle[wheel] * self.motion.acceleration(t)[step]
        else:
            fx = self._per_axle[wheel] * (self.motion.velocity(t)[step] > 0.0)
        return step, points, fx

    def _distributed(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Two Gauss points per deck element under the train, each carrying its share of the EN load."""
        q, cap = self.force.per_metre_and_cap
        sign = _action("EN1991Longitudinal", self.force.action)
        front = self.motion.position(t)
        lo = np.clip(front - self.train_length, 0.0, self.deck.length)
        hi = np.clip(front, 0.0, self.deck.length)
        loaded = hi - lo
        moving = self.motion.velocity(t) > 0.0
        xs = self.deck.x_start
        a = np.maximum(xs[None, :-1], lo[:, None])  # (n_t, n_e): each element's loaded piece
        b = np.minimum(xs[None, 1:], hi[:, None])
        step, e = np.nonzero((b > a) & moving[:, None])
        a, b = a[step, e], b[step, e]
        with np.errstate(divide="ignore", invalid="ignore"):
            q_eff = np.where(loaded > 0, np.minimum(q, cap / loaded), 0.0)[step]
        x = np.concatenate([a + g * (b - a) for g in _GAUSS])
        fx = np.concatenate([0.5 * sign * q_eff * (b - a)] * len(_GAUSS))
        step = np.concatenate([step] * len(_GAUSS))
        order = np.argsort(step, kind="stable")
        return step[order], x[order], fx[order]

    def total(self, t: np.ndarray) -> np.ndarray:
        """Σ F_x on the deck [N] at times t (n_t,), shape (n_t,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        step, _, fx = self.forces(t)
        return np.bincount(step, weights=fx, minlength=t.size)
