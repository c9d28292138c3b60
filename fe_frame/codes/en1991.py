"""EN 1991-2 dynamic analysis of railway bridges: the code's rules and the speed sweep.

Rules (every number carries its clause):

* speeds from a start to the maximum design speed 1.2 × maximum line speed in fixed
  steps (EN 1991-2 §6.4.6.2(1));
* structural damping: the lower limits ζ of EN 1991-2 Table 6.6 by bridge type and span
  L, plus the additional damping Δζ of eq. (6.13) (§6.4.6.3.1(3), Figure 6.15) that
  accounts for vehicle–bridge mass interaction on spans below 30 m;
* peak deck acceleration against γ_bt = 3.5 m/s² (ballasted track) and γ_df = 5 m/s²
  (direct fastening), considering modes up to max(30 Hz, 1.5·f₁, f₃) (EN 1990
  A2.4.4.2.1(4)P): the structure is reduced to its modes up to that cut-off and the
  accelerations are low-pass filtered at it;
* the dynamic factor y_dyn/y_stat and the dynamic enhancement φ'_dyn = y_dyn/y_stat − 1
  (EN 1991-2 §6.4.6.5), y_stat the largest static response to the same train;
* car-body vertical acceleration against the comfort levels of EN 1990 Table A2.9
  (1.0 / 1.3 / 2.0 m/s² for very good / good / acceptable).

The sweep (`run_check`) runs on the reference back end (`fe_frame.solver.reference.run_reference`)
on the normal-mode model of the structure, records the deck at seven points per span and
keeps peaks only. Trains of vehicle models run one passage per speed; all moving-force
trains at one speed come from a single unit-force passage by superposition (the structure
is linear and time invariant under massless forces), which makes the ten HSLM trains cost
one run per speed. It knows nothing of HSLM: give it any trains
(``fe_frame.codes.hslm.hslm_trains()`` for the ten Universal Trains).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from fe_frame._checks import non_negative, positive, positive_int
from fe_frame.codes.en1990 import DECK_MODE_SHARE, acceleration_cutoff_hz, deck_mode_indices
from fe_frame.fem.damping import Modal
from fe_frame.fem.mesh import mesh_structure
from fe_frame.fem.modal import participation
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.post.filters import lowpass
from fe_frame.structure.frames import Structure
from fe_frame.vehicles.train import Train, train_matrices


class BridgeType(StrEnum):
    """Bridge types of EN 1991-2 Table 6.6."""

    STEEL_COMPOSITE = "steel-composite"
    PRESTRESSED_CONCRETE = "prestressed-concrete"
    REINFORCED_CONCRETE = "reinforced-concrete"  # "filler beam and reinforced concrete"


class TrackForm(StrEnum):
    """Track forms of EN 1990 A2.4.4.2.1(4)P."""

    BALLASTED = "ballasted"
    DIRECT_FASTENING = "direct-fastening"


#: EN 1991-2 Table 6.6: ζ [%] = base + slope·(20 − L) for L < 20 m, = base for L ≥ 20 m.
TABLE_6_6 = {
    BridgeType.STEEL_COMPOSITE: (0.5, 0.125),
    BridgeType.PRESTRESSED_CONCRETE: (1.0, 0.07),
    BridgeType.REINFORCED_CONCRETE: (1.5, 0.07),
}
#: EN 1991-2 §6.4.6.3.1(3), Figure 6.15: Δζ of eq. (6.13) applies to spans below 30 m.
ADDITIONAL_DAMPING_MAX_SPAN = 30.0
#: EN 1990 A2.4.4.2.1(4)P, recommended values: γ_bt and γ_df [m/s²].
DECK_ACCELERATION_LIMIT = {TrackForm.BALLASTED: 3.5, TrackForm.DIRECT_FASTENING: 5.0}
#: EN 1991-2 §6.4.6.2(1): maximum design speed = 1.2 × maximum line speed.
DESIGN_SPEED_FACTOR = 1.2
def bridge_type(value: str | BridgeType) -> BridgeType:
    """Parse a bridge type ("steel-composite", "prestressed-concrete", "reinforced-concrete")."""
    try:
        return BridgeType(value)
    except ValueError:
        allowed = ", ".join(b.value for b in BridgeType)
        raise ValueError(f"bridge type must be one of {allowed}, got {value!r}") from None


def track_form(value: str | TrackForm) -> TrackForm:
    """Parse a track form ("ballasted", "direct-fastening")."""
    try:
        return TrackForm(value)
    except ValueError:
        raise ValueError(f"track form must be one of {', '.join(t.value for t in TrackForm)}, got {value!r}") from None


def lower_damping_limit(span: float, kind: str | BridgeType) -> float:
    """Lower limit of the damping ratio ζ [-] of EN 1991-2 Table 6.6 for span ``span`` [m]."""
    L = positive("span", span)
    base, slope = TABLE_6_6[bridge_type(kind)]
    percent = base + slope * (20.0 - L) if L < 20.0 else base
    return percent / 100.0


def additional_damping(span: float) -> float:
    """Δζ [-] of EN 1991-2 eq. (6.13) for span ``span`` [m]; 0 from 30 m on (Figure 6.15).

    Δζ [%] = (0.0187 L − 0.00064 L²) / (1 − 0.0441 L − 0.0044 L² + 0.000255 L³).
    """
    L = positive("span", span)
    if L >= ADDITIONAL_DAMPING_MAX_SPAN:
        return 0.0
    percent = (0.0187 * L - 0.00064 * L**2) / (1 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3)
    return max(percent, 0.0) / 100.0


def design_damping_ratio(span: float, kind: str | BridgeType, *, vehicle_interaction: bool = True) -> float:
    """ζ + Δζ [-] (Table 6.6 plus eq. 6.13), or ζ alone when ``vehicle_interaction`` is False.

    EN 1991-2 §6.4.6.3.1(3) allows Δζ only when the vehicles are moving forces; a run with
    vehicle models (sprung masses, coaches) already contains the mass interaction.
    """
    z = lower_damping_limit(span, kind)
    return z + additional_damping(span) if vehicle_interaction else z


def design_speeds(line_speed_kmh: float, *, start_kmh: float, step_kmh: float) -> np.ndarray:
    """Speeds [km/h] from ``start_kmh`` to 1.2 × ``line_speed_kmh`` in steps of ``step_kmh`` (both ends kept)."""
    v_line = positive("line_speed_kmh", line_speed_kmh)
    v0 = positive("start_kmh", start_kmh)
    dv = positive("step_kmh", step_kmh)
    v_max = DESIGN_SPEED_FACTOR * v_line
    if v0 > v_max:
        raise ValueError(f"start_kmh = {v0} exceeds the maximum design speed 1.2 × {v_line} = {v_max:g} km/h")
    n = int(np.floor((v_max - v0) / dv + 1e-9))
    v = v0 + dv * np.arange(n + 1)
    if v_max - v[-1] > 1e-9:
        v = np.append(v, v_max)
    return v


def spans(structure: Structure) -> tuple[float, ...]:
    """Span lengths along the deck [m]: the bays of a frame, else the beam's length."""
    if hasattr(structure, "bay_lengths"):
        return tuple(float(b) for b in structure.bay_lengths)
    return (float(structure.length),)


