"""A coach with bump stops on its secondary suspension: a nonlinear vehicle as an Exudyn plug-in.

The Lou et al. (2005) 10-DOF coach of the thesis (`fe_frame.vehicles.library`, "lou2005_coach"),
built from its layout (`exudyn_models.layout_vehicle.build_layout`), with a rubber bump stop in
parallel with each secondary spring: once the secondary suspension is compressed by more than
``clearance`` beyond its static compression, the stop pushes the car body up and the bogie down
with the progressive force

    F = k_stop · ⟨δ − δ_s − c⟩²,   δ = y_bogie(s_b) − y_body(s_b),

⟨·⟩ = max(·, 0), δ_s the static compression (the bogie's share of the body's weight over k_s),
c the clearance, s_b the bogie centre (the attachment point on both bodies, the body's at its
exact lever: y + a·sin θ). The force and its tangent 2·k_stop·⟨·⟩ vanish together at contact,
so Newton meets a C¹ residual and needs no switching.

Exudyn has no bump stop between two rigid-body points (`ObjectConnectorCoordinateSpringDamperExt`'s
stops act on coordinates), and a spring-damper's ``springForceUserFunction`` costs a numerical
Jacobian (DESIGN); so each stop is an `ObjectGenericODE2` over the two bodies' nodes with a force
user function and its analytic Jacobian (`add_bump_stop`).

In a scenario file::

    [train]
    vehicle = { plugin = "exudyn_models.examples.bump_stop_coach:bump_stop_coach", clearance = 0.005 }
    count = 5
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.layout_vehicle import build_layout
from exudyn_models.modal_body import matrix_container
from exudyn_models.vehicle_items import VehicleBody, VehicleSite
from exudyn_models.vehicle_plugin import VehicleParts
from fe_frame.ranges import number
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import GRAVITY, BogieCoach
from fe_frame.vehicles.plugin import vehicle_plugin

#: The coach (Tables 3.3/4.2 of the thesis, Lou et al. 2005).
COACH: BogieCoach = vehicle_by_name("lou2005_coach")
#: Wheel positions behind its front end [m]: the bogies at Ld and Ld + d2 + d1, wheels Lb either side.
WHEEL_S = tuple(sb + e for sb in (COACH.Ld, COACH.Ld + COACH.d2 + COACH.d1) for e in (-COACH.Lb, COACH.Lb))
#: Share of the body's weight each bogie carries at rest (the front one d1/(d1 + d2), lever rule).
BOGIE_SHARE = (COACH.d1 / (COACH.d1 + COACH.d2), COACH.d2 / (COACH.d1 + COACH.d2))
#: Static load of each wheel on a level track [N]: half its bogie's share of the body, half the bogie, the wheelset.
WHEEL_LOADS = tuple((COACH.mv * share / 2 + COACH.mb / 2 + COACH.mw) * GRAVITY for share in BOGIE_SHARE for _ in (1, 2))


def add_bump_stop(mbs: exu.MainSystem, site: VehicleSite, name: str, upper: VehicleBody, lower: VehicleBody, *,
                  s: float, gap: float, stiffness: float) -> int:
    """A bump stop at s [m] between ``upper`` and ``lower``: F = stiffness·⟨δ − gap⟩² [N], δ = y_lower − y_upper
    at s (the compression from the reference geometry [m]), pushing ``upper`` up and ``lower`` down.

    Returns the `ObjectGenericODE2` carrying it.
    """
    a_up, a_low = upper.s - s, lower.s - s  # levers: a point at s moves y + a·sin θ
    n = 6  # (x, y, θ) of both bodies

    def levers(q: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        th_u, th_l = q[2], q[5]
        delta = q[4] + a_low * np.sin(th_l) - q[1] - a_up * np.sin(th_u)
        g = np.array([0.0, -1.0, -a_up * np.cos(th_u), 0.0, 1.0, a_low * np.cos(th_l)])  # ∂δ/∂q
        h = np.zeros(n)  # the diagonal of ∂²δ/∂q² (only the two angles)
        h[2], h[5] = a_up * np.sin(th_u), -a_low * np.sin(th_l)
        return float(delta), g, h

    def force(mbs, t, item, q, q_t):  # noqa: ANN001, ANN202
        delta, g, _ = levers(np.asarray(q))
        e = max(delta - gap, 0.0)
        return -stiffness * e * e * g

    def jacobian(mbs, t, item, q, q_t, f_q, f_v):  # noqa: ANN001, ANN202
        # f = −F(δ)·g: −∂f/∂q = F'(δ)·g gᵀ + F(δ)·∂²δ/∂q², scaled by f_q (no velocity terms).
        delta, g, h = levers(np.asarray(q))
        e = max(delta - gap, 0.0)
        return f_q * (2.0 * stiffness * e * np.outer(g, g) + stiffness * e * e * np.diag(h))

    return int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=[upper.node, lower.node], massMatrix=matrix_container(np.zeros((n, n))),
        forceUserFunction=force, jacobianUserFunction=jacobian, name=f"{site.name}.{name}")))


@vehicle_plugin(length=COACH.length, wheel_s=WHEEL_S, static_loads=WHEEL_LOADS, label="bump_stop_coach")
def bump_stop_coach(mbs: exu.MainSystem, site: VehicleSite, *, clearance: float = 0.005,
                    stop_stiffness: float = 2.0e9) -> VehicleParts:
    """The coach with a bump stop of ``clearance`` [m] (from the static compression, ≥ 0) and ``stop_stiffness``
    [N/m²] (> 0) beside each secondary spring."""
    clearance = number("bump_stop_coach.clearance", clearance, lo=0.0, unit="m")
    stop_stiffness = number("bump_stop_coach.stop_stiffness", stop_stiffness, lo=0.0, lo_open=True, unit="N/m²")
    parts = build_layout(mbs, site, COACH.layout())
    bodies = {b.name: b for b in parts.bodies}
    for j, share in zip((1, 2), BOGIE_SHARE):
        bogie = bodies[f"bogie{j}"]
        static = COACH.mv * site.gravity * share / COACH.ks  # the secondary spring's compression at rest
        add_bump_stop(mbs, site, f"bump_stop{j}", bodies["body"], bogie, s=bogie.s, gap=static + clearance,
                      stiffness=stop_stiffness)
    return parts
