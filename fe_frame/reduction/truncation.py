"""The truncation error of a reduced structure for a passage, estimated per quantity before the run.

What a reduced structure leaves out is the response of everything outside its basis to the
loads actually applied: the moving wheel forces, which carry the static axle loads, the
vehicles' answer to the rail irregularity and their interaction with the deck. For moving forces
on a classically damped structure this is exact: the full response is the sum over all modes
(`fe_frame.reduction.passage_proxy`), so the difference between the full and the reduced
structure under the same forces is the truncation error, and the change of a peak is at most
the largest value of that difference (|max|a + b| − max|a|| ≤ max|b|). With vehicles the wheel
forces are those of a *decoupled passage*: the train on the rigid rail, then on the full
structure's deflection under those forces, once more (`TruncationEstimator`). The reduced
structure's different deflection under the wheels changes the forces too; that first-order
feedback (the train's answer to the deflection difference, and the structure's answer to it) is
added to the estimate.

Per quantity (`QUANTITIES`), each relative to that quantity's largest peak over the output
points (`ErrorEstimate`), the bound (what the rule holds to its tolerance) and the likely error
(the change of the peaks themselves in the decoupled passage):

* ``deck_deflection``: max |Δu| over the output points and the passage;
* ``deck_acceleration``: max |Δa| low-pass filtered at f_EN (`fe_frame.post.filters.lowpass`,
  read inside `fe_frame.reduction.error.inner_window` as the measured errors `peak_errors` are);
* ``contact_force``: max |ΔP| filtered at f_EN, relative to the largest filtered dynamic contact
  force |P − W| (NaN for moving forces, whose force is their load);
* ``car_body_acceleration``: max |Δz̈| of the car bodies (NaN for a train without bodies).

The dropped modes are forced by the wheel passage at the passing frequencies k·V/l_e and k·V/a
and by the irregularity at V/λ; the modulation of a mode above the filter band by a moving
wheel (its shape seen through x(t) = V·t) brings its response into the band. Both are in the
histories, so no band factor is needed for them.
"""

from __future__ import annotations

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.post.filters import lowpass
from fe_frame.reduction.error import inner_window
from fe_frame.reduction.passage_proxy import DYNAMIC_SHARE, Answer, Passage
from fe_frame.reduction.selection_result import ErrorEstimate
from fe_frame.reduction.vehicle_response import VehicleResponse, vehicle_response
from fe_frame.scenario import Scenario

#: The quantities estimated, in the order they are reported.
QUANTITIES = ("deck_deflection", "deck_acceleration", "contact_force", "car_body_acceleration")

#: The full model's modes are integrated dynamically up to this multiple of f_EN (and of the
#: band's cut-off), at most `DYNAMIC_SHARE` of the sampling rate; the rest is its static residual.
DYNAMIC_SPAN = 10.0


def default_points(model: StructureModel) -> tuple[OutputPoint, ...]:
    """The midspan and quarter points of every bay of the deck: where a scenario without outputs is judged."""
    x = model.deck.x_start
    length = model.deck.length
    # Bays are the deck stretches between joints with columns; without that knowledge, quarter points of the deck
    # and of its elements' chain suffice: 4 points per 25 m and at least 3.
    n = max(3, int(np.ceil(4 * length / 25.0)))
    xs = np.unique(np.clip(np.linspace(0, length, n + 2)[1:-1], x[0], x[-1]))
    return tuple(OutputPoint(f"deck_{v:.4g}", deck_x=float(v)) for v in xs)