# --- modal basis up to the cut-off --------------------------------------------------------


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


def modal_basis(structure: Structure) -> ModalBasis:
    """Compute enough modes of ``structure`` to reach the EN cut-off and decide which to keep."""
    mesh = mesh_structure(structure)
    from fe_frame.fem.assembly import assemble
    from fe_frame.fem.modal import Modes, solve_modes

    system = assemble(mesh)
    n_max = int(system.dofs.n_free - np.count_nonzero(np.asarray(abs(system.M).sum(axis=1)).ravel() == 0))
    n = min(40, n_max)
    while True:
        modes: Modes = solve_modes(system, n)
        share = participation(mesh, system, modes).deck_vertical
        deck = deck_mode_indices(share)
        f = modes.frequencies_hz
        if deck.size >= 3:
            f_cut = acceleration_cutoff_hz(f[deck[0]], f[deck[2]])
            if f[-1] > f_cut or n == n_max:
                break
        elif n == n_max:
            raise ValueError(f"the structure has {deck.size} deck modes (vertical deck share >= {DECK_MODE_SHARE}); "
                             "an EN 1991-2 check needs at least 3 (refine the mesh)")
        n = min(2 * n, n_max)
    keep = int(np.count_nonzero(f <= f_cut))
    return ModalBasis(f, share, float(f[deck[0]]), float(f[deck[2]]), float(f_cut), keep)


