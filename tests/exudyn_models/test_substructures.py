"""Component-mode synthesis in Exudyn: one body per substructure sharing interface nodes.

The substructured system integrates the same equations as the assembled CMS model on one
body (`fe_frame.reduction.component_modes.ComponentModes.reduced`), so the two must agree
to Newton's tolerance; that model run by the reference back end checks the Exudyn
co-simulation (same 0.5 %-of-peak criteria as test_exudyn_crosscheck); and the full FE
model checks the reduction itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_exudyn_crosscheck import (  # pytest puts this directory on sys.path (no __init__.py)
    DYNAMIC_TOLERANCE,
    TOLERANCE,
    build,
    dynamic_contact_error,
    history_errors,
)

from exudyn_models.backend import ExudynSystem, run_exudyn
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.reduction.component_modes import component_modes
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train

#: f_EN of the thesis viaduct (EN 1990 A2.4.4.2.1(4)P floor, 30 Hz), the fixed-interface cut-off used here.
F_CUT = 30.0


@pytest.fixture(scope="module")
def coaches():  # noqa: ANN201
    scenario, model, _ = build("coaches5", "frame_3_bay", n_modes_built=40)
    return scenario, model, component_modes(model, max_frequency_hz=F_CUT)


def test_substructured_equals_one_body(coaches) -> None:  # noqa: ANN001
    scenario, model, cms = coaches
    sub = run_exudyn(scenario, model=model, substructures=cms)
    one = run_exudyn(scenario, model=model, reduced=cms.reduced)
    assert sub.metadata.extras.n_bodies == 3 and one.metadata.extras.n_bodies == 1
    # Same equations solved to Newton's tolerance (relative 1e-8 of the residual); measured ≤ 2.4e-10.
    errors = history_errors(sub, one)
    assert max(errors.values()) <= 1e-8, errors


def test_substructures_match_reference_on_the_same_model(coaches) -> None:  # noqa: ANN001
    scenario, model, cms = coaches
    reference = run_reference(scenario, model=model, reduced=cms.reduced)
    result = run_exudyn(scenario, model=model, substructures=cms)
    errors = history_errors(result, reference)
    assert max(errors.values()) <= TOLERANCE, errors
    # Measured 0.41 % (the re-seats skip interior nodes whose curvature jump is below 0.5 %).
    assert dynamic_contact_error(result, reference, scenario.train) <= DYNAMIC_TOLERANCE


def test_cms_passage_peaks_match_the_full_model(coaches) -> None:  # noqa: ANN001
    """Peaks of deck deflection and car-body displacement / acceleration against the full FE model.

    Measured with 41 coordinates (fixed-interface modes ≤ 30 Hz plus 2 × 3 interface DOFs):
    0.064 %, 0.044 %, 0.007 % (30 global modes: 0.057 %, 0.14 %, 0.060 %); the criterion is the
    reduced back ends' 0.5 %. Histories of deck acceleration and contact force are not compared: the full
    FE model's own high modes ring at every wheel entering the deck (test_exudyn_crosscheck).
    """
    scenario, model, cms = coaches
    full = run_reference(scenario, model=model)
    result = run_exudyn(scenario, model=model, substructures=cms)
    body = [i for i, n in enumerate(full.vehicle_dof_names) if n.endswith(".body.y")]
    for label, a, b in (("deck deflection", result.displacement, full.displacement),
                        ("car-body displacement", result.vehicle_displacement[body], full.vehicle_displacement[body]),
                        ("car-body acceleration", result.vehicle_acceleration[body], full.vehicle_acceleration[body])):
        err = abs(np.max(np.abs(a)) / np.max(np.abs(b)) - 1)
        assert err <= TOLERANCE, f"{label}: CMS peak differs by {err:.3%} from the full model"


def test_moving_forces_load_each_substructure_once() -> None:
    """A moving force crossing the interfaces: substructured = one body (interface coordinates loaded once)."""
    scenario, model, _ = build("force", "frame_3_bay")
    cms = component_modes(model, max_frequency_hz=F_CUT)
    errors = history_errors(run_exudyn(scenario, model=model, substructures=cms),
                            run_exudyn(scenario, model=model, reduced=cms.reduced))
    assert max(errors.values()) <= 1e-8, errors


def test_sweep_reuse_equals_fresh_build(coaches) -> None:  # noqa: ANN001
    scenario, model, cms = coaches
    scenario = dataclasses.replace(scenario, train=Train.of(vehicle_by_name("lou2005_coach"), 2))
    sweep = ExudynSystem(scenario, model=model, substructures=cms)
    sweep.run(40.0)
    reused = sweep.run(45.0)
    fresh = run_exudyn(dataclasses.replace(scenario, speed=45.0), model=model, substructures=cms)
    for name in ("displacement", "acceleration", "vehicle_displacement", "vehicle_acceleration", "contact_force"):
        np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name), err_msg=name)


def test_a_wheel_couples_to_one_bay_whatever_the_length() -> None:
    """The coordinates a wheel's row acts on do not grow with the number of bays."""
    sizes, totals = {}, {}
    for bays in (2, 6):
        frame = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0,
                                   section=VIADUCT_SECTION, element_size=5.0)
        model = StructureModel.build(frame, Rayleigh(0.02))
        sc = Scenario(frame, Train.of(vehicle_by_name("lou2005_coach"), 1), speed=50.0, dt=0.001,
                      damping=Rayleigh(0.02), name=f"{bays} bays")
        sweep = ExudynSystem(sc, model=model, substructures=component_modes(model, max_frequency_hz=F_CUT))
        st = sweep.structure
        assert st.n_bodies == bays
        sizes[bays] = max(c.size for c in st.body_coords)
        totals[bays] = st.n
    assert sizes[2] == sizes[6]
    assert totals[6] > 2.5 * totals[2]  # while the whole model grows with the bays


def test_substructures_exclude_reduced() -> None:
    scenario, model, _ = build("force", "frame_1_bay")
    cms = component_modes(model, max_frequency_hz=F_CUT)
    with pytest.raises(ValueError, match="give substructures or reduced/n_modes, not both"):
        ExudynSystem(scenario, model=model, substructures=cms, n_modes=5)


def test_both_constraint_routes_agree(coaches) -> None:  # noqa: ANN001
    """One connector per (wheel, substructure) and one user-function connector for all: one model."""
    scenario, model, cms = coaches
    scenario = dataclasses.replace(scenario, train=Train.of(vehicle_by_name("lou2005_coach"), 2), t_end=2.0)
    a = run_exudyn(scenario, model=model, substructures=cms, constraint="scaling")
    b = run_exudyn(scenario, model=model, substructures=cms, constraint="user-function")
    # Same linear equations solved to Newton's tolerance (relative 1e-8 of the residual).
    errors = history_errors(a, b)
    assert max(errors.values()) <= 1e-8, errors
