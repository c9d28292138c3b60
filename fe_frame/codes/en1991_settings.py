"""The settings and the result of an EN 1991-2 dynamic check (`fe_frame.dynamic_check.en1991_sweep.run_check`).

`CheckSettings` holds what the engineer chooses (line speed, bridge type, track form,
speed grid, time step, damping); `CheckResult` the peaks of every train at every speed and
the verdicts against the limits of EN 1990 A2.4.4.2.1(4)P and Table A2.9.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fe_frame._checks import non_negative, positive, positive_int
from fe_frame.codes.en1991 import (
    DECK_ACCELERATION_LIMIT,
    DESIGN_SPEED_FACTOR,
    BridgeType,
    TrackForm,
    bridge_type,
    design_speeds,
    track_form,
)


@dataclass(frozen=True)
class ModalBasis:
    """The modes an EN 1991-2 check keeps.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_computed,)
        All computed frequencies [Hz] (at least one above the cut-off when the mesh has one).
    deck_share : ndarray, shape (n_computed,)
        Vertical-deck share of each mode's kinetic energy [-].
    f1_hz, f3_hz : float
        First and third deck modes [Hz] (share ≥ `DECK_MODE_SHARE`).
    cutoff_hz : float
        max(30, 1.5 f₁, f₃) [Hz].
    n_keep : int
        Modes with f ≤ cut-off (all kinds, so deck–sway coupling stays in).
    """

    frequencies_hz: np.ndarray
    deck_share: np.ndarray
    f1_hz: float
    f3_hz: float
    cutoff_hz: float
    n_keep: int


@dataclass(frozen=True)
class CheckSettings:
    """What an EN 1991-2 dynamic check runs.

    Parameters
    ----------
    line_speed_kmh : float
        Maximum line speed [km/h]; the sweep ends at 1.2 × this.
    bridge_type : BridgeType or str
        For the damping of Table 6.6.
    track : TrackForm or str
        For the deck-acceleration limit.
    start_kmh, step_kmh : float
        First speed and speed step [km/h].
    span : float or None
        Span [m] entering the damping rules; None: the longest span (lowest ζ, conservative).
    damping_ratio : float or None
        Override ζ [-] for all runs (e.g. a measured value); None: the code's ζ (+ Δζ for moving forces).
    free_vibration : float
        Seconds recorded after the last axle leaves [s].
    steps_per_period : int
        Time steps per period of the highest mode kept [-] for trains of vehicle models (the
        reference back end). Newmark's period error (ωΔt)²/12 is 0.2 % there at the default 40;
        against the closed-form modal solution of a simply supported beam under HSLM-A the peak
        accelerations then agree within 2 % (7 % at 20 steps, where the third mode's phase drifts).
    moving_force_steps_per_period : int
        The same for moving-force trains (the modal fast path). Its recursion has no period
        error; what is left is the load held linear between samples, second order in Δt (the
        axles' steps onto a deck end that moves are given their impulse), and the filtered peak
        is taken between the samples (`fe_frame.solver.moving_load_peaks.interpolated_peaks`).
        At the default 18 the peak accelerations of a simply supported beam are within 0.17 % of
        the closed form (tests/fe_frame/codes/test_en1991.py), those of the built-in 3-bay viaduct
        under HSLM-A within 0.32 % of a run at 160 steps (0.085 % rms over its 290 runs, 0.05 % on
        each train's largest; at 20 steps and the largest sample: 0.37 %, 0.09 %, 0.07 %).
    points_per_span : int
        Deck points per span where accelerations are recorded (at k/(n+1) of the span).
    static_correction : bool
        Add the static response of the modes above the cut-off to the displacements of
        moving-force trains (mode-acceleration method), so that y_dyn and the full-model
        y_stat of the dynamic factor see the same stiffness (without it the kept modes
        miss ~0.2 % of the static midspan deflection of a simply supported span).
    refine_tolerance : float or None
        The speed grid is bisected around each train's resonance peaks until a level changes
        the train's peak deck acceleration by less than this (relative;
        `fe_frame.dynamic_check.speed_refinement`); None: the grid alone.
    """

    line_speed_kmh: float
    bridge_type: BridgeType | str
    track: TrackForm | str
    start_kmh: float = 140.0
    step_kmh: float = 5.0
    span: float | None = None
    damping_ratio: float | None = None
    free_vibration: float = 0.5
    steps_per_period: int = 40
    moving_force_steps_per_period: int = 18
    points_per_span: int = 7
    static_correction: bool = True
    refine_tolerance: float | None = 1e-3

    def __post_init__(self) -> None:
        if self.refine_tolerance is not None:
            positive("CheckSettings.refine_tolerance", self.refine_tolerance)
        object.__setattr__(self, "bridge_type", bridge_type(self.bridge_type))
        object.__setattr__(self, "track", track_form(self.track))
        design_speeds(self.line_speed_kmh, start_kmh=self.start_kmh, step_kmh=self.step_kmh)
        if self.span is not None:
            positive("CheckSettings.span", self.span)
        if self.damping_ratio is not None:
            positive("CheckSettings.damping_ratio", self.damping_ratio)
        non_negative("CheckSettings.free_vibration", self.free_vibration)
        for name in ("steps_per_period", "moving_force_steps_per_period"):
            value = getattr(self, name)
            positive_int(f"CheckSettings.{name}", value)
            if value < 10:  # fe_frame.scenario.STEPS_PER_PERIOD: what both back ends resolve at least
                raise ValueError(f"CheckSettings.{name} must be >= 10, got {value}")
        positive_int("CheckSettings.points_per_span", self.points_per_span)

    @property
    def speeds_kmh(self) -> np.ndarray:
        return design_speeds(self.line_speed_kmh, start_kmh=self.start_kmh, step_kmh=self.step_kmh)

    @property
    def acceleration_limit(self) -> float:
        return DECK_ACCELERATION_LIMIT[self.track]


@dataclass(frozen=True)
class TrainCurve:
    """One train's peaks at every speed it ran at: the check's grid and the speeds refined around its peaks.

    Attributes
    ----------
    speeds_kmh : ndarray, shape (n,)
        Ascending speeds [km/h].
    peak_acceleration, peak_acceleration_unfiltered, peak_acceleration_x, car_body_acceleration : ndarray, shape (n,)
        As the `CheckResult` arrays of the same names, at these speeds.
    peak_displacement : ndarray, shape (n, n_s)
    refined : ndarray of bool, shape (n,)
        Speeds added by the refinement (not on the check's grid).
    peak_changes : tuple of float
        Relative change of the train's peak deck acceleration by each refinement level [-].
    remaining : float
        The rise of the parabola through the peak and its neighbours above the peak (relative) [-]:
        the error estimated to be left (NaN at an end of the speed range or without refinement).
    """

    speeds_kmh: np.ndarray
    peak_acceleration: np.ndarray
    peak_acceleration_unfiltered: np.ndarray
    peak_acceleration_x: np.ndarray
    peak_displacement: np.ndarray
    car_body_acceleration: np.ndarray
    refined: np.ndarray
    peak_changes: tuple[float, ...] = ()
    remaining: float = float("nan")


@dataclass(frozen=True)
class CheckResult:
    """Peaks of an EN 1991-2 sweep.

    Attributes
    ----------
    settings : CheckSettings
    basis : ModalBasis
    span : float
        Span used for the damping rules [m].
    damping_moving_forces, damping_vehicles : float
        ζ [-] used for moving-force trains (Table 6.6 + Δζ) and for trains of vehicle models (Table 6.6).
    dt : float
        Time step of the trains of vehicle models [s] (`CheckSettings.steps_per_period`).
    dt_moving_forces : float
        Time step of the moving-force trains [s] (`CheckSettings.moving_force_steps_per_period`).
    speeds_kmh : ndarray, shape (n_v,)
    train_names : tuple of str, length n_tr
    moving_forces : ndarray of bool, shape (n_tr,)
        Whether each train is made of moving forces only.
    deck_x : ndarray, shape (n_p,)
        Deck points where accelerations were recorded [m].
    midspans : ndarray, shape (n_s,)
        Deck x of each span's midpoint [m] (displacements and dynamic factors).
    peak_acceleration : ndarray, shape (n_tr, n_v)
        Max over the deck points of |a| low-pass filtered at the cut-off [m/s²].
    peak_acceleration_unfiltered : ndarray, shape (n_tr, n_v)
        The same before filtering (modes ≤ cut-off only) [m/s²].
    peak_acceleration_x : ndarray, shape (n_tr, n_v)
        Deck x of the filtered peak [m].
    peak_displacement : ndarray, shape (n_tr, n_v, n_s)
        Max |u| at each midspan [m].
    static_displacement : ndarray, shape (n_tr, n_s)
        Largest static |u| at each midspan under the train's static axle loads [m].
    car_body_acceleration : ndarray, shape (n_tr, n_v)
        Max |vertical car-body acceleration| over the bodies' centres and bogie pivots [m/s²]
        (NaN for moving-force trains).
    curves : tuple of TrainCurve
        Per train, the grid's values and those at the speeds refined around its peaks; empty
        without refinement. The verdict and the maxima (`curve`, `max_acceleration`) read these.
    """

    settings: CheckSettings
    basis: ModalBasis
    span: float
    damping_moving_forces: float
    damping_vehicles: float
    dt: float
    dt_moving_forces: float
    speeds_kmh: np.ndarray
    train_names: tuple[str, ...]
    moving_forces: np.ndarray
    deck_x: np.ndarray
    midspans: np.ndarray
    peak_acceleration: np.ndarray
    peak_acceleration_unfiltered: np.ndarray
    peak_acceleration_x: np.ndarray
    peak_displacement: np.ndarray
    static_displacement: np.ndarray
    car_body_acceleration: np.ndarray
    metadata: dict = field(default_factory=dict)
    curves: tuple[TrainCurve, ...] = ()

    def curve(self, i: int) -> TrainCurve:
        """Train ``i``'s peaks at every speed it ran at (the grid alone without refinement)."""
        if self.curves:
            return self.curves[i]
        return TrainCurve(self.speeds_kmh, self.peak_acceleration[i], self.peak_acceleration_unfiltered[i],
                          self.peak_acceleration_x[i], self.peak_displacement[i], self.car_body_acceleration[i],
                          np.zeros(self.speeds_kmh.size, dtype=bool))

    def curve_dynamic_factor(self, i: int) -> np.ndarray:
        """max over spans of y_dyn/y_stat of train ``i`` at the speeds of `curve` [-], shape (n,)."""
        return np.max(self.curve(i).peak_displacement / self.static_displacement[i][None, :], axis=1)

    def max_acceleration(self) -> tuple[float, int, float, float]:
        """(largest filtered deck acceleration [m/s²], its train's index, speed [km/h], deck x [m]) over every run."""
        best = (-np.inf, 0, np.nan, np.nan)
        for i in range(len(self.train_names)):
            c = self.curve(i)
            j = int(np.argmax(c.peak_acceleration))
            if c.peak_acceleration[j] > best[0]:
                best = (float(c.peak_acceleration[j]), i, float(c.speeds_kmh[j]), float(c.peak_acceleration_x[j]))
        return best

    @property
    def dynamic_factor(self) -> np.ndarray:
        """max over spans of y_dyn/y_stat at the midspans [-], shape (n_tr, n_v)."""
        return np.max(self.peak_displacement / self.static_displacement[:, None, :], axis=2)

    @property
    def dynamic_enhancement(self) -> np.ndarray:
        """φ'_dyn = y_dyn/y_stat − 1 [-], shape (n_tr, n_v) (EN 1991-2 §6.4.6.5)."""
        return self.dynamic_factor - 1.0

    def envelope(self, names: tuple[str, ...] | None = None) -> tuple[np.ndarray, list[str]]:
        """Max of the filtered deck acceleration over trains ``names`` (default: moving-force trains)
        at each speed [m/s²], shape (n_v,), and the governing train at each speed."""
        idx = self._rows(names)
        a = self.peak_acceleration[idx]
        k = np.argmax(a, axis=0)
        return a[k, np.arange(a.shape[1])], [self.train_names[idx[i]] for i in k]

    def _rows(self, names: tuple[str, ...] | None) -> np.ndarray:
        if names is None:
            rows = np.flatnonzero(self.moving_forces)
            return rows if rows.size else np.arange(len(self.train_names))
        unknown = [n for n in names if n not in self.train_names]
        if unknown:
            raise KeyError(f"no train(s) {unknown} in this check; have {list(self.train_names)}")
        return np.array([self.train_names.index(n) for n in names])

    def passes_acceleration(self) -> bool:
        """Whether every train at every speed stays within the deck-acceleration limit."""
        return self.max_acceleration()[0] <= self.settings.acceleration_limit

    def to_dict(self) -> dict:
        """A JSON-ready summary (SI units, speeds in km/h)."""
        s = self.settings
        return {
            "line_speed_kmh": s.line_speed_kmh, "max_design_speed_kmh": DESIGN_SPEED_FACTOR * s.line_speed_kmh,
            "bridge_type": s.bridge_type.value, "track": s.track.value,
            "acceleration_limit_m_s2": s.acceleration_limit, "span_m": self.span,
            "damping_moving_forces": self.damping_moving_forces, "damping_vehicles": self.damping_vehicles,
            "f1_hz": self.basis.f1_hz, "f3_hz": self.basis.f3_hz, "cutoff_hz": self.basis.cutoff_hz,
            "n_modes": self.basis.n_keep, "dt_s": self.dt,
            "dt_moving_forces_s": self.dt_moving_forces,
            "speeds_kmh": self.speeds_kmh.tolist(), "trains": list(self.train_names),
            "peak_acceleration_m_s2": self.peak_acceleration.tolist(),
            "peak_acceleration_unfiltered_m_s2": self.peak_acceleration_unfiltered.tolist(),
            "dynamic_factor": self.dynamic_factor.tolist(),
            "static_displacement_m": self.static_displacement.tolist(),
            "car_body_acceleration_m_s2": np.where(np.isnan(self.car_body_acceleration), None,
                                                   self.car_body_acceleration).tolist(),
            "passes_acceleration": self.passes_acceleration(),
            "max_peak_acceleration_m_s2": self.max_acceleration()[0],
            "refined_speeds": {name: self._refined_dict(i) for i, name in enumerate(self.train_names)
                               if self.curves},
            "metadata": self.metadata,
        }

    def _refined_dict(self, i: int) -> dict:
        c = self.curve(i)
        return {"speeds_kmh": c.speeds_kmh[c.refined].tolist(),
                "peak_acceleration_m_s2": c.peak_acceleration[c.refined].tolist(),
                "dynamic_factor": self.curve_dynamic_factor(i)[c.refined].tolist(),
                "peak_change_per_level": list(c.peak_changes),
                "remaining_estimate": None if np.isnan(c.remaining) else c.remaining}