# --- static reference ---------------------------------------------------------------------


def static_maximum(model: StructureModel, train: Train, point: OutputPoint, *, step: float = 0.05) -> float:
    """Largest |static response| [m] at ``point`` as ``train``'s static axle loads cross the deck.

    The influence line comes from one solve (Maxwell–Betti: the deck deflection under the
    point's unit "load"); the train is placed with its front at every ``step`` [m] and with
    each axle on each deck node, where the influence line's kinks are.
    """
    import scipy.sparse.linalg as spla

    positive("step", step)
    tm = train_matrices(train)
    s, W = tm.wheel_s, tm.static_loads
    r = np.asarray(model.output_matrix((point,)).toarray()).ravel()
    g = spla.spsolve(model.system.K.tocsc(), r)
    L = model.deck.length
    lead = np.concatenate([np.arange(s.min(), L + s.max() + step, step),
                           (model.deck.x_start[:, None] + s[None, :]).ravel()])
    lead = np.unique(lead[(lead >= s.min()) & (lead <= L + s.max())])
    x = lead[:, None] - s[None, :]
    on = (x >= 0.0) & (x <= L)
    eta = np.zeros(x.shape)
    eta[on] = -model.deck.deflection(g, x[on])  # downward loads
    return float(np.max(np.abs(eta @ W)))


