"""Braking and traction forces in both back ends: the same prescribed deck load, each applied its own way.

The reference adds the forces' consistent nodal loads to the right-hand side of its coupled equations
(`fe_frame.solver.coupled`), Exudyn writes their generalised forces into the structure bodies' force
vectors each step (`exudyn_models.deck_loads`); both take the forces from the scenario
(`fe_frame.vehicles.longitudinal`) and the deck operator's horizontal rows. Run on the same reduced model,
as the cross-checks of `test_exudyn_crosscheck` are, every new output must agree within their 0.5 % of the
reference's peak: the pier-top sway and its acceleration, the column base shears, the deck deflection,
and the dynamic contact force within 1 % of its own peak. The braking must matter: it moves the sway and
the base shears by more than ten times the tolerance.

Exudyn runs with its own defaults: when the speed changes it re-seats the wheels at every deck node. With
the choice of nodes of a constant speed (`exudyn_models.reseat.reseat_nodes`) a wheel that crosses an
unselected node between two time steps rings at the Nyquist rate: 0.9–1.1 % of the dynamic contact force at
a constant 43.7 or 47.3 m/s on the 3-bay viaduct (0.24 % at 50 m/s, whose crossings fall on the step grid),
and 1.4–1.9 % for any acceleration, whose crossings never do (measured); hence every node then.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exudyn_models import ExudynSystem
from fe_frame import OutputPoint, Rayleigh, Scenario, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.fem.member_forces import MemberForce
from fe_frame.fem.model_cache import structure_model
from fe_frame.vehicles.longitudinal import AxleBraking, EN1991Longitudinal, TrainInertia
from fe_frame.vehicles.train import train_matrices

TOLERANCE = 0.005
DYNAMIC_TOLERANCE = 0.01
OUTPUTS = (OutputPoint("sway", member=1, xi=0.0, direction="horizontal"), OutputPoint("mid", deck_x=15.0))
BASES = (MemberForce("V_left", 0), MemberForce("V_right", 2))

CASES = {
    # 2 coaches braking from 30 m/s at 1 m/s², their inertia at rail level 1.5 m above the deck's axis
    "coaches-inertia": (lambda: Train.of(vehicle_by_name("lou2005_coach"), 2), -1.0, TrainInertia(height=1.5)),
    # moving forces under EN 1991-2 braking at the axis, at constant speed
    "forces-en1991": (lambda: Train.moving_forces([1.5e5] * 8, spacing=8.0), 0.0, EN1991Longitudinal()),
    # 2-axle cars accelerating under traction at μ = 0.1 on their first two axles
    "cars-traction": (lambda: Train.of(vehicle_by_name("yang1999_car"), 2), 0.5,
                      AxleBraking(0.1, "traction", axles=(0, 1), height=1.0)),
}


@pytest.mark.parametrize("key", list(CASES))
def test_both_back_ends_agree_with_longitudinal_forces(key: str) -> None:
    train, acceleration, force = CASES[key]
    sc = Scenario(structure_by_name("table_4_2_viaduct_1_bay"), train(), speed=30.0, acceleration=acceleration,
                  dt=2e-3, free_vibration=0.5, damping=Rayleigh(0.02), outputs=OUTPUTS, member_forces=BASES,
                  longitudinal=force)
    reduced = structure_model(sc.structure, sc.damping).reduced(10)
    ref = run_reference(sc, reduced=reduced)
    exu = ExudynSystem(sc, reduced=reduced).run()
    assert exu.force_names == ref.force_names == ("V_left", "V_right")
    for name in ("sway", "mid"):
        for q in ("displacement", "acceleration"):
            a, b = ref.point(name, q), exu.point(name, q)
            assert np.max(np.abs(b - a)) < TOLERANCE * np.max(np.abs(a)), f"{name}.{q}"
    for name in BASES:
        a, b = ref.force(name.name), exu.force(name.name)
        assert np.max(np.abs(b - a)) < TOLERANCE * np.max(np.abs(a)), name.name
    W = train_matrices(sc.train).static_loads
    vehicles = np.flatnonzero(W > 0) if ref.vehicle_dof_names else np.zeros(0, dtype=int)
    for i in vehicles:
        dyn = ref.contact_force[i] - W[i]
        assert np.max(np.abs(exu.contact_force[i] - ref.contact_force[i])) < DYNAMIC_TOLERANCE * np.max(np.abs(dyn))
    # without the longitudinal force the sway and the base shears are far from these
    plain = run_reference(dataclasses.replace(sc, longitudinal=None), reduced=reduced)
    assert np.max(np.abs(plain.point("sway") - ref.point("sway"))) > 10 * TOLERANCE * np.max(np.abs(ref.point("sway")))
    assert np.max(np.abs(plain.force("V_left") - ref.force("V_left"))) > 10 * TOLERANCE * np.max(
        np.abs(ref.force("V_left")))