class TruncationEstimator:
    """The decoupled passage of one scenario, ready to estimate reduced structures (module notes).

    Parameters
    ----------
    model : StructureModel
    scenario : Scenario
    filter_hz : float
        f_EN [Hz], the low-pass of deck accelerations and contact forces.
    cutoff_hz : float
        The band the selection keeps at least [Hz] (the full model's dynamic modes reach
        `DYNAMIC_SPAN` times the larger of this and ``filter_hz``).
    """

    def __init__(self, model: StructureModel, scenario: Scenario, *, filter_hz: float, cutoff_hz: float) -> None:
        points = tuple(scenario.outputs) or default_points(model)
        self.passage = p = Passage(model, scenario, points)
        self.filter_hz = float(filter_hz)
        self.f_dynamic = min(DYNAMIC_SHARE / p.dt, DYNAMIC_SPAN * max(filter_hz, cutoff_hz))
        self.full = p.full_set(self.f_dynamic)
        tr = p.train
        rail = p.rail
        veh = vehicle_response(tr, *rail, p.dt)
        for _ in range(2):  # the train on the rigid rail, then twice on the deck's deflection under its forces
            self.forces = veh.contact_force
            self.coords_full = p.coordinates(self.full, self.forces, self.f_dynamic)
            self.answer_full = a = p.answer(self.full, self.coords_full)
            veh = vehicle_response(tr, rail[0] + a.y, rail[1] + a.yd, rail[2] + a.ydd, p.dt)
        self.vehicles = veh
        self._inner = inner_window(p.t, filter_hz)
        self._bodies = np.array([i for i, n in enumerate(tr.z_names) if n.endswith(".body.y")], dtype=int)
        self._has_contact = bool(self._bodies.size) or bool(np.any(tr.m_w) or np.any(tr.k_w) or np.any(tr.c_w))
        self.peaks = self._peaks(self.answer_full, veh)

    def _filtered(self, h: np.ndarray) -> float:
        return float(np.max(np.abs(lowpass(h, self.passage.dt, self.filter_hz)[:, self._inner]), initial=0.0))

    def _peaks(self, a: Answer, veh: VehicleResponse) -> dict[str, float]:
        W = self.passage.train.static_loads[:, None]
        nan = float("nan")
        return {
            "deck_deflection": float(np.max(np.abs(a.u), initial=0.0)),
            "deck_acceleration": self._filtered(a.a),
            "contact_force": self._filtered(veh.contact_force - W) if self._has_contact else nan,
            "car_body_acceleration": (float(np.max(np.abs(veh.z_acc[self._bodies]))) if self._bodies.size else nan),
        }

    def estimate(self, reduced: ReducedModel) -> dict[str, ErrorEstimate]:
        """The estimated error of every quantity (`QUANTITIES`) when the passage runs on ``reduced``."""
        p = self.passage
        n_full = self.full.omega.size
        if reduced.kind == "modal" and reduced.mode_numbers.size and reduced.mode_numbers.max() <= n_full:
            # Normal modes are oscillators of the full model's set: their histories are at hand.
            red = p.answer(self.full, self.coords_full, subset=reduced.mode_numbers - 1)
        else:
            structure = p.reduced_set(reduced)
            red = p.answer(structure, p.coordinates(structure, self.forces, self.f_dynamic))
        diff = self.answer_full - red
        # The train's answer to the deflection difference under its wheels, and the structure's to that.
        dveh = vehicle_response(p.train, diff.y, diff.yd, diff.ydd, p.dt, static=False)
        back = p.answer(self.full, p.coordinates(self.full, dveh.contact_force, self.f_dynamic))
        deck = diff + back
        a, veh = self.answer_full, self.vehicles
        W = p.train.static_loads[:, None]
        pairs = {"deck_deflection": (a.u, deck.u, False), "deck_acceleration": (a.a, deck.a, True)}
        if self._has_contact:
            pairs["contact_force"] = (veh.contact_force - W, dveh.contact_force, True)
        if self._bodies.size:
            pairs["car_body_acceleration"] = (veh.z_acc[self._bodies], dveh.z_acc[self._bodies], False)
        out = {}
        for q in QUANTITIES:
            if q not in pairs:
                out[q] = ErrorEstimate(q, 0.0, self.peaks[q], 0.0)
                continue
            full, miss, filtered = pairs[q]
            if filtered:
                full, miss = (lowpass(h, p.dt, self.filter_hz)[:, self._inner] for h in (full, miss))
            peaks_full, peaks_red = np.max(np.abs(full), axis=1), np.max(np.abs(full - miss), axis=1)
            out[q] = ErrorEstimate(q, float(np.max(np.abs(miss), initial=0.0)), self.peaks[q],
                                   float(np.max(np.abs(peaks_full - peaks_red), initial=0.0)))
        return out