# --- the sweep ----------------------------------------------------------------------------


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
        Time steps per period of the highest mode kept [-]. Newmark's period error
        (ωΔt)²/12 is 0.2 % there at the default 40; against the closed-form modal solution
        of a simply supported beam under HSLM-A the peak accelerations then agree within
        2 % (7 % at 20 steps, where the third mode's phase drifts; tests/test_en1991.py).
    points_per_span : int
        Deck points per span where accelerations are recorded (at k/(n+1) of the span).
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
    points_per_span: int = 7

    def __post_init__(self) -> None:
        object.__setattr__(self, "bridge_type", bridge_type(self.bridge_type))
        object.__setattr__(self, "track", track_form(self.track))
        design_speeds(self.line_speed_kmh, start_kmh=self.start_kmh, step_kmh=self.step_kmh)
        if self.span is not None:
            positive("CheckSettings.span", self.span)
        if self.damping_ratio is not None:
            positive("CheckSettings.damping_ratio", self.damping_ratio)
        non_negative("CheckSettings.free_vibration", self.free_vibration)
        positive_int("CheckSettings.steps_per_period", self.steps_per_period)
        if self.steps_per_period < 10:
            raise ValueError(f"CheckSettings.steps_per_period must be >= 10, got {self.steps_per_period}")
        positive_int("CheckSettings.points_per_span", self.points_per_span)

    @property
    def speeds_kmh(self) -> np.ndarray:
        return design_speeds(self.line_speed_kmh, start_kmh=self.start_kmh, step_kmh=self.step_kmh)

    @property
    def acceleration_limit(self) -> float:
        return DECK_ACCELERATION_LIMIT[self.track]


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
        Time step [s].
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
    """

    settings: CheckSettings
    basis: ModalBasis
    span: float
    damping_moving_forces: float
    damping_vehicles: float
    dt: float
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
        return bool(np.all(self.peak_acceleration <= self.settings.acceleration_limit))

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
            "speeds_kmh": self.speeds_kmh.tolist(), "trains": list(self.train_names),
            "peak_acceleration_m_s2": self.peak_acceleration.tolist(),
            "peak_acceleration_unfiltered_m_s2": self.peak_acceleration_unfiltered.tolist(),
            "dynamic_factor": self.dynamic_factor.tolist(),
            "static_displacement_m": self.static_displacement.tolist(),
            "car_body_acceleration_m_s2": np.where(np.isnan(self.car_body_acceleration), None,
                                                   self.car_body_acceleration).tolist(),
            "passes_acceleration": self.passes_acceleration(),
            "metadata": self.metadata,
        }


def deck_points(structure: Structure, per_span: int) -> tuple[np.ndarray, np.ndarray]:
    """(x of the recording points, x of the midspans) along the deck [m]."""
    edges = np.concatenate([[0.0], np.cumsum(spans(structure))])
    frac = np.arange(1, per_span + 1) / (per_span + 1)
    pts = np.concatenate([a + frac * (b - a) for a, b in zip(edges[:-1], edges[1:])])
    mids = 0.5 * (edges[:-1] + edges[1:])
    return np.unique(np.concatenate([pts, mids])), mids


def _is_moving_forces(train: Train) -> bool:
    return all(v.layout().axle_loads for v in train.vehicles)


def _body_points(train: Train) -> list[tuple[str, str | None, float]]:
    """(y DOF, θ DOF or None, lever s_c − s [m]) for each car body's centre and secondary-spring points."""
    out = []
    for i, v in enumerate(train.vehicles):
        lay = v.layout()
        for b in lay.bodies:
            if b.is_wheel or b.name != "body":
                continue
            y = f"car{i + 1}.body.y"
            th = f"car{i + 1}.body.theta" if b.inertia is not None else None
            out.append((y, th, 0.0))
            if th is not None:
                out += [(y, th, b.s - sd.s) for sd in lay.springs if sd.upper == "body"]
    return out


# One model per worker process: built once by the pool initializer, used by every run.
_WORKER: dict = {}


def _init_worker(
    structure: Structure, n_keep: int, zetas: tuple[float, float], points: tuple[OutputPoint, ...]
) -> None:
    _WORKER.clear()
    for zeta in sorted(set(zetas)):
        model = StructureModel.build(structure, Modal(zeta, n_keep), n_modes=n_keep)
        _WORKER[zeta] = (model, model.reduced(n_keep))
    _WORKER["points"] = points


def _peaks(acc: np.ndarray, disp: np.ndarray, dt: float, f_cut: float) -> tuple[float, float, int, np.ndarray]:
    """(filtered peak |a|, raw peak |a|, index of the point of the filtered peak, peak |u| per midspan)."""
    filt = np.abs(lowpass(acc, dt, f_cut))
    k = int(np.unravel_index(np.argmax(filt), filt.shape)[0])
    return float(filt.max()), float(np.abs(acc).max()), k, np.max(np.abs(disp), axis=1)


def _scenario(train: Train, speed: float, dt: float, zeta: float, free_vib: float, irregularity, name: str):  # noqa: ANN001, ANN202
    from fe_frame.scenario import Scenario

    model, reduced = _WORKER[zeta]
    return Scenario(structure=model.structure, train=train, speed=speed, dt=dt, damping=Modal(zeta, reduced.n),
                    free_vibration=free_vib, outputs=_WORKER["points"], irregularity=irregularity,
                    name=f"{name} at {speed * 3.6:.1f} km/h")


def _run_vehicles(args: tuple) -> list[tuple]:
    """One passage of a vehicle-model train: [(i_train, i_speed, peaks..., body peak)]."""
    from fe_frame.solver.reference import run_reference

    i, j, name, train, speed, dt, zeta, free_vib, f_cut, n_acc, irregularity = args
    model, reduced = _WORKER[zeta]
    res = run_reference(_scenario(train, speed, dt, zeta, free_vib, irregularity, name), model=model, reduced=reduced)
    vals = []
    for y, th, lever in _body_points(train):
        a = res.vehicle(y, "acceleration")
        if th is not None and lever != 0.0:
            a = a + lever * res.vehicle(th, "acceleration")
        vals.append(np.max(np.abs(a)))
    body = float(max(vals)) if vals else np.nan
    return [(i, j, *_peaks(res.acceleration[:n_acc], res.displacement[n_acc:], dt, f_cut), body)]


def _shifted_sum(y: np.ndarray, dy: np.ndarray | None, tau: np.ndarray, P: np.ndarray, dt: float, n: int) -> np.ndarray:
    """Σ_i P_i·y(t − τ_i) on the grid t_k = k·dt, k < n, from samples y (p, N) of the unit response
    (zero before 0): cubic Hermite between samples when dy (y's time derivative) is given, else
    the cubic through the four nearest samples (the sample before t = 0 being 0)."""
    out = np.zeros((y.shape[0], n))
    N = y.shape[1]
    y_pad = np.concatenate([np.zeros((y.shape[0], 1)), y, y[:, -1:]], axis=1) if dy is None else y
    for P_i, t_i in zip(P, tau, strict=True):
        first = int(np.ceil(t_i / dt - 1e-9))
        if first >= n:
            continue
        u = (np.arange(first, n) * dt - t_i) / dt  # unit-run time in steps, >= 0
        m = np.minimum(u.astype(int), N - 2)
        th = u - m
        if dy is None:
            # Lagrange weights of samples m−1, m, m+1, m+2 (y_pad is y shifted by one sample).
            w0 = -th * (th - 1) * (th - 2) / 6
            w1 = (th + 1) * (th - 1) * (th - 2) / 2
            w2 = -(th + 1) * th * (th - 2) / 2
            w3 = (th + 1) * th * (th - 1) / 6
            out[:, first:] += P_i * (w0 * y_pad[:, m] + w1 * y_pad[:, m + 1] + w2 * y_pad[:, m + 2]
                                     + w3 * y_pad[:, m + 3])
        else:
            h00, h10 = 2 * th**3 - 3 * th**2 + 1, th**3 - 2 * th**2 + th
            h01, h11 = -2 * th**3 + 3 * th**2, th**3 - th**2
            out[:, first:] += P_i * (h00 * y[:, m] + h10 * dt * dy[:, m] + h01 * y[:, m + 1] + h11 * dt * dy[:, m + 1])
    return out


def _run_moving_forces(args: tuple) -> list[tuple]:
    """All moving-force trains at one speed from one unit-force run (superposition).

    A moving force carries no mass, so the structure stays linear and time invariant: a
    force P_i entering τ_i = s_i/V after the first adds P_i·h(t − τ_i), h the response to a
    unit force entering at t = 0. Between samples of h the displacement is interpolated by
    cubic Hermite (its derivative, the velocity, is recorded) and the acceleration by the
    cubic through four samples; both errors are O(Δt⁴), below the integrator's O(Δt²).
    """
    from fe_frame.solver.reference import run_reference

    j, axles, speed, dt, zeta, free_vib, f_cut, n_acc, deck_length = args
    model, reduced = _WORKER[zeta]
    reach = max(float(s.max()) for _, _, s, _ in axles)
    unit = Train.moving_forces([1.0], positions=[0.0])
    res = run_reference(_scenario(unit, speed, dt, zeta, free_vib + reach / speed, None, "unit force"),
                        model=model, reduced=reduced)
    out = []
    for i, _name, s, P in axles:
        t_end = (deck_length + float(s.max())) / speed + free_vib
        n = min(int(np.floor(t_end / dt + 1e-9)) + 1, res.t.size)
        tau = s / speed
        acc = _shifted_sum(res.acceleration[:n_acc], None, tau, P, dt, n)
        disp = _shifted_sum(res.displacement[n_acc:], res.velocity[n_acc:], tau, P, dt, n)
        out.append((i, j, *_peaks(acc, disp, dt, f_cut), np.nan))
    return out


def required_profile_range(
    structure: Structure, trains: Mapping[str, Train], settings: CheckSettings
) -> tuple[float, float]:
    """[x_min, x_max] [m] that every wheel of every run of `run_check` crosses (entry at x = 0)."""
    deck = float(sum(spans(structure)))
    reach = max(float(np.ptp(train_matrices(t).wheel_s)) for t in trains.values())
    v_max = float(settings.speeds_kmh.max()) / 3.6
    return -reach - 1.0, deck + reach + v_max * settings.free_vibration + 1.0


def run_check(
    structure: Structure,
    trains: Mapping[str, Train],
    settings: CheckSettings,
    *,
    workers: int = 1,
    progress: Callable[[int, int], None] | None = None,
    irregularity: Callable | None = None,
) -> CheckResult:
    """Run every train at every speed of ``settings`` over ``structure`` and collect the EN 1991-2 peaks.

    Parameters
    ----------
    structure : PlaneFrame, SimplySupportedBeam or Cantilever
    trains : mapping of name -> Train
        Moving-force trains get ζ + Δζ, trains of vehicle models ζ (Table 6.6 only).
    settings : CheckSettings
    workers : int
        Processes running passages in parallel (1: in this process).
    progress : callable(done, total), optional
        Called after each passage.
    irregularity : callable r(x, derivative), optional
        Rail profile for every run (it must cover every wheel's path: `required_profile_range`);
        it moves the vehicles of vehicle-model trains and leaves moving forces unchanged.

    Returns
    -------
    CheckResult
    """
    positive_int("workers", workers)
    if not trains:
        raise ValueError("run_check needs at least one train, got none")
    basis = modal_basis(structure)
    span = settings.span if settings.span is not None else max(spans(structure))
    if settings.damping_ratio is not None:
        z_mf = z_veh = float(settings.damping_ratio)
    else:
        z_mf = design_damping_ratio(span, settings.bridge_type)
        z_veh = design_damping_ratio(span, settings.bridge_type, vehicle_interaction=False)
    x_acc, mids = deck_points(structure, settings.points_per_span)
    points = tuple(OutputPoint(f"a{k}", deck_x=float(x)) for k, x in enumerate(x_acc))
    points += tuple(OutputPoint(f"mid{k}", deck_x=float(x)) for k, x in enumerate(mids))
    speeds = settings.speeds_kmh
    f_top = float(basis.frequencies_hz[basis.n_keep - 1])
    names = tuple(trains)
    is_mf = np.array([_is_moving_forces(trains[n]) for n in names])

    _init_worker(structure, basis.n_keep, (z_mf, z_veh), points)
    model = _WORKER[z_mf][0]
    dt = 1.0 / (settings.steps_per_period * f_top)
    # An axle must not cross more than one deck element per step (reference back end).
    dt = min(dt, model.min_deck_element() / (speeds.max() / 3.6))
    static = np.array([[static_maximum(model, trains[n], OutputPoint("m", deck_x=float(x))) for x in mids]
                       for n in names])

    mf_axles = []
    for i, n in enumerate(names):
        if is_mf[i]:
            tm = train_matrices(trains[n])
            order = np.argsort(tm.wheel_s)
            mf_axles.append((i, n, tm.wheel_s[order] - tm.wheel_s.min(), tm.static_loads[order]))
    tasks: list[tuple[Callable, tuple]] = []
    if mf_axles:
        tasks += [(_run_moving_forces, (j, mf_axles, float(v) / 3.6, dt, z_mf, settings.free_vibration,
                                        basis.cutoff_hz, x_acc.size, model.deck.length))
                  for j, v in enumerate(speeds)]
    tasks += [(_run_vehicles, (i, j, n, trains[n], float(v) / 3.6, dt, z_veh, settings.free_vibration,
                               basis.cutoff_hz, x_acc.size, irregularity))
              for i, n in enumerate(names) if not is_mf[i] for j, v in enumerate(speeds)]
    shape = (len(names), speeds.size)
    a_f, a_raw, a_x, body = np.zeros(shape), np.zeros(shape), np.zeros(shape), np.full(shape, np.nan)
    disp = np.zeros(shape + (mids.size,))

    def collect(outs: list[tuple], done: int) -> None:
        for i, j, af, ar, k, d, b in outs:
            a_f[i, j], a_raw[i, j], a_x[i, j], disp[i, j], body[i, j] = af, ar, x_acc[k], d, b
        if progress is not None:
            progress(done, len(tasks))

    if workers == 1:
        for done, (fn, a) in enumerate(tasks, start=1):
            collect(fn(a), done)
    else:
        with ProcessPoolExecutor(max_workers=min(workers, os.cpu_count() or 1, len(tasks)), initializer=_init_worker,
                                 initargs=(structure, basis.n_keep, (z_mf, z_veh), points)) as pool:
            futures = [pool.submit(fn, a) for fn, a in tasks]
            for done, fut in enumerate(futures, start=1):
                collect(fut.result(), done)
    return CheckResult(
        settings=settings, basis=basis, span=float(span), damping_moving_forces=float(z_mf),
        damping_vehicles=float(z_veh), dt=float(dt), speeds_kmh=speeds, train_names=names, moving_forces=is_mf,
        deck_x=x_acc, midspans=mids, peak_acceleration=a_f, peak_acceleration_unfiltered=a_raw,
        peak_acceleration_x=a_x, peak_displacement=disp, static_displacement=static, car_body_acceleration=body,
        metadata={"backend": "reference (normal modes up to the cut-off); moving forces by superposition",
                  "workers": int(workers), "n_runs": len(tasks)},
    )
