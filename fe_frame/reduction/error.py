"""How far a reduced run is from the full-FE reference: the four peak metrics of a passage.

A reduced structure is judged on what an engineer reads off a passage:

* peak deck deflection max |w| over the deck points [m];
* peak deck acceleration max |ẅ| [m/s²], **low-pass filtered** at the EN 1990
  A2.4.4.2.1(4)P frequency f_EN = max(30 Hz, 1.5·f₁, f₃) of the deck;
* peak car-body acceleration max |ÿ_body| of every vehicle body's vertical DOF [m/s²];
* peak dynamic contact force max |P − W| over the wheels (static load W removed) [N],
  filtered like the deck acceleration.

Why filtered: in this model a wheel (or a moving force) comes off the rigid approach
track onto the deck at a kink (the column top rotates), and the deck curvature of
Hermite elements jumps at every node. Both are broadband shocks. Unfiltered deck
accelerations and contact forces of the full FE model then depend on the time step
itself (measured: 18–140 % between dt and dt/2 on undamped frames), so no reduced model
can be said to agree with them to 0.5 %; below f_EN they converge. The raw peaks are
kept beside the filtered ones for the record.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from fe_frame.post.filters import lowpass
from fe_frame.results import Result

METRICS = ("deck_deflection", "deck_acceleration", "car_body_acceleration", "contact_force")


def edge_time(cutoff_hz: float | None) -> float:
    """Seconds at the end of a filtered record left out of its peaks, two periods of the cut-off [s]."""
    return 0.0 if cutoff_hz is None else 2.0 / cutoff_hz


def inner_window(t: np.ndarray, cutoff_hz: float | None) -> np.ndarray:
    """Samples of ``t`` (n_t,) at least `edge_time` from both ends of the record: where a filtered peak
    is read by `peak_errors` and the error estimates. At the start the filter's point-symmetric
    extension pins the filtered record to its raw first sample, which carries every mode above
    the cut-off (a coupled run's first step rings the stiff modes it starts from). A record
    shorter than the two edges is read whole."""
    edge = edge_time(cutoff_hz)
    inner = (t >= t[0] + edge - 1e-12) & (t <= t[-1] - edge + 1e-12)
    return inner if np.any(inner) else np.ones(t.shape, dtype=bool)


@dataclass(frozen=True)
class PassageMetrics:
    """Peak values of one passage.

    Attributes
    ----------
    deck_deflection : float
        max |w| over the deck points and time [m].
    deck_acceleration : float
        max |ẅ| after the low-pass at ``filter_hz`` [m/s²].
    car_body_acceleration : float
        max |ÿ| of the vehicle bodies' vertical DOFs [m/s²]; NaN for a train without bodies.
    contact_force : float
        max |P − W| over wheels and time after the low-pass [N]; NaN for moving forces
        (whose contact force is the constant W).
    deck_acceleration_raw, contact_force_raw : float
        The same peaks unfiltered [m/s², N].
    filter_hz : float or None
        Low-pass cut-off used [Hz].
    """

    deck_deflection: float
    deck_acceleration: float
    car_body_acceleration: float
    contact_force: float
    deck_acceleration_raw: float
    contact_force_raw: float
    filter_hz: float | None

    def as_dict(self) -> dict[str, float | None]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def passage_metrics(
    result: Result,
    static_loads: np.ndarray,
    *,
    filter_hz: float | None,
    deck_points: Sequence[str] | None = None,
) -> PassageMetrics:
    """The peak metrics of ``result``.

    Parameters
    ----------
    result : Result
        A passage from either back end (uniform time step).
    static_loads : ndarray, shape (n_w,)
        Static wheel loads W [N] (`TrainMatrices.static_loads`), removed from the contact forces.
    filter_hz : float or None
        Low-pass cut-off for deck acceleration and contact force [Hz] (`fe_frame.codes.en1990.deck_cutoff_hz`).
    deck_points : sequence of str, optional
        Names of the result's vertical deck points; all points if None.
    """
    if result.t.size < 2:
        raise ValueError(f"result has {result.t.size} samples; a passage needs at least 2")
    dt = float(result.t[1] - result.t[0])
    if deck_points is None:
        rows = np.arange(len(result.point_names))
    else:
        missing = [p for p in deck_points if p not in result.point_names]
        if missing:
            raise ValueError(f"deck_points {missing} are not output points of the result {list(result.point_names)}")
        rows = np.array([result.point_names.index(p) for p in deck_points], dtype=int)
    if rows.size == 0:
        raise ValueError("the result has no deck points to take peaks from")
    w = result.displacement[rows]
    a = result.acceleration[rows]
    # Filtered peaks: not in the last edge_time, where the filter sees the record's end.
    inner = result.t <= result.t[-1] - edge_time(filter_hz) + 1e-12
    if not np.any(inner):
        raise ValueError(f"the result lasts {result.t[-1]} s, shorter than the filter edge {edge_time(filter_hz)} s")
    body = [i for i, n in enumerate(result.vehicle_dof_names) if n.endswith(".body.y")]
    car = float(np.max(np.abs(result.vehicle_acceleration[body]))) if body else float("nan")
    W = np.asarray(static_loads, dtype=float)
    if W.shape != (result.contact_force.shape[0],):
        raise ValueError(f"static_loads has shape {W.shape}, the result has {result.contact_force.shape[0]} wheels")
    dyn = result.contact_force - W[:, None]
    has_contact_dynamics = bool(body) or bool(np.any(np.abs(dyn) > 1e-9 * max(float(np.max(np.abs(W))), 1.0)))
    return PassageMetrics(
        deck_deflection=float(np.max(np.abs(w))),
        deck_acceleration=float(np.max(np.abs(lowpass(a, dt, filter_hz)[:, inner]))),
        car_body_acceleration=car,
        contact_force=float(np.max(np.abs(lowpass(dyn, dt, filter_hz)[:, inner]))) if has_contact_dynamics
        else float("nan"),
        deck_acceleration_raw=float(np.max(np.abs(a))),
        contact_force_raw=float(np.max(np.abs(dyn))) if has_contact_dynamics else float("nan"),
        filter_hz=filter_hz,
    )


def relative_errors(approx: PassageMetrics, reference: PassageMetrics) -> dict[str, float]:
    """|approx/reference − 1| of every metric [-]; NaN where the reference has no such metric."""
    out: dict[str, float] = {}
    for name in (*METRICS, "deck_acceleration_raw", "contact_force_raw"):
        a, r = getattr(approx, name), getattr(reference, name)
        out[name] = float(abs(a / r - 1.0)) if np.isfinite(r) and r != 0 else float("nan")
    return out


def peak_errors(approx: Result, reference: Result, static_loads: np.ndarray, *, filter_hz: float) -> dict[str, float]:
    """Per quantity, the largest change of a peak over the output points (wheels, car bodies) relative
    to that quantity's largest peak in ``reference`` [-]: what the error estimates of
    `fe_frame.reduction.truncation` bound.

    Quantities (`fe_frame.reduction.truncation.QUANTITIES`): ``deck_deflection`` (max |u| per output point),
    ``deck_acceleration`` (max |a| low-passed at ``filter_hz`` per point), ``contact_force`` (max |P − W|
    low-passed, per wheel; NaN for moving forces), ``car_body_acceleration`` (max |z̈| per body; NaN
    without bodies). Filtered peaks are read in `inner_window`.
    """
    dt = float(reference.t[1] - reference.t[0])
    inner = inner_window(reference.t, filter_hz)

    def filtered(h: np.ndarray) -> np.ndarray:
        return np.max(np.abs(lowpass(h, dt, filter_hz)[:, inner]), axis=1)

    def change(a: np.ndarray, r: np.ndarray) -> float:
        return float(np.max(np.abs(a - r)) / np.max(r)) if r.size and np.max(r) > 0 else float("nan")

    W = np.asarray(static_loads, dtype=float)[:, None]
    body = [i for i, n in enumerate(reference.vehicle_dof_names) if n.endswith(".body.y")]
    out = {"deck_deflection": change(np.max(np.abs(approx.displacement), axis=1),
                                     np.max(np.abs(reference.displacement), axis=1)),
           "deck_acceleration": change(filtered(approx.acceleration), filtered(reference.acceleration))}
    dyn = reference.contact_force - W
    moving_forces = not body and not np.any(np.abs(dyn) > 1e-9 * max(float(np.max(np.abs(W), initial=0)), 1.0))
    out["contact_force"] = (float("nan") if moving_forces else
                            change(filtered(approx.contact_force - W), filtered(dyn)))
    out["car_body_acceleration"] = (change(np.max(np.abs(approx.vehicle_acceleration[body]), axis=1),
                                           np.max(np.abs(reference.vehicle_acceleration[body]), axis=1))
                                    if body else float("nan"))
    return out


def worst_error(errors: dict[str, float], metrics: Sequence[str] = METRICS) -> float:
    """The largest finite error among ``metrics`` [-] (NaN entries — metrics a train lacks — skipped)."""
    vals = [errors[m] for m in metrics if np.isfinite(errors[m])]
    return max(vals) if vals else float("nan")
